"""Quaternions from rotation matrices (Shepperd) and the hemisphere rule,
against scipy's Rotation (an independent implementation)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import glinterp
from glinterp.quaternion import continuous_quaternions, rotation_to_quaternion

unit_vectors = st.lists(st.floats(-1, 1), min_size=3, max_size=3).map(np.array).filter(
    lambda v: np.linalg.norm(v) > 1e-3).map(lambda v: v / np.linalg.norm(v))
# Angles across [0, pi], with extra weight at the ends where the trace formula breaks down.
angles = st.one_of(st.floats(0, np.pi), st.sampled_from([0.0, 1e-12, 1e-8, np.pi - 1e-8, np.pi - 1e-12, np.pi]))


def same_rotation(q, reference, atol):
    """q equals reference or -reference (both represent the rotation)."""
    sign = np.where(np.sum(q * reference, axis=-1, keepdims=True) < 0, -1.0, 1.0)
    np.testing.assert_allclose(q, sign * reference, atol=atol, rtol=0)


@settings(max_examples=300, deadline=None)
@given(axis=unit_vectors, angle=angles)
def test_matches_scipy(axis, angle):
    R = Rotation.from_rotvec(angle * axis).as_matrix()
    q = rotation_to_quaternion(R)
    same_rotation(q, Rotation.from_matrix(R).as_quat(), atol=1e-12)
    assert abs(np.linalg.norm(q) - 1.0) < 1e-15 * 4
    np.testing.assert_allclose(Rotation.from_quat(q).as_matrix(), R, atol=1e-14)


@pytest.mark.parametrize("rotvec", [
    (0, 0, 0), (np.pi, 0, 0), (0, np.pi, 0), (0, 0, np.pi),
    np.pi * np.array([1, 1, 1]) / np.sqrt(3), np.pi * np.array([1, -2, 0.5]) / np.linalg.norm([1, -2, 0.5]),
    (1e-9, -2e-9, 0), (np.pi / 2, 0, 0),
])
def test_special_angles(rotvec):
    R = Rotation.from_rotvec(rotvec).as_matrix()
    same_rotation(rotation_to_quaternion(R), Rotation.from_matrix(R).as_quat(), atol=1e-14)


def test_vectorized_over_leading_axes():
    R = Rotation.random(24, random_state=3).as_matrix().reshape(2, 3, 4, 3, 3)
    q = rotation_to_quaternion(R)
    assert q.shape == (2, 3, 4, 4)
    same_rotation(q.reshape(-1, 4), Rotation.from_matrix(R.reshape(-1, 3, 3)).as_quat(), atol=1e-12)


def test_float32_rotations_give_unit_quaternions():
    R = Rotation.random(100, random_state=4).as_matrix().astype(np.float32)
    q = rotation_to_quaternion(R)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-15)
    same_rotation(q, Rotation.from_matrix(R.astype(np.float64)).as_quat(), atol=1e-6)


@settings(max_examples=200, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(1, 40), spread=st.floats(0.01, 3.0))
def test_hemisphere_rule(seed, count, spread):
    rng = np.random.default_rng(seed)
    path = Rotation.from_rotvec(np.cumsum(rng.normal(scale=spread, size=(count, 3)), axis=0)).as_quat()
    flipped = path * rng.choice([-1.0, 1.0], size=(count, 1))
    out = continuous_quaternions(flipped)
    assert np.all(np.einsum("ij,ij->i", out[1:], out[:-1]) >= 0)
    np.testing.assert_array_equal(out[0], flipped[0])
    np.testing.assert_array_equal(np.abs(out), np.abs(flipped))       # only signs change
    # A path that already keeps to one hemisphere is left exactly as it is.
    np.testing.assert_array_equal(continuous_quaternions(out), out)


def test_hemisphere_orthogonal_neighbours_count_as_same_side():
    q = np.array([[0, 0, 0, 1.0], [1.0, 0, 0, 0], [0, -1.0, 0, 0]])
    np.testing.assert_array_equal(continuous_quaternions(q), q)


@pytest.mark.parametrize("call, value, match", [
    (rotation_to_quaternion, np.eye(4), r"R must have shape \(\.\.\., 3, 3\), got shape \(4, 4\)"),
    (rotation_to_quaternion, np.full((3, 3), np.nan), r"R must be finite"),
    (continuous_quaternions, np.ones(4), r"q must have shape \(n, 4\), got shape \(4,\)"),
    (continuous_quaternions, np.ones((2, 3)), r"q must have shape \(\.\.\., 4\)"),
])
def test_bad_input(call, value, match):
    with pytest.raises(glinterp.GlinterpError, match=match):
        call(value)
