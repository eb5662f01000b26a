"""Analytic time derivatives of the SVD projection onto SO(3), determinant fix included.

For an ambient curve ``B(t) = A(t) W`` (``A`` the 3x3 rotation block of the
ambient matrix, ``W`` the metric) the projection is the closest rotation
``Q = U diag(1, 1, det(U V^T)) V^T`` of ``B = U Sigma V^T`` (``docs/errata.md``:
plain ``U V^T`` is a reflection when ``det B < 0``). It is characterised by

    S = Q^T B  symmetric,  with eigenvalues  sigma_1, sigma_2, d sigma_3,
    d = sign(det B),

so that ``Q^T B - B^T Q = 0`` along the curve. Differentiating that identity
order by order gives every derivative of ``Q`` in closed form.

Taylor coefficients. Write ``B(t0 + h) = sum_k B_k h^k`` (``B_k = B^(k) / k!``),
``C_k = Q^T B_k`` (``C_0 = S``) and ``Q(t0 + h) = Q (I + sum_k P_k h^k)``.
Orthogonality of ``I + sum P_k h^k`` fixes the symmetric part of each ``P_k``:
``P_k = Omega_k - N_k / 2`` with ``Omega_k`` skew and
``N_k = sum_{i=1}^{k-1} P_i^T P_{k-i}``. The order-``k`` coefficient of
``(I + sum P_i h^i)^T (S + sum C_j h^j)`` must be symmetric, which is

    S Omega_k + Omega_k S = R_k - R_k^T,
    R_k = C_k + sum_{i=1}^{k-1} P_i^T C_{k-i} - N_k S / 2.

At ``k = 1`` this is the classical ``S Omega + Omega S = Q^T B' - B'^T Q``
with ``Q' = Q Omega``. For skew ``Omega = hat(w)`` and symmetric ``S``,
``S hat(w) + hat(w) S = hat((tr(S) I - S) w)``, so

    w_k = (tr(S) I - S)^{-1} vee(R_k - R_k^T),     Q^(k) = k! Q P_k.

``tr(S) I - S`` has eigenvalues ``sigma_2 + d sigma_3``, ``sigma_1 + d sigma_3``,
``sigma_1 + sigma_2``: it is singular exactly where the closest rotation is not
unique (``sigma_2 + d sigma_3 = 0``), and the derivatives grow like the inverse
of that margin near it (see :mod:`glinterp.singular_set`).

References: Higham, *Functions of Matrices* (SIAM 2008), chapter 8 (the polar
decomposition and its perturbation); Belta & Kumar, IEEE Trans. Robotics and
Automation 18(3), 2002 (the projection).
"""

import math

import numpy as np

from ._checks import as_float_array
from .errors import GlinterpError, SingularSetError
from .projection import project_so3

__all__ = ["projection_jet", "rotation_jet_soa", "MAX_ORDER"]

#: Highest derivative order :func:`projection_jet` computes (jerk needs 3).
MAX_ORDER = 3


def projection_jet(B, dB, ddB=None, dddB=None, *, Q=None) -> tuple:
    """The projection onto SO(3) of a matrix curve and its first time derivatives.

    Parameters
    ----------
    B : array_like, shape (..., 3, 3)
        The ambient matrices ``A(t) W`` at the parameters of interest.
    dB, ddB, dddB : array_like, shape (..., 3, 3)
        Their first, second and third time derivatives; give the leading ones
        only (``ddB`` without ``dB`` is an error).
    Q : array_like, shape (..., 3, 3), optional
        The projection of ``B`` if already computed (e.g. by the fast Newton
        path of the curve writer); computed with :func:`~glinterp.project_so3`
        otherwise.

    Returns
    -------
    tuple of ndarray, each shape (..., 3, 3)
        ``(Q, dQ)``, ``(Q, dQ, ddQ)`` or ``(Q, dQ, ddQ, dddQ)``, one entry
        more than the derivatives given, from the recursion in the module
        docstring.

    Raises
    ------
    GlinterpError
        If shapes disagree, a value is not finite, or some ``B`` lies on the
        singular set (``sigma_2 + sign(det B) sigma_3 = 0`` to working
        precision), where the projection is not differentiable.

    Examples
    --------
    A constant-rate turn about z, ``B(t) = 2 Rz(t)``: ``Q = Rz(t)`` and
    ``Q' = Rz(t) hat(e_z)``.

    >>> import numpy as np
    >>> from glinterp.polar_derivatives import projection_jet
    >>> c, s = np.cos(0.3), np.sin(0.3)
    >>> B = 2 * np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    >>> dB = 2 * np.array([[-s, -c, 0], [c, -s, 0], [0, 0, 0]])
    >>> Q, dQ = projection_jet(B, dB)
    >>> np.allclose(Q, B / 2), np.allclose(dQ, dB / 2)
    (True, True)
    """
    given = [B, dB] + [d for d in (ddB, dddB)]
    names = ["B", "dB", "ddB", "dddB"]
    while given[-1] is None:
        given.pop()
    if any(d is None for d in given):
        missing = names[[d is None for d in given].index(True)]
        raise GlinterpError(f"{missing} is needed: give the derivatives in order (dB, ddB, dddB)")
    arrays = [as_float_array(d, name, (3, 3)) for d, name in zip(given, names)]
    shape = arrays[0].shape
    for array, name in zip(arrays[1:], names[1:]):
        if array.shape != shape:
            raise GlinterpError(f"{name} must have the shape of B, {shape}, got {array.shape}")
    flat = [a.reshape(-1, 3, 3) for a in arrays]
    if Q is None:
        Qf = project_so3(flat[0])
    else:
        Q = as_float_array(Q, "Q", (3, 3))
        if Q.shape != shape:
            raise GlinterpError(f"Q must have the shape of B, {shape}, got {Q.shape}")
        Qf = Q.reshape(-1, 3, 3)
    jet = rotation_jet_flat(Qf, flat)
    return tuple(j.reshape(shape) for j in jet)


