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

All three write through :func:`glinterp.kernels.rate_rows`: from the pose ``(R, p)``, ``p'``,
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

from .kernels import (BLOCK, bernstein_log_weights, bezier_block_rates, geodesic_block_rates, polar_block,
                      projection_rates, rate_rows, rotation_vector_block_rates)

__all__ = ["bezier_rates", "geodesic_rates", "rotation_vector_rates"]

# As the rate kernels of glinterp/kernels.py: no division checks (error_model="numpy":
# IEEE results, not ZeroDivisionError branches in every loop), and every operation
# rounded on its own (no contraction: see kernels.py's _RATE_OPTIONS).
_OPTIONS = dict(cache=True, nogil=True, error_model="numpy")
_INLINE = dict(_OPTIONS, inline="always")

@njit(**_INLINE)
def _store_rates(out1, out2, i, first, second, order):
    """Row ``i`` of ``out1`` (and of ``out2`` for order 2) <- the 6-tuples ``first``, ``second``."""
    for a in range(6):
        out1[i, a] = first[a]
    if order == 2:
        for a in range(6):
            out2[i, a] = second[a]


@njit(**_INLINE)
def _project_rates_into(Q, rows, order, world, inverse, out1, out2, i):
    """Rows ``i`` of ``out1`` (``out2``) of the projected curve with polar factor ``Q`` and ambient
    jet ``rows`` (3, 12); False on the projection's singular set."""
    B0 = (rows[0, 0], rows[0, 1], rows[0, 2], rows[0, 3], rows[0, 4], rows[0, 5], rows[0, 6], rows[0, 7],
          rows[0, 8])
    B1 = (rows[1, 0], rows[1, 1], rows[1, 2], rows[1, 3], rows[1, 4], rows[1, 5], rows[1, 6], rows[1, 7],
          rows[1, 8])
    B2 = (rows[2, 0], rows[2, 1], rows[2, 2], rows[2, 3], rows[2, 4], rows[2, 5], rows[2, 6], rows[2, 7],
          rows[2, 8])
    fine, w, alpha = projection_rates(Q, B0, B1, B2, order)
    if not fine:
        return False
    first, second = rate_rows(Q, (rows[0, 9], rows[0, 10], rows[0, 11]), (rows[1, 9], rows[1, 10], rows[1, 11]),
                               (rows[2, 9], rows[2, 10], rows[2, 11]), w, alpha, world, inverse)
    _store_rates(out1, out2, i, first, second, order)
    return True


@njit(**_OPTIONS)
def _bernstein(s, degree, factors, d, logarithmic, w):
    """Bernstein weights ``C(degree, j) s^j (1 - s)^(degree - j)`` into ``w[:degree + 1]``;
    ``factors[d]`` holds the binomials, or their logarithms when ``logarithmic``."""
    count = degree + 1
    if logarithmic:
        bernstein_log_weights(s, factors[d, :count], w[:count])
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


@njit(**_OPTIONS)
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

    Up to 64 control points (no weight in logarithms) the block-layout kernel of
    :func:`glinterp.kernels.bezier_block_rates` does it, vectorised across samples;
    beyond, this loop works per sample.
    """
    if not logarithmic[:order + 1].any():
        return bezier_block_rates(t, breaks, table, degrees, factors, order, world, inverse, out1, out2,
                                  rejected)
    X = np.empty((9, BLOCK))
    ok = np.ones(BLOCK, dtype=np.bool_)
    weights = np.empty(table.shape[2])
    rows = np.zeros((3, 12))
    for start in range(0, t.size, BLOCK):
        m = min(BLOCK, t.size - start)
        for j in range(m):
            s = min(max((t[start + j] - breaks[0]) / (breaks[1] - breaks[0]), 0.0), 1.0)
            _bernstein(s, degrees[0], factors, 0, logarithmic[0], weights)
            for e in range(9):
                total = 0.0
                for c in range(degrees[0] + 1):
                    total += table[0, e, c] * weights[c]
                X[e, j] = total
        polar_block(X, ok, m)
        for j in range(m):
            i = start + j
            rejected[i] = not ok[j]
            if not ok[j]:
                continue
            s = min(max((t[i] - breaks[0]) / (breaks[1] - breaks[0]), 0.0), 1.0)
            # The weights of the highest derivative's degree, then each lower order's by raising
            # the degree (w_j <- (1 - s) w_j + s w_(j-1)), as de Casteljau's algorithm does.
            degree = degrees[order]
            _bernstein(s, degree, factors, order, logarithmic[order], weights)
            for d in range(order, -1, -1):
                if logarithmic[d]:
                    degree = degrees[d]
                    _bernstein(s, degree, factors, d, True, weights)
                while degree < degrees[d]:
                    degree += 1
                    weights[degree] = s * weights[degree - 1]
                    for c in range(degree - 1, 0, -1):
                        weights[c] = (1.0 - s) * weights[c] + s * weights[c - 1]
                    weights[0] *= 1.0 - s
                for e in range(12):
                    total = 0.0
                    for c in range(degree + 1):
                        total += table[d, e, c] * weights[c]
                    rows[d, e] = total
            Q = (X[0, j], X[1, j], X[2, j], X[3, j], X[4, j], X[5, j], X[6, j], X[7, j], X[8, j])
            if not _project_rates_into(Q, rows, order, world, inverse, out1, out2, i):
                return i
    return -1


@njit(**_OPTIONS)
def geodesic_rates(t, breaks, table, angles, omegas, order, world, inverse, out1, out2):
    """Rates of the piecewise geodesic (``GeodesicCurve``'s layout).

    ``table`` (S, 12, 4): rows 0..2 the translation, 3..11 the rotation
    entries, on the basis ``[1, sin(u theta), 1 - cos(u theta), u]``;
    ``angles`` (S,) ``theta_k``; ``omegas`` (S, 3) ``log(R_k^T R_{k+1})``. In the
    block layout of :func:`glinterp.kernels.geodesic_block_rates`, vectorised
    across samples.
    """
    geodesic_block_rates(t, breaks, table, angles, omegas, order, world, inverse, out1, out2)


@njit(**_OPTIONS)
def rotation_vector_rates(t, breaks, table, series, s_small, order, world, inverse, out1, out2):
    """Rates of the minimum-acceleration curve ``R_k exp(hat(r(dt)))`` with a cubic translation.

    ``t`` already wrapped into a closed loop's period; ``table`` (P, 36, 1),
    the pose kernel's: ``R_k`` (9), the coefficients of ``dt^1 .. dt^5`` of
    ``r`` (3 x 5), of ``dt^0 .. dt^3`` of ``p`` (3 x 4); ``series``: four
    tuples, the Taylor series in ``s`` of ``b, c, db/ds, dc/ds`` (ascending),
    used below ``s_small``. In the block layout of
    :func:`glinterp.kernels.rotation_vector_block_rates`, vectorised across samples.
    """
    rotation_vector_block_rates(t, breaks, table, series, s_small, order, world, inverse, out1, out2)
