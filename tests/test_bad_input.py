"""Bad input at every public entry point of the Interpolator, the drop-in GL
functions, the projections and the paper helpers: a TypeError for a value of
the wrong type, a GlinterpError naming the argument for a bad value, and
never a non-finite result. Valid extremes give correct, finite results."""

import re
import subprocess
import sys
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import glinterp
import glinterp.gl as ggl
from glinterp import GlinterpError, Interpolator, ProjectionWarning
from _reference import random_rigid

RNG = np.random.default_rng(12)


def keys_of(count):
    return random_rigid(np.random.default_rng(count), count)


# --------------------------------------------------------------------------
# Extreme key times (given with times= or one at a time with time=).

EXTREME_TIMES = [
    ([0, 1e300, 2e300, 3e300], "the keys span 3e\\+300"),
    ([0, 1e-300, 2e-300, 3e-300], "only 1e-300 apart"),
    ([0, 5e-324, 1e-323, 1.5e-323], "only 4.94066e-324 apart"),
    ([-1e308, 0, 1e308, 1.5e308], "the keys span inf"),
    ([0, 1e-300, 1, 2], "keys 0 and 1 are only 1e-300 apart"),
]


@pytest.mark.parametrize("method", ["natural", "cardinal"])
@pytest.mark.parametrize("times, match", EXTREME_TIMES)
def test_extreme_times_keyword_is_a_clear_error_naming_times(method, times, match):
    with pytest.raises(GlinterpError, match="^times: .*" + match):
        Interpolator(method, keys=keys_of(4), times=times)


@pytest.mark.parametrize("method", ["natural", "cardinal"])
@pytest.mark.parametrize("times", [times for times, _ in EXTREME_TIMES])
def test_extreme_times_one_at_a_time_are_a_clear_error_naming_time(method, times):
    interp = Interpolator(method)
    with pytest.raises(GlinterpError, match="^time: (the keys span .* the span must be at most 1e\\+100|"
                                            "keys 0 and 1 are only .* apart)"):
        for key, time in zip(keys_of(4), times):
            interp.inputdata(key, time=time)
    assert len(interp) < 4                         # the offending key was not added
    assert interp.key_times.tolist() == list(map(float, times[:len(interp)]))


@pytest.mark.parametrize("n", [2**62, 10**400])
def test_sample_counts_beyond_any_array_are_a_clear_error(n):
    with pytest.raises(GlinterpError, match="n must be at most .* got"):
        glinterp.paper_interpolator().sample(n)


def test_two_keys_5e_324_apart_with_time():
    interp = Interpolator()
    interp.IPushMatrix(time=0.0)
    with pytest.raises(GlinterpError, match="time: keys 0 and 1 are only 4.94066e-324 apart"):
        interp.IPushMatrix(time=5e-324)
    assert interp.key_times.tolist() == [0.0]


@pytest.mark.parametrize("method", glinterp.METHODS)
def test_large_but_representable_times_work_and_match_unit_times(method):
    """Times scaled by 1e90 give the same poses as the default knots (independent of scale)."""
    keys = keys_of(5)
    unit = Interpolator(method, keys=keys)
    scaled = Interpolator(method, keys=keys, times=unit.times * 1e90)
    np.testing.assert_allclose(scaled.sample(9), unit.sample(9), atol=1e-9)


# --------------------------------------------------------------------------
# The active matrix never becomes non-finite.

def test_translation_that_overflows_the_active_matrix_raises_and_keeps_it():
    interp = Interpolator()
    interp.IglTranslated(1e308, 0, 0)
    before = interp.active
    with pytest.raises(GlinterpError, match=r"IglTranslated\(x, y, z\): the active matrix would overflow"):
        interp.IglTranslated(1e308, 0, 0)
    np.testing.assert_array_equal(interp.active, before)
    interp.IPushMatrix()
    assert np.isfinite(interp.keys).all()


def test_rotation_of_a_huge_active_matrix_stays_finite_and_exact():
    interp = Interpolator()
    interp.IglTranslated(1.7e308, 1.7e308, 0)
    interp.IglRotated(45, 0, 0, 1)               # C . R only mixes the (bounded) rotation block
    expected = np.eye(4)
    expected[:3, :3] = Rotation.from_euler("z", 45, degrees=True).as_matrix()
    expected[:3, 3] = [1.7e308, 1.7e308, 0]
    np.testing.assert_allclose(interp.active, expected, rtol=1e-15, atol=1e-15)


