"""Compiled kernels of the ``fast`` extra (numba): evaluate, project and write in one loop.

Imported lazily, on the first evaluation under the ``"numba"`` backend
(:mod:`glinterp.backends`), never by ``import glinterp``. Compiled with
``cache=True``: the first call of an install compiles (see the README for the
time), later processes load the cached machine code.

Each kernel is a plain loop over blocks of 128 samples: find the segments,
evaluate the 12 rows of the curve (translation, then the rotation block row-major, as in
:mod:`glinterp.sampling`), project the rotation block by the scaled Newton
polar iteration of :mod:`glinterp._polar` (the same screening, scaling plan,
stopping rule and step limit, applied per matrix instead of per chunk), and
write the pose in the caller's layout. A sample the iteration does not accept
is flagged; the caller computes it by the exact SVD path, as the numpy path
does, so both backends agree to ~1e-12 (determinant fix, SVD fallback and
ProjectionWarning included). Every kernel releases the GIL (``nogil``), so
:mod:`glinterp.parallel` runs them on several threads. :func:`cubic_rates`
does the same for the order-1 and order-2 rates of a projected piecewise
cubic (the recursion of :mod:`glinterp.polar_derivatives`, per sample).

Curve kinds (``kind``): 0 a piecewise cubic (scipy ``PPoly`` coefficients,
basis ``[dt^3, dt^2, dt, 1]``), 1 the piecewise geodesic (basis ``[1,
sin(u theta), 1 - cos(u theta), u]``), 2 a Bezier curve (Bernstein weights of
degree K-1, clamped to the domain), 3 a rotation-vector curve (the minimum
acceleration method: ``R_k exp(hat(r(dt)))`` with ``r`` a quintic without
constant term and a cubic translation; ``table[k, :, 0]`` holds ``R_k`` (9),
the coefficients of ``dt^1..dt^5`` of ``r`` (3 x 5) and of ``dt^0..dt^3`` of
``p`` (3 x 4), as :mod:`glinterp.min_acceleration` lays them out).
"""

import numpy as np

try:
    from numba import njit
except ImportError:        # the module stays importable (and its doctests run) without the
    def njit(*args, **options):   # extra; backends.backend() never selects it then
        return args[0] if args and callable(args[0]) else (lambda function: function)

from . import _polar
from .sampling import KERNEL_BEZIER as BEZIER, KERNEL_CUBIC as CUBIC, KERNEL_GEODESIC as GEODESIC
from .sampling import KERNEL_ROTATION_VECTOR as ROTATION_VECTOR

__all__ = ["BLOCK", "polar_block", "write_poses", "polar_batch", "cubic_rates"]

# The numpy path's constants, so that the two backends cannot drift apart.
_TAU = _polar.TAU
_SCALED_STEPS = _polar.SCALED_STEPS
_MAX_STEPS = _polar.MAX_STEPS
_DET_MIN = _polar.DET_MIN
_DET_MAX = _polar.DET_MAX
_COND_MAX = _polar.COND_MAX
_BEZIER_DIRECT_MAX = 64
# Samples per block: the block's rows, cofactors and scalars (~30 KB) stay in L1/L2.
_BLOCK = 128
#: Matrices per call of :func:`polar_block`.
BLOCK = _BLOCK
# Up to this many segments the segment search is a branch-free count.
_LINEAR_SEARCH_MAX = 16


# The block's work space is one flat array of rows of _BLOCK numbers: row r of the
# block starts at r * _BLOCK. With one base pointer and constant row offsets the
# compiler sees that the rows never overlap and vectorises the loops along the block.
_P = 0          # rows 0..2: translation; rows 3..11: the 3x3 matrices, row-major
_X = 3
_C = 12         # rows 12..20: cofactors
_DET = 21
_G = 22         # the step's scaling, 0 for a matrix that has stopped
_A = 23
_B = 24
_SQUARES = 25
_DONE = 26
_ROWS = 27


