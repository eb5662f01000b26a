"""Independent references for the derivative tests: high-order central finite
differences (Fornberg's weights, solved here from the Taylor conditions),
polynomial matrix curves, and closed-form rotations written from the textbook."""

from math import factorial

import numpy as np
from scipy.spatial.transform import Rotation


def central_weights(derivative, half_width):
    """Weights of the central stencil -half_width..half_width for the given derivative.

    Exact for polynomials of degree 2 * half_width, so the error is
    O(h^(2 * half_width + 1 - derivative)) (8th order for d = 1, 2 with 4
    points each side; d = 3 needs 5 each side).
    """
    offsets = np.arange(-half_width, half_width + 1, dtype=float)
    V = np.vander(offsets, increasing=True).T          # V[p, j] = offsets[j]^p
    rhs = np.zeros(len(offsets))
    rhs[derivative] = factorial(derivative)
    return offsets, np.linalg.solve(V, rhs)


def finite_difference(f, t, h, derivative=1):
    """8th-order central finite difference of ``f`` (scalar t -> array) at ``t``."""
    half_width = 4 if derivative <= 2 else 5
    offsets, weights = central_weights(derivative, half_width)
    values = np.array([f(t + o * h) for o in offsets])
    return np.tensordot(weights, values, axes=1) / h ** derivative


class MatrixPolynomial:
    """``A(t) = sum_p coef[p] t^p`` with (3, 3) (or any shape) coefficients."""

    def __init__(self, coef):
        self.coef = np.asarray(coef, dtype=float)

    def __call__(self, t, derivative=0):
        t = np.asarray(t, dtype=float)
        out = np.zeros(t.shape + self.coef.shape[1:])
        for p in range(derivative, len(self.coef)):
            factor = factorial(p) / factorial(p - derivative)
            out = out + factor * np.multiply.outer(t ** (p - derivative), self.coef[p])
        return out


def rot_z(phi):
    """Rotations by ``phi`` (...) about z, shape (..., 3, 3)."""
    phi = np.asarray(phi, dtype=float)
    c, s = np.cos(phi), np.sin(phi)
    out = np.zeros(phi.shape + (3, 3))
    out[..., 0, 0], out[..., 0, 1], out[..., 1, 0], out[..., 1, 1] = c, -s, s, c
    out[..., 2, 2] = 1.0
    return out


def angle_between(R0, R1):
    """Rotation angle of R0^T R1 in degrees (scipy), shape (...)."""
    relative = np.swapaxes(R0, -1, -2) @ R1
    return np.degrees(Rotation.from_matrix(relative.reshape(-1, 3, 3)).magnitude()).reshape(relative.shape[:-2])


def poses(R, p):
    """Stack rotations (n, 3, 3) and translations (n, 3) into (n, 4, 4)."""
    out = np.zeros((len(R), 4, 4))
    out[:, :3, :3] = R
    out[:, :3, 3] = p
    out[:, 3, 3] = 1.0
    return out


def random_walk_keys(rng, count, step_degrees=60.0, spread=2.0):
    """Keys whose consecutive rotations are ``step_degrees`` apart (random axes)."""
    axes = rng.normal(size=(count - 1, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    steps = Rotation.from_rotvec(axes * np.radians(step_degrees)).as_matrix()
    R = [Rotation.random(random_state=rng).as_matrix()]
    for step in steps:
        R.append(R[-1] @ step)
    return poses(np.array(R), rng.uniform(-spread, spread, (count, 3)))
