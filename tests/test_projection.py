"""SVD projection against numpy's SVD and brute-force optimality, with the
determinant fix, general SPD metrics, and rank-deficient inputs."""

import warnings

import numpy as np
import pytest
from scipy.linalg import polar
from scipy.spatial.transform import Rotation

import glinterp
from glinterp import GlinterpError, ProjectionWarning
from _reference import random_spd, svd_project_se3, svd_project_so3

RNG = np.random.default_rng(2002)


def objective(A, R, W):
    """<A, R>_W = Tr(A^T R W): the projection maximizes it over SO(3)."""
    return np.trace(A.T @ R @ W)


def test_matches_numpy_svd_and_scipy_polar_for_positive_determinant():
    A = RNG.normal(size=(200, 3, 3))
    A[np.linalg.det(A) < 0, :, 0] *= -1  # make every det > 0
    R = glinterp.project_so3(A)
    np.testing.assert_allclose(R, svd_project_so3(A), atol=1e-12)
    np.testing.assert_allclose(R[0], polar(A[0])[0], atol=1e-12)


def test_negative_determinant_gives_a_rotation_not_a_reflection():
    A = RNG.normal(size=(200, 3, 3))
    A[np.linalg.det(A) > 0, :, 0] *= -1  # every det < 0
    R = glinterp.project_so3(A)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    np.testing.assert_allclose(R, svd_project_so3(A), atol=1e-10)
    # Plain U V^T (the paper's Prop. 9.1 as printed) would be a reflection:
    U, _, Vt = np.linalg.svd(A[0])
    assert np.linalg.det(U @ Vt) == pytest.approx(-1.0)


@pytest.mark.parametrize("condition", [1.0, 10.0, 1e4])
def test_general_metric_is_optimal_against_brute_force(condition):
    W = random_spd(RNG, condition)
    candidates = Rotation.random(20000, random_state=3).as_matrix()
    for A in RNG.normal(size=(5, 3, 3)):
        R = glinterp.project_so3(A, W)
        np.testing.assert_allclose(R, svd_project_so3(A, W), atol=1e-10)
        best = max(objective(A, C, W) for C in candidates[:2000])
        assert objective(A, R, W) >= best - 1e-9
        # and locally optimal: any small rotation away lowers Tr(A^T R W)
        for w in RNG.normal(size=(20, 3)) * 1e-3:
            assert objective(A, R @ Rotation.from_rotvec(w).as_matrix(), W) <= objective(A, R, W) + 1e-12


def test_w_changes_the_answer():
    A = np.diag([1.0, 0.2, 0.1]) + RNG.normal(size=(3, 3)) * 0.3
    W = np.diag([1.0, 100.0, 0.01])
    assert np.abs(glinterp.project_so3(A) - glinterp.project_so3(A, W)).max() > 1e-3


def test_idempotent_on_rotations():
    R = Rotation.random(50, random_state=5).as_matrix()
    np.testing.assert_allclose(glinterp.project_so3(R), R, atol=1e-14)
    W = random_spd(RNG)
    np.testing.assert_allclose(glinterp.project_so3(R, W), R, atol=1e-13)


def test_se3_keeps_translation_and_fixes_bottom_row():
    A = RNG.normal(size=(10, 4, 4))
    T = glinterp.project_se3(A)
    np.testing.assert_allclose(T, svd_project_se3(A), atol=1e-10)
    np.testing.assert_array_equal(T[:, :3, 3], A[:, :3, 3])
    np.testing.assert_array_equal(T[:, 3], np.tile([0, 0, 0, 1.0], (10, 1)))
    np.testing.assert_array_equal(glinterp.project_se3(A[:, :3, :]), T)


def test_rank_deficient_midpoint_warns_once_and_returns_a_rotation():
    # The linear midpoint of two rotations 180 degrees apart: diag(1, 0, 0).
    A = np.stack([0.5 * (np.eye(3) + np.diag([1.0, -1, -1])), np.zeros((3, 3)), np.eye(3)])
    with pytest.warns(ProjectionWarning, match="2 of 3 ambient matrices are rank-deficient") as record:
        R = glinterp.project_so3(A)
    assert len(record) == 1
    assert np.isfinite(R).all()
    np.testing.assert_allclose(np.swapaxes(R, 1, 2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-14)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-14)
    np.testing.assert_allclose(R[2], np.eye(3), atol=1e-15)


