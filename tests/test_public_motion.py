"""Derivatives, cost and singular intervals through the public Interpolator API, and the
fifth method, against references independent of glinterp's derivative code: 8th-order
central finite differences of the shipped order-0 poses, scipy's rotations and splines,
and closed forms."""

import warnings
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation

import glinterp
from glinterp import Cost, GlinterpError, Interpolator, ProjectionWarning, SingularInterval
from _reference import random_rigid, random_spd
from _reference_derivatives import angle_between, finite_difference, poses, random_walk_keys

METHODS = glinterp.METHODS
PROJECTED = ("natural", "cardinal", "bezier")


def vee_of_skew(X):
    return 0.5 * np.array([X[2, 1] - X[1, 2], X[0, 2] - X[2, 0], X[1, 0] - X[0, 1]])


def fd_rates(interp, t, h, frame):
    """[omega, v] and [d omega/dt, d2p/dt2] from finite differences of interp(t) (order 0)."""
    M = interp(t)
    dM, ddM = (finite_difference(lambda s: interp(s), t, h, d) for d in (1, 2))
    R = M[:3, :3]
    if frame == "world":
        omega, alpha = vee_of_skew(dM[:3, :3] @ R.T), vee_of_skew(ddM[:3, :3] @ R.T)
    else:
        omega, alpha = vee_of_skew(R.T @ dM[:3, :3]), vee_of_skew(R.T @ ddM[:3, :3])
    return np.concatenate([omega, dM[:3, 3]]), np.concatenate([alpha, ddM[:3, 3]])


def piece_breaks(interp):
    times = interp.times
    if interp.method == "min_acceleration":
        # Its pieces (SUBDIVISIONS per key segment for these keys, none turning far): a
        # finite-difference stencil across a piece's end sees the jerk jump there.
        from glinterp.min_acceleration import MinAccelerationCurve
        fractions = np.arange(MinAccelerationCurve.SUBDIVISIONS) / MinAccelerationCurve.SUBDIVISIONS
        return np.append(times[:-1, None] + np.diff(times)[:, None] * fractions, times[-1])
    return {"cardinal": times[1:-1], "bezier": times[[0, -1]]}.get(interp.method, times)


def interior(interp, rng, count, margin):
    breaks = piece_breaks(interp)
    out = []
    while len(out) < count:
        t = rng.uniform(breaks[0], breaks[-1])
        if np.min(np.abs(breaks - t)) > margin:
            out.append(t)
    return np.array(out)


CASES = [(m, w, inv) for m in METHODS for w in ("identity", "spd") for inv in (False, True)
         if not (m not in PROJECTED and w == "spd")]


@pytest.mark.parametrize("method,metric,inverse", CASES)
@pytest.mark.parametrize("frame", ["world", "body"])
def test_derivatives_match_finite_differences_of_the_poses(method, metric, inverse, frame):
    rng = np.random.default_rng(zlib.crc32(repr((method, metric, inverse, frame)).encode()))
    W = random_spd(rng, condition=4.0) if metric == "spd" else None
    times = np.cumsum(rng.uniform(0.5, 1.5, 6))
    interp = Interpolator(method, W=W, interpolate_inverse=inverse, keys=random_walk_keys(rng, 6, 50.0),
                          times=times)
    h = 2e-3
    t = interior(interp, rng, 4, margin=6 * h)
    first, second = interp(t, order=1, frame=frame), interp(t, order=2, frame=frame)
    assert first.shape == second.shape == (4, 6)
    for i, ti in enumerate(t):
        ref1, ref2 = fd_rates(interp, ti, h, frame)
        assert np.abs(first[i] - ref1).max() <= 1e-8 * max(1.0, np.abs(ref1).max()), ti
        assert np.abs(second[i] - ref2).max() <= 1e-6 * max(1.0, np.abs(ref2).max()), ti


