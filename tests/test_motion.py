"""Curve jets, angular/linear velocities and accelerations, the inverse motion and the
cost functional, against finite differences of glinterp's own order-0 curves (the
Interpolator as shipped), scipy's splines and rotations, and closed forms."""

import warnings
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad
from scipy.interpolate import BPoly, CubicHermiteSpline, CubicSpline
from scipy.spatial.transform import Rotation

import glinterp
from glinterp import GlinterpError, Interpolator, hat, so3_exp
from glinterp.curve_derivatives import (bezier_derivative_controls, bezier_jet, geodesic_jet,
                                        ppoly_jet, ppoly_projected_jet, ppoly_rate_table, ppoly_rates,
                                        projected_jet)
from glinterp.motion import Cost, angular_jet, cost, inverse_jet
from _reference import entries, random_spd
from _reference_derivatives import finite_difference, poses, random_walk_keys, rot_z

METHODS = ("natural", "cardinal", "bezier", "geodesic")


def geodesic_table(times, keys):
    """The geodesic's per-segment table, written from Rodrigues' formula with scipy's log."""
    R, p = keys[:, :3, :3], keys[:, :3, 3]
    rotvec = Rotation.from_matrix(np.swapaxes(R[:-1], -1, -2) @ R[1:]).as_rotvec()
    angles = np.linalg.norm(rotvec, axis=-1)
    A = np.array([hat(w / a) for w, a in zip(rotvec, angles)])
    table = np.zeros((len(angles), 12, 4))
    table[:, :9, 0] = R[:-1].reshape(-1, 9)
    table[:, :9, 1] = (R[:-1] @ A).reshape(-1, 9)
    table[:, :9, 2] = (R[:-1] @ A @ A).reshape(-1, 9)
    table[:, 9:, 0] = p[:-1]
    table[:, 9:, 3] = p[1:] - p[:-1]
    return angles, table


def pose_derivatives(interp):
    """``derivatives(t, order)`` of an Interpolator's curve, from the curve's own data.

    This is the wiring the Interpolator will do: the ambient representation
    (scipy's spline for natural and cardinal, the control points for Bezier,
    the per-segment table for the geodesic), then the projection's jet, then
    the inverse's jet when ``interpolate_inverse``.
    """
    keys = interp.keys
    if interp.interpolate_inverse:
        keys = glinterp.inverse(keys)
    times = interp.times
    values = entries(keys)
    W = interp.W
    method = interp.method
    if method == "geodesic":
        angles, table = geodesic_table(times, keys)
        inner = lambda t, order: geodesic_jet(times, angles, table, t, order)
    else:
        if method == "natural":
            spline = CubicSpline(times, values, bc_type="natural")
            ambient = lambda t, order: ppoly_jet(spline.x, spline.c, t, order)
        elif method == "cardinal":
            slopes = (1 - interp.tension) * (values[2:] - values[:-2]) / (times[2:] - times[:-2])[:, None]
            spline = CubicHermiteSpline(times[1:-1], values[1:-1], slopes)
            ambient = lambda t, order: ppoly_jet(spline.x, spline.c, t, order)
        else:
            ambient = lambda t, order: bezier_jet(values, times[0], times[-1], t, order)
        inner = lambda t, order: projected_jet(ambient(t, order), W)
    if interp.interpolate_inverse:
        return lambda t, order: inverse_jet(inner(t, order))
    return inner


def segment_breaks(interp):
    times = interp.times
    if interp.method == "cardinal":
        return times[1:-1]
    if interp.method == "bezier":
        return times[[0, -1]]
    return times


def interior_times(interp, rng, count, margin):
    """Random t at least ``margin`` away from every segment boundary."""
    breaks = segment_breaks(interp)
    out = []
    while len(out) < count:
        t = rng.uniform(breaks[0], breaks[-1])
        if np.min(np.abs(breaks - t)) > margin:
            out.append(t)
    return np.array(out)


# ----------------------------------------------------------------------------
# The jets of each representation.

