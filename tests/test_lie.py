"""Lie maps against scipy.linalg.expm/logm and scipy's Rotation, at tiny angles and near pi."""

import numpy as np
import pytest
from scipy.linalg import expm, logm
from scipy.spatial.transform import Rotation

import glinterp
from glinterp import GlinterpError

RNG = np.random.default_rng(20090609)
TINY = [0.0, 1e-15, 1e-10, 1e-7, 1e-4, 9.99e-3, 1e-2, 1.001e-2, 0.1]
NEAR_PI = [np.pi - 1e-2, np.pi - 1e-5, np.pi - 1e-8, np.pi - 1e-12, np.pi]


def unit(v):
    v = np.asarray(v, dtype=float)
    return v / np.linalg.norm(v)


def axes(count):
    return [unit(a) for a in RNG.normal(size=(count, 3))]


def skew(w):
    """The paper's section 5.3 matrix, written out."""
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]], dtype=float)


class TestHatVee:
    def test_hat_is_the_cross_product(self):
        w, x = RNG.normal(size=(2, 3))
        np.testing.assert_allclose(glinterp.hat(w) @ x, np.cross(w, x), atol=1e-15)

    def test_hat_matches_paper_basis(self):
        # L1^0 = [[0,0,0],[0,0,-1],[0,1,0]] etc. (paper 5.3)
        np.testing.assert_array_equal(glinterp.hat([1, 0, 0]), [[0, 0, 0], [0, 0, -1], [0, 1, 0]])
        np.testing.assert_array_equal(glinterp.hat([0, 1, 0]), [[0, 0, 1], [0, 0, 0], [-1, 0, 0]])
        np.testing.assert_array_equal(glinterp.hat([0, 0, 1]), [[0, -1, 0], [1, 0, 0], [0, 0, 0]])

    def test_twist_hat_puts_rotation_first(self):
        xi = [1, 2, 3, 4, 5, 6]
        T = glinterp.hat(xi)
        np.testing.assert_array_equal(T[:3, :3], skew([1, 2, 3]))
        np.testing.assert_array_equal(T[:3, 3], [4, 5, 6])
        np.testing.assert_array_equal(T[3], [0, 0, 0, 0])

    def test_vee_inverts_hat_vectorized(self):
        w = RNG.normal(size=(2, 5, 3))
        xi = RNG.normal(size=(4, 6))
        assert glinterp.hat(w).shape == (2, 5, 3, 3)
        np.testing.assert_array_equal(glinterp.vee(glinterp.hat(w)), w)
        np.testing.assert_array_equal(glinterp.vee(glinterp.hat(xi)), xi)

    def test_bad_shapes_name_the_argument(self):
        with pytest.raises(GlinterpError, match=r"w must have shape \(\.\.\., 3\) or \(\.\.\., 6\)"):
            glinterp.hat([1, 2])
        with pytest.raises(GlinterpError, match="Omega must have shape"):
            glinterp.vee(np.eye(2))
        with pytest.raises(GlinterpError, match="w must be finite"):
            glinterp.hat([np.nan, 0, 0])


class TestSO3:
    @pytest.mark.parametrize("angle", TINY + [0.5, 1.0, 2.0, 3.0] + NEAR_PI)
    def test_exp_matches_expm_and_scipy_rotation(self, angle):
        for axis in axes(5):
            w = angle * axis
            R = glinterp.so3_exp(w)
            np.testing.assert_allclose(R, expm(skew(w)), rtol=0, atol=1e-13)
            np.testing.assert_allclose(R, Rotation.from_rotvec(w).as_matrix(), rtol=0, atol=1e-13)

    def test_exp_vectorized_over_leading_axes(self):
        w = RNG.normal(size=(3, 4, 3))
        R = glinterp.so3_exp(w)
        assert R.shape == (3, 4, 3, 3)
        np.testing.assert_allclose(R[2, 1], expm(skew(w[2, 1])), atol=1e-13)

    @pytest.mark.parametrize("angle", TINY + [0.5, 1.0, 2.0, 2.09, 2.1, 3.0])
    def test_log_matches_scipy_rotvec(self, angle):
        for axis in axes(5):
            R = Rotation.from_rotvec(angle * axis).as_matrix()
            expected = Rotation.from_matrix(R).as_rotvec()
            np.testing.assert_allclose(glinterp.so3_log(R), expected, rtol=0, atol=1e-12)

    @pytest.mark.parametrize("angle", [0.3, 1.0, 2.5])
    def test_log_matches_logm(self, angle):
        for axis in axes(3):
            R = expm(skew(angle * axis))
            np.testing.assert_allclose(glinterp.hat(glinterp.so3_log(R)), logm(R).real, atol=1e-12)

    @pytest.mark.parametrize("angle", NEAR_PI)
    def test_log_near_pi_recovers_axis_and_angle(self, angle):
        for axis in axes(5):
            R = expm(skew(angle * axis))
            w = glinterp.so3_log(R)
            assert np.linalg.norm(w) == pytest.approx(angle, abs=1e-12)
            if angle < np.pi:
                np.testing.assert_allclose(w, angle * axis, atol=1e-9)
            else:  # at exactly pi both +axis and -axis are logs
                assert min(np.abs(w - angle * axis).max(), np.abs(w + angle * axis).max()) < 1e-9
            np.testing.assert_allclose(glinterp.so3_exp(w), R, atol=1e-13)

    def test_log_of_half_turns_about_coordinate_axes(self):
        for axis in np.eye(3):
            R = 2 * np.outer(axis, axis) - np.eye(3)  # rotation by pi, exactly
            w = glinterp.so3_log(R)
            np.testing.assert_allclose(np.abs(w), np.pi * axis, atol=1e-15)

    def test_log_vectorized_mixed_branches(self):
        angles = np.array([0.0, 1e-9, 1.0, 2.5, np.pi - 1e-6])
        w = angles[:, None] * np.array(axes(5))
        R = Rotation.from_rotvec(w).as_matrix()
        np.testing.assert_allclose(glinterp.so3_log(R.reshape(5, 3, 3)), w, atol=1e-9)


