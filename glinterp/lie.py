"""Lie-group maps of SO(3) and SE(3): ``hat``, ``vee``, ``exp``, ``log``, and the
group operations ``compose``, ``inverse``, ``between``.

Conventions follow the paper (section 5.3) and Sola, Deray & Atchuthan, "A micro
Lie theory for state estimation in robotics" (2018):

* a twist is ``xi = [omega, v]`` (rotation first, the paper's basis order
  L1..L6), its matrix ``hat(xi) = [[hat(omega), v], [0, 0]]``;
* ``between(a, b) = a^{-1} b``.

Every function is vectorized over leading axes. The closed forms are Rodrigues'
(corrected as in ERRATA.md: the paper's section 6.2 formula is wrong), with Taylor
series below ``_SMALL`` radians and a separate branch near pi for the logs, so
they stay accurate to ~1e-12 at tiny angles and at pi.
"""

import numpy as np

from ._checks import as_float_array
from .errors import GlinterpError

__all__ = [
    "hat", "vee", "so3_exp", "so3_log", "se3_exp", "se3_log",
    "compose", "inverse", "between",
]

# Below this angle the closed-form coefficients lose digits to cancellation
# ((theta - sin theta) / theta^3 loses ~log10(1/theta^2) digits); the Taylor
# series kept to theta^6 is exact to ~1e-22 here.
_SMALL = 1e-2

# Above this angle the log uses the symmetric part (R + R^T) / 2, because the
# skew part has norm sin(theta) -> 0 and carries no reliable axis near pi.
_NEAR_PI_COS = -0.5


def hat(w):
    """Skew matrix of a rotation vector, or the 4x4 matrix of a twist.

    Parameters
    ----------
    w : array_like, shape (..., 3) or (..., 6)
        A rotation vector ``omega``, or a twist ``[omega, v]``.

    Returns
    -------
    ndarray, shape (..., 3, 3) or (..., 4, 4)
        ``hat(omega) = [[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]]`` so that
        ``hat(omega) @ x == cross(omega, x)``; for a twist,
        ``[[hat(omega), v], [0, 0]]`` (the paper's section 5.3).
    """
    w = as_float_array(w, "w")
    if w.ndim == 0 or w.shape[-1] not in (3, 6):
        raise _shape_error("w", w.shape, "(..., 3) or (..., 6)")
    if w.shape[-1] == 6:
        out = np.zeros(w.shape[:-1] + (4, 4))
        out[..., :3, :3] = _hat3(w[..., :3])
        out[..., :3, 3] = w[..., 3:]
        return out
    return _hat3(w)


def vee(Omega):
    """Inverse of :func:`hat`.

    Parameters
    ----------
    Omega : array_like, shape (..., 3, 3) or (..., 4, 4)
        A skew matrix, or a twist matrix ``[[hat(omega), v], [0, 0]]``.
        Only the skew part is read (its antisymmetric average), so a slightly
        non-skew input gives the nearest vector.

    Returns
    -------
    ndarray, shape (..., 3) or (..., 6)
    """
    Omega = as_float_array(Omega, "Omega")
    if Omega.ndim < 2 or Omega.shape[-2:] not in ((3, 3), (4, 4)):
        raise _shape_error("Omega", Omega.shape, "(..., 3, 3) or (..., 4, 4)")
    w = _vee3(Omega[..., :3, :3])
    if Omega.shape[-1] == 4:
        return np.concatenate([w, Omega[..., :3, 3]], axis=-1)
    return w


def so3_exp(w):
    """Rotation matrix of a rotation vector (Rodrigues' formula).

    Parameters
    ----------
    w : array_like, shape (..., 3)
        Rotation vector: axis times angle in radians.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``exp(hat(w)) = I + (sin t / t) W + ((1 - cos t) / t^2) W^2`` with
        ``t = |w|``, ``W = hat(w)`` (paper Prop. 6.1; Murray, Li & Sastry 1994,
        eq. 2.14).
    """
    w = as_float_array(w, "w", (3,))
    return _so3_exp(w)


