"""The fast evaluation paths of the curves (per-segment BLAS or per-sample gather,
Newton projection in place, direct layout writing) against scipy's own
evaluation of CubicSpline / CubicHermiteSpline / BPoly / Slerp, projected by
numpy's SVD (tests/_reference.py), never against the library itself."""

import warnings

import numpy as np
import pytest
from scipy.interpolate import BPoly, CubicHermiteSpline, CubicSpline
from scipy.spatial.transform import Rotation, Slerp

import glinterp
from glinterp.min_acceleration import MinAccelerationCurve
from _reference import entries, from_entries, random_spd, svd_project_se3
from glinterp.geodesic import GeodesicCurve
from glinterp.sampling import PoseWriter
from glinterp.splines import BezierCurve, CardinalCurve, NaturalCurve

CHUNK = PoseWriter.CHUNK


def smooth_keys(count, seed, step=0.6):
    """Rigid keys whose rotations turn by ~``step`` rad from one key to the next."""
    rng = np.random.default_rng(seed)
    turns = Rotation.from_rotvec(rng.normal(0, step / np.sqrt(3), (count, 3)))
    rotation = Rotation.identity()
    keys = np.zeros((count, 4, 4))
    for k in range(count):
        rotation = rotation * turns[k]
        keys[k, :3, :3] = rotation.as_matrix()
    keys[:, :3, 3] = np.cumsum(rng.normal(0, 1, (count, 3)), axis=0)
    keys[:, 3, 3] = 1.0
    return keys


def reference_poses(scipy_curve, t, W):
    """scipy's evaluation of the ambient entries, projected by numpy's SVD."""
    return svd_project_se3(from_entries(scipy_curve(t)), W)


def write(fast, t, gl=False, inverse=False, dtype=np.float64):
    out = np.empty((t.size, 16) if gl else (t.size, 4, 4), dtype=dtype)
    fast.write(t, out, gl=gl, inverse=inverse)
    return out


def natural_pair(count, seed):
    keys = smooth_keys(count, seed)
    times = np.sort(np.random.default_rng(seed).uniform(0, 10, count))
    times[0], times[-1] = 0.0, 10.0
    return (NaturalCurve(times, entries(keys)),
            CubicSpline(times, entries(keys), bc_type="natural"), times)


def t_values(times, n, order):
    t = np.linspace(times[0], times[-1], n)
    if order == "shuffled":
        t = np.random.default_rng(1).permutation(t)
    return t


@pytest.mark.parametrize("count, n, order", [
    (4, 3 * CHUNK + 17, "sorted"),      # long runs per segment: one BLAS product each
    (2000, 5000, "sorted"),             # short runs: per-sample gather
    (50, 20000, "shuffled"),            # unsorted (interp(t)): gather
    (2, 1, "sorted"),                   # a single sample, a single segment
])
def test_natural_fast_path_matches_scipy_cubic_spline(count, n, order):
    curve, spline, times = natural_pair(count, seed=count)
    W = random_spd(np.random.default_rng(2), condition=5.0)
    t = t_values(times, n, order)
    np.testing.assert_allclose(write(curve.pose_writer(W), t), reference_poses(spline, t, W),
                               atol=1e-11, rtol=0)


def test_cardinal_fast_path_matches_scipy_hermite_spline():
    keys = smooth_keys(9, seed=3)
    times = np.arange(9.0) - 1.0
    tension = 0.3
    values = entries(keys)
    curve = CardinalCurve(times, values, tension)
    slopes = (1 - tension) * (values[2:] - values[:-2]) / (times[2:] - times[:-2])[:, None]
    hermite = CubicHermiteSpline(times[1:-1], values[1:-1], slopes)
    t = np.linspace(times[1], times[-2], 2 * CHUNK + 3)
    W = np.diag([1.0, 2.0, 0.5])
    np.testing.assert_allclose(write(curve.pose_writer(W), t), reference_poses(hermite, t, W),
                               atol=1e-11, rtol=0)


@pytest.mark.parametrize("count", [2, 4, 12, 64, 65, 300])   # direct powers up to 64, log space beyond
def test_bezier_matches_scipy_bpoly(count):
    keys = smooth_keys(count, seed=count, step=0.2)
    values = entries(keys)
    curve = BezierCurve(np.linspace(2.0, 5.0, count), values)
    bpoly = BPoly(values[:, None, :], [2.0, 5.0])
    t = np.linspace(2.0, 5.0, 3001)
    scale = np.abs(values).max()
    np.testing.assert_allclose(curve(t), bpoly(t), atol=1e-12 * scale, rtol=0)
    np.testing.assert_allclose(write(curve.pose_writer(np.eye(3)), t),
                               reference_poses(bpoly, t, np.eye(3)), atol=1e-11 * scale, rtol=0)


def test_geodesic_matches_scipy_slerp_and_linear_translation():
    keys = smooth_keys(30, seed=5, step=1.5)
    times = np.cumsum(np.random.default_rng(6).uniform(0.2, 2.0, 30))
    curve = GeodesicCurve(times, keys)
    t = np.linspace(times[0], times[-1], CHUNK + 999)
    slerp = Slerp(times, Rotation.from_matrix(keys[:, :3, :3]))
    got = curve(t)
    np.testing.assert_allclose(got[:, :3, :3], slerp(t).as_matrix(), atol=1e-12, rtol=0)
    for axis in range(3):
        np.testing.assert_allclose(got[:, axis, 3], np.interp(t, times, keys[:, axis, 3]),
                                   atol=1e-12, rtol=0)
    np.testing.assert_array_equal(got[:, 3], np.broadcast_to([0, 0, 0, 1.0], (t.size, 4)))


