"""The Interpolator's API: GL-style calls as OpenGL composes them, copies, caching,
and every bad input with a message that names the argument."""

import warnings

import numpy as np
import pytest

import glinterp
from glinterp import GlinterpError, Interpolator, ProjectionWarning
from _reference import random_rigid, rot_x
from conftest import may_pass_near_the_singular_set

RNG = np.random.default_rng(11)


def keyed(method="natural", count=4, **settings):
    return Interpolator(method, keys=random_rigid(RNG, count), **settings)


class TestGLStyleCalls:
    def test_calls_post_multiply_like_opengl(self):
        interp = Interpolator()
        interp.ILoadIdentity()
        interp.IglTranslated(1, 2, 3)
        interp.IglRotated(90, 0, 0, 2)      # unnormalized axis, as glRotated allows
        interp.IglTranslated(1, 0, 0)
        interp.IPushMatrix()
        # C = T(1,2,3) R_z(90) T(1,0,0): the last call acts on vertices first.
        expected = np.array([[0, -1, 0, 1], [1, 0, 0, 3], [0, 0, 1, 3], [0, 0, 0, 1.0]])
        np.testing.assert_allclose(interp.keys[0], expected, atol=1e-15)

    def test_push_appends_and_keeps_active(self):
        interp = Interpolator()
        interp.IglTranslated(1, 0, 0)
        interp.IPushMatrix()
        interp.IglTranslated(1, 0, 0)
        interp.IPushMatrix()
        np.testing.assert_array_equal(interp.keys[:, 0, 3], [1, 2])
        interp.ILoadIdentity()
        np.testing.assert_array_equal(interp.active, np.eye(4))

    def test_glu_look_at_adds_key_and_evaluates(self):
        interp = Interpolator("natural")
        interp.IgluLookAt(0, 0, 5, 0, 0, 0, 0, 1, 0)
        interp.IgluLookAt(5, 0, 0, 0, 0, 0, 0, 1, 0)
        np.testing.assert_allclose(interp.keys[1], glinterp.look_at([5, 0, 0], [0, 0, 0], [0, 1, 0]))
        np.testing.assert_allclose(interp.IgluLookAt(0.0), interp.keys[0], atol=1e-14)
        np.testing.assert_allclose(interp.IgluLookAt(1), interp.keys[1], atol=1e-14)
        assert interp.IgluLookAt(0.5).shape == (4, 4)
        np.testing.assert_array_equal(interp.active, np.eye(4))   # lookAt keys leave C alone
        assert interp.is_view_path

    def test_gl_interpolation_rows_are_column_major_samples(self):
        interp = glinterp.paper_interpolator()
        rows = interp.getGLInterpolation(11)
        samples = interp.sample(11)
        assert rows.shape == (11, 16) and rows.dtype == np.float64
        for row, sample in zip(rows, samples):
            np.testing.assert_array_equal(row, sample.T.ravel())
        rows32 = interp.getGLInterpolation(11, dtype=np.float32)
        assert rows32.dtype == np.float32
        np.testing.assert_allclose(rows32, rows, atol=1e-6)

    def test_snake_case_aliases(self):
        a, b = Interpolator(), Interpolator()
        a.ILoadIdentity(); a.IglTranslated(1, 2, 3); a.IglRotated(30, 1, 1, 0); a.IPushMatrix()
        a.IgluLookAt(1, 2, 3, 0, 0, 0, 0, 1, 0)
        b.load_identity(); b.translate(1, 2, 3); b.rotate(30, 1, 1, 0); b.push_matrix()
        b.look_at([1, 2, 3], [0, 0, 0], [0, 1, 0])
        np.testing.assert_array_equal(a.keys, b.keys)
        np.testing.assert_array_equal(a.get_gl_interpolation(5), b.getGLInterpolation(5))

    @may_pass_near_the_singular_set
    def test_call_shapes(self):
        interp = keyed()
        assert interp(0.5).shape == (4, 4)
        assert interp(np.array([0.1, 0.2])).shape == (2, 4, 4)
        assert interp(np.zeros((2, 3))).shape == (2, 3, 4, 4)
        assert interp.positions(7).shape == (7, 3)
        np.testing.assert_array_equal(interp.positions(7), interp.sample(7)[:, :3, 3])
        assert interp.sample(1).shape == (1, 4, 4)
        np.testing.assert_allclose(interp.sample(1)[0], interp.keys[0], atol=1e-12)