def so3_log(R):
    """Rotation vector of a rotation matrix, the inverse of :func:`so3_exp`.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices.

    Returns
    -------
    ndarray, shape (..., 3)
        ``w`` with ``|w| = theta`` in ``[0, pi]`` and ``so3_exp(w) == R``.
        The angle is ``atan2(|s|, (tr R - 1) / 2)`` with ``s = vee(R - R^T) / 2``;
        away from pi, ``w = theta / sin(theta) * s``; near pi the axis comes
        from the symmetric part ``(R + R^T) / 2 = cos(theta) I + (1 - cos theta) a a^T``
        and its sign from ``s``. At exactly pi both signs are logs of ``R``.
    """
    R = as_float_array(R, "R", (3, 3))
    return _so3_log(R)


def se3_exp(xi):
    """Rigid transform of a twist ``[omega, v]``.

    Parameters
    ----------
    xi : array_like, shape (..., 6)
        Twist, rotation part first (the paper's basis L1..L6).

    Returns
    -------
    ndarray, shape (..., 4, 4)
        ``[[exp(hat(omega)), J(omega) v], [0, 1]]`` with the left Jacobian
        ``J = I + ((1 - cos t) / t^2) W + ((t - sin t) / t^3) W^2`` (ERRATA.md's
        correction of the paper's section 6.2; Sola et al. 2018, eq. 174).
    """
    xi = as_float_array(xi, "xi", (6,))
    return _se3_exp(xi)


def se3_log(T):
    """Twist of a rigid transform, the inverse of :func:`se3_exp`.

    Parameters
    ----------
    T : array_like, shape (..., 4, 4)
        Rigid transforms (the bottom row is not read).

    Returns
    -------
    ndarray, shape (..., 6)
        ``[omega, v]`` with ``omega = so3_log(R)`` and ``v = J(omega)^{-1} t``,
        ``J^{-1} = I - W / 2 + (1 - (t / 2) cot(t / 2)) / t^2 W^2``
        (Sola et al. 2018, eq. 175).
    """
    T = as_float_array(T, "T", (4, 4))
    return _se3_log(T)


def compose(a, b):
    """Group product ``a @ b`` of transforms of matching shapes (..., n, n)."""
    return np.matmul(as_float_array(a, "a"), as_float_array(b, "b"))


def inverse(T):
    """Inverse of rigid transforms, ``[[R^T, -R^T t], [0, 1]]``.

    Parameters
    ----------
    T : array_like, shape (..., 4, 4) or (..., 3, 3)
        Rigid transforms or rotations. Uses the group structure, not a general
        matrix inverse, so it is exact for rigid input.
    """
    T = as_float_array(T, "T")
    if T.ndim < 2 or T.shape[-2:] not in ((3, 3), (4, 4)):
        raise _shape_error("T", T.shape, "(..., 3, 3) or (..., 4, 4)")
    if T.shape[-1] == 3:
        return np.swapaxes(T, -1, -2).copy()
    return _se3_inverse(T)


def between(a, b):
    """Relative transform ``a^{-1} b`` (manif's ``between``): ``a @ between(a, b) == b``."""
    return np.matmul(inverse(a), as_float_array(b, "b"))


# --------------------------------------------------------------------------
# Kernels on validated float64 arrays: also used internally on hot paths.

def _shape_error(name, shape, want):
    return GlinterpError(f"{name} must have shape {want}, got shape {shape}")


def _hat3(w):
    out = np.zeros(w.shape[:-1] + (3, 3))
    out[..., 0, 1] = -w[..., 2]
    out[..., 0, 2] = w[..., 1]
    out[..., 1, 0] = w[..., 2]
    out[..., 1, 2] = -w[..., 0]
    out[..., 2, 0] = -w[..., 1]
    out[..., 2, 1] = w[..., 0]
    return out


def _vee3(M):
    return 0.5 * np.stack([M[..., 2, 1] - M[..., 1, 2],
                           M[..., 0, 2] - M[..., 2, 0],
                           M[..., 1, 0] - M[..., 0, 1]], axis=-1)


def _series(theta, closed_form, taylor):
    """``closed_form(theta)`` where theta >= _SMALL, ``taylor(theta^2)`` below."""
    small = theta < _SMALL
    safe = np.where(small, 1.0, theta)
    return np.where(small, taylor(theta * theta), closed_form(safe))


def _sinc(theta):
    """sin(t) / t."""
    return _series(theta, lambda t: np.sin(t) / t,
                   lambda t2: 1 - t2 / 6 * (1 - t2 / 20 * (1 - t2 / 42)))


