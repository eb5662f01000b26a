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

Fast path (the speed of ``Interpolator.sample``, issue 5): every curve here is,
per segment, a fixed matrix times a small basis vector of ``t`` (cubic powers,
Bernstein weights, or ``[1, sin, 1 - cos, u]`` for the geodesic). So a chunk of
samples is evaluated as one BLAS product per segment touched, written as
structure of arrays (one row per matrix entry) straight into the buffer of the
Newton polar iteration (:mod:`glinterp._polar`), which projects in place; the
poses are then written into the caller's output in the requested layout (4x4
math convention or OpenGL column-major, float64 or float32, optionally
inverted). :class:`_FastPoses` drives that; its results equal the reference
path (scipy evaluation + SVD projection) to ~1e-12, and samples whose
projection is not unique or ill-conditioned are recomputed by that reference.
"""

import numpy as np
from scipy.interpolate import CubicHermiteSpline, CubicSpline
from scipy.special import gammaln, xlog1py, xlogy

from ._polar import CHUNK, rotation_factor_soa, scratch
from .lie import _se3_inverse, _so3_log
from .projection import _project_se3

__all__ = ["NaturalCurve", "CardinalCurve", "BezierCurve", "GeodesicCurve", "SE3Curve", "MIN_KEYS"]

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

    def projected_poses(self, W):
        """The fast evaluate-and-project path under metric ``W``: a :class:`_FastPoses`."""
        return _ppoly_poses(self, W)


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

    def projected_poses(self, W):
        """The fast evaluate-and-project path under metric ``W``: a :class:`_FastPoses`."""
        return _ppoly_poses(self, W)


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
    """

    _CHUNK = 1 << 13
    _DIRECT_MAX = 64

    def __init__(self, times, values):
        self._values = values
        n = len(values) - 1
        j = np.arange(n + 1, dtype=np.float64)
        self._j = j
        self._n_minus_j = n - j
        self._log_binom = gammaln(n + 1) - gammaln(j + 1) - gammaln(n - j + 1)
        # Exact integers up to C(63, 31) < 2^63 (rounded: exp(gammaln) is off by ulps).
        self._binom = np.round(np.exp(self._log_binom))[:, None] if n < self._DIRECT_MAX else None
        self.domain = (float(times[0]), float(times[-1]))

    def __call__(self, t):
        t = np.asarray(t, dtype=np.float64)
        flat = t.reshape(-1)
        out = np.empty((flat.size, self._values.shape[1]))
        for start in range(0, flat.size, self._CHUNK):
            chunk = flat[start:start + self._CHUNK]
            np.matmul(self._weights(chunk).T, self._values, out=out[start:start + chunk.size])
        return out.reshape(t.shape + (self._values.shape[1],))

    def _weights(self, t):
        """Bernstein weights, shape (K, m), of the parameters ``t`` (m,)."""
        t0, t1 = self.domain
        s = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
        count = len(self._j)
        if count > self._DIRECT_MAX:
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

    def projected_poses(self, W):
        """The fast evaluate-and-project path under metric ``W``: a :class:`_FastPoses`."""
        rows = _projection_rows(self._values[None], W)[0]      # (K, 12)
        rows_t = np.ascontiguousarray(rows.T)                  # (12, K)

        def rows_into(t, out):
            np.matmul(rows_t, self._weights(t), out=out)
        return _FastPoses(rows_into, _PROJECTED_ROWS, _exact_projection(self, W))


class SE3Curve:
    """A curve on SE(3) that writes its samples into a caller's buffer
    (``write(t, out, gl=False, inverse=False, zeroed=False)``); calling it
    allocates that buffer: ``curve(t)``, (...) -> (..., 4, 4)."""

    def __call__(self, t):
        t = np.asarray(t, dtype=np.float64)
        out = np.empty(t.shape + (4, 4))
        self.write(t.reshape(-1), out.reshape(-1, 4, 4))
        return out