def test_geodesic_angular_velocity_is_the_log_over_the_interval_and_jumps_at_keys():
    rng = np.random.default_rng(2)
    keys = random_walk_keys(rng, 5, 100.0)
    times = np.array([0.0, 0.3, 0.5, 1.1, 1.4])
    interp = Interpolator("geodesic", keys=keys, times=times)
    R = keys[:, :3, :3]
    logs = Rotation.from_matrix(np.swapaxes(R[:-1], -1, -2) @ R[1:]).as_rotvec() / np.diff(times)[:, None]
    steps = np.diff(keys[:, :3, 3], axis=0) / np.diff(times)[:, None]
    t = np.concatenate([rng.uniform(0, 1.4, 30), times])
    # At a key time, the segment that starts there; at the last time, the last segment.
    segment = np.clip(np.searchsorted(times, t, side="right") - 1, 0, 3)
    body = interp(t, order=1, frame="body")
    assert np.allclose(body[:, :3], logs[segment], atol=1e-12)
    assert np.allclose(body[:, 3:], steps[segment], atol=1e-12)
    world = interp(t, order=1)
    assert np.allclose(world[:, :3], np.einsum("nij,nj->ni", interp(t)[:, :3, :3], logs[segment]), atol=1e-12)
    assert np.abs(interp(t, order=2)).max() < 1e-10


def test_single_axis_natural_curve_turns_at_the_rate_of_its_projected_angle():
    angles = np.radians([0.0, 50.0, 80.0, 170.0, 200.0])
    keys = poses(Rotation.from_rotvec(np.outer(angles, [1.0, 0, 0])).as_matrix(), np.zeros((5, 3)))
    interp = Interpolator("natural", keys=keys)
    t = np.linspace(0.0, 1.0, 23)
    C = CubicSpline(interp.times, np.cos(angles), bc_type="natural")
    S = CubicSpline(interp.times, np.sin(angles), bc_type="natural")
    expected = (C(t) * S(t, 1) - S(t) * C(t, 1)) / (C(t) ** 2 + S(t) ** 2)
    for frame in ("world", "body"):
        omega = interp.sample(23, order=1, frame=frame)
        assert np.allclose(omega[:, 0], expected, rtol=1e-12, atol=1e-12)
        assert np.abs(omega[:, 1:3]).max() < 1e-12


def test_world_and_body_angular_accelerations_have_equal_norms():
    rng = np.random.default_rng(5)
    for method in METHODS:
        W = random_spd(rng) if method in PROJECTED else None
        interp = Interpolator(method, W=W, keys=random_walk_keys(rng, 7, 80.0))
        world, body = (interp.sample(301, order=2, frame=f) for f in ("world", "body"))
        assert np.allclose(np.linalg.norm(world[:, :3], axis=1), np.linalg.norm(body[:, :3], axis=1),
                           rtol=1e-10, atol=1e-12), method
        assert np.array_equal(world[:, 3:], body[:, 3:])


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), method=st.sampled_from(METHODS),
       frame=st.sampled_from(["world", "body"]), inverse=st.booleans())
def test_order_two_is_the_derivative_of_order_one(seed, method, frame, inverse):
    rng = np.random.default_rng(seed)
    W = random_spd(rng, condition=3.0) if method in PROJECTED else None
    interp = Interpolator(method, W=W, interpolate_inverse=inverse, keys=random_walk_keys(rng, 5, 45.0))
    h = 1e-3
    t = interior(interp, rng, 1, margin=6 * h)[0]
    reference = finite_difference(lambda s: interp(s, order=1, frame=frame), t, h)
    assert np.abs(interp(t, order=2, frame=frame) - reference).max() <= 1e-7 * max(1.0, np.abs(reference).max())


def test_sample_and_call_agree_and_order_zero_is_unchanged():
    interp = glinterp.paper_interpolator("cardinal", W=np.diag([1.0, 2.0, 3.0]))
    t = np.linspace(*interp.domain, 1001)
    for order in (1, 2):
        assert np.array_equal(interp.sample(1001, order=order), interp(t, order=order))
    assert np.array_equal(interp.sample(1001, order=0), interp.sample(1001))
    assert np.array_equal(interp(t, order=0), interp(t))
    assert interp(0.5, order=1).shape == (6,)
    assert interp(t.reshape(7, 11, 13), order=2, frame="body").shape == (7, 11, 13, 6)


# ----------------------------------------------------------------------------
# cost()

def fd_acceleration_cost(interp):
    """int |d omega/dt|^2, int |d2p/dt2|^2 from finite differences of the shipped poses."""
    nodes, weights = np.polynomial.legendre.leggauss(12)
    totals = np.zeros(2)
    breaks = piece_breaks(interp)
    for lo, hi in zip(breaks[:-1], breaks[1:]):
        cuts = np.linspace(lo, hi, 9)
        for a, b in zip(cuts[:-1], cuts[1:]):
            for x, w in zip(0.5 * (a + b) + 0.5 * (b - a) * nodes, 0.5 * (b - a) * weights):
                step = min(1e-3, min(x - lo, hi - x) / 4.5)
                _, second = fd_rates(interp, x, step, "body")
                totals += w * np.array([second[:3] @ second[:3], second[3:] @ second[3:]])
    return totals


