"""The certified scan for the singular set, against closed forms, dense brute force
with numpy's SVD, and the jumps of the shipped curves sampled at 10^6 points."""

import warnings

import numpy as np
import pytest
from scipy.interpolate import BPoly, CubicHermiteSpline, CubicSpline
from scipy.spatial.transform import Rotation

import glinterp
from glinterp import Interpolator
from glinterp.curve_derivatives import bezier_jet
from glinterp.singular_set import (ROTATION_ENTRIES, SINGULAR_RATIO, bezier_lipschitz, margin_ratio,
                                   ppoly_lipschitz, singular_intervals)
from _reference import entries, random_rigid, random_spd
from _reference_derivatives import angle_between, poses, rot_z

ROTATION = list(ROTATION_ENTRIES)


def dense_ratio(X):
    """(sigma_2 + sign(det) sigma_3) / sigma_1 by numpy's SVD, written out here."""
    sigma = np.linalg.svd(X, compute_uv=False)
    return (sigma[:, 1] + np.sign(np.linalg.det(X)) * sigma[:, 2]) / sigma[:, 0]


def scan(interp):
    """singular_intervals on an Interpolator's ambient curve, from its own data."""
    values = entries(interp.keys)
    times = interp.times
    W = interp.W
    if interp.method == "bezier":
        control = values[:, ROTATION]

        def block(t):
            return bezier_jet(control, times[0], times[-1], t, 0)[0].reshape(-1, 3, 3)
        return singular_intervals(block, times[[0, -1]], bezier_lipschitz(control, times[0], times[-1]),
                                  W=W, knots=times), block
    if interp.method == "natural":
        spline = CubicSpline(times, values[:, ROTATION], bc_type="natural")
    else:
        slopes = (1 - interp.tension) * (values[2:] - values[:-2]) / (times[2:] - times[:-2])[:, None]
        spline = CubicHermiteSpline(times[1:-1], values[1:-1, ROTATION], slopes[:, ROTATION])

    def block(t):
        return spline(t).reshape(-1, 3, 3)
    return singular_intervals(block, spline.x, ppoly_lipschitz(spline.x, spline.c), W=W, knots=times), block


def two_keys(angle_degrees, axis=(0.0, 0.0, 1.0)):
    R1 = Rotation.from_rotvec(np.radians(angle_degrees) * np.asarray(axis)).as_matrix()
    return poses(np.array([np.eye(3), R1]), np.array([[0.0, 0, 0], [1.0, 2.0, 3.0]]))


@pytest.mark.parametrize("angle", [178.0, 179.9, 180.0])
def test_two_keys_nearly_opposite_closed_form(angle):
    # Natural through two keys is the line (1 - t) I + t Rz(theta): the xy block is the
    # complex number r(t) = 1 - t + t e^{i theta}, the z entry 1, so the ratio is 2 |r(t)|
    # and it is <= 0.1 where |r|^2 = (1 - t)^2 + t^2 + 2 t (1 - t) cos(theta) <= 0.0025.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", glinterp.ProjectionWarning)
        interp = Interpolator("natural", keys=two_keys(angle))
    (interval,), _ = scan(interp)
    c = np.cos(np.radians(angle))
    roots = np.sort(np.roots([2 - 2 * c, 2 * c - 2, 1 - (SINGULAR_RATIO / 2) ** 2]).real)
    assert interval.start == pytest.approx(roots[0], abs=1e-6)
    assert interval.stop == pytest.approx(roots[1], abs=1e-6)
    assert (interval.key_before, interval.key_after) == (0, 1)
    assert interval.min_ratio == pytest.approx(2 * abs(np.cos(np.radians(angle) / 2)), abs=1e-5)


def test_150_degrees_is_clear_176_is_reported_with_an_spd_metric_checked_densely():
    rng = np.random.default_rng(0)
    W = random_spd(rng, condition=3.0)
    for angle in (150.0, 176.0, 179.0):        # line midpoint ratios 0.52, 0.07, 0.017
        interp = Interpolator("natural", W=W, keys=two_keys(angle, axis=(1.0, 0.0, 0.0)))
        intervals, block = scan(interp)
        assert bool(intervals) == (angle > 150.0), (angle, intervals)
        t = np.linspace(0, 1, 200001)
        near = t[dense_ratio(block(t) @ W) <= SINGULAR_RATIO]
        covered = np.zeros(near.shape, bool)
        for interval in intervals:
            covered |= (near >= interval.start) & (near <= interval.stop)
        assert covered.all()
        # Not over-reported: every interval holds a dense point that is near (or is tiny).
        for interval in intervals:
            inside = (near >= interval.start - 1e-6) & (near <= interval.stop + 1e-6)
            assert inside.any() or interval.stop - interval.start < 1e-5


