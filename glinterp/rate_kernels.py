"""Compiled order-1 and order-2 rates of every curve kind (numba, the ``fast`` extra).

Imported lazily, on the first derivative evaluated under the ``"numba"``
backend (:mod:`glinterp.backends`), never by ``import glinterp``; importable
without numba (its kernels are then plain Python, and never selected).
Every kernel is compiled with ``cache=True`` and releases the GIL
(``nogil``), so :func:`glinterp.parallel.rates_parallel` runs pieces of one
call on several threads. A sample's result depends on that sample only
(never on its neighbours, sorted or not, or on the pieces).

Each kernel follows a numpy path, which stays the reference and the fallback:

* :func:`bezier_rates`: a projected Bezier curve
  (``glinterp.curve_derivatives.bezier_rates``; the projected piecewise
  cubics have ``glinterp.kernels.cubic_rates``, the same recursion). Per block of
  :data:`glinterp.kernels.BLOCK` samples: the ambient jet (the rotation block
  times ``W`` and the translation, with their first two derivatives), the
  rotation factors by :func:`glinterp.kernels.polar_block` (the Newton
  iteration of order-0 sampling; a sample it rejects is flagged and the
  caller recomputes it by the exact SVD path), then the projection's Taylor
  recursion of :mod:`glinterp.polar_derivatives`:
  ``w_k = (tr(S) I - S)^{-1} vee(R_k - R_k^T)`` with ``S = sym(Q^T B)``; the
  body angular velocity is ``w_1``, its derivative ``2 w_2``.
* :func:`geodesic_rates`: the piecewise geodesic
  (``glinterp.geodesic.GeodesicCurve.rates``): constant body rate
  ``log(R_k^T R_{k+1}) / h_k`` and translation velocity per segment.
* :func:`rotation_vector_rates`: the minimum-acceleration curve
  ``R_k exp(hat(r(dt)))`` (``glinterp.min_acceleration``): body velocity
  ``J_r(r) r'`` and acceleration ``J_r(r) r'' + (dJ_r/dt) r'`` (Sola et al.,
  "A micro Lie theory for state estimation in robotics", 2018, eqs. 143-144),
  Taylor series in ``s = |r|^2`` below ``s_small`` where the closed forms
  cancel.

All three write through :func:`_store`: from the pose ``(R, p)``, ``p'``,
``p''``, the body rate ``w`` and its derivative ``alpha``, the world rates
``R w``, ``R alpha`` or the body ones, and for the inverse poses
``[[R^T, -R^T p], [0, 1]]`` (``interpolate_inverse``): world ``-w``, body
``-R w``, ``v = w x q - u`` and ``a = alpha x q - w x (w x q) + 2 w x u - R^T
p''`` with ``q = R^T p``, ``u = R^T p'`` (differentiate ``-R^T p`` with
``R' = R hat(w)``).
"""

import numpy as np

try:
    from numba import njit
except ImportError:        # importable (and its doctests run) without the extra;
    def njit(*args, **options):   # backends.backend() never selects it then
        return args[0] if args and callable(args[0]) else (lambda function: function)

from .kernels import BLOCK, polar_block

__all__ = ["bezier_rates", "geodesic_rates", "rotation_vector_rates"]

# Below this determinant (relative to scale^3) tr(S) I - S is singular to working
# precision: the numpy path's test (glinterp/polar_derivatives.py, _skew_solver).
_SINGULAR = 1e-13


@njit(cache=True, nogil=True, inline="always")
def _segment(breaks, value, hint):
    """``searchsorted(breaks, value, side="right") - 1`` clipped to the segments; ``hint`` first."""
    last = breaks.size - 2
    if breaks[hint] <= value and (hint == last or value < breaks[hint + 1]):
        return hint
    lo, hi = 0, breaks.size
    while lo < hi:
        mid = (lo + hi) // 2
        if breaks[mid] <= value:
            lo = mid + 1
        else:
            hi = mid
    return min(max(lo - 1, 0), last)


@njit(cache=True, nogil=True, inline="always")
def _tmul3(X, Y, out):
    """``out = X^T Y`` for row-major 3x3 (9,) arrays."""
    for i in range(3):
        for j in range(3):
            out[3 * i + j] = X[i] * Y[j] + X[3 + i] * Y[3 + j] + X[6 + i] * Y[6 + j]