def _one_minus_cos_over_t2(theta):
    """(1 - cos t) / t^2, written 2 sin^2(t/2) / t^2 to avoid cancellation."""
    return _series(theta, lambda t: 2 * np.sin(t / 2) ** 2 / (t * t),
                   lambda t2: 0.5 - t2 / 24 * (1 - t2 / 30 * (1 - t2 / 56)))


def _t_minus_sin_over_t3(theta):
    """(t - sin t) / t^3."""
    return _series(theta, lambda t: (t - np.sin(t)) / t ** 3,
                   lambda t2: 1 / 6 - t2 / 120 * (1 - t2 / 42 * (1 - t2 / 72)))


def _t_over_sin(theta):
    """t / sin(t), for t away from pi."""
    return _series(theta, lambda t: t / np.sin(t),
                   lambda t2: 1 + t2 / 6 + 7 * t2 * t2 / 360 + 31 * t2 ** 3 / 15120)


def _jinv_coefficient(theta):
    """(1 - (t/2) cot(t/2)) / t^2, the W^2 coefficient of the inverse left Jacobian."""
    return _series(theta, lambda t: (1 - (t / 2) / np.tan(t / 2)) / (t * t),
                   lambda t2: 1 / 12 + t2 / 720 + t2 * t2 / 30240 + t2 ** 3 / 1209600)


def _so3_exp(w):
    theta = np.linalg.norm(w, axis=-1)
    W = _hat3(w)
    W2 = W @ W
    a = _sinc(theta)[..., None, None]
    b = _one_minus_cos_over_t2(theta)[..., None, None]
    return np.eye(3) + a * W + b * W2


def _so3_log(R):
    s = _vee3(R)                                  # sin(theta) * axis
    sin_theta = np.linalg.norm(s, axis=-1)
    cos_theta = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1) / 2, -1.0, 1.0)
    theta = np.arctan2(sin_theta, cos_theta)
    w = _t_over_sin(np.where(cos_theta < _NEAR_PI_COS, 0.0, theta))[..., None] * s
    near_pi = cos_theta < _NEAR_PI_COS
    if np.any(near_pi):
        w[near_pi] = _so3_log_near_pi(R[near_pi], s[near_pi], theta[near_pi], cos_theta[near_pi])
    return w


def _so3_log_near_pi(R, s, theta, cos_theta):
    """Rotation vectors of rotations by more than 2pi/3, from a a^T."""
    sym = 0.5 * (R + np.swapaxes(R, -1, -2))
    aat = (sym - cos_theta[:, None, None] * np.eye(3)) / (1 - cos_theta)[:, None, None]
    # The column of a a^T with the largest diagonal entry a_i^2 >= 1/3 is a_i * a.
    i = np.argmax(np.diagonal(aat, axis1=-2, axis2=-1), axis=-1)
    axis = aat[np.arange(len(i)), :, i]
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    # sin(theta) >= 0, so the axis points along s = sin(theta) * axis.
    sign = np.where(np.einsum("...i,...i->...", axis, s) < 0, -1.0, 1.0)
    return (sign * theta)[:, None] * axis


def _se3_exp(xi):
    w, v = xi[..., :3], xi[..., 3:]
    theta = np.linalg.norm(w, axis=-1)
    W = _hat3(w)
    W2 = W @ W
    a = _sinc(theta)[..., None, None]
    b = _one_minus_cos_over_t2(theta)[..., None, None]
    c = _t_minus_sin_over_t3(theta)[..., None, None]
    out = np.zeros(xi.shape[:-1] + (4, 4))
    out[..., :3, :3] = np.eye(3) + a * W + b * W2
    J = np.eye(3) + b * W + c * W2
    out[..., :3, 3] = np.einsum("...ij,...j->...i", J, v)
    out[..., 3, 3] = 1.0
    return out


def _se3_log(T):
    w = _so3_log(T[..., :3, :3])
    theta = np.linalg.norm(w, axis=-1)
    W = _hat3(w)
    Jinv = np.eye(3) - 0.5 * W + _jinv_coefficient(theta)[..., None, None] * (W @ W)
    v = np.einsum("...ij,...j->...i", Jinv, T[..., :3, 3])
    return np.concatenate([w, v], axis=-1)


def _se3_inverse(T):
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out = np.zeros(T.shape)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out