def test_ppoly_jet_matches_the_spline_derivatives_and_takes_the_right_segment_at_knots():
    rng = np.random.default_rng(0)
    x = np.sort(rng.uniform(0, 3, 6))
    spline = CubicHermiteSpline(x, rng.normal(size=(6, 2)), rng.normal(size=(6, 2)))
    t = np.concatenate([rng.uniform(x[0], x[-1], 20), x])
    jet = ppoly_jet(spline.x, spline.c, t, 3)
    for nu in range(4):
        # Written per segment with numpy's polynomials, not scipy's evaluator.
        k = np.clip(np.searchsorted(x, t, side="right") - 1, 0, len(x) - 2)
        expected = np.array([[np.polyval(np.polyder(spline.c[:, s, e], nu), ti - x[s])
                              for e in range(2)] for s, ti in zip(k, t)])
        assert np.allclose(jet[nu], expected, rtol=1e-12, atol=1e-12)
    # At an interior knot the second derivative jumps; the jet takes the segment starting there.
    right = np.polyval(np.polyder(spline.c[:, 2, 0], 2), 0.0)
    assert jet[2][20 + 2, 0] == pytest.approx(right, rel=1e-12)


@pytest.mark.parametrize("count", [2, 3, 6, 40])
def test_bezier_jet_matches_scipy_bernstein_polynomial(count):
    rng = np.random.default_rng(count)
    control = rng.normal(size=(count, 3))
    t0, t1 = -0.5, 2.0
    reference = BPoly(control[:, None, :], [t0, t1])
    t = np.linspace(t0, t1, 17)
    jet = bezier_jet(control, t0, t1, t, 3)
    for nu in range(4):
        expected = reference.derivative(nu)(t) if nu < count else np.zeros((17, 3))
        assert np.allclose(jet[nu], expected, rtol=1e-10, atol=1e-10 * np.abs(control).max() * 4 ** nu)


def test_bezier_derivative_controls_are_the_hodograph():
    P = np.array([[0.0], [1.0], [3.0]])        # B = t + t^2 / 4 on [0, 2]
    controls = bezier_derivative_controls(P, 0.0, 2.0, 3)
    assert [c.ravel().tolist() for c in controls] == [[0.0, 1.0, 3.0], [1.0, 2.0], [0.5], [0.0]]


def test_bezier_jet_of_a_thousand_controls_is_finite():
    control = np.random.default_rng(1).normal(size=(1000, 2))
    jet = bezier_jet(control, 0.0, 1.0, np.linspace(0, 1, 11), 2)
    assert all(np.all(np.isfinite(j)) for j in jet)


def test_geodesic_angular_velocity_is_the_log_over_the_interval():
    rng = np.random.default_rng(2)
    keys = random_walk_keys(rng, 5, step_degrees=100.0)
    times = np.array([0.0, 0.3, 0.5, 1.1, 1.4])
    interp = Interpolator("geodesic", keys=keys, times=times)
    derivatives = pose_derivatives(interp)
    t = interior_times(interp, rng, 30, 1e-3)
    jet = derivatives(t, 2)
    assert np.allclose(jet[0], interp(t), atol=1e-12)
    k = np.searchsorted(times, t) - 1
    R = keys[:, :3, :3]
    logs = Rotation.from_matrix(np.swapaxes(R[:-1], -1, -2) @ R[1:]).as_rotvec()
    expected_body = logs[k] / np.diff(times)[k, None]
    body, body_acc = angular_jet(jet, frame="body")
    world = angular_jet(jet, frame="world")[0]
    assert np.allclose(body[:, :3], expected_body, atol=1e-12)
    assert np.allclose(world[:, :3], np.einsum("nij,nj->ni", jet[0][:, :3, :3], expected_body), atol=1e-12)
    assert np.allclose(body[:, 3:], (np.diff(keys[:, :3, 3], axis=0) / np.diff(times)[:, None])[k], atol=1e-12)
    assert np.abs(body_acc).max() < 1e-10


