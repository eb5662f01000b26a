"""The minimum-acceleration curve against independent references (tests/_optimal_reference.py,
scipy's CubicSpline, Rotation, Slerp, and 8th-order finite differences)."""

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline, Slerp

import glinterp
from glinterp import GlinterpError
from glinterp.min_acceleration import STARTS, MinAccelerationCurve

from _optimal_reference import discrete_optimum, fd_rotation_cost, natural_angle_cost, optimal_rotation_cost

# 8th-order central first and second differences, offsets -4..4.
D1 = np.array([1 / 280, -4 / 105, 1 / 5, -4 / 5, 0, 4 / 5, -1 / 5, 4 / 105, -1 / 280])
D2 = np.array([-1 / 560, 8 / 315, -1 / 5, 8 / 5, -205 / 72, 8 / 5, -1 / 5, 8 / 315, -1 / 560])


def rigid(rotations, positions=None, seed=0):
    K = len(rotations)
    keys = np.tile(np.eye(4), (K, 1, 1))
    keys[:, :3, :3] = rotations
    keys[:, :3, 3] = np.random.default_rng(seed).normal(size=(K, 3)) if positions is None else positions
    return keys


def random_keys(K, seed):
    return rigid(Rotation.random(K, random_state=seed).as_matrix(), seed=seed)


def random_walk(K, seed, low=20, high=60):
    rng = np.random.default_rng(seed)
    steps = Rotation.from_rotvec(_unit(rng, K - 1) * np.radians(rng.uniform(low, high, K - 1))[:, None])
    R = [Rotation.identity()]
    for step in steps:
        R.append(R[-1] * step)
    return rigid(Rotation.concatenate(R).as_matrix(), seed=seed)


def _unit(rng, n):
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def body_acceleration(curve, t):
    """d omega/dt at t from 8th-order central differences of the order-0 curve."""
    step = 1e-3
    samples = curve(t[None, :] + step * np.arange(-4, 5)[:, None])[..., :3, :3]
    ddR = np.tensordot(D2, samples, axes=1) / step ** 2
    X = np.swapaxes(samples[4], -1, -2) @ ddR
    return 0.5 * np.stack([X[:, 2, 1] - X[:, 1, 2], X[:, 0, 2] - X[:, 2, 0], X[:, 1, 0] - X[:, 0, 1]], 1)


def vee(X):
    return 0.5 * np.stack([X[..., 2, 1] - X[..., 1, 2], X[..., 0, 2] - X[..., 2, 0],
                           X[..., 1, 0] - X[..., 0, 1]], -1)


# ----------------------------------------------------------------------------
# Optimality

def test_paper_keys_turn_at_a_constant_rate():
    keys = glinterp.paper_interpolator().keys
    curve = MinAccelerationCurve(np.linspace(0, 1, 4), keys)
    assert curve.rotation_cost <= 1e-6
    assert fd_rotation_cost(curve, curve.breaks) <= 1e-6
    t = np.linspace(0, 1, 101)
    M, dM = curve.derivatives(t, 1)
    omega = vee(np.swapaxes(M[:, :3, :3], 1, 2) @ dM[:, :3, :3])
    np.testing.assert_allclose(omega, np.tile([2 * np.pi, 0, 0], (101, 1)), atol=1e-9)


@pytest.mark.parametrize("keys, times", [
    (random_keys(4, 11), np.linspace(0, 1, 4)),
    (random_keys(5, 12), np.array([0.0, 0.1, 0.45, 0.6, 1.0])),
    (random_walk(6, 13), np.linspace(0, 1, 6)),
    (random_walk(5, 14), np.array([0.0, 0.3, 0.4, 0.8, 1.0])),
])
def test_rotation_cost_within_0_2_percent_of_the_independent_optimum(keys, times):
    curve = MinAccelerationCurve(times, keys)
    optimum = optimal_rotation_cost(times, keys[:, :3, :3], m=16)
    cost = fd_rotation_cost(curve, curve.breaks)
    assert cost == pytest.approx(curve.rotation_cost, rel=1e-8)
    assert optimum * (1 - 1e-3) <= cost <= optimum * 1.002


