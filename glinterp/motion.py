"""Kinematics of a rigid motion ``M(t)``: angular and linear velocity and acceleration,
the inverse motion, and the paper's cost functionals (section 8, (13) and (14)).

Frames. With ``M = [[R, p], [0, 1]]``:

* ``frame="world"``: ``omega = vee(R' R^T)`` (the spatial angular velocity);
* ``frame="body"``: ``omega = vee(R^T R')``, the paper's left-invariant field (9).

In both frames the linear part is ``v = dp/dt``, the velocity of the
translation column in world coordinates. Since ``R' = R hat(omega_body)``,
``omega_world = R omega_body`` and ``d omega_world/dt = R d omega_body/dt`` (the
term ``R hat(omega) omega`` vanishes): the two frames' angular accelerations
have equal norms. Their second derivatives differ
(``d2 omega_world/dt2 = R (d2 omega_body/dt2 + omega_body x d omega_body/dt)``),
so the jerk cost names its frame.
"""

from typing import Callable, NamedTuple, Sequence

import numpy as np

from ._checks import as_float_array, as_real_array
from .errors import CostConvergenceError, GlinterpError, SingularSetError, first_singular

__all__ = ["angular_jet", "inverse_jet", "Cost", "cost", "COST_KINDS", "FRAMES"]

FRAMES = ("world", "body")

#: Cost kind -> the derivative order it integrates.
COST_KINDS = {"distance": 1, "acceleration": 2, "jerk": 3}


def _check_frame(frame):
    if not isinstance(frame, str):
        raise TypeError(f"frame must be a str, 'world' or 'body', got {type(frame).__name__} {frame!r}")
    if frame not in FRAMES:
        raise GlinterpError(f"frame must be 'world' or 'body', got {frame!r}")
    return frame


def _vee_skew_part(X):
    """``vee((X - X^T) / 2)`` of (n, 3, 3), shape (n, 3)."""
    return 0.5 * np.stack([X[:, 2, 1] - X[:, 1, 2], X[:, 0, 2] - X[:, 2, 0],
                           X[:, 1, 0] - X[:, 0, 1]], axis=-1)


@np.errstate(over="ignore", invalid="ignore")     # an overflow is the check's clear error
def angular_jet(jet: Sequence[np.ndarray], *, frame: str = "world", check: bool = True) -> list:
    """Angular and linear velocity (and higher derivatives) of a pose jet.

    Parameters
    ----------
    jet : sequence of ndarray, each shape (n, 4, 4)
        ``[M, M', M'', M''']`` (two to four entries): a rigid motion and its
        time derivatives, as a curve's ``derivatives(t, order)`` returns.
    frame : {"world", "body"}
        See the module docstring.
    check : bool
        Check that the entries and the results are finite (an overflow is an
        error). The library's own rate paths pass False: they check the rates
        they return instead (an overflow there names its ``t``).

    Returns
    -------
    list of ndarray, each shape (n, 6)
        Entry ``k - 1`` is ``[omega^(k-1), p^(k)]``, for ``k = 1 .. len(jet) - 1``:
        ``[omega, v]``, ``[d omega/dt, d2p/dt2]``, ``[d2 omega/dt2, d3p/dt3]``.

    Raises
    ------
    TypeError
        ``jet`` not a sequence of arrays, or entries that are not real numbers.
    GlinterpError
        Not 2 to 4 arrays of one shape (n, 4, 4), or (with ``check``) entries
        not finite.

    Notes
    -----
    World: ``omega = vee(R' R^T)``, ``omega' = vee(R'' R^T)`` (``R' R'^T`` is
    symmetric), ``omega'' = vee(R''' R^T + R'' R'^T)``. Body: ``omega =
    vee(R^T R')``, ``omega' = vee(R^T R'')``, ``omega'' = vee(R^T R''' + R'^T
    R'')``. ``vee`` is taken of the skew part, so rounding in ``R`` does not
    leak a symmetric part into the result.

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp.motion import angular_jet
    >>> M, dM = np.eye(4)[None], np.zeros((1, 4, 4))
    >>> dM[0, 1, 0], dM[0, 0, 1], dM[0, 0, 3] = 2.0, -2.0, 5.0   # turn about z, move along x
    >>> angular_jet([M, dM])[0].tolist()
    [[0.0, 0.0, 2.0, 5.0, 0.0, 0.0]]
    """
    _check_frame(frame)
    jet = _checked_jet(jet, 2, check)
    R = [m[:, :3, :3] for m in jet]
    p = [m[:, :3, 3] for m in jet]
    if frame == "world":
        Rt = np.swapaxes(R[0], -1, -2)
        products = [R[1] @ Rt]
        if len(jet) > 2:
            products.append(R[2] @ Rt)
        if len(jet) > 3:
            products.append(R[3] @ Rt + R[2] @ np.swapaxes(R[1], -1, -2))
    else:
        Rt = np.swapaxes(R[0], -1, -2)
        products = [Rt @ R[1]]
        if len(jet) > 2:
            products.append(Rt @ R[2])
        if len(jet) > 3:
            products.append(Rt @ R[3] + np.swapaxes(R[1], -1, -2) @ R[2])
    return _finite(check, [np.concatenate([_vee_skew_part(X), v], axis=-1) for X, v in zip(products, p[1:])])


