"""Ambient splines through keyframes: natural cubic, cardinal, Bezier.

The curves act on flattened entries: ``values`` is ``(K, D)``, one row per key
(``D = 12`` for the 3x4 upper block of a 4x4 transform), and a curve
evaluates to ``(m, D)``. They are plain vector-space splines; projecting the
samples onto SE(3) is :mod:`glinterp.projection`'s job, and
:meth:`pose_writer` returns the fused evaluate-and-project path
(:class:`glinterp.sampling.PoseWriter`) for a metric ``W``.

Each class validates and precomputes once in ``__init__`` (coefficients per
segment), so evaluation is a segment look-up plus a few multiply-adds per
sample, like scipy's ``PPoly``.
"""

import numpy as np

from .curve_derivatives import (bezier_jet, bezier_rate_table, bezier_rates, ppoly_jet, ppoly_rate_table, ppoly_rates,
                                sum_of_products)
from .piecewise import Piecewise, cubic_basis
from .projection import project_se3
from .sampling import KERNEL_BEZIER, KERNEL_CUBIC, PoseWriter, ambient_rows

__all__ = ["CubicCurve", "NaturalCurve", "CardinalCurve", "BezierCurve", "closed_keys", "cyclic_neighbours"]


class CubicCurve:
    """A piecewise cubic through keys, held as a scipy ``PPoly``: the common
    base of :class:`NaturalCurve` and :class:`CardinalCurve`, which differ only
    in how they build it.

    Examples
    --------
    >>> import numpy as np
    >>> line = NaturalCurve(np.array([0.0, 1.0]), np.array([[0.0], [2.0]]))
    >>> isinstance(line, CubicCurve), line.domain
    (True, (0.0, 1.0))
    """

    domain: tuple[float, float]

    def __init__(self, spline, domain: tuple[float, float]):
        self._spline = spline
        self.domain = (float(domain[0]), float(domain[1]))

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """The curve's entries at ``t`` (...), shape (..., D).

        Parameters
        ----------
        t : array_like
            Parameters (extrapolated outside ``domain``, as ``PPoly`` does).

        Returns
        -------
        ndarray, shape t.shape + (D,)

        Raises
        ------
        ValueError
            If ``t`` is not numeric (scipy's error).

        Examples
        --------
        >>> import numpy as np
        >>> NaturalCurve(np.array([0.0, 1.0]), np.array([[0.0], [2.0]]))(0.25).tolist()
        [0.5]
        """
        return self._spline(t)

    def coefficient_bound(self) -> np.ndarray:
        """Bounds of ``|curve(t)|`` over each segment, from the coefficients.

        Returns
        -------
        ndarray, shape (S, D)
            ``sum_i |c_i| h^i`` per segment of length ``h`` (inf or NaN when
            the coefficients overflowed).

        Raises
        ------
        FloatingPointError
            Never under numpy's default error state (overflow gives inf).

        Examples
        --------
        >>> import numpy as np
        >>> NaturalCurve(np.array([0.0, 2.0]), np.array([[1.0], [3.0]])).coefficient_bound().tolist()
        [[3.0]]
        """
        c = self._spline.c
        h = np.diff(self._spline.x)[:, None]
        with np.errstate(over="ignore", invalid="ignore"):
            return np.abs(c[0]) * h ** 3 + np.abs(c[1]) * h ** 2 + np.abs(c[2]) * h + np.abs(c[3])

    def pose_writer(self, W: np.ndarray) -> PoseWriter:
        """The fast evaluate-and-project path under the metric ``W``.

        Parameters
        ----------
        W : ndarray, shape (3, 3)
            Symmetric positive definite metric (validated by the caller).

        Returns
        -------
        PoseWriter
            Writes ``project_se3(curve(t), W)`` (to ~1e-12) for ``D = 12``.

        Raises
        ------
        ValueError
            If the curve's values are not 12 entries (numpy's reshape error).

        Examples
        --------
        >>> import numpy as np
        >>> values = np.tile(np.eye(4)[:3].ravel(), (2, 1))
        >>> out = np.empty((1, 4, 4))
        >>> NaturalCurve(np.array([0.0, 1.0]), values).pose_writer(np.eye(3)).write(np.array([0.5]), out)
        >>> bool(np.allclose(out[0], np.eye(4)))
        True
        """
        spline = self._spline
        # PPoly: c[i, s, e] multiplies (t - x[s])^(3 - i) on segment s.
        table = np.ascontiguousarray(np.transpose(ambient_rows(spline.c, W), (1, 2, 0)))
        pieces = Piecewise(spline.x, table, cubic_basis(spline.x))
        kernel = (KERNEL_CUBIC, np.ascontiguousarray(spline.x, dtype=np.float64), table, np.zeros(1))
        return PoseWriter(pieces.into, _exact_projection(self, W), kernel=kernel)

    def derivatives(self, t: np.ndarray, order: int) -> list:
        """The curve's entries and their first ``order`` time derivatives at ``t``.

        Parameters
        ----------
        t : ndarray, shape (n,)
            Parameters; at a break, the segment that starts there (the last
            segment at the end), as ``PPoly``.
        order : int
            0 to 3.

        Returns
        -------
        list of ndarray, each shape (n, D)
            ``[X, X', ..., X^(order)]`` (:func:`glinterp.curve_derivatives.ppoly_jet`).

        Raises
        ------
        GlinterpError
            ``order`` outside 0 .. 3 (TypeError if not an int).

        Examples
        --------
        >>> import numpy as np
        >>> line = NaturalCurve(np.array([0.0, 1.0]), np.array([[0.0], [2.0]]))
        >>> [x.tolist() for x in line.derivatives(np.array([0.5]), 1)]
        [[[1.0]], [[2.0]]]
        """
        return ppoly_jet(self._spline.x, self._spline.c, t, order)

    def rates(self, t: np.ndarray, order: int, W: np.ndarray, *, frame: str = "world",
              inverse: bool = False, out: list | None = None) -> list:
        """Velocities (and accelerations) of the curve projected onto SE(3) under ``W``: the fast path.

        Parameters
        ----------
        t : ndarray, shape (n,)
        order : {1, 2}
        W : ndarray, shape (3, 3)
            The projection metric (validated by the caller).
        frame : {"world", "body"}
        inverse : bool
            The rates of the inverse poses (``interpolate_inverse``).
        out : list of ndarray, each shape (n, 6), optional
            Where to write the rates (:func:`glinterp.curve_derivatives.rate_arrays`);
            new arrays if not given.

        Returns
        -------
        list of ndarray, each shape (n, 6)
            ``[[omega, v]]`` or ``[[omega, v], [d omega/dt, d2p/dt2]]`` (``out`` if given)
            (:func:`glinterp.curve_derivatives.ppoly_rates`: spline rows, the
            Newton projection of order-0 sampling and the projection's jet,
            chunk by chunk in structure-of-arrays layout). The per-segment
            table for ``W`` is built on the first call and kept.

        Raises
        ------
        GlinterpError
            A bad ``order`` or ``frame``.

        Examples
        --------
        >>> import numpy as np
        >>> values = np.tile(np.eye(4)[:3].ravel(), (2, 1)); values[1, 3] = 2.0   # move 2 along x
        >>> curve = NaturalCurve(np.array([0.0, 1.0]), values)
        >>> curve.rates(np.array([0.5]), 1, np.eye(3))[0].tolist()
        [[0.0, 0.0, 0.0, 2.0, 0.0, 0.0]]
        """
        key = np.asarray(W, dtype=np.float64).tobytes()
        cached = getattr(self, "_rate_table", None)
        if cached is None or cached[0] != key:
            cached = self._rate_table = (key, ppoly_rate_table(self._spline.c, W))
        return ppoly_rates(self._spline.x, cached[1], t, order, frame=frame, inverse=inverse, out=out)


