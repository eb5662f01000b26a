"""Lie maps against scipy.linalg.expm/logm and scipy's Rotation, at tiny angles and near pi;
huge angles against an exact reduction modulo 2 pi in decimal arithmetic; the input
checks (check=True) and their check=False bypass; hypothesis group identities."""

from decimal import Decimal, localcontext

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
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


    def test_inverse_and_between_of_rotations_against_numpy(self):
        a, b = Rotation.random(2, random_state=3).as_matrix()
        np.testing.assert_allclose(glinterp.between(a, b), np.linalg.inv(a) @ b, atol=1e-14)
        np.testing.assert_allclose(glinterp.compose(a, b), a @ b, atol=0)

    def test_compose_broadcasts_leading_axes(self):
        a = glinterp.se3_exp(RNG.normal(size=(3, 1, 6)))
        b = glinterp.se3_exp(RNG.normal(size=(4, 6)))
        out = glinterp.compose(a, b)
        assert out.shape == (3, 4, 4, 4)
        np.testing.assert_allclose(out[2, 3], a[2, 0] @ b[3], atol=0)


# ----------------------------------------------------------------------
# Huge angles. The reference reduces |w| modulo 2 pi exactly, in 700-digit decimal
# arithmetic with pi from Machin's formula, independent of numpy's sin/cos.

def decimal_pi(digits):
    """pi = 16 atan(1/5) - 4 atan(1/239), each arctangent by its Taylor series."""
    def atan_inverse(n):
        total, power, k, sign = Decimal(0), Decimal(1) / n, 1, 1
        tolerance = Decimal(10) ** -(digits + 5)
        while power > tolerance:
            total += sign * power / k
            power /= n * n
            k += 2
            sign = -sign
        return total
    with localcontext() as ctx:
        ctx.prec = digits + 10
        return 16 * atan_inverse(5) - 4 * atan_inverse(239)


PI_700 = decimal_pi(700)


def exact_angle_mod_two_pi(angle):
    """The float ``angle`` (any size) reduced to [0, 2 pi), correctly rounded."""
    with localcontext() as ctx:
        ctx.prec = 700
        return float(Decimal(float(angle)) % (2 * PI_700))


def axis_rotation(axis_index, angle):
    """Rotation by the float ``angle`` about a coordinate axis, via the exact reduction."""
    axis = np.eye(3)[axis_index]
    return Rotation.from_rotvec(exact_angle_mod_two_pi(angle) * axis).as_matrix()


HUGE = [1e6, 1e16, 1e49, 9.99e49, 1e50, 1.0000001e50, 1e100, 1e200, 1e300, 1.7976931348623157e308]