@njit(cache=True, nogil=True, inline="always")
def _times(R, x0, x1, x2, transpose):
    """``R x`` (``R^T x`` when ``transpose``) for row-major R (9,), as a tuple."""
    if transpose:
        return (R[0] * x0 + R[3] * x1 + R[6] * x2, R[1] * x0 + R[4] * x1 + R[7] * x2,
                R[2] * x0 + R[5] * x1 + R[8] * x2)
    return (R[0] * x0 + R[1] * x1 + R[2] * x2, R[3] * x0 + R[4] * x1 + R[5] * x2,
            R[6] * x0 + R[7] * x1 + R[8] * x2)


@njit(cache=True, nogil=True, inline="always")
def _crossed(a0, a1, a2, b0, b1, b2):
    """``a x b`` as a tuple."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


@njit(cache=True, nogil=True, inline="always")
def _cross(a, b, out):
    out[0], out[1], out[2] = _crossed(a[0], a[1], a[2], b[0], b[1], b[2])


@njit(cache=True, nogil=True)
def _store(R, p, w, alpha, order, world, inverse, out1, out2, i):
    """Row ``i`` of ``out1`` (and ``out2`` for order 2) from the pose and its body rates
    (see the module notes). ``R`` (9,) row-major; ``p`` (3, 3): rows p, p', p''."""
    w0, w1, w2 = w[0], w[1], w[2]
    a0, a1, a2 = alpha[0], alpha[1], alpha[2]
    if not inverse:
        x = _times(R, w0, w1, w2, False) if world else (w0, w1, w2)
        out1[i, 0], out1[i, 1], out1[i, 2] = x[0], x[1], x[2]
        out1[i, 3], out1[i, 4], out1[i, 5] = p[1, 0], p[1, 1], p[1, 2]
        if order == 2:
            x = _times(R, a0, a1, a2, False) if world else (a0, a1, a2)
            out2[i, 0], out2[i, 1], out2[i, 2] = x[0], x[1], x[2]
            out2[i, 3], out2[i, 4], out2[i, 5] = p[2, 0], p[2, 1], p[2, 2]
        return
    q = _times(R, p[0, 0], p[0, 1], p[0, 2], True)          # R^T p
    u = _times(R, p[1, 0], p[1, 1], p[1, 2], True)          # R^T p'
    wq = _crossed(w0, w1, w2, q[0], q[1], q[2])
    x = (w0, w1, w2) if world else _times(R, w0, w1, w2, False)
    for a in range(3):
        out1[i, a] = -x[a]
        out1[i, 3 + a] = wq[a] - u[a]
    if order == 2:
        x = (a0, a1, a2) if world else _times(R, a0, a1, a2, False)
        aq = _crossed(a0, a1, a2, q[0], q[1], q[2])
        wwq = _crossed(w0, w1, w2, wq[0], wq[1], wq[2])
        wu = _crossed(w0, w1, w2, u[0], u[1], u[2])
        z = _times(R, p[2, 0], p[2, 1], p[2, 2], True)      # R^T p''
        for a in range(3):
            out2[i, a] = -x[a]
            out2[i, 3 + a] = aq[a] - wwq[a] + 2.0 * wu[a] - z[a]


@njit(cache=True, nogil=True)
def _bernstein(s, degree, factors, d, logarithmic, w):
    """Bernstein weights ``C(degree, j) s^j (1 - s)^(degree - j)`` into ``w[:degree + 1]``;
    ``factors[d]`` holds the binomials, or their logarithms when ``logarithmic``."""
    count = degree + 1
    if logarithmic:
        log_s = np.log(s)
        log_r = np.log1p(-s)
        for j in range(count):
            value = factors[d, j]
            if j > 0:
                value += j * log_s
            if degree - j > 0:
                value += (degree - j) * log_r
            w[j] = np.exp(value)
        return
    r = 1.0 - s
    power = 1.0
    for j in range(count):
        w[j] = power
        power *= s
    power = 1.0
    for j in range(count - 1, -1, -1):
        w[j] *= power * factors[d, j]
        power *= r