class NaturalCurve(CubicCurve):
    """C2 natural cubic spline through every key (second derivative 0 at both ends),
    or, with ``period``, the periodic cubic spline of a closed loop.

    Parameters
    ----------
    times : ndarray, shape (K,)
        Strictly increasing knots, K >= 2 (K >= 3 with ``period``).
    values : ndarray, shape (K, D)
    period : float, optional
        Closed loop: the time, after ``times[-1]``, at which the curve is back
        at ``values[0]``. The spline runs over ``[times[0], period]``.

    Notes
    -----
    Built with ``scipy.interpolate.CubicSpline(bc_type="natural")``; with two
    keys it is the straight line between them. With ``period`` it is
    ``CubicSpline(bc_type="periodic")`` on the keys plus the first key again at
    ``period`` (:func:`closed_keys`): value, first and second derivative agree
    at the seam, so the loop is C2 there as at every other key.

    Examples
    --------
    >>> import numpy as np
    >>> curve = NaturalCurve(np.array([0.0, 1.0, 2.0]), np.array([[0.0], [1.0], [0.0]]))
    >>> curve(1.0).tolist()
    [1.0]
    >>> loop = NaturalCurve(np.array([0.0, 1.0, 2.0]), np.array([[0.0], [1.0], [0.0]]), period=3.0)
    >>> loop.domain, loop(3.0).round(12).tolist()
    ((0.0, 3.0), [0.0])
    """

    def __init__(self, times: np.ndarray, values: np.ndarray, *, period: float | None = None):
        from scipy.interpolate import CubicSpline      # here: scipy.interpolate takes ~0.3 s to import
        if period is None:
            spline = CubicSpline(times, values, axis=0, bc_type="natural")
        else:
            spline = CubicSpline(*closed_keys(times, values, period), axis=0, bc_type="periodic")
        super().__init__(spline, (times[0], times[-1] if period is None else period))