class TestHugeAngles:
    def test_the_reference_reduction(self):
        # 1e22 = 2^22 * 5^22 is exact; 1e22 mod 2 pi from Python's own correctly reduced sin.
        assert np.sin(exact_angle_mod_two_pi(1e22)) == pytest.approx(np.sin(1e22), abs=1e-15)
        assert exact_angle_mod_two_pi(7.0) == pytest.approx(7.0 - 2 * np.pi, abs=1e-15)

    @pytest.mark.parametrize("angle", HUGE)
    @pytest.mark.parametrize("axis_index", [0, 1, 2])
    @pytest.mark.parametrize("sign", [1.0, -1.0])
    def test_so3_exp_about_an_axis_matches_the_exact_reduction(self, angle, axis_index, sign):
        w = np.zeros(3)
        w[axis_index] = sign * angle
        expected = axis_rotation(axis_index, sign * angle)
        np.testing.assert_allclose(glinterp.so3_exp(w), expected, rtol=0, atol=1e-14)
        xi = np.concatenate([w, [0.0, 0.0, 0.0]])
        np.testing.assert_allclose(glinterp.se3_exp(xi)[:3, :3], expected, rtol=0, atol=1e-14)

    @pytest.mark.parametrize("scale", HUGE)
    def test_any_direction_gives_a_rotation_about_that_axis(self, scale):
        # With more than one non-zero entry |w| is rounded by more than 2 pi beyond ~1e16,
        # so only the axis is defined: R must be a rotation that keeps the axis.
        for direction in [(1, 1, 0), (1, 1, 1), (-3, 2, 1), (1, 1e-300, 0)]:
            w = np.array(direction, dtype=float) / np.max(np.abs(direction)) * scale
            R = glinterp.so3_exp(w)
            assert np.isfinite(R).all()
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=4e-15)
            assert np.linalg.det(R) == pytest.approx(1.0, abs=4e-15)
            axis = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
            np.testing.assert_allclose(R @ axis, axis, atol=1e-15)

    @pytest.mark.parametrize("angle", HUGE[2:])
    def test_se3_exp_translation_tends_to_the_axis_projection(self, angle):
        # J(w) v = v + ((1 - cos t) / t) a x v + (1 - sin t / t) a x (a x v) -> (a.v) a:
        # the screw's advance, with an error of order |v| / t, plus float64 rounding of |v|.
        axis = np.array([1.0, 0.0, 0.0])
        v = np.array([1.0, 2.0, 3.0])
        T = glinterp.se3_exp(np.concatenate([angle * axis, v]))
        np.testing.assert_allclose(T[:3, 3], (axis @ v) * axis, rtol=0,
                                   atol=10 / angle + 1e-15 * np.linalg.norm(v))
        np.testing.assert_array_equal(T[3], [0, 0, 0, 1])

    @pytest.mark.parametrize("angle", [10.0, 1e3, 1e5])
    def test_se3_exp_at_large_ordinary_angles_matches_expm(self, angle):
        # expm of the reduced rotation part with the *same* screw translation, written
        # from the closed form J v (Murray, Li & Sastry eq. 2.36) with the exact reduction.
        axis = np.array([0.0, 0.0, 1.0])
        v = np.array([0.5, -1.0, 2.0])
        T = glinterp.se3_exp(np.concatenate([angle * axis, v]))
        reduced = exact_angle_mod_two_pi(angle)
        K = skew(axis)
        J = np.eye(3) + (1 - np.cos(reduced)) / angle * K + (1 - np.sin(reduced) / angle) * K @ K
        np.testing.assert_allclose(T[:3, 3], J @ v, rtol=0, atol=1e-12)
        np.testing.assert_allclose(T[:3, :3], expm(skew(reduced * axis)), rtol=0, atol=1e-12)

    def test_huge_and_ordinary_rows_in_one_stack(self):
        w = np.array([[0.3, 0.2, 0.1], [1e300, 0, 0], [0, 0, 0], [0, -1e200, 0]])
        R = glinterp.so3_exp(w)
        np.testing.assert_allclose(R[0], expm(skew(w[0])), atol=1e-15)
        np.testing.assert_allclose(R[1], axis_rotation(0, 1e300), atol=1e-14)
        np.testing.assert_array_equal(R[2], np.eye(3))
        np.testing.assert_allclose(R[3], axis_rotation(1, -1e200), atol=1e-14)

    def test_log_of_a_huge_exp_is_the_reduced_vector(self):
        R = glinterp.so3_exp([0.0, 0.0, 1e300])
        w = glinterp.so3_log(R)
        reduced = exact_angle_mod_two_pi(1e300)
        reduced = reduced - 2 * np.pi if reduced > np.pi else reduced
        np.testing.assert_allclose(w, [0.0, 0.0, reduced], atol=1e-13)


# ----------------------------------------------------------------------
# Checks: bad values are GlinterpErrors naming the argument; check=False skips them.