@njit(cache=True, nogil=True, inline="always")
def _ambient_jet(value, breaks, table, degrees, factors, logarithmic, order, weights, J, j):
    """Column ``j`` of ``J`` (3, 12, BLOCK): the 12 ambient rows of the Bezier curve and their
    first ``order`` derivatives at ``value``."""
    s = min(max((value - breaks[0]) / (breaks[1] - breaks[0]), 0.0), 1.0)
    for d in range(order + 1):
        degree = degrees[d]
        _bernstein(s, degree, factors, d, logarithmic[d], weights)
        for e in range(12):
            total = 0.0
            for c in range(degree + 1):
                total += table[d, e, c] * weights[c]
            J[d, e, j] = total


@njit(cache=True, nogil=True, inline="always")
def _projection_rates(Q, B0, B1, B2, order, S, T, C1, C2, N, P1, w, alpha):
    """Body rate ``w = w_1`` and ``alpha = 2 w_2`` of the projection (polar factor ``Q``) of
    the ambient jet ``B0, B1, B2`` (9,) each; False where ``tr(S) I - S`` is singular."""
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
    if not det > _SINGULAR * scale ** 3:
        return False
    _tmul3(Q, B1, C1)
    for level in range(1, order + 1):
        if level == 1:
            for e in range(9):
                T[e] = C1[e]
        else:
            _tmul3(Q, B2, C2)
            _tmul3(P1, C1, T)                   # R_2 = C_2 + P_1^T C_1 - N S / 2, N = P_1^T P_1
            _tmul3(P1, P1, N)
            for a in range(3):
                for b in range(3):
                    T[3 * a + b] += 0.5 * C2[3 * a + b] - 0.5 * (
                        N[3 * a] * S[b] + N[3 * a + 1] * S[3 + b] + N[3 * a + 2] * S[6 + b])
        x, y, z = T[7] - T[5], T[2] - T[6], T[3] - T[1]        # vee(R - R^T)
        wx = (adj0 * x + adj3 * y + adj4 * z) / det
        wy = (adj3 * x + adj1 * y + adj5 * z) / det
        wz = (adj4 * x + adj5 * y + adj2 * z) / det
        if level == 1:
            w[0], w[1], w[2] = wx, wy, wz
            P1[0], P1[1], P1[2] = 0.0, -wz, wy
            P1[3], P1[4], P1[5] = wz, 0.0, -wx
            P1[6], P1[7], P1[8] = -wy, wx, 0.0
        else:
            alpha[0], alpha[1], alpha[2] = 2.0 * wx, 2.0 * wy, 2.0 * wz
    return True


@njit(cache=True, nogil=True)
def bezier_rates(t, breaks, table, degrees, factors, logarithmic, order, world, inverse, out1, out2,
                 rejected):
    """Rates of a projected Bezier curve (``glinterp.curve_derivatives.bezier_rates``).

    ``t`` (n,); ``order`` 1 or 2; ``out1`` (and ``out2`` for order 2) (n, 6)
    receive ``[omega, v]`` and ``[omega', p'']``. ``breaks`` the domain (2,);
    ``table`` (3, 12, K): derivative ``d``'s control points, rows 0..8 the
    rotation block times ``W``, 9..11 the translation, of degree
    ``degrees[d]``, with the binomials ``factors[d]`` (or their logarithms
    where ``logarithmic[d]``). ``rejected[i]`` is set where the
    Newton iteration did not accept sample ``i`` (recompute it). Returns the
    index of the first sample on the projection's singular set, or -1.
    """
    X = np.empty((9, BLOCK))
    ok = np.ones(BLOCK, dtype=np.bool_)
    J = np.zeros((3, 12, BLOCK))
    weights = np.empty(table.shape[2])
    Q, B0, B1, B2 = np.empty(9), np.empty(9), np.empty(9), np.zeros(9)
    S, T, C1, C2, N, P1 = np.empty(9), np.empty(9), np.empty(9), np.empty(9), np.empty(9), np.empty(9)
    p = np.zeros((3, 3))
    w = np.zeros(3)
    alpha = np.zeros(3)
    for start in range(0, t.size, BLOCK):
        m = min(BLOCK, t.size - start)
        for j in range(m):
            _ambient_jet(t[start + j], breaks, table, degrees, factors, logarithmic, order, weights, J, j)
            for e in range(9):
                X[e, j] = J[0, e, j]
        polar_block(X, ok, m)
        for j in range(m):
            i = start + j
            rejected[i] = not ok[j]
            if not ok[j]:
                continue
            for e in range(9):
                Q[e] = X[e, j]
            for e in range(9):
                B0[e] = J[0, e, j]
                B1[e] = J[1, e, j]
            if order == 2:
                for e in range(9):
                    B2[e] = J[2, e, j]
            for d in range(order + 1):
                for a in range(3):
                    p[d, a] = J[d, 9 + a, j]
            if not _projection_rates(Q, B0, B1, B2, order, S, T, C1, C2, N, P1, w, alpha):
                return i
            _store(Q, p, w, alpha, order, world, inverse, out1, out2, i)
    return -1


