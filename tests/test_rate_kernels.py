"""The compiled order-1 and order-2 rates (glinterp/rate_kernels.py, glinterp/kernels.py) against
the numpy path and against 8th-order central finite differences of the order-0 poses.

Every method, random keys and W, interpolate_inverse, closed loops, both frames,
sorted, unsorted and repeated t; the samples the Newton iteration rejects (a
reflecting ambient curve) and the singular set; workers= for the derivatives.
The finite differences are an independent reference: they only use the poses
(whose own correctness tests/test_sampling_matches_scipy.py checks against
scipy) and the definitions omega_world = vee(R' R^T), omega_body = vee(R^T R'),
d omega_world/dt = vee(R'' R^T), d omega_body/dt = vee(R^T R'').
"""

import warnings

import numpy as np
import pytest

import glinterp
from glinterp.backends import use_backend
from _reference import random_spd
from _reference_derivatives import finite_difference, random_walk_keys
from conftest import available_backends

BACKENDS = available_backends()
TOL = 1e-12
CLOSABLE = ("natural", "cardinal", "geodesic", "min_acceleration")


def under(backend, function, *args, **kwargs):
    """``function(*args, **kwargs)`` under ``backend`` (the previous backend restored after)."""
    previous = glinterp.backend()
    use_backend(backend)
    try:
        return function(*args, **kwargs)
    finally:
        use_backend(previous)


def assert_close(result, reference, tol):
    assert result.shape == reference.shape
    assert np.isfinite(result).all()
    scale = max(float(np.abs(reference).max()), 1.0)
    assert np.abs(result - reference).max() <= tol * scale, np.abs(result - reference).max() / scale


def make_interpolator(method, *, inverse=False, closed=False, seed=5, count=7):
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.5, 1.5, count))
    options = {"interpolate_inverse": inverse, "times": times}
    if closed:
        options.update(closed=True, period=float(times[-1] + rng.uniform(0.5, 1.5)))
    if method in ("natural", "cardinal", "bezier"):       # the projected methods take W
        options["W"] = random_spd(rng, condition=4.0)
    keys = random_walk_keys(rng, count, step_degrees=50.0)
    return glinterp.Interpolator(method, keys=keys, **options)


def inner_points(interp):
    """Parameters well inside every piece: fractions (2j + 1) / 64 of each key segment are never
    a node of the minimum-acceleration curve (it cuts segments into at most 32 equal pieces)."""
    knots = interp.times if not interp.closed else np.append(interp.times, interp.period)
    lo, hi = interp.domain
    knots = knots[(knots >= lo) & (knots <= hi)]
    fractions = (2 * np.array([3, 12, 21, 30]) + 1) / 64
    return (knots[:-1, None] + np.diff(knots)[:, None] * fractions).ravel(), np.diff(knots).min() / 64 / 5


def vee_skew(X):
    return 0.5 * np.stack([X[:, 2, 1] - X[:, 1, 2], X[:, 0, 2] - X[:, 2, 0], X[:, 1, 0] - X[:, 0, 1]], axis=-1)


def finite_difference_rates(interp, t, h, order, frame):
    """``[omega^(order - 1), p^(order)]`` from 8th-order central differences of the poses."""
    M = interp(t)
    D = finite_difference(interp, t, h, derivative=order)
    R, dR = M[:, :3, :3], D[:, :3, :3]
    Rt = np.swapaxes(R, -1, -2)
    angular = vee_skew(dR @ Rt if frame == "world" else Rt @ dR)
    return np.concatenate([angular, D[:, :3, 3]], axis=-1)


CASES = [(method, inverse, False) for method in glinterp.METHODS for inverse in (False, True)] + \
    [(method, inverse, True) for method in CLOSABLE for inverse in (False, True)]


@pytest.mark.parametrize("frame", ["world", "body"])
@pytest.mark.parametrize("method, inverse, closed", CASES)
def test_rates_match_finite_differences_of_the_poses(evaluation_backend, method, inverse, closed, frame):
    interp = make_interpolator(method, inverse=inverse, closed=closed)
    t, h = inner_points(interp)
    for order, tol in ((1, 1e-8), (2, 1e-6)):
        assert_close(interp(t, order=order, frame=frame), finite_difference_rates(interp, t, h, order, frame), tol)


@pytest.mark.skipif("numba" not in BACKENDS, reason="numba is not installed (pip install 'glinterp[fast]')")
@pytest.mark.parametrize("frame", ["world", "body"])
@pytest.mark.parametrize("method, inverse, closed", CASES)
def test_compiled_rates_agree_with_the_numpy_path(method, inverse, closed, frame):
    interp = make_interpolator(method, inverse=inverse, closed=closed, seed=11)
    rng = np.random.default_rng(2)
    lo, hi = interp.domain
    t = np.concatenate([rng.uniform(lo, hi, 3000), np.linspace(lo, hi, 1001),
                        np.repeat(rng.uniform(lo, hi, 5), 20), 
                        interp.times[(interp.times >= lo) & (interp.times <= hi)]])
    for order in (1, 2):
        reference = under("numpy", interp, t, order=order, frame=frame)
        assert_close(under("numba", interp, t, order=order, frame=frame), reference, TOL)
        assert_close(under("numba", interp.sample, 4001, order=order, frame=frame),
                     under("numpy", interp.sample, 4001, order=order, frame=frame), TOL)