class TestCopiesAndCaching:
    def test_input_is_copied(self):
        M = glinterp.translation(1, 2, 3)
        interp = Interpolator()
        interp.inputdata(M)
        interp.inputdata(glinterp.translation(0, 0, 1))
        M[0, 3] = 99.0
        assert interp.keys[0, 0, 3] == 1.0
        keys = interp.keys
        keys[:] = 0
        assert interp.keys[0, 0, 3] == 1.0

    def test_constructor_keys_are_copied(self):
        keys = random_rigid(RNG, 3)
        original = keys.copy()
        interp = Interpolator(keys=keys)
        keys[:] = 0
        np.testing.assert_array_equal(interp.keys, original)

    @may_pass_near_the_singular_set
    def test_adding_a_key_after_sampling_is_not_stale(self):
        interp = keyed(count=3)
        before = interp.sample(9)
        interp.inputdata(glinterp.translation(10, 10, 10))
        after = interp.sample(9)
        assert np.abs(after - before).max() > 1.0
        np.testing.assert_allclose(after[-1][:3, 3], [10, 10, 10], atol=1e-12)

    @may_pass_near_the_singular_set
    def test_changing_a_setting_rebuilds(self):
        interp = keyed(count=5)
        natural = interp.sample(9)
        interp.method = "cardinal"
        np.testing.assert_allclose(interp.sample(2), interp.keys[[1, 3]], atol=1e-12)
        interp.method = "natural"
        np.testing.assert_array_equal(interp.sample(9), natural)
        interp.tension = 0.5  # irrelevant to natural, but must not break it
        np.testing.assert_array_equal(interp.sample(9), natural)

    def test_copy_with_changes(self):
        interp = keyed(count=5)
        other = interp.copy(method="geodesic")
        assert other.method == "geodesic" and interp.method == "natural"
        np.testing.assert_array_equal(other.keys, interp.keys)
        with pytest.raises(TypeError, match=r"copy\(\) got unknown setting\(s\) \['colour'\]"):
            interp.copy(colour="red")


class TestKeyTimes:
    def test_times_and_domain(self):
        interp = Interpolator()
        for k, time in enumerate([1.0, 1.5, 4.0]):
            interp.inputdata(glinterp.translation(k, 0, 0), time=time)
        np.testing.assert_array_equal(interp.times, [1.0, 1.5, 4.0])
        assert interp.domain == (1.0, 4.0)
        np.testing.assert_allclose(interp(1.5)[:3, 3], [1, 0, 0], atol=1e-12)

    def test_default_knots(self):
        np.testing.assert_allclose(keyed(count=5).times, [0, 0.25, 0.5, 0.75, 1])
        np.testing.assert_allclose(keyed("cardinal", count=5).times, [-0.5, 0, 0.5, 1, 1.5])

    def test_not_increasing(self):
        interp = Interpolator()
        interp.IPushMatrix(time=1.0)
        with pytest.raises(GlinterpError, match="time must be strictly increasing: key 1 has time 1.0"):
            interp.IPushMatrix(time=1.0)
        with pytest.raises(GlinterpError, match="times must be strictly increasing"):
            Interpolator(keys=random_rigid(RNG, 3), times=[0, 2, 1])

    def test_mixed(self):
        interp = Interpolator()
        interp.IPushMatrix(time=0.0)
        with pytest.raises(GlinterpError, match="give every key a time or none; key 1 has none"):
            interp.IPushMatrix()
        other = Interpolator()
        other.IPushMatrix()
        with pytest.raises(GlinterpError, match="key 1 has one but the earlier keys do not"):
            other.IPushMatrix(time=1.0)
        assert len(interp) == 1 and len(other) == 1   # the failed call added nothing

    def test_bad_time_values(self):
        with pytest.raises(GlinterpError, match="time must be finite"):
            Interpolator().IPushMatrix(time=np.nan)
        with pytest.raises(GlinterpError, match=r"times must have shape \(3,\)"):
            Interpolator(keys=random_rigid(RNG, 3), times=[0, 1])
        with pytest.raises(GlinterpError, match="times was given without keys"):
            Interpolator(times=[0, 1])


