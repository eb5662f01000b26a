"""Closed loops (``closed=True``, ``period=``): smoothness at the seam measured
by one-sided finite differences exactly as at the interior keys, the circle
that an open curve pinches, scipy's periodic CubicSpline, Hermite and Slerp
references, wrapping, and the errors."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.interpolate import CubicHermiteSpline, CubicSpline
from scipy.spatial.transform import Rotation, Slerp

import glinterp
from glinterp import GlinterpError, Interpolator
from _reference import entries, from_entries, random_rigid, random_spd, svd_project_se3
from conftest import may_pass_near_the_singular_set

CLOSED_METHODS = ("natural", "cardinal", "geodesic")
RADIUS = 5.0


def circle_keys(count, repeat_first=False):
    """``count`` keys round a circle of radius 5 in the xy plane, each turned
    to face along it (x: outwards), plus key 0 again at the end if asked."""
    angles = np.arange(count + repeat_first) * 2 * np.pi / count
    keys = np.zeros((len(angles), 4, 4))
    keys[:, :3, :3] = Rotation.from_euler("z", angles[:, None]).as_matrix()
    keys[:, :3, 3] = RADIUS * np.stack([np.cos(angles), np.sin(angles), np.zeros_like(angles)], axis=-1)
    keys[:, 3, 3] = 1.0
    return keys


def one_sided(interp, t, order, direction, h=1e-3, points=9):
    """The ``order``-th derivative of the 12 pose entries at ``t`` from the
    samples at ``t + direction * j * h``, j = 0 .. points - 1 (the exact
    weights of the polynomial through them, from numpy's solver): only one
    side of ``t`` is sampled, so a jump across ``t`` shows as a difference
    between the two sides."""
    offsets = direction * np.arange(points, dtype=float)
    vandermonde = offsets[None, :] ** np.arange(points)[:, None] / \
        np.array([math.factorial(k) for k in range(points)])[:, None]
    rhs = np.zeros(points)
    rhs[order] = 1.0
    weights = np.linalg.solve(vandermonde, rhs) / h ** order
    values = interp(t + offsets * h)[:, :3, :].reshape(points, 12)
    return weights @ values


def jumps(interp, order, knots, seam):
    """Relative jump of the ``order``-th derivative at each interior knot and at
    the seam (left side at the loop's end, right side at its start), both
    divided by the largest one-sided derivative found."""
    start, end = interp.domain
    interior = [(one_sided(interp, t, order, -1), one_sided(interp, t, order, +1)) for t in knots]
    seam_pair = (one_sided(interp, end, order, -1), one_sided(interp, start, order, +1)) if seam else None
    pairs = interior + ([seam_pair] if seam else [])
    scale = max(np.abs(side).max() for pair in pairs for side in pair)
    interior_jumps = [np.abs(left - right).max() / scale for left, right in interior]
    seam_jump = np.abs(seam_pair[0] - seam_pair[1]).max() / scale if seam else None
    return interior_jumps, seam_jump


def tangent_angle_degrees(a, b):
    return np.degrees(np.arccos(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0)))


# ----------------------------------------------------------------------
# Smoothness at the seam, measured as at the interior keys.

def test_natural_loop_is_c2_at_the_seam_as_at_every_key():
    rng = np.random.default_rng(11)
    keys = random_rigid(rng, 6, spread=3.0)
    loop = Interpolator("natural", keys=keys, closed=True)
    knots = loop.times[1:]
    for order in (0, 1, 2):
        interior, seam = jumps(loop, order, knots, seam=True)
        assert max(interior) <= 1e-6 and seam <= 1e-6, (order, interior, seam)
    # The finite differences do see a jump where there is one: the third
    # derivative of a cubic spline jumps at every key, the seam included.
    interior, seam = jumps(loop, 3, knots, seam=True)
    assert min(interior) > 1e-3 and seam > 1e-3


@may_pass_near_the_singular_set
def test_the_open_curve_through_the_same_keys_is_not_smooth_at_the_repeated_key():
    keys = random_rigid(np.random.default_rng(11), 6, spread=3.0)
    open_curve = Interpolator("natural", keys=np.concatenate([keys, keys[:1]]))
    _, seam = jumps(open_curve, 1, [], seam=True)
    assert seam > 1e-2


def test_cardinal_loop_is_c1_at_the_seam_as_at_every_key():
    rng = np.random.default_rng(12)
    keys = random_rigid(rng, 5, spread=3.0)
    loop = Interpolator("cardinal", keys=keys, closed=True, tension=0.3,
                        times=[0.0, 0.7, 1.5, 2.0, 3.1], period=4.0)
    knots = loop.times[1:]
    for order in (0, 1):
        interior, seam = jumps(loop, order, knots, seam=True)
        assert max(interior) <= 1e-6 and seam <= 1e-6, (order, interior, seam)
    interior, seam = jumps(loop, 2, knots, seam=True)       # cardinal splines are C1 only
    assert min(interior) > 1e-3 and seam > 1e-3


def test_natural_loop_with_times_is_c2_at_the_seam():
    keys = random_rigid(np.random.default_rng(13), 4, spread=2.0)
    loop = Interpolator("natural", keys=keys, times=[1.0, 1.4, 2.5, 2.9], period=3.7, closed=True,
                        W=random_spd(np.random.default_rng(3)))
    _, seam = jumps(loop, 2, [], seam=True)
    assert seam <= 1e-6


# ----------------------------------------------------------------------
# The circle: an open curve pinches it at the repeated key, a loop does not.

def seam_kink_and_radius(interp, n=20001):
    start, end = interp.domain
    kink = tangent_angle_degrees(one_sided(interp, end, 1, -1)[[3, 7, 11]],
                                 one_sided(interp, start, 1, +1)[[3, 7, 11]])
    radius = np.linalg.norm(interp.positions(n), axis=-1)
    return kink, radius


def test_open_natural_circle_with_the_first_key_repeated_pinches_at_the_seam():
    kink, radius = seam_kink_and_radius(Interpolator("natural", keys=circle_keys(8, repeat_first=True)))
    assert kink > 20.0 and radius.min() == pytest.approx(4.84, abs=0.005)
    kink, radius = seam_kink_and_radius(Interpolator("natural", keys=circle_keys(4, repeat_first=True)))
    assert kink == pytest.approx(59.5, abs=0.05) and radius.min() == pytest.approx(4.29, abs=0.005)


def test_closed_natural_circle_has_no_kink_and_keeps_its_radius():
    kink, radius = seam_kink_and_radius(Interpolator("natural", keys=circle_keys(8), closed=True))
    assert kink < 1e-6
    assert np.all(np.abs(radius - RADIUS) <= 0.01 * RADIUS)


# ----------------------------------------------------------------------
# Independent references for each closed method.

@pytest.mark.parametrize("timed", [False, True])
def test_natural_loop_is_scipys_periodic_spline_projected(timed):
    rng = np.random.default_rng(21)
    keys = random_rigid(rng, 5, spread=4.0)
    W = random_spd(rng)
    times = np.array([-1.0, -0.2, 0.5, 1.0, 2.2]) if timed else np.arange(5) / 5    # may start before 0
    period = 3.0 if timed else 1.0
    loop = Interpolator("natural", keys=keys, closed=True, W=W, times=times if timed else None,
                        period=period if timed else None)
    assert loop.domain == (times[0], period)
    np.testing.assert_array_equal(loop.times, times)
    spline = CubicSpline(np.append(times, period), entries(np.concatenate([keys, keys[:1]])),
                         bc_type="periodic")
    t = np.sort(rng.uniform(times[0], period, 300))
    expected = np.zeros((t.size, 4, 4))
    expected[:, :3, :] = from_entries(spline(t))
    expected[:, 3, 3] = 1.0
    np.testing.assert_allclose(loop(t), svd_project_se3(expected, W), rtol=0, atol=1e-12)
    np.testing.assert_allclose(loop(np.append(times, period)), np.concatenate([keys, keys[:1]]),
                               rtol=0, atol=1e-12)


def test_cardinal_loop_wraps_its_neighbours_and_interpolates_every_key():
    rng = np.random.default_rng(22)
    keys = random_rigid(rng, 4, spread=4.0)
    tension = -0.4
    loop = Interpolator("cardinal", keys=keys, closed=True, tension=tension)
    knots = np.arange(5) / 4                      # the closing key at t = 1
    points = entries(np.concatenate([keys, keys[:1]]))
    # Hearn & Baker's tangent (1 - c)(p[k+1] - p[k-1]) / (t[k+1] - t[k-1]), indices mod K.
    before, after = np.roll(entries(keys), 1, axis=0), np.roll(entries(keys), -1, axis=0)
    tangents = (1 - tension) * (after - before) / (2 / 4)
    reference = CubicHermiteSpline(knots, points, np.concatenate([tangents, tangents[:1]]))
    t = rng.uniform(0, 1, 200)
    ambient = np.zeros((t.size, 4, 4))
    ambient[:, :3, :] = from_entries(reference(t))
    ambient[:, 3, 3] = 1.0
    np.testing.assert_allclose(loop(t), svd_project_se3(ambient), rtol=0, atol=1e-12)
    np.testing.assert_allclose(loop(knots), np.concatenate([keys, keys[:1]]), rtol=0, atol=1e-12)


def test_geodesic_loop_closes_with_the_slerp_from_the_last_key_to_the_first():
    rng = np.random.default_rng(23)
    keys = random_rigid(rng, 4, spread=4.0)
    loop = Interpolator("geodesic", keys=keys, closed=True, times=[0.0, 1.0, 2.5, 3.0], period=4.5)
    t = np.linspace(3.0, 4.5, 41)
    u = (t - 3.0) / 1.5
    slerp = Slerp([0.0, 1.0], Rotation.from_matrix(np.stack([keys[3, :3, :3], keys[0, :3, :3]])))
    poses = loop(t)
    np.testing.assert_allclose(poses[:, :3, :3], slerp(u).as_matrix(), rtol=0, atol=1e-12)
    np.testing.assert_allclose(poses[:, :3, 3], (1 - u)[:, None] * keys[3, :3, 3] + u[:, None] * keys[0, :3, 3],
                               rtol=0, atol=1e-12)
    # The open segments are unchanged by closing the loop.
    inside = np.linspace(0.0, 3.0, 31)
    np.testing.assert_allclose(loop(inside), Interpolator("geodesic", keys=keys, times=[0.0, 1.0, 2.5, 3.0])(inside),
                               rtol=0, atol=1e-15)


@pytest.mark.parametrize("method", CLOSED_METHODS)
def test_uniform_loop_keys_sit_at_k_over_K_and_close_at_1(method):
    keys = random_rigid(np.random.default_rng(24), 5, spread=2.0)
    loop = Interpolator(method, keys=keys, closed=True)
    assert loop.domain == (0.0, 1.0) and loop.times.tolist() == [0.0, 0.2, 0.4, 0.6, 0.8]
    assert loop.key_times is None and loop.period is None
    np.testing.assert_allclose(loop(np.append(loop.times, 1.0)), np.concatenate([keys, keys[:1]]),
                               rtol=0, atol=1e-12)
    samples = loop.sample(11)
    np.testing.assert_allclose(samples[-1], samples[0], rtol=0, atol=1e-12)
    assert np.abs(np.swapaxes(samples[:, :3, :3], 1, 2) @ samples[:, :3, :3] - np.eye(3)).max() < 1e-12


@pytest.mark.parametrize("method", CLOSED_METHODS)
def test_closed_loops_of_view_keys_with_interpolate_inverse(method):
    camera = Interpolator(method, closed=True, interpolate_inverse=True)
    for angle in range(0, 360, 60):
        a = np.radians(angle)
        camera.look_at((8 * np.cos(a), 8 * np.sin(a), 2), (0, 0, 0), (0, 0, 1))
    eyes = camera.eye_positions(7)
    np.testing.assert_allclose(eyes[-1], eyes[0], rtol=0, atol=1e-12)
    np.testing.assert_allclose(eyes[0], [8, 0, 2], rtol=0, atol=1e-12)


# ----------------------------------------------------------------------
# Wrapping.

@settings(max_examples=40, deadline=None)
@given(method=st.sampled_from(CLOSED_METHODS), t=st.floats(0.0, 4.0), turns=st.integers(-5, 5))
def test_t_outside_the_loop_wraps_modulo_its_length(method, t, turns):
    keys = random_rigid(np.random.default_rng(25), 4, spread=3.0)
    loop = Interpolator(method, keys=keys, closed=True, times=[0.0, 1.0, 2.0, 3.0], period=4.0)
    np.testing.assert_allclose(loop(t + turns * 4.0), loop(t), rtol=0, atol=1e-11)


def test_wrapping_uses_the_loop_length_when_the_first_key_is_not_at_0():
    keys = random_rigid(np.random.default_rng(26), 3, spread=3.0)
    loop = Interpolator("natural", keys=keys, closed=True, times=[2.0, 3.0, 5.0], period=6.0)
    t = np.array([2.0, 2.5, 4.0, 5.9])
    np.testing.assert_allclose(loop(t + 4.0), loop(t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(loop(t - 8.0), loop(t), rtol=0, atol=1e-12)
    np.testing.assert_allclose(loop(np.array([[6.5]]))[0, 0], loop(2.5), rtol=0, atol=1e-12)
    # IgluLookAt(t) evaluates through the same path.
    np.testing.assert_allclose(loop.IgluLookAt(10.5), loop(2.5), rtol=0, atol=1e-12)


def test_inside_the_loop_t_is_not_touched_and_open_curves_still_reject_outside():
    keys = random_rigid(np.random.default_rng(27), 4, spread=3.0)
    loop = Interpolator("natural", keys=keys, closed=True)
    t = np.linspace(0, 1, 9)
    assert loop(t).tobytes() == loop.sample(9).tobytes()
    with pytest.raises(GlinterpError, match=r"t must lie in the curve's range \[0, 1\], got 1\.5"):
        Interpolator("natural", keys=keys)(1.5)


def test_wrapping_huge_t_stays_finite_and_inside_the_loop():
    keys = random_rigid(np.random.default_rng(28), 3, spread=3.0)
    loop = Interpolator("natural", keys=keys, closed=True, times=[-1e99, 0.0, 1e99], period=3e99)
    poses = loop(np.array([-1.7e308, 1.7e308, 5e-324]))
    assert np.isfinite(poses).all()
    assert np.abs(np.swapaxes(poses[:, :3, :3], 1, 2) @ poses[:, :3, :3] - np.eye(3)).max() < 1e-12


# ----------------------------------------------------------------------
# Settings and errors.

@may_pass_near_the_singular_set
def test_closed_and_period_are_settings_kept_by_copy_and_shown_in_repr():
    keys = random_rigid(np.random.default_rng(29), 3, spread=1.0)
    loop = Interpolator("natural", keys=keys, times=[0.0, 1.0, 2.0], closed=True, period=3.0)
    assert (loop.closed, loop.period) == (True, 3.0)
    assert repr(loop).endswith("closed, period 3.0>")
    clone = loop.copy(method="geodesic")
    assert (clone.closed, clone.period, clone.method) == (True, 3.0, "geodesic")
    opened = loop.copy(closed=False, period=None)
    assert opened.domain == (0.0, 2.0)
    loop.period = 5.0                       # a setting change rebuilds the curve
    assert loop.domain == (0.0, 5.0)
    loop.closed = False
    with pytest.raises(GlinterpError, match=r"period=5\.0 was given but closed is False"):
        loop.sample(3)


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(closed=1), TypeError, r"closed must be True or False, got (int|str)"),
    (dict(closed="yes"), TypeError, r"closed must be True or False, got (int|str)"),
    (dict(closed=True, period="2"), TypeError, r"period"),
    (dict(closed=True, period=float("nan")), GlinterpError, r"period"),
    (dict(closed=True, period=float("inf")), GlinterpError, r"period must be finite"),
    (dict(closed=True, period=0.0, keys=[np.eye(4)] * 3, times=[0, 1, 2]), GlinterpError,
     r"period must be after the last key time 2\.0, got 0\.0"),
    (dict(period=2.0), GlinterpError, r"period=2\.0 was given but closed is False"),
    (dict(closed=True, method="bezier"), GlinterpError, r"closed: method 'bezier' cannot be closed"),
])
def test_bad_loop_settings(kwargs, error, match):
    kwargs = dict(kwargs)
    method = kwargs.pop("method", "natural")
    with pytest.raises(error, match=match):
        Interpolator(method, **kwargs)


def test_period_against_the_key_times():
    keys = random_rigid(np.random.default_rng(30), 3, spread=1.0)
    times = [0.0, 1.0, 2.0]
    with pytest.raises(GlinterpError, match=r"period is missing: a closed loop whose keys have times needs period="):
        Interpolator("natural", keys=keys, times=times, closed=True)
    for period in (2.0, 1.5, 1e-3):            # refused when given, not at the first evaluation
        with pytest.raises(GlinterpError, match=r"period must be after the last key time 2\.0"):
            Interpolator("natural", keys=keys, times=times, closed=True, period=period)
    with pytest.raises(GlinterpError, match=r"period=3\.0 was given but the keys have no times"):
        Interpolator("natural", keys=keys, closed=True, period=3.0)
    # A closing spacing splines cannot represent, said as such (not as a gap between keys 2 and 3).
    with pytest.raises(GlinterpError, match=r"period must be at least 2e-12 after the last key time 2\.0, as key "
                       r"times are spaced \(it is when the loop is back at key 0\), got 2\.0000000000001, 9\.99e-14 after it"):
        Interpolator("natural", keys=keys, times=times, closed=True, period=2.0 + 1e-13)


@may_pass_near_the_singular_set
@pytest.mark.parametrize("method", ["natural", "cardinal", "geodesic", "min_acceleration"])
def test_a_loop_at_negative_times_closes_at_a_negative_or_zero_period(method):
    keys = random_rigid(np.random.default_rng(31), 4, spread=1.0)
    for times, period in (([-5.0, -4.0, -3.0, -2.5], -2.0), ([-3.0, -2.0, -1.5, -1.0], 0.0)):
        loop = Interpolator(method, keys=keys, times=times, closed=True, period=period)
        assert loop.domain == (times[0], period)
        np.testing.assert_allclose(loop(np.array(times)), keys, atol=1e-9)
        np.testing.assert_allclose(loop(period), keys[0], atol=1e-9)     # back at key 0
        same = Interpolator(method, keys=keys, times=np.array(times) + 10.0, closed=True, period=period + 10.0)
        np.testing.assert_allclose(loop(np.linspace(times[0], period, 50)),
                                   same(np.linspace(times[0], period, 50) + 10.0), atol=1e-9)


def test_period_is_checked_against_keys_added_later():
    loop = Interpolator("natural", closed=True, period=2.0)
    for k, time in enumerate([0.0, 1.0, 2.5]):
        loop.ILoadIdentity()
        loop.IglTranslated(k, 0, 0)
        loop.IPushMatrix(time=time)
    with pytest.raises(GlinterpError, match=r"period must be after the last key time 2\.5, got 2\.0"):
        loop.sample(3)
    assert len(loop) == 3 and loop.key_times.tolist() == [0.0, 1.0, 2.5]      # nothing lost
    loop.period = 3.0
    assert loop.sample(3).shape == (3, 4, 4)


@may_pass_near_the_singular_set
@pytest.mark.parametrize("method", CLOSED_METHODS)
def test_closed_with_two_keys_says_how_many_it_needs(method):
    loop = Interpolator(method, keys=random_rigid(np.random.default_rng(31), 2), closed=True)
    with pytest.raises(GlinterpError, match=rf"method '{method}' needs at least 3 keys for a closed loop.*got 2"):
        loop.sample(3)
    assert glinterp.interpolator.MIN_KEYS_CLOSED[method] == 3
    loop.inputdata(glinterp.translation(1, 1, 1))
    assert loop.sample(3).shape == (3, 4, 4)


def test_cardinal_loop_needs_fewer_keys_than_the_open_cardinal_curve():
    keys = random_rigid(np.random.default_rng(32), 3)
    with pytest.raises(GlinterpError, match=r"needs at least 4 keys"):
        Interpolator("cardinal", keys=keys).sample(3)
    np.testing.assert_allclose(Interpolator("cardinal", keys=keys, closed=True)(np.arange(3) / 3), keys,
                               rtol=0, atol=1e-12)


@may_pass_near_the_singular_set
@settings(max_examples=25, deadline=None)
@given(method=st.sampled_from(CLOSED_METHODS), seed=st.integers(0, 2**31 - 1), count=st.integers(3, 7))
def test_closed_loops_are_left_invariant_rigid_and_pass_through_every_key(method, seed, count):
    rng = np.random.default_rng(seed)
    keys = random_rigid(rng, count, spread=3.0)
    times = np.cumsum(rng.uniform(0.2, 2.0, count))
    period = float(times[-1] + rng.uniform(0.2, 2.0))
    g = random_rigid(rng, 1, spread=3.0)[0]
    loop = Interpolator(method, keys=keys, times=times, period=period, closed=True)
    moved = Interpolator(method, keys=g @ keys, times=times, period=period, closed=True)
    t = rng.uniform(times[0], period, 50)
    poses = loop(t)
    np.testing.assert_allclose(moved(t), g @ poses, rtol=0, atol=1e-10)
    assert np.abs(np.swapaxes(poses[:, :3, :3], 1, 2) @ poses[:, :3, :3] - np.eye(3)).max() < 1e-12
    np.testing.assert_allclose(loop(np.append(times, period)), np.concatenate([keys, keys[:1]]),
                               rtol=0, atol=1e-10)


def test_min_acceleration_loop_is_c2_at_the_seam_as_at_every_key():
    keys = random_rigid(np.random.default_rng(41), 4, spread=2.0)
    loop = Interpolator("min_acceleration", keys=keys, closed=True, times=[0.0, 1.0, 2.0, 3.5], period=4.5)
    assert loop.domain == (0.0, 4.5)
    np.testing.assert_allclose(loop(np.array([0.0, 1.0, 2.0, 3.5, 4.5])), np.concatenate([keys, keys[:1]]),
                               rtol=0, atol=1e-9)
    for order in (0, 1, 2):
        interior, seam = jumps(loop, order, loop.times[1:], seam=True)
        assert max(interior) <= 1e-6 and seam <= 1e-6, (order, interior, seam)
    np.testing.assert_allclose(loop(1.3 + 4.5), loop(1.3), rtol=0, atol=1e-12)
    with pytest.raises(GlinterpError, match=r"needs at least 3 keys for a closed loop"):
        Interpolator("min_acceleration", keys=keys[:2], closed=True).sample(3)


def test_the_cost_of_a_loop_a_few_microseconds_long_at_a_billion_seconds():
    # Its pieces' inner nodes round onto one another in the cost's unit time: zero-length
    # pieces, dropped, not an error about "breaks" (an argument the user never gave).
    rng = np.random.default_rng(0)
    keys = random_rigid(rng, 3, spread=2.0)
    gaps = rng.uniform(0.1, 2, 3) * 1e-6
    times = 1e9 + np.concatenate([[0], np.cumsum(gaps[:-1])])
    far = Interpolator("min_acceleration", keys=keys, times=times, closed=True, period=float(times[-1] + gaps[-1]))
    near = Interpolator("min_acceleration", keys=keys, times=times - 1e9, closed=True,
                        period=float(times[-1] + gaps[-1] - 1e9))
    # The same loop (times - 1e9 is exact); at 1e9 each time is only known to 1.2e-7.
    np.testing.assert_allclose(far.cost(), near.cost(), rtol=0.1)
