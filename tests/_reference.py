"""Independent reference constructions for the tests: numpy's SVD and scipy's
splines, written here from the textbook formulas, never by calling glinterp."""

import numpy as np
from scipy.spatial.transform import Rotation


def svd_project_so3(A, W=None):
    """Closest rotation to A under Tr(X^T Y W): U diag(1, 1, det(U V^T)) V^T of A W."""
    A = np.asarray(A, dtype=float)
    M = A if W is None else A @ W
    U, _, Vt = np.linalg.svd(M)
    D = np.ones(M.shape[:-1])
    D[..., 2] = np.sign(np.linalg.det(U @ Vt))
    return (U * D[..., None, :]) @ Vt


def svd_project_se3(A, W=None):
    """Rotation block projected, translation kept, bottom row [0, 0, 0, 1]."""
    A = np.asarray(A, dtype=float)
    out = np.zeros(A.shape[:-2] + (4, 4))
    out[..., :3, :3] = svd_project_so3(A[..., :3, :3], W)
    out[..., :3, 3] = A[..., :3, 3]
    out[..., 3, 3] = 1.0
    return out


def entries(keys):
    """(K, 4, 4) -> (K, 12): the 3x4 upper block, row-major."""
    return np.asarray(keys)[:, :3, :].reshape(len(keys), 12)


def from_entries(values):
    """(m, 12) -> (m, 3, 4)."""
    return np.asarray(values).reshape(-1, 3, 4)


def random_rigid(rng, count, spread=5.0):
    """``count`` random rigid transforms (scipy's uniform random rotations)."""
    out = np.zeros((count, 4, 4))
    out[:, :3, :3] = Rotation.random(count, random_state=rng).as_matrix()
    out[:, :3, 3] = rng.uniform(-spread, spread, (count, 3))
    out[:, 3, 3] = 1.0
    return out


def random_spd(rng, condition=10.0):
    """A random symmetric positive definite 3x3 matrix with the given condition number."""
    Q = Rotation.random(random_state=rng).as_matrix()
    eigenvalues = np.geomspace(1.0, condition, 3) * rng.uniform(0.5, 2.0)
    return (Q * eigenvalues) @ Q.T


def rot_x(degrees):
    """Rotation about x, written out (the paper's section 2.1 matrix, about x)."""
    c, s = np.cos(np.deg2rad(degrees)), np.sin(np.deg2rad(degrees))
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], dtype=float)


def se3_error(T):
    """Max deviation of T from SE(3): |R^T R - I|, |det R - 1|, bottom row."""
    T = np.asarray(T)
    R = T[..., :3, :3]
    orth = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max()
    det = np.abs(np.linalg.det(R) - 1).max()
    bottom = np.abs(T[..., 3, :] - [0, 0, 0, 1]).max()
    return max(orth, det, bottom)