class CardinalCurve(CubicCurve):
    """Cardinal spline (Hearn & Baker, *Computer Graphics with OpenGL*, 8-8).

    The curve interpolates keys 1 .. K-2; keys 0 and K-1 only shape the end
    tangents. The tangent at key k is ``(1 - tension) (p[k+1] - p[k-1]) /
    (t[k+1] - t[k-1])`` per unit of t; on uniform knots of spacing h that is
    ``(1 - tension)/2 (p[k+1] - p[k-1])`` per unit segment, the textbook form
    (tension 0 is Catmull-Rom). With ``period`` (a closed loop) the
    neighbours wrap round (:func:`cyclic_neighbours`): every key is
    interpolated, the last one joined to the first, and the tangent at the
    seam is the same on both sides (C1 there, as at every key).

    Parameters
    ----------
    times : ndarray, shape (K,)
        Strictly increasing knots, K >= 4. The curve runs over
        ``[times[1], times[K-2]]``. With ``period``: K >= 3, over
        ``[times[0], period]``.
    values : ndarray, shape (K, D)
    tension : float
    period : float, optional
        Closed loop: the time, after ``times[-1]``, at which the curve is back
        at ``values[0]``.

    Examples
    --------
    >>> import numpy as np
    >>> curve = CardinalCurve(np.arange(4.0), np.arange(4.0)[:, None], 0.0)
    >>> curve.domain, curve(1.5).tolist()
    ((1.0, 2.0), [1.5])
    >>> loop = CardinalCurve(np.arange(3.0), np.array([[0.0], [1.0], [0.0]]), 0.0, period=3.0)
    >>> loop.domain, loop(np.array([0.0, 1.0, 3.0])).ravel().tolist()
    ((0.0, 3.0), [0.0, 1.0, 0.0])
    """

    def __init__(self, times: np.ndarray, values: np.ndarray, tension: float, *,
                 period: float | None = None):
        from scipy.interpolate import CubicHermiteSpline      # here: see NaturalCurve
        if period is not None:
            times, values = cyclic_neighbours(times, values, period)
        slopes = (1.0 - tension) * (values[2:] - values[:-2]) / (times[2:] - times[:-2])[:, None]
        super().__init__(CubicHermiteSpline(times[1:-1], values[1:-1], slopes, axis=0),
                         (times[1], times[-2]))