def test_single_axis_keys_give_the_natural_cubic_spline_in_angle():
    times = np.array([0.0, 0.2, 0.7, 0.8, 1.0])
    angles = np.array([0.0, 1.5, -0.5, 2.0, 2.5])
    axis = np.array([0.0, 0.6, 0.8])
    keys = rigid(Rotation.from_rotvec(np.outer(angles, axis)).as_matrix())
    curve = MinAccelerationCurve(times, keys)
    t = np.linspace(0, 1, 777)
    expected = Rotation.from_rotvec(np.outer(CubicSpline(times, angles, bc_type="natural")(t), axis))
    # The pieces hold this cubic exactly (about one axis r(t) is the cubic in
    # angle minus the node's angle, a polynomial, and J_r is the identity along
    # the axis). Along the axis the curve is the cubic to ~2e-10 rad. The rest
    # (~7e-8 rad) is about axes perpendicular to it, where the cost is flat
    # to rounding (a tilt e changes it by ~e^2, 1e-14 of it here): the
    # solver's Gauss-Newton polish converges only linearly in those
    # directions (steps shrink ~0.89 per iteration: the residual at the
    # minimum is not zero and Gauss-Newton drops the sum r * Hessian(r)),
    # and the finite-difference gradient is ~1e-8, not 0, at the exact cubic.
    # Reaching 1e-12 there would take a Newton polish with an analytic Jacobian.
    error = (expected.inv() * Rotation.from_matrix(curve(t)[:, :3, :3])).as_rotvec()
    along = error @ axis
    assert np.abs(along).max() <= 2e-9
    assert np.abs(error - np.outer(along, axis)).max() <= 1e-6
    assert curve.rotation_cost == pytest.approx(natural_angle_cost(times, angles), rel=1e-10)


def test_translation_is_the_natural_cubic_spline():
    keys = random_keys(6, 3)
    times = np.array([0.0, 0.1, 0.3, 0.35, 0.8, 1.0])
    curve = MinAccelerationCurve(times, keys)
    t = np.linspace(0, 1, 500)
    spline = CubicSpline(times, keys[:, :3, 3], bc_type="natural")
    M, dM, ddM = curve.derivatives(t, 2)
    np.testing.assert_allclose(M[:, :3, 3], spline(t), atol=1e-12)
    np.testing.assert_allclose(dM[:, :3, 3], spline(t, 1), atol=1e-10)
    np.testing.assert_allclose(ddM[:, :3, 3], spline(t, 2), atol=1e-8)


def test_two_keys_give_the_geodesic_at_a_constant_rate():
    keys = random_keys(2, 4)
    curve = MinAccelerationCurve([0.5, 2.0], keys)
    t = np.linspace(0.5, 2.0, 50)
    expected = Slerp([0.5, 2.0], Rotation.from_matrix(keys[:, :3, :3]))(t).as_matrix()
    np.testing.assert_allclose(curve(t)[:, :3, :3], expected, atol=1e-12)
    assert curve.rotation_cost < 1e-20


def test_the_lowest_minimum_does_not_depend_on_the_single_start():
    keys = random_keys(5, 21)
    times = np.linspace(0, 1, 5)
    full = MinAccelerationCurve(times, keys)
    t = np.linspace(0, 1, 300)
    singles = [MinAccelerationCurve(times, keys, starts=[s]) for s in STARTS if s != "geodesic_long"]
    for single in singles:
        assert single.rotation_cost == pytest.approx(full.rotation_cost, rel=1e-9)
        np.testing.assert_allclose(single(t), full(t), atol=1e-5)
    reordered = MinAccelerationCurve(times, keys, starts=STARTS[::-1])
    np.testing.assert_array_equal(reordered(t), full(t))