def test_single_axis_natural_curve_turns_at_the_rate_of_its_projected_angle():
    # Keys about x only: the ambient block is [[1, 0, 0], [0, C, -S], [0, S, C]] with C, S the
    # natural cubics of cos and sin of the key angles, so the projection turns about x by
    # atan2(S, C) and omega_x = (C S' - S C') / (C^2 + S^2).
    angles = np.radians([0.0, 50.0, 80.0, 170.0, 200.0])
    keys = poses(np.array([Rotation.from_rotvec([a, 0, 0]).as_matrix() for a in angles]), np.zeros((5, 3)))
    interp = Interpolator("natural", keys=keys)
    t = np.linspace(0.01, 0.99, 23)
    C = CubicSpline(interp.times, np.cos(angles), bc_type="natural")
    S = CubicSpline(interp.times, np.sin(angles), bc_type="natural")
    expected = (C(t) * S(t, 1) - S(t) * C(t, 1)) / (C(t) ** 2 + S(t) ** 2)
    for frame in ("world", "body"):
        omega = angular_jet(pose_derivatives(interp)(t, 1), frame=frame)[0]
        assert np.allclose(omega[:, 0], expected, rtol=1e-12, atol=1e-12)
        assert np.abs(omega[:, 1:]).max() < 1e-12


CASES = [(method, metric, inverse) for method in METHODS for metric in ("identity", "spd")
         for inverse in (False, True) if not (method == "geodesic" and metric == "spd")]


@pytest.mark.parametrize("method,metric,inverse", CASES)
def test_every_method_matches_finite_differences_of_its_poses(method, metric, inverse):
    rng = np.random.default_rng(zlib.crc32(repr((method, metric, inverse)).encode()))
    W = None if metric == "identity" else random_spd(rng, condition=4.0)
    interp = Interpolator(method, W=W, interpolate_inverse=inverse,
                          keys=random_walk_keys(rng, 6, step_degrees=50.0))
    derivatives = pose_derivatives(interp)
    h = 1e-3
    t = interior_times(interp, rng, 5, margin=6 * h)
    jet = derivatives(t, 3)
    assert np.allclose(jet[0], interp(t), atol=1e-12)
    for ti, *analytic in zip(t, *jet[1:]):
        # Tolerances: the poses' rounding (~1e-15) over h^d bounds what the stencil can see.
        for derivative, value, tolerance in ((1, analytic[0], 1e-9), (2, analytic[1], 1e-7),
                                             (3, analytic[2], 1e-5)):
            reference = finite_difference(lambda s: interp(np.array([s]))[0], ti, h, derivative)
            scale = max(1.0, np.abs(reference).max())
            assert np.abs(value - reference).max() <= tolerance * scale, (derivative, ti)


def test_inverse_jet_of_a_translating_turn():
    # N(t) = [[Rz(t), (t, 0, 0)], [0, 1]]: N^{-1} = [[Rz(-t), -Rz(-t) (t, 0, 0)], [0, 1]].
    t = np.linspace(-1, 1, 5)
    E = hat([0.0, 0.0, 1.0])
    N = poses(rot_z(t), np.stack([t, 0 * t, 0 * t], axis=-1))
    dN = np.zeros_like(N)
    dN[:, :3, :3] = rot_z(t) @ E
    dN[:, 0, 3] = 1.0
    ddN = np.zeros_like(N)
    ddN[:, :3, :3] = rot_z(t) @ E @ E
    M, dM, ddM = inverse_jet([N, dN, ddN])

    def inverse_position(s):
        return -rot_z(-s) @ np.array([s, 0.0, 0.0])
    for i, ti in enumerate(t):
        assert np.allclose(M[i, :3, :3], rot_z(-ti), atol=1e-14)
        assert np.allclose(dM[i, :3, 3], finite_difference(inverse_position, ti, 1e-3, 1), atol=1e-10)
        assert np.allclose(ddM[i, :3, 3], finite_difference(inverse_position, ti, 1e-3, 2), atol=1e-8)
        assert np.allclose(ddM[i, :3, :3], finite_difference(lambda s: rot_z(-s), ti, 1e-3, 2), atol=1e-8)


# ----------------------------------------------------------------------------
# Frames and consistency between orders.

def test_world_and_body_angular_accelerations_have_equal_norms():
    rng = np.random.default_rng(5)
    for method in METHODS:
        interp = Interpolator(method, W=random_spd(rng), keys=random_walk_keys(rng, 7, 80.0))
        t = interior_times(interp, rng, 50, 1e-6)
        jet = pose_derivatives(interp)(t, 2)
        world, body = (angular_jet(jet, frame=f)[1] for f in ("world", "body"))
        assert np.allclose(np.linalg.norm(world[:, :3], axis=1), np.linalg.norm(body[:, :3], axis=1),
                           rtol=1e-10, atol=1e-12)
        assert np.array_equal(world[:, 3:], body[:, 3:])


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), method=st.sampled_from(METHODS),
       frame=st.sampled_from(["world", "body"]), inverse=st.booleans(), metric=st.booleans())