def test_failed_rotation_leaves_the_active_matrix_alone():
    interp = Interpolator()
    interp.IglTranslated(1, 2, 3)
    before = interp.active
    with pytest.raises(GlinterpError):
        interp.IglRotated(30, 0, 0, 0)
    np.testing.assert_array_equal(interp.active, before)


def test_non_finite_matrix_input_is_rejected_and_nothing_is_added():
    interp = Interpolator()
    M = np.eye(4)
    M[0, 3] = np.inf
    with pytest.raises(GlinterpError, match="M must be finite"):
        interp.inputdata(M)
    assert len(interp) == 0


# --------------------------------------------------------------------------
# Curves that would overflow float64.

def huge_keys(value=1e308):
    keys = np.stack([np.eye(4)] * 4)
    keys[:, 0, 3] = [value, -value, value, -value]
    return keys


@pytest.mark.parametrize("method", glinterp.METHODS)
@pytest.mark.parametrize("inverse", [False, True])
def test_keys_whose_curve_overflows_are_a_clear_error_naming_keys(method, inverse):
    interp = Interpolator(method, keys=huge_keys(), interpolate_inverse=inverse)
    with pytest.raises(GlinterpError, match="^keys.*the curve would overflow float64"):
        interp.sample(5)


@pytest.mark.parametrize("tension", [1e300, -1e305])
def test_tension_that_overflows_the_curve_is_a_clear_error_naming_tension(tension):
    interp = glinterp.paper_interpolator("cardinal", tension=tension)
    with pytest.raises(GlinterpError, match=re.escape(f"tension {tension!r}: the curve would overflow")
                       + ".*choose a tension of smaller magnitude"):
        interp.getGLInterpolation(5)


def test_large_tension_within_range_is_finite_and_interpolates_the_keys():
    interp = Interpolator("cardinal", tension=-1e6, keys=keys_of(5))
    samples = interp.sample(101)
    assert np.isfinite(samples).all()
    np.testing.assert_allclose(samples[[0, -1]], interp.keys[[1, 3]], atol=1e-9)


# --------------------------------------------------------------------------
# Flags are booleans; keyword-only arguments.

@pytest.mark.parametrize("call, match", [
    (lambda: Interpolator().inputdata(np.eye(4), project="yes"), "project must be True or False, got str"),
    (lambda: Interpolator().inputdata(np.eye(4), project=1), "project must be True or False, got int"),
    (lambda: Interpolator(interpolate_inverse=1), "interpolate_inverse must be True or False, got int"),
    (lambda: Interpolator(keys=keys_of(2), from_look_at=[1, 0]), r"from_look_at\[0\] must be True or False"),
    (lambda: Interpolator(keys=keys_of(2), from_look_at="ab"), "from_look_at must be a sequence of bools"),
])
def test_non_boolean_flags_are_type_errors(call, match):
    with pytest.raises(TypeError, match=match):
        call()


@pytest.mark.parametrize("call", [
    lambda: Interpolator("natural", np.eye(3)),
    lambda: Interpolator().inputdata(np.eye(4), 0.5),
    lambda: glinterp.paper_interpolator().getGLInterpolation(3, np.float32),
    lambda: ggl.inputdata(np.eye(4), 0.5),
])
def test_settings_and_flags_are_keyword_only(call):
    ggl.new_interpolator()
    with pytest.raises(TypeError, match="positional argument"):
        call()


def test_from_look_at_must_match_the_keys():
    with pytest.raises(GlinterpError, match=r"from_look_at must have one flag per key \(3\), got 2"):
        Interpolator(keys=keys_of(3), from_look_at=[True, False])
    with pytest.raises(GlinterpError, match="from_look_at was given without keys"):
        Interpolator(from_look_at=[True])


# --------------------------------------------------------------------------
# getGLInterpolation dtype.

@pytest.mark.parametrize("dtype", [np.int32, np.uint8, bool, np.complex128, object, str, np.float16])
def test_gl_interpolation_accepts_only_float32_and_float64(dtype):
    with pytest.raises(GlinterpError, match="dtype must be numpy.float32 or numpy.float64"):
        glinterp.paper_interpolator().getGLInterpolation(4, dtype=dtype)