def closed_keys(times: np.ndarray, values: np.ndarray, period: float) -> tuple[np.ndarray, np.ndarray]:
    """A closed loop's keys as an open sequence: the first key again at ``period``.

    Parameters
    ----------
    times : ndarray, shape (K,)
    values : ndarray, shape (K, ...)
    period : float
        After ``times[-1]`` (checked by the caller).

    Returns
    -------
    times : ndarray, shape (K + 1,)
    values : ndarray, shape (K + 1, ...)

    Raises
    ------
    ValueError
        If ``values`` is empty (numpy's error).

    Examples
    --------
    >>> import numpy as np
    >>> t, v = closed_keys(np.array([0.0, 1.0]), np.array([[5.0], [6.0]]), 2.0)
    >>> t.tolist(), v.ravel().tolist()
    ([0.0, 1.0, 2.0], [5.0, 6.0, 5.0])
    """
    return np.append(times, period), np.concatenate([values, values[:1]])


def cyclic_neighbours(times: np.ndarray, values: np.ndarray,
                      period: float) -> tuple[np.ndarray, np.ndarray]:
    """A closed loop's keys with one wrapped neighbour before and two after.

    The loop of length ``L = period - times[0]`` is extended to the knots
    ``times[K-1] - L, times[0], ..., times[K-1], period, times[1] + L`` with
    the values ``p[K-1], p[0], ..., p[K-1], p[0], p[1]``, so an open
    neighbour-based construction (the cardinal spline) on them is the closed
    one on ``[times[0], period]``.

    Parameters
    ----------
    times : ndarray, shape (K,)
        K >= 2.
    values : ndarray, shape (K, ...)
    period : float
        After ``times[-1]`` (checked by the caller).

    Returns
    -------
    times : ndarray, shape (K + 3,)
    values : ndarray, shape (K + 3, ...)

    Raises
    ------
    IndexError
        Fewer than 2 keys.

    Examples
    --------
    >>> import numpy as np
    >>> t, v = cyclic_neighbours(np.array([0.0, 1.0, 2.0]), np.array([[0.0], [1.0], [2.0]]), 3.0)
    >>> t.tolist(), v.ravel().tolist()
    ([-1.0, 0.0, 1.0, 2.0, 3.0, 4.0], [2.0, 0.0, 1.0, 2.0, 0.0, 1.0])
    """
    length = period - times[0]
    wrapped_times = np.concatenate([[times[-1] - length], times, [period, times[1] + length]])
    wrapped_values = np.concatenate([values[-1:], values, values[:2]])
    return wrapped_times, wrapped_values