def test_each_order_is_the_derivative_of_the_one_below(seed, method, frame, inverse, metric):
    rng = np.random.default_rng(seed)
    W = random_spd(rng, condition=3.0) if metric else None
    interp = Interpolator(method, W=W, interpolate_inverse=inverse, keys=random_walk_keys(rng, 5, 45.0))
    derivatives = pose_derivatives(interp)
    h = 1e-3
    t = interior_times(interp, rng, 1, margin=6 * h)[0]
    rates = angular_jet(derivatives(np.array([t]), 3), frame=frame)
    for order in (1, 2):
        reference = finite_difference(
            lambda s: angular_jet(derivatives(np.array([s]), order), frame=frame)[order - 1][0], t, h)
        scale = max(1.0, np.abs(reference).max())
        assert np.abs(rates[order][0] - reference).max() <= 1e-8 * scale


# ----------------------------------------------------------------------------
# The cost functional.

def quadratic_turn(a, axis, velocity):
    """R(t) = exp(a t^2 axis), p(t) = t^3 velocity: derivatives(t, order) in closed form."""
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    E = hat(axis)

    def derivatives(t, order):
        R = so3_exp(np.outer(a * t * t, axis))
        phi1, phi2 = 2 * a * t, 2 * a
        R1 = R @ E * phi1[:, None, None]
        R2 = R @ (E * phi2 + E @ E * (phi1 ** 2)[:, None, None])
        R3 = R @ (E @ E @ E * (phi1 ** 3)[:, None, None] + 3 * E @ E * (phi1 * phi2)[:, None, None])
        p = [np.outer(t ** 3, velocity), np.outer(3 * t ** 2, velocity), np.outer(6 * t, velocity),
             np.outer(6 + 0 * t, velocity)]
        out = []
        for k, Rk in enumerate([R, R1, R2, R3][: order + 1]):
            M = np.zeros((len(t), 4, 4))
            M[:, :3, :3], M[:, :3, 3] = Rk, p[k]
            M[:, 3, 3] = 1.0 if k == 0 else 0.0
            out.append(M)
        return out
    return derivatives


def test_cost_closed_forms_of_a_quadratic_turn():
    a, v = 1.7, np.array([0.5, -1.0, 2.0])
    derivatives = quadratic_turn(a, [1.0, 2.0, -2.0], v)
    speed = np.linalg.norm(v)
    acceleration = cost(derivatives, [0.0, 1.0])
    assert isinstance(acceleration, Cost)
    assert acceleration.rotation == pytest.approx(4 * a * a, rel=1e-12)
    assert acceleration.translation == pytest.approx(12 * speed ** 2, rel=1e-12)
    assert acceleration.total == pytest.approx(4 * a * a + 12 * speed ** 2, rel=1e-12)
    distance = cost(derivatives, [0.0, 1.0], kind="distance")
    assert distance.rotation == pytest.approx(a, rel=1e-12)
    assert distance.translation == pytest.approx(speed, rel=1e-12)
    for frame in ("body", "world"):
        jerk = cost(derivatives, [0.0, 1.0], kind="jerk", frame=frame)
        assert jerk.rotation == pytest.approx(0.0, abs=1e-20)
        assert jerk.translation == pytest.approx(36 * speed ** 2, rel=1e-12)


def test_geodesic_costs_are_the_key_distances():
    rng = np.random.default_rng(8)
    keys = random_walk_keys(rng, 6, 120.0)
    interp = Interpolator("geodesic", keys=keys)
    derivatives = pose_derivatives(interp)
    R = keys[:, :3, :3]
    angles = Rotation.from_matrix(np.swapaxes(R[:-1], -1, -2) @ R[1:]).magnitude()
    distance = cost(derivatives, interp.times, kind="distance")
    assert distance.rotation == pytest.approx(angles.sum(), rel=1e-12)
    assert distance.translation == pytest.approx(np.linalg.norm(np.diff(keys[:, :3, 3], axis=0), axis=1).sum(),
                                                  rel=1e-12)
    acceleration = cost(derivatives, interp.times)
    assert acceleration.rotation < 1e-20 and acceleration.translation < 1e-20