@pytest.mark.parametrize("text", ["abc", ",", "f8,("])     # numpy's parser: ValueError, SyntaxError
def test_gl_interpolation_dtype_that_is_no_dtype_is_a_type_error(text):
    with pytest.raises(TypeError, match=re.escape(f"dtype must be numpy.float32 or numpy.float64, got {text!r}")):
        glinterp.paper_interpolator().getGLInterpolation(4, dtype=text)
    ggl.make_current(glinterp.paper_interpolator())
    with pytest.raises(TypeError, match=re.escape(f"column_major(t): dtype must be numpy.float32 or "
                                                  f"numpy.float64, got {text!r}")):
        ggl.column_major(0.5, dtype=text)


@pytest.mark.parametrize("dtype", [np.float32, np.float64, "float32", np.dtype("float64")])
def test_gl_interpolation_float_dtypes_agree_with_sample(dtype):
    interp = glinterp.paper_interpolator()
    out = interp.getGLInterpolation(7, dtype=dtype)
    assert out.dtype == np.dtype(dtype)
    reference = np.swapaxes(interp.sample(7), -1, -2).reshape(7, 16)
    np.testing.assert_allclose(out, reference, atol=1e-6 if out.dtype == np.float32 else 0)


# --------------------------------------------------------------------------
# positions / eye_positions: compact, and eye = -R^T p.

@pytest.mark.parametrize("method", glinterp.METHODS)
@pytest.mark.parametrize("inverse", [False, True])
def test_positions_and_eye_positions_are_compact_and_correct(method, inverse):
    interp = Interpolator(method, keys=keys_of(6), interpolate_inverse=inverse)
    n = glinterp.sampling.CHUNK + 7                   # more than one chunk
    samples = interp.sample(n)
    positions, eyes = interp.positions(n), interp.eye_positions(n)
    for result in (positions, eyes):
        assert result.shape == (n, 3) and result.base is None and result.flags.c_contiguous
    np.testing.assert_array_equal(positions, samples[:, :3, 3])
    np.testing.assert_allclose(eyes, np.linalg.inv(samples)[:, :3, 3], atol=1e-12)


# --------------------------------------------------------------------------
# Properties of the API contract, repr.

def test_key_times_and_times():
    interp = Interpolator(keys=keys_of(3), times=[1.0, 2.0, 4.0])
    assert interp.key_times.tolist() == [1.0, 2.0, 4.0]
    assert interp.times.tolist() == [1.0, 2.0, 4.0]
    plain = Interpolator(keys=keys_of(3))
    assert plain.key_times is None and plain.times.tolist() == [0.0, 0.5, 1.0]


def test_from_look_at_and_view_path():
    interp = Interpolator(keys=keys_of(2), from_look_at=[True, True])
    assert interp.from_look_at == (True, True) and interp.is_view_path
    interp.inputdata(keys_of(1)[0])
    assert interp.from_look_at == (True, True, False) and not interp.is_view_path


def test_repr_shows_every_setting_and_is_no_constructor_call():
    interp = Interpolator("cardinal", W=np.diag([1.0, 2.0, 3.0]), tension=0.25, interpolate_inverse=True,
                          keys=keys_of(4), times=[0, 1, 2, 3])
    text = repr(interp)
    assert text == ("<Interpolator cardinal: 4 keys with times, W [[1.0, 0.0, 0.0], [0.0, 2.0, 0.0], "
                    "[0.0, 0.0, 3.0]], tension 0.25, interpolate_inverse True>")
    assert repr(Interpolator()) == "<Interpolator natural: 0 keys without times, tension 0.0, interpolate_inverse False>"


def test_one_snake_case_alias_per_paper_name():
    aliases = {"load_identity": "ILoadIdentity", "translate": "IglTranslated", "rotate": "IglRotated",
               "push_matrix": "IPushMatrix", "input_data": "inputdata",
               "get_gl_interpolation": "getGLInterpolation"}
    for alias, name in aliases.items():
        assert getattr(Interpolator, alias) is getattr(Interpolator, name)
    assert not hasattr(Interpolator, "add_key")