def test_multi_start_keeps_the_lowest_of_several_minima():
    # Keys 179 degrees apart and uneven times: the starts reach different minima.
    R = Rotation.from_rotvec([[0, 0, 0], [np.radians(179), 0, 0], [np.radians(179), 1.4, 0],
                              [0.3, 1.0, 2.0]]).as_matrix()
    keys = rigid(R)
    times = np.array([0.0, 0.15, 0.9, 1.0])
    full = MinAccelerationCurve(times, keys)
    costs = {s: MinAccelerationCurve(times, keys, starts=[s]).rotation_cost for s in STARTS}
    assert full.rotation_cost == min(costs.values())
    assert full.rotation_cost == costs[full.start]
    optimum = optimal_rotation_cost(times, R, m=16)
    assert optimum * (1 - 1e-3) <= fd_rotation_cost(full, full.breaks) <= optimum * 1.002


# ----------------------------------------------------------------------------
# Smoothness, keys, robustness

def _check_c2_and_keys(curve, keys, times):
    np.testing.assert_allclose(curve(times), keys, rtol=0, atol=1e-12)
    inner = times[1:-1]
    eps = 1e-9
    _, _, left = curve.derivatives(inner - eps, 2)
    _, _, right = curve.derivatives(inner + eps, 2)
    M_l, M_r = curve(inner - eps), curve(inner + eps)

    def alpha(M, ddM):
        return vee(np.swapaxes(M[:, :3, :3], 1, 2) @ ddM[:, :3, :3])
    jump = np.linalg.norm(alpha(M_l, left) - alpha(M_r, right), axis=1)
    t = np.linspace(times[0], times[-1], 4001)
    M, _, ddM = curve.derivatives(t, 2)
    rms = np.sqrt(np.mean(np.sum(alpha(M, ddM) ** 2, axis=1)))
    assert np.all(jump <= 1e-4 * rms)


def _max_step_angle(curve, times, n):
    R = curve(np.linspace(times[0], times[-1], n))[:, :3, :3]
    return np.max(np.linalg.norm(Rotation.from_matrix(np.swapaxes(R[:-1], 1, 2) @ R[1:]).as_rotvec(), axis=1))


def test_c2_at_every_key_and_through_every_key():
    keys = random_walk(7, 5)
    times = np.array([0.0, 0.1, 0.25, 0.5, 0.55, 0.8, 1.0])
    _check_c2_and_keys(MinAccelerationCurve(times, keys), keys, times)


def test_keys_exactly_180_degrees_apart_no_warning_no_jump_deterministic():
    R = Rotation.from_rotvec([[0, 0, 0], [np.pi, 0, 0], [np.pi, np.pi / 2, 0], [0, 0, np.pi]]).as_matrix()
    keys = rigid(R)
    times = np.linspace(0, 1, 4)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        curve = MinAccelerationCurve(times, keys)
        again = MinAccelerationCurve(times, keys)
    t = np.linspace(0, 1, 1001)
    np.testing.assert_array_equal(curve(t), again(t))
    _check_c2_and_keys(curve, keys, times)
    _, dM = curve.derivatives(t, 1)
    speed = np.linalg.norm(dM[:, :3, :3], axis=(1, 2)) / np.sqrt(2)
    assert _max_step_angle(curve, times, 20001) <= 1.01 * speed.max() / 20000


def _reference_nodes(times, m):
    """The node times of tests/_optimal_reference.py's relaxation: m per segment, and the last key."""
    return np.concatenate([(times[:-1, None] + np.arange(m) / m * np.diff(times)[:, None]).ravel(), times[-1:]])


def _winding_start(times, rotations, m):
    """scipy's natural cubic spline of the summed rotation vectors between the keys, at
    the reference's m nodes per segment (tests/_optimal_reference.py)."""
    rot = Rotation.from_matrix(rotations)
    summed = np.concatenate([np.zeros((1, 3)), np.cumsum((rot[:-1].inv() * rot[1:]).as_rotvec(), axis=0)])
    nodes = _reference_nodes(times, m)
    segment = np.minimum(np.searchsorted(times, nodes, side="right") - 1, len(times) - 2)
    return (rot[segment] * Rotation.from_rotvec(CubicSpline(times, summed, bc_type="natural")(nodes)
                                                - summed[segment])).as_matrix()