def twist(angle, axis, v):
    return np.concatenate([angle * np.asarray(axis), v])


class TestSE3:
    @pytest.mark.parametrize("angle", TINY + [0.5, 1.0, 2.0, 3.0] + NEAR_PI)
    def test_exp_matches_expm(self, angle):
        for axis in axes(4):
            xi = twist(angle, axis, RNG.normal(size=3) * 3)
            np.testing.assert_allclose(glinterp.se3_exp(xi), expm(glinterp.hat(xi)), rtol=0, atol=1e-12)

    def test_paper_section_6_2_formula_is_wrong(self):
        # ERRATA: the paper's translation  |w| d + (1 - cos)V d + (|w| - sin)V^2 d  is not expm's.
        # (At |w| = 1 the two agree by accident, so test at 2 radians.)
        xi = twist(2.0, unit([1, 2, 3]), [1.0, -2.0, 0.5])
        theta, d = 2.0, xi[3:]
        V = skew(xi[:3]) / theta
        paper = theta * d + (1 - np.cos(theta)) * V @ d + (theta - np.sin(theta)) * V @ V @ d
        correct = expm(glinterp.hat(xi))[:3, 3]
        assert np.abs(paper - correct).max() > 0.1
        np.testing.assert_allclose(glinterp.se3_exp(xi)[:3, 3], correct, atol=1e-13)

    @pytest.mark.parametrize("angle", [0.3, 1.0, 2.5])
    def test_log_matches_logm(self, angle):
        for axis in axes(3):
            T = expm(glinterp.hat(twist(angle, axis, RNG.normal(size=3))))
            np.testing.assert_allclose(glinterp.hat(glinterp.se3_log(T)), logm(T).real, atol=1e-11)

    @pytest.mark.parametrize("angle", TINY + NEAR_PI[:-1])
    def test_log_inverts_exp_at_tiny_angles_and_near_pi(self, angle):
        for axis in axes(4):
            xi = twist(angle, axis, RNG.normal(size=3) * 2)
            T = expm(glinterp.hat(xi))
            np.testing.assert_allclose(glinterp.se3_log(T), xi, rtol=0, atol=1e-8 if angle > 3 else 1e-12)
            np.testing.assert_allclose(glinterp.se3_exp(glinterp.se3_log(T)), T, atol=1e-12)

    def test_vectorized(self):
        xi = RNG.normal(size=(2, 3, 6))
        T = glinterp.se3_exp(xi)
        assert T.shape == (2, 3, 4, 4)
        np.testing.assert_allclose(T[1, 2], expm(glinterp.hat(xi[1, 2])), atol=1e-12)
        np.testing.assert_allclose(glinterp.se3_log(T), xi, atol=1e-10)


class TestGroupOperations:
    def test_inverse_compose_between_against_numpy(self):
        a, b = glinterp.se3_exp(RNG.normal(size=(2, 6)))
        np.testing.assert_allclose(glinterp.inverse(a), np.linalg.inv(a), atol=1e-13)
        np.testing.assert_allclose(glinterp.compose(a, b), a @ b, atol=0)
        np.testing.assert_allclose(glinterp.between(a, b), np.linalg.inv(a) @ b, atol=1e-13)
        np.testing.assert_allclose(a @ glinterp.between(a, b), b, atol=1e-13)

    def test_inverse_of_rotations_and_stacks(self):
        R = Rotation.random(4, random_state=1).as_matrix()
        np.testing.assert_allclose(glinterp.inverse(R), np.linalg.inv(R), atol=1e-14)
        T = glinterp.se3_exp(RNG.normal(size=(5, 6)))
        np.testing.assert_allclose(glinterp.inverse(T), np.linalg.inv(T), atol=1e-13)

    def test_inverse_rejects_non_square(self):
        with pytest.raises(GlinterpError, match="T must have shape"):
            glinterp.inverse(np.zeros((3, 4)))
