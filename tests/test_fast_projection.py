"""The fast projection (scaled Newton polar iteration, glinterp._polar) equals the
SVD projection on hard inputs.

The reference is written here from numpy's SVD with the determinant fix
(``U diag(1, 1, det(U V^T)) V^T`` of ``A W``), independently of the library.
Batches of at least 64 matrices go through the Newton path inside
``project_so3``; the kernel itself is also tested directly, including which
matrices it refuses (and so hands to the SVD).
"""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.spatial.transform import Rotation

import glinterp
from glinterp import _polar

BATCH = 200  # > the library's SVD-only threshold, so the Newton path runs


def svd_projection(A, W=np.eye(3)):
    """Closest rotation under W by numpy's SVD, with the determinant fix."""
    U, S, Vt = np.linalg.svd(np.asarray(A) @ W)
    d = np.sign(np.linalg.det(U @ Vt))
    d = np.where(d == 0, 1.0, d)
    U[..., :, 2] *= d[..., None]
    return U @ Vt, S, d


def uniqueness_margin(S, d):
    """sigma_2 + d sigma_3 relative to sigma_1: the projection is unique when > 0,
    and its sensitivity to rounding is ~1 / margin."""
    return (S[..., 1] + d * S[..., 2]) / S[..., 0]


def with_singular_values(sigmas, seed):
    """Matrices U diag(sigmas) V^T with random rotations U, V; sigmas (n, 3)."""
    U = Rotation.random(len(sigmas), random_state=seed).as_matrix()
    V = Rotation.random(len(sigmas), random_state=seed + 1).as_matrix()
    return U @ (np.asarray(sigmas)[:, :, None] * np.swapaxes(V, -1, -2))


def assert_rotations(R, atol=1e-13):
    assert np.isfinite(R).all()
    eye = np.broadcast_to(np.eye(3), R.shape)
    np.testing.assert_allclose(np.swapaxes(R, -1, -2) @ R, eye, atol=atol)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=atol)


def project_quietly(A, W=None):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", glinterp.ProjectionWarning)
        return glinterp.project_so3(A, W)


def test_well_conditioned_batch_matches_svd_to_1e12():
    rng = np.random.default_rng(0)
    A = with_singular_values(rng.uniform(0.3, 3.0, (BATCH, 3)), seed=1)
    ref, _, _ = svd_projection(A)
    np.testing.assert_allclose(glinterp.project_so3(A), ref, atol=1e-12, rtol=0)


def test_ambient_spline_samples_match_svd_to_1e14():
    # The inputs the interpolator produces: linear blends of nearby rotations.
    rng = np.random.default_rng(1)
    R0 = Rotation.random(BATCH, random_state=2).as_matrix()
    u = rng.uniform(0, 1, (BATCH, 1, 1))
    A = (1 - u) * R0 + u * (R0 @ Rotation.from_rotvec(rng.normal(0, 0.8, (BATCH, 3))).as_matrix())
    ref, _, _ = svd_projection(A)
    np.testing.assert_allclose(glinterp.project_so3(A), ref, atol=1e-14, rtol=0)


def test_exact_rotations_are_fixed_points():
    R = Rotation.random(BATCH, random_state=4).as_matrix()
    np.testing.assert_allclose(glinterp.project_so3(R), R, atol=2e-15, rtol=0)


def test_negative_determinant_gets_the_determinant_fix():
    rng = np.random.default_rng(5)
    A = with_singular_values(rng.uniform(0.5, 2.0, (BATCH, 3)), seed=6)
    A[:, :, 0] *= -1                       # reflections: det < 0
    assert (np.linalg.det(A) < 0).all()
    ref, S, d = svd_projection(A)
    assert (d == -1).all()
    R = glinterp.project_so3(A)
    assert_rotations(R)
    tol = 1e-13 / uniqueness_margin(S, d)[:, None, None]
    assert (np.abs(R - ref) <= tol).all()