def _finite(check, results):
    """``results``, unless ``check`` and one of them overflowed float64 (the clear error)."""
    if check and not all(np.isfinite(r).all() for r in results):
        raise GlinterpError("the jet's rates overflow float64: its entries are too large for their products")
    return results


def _checked_jet(jet, least, finite):
    """``jet`` as ``least`` to 4 float64 arrays of one shape (n, 4, 4), finite if ``finite``,
    or the error that says what is wrong."""
    if isinstance(jet, np.ndarray) or not isinstance(jet, Sequence):
        raise TypeError(f"jet must be a sequence of arrays [M, M', ...], each (n, 4, 4), got {type(jet).__name__}")
    if not least <= len(jet) <= 4:
        raise GlinterpError(f"jet must hold {least} to 4 arrays [M, M', ...], got {len(jet)}")
    convert = as_float_array if finite else as_real_array
    arrays = [convert(m, f"jet[{k}]", (4, 4)) for k, m in enumerate(jet)]
    shape = arrays[0].shape
    if len(shape) != 3 or any(m.shape != shape for m in arrays):
        raise GlinterpError(f"jet must hold arrays of one shape (n, 4, 4), got shapes {[m.shape for m in arrays]}")
    return arrays


@np.errstate(over="ignore", invalid="ignore")     # an overflow is the check's clear error
def inverse_jet(jet: Sequence[np.ndarray], *, check: bool = True) -> list:
    """The jet of ``M(t)^{-1}`` from the jet of ``M(t)`` (for ``interpolate_inverse``).

    Parameters
    ----------
    jet : sequence of ndarray, each shape (n, 4, 4)
        ``[N, N', ...]`` (one to four entries), ``N`` rigid.
    check : bool
        As for :func:`angular_jet`.

    Returns
    -------
    list of ndarray, each shape (n, 4, 4)
        ``[M, M', ...]`` with ``M = N^{-1}``, ``X_k = N^(k)``:
        ``M' = -M X_1 M``, ``M'' = 2 M X_1 M X_1 M - M X_2 M``,
        ``M''' = -6 (M X_1)^3 M + 3 M X_2 M X_1 M + 3 M X_1 M X_2 M - M X_3 M``
        (differentiating ``M N = I``). ``M`` itself is the rigid inverse
        ``[[R^T, -R^T p], [0, 1]]``.

    Raises
    ------
    TypeError, GlinterpError
        As :func:`angular_jet` (one to four arrays).

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp.motion import inverse_jet
    >>> N, dN = np.eye(4)[None], np.zeros((1, 4, 4))
    >>> dN[0, 0, 3] = 1.0                    # moving along x at unit speed
    >>> float(inverse_jet([N, dN])[1][0, 0, 3])
    -1.0
    """
    jet = _checked_jet(jet, 1, check)
    N = jet[0]
    Rt = np.swapaxes(N[:, :3, :3], -1, -2)
    M = np.zeros(N.shape)
    M[:, :3, :3] = Rt
    M[:, :3, 3] = -np.einsum("nij,nj->ni", Rt, N[:, :3, 3])
    M[:, 3, 3] = 1.0
    out = [M]
    X = [None] + list(jet[1:])
    if len(jet) > 1:
        MX1 = M @ X[1]
        out.append(-(MX1 @ M))
    if len(jet) > 2:
        MX2 = M @ X[2]
        MX1M = MX1 @ M
        out.append(2.0 * (MX1 @ MX1M) - MX2 @ M)
    if len(jet) > 3:
        MX2M = MX2 @ M
        out.append(-6.0 * (MX1 @ (MX1 @ MX1M)) + 3.0 * (MX2 @ MX1M) + 3.0 * (MX1 @ MX2M)
                   - (M @ X[3]) @ M)
    return _finite(check, out)


