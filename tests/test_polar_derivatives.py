"""Analytic derivatives of the SVD projection against numpy-SVD finite differences
and closed forms."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from hypothesis import given, settings
from hypothesis import strategies as st

from glinterp import GlinterpError, ProjectionWarning, project_so3
from glinterp.polar_derivatives import projection_jet
from _reference import random_spd, svd_project_so3
from _reference_derivatives import MatrixPolynomial, finite_difference, rot_z


def _margin_ratio(X):
    sigma = np.linalg.svd(X, compute_uv=False)
    return (sigma[1] + np.sign(np.linalg.det(X)) * sigma[2]) / sigma[0]


def _well_conditioned_times(A, W, rng, want_negative, count=6):
    """Times where det(A W) has the wanted sign and the projection is far from singular."""
    found = []
    for t in rng.uniform(-1.0, 1.0, 4000):
        X = A(t) @ W
        if (np.linalg.det(X) < 0) == want_negative and _margin_ratio(X) > 0.2:
            found.append(t)
        if len(found) == count:
            break
    return found


@pytest.mark.parametrize("metric", ["identity", "spd"])
@pytest.mark.parametrize("negative_det", [False, True])
def test_jet_matches_eighth_order_finite_differences_of_svd(metric, negative_det):
    rng = np.random.default_rng(7)
    W = np.eye(3) if metric == "identity" else random_spd(rng, condition=5.0)
    # A(t) = U diag(2, 2, 1 - 1.5 t) V + a random cubic: det(A W) changes sign near t = 2/3.
    U, V = (Rotation.random(2, random_state=rng).as_matrix())
    coef = 0.2 * rng.normal(size=(4, 3, 3))
    coef[0] += U @ np.diag([2.0, 2.0, 1.0]) @ V
    coef[1] += U @ np.diag([0.0, 0.0, -1.5]) @ V
    A = MatrixPolynomial(coef)
    times = _well_conditioned_times(A, W, rng, negative_det)
    assert len(times) == 6, "the random curve should visit both signs of det"
    for t in times:
        Q, dQ, ddQ, dddQ = projection_jet(*(A(t, k) @ W for k in range(4)))
        project = lambda s: svd_project_so3(A(s) @ W)
        assert np.allclose(Q, project(t), atol=1e-12)
        # (derivative, step, tolerance): rounding of the SVD (~1e-15) over h^d
        # dominates the stencil's O(h^8) truncation at these steps.
        for derivative, analytic, h, tolerance in ((1, dQ, 1e-3, 1e-10), (2, ddQ, 1e-3, 1e-8),
                                                   (3, dddQ, 1e-2, 1e-6)):
            reference = finite_difference(project, t, h, derivative)
            scale = max(1.0, np.abs(reference).max())
            assert np.abs(analytic - reference).max() <= tolerance * scale, (derivative, t)


def test_constant_rate_turn_closed_form():
    # B(t) = s(t) Rz(phi(t)), s > 0: Q = Rz(phi), Q' = Rz'(phi) phi', ...
    t = np.linspace(-1.0, 1.0, 7)
    phi, dphi, ddphi = 0.7 * t ** 3, 2.1 * t ** 2, 4.2 * t
    s, ds, dds = 2.0 + t ** 2, 2 * t, 2.0 * np.ones_like(t)
    E = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 0]])
    R = rot_z(phi)
    dR = R @ E * dphi[:, None, None]
    ddR = R @ (E * ddphi[:, None, None] + E @ E * (dphi ** 2)[:, None, None])
    B = s[:, None, None] * R
    dB = ds[:, None, None] * R + s[:, None, None] * dR
    ddB = dds[:, None, None] * R + 2 * ds[:, None, None] * dR + s[:, None, None] * ddR
    Q, dQ, ddQ = projection_jet(B, dB, ddB)
    assert np.allclose(Q, R, atol=1e-13)
    assert np.allclose(dQ, dR, atol=1e-12)
    assert np.allclose(ddQ, ddR, atol=1e-11)


def test_negative_determinant_closed_form():
    # B = Rz(phi) diag(2, 1.5, -0.5): the determinant fix gives Q = Rz(phi) (not a reflection).
    t = np.linspace(0.0, 1.0, 5)
    phi, dphi = np.sin(t), np.cos(t)
    D = np.diag([2.0, 1.5, -0.5])
    E = np.array([[0.0, -1, 0], [1, 0, 0], [0, 0, 0]])
    R = rot_z(phi)
    Q, dQ = projection_jet(R @ D, R @ E @ D * dphi[:, None, None])
    assert np.allclose(Q, R, atol=1e-13)
    assert np.allclose(dQ, R @ E * dphi[:, None, None], atol=1e-12)


def test_given_Q_from_newton_path_gives_same_jet():
    rng = np.random.default_rng(3)
    B = np.eye(3) + 0.2 * rng.normal(size=(200, 3, 3))
    dB = rng.normal(size=(200, 3, 3))
    Q_newton = project_so3(B)                   # >= 64 matrices: the Newton path
    ours = projection_jet(B, dB, Q=Q_newton)
    plain = projection_jet(B, dB)
    assert np.allclose(ours[1], plain[1], atol=1e-12)
    assert np.allclose(ours[0], svd_project_so3(B), atol=1e-12)


def test_leading_axes_are_kept():
    rng = np.random.default_rng(4)
    B = np.eye(3) + 0.1 * rng.normal(size=(2, 5, 3, 3))
    dB = rng.normal(size=(2, 5, 3, 3))
    Q, dQ = projection_jet(B, dB)
    assert Q.shape == dQ.shape == (2, 5, 3, 3)
    flat = projection_jet(B.reshape(-1, 3, 3), dB.reshape(-1, 3, 3))[1]
    assert np.array_equal(dQ.reshape(-1, 3, 3), flat)


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_first_derivative_is_Q_times_skew(seed):
    rng = np.random.default_rng(seed)
    B = np.eye(3) + 0.3 * rng.normal(size=(3, 3))
    dB, ddB = rng.normal(size=(2, 3, 3))
    Q, dQ, ddQ = projection_jet(B, dB, ddB)
    Omega = Q.T @ dQ
    assert np.allclose(Omega, -Omega.T, atol=1e-10 * max(1, np.abs(Omega).max()))
    # Orthogonality to second order: (Q^T Q)'' = 0 -> ddQ^T Q + 2 dQ^T dQ + Q^T ddQ = 0.
    second = ddQ.T @ Q + 2 * dQ.T @ dQ + Q.T @ ddQ
    assert np.abs(second).max() <= 1e-9 * max(1, np.abs(ddQ).max())
    # Symmetry of Q^T B is kept to first order: (Q^T B)' symmetric.
    first = dQ.T @ B + Q.T @ dB
    assert np.allclose(first, first.T, atol=1e-9 * max(1, np.abs(first).max()))


def test_singular_matrix_is_an_error():
    with pytest.warns(ProjectionWarning), pytest.raises(GlinterpError, match="singular set"):
        projection_jet(np.diag([1.0, 0.5, -0.5]), np.eye(3))


def test_bad_arguments():
    with pytest.raises(GlinterpError, match="dB is needed"):
        projection_jet(np.eye(3), None, np.eye(3))
    with pytest.raises(GlinterpError, match="dB must have the shape of B"):
        projection_jet(np.eye(3), np.zeros((2, 3, 3)))
    with pytest.raises(GlinterpError, match="B must be finite"):
        projection_jet(np.full((3, 3), np.nan), np.eye(3))
    with pytest.raises(GlinterpError, match="Q must have the shape"):
        projection_jet(np.eye(3), np.eye(3), Q=np.zeros((2, 3, 3)))