def _spinning_rotations():
    """Three key rotations: 150 degrees about x, then 105 about the new y."""
    first = Rotation.from_rotvec(np.radians([150.0, 0.0, 0.0]))
    return Rotation.concatenate([Rotation.identity(), first,
                                 first * Rotation.from_rotvec(np.radians([0.0, 105.0, 0.0]))]).as_matrix()


def test_keys_at_very_uneven_times_wind_through_the_long_segment():
    # 150 degrees in 0.03 s, then 105 degrees in 0.97 s: like a natural cubic spline,
    # the minimum carries the first segment's speed on and spins many turns through the
    # second. The four short-way starts find no curve (the solver refused these keys
    # before the winding start); the winding start does, and its cost is below the
    # independent relaxation's from the same kind of start.
    rotations = _spinning_rotations()
    keys = rigid(rotations)
    times = np.array([0.0, 0.03, 1.0])
    with pytest.raises(GlinterpError, match="keys: the minimum-acceleration solver"):
        MinAccelerationCurve(times, keys, starts=STARTS[:-1])
    curve = MinAccelerationCurve(times, keys)
    _check_c2_and_keys(curve, keys, times)
    R = Rotation.from_matrix(curve(curve.breaks)[:, :3, :3])
    assert (R[:-1].inv() * R[1:]).magnitude().sum() > 4 * np.pi
    assert fd_rotation_cost(curve, curve.breaks) == pytest.approx(curve.rotation_cost, rel=1e-8)
    relaxed, _ = discrete_optimum(times, rotations, 80, initial=_winding_start(times, rotations, 80))
    assert curve.rotation_cost < relaxed


@pytest.mark.parametrize("closed", [False, True])
def test_keys_too_uneven_to_wind_are_refused_at_once(closed):
    # The same keys at 1e-4 s, then 1 s: the winding start's spline spins some 1,600
    # turns through the long segment. Solving that (2e5-4e5 pieces for gaps 1e-6 of their
    # neighbours) took minutes and then ran out of memory; refused, it takes seconds.
    keys = rigid(_spinning_rotations())
    options = dict(times=[0.0, 1e-4, 1.0], period=1.2) if closed else dict(times=[0.0, 1e-4, 1.0])
    with pytest.raises(GlinterpError, match=r"times: too uneven for the minimum-acceleration curve, whose rotation "
                       r"would spin about [0-9.e+]+ turns between the keys \(key gaps from 0\.000\d+ to [0-9.]+ of the "
                       r"mean gap\): space the keys more evenly, or use method 'natural' or 'geodesic'"):
        glinterp.Interpolator("min_acceleration", keys=keys, closed=closed, **options).sample(3)


def test_keys_that_scipys_rotation_spline_fails_on_give_our_error_or_a_curve():
    # scipy's RotationSpline (one of the starts) overflows on these keys (172 degrees in
    # 0.017 s after 1.4 s per key) and raises ValueError; that start is skipped, silently.
    # The four short-way starts find no curve; the winding start's first minimum has
    # pieces over 0.6 pi, and only its warm restart with those pieces halved converges.
    times = np.array([1.4031, 3.2313, 4.6796, 6.0786, 6.0955])
    rotations = Rotation.from_rotvec([[-0.1563, 0.6423, 1.4014], [-1.8871, 0.1934, -0.8639],
                                      [1.3604, 0.0955, -0.3468], [-0.0764, -1.8753, -0.1088],
                                      [0.0123, 1.0408, -2.1274]])
    with pytest.raises(ValueError), warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        RotationSpline(times, rotations)
    keys = rigid(rotations.as_matrix())
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(GlinterpError, match="keys: the minimum-acceleration solver found no curve"):
            MinAccelerationCurve(times, keys, starts=["rotation_spline"])
        curve = MinAccelerationCurve(times, keys, starts=["rotation_spline", "winding"])
    assert curve.start == "winding"
    _check_c2_and_keys(curve, keys, times)
    assert fd_rotation_cost(curve, curve.breaks) == pytest.approx(curve.rotation_cost, rel=1e-8)