@njit(cache=True, nogil=True, inline="always")
def _cofactors(W, m):
    """Cofactors and determinants of the block's first ``m`` matrices."""
    B = _BLOCK
    x, c = _X * B, _C * B
    for j in range(m):
        x0, x1, x2 = W[x + j], W[x + B + j], W[x + 2 * B + j]
        x3, x4, x5 = W[x + 3 * B + j], W[x + 4 * B + j], W[x + 5 * B + j]
        x6, x7, x8 = W[x + 6 * B + j], W[x + 7 * B + j], W[x + 8 * B + j]
        c0 = x4 * x8 - x5 * x7
        c1 = x5 * x6 - x3 * x8
        c2 = x3 * x7 - x4 * x6
        W[c + j] = c0
        W[c + B + j] = c1
        W[c + 2 * B + j] = c2
        W[c + 3 * B + j] = x7 * x2 - x8 * x1
        W[c + 4 * B + j] = x8 * x0 - x6 * x2
        W[c + 5 * B + j] = x6 * x1 - x7 * x0
        W[c + 6 * B + j] = x1 * x5 - x2 * x4
        W[c + 7 * B + j] = x2 * x3 - x0 * x5
        W[c + 8 * B + j] = x0 * x4 - x1 * x3
        W[_DET * B + j] = x0 * c0 + x1 * c1 + x2 * c2


@njit(cache=True, nogil=True, inline="always")
def _newton_step(W, m):
    """``X <- (g X + cof(X) / (g det X)) / 2`` for the block's first ``m`` matrices
    (``g = 0``: the matrix has stopped, ``X <- 1 X + 0 cof``, unchanged)."""
    B = _BLOCK
    for j in range(m):
        g = W[_G * B + j]
        stopped = g == 0.0
        W[_A * B + j] = 1.0 if stopped else 0.5 * g
        W[_B * B + j] = 0.0 if stopped else 0.5 / (g * W[_DET * B + j])
    for e in range(9):
        x, c = (_X + e) * B, (_C + e) * B
        for j in range(m):
            W[x + j] = W[_A * B + j] * W[x + j] + W[_B * B + j] * W[c + j]


@njit(cache=True, nogil=True)
def _polar_block(W, ok, m):
    """Replace the block's first ``m`` matrices by their rotation factors; ``ok[j]``
    False where not accepted (that matrix is garbage).

    Newton ``X <- (g X + cof(X) / (g det X)) / 2`` (``X^-T = cof / det``):
    Frobenius scaling at step 0, determinant scaling at step 1, none later;
    each matrix stops after the step at which its ``det X - 1 <= TAU`` (see
    :mod:`glinterp._polar`; the numpy path stops per chunk, when all have
    passed: the extra steps change a converged matrix by rounding only). Per
    matrix, so that a sample's result does not depend on its neighbours:
    sorted or not, whatever the number of workers, it is the same.
    """
    B = _BLOCK
    _cofactors(W, m)
    for j in range(m):
        W[_SQUARES * B + j] = 0.0
        W[_G * B + j] = 0.0
    for e in range(9):
        x, c = (_X + e) * B, (_C + e) * B
        for j in range(m):
            W[_SQUARES * B + j] += W[x + j] * W[x + j]
            W[_G * B + j] += W[c + j] * W[c + j]          # ||cof||_F^2, for the Frobenius scaling
    for j in range(m):
        det, squares = W[_DET * B + j], W[_SQUARES * B + j]
        ok[j] = det > _DET_MIN and det < _DET_MAX and squares * np.sqrt(squares) <= _COND_MAX * det
    for j in range(m):
        if not ok[j]:           # iterate harmlessly on the identity
            for e in range(9):
                W[(_X + e) * B + j] = 1.0 if e % 4 == 0 else 0.0
                W[(_C + e) * B + j] = W[(_X + e) * B + j]
            W[_DET * B + j] = 1.0
            W[_G * B + j] = 3.0
            W[_SQUARES * B + j] = 3.0
    for j in range(m):
        W[_G * B + j] = np.sqrt(np.sqrt(W[_G * B + j] / W[_SQUARES * B + j]) / W[_DET * B + j])
        W[_DONE * B + j] = 0.0
    _newton_step(W, m)
    for step in range(1, _MAX_STEPS):
        _cofactors(W, m)
        remaining = 0
        for j in range(m):
            if W[_DONE * B + j] != 0.0:
                W[_G * B + j] = 0.0
                continue
            det = W[_DET * B + j]
            last = det - 1.0 <= _TAU or step == _MAX_STEPS - 1
            if last:
                ok[j] = ok[j] and det - 1.0 <= _TAU
                W[_DONE * B + j] = 1.0
            else:
                remaining += 1
            W[_G * B + j] = 1.0 / np.cbrt(det) if step < _SCALED_STEPS and not last else 1.0
        _newton_step(W, m)
        if remaining == 0:
            return