class Cost(NamedTuple):
    """A cost functional split into its rotation and translation parts.

    What :meth:`glinterp.Interpolator.cost` and :func:`cost` return.

    Examples
    --------
    >>> from glinterp import Cost, paper_interpolator
    >>> Cost(rotation=1.5, translation=2.0).total
    3.5
    >>> cost = paper_interpolator("natural").cost("acceleration")
    >>> round(cost.rotation), round(cost.translation, 6)
    (1555, 1123.2)
    """

    rotation: float
    translation: float

    @property
    def total(self) -> float:
        """``rotation + translation`` (the paper's metric with unit weights)."""
        return self.rotation + self.translation


# Gauss-Legendre nodes per subinterval: exact for polynomials of degree 19.
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(10)
_MAX_LEVELS = 60
_MAX_INTERVALS = 1 << 14
_RTOL = 1e-11
_FLOOR = 1e-13
# A piece of length h whose integrand is sampled at times rounded by r moves by about
# (a few) r / h of its integral: that much disagreement is rounding, not a lack of
# subdivision (key times with a large offset, e.g. Unix timestamps, make r large).
_JITTER = 10.0


def cost(derivatives: Callable, breaks: Sequence[float], *, kind: str = "acceleration",
         frame: str = "body", resolution: float | None = None) -> Cost:
    """The cost functional of a rigid motion, by adaptive Gauss-Legendre quadrature.

    Parameters
    ----------
    derivatives : callable
        ``derivatives(t, order)`` -> list of ``order + 1`` arrays (n, 4, 4),
        ``[M, M', ...]`` at the parameters ``t`` (n,): the SE(3) curve
        protocol. Only called at points strictly inside the segments.
    breaks : sequence of float, shape (S + 1,)
        Increasing segment bounds: where the motion may be non-smooth (key
        times). The integral runs over ``[breaks[0], breaks[-1]]``.
    kind : {"acceleration", "distance", "jerk"}
        ``"distance"`` (paper (13)): ``int |omega| dt`` and ``int |dp/dt| dt``;
        ``"acceleration"`` (paper (14)): ``int |d omega/dt|^2 dt`` and
        ``int |d2p/dt2|^2 dt``; ``"jerk"``: ``int |d2 omega/dt2|^2 dt`` and
        ``int |d3p/dt3|^2 dt`` (needs third derivatives from ``derivatives``).
    frame : {"body", "world"}
        Frame of ``omega`` for the jerk (the other kinds are the same in both
        frames). Default the body frame, the paper's left-invariant field.
    resolution : float, optional
        How finely ``derivatives`` resolves its ``t``: the rounding of the times
        it evaluates at. Default ``np.spacing`` of the largest ``|breaks|``;
        larger when ``derivatives`` maps ``t`` onto a time of its own (a piece of
        length ``h`` is then accepted to ``10 * resolution / h`` of its integral,
        the most its sampling can tell apart).

    Returns
    -------
    Cost
        ``Cost(rotation, translation)``; ``.total`` is their sum. Rotations
        are measured in the bi-invariant metric (``|omega|``, i.e. W = I),
        whatever metric a projection used to build the curve.

    Raises
    ------
    TypeError
        ``breaks`` not real numbers.
    GlinterpError
        On an unknown ``kind``, fewer than two breaks or ones not finite, or a
        bad ``resolution``.
    CostConvergenceError
        If the quadrature does not converge (the motion passes through a point
        where its derivative is unbounded, e.g. the singular set of a
        projection); its ``t`` says where.

    Notes
    -----
    Each segment is integrated with 10-point Gauss-Legendre on itself and on
    its two halves; where the two disagree by more than ``1e-11`` of the
    finer sum (the integrands are non-negative, so this bounds the relative
    error of the total), the halves are subdivided again, all subintervals of a level in one vectorized
    call. The error estimate of the accepted (finer) sums is far below that
    (measured against ``scipy.integrate.quad`` in the tests: < 1e-9 relative).
    A part whose integral is zero up to rounding (a geodesic's acceleration)
    is accepted at ``1e-13`` of the integral of ``|M^(k)|_F^p`` (``k`` the
    order, ``p`` the power of the kind), the level at which rounding in the
    derivatives themselves dominates. A
    curve with velocity jumps at the keys (geodesic, cardinal with
    discontinuous second derivatives) is integrated inside its segments only:
    the geodesic's true acceleration cost, with its velocity jumps, is
    infinite, and this returns the sum over segments.

    Examples
    --------
    A turn ``R(t) = exp(a t^2 e_z)``: ``omega = 2 a t``, so ``int_0^1 |omega'|^2
    = 4 a^2``.

    >>> import numpy as np
    >>> from glinterp.motion import cost
    >>> from glinterp import hat, so3_exp
    >>> E = hat([0.0, 0.0, 1.0])
    >>> def turn(t, order, a=1.5):
    ...     M = np.zeros((t.size, 4, 4)); M[:, 3, 3] = 1.0
    ...     M[:, :3, :3] = so3_exp(np.outer(a * t * t, [0.0, 0.0, 1.0]))
    ...     dM, ddM = np.zeros_like(M), np.zeros_like(M)
    ...     dM[:, :3, :3] = M[:, :3, :3] @ E * (2 * a * t)[:, None, None]
    ...     ddM[:, :3, :3] = M[:, :3, :3] @ (2 * a * E + (2 * a * t)[:, None, None] ** 2 * E @ E)
    ...     return [M, dM, ddM][: order + 1]
    >>> round(cost(turn, [0.0, 1.0]).rotation, 12)
    9.0
    """
    if not isinstance(kind, str):
        raise TypeError(f"kind must be a str, got {type(kind).__name__} {kind!r}")
    if kind not in COST_KINDS:
        raise GlinterpError(f"kind must be one of {', '.join(map(repr, COST_KINDS))}, got {kind!r}")
    _check_frame(frame)
    breaks = as_float_array(breaks, "breaks")
    if breaks.ndim != 1 or breaks.size < 2 or not np.all(np.diff(breaks) > 0):
        raise GlinterpError(f"breaks must be at least 2 strictly increasing times, got {breaks!r}")
    if resolution is None:
        resolution = float(np.spacing(np.abs(breaks[[0, -1]]).max()))
    elif not (isinstance(resolution, (int, float)) and 0.0 <= resolution < np.inf):
        raise GlinterpError(f"resolution must be a finite number >= 0, got {resolution!r}")
    order = COST_KINDS[kind]

    def integrand(t):
        jet = derivatives(t, order)
        rates = angular_jet(jet, frame=frame)[order - 1]
        # The sizes of the derivative itself, rotation block and translation apart, whose
        # rounding (~1e-16 of them) is the noise floor of each part of the integrand: the
        # tolerance never asks for less (and a large translation loosens no rotation).
        block = jet[order][:, :3, :3]
        column = jet[order][:, :3, 3]
        sizes = (np.einsum("nij,nij->n", block, block), np.einsum("ni,ni->n", column, column))
        if kind == "distance":
            return (np.linalg.norm(rates[:, :3], axis=-1), np.linalg.norm(rates[:, 3:], axis=-1),
                    np.sqrt(sizes[0]), np.sqrt(sizes[1]))
        return (np.einsum("ni,ni->n", rates[:, :3], rates[:, :3]),
                np.einsum("ni,ni->n", rates[:, 3:], rates[:, 3:])) + sizes

    return Cost(*_adaptive_quadrature(integrand, breaks, resolution))