@njit(cache=True, nogil=True)
def geodesic_rates(t, breaks, table, angles, omegas, order, world, inverse, out1, out2):
    """Rates of the piecewise geodesic (``GeodesicCurve``'s layout).

    ``table`` (S, 12, 4): rows 0..2 the translation, 3..11 the rotation
    entries, on the basis ``[1, sin(u theta), 1 - cos(u theta), u]``;
    ``angles`` (S,) ``theta_k``; ``omegas`` (S, 3) ``log(R_k^T R_{k+1})``.
    """
    R = np.empty(9)
    p = np.zeros((3, 3))          # p'' stays 0
    w = np.empty(3)
    alpha = np.zeros(3)           # the body rate is constant on a segment
    k = 0
    for i in range(t.size):
        k = _segment(breaks, t[i], k)
        h = breaks[k + 1] - breaks[k]
        u = (t[i] - breaks[k]) / h
        phi = u * angles[k]
        sine = np.sin(phi)
        half = np.sin(0.5 * phi)
        versine = 2.0 * half * half
        for e in range(9):
            R[e] = table[k, 3 + e, 0] + table[k, 3 + e, 1] * sine + table[k, 3 + e, 2] * versine \
                + table[k, 3 + e, 3] * u
        for a in range(3):
            p[0, a] = table[k, a, 0] + table[k, a, 1] * sine + table[k, a, 2] * versine + table[k, a, 3] * u
            p[1, a] = table[k, a, 3] / h
            w[a] = omegas[k, a] / h
        _store(R, p, w, alpha, order, world, inverse, out1, out2, i)


@njit(cache=True, nogil=True, inline="always")
def _series_or(s, s_small, series, row, closed):
    """``series[row]`` (ascending powers of s, Horner) below ``s_small``, else ``closed``."""
    if s >= s_small:
        return closed
    value = 0.0
    for q in range(series.shape[1] - 1, -1, -1):
        value = value * s + series[row, q]
    return value


@njit(cache=True, nogil=True)
def _jacobian_coefficients(s, s_small, series, out):
    """``b, c, db/ds, dc/ds`` of ``J_r`` at ``s = theta^2`` (glinterp/min_acceleration.py)."""
    theta = np.sqrt(s) if s >= s_small else 1.0
    sine = np.sin(theta)
    half = np.sin(theta / 2)
    versine = 2 * half * half
    out[0] = _series_or(s, s_small, series, 0, versine / theta ** 2)
    out[1] = _series_or(s, s_small, series, 1, (theta - sine) / theta ** 3)
    out[2] = _series_or(s, s_small, series, 2, (theta * sine - 2 * versine) / (2 * theta ** 4))
    out[3] = _series_or(s, s_small, series, 3, (versine * theta - 3 * (theta - sine)) / (2 * theta ** 5))