def test_natural_translation_jerk_is_the_cubic_coefficients():
    interp = glinterp.paper_interpolator("natural")
    spline = CubicSpline(interp.times, interp.keys[:, :3, 3], bc_type="natural")
    expected = np.sum(np.sum((6 * spline.c[0]) ** 2, axis=1) * np.diff(spline.x))
    jerk = cost(pose_derivatives(interp), interp.times, kind="jerk")
    assert jerk.translation == pytest.approx(expected, rel=1e-12)


def _quad_cost(derivatives, breaks, order, power, points=None):
    """Reference: scipy's adaptive Gauss-Kronrod on the analytic integrand, per segment."""
    totals = np.zeros(2)
    for lo, hi in zip(breaks[:-1], breaks[1:]):
        for part, sl in enumerate((slice(0, 3), slice(3, 6))):
            def f(s):
                rates = angular_jet(derivatives(np.array([s]), order), frame="body")[order - 1][0, sl]
                return np.linalg.norm(rates) ** power
            inside = None if points is None else [p for p in points if lo < p < hi]
            totals[part] += quad(f, lo, hi, epsabs=0, epsrel=1e-13, limit=400, points=inside)[0]
    return totals


@pytest.mark.parametrize("method", ["natural", "cardinal", "bezier"])
@pytest.mark.parametrize("kind,order,power", [("acceleration", 2, 2), ("distance", 1, 1), ("jerk", 3, 2)])
def test_cost_is_accurate_to_1e_8_on_the_paper_keys(method, kind, order, power):
    interp = glinterp.paper_interpolator(method, W=random_spd(np.random.default_rng(9)))
    derivatives = pose_derivatives(interp)
    breaks = segment_breaks(interp)
    ours = cost(derivatives, breaks, kind=kind)
    reference = _quad_cost(derivatives, breaks, order, power)
    assert ours.rotation == pytest.approx(reference[0], rel=1e-9)
    assert ours.translation == pytest.approx(reference[1], rel=1e-9)


def test_paper_natural_acceleration_cost_against_finite_differences_of_the_poses():
    # Independent of every derivative formula: omega' from finite differences of the
    # shipped order-0 poses, integrated by composite Gauss-Legendre per segment.
    interp = glinterp.paper_interpolator("natural")
    nodes, weights = np.polynomial.legendre.leggauss(12)
    h = 1e-3
    total_rotation = total_translation = 0.0
    breaks = interp.times
    for lo, hi in zip(breaks[:-1], breaks[1:]):
        cuts = np.linspace(lo, hi, 9)
        for a, b in zip(cuts[:-1], cuts[1:]):
            for x, w in zip(0.5 * (a + b) + 0.5 * (b - a) * nodes, 0.5 * (b - a) * weights):
                step = min(h, (min(x - lo, hi - x)) / 4.5)
                M = lambda s: interp(np.array([s]))[0]
                dM, ddM = (finite_difference(M, x, step, d) for d in (1, 2))
                R = M(x)[:3, :3]
                alpha = R.T @ ddM[:3, :3]        # vee of its skew part is d omega_body/dt
                alpha = 0.5 * np.array([alpha[2, 1] - alpha[1, 2], alpha[0, 2] - alpha[2, 0],
                                        alpha[1, 0] - alpha[0, 1]])
                total_rotation += w * alpha @ alpha
                total_translation += w * ddM[:3, 3] @ ddM[:3, 3]
    ours = cost(pose_derivatives(interp), breaks)
    assert ours.rotation == pytest.approx(total_rotation, rel=1e-6)
    assert ours.translation == pytest.approx(total_translation, rel=1e-6)
    assert round(ours.rotation) == 1555          # the figure measured independently before


def test_cost_is_refined_near_the_singular_set():
    # Two keys 179.9 degrees apart, natural: a straight line in the ambient space, passing
    # 1.7e-3 (relative) from the singular set at t = 0.5: omega peaks sharply there.
    keys = poses(np.array([np.eye(3), Rotation.from_rotvec([0, 0, np.radians(179.9)]).as_matrix()]),
                 np.zeros((2, 3)))
    interp = Interpolator("natural", keys=keys)
    derivatives = pose_derivatives(interp)
    for kind, order, power in (("distance", 1, 1), ("acceleration", 2, 2)):
        ours = cost(derivatives, interp.times, kind=kind)
        reference = _quad_cost(derivatives, interp.times, order, power, points=[0.5])
        assert ours.rotation == pytest.approx(reference[0], rel=1e-9)
    # The distance is the angle turned: 179.9 degrees.
    assert cost(derivatives, interp.times, kind="distance").rotation == pytest.approx(np.radians(179.9), rel=1e-9)


