"""The keyframe :class:`Interpolator`, with the paper's OpenGL-style calls."""

import numbers

import numpy as np

from ._checks import as_count, as_float_array, as_metric, as_scalar
from .curves import MIN_KEYS, BezierCurve, CardinalCurve, GeodesicCurve, NaturalCurve, SE3Curve
from .errors import GlinterpError
from .glmatrix import look_at, rotation, to_gl, translation
from .lie import _se3_inverse
from .projection import project_se3

__all__ = ["Interpolator", "METHODS"]

METHODS = ("natural", "cardinal", "bezier", "geodesic")

# A key given as a matrix must be rigid to this precision (a float32 round trip,
# e.g. glGetFloatv, keeps R^T R = I to ~1e-7); beyond it, opt in to projection.
RIGID_TOL = 1e-6


class Interpolator:
    """Rigid-body keyframes in, smooth SE(3) motion out.

    Key placements with OpenGL-style calls (``ILoadIdentity``, ``IglTranslated``,
    ``IglRotated``, ``IPushMatrix``, ``IgluLookAt``) or as matrices
    (``inputdata``), then sample the curve. The ambient methods interpolate the
    12 entries of the 3x4 upper block of the keys and project every sample onto
    SE(3) with :func:`~glinterp.project_se3` under the metric ``W``; the
    geodesic method follows the minimum-distance curve between consecutive keys.

    Parameters
    ----------
    method : {"natural", "cardinal", "bezier", "geodesic"}
        ``natural``: C2 natural cubic spline through every key (needs 2 keys).
        ``cardinal``: cardinal spline through keys 1 .. K-2, the first and last
        keys only shaping the end tangents (needs 4). ``bezier``: one Bezier
        curve of degree K-1, through the first and last key only (needs 2).
        ``geodesic``: per segment ``R_k exp(u log(R_k^T R_{k+1}))``, translation
        linear (needs 2).
    W : array_like, shape (3, 3), optional
        Symmetric positive definite metric of the projection; identity by
        default. Not used by ``geodesic``.
    tension : float
        Cardinal-spline tension ``c``; tangents are scaled by ``(1 - c)``.
        0 is Catmull-Rom, 1 gives zero tangents.
    interpolate_inverse : bool
        Interpolate the inverses of the keys and return the inverses of the
        samples. For view matrices (``IgluLookAt`` keys) this interpolates the
        *camera poses*, so the eye travels along a spline through the key eye
        positions: use it for fly-throughs. The default (False) interpolates the
        view matrices as given, the paper's behaviour, which moves the *world*
        along the spline: for an orbit around a fixed target both agree near
        the keys, but only the inverse mode keeps the eye on the spline
        through the key eye positions.
    keys : array_like, shape (K, 4, 4), optional
        Initial keyframes, validated like :meth:`inputdata`.
    times : array_like, shape (K,), optional
        Key times for ``keys``, strictly increasing.
    from_look_at : sequence of bool, optional
        One flag per key in ``keys``: which keys came from ``IgluLookAt``
        (view matrices). Default all False.

    Notes
    -----
    Keys sit at uniform knots ``t_k = k / (K - 1)`` so that ``t`` runs over
    [0, 1], unless key times are given; then ``t`` runs over [first, last]
    time. For ``cardinal`` the curve's keys 1 .. K-2 sit at [0, 1] (or their
    times) and ``t`` runs over that range.

    Every call copies what it is given, and adding a key or changing a
    setting rebuilds the curve on the next evaluation, never returning stale
    results.

    Examples
    --------
    >>> from glinterp import Interpolator
    >>> interp = Interpolator("natural")
    >>> for angle, position in [(0, (4, 0, 5.5)), (120, (2, 1, 1.5)),
    ...                         (240, (1, 2, 1.5)), (360, (0, 4, 5.5))]:
    ...     interp.ILoadIdentity()
    ...     interp.IglTranslated(*position)
    ...     interp.IglRotated(angle, 1, 0, 0)
    ...     interp.IPushMatrix()
    >>> interp.getGLInterpolation(11).shape
    (11, 16)
    """

    def __init__(self, method="natural", W=None, tension=0.0, interpolate_inverse=False,
                 keys=None, times=None, from_look_at=None):
        self.method = method
        self.W = W
        self.tension = tension
        self.interpolate_inverse = interpolate_inverse
        self._active = np.eye(4)
        self._keys = []
        self._times = []          # one float or None per key
        self._from_look_at = []   # True for keys added by IgluLookAt
        self._curve = None
        if keys is not None:
            self._add_many(keys, times, from_look_at)
        elif times is not None:
            raise GlinterpError("times was given without keys")
        elif from_look_at is not None:
            raise GlinterpError("from_look_at was given without keys")

    # ------------------------------------------------------------------
    # Settings: validated on assignment; changing one rebuilds the curve.

    @property
    def method(self):
        """The interpolation method, one of :data:`METHODS`."""
        return self._method

    @method.setter
    def method(self, value):
        if not isinstance(value, str) or value not in METHODS:
            raise GlinterpError(f"method must be one of {', '.join(map(repr, METHODS))}, got {value!r}")
        self._method = value
        self._curve = None

    @property
    def W(self):
        """The projection metric (a copy), shape (3, 3)."""
        return self._W.copy()

    @W.setter
    def W(self, value):
        self._W = as_metric(value, "W")
        self._curve = None

    @property
    def tension(self):
        """The cardinal-spline tension."""
        return self._tension

    @tension.setter
    def tension(self, value):
        self._tension = as_scalar(value, "tension")
        self._curve = None

    @property
    def interpolate_inverse(self):
        """Whether the inverses of the keys are interpolated (camera poses)."""
        return self._interpolate_inverse

    @interpolate_inverse.setter
    def interpolate_inverse(self, value):
        if not isinstance(value, (bool, np.bool_)):
            raise GlinterpError(f"interpolate_inverse must be True or False, got {value!r}")
        self._interpolate_inverse = bool(value)
        self._curve = None

    def copy(self, **changes):
        """A new Interpolator with the same keys and settings, ``changes`` applied.

        >>> cardinal = interp.copy(method="cardinal", tension=0.5)  # doctest: +SKIP
        """
        settings = dict(method=self.method, W=self._W, tension=self.tension,
                        interpolate_inverse=self.interpolate_inverse)
        unknown = set(changes) - set(settings)
        if unknown:
            raise GlinterpError(f"copy() got unknown setting(s) {sorted(unknown)}; "
                                f"settings are {sorted(settings)}")
        settings.update(changes)
        clone = Interpolator(**settings)
        clone._active = self._active.copy()
        clone._keys = [k.copy() for k in self._keys]
        clone._times = list(self._times)
        clone._from_look_at = list(self._from_look_at)
        return clone

    # ------------------------------------------------------------------
    # The paper's OpenGL-style calls.

    def ILoadIdentity(self):
        """Reset the active matrix to the identity (like ``glLoadIdentity``)."""
        self._active = np.eye(4)

    def IglTranslated(self, *args):
        """``IglTranslated(x, y, z)``: C <- C . T(x, y, z), exactly as ``glTranslated``."""
        x, y, z = _gl_numbers("IglTranslated(x, y, z)", args, ("x", "y", "z"))
        self._active = self._active @ translation(x, y, z)

    def IglRotated(self, *args):
        """``IglRotated(angle, x, y, z)``: C <- C . R, exactly as ``glRotated``.

        ``angle`` is in degrees; the axis is normalized (a zero axis is an error).
        """
        angle, x, y, z = _gl_numbers("IglRotated(angle, x, y, z)", args, ("angle", "x", "y", "z"))
        self._active = self._active @ rotation(angle, x, y, z)

    def IPushMatrix(self, time=None):
        """Append the active matrix as a keyframe (unlike ``glPushMatrix``).

        Parameters
        ----------
        time : float, optional
            The key's time; give every key a time or none, strictly increasing.
        """
        self._append(self._active.copy(), time, from_look_at=False)

    def IgluLookAt(self, *args, time=None):
        """Append a ``gluLookAt`` view matrix as a key, or evaluate the curve.

        ``IgluLookAt(eyeX, eyeY, eyeZ, centerX, centerY, centerZ, upX, upY, upZ)``
        appends the matrix GLU's ``gluLookAt`` builds (``time`` optional) and
        leaves the active matrix alone. ``IgluLookAt(t)``, with one number,
        returns the interpolated 4x4 at parameter ``t``: the matrix to apply
        where the original program called ``gluLookAt``.
        """
        if len(args) == 1:
            if time is not None:
                raise TypeError("IgluLookAt(t) evaluates the curve at t; time= is only for "
                                "IgluLookAt(eyeX, eyeY, eyeZ, centerX, centerY, centerZ, upX, upY, upZ)")
            return self(_gl_numbers("IgluLookAt(t)", args, ("t",))[0])
        names = ("eyeX", "eyeY", "eyeZ", "centerX", "centerY", "centerZ", "upX", "upY", "upZ")
        if len(args) != 9:
            raise TypeError("IgluLookAt takes 9 numbers (eyeX, eyeY, eyeZ, centerX, centerY, centerZ, "
                            f"upX, upY, upZ) to add a key, or 1 (t) to evaluate; got {len(args)}")
        v = _gl_numbers("IgluLookAt(eyeX, eyeY, eyeZ, centerX, centerY, centerZ, upX, upY, upZ)",
                        args, names)
        self._append(look_at(v[0:3], v[3:6], v[6:9]), time, from_look_at=True)

    def inputdata(self, M, time=None, project=False):
        """Append a 4x4 rigid transform (math convention) as a keyframe.

        Parameters
        ----------
        M : array_like, shape (4, 4)
            Rotation block orthonormal with det +1 (to 1e-6), bottom row
            [0, 0, 0, 1]. Stored as given (a copy).
        time : float, optional
            The key's time, as in :meth:`IPushMatrix`.
        project : bool
            Opt in to accept a near-rigid matrix (finite, det > 0, bottom row
            [0, 0, 0, 1]) by storing its projection onto SE(3) instead.
        """
        self._append(_rigid_key(M, "M", project), time, from_look_at=False)

    def getGLInterpolation(self, n, dtype=np.float64):
        """``n`` samples in OpenGL's column-major order.

        Returns
        -------
        ndarray, shape (n, 16)
            Row k is sample k at ``t = linspace(t0, t1, n)[k]``, ready for
            ``glLoadMatrixd``/``glMultMatrixd`` or a moderngl uniform; pass
            ``dtype=np.float32`` for GPU upload.
        """
        if np.dtype(dtype).kind != "f":
            return to_gl(self.sample(n), dtype=dtype)
        # Fast path: the poses are written column-major (and cast) straight
        # into the result, with no (n, 4, 4) intermediate.
        n = as_count(n, "n")
        curve = self._build()
        out = np.zeros((n, 16), dtype=dtype)
        curve.write(np.linspace(*curve.domain, n), out, gl=True, zeroed=True)
        return out

    # ------------------------------------------------------------------
    # Pythonic interface.

    @property
    def keys(self):
        """A copy of the keyframes, shape (K, 4, 4)."""
        return np.array(self._keys).reshape(-1, 4, 4)

    @property
    def times(self):
        """The knot of every key, shape (K,): given times, or the uniform default."""
        return self._knots(len(self._keys))

    @property
    def key_times(self):
        """The key times as given, shape (K,), or None when the keys have no times."""
        if not self._times or self._times[0] is None:
            return None
        return np.array(self._times, dtype=np.float64)

    @property
    def from_look_at(self):
        """Which keys came from ``IgluLookAt``: one bool per key (a tuple)."""
        return tuple(self._from_look_at)

    @property
    def domain(self):
        """``(t_start, t_end)``, the range of ``t`` the curve covers."""
        return self._build().domain

    @property
    def active(self):
        """A copy of the active matrix the GL-style calls build, shape (4, 4)."""
        return self._active.copy()

    @property
    def is_view_path(self):
        """True when every key came from ``IgluLookAt``: a camera path."""
        return bool(self._from_look_at) and all(self._from_look_at)

    def __len__(self):
        return len(self._keys)

    def __call__(self, t):
        """The interpolated transform at ``t``: scalar -> (4, 4), array (...) -> (..., 4, 4)."""
        curve = self._build()
        t_array = as_float_array(t, "t")
        t_flat = _check_in_domain(t_array.reshape(-1), curve.domain)
        return curve(t_flat).reshape(t_array.shape + (4, 4))

    def sample(self, n):
        """``n`` transforms at ``t = linspace(t_start, t_end, n)``, shape (n, 4, 4)."""
        n = as_count(n, "n")
        curve = self._build()
        out = np.zeros((n, 4, 4))
        curve.write(np.linspace(*curve.domain, n), out, zeroed=True)
        return out

    def positions(self, n):
        """The translation column of ``n`` samples, shape (n, 3): the path polyline."""
        return self.sample(n)[:, :3, 3]

    def eye_positions(self, n):
        """Where the camera is, for view-matrix keys: ``inverse(sample)[:, :3, 3]``, shape (n, 3)."""
        return _se3_inverse(self.sample(n))[:, :3, 3]

    # snake_case aliases, for Python users.
    load_identity = ILoadIdentity
    translate = IglTranslated
    rotate = IglRotated
    push_matrix = IPushMatrix
    input_data = inputdata
    add_key = inputdata
    get_gl_interpolation = getGLInterpolation

    def look_at(self, eye, center, up, time=None):
        """Append ``gluLookAt(*eye, *center, *up)``'s view matrix as a key."""
        self.IgluLookAt(*_point3(eye, "eye"), *_point3(center, "center"), *_point3(up, "up"), time=time)

    def __repr__(self):
        return (f"Interpolator(method={self.method!r}, keys={len(self._keys)}, "
                f"tension={self.tension}, interpolate_inverse={self.interpolate_inverse})")

    # ------------------------------------------------------------------
    # Internals.

    def _append(self, key, time, from_look_at):
        if time is not None:
            time = as_scalar(time, "time")
        self._check_time(time)
        self._keys.append(key)
        self._times.append(time)
        self._from_look_at.append(from_look_at)
        self._curve = None

    def _add_many(self, keys, times, from_look_at):
        keys = as_float_array(keys, "keys", (4, 4))
        if keys.ndim != 3:
            raise GlinterpError(f"keys must have shape (K, 4, 4), got shape {keys.shape}")
        if times is not None:
            times = as_float_array(times, "times")
            if times.shape != (len(keys),):
                raise GlinterpError(f"times must have shape ({len(keys)},), one per key, got shape {times.shape}")
        flags = _look_at_flags(from_look_at, len(keys))
        # Validate the whole stack at once: per-key checks cost ~15 us each,
        # which dominated building an Interpolator from 10,000 keys.
        _check_rigid(keys, lambda k: f"keys[{k}]")
        for k, key in enumerate(keys.copy()):
            self._append(key, None if times is None else float(times[k]), from_look_at=flags[k])

    def _check_time(self, time):
        k = len(self._keys)
        if k == 0:
            return
        if (time is None) != (self._times[-1] is None):
            raise GlinterpError(
                f"time: give every key a time or none; key {k} has "
                f"{'none' if time is None else 'one'} but the earlier keys "
                f"{'do' if time is None else 'do not'}")
        if time is not None and not time > self._times[-1]:
            raise GlinterpError(f"time must be strictly increasing: key {k} has time {time}, "
                                f"after key {k - 1} at {self._times[-1]}")

    def _knots(self, count):
        if count and self._times[0] is not None:
            return np.array(self._times, dtype=np.float64)
        if self.method == "cardinal":
            # Keys 1 .. K-2 span [0, 1]; keys 0 and K-1 sit one spacing outside.
            spacing = 1.0 / max(count - 3, 1)
            return (np.arange(count) - 1.0) * spacing
        return np.arange(count) / max(count - 1, 1)

    def _build(self):
        if self._curve is None:
            self._curve = self._make_curve()
        return self._curve

    def _make_curve(self):
        count = len(self._keys)
        needed = MIN_KEYS[self.method]
        if count < needed:
            hint = " (its first and last keys only shape the end tangents)" if self.method == "cardinal" else ""
            raise GlinterpError(
                f"method {self.method!r} needs at least {needed} keys{hint}, got {count}: add keys "
                "with IPushMatrix(), IgluLookAt(eye..., center..., up...) or inputdata(M)")
        keys = np.array(self._keys)
        if self.interpolate_inverse:
            keys = _se3_inverse(keys)
        times = self._knots(count)
        if self.method == "geodesic":
            curve = GeodesicCurve(times, keys)
        else:
            values = keys[:, :3, :].reshape(count, 12)
            if self.method == "natural":
                ambient = NaturalCurve(times, values)
            elif self.method == "cardinal":
                ambient = CardinalCurve(times, values, self.tension)
            else:
                ambient = BezierCurve(times, values)
            curve = _ProjectedCurve(ambient, self._W)
        return _InverseCurve(curve) if self.interpolate_inverse else curve


