"""Unit quaternions from rotation matrices, kept on one hemisphere along a path.

Quaternions are in glTF's (and scipy's) scalar-last order ``(x, y, z, w)``:
the rotation by angle ``a`` about the unit axis ``n`` is
``(sin(a/2) n, cos(a/2))``, and ``q`` and ``-q`` are the same rotation.
"""

import numpy as np

from ._checks import as_float_array
from .errors import GlinterpError

__all__ = ["rotation_to_quaternion", "continuous_quaternions"]


def rotation_to_quaternion(R: "np.typing.ArrayLike") -> np.ndarray:
    """The unit quaternion ``(x, y, z, w)`` of each rotation matrix, by Shepperd's method.

    With ``S = 4 q q^T`` written in terms of ``R`` (``S_ww = 1 + tr R``,
    ``S_xx = 1 + 2 R_00 - tr R``, ..., ``S_wx = R_21 - R_12``,
    ``S_xy = R_01 + R_10``, ...), the row of ``S`` with the largest diagonal
    entry is divided by ``2 sqrt(S_ii)``: that entry is at least 1, so no
    division amplifies rounding errors at any angle, including 0 and pi
    (where the trace-only formula divides by ~0). The result is normalized, so
    a slightly non-orthogonal ``R`` (float32 data) still gives a unit quaternion.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices (column vectors: ``R @ v`` rotates ``v``).

    Returns
    -------
    ndarray, shape (..., 4)
        ``(x, y, z, w)``, unit length; the sign is the one that makes the
        largest of ``|w|, |x|, |y|, |z|`` positive.

    Raises
    ------
    TypeError
        ``R`` is not numeric.
    GlinterpError
        ``R`` is not finite or not of shape (..., 3, 3).

    References
    ----------
    S. W. Shepperd, "Quaternion from rotation matrix", J. Guidance and
    Control 1(3), 1978, pp. 223-224.

    Examples
    --------
    >>> import numpy as np
    >>> rotation_to_quaternion(np.diag([1.0, -1.0, -1.0]))   # pi about x
    array([1., 0., 0., 0.])
    """
    R = as_float_array(R, "R", (3, 3))
    trace = R[..., 0, 0] + R[..., 1, 1] + R[..., 2, 2]
    # S = 4 q q^T in (w, x, y, z) order.
    S = np.empty(R.shape[:-2] + (4, 4))
    S[..., 0, 0] = 1.0 + trace
    for i in range(3):
        S[..., i + 1, i + 1] = 1.0 + 2.0 * R[..., i, i] - trace
    for i, (j, k) in enumerate(((2, 1), (0, 2), (1, 0))):
        S[..., 0, i + 1] = S[..., i + 1, 0] = R[..., j, k] - R[..., k, j]
    for i, j in ((0, 1), (0, 2), (1, 2)):
        S[..., i + 1, j + 1] = S[..., j + 1, i + 1] = R[..., i, j] + R[..., j, i]
    best = np.argmax(np.diagonal(S, axis1=-2, axis2=-1), axis=-1)[..., None, None]
    row = np.take_along_axis(S, best, axis=-2)[..., 0, :]
    q = row / np.linalg.norm(row, axis=-1, keepdims=True)
    return np.concatenate([q[..., 1:], q[..., :1]], axis=-1)


def continuous_quaternions(q: "np.typing.ArrayLike") -> np.ndarray:
    """Flip signs along a sequence so that consecutive quaternions have ``q_k . q_{k-1} >= 0``.

    ``q`` and ``-q`` are the same rotation, but a player interpolating between
    samples (glTF's LINEAR slerp, nlerp) takes the long way round between two
    on opposite hemispheres. With ``d_k = q_k . q_{k-1}`` (before any flip),
    the sign of sample ``k`` is ``c_k = c_{k-1} sign(d_k)`` (``c_0 = 1``,
    ``sign(0) = +1``), a cumulative product, which makes every
    ``c_k c_{k-1} d_k >= 0``. The first quaternion is kept as it is.

    Parameters
    ----------
    q : array_like, shape (n, 4)
        A path of unit quaternions (any component order).

    Returns
    -------
    ndarray, shape (n, 4)
        The same rotations, each multiplied by +1 or -1.

    Raises
    ------
    GlinterpError
        ``q`` is not numeric, not finite or not of shape (n, 4).

    Examples
    --------
    >>> continuous_quaternions([[0, 0, 0, 1.0], [0, 0, 0.1, -0.99], [0, 0, -0.2, 0.98]])
    array([[ 0.  ,  0.  ,  0.  ,  1.  ],
           [-0.  , -0.  , -0.1 ,  0.99],
           [ 0.  ,  0.  , -0.2 ,  0.98]])
    """
    q = as_float_array(q, "q", (4,))
    if q.ndim != 2:
        raise GlinterpError(f"q must have shape (n, 4), got shape {q.shape}")
    dots = np.einsum("ij,ij->i", q[1:], q[:-1])
    signs = np.cumprod(np.r_[1.0, np.where(dots < 0.0, -1.0, 1.0)])
    return q * signs[:, None]