def test_paper_matrices_are_the_paper_keys():
    for (angle, position), M in zip(glinterp.PAPER_KEYS, glinterp.PAPER_MATRICES):
        np.testing.assert_allclose(M[:3, :3], Rotation.from_euler("x", angle, degrees=True).as_matrix(),
                                   atol=1e-15)
        np.testing.assert_array_equal(M[:3, 3], position)
    assert not glinterp.PAPER_MATRICES.flags.writeable


def test_import_needs_no_viewer_libraries():
    code = ("import glinterp, sys; print(sorted(m for m in sys.modules "
            "if m.split('.')[0] in ('moderngl', 'glfw', 'pyrr', 'PIL', 'viewer')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_all_is_explicit_and_resolves():
    for name in glinterp.__all__:
        assert hasattr(glinterp, name), name


# --------------------------------------------------------------------------
# Fuzz: every public entry point, every class of bad value.

BAD_SCALARS = ["x", "5", None, True, np.bool_(False), [1.0], (1, 2), {}, 1j, np.complex128(1),
               np.nan, np.inf, -np.inf, 1e308, -1e308, 1e-308, 5e-324, object(), b"1",
               np.array([1.0, 2.0]), np.array("a"), np.array([None], dtype=object)]
BAD_ARRAYS = BAD_SCALARS + [np.full((4, 4), np.nan), np.full((4, 4), 1e308), np.full((4, 4), 1e-308),
                            np.eye(4, dtype=complex), np.eye(4).astype(object), np.zeros((4, 4)),
                            np.eye(3), np.ones((2, 4, 4)), np.eye(4)[None], [[1, 2], [3]],
                            np.full((3, 3), np.inf), -np.eye(3), np.zeros((3, 3))]


def entry_points():
    """(name, call(value)) for each argument of each public entry point."""
    paper = glinterp.paper_interpolator

    def fresh():
        return ggl.make_current(paper())

    calls = {
        "Interpolator(method)": lambda v: Interpolator(v),
        "Interpolator(W)": lambda v: paper(W=v).sample(3),
        "Interpolator(tension)": lambda v: paper("cardinal", tension=v).sample(3),
        "Interpolator(interpolate_inverse)": lambda v: paper(interpolate_inverse=v).sample(3),
        "Interpolator(keys)": lambda v: Interpolator(keys=v).sample(3),
        "Interpolator(times)": lambda v: Interpolator(keys=keys_of(4), times=v).sample(3),
        "Interpolator(from_look_at)": lambda v: Interpolator(keys=keys_of(2), from_look_at=v),
        "inputdata(M)": lambda v: (lambda i: (i.inputdata(v), i.sample(3)))(paper()),
        "inputdata(time)": lambda v: Interpolator(keys=keys_of(2), times=[0, 1]).inputdata(np.eye(4), time=v),
        "inputdata(project)": lambda v: paper().inputdata(np.eye(4), project=v),
        "IglTranslated": lambda v: (lambda i: (i.IglTranslated(v, v, v), i.IPushMatrix(), i.sample(3)))(paper()),
        "IglRotated(angle)": lambda v: (lambda i: (i.IglRotated(v, 1, 0, 0), i.IPushMatrix(), i.sample(3)))(paper()),
        "IglRotated(axis)": lambda v: (lambda i: (i.IglRotated(30, v, 0, 1), i.IPushMatrix(), i.sample(3)))(paper()),
        "IPushMatrix(time)": lambda v: Interpolator().IPushMatrix(time=v),
        "IgluLookAt(key)": lambda v: Interpolator().IgluLookAt(v, 0, 5, 0, 0, 0, 0, 1, 0),
        "IgluLookAt(t)": lambda v: paper().IgluLookAt(v),
        "look_at(eye)": lambda v: Interpolator().look_at(v, (0, 0, 0), (0, 1, 0)),
        "__call__(t)": lambda v: paper()(v),
        "sample(n)": lambda v: paper().sample(v),
        "positions(n)": lambda v: paper().positions(v),
        "eye_positions(n)": lambda v: paper().eye_positions(v),
        "getGLInterpolation(n)": lambda v: paper().getGLInterpolation(v),
        "getGLInterpolation(dtype)": lambda v: paper().getGLInterpolation(3, dtype=v),
        "copy(tension)": lambda v: paper().copy(tension=v).sample(3),
        "paper_interpolator(method)": lambda v: paper(v),
        "project_so3(A)": lambda v: glinterp.project_so3(v),
        "project_so3(W)": lambda v: glinterp.project_so3(np.eye(3), v),
        "project_se3(A)": lambda v: glinterp.project_se3(v),
        "gl.IglTranslated": lambda v: (fresh(), ggl.IglTranslated(v, 0, 0), ggl.IPushMatrix(),
                                       ggl.getGLInterpolation(3)),
        "gl.IglMultInterpolated(t)": lambda v: (fresh(), ggl.IglMultInterpolated(v, apply=False))[1],
        "gl.IglMultInterpolated(apply)": lambda v: (fresh(), ggl.IglMultInterpolated(0.5, apply=v))[1],
        "gl.column_major(t)": lambda v: (fresh(), ggl.column_major(v))[1],
        "gl.column_major(dtype)": lambda v: (fresh(), ggl.column_major(0.5, dtype=v))[1],
        "gl.getGLInterpolation(n)": lambda v: (fresh(), ggl.getGLInterpolation(v))[1],
        "gl.inputdata(M)": lambda v: (fresh(), ggl.inputdata(v), ggl.getGLInterpolation(3))[2],
        "gl.make_current": lambda v: ggl.make_current(v),
    }
    return sorted(calls.items())


def finite_everywhere(result):
    """Every array in ``result`` (nested tuples) is finite."""
    if isinstance(result, tuple):
        return all(finite_everywhere(r) for r in result)
    if isinstance(result, np.ndarray) and result.dtype.kind in "fc":
        return bool(np.isfinite(result).all())
    return True


@pytest.mark.parametrize("name, call", entry_points(), ids=[n for n, _ in entry_points()])
@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(value=st.sampled_from(BAD_ARRAYS) | st.floats(allow_nan=True, allow_infinity=True)
       | st.integers(-3, 40) | st.sampled_from([2**62, 10**400, -10**400]) | st.text(max_size=3))
def test_fuzz_every_entry_point(name, call, value):
    """A bad value gives a TypeError or a GlinterpError; anything accepted is finite."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ProjectionWarning)   # a valid rank-deficient matrix
        warnings.simplefilter("error", RuntimeWarning)       # no overflow inside the library
        try:
            result = call(value)
        except (TypeError, GlinterpError):
            return
        except ggl.GLContextError:        # apply=None/True with PyOpenGL and no GL context: documented
            assert name == "gl.IglMultInterpolated(apply)"
            return
    assert finite_everywhere(result), f"{name} returned a non-finite result for {value!r}"


# Keys 1e250 apart 1e-60 s apart: the slopes (1e310) overflow float64, the poses do not.
FAR_KEYS_CLOSE_TIMES = dict(keys=[glinterp.translation(0, 0, 0), glinterp.translation(1e250, 0, 0),
                                  glinterp.translation(2e250, 1, 0), glinterp.translation(2e250, 5, 0)],
                            times=[0.0, 1e-60, 2e-60, 3e-60])


@pytest.mark.parametrize("method", ["natural", "cardinal"])
def test_splines_whose_slopes_overflow_are_refused_naming_keys_and_times(method):
    with pytest.raises(GlinterpError, match=r"keys and times \(the steps between keys over their spacing\): the "
                       r"curve would overflow float64 \(coefficients are not finite.*space the key times further"):
        Interpolator(method, **FAR_KEYS_CLOSE_TIMES).sample(3)


@pytest.mark.parametrize("method", ["bezier", "geodesic", "min_acceleration"])
def test_rates_that_overflow_are_one_clear_error_on_every_thread(method):
    interp = Interpolator(method, **FAR_KEYS_CLOSE_TIMES)
    t = np.linspace(*interp.domain, 70001)
    assert np.isfinite(interp(t)).all()          # the poses stay in range
    for workers in (1, 2):
        # pyproject.toml makes warnings errors: numpy's overflow warnings would fail this first.
        with pytest.raises(GlinterpError, match=r"the derivative at t = 0\.0 is not finite: .*its rates overflow "
                           r"float64 \(keys far apart at key times close together\)"):
            interp(t, order=1, workers=workers)


@pytest.mark.parametrize("method", glinterp.METHODS)
@pytest.mark.parametrize("count", [1, 5])
@pytest.mark.parametrize("inverse", [False, True])
def test_float32_poses_beyond_its_range_are_refused_not_inf(method, count, inverse):
    # Translations up to 4e39 fit float64; float32 ends at 3.4e38, where a cast gives inf.
    keys = [glinterp.translation(1e39 * (k + 1), 0, 0) @ glinterp.rotation(40 * k, 1, 2, 3) for k in range(count)]
    interp = Interpolator(method, keys=keys, interpolate_inverse=inverse)
    assert np.isfinite(interp.getGLInterpolation(50)).all()
    with pytest.raises(GlinterpError, match=r"the pose at t = [0-9.e-]+ has a translation of [0-9.]+e\+39, beyond "
                       r"the float32 range \(3\.4e\+38\): ask for float64, or scale the keys down"):
        interp.getGLInterpolation(50, dtype=np.float32)


def _extreme_interpolator(seed):
    """Keys and settings of any scale the rules allow: 1-7 keys of identical, opposite,
    tiny or any rotations, translations 1e-250..1e250, key times of scale 1e-90..1e90
    with gaps up to 1e6 apart, W of condition up to 1e8, tension -5..5, closed, inverse."""
    rng = np.random.default_rng(seed)
    method = str(rng.choice(glinterp.METHODS))
    count = int(rng.integers(1, 8))
    keys = np.tile(np.eye(4), (count, 1, 1))
    scale = 10.0 ** rng.uniform(-250, 250) if rng.random() < 0.5 else 1.0
    for k in range(count):
        angle = rng.choice([0.0, 180.0, rng.uniform(-1e-9, 1e-9), rng.uniform(-360, 360)])
        keys[k] = glinterp.translation(*(rng.normal(size=3) * scale)) @ glinterp.rotation(angle, *rng.normal(size=3))
    options = {}
    if rng.random() < 0.7:
        gaps = 10.0 ** rng.uniform(-6, 0, count) if rng.random() < 0.5 else np.ones(count)
        options["times"] = (np.cumsum(gaps) - gaps[0]) * 10.0 ** rng.uniform(-90, 90)
    if method in ("natural", "cardinal", "bezier") and rng.random() < 0.5:
        A = rng.normal(size=(3, 3))
        options["W"] = A @ A.T + 10.0 ** rng.uniform(-8, 0) * np.eye(3)
    if method == "cardinal" and rng.random() < 0.5:
        options["tension"] = float(rng.uniform(-5, 5))
    if method != "bezier" and rng.random() < 0.3:
        options["closed"] = True
        if "times" in options:
            span = options["times"][-1] - options["times"][0]
            options["period"] = float(options["times"][-1] + (span if span > 0 else 1.0) * rng.uniform(0.01, 1))
    options["interpolate_inverse"] = bool(rng.random() < 0.3)
    return method, keys, options, rng


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2 ** 32 - 1))
def test_any_input_gives_finite_results_or_a_clear_error(seed):
    # pyproject.toml makes every warning an error: numpy's overflow warnings fail here.
    # Only the ProjectionWarning, the library's own, is expected on such keys.
    method, keys, options, rng = _extreme_interpolator(seed)

    def outcome(call):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ProjectionWarning)
            try:
                value = call()
            except (GlinterpError, TypeError) as error:
                assert str(error)                # a message, never a bare error
                return None
        if isinstance(value, np.ndarray):
            assert np.isfinite(value).all()
        return value
    interp = outcome(lambda: Interpolator(method, keys=keys, **options))
    if interp is None or outcome(lambda: interp.sample(65)) is None:
        return
    t = np.concatenate([rng.uniform(*interp.domain, 200), interp.domain])
    outcome(lambda: interp(t))
    for order, workers in ((1, 1), (2, 2)):
        outcome(lambda: interp(t, order=order, workers=workers))
    outcome(lambda: interp.getGLInterpolation(33, dtype=np.float32))
    outcome(lambda: interp.positions(17))
    cost = outcome(lambda: interp.cost("distance"))
    assert cost is None or np.isfinite(cost.total)