class _ProjectedCurve(SE3Curve):
    """An ambient curve on the 12 entries of the 3x4 block, projected onto SE(3).

    Evaluation goes through the ambient curve's fused fast path
    (``projected_poses``: per-segment BLAS evaluation, Newton polar projection
    in place, SVD for the matrices it does not accept), equal to
    ``project_se3(ambient(t), W)`` to ~1e-12.
    """

    def __init__(self, ambient, W):
        self.domain = ambient.domain
        self._poses = ambient.projected_poses(W)

    def write(self, t, out, gl=False, inverse=False, zeroed=False):
        """Samples at ``t`` (n,) into ``out`` (n, 4, 4) or (n, 16) (``gl``: column-major)."""
        self._poses.write(t, out, gl=gl, inverse=inverse, zeroed=zeroed)


class _InverseCurve(SE3Curve):
    """Inverts every sample of a curve built on inverted keys."""

    def __init__(self, curve):
        self._curve = curve
        self.domain = curve.domain

    def write(self, t, out, gl=False, inverse=False, zeroed=False):
        """As the inner curve's ``write``, with every sample inverted (in the same pass)."""
        self._curve.write(t, out, gl=gl, inverse=not inverse, zeroed=zeroed)


def _gl_numbers(signature, args, names):
    """Numbers from a GL-style call, with OpenGL's signature in every error."""
    if len(args) != len(names):
        raise TypeError(f"{signature} takes {len(names)} number{'s' * (len(names) > 1)}, got {len(args)}")
    values = []
    for name, value in zip(names, args):
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
            raise TypeError(f"{signature}: {name} must be a number, got {type(value).__name__} {value!r}")
        value = float(value)
        if not np.isfinite(value):
            raise GlinterpError(f"{signature}: {name} must be finite, got {value}")
        values.append(value)
    return values