def rotation_jet_flat(Q, B):
    """The recursion on validated stacks: ``Q`` (n, 3, 3), ``B`` list of (n, 3, 3).

    ``B[0]`` is the matrix, ``B[k]`` its k-th derivative; returns
    ``[Q, Q', ...]`` with ``len(B)`` entries (row-per-matrix layout around
    :func:`rotation_jet_soa`).
    """
    soa = [np.ascontiguousarray(np.transpose(X, (1, 2, 0))) for X in B]
    derivatives, _, _ = rotation_jet_soa(np.ascontiguousarray(np.transpose(Q, (1, 2, 0))), soa)
    return [Q] + [np.transpose(D, (2, 0, 1)) for D in derivatives[1:]]


def rotation_jet_soa(Q, B):
    """The recursion in structure-of-arrays layout: one (3, 3, m) array per matrix stack.

    Parameters
    ----------
    Q : ndarray, shape (3, 3, m)
        The projections of ``B[0]``.
    B : list of ndarray, each shape (3, 3, m)
        ``[B, B', ...]``, up to :data:`MAX_ORDER` derivatives.

    Returns
    -------
    derivatives : list of ndarray, each shape (3, 3, m)
        ``[Q, Q', ...]``, as many as ``B``.
    w : list of ndarray, each shape (3, m)
        ``[None, w_1, w_2, ...]``, the skew parts ``Omega_k = hat(w_k)`` of the
        Taylor coefficients: the body angular velocity is ``w_1`` and its
        derivative ``2 w_2`` (``vee(Q^T Q'') = vee(2 P_2)``, ``N_2`` being
        symmetric).
    P : list of ndarray
        ``[None, P_1, P_2, ...]``, the Taylor coefficients ``Q^T Q^(k) / k!``.
    """
    order = len(B) - 1
    S = _tmul(Q, B[0])
    S += np.transpose(S, (1, 0, 2))
    S *= 0.5
    solve = _skew_solver(S)
    C = [None] + [_tmul(Q, B[k]) * (1.0 / math.factorial(k)) for k in range(1, order + 1)]
    P = [None]
    w = [None]
    out = [Q]
    for k in range(1, order + 1):
        R = C[k].copy()
        N = None
        for i in range(1, k):
            R += _tmul(P[i], C[k - i])
            term = _tmul(P[i], P[k - i])
            N = term if N is None else N + term
        if N is not None:
            R -= 0.5 * _mul(N, S)
        wk = solve(_vee_of_difference(R))
        Pk = _hat_soa(wk)
        if N is not None:
            Pk -= 0.5 * N
        P.append(Pk)
        w.append(wk)
        out.append(_mul(Q, Pk) * float(math.factorial(k)))
    return out, w, P


def _mul(X, Y):
    """``X @ Y`` per sample, (3, 3, m)."""
    return np.einsum("ikm,kjm->ijm", X, Y)


def _tmul(X, Y):
    """``X^T @ Y`` per sample, (3, 3, m)."""
    return np.einsum("kim,kjm->ijm", X, Y)


def _skew_solver(S):
    """``v -> (tr(S) I - S)^{-1} v`` for symmetric S (3, 3, m), by the adjugate.

    The matrix is symmetric with eigenvalues ``sigma_2 + d sigma_3`` (the
    margin), ``sigma_1 + d sigma_3``, ``sigma_1 + sigma_2``; its determinant
    is their product.
    """
    trace = S[0, 0] + S[1, 1] + S[2, 2]
    a, b, c = trace - S[0, 0], trace - S[1, 1], trace - S[2, 2]
    d, e, f = -S[0, 1], -S[0, 2], -S[1, 2]
    adj = np.empty((6,) + a.shape)                   # 00, 11, 22, 01, 02, 12
    np.subtract(b * c, f * f, out=adj[0])
    np.subtract(a * c, e * e, out=adj[1])
    np.subtract(a * b, d * d, out=adj[2])
    np.subtract(e * f, c * d, out=adj[3])
    np.subtract(d * f, b * e, out=adj[4])
    np.subtract(d * e, a * f, out=adj[5])
    det = a * adj[0] + d * adj[3] + e * adj[4]
    # M is positive semidefinite with entries <= 2 sigma_1: det at rounding level of
    # scale^3 means the margin is zero to working precision.
    scale = np.maximum(np.maximum(np.abs(a), np.abs(b)), np.abs(c))
    singular = ~(det > 1e-13 * scale ** 3)
    if np.any(singular):
        index = int(np.flatnonzero(singular.reshape(-1))[0])
        raise SingularSetError(
            f"B[{index}] lies on the singular set of the projection (sigma_2 + sign(det) sigma_3 "
            "= 0 to working precision): its closest rotation is not unique and has no derivative")
    adj *= 1.0 / det

    def solve(v):
        x, y, z = v
        return np.stack([adj[0] * x + adj[3] * y + adj[4] * z,
                         adj[3] * x + adj[1] * y + adj[5] * z,
                         adj[4] * x + adj[5] * y + adj[2] * z])
    return solve


def _vee_of_difference(R):
    """``vee(R - R^T)`` of (3, 3, m), shape (3, m)."""
    return np.stack([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])


def _hat_soa(w):
    """``hat(w)`` of (3, m), shape (3, 3, m)."""
    x, y, z = w
    out = np.zeros((3, 3) + x.shape)
    out[0, 1], out[0, 2], out[1, 2] = -z, y, -x
    out[1, 0], out[2, 0], out[2, 1] = z, -y, x
    return out