@pytest.mark.parametrize("method", METHODS)
def test_cost_matches_finite_differences_of_the_poses_on_the_paper_keys(method):
    interp = glinterp.paper_interpolator(method)
    ours = interp.cost()
    assert isinstance(ours, Cost) and ours.total == ours.rotation + ours.translation
    reference = fd_acceleration_cost(interp)
    assert ours.rotation == pytest.approx(reference[0], rel=1e-6, abs=1e-6)
    assert ours.translation == pytest.approx(reference[1], rel=1e-6, abs=1e-6)


def test_cost_closed_forms():
    # Geodesic: the distance cost is the sum of the key angles and of the key distances.
    rng = np.random.default_rng(8)
    keys = random_walk_keys(rng, 6, 120.0)
    geodesic = Interpolator("geodesic", keys=keys, times=np.cumsum(rng.uniform(0.2, 2.0, 6)))
    R = keys[:, :3, :3]
    distance = geodesic.cost("distance")
    assert distance.rotation == pytest.approx(Rotation.from_matrix(np.swapaxes(R[:-1], -1, -2) @ R[1:])
                                              .magnitude().sum(), rel=1e-12)
    assert distance.translation == pytest.approx(np.linalg.norm(np.diff(keys[:, :3, 3], axis=0), axis=1).sum(),
                                                 rel=1e-12)
    # Natural and min_acceleration translate along the natural cubic: int |S''|^2 and int |S'''|^2.
    spline = CubicSpline(geodesic.times, keys[:, :3, 3], bc_type="natural")
    second = sum(quad(lambda s: float(np.sum(spline(s, 2) ** 2)), lo, hi, epsrel=1e-13)[0]
                 for lo, hi in zip(spline.x[:-1], spline.x[1:]))
    third = np.sum(np.sum((6 * spline.c[0]) ** 2, axis=1) * np.diff(spline.x))
    for method in ("natural", "min_acceleration"):
        interp = geodesic.copy(method=method)
        assert interp.cost().translation == pytest.approx(second, rel=1e-10)
    for method in ("natural", "min_acceleration"):
        assert geodesic.copy(method=method).cost("jerk").translation == pytest.approx(third, rel=1e-10)


@pytest.mark.parametrize("method", METHODS)
def test_cost_of_huge_translations_is_the_scaled_cost_or_a_clear_overflow(method):
    # Translation costs scale as s^p (p = 1 for distance, 2 for acceleration), rotation
    # costs not at all. The integrand's squares overflowed from |p| ~ 1e154 on, and the
    # quadrature then reported a singular set that is not there.
    def keys(s):
        return [glinterp.translation(s * k * k, -s * k, 0) @ glinterp.rotation(10 * k, 0, 0, 1) for k in range(5)]
    unit = Interpolator(method, keys=keys(1.0))
    huge = Interpolator(method, keys=keys(1e200))
    assert huge.cost("distance").translation == pytest.approx(1e200 * unit.cost("distance").translation, rel=1e-9)
    assert huge.cost("distance").rotation == pytest.approx(unit.cost("distance").rotation, rel=1e-9)
    if unit.cost().translation > 0.0:      # the geodesic's is 0
        with pytest.raises(GlinterpError, match=r"the acceleration cost overflows float64 \(key times spanning 1, "
                           r"translations up to 1\.6e\+201\)"):
            huge.cost()
    else:
        assert huge.cost() == unit.cost()


@pytest.mark.parametrize("method", METHODS)
def test_a_cost_that_key_times_scale_beyond_float64_is_a_clear_error(method):
    # The jerk cost scales as span^-5: 1e475 at key times 1e-95 apart. Python's float
    # power raised OverflowError there.
    keys = [glinterp.translation(k, 0, 0) @ glinterp.rotation(10 * k, 0, 0, 1) for k in range(5)]
    interp = Interpolator(method, keys=keys, times=np.arange(5) * 2.5e-96)
    with pytest.raises(GlinterpError, match=r"the jerk cost overflows float64 \(key times spanning [15]e-9[56], "
                       r"translations up to 4\)"):
        interp.cost("jerk")
    # The distance cost does not depend on the time scale.
    assert interp.cost("distance").translation == pytest.approx(
        Interpolator(method, keys=keys, times=np.arange(5) * 0.25).cost("distance").translation, rel=1e-12)


