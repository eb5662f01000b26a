"""OpenGL/GLU matrix builders against scipy's Rotation, pyrr, and GLU's defining properties.
(The comparison with a real OpenGL's matrix stack is in test_real_opengl.py.)"""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from pyrr import matrix44
from scipy.spatial.transform import Rotation

import glinterp
from glinterp import GlinterpError

RNG = np.random.default_rng(7)


@pytest.mark.parametrize("angle", [0.0, 30.0, -45.0, 90.0, 179.9, 180.0, -270.0, 720.5])
def test_rotation_matches_scipy_with_unnormalized_axes(angle):
    for axis in RNG.normal(size=(5, 3)) * RNG.uniform(0.01, 100):
        expected = Rotation.from_rotvec(np.deg2rad(angle) * axis / np.linalg.norm(axis)).as_matrix()
        M = glinterp.rotation(angle, *axis)
        np.testing.assert_allclose(M[:3, :3], expected, atol=1e-14)
        np.testing.assert_array_equal(M[3], [0, 0, 0, 1])
        np.testing.assert_array_equal(M[:3, 3], [0, 0, 0])


def test_rotation_about_z_is_the_papers_matrix():
    c, s = np.cos(np.deg2rad(30)), np.sin(np.deg2rad(30))
    np.testing.assert_allclose(glinterp.rotation(30, 0, 0, 1)[:3, :3],
                               [[c, -s, 0], [s, c, 0], [0, 0, 1]], atol=1e-15)


def test_translation():
    M = glinterp.translation(1, -2, 3.5)
    np.testing.assert_array_equal(M, [[1, 0, 0, 1], [0, 1, 0, -2], [0, 0, 1, 3.5], [0, 0, 0, 1]])


def test_look_at_matches_pyrr_transposed():
    # pyrr builds the same GLU matrix in its row-vector convention (transposed).
    for _ in range(20):
        eye, center, up = RNG.normal(size=(3, 3)) * 5
        expected = matrix44.create_look_at(eye, center, up).T
        np.testing.assert_allclose(glinterp.look_at(eye, center, up), expected, atol=1e-12)


def test_look_at_defining_properties():
    eye, center, up = np.array([3.0, -2, 5]), np.array([0.5, 1, -1]), np.array([0.2, 1, 0.1])
    V = glinterp.look_at(eye, center, up)
    np.testing.assert_allclose(V @ [*eye, 1], [0, 0, 0, 1], atol=1e-14)           # eye -> origin
    viewed = V @ [*center, 1]
    np.testing.assert_allclose(viewed[:2], [0, 0], atol=1e-14)                   # center on -z
    assert viewed[2] == pytest.approx(-np.linalg.norm(center - eye))
    up_view = V[:3, :3] @ up
    assert abs(up_view[0]) < 1e-14 and up_view[1] > 0                              # up -> +y half plane
    np.testing.assert_allclose(V[:3, :3].T @ V[:3, :3], np.eye(3), atol=1e-15)
    assert np.linalg.det(V[:3, :3]) == pytest.approx(1.0)


def test_to_gl_is_column_major():
    M = RNG.normal(size=(4, 4))
    np.testing.assert_array_equal(glinterp.to_gl(M), M.ravel(order="F"))
    stack = RNG.normal(size=(2, 3, 4, 4))
    flat = glinterp.to_gl(stack, dtype=np.float32)
    assert flat.shape == (2, 3, 16) and flat.dtype == np.float32 and flat.flags.c_contiguous
    np.testing.assert_array_equal(flat[1, 2], stack[1, 2].ravel(order="F").astype(np.float32))
    np.testing.assert_array_equal(glinterp.from_gl(glinterp.to_gl(stack)), stack)