@njit(cache=True, nogil=True, inline="always")
def _segment(breaks, value, hint):
    """Segment ``k`` with ``breaks[k] <= value < breaks[k + 1]``, clipped to the ends
    (as ``searchsorted(side="right") - 1``); ``hint`` is tried first (sorted input)."""
    last = breaks.size - 2
    if breaks[hint] <= value and (hint == last or value < breaks[hint + 1]):
        return hint
    if last < _LINEAR_SEARCH_MAX:
        # Few segments: count the inner breaks <= value, without branches (unsorted t
        # would mispredict the bisection's branches at every sample).
        count = 0
        for index in range(1, last + 1):
            count += breaks[index] <= value
        return count
    lo, hi = 0, breaks.size
    while lo < hi:                 # first index with breaks[index] > value
        mid = (lo + hi) // 2
        if breaks[mid] <= value:
            lo = mid + 1
        else:
            hi = mid
    return min(max(lo - 1, 0), last)


@njit(cache=True, nogil=True)
def _bezier_weights(s, extra, w):
    """Bernstein weights of degree ``w.size - 1`` at ``s`` into ``w``; ``extra`` holds the
    binomial coefficients, or their logarithms beyond 64 control points."""
    count = w.size
    n = count - 1
    if count > _BEZIER_DIRECT_MAX:
        log_s = np.log(s)
        log_r = np.log1p(-s)
        for j in range(count):
            value = extra[j]
            if j > 0:
                value += j * log_s
            if n - j > 0:
                value += (n - j) * log_r
            w[j] = np.exp(value)
        return
    r = 1.0 - s
    power = 1.0
    for j in range(count):
        w[j] = power
        power *= s
    power = 1.0
    for j in range(count - 1, -1, -1):
        w[j] *= power * extra[j]
        power *= r


@njit(cache=True, nogil=True, inline="always")
def _rotation_vector_pose(table, k, dt, V, j):
    """Column ``j`` of ``V``: ``p(dt)``, then ``R_k exp(hat(r(dt)))`` row-major (see module notes).

    ``exp(hat(r)) = (1 - B s) I + B r r^T + A hat(r)`` with ``s = |r|^2``,
    ``A = sin(theta) / theta`` and ``B = (sin(theta / 2) / (theta / 2))^2 / 2``
    (no cancellation; exact at ``theta = 0``).
    """
    r = np.empty(3)
    for a in range(3):
        value = table[k, 9 + 5 * a + 4, 0]
        for q in range(3, -1, -1):
            value = value * dt + table[k, 9 + 5 * a + q, 0]
        r[a] = value * dt
        position = table[k, 24 + 4 * a + 3, 0]
        for q in range(2, -1, -1):
            position = position * dt + table[k, 24 + 4 * a + q, 0]
        V[a * _BLOCK + j] = position
    s = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    theta = np.sqrt(s)
    if theta == 0.0:
        A = 1.0
        half = 1.0
    else:
        A = np.sin(theta) / theta
        half = np.sin(0.5 * theta) / (0.5 * theta)
    B = 0.5 * half * half
    diagonal = 1.0 - B * s
    E = np.empty(9)
    E[0] = diagonal + B * r[0] * r[0]
    E[4] = diagonal + B * r[1] * r[1]
    E[8] = diagonal + B * r[2] * r[2]
    xy, xz, yz = B * r[0] * r[1], B * r[0] * r[2], B * r[1] * r[2]
    E[1], E[3] = xy - A * r[2], xy + A * r[2]
    E[2], E[6] = xz + A * r[1], xz - A * r[1]
    E[5], E[7] = yz - A * r[0], yz + A * r[0]
    for a in range(3):
        for b in range(3):
            V[(3 + 3 * a + b) * _BLOCK + j] = table[k, 3 * a, 0] * E[b] + table[k, 3 * a + 1, 0] * E[3 + b] \
                + table[k, 3 * a + 2, 0] * E[6 + b]