def test_cost_of_the_paper_keys_natural_is_1555():
    assert round(glinterp.paper_interpolator("natural").cost().rotation) == 1555


# ----------------------------------------------------------------------------
# Singular intervals and the build-time warning.

def two_keys(angle_degrees):
    R1 = Rotation.from_rotvec([0.0, 0.0, np.radians(angle_degrees)]).as_matrix()
    return poses(np.array([np.eye(3), R1]), np.array([[0.0, 0, 0], [1.0, 2.0, 3.0]]))


@pytest.mark.parametrize("angle", [178.0, 179.9, 180.0])
def test_nearly_opposite_keys_warn_once_naming_keys_interval_and_remedy(angle):
    interp = Interpolator("natural", keys=two_keys(angle))
    with pytest.warns(ProjectionWarning) as record:
        interp.sample(1001)
    assert len(record) == 1
    message = str(record[0].message)
    (interval,) = interp.singular_intervals
    assert isinstance(interval, SingularInterval)
    assert (interval.key_before, interval.key_after) == (0, 1)
    assert interval.start < 0.5 < interval.stop
    assert "between keys 0 and 1" in message and f"{interval.start:.6g}" in message
    assert "'min_acceleration'" in message and "'geodesic'" in message and "add a key" in message
    with warnings.catch_warnings():     # once per build: not again on further calls
        warnings.simplefilter("error")
        interp.sample(11)
        interp(0.3)