def test_one_hundred_random_keys():
    keys = random_keys(100, 6)
    times = np.linspace(0, 1, 100)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        curve = MinAccelerationCurve(times, keys)
    _check_c2_and_keys(curve, keys, times)
    assert np.all(np.isfinite(curve(np.linspace(0, 1, 10000))))
    again = MinAccelerationCurve(times, keys)
    np.testing.assert_array_equal(again(np.linspace(0, 1, 1000)), curve(np.linspace(0, 1, 1000)))


# ----------------------------------------------------------------------------
# Evaluation: write layouts, derivatives

def test_write_layouts_match_call():
    keys = random_keys(5, 8)
    curve = MinAccelerationCurve(np.linspace(0, 1, 5), keys)
    t = np.random.default_rng(0).uniform(0, 1, 9000)          # unsorted, over two chunks
    M = curve(t)
    for gl in (False, True):
        for inverse in (False, True):
            for dtype in (np.float64, np.float32):
                out = np.zeros((t.size, 16) if gl else (t.size, 4, 4), dtype=dtype)
                curve.write(t, out, gl=gl, inverse=inverse, zeroed=True)
                expected = np.linalg.inv(M) if inverse else M
                if gl:
                    expected = np.swapaxes(expected, 1, 2).reshape(-1, 16)
                tol = 1e-6 if dtype == np.float32 else 1e-12
                np.testing.assert_allclose(out, expected.reshape(out.shape), atol=tol)
    sorted_t = np.sort(t)
    np.testing.assert_allclose(curve(sorted_t), M[np.argsort(t)], atol=1e-15)


def test_derivatives_match_eighth_order_finite_differences():
    keys = random_keys(5, 9)
    times = np.array([0.0, 0.2, 0.5, 0.6, 1.0])
    curve = MinAccelerationCurve(times, keys)
    t = np.random.default_rng(1).uniform(0.01, 0.99, 200)
    M, dM, ddM = curve.derivatives(t, 2)
    step = 1e-4
    samples = curve(t[None, :] + step * np.arange(-4, 5)[:, None])
    np.testing.assert_allclose(M, samples[4], atol=1e-14)
    np.testing.assert_allclose(dM, np.tensordot(D1, samples, axes=1) / step, atol=1e-7 * np.abs(dM).max())
    np.testing.assert_allclose(ddM, np.tensordot(D2, samples, axes=1) / step ** 2,
                               atol=1e-5 * np.abs(ddM).max())
    assert np.all(dM[:, 3] == 0) and np.all(ddM[:, 3] == 0)
    assert len(curve.derivatives(t, 0)) == 1 and len(curve.derivatives(t, 1)) == 2


def _piece_turns(curve):
    """Angle each piece turns: |r| at its end (glinterp/min_acceleration.py)."""
    R = Rotation.from_matrix(curve(curve.breaks)[:, :3, :3])
    return (R[:-1].inv() * R[1:]).magnitude()


@pytest.mark.parametrize("keys,subdivisions", [(random_keys(5, 9), None), (random_walk(5, 4, 80, 120), 1)],
                         ids=["random", "wide-pieces"])
def test_third_derivative_matches_eighth_order_finite_differences_of_the_second(keys, subdivisions):
    # The second derivative is checked against the poses above; the third jumps at
    # the pieces' nodes (C2), so no stencil may straddle one. The wide pieces take
    # |r| across both branch points of the series in glinterp/min_acceleration.py
    # (0.3 and 1 rad).
    curve = MinAccelerationCurve(np.array([0.0, 0.2, 0.5, 0.6, 1.0]), keys, subdivisions=subdivisions)
    if subdivisions == 1:
        assert _piece_turns(curve).max() > 1.2
    step = 1e-4
    t = np.random.default_rng(1).uniform(0.0, 1.0, 600)
    t = t[np.abs(t[:, None] - curve.breaks[None, :]).min(axis=1) > 5 * step]
    jet = curve.derivatives(t, 3)
    assert len(jet) == 4
    for got, expected in zip(jet[:3], curve.derivatives(t, 2)):
        np.testing.assert_array_equal(got, expected)
    samples = np.stack([curve.derivatives(t + step * k, 2)[2] for k in range(-4, 5)])
    dddM = jet[3]
    np.testing.assert_allclose(dddM, np.tensordot(D1, samples, axes=1) / step, atol=1e-11 * np.abs(dddM).max())
    assert np.all(dddM[:, 3] == 0)


