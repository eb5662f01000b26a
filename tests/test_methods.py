"""Every method against an independent construction from scipy plus numpy's SVD,
on random keys, with W = I and a random SPD W."""

import numpy as np
import pytest
from scipy.interpolate import BPoly, CubicSpline
from scipy.spatial.transform import Rotation, Slerp

from glinterp import Interpolator
from _reference import entries, from_entries, random_rigid, random_spd, svd_project_se3
from conftest import may_pass_near_the_singular_set

RNG = np.random.default_rng(3342)
METRICS = {"identity": None, "spd": random_spd(np.random.default_rng(1), 20.0)}


def interpolator(method, keys, times=None, **settings):
    return Interpolator(method, keys=keys, times=times, **settings)


@may_pass_near_the_singular_set
@pytest.mark.parametrize("metric", METRICS)
@pytest.mark.parametrize("K", [2, 3, 5, 8])
def test_natural_is_scipy_natural_cubic_spline_then_svd(metric, K):
    W = METRICS[metric]
    keys = random_rigid(RNG, K)
    t = np.linspace(0, 1, 57)
    spline = CubicSpline(np.linspace(0, 1, K), entries(keys), bc_type="natural")
    expected = svd_project_se3(from_entries(spline(t)), W)
    np.testing.assert_allclose(interpolator("natural", keys, W=W)(t), expected, atol=1e-11)


def test_natural_with_key_times():
    times = np.array([0.0, 0.3, 1.7, 2.0, 5.0])
    keys = random_rigid(RNG, 5)
    t = np.linspace(0, 5, 41)
    expected = svd_project_se3(from_entries(CubicSpline(times, entries(keys), bc_type="natural")(t)))
    interp = interpolator("natural", keys, times)
    assert interp.domain == (0.0, 5.0)
    np.testing.assert_allclose(interp(t), expected, atol=1e-11)
    np.testing.assert_allclose(interp.sample(41), expected, atol=1e-11)


def hearn_baker_cardinal(points, tension, u):
    """Hearn & Baker's cardinal-spline matrix form for one segment p[k-1..k+2]:
    P(u) = [u^3 u^2 u 1] M_C [p_{k-1}, p_k, p_{k+1}, p_{k+2}]^T, s = (1 - tension)/2."""
    s = (1 - tension) / 2
    M = np.array([[-s, 2 - s, s - 2, s],
                  [2 * s, s - 3, 3 - 2 * s, -s],
                  [-s, 0, s, 0],
                  [0, 1, 0, 0]])
    U = np.stack([u ** 3, u ** 2, u, np.ones_like(u)], axis=-1)
    return U @ M @ points


@may_pass_near_the_singular_set
@pytest.mark.parametrize("metric", METRICS)
@pytest.mark.parametrize("tension", [0.0, 0.5, -0.3, 1.0])
@pytest.mark.parametrize("K", [4, 5, 7])
def test_cardinal_is_hearn_baker_matrix_form_then_svd(metric, tension, K):
    W = METRICS[metric]
    keys = random_rigid(RNG, K)
    values = entries(keys)
    segments = K - 3
    t = np.linspace(0, 1, 61)
    k = np.minimum((t * segments).astype(int), segments - 1)   # segment from key k+1 to k+2
    u = t * segments - k
    ambient = np.array([hearn_baker_cardinal(values[j:j + 4], tension, ui) for j, ui in zip(k, u)])
    expected = svd_project_se3(from_entries(ambient), W)
    np.testing.assert_allclose(interpolator("cardinal", keys, W=W, tension=tension)(t), expected, atol=1e-11)


def test_cardinal_with_uniform_key_times_equals_default_knots():
    keys = random_rigid(RNG, 6)
    times = np.arange(6) * 0.5 + 3.0   # uniform spacing 0.5: curve over [3.5, 5.0]
    timed = interpolator("cardinal", keys, times, tension=0.2)
    plain = interpolator("cardinal", keys, tension=0.2)
    assert timed.domain == (3.5, 5.0)
    np.testing.assert_allclose(timed.sample(25), plain.sample(25), atol=1e-12)