class TestBadInput:
    @pytest.mark.parametrize("call, match", [
        (lambda i: i.IglTranslated(1, np.nan, 0), r"IglTranslated\(x, y, z\): y must be finite"),
        (lambda i: i.IglTranslated(np.inf, 0, 0), "x must be finite"),
        (lambda i: i.IglRotated(np.nan, 1, 0, 0), "angle must be finite"),
        (lambda i: i.IglRotated(30, 0, 0, 0), r"rotation axis \(x, y, z\) must be non-zero"),
        (lambda i: i.IgluLookAt(1, 1, 1, 1, 1, 1, 0, 1, 0), "eye and center must differ"),
        (lambda i: i.IgluLookAt(0, 0, 0, 0, 1, 0, 0, 3, 0), "must not be parallel to the view direction"),
        (lambda i: i.IgluLookAt(0, 0, np.nan, 0, 1, 0, 0, 0, 1), "eyeZ must be finite"),
        (lambda i: i.IgluLookAt(np.nan), r"IgluLookAt\(t\): t must be finite"),
    ])
    def test_bad_values(self, call, match):
        interp = Interpolator()
        interp.IglTranslated(1, 2, 3)
        with pytest.raises(GlinterpError, match=match):
            call(interp)
        np.testing.assert_array_equal(interp.active, glinterp.translation(1, 2, 3))  # unchanged
        assert len(interp) == 0

    @pytest.mark.parametrize("call, match", [
        (lambda i: i.IglTranslated(1, 2), r"IglTranslated\(x, y, z\) takes 3 numbers, got 2"),
        (lambda i: i.IglRotated(1, 2, 3), r"IglRotated\(angle, x, y, z\) takes 4 numbers, got 3"),
        (lambda i: i.IglTranslated(1, "2", 3), r"IglTranslated\(x, y, z\): y must be a real number, got str"),
        (lambda i: i.IglRotated(True, 1, 0, 0), "angle must be a real number, got bool"),
        (lambda i: i.IgluLookAt(1, 2), "IgluLookAt takes 9 numbers .* or 1 .* got 2"),
        (lambda i: i.IgluLookAt("t"), r"IgluLookAt\(t\): t must be a real number"),
    ])
    def test_wrong_calls_are_type_errors_naming_the_signature(self, call, match):
        with pytest.raises(TypeError, match=match):
            call(Interpolator())

    @pytest.mark.parametrize("M, error, match", [
        (np.eye(3), GlinterpError, r"M must be a 4x4 matrix, got shape \(3, 3\)"),
        (np.diag([2.0, 2, 2, 1]), GlinterpError, r"not a rigid transform: max \|R\^T R - I\| = 3"),
        (np.diag([1.0, 1, -1, 1]), GlinterpError, "determinant -1 .* it must be \\+1"),
        (np.diag([0.0, 1, 1, 1]), GlinterpError, "determinant 0"),
        (np.vstack([np.eye(4)[:3], [0, 0, 1, 1]]), GlinterpError,
         r"bottom row \[0, 0, 0, 1\], got \[0.0, 0.0, 1.0, 1.0\]"),
        (np.full((4, 4), np.nan), GlinterpError, "M must be finite"),
        ("abc", TypeError, "M must hold real numbers"),       # wrong type: TypeError
    ])
    def test_inputdata_rejects(self, M, error, match):
        interp = Interpolator()
        with pytest.raises(error, match=match):
            interp.inputdata(M)
        assert len(interp) == 0

    def test_inputdata_projects_near_rigid_on_request(self):
        near = glinterp.rotation(30, 1, 2, 3)
        near[:3, :3] += RNG.normal(size=(3, 3)) * 1e-3
        interp = Interpolator()
        with pytest.raises(GlinterpError, match="pass project=True"):
            interp.inputdata(near)
        interp.inputdata(near, project=True)
        np.testing.assert_allclose(interp.keys[0], glinterp.project_se3(near), atol=1e-15)
        np.testing.assert_allclose(interp.keys[0], glinterp.rotation(30, 1, 2, 3), atol=3e-3)
        with pytest.raises(GlinterpError, match="determinant"):
            interp.inputdata(np.diag([1.0, 1, -1, 1]), project=True)

    def test_float32_round_trip_is_accepted(self):
        M = glinterp.rotation(33, 1, 2, 3) @ glinterp.translation(1, 2, 3)
        Interpolator().inputdata(M.astype(np.float32))

    # One key is a constant curve for every method (tests/test_single_key.py), so only
    # cardinal, which needs 4, can have too few keys once it has one.
    @pytest.mark.parametrize("method, needed, count", [("cardinal", 4, 3), ("cardinal", 4, 2)])
    def test_too_few_keys(self, method, needed, count):
        interp = keyed(method, count=count)
        with pytest.raises(GlinterpError, match=f"method '{method}' needs at least {needed} keys.*got {count}"):
            interp.sample(3)
        for _ in range(needed - count):
            interp.inputdata(glinterp.translation(9, 9, 9))
        assert interp.sample(3).shape == (3, 4, 4)

    def test_a_method_name_from_a_numpy_array_reads_as_the_plain_name(self):
        interp = keyed(np.array(["cardinal"])[0], count=2)
        assert type(interp.method) is str
        with pytest.raises(GlinterpError, match=r"^method 'cardinal' needs at least 4 keys"):
            interp.sample(3)

    def test_no_keys(self):
        with pytest.raises(GlinterpError, match="needs at least 2 keys.*got 0.*IPushMatrix"):
            Interpolator().sample(5)

    @pytest.mark.parametrize("n, error, match", [
        (0, GlinterpError, "n must be at least 1, got 0"), (-3, GlinterpError, "n must be at least 1"),
        (2.5, TypeError, "n must be an integer, got float"), (True, TypeError, "got bool"),
        ("10", TypeError, "got str")])
    def test_bad_sample_counts(self, n, error, match):
        with pytest.raises(error, match=match):
            keyed().sample(n)
        with pytest.raises(error, match=match):
            keyed().getGLInterpolation(n)

    @may_pass_near_the_singular_set
    def test_numpy_integer_counts_work(self):
        assert keyed().sample(np.int64(4)).shape == (4, 4, 4)

    def test_t_outside_range(self):
        interp = keyed()
        with pytest.raises(GlinterpError, match=r"t must lie in the curve's range \[0, 1\], got 1.5"):
            interp(1.5)
        with pytest.raises(GlinterpError, match="got -0.1"):
            interp(np.array([0.5, -0.1]))
        with pytest.raises(GlinterpError, match="t must be finite"):
            interp(np.nan)
        np.testing.assert_allclose(interp(1 + 1e-14), interp(1.0))   # rounding slack only

    @may_pass_near_the_singular_set
    def test_t_within_rounding_of_the_range_is_clamped_and_the_callers_array_kept(self):
        interp = keyed()
        for order in (0, 1):
            t = np.array([0.25, 1.0 + 1e-14, -1e-14, 0.5])
            given = t.copy()
            values = interp(t, order=order)
            assert np.array_equal(t, given)
            assert np.array_equal(values[1:3], interp(np.array([1.0, 0.0]), order=order))
            inside = np.array([0.25, 0.5, 1.0])
            assert np.array_equal(interp(inside, order=order)[[0, 1]], values[[0, 3]])

    @pytest.mark.parametrize("settings, match", [
        (dict(method="spline"), "method must be one of 'natural', 'cardinal', 'bezier', 'geodesic', 'min_acceleration', got 'spline'"),
        (dict(W=-np.eye(3)), "W must be positive definite"),
        (dict(W=[[1, 2, 0], [0, 1, 0], [0, 0, 1]]), "W must be symmetric"),
        (dict(tension=np.nan), "tension must be finite"),
    ])
    def test_bad_settings(self, settings, match):
        with pytest.raises(GlinterpError, match=match):
            Interpolator(**settings)

    @pytest.mark.parametrize("settings, match", [
        (dict(interpolate_inverse="yes"), "interpolate_inverse must be True or False"),
        (dict(interpolate_inverse=1), "interpolate_inverse must be True or False, got int 1"),
        (dict(tension="x"), "tension must be a real number, got str"),
        (dict(method=5), "method must be a string"),
        (dict(W="abc"), "W must hold real numbers"),
    ])
    def test_settings_of_the_wrong_type_are_type_errors(self, settings, match):
        with pytest.raises(TypeError, match=match):
            Interpolator(**settings)

    def test_errors_are_value_errors(self):
        assert issubclass(GlinterpError, ValueError)