def test_lipschitz_bounds_hold_on_dense_samples():
    rng = np.random.default_rng(1)
    x = np.sort(rng.uniform(0, 2, 7))
    spline = CubicSpline(x, rng.normal(size=(7, 9)))
    bound = ppoly_lipschitz(spline.x, spline.c)
    for s in range(6):
        t = np.linspace(x[s], x[s + 1], 2001)
        assert np.linalg.norm(spline(t, 1), axis=1).max() <= bound[s] * (1 + 1e-12)
    control = rng.normal(size=(6, 9))
    derivative = BPoly(control[:, None, :], [0.0, 2.0]).derivative()
    assert np.linalg.norm(derivative(np.linspace(0, 2, 2001)), axis=1).max() <= bezier_lipschitz(control, 0, 2)[0]


def test_random_keys_every_visible_jump_lies_in_a_reported_interval():
    keys = random_rigid(np.random.default_rng(0), 100)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", glinterp.ProjectionWarning)
        interp = Interpolator("natural", keys=keys)
        samples = interp.sample(10 ** 6)
    intervals, block = scan(interp)
    assert intervals, "100 random keys: some segment passes near the singular set"
    t = np.linspace(0, 1, 10 ** 6)
    jumps = np.flatnonzero(angle_between(samples[:-1, :3, :3], samples[1:, :3, :3]) > 1.0)
    assert jumps.size > 0, "the known visible jumps (issue: 12.8 degrees at 10^6 samples)"
    inside = np.zeros(jumps.size, bool)
    for interval in intervals:
        inside |= (t[jumps] >= interval.start) & (t[jumps + 1] <= interval.stop)
    assert inside.all(), t[jumps[~inside]]
    # Each interval lies between the two keys it names.
    for interval in intervals:
        assert interval.key_after == interval.key_before + 1
        assert interp.times[interval.key_before] <= interval.start < interval.stop <= interp.times[interval.key_after]
    # And every densely sampled near point is covered (the scan misses nothing).
    dense = t[::10]
    near = dense[dense_ratio(block(dense)) <= SINGULAR_RATIO]
    covered = np.zeros(near.shape, bool)
    for interval in intervals:
        covered |= (near >= interval.start) & (near <= interval.stop)
    assert covered.all()


@pytest.mark.parametrize("method", ["natural", "cardinal"])
def test_no_interval_on_the_paper_keys(method):
    intervals, block = scan(glinterp.paper_interpolator(method))
    assert intervals == []


def test_bezier_on_the_paper_keys_agrees_with_dense_brute_force():
    interp = glinterp.paper_interpolator("bezier")
    intervals, block = scan(interp)
    t = np.linspace(0, 1, 100001)
    near = t[dense_ratio(block(t)) <= SINGULAR_RATIO]
    assert bool(intervals) == bool(near.size)


@pytest.mark.parametrize("method", ["natural", "cardinal"])
def test_no_interval_through_keys_up_to_150_degrees_apart(method):
    rng = np.random.default_rng(2)
    for trial in range(20):
        count = int(rng.integers(4, 12))
        axes = rng.normal(size=(count - 1, 3))
        axes /= np.linalg.norm(axes, axis=1, keepdims=True)
        steps = Rotation.from_rotvec(axes * np.radians(rng.uniform(100.0, 150.0, (count - 1, 1)))).as_matrix()
        R = [np.eye(3)]
        for step in steps:
            R.append(R[-1] @ step)
        interp = Interpolator(method, keys=poses(np.array(R), rng.normal(size=(count, 3))))
        intervals, _ = scan(interp)
        assert intervals == [], (trial, intervals)


def test_margin_ratio_of_a_reflection_and_a_rotation():
    assert margin_ratio(rot_z(0.3)) == pytest.approx(2.0)
    assert margin_ratio(np.diag([1.0, 1.0, -1.0])) == pytest.approx(0.0, abs=1e-15)