@pytest.mark.parametrize("method", glinterp.METHODS)
def test_unsorted_and_repeated_t_give_the_rates_of_the_sorted_t(evaluation_backend, method):
    interp = make_interpolator(method, inverse=method == "bezier", seed=8)
    rng = np.random.default_rng(4)
    t = np.sort(np.concatenate([rng.uniform(*interp.domain, 40000), np.full(50, interp.domain[0] + 0.3)]))
    permutation = rng.permutation(t.size)
    for order in (1, 2):
        ordered = interp(t, order=order)
        shuffled = interp(t[permutation], order=order)
        assert_close(shuffled, ordered[permutation], TOL)
        repeated = shuffled[t[permutation] == interp.domain[0] + 0.3]
        assert np.array_equal(repeated, np.broadcast_to(repeated[0], repeated.shape))


@pytest.mark.parametrize("method", glinterp.METHODS)
def test_rates_are_identical_whatever_the_workers(evaluation_backend, method):
    interp = make_interpolator(method, inverse=method in ("natural", "geodesic"), seed=9)
    t = np.random.default_rng(9).uniform(*interp.domain, 70000)     # unsorted, longer than one pass
    calls = [lambda w: interp.sample(50001, order=1, workers=w),
             lambda w: interp.sample(50001, order=2, frame="body", workers=w),
             lambda w: interp(t, order=1, workers=w),
             lambda w: interp(np.sort(t), order=2, workers=w)]
    for call in calls:
        first = call(1)
        for workers in (2, 3, -1):
            assert np.array_equal(call(workers), first), workers


@pytest.mark.skipif("numba" not in BACKENDS, reason="numba is not installed (pip install 'glinterp[fast]')")
@pytest.mark.parametrize("count", [3, 70])
def test_bezier_rates_agree_with_many_control_points(count):
    # Beyond 64 control points the Bernstein weights are computed in log space.
    rng = np.random.default_rng(count)
    keys = random_walk_keys(rng, count, step_degrees=8.0)
    interp = glinterp.Interpolator("bezier", keys=keys, W=random_spd(rng, condition=3.0))
    t = rng.uniform(*interp.domain, 2000)
    for order in (1, 2):
        assert_close(under("numba", interp, t, order=order), under("numpy", interp, t, order=order), TOL)


@pytest.mark.skipif("numba" not in BACKENDS, reason="numba is not installed (pip install 'glinterp[fast]')")
@pytest.mark.parametrize("inverse", [False, True])
def test_bezier_samples_the_newton_iteration_rejects_come_from_the_exact_path(inverse):
    from glinterp.splines import BezierCurve
    rng = np.random.default_rng(3)
    blocks = random_walk_keys(rng, 5, step_degrees=30.0)[:, :3, :].copy()
    blocks[:, :, :3] = blocks[:, :, :3] @ np.diag([2.0, 1.5, -0.5])      # det < 0 everywhere
    curve = BezierCurve(np.linspace(0.0, 1.0, 5), blocks.reshape(5, 12))
    t = rng.uniform(0.0, 1.0, 1500)
    for frame in ("world", "body"):
        results = [under(backend, curve.rates, t, 2, np.eye(3), frame=frame, inverse=inverse)
                   for backend in ("numpy", "numba")]
        for a, b in zip(*results):
            assert_close(b, a, TOL)


def test_bezier_rates_on_the_singular_set_raise_under_both_backends():
    from glinterp.splines import BezierCurve
    # The linear midpoint of rotations 180 degrees apart is rank-deficient: no derivative there.
    values = np.stack([np.eye(4), glinterp.rotation(180, 0, 0, 1)])[:, :3, :].reshape(2, 12)
    curve = BezierCurve(np.array([0.0, 1.0]), values)
    for backend in BACKENDS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", glinterp.ProjectionWarning)
            with pytest.raises(glinterp.GlinterpError, match="lies on the singular set of the projection"):
                under(backend, curve.rates, np.linspace(0.0, 1.0, 201), 1, np.eye(3))