@pytest.mark.parametrize("smallest", [1e-3, 1e-6, 1e-9, 1e-12, 0.0])   # 0: rank two
def test_near_singular_and_rank_two_match_svd(smallest):
    rng = np.random.default_rng(7)
    sigmas = np.column_stack([rng.uniform(1, 2, BATCH), rng.uniform(0.5, 1, BATCH),
                              np.full(BATCH, smallest)])
    A = with_singular_values(sigmas, seed=8)
    ref, _, _ = svd_projection(A)
    R = glinterp.project_so3(A)
    assert_rotations(R)
    # Still unique (sigma_2 + d sigma_3 ~ sigma_2 > 0): within 1e-10.
    np.testing.assert_allclose(R, ref, atol=1e-10, rtol=0)


def test_rank_one_warns_once_and_returns_rotations():
    rng = np.random.default_rng(11)
    sigmas = np.column_stack([rng.uniform(1, 2, BATCH), np.zeros(BATCH), np.zeros(BATCH)])
    A = with_singular_values(sigmas, seed=12)
    with pytest.warns(glinterp.ProjectionWarning) as record:
        R = glinterp.project_so3(A)
    assert len([w for w in record if w.category is glinterp.ProjectionWarning]) == 1
    assert f"{BATCH} of {BATCH}" in str(record[0].message)
    assert_rotations(R)


@pytest.mark.parametrize("scale", [1e150, 1e-150, 1e100, 1e-100, 1e30, 1e-30])
def test_huge_and_tiny_scales_match_svd(scale):
    rng = np.random.default_rng(13)
    A = with_singular_values(rng.uniform(0.3, 3.0, (BATCH, 3)), seed=14) * scale
    ref, _, _ = svd_projection(A)
    R = glinterp.project_so3(A)
    np.testing.assert_allclose(R, ref, atol=1e-12, rtol=0)


def random_spd(rng, condition):
    Q = Rotation.random(random_state=int(rng.integers(1 << 30))).as_matrix()
    eig = np.geomspace(1.0, condition, 3)
    return (Q * eig) @ Q.T


@pytest.mark.parametrize("condition", [1.0, 10.0, 1e4, 1e8])
def test_general_spd_metric_matches_svd_of_A_W(condition):
    rng = np.random.default_rng(15)
    W = random_spd(rng, condition)
    W = (W + W.T) / 2
    R0 = Rotation.random(BATCH, random_state=16).as_matrix()
    A = R0 + rng.normal(0, 0.3, (BATCH, 3, 3))
    ref, S, d = svd_projection(A, W)
    R = project_quietly(A, W)
    assert_rotations(R)
    # Sensitivity of the rotation factor of A W: ~ eps * cond(A W) / margin.
    tol = 1e-14 * (S[:, 0] / S[:, 2]) / uniqueness_margin(S, d)
    assert (np.abs(R - ref).max(axis=(1, 2)) <= np.maximum(tol, 1e-13)).all()


def test_mixed_batch_each_entry_matches_its_own_projection():
    rng = np.random.default_rng(17)
    parts = [
        Rotation.random(50, random_state=18).as_matrix(),                         # rotations
        with_singular_values(rng.uniform(0.5, 2, (50, 3)), seed=19),              # generic
        with_singular_values(rng.uniform(0.5, 2, (50, 3)), seed=20) * -1,         # det < 0
        with_singular_values(np.column_stack([np.ones(50), np.ones(50), np.full(50, 1e-11)]), 21),
        with_singular_values(rng.uniform(0.5, 2, (50, 3)), seed=22) * 1e150,      # huge
        with_singular_values(rng.uniform(0.5, 2, (50, 3)), seed=23) * 1e-150,     # tiny
        with_singular_values(np.column_stack([np.ones(50), np.full(50, 0.5), np.zeros(50)]), 24),
    ]
    A = np.concatenate(parts)
    order = rng.permutation(len(A))
    A = A[order]
    R = glinterp.project_so3(A)
    assert_rotations(R)
    for k in range(len(A)):
        ref, _, _ = svd_projection(A[k])
        np.testing.assert_allclose(R[k], ref, atol=1e-10, rtol=0, err_msg=f"entry {k}")


def test_batch_shape_is_kept():
    A = with_singular_values(np.random.default_rng(25).uniform(0.5, 2, (120, 3)), 26).reshape(4, 30, 3, 3)
    ref, _, _ = svd_projection(A)
    np.testing.assert_allclose(glinterp.project_so3(A), ref, atol=1e-12, rtol=0)


