"""The numpy backend's fast paths (glinterp/_polar.py, glinterp/sampling.py): correctness only.

Aligned scratch, the per-matrix Newton stop with its per-matrix scale, sorted
against shuffled parameters, any number of workers, checked against numpy's
SVD and scipy's CubicSpline (tests/_reference.py), never against glinterp
itself. Speed is measured in benchmarks/numpy_path.py, not here.
"""

import numpy as np
import pytest
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

import glinterp
from glinterp import _polar
from glinterp.curve_derivatives import RATE_CHUNK
from glinterp.sampling import CHUNK

from _reference import entries, from_entries, svd_project_se3, svd_project_so3


def with_singular_values(sigmas, seed):
    """Matrices U diag(sigmas) V^T with random rotations U, V; sigmas (n, 3)."""
    U = Rotation.random(len(sigmas), random_state=seed).as_matrix()
    V = Rotation.random(len(sigmas), random_state=seed + 1).as_matrix()
    return U @ (np.asarray(sigmas)[:, :, None] * np.swapaxes(V, -1, -2))


def newton(A):
    """rotation_factor_scaled on (n, 3, 3) -> (ok, R, scale), R (n, 3, 3) = Y * scale."""
    E = _polar.aligned_empty((5, 3, len(A)))
    E[:3] = np.transpose(A, (1, 2, 0))
    with np.errstate(over="raise", invalid="raise", divide="raise"):
        ok, scale = _polar.rotation_factor_scaled(E)
    return ok, np.transpose(E[:3] * scale, (2, 0, 1)), scale


def natural_reference(interp, t):
    """scipy's natural CubicSpline on the 12 entries, then the SVD projection."""
    spline = CubicSpline(interp.times, entries(interp.keys), bc_type="natural")
    return svd_project_se3(from_entries(spline(t)))


@pytest.mark.parametrize("shape", [(7,), (18, CHUNK), (2, 3, 3, 5)])
def test_aligned_empty_starts_on_a_64_byte_boundary(shape):
    a = _polar.aligned_empty(shape)
    assert a.shape == shape and a.dtype == np.float64 and a.flags.c_contiguous
    assert a.ctypes.data % 64 == 0


def test_scratch_rows_are_aligned():
    V, work = _polar.scratch(18)
    assert V.shape == (18, CHUNK) and work.shape == (2, 3, 3, CHUNK)
    assert all(V[r].ctypes.data % 64 == 0 for r in range(18))
    assert all(work[i, j, k].ctypes.data % 64 == 0 for i in range(2) for j in range(3) for k in range(3))


def test_scaled_factors_are_the_svd_polar_factors():
    rng = np.random.default_rng(40)
    A = with_singular_values(rng.uniform(0.3, 3.0, (500, 3)), 41)
    ok, R, scale = newton(A)
    assert ok.all()
    assert scale.shape == (500,) and np.isfinite(scale).all()
    np.testing.assert_allclose(R, svd_project_so3(A), atol=1e-13, rtol=0)


def test_a_matrix_result_does_not_depend_on_its_neighbours():
    # Well-conditioned matrices pass after 3-4 steps, cond ~ 1e3 ones need more:
    # alone or next to the slow ones, each matrix gets the same bits.
    rng = np.random.default_rng(42)
    easy = with_singular_values(rng.uniform(0.9, 1.1, (64, 3)), 43)
    slow = with_singular_values(np.column_stack([np.full(64, 30.0), np.ones(64), np.full(64, 0.03)]), 45)
    ok_alone, alone, _ = newton(easy)
    mixed = np.empty((128, 3, 3))
    mixed[0::2], mixed[1::2] = easy, slow
    ok_mixed, together, _ = newton(mixed)
    assert ok_alone.all() and ok_mixed.all()
    assert np.array_equal(together[0::2], alone)
    np.testing.assert_allclose(together[1::2], svd_project_so3(slow), atol=1e-12, rtol=0)


def test_a_matrix_alone_gets_the_bits_it_gets_in_a_batch():
    # A chunk of one matrix is the case where numpy reduces differently (its nine
    # squares are contiguous): the compiled rate kernels' rejected samples are recomputed
    # here together, so with a chunk of any size, and must not depend on how many.
    rng = np.random.default_rng(46)
    A = with_singular_values(rng.uniform(0.05, 5.0, (200, 3)), 47)
    ok, together, _ = newton(A)
    for i in range(len(A)):
        ok_alone, alone, _ = newton(A[i:i + 1])
        assert ok_alone[0] == ok[i]
        assert np.array_equal(alone[0], together[i]), i


