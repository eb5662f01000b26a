"""The keyframe :class:`Interpolator`, with the paper's OpenGL-style calls."""

import os
import pathlib
import warnings
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from ._checks import (MIN_SPACING, MIN_SPACING_RATIO, as_count, as_flag, as_float_array, as_gl_dtype, as_metric,
                      as_point3, as_scalar, as_times)
from .constant import ConstantCurve
from .backends import backend
from .curve_derivatives import RATE_CHUNK, jet_rates, projected_jet
from .errors import (CostConvergenceError, GlinterpError, ProjectionWarning, SingularSetError,
                     first_singular)
from .geodesic import GeodesicCurve
from .glmatrix import look_at, rotation, translation
from .lie import inverse
from .min_acceleration import MinAccelerationCurve
from .motion import COST_KINDS, FRAMES, Cost, angular_jet, inverse_jet
from .motion import cost as motion_cost
from .parallel import as_workers, rates_parallel, write_parallel
from .projection import project_se3
from .sampling import CHUNK, SE3Curve
from .singular_set import (ROTATION_ENTRIES, SINGULAR_RATIO, SingularInterval, bezier_lipschitz,
                           ppoly_lipschitz, singular_intervals)
from .splines import BezierCurve, CardinalCurve, NaturalCurve, cyclic_neighbours

__all__ = ["Interpolator", "METHODS", "MIN_KEYS", "MIN_KEYS_CLOSED", "PROJECTED_METHODS"]

#: The interpolation methods, in the order of the paper.
METHODS = ("natural", "cardinal", "bezier", "geodesic", "min_acceleration")

#: How many keys each method needs to define a curve at all.
MIN_KEYS = {"natural": 2, "cardinal": 4, "bezier": 2, "geodesic": 2, "min_acceleration": 2}

#: The methods that project an ambient curve onto SE(3) (they use ``W``).
PROJECTED_METHODS = ("natural", "cardinal", "bezier")

#: How many keys each method needs for a closed loop (``closed=True``). With
#: two keys every closed method would only go back and forth between them
#: (the periodic and the wrapped cardinal splines are symmetric about each key
#: and stop there; the closed geodesic retraces its segment), which is no
#: loop. Bezier has no closed form: one Bernstein curve is not periodic. A
#: single key is the constant curve, closed or not.
MIN_KEYS_CLOSED = {"natural": 3, "cardinal": 3, "geodesic": 3, "min_acceleration": 3}

