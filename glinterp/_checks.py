"""Input validation shared by the public functions (internal).

Each check raises :class:`~glinterp.errors.GlinterpError` with a message that
names the argument, so a user sees *which* input is wrong and *how*.
"""

import numbers

import numpy as np

from .errors import GlinterpError


def as_float_array(value, name, tail=None):
    """``value`` as a float64 array, finite, whose trailing shape is ``tail``.

    ``tail`` is a tuple such as ``(3,)`` or ``(4, 4)``; ``None`` accepts any
    shape. The array is a fresh copy only when a conversion is needed, so the
    caller must copy before storing it.
    """
    try:
        array = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise GlinterpError(f"{name} must be numeric, got {type(value).__name__}: {exc}") from None
    if tail is not None:
        ndim = len(tail)
        if array.ndim < ndim or array.shape[array.ndim - ndim:] != tuple(tail):
            want = "(..., " + ", ".join(map(str, tail)) + ")"
            raise GlinterpError(f"{name} must have shape {want}, got shape {array.shape}")
    check_finite(array, name)
    return array


def check_finite(array, name):
    """Raise if ``array`` holds a NaN or an infinity, saying where."""
    finite = np.isfinite(array)
    if not finite.all():
        where = tuple(int(i) for i in np.argwhere(~finite)[0])
        raise GlinterpError(f"{name} must be finite, got {array[where]} at index {where}")


def as_scalar(value, name):
    """A finite Python float from a real number (bool rejected)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise GlinterpError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    value = float(value)
    if not np.isfinite(value):
        raise GlinterpError(f"{name} must be finite, got {value}")
    return value


def as_count(value, name, minimum=1):
    """A Python int >= ``minimum`` from an integer (bool and float rejected)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise GlinterpError(f"{name} must be an integer, got {type(value).__name__} {value!r}")
    value = int(value)
    if value < minimum:
        raise GlinterpError(f"{name} must be at least {minimum}, got {value}")
    return value


def as_metric(W, name="W"):
    """The 3x3 metric matrix of <X, Y>_W = Tr(X^T Y W): symmetric positive definite."""
    if W is None:
        return np.eye(3)
    W = as_float_array(W, name, (3, 3))
    if W.ndim != 2:
        raise GlinterpError(f"{name} must be a single 3x3 matrix, got shape {W.shape}")
    scale = max(np.abs(W).max(), np.finfo(float).tiny)
    if not np.allclose(W, W.T, rtol=0.0, atol=1e-12 * scale):
        raise GlinterpError(f"{name} must be symmetric, got W - W^T with max |entry| "
                            f"{np.abs(W - W.T).max():.3g}")
    smallest = np.linalg.eigvalsh(W)[0]
    if smallest <= 1e-12 * scale:
        raise GlinterpError(f"{name} must be positive definite, got smallest eigenvalue {smallest:.3g}")
    return W.copy()