@njit(cache=True, nogil=True)
def _rotation_vector_jet(table, k, dt, r, dr, ddr, p, R, E):
    """r, r', r'' (3,), p rows (3, 3) and ``R_k exp(hat(r))`` (9,) of piece ``k`` at ``dt``."""
    for a in range(3):
        base = 9 + 5 * a
        value = table[k, base + 4]
        first = table[k, base + 4] * 5.0
        second = table[k, base + 4] * 5.0 * 4.0
        for q in range(3, -1, -1):
            value = value * dt + table[k, base + q]
            first = first * dt + table[k, base + q] * (q + 1.0)
            if q >= 1:
                second = second * dt + table[k, base + q] * (q + 1.0) * q
        r[a] = value * dt
        dr[a] = first
        ddr[a] = second
        base = 24 + 4 * a
        p[0, a] = ((table[k, base + 3] * dt + table[k, base + 2]) * dt + table[k, base + 1]) * dt \
            + table[k, base]
        p[1, a] = (table[k, base + 3] * 3.0 * dt + table[k, base + 2] * 2.0) * dt + table[k, base + 1]
        p[2, a] = table[k, base + 3] * 6.0 * dt + table[k, base + 2] * 2.0
    s = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    theta = np.sqrt(s)
    if theta == 0.0:
        A = 1.0
        half = 1.0
    else:
        A = np.sin(theta) / theta
        half = np.sin(0.5 * theta) / (0.5 * theta)
    Bc = 0.5 * half * half
    diagonal = 1.0 - Bc * s
    E[0] = diagonal + Bc * r[0] * r[0]
    E[4] = diagonal + Bc * r[1] * r[1]
    E[8] = diagonal + Bc * r[2] * r[2]
    xy, xz, yz = Bc * r[0] * r[1], Bc * r[0] * r[2], Bc * r[1] * r[2]
    E[1], E[3] = xy - A * r[2], xy + A * r[2]
    E[2], E[6] = xz + A * r[1], xz - A * r[1]
    E[5], E[7] = yz - A * r[0], yz + A * r[0]
    for a in range(3):
        for b in range(3):
            R[3 * a + b] = table[k, 3 * a] * E[b] + table[k, 3 * a + 1] * E[3 + b] + table[k, 3 * a + 2] * E[6 + b]


@njit(cache=True, nogil=True)
def rotation_vector_rates(t, breaks, table, series, s_small, order, world, inverse, out1, out2):
    """Rates of the minimum-acceleration curve ``R_k exp(hat(r(dt)))`` with a cubic translation.

    ``t`` already wrapped into a closed loop's period; ``table`` (P, 36):
    ``R_k`` (9), the coefficients of ``dt^1 .. dt^5`` of ``r`` (3 x 5), of
    ``dt^0 .. dt^3`` of ``p`` (3 x 4); ``series`` (4, L): the Taylor series
    in ``s`` of ``b, c, db/ds, dc/ds`` (ascending, zero-padded), used below
    ``s_small``.
    """
    r, dr, ddr = np.empty(3), np.empty(3), np.empty(3)
    r_dr, r_r_dr, r_ddr, r_r_ddr, dr_r_dr = np.empty(3), np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    w, alpha = np.empty(3), np.zeros(3)
    coefficients = np.empty(4)
    p = np.empty((3, 3))
    R = np.empty(9)
    E = np.empty(9)
    k = 0
    for i in range(t.size):
        k = _segment(breaks, t[i], k)
        _rotation_vector_jet(table, k, t[i] - breaks[k], r, dr, ddr, p, R, E)
        s = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
        ds = 2 * (r[0] * dr[0] + r[1] * dr[1] + r[2] * dr[2])
        _jacobian_coefficients(s, s_small, series, coefficients)
        b, c = coefficients[0], coefficients[1]
        _cross(r, dr, r_dr)
        _cross(r, r_dr, r_r_dr)
        for a in range(3):
            w[a] = dr[a] - b * r_dr[a] + c * r_r_dr[a]
        if order == 2:
            db, dc = coefficients[2] * ds, coefficients[3] * ds
            _cross(r, ddr, r_ddr)
            _cross(r, r_ddr, r_r_ddr)
            _cross(dr, r_dr, dr_r_dr)
            for a in range(3):
                alpha[a] = ddr[a] - b * r_ddr[a] + c * r_r_ddr[a] - db * r_dr[a] + dc * r_r_dr[a] \
                    + c * dr_r_dr[a]
        _store(R, p, w, alpha, order, world, inverse, out1, out2, i)
