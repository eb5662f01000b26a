"""Input validation shared by the public functions (internal).

Every check names the argument in its message, so a user sees *which* input is
wrong and *how*. The split follows the library's rule for bad input:

* a value of the wrong **type** (a string, ``None``, a complex number or a bool
  where a number is wanted; a non-bool flag; a float where a count is wanted)
  raises :class:`TypeError`;
* a bad **value** of the right type (a NaN, an infinity, a wrong shape, a number
  out of range) raises :class:`~glinterp.errors.GlinterpError`, a
  :class:`ValueError`.
"""

import numbers
import warnings

import numpy as np

from .errors import GlinterpError

# Key-time bounds of :func:`as_times` (the rule and its reasons are in its docstring).
MIN_SPACING = 1e-100
MAX_SPAN = 1e100
MIN_SPACING_RATIO = 1e-12

# as_metric's bounds on the largest entry of W.
MIN_METRIC_SCALE = 1e-100
MAX_METRIC_SCALE = 1e100

# numpy dtype kinds that hold real numbers: signed, unsigned integers, floats.
_REAL_KINDS = "iuf"


def as_float_array(value, name, tail=None):
    """``value`` as a float64 array, finite, whose trailing shape is ``tail``.

    ``tail`` is a tuple such as ``(3,)`` or ``(4, 4)``; ``None`` accepts any
    shape. The array is a fresh copy only when a conversion is needed, so the
    caller must copy before storing it.

    Raises TypeError if ``value`` holds anything but real numbers (strings,
    None, complex numbers, bools), GlinterpError for a ragged nesting, a wrong
    trailing shape, or a NaN or infinity.
    """
    array = as_real_array(value, name, tail)
    check_finite(array, name)
    return array


def as_real_array(value, name, tail=None):
    """:func:`as_float_array` without the finiteness check: for the ``check=False``
    hot paths, which still need a float64 array of the right trailing shape."""
    array = _real_array(value, name)
    if tail is not None:
        ndim = len(tail)
        if array.ndim < ndim or array.shape[array.ndim - ndim:] != tuple(tail):
            want = "(..., " + ", ".join(map(str, tail)) + ")"
            raise GlinterpError(f"{name} must have shape {want}, got shape {array.shape}")
    return array


def _real_array(value, name):
    """``value`` as a float64 array, with a TypeError for non-real entries."""
    if type(value) is np.ndarray and value.dtype == np.float64:
        return value
    try:
        raw = np.asarray(value)
    except ValueError as exc:          # a ragged nesting: a bad shape, not a bad type
        raise GlinterpError(f"{name} must be a regular (non-ragged) array of numbers: {exc}") from None
    if raw.dtype.kind == "O":
        for entry in raw.flat:
            _check_real_type(entry, name)
    elif raw.dtype.kind not in _REAL_KINDS:
        raise TypeError(f"{name} must hold real numbers, got an array of dtype {raw.dtype} "
                        f"from {type(value).__name__}")
    try:
        return np.asarray(raw, dtype=np.float64)
    except OverflowError:              # a Python int beyond the float range
        raise GlinterpError(f"{name} must be finite, got an integer beyond the float64 range") from None


def as_gl_dtype(value, name="dtype"):
    """``numpy.float32`` or ``numpy.float64`` (what OpenGL's matrices hold) as a dtype,
    from anything numpy reads as one ("float32", ``np.float64``, ``np.dtype("f4")``).

    Raises TypeError if numpy reads no dtype in ``value`` (``"abc"``; its parser
    raises ValueError or SyntaxError for some strings), GlinterpError for any
    other dtype. numpy's DeprecationWarning for an old alias (``"a"``) is not
    passed on: that value is refused anyway.
    """
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            dtype = np.dtype(value)
    except (TypeError, ValueError, SyntaxError) as exc:
        raise TypeError(f"{name} must be numpy.float32 or numpy.float64, got {value!r} "
                        f"(not a numpy dtype: {exc})") from None
    if dtype not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise GlinterpError(f"{name} must be numpy.float32 or numpy.float64 (what OpenGL's matrices "
                            f"hold), got {dtype}")
    return dtype


def _check_real_type(value, name):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")


def check_finite(array, name):
    """Raise GlinterpError if ``array`` holds a NaN or an infinity, saying where."""
    finite = np.isfinite(array)
    if not finite.all():
        where = tuple(int(i) for i in np.argwhere(~finite)[0])
        raise GlinterpError(f"{name} must be finite, got {array[where]} at index {where}")


def as_scalar(value, name):
    """A finite Python float from a real number.

    A 0-d real numpy array counts as a number. Raises TypeError for anything
    else (str, None, complex, bool), GlinterpError for a NaN or an infinity.
    """
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in _REAL_KINDS:
        value = value[()]
    _check_real_type(value, name)
    try:
        value = float(value)
    except OverflowError:
        raise GlinterpError(f"{name} must be finite, got an integer beyond the float64 range") from None
    if not np.isfinite(value):
        raise GlinterpError(f"{name} must be finite, got {value}")
    return value