@may_pass_near_the_singular_set
@pytest.mark.parametrize("metric", METRICS)
@pytest.mark.parametrize("K", [2, 3, 4, 9])
def test_bezier_is_scipy_bpoly_then_svd(metric, K):
    W = METRICS[metric]
    keys = random_rigid(RNG, K)
    t = np.linspace(0, 1, 33)
    curve = BPoly(entries(keys)[:, None, :], [0.0, 1.0])
    expected = svd_project_se3(from_entries(curve(t)), W)
    np.testing.assert_allclose(interpolator("bezier", keys, W=W)(t), expected, atol=1e-11)


@may_pass_near_the_singular_set
def test_bezier_with_many_control_points_stays_finite():
    keys = random_rigid(RNG, 1500, spread=1.0)
    samples = interpolator("bezier", keys).sample(200)
    assert np.isfinite(samples).all()
    np.testing.assert_allclose(samples[0], keys[0], atol=1e-12)
    np.testing.assert_allclose(samples[-1], keys[-1], atol=1e-12)


@pytest.mark.parametrize("times", [None, np.array([0.0, 0.1, 0.5, 2.0, 2.5])])
def test_geodesic_is_scipy_slerp_and_linear_translation(times):
    keys = random_rigid(RNG, 5)
    knots = np.linspace(0, 1, 5) if times is None else times
    t = np.linspace(knots[0], knots[-1], 77)
    rotations = Slerp(knots, Rotation.from_matrix(keys[:, :3, :3]))(t).as_matrix()
    positions = np.stack([np.interp(t, knots, keys[:, i, 3]) for i in range(3)], axis=-1)
    result = interpolator("geodesic", keys, times)(t)
    np.testing.assert_allclose(result[:, :3, :3], rotations, atol=1e-12)
    np.testing.assert_allclose(result[:, :3, 3], positions, atol=1e-12)
    np.testing.assert_array_equal(result[:, 3], np.tile([0, 0, 0, 1.0], (77, 1)))


@pytest.mark.parametrize("method", ["natural", "cardinal", "bezier", "geodesic"])
def test_interpolate_inverse_is_the_inverse_of_the_curve_through_inverted_keys(method):
    keys = random_rigid(RNG, 5)
    inverted = np.linalg.inv(keys)
    t = np.linspace(0, 1, 19)
    expected = np.linalg.inv(interpolator(method, inverted)(t))
    result = interpolator(method, keys, interpolate_inverse=True)(t)
    np.testing.assert_allclose(result, expected, atol=1e-11)


def test_inverse_mode_moves_the_eye_along_the_spline_of_key_eyes():
    # A fly-through: the camera's eye positions are splined, which the literal mode does not do.
    eyes = np.array([[0, 0, 10.0], [10, 0, 0], [0, 0, -10], [-10, 5, 0]])
    camera = Interpolator("natural", interpolate_inverse=True)
    literal = Interpolator("natural")
    for eye in eyes:
        camera.IgluLookAt(*eye, 0, 0, 0, 0, 1, 0)
        literal.IgluLookAt(*eye, 0, 0, 0, 0, 1, 0)
    t = np.linspace(0, 1, 31)
    spline = CubicSpline(np.linspace(0, 1, 4), eyes, bc_type="natural")
    np.testing.assert_allclose(camera.eye_positions(31), spline(t), atol=1e-11)
    assert np.abs(literal.eye_positions(31) - spline(t)).max() > 0.5
    assert camera.is_view_path and literal.is_view_path


@pytest.mark.parametrize("method", ["natural", "cardinal", "geodesic"])
def test_literal_view_interpolation_orbits_the_target(method):
    # Every key looks at the origin from distance 10, so every view matrix maps the
    # origin to (0, 0, -10): its translation column is constant and any affine
    # combination keeps it. The literal (paper's) mode thus orbits the target,
    # centred and at constant distance; the inverse mode does not.
    eyes = np.array([[0, 0, 10.0], [10, 0, 0], [0, 6, -8], [-8, 0, -6], [0, -10, 0.0]])
    literal = Interpolator(method)
    camera = Interpolator(method, interpolate_inverse=True)
    for eye in eyes:
        literal.IgluLookAt(*eye, 0, 0, 0, 0, 1, 0.3)
        camera.IgluLookAt(*eye, 0, 0, 0, 0, 1, 0.3)
    target = np.array([0, 0, 0, 1.0])
    np.testing.assert_allclose(literal.sample(40) @ target, np.tile([0, 0, -10, 1.0], (40, 1)), atol=1e-12)
    assert np.abs((camera.sample(40) @ target)[:, :2]).max() > 0.1