def test_project_se3_batch_keeps_translation():
    rng = np.random.default_rng(27)
    A = np.zeros((BATCH, 4, 4))
    A[:, :3, :3] = with_singular_values(rng.uniform(0.5, 2, (BATCH, 3)), 28)
    A[:, :3, 3] = rng.normal(size=(BATCH, 3))
    T = glinterp.project_se3(A)
    np.testing.assert_allclose(T[:, :3, :3], svd_projection(A[:, :3, :3])[0], atol=1e-12, rtol=0)
    np.testing.assert_array_equal(T[:, :3, 3], A[:, :3, 3])
    np.testing.assert_array_equal(T[:, 3], np.broadcast_to([0, 0, 0, 1.0], (BATCH, 4)))


@pytest.mark.parametrize("where", [(0, 0, 0), (137, 2, 1)])
def test_nan_in_a_batch_is_rejected_naming_A(where):
    A = Rotation.random(BATCH, random_state=29).as_matrix()
    A[where] = np.nan
    with pytest.raises(glinterp.GlinterpError, match=r"A must be finite.*index"):
        glinterp.project_so3(A)
    with pytest.raises(glinterp.GlinterpError, match="W must be finite"):
        glinterp.project_so3(np.tile(np.eye(3), (BATCH, 1, 1)), W=np.diag([1.0, np.nan, 1.0]))


# --- the kernel itself -------------------------------------------------------

def run_kernel(A):
    """rotation_factor_soa on (n, 3, 3) -> (ok, R) with R (n, 3, 3)."""
    E = np.empty((5, 3, len(A)))
    E[:3] = np.transpose(A, (1, 2, 0))     # the kernel fills the padding rows itself
    # No overflow, 0/0 or x/0 once past the screening (underflow is harmless).
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        ok, scale = _polar.rotation_factor_soa(E)
    return ok, np.transpose(E[:3], (2, 0, 1)) * scale


def test_kernel_accepts_well_conditioned_positive_determinants_only():
    rng = np.random.default_rng(30)
    good = with_singular_values(rng.uniform(0.3, 3.0, (100, 3)), 31)
    reflections = -good[:20]
    singular = with_singular_values(np.column_stack([np.ones(20), np.ones(20), np.full(20, 1e-13)]), 32)
    rank_one = with_singular_values(np.column_stack([np.ones(20), np.zeros(20), np.zeros(20)]), 33)
    huge, tiny = good[:20] * 1e120, good[:20] * 1e-120
    A = np.concatenate([good, reflections, singular, rank_one, huge, tiny])
    ok, R = run_kernel(A)
    assert ok[:100].all()
    assert not ok[100:].any()
    np.testing.assert_allclose(R[:100], svd_projection(good)[0], atol=1e-13, rtol=0)


def test_kernel_never_accepts_a_matrix_that_needs_the_rank_warning():
    # The module docstring's claim: acceptance implies cond(A) <~ 1e5, far from 1e-8.
    rng = np.random.default_rng(34)
    smallest = np.geomspace(1e-12, 1, 400)
    A = with_singular_values(np.column_stack([np.ones(400), rng.uniform(1e-12, 1, 400), smallest]), 35)
    ok, R = run_kernel(A)
    S = np.linalg.svd(A, compute_uv=False)
    assert (S[ok, 2] / S[ok, 0] > 1e-7).all()
    ref = svd_projection(A[ok])[0]
    np.testing.assert_allclose(R[ok], ref, atol=1e-11, rtol=0)


finite_entries = st.floats(-10, 10, allow_nan=False, allow_infinity=False)


@settings(max_examples=60, deadline=None)
@given(arrays(np.float64, (80, 3, 3), elements=finite_entries),
       st.sampled_from([1e-120, 1e-8, 1.0, 1e8, 1e120]))
def test_random_batches_match_svd_where_unique(A, scale):
    A = A * scale
    ref, S, d = svd_projection(A)
    R = project_quietly(A)
    assert_rotations(R, atol=1e-12)
    with np.errstate(divide="ignore", invalid="ignore"):
        margin = uniqueness_margin(S, d)
    unique = margin > 1e-6
    error = np.abs(R - ref).max(axis=(1, 2))
    assert (error[unique] <= np.maximum(1e-13 / margin[unique], 1e-13)).all()