def test_cost_through_the_singular_set_is_an_error():
    keys = poses(np.array([np.eye(3), rot_z(np.pi)]), np.zeros((2, 3)))
    interp = Interpolator("natural", keys=keys)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", glinterp.ProjectionWarning)
        with pytest.raises(glinterp.CostConvergenceError, match="does not converge") as caught:
            cost(pose_derivatives(interp), interp.times)
    assert caught.value.t == pytest.approx(0.5, abs=1e-3)      # the midpoint, rank-deficient


def test_bad_cost_and_frame_arguments():
    derivatives = quadratic_turn(1.0, [0, 0, 1], np.zeros(3))
    with pytest.raises(GlinterpError, match="kind must be one of 'distance', 'acceleration', 'jerk'"):
        cost(derivatives, [0.0, 1.0], kind="speed")
    with pytest.raises(TypeError, match="kind must be a str"):
        cost(derivatives, [0.0, 1.0], kind=2)
    with pytest.raises(GlinterpError, match="frame must be 'world' or 'body'"):
        cost(derivatives, [0.0, 1.0], frame="spatial")
    with pytest.raises(GlinterpError, match="breaks must be at least 2 strictly increasing"):
        cost(derivatives, [0.0])
    with pytest.raises(GlinterpError, match="breaks must be at least 2 strictly increasing"):
        cost(derivatives, [0.0, 0.0])
    for resolution in (-1.0, float("inf"), float("nan"), "1e-9"):
        with pytest.raises(GlinterpError, match=r"resolution must be a finite number >= 0, got"):
            cost(derivatives, [0.0, 1.0], resolution=resolution)
    with pytest.raises(TypeError, match="frame must be a str"):
        angular_jet(derivatives(np.array([0.5]), 1), frame=None)
    with pytest.raises(GlinterpError, match="jet must hold 2 to 4 arrays"):
        angular_jet(derivatives(np.array([0.5]), 0))
    with pytest.raises(GlinterpError, match="order must be 0, 1, 2 or 3"):
        ppoly_jet(np.array([0.0, 1.0]), np.zeros((4, 1, 1)), np.array([0.5]), 4)
    with pytest.raises(TypeError, match="order must be an int"):
        ppoly_jet(np.array([0.0, 1.0]), np.zeros((4, 1, 1)), np.array([0.5]), 1.0)


# ----------------------------------------------------------------------------
# The fused fast path equals the generic jet path.

@pytest.mark.parametrize("inverse", [False, True])
@pytest.mark.parametrize("frame", ["world", "body"])
@pytest.mark.parametrize("case", ["paper-sorted", "paper-unsorted", "many-keys-sorted", "negative-det"])
def test_ppoly_rates_equal_the_generic_jets(inverse, frame, case):
    rng = np.random.default_rng(11)
    W = random_spd(rng, condition=3.0)
    if case.startswith("paper"):
        keys, t = glinterp.paper_interpolator("natural").keys, np.linspace(0, 1, 20000)
        if case == "paper-unsorted":
            t = rng.permutation(t)
    elif case == "many-keys-sorted":
        keys, t = random_walk_keys(rng, 300, 40.0), np.linspace(0, 1, 20000)   # short runs: the gather
    else:
        # Mirrored below: det(A W) < 0 everywhere, so the Newton path rejects every
        # sample and the SVD fallback (with the determinant fix) computes Q.
        keys, t = random_walk_keys(rng, 5, 30.0), np.linspace(0, 1, 9000)
    values = entries(glinterp.inverse(keys) if inverse else keys)
    if case == "negative-det":
        values = values.reshape(-1, 3, 4)
        values[:, :, :3] = values[:, :, :3] @ np.diag([2.0, 1.5, -0.5])   # det < 0, margin ~1
        assert np.all(np.linalg.det(values[:, :, :3] @ W) < 0)
        values = values.reshape(-1, 12)
    spline = CubicSpline(np.linspace(0, 1, len(keys)), values, bc_type="natural")
    jet = projected_jet(ppoly_jet(spline.x, spline.c, t, 2), W)
    if inverse:
        jet = inverse_jet(jet)
    reference = angular_jet(jet, frame=frame)
    fast = ppoly_rates(spline.x, ppoly_rate_table(spline.c, W), t, 2, frame=frame, inverse=inverse)
    for a, b in zip(reference, fast):
        assert np.abs(a - b).max() <= 1e-11 * np.abs(a).max()
    assert np.array_equal(ppoly_rates(spline.x, ppoly_rate_table(spline.c, W), t, 1, frame=frame,
                                      inverse=inverse)[0], fast[0])