# Curves whose coefficients reach this bound could overflow float64 when
# evaluated (a few products and sums of them): refused with a clear error.
_CURVE_BOUND = 1e300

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
    method : {"natural", "cardinal", "bezier", "geodesic", "min_acceleration"}
        ``natural``: C2 natural cubic spline through every key (needs 2 keys).
        ``cardinal``: cardinal spline through keys 1 .. K-2, the first and last
        keys only shaping the end tangents (needs 4). ``bezier``: one Bezier
        curve of degree K-1, through the first and last key only (needs 2).
        ``geodesic``: per segment ``R_k exp(u log(R_k^T R_{k+1}))``, translation
        linear (needs 2). ``min_acceleration``: the C2 curve through every key
        that minimises the paper's cost (14), a Riemannian cubic spline in
        rotation and the natural cubic spline in translation
        (:class:`~glinterp.min_acceleration.MinAccelerationCurve`; needs 2,
        and 2 keys give the geodesic at a constant rate).
    W : array_like, shape (3, 3), optional
        Symmetric positive definite metric of the projection; identity by
        default. Not used by ``geodesic``. ``min_acceleration`` is defined for
        the bi-invariant metric and refuses any other W (W belongs to the
        projection methods).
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
        Key times for ``keys``: finite, strictly increasing, with spacings and
        span that float64 splines can represent.
    from_look_at : sequence of bool, optional
        One flag per key in ``keys``: which keys are ``gluLookAt`` view
        matrices (see :attr:`is_view_path`). Default all False.
    closed : bool
        A closed loop: the curve returns to the first key with the same
        smoothness as at every other key (natural: periodic spline, C2 at the
        seam; cardinal: neighbours wrap round, every key interpolated, C1;
        geodesic: the closing segment from the last key to the first). Needs
        3 keys (:data:`MIN_KEYS_CLOSED`); ``bezier`` cannot be closed.
    period : float, optional
        For a closed loop whose keys have times: the time at which it is back
        at the first key, positive and after the last key time (required
        then). Without key times the loop closes at t = 1 and ``period`` must
        not be given.

    Raises
    ------
    TypeError
        A setting of the wrong type (``tension="x"``, ``interpolate_inverse=1``,
        ``closed=1``, ``period="2"``).
    GlinterpError
        A bad value, naming the argument: unknown method, a W that is not
        symmetric positive definite (or not the identity for
        ``min_acceleration``), non-rigid keys, bad key times, ``period``
        without ``closed=True``, ``period`` missing or not after the last key
        time, ``closed`` with ``bezier``.

    Warns
    -----
    ProjectionWarning
        Once per build, when a projected curve (natural, cardinal, bezier)
        passes through or near the singular set of the projection, naming the
        keys and the interval of t (see :attr:`singular_intervals`).

    Notes
    -----
    Keys sit at uniform knots ``t_k = k / (K - 1)`` so that ``t`` runs over
    [0, 1], unless key times are given; then ``t`` runs over [first, last]
    time. For ``cardinal`` the curve's keys 1 .. K-2 sit at [0, 1] (or their
    times) and ``t`` runs over that range.

    Closed loops: the K keys sit at ``t_k = k / K`` and the loop is back at
    key 0 at t = 1; with key times, ``t`` runs over [first time, ``period``].
    A ``t`` outside that range wraps round: ``interp(t + L) == interp(t)``
    with ``L = period - times[0]`` (1 without times). Open curves reject a
    ``t`` outside their range. ``sample(n)`` spans the closed range, so its
    first and last poses are equal and a polyline through ``positions(n)``
    closes; for seamless playback step ``t`` by ``L / n`` and let it wrap.

    One key: every method gives the constant curve at that key (a static
    object or camera), with all derivatives zero. Its domain is (0, 1)
    without a time and (time, time) with one (closed: (time, ``period``)).

    Every call copies what it is given, and adding a key or changing a
    setting rebuilds the curve on the next evaluation, never returning stale
    results.

    Derivatives (``interp(t, order=1)``, ``sample(n, order=2)``) are analytic
    for every method: for the projected methods, the derivative of the polar
    factor (:mod:`glinterp.polar_derivatives`). At a key time they are those
    of the segment that starts there, at the last time those of the last
    segment; only ``geodesic`` (velocity) and ``cardinal`` (acceleration),
    which are not C2, differ from the left there.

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
    >>> interp
    <Interpolator natural: 4 keys without times, tension 0.0, interpolate_inverse False>
    >>> interp.getGLInterpolation(11).shape
    (11, 16)
    """

    def __init__(self, method: str = "natural", *, W: ArrayLike | None = None,
                 tension: float = 0.0, interpolate_inverse: bool = False,
                 keys: ArrayLike | None = None, times: ArrayLike | None = None,
                 from_look_at: Sequence[bool] | None = None, closed: bool = False,
                 period: float | None = None):
        self.method = method
        self.W = W
        self.tension = tension
        self.interpolate_inverse = interpolate_inverse
        self.closed = closed
        self.period = period
        self._active = np.eye(4)
        self._keys = []
        self._times = []          # one float or None per key
        self._from_look_at = []   # True for keys added by IgluLookAt
        self._curve = None
        if keys is not None:
            self._add_many(keys, times, from_look_at)
        elif times is not None or from_look_at is not None:
            raise GlinterpError(f"{'times' if times is not None else 'from_look_at'} was given without keys")
        self._check_loop_settings()

    # ------------------------------------------------------------------
    # Settings: validated on assignment; changing one rebuilds the curve.

    @property
    def method(self) -> str:
        """The interpolation method, one of :data:`METHODS`.

        >>> Interpolator("bezier").method
        'bezier'
        """
        return self._method

    @method.setter
    def method(self, value):
        if not isinstance(value, str):
            raise TypeError(f"method must be a string, one of {', '.join(map(repr, METHODS))}, "
                            f"got {type(value).__name__} {value!r}")
        if value not in METHODS:
            raise GlinterpError(f"method must be one of {', '.join(map(repr, METHODS))}, got {value!r}")
        if value == "min_acceleration" and hasattr(self, "_W"):
            _check_metric_for(value, self._W)
        # A str subclass (numpy's str_ from an array of names) is stored as the plain
        # name, so that messages and files say 'natural', not np.str_('natural').
        self._method = str(value)
        self._curve = None

    @property
    def W(self) -> np.ndarray:
        """The projection metric (a copy), shape (3, 3).

        >>> Interpolator().W.tolist()[0]
        [1.0, 0.0, 0.0]
        """
        return self._W.copy()

    @W.setter
    def W(self, value):
        metric = as_metric(value, "W")
        _check_metric_for(self._method, metric)
        self._W = metric
        self._curve = None

    @property
    def tension(self) -> float:
        """The cardinal-spline tension.

        >>> Interpolator("cardinal", tension=0.5).tension
        0.5
        """
        return self._tension

    @tension.setter
    def tension(self, value):
        self._tension = as_scalar(value, "tension")
        self._curve = None

    @property
    def interpolate_inverse(self) -> bool:
        """Whether the inverses of the keys are interpolated (camera poses).

        >>> Interpolator(interpolate_inverse=True).interpolate_inverse
        True
        """
        return self._interpolate_inverse

    @interpolate_inverse.setter
    def interpolate_inverse(self, value):
        self._interpolate_inverse = as_flag(value, "interpolate_inverse")
        self._curve = None

    @property
    def closed(self) -> bool:
        """Whether the curve is a closed loop (see the class notes).

        >>> Interpolator(closed=True).closed
        True
        """
        return self._closed

    @closed.setter
    def closed(self, value):
        self._closed = as_flag(value, "closed")
        self._curve = None

    @property
    def period(self) -> float | None:
        """The time a closed loop with key times is back at the first key, or None.

        >>> Interpolator(closed=True, period=4.0).period
        4.0
        """
        return self._period

    @period.setter
    def period(self, value):
        # Any finite time: key times may be negative, and it is checked against them
        # (_check_loop_settings) once the keys are known.
        self._period = None if value is None else as_scalar(value, "period")
        self._curve = None

    def save(self, path: "str | os.PathLike") -> "pathlib.Path":
        """Write the keys and settings to the keyframe file ``path`` (JSON).

        See :mod:`glinterp.keyframes` for the schema; :meth:`load` reads it
        back exactly.

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        pathlib.Path
            The file written (atomically: a failure leaves no partial file).

        Raises
        ------
        TypeError
            ``path`` not a str or path.
        GlinterpError
            The folder does not exist or cannot be written.

        Examples
        --------
        >>> import pathlib, tempfile
        >>> from glinterp import paper_interpolator
        >>> path = paper_interpolator().save(pathlib.Path(tempfile.mkdtemp()) / "paper.json")
        >>> Interpolator.load(path)
        <Interpolator natural: 4 keys without times, tension 0.0, interpolate_inverse False>
        """
        from . import keyframes     # keyframes imports this module
        return keyframes.save(self, path)

    @classmethod
    def load(cls, path: "str | os.PathLike") -> "Interpolator":
        """A new Interpolator from the keyframe file ``path`` (see :meth:`save`).

        Parameters
        ----------
        path : str or os.PathLike

        Returns
        -------
        Interpolator

        Raises
        ------
        TypeError
            ``path`` not a str or path.
        GlinterpError
            The file cannot be read or is not a valid keyframe file (naming
            the field and the key index).

        Examples
        --------
        >>> import pathlib, tempfile
        >>> import numpy as np
        >>> from glinterp import rotation
        >>> loop = Interpolator("natural", closed=True, period=3.0, times=[0.0, 1.0, 2.0],
        ...                     keys=[rotation(a, 0, 0, 1) for a in (0, 120, 240)])
        >>> loaded = Interpolator.load(loop.save(pathlib.Path(tempfile.mkdtemp()) / "loop.json"))
        >>> loaded.closed, loaded.period
        (True, 3.0)
        """
        from . import keyframes
        return keyframes.load(path)

    def copy(self, **changes) -> "Interpolator":
        """A new Interpolator with the same keys and settings, ``changes`` applied.

        Parameters
        ----------
        **changes
            New values for ``method``, ``W``, ``tension``, ``interpolate_inverse``,
            ``closed``, ``period``.

        Returns
        -------
        Interpolator
            Independent of this one (keys and active matrix copied).

        Raises
        ------
        TypeError
            An unknown setting name, or a setting of the wrong type.
        GlinterpError
            A bad setting value.

        Examples
        --------
        >>> from glinterp import paper_interpolator
        >>> paper_interpolator().copy(method="cardinal", tension=0.5)
        <Interpolator cardinal: 4 keys without times, tension 0.5, interpolate_inverse False>
        """
        settings = dict(method=self.method, W=self._W, tension=self.tension,
                        interpolate_inverse=self.interpolate_inverse, closed=self.closed,
                        period=self.period)
        unknown = set(changes) - set(settings)
        if unknown:
            raise TypeError(f"copy() got unknown setting(s) {sorted(unknown)}; "
                            f"settings are {sorted(settings)}")
        settings.update(changes)
        method = settings.pop("method")
        clone = Interpolator(method, **settings)
        clone._active = self._active.copy()
        clone._keys = [k.copy() for k in self._keys]
        clone._times = list(self._times)
        clone._from_look_at = list(self._from_look_at)
        clone._check_loop_settings()
        return clone

    # ------------------------------------------------------------------
    # The paper's OpenGL-style calls.

    def ILoadIdentity(self) -> None:
        """Reset the active matrix to the identity (like ``glLoadIdentity``).

        Returns
        -------
        None

        Raises
        ------
        TypeError
            If called with arguments (Python's error).

        Examples
        --------
        >>> interp = Interpolator()
        >>> interp.IglTranslated(1, 2, 3)
        >>> interp.ILoadIdentity()
        >>> interp.active.tolist()[0]
        [1.0, 0.0, 0.0, 0.0]
        """
        self._active = np.eye(4)

    def IglTranslated(self, *args: float) -> None:
        """``IglTranslated(x, y, z)``: C <- C . T(x, y, z), exactly as ``glTranslated``.

        Parameters
        ----------
        *args : float
            ``x, y, z``.

        Returns
        -------
        None

        Raises
        ------
        TypeError
            Not three real numbers.
        GlinterpError
            A non-finite number, or a product that overflows float64 (the
            active matrix then stays as it was).

        Examples
        --------
        >>> interp = Interpolator()
        >>> interp.IglTranslated(1, 2, 3)
        >>> interp.active[:3, 3].tolist()
        [1.0, 2.0, 3.0]
        """
        x, y, z = _gl_numbers("IglTranslated(x, y, z)", args, ("x", "y", "z"))
        self._set_active(lambda: self._active @ translation(x, y, z), "IglTranslated(x, y, z)")

    def IglRotated(self, *args: float) -> None:
        """``IglRotated(angle, x, y, z)``: C <- C . R, exactly as ``glRotated``.

        Parameters
        ----------
        *args : float
            ``angle`` in degrees, then the axis ``x, y, z`` (normalized; a zero
            axis is an error).

        Returns
        -------
        None

        Raises
        ------
        TypeError
            Not four real numbers.
        GlinterpError
            A non-finite number, a zero axis, or a product that overflows
            float64 (the active matrix then stays as it was).

        Examples
        --------
        >>> interp = Interpolator()
        >>> interp.IglRotated(90, 0, 0, 1)
        >>> interp.active[:2, :2].round(12).tolist()
        [[0.0, -1.0], [1.0, 0.0]]
        """
        angle, x, y, z = _gl_numbers("IglRotated(angle, x, y, z)", args, ("angle", "x", "y", "z"))
        self._set_active(lambda: self._active @ rotation(angle, x, y, z), "IglRotated(angle, x, y, z)")

    def IPushMatrix(self, time: float | None = None) -> None:
        """Append the active matrix as a keyframe (unlike ``glPushMatrix``).

        Parameters
        ----------
        time : float, optional
            The key's time; give every key a time or none, strictly increasing.

        Returns
        -------
        None

        Raises
        ------
        TypeError
            A ``time`` that is not a real number.
        GlinterpError
            A bad ``time`` (non-finite, not increasing, too close or too far).

        Examples
        --------
        >>> interp = Interpolator()
        >>> interp.IPushMatrix(time=0.5)
        >>> interp.key_times.tolist()
        [0.5]
        """
        self._append(self._active.copy(), time, from_look_at=False)

    def IgluLookAt(self, *args: float, time: float | None = None) -> np.ndarray | None:
        """Append a ``gluLookAt`` view matrix as a key, or evaluate the curve.

        ``IgluLookAt(eyeX, eyeY, eyeZ, centerX, centerY, centerZ, upX, upY, upZ)``
        appends the matrix GLU's ``gluLookAt`` builds (``time`` optional) and
        leaves the active matrix alone. ``IgluLookAt(t)``, with one number,
        returns the interpolated 4x4 at parameter ``t``: the matrix to apply
        where the original program called ``gluLookAt``.

        Parameters
        ----------
        *args : float
            Nine numbers (a key) or one (``t``).
        time : float, optional
            The new key's time (only with nine numbers).

        Returns
        -------
        ndarray, shape (4, 4), or None
            The interpolated matrix at ``t``; None when a key was added.

        Raises
        ------
        TypeError
            A wrong number of arguments or a non-number.
        GlinterpError
            Bad values (non-finite, eye at center, up along the view), or ``t``
            outside :attr:`domain`.

        Examples
        --------
        >>> interp = Interpolator()
        >>> interp.IgluLookAt(0, 0, 5, 0, 0, 0, 0, 1, 0)
        >>> interp.IgluLookAt(5, 0, 0, 0, 0, 0, 0, 1, 0)
        >>> interp.is_view_path, float(interp.IgluLookAt(0.0)[2, 3])
        (True, -5.0)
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
        return None

    def inputdata(self, M: ArrayLike, *, time: float | None = None, project: bool = False) -> None:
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

        Returns
        -------
        None

        Raises
        ------
        TypeError
            ``M`` not numeric, ``time`` not a number, ``project`` not a bool.
        GlinterpError
            ``M`` not finite, not 4x4 or not rigid; a bad ``time``.

        Examples
        --------
        >>> import numpy as np
        >>> interp = Interpolator()
        >>> interp.inputdata(np.eye(4), time=0.0)
        >>> interp.inputdata(np.diag([1.0, 1.0, 1.001, 1.0]), time=1.0, project=True)
        >>> interp.keys[1, 2, 2]
        np.float64(1.0)
        """
        project = as_flag(project, "project")
        self._append(_rigid_key(M, "M", project), time, from_look_at=False)

    def getGLInterpolation(self, n: int, *, dtype: DTypeLike = np.float64, workers: int = 1) -> np.ndarray:
        """``n`` samples in OpenGL's column-major order.

        Parameters
        ----------
        n : int
            Number of samples, at ``t = linspace(t_start, t_end, n)``.
        dtype : {numpy.float64, numpy.float32}
            float32 for GPU upload (rounded once from the float64 result).
        workers : int
            Threads evaluating the samples (-1: all cores); the result is the
            same whatever the number.

        Returns
        -------
        ndarray, shape (n, 16)
            Row k is sample k, ``M.T.ravel()``, ready for
            ``glLoadMatrixd``/``glMultMatrixd`` or a moderngl uniform.

        Raises
        ------
        TypeError
            ``n`` or ``workers`` not an integer, ``dtype`` not a dtype.
        GlinterpError
            ``n < 1``, ``workers`` 0 or below -1, another dtype than
            float32/float64, too few keys, or a curve that overflows float64.

        Examples
        --------
        >>> import numpy as np
        >>> from glinterp import paper_interpolator
        >>> paper_interpolator().getGLInterpolation(3, dtype=np.float32)[0, 12:].tolist()
        [4.0, 0.0, 5.5, 1.0]
        """
        n = _sample_count(n)
        dtype = as_gl_dtype(dtype)
        workers = as_workers(workers)
        curve = self._build()
        # np.empty, not np.zeros: a large np.zeros is fresh pages from the OS, whose first
        # touch costs as much as writing the poses; np.empty reuses the allocator's pages.
        out = np.empty((n, 16), dtype=dtype)
        write_parallel(curve, np.linspace(*curve.domain, n), out, workers, gl=True)
        return out

    # ------------------------------------------------------------------
    # Pythonic interface.

    @property
    def keys(self) -> np.ndarray:
        """A copy of the keyframes, shape (K, 4, 4).

        >>> Interpolator(keys=[np.eye(4)]).keys.shape
        (1, 4, 4)
        """
        return np.array(self._keys).reshape(-1, 4, 4)

    @property
    def times(self) -> np.ndarray:
        """The knot of every key, shape (K,): given times, or the uniform default.

        >>> from glinterp import paper_interpolator
        >>> paper_interpolator().times.round(3).tolist()
        [0.0, 0.333, 0.667, 1.0]
        """
        return self._knots(len(self._keys))

    @property
    def key_times(self) -> np.ndarray | None:
        """The times given with the keys, shape (K,), or None if they have none.

        >>> Interpolator(keys=np.stack([np.eye(4)] * 2), times=[1.0, 3.0]).key_times.tolist()
        [1.0, 3.0]
        >>> Interpolator().key_times is None
        True
        """
        if not self._keys or self._times[0] is None:
            return None
        return np.array(self._times, dtype=np.float64)

    @property
    def from_look_at(self) -> tuple[bool, ...]:
        """Which keys came from ``IgluLookAt`` (view matrices), one bool per key.

        >>> Interpolator(keys=np.stack([np.eye(4)] * 2), from_look_at=[True, False]).from_look_at
        (True, False)
        """
        return tuple(self._from_look_at)

    @property
    def domain(self) -> tuple[float, float]:
        """``(t_start, t_end)``, the range of ``t`` the curve covers.

        >>> from glinterp import paper_interpolator
        >>> paper_interpolator().domain
        (0.0, 1.0)
        """
        return self._build().domain

    @property
    def active(self) -> np.ndarray:
        """A copy of the active matrix the GL-style calls build, shape (4, 4).

        >>> Interpolator().active.shape
        (4, 4)
        """
        return self._active.copy()

    @property
    def is_view_path(self) -> bool:
        """True when every key came from ``IgluLookAt``: a camera path.

        >>> Interpolator(keys=[np.eye(4)]).is_view_path
        False
        """
        return bool(self._from_look_at) and all(self._from_look_at)

    def __len__(self) -> int:
        """The number of keys.

        >>> from glinterp import paper_interpolator
        >>> len(paper_interpolator())
        4
        """
        return len(self._keys)

    def __call__(self, t: ArrayLike, order: int = 0, frame: str = "world", *, workers: int = 1) -> np.ndarray:
        """The interpolated transform at ``t``, or its velocity or acceleration.

        Parameters
        ----------
        t : float or array_like
            Inside :attr:`domain`, sorted or not.
        order : {0, 1, 2}
            0: the poses. 1: ``[omega, v]``, the angular velocity and
            ``v = dp/dt``, the velocity of the translation column in world
            coordinates. 2: ``[d omega/dt, d2p/dt2]``.
        frame : {"world", "body"}
            The frame of ``omega``: ``"world"`` gives ``vee(R' R^T)``,
            ``"body"`` gives ``vee(R^T R')`` (the paper's left-invariant
            field (9)). The linear part is the same in both; the angular
            accelerations of the two frames have equal norms.
        workers : int
            Threads evaluating the poses or their derivatives (-1: all cores);
            the result is the same, bit for bit, whatever the number.

        Returns
        -------
        ndarray
            Order 0: shape (4, 4) for a scalar, (..., 4, 4) for an array (...).
            Orders 1 and 2: shape (6,) or (..., 6). Analytic; at a key time,
            the derivative of the segment that starts there (of the last
            segment at the last time).

        Raises
        ------
        TypeError
            ``t`` not numeric, ``order`` not an int, ``frame`` not a str,
            ``workers`` not an integer.
        GlinterpError
            ``t`` non-finite or outside :attr:`domain`; too few keys; ``order``
            not 0, 1 or 2; ``frame`` not "world" or "body"; a derivative at
            a point of the projection's singular set (where it has none);
            ``workers`` 0 or below -1.

        Examples
        --------
        >>> from glinterp import paper_interpolator
        >>> paper_interpolator()(0.0)[:3, 3].tolist()
        [4.0, 0.0, 5.5]
        >>> omega = paper_interpolator("min_acceleration")(0.5, order=1)[:3]
        >>> (omega / (2 * np.pi)).round(6).tolist()     # a constant-rate turn about x
        [1.0, 0.0, 0.0]
        """
        order = _derivative_order(order)
        frame = _frame(frame)
        workers = as_workers(workers)
        curve = self._build()
        t_array = as_float_array(t, "t")
        t_flat = (_wrap_into if self._closed else _check_in_domain)(t_array.reshape(-1), curve.domain)
        if order == 0:
            out = np.empty((t_flat.size, 4, 4))
            write_parallel(curve, np.ascontiguousarray(t_flat, dtype=np.float64), out, workers)
            return out.reshape(t_array.shape + (4, 4))
        return _curve_rates(curve, t_flat, order, frame, workers).reshape(t_array.shape + (6,))

    def sample(self, n: int, *, order: int = 0, frame: str = "world", workers: int = 1) -> np.ndarray:
        """``n`` transforms (or their derivatives) at ``t = linspace(t_start, t_end, n)``.

        Parameters
        ----------
        n : int
            At least 1.
        order : {0, 1, 2}
            As for :meth:`__call__`: poses, ``[omega, v]`` or
            ``[d omega/dt, d2p/dt2]``.
        frame : {"world", "body"}
            As for :meth:`__call__`.
        workers : int
            Threads evaluating the poses or their derivatives (-1: all cores);
            the result is the same, bit for bit, whatever the number.

        Returns
        -------
        ndarray, shape (n, 4, 4) for order 0, (n, 6) for orders 1 and 2

        Raises
        ------
        TypeError
            ``n``, ``order`` or ``workers`` not an integer, ``frame`` not a str.
        GlinterpError
            ``n < 1``, too few keys, a curve that overflows float64, a bad
            ``order`` or ``frame``, ``workers`` 0 or below -1.

        Examples
        --------
        >>> from glinterp import paper_interpolator
        >>> paper_interpolator().sample(11).shape
        (11, 4, 4)
        >>> paper_interpolator().sample(11, order=2, frame="body").shape
        (11, 6)
        """
        n = _sample_count(n)
        order = _derivative_order(order)
        frame = _frame(frame)
        workers = as_workers(workers)
        curve = self._build()
        if order:
            return _curve_rates(curve, np.linspace(*curve.domain, n), order, frame, workers)
        out = np.empty((n, 4, 4))           # not np.zeros: see getGLInterpolation
        write_parallel(curve, np.linspace(*curve.domain, n), out, workers)
        return out

    def positions(self, n: int) -> np.ndarray:
        """The translation column of ``n`` samples: the path polyline.

        Parameters
        ----------
        n : int
            At least 1.

        Returns
        -------
        ndarray, shape (n, 3)
            A compact array (no (n, 4, 4) kept alive).

        Raises
        ------
        TypeError
            ``n`` not an integer.
        GlinterpError
            As for :meth:`sample`.

        Examples
        --------
        >>> from glinterp import paper_interpolator
        >>> paper_interpolator().positions(2).round(12) + 0.0
        array([[4. , 0. , 5.5],
               [0. , 4. , 5.5]])
        """
        return self._translations(n, inverse=False)

    def eye_positions(self, n: int) -> np.ndarray:
        """Where the camera is, for view-matrix keys: ``-R^T p`` of ``n`` samples.

        Parameters
        ----------
        n : int
            At least 1.

        Returns
        -------
        ndarray, shape (n, 3)
            The translation of each sample's inverse, computed from ``R`` and
            ``p`` in the sampling pass (no inverse matrices are built).

        Raises
        ------
        TypeError
            ``n`` not an integer.
        GlinterpError
            As for :meth:`sample`.

        Examples
        --------
        >>> interp = Interpolator()
        >>> interp.IgluLookAt(0, 0, 5, 0, 0, 0, 0, 1, 0)
        >>> interp.IgluLookAt(0, 0, 9, 0, 0, 0, 0, 1, 0)
        >>> interp.eye_positions(3).round(12) + 0.0
        array([[0., 0., 5.],
               [0., 0., 7.],
               [0., 0., 9.]])
        """
        return self._translations(n, inverse=True)

    def cost(self, kind: str = "acceleration") -> Cost:
        """The paper's cost functional of the curve, split into rotation and translation.

        Parameters
        ----------
        kind : {"acceleration", "distance", "jerk"}
            ``"acceleration"`` (paper (14)): ``int |d omega/dt|^2 dt`` and
            ``int |d2p/dt2|^2 dt``. ``"distance"`` (paper (13)): ``int |omega|
            dt`` and ``int |dp/dt| dt``. ``"jerk"``: ``int |d2 omega/dt2|^2 dt``
            (body frame) and ``int |d3p/dt3|^2 dt``.

        Returns
        -------
        Cost
            ``Cost(rotation, translation)`` with ``.total``, over :attr:`domain`.
            Rotations use the bi-invariant metric (``|omega|``, W = I), whatever
            W the projection uses. Adaptive Gauss-Legendre quadrature of the
            analytic derivatives per segment, refined where a segment comes
            near the singular set (:func:`glinterp.motion.cost`; ~1e-9
            relative). For ``min_acceleration`` it is exact for the
            represented curve, over its pieces.

        Raises
        ------
        TypeError
            ``kind`` not a str.
        GlinterpError
            An unknown ``kind``; fewer keys than the method needs (at least
            2; a single key is a constant curve, whose cost is 0).
        CostConvergenceError
            A curve through the singular set, where the integral diverges
            (its ``t`` says where, in the key times).

        Notes
        -----
        A method that is not C2 is integrated inside its segments: the
        cardinal spline's acceleration jumps at the keys (harmless), and the
        geodesic's velocity jumps there, so its true acceleration cost is
        infinite; this returns the sum over the segments (zero for the
        geodesic, whose segments turn at constant rates).

        Examples
        --------
        >>> from glinterp import paper_interpolator
        >>> round(paper_interpolator("natural").cost().rotation)
        1555
        >>> paper_interpolator("min_acceleration").cost().rotation < 1e-6
        True
        """
        if not isinstance(kind, str):
            raise TypeError(f"kind must be a str, one of {', '.join(map(repr, COST_KINDS))}, "
                            f"got {type(kind).__name__} {kind!r}")
        if kind not in COST_KINDS:
            raise GlinterpError(f"kind must be one of {', '.join(map(repr, COST_KINDS))}, got {kind!r}")
        if len(self._keys) == 1:
            return Cost(0.0, 0.0)          # a constant curve, every method: no rate is ever non-zero
        needed = max(2, MIN_KEYS[self.method])
        if len(self._keys) < needed:
            raise GlinterpError(f"cost() of method {self.method!r} needs at least {needed} keys, "
                                f"got {len(self._keys)}: add keys first")
        curve = self._build()
        # Integrate in the unit time u = (t - t_0) / span, so that squares of the
        # derivatives neither underflow nor overflow for key times of any scale,
        # then scale back: int |x^(k)|^p dt = span^(1 - k p) int |d^k x / du^k|^p du.
        start, span = curve.breaks[0], curve.breaks[-1] - curve.breaks[0]
        order, power = COST_KINDS[kind], (1 if kind == "distance" else 2)
        # Translations beyond 2^64 are integrated scaled down by a power of two (exact;
        # the translation cost scales back by its power), so that the squares inside
        # the integrand do not overflow where the cost itself does not.
        biggest = float(np.abs(self.keys[:, :3, 3]).max())
        beyond = max(0, int(np.frexp(biggest)[1]) - 64)
        shrink = np.ldexp(1.0, -beyond)

        def unit_derivatives(u, k):
            jet = curve.derivatives(np.clip(start + span * u, *curve.domain), k)
            jet = [M * span ** j if j else M for j, M in enumerate(jet)]
            if beyond:            # the pose itself is the curve's array: scale a copy
                jet[0] = jet[0].copy()
                for M in jet:
                    M[:, :3, 3] *= shrink
            return jet
        # The curve is evaluated at start + span u: the rounding of that time, in units of u.
        resolution = float(np.spacing(max(abs(curve.breaks[0]), abs(curve.breaks[-1])))) / span
        # An overflow on the way is the clear error below, not numpy's warning.
        with np.errstate(over="ignore", invalid="ignore"):
            # Pieces a few ulps long at large times (a min_acceleration curve's inner
            # nodes) can round onto one point in the unit time; they hold no integral.
            unit_breaks = np.unique((curve.breaks - start) / span)
            try:
                unit = motion_cost(unit_derivatives, unit_breaks, kind=kind, resolution=resolution)
            except CostConvergenceError as error:
                raise self._cost_divergence(kind, start + span * error.t) from None
            # numpy's power, not Python's: an overflow is inf (the error below), not OverflowError;
            # and a zero cost stays zero however far the key times scale it.
            scale = np.float64(span) ** (1 - order * power)
            result = Cost(float(unit.rotation * scale) if unit.rotation else 0.0,
                          float(np.ldexp(unit.translation * scale, power * beyond)) if unit.translation else 0.0)
        if not np.isfinite(result.total):
            raise GlinterpError(f"the {kind} cost overflows float64 (key times spanning {span:g}, "
                                f"translations up to {biggest:.3g})")
        return result

    def _cost_divergence(self, kind, t):
        """The error of a cost integral that does not converge near ``t`` (the user's time)."""
        where = (" (a projected curve passing through or near the projection's singular set: see "
                 "interp.singular_intervals)" if self.method in PROJECTED_METHODS else "")
        return CostConvergenceError(f"the {kind} cost integral does not converge: the motion's derivatives "
                                    f"are unbounded near t = {float(t):.12g}{where}; add a key there or use "
                                    "another method", t=float(t))

    @property
    def singular_intervals(self) -> tuple:
        """Where the projected curve passes through or near the projection's singular set.

        A parameter ``t`` is near when ``(sigma_2 + sign(det) sigma_3) /
        sigma_1`` of the ambient rotation block times W is at most
        :data:`~glinterp.singular_set.SINGULAR_RATIO` (0.1), certified by a
        Lipschitz bisection on the segment's polynomial
        (:mod:`glinterp.singular_set`). The projected rotation turns very fast
        there, or jumps where the ratio reaches 0. Empty for ``geodesic`` and
        ``min_acceleration``, which do not project.

        Returns
        -------
        tuple of SingularInterval
            ``(start, stop, key_before, key_after, min_ratio)`` each, sorted.

        Examples
        --------
        >>> from glinterp import paper_interpolator
        >>> paper_interpolator("natural").singular_intervals
        ()
        """
        self._build()
        return self._singular

    # snake_case aliases of the paper's names, for Python users (one each).
    load_identity = ILoadIdentity
    translate = IglTranslated
    rotate = IglRotated
    push_matrix = IPushMatrix
    input_data = inputdata
    get_gl_interpolation = getGLInterpolation

    def look_at(self, eye: ArrayLike, center: ArrayLike, up: ArrayLike, *,
                time: float | None = None) -> None:
        """Append ``gluLookAt(*eye, *center, *up)``'s view matrix as a key
        (the snake_case form of :meth:`IgluLookAt`, adding a key).

        Parameters
        ----------
        eye, center, up : array_like, shape (3,)
        time : float, optional

        Returns
        -------
        None

        Raises
        ------
        TypeError
            Non-numeric points or time.
        GlinterpError
            Bad points (non-finite, wrong shape, eye at center).

        Examples
        --------
        >>> interp = Interpolator()
        >>> interp.look_at((0, 0, 5), (0, 0, 0), (0, 1, 0))
        >>> interp.from_look_at
        (True,)
        """
        self.IgluLookAt(*as_point3(eye, "eye").tolist(), *as_point3(center, "center").tolist(),
                        *as_point3(up, "up").tolist(), time=time)

    def __repr__(self) -> str:
        """``<Interpolator METHOD: K keys with/without times, settings>``.

        >>> Interpolator("geodesic", W=np.diag([1.0, 2.0, 3.0]))
        <Interpolator geodesic: 0 keys without times, W [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 3.0]], tension 0.0, interpolate_inverse False>
        """
        has_times = bool(self._keys) and self._times[0] is not None
        parts = [f"{len(self._keys)} key{'s' * (len(self._keys) != 1)} "
                 f"{'with' if has_times else 'without'} times"]
        if not np.array_equal(self._W, np.eye(3)):
            parts.append(f"W {self._W.tolist()}")
        parts.append(f"tension {self.tension!r}")
        parts.append(f"interpolate_inverse {self.interpolate_inverse}")
        if self._closed:
            parts.append("closed" if self._period is None else f"closed, period {self._period!r}")
        return f"<Interpolator {self.method}: {', '.join(parts)}>"

    # ------------------------------------------------------------------
    # Internals.

    def _set_active(self, product_of, call):
        with np.errstate(over="ignore", invalid="ignore"):
            product = product_of()
        if not np.isfinite(product).all():
            raise GlinterpError(f"{call}: the active matrix would overflow float64 (largest entry "
                                f"now {np.abs(self._active).max():g}); it is left as it was")
        self._active = product

    def _translations(self, n, inverse):
        """Translations of ``n`` samples (of their inverses), written chunk by chunk."""
        n = _sample_count(n)
        curve = self._build()
        t = np.linspace(*curve.domain, n)
        out = np.empty((n, 3))
        buffer = np.zeros((min(n, CHUNK), 4, 4))
        for start in range(0, n, CHUNK):
            stop = min(start + CHUNK, n)
            curve.write(t[start:stop], buffer[:stop - start], inverse=inverse, zeroed=True)
            out[start:stop] = buffer[:stop - start, :3, 3]
        return out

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
            times = as_times(times, "times")
            if times.shape != (len(keys),):
                raise GlinterpError(f"times must have shape ({len(keys)},), one per key, got shape {times.shape}")
        flags = [False] * len(keys)
        if from_look_at is not None:
            if isinstance(from_look_at, (str, bytes)) or not isinstance(from_look_at, (Sequence, np.ndarray)):
                raise TypeError(f"from_look_at must be a sequence of bools, got {type(from_look_at).__name__}")
            flags = [as_flag(flag, f"from_look_at[{k}]") for k, flag in enumerate(from_look_at)]
            if len(flags) != len(keys):
                raise GlinterpError(f"from_look_at must have one flag per key ({len(keys)}), got {len(flags)}")
        # Validate the whole stack at once: per-key checks cost ~15 us each,
        # which dominated building an Interpolator from 10,000 keys.
        _check_rigid(keys, lambda k: f"keys[{k}]")
        self._keys = list(keys.copy())
        self._times = [None] * len(keys) if times is None else times.tolist()
        self._from_look_at = flags

    def _check_time(self, time):
        k = len(self._keys)
        if k == 0:
            return
        if (time is None) != (self._times[-1] is None):
            raise GlinterpError(
                f"time: give every key a time or none; key {k} has "
                f"{'none' if time is None else 'one'} but the earlier keys "
                f"{'do' if time is None else 'do not'}")
        if time is not None:
            as_times(self._times + [time], "time")

    def _knots(self, count):
        if count and self._times[0] is not None:
            return np.array(self._times, dtype=np.float64)
        if self._closed:
            # K keys round a loop that closes at t = 1.
            return np.arange(count) / max(count, 1)
        if self.method == "cardinal" and count > 1:   # (one key is a constant at t = 0)
            # Keys 1 .. K-2 span [0, 1]; keys 0 and K-1 sit one spacing outside.
            spacing = 1.0 / max(count - 3, 1)
            return (np.arange(count) - 1.0) * spacing
        return np.arange(count) / max(count - 1, 1)

    def _build(self):
        if self._curve is None:
            curve = self._make_curve()
            self._singular = _scan_singular(curve, self._knots(len(self._keys)))
            self._curve = curve
            if self._singular:
                warnings.warn(_singular_message(self.method, self._singular), ProjectionWarning,
                              stacklevel=3)
        return self._curve

    def _make_curve(self):
        count = len(self._keys)
        self._check_loop_settings()
        if count == 1:
            return self._constant_curve()
        needed = MIN_KEYS_CLOSED[self.method] if self._closed else MIN_KEYS[self.method]
        if count < needed:
            hint = " (its first and last keys only shape the end tangents)" \
                if self.method == "cardinal" and not self._closed else ""
            kind = "a closed loop" if self._closed else "a motion"
            raise GlinterpError(
                f"method {self.method!r} needs at least {needed} keys{hint} for {kind} (one key gives "
                f"a constant pose), got {count}: add keys "
                "with IPushMatrix(), IgluLookAt(eye..., center..., up...) or inputdata(M)")
        keys = np.array(self._keys)
        times = self._knots(count)
        period = self._loop_end() if self._closed else None
        with np.errstate(over="ignore", invalid="ignore"):
            if self.interpolate_inverse:
                keys = inverse(keys, check=False)
                _check_curve_bound(keys[:, :3, 3], "keys (their inverses' translations)")
            curve = self._curve_of(times, keys, period)
        return _InverseCurve(curve) if self.interpolate_inverse else curve

    def _constant_curve(self):
        """One key: the constant curve at it, for every method (inverse or not)."""
        key = self._keys[0]
        start = 0.0 if self._times[0] is None else self._times[0]
        end = self._loop_end() if self._closed else (start if self._times[0] is not None else 1.0)
        if not self.interpolate_inverse:
            return ConstantCurve(key, (start, end))
        # The curve of the inverted key, whose inverse is the user's key itself.
        return _InverseCurve(ConstantCurve(inverse(key, check=False), (start, end), inverse_pose=key))

    def _loop_end(self):
        """Where a closed loop is back at key 0: ``period`` with key times, else 1
        (checked by :meth:`_check_loop_settings` before every build)."""
        return 1.0 if self._times[0] is None else self._period

    def _check_period(self, times):
        """A closed loop's period against its key times ``times``."""
        last = float(times[-1])
        if not self._period > last:
            raise GlinterpError(f"period must be after the last key time {last!r}, "
                                f"got {self._period!r}: it is the time at which the loop is back at key 0")
        # The loop's return to key 0 is spaced like one more key time.
        smallest = max(MIN_SPACING, MIN_SPACING_RATIO * (self._period - float(times[0])))
        if self._period - last < smallest:
            raise GlinterpError(f"period must be at least {smallest:.3g} after the last key time {last!r}, as "
                                f"key times are spaced (it is when the loop is back at key 0), got "
                                f"{self._period!r}, {self._period - last:.3g} after it")
        as_times(np.append(times, self._period), "period")

    def _check_loop_settings(self):
        """The consistency of closed, period, method and key times (each valid alone)."""
        if self._period is not None and not self._closed:
            raise GlinterpError(f"period={self._period!r} was given but closed is False: period is the "
                                "time at which a closed loop returns to its first key; pass closed=True "
                                "(or period=None)")
        if not self._closed:
            return
        if self.method not in MIN_KEYS_CLOSED:
            raise GlinterpError(f"closed: method {self.method!r} cannot be closed (one Bernstein curve "
                                f"is not periodic); closed loops take {', '.join(map(repr, MIN_KEYS_CLOSED))}")
        if not self._keys:
            return
        if self._times[0] is None and self._period is not None:
            raise GlinterpError(f"period={self._period!r} was given but the keys have no times: without key "
                                "times a closed loop's K keys sit at t = k/K and it closes at t = 1; give "
                                "every key a time, or pass period=None")
        if self._times[0] is not None and self._period is None:
            raise GlinterpError("period is missing: a closed loop whose keys have times needs period=, "
                                f"the time after the last key ({self._times[-1]!r}) at which it is back "
                                "at the first key")
        if self._times[0] is not None:
            self._check_period(np.array(self._times))        # now, not at the first evaluation

    def _curve_of(self, times, keys, period=None):
        """The method's SE(3) curve of ``keys`` (closed at ``period`` if given);
        a clear error if it would overflow."""
        steps_of = np.concatenate([keys, keys[:1]]) if period is not None else keys
        _check_curve_bound(np.diff(steps_of[:, :3, 3], axis=0), "keys (the steps between their translations)")
        if self.method == "min_acceleration":
            return _UnitTimeCurve(MinAccelerationCurve, times, keys, period=period)
        if self.method == "geodesic":
            curve = GeodesicCurve(times, keys, period=period)
            _check_curve_bound(curve.coefficient_bound(), "keys")
            return curve
        values = keys[:, :3, :].reshape(len(keys), 12)
        rotation_values = values[:, list(ROTATION_ENTRIES)]
        if self.method != "bezier":
            # The splines' slopes, in the units of the key times: scipy refuses
            # non-finite ones with its own error, so refuse them first.
            knots = times if period is None else np.append(times, period)
            slopes = np.diff(np.concatenate([values, values[:1]]) if period is not None else values, axis=0) \
                / np.diff(knots)[:, None]
            _check_curve_bound(slopes, "keys and times (the steps between keys over their spacing)",
                               "scale the keys down or space the key times further apart")
        if self.method == "natural":
            ambient = NaturalCurve(times, values, period=period)
            breaks = times if period is None else np.append(times, period)
        elif self.method == "cardinal":
            # The Hermite coefficients are about (1 - tension) * slope * spacing:
            # refuse what would overflow before scipy sees a non-finite slope.
            t_, v_ = (times, values) if period is None else cyclic_neighbours(times, values, period)
            steps = np.abs(v_[2:] - v_[:-2]).max() * (np.diff(t_).max() / (t_[2:] - t_[:-2]).min())
            _check_curve_bound(steps, "keys")
            _check_curve_bound(abs(1.0 - self.tension) * steps, f"tension {self.tension!r}",
                               "choose a tension of smaller magnitude")
            ambient = CardinalCurve(times, values, self.tension, period=period)
            if not _within_bound(ambient.coefficient_bound()) and \
                    _within_bound(CardinalCurve(times, values, 0.0, period=period).coefficient_bound()):
                _check_curve_bound(ambient.coefficient_bound(), f"tension {self.tension!r}",
                                   "choose a tension of smaller magnitude")
            breaks = times[1:-1] if period is None else np.append(times, period)
        else:
            ambient = BezierCurve(times, values)
            breaks = times[[0, -1]]
        bound = ambient.coefficient_bound()
        _check_curve_bound(bound, "keys")
        _check_curve_bound(bound.max() * np.abs(self._W).max(), "W", "scale W or the keys down")
        if self.method == "bezier":
            lipschitz = bezier_lipschitz(rotation_values, times[0], times[-1])
        else:
            lipschitz = _cubic_lipschitz(ambient, breaks)
        return _ProjectedCurve(ambient, self._W, breaks, lipschitz)


class _ProjectedCurve(SE3Curve):
    """An ambient curve on the 12 entries of the 3x4 block, projected onto SE(3).

    Evaluation goes through the ambient curve's fused fast path
    (``pose_writer``: per-segment BLAS evaluation, Newton polar projection
    in place, SVD for the matrices it does not accept), equal to
    ``project_se3(ambient(t), W)`` to ~1e-12.
    """

    def __init__(self, ambient, W, breaks, lipschitz):
        self.domain = ambient.domain
        self._poses = ambient.pose_writer(W)
        self._ambient = ambient
        self._W = W
        self.breaks = breaks              # where the curve's polynomial pieces meet
        self._lipschitz = lipschitz       # bound on |A'(t)|_F of the rotation block per piece
        self._warned = False              # the build warned: the samples' rank warning is redundant

    def write(self, t, out, *, gl=False, inverse=False, zeroed=False):
        """Samples at ``t`` (n,) into ``out`` (n, 4, 4) or (n, 16) (``gl``: column-major)."""
        if not self._warned:
            self._poses.write(t, out, gl=gl, inverse=inverse, zeroed=zeroed)
            return
        # A rank-deficient sample lies inside a reported interval (its ratio is ~0):
        # the build's one warning already names it.
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ProjectionWarning)
            self._poses.write(t, out, gl=gl, inverse=inverse, zeroed=zeroed)

    def derivatives(self, t, order):
        """``[M, M', ...]`` (n, 4, 4) each: the ambient jet projected (``projected_jet``)."""
        return projected_jet(self._ambient.derivatives(t, order), self._W)

    def rates(self, t, order, *, frame, inverse=False, out=None):
        """``[[omega, v], ...]`` (n, 6), into ``out`` if given: the splines' fused fast path,
        else the generic jets."""
        if hasattr(self._ambient, "rates"):
            return self._ambient.rates(t, order, self._W, frame=frame, inverse=inverse, out=out)
        return jet_rates(self.derivatives, t, order, frame, inverse, out=out)

    def singular_intervals(self, knots):
        """The certified scan of the ambient rotation block (:func:`singular_intervals`)."""
        # The ratio is invariant under scaling the block and W: scale both to ~1, so that
        # the scan's Gram matrices neither overflow nor underflow whatever the keys' size.
        scale = max(float(np.abs(self._ambient.coefficient_bound()[:, list(ROTATION_ENTRIES)]).max()),
                    np.finfo(float).tiny)
        W = self._W / np.abs(self._W).max()

        def block(t):
            rows = self._ambient.derivatives(t, 0)[0][:, list(ROTATION_ENTRIES)]
            return (rows / scale).reshape(-1, 3, 3)
        intervals = singular_intervals(block, self.breaks, self._lipschitz / scale, W=W, knots=knots)
        self._warned = bool(intervals)
        return intervals


class _InverseCurve(SE3Curve):
    """Inverts every sample of a curve built on inverted keys."""

    def __init__(self, curve):
        self._curve = curve
        self.domain = curve.domain
        self.breaks = curve.breaks

    def write(self, t, out, *, gl=False, inverse=False, zeroed=False):
        """As the inner curve's ``write``, with every sample inverted (in the same pass)."""
        self._curve.write(t, out, gl=gl, inverse=not inverse, zeroed=zeroed)

    def derivatives(self, t, order):
        """The jet of the inverse poses (:func:`glinterp.motion.inverse_jet`)."""
        return inverse_jet(self._curve.derivatives(t, order), check=False)

    def rates(self, t, order, *, frame, out=None):
        """The inverse motion's rates (into ``out`` if given): the inner fast path with
        ``inverse``, or the generic jets."""
        if hasattr(self._curve, "rates"):
            return self._curve.rates(t, order, frame=frame, inverse=True, out=out)
        return jet_rates(self._curve.derivatives, t, order, frame, True, out=out)

    def singular_intervals(self, knots):
        """The inner curve's (the inverted keys' ambient curve is what is projected)."""
        scan = getattr(self._curve, "singular_intervals", None)
        return scan(knots) if scan is not None else []


def _check_metric_for(method, W):
    """``min_acceleration`` is defined for the bi-invariant metric only: refuse another W."""
    if method == "min_acceleration" and not np.array_equal(W, np.eye(3)):
        raise GlinterpError(
            f"W must be the identity for method 'min_acceleration', got {W.tolist()}: the "
            "minimum-acceleration curve is defined for the bi-invariant metric; W belongs to the "
            "projection methods (natural, cardinal, bezier)")


def _derivative_order(order):
    if isinstance(order, (bool, np.bool_)) or not isinstance(order, (int, np.integer)):
        raise TypeError(f"order must be an int, 0, 1 or 2, got {type(order).__name__} {order!r}")
    if order not in (0, 1, 2):
        raise GlinterpError(f"order must be 0 (poses), 1 (velocities) or 2 (accelerations), got {order!r}")
    return int(order)


def _frame(frame):
    if not isinstance(frame, str):
        raise TypeError(f"frame must be a str, 'world' or 'body', got {type(frame).__name__} {frame!r}")
    if frame not in FRAMES:
        raise GlinterpError(f"frame must be 'world' or 'body', got {frame!r}")
    return frame


def _curve_rates(curve, t, order, frame, workers=1):
    """Rates of order ``order`` (n, 6) of any curve the Interpolator builds, on ``workers`` threads."""
    if hasattr(curve, "rates"):
        def compute(x, out):
            return curve.rates(x, order, frame=frame, out=out)
    else:
        def compute(x, out):
            return jet_rates(curve.derivatives, x, order, frame, False, out=out)

    def rates(x, out):
        # Each piece checks its own rates, on its own thread; an overflow there is that
        # check's clear error, not numpy's warning.
        with np.errstate(over="ignore", invalid="ignore"):
            return _finite_rates(x, compute(x, out))
    # The compiled kernels compute each sample alone; the numpy path per chunk of
    # RATE_CHUNK (glinterp/parallel.py: pieces then start on chunk boundaries).
    chunk = None if backend() == "numba" else RATE_CHUNK
    t = np.ascontiguousarray(t, dtype=np.float64)
    try:
        return rates_parallel(rates, t, order, workers, chunk=chunk)[order - 1]
    except SingularSetError:
        # Searched here, in the order the samples were given, not in a piece's (the
        # numpy path sorts long t first), so every backend and cut names the same t.
        with np.errstate(over="ignore", invalid="ignore"):
            raise _singular_sample_error(t, lambda part: compute(part, None)) from None


def _finite_rates(t, rates):
    """``rates``, if the returned order (the last) is finite at every ``t``; else the
    error that names the first ``t`` where it is not."""
    if not np.isfinite(rates[-1]).all():
        where = float(t[np.flatnonzero(~np.isfinite(rates[-1]).all(axis=1))[0]])
        raise GlinterpError(f"the derivative at t = {where!r} is not finite: the curve passes "
                            "through the projection's singular set there, or its rates overflow "
                            "float64 (keys far apart at key times close together)")
    return rates


def _singular_sample_error(t, compute):
    """The error naming the first ``t`` on the projection's singular set, where ``compute(t)``
    raised :class:`SingularSetError` for the whole ``t`` (each sample's rates are its own)."""
    lo = first_singular(t.size, lambda lo, hi: compute(t[lo:hi]))
    return SingularSetError(
        f"the derivative at t = {float(t[lo])!r} does not exist: the curve's ambient matrix lies "
        "on the singular set of the projection there (sigma_2 + sign(det) sigma_3 = 0 to working "
        "precision), where its closest rotation is not unique; sample beside it "
        "(interp.singular_intervals lists where the curve comes near the set), or use method "
        "'min_acceleration' or 'geodesic'")


def _cubic_lipschitz(ambient, breaks):
    """Per-piece bound on |A'(t)|_F of a piecewise cubic's rotation block.

    The power coefficients of each piece are its derivatives at the piece's
    start (``c_k = A^(k)(x_s) / k!``), taken from the curve's own jet; the
    bound is padded by 1e-9 relative for their rounding.
    """
    jet = ambient.derivatives(breaks[:-1], 3)
    # In each piece's own unit u = (t - x_s) / h_s the coefficients c_i h^(3 - i) are of
    # the size of the values, so their norms cannot overflow for tiny or huge spacings;
    # |dA/dt| = |dA/du| / h.
    h = np.diff(breaks)[:, None]
    c = np.stack([jet[3] / 6.0 * h ** 3, jet[2] / 2.0 * h ** 2, jet[1] * h, jet[0]])
    unit = np.arange(len(breaks), dtype=np.float64)
    return ppoly_lipschitz(unit, c[..., list(ROTATION_ENTRIES)]) / h[:, 0] * (1.0 + 1e-9)


def _scan_singular(curve, knots):
    """The SingularIntervals of a built curve (none for curves that do not project)."""
    scan = getattr(curve, "singular_intervals", None)
    return tuple(scan(knots)) if scan is not None else ()


def _singular_message(method, intervals):
    """One warning for every interval: the keys, the t interval, and what to do."""
    shown = "; ".join(f"between keys {i.key_before} and {i.key_after}, t in [{i.start:.6g}, {i.stop:.6g}] "
                      f"(margin ratio down to {i.min_ratio:.3g})" for i in intervals[:5])
    more = f"; and {len(intervals) - 5} more" if len(intervals) > 5 else ""
    first = intervals[0]
    return (f"the {method} curve passes through or near the singular set of the projection "
            f"((sigma_2 + sign(det) sigma_3) / sigma_1 <= {SINGULAR_RATIO}) {shown}{more}: the "
            "projected rotation turns very fast or jumps there. Use method 'min_acceleration' or "
            f"'geodesic', or add a key between keys {first.key_before} and {first.key_after}; "
            "the intervals are in interp.singular_intervals")


class _UnitTimeCurve(SE3Curve):
    """A curve built on the key times mapped affinely onto [0, 1], in the original time.

    For the minimum-acceleration solver, whose tolerances are absolute: its
    optimum is invariant under an affine change of time (the cost scales by
    ``span^-3`` uniformly), so solving on ``u = (t - t_0) / span`` and
    evaluating at ``u(t)`` is the same curve for any scale of the key times
    (1e-3 or 1e90). Derivative ``k`` is divided by ``span^k``. ``u(t_k)`` is
    computed by the same expression as the inner curve's knots, so the keys
    are hit exactly. ``period`` (a closed loop's end) is mapped the same way.
    """

    def __init__(self, build, times, keys, *, period=None):
        end = float(times[-1]) if period is None else float(period)
        self._start = float(times[0])
        self._span = end - self._start
        if period is None:
            self._curve = build(self._unit(times), keys)
        else:                     # a closed loop: back at key 0 at u = 1
            self._curve = build(self._unit(times), keys, period=float(self._unit(end)))
        self.domain = (self._start, end)
        self.breaks = self._start + self._span * self._curve.breaks
        self.breaks[[0, -1]] = self.domain

    def _unit(self, t):
        return (np.asarray(t, dtype=np.float64) - self._start) / self._span

    def write(self, t, out, *, gl=False, inverse=False, zeroed=False):
        """As the inner curve's ``write``, at the unit times of ``t``."""
        self._curve.write(self._unit(t), out, gl=gl, inverse=inverse, zeroed=zeroed)

    def derivatives(self, t, order):
        """The inner curve's jet at the unit times, derivative ``k`` divided by ``span^k``."""
        jet = self._curve.derivatives(self._unit(t), order)
        return [M if k == 0 else M * self._span ** -k for k, M in enumerate(jet)]

    def rates(self, t, order, *, frame, inverse=False, out=None):
        """``[[omega, v], ...]`` (into ``out`` if given): the inner curve's compiled rates at
        the unit times, order ``k`` divided by ``span^k`` (numba); the rates of
        :meth:`derivatives` (numpy)."""
        if backend() != "numba":
            return jet_rates(self.derivatives, t, order, frame, inverse, out=out)
        rates = self._curve.rates(self._unit(t), order, frame=frame, inverse=inverse, out=out)
        for k, values in enumerate(rates, start=1):
            values *= self._span ** -k
        return rates


def _within_bound(values):
    return bool(np.max(np.abs(values)) < _CURVE_BOUND)


def _check_curve_bound(values, name, hint="scale the keys down"):
    """Raise, naming ``name``, if ``values`` (coefficient magnitudes) may overflow float64."""
    bound = np.max(np.abs(values))
    if not bound < _CURVE_BOUND:
        reach = f"reach {bound:.3g}" if np.isfinite(bound) else "are not finite"
        raise GlinterpError(f"{name}: the curve would overflow float64 (coefficients {reach}, "
                            f"the limit is {_CURVE_BOUND:g}); {hint}")


def _sample_count(n):
    """A sample count whose (n, 4, 4) float64 result numpy can address."""
    n = as_count(n, "n")
    if n > np.iinfo(np.intp).max // 128:
        raise GlinterpError(f"n must be at most {np.iinfo(np.intp).max // 128} (the largest array "
                            f"of n 4x4 float64 poses numpy can address), got {n}")
    return n


def _gl_numbers(signature, args, names):
    """Numbers from a GL-style call, with OpenGL's signature in every error."""
    if len(args) != len(names):
        raise TypeError(f"{signature} takes {len(names)} number{'s' * (len(names) > 1)}, got {len(args)}")
    return [as_scalar(value, f"{signature}: {name}") for name, value in zip(names, args)]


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
    with np.errstate(over="ignore", invalid="ignore"):     # huge entries: inf/NaN fail below
        det = np.linalg.det(R)
        orth_error = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-2, -1))
    for k in np.flatnonzero((bottom_error > RIGID_TOL) | ~(det > 0)
                            | (orthonormal & ~(orth_error <= RIGID_TOL))):
        name = name_of(int(k))
        if bottom_error[k] > RIGID_TOL:
            raise GlinterpError(f"{name} must have bottom row [0, 0, 0, 1], got {keys[k, 3].tolist()}")
        if not det[k] > 0:
            raise GlinterpError(f"{name} is not a rigid transform: its rotation block has determinant "
                                f"{det[k]:.6g} (a reflection or singular), it must be +1")
        raise GlinterpError(
            f"{name} is not a rigid transform: max |R^T R - I| = {orth_error[k]:.3g} exceeds {RIGID_TOL:g}; "
            "pass project=True to store its projection onto SE(3) instead")


def _check_in_domain(t, domain):
    """``t`` clamped to ``domain`` (``t`` itself when it lies inside: two reductions,
    no copy), or the error for a ``t`` beyond it by more than rounding."""
    start, end = domain
    if t.size and start <= t.min() and t.max() <= end:
        return t
    slack = 1e-12 * max(1.0, abs(start), abs(end))
    outside = (t < start - slack) | (t > end + slack)
    if np.any(outside):
        bad = t[np.argmax(outside)]
        raise GlinterpError(f"t must lie in the curve's range [{start:g}, {end:g}], got {float(bad)!r}")
    return np.clip(t, start, end)


def _wrap_into(t, domain):
    """A closed loop's parameters wrapped into ``domain`` modulo its length;
    the ``t`` inside it are returned unchanged."""
    start, end = domain
    outside = (t < start) | (t > end)
    if not np.any(outside):
        return t
    # t - start cannot overflow: key times obey as_times' span and spacing
    # rules, which keep |start| below ~1e116 (spacing >= 1e-12 span >= ulp).
    wrapped = start + np.mod(t - start, end - start)
    return np.where(outside, np.clip(wrapped, start, end), t)