# -- step 0's scaling: the optimal g = (s_1 s_3)^(-1/2) when two singular values coincide --

def double_singular_values(n, seed):
    """n matrices with singular values (a, b, b) or (a, a, b), a/b in [0.2, 0.8] or [1.25, 5]."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(0.2, 5, n)
    b = a * rng.uniform(0.2, 0.8, n) ** rng.choice([-1, 1], n)
    sigmas = np.where(rng.random(n)[:, None] < 0.5, np.column_stack([a, b, b]), np.column_stack([a, a, b]))
    return with_singular_values(sigmas, seed)


def invariants(A):
    """p1 = ||A||_F^2, p2 = ||cof A||_F^2, det A, and cof A (n, 3, 3), from numpy's inverse."""
    det = np.linalg.det(A)
    cof = det[:, None, None] * np.swapaxes(np.linalg.inv(A), -1, -2)
    return (A**2).sum(axis=(1, 2)), (cof**2).sum(axis=(1, 2)), det, cof


def first_step_result(A, backend):
    """Step 0 of the backend's Newton iteration, X_1 (n, 3, 3), and its scaling g (n,)."""
    p1, p2, det, cof = invariants(A)
    if backend == "numba":
        from glinterp import kernels
        ab = np.array([kernels.first_step(p1[i], tuple(cof[i].ravel()), det[i]) for i in range(len(A))])
        X1 = ab[:, 0, None, None] * A + ab[:, 1, None, None] * cof
        # a = g / (2 y) and b = 1 / (2 g y det): g^2 = a / (b det).
        return X1, np.sqrt(ab[:, 0] / (ab[:, 1] * det))
    g = _polar.first_scale(p1, p2, det)
    return (g[:, None, None] * A + cof / (g * det)[:, None, None]) / 2, g


def test_step0_scaling_is_optimal_for_a_double_singular_value():
    A = double_singular_values(300, 51)
    S = np.linalg.svd(A, compute_uv=False)
    X1, g = first_step_result(A, glinterp.backend())
    np.testing.assert_allclose(g, 1 / np.sqrt(S[:, 0] * S[:, 2]), rtol=1e-10)
    # One step maps every singular value to one value; the kernel divides it out.
    S1 = np.linalg.svd(X1, compute_uv=False)
    np.testing.assert_allclose(S1[:, 2] / S1[:, 0], 1.0, rtol=0, atol=1e-11)
    if glinterp.backend() == "numba":
        np.testing.assert_allclose(X1, svd_projection(A)[0], rtol=0, atol=1e-11)


@settings(max_examples=40, deadline=None)
@given(arrays(np.float64, (20, 3, 3), elements=finite_entries), st.sampled_from([1e-40, 1.0, 1e40]))
def test_step0_scaling_lies_between_the_pairwise_ones(A, scale):
    A = A * scale
    A[np.linalg.det(A) < 0] *= -1
    S = np.linalg.svd(A, compute_uv=False)
    keep = S[:, 2] > 1e-6 * S[:, 0]                       # what the screening accepts, roughly
    A, S = A[keep], S[keep]
    if not len(A):
        return
    _, g = first_step_result(A, glinterp.backend())
    assert np.isfinite(g).all() and (g > 0).all()
    assert (g >= (1 - 1e-9) / np.sqrt(S[:, 0] * S[:, 1])).all()
    assert (g <= (1 + 1e-9) / np.sqrt(S[:, 1] * S[:, 2])).all()


def test_step0_scaling_of_nearly_isotropic_matrices_stays_near_optimal():
    # c R, with and without rounding-size noise: the estimate's N and D are rounding
    # noise there, and its regularization keeps g near 1 / c (within 1%, which the
    # step maps to 1 + 5e-5: any g > 0 converges).
    rng = np.random.default_rng(52)
    R = Rotation.random(200, random_state=53).as_matrix()
    c = rng.uniform(0.5, 2, 200)
    for noise in (0.0, 1e-15, 1e-13):
        A = c[:, None, None] * R * (1 + rng.normal(0, noise, (200, 3, 3)))
        _, g = first_step_result(A, glinterp.backend())
        np.testing.assert_allclose(g, 1 / c, rtol=1e-2)