def test_jerk_cost_of_single_axis_keys_is_the_natural_cubic_splines():
    # About one axis the curve is the natural cubic spline in angle (above): its jerk
    # cost is sum_k h_k (6 a_k)^2 over scipy's cubic coefficients a_k, and so is the
    # translation's.
    times = np.array([0.0, 0.2, 0.7, 0.8, 1.0])
    angles = np.array([0.0, 1.5, -0.5, 2.0, 2.5])
    keys = rigid(Rotation.from_rotvec(np.outer(angles, [0.0, 0.6, 0.8])).as_matrix())
    jerk = glinterp.Interpolator("min_acceleration", keys=keys, times=times).cost("jerk")
    angle = CubicSpline(times, angles, bc_type="natural")
    position = CubicSpline(times, keys[:, :3, 3], bc_type="natural")
    assert jerk.rotation == pytest.approx(np.sum((6 * angle.c[0]) ** 2 * np.diff(times)), rel=1e-9)
    assert jerk.translation == pytest.approx(np.sum((6 * position.c[0]) ** 2 * np.diff(times)[:, None]), rel=1e-12)


@settings(max_examples=10, deadline=None)
@given(st.integers(0, 2 ** 31 - 1))
def test_moving_every_key_by_g_moves_the_curve_by_g(seed):
    keys = random_keys(4, seed)
    g = random_keys(1, seed + 1)[0]
    times = np.linspace(0, 1, 4)
    t = np.linspace(0, 1, 50)
    a = MinAccelerationCurve(times, keys, starts=["geodesic"])
    b = MinAccelerationCurve(times, g @ keys, starts=["geodesic"])
    np.testing.assert_allclose(b(t), g @ a(t), atol=1e-7)


# ----------------------------------------------------------------------------
# Bad input

def test_bad_input_names_the_argument():
    keys = random_keys(3, 1)
    with pytest.raises(GlinterpError, match="keys.*at least 2"):
        MinAccelerationCurve([0.0], keys[:1])
    bad = keys.copy()
    bad[1, 0, 0] = np.nan
    with pytest.raises(GlinterpError, match="keys must be finite"):
        MinAccelerationCurve([0, 1, 2], bad)
    bad = keys.copy()
    bad[1, :3, :3] *= 1.1
    with pytest.raises(GlinterpError, match=r"keys\[1\] is not rigid"):
        MinAccelerationCurve([0, 1, 2], bad)
    bad = keys.copy()
    bad[2, :3, :3] = np.diag([1.0, 1.0, -1.0])
    with pytest.raises(GlinterpError, match=r"keys\[2\] is not rigid"):
        MinAccelerationCurve([0, 1, 2], bad)
    with pytest.raises(GlinterpError, match="keys must have shape"):
        MinAccelerationCurve([0, 1, 2], keys[:, :3])
    with pytest.raises(GlinterpError, match="times must be strictly increasing"):
        MinAccelerationCurve([0, 1, 1], keys)
    with pytest.raises(GlinterpError, match="times must have shape"):
        MinAccelerationCurve([0, 1], keys)
    with pytest.raises(GlinterpError, match="starts"):
        MinAccelerationCurve([0, 1, 2], keys, starts=["nope"])
    with pytest.raises(TypeError, match="starts"):
        MinAccelerationCurve([0, 1, 2], keys, starts="geodesic")
    curve = MinAccelerationCurve([0, 1, 2], keys)
    with pytest.raises(GlinterpError, match="order must be 0, 1, 2 or 3, got 4"):
        curve.derivatives([0.5], 4)