def test_full_rank_input_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        glinterp.project_so3(RNG.normal(size=(100, 3, 3)))


@pytest.mark.parametrize("W, match", [
    (np.diag([1.0, 2.0, -1.0]), "W must be positive definite"),
    (np.array([[1.0, 0.5, 0], [0, 1, 0], [0, 0, 1]]), "W must be symmetric"),
    (np.zeros((3, 3)), "W must be positive definite"),
    (np.eye(4), r"W must have shape \(\.\.\., 3, 3\)"),
    (np.full((3, 3), np.nan), "W must be finite"),
])
def test_bad_metric(W, match):
    with pytest.raises(GlinterpError, match=match):
        glinterp.project_so3(np.eye(3), W)


def test_bad_matrices():
    with pytest.raises(GlinterpError, match=r"A must be finite, got nan at index \(1, 2\)"):
        glinterp.project_so3(np.array([[1, 0, 0], [0, 1, np.nan], [0, 0, 1.0]]))
    with pytest.raises(GlinterpError, match=r"A must have shape \(\.\.\., 3, 3\)"):
        glinterp.project_so3(np.eye(4))
    with pytest.raises(GlinterpError, match=r"A must have shape \(\.\.\., 4, 4\) or \(\.\.\., 3, 4\)"):
        glinterp.project_se3(np.eye(3))


@pytest.mark.parametrize("layout", ["transposed", "strided", "fortran", "read-only"])
@pytest.mark.parametrize("n", [63, 64, 300])       # below and from the Newton path's batch size
def test_any_memory_layout_gives_the_contiguous_copys_results(layout, n):
    # Each backend's batch path reads and writes flat rows: a stack in another layout
    # must give the bits of its C-ordered copy, never what an unfilled buffer held.
    A = RNG.normal(size=(2 * n, 4, 4))
    A[..., 3, :] = [0.0, 0.0, 0.0, 1.0]
    view = {"transposed": lambda: A[:n].transpose(0, 2, 1)[:, :, :],
            "strided": lambda: A[::2],
            "fortran": lambda: np.asfortranarray(A[:n]),
            "read-only": lambda: np.lib.stride_tricks.as_strided(A[:n], writeable=False)}[layout]()
    copy = np.ascontiguousarray(view)
    for project, block in ((glinterp.project_so3, lambda X: X[..., :3, :3]), (glinterp.project_se3, lambda X: X)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ProjectionWarning)
            got, expected = project(block(view)), project(block(copy))
        assert np.isfinite(got).all()
        np.testing.assert_array_equal(got, expected)
        np.testing.assert_allclose(got[..., :3, :3], svd_project_so3(block(copy)[..., :3, :3]), atol=1e-10)


@pytest.mark.parametrize("W_scale", [1.0, 1e100, 1e-100])
@pytest.mark.parametrize("A_scale", [1e300, 1.7e308, 1e-300, 2.0 ** -1000])
@pytest.mark.parametrize("n", [1, 100])
def test_extreme_scales_of_A_and_W_give_the_projection_of_the_unscaled_pair(A_scale, W_scale, n):
    # The closest rotation to c A in the metric c' W is that of A in W, for c, c' > 0: at
    # any scale the user may give (A W itself would overflow or underflow), no warning.
    W = random_spd(RNG)
    A = RNG.normal(size=(n, 3, 3))
    A[np.linalg.det(A) < 0, :, 0] *= -1
    A /= np.abs(A).max(axis=(1, 2), keepdims=True)      # largest entry 1: A * A_scale is finite
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = glinterp.project_so3(A * A_scale, W=W / np.abs(W).max() * W_scale)
    np.testing.assert_allclose(got, glinterp.project_so3(A, W=W), atol=1e-11)