def test_rejected_matrices_stay_rejected_and_the_others_exact():
    rng = np.random.default_rng(46)
    good = with_singular_values(rng.uniform(0.5, 2.0, (30, 3)), 47)
    A = np.concatenate([good, -good[:10], good[:10] * 1e-120])
    ok, R, _ = newton(A)
    assert ok[:30].all() and not ok[30:].any()
    np.testing.assert_allclose(R[:30], svd_project_so3(good), atol=1e-13, rtol=0)


def test_soa_entry_point_multiplies_the_scale_in():
    rng = np.random.default_rng(48)
    A = with_singular_values(rng.uniform(0.5, 2.0, (40, 3)), 49)
    E = np.empty((5, 3, 40))
    E[:3] = np.transpose(A, (1, 2, 0))
    ok, inv_scale = _polar.rotation_factor_soa(E)
    assert ok.all() and inv_scale == 1.0
    np.testing.assert_allclose(np.transpose(E[:3], (2, 0, 1)), svd_project_so3(A), atol=1e-13, rtol=0)


@pytest.mark.parametrize("n", [1, 5, CHUNK - 1, CHUNK + 1, 3 * CHUNK + 17])
def test_natural_sample_matches_cubic_spline_and_svd(evaluation_backend, n):
    interp = glinterp.paper_interpolator("natural")
    t = np.linspace(*interp.domain, n)
    np.testing.assert_allclose(interp.sample(n), natural_reference(interp, t), atol=1e-12, rtol=0)


@pytest.mark.parametrize("inverse", [False, True], ids=["poses", "inverse"])
@pytest.mark.parametrize("method", ["natural", "bezier", "geodesic"])
def test_shuffled_t_gives_the_sorted_poses_bit_for_bit(evaluation_backend, method, inverse):
    interp = glinterp.paper_interpolator(method).copy(interpolate_inverse=inverse)
    t = np.linspace(*interp.domain, 2 * CHUNK + 123)
    order = np.random.default_rng(50).permutation(t.size)
    shuffled = interp(t[order])
    assert np.array_equal(shuffled, interp(t)[order])
    np.testing.assert_array_equal(shuffled[:, 3], np.broadcast_to([0.0, 0.0, 0.0, 1.0], (t.size, 4)))


def test_shuffled_t_matches_the_reference(evaluation_backend):
    interp = glinterp.paper_interpolator("natural")
    t = np.random.default_rng(51).uniform(*interp.domain, CHUNK + 99)
    np.testing.assert_allclose(interp(t), natural_reference(interp, t), atol=1e-12, rtol=0)


@pytest.mark.parametrize("workers", [2, 3, -1])
@pytest.mark.parametrize("n", [2 * CHUNK, 5 * CHUNK + 7])
def test_workers_give_identical_results(evaluation_backend, workers, n):
    interp = glinterp.paper_interpolator("natural")
    assert np.array_equal(interp.sample(n, workers=workers), interp.sample(n))
    t = np.random.default_rng(52).permutation(np.linspace(*interp.domain, n))
    assert np.array_equal(interp(t, workers=workers), interp(t))
    gl = interp.getGLInterpolation(n, dtype=np.float32, workers=workers)
    assert np.array_equal(gl, interp.getGLInterpolation(n, dtype=np.float32))



# The sort of unsorted t (glinterp/sampling.py sorting_order) and what it must keep: the
# chunks of the sorted evaluation, sample for sample, since a sample's curve rows are one
# column of a BLAS product whose rounding depends on the run around it.

def _ulps_above(x, count):
    """``count`` consecutive floats from ``x`` up."""
    return (np.full(count, x).view(np.int64) + np.arange(count)).view(np.float64)


@pytest.mark.parametrize("case", ["shuffled", "uniform", "ties", "signs", "within_ulps", "tiny"])
def test_sorting_order_is_the_stable_argsort(case):
    rng = np.random.default_rng(60)
    t = {"shuffled": rng.permutation(np.linspace(-2.0, 3.0, 100_003)),
         # 2**20 samples: some pairs share all but the low 20 bits (the fix-up path)
         "uniform": rng.uniform(0.0, 1.0, 1 << 20),
         "ties": rng.choice(np.linspace(0.0, 1.0, 7), 50_000),
         "signs": rng.choice([-np.inf, -3.5, -1e-300, -0.0, 0.0, 5e-324, 2.0, np.inf], 20_000),
         # one key bucket, descending: the keys alone would give the reverse order
         "within_ulps": _ulps_above(1.0, 4096)[::-1].copy(),
         "tiny": np.array([0.25])}[case]
    order, sorted_t = glinterp.sampling.sorting_order(t)
    expected = np.argsort(t, kind="stable")
    if case == "signs":      # -0.0 == 0.0, but every -0.0 sorts first (documented)
        expected = np.lexsort((np.signbit(t) == 0, t))
        assert np.array_equal(np.signbit(t[order]), np.signbit(t[expected]))
    assert order.dtype == np.int64 and np.array_equal(order, expected)
    assert np.array_equal(sorted_t, t[expected])