def test_no_warning_on_the_paper_keys_or_natural_cardinal_keys_up_to_150_degrees():
    rng = np.random.default_rng(2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for method in METHODS:
            interp = glinterp.paper_interpolator(method)
            interp.sample(1000)
            if method != "bezier":
                assert interp.singular_intervals == ()
        for trial in range(10):
            count = int(rng.integers(4, 10))
            axes = rng.normal(size=(count - 1, 3))
            axes /= np.linalg.norm(axes, axis=1, keepdims=True)
            steps = Rotation.from_rotvec(axes * np.radians(rng.uniform(100.0, 150.0, (count - 1, 1)))).as_matrix()
            R = [np.eye(3)]
            for step in steps:
                R.append(R[-1] @ step)
            for method in ("natural", "cardinal"):
                interp = Interpolator(method, keys=poses(np.array(R), rng.normal(size=(count, 3))))
                interp.sample(100)
                assert interp.singular_intervals == ()


def test_every_visible_jump_of_a_million_samples_was_warned_and_lies_in_an_interval():
    keys = random_rigid(np.random.default_rng(0), 100)
    interp = Interpolator("natural", keys=keys)
    with pytest.warns(ProjectionWarning) as record:
        samples = interp.sample(10 ** 6)
    assert len(record) == 1
    intervals = interp.singular_intervals
    t = np.linspace(*interp.domain, 10 ** 6)
    jumps = np.flatnonzero(angle_between(samples[:-1, :3, :3], samples[1:, :3, :3]) > 1.0)
    assert jumps.size > 0
    inside = np.zeros(jumps.size, bool)
    for interval in intervals:
        inside |= (t[jumps] >= interval.start) & (t[jumps + 1] <= interval.stop)
    assert inside.all(), t[jumps[~inside]]
    for interval in intervals:
        assert f"between keys {interval.key_before} and {interval.key_after}" in str(record[0].message) \
            or len(intervals) > 5


def test_methods_that_do_not_project_report_no_interval():
    for method in ("geodesic", "min_acceleration"):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            interp = Interpolator(method, keys=two_keys(180.0))
            interp.sample(1001)
        assert interp.singular_intervals == ()


# ----------------------------------------------------------------------------
# The fifth method through the whole Interpolator.

def test_min_acceleration_is_the_fifth_method():
    assert METHODS == ("natural", "cardinal", "bezier", "geodesic", "min_acceleration")
    assert glinterp.interpolator.MIN_KEYS["min_acceleration"] == 2


def test_min_acceleration_turns_the_paper_keys_at_a_constant_two_pi():
    interp = glinterp.paper_interpolator("min_acceleration")      # keyed with the GL-style calls
    omega = interp.sample(2001, order=1)
    assert np.allclose(omega[:, :3], [2 * np.pi, 0.0, 0.0], atol=1e-6)
    assert interp.cost().rotation <= 1e-6
    assert interp.cost("distance").rotation == pytest.approx(2 * np.pi, rel=1e-9)
    assert np.allclose(interp(interp.times), interp.keys, atol=1e-12)
    gl = interp.getGLInterpolation(11)
    assert np.array_equal(gl, np.swapaxes(interp.sample(11), -1, -2).reshape(11, 16))


def test_min_acceleration_with_key_times_inputdata_and_two_keys_is_the_constant_rate_geodesic():
    keys = two_keys(150.0)
    interp = Interpolator("min_acceleration")
    interp.inputdata(keys[0], time=2.0)
    interp.inputdata(keys[1], time=5.0)
    assert interp.domain == (2.0, 5.0)
    t = np.linspace(2.0, 5.0, 101)
    geodesic = interp.copy(method="geodesic")
    assert np.allclose(interp(t), geodesic(t), atol=1e-10)
    rates = interp(t, order=1, frame="body")
    assert np.allclose(rates[:, :3], [0.0, 0.0, np.radians(150.0) / 3.0], atol=1e-10)
    assert interp.cost().rotation < 1e-12


def test_min_acceleration_inverse_mode_is_the_inverse_of_the_curve_of_the_inverted_keys():
    fly = Interpolator("min_acceleration", interpolate_inverse=True)
    for eye in [(0, 2, 10), (10, 2, 0), (0, 2, -10), (-10, 2, 0)]:
        fly.IgluLookAt(*eye, 0, 0, 0, 0, 1, 0)
    poses_of_camera = Interpolator("min_acceleration", keys=np.linalg.inv(fly.keys))
    t = np.linspace(0, 1, 57)
    assert np.allclose(fly(t), np.linalg.inv(poses_of_camera(t)), atol=1e-12)
    assert np.allclose(fly.eye_positions(57), poses_of_camera.positions(57), atol=1e-12)
    assert np.allclose(fly(fly.times), fly.keys, atol=1e-12)


def test_min_acceleration_refuses_any_W_but_the_identity():
    W = np.diag([1.0, 2.0, 3.0])
    with pytest.raises(GlinterpError, match="W must be the identity for method 'min_acceleration'.*bi-invariant"):
        Interpolator("min_acceleration", W=W)
    interp = glinterp.paper_interpolator("min_acceleration")
    with pytest.raises(GlinterpError, match="W must be the identity"):
        interp.W = W
    assert np.array_equal(interp.W, np.eye(3))                 # left as it was
    projected = glinterp.paper_interpolator("natural", W=W)
    with pytest.raises(GlinterpError, match="W must be the identity"):
        projected.method = "min_acceleration"
    assert projected.method == "natural"
    with pytest.raises(GlinterpError, match="W must be the identity"):
        projected.copy(method="min_acceleration")
    assert Interpolator("min_acceleration", W=np.eye(3)).method == "min_acceleration"


# ----------------------------------------------------------------------------
# Bad input.

def test_bad_order_frame_kind_t_and_too_few_keys():
    interp = glinterp.paper_interpolator()
    with pytest.raises(GlinterpError, match=r"order must be 0 \(poses\), 1 .* or 2 .*, got 3"):
        interp(0.5, order=3)
    with pytest.raises(GlinterpError, match="order must be 0"):
        interp.sample(5, order=-1)
    for bad in (1.0, True, "1", None):
        with pytest.raises(TypeError, match="order must be an int"):
            interp(0.5, order=bad)
    with pytest.raises(GlinterpError, match="frame must be 'world' or 'body', got 'spatial'"):
        interp(0.5, order=1, frame="spatial")
    with pytest.raises(TypeError, match="frame must be a str"):
        interp.sample(3, order=1, frame=0)
    with pytest.raises(GlinterpError, match="kind must be one of 'distance', 'acceleration', 'jerk', got 'speed'"):
        interp.cost("speed")
    with pytest.raises(TypeError, match="kind must be a str"):
        interp.cost(kind=2)
    for bad in (np.nan, np.inf):
        with pytest.raises(GlinterpError, match="t must be finite"):
            interp(bad, order=1)
    with pytest.raises(GlinterpError, match="t must lie in the curve's range"):
        interp(1.5, order=2)
    none = Interpolator()
    with pytest.raises(GlinterpError, match="cost\\(\\) of method 'natural' needs at least 2 keys, got 0"):
        none.cost()
    three = Interpolator("cardinal", keys=np.stack([np.eye(4)] * 3))
    with pytest.raises(GlinterpError, match="cost\\(\\) of method 'cardinal' needs at least 4 keys, got 3"):
        three.cost()


def test_a_derivative_on_the_singular_set_is_an_error_not_nan():
    interp = Interpolator("natural", keys=two_keys(180.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ProjectionWarning)
        with pytest.raises(GlinterpError, match="singular set"):
            interp(0.5, order=1)
        with pytest.raises(GlinterpError, match="does not converge|singular set"):
            interp.cost()


@pytest.mark.parametrize("method", ["natural", "bezier"])
@pytest.mark.parametrize("workers", [1, 2])
@pytest.mark.parametrize("order", [1, 2])
def test_the_singular_set_error_names_the_first_t_on_it(method, order, workers):
    # Keys 180 degrees apart: the ambient curve's midpoint, t = 0.5, is rank-deficient.
    interp = Interpolator(method, keys=two_keys(180.0))
    rng = np.random.default_rng(order)
    t = rng.permutation(np.concatenate([np.linspace(0.0, 1.0, 9000), [0.5, 0.5]]))    # 0.5 only twice
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ProjectionWarning)
        for samples in (t, np.sort(t), np.array([0.25, 0.5])):
            with pytest.raises(glinterp.SingularSetError, match=r"^the derivative at t = 0\.5 does not exist: "):
                interp(samples, order=order, workers=workers)
        # Beside it, every rate exists and is finite.
        assert np.isfinite(interp(np.array([0.25, 0.5 + 1e-9, 0.75]), order=order)).all()


@pytest.mark.parametrize("workers", [1, 2])
def test_of_several_t_on_the_singular_set_the_error_names_the_first_given(workers):
    # A loop on the set at 0.5, 1.5, 2.5 and 3.5; 3.5 comes first in t. Long t (more
    # than the numpy path's rate chunk, which sorts it) and short alike.
    R = glinterp.rotation(180, 1, 0, 0)
    interp = Interpolator("natural", keys=[np.eye(4), R, np.eye(4), R], times=[0, 1, 2, 3], closed=True, period=4)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ProjectionWarning)
        for n in (10, 40000):
            t = np.full(n, 0.25)
            t[1], t[2], t[-1] = 3.5, 0.5, 1.5
            for order in (1, 2):
                with pytest.raises(glinterp.SingularSetError, match=r"^the derivative at t = 3\.5 does not exist"):
                    interp(t, order=order, workers=workers)


