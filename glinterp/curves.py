"""Curves through keyframes: in the ambient matrix space, and the SE(3) geodesic.

The ambient curves (:class:`NaturalCurve`, :class:`CardinalCurve`,
:class:`BezierCurve`) act on flattened entries: ``values`` is ``(K, D)``, one row
per key (``D = 12`` for the 3x4 upper block of a 4x4 transform), and a curve
evaluates to ``(m, D)``. They are plain vector-space splines: projecting the
samples back onto SE(3) is the caller's job (:mod:`glinterp.projection`).
:class:`GeodesicCurve` works on the group itself and needs no projection.

Each class validates and precomputes once in ``__init__`` (coefficients per
segment), so evaluation is a segment look-up plus a few multiply-adds per
sample, like scipy's ``PPoly``.
"""

import numpy as np
from scipy.interpolate import CubicHermiteSpline, CubicSpline
from scipy.special import gammaln, xlog1py, xlogy

from .lie import _so3_exp, _so3_log

__all__ = ["NaturalCurve", "CardinalCurve", "BezierCurve", "GeodesicCurve", "MIN_KEYS"]

# How many keys each method needs to define a curve at all.
MIN_KEYS = {"natural": 2, "cardinal": 4, "bezier": 2, "geodesic": 2}


class NaturalCurve:
    """C2 natural cubic spline through every key (second derivative 0 at both ends).

    Parameters
    ----------
    times : ndarray, shape (K,)
        Strictly increasing knots, K >= 2.
    values : ndarray, shape (K, D)

    Notes
    -----
    Built with ``scipy.interpolate.CubicSpline(bc_type="natural")``; with two
    keys it is the straight line between them.
    """

    def __init__(self, times, values):
        self._spline = CubicSpline(times, values, axis=0, bc_type="natural")
        self.domain = (float(times[0]), float(times[-1]))

    def __call__(self, t):
        return self._spline(t)


class CardinalCurve:
    """Cardinal spline (Hearn & Baker, *Computer Graphics with OpenGL*, 8-8).

    The curve interpolates keys 1 .. K-2; keys 0 and K-1 only shape the end
    tangents. The tangent at key k is ``(1 - tension) (p[k+1] - p[k-1]) /
    (t[k+1] - t[k-1])`` per unit of t; on uniform knots of spacing h that is
    ``(1 - tension)/2 (p[k+1] - p[k-1])`` per unit segment, the textbook form
    (tension 0 is Catmull-Rom).

    Parameters
    ----------
    times : ndarray, shape (K,)
        Strictly increasing knots, K >= 4. The curve runs over
        ``[times[1], times[K-2]]``.
    values : ndarray, shape (K, D)
    tension : float
    """

    def __init__(self, times, values, tension):
        slopes = (1.0 - tension) * (values[2:] - values[:-2]) / (times[2:] - times[:-2])[:, None]
        self._spline = CubicHermiteSpline(times[1:-1], values[1:-1], slopes, axis=0)
        self.domain = (float(times[1]), float(times[-2]))

    def __call__(self, t):
        return self._spline(t)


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
    The Bernstein weights are computed in log space (``log C(n, j)`` from
    ``gammaln``), so a curve with thousands of control points neither overflows
    nor underflows to NaN; the cost per sample is O(K), as for any evaluation of
    a degree K-1 polynomial.
    """

    _CHUNK = 1 << 16

    def __init__(self, times, values):
        self._values = values
        n = len(values) - 1
        j = np.arange(n + 1, dtype=np.float64)
        self._j = j
        self._n_minus_j = n - j
        self._log_binom = gammaln(n + 1) - gammaln(j + 1) - gammaln(n - j + 1)
        self.domain = (float(times[0]), float(times[-1]))

    def __call__(self, t):
        t0, t1 = self.domain
        s = np.clip((np.asarray(t, dtype=np.float64) - t0) / (t1 - t0), 0.0, 1.0)
        flat = s.reshape(-1)
        out = np.empty((flat.size, self._values.shape[1]))
        for start in range(0, flat.size, self._CHUNK):
            chunk = flat[start:start + self._CHUNK, None]
            log_w = self._log_binom + xlogy(self._j, chunk) + xlog1py(self._n_minus_j, -chunk)
            out[start:start + self._CHUNK] = np.exp(log_w) @ self._values
        return out.reshape(s.shape + (self._values.shape[1],))


class GeodesicCurve:
    """Piecewise minimum-distance curve on SE(3) (paper 8.1, metric G = alpha I).

    On segment k, with ``u = (t - t_k) / (t_{k+1} - t_k)``:
    ``R(u) = R_k exp(u log(R_k^T R_{k+1}))`` and the translation is linear.
    Keys 180 degrees apart have two such geodesics; the one ``so3_log`` picks
    is used.

    Parameters
    ----------
    times : ndarray, shape (K,)
        Strictly increasing knots, K >= 2.
    keys : ndarray, shape (K, 4, 4)
        Rigid transforms.
    """

    def __init__(self, times, keys):
        self._times = times
        self._rotations = keys[:, :3, :3]
        self._translations = keys[:, :3, 3]
        relative = np.swapaxes(self._rotations[:-1], -1, -2) @ self._rotations[1:]
        self._omegas = _so3_log(relative)
        self.domain = (float(times[0]), float(times[-1]))

    def __call__(self, t):
        t = np.asarray(t, dtype=np.float64)
        k = np.clip(np.searchsorted(self._times, t, side="right") - 1, 0, len(self._times) - 2)
        u = (t - self._times[k]) / (self._times[k + 1] - self._times[k])
        out = np.zeros(t.shape + (4, 4))
        out[..., :3, :3] = self._rotations[k] @ _so3_exp(u[..., None] * self._omegas[k])
        p0, p1 = self._translations[k], self._translations[k + 1]
        out[..., :3, 3] = p0 + u[..., None] * (p1 - p0)
        out[..., 3, 3] = 1.0
        return out