class GeodesicCurve(SE3Curve):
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

    Notes
    -----
    With ``log(R_k^T R_{k+1}) = theta_k hat(a_k)``, ``|a_k| = 1``, Rodrigues'
    formula gives ``R(u) = R_k + sin(u theta_k) R_k A_k + (1 - cos(u theta_k))
    R_k A_k^2`` (``A_k = hat(a_k)``): per segment a fixed 12x4 matrix times
    ``[1, sin, 1 - cos, u]``, precomputed once, so a sample costs a sine, a
    cosine and a few multiply-adds, whatever the number of keys.
    """

    def __init__(self, times, keys):
        self._times = times
        self._rotations = keys[:, :3, :3]
        self._translations = keys[:, :3, 3]
        relative = np.swapaxes(self._rotations[:-1], -1, -2) @ self._rotations[1:]
        self._omegas = _so3_log(relative)
        self.domain = (float(times[0]), float(times[-1]))
        self._angles = np.linalg.norm(self._omegas, axis=-1)
        self._pieces = _Piecewise(times, self._segment_table(), self._basis)
        self._poses = _FastPoses(self._pieces.into, _RIGID_ROWS, None)

    def _segment_table(self):
        """(S, 12, 4): rows 0..8 the rotation entries, 9..11 the translation."""
        segments = len(self._angles)
        safe = np.where(self._angles > 0.0, self._angles, 1.0)
        skew = np.zeros((segments, 3, 3))
        a = self._omegas / safe[:, None]
        skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -a[:, 2], a[:, 1], -a[:, 0]
        skew -= np.swapaxes(skew, -1, -2)
        R = self._rotations[:-1]
        RA = R @ skew
        table = np.zeros((segments, 12, 4))
        table[:, :9, 0] = R.reshape(segments, 9)
        table[:, :9, 1] = RA.reshape(segments, 9)
        table[:, :9, 2] = (RA @ skew).reshape(segments, 9)
        table[:, 9:, 0] = self._translations[:-1]
        table[:, 9:, 3] = self._translations[1:] - self._translations[:-1]
        return table

    def _basis(self, t, k):
        """``[1, sin(u theta), 1 - cos(u theta), u]`` per sample, shape (4, m)."""
        knots = self._times
        u = (t - knots[k]) / (knots[k + 1] - knots[k])
        phi = u * self._angles[k]
        out = np.empty((4, t.size))
        out[0] = 1.0
        np.sin(phi, out=out[1])
        np.sin(0.5 * phi, out=out[2])
        out[2] *= out[2]
        out[2] *= 2.0                # 1 - cos(phi) = 2 sin^2(phi / 2), no cancellation
        out[3] = u
        return out

    def write(self, t, out, gl=False, inverse=False, zeroed=False):
        """Samples at ``t`` (m,) into ``out`` (m, 4, 4) or (m, 16); see :class:`_FastPoses`."""
        self._poses.write(t, out, gl=gl, inverse=inverse, zeroed=zeroed)


# --------------------------------------------------------------------------
# The fast path: piecewise evaluation into structure-of-arrays rows, projection
# in place, and the output writer.

# Row layouts of the evaluated chunk. Projected: rows 0..2 the translation,
# rows 3..17 the periodic (5, 3) buffer of glinterp._polar, of which the curve
# evaluates rows 3..11 (the rotation block, already times W) and the Newton
# kernel fills the padding 12..17. Rigid: rows 0..8 the rotation, 9..11 the
# translation.
_PROJECTED_ROWS = 18
_RIGID_ROWS = 12
_EVALUATED_ROWS = 12


def _projection_rows(c, W):
    """Ambient 3x4 entries ``c`` (..., 12) -> rows (..., 12): translation, rotation times W.

    The rotation block is multiplied by ``W`` here: every curve is linear in
    its key values, so the curve of ``A_k W`` is the curve of ``A_k`` times
    ``W``, and the projection under ``W`` is the rotation factor of ``A W``.
    """
    blocks = c.reshape(c.shape[:-1] + (3, 4))
    rotation = (blocks[..., :3] @ W).reshape(c.shape[:-1] + (9,))
    return np.concatenate([blocks[..., 3], rotation], axis=-1)


def _ppoly_poses(curve, W):
    """:class:`_FastPoses` of a curve held as a scipy ``PPoly`` in ``curve._spline``."""
    spline = curve._spline
    # PPoly: c[i, s, e] multiplies (t - x[s])^(3 - i) on segment s.
    table = np.ascontiguousarray(np.transpose(_projection_rows(spline.c, W), (1, 2, 0)))
    pieces = _Piecewise(spline.x, table, _cubic_basis(spline.x))
    return _FastPoses(pieces.into, _PROJECTED_ROWS, _exact_projection(curve, W))


def _cubic_basis(breaks):
    def basis(t, k):
        dt = t - breaks[k]
        out = np.empty((4, t.size))
        out[3] = 1.0
        out[2] = dt
        np.multiply(dt, dt, out=out[1])
        np.multiply(out[1], dt, out=out[0])
        return out
    return basis


def _exact_projection(curve, W):
    """The reference path for the few samples the Newton iteration hands back."""
    def exact(t):
        return _project_se3(curve(t).reshape(-1, 3, 4), W)
    return exact


class _Piecewise:
    """``rows(t) = table[k(t)] @ basis(t, k(t))``, ``k`` the segment of ``t``.

    Parameters
    ----------
    breaks : ndarray, shape (S + 1,)
        Increasing segment bounds; ``t`` outside is extrapolated from the end
        segments (as ``PPoly`` does).
    table : ndarray, shape (S, R, B)
        Per-segment coefficient matrices.
    basis : callable
        ``basis(t, k)`` -> (B, m) for parameters ``t`` (m,) in segments ``k``
        (an int array like ``t``, or one int for a run of one segment).

    Notes
    -----
    On sorted parameters (``sample``, ``getGLInterpolation``) the samples of a
    segment are contiguous, so a chunk costs one BLAS product per segment it
    touches. When segments are short (many keys, few samples each) that loop
    would cost a Python call per segment, so the chunk instead repeats each
    segment's coefficients over its run, or, for unsorted ``t``, gathers them
    per sample: O(R B) per sample either way, independent of S.
    """

    # Use per-segment BLAS when a segment holds at least this many samples on
    # average: below, the ~8 us of Python per segment outweighs the gather.
    _MIN_RUN = 128

    def __init__(self, breaks, table, basis):
        self._breaks = np.ascontiguousarray(breaks, dtype=np.float64)
        self._table = table
        self._gather_table = np.ascontiguousarray(np.transpose(table, (1, 2, 0)))  # (R, B, S)
        self._basis = basis

    def into(self, t, out):
        """Evaluate at ``t`` (m,) into ``out`` (R, m)."""
        if t.size > 1 and np.all(t[1:] >= t[:-1]):
            self._into_sorted(t, out)
        else:
            k = self._segment_of(t)
            self._combine(self._gather_table[:, :, k], self._basis(t, k), out)

    def _segment_of(self, t):
        k = np.searchsorted(self._breaks, t, side="right") - 1
        return np.clip(k, 0, len(self._table) - 1)

    def _into_sorted(self, t, out):
        """Sorted ``t``: its samples come in runs, one per segment."""
        first, last = (int(k) for k in self._segment_of(t[[0, -1]]))
        # Sample i is in segment k when breaks[k] <= t_i < breaks[k + 1] (as PPoly).
        cuts = np.searchsorted(t, self._breaks[first + 1:last + 1], side="left")
        edges = np.concatenate([[0], cuts, [t.size]])
        if (last - first + 1) * self._MIN_RUN <= t.size:
            for segment, lo, hi in zip(range(first, last + 1), edges[:-1].tolist(), edges[1:].tolist()):
                if hi > lo:
                    np.matmul(self._table[segment], self._basis(t[lo:hi], segment), out=out[:, lo:hi])
            return
        # Short runs: repeat each segment's coefficients over its run (2x faster
        # than a per-sample gather by index).
        counts = np.diff(edges)
        k = np.repeat(np.arange(first, last + 1), counts)
        G = np.repeat(self._gather_table[:, :, first:last + 1], counts, axis=2)
        self._combine(G, self._basis(t, k), out)

    @staticmethod
    def _combine(G, P, out):
        """``out[r] = sum_b G[r, b] P[b]``: per-sample coefficients G (R, B, m), basis P (B, m)."""
        np.multiply(G[:, 0], P[0], out=out)
        for b in range(1, P.shape[0]):
            out += G[:, b] * P[b]


class _FastPoses:
    """Chunked SE(3) samples written straight into an output array.

    Parameters
    ----------
    rows_into : callable
        ``rows_into(t, V)`` fills ``V`` (rows, m) for parameters ``t`` (m,).
    rows : int
        ``_PROJECTED_ROWS`` (ambient entries to project) or ``_RIGID_ROWS``.
    exact : callable or None
        ``exact(t)`` -> (m, 4, 4), the reference evaluation and SVD projection,
        for the samples the Newton iteration does not accept.

    Notes
    -----
    The last step, structure of arrays (one row per entry) to the caller's
    row-per-pose layout, is a transposition: each of the 16 output columns is
    written from its source row in one strided ufunc call (the Newton scale
    multiplied in on the way, float32 cast on the way), ~1 ns per entry, the
    cost of numpy's transposed copy without its intermediate. (A BLAS product
    with a 0/1 placement matrix is exact too but slower on one core.)
    """

    CHUNK = CHUNK     # samples per chunk, as the Newton kernel's scratch

    def __init__(self, rows_into, rows, exact):
        self._rows_into = rows_into
        self._rows = rows
        self._exact = exact
        projected = rows == _PROJECTED_ROWS
        self._translation_row, self._rotation_row = (0, 3) if projected else (9, 0)

    def write(self, t, out, gl=False, inverse=False, zeroed=False):
        """Write the poses at ``t`` into ``out``.

        Parameters
        ----------
        t : ndarray, shape (n,), float64
        out : ndarray, shape (n, 4, 4) or (n, 16), C-contiguous, float dtype
            Math convention when ``gl`` is False; OpenGL column-major rows
            (``M.T.ravel()``) when True. Float32 is rounded once, from the
            float64 result.
        gl : bool
        inverse : bool
            Write ``[[R^T, -R^T p], [0, 1]]`` instead of ``[[R, p], [0, 1]]``.
        zeroed : bool
            ``out`` is known to hold zeros (``np.zeros``, whose pages the OS
            zeroes anyway on first touch): skip writing the three zero
            entries, 3 of the 16 strided column writes.
        """
        n = t.size
        flat = out.reshape(n, 16)
        rotation_columns, translation_columns, constant_columns = self._placement(gl, inverse)
        chunk = self.CHUNK
        V, work = scratch(self._rows)
        rejected = []
        for start in range(0, n, chunk):
            stop = min(start + chunk, n)
            m = stop - start
            Vm, wm = V[:, :m], work[..., :m]
            self._rows_into(t[start:stop], Vm[:_EVALUATED_ROWS])
            scale = 1.0
            if self._rows == _PROJECTED_ROWS:
                ok, scale = rotation_factor_soa(Vm[3:].reshape(5, 3, m), wm)
                if not ok.all():
                    rejected.append(start + np.flatnonzero(~ok))
            if inverse:
                self._invert_translation(Vm, scale)
            chunk_out = flat[start:stop]
            for row, column in rotation_columns:
                np.multiply(Vm[row], scale, out=chunk_out[:, column])
            for row, column in translation_columns:
                chunk_out[:, column] = Vm[row]
            for column, value in constant_columns:
                if value or not zeroed:
                    chunk_out[:, column] = value
        if rejected:
            bad = np.concatenate(rejected)
            poses = self._exact(t[bad])
            if inverse:
                poses = _se3_inverse(poses)
            flat[bad] = (np.swapaxes(poses, -1, -2) if gl else poses).reshape(-1, 16)

    def _invert_translation(self, V, scale):
        """Replace the translation rows by ``-R^T p`` (``R = scale *`` the rotation rows)."""
        m = V.shape[1]
        R = V[self._rotation_row:self._rotation_row + 9].reshape(3, 3, m)
        p = V[self._translation_row:self._translation_row + 3]
        q = np.einsum("ijm,im->jm", R, p)
        np.multiply(q, -scale, out=p)

    def _placement(self, gl, inverse):
        """Where each entry of the pose goes in an output row of 16.

        Returns (source row, output column) pairs for the rotation (to be
        multiplied by the Newton scale) and the translation, and
        (output column, value) pairs for the constant entries.
        """
        def column(a, b):          # where entry (a, b) of the pose goes
            return 4 * b + a if gl else 4 * a + b
        rotation = [(self._rotation_row + (3 * j + i if inverse else 3 * i + j), column(i, j))
                    for i in range(3) for j in range(3)]
        translation = [(self._translation_row + i, column(i, 3)) for i in range(3)]
        constants = [(column(3, j), 0.0) for j in range(3)] + [(column(3, 3), 1.0)]
        return rotation, translation, constants