def _look_at_flags(from_look_at, count):
    """One bool per key from ``from_look_at`` (None: all False)."""
    if from_look_at is None:
        return [False] * count
    if isinstance(from_look_at, (str, bytes)) or not hasattr(from_look_at, "__len__"):
        raise TypeError(f"from_look_at must be a sequence of bools, got {type(from_look_at).__name__}")
    flags = list(from_look_at)
    if len(flags) != count:
        raise GlinterpError(f"from_look_at must have one flag per key ({count}), got {len(flags)}")
    for k, flag in enumerate(flags):
        if not isinstance(flag, (bool, np.bool_)):
            raise TypeError(f"from_look_at[{k}] must be a bool, got {type(flag).__name__} {flag!r}")
    return [bool(flag) for flag in flags]


def _point3(value, name):
    array = as_float_array(value, name)
    if array.shape != (3,):
        raise GlinterpError(f"{name} must be 3 numbers (x, y, z), got shape {array.shape}")
    return [float(v) for v in array]


def _rigid_key(M, name, project):
    """A copy of the 4x4 ``M`` if it is rigid (or, with ``project``, near-rigid:
    then its projection onto SE(3)); otherwise a GlinterpError naming ``name``."""
    M = as_float_array(M, name)
    if M.shape != (4, 4):
        raise GlinterpError(f"{name} must be a 4x4 matrix, got shape {M.shape}")
    if project:
        _check_rigid(M[None], lambda k: name, orthonormal=False)
        return project_se3(M)
    _check_rigid(M[None], lambda k: name)
    return M.copy()