@njit(cache=True, nogil=True)
def _rows(kind, t, start, m, segments, breaks, table, extra, weights, V):
    """The 12 evaluated rows of the block (``V[r * _BLOCK + j]``) at ``t[start:start + m]``."""
    if kind == CUBIC:
        for j in range(m):
            k = segments[j]
            dt = t[start + j] - breaks[k]
            dt2 = dt * dt
            dt3 = dt2 * dt
            for r in range(12):
                V[r * _BLOCK + j] = (table[k, r, 0] * dt3 + table[k, r, 1] * dt2 + table[k, r, 2] * dt
                                     + table[k, r, 3])
    elif kind == GEODESIC:
        for j in range(m):
            k = segments[j]
            u = (t[start + j] - breaks[k]) / (breaks[k + 1] - breaks[k])
            phi = u * extra[k]
            sine = np.sin(phi)
            half = np.sin(0.5 * phi)
            versine = 2.0 * half * half         # 1 - cos(phi), no cancellation
            for r in range(12):
                V[r * _BLOCK + j] = table[k, r, 0] + table[k, r, 1] * sine + table[k, r, 2] * versine \
                    + table[k, r, 3] * u
    elif kind == ROTATION_VECTOR:
        for j in range(m):
            k = segments[j]
            dt = t[start + j] - breaks[k]
            _rotation_vector_pose(table, k, dt, V, j)
    else:
        for j in range(m):
            s = (t[start + j] - breaks[0]) / (breaks[1] - breaks[0])
            _bezier_weights(min(max(s, 0.0), 1.0), extra, weights)
            for r in range(12):
                total = 0.0
                for i in range(weights.size):
                    total += table[0, r, i] * weights[i]
                V[r * _BLOCK + j] = total


@njit(cache=True, nogil=True, inline="always")
def _rotated_back(V, a, j):
    """Entry ``a`` of ``R^T p`` for sample ``j`` of the block."""
    B = _BLOCK
    return V[(3 + a) * B + j] * V[j] + V[(6 + a) * B + j] * V[B + j] + V[(9 + a) * B + j] * V[2 * B + j]


@njit(cache=True, nogil=True)
def _store(V, m, out, start, gl, inverse):
    """Write the block's poses ``[[R, p], [0, 1]]`` (``V``: p, then R row-major), or
    their inverses, into rows ``start:start + m`` of ``out`` (n, 16): math
    convention, or column-major when ``gl``."""
    for j in range(m):
        i = start + j
        for a in range(3):
            for b in range(3):
                value = V[(3 + 3 * b + a) * _BLOCK + j] if inverse else V[(3 + 3 * a + b) * _BLOCK + j]
                out[i, 4 * b + a if gl else 4 * a + b] = value
            if inverse:      # -R^T p: entry a is -sum_b R[b, a] p[b]
                p = -_rotated_back(V, a, j)
            else:
                p = V[a * _BLOCK + j]
            out[i, 12 + a if gl else 4 * a + 3] = p
        for b in range(3):
            out[i, 4 * b + 3 if gl else 12 + b] = 0.0
        out[i, 15] = 1.0


@njit(cache=True, nogil=True)
def _first_not_finite(V, m, ok, inverse):
    """Index in the block of the first pose whose translation is not finite, or -1
    (for ``inverse`` also ``-R^T p``, on the accepted samples)."""
    for j in range(m):
        for a in range(3):
            value = V[a * _BLOCK + j]
            if inverse and ok[j]:
                value = _rotated_back(V, a, j)
            if not np.isfinite(value):
                return j
    return -1


@njit(cache=True, nogil=True)
def write_poses(t, kind, breaks, table, extra, out, gl, inverse, project, rejected):
    """Evaluate, project (if ``project``) and write the poses at ``t`` (n,) into ``out`` (n, 16).

    ``rejected[i]`` is set to True where the Newton iteration did not accept
    the sample (its row is garbage; the caller recomputes it exactly).
    Returns the index of the first sample whose translation is not finite, or -1.
    """
    V = np.empty(_ROWS * _BLOCK)
    ok = np.ones(_BLOCK, dtype=np.bool_)
    segments = np.zeros(_BLOCK, dtype=np.int64)
    weights = np.empty(table.shape[2] if kind == BEZIER else 1)
    k = 0
    for start in range(0, t.size, _BLOCK):
        m = min(_BLOCK, t.size - start)
        if kind != BEZIER:
            for j in range(m):
                k = _segment(breaks, t[start + j], k)
                segments[j] = k
        _rows(kind, t, start, m, segments, breaks, table, extra, weights, V)
        if project:
            _polar_block(V, ok, m)
            for j in range(m):
                rejected[start + j] = not ok[j]
        bad = _first_not_finite(V, m, ok, inverse)
        if bad >= 0:
            return start + bad
        _store(V, m, out, start, gl, inverse)
    return -1


