"""The paper's example (ERRATA.md: cubes rotated about x by 0, 120, 240, 360 degrees
at (4,0,5.5), (2,1,1.5), (1,2,1.5), (0,4,5.5); 11 samples; W = I) for all four methods.

All keys rotate about x, so every ambient sample has the block form
[[1, 0, 0], [0, c, -s], [0, s, c]] and its projection is the rotation about x by
atan2(s, c): a closed-form reference from scipy's splines of cos and sin alone."""

import numpy as np
import pytest
from scipy.interpolate import BPoly, CubicHermiteSpline, CubicSpline

import glinterp
from _reference import rot_x, se3_error

ANGLES = np.array([0.0, 120.0, 240.0, 360.0])
POSITIONS = np.array([[4, 0, 5.5], [2, 1, 1.5], [1, 2, 1.5], [0, 4, 5.5]])
T = np.linspace(0, 1, 11)


def expected_samples(x_rotation_angles_deg, positions):
    out = np.zeros((len(positions), 4, 4))
    out[:, :3, :3] = [rot_x(a) for a in x_rotation_angles_deg]
    out[:, :3, 3] = positions
    out[:, 3, 3] = 1
    return out


def reference_from_ambient(curve_of):
    """curve_of(values (4, D)) -> (11, D) ambient curve; apply it to cos, sin and positions."""
    radians = np.deg2rad(ANGLES)
    cs = curve_of(np.stack([np.cos(radians), np.sin(radians)], axis=-1))
    angles = np.rad2deg(np.arctan2(cs[:, 1], cs[:, 0]))
    return expected_samples(angles, curve_of(POSITIONS))


def test_keys_built_with_the_gl_calls():
    interp = glinterp.paper_interpolator()
    np.testing.assert_allclose(interp.keys, expected_samples(ANGLES, POSITIONS), atol=1e-14)
    assert len(glinterp.PAPER_KEYS) == 4


def test_natural():
    interp = glinterp.paper_interpolator("natural")
    ref = reference_from_ambient(lambda v: CubicSpline(np.linspace(0, 1, 4), v, bc_type="natural")(T))
    np.testing.assert_allclose(interp.sample(11), ref, atol=1e-12)
    np.testing.assert_allclose(interp([0, 1 / 3, 2 / 3, 1]), interp.keys, atol=1e-12)


def test_cardinal():
    interp = glinterp.paper_interpolator("cardinal")
    # Catmull-Rom from key 1 to key 2 over [0, 1]: tangents (p2 - p0)/2 and (p3 - p1)/2.
    def curve_of(v):
        return CubicHermiteSpline([0, 1], v[1:3], [(v[2] - v[0]) / 2, (v[3] - v[1]) / 2])(T)
    np.testing.assert_allclose(interp.sample(11), reference_from_ambient(curve_of), atol=1e-12)
    samples = interp.sample(11)
    np.testing.assert_allclose(samples[[0, -1]], interp.keys[[1, 2]], atol=1e-12)


def test_bezier():
    interp = glinterp.paper_interpolator("bezier")
    ref = reference_from_ambient(lambda v: BPoly(v[:, None, :], [0, 1])(T))
    np.testing.assert_allclose(interp.sample(11), ref, atol=1e-12)
    # Bernstein blend of the positions at t = 1/2: (p0 + 3 p1 + 3 p2 + p3) / 8
    np.testing.assert_allclose(interp.sample(11)[5, :3, 3],
                               (POSITIONS[0] + 3 * POSITIONS[1] + 3 * POSITIONS[2] + POSITIONS[3]) / 8)


def test_geodesic_turns_uniformly_about_x():
    # Consecutive keys differ by 120 degrees about x: the geodesic turns 36 degrees per sample.
    samples = glinterp.paper_interpolator("geodesic").sample(11)
    positions = np.stack([np.interp(T, np.linspace(0, 1, 4), POSITIONS[:, i]) for i in range(3)], -1)
    np.testing.assert_allclose(samples, expected_samples(36.0 * np.arange(11), positions), atol=1e-12)


@pytest.mark.parametrize("method", glinterp.METHODS)
def test_all_methods_rigid_and_finite(method):
    samples = glinterp.paper_interpolator(method).sample(11)
    assert np.isfinite(samples).all() and se3_error(samples) < 1e-14
    assert glinterp.paper_interpolator(method).getGLInterpolation(11).shape == (11, 16)