def test_layouts_gl_inverse_and_float32():
    curve, spline, times = natural_pair(6, seed=7)
    fast = curve.pose_writer(np.eye(3))
    t = t_values(times, CHUNK + 5, "sorted")
    ref = reference_poses(spline, t, np.eye(3))
    ref_inverse = np.linalg.inv(ref)
    column_major = np.swapaxes(ref, -1, -2).reshape(-1, 16)
    np.testing.assert_allclose(write(fast, t, gl=True), column_major, atol=1e-11, rtol=0)
    np.testing.assert_allclose(write(fast, t, inverse=True), ref_inverse, atol=1e-10, rtol=0)
    np.testing.assert_allclose(write(fast, t, gl=True, inverse=True),
                               np.swapaxes(ref_inverse, -1, -2).reshape(-1, 16), atol=1e-10, rtol=0)
    # float32: exactly the float64 result rounded once.
    np.testing.assert_array_equal(write(fast, t, gl=True, dtype=np.float32),
                                  write(fast, t, gl=True).astype(np.float32))


def test_rejected_samples_fall_back_to_the_svd_and_warn():
    # Two keys 180 degrees apart about z: the linear midpoint has rank 1.
    keys = np.tile(np.eye(4), (2, 1, 1))
    keys[1, :2, :2] = [[-1, 0], [0, -1]]
    keys[1, :3, 3] = [1.0, 2.0, 3.0]
    times = np.array([0.0, 1.0])
    fast = NaturalCurve(times, entries(keys)).pose_writer(np.eye(3))
    t = np.linspace(0, 1, 2 * CHUNK + 1)         # includes t = 0.5 exactly
    with pytest.warns(glinterp.ProjectionWarning):
        got = write(fast, t)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", glinterp.ProjectionWarning)
        ref = reference_poses(CubicSpline(times, entries(keys), bc_type="natural"), t, np.eye(3))
    assert np.isfinite(got).all()
    R = got[:, :3, :3]
    np.testing.assert_allclose(np.swapaxes(R, -1, -2) @ R, np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    unique = np.abs(t - 0.5) > 1e-3
    np.testing.assert_allclose(got[unique], ref[unique], atol=1e-9, rtol=0)


@pytest.mark.parametrize("method", glinterp.METHODS)
@pytest.mark.parametrize("inverse", [False, True])
def test_interpolator_sample_and_gl_match_the_reference_pipeline(method, inverse):
    keys = smooth_keys(7, seed=8)
    # geodesic ignores W; min_acceleration is defined for W = I only.
    W = None if method in ("geodesic", "min_acceleration") else random_spd(np.random.default_rng(9), condition=3.0)
    interp = glinterp.Interpolator(method, W=W, keys=keys, interpolate_inverse=inverse)
    n = CHUNK + 321
    source = np.linalg.inv(keys) if inverse else keys
    knots = interp.times
    if method == "natural":
        ambient = CubicSpline(knots, entries(source), bc_type="natural")
    elif method == "cardinal":
        values = entries(source)
        slopes = (values[2:] - values[:-2]) / (knots[2:] - knots[:-2])[:, None]
        ambient = CubicHermiteSpline(knots[1:-1], values[1:-1], slopes)
    elif method == "bezier":
        ambient = BPoly(entries(source)[:, None, :], [knots[0], knots[-1]])
    t = np.linspace(*interp.domain, n)
    if method == "geodesic":
        ref = np.zeros((n, 4, 4))
        ref[:, :3, :3] = Slerp(knots, Rotation.from_matrix(source[:, :3, :3]))(t).as_matrix()
        ref[:, :3, 3] = np.stack([np.interp(t, knots, source[:, i, 3]) for i in range(3)], -1)
        ref[:, 3, 3] = 1.0
    elif method == "min_acceleration":
        # The wiring (sampling, GL layout, inverse) against the class built directly on the
        # unit-time knots; the curve itself is checked in tests/test_min_acceleration.py.
        ref = MinAccelerationCurve(knots, source)(t)
    else:
        ref = reference_poses(ambient, t, interp.W)
    if inverse:
        ref = np.linalg.inv(ref)
    np.testing.assert_allclose(interp.sample(n), ref, atol=1e-10, rtol=0)
    gl = interp.getGLInterpolation(n)
    np.testing.assert_allclose(gl, np.swapaxes(ref, -1, -2).reshape(n, 16), atol=1e-10, rtol=0)
    gl32 = interp.getGLInterpolation(n, dtype=np.float32)
    assert gl32.dtype == np.float32 and gl32.flags.c_contiguous
    np.testing.assert_array_equal(gl32, gl.astype(np.float32))
    np.testing.assert_allclose(interp(t[::97]), ref[::97], atol=1e-10, rtol=0)


def test_threads_sampling_at_once_get_their_own_scratch():
    # The chunk buffers are reused per thread: concurrent calls must not mix.
    from concurrent.futures import ThreadPoolExecutor
    interps = [glinterp.Interpolator(method, keys=smooth_keys(6, seed=s))
               for s, method in enumerate(["natural", "bezier", "cardinal", "natural"])]
    n = 2 * CHUNK + 11
    expected = [interp.sample(n) for interp in interps]
    with ThreadPoolExecutor(4) as pool:
        for _ in range(3):
            results = list(pool.map(lambda interp: interp.sample(n), interps))
            for got, want in zip(results, expected):
                np.testing.assert_array_equal(got, want)