def _gauss_legendre(integrand, a, b):
    """10-point rule on each [a_i, b_i] and on both halves: (coarse (4, m), fine (4, m))."""
    mid = 0.5 * (a + b)
    lo = np.concatenate([a, a, mid])
    hi = np.concatenate([b, mid, b])
    half = 0.5 * (hi - lo)
    t = ((lo + hi) * 0.5)[:, None] + half[:, None] * _GL_NODES[None, :]
    values = np.stack(integrand(t.reshape(-1)))                       # (4, 3m * 10)
    sums = values.reshape(values.shape[0], -1, _GL_NODES.size) @ _GL_WEIGHTS * half  # (4, 3m)
    m = a.size
    return sums[:, :m], sums[:, m:2 * m] + sums[:, 2 * m:]


def _adaptive_quadrature(integrand, breaks, resolution):
    """Integrals of the first two components of ``integrand`` over [breaks[0], breaks[-1]].

    The third and fourth components are the sizes of the derivatives the first
    two are made of; ``_FLOOR`` times their integrals are absolute tolerances
    below which the integrand's own rounding makes more subdivision pointless,
    as is a disagreement of ``_JITTER * resolution / h`` on a piece of length h,
    and so is ``_RTOL`` of the whole integral's estimate, shared by length (a
    piece whose integral is 1e-22 of it need not agree to 1e-11 of itself). A
    divergence is reported at the piece that disagrees most, relative to what it
    is allowed.
    """
    span = breaks[-1] - breaks[0]
    a, b = breaks[:-1], breaks[1:]
    accepted = np.zeros(2)
    floor = None
    where = float(0.5 * (breaks[0] + breaks[-1]))
    # The limit is on subdivision: a curve of more key segments than _MAX_INTERVALS
    # still gets each of them, and room to halve them (they were refused unseen).
    most = max(_MAX_INTERVALS, 4 * a.size)
    for _ in range(_MAX_LEVELS):
        if a.size > most:
            break
        try:
            coarse, fine = _gauss_legendre(integrand, a, b)
        except SingularSetError:      # a node right on it: no derivative there at all
            # Each node's integrand is its own, so a piece raises if one of its nodes does.
            first = first_singular(a.size, lambda lo, hi: _gauss_legendre(integrand, a[lo:hi], b[lo:hi]))
            where = float(0.5 * (a[first] + b[first]))
            break
        finite = np.all(np.isfinite(fine), axis=0)
        if not finite.all():
            first = int(np.flatnonzero(~finite)[0])
            where = float(0.5 * (a[first] + b[first]))
            break
        if floor is None:
            floor = _FLOOR * np.abs(fine[2:]).sum(axis=1)[:, None]
        # The integrands are non-negative, so a relative error of _RTOL on every
        # accepted piece, and _RTOL of the estimate shared by length, are at most
        # 2 _RTOL of the total.
        estimate = (accepted + np.abs(fine[:2]).sum(axis=1))[:, None]
        share = ((b - a) / span)[None, :]
        allowed = ((_RTOL + _JITTER * resolution / (b - a))[None, :] * np.abs(fine[:2])
                   + (floor + _RTOL * estimate) * share)
        excess = np.max(np.abs(fine[:2] - coarse[:2]) / np.maximum(allowed, np.finfo(float).tiny), axis=0)
        done = excess <= 1.0
        accepted += fine[:2, done].sum(axis=1)
        if done.all():
            return float(accepted[0]), float(accepted[1])
        worst = int(np.argmax(excess))
        where = float(0.5 * (a[worst] + b[worst]))
        a, b = a[~done], b[~done]
        mid = 0.5 * (a + b)
        a, b = np.concatenate([a, mid]), np.concatenate([mid, b])
        order = np.argsort(a)
        a, b = a[order], b[order]
    raise CostConvergenceError(
        "the cost integral does not converge: the motion's derivatives are unbounded near "
        f"t = {where:.9g} (a projected curve passing through its singular set); "
        "add a key there or use another method", t=where)