@pytest.mark.parametrize("inverse", [False, True])
@pytest.mark.parametrize("frame", ["world", "body"])
def test_geodesic_closed_form_rates_equal_its_jets(inverse, frame):
    from glinterp.geodesic import GeodesicCurve
    from glinterp.motion import angular_jet, inverse_jet
    rng = np.random.default_rng(21)
    keys = random_walk_keys(rng, 7, 130.0, spread=5.0)
    times = np.cumsum(rng.uniform(0.1, 2.0, 7))
    curve = GeodesicCurve(times, keys)
    t = np.concatenate([rng.uniform(times[0], times[-1], 500), times])
    jet = curve.derivatives(t, 2)
    expected = angular_jet(inverse_jet(jet) if inverse else jet, frame=frame)
    fast = curve.rates(t, 2, frame=frame, inverse=inverse)
    for a, b in zip(expected, fast):
        assert np.abs(a - b).max() <= 1e-12 * max(1.0, np.abs(a).max())
    with pytest.raises(GlinterpError, match="order must be 1 or 2"):
        curve.rates(t, 3)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("offset", [1e6, 1.7e9])
def test_cost_of_key_times_far_from_zero_is_the_cost_of_the_same_spacing_at_zero(method, offset):
    # Unix timestamps: the curve is sampled at times rounded to ~offset * 1.1e-16, which
    # bounds how exactly any integral over it can be told apart, to ~1e-7 here at 1.7e9.
    keys = random_walk_keys(np.random.default_rng(5), 6, 70.0)
    unit = Interpolator(method, keys=keys)
    shifted = Interpolator(method, keys=keys, times=unit.times + offset)
    for kind in ("distance", "acceleration", "jerk"):
        cost, reference = shifted.cost(kind), unit.cost(kind)
        assert cost.rotation == pytest.approx(reference.rotation, rel=offset * 1e-15, abs=1e-9)
        assert cost.translation == pytest.approx(reference.translation, rel=offset * 1e-15, abs=1e-9)