@njit(cache=True, nogil=True)
def polar_block(X, ok, m):
    """Rotation factors of the first ``m`` (<= BLOCK) matrices of ``X`` (9, BLOCK), in place.

    Row ``e`` of ``X`` holds entry ``e`` (row-major) of every matrix. ``ok[j]``
    (BLOCK,) is set False where the iteration did not accept matrix ``j``
    (its column is then garbage: compute it by the exact SVD path).
    """
    W = np.empty(_ROWS * _BLOCK)
    for e in range(9):
        for j in range(m):
            W[(_X + e) * _BLOCK + j] = X[e, j]
    _polar_block(W, ok, m)
    for e in range(9):
        for j in range(m):
            X[e, j] = W[(_X + e) * _BLOCK + j]


@njit(cache=True, nogil=True)
def polar_batch(M, out, rejected):
    """Rotation factors of ``M`` (n, 9) into ``out`` (n, 9); ``rejected`` as in :func:`write_poses`."""
    W = np.empty(_ROWS * _BLOCK)
    ok = np.empty(_BLOCK, dtype=np.bool_)
    for start in range(0, M.shape[0], _BLOCK):
        m = min(_BLOCK, M.shape[0] - start)
        for j in range(m):
            for e in range(9):
                W[(_X + e) * _BLOCK + j] = M[start + j, e]
        _polar_block(W, ok, m)
        for j in range(m):
            rejected[start + j] = not ok[j]
            for e in range(9):
                out[start + j, e] = W[(_X + e) * _BLOCK + j]


@njit(cache=True, nogil=True, inline="always")
def _tmul3(X, Y, out):
    """``out = X^T Y`` for row-major 3x3 (9,) arrays."""
    for i in range(3):
        for j in range(3):
            out[3 * i + j] = X[i] * Y[j] + X[3 + i] * Y[3 + j] + X[6 + i] * Y[6 + j]


