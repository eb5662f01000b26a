"""OpenGL/GLU matrix builders against scipy's Rotation, pyrr, and GLU's defining properties.
(The comparison with a real OpenGL's matrix stack is in test_real_opengl.py.)"""

import numpy as np
import pytest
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