def test_sorting_order_of_no_samples():
    order, sorted_t = glinterp.sampling.sorting_order(np.empty(0))
    assert order.shape == sorted_t.shape == (0,)


@pytest.mark.parametrize("method", ["natural", "bezier", "geodesic"])
def test_repeated_t_gives_the_stably_sorted_poses_bit_for_bit(evaluation_backend, method):
    # Ties around chunk boundaries, the domain's ends among them: equal t in different
    # runs need not get the same bits (the geodesic's t = 1 does not), so the sorted
    # evaluation these are compared with is that of the stably sorted t.
    interp = glinterp.paper_interpolator(method)
    rng = np.random.default_rng(61)
    t = rng.choice(np.linspace(*interp.domain, 37), 3 * CHUNK + 5)
    order = np.argsort(t, kind="stable")
    expected = interp(t[order])
    got = np.empty_like(expected)
    got[order] = expected
    assert np.array_equal(interp(t), got)
    assert np.array_equal(interp(t, workers=2), got)


@pytest.mark.parametrize("n", [CHUNK + 1, 2 * CHUNK + 1])
def test_a_single_sample_chunk_and_run_match_the_sorted_poses(evaluation_backend, n):
    # The last chunk holds one sample (evaluated on its own, not by a BLAS product), and
    # 0.5, alone in the segment [1/3, 2/3], is a run of one sample (a matrix-vector
    # product) inside the chunk before it.
    interp = glinterp.paper_interpolator("natural")
    t = np.concatenate([np.linspace(0.0, 0.3, n - 2), [0.5, 0.9]])
    perm = np.random.default_rng(62).permutation(n)
    assert np.array_equal(interp(t[perm]), interp(np.sort(t))[np.argsort(np.argsort(t[perm]))])


def test_many_uniform_samples_give_the_sorted_poses_bit_for_bit(evaluation_backend):
    # 2**19 + 7 uniform samples: some pairs are within the sort keys' resolution.
    interp = glinterp.paper_interpolator("natural")
    t = np.random.default_rng(63).uniform(*interp.domain, (1 << 19) + 7)
    order = np.argsort(t, kind="stable")
    expected = interp(t[order])
    got = interp(t)
    assert np.array_equal(got[order], expected)


def test_shuffled_t_gives_the_sorted_rates_bit_for_bit(evaluation_backend):
    # Beyond one chunk of rates the numpy path sorts (glinterp/parallel.py rates_parallel);
    # within one it evaluates t as it comes, with other bits.
    interp = glinterp.paper_interpolator("natural")
    t = np.linspace(*interp.domain, RATE_CHUNK + 123)
    perm = np.random.default_rng(64).permutation(t.size)
    for workers in (1, 2):
        assert np.array_equal(interp(t[perm], order=1, workers=workers), interp(t, order=1)[perm])


@pytest.mark.parametrize("layout", ["gl32", "inverse"])
def test_write_parallel_scatters_shuffled_t_like_one_writer(evaluation_backend, layout):
    # Each piece writes its chunks through a one-chunk buffer scattered into place:
    # every layout of the output, any workers, the sorted evaluation's bits.
    from glinterp.geodesic import GeodesicCurve
    from glinterp.parallel import write_parallel
    interp = glinterp.paper_interpolator("geodesic")
    curve = GeodesicCurve(interp.times, interp.keys)
    n = 3 * CHUNK + 17
    t = np.random.default_rng(65).uniform(*curve.domain, n)
    shape, dtype, flags = {"gl32": ((n, 16), np.float32, {"gl": True}),
                           "inverse": ((n, 4, 4), np.float64, {"inverse": True})}[layout]
    order = np.argsort(t, kind="stable")
    expected = np.empty(shape, dtype)
    curve.write(t[order], expected, **flags)
    for workers in (1, 2, 3):
        out = np.zeros(shape, dtype)
        write_parallel(curve, t, out, workers, zeroed=True, **flags)
        assert np.array_equal(out[order], expected), workers