class TestDegenerateProjection:
    def test_half_turn_keys_warn_once_and_stay_rigid(self):
        interp = Interpolator("natural")
        interp.IPushMatrix()
        interp.IglRotated(180, 1, 0, 0)
        interp.IPushMatrix()
        with pytest.warns(ProjectionWarning) as record:
            samples = interp.sample(3)       # the middle sample is diag(1, 0, 0): rank 1
        assert len(record) == 1
        assert np.isfinite(samples).all()
        R = samples[1, :3, :3]
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-14)
        assert np.linalg.det(R) == pytest.approx(1.0)

    def test_paper_example_does_not_warn(self):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            for method in glinterp.METHODS:
                glinterp.paper_interpolator(method).sample(1001)


def test_constructor_names_the_bad_key_in_a_stack():
    keys = random_rigid(RNG, 5)
    keys[3, :3, :3] *= 1.1
    with pytest.raises(GlinterpError, match=r"keys\[3\] is not a rigid transform: max \|R\^T R - I\| = 0.21"):
        Interpolator(keys=keys)
    keys[3] = np.diag([1.0, 1, -1, 1])
    with pytest.raises(GlinterpError, match=r"keys\[3\] is not a rigid transform: .*determinant -1"):
        Interpolator(keys=keys)
    keys[1, 3, 0] = 0.5
    with pytest.raises(GlinterpError, match=r"keys\[1\] must have bottom row"):
        Interpolator(keys=keys)