def _check_rigid(keys, name_of, orthonormal=True):
    """Raise for the first of the finite (K, 4, 4) ``keys`` that is not rigid.

    Rigid: bottom row [0, 0, 0, 1] and det R > 0 (to RIGID_TOL), and, with
    ``orthonormal``, max |R^T R - I| <= RIGID_TOL. ``name_of(k)`` names key k.
    """
    bottom_error = np.abs(keys[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=-1)
    R = keys[:, :3, :3]
    det = np.linalg.det(R)
    orth_error = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-2, -1))
    for k in np.flatnonzero((bottom_error > RIGID_TOL) | (det <= 0)
                            | (orthonormal & (orth_error > RIGID_TOL))):
        name = name_of(int(k))
        if bottom_error[k] > RIGID_TOL:
            raise GlinterpError(f"{name} must have bottom row [0, 0, 0, 1], got {keys[k, 3].tolist()}")
        if det[k] <= 0:
            raise GlinterpError(f"{name} is not a rigid transform: its rotation block has determinant "
                                f"{det[k]:.6g} (a reflection or singular), it must be +1")
        raise GlinterpError(
            f"{name} is not a rigid transform: max |R^T R - I| = {orth_error[k]:.3g} exceeds {RIGID_TOL:g}; "
            "pass project=True to store its projection onto SE(3) instead")


def _check_in_domain(t, domain):
    start, end = domain
    slack = 1e-12 * max(1.0, abs(start), abs(end))
    outside = (t < start - slack) | (t > end + slack)
    if np.any(outside):
        bad = t[np.argmax(outside)]
        raise GlinterpError(f"t must lie in the curve's range [{start:g}, {end:g}], got {float(bad)!r}")
    return np.clip(t, start, end)