@pytest.mark.parametrize("call, match", [
    (lambda: glinterp.rotation(30, 0, 0, 0), r"rotation axis \(x, y, z\) must be non-zero"),
    (lambda: glinterp.rotation(np.nan, 1, 0, 0), "angle must be finite"),
    (lambda: glinterp.rotation(30, 1, np.inf, 0), "y must be finite"),
    (lambda: glinterp.look_at([1, 2, 3], [1, 2, 3], [0, 1, 0]), "eye and center must differ"),
    (lambda: glinterp.look_at([1e200, 0, 0], [1e200 * (1 + 1e-15), 0, 0], [0, 1, 0]),
     r"eye and center must differ by more than 1e-12 of their size"),
    (lambda: glinterp.look_at([1.7e308, 1.7e308, 0], [0, 0, 0], [0, 0, 1]),
     r"eye \(1.7e\+308, 1.7e\+308, 0.0\) is too large: the view's translation -R eye overflows"),
    (lambda: glinterp.look_at([1.7e308, 0, 0], [-1.7e308, 0, 0], [0, 0, 1]),
     r"center - eye overflows float64"),
    (lambda: glinterp.to_gl(np.eye(4), np.int32), r"dtype must be numpy.float32 or numpy.float64 \(what OpenGL's"),
    (lambda: glinterp.to_gl(np.eye(4), dtype=np.complex128), "dtype must be numpy.float32 or numpy.float64"),
    (lambda: glinterp.to_gl(glinterp.translation(1e300, 0, 0), dtype=np.float32),
     r"M has entries beyond the float32 range \(max \|M\| = 1e\+300\)"),
    (lambda: glinterp.from_gl(np.full(16, np.inf)), "array must be finite"),
    (lambda: glinterp.look_at([0, 0, 0], [0, 0, -1], [0, 0, 2]), "up .* must not be parallel"),
    (lambda: glinterp.look_at([0, 0, 0], [0, 0, -1], [0, 0, 0]), "up must be non-zero"),
    (lambda: glinterp.look_at([0, 0], [0, 0, -1], [0, 1, 0]), r"eye must be 3 numbers"),
    (lambda: glinterp.look_at([0, 0, np.nan], [0, 0, -1], [0, 1, 0]), "eye must be finite"),
    (lambda: glinterp.to_gl(np.eye(3)), r"M must have shape \(\.\.\., 4, 4\)"),
    (lambda: glinterp.from_gl(np.zeros(15)), r"array must have shape \(\.\.\., 16\)"),
])
def test_bad_input_names_the_argument(call, match):
    with pytest.raises(GlinterpError, match=match):
        call()


@pytest.mark.parametrize("call, match", [
    (lambda: glinterp.translation(1, "a", 0), "y must be a real number, got str 'a'"),
    (lambda: glinterp.translation(1, 2, None), "z must be a real number, got NoneType"),
    (lambda: glinterp.rotation(True, 1, 0, 0), "angle must be a real number, got bool"),
    (lambda: glinterp.rotation(30, 1j, 0, 0), "x must be a real number, got complex"),
    (lambda: glinterp.look_at("abc", [0, 0, 0], [0, 1, 0]), "eye must hold real numbers"),
    (lambda: glinterp.look_at([0, 0, 1], [0, None, 0], [0, 1, 0]), "center must be a real number, got NoneType"),
    (lambda: glinterp.look_at([0, 0, 1], [0, 0, 0], [True, False, True]), "up must hold real numbers"),
    (lambda: glinterp.to_gl(np.eye(4), dtype="banana"), r"dtype must be numpy.float32 or numpy.float64, got "
                                                       r"'banana' \(not a numpy dtype"),
    (lambda: glinterp.from_gl(["a"] * 16), "array must hold real numbers"),
])
def test_wrong_types_are_type_errors_naming_the_argument(call, match):
    with pytest.raises(TypeError, match=match):
        call()


def unit_axis(x, y, z):
    """The unit axis, written with Python's math: scale by the largest entry, then hypot."""
    largest = max(abs(x), abs(y), abs(z))
    x, y, z = x / largest, y / largest, z / largest
    length = math.hypot(x, y, z)
    return np.array([x / length, y / length, z / length])


@pytest.mark.parametrize("axis", [(1e300, 1e300, 0), (1e-300, 0, 0), (5e-324, 0, 0), (0, -5e-324, 5e-324),
                                  (1.7976931348623157e308, 1.7976931348623157e308, 1.7976931348623157e308),
                                  (1e200, -1e-200, 3e199), (1e-160, 2e-160, 0)])