def test_the_rotation_cost_does_not_depend_on_the_translations():
    keys = glinterp.paper_interpolator().keys
    far = keys.copy()
    far[:, :3, 3] *= 1e6
    assert Interpolator("natural", keys=far).cost().rotation == pytest.approx(
        Interpolator("natural", keys=keys).cost().rotation, rel=1e-12)


def test_a_cost_through_the_singular_set_names_the_users_time():
    interp = Interpolator("natural", keys=two_keys(180.0), times=[10.0, 12.0])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ProjectionWarning)
        with pytest.raises(glinterp.CostConvergenceError, match=r"the acceleration cost integral does not "
                           r"converge: the motion's derivatives are unbounded near t = 11 .*singular set") as caught:
            interp.cost()
    assert caught.value.t == pytest.approx(11.0, abs=1e-3)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("scale", [1e-90, 1e-3, 1e3, 1e90])
def test_derivatives_and_cost_scale_with_the_key_times(method, scale):
    # t -> scale t: poses unchanged, order k divided by scale^k, cost (14) by scale^3.
    keys = random_walk_keys(np.random.default_rng(4), 6, 70.0)
    unit = Interpolator(method, keys=keys)
    scaled = Interpolator(method, keys=keys, times=unit.times * scale)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.allclose(scaled.sample(33), unit.sample(33), atol=1e-12)
        for order in (1, 2):
            assert np.allclose(scaled.sample(33, order=order) * scale ** order, unit.sample(33, order=order),
                               rtol=1e-10, atol=1e-9)
        cost, reference = scaled.cost(), unit.cost()
    assert cost.rotation * scale ** 3 == pytest.approx(reference.rotation, rel=1e-9, abs=1e-12)
    assert cost.translation * scale ** 3 == pytest.approx(reference.translation, rel=1e-9, abs=1e-12)


def test_a_near_singular_passage_costs_what_its_width_says_or_is_reported_there():
    # Keys 180 - eps degrees apart: the projected rotation turns through the near-singular
    # midpoint in a time of order eps, with an angular acceleration of order eps^-2, so
    # the acceleration cost grows as eps^-3. Far from it the integrand is ~1e-22 of the
    # whole: tolerated by the quadrature's share of the total, not a false divergence
    # (glinterp/motion.py).
    def cost_at(eps):
        interp = Interpolator("natural", keys=[np.eye(4), glinterp.rotation(180 - eps, 1, 2, 3)])
        return interp.cost()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ProjectionWarning)
        wide, narrow = cost_at(1e-6), cost_at(1e-9)
        assert narrow.translation == wide.translation == 0.0
        np.testing.assert_allclose(narrow.rotation / wide.rotation, 1e9, rtol=1e-3)
        # At 1e-12 the rates there carry relative errors of ~1e-16 / eps: no quadrature converges.
        with pytest.raises(glinterp.CostConvergenceError) as caught:
            cost_at(1e-12)
    assert abs(caught.value.t - 0.5) < 1e-6


def test_the_cost_of_a_curve_of_more_segments_than_the_quadratures_limit_on_pieces():
    # 17,000 keys: more segments than the quadrature's 16,384 pieces, once refused as
    # "does not converge" before any was evaluated. A geodesic turns at a constant rate
    # and moves at a constant speed within each segment: its acceleration cost is zero.
    keys = random_rigid(np.random.default_rng(1), 17000, spread=0.05)
    cost = Interpolator("geodesic", keys=keys).cost()
    assert 0.0 <= cost.rotation < 1e-9 and cost.translation < 1e-9
    # and its distance cost is the sum of the key steps' lengths
    steps = glinterp.so3_log(np.swapaxes(keys[:-1, :3, :3], -1, -2) @ keys[1:, :3, :3])
    np.testing.assert_allclose(Interpolator("geodesic", keys=keys).cost("distance").rotation,
                               np.linalg.norm(steps, axis=-1).sum(), rtol=1e-9)