def test_ppoly_rates_bad_arguments():
    spline = CubicSpline([0.0, 1.0], np.zeros((2, 12)))
    table = ppoly_rate_table(spline.c, np.eye(3))
    t = np.array([0.5])
    with pytest.raises(GlinterpError, match="order must be 1 or 2"):
        ppoly_rates(spline.x, table, t, 3)
    with pytest.raises(TypeError, match="order must be an int"):
        ppoly_rates(spline.x, table, t, True)
    with pytest.raises(GlinterpError, match="frame must be 'world' or 'body'"):
        ppoly_rates(spline.x, table, t, 1, frame="spatial")
    with pytest.raises(TypeError, match="inverse must be a bool"):
        ppoly_rates(spline.x, table, t, 1, inverse=1)


@pytest.mark.parametrize("count", [4, 300])
def test_ppoly_projected_jet_equals_the_generic_jet_to_order_3(count):
    rng = np.random.default_rng(count)
    W = random_spd(rng, condition=3.0)
    keys = random_walk_keys(rng, count, 40.0)
    spline = CubicSpline(np.linspace(0, 1, count), entries(keys), bc_type="natural")
    t = np.concatenate([np.linspace(0, 1, 12000), rng.uniform(0, 1, 500)])
    generic = projected_jet(ppoly_jet(spline.x, spline.c, t, 3), W)
    fast = ppoly_projected_jet(spline.x, ppoly_rate_table(spline.c, W), t, 3)
    for a, b in zip(generic, fast):
        assert np.abs(a - b).max() <= 1e-11 * max(1.0, np.abs(a).max())


def test_bad_jets_and_breaks_are_clear_errors():
    M = np.eye(4)[None]
    for function, least in ((angular_jet, 2), (inverse_jet, 1)):
        with pytest.raises(TypeError, match=r"jet must be a sequence of arrays \[M, M', \.\.\.\], each \(n, 4, 4\), "
                           r"got ndarray"):
            function(np.stack([M, M]))
        with pytest.raises(GlinterpError, match=rf"jet must hold {least} to 4 arrays \[M, M', \.\.\.\], got 0"):
            function([])
        with pytest.raises(GlinterpError, match=r"jet\[1\] must have shape \(\.\.\., 4, 4\), got shape \(1, 3, 3\)"):
            function([M, np.zeros((1, 3, 3))])
        with pytest.raises(GlinterpError, match=r"jet must hold arrays of one shape \(n, 4, 4\), got shapes "
                           r"\[\(1, 4, 4\), \(2, 4, 4\)\]"):
            function([M, np.zeros((2, 4, 4))])
        with pytest.raises(GlinterpError, match=r"jet must hold arrays of one shape \(n, 4, 4\)"):
            function([np.eye(4), np.zeros((4, 4))])
        bad = np.zeros((1, 4, 4))
        bad[0, 0, 3] = np.nan
        with pytest.raises(GlinterpError, match=r"jet\[1\].*(finite|NaN)"):
            function([M, bad])
    derivatives = quadratic_turn(1.0, [0, 0, 1], np.zeros(3))
    with pytest.raises(TypeError, match=r"breaks"):
        cost(derivatives, ["0", "1"])
    with pytest.raises(GlinterpError, match=r"breaks.*(finite|inf)"):
        cost(derivatives, [0.0, np.inf])


def test_jets_whose_rates_overflow_are_an_error_not_nan():
    big = np.eye(4)[None] * 1e200
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for function in (angular_jet, inverse_jet):
            with pytest.raises(GlinterpError, match=r"the jet's rates overflow float64"):
                function([big, np.full((1, 4, 4), 1e200)])