def test_min_acceleration_rates_near_zero_rotation_use_the_series(evaluation_backend):
    # Keys with the same rotation: r(dt) stays tiny and the Jacobian coefficients come from
    # their Taylor series; the rotation rates are then 0 and the translation a natural spline.
    from scipy.interpolate import CubicSpline
    rng = np.random.default_rng(6)
    keys = np.tile(np.eye(4), (5, 1, 1))
    keys[:, :3, :3] = glinterp.rotation(30, 1, 2, 3)[:3, :3]
    keys[:, :3, 3] = rng.normal(size=(5, 3))
    keys[2, :3, :3] = glinterp.rotation(30.001, 1, 2, 3)[:3, :3]
    times = np.array([0.0, 0.7, 1.5, 2.0, 3.1])
    interp = glinterp.Interpolator("min_acceleration", keys=keys, times=times)
    t = np.linspace(0.0, 3.1, 777)
    spline = CubicSpline(times, keys[:, :3, 3], bc_type="natural")
    for order in (1, 2):
        rates = interp(t, order=order)
        np.testing.assert_allclose(rates[:, 3:], spline(t, order), atol=1e-9)
        assert np.abs(rates[:, :3]).max() < 1e-3
    t_inner, h = inner_points(interp)
    assert_close(interp(t_inner, order=2), finite_difference_rates(interp, t_inner, h, 2, "world"), 1e-6)


@pytest.mark.parametrize("value, error, match", [
    (0, glinterp.GlinterpError, r"workers must be a positive integer or -1 \(all cores\), got 0"),
    (-3, glinterp.GlinterpError, r"workers must be a positive integer or -1 \(all cores\), got -3"),
    (2.0, TypeError, "workers must be an integer .*got float"),
    (False, TypeError, "workers must be an integer .*got bool"),
])
def test_bad_workers_for_derivatives(value, error, match):
    interp = glinterp.paper_interpolator("bezier")
    for call in (lambda: interp.sample(10, order=1, workers=value), lambda: interp(0.5, order=2, workers=value)):
        with pytest.raises(error, match=match):
            call()


def _curves_with_rates(method):
    """The curve class of ``method`` on random keys, and its ``rates`` with any extra argument bound."""
    from glinterp.geodesic import GeodesicCurve
    from glinterp.min_acceleration import MinAccelerationCurve
    from glinterp.splines import BezierCurve, CardinalCurve, NaturalCurve
    rng = np.random.default_rng(4)
    times = np.cumsum(rng.uniform(0.5, 1.5, 6))
    keys = random_walk_keys(rng, 6, step_degrees=50.0)
    values = keys[:, :3, :].reshape(6, 12)
    W = random_spd(rng, condition=4.0)
    if method == "geodesic":
        return times, GeodesicCurve(times, keys).rates
    if method == "min_acceleration":
        return times, MinAccelerationCurve(times, keys).rates
    ambient = {"natural": lambda: NaturalCurve(times, values), "cardinal": lambda: CardinalCurve(times, values, 0.3),
               "bezier": lambda: BezierCurve(times, values)}[method]()
    return times, lambda t, order, **options: ambient.rates(t, order, W, **options)


@pytest.mark.parametrize("method", glinterp.METHODS)
def test_curves_write_their_rates_into_the_arrays_they_are_given(evaluation_backend, method):
    times, rates = _curves_with_rates(method)
    t = np.random.default_rng(1).uniform(times[0], times[-1], 3000)
    for order in (1, 2):
        for inverse in (False, True):
            expected = rates(t, order, frame="body", inverse=inverse)
            # Views into a larger array, as the threads of glinterp/parallel.py get them.
            whole = [np.full((t.size + 10, 6), np.nan) for _ in range(order)]
            given = [a[5:-5] for a in whole]
            returned = rates(t, order, frame="body", inverse=inverse, out=given)
            assert all(a is b for a, b in zip(returned, given))
            for a, b in zip(given, expected):
                assert np.array_equal(a, b)
            assert all(np.isnan(a[:5]).all() and np.isnan(a[-5:]).all() for a in whole)


def test_each_thread_writes_its_piece_of_the_rates_in_place():
    from glinterp.parallel import rates_parallel
    t = np.linspace(0.0, 1.0, 100_000)
    seen = []

    def rates(x, out):
        seen.append(out)
        out = [np.empty((x.size, 6)) for _ in range(2)] if out is None else out
        for k, a in enumerate(out):
            a[:] = x[:, None] * (k + 1)
        return out
    result = rates_parallel(rates, t, 2, 2, chunk=None)
    assert len(seen) == 2 and all(out is not None for out in seen)
    for k in range(2):
        pieces = [out[k] for out in seen]
        assert all(np.shares_memory(piece, result[k]) for piece in pieces)
        assert sum(len(piece) for piece in pieces) == t.size
        assert np.array_equal(result[k], np.outer(t, np.full(6, k + 1.0)))
    seen.clear()
    rates_parallel(rates, t, 2, 1, chunk=None)
    assert seen == [None]


def test_rate_arrays_refuses_arrays_of_another_shape_or_layout():
    from glinterp.curve_derivatives import rate_arrays
    good = np.empty((4, 6))
    assert rate_arrays(4, 1, [good])[0] is good
    for out in ([good], [good, np.empty((4, 5))], [good, np.empty((4, 6), np.float32)],
                [good, np.empty((6, 4)).T]):
        with pytest.raises(ValueError, match=r"out must be 2 C-contiguous float64 arrays of shape \(4, 6\)"):
            rate_arrays(4, 2, out)