@pytest.mark.parametrize("angle", [90.0, -33.0, 180.0])
def test_rotation_with_extreme_axis_lengths(angle, axis):
    expected = Rotation.from_rotvec(np.deg2rad(angle) * unit_axis(*axis)).as_matrix()
    M = glinterp.rotation(angle, *axis)
    np.testing.assert_allclose(M[:3, :3], expected, rtol=0, atol=1e-15)
    np.testing.assert_array_equal(M[3], [0, 0, 0, 1])


def test_rotation_about_a_huge_axis_is_the_unit_axis_rotation():
    np.testing.assert_allclose(glinterp.rotation(90, 1e300, 1e300, 0), glinterp.rotation(90, 1, 1, 0),
                               rtol=0, atol=1e-16)
    np.testing.assert_array_equal(glinterp.rotation(90, 1e-300, 0, 0), glinterp.rotation(90, 1, 0, 0))


def test_look_at_far_from_the_origin_is_the_closed_form():
    # eye on +x looking at the origin with z up: s = f x up = +y, u = s x f = +z, -f = +x.
    V = glinterp.look_at([2e154, 0, 0], [0, 0, 0], [0, 0, 1])
    np.testing.assert_array_equal(V, [[0, 1, 0, 0], [0, 0, 1, 0], [1, 0, 0, -2e154], [0, 0, 0, 1]])


@pytest.mark.parametrize("scale", [1e-300, 1e-200, 1e-100, 1e-20, 1e20, 1e100, 1e154, 1e200, 1e300])
def test_look_at_is_scale_invariant(scale):
    eye, center, up = np.array([3.0, -2, 5]), np.array([0.5, 1, -1]), np.array([0.2, 1, 0.1])
    V = glinterp.look_at(eye, center, up)
    scaled = glinterp.look_at(eye * scale, center * scale, up * scale)
    np.testing.assert_allclose(scaled[:3, :3], V[:3, :3], rtol=0, atol=1e-15)
    np.testing.assert_allclose(scaled[:3, 3], V[:3, 3] * scale, rtol=1e-14, atol=0)
    np.testing.assert_allclose(glinterp.look_at(eye, center, up * scale), V, rtol=0, atol=1e-14)


def test_look_at_with_a_huge_up_vector():
    V = glinterp.look_at([0, 0, 0], [1, 0, 0], [0, 1e308, 1e308])
    np.testing.assert_allclose(V, glinterp.look_at([0, 0, 0], [1, 0, 0], [0, 1, 1]), rtol=0, atol=1e-16)


extreme = st.floats(min_value=-1e300, max_value=1e300, allow_nan=False).filter(lambda v: v == 0 or abs(v) > 1e-300)


@settings(max_examples=300, deadline=None)
@given(st.floats(-720, 720), st.tuples(extreme, extreme, extreme).filter(any))
def test_rotation_is_always_a_rotation_about_its_axis(angle, axis):
    M = glinterp.rotation(angle, *axis)
    R = M[:3, :3]
    assert np.isfinite(M).all()
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
    a = unit_axis(*axis)
    np.testing.assert_allclose(R @ a, a, atol=1e-14)
    expected = Rotation.from_rotvec(np.deg2rad(angle) * a).as_matrix()
    np.testing.assert_allclose(R, expected, atol=1e-14)


@settings(max_examples=200, deadline=None)
@given(st.integers(-300, 300), st.integers(0, 2 ** 32 - 1))
def test_look_at_at_any_scale_sends_eye_to_the_origin(exponent, seed):
    rng = np.random.default_rng(seed)
    eye, center, up = rng.normal(size=(3, 3))
    forward = (center - eye) / np.linalg.norm(center - eye)
    if np.linalg.norm(np.cross(forward, up / np.linalg.norm(up))) < 0.1:
        return
    scale = 10.0 ** exponent
    V = glinterp.look_at(eye * scale, center * scale, up)
    assert np.isfinite(V).all()
    np.testing.assert_allclose(V[:3, :3], matrix44.create_look_at(eye, center, up).T[:3, :3], atol=1e-12)
    viewed = V @ [*(center * scale), 1.0]                     # center lands on -z, |center - eye| ahead
    distance = np.linalg.norm(center - eye) * scale
    np.testing.assert_allclose(viewed / scale, [0, 0, -distance / scale, 1 / scale], rtol=0, atol=1e-12)