class BezierCurve:
    """One Bezier curve of degree K-1 with every key a control point.

    It passes through the first and last key only; the interior keys pull it.
    ``B(t) = sum_j C(n, j) s^j (1 - s)^(n - j) p_j`` with
    ``s = (t - t0) / (t1 - t0)``, ``n = K - 1``.

    Parameters
    ----------
    times : ndarray, shape (K,)
        Only the first and last entries matter: they set the domain.
    values : ndarray, shape (K, D)

    Notes
    -----
    Up to ``_DIRECT_MAX`` control points the Bernstein weights are products of
    powers (``C(n, j) <= C(63, 31) ~ 1e18``, no overflow; a power that
    underflows belongs to a weight below 1e-300). Beyond, they are computed in
    log space (``log C(n, j)`` from ``gammaln``), so a curve with thousands of
    control points neither overflows nor underflows to NaN. Either way the cost
    per sample is O(K), as for any evaluation of a degree K-1 polynomial: this
    is the one method whose speed depends on the number of keys.

    Examples
    --------
    >>> import numpy as np
    >>> BezierCurve(np.array([0.0, 1.0, 2.0]), np.array([[0.0], [2.0], [0.0]]))(1.0).tolist()
    [1.0]
    """

    _CHUNK = 1 << 13
    _DIRECT_MAX = 64

    def __init__(self, times: np.ndarray, values: np.ndarray):
        from scipy.special import gammaln      # here: see NaturalCurve
        self._values = values
        n = len(values) - 1
        j = np.arange(n + 1, dtype=np.float64)
        self._j = j
        self._n_minus_j = n - j
        self._log_binom = gammaln(n + 1) - gammaln(j + 1) - gammaln(n - j + 1)
        # Exact integers up to C(63, 31) < 2^63 (rounded: exp(gammaln) is off by ulps).
        self._binom = np.round(np.exp(self._log_binom))[:, None] if n < self._DIRECT_MAX else None
        self.domain = (float(times[0]), float(times[-1]))

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """The curve's entries at ``t`` (...), shape (..., D); ``t`` is clamped to ``domain``.

        Parameters
        ----------
        t : array_like
            Parameters.

        Returns
        -------
        ndarray, shape t.shape + (D,)

        Raises
        ------
        ValueError
            If ``t`` is not numeric (numpy's error).

        Examples
        --------
        >>> import numpy as np
        >>> BezierCurve(np.array([0.0, 1.0]), np.array([[0.0], [4.0]]))(np.array([0.25])).tolist()
        [[1.0]]
        """
        t = np.asarray(t, dtype=np.float64)
        flat = t.reshape(-1)
        out = np.empty((flat.size, self._values.shape[1]))
        for start in range(0, flat.size, self._CHUNK):
            chunk = flat[start:start + self._CHUNK]
            # Not a BLAS product: each sample's sum in one fixed order (sum_of_products).
            out[start:start + chunk.size] = sum_of_products(self._values.T[:, :, None], self._weights(chunk)).T
        return out.reshape(t.shape + (self._values.shape[1],))

    def _weights(self, t):
        """Bernstein weights, shape (K, m), of the parameters ``t`` (m,)."""
        t0, t1 = self.domain
        s = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
        count = len(self._j)
        if count > self._DIRECT_MAX:
            from scipy.special import xlog1py, xlogy
            log_w = self._log_binom[:, None] + xlogy(self._j[:, None], s) \
                + xlog1py(self._n_minus_j[:, None], -s)
            return np.exp(log_w, out=log_w)
        powers = np.empty((count, s.size))
        co_powers = np.empty((count, s.size))
        powers[0] = 1.0
        co_powers[-1] = 1.0
        r = 1.0 - s
        for j in range(1, count):
            np.multiply(powers[j - 1], s, out=powers[j])
            np.multiply(co_powers[count - j], r, out=co_powers[count - j - 1])
        powers *= co_powers
        powers *= self._binom
        return powers

    def coefficient_bound(self) -> np.ndarray:
        """A bound of ``|curve(t)|``: the control points' magnitudes (the
        Bernstein weights are a partition of unity).

        Returns
        -------
        ndarray, shape (K, D)

        Raises
        ------
        FloatingPointError
            Never (no arithmetic).

        Examples
        --------
        >>> import numpy as np
        >>> BezierCurve(np.arange(2.0), np.array([[-3.0], [1.0]])).coefficient_bound().tolist()
        [[3.0], [1.0]]
        """
        return np.abs(self._values)

    def pose_writer(self, W: np.ndarray) -> PoseWriter:
        """The fast evaluate-and-project path under the metric ``W``.

        Parameters
        ----------
        W : ndarray, shape (3, 3)
            Symmetric positive definite metric (validated by the caller).

        Returns
        -------
        PoseWriter
            Writes ``project_se3(curve(t), W)`` (to ~1e-12) for ``D = 12``.

        Raises
        ------
        ValueError
            If the curve's values are not 12 entries (numpy's reshape error).

        Examples
        --------
        >>> import numpy as np
        >>> values = np.tile(np.eye(4)[:3].ravel(), (3, 1))
        >>> out = np.empty((1, 4, 4))
        >>> BezierCurve(np.arange(3.0), values).pose_writer(np.eye(3)).write(np.array([1.0]), out)
        >>> bool(np.allclose(out[0], np.eye(4)))
        True
        """
        rows_t = np.ascontiguousarray(ambient_rows(self._values, W).T)     # (12, K)

        def rows_into(t, out):
            # A BLAS product, as the cubics' sorted runs (piecewise.Piecewise): the numpy
            # path's rows of a sample may differ in the last bit with the samples beside it.
            np.matmul(rows_t, self._weights(t), out=out)
        factors = self._log_binom if self._binom is None else self._binom.ravel()
        kernel = (KERNEL_BEZIER, np.array(self.domain), rows_t[None], np.ascontiguousarray(factors))
        return PoseWriter(rows_into, _exact_projection(self, W), kernel=kernel)

    def derivatives(self, t: np.ndarray, order: int) -> list:
        """The curve's entries and their first ``order`` time derivatives at ``t``.

        Parameters
        ----------
        t : ndarray, shape (n,)
            Clamped to ``domain``, as the curve itself.
        order : int
            0 to 3.

        Returns
        -------
        list of ndarray, each shape (n, D)
            ``[B, B', ...]``: Bernstein polynomials of the hodograph's controls
            (:func:`glinterp.curve_derivatives.bezier_jet`).

        Raises
        ------
        GlinterpError
            ``order`` outside 0 .. 3 (TypeError if not an int).

        Examples
        --------
        >>> import numpy as np
        >>> curve = BezierCurve(np.array([0.0, 2.0]), np.array([[0.0], [4.0]]))
        >>> [x.tolist() for x in curve.derivatives(np.array([1.0]), 1)]
        [[[2.0]], [[2.0]]]
        """
        return bezier_jet(self._values, *self.domain, t, order)

    def rates(self, t: np.ndarray, order: int, W: np.ndarray, *, frame: str = "world",
              inverse: bool = False, out: list | None = None) -> list:
        """Velocities (and accelerations) of the curve projected onto SE(3) under ``W``.

        Parameters
        ----------
        t : ndarray, shape (n,)
            Clamped to ``domain``, as the curve itself.
        order : {1, 2}
        W : ndarray, shape (3, 3)
            The projection metric (validated by the caller).
        frame : {"world", "body"}
        inverse : bool
            The rates of the inverse poses (``interpolate_inverse``).
        out : list of ndarray, each shape (n, 6), optional
            Where to write the rates (:func:`glinterp.curve_derivatives.rate_arrays`);
            new arrays if not given.

        Returns
        -------
        list of ndarray, each shape (n, 6)
            ``[[omega, v]]`` or ``[[omega, v], [d omega/dt, d2p/dt2]]`` (``out`` if given)
            (:func:`glinterp.curve_derivatives.bezier_rates`: the compiled
            kernel under the ``"numba"`` backend, the projected jets of
            :meth:`derivatives` otherwise). The kernel's table for ``W`` is
            built on the first call and kept.

        Raises
        ------
        GlinterpError
            A bad ``order`` or ``frame``; a sample on the projection's singular set.

        Examples
        --------
        >>> import numpy as np
        >>> values = np.tile(np.eye(4)[:3].ravel(), (2, 1)); values[1, 3] = 2.0   # move 2 along x
        >>> curve = BezierCurve(np.array([0.0, 1.0]), values)
        >>> curve.rates(np.array([0.5]), 1, np.eye(3))[0].tolist()
        [[0.0, 0.0, 0.0, 2.0, 0.0, 0.0]]
        """
        key = np.asarray(W, dtype=np.float64).tobytes()
        cached = getattr(self, "_rate_table", None)
        if cached is None or cached[0] != key:
            cached = self._rate_table = (key, bezier_rate_table(self._values, *self.domain, W))
        return bezier_rates(self._values, *self.domain, W, t, order, frame=frame, inverse=inverse,
                            table=cached[1], out=out)


def _exact_projection(curve, W):
    """The reference path for the few samples the Newton iteration hands back."""
    def exact(t):
        return project_se3(curve(t).reshape(-1, 3, 4), W)
    return exact