def test_a_solver_that_does_not_converge_raises_naming_the_keys():
    class OneIteration(MinAccelerationCurve):
        _MAX_ITERATIONS = 1
        _WINDING_ITERATIONS = 1
    with pytest.raises(GlinterpError, match=r"keys: .*did not converge near keys \d+ and \d+"):
        OneIteration(np.linspace(0, 1, 5), random_keys(5, 2))


# ----------------------------------------------------------------------------
# Closed loops (period=)

def _seam_jumps(curve, period, eps=1e-9):
    """Jumps of R, omega and d omega/dt across the seam (t = period against t = 0)."""
    def jets(t):
        M, dM, ddM = curve.derivatives(np.array([t]), 2)
        R = M[0, :3, :3]
        return R, vee(R.T @ dM[0, :3, :3]), vee(R.T @ ddM[0, :3, :3]), M[0, :3, 3], dM[0, :3, 3], ddM[0, :3, 3]
    before, after = jets(period - eps), jets(curve.domain[0] + eps)
    return [np.abs(a - b).max() / max(np.abs(a).max(), np.abs(b).max(), 1.0) for a, b in zip(before, after)]


def test_closed_loop_is_c2_at_the_seam_and_through_every_key():
    keys = random_keys(5, 31)
    times = np.array([0.0, 0.1, 0.45, 0.6, 0.7])
    curve = MinAccelerationCurve(times, keys, period=1.0)
    assert curve.domain == (0.0, 1.0) and curve.period == 1.0
    np.testing.assert_allclose(curve(times), keys, rtol=0, atol=1e-12)
    np.testing.assert_allclose(curve(1.0), keys[0], rtol=0, atol=1e-12)
    assert max(_seam_jumps(curve, 1.0)) <= 1e-6
    _check_c2_and_keys(curve, np.concatenate([keys, keys[:1]]), np.append(times, 1.0))
    # Translation: scipy's periodic cubic spline on the keys and the first key again.
    spline = CubicSpline(np.append(times, 1.0), np.concatenate([keys[:, :3, 3], keys[:1, :3, 3]]),
                         bc_type="periodic")
    t = np.linspace(0, 1, 333)
    np.testing.assert_allclose(curve(t)[:, :3, 3], spline(t), atol=1e-12)
    # Outside the domain the loop wraps modulo the period.
    np.testing.assert_allclose(curve(t + 3.0), curve(t), atol=1e-9)


def test_eight_keys_on_a_circle_close_without_a_kink():
    K = 8
    angle = 2 * np.pi * np.arange(K) / K
    positions = 5 * np.stack([np.cos(angle), np.sin(angle), np.zeros(K)], axis=1)
    keys = rigid(Rotation.from_rotvec(np.outer(angle, [0, 0, 1])).as_matrix(), positions)
    curve = MinAccelerationCurve(np.arange(K) / K, keys, period=1.0)
    t = np.linspace(0, 1, 2001)
    M, dM = curve.derivatives(t, 1)
    radius = np.linalg.norm(M[:, :3, 3], axis=1)
    assert np.all(np.abs(radius - 5) <= 0.05)
    assert max(_seam_jumps(curve, 1.0)) <= 1e-6
    # The rotation turns at the constant rate of the loop, 2 pi per period, about z.
    omega = vee(np.swapaxes(M[:, :3, :3], 1, 2) @ dM[:, :3, :3])
    np.testing.assert_allclose(omega, np.tile([0, 0, 2 * np.pi], (len(t), 1)), atol=1e-8)


def test_closed_loop_cost_within_0_2_percent_of_the_independent_periodic_optimum():
    keys = random_keys(4, 11)
    times = np.array([0.0, 0.3, 0.5, 0.8])
    curve = MinAccelerationCurve(times, keys, period=1.0)
    optimum = optimal_rotation_cost(times, keys[:, :3, :3], m=16, period=1.0)
    cost = fd_rotation_cost(curve, curve.breaks)
    assert cost == pytest.approx(curve.rotation_cost, rel=1e-8)
    assert optimum * (1 - 1e-3) <= cost <= optimum * 1.002