@njit(cache=True, nogil=True)
def cubic_rates(t, breaks, table, order, world, inverse, out1, out2, rejected):
    """Angular and linear rates of a projected piecewise cubic (see
    ``glinterp.curve_derivatives.ppoly_rates``, whose numpy path this follows).

    ``table`` (S, 12, 4): rows 0..8 the rotation block times ``W``, rows 9..11
    the translation, columns the coefficients of ``dt^3 .. 1``. ``out1`` (and
    ``out2`` for ``order`` 2) (n, 6) receive ``[omega, v]`` and ``[omega',
    p'']``. ``rejected[i]`` is set where the Newton iteration did not accept
    the sample (the caller recomputes it). Returns the index of the first
    sample on the singular set of the projection (no derivative), or -1.
    """
    V = np.empty(_ROWS * _BLOCK)
    ok = np.ones(_BLOCK, dtype=np.bool_)
    segments = np.zeros(_BLOCK, dtype=np.int64)
    B0, B1, B2 = np.empty(9), np.empty(9), np.empty(9)
    Q, S, C1, C2, T, N, P1, P2 = (np.empty(9), np.empty(9), np.empty(9), np.empty(9), np.empty(9),
                                  np.empty(9), np.empty(9), np.empty(9))
    p = np.empty((3, 3))            # p, p', p''
    q = np.empty((3, 3))            # Q^T p^(j)
    w = np.empty((3, 3))            # w_1, w_2 (row 0 unused)
    rate = np.empty(3)
    k = 0
    for start in range(0, t.size, _BLOCK):
        m = min(_BLOCK, t.size - start)
        for j in range(m):
            k = _segment(breaks, t[start + j], k)
            segments[j] = k
            dt = t[start + j] - breaks[k]
            for e in range(9):
                V[(_X + e) * _BLOCK + j] = ((table[k, e, 0] * dt + table[k, e, 1]) * dt + table[k, e, 2]) * dt \
                    + table[k, e, 3]
        _polar_block(V, ok, m)
        for j in range(m):
            i = start + j
            rejected[i] = not ok[j]
            if not ok[j]:
                continue
            k = segments[j]
            dt = t[i] - breaks[k]
            for e in range(12):
                c0, c1, c2, c3 = table[k, e, 0], table[k, e, 1], table[k, e, 2], table[k, e, 3]
                value = ((c0 * dt + c1) * dt + c2) * dt + c3
                first = (3.0 * c0 * dt + 2.0 * c1) * dt + c2
                second = 6.0 * c0 * dt + 2.0 * c1
                if e < 9:
                    B0[e], B1[e], B2[e] = value, first, second
                else:
                    p[0, e - 9], p[1, e - 9], p[2, e - 9] = value, first, second
            for e in range(9):
                Q[e] = V[(_X + e) * _BLOCK + j]
            # S = sym(Q^T B), M = tr(S) I - S, solved by its adjugate.
            _tmul3(Q, B0, T)
            for a in range(3):
                for b in range(3):
                    S[3 * a + b] = 0.5 * (T[3 * a + b] + T[3 * b + a])
            trace = S[0] + S[4] + S[8]
            ma, mb, mc = trace - S[0], trace - S[4], trace - S[8]
            md, me, mf = -S[1], -S[2], -S[5]
            adj0, adj1, adj2 = mb * mc - mf * mf, ma * mc - me * me, ma * mb - md * md
            adj3, adj4, adj5 = me * mf - mc * md, md * mf - mb * me, md * me - ma * mf
            det = ma * adj0 + md * adj3 + me * adj4
            scale = max(abs(ma), abs(mb), abs(mc))
            if not det > 1e-13 * scale ** 3:
                return i
            _tmul3(Q, B1, C1)
            _tmul3(Q, B2, C2)
            for e in range(9):
                C2[e] *= 0.5
            for level in range(1, order + 1):
                if level == 1:
                    for e in range(9):
                        T[e] = C1[e]
                else:
                    _tmul3(P1, C1, T)                 # R = C2 + P1^T C1 - N S / 2, N = P1^T P1
                    _tmul3(P1, P1, N)
                    for a in range(3):
                        for b in range(3):
                            T[3 * a + b] += C2[3 * a + b] - 0.5 * (
                                N[3 * a] * S[b] + N[3 * a + 1] * S[3 + b] + N[3 * a + 2] * S[6 + b])
                x, y, z = T[7] - T[5], T[2] - T[6], T[3] - T[1]        # vee(R - R^T)
                wx = (adj0 * x + adj3 * y + adj4 * z) / det
                wy = (adj3 * x + adj1 * y + adj5 * z) / det
                wz = (adj4 * x + adj5 * y + adj2 * z) / det
                w[level, 0], w[level, 1], w[level, 2] = wx, wy, wz
                P = P1 if level == 1 else P2
                P[0], P[1], P[2] = 0.0, -wz, wy
                P[3], P[4], P[5] = wz, 0.0, -wx
                P[6], P[7], P[8] = -wy, wx, 0.0
                if level == 2:
                    for e in range(9):
                        P2[e] -= 0.5 * N[e]
            for level in range(1, order + 1):
                factor = 1.0 if level == 1 else 2.0
                out = out1 if level == 1 else out2
                for a in range(3):
                    rate[a] = factor * w[level, a]       # body rate of N
                rotate = world != inverse               # world (not inverted) or body (inverted): Q rate
                sign = -1.0 if inverse else 1.0
                for a in range(3):
                    value = rate[a]
                    if rotate:
                        value = Q[3 * a] * rate[0] + Q[3 * a + 1] * rate[1] + Q[3 * a + 2] * rate[2]
                    out[i, a] = sign * value
                if inverse:
                    for r in range(level + 1):
                        for a in range(3):
                            q[r, a] = Q[a] * p[r, 0] + Q[3 + a] * p[r, 1] + Q[6 + a] * p[r, 2]
                    for a in range(3):
                        linear = -q[level, a]
                        # - sum_j C(level, j) j! P_j^T q_(level - j)
                        linear -= level * (P1[a] * q[level - 1, 0] + P1[3 + a] * q[level - 1, 1]
                                           + P1[6 + a] * q[level - 1, 2])
                        if level == 2:
                            linear -= 2.0 * (P2[a] * q[0, 0] + P2[3 + a] * q[0, 1] + P2[6 + a] * q[0, 2])
                        out[i, 3 + a] = linear
                else:
                    for a in range(3):
                        out[i, 3 + a] = p[level, a]
    return -1
