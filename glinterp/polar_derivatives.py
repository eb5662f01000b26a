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
from .errors import GlinterpError
from .lie import hat
from .projection import project_so3

__all__ = ["projection_jet", "MAX_ORDER"]

#: Highest derivative order :func:`projection_jet` computes (jerk needs 3).
MAX_ORDER = 3


def projection_jet(B, dB, ddB=None, dddB=None, *, Q=None):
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
    ``[Q, Q', ...]`` with ``len(B)`` entries. (Public within the package: the
    curve derivative module calls it on arrays it already trusts.)
    """
    order = len(B) - 1
    Qt = np.swapaxes(Q, -1, -2)
    S = Qt @ B[0]
    S = 0.5 * (S + np.swapaxes(S, -1, -2))
    solve = _skew_solver(S)
    C = [None] + [Qt @ (B[k] * (1.0 / math.factorial(k))) for k in range(1, order + 1)]
    P = [None]
    Pt = [None]
    out = [Q]
    for k in range(1, order + 1):
        R = C[k].copy()
        N = None
        for i in range(1, k):
            R += Pt[i] @ C[k - i]
            term = Pt[i] @ P[k - i]
            N = term if N is None else N + term
        if N is not None:
            R -= 0.5 * (N @ S)
        Pk = hat(solve(_vee_of_difference(R)))
        if N is not None:
            Pk -= 0.5 * N
        P.append(Pk)
        Pt.append(np.swapaxes(Pk, -1, -2))
        out.append(Q @ (Pk * float(math.factorial(k))))
    return out


def _skew_solver(S):
    """``v -> (tr(S) I - S)^{-1} v`` for symmetric S (n, 3, 3), by the adjugate.

    The matrix is symmetric with eigenvalues ``sigma_2 + d sigma_3`` (the
    margin), ``sigma_1 + d sigma_3``, ``sigma_1 + sigma_2``; its determinant
    is their product.
    """
    M = np.trace(S, axis1=-2, axis2=-1)[:, None, None] * np.eye(3) - S
    a, b, c = M[:, 0, 0], M[:, 1, 1], M[:, 2, 2]
    d, e, f = M[:, 0, 1], M[:, 0, 2], M[:, 1, 2]
    adj = np.empty_like(M)
    adj[:, 0, 0] = b * c - f * f
    adj[:, 1, 1] = a * c - e * e
    adj[:, 2, 2] = a * b - d * d
    adj[:, 0, 1] = adj[:, 1, 0] = e * f - c * d
    adj[:, 0, 2] = adj[:, 2, 0] = d * f - b * e
    adj[:, 1, 2] = adj[:, 2, 1] = d * e - a * f
    det = a * adj[:, 0, 0] + d * adj[:, 0, 1] + e * adj[:, 0, 2]
    # M is positive semidefinite with largest eigenvalue <= tr(M) = 2 tr(S);
    # det <= eps-level of scale^3 means the margin is zero to working precision.
    scale = np.abs(M).max(axis=(-2, -1))
    singular = ~(det > 1e-13 * scale ** 3)
    if np.any(singular):
        index = int(np.flatnonzero(singular)[0])
        raise GlinterpError(
            f"B[{index}] lies on the singular set of the projection (sigma_2 + sign(det) sigma_3 "
            "= 0 to working precision): its closest rotation is not unique and has no derivative")
    inverse = adj / det[:, None, None]
    return lambda v: np.einsum("nij,nj->ni", inverse, v)


def _vee_of_difference(R):
    """``vee(R - R^T)``, shape (n, 3)."""
    return np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], axis=-1)