def as_count(value, name, minimum=1):
    """A Python int >= ``minimum`` from an integer.

    Raises TypeError for a non-integer (float, str, bool), GlinterpError below
    ``minimum``.
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    value = int(value)
    if value < minimum:
        raise GlinterpError(f"{name} must be at least {minimum}, got {value}")
    return value


def as_flag(value, name):
    """A Python bool from a bool or ``np.bool_``; TypeError for anything else
    (``1``, ``"yes"`` and ``None`` are not flags)."""
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {type(value).__name__} {value!r}")
    return bool(value)


def as_point3(value, name):
    """Three finite real numbers as a fresh float64 array of shape (3,).

    Raises TypeError for non-numbers, GlinterpError for another shape or a
    non-finite entry.
    """
    array = as_float_array(value, name)
    if array.shape != (3,):
        raise GlinterpError(f"{name} must be 3 numbers (x, y, z), got shape {array.shape}")
    return array.copy()


def as_times(times, name="time"):
    """Key times as a fresh float64 array of shape (K,), checked for the splines.

    The rule, for K >= 2 keys with spacings ``h_k = t[k+1] - t[k]`` and span
    ``S = t[K-1] - t[0]``:

    * every time is a finite real number (TypeError for a non-number);
    * strictly increasing: every ``h_k > 0`` as computed in float64;
    * ``S <= MAX_SPAN = 1e100``: the splines' coefficients carry powers up to
      ``h^3`` (and scipy squares and cubes spacings), which stay below 1e300;
      a longer span (or one that overflows, as (-1e308, 1e308)) is rejected;
    * every ``h_k >= MIN_SPACING = 1e-100``: the cubic coefficients grow like
      ``1 / h^3``, which stays below 1e300 (5e-324 or 1e-300 apart overflows);
    * every ``h_k >= MIN_SPACING_RATIO * S = 1e-12 S``: a spline swings between
      the keys by up to ``S / h`` times their differences, so an extreme ratio
      (a spacing of 1e-300 in a span of 1) turns the curve into numbers near
      1e300 that are no pose; at 1e-12 every spacing still spans thousands of
      float64 steps of the span.

    The magnitude of the times themselves does not matter (the splines work in
    ``t - t[k]``). Raises GlinterpError naming ``name`` and the offending key
    index for any other violation, and for an array that is not 1-D.
    """
    array = as_float_array(times, name)
    if array.ndim != 1:
        raise GlinterpError(f"{name} must be a 1-D sequence of key times, got shape {array.shape}")
    array = array.copy()
    if len(array) < 2:
        return array
    at = array.tolist()    # Python floats: messages show 0.25, not np.float64(0.25)
    with np.errstate(over="ignore", invalid="ignore"):
        spacing = np.diff(array)
        span = array[-1] - array[0]
    _check_increasing(at, spacing, name)
    if not span <= MAX_SPAN:
        raise GlinterpError(f"{name}: the keys span {span:g} (key 0 at {at[0]!r} to key "
                            f"{len(at) - 1} at {at[-1]!r}); the span must be at most {MAX_SPAN:g}")
    smallest = max(MIN_SPACING, MIN_SPACING_RATIO * span)
    close = np.flatnonzero(spacing < smallest)
    if close.size:
        k = int(close[0])
        raise GlinterpError(
            f"{name}: keys {k} and {k + 1} are only {spacing[k]:g} apart (at {at[k]!r} and "
            f"{at[k + 1]!r}); every spacing must be at least {MIN_SPACING:g} and at least "
            f"{MIN_SPACING_RATIO:g} of the span {span:g}")
    return array


def _check_increasing(at, spacing, name):
    stalled = np.flatnonzero(~(spacing > 0))
    if stalled.size:
        k = int(stalled[0]) + 1
        raise GlinterpError(f"{name} must be strictly increasing: key {k} has time {at[k]!r}, "
                            f"after key {k - 1} at {at[k - 1]!r}")


def as_metric(W, name="W"):
    """The 3x3 metric matrix of <X, Y>_W = Tr(X^T Y W): symmetric positive definite,
    with its largest entry in [MIN_METRIC_SCALE, MAX_METRIC_SCALE] = [1e-100, 1e100].

    Scaling ``W`` by a positive number changes no projection (the argmin is the
    same), so the bound costs nothing; with each matrix ``A`` of extreme scale
    brought near 1 by a power of two first (glinterp/projection.py), it keeps
    ``A W`` and its SVD far from overflow and underflow. A fresh copy; None is
    the identity.
    """
    if W is None:
        return np.eye(3)
    W = as_float_array(W, name, (3, 3))
    if W.ndim != 2:
        raise GlinterpError(f"{name} must be a single 3x3 matrix, got shape {W.shape}")
    scale = np.abs(W).max()
    if scale == 0.0:
        raise GlinterpError(f"{name} must be positive definite, got the zero matrix")
    if not MIN_METRIC_SCALE <= scale <= MAX_METRIC_SCALE:
        raise GlinterpError(f"{name} must have its largest entry in [{MIN_METRIC_SCALE:g}, "
                            f"{MAX_METRIC_SCALE:g}] (only its shape matters: rescale it), got {scale:.3g}")
    if not np.allclose(W, W.T, rtol=0.0, atol=1e-12 * scale):
        raise GlinterpError(f"{name} must be symmetric, got W - W^T with max |entry| "
                            f"{np.abs(W - W.T).max():.3g}")
    smallest = np.linalg.eigvalsh(W)[0]
    if smallest <= 0.0:
        raise GlinterpError(f"{name} must be positive definite, got smallest eigenvalue {smallest:.3g}")
    if smallest <= 1e-12 * scale:
        raise GlinterpError(f"{name} is too ill-conditioned: its smallest eigenvalue {smallest:.3g} must exceed "
                            f"1e-12 of its largest entry {scale:.3g} (the projection is not accurate beyond)")
    return W.copy()