def test_a_closed_loop_at_very_uneven_times_winds_through_its_long_segments():
    # The keys of test_keys_at_very_uneven_times_wind_through_the_long_segment, closed
    # back to the first key 0.03 s after the last: two short segments that turn far and a
    # long one. The four short-way starts find no curve (the solver refused this loop
    # before the winding start closed loops); the winding start does, C2 across the seam,
    # at the cost of the independent optimum of its basin (the curve turns ~61 rad).
    rotations = _spinning_rotations()
    keys = rigid(rotations)
    times, period = np.array([0.0, 0.03, 1.0]), 1.03
    loop = np.append(times, period)
    with pytest.raises(GlinterpError, match="keys: the minimum-acceleration solver"):
        MinAccelerationCurve(times, keys, period=period, starts=STARTS[:-1])
    curve = MinAccelerationCurve(times, keys, period=period)
    assert curve.start == "winding"
    assert max(_seam_jumps(curve, period)) <= 1e-6
    _check_c2_and_keys(curve, np.concatenate([keys, keys[:1]]), loop)      # through the seam's key too
    assert fd_rotation_cost(curve, curve.breaks) == pytest.approx(curve.rotation_cost, rel=1e-8)
    # The independent relaxation at 40 and 80 nodes per segment, started from this curve
    # (from the winding start it reaches the same discrete minima: 74 s against 5 s at 80
    # nodes), extrapolated to the continuous optimum (its error is O(1/m^2)): 1279843.799
    # against 1279843.788.
    relaxed = [discrete_optimum(times, rotations, m, initial=curve(_reference_nodes(loop, m))[:, :3, :3],
                                period=period)[0] for m in (40, 80)]
    assert curve.rotation_cost == pytest.approx(relaxed[1] + (relaxed[1] - relaxed[0]) / 3, rel=1e-6)


def test_period_errors_name_the_argument():
    keys = random_keys(3, 1)
    with pytest.raises(GlinterpError, match="period must be after the last key time"):
        MinAccelerationCurve([0, 1, 2], keys, period=2.0)
    with pytest.raises(GlinterpError, match="period must be finite"):
        MinAccelerationCurve([0, 1, 2], keys, period=np.inf)
    with pytest.raises(TypeError, match="period"):
        MinAccelerationCurve([0, 1, 2], keys, period="3")
    assert MinAccelerationCurve([0, 1, 2], keys, period=3.0, starts=["winding"]).start == "winding"
    closed = MinAccelerationCurve([0, 1, 2], keys, period=3.0, starts=["winding", "geodesic"])
    assert closed.start == "geodesic"


def test_two_keys_turn_the_short_way_wherever_they_are_placed():
    # Keys 167.6 degrees apart (the example the left-invariance property of
    # tests/test_properties.py found): the short and the long constant-rate turn both cost
    # 0, and a strict cost comparison let rounding pick the long way for some placements g
    # (4 of these 40).
    keys = np.tile(np.eye(4), (2, 1, 1))
    keys[1, :3, :3] = [[-0.5916368277535773, -0.19397548079466037, 0.7825211670595016],
                       [0.19038876270238234, -0.9767865058866243, -0.09818472872323729],
                       [0.7834015465151571, 0.0908935353492211, 0.6148336215183582]]
    short = np.degrees(Rotation.from_matrix(keys[1, :3, :3]).magnitude())
    assert short == pytest.approx(167.6327488, abs=1e-6)
    for seed in range(40):
        g = np.eye(4)
        g[:3, :3] = Rotation.random(random_state=seed).as_matrix()
        poses = glinterp.Interpolator("min_acceleration", keys=g @ keys).sample(23)
        steps = Rotation.from_matrix(np.swapaxes(poses[:-1, :3, :3], 1, 2) @ poses[1:, :3, :3]).magnitude()
        assert np.degrees(steps.sum()) == pytest.approx(short, abs=1e-6), seed