SHEAR = np.array([[1.0, 1.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
NOT_ROTATIONS = [
    (2 * np.eye(3), r"max \|R\^T R - I\| = 3 exceeds 1e-06"),
    (SHEAR, r"max \|R\^T R - I\| = 1 exceeds"),
    (np.zeros((3, 3)), r"max \|R\^T R - I\| = 1 exceeds"),
    (np.diag([1.0, 1.0, 0.0]), r"max \|R\^T R - I\| = 1 exceeds"),
    (-np.eye(3), r"det R = -1, it must be \+1"),
    (np.diag([1.0, 1.0, -1.0]), r"det R = -1, it must be \+1"),
]


def rigid(R, t=(0.0, 0.0, 0.0)):
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, t
    return T


class TestChecks:
    @pytest.mark.parametrize("R, match", NOT_ROTATIONS)
    def test_so3_log_rejects_non_rotations(self, R, match):
        with pytest.raises(GlinterpError, match="R is not a rotation: " + match):
            glinterp.so3_log(R)

    @pytest.mark.parametrize("R, match", NOT_ROTATIONS)
    def test_se3_log_rejects_non_rigid(self, R, match):
        with pytest.raises(GlinterpError, match="T is not a rigid transform: " + match):
            glinterp.se3_log(rigid(R, (1, 2, 3)))

    @pytest.mark.parametrize("R, match", NOT_ROTATIONS)
    def test_inverse_rejects_non_members(self, R, match):
        with pytest.raises(GlinterpError, match="T is not a rotation: " + match):
            glinterp.inverse(R)
        with pytest.raises(GlinterpError, match="T is not a rigid transform: " + match):
            glinterp.inverse(rigid(R))

    def test_inverse_of_a_scaled_rotation_is_refused(self):
        R = Rotation.from_rotvec([0.3, -0.2, 1.0]).as_matrix()
        with pytest.raises(GlinterpError, match=r"T is not a rotation: max \|R\^T R - I\| = 3"):
            glinterp.inverse(2 * R)

    def test_bottom_row_must_be_0001(self):
        T = np.eye(4)
        T[3] = [0, 0, 1, 1]
        for call in (glinterp.se3_log, glinterp.inverse):
            with pytest.raises(GlinterpError, match=r"T is not a rigid transform: its bottom row must be "
                                                    r"\[0, 0, 0, 1\].*got \[0.0, 0.0, 1.0, 1.0\]"):
                call(T)

    def test_the_bad_matrix_of_a_stack_is_located(self):
        stack = np.stack([np.eye(3)] * 4).reshape(2, 2, 3, 3)
        stack[1, 0] = SHEAR
        with pytest.raises(GlinterpError, match=r"R is not a rotation at index \(1, 0\)"):
            glinterp.so3_log(stack)

    def test_tolerance_is_as_documented(self):
        R = Rotation.from_rotvec([0.4, 0.5, -0.6]).as_matrix()
        glinterp.so3_log(R + 4e-7 * np.eye(3))                       # |R^T R - I| ~ 8e-7
        with pytest.raises(GlinterpError, match="exceeds 1e-06"):
            glinterp.so3_log(R + 1e-6 * np.eye(3))                   # ~ 2e-6
        assert glinterp.RIGID_TOL == 1e-6 if hasattr(glinterp, "RIGID_TOL") else glinterp.lie.RIGID_TOL

    def test_float32_rotations_pass(self):
        R = Rotation.random(50, random_state=5).as_matrix().astype(np.float32)
        np.testing.assert_allclose(glinterp.so3_exp(glinterp.so3_log(R)), R, atol=1e-6)

    def test_vee_rejects_non_skew(self):
        with pytest.raises(GlinterpError, match=r"Omega is not skew-symmetric: max \|A \+ A\^T\| = 2 "
                                                r"exceeds 1e-06 times its largest entry 1"):
            glinterp.vee(np.eye(3))
        twist = glinterp.hat([1.0, 2, 3, 4, 5, 6])
        twist[3, 3] = 1.0
        with pytest.raises(GlinterpError, match=r"Omega is not a twist matrix: its bottom row must be zero"):
            glinterp.vee(twist)

    def test_vee_accepts_rounding_level_asymmetry_and_zero(self):
        Omega = glinterp.hat([1.0, -2.0, 3.0])
        Omega[0, 1] += 1e-9
        np.testing.assert_allclose(glinterp.vee(Omega), [1.0, -2.0, 3.0], atol=1e-9)
        np.testing.assert_array_equal(glinterp.vee(np.zeros((3, 3))), [0, 0, 0])

    @pytest.mark.parametrize("call", [glinterp.compose, glinterp.between])
    def test_compose_and_between_check_shapes(self, call):
        with pytest.raises(GlinterpError, match=r"a and b must both be rotations \(\.\.\., 3, 3\) or both "
                                                r"rigid transforms \(\.\.\., 4, 4\), got shapes \(4, 4\) and "
                                                r"\(3, 3\)"):
            call(np.eye(4), np.eye(3))
        with pytest.raises(GlinterpError, match="a and b must have leading axes that broadcast"):
            call(np.stack([np.eye(4)] * 2), np.stack([np.eye(4)] * 3))
        with pytest.raises(GlinterpError, match=r"got shapes \(2, 2\) and \(2, 2\)"):
            call(np.eye(2), np.eye(2))

    @pytest.mark.parametrize("call", [glinterp.compose, glinterp.between])
    def test_compose_and_between_check_membership(self, call):
        with pytest.raises(GlinterpError, match="a is not a rigid transform"):
            call(rigid(SHEAR), np.eye(4))
        with pytest.raises(GlinterpError, match="b is not a rotation: det R = -1"):
            call(np.eye(3), -np.eye(3))

    def test_results_that_overflow_are_errors(self):
        far = rigid(np.eye(3), (1e308, 0, 0))
        with pytest.raises(GlinterpError, match=r"compose\(a, b\) overflows float64: a and b too large"):
            glinterp.compose(far, far)
        with pytest.raises(GlinterpError, match=r"between\(a, b\) overflows float64"):
            glinterp.between(rigid(np.eye(3), (-1e308, 0, 0)), far)
        turned = rigid(Rotation.from_rotvec([0, 0, np.pi / 4]).as_matrix(), (1.5e308, 1.5e308, 0))
        with pytest.raises(GlinterpError, match=r"inverse\(T\): the translation -R\^T t overflows"):
            glinterp.inverse(turned)
        with pytest.raises(GlinterpError, match=r"se3_exp\(xi\): the translation J\(omega\) v overflows"):
            glinterp.se3_exp([0, 0, 1.0, 1.7e308, 1.7e308, 0])
        near_pi = rigid(Rotation.from_rotvec([0, 0, 3.0]).as_matrix(), (1.7e308, 1.7e308, 0))
        with pytest.raises(GlinterpError, match=r"se3_log\(T\): the twist overflows"):
            glinterp.se3_log(near_pi)

    def test_check_false_skips_the_value_checks(self):
        # The documented bypass: no membership test, garbage in, garbage out, no error.
        assert glinterp.so3_log(2 * np.eye(3), check=False).shape == (3,)
        np.testing.assert_array_equal(glinterp.vee(np.eye(3), check=False), [0, 0, 0])
        np.testing.assert_array_equal(glinterp.inverse(2 * np.eye(3), check=False), 2 * np.eye(3))
        assert glinterp.compose(rigid(SHEAR), np.eye(4), check=False)[0, 1] == 1.0
        # ... but shapes and types are still checked.
        with pytest.raises(GlinterpError, match="a and b must both be"):
            glinterp.compose(np.eye(4), np.eye(3), check=False)
        with pytest.raises(TypeError, match="R must hold real numbers"):
            glinterp.so3_log("abc", check=False)

    def test_check_false_gives_the_same_result_on_valid_input(self):
        T = glinterp.se3_exp(RNG.normal(size=(6, 6)))
        R = T[:, :3, :3]
        np.testing.assert_array_equal(glinterp.inverse(T, check=False), glinterp.inverse(T))
        np.testing.assert_array_equal(glinterp.so3_log(R, check=False), glinterp.so3_log(R))
        np.testing.assert_array_equal(glinterp.se3_log(T, check=False), glinterp.se3_log(T))
        np.testing.assert_array_equal(glinterp.between(T[:3], T[3:], check=False),
                                      glinterp.between(T[:3], T[3:]))

    @pytest.mark.parametrize("flag", [1, 0, "no", None, np.float64(1.0)])
    def test_check_must_be_a_bool(self, flag):
        with pytest.raises(TypeError, match="check must be True or False"):
            glinterp.so3_exp([0.1, 0.2, 0.3], check=flag)
        assert glinterp.so3_exp([0.1, 0.2, 0.3], check=np.bool_(True)).shape == (3, 3)

    def test_check_is_keyword_only(self):
        with pytest.raises(TypeError):
            glinterp.inverse(np.eye(4), False)

    @pytest.mark.parametrize("call, arg", [(glinterp.so3_log, "R"), (glinterp.se3_exp, "xi"),
                                           (glinterp.hat, "w"), (glinterp.vee, "Omega")])
    def test_non_finite_input_is_named(self, call, arg):
        shape = {"R": (3, 3), "xi": (6,), "w": (3,), "Omega": (3, 3)}[arg]
        bad = np.zeros(shape)
        bad.flat[1] = np.nan
        with pytest.raises(GlinterpError, match=f"{arg} must be finite"):
            call(bad)


# ----------------------------------------------------------------------
# Hypothesis: round trips and group identities.

finite = st.floats(allow_nan=False, allow_infinity=False)
moderate = st.floats(-5.0, 5.0)
any_rotvec = st.lists(finite, min_size=3, max_size=3).map(np.array)
rotvec_below_pi = st.lists(moderate, min_size=3, max_size=3).map(np.array).filter(
    lambda w: np.linalg.norm(w) < np.pi - 1e-3)
twist_strategy = st.lists(moderate, min_size=6, max_size=6).map(np.array)


@settings(max_examples=300, deadline=None)
@given(any_rotvec)
def test_so3_exp_of_any_finite_vector_is_a_rotation_about_it(w):
    R = glinterp.so3_exp(w)
    assert np.isfinite(R).all()
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0, abs=1e-14)
    scale = np.abs(w).max()
    if scale > 0:
        axis = (w / scale) / np.linalg.norm(w / scale)
        np.testing.assert_allclose(R @ axis, axis, atol=1e-14)
    np.testing.assert_allclose(glinterp.so3_exp(glinterp.so3_log(R)), R, atol=1e-13)


@settings(max_examples=200, deadline=None)
@given(rotvec_below_pi)
def test_so3_log_inverts_exp_below_pi(w):
    np.testing.assert_allclose(glinterp.so3_log(glinterp.so3_exp(w)), w, atol=1e-9)
    np.testing.assert_allclose(glinterp.so3_exp(w), Rotation.from_rotvec(w).as_matrix(), atol=1e-14)


@settings(max_examples=200, deadline=None)
@given(twist_strategy)
def test_se3_round_trip(xi):
    T = glinterp.se3_exp(xi)
    np.testing.assert_allclose(T, expm(glinterp.hat(xi)), atol=1e-11)
    np.testing.assert_allclose(glinterp.se3_exp(glinterp.se3_log(T)), T, atol=1e-10)
    if np.linalg.norm(xi[:3]) < np.pi - 1e-3:
        np.testing.assert_allclose(glinterp.se3_log(T), xi, atol=1e-8)


@settings(max_examples=200, deadline=None)
@given(twist_strategy, twist_strategy, twist_strategy)
def test_group_identities(x, y, z):
    a, b, c = glinterp.se3_exp(np.stack([x, y, z]))
    I = np.eye(4)
    np.testing.assert_allclose(glinterp.compose(a, glinterp.inverse(a)), I, atol=1e-13)
    np.testing.assert_allclose(glinterp.compose(glinterp.inverse(a), a), I, atol=1e-13)
    np.testing.assert_allclose(glinterp.inverse(glinterp.inverse(a)), a, atol=0)
    np.testing.assert_allclose(glinterp.inverse(glinterp.compose(a, b)),
                               glinterp.compose(glinterp.inverse(b), glinterp.inverse(a)), atol=1e-12)
    np.testing.assert_allclose(glinterp.compose(glinterp.compose(a, b), c),
                               glinterp.compose(a, glinterp.compose(b, c)), atol=1e-12)
    np.testing.assert_allclose(glinterp.compose(a, glinterp.between(a, b)), b, atol=1e-12)
    np.testing.assert_allclose(glinterp.between(a, b), np.linalg.inv(a) @ b, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(st.lists(finite, min_size=6, max_size=6).map(np.array))
def test_vee_inverts_hat_for_any_finite_vector(xi):
    np.testing.assert_array_equal(glinterp.vee(glinterp.hat(xi)), xi)
    np.testing.assert_array_equal(glinterp.vee(glinterp.hat(xi[:3])), xi[:3])
