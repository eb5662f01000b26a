"""The validation helpers (glinterp/_checks.py) and a fuzz of the functions built on them.

The rule under test: a value of the wrong type is a TypeError, a bad value a
GlinterpError, both naming the argument; nothing else escapes, and no result
holds a NaN or an infinity.
"""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.interpolate import CubicSpline

import glinterp
from glinterp import GlinterpError
from glinterp._checks import (MAX_SPAN, MIN_SPACING, MIN_SPACING_RATIO, as_count, as_flag, as_float_array,
                              as_metric, as_point3, as_scalar, as_times)


# ----------------------------------------------------------------------
# as_times: the key-time rule, with the failing cases.

@pytest.mark.parametrize("times, match", [
    ([0, 1e300, 2e300, 3e300], r"time: the keys span 3e\+300 \(key 0 at 0.0 to key 3 at 3e\+300\); "
                               r"the span must be at most 1e\+100"),
    ((-1e308, 1e308), r"time: the keys span inf"),
    ([0, 1e-300, 2e-300, 3e-300], r"time: keys 0 and 1 are only 1e-300 apart .*at least 1e-100"),
    ((0, 5e-324), r"time: keys 0 and 1 are only 4.94066e-324 apart"),
    ((0, 1e-300, 1), r"time: keys 0 and 1 are only 1e-300 apart \(at 0.0 and 1e-300\)"),
    ((0, 1, 1 + 1e-13), r"time: keys 1 and 2 are only 9.99201e-14 apart .*at least 1e-12 of the span 1"),
    ([0, 1, 1], r"time must be strictly increasing: key 2 has time 1.0, after key 1 at 1.0"),
    ([0, 2, 1], r"time must be strictly increasing: key 2 has time 1.0, after key 1 at 2.0"),
    ([0, np.nan, 1], r"time must be finite, got nan at index \(1,\)"),
    ([0, np.inf], r"time must be finite"),
    ([[0, 1]], r"time must be a 1-D sequence of key times, got shape \(1, 2\)"),
    ([[0, 1], [2]], r"time must be a regular \(non-ragged\) array"),
    ([0, 10 ** 400], r"time must be finite, got an integer beyond the float64 range"),
])
def test_as_times_rejects(times, match):
    with pytest.raises(GlinterpError, match=match):
        as_times(times)


@pytest.mark.parametrize("times, match", [
    (["a", 1], "time must hold real numbers, got an array of dtype <U"),
    ([None, 1], "time must be a real number, got NoneType"),
    ([True, False], "time must hold real numbers, got an array of dtype bool"),
    ([1j, 2], "time must hold real numbers, got an array of dtype complex"),
    ("01", "time must hold real numbers"),
])
def test_as_times_wrong_types_are_type_errors(times, match):
    with pytest.raises(TypeError, match=match):
        as_times(times)


def test_as_times_names_its_argument():
    with pytest.raises(GlinterpError, match="times must be strictly increasing"):
        as_times([1, 0], "times")


def test_as_times_returns_a_float_copy():
    given_times = np.array([0.0, 0.5, 2.0])
    out = as_times(given_times)
    assert out.dtype == np.float64 and out is not given_times
    np.testing.assert_array_equal(out, given_times)
    np.testing.assert_array_equal(as_times([3]), [3.0])
    np.testing.assert_array_equal(as_times([]), [])


@pytest.mark.parametrize("times", [
    [0, MAX_SPAN], [1e110, 1e110 + 5e99], [0, MIN_SPACING, 2 * MIN_SPACING],
    [0, 1e-12, 1], [-5.0, -4.0, 7.5], [1.7e9, 1.7e9 + 0.001, 1.7e9 + 0.002],
])
def test_as_times_accepts_the_bounds_and_the_spline_stays_finite(times):
    times = as_times(times)
    # At the bounds scipy's spline (the curves' own arithmetic) is finite, with
    # key values of order one, the translation and rotation scale of a pose.
    values = np.random.default_rng(0).uniform(-1, 1, size=(len(times), 12))
    spline = CubicSpline(times, values, axis=0, bc_type="natural")
    assert np.isfinite(spline.c).all()
    t = np.linspace(times[0], times[-1], 101)
    assert np.isfinite(spline(t)).all()


def test_the_documented_bounds():
    assert (MAX_SPAN, MIN_SPACING, MIN_SPACING_RATIO) == (1e100, 1e-100, 1e-12)
    assert np.isfinite(MAX_SPAN ** 3) and np.isfinite(1 / MIN_SPACING ** 3)


# ----------------------------------------------------------------------
# The scalar, count, flag and point helpers.

@pytest.mark.parametrize("value, error, match", [
    ("1", TypeError, "x must be a real number, got str '1'"),
    (None, TypeError, "got NoneType"),
    (True, TypeError, "got bool"),
    (np.bool_(False), TypeError, "got bool"),
    (1j, TypeError, "got complex"),
    ([1.0], TypeError, "got list"),
    (np.nan, GlinterpError, "x must be finite, got nan"),
    (-np.inf, GlinterpError, "x must be finite, got -inf"),
    (10 ** 400, GlinterpError, "x must be finite, got an integer beyond the float64 range"),
])
def test_as_scalar_rejects(value, error, match):
    with pytest.raises(error, match=match):
        as_scalar(value, "x")


def test_as_scalar_accepts_real_numbers():
    for value in (3, 2.5, np.float32(0.25), np.int64(-7), np.array(1.5), 1e308):
        result = as_scalar(value, "x")
        assert type(result) is float and result == float(value)


@pytest.mark.parametrize("value, error, match", [
    (2.0, TypeError, "n must be an integer, got float 2.0"),
    ("3", TypeError, "got str"),
    (True, TypeError, "got bool"),
    (None, TypeError, "got NoneType"),
    (0, GlinterpError, "n must be at least 1, got 0"),
])
def test_as_count_rejects(value, error, match):
    with pytest.raises(error, match=match):
        as_count(value, "n")


def test_as_count_accepts_integers():
    assert as_count(np.int32(4), "n") == 4 and as_count(0, "n", minimum=0) == 0


@pytest.mark.parametrize("value", [1, 0, "yes", None, 1.0, np.array([True])])
def test_as_flag_rejects_non_bools(value):
    with pytest.raises(TypeError, match="project must be True or False"):
        as_flag(value, "project")


def test_as_flag_accepts_bools():
    assert as_flag(True, "f") is True and as_flag(np.bool_(False), "f") is False


@pytest.mark.parametrize("value, error, match", [
    ([1, 2], GlinterpError, r"eye must be 3 numbers \(x, y, z\), got shape \(2,\)"),
    ([[1, 2, 3]], GlinterpError, r"got shape \(1, 3\)"),
    ([1, np.nan, 3], GlinterpError, "eye must be finite"),
    ([1, "2", 3], TypeError, "eye must hold real numbers"),
    (None, TypeError, "eye must be a real number, got NoneType"),
])
def test_as_point3_rejects(value, error, match):
    with pytest.raises(error, match=match):
        as_point3(value, "eye")


def test_as_point3_copies():
    point = np.array([1.0, 2.0, 3.0])
    out = as_point3(point, "eye")
    assert out is not point and out.dtype == np.float64
    np.testing.assert_array_equal(as_point3((1, 2, 3), "eye"), point)


@pytest.mark.filterwarnings("ignore::PendingDeprecationWarning")   # np.matrix, on purpose
def test_as_float_array_keeps_float64_arrays_and_converts_the_rest():
    array = np.ones((2, 3))
    assert as_float_array(array, "a") is array
    converted = as_float_array(np.ones((2, 3), dtype=np.float32), "a")
    assert converted.dtype == np.float64
    assert type(as_float_array(np.matrix(np.eye(2)), "a")) is np.ndarray


@pytest.mark.parametrize("W, match", [
    (np.eye(3) * 1e101, r"W must have its largest entry in \[1e-100, 1e\+100\].*got 1e\+101"),
    (np.eye(3) * 1e308, r"got 1e\+308"),
    (np.eye(3) * 1e-101, r"got 1e-101"),
    (np.eye(3) * 5e-324, r"got 4.94e-324"),
    (np.zeros((3, 3)), "W must be positive definite, got the zero matrix"),
    (np.diag([1.0, 1.0, -1e-13]), "W must be positive definite, got smallest eigenvalue -1e-13"),
    (np.diag([1.0, 1.0, 1e-13]), r"W is too ill-conditioned: its smallest eigenvalue 1e-13 must exceed 1e-12 "
                                 r"of its largest entry 1 \(the projection is not accurate beyond\)"),
    (np.diag([1e100, 1.0, 1.0]), r"W is too ill-conditioned: its smallest eigenvalue 1 must exceed 1e-12 of "
                                 r"its largest entry 1e\+100"),
    (np.full((3, 3), 1e100), "W must be positive definite|W is too ill-conditioned"),
    (np.eye(3)[None], r"W must be a single 3x3 matrix, got shape \(1, 3, 3\)"),
])
def test_as_metric_rejects(W, match):
    with pytest.raises(GlinterpError, match=match):
        as_metric(W)


def test_as_metric_at_its_bounds_gives_the_unscaled_projection():
    # Only W's shape matters: at both ends of the range the projection is W = diag(1, 2, 3)'s.
    A = glinterp.rotation(30, 1, 2, 3)[:3, :3] + 0.05
    shape = np.diag([1.0, 2.0, 3.0])
    expected = glinterp.project_so3(A, shape)
    for scale in (1e-100 / 1.0, 1e100 / 3.0):
        W = as_metric(shape * scale)
        np.testing.assert_array_equal(W, shape * scale)
        np.testing.assert_allclose(glinterp.project_so3(A, W), expected, atol=1e-12)
    assert as_metric(None).tolist() == np.eye(3).tolist()


# ----------------------------------------------------------------------
# Fuzz: garbage into every function of lie and glmatrix.

class Opaque:
    """An object numpy cannot make a number of."""


def garbage(shape):
    """Bad values for an argument of ``shape``, by class: wrong types, wrong shapes, bad values."""
    size = int(np.prod(shape))
    return {
        "str": "abc",
        "numeric str": "1.0",
        "bytes": b"\x00\x01",
        "None": None,
        "bool": True,
        "np.bool_": np.bool_(False),
        "bool array": np.ones(shape, dtype=bool),
        "complex": 1j,
        "complex array": np.zeros(shape, dtype=complex),
        "object": Opaque(),
        "dict": {},
        "strings of the right shape": np.full(shape, "x"),
        "None inside": np.array([None] * size, dtype=object).reshape(shape).tolist(),
        "ragged": [[1.0, 2.0], [3.0]],
        "empty": [],
        "wrong shape": np.zeros(tuple(s + 1 for s in shape)),
        "scalar": 5.0,
        "NaN": np.full(shape, np.nan),
        "inf": np.full(shape, np.inf),
        "-inf": np.full(shape, -np.inf),
        "one NaN": np.where(np.arange(size).reshape(shape) == size - 1, np.nan, 0.0),
        "1e308": np.full(shape, 1e308),
        "-1.7e308": np.full(shape, -1.7e308),
        "5e-324": np.full(shape, 5e-324),
        "huge int": np.array([10 ** 400] * size, dtype=object).reshape(shape).tolist(),
        "datetime": np.full(shape, np.datetime64("2009-06-09")),
    }


def scalar_garbage():
    """Bad (or extreme but valid) single numbers, for the arguments that take one."""
    return {
        "NaN number": np.nan,
        "inf number": np.inf,
        "float32 -inf": np.float32("-inf"),
        "1e308 number": 1e308,
        "-1.7e308 number": -1.7976931348623157e308,
        "5e-324 number": 5e-324,
        "huge int number": 10 ** 400,
        "0-d NaN array": np.array(np.nan),
    }


def rigid_key():
    return glinterp.se3_exp([0.3, -0.2, 0.1, 1.0, 2.0, 3.0])


# (function, valid arguments, the shape of each argument when it is an array)
ARRAY_FUNCTIONS = [
    (glinterp.hat, [[0.1, 0.2, 0.3]], [(3,)]),
    (glinterp.vee, [glinterp.hat([0.1, 0.2, 0.3])], [(3, 3)]),
    (glinterp.so3_exp, [[0.1, 0.2, 0.3]], [(3,)]),
    (glinterp.so3_log, [rigid_key()[:3, :3]], [(3, 3)]),
    (glinterp.se3_exp, [[0.1, 0.2, 0.3, 1.0, 2.0, 3.0]], [(6,)]),
    (glinterp.se3_log, [rigid_key()], [(4, 4)]),
    (glinterp.inverse, [rigid_key()], [(4, 4)]),
    (glinterp.compose, [rigid_key(), rigid_key()], [(4, 4), (4, 4)]),
    (glinterp.between, [rigid_key(), rigid_key()], [(4, 4), (4, 4)]),
    (glinterp.look_at, [[0, 0, 5], [0, 0, 0], [0, 1, 0]], [(3,), (3,), (3,)]),
    (glinterp.to_gl, [rigid_key()], [(4, 4)]),
    (glinterp.from_gl, [np.eye(4).ravel()], [(16,)]),
    (as_metric, [np.diag([1.0, 2.0, 3.0])], [(3, 3)]),
    (as_times, [[0.0, 1.0, 2.5]], [(3,)]),
    (as_point3, [[1.0, 2.0, 3.0], "p"], [(3,)]),
]
SCALAR_FUNCTIONS = [
    (glinterp.translation, [1.0, 2.0, 3.0]),
    (glinterp.rotation, [30.0, 1.0, 2.0, 3.0]),
]


def fuzz_cases():
    for function, args, shapes in ARRAY_FUNCTIONS:
        for slot, shape in enumerate(shapes):
            for label, value in garbage(shape).items():
                yield pytest.param(function, args, slot, value, id=f"{function.__name__}-{slot}-{label}")
    for function, args in SCALAR_FUNCTIONS:
        for slot in range(len(args)):
            for label, value in {**garbage((1,)), **scalar_garbage()}.items():
                yield pytest.param(function, args, slot, value, id=f"{function.__name__}-{slot}-{label}")


def assert_clean(function, args):
    """The call raises TypeError or GlinterpError, or returns finite numbers."""
    try:
        result = function(*args)
    except (TypeError, GlinterpError) as error:
        assert str(error), "an error without a message"
        return None
    assert np.isfinite(result).all(), f"{function.__name__} returned a non-finite result"
    return result


@pytest.mark.parametrize("function, args, slot, value", list(fuzz_cases()))
def test_garbage_gives_only_clear_errors_or_finite_results(function, args, slot, value):
    bad_args = list(args)
    bad_args[slot] = value
    with np.errstate(over="raise", invalid="raise", divide="raise"):   # a silent overflow shows too
        assert_clean(function, bad_args)


def test_the_fuzz_classes_end_where_they_should():
    # Spot checks that the fuzz's classes hit the intended branch, not a lucky one.
    with pytest.raises(TypeError):
        glinterp.so3_exp("abc")
    with pytest.raises(TypeError):
        glinterp.inverse(np.ones((4, 4), dtype=bool))
    with pytest.raises(GlinterpError, match="regular"):
        glinterp.hat([[1.0, 2.0], [3.0]])
    with pytest.raises(GlinterpError, match="must be finite"):
        glinterp.se3_log(np.full((4, 4), np.inf))
    with pytest.raises(GlinterpError, match="is not a rigid transform"):
        glinterp.compose(np.full((4, 4), 1e308), rigid_key())
    assert np.isfinite(glinterp.so3_exp(np.full(3, 1e308))).all()
    assert np.isfinite(glinterp.hat(np.full(3, -1.7e308))).all()


def pairs_of_functions():
    return [pytest.param(f, args, shapes, id=f.__name__) for f, args, shapes in ARRAY_FUNCTIONS]


any_float = st.floats(allow_nan=True, allow_infinity=True, width=64)


@pytest.mark.parametrize("function, args, shapes", pairs_of_functions())
@settings(max_examples=150, deadline=None)
@given(data=st.data())
def test_random_float_arrays_give_only_clear_errors_or_finite_results(function, args, shapes, data):
    # Arrays of the right shape holding any float (NaN, inf, subnormals, 1e308),
    # or a perturbation of the valid argument by such floats.
    slot = data.draw(st.integers(0, len(shapes) - 1))
    value = data.draw(hnp.arrays(np.float64, shapes[slot], elements=any_float))
    if data.draw(st.booleans()):
        with np.errstate(all="ignore"):
            value = np.asarray(args[slot], dtype=np.float64) + value
    bad_args = list(args)
    bad_args[slot] = value
    assert_clean(function, bad_args)


@settings(max_examples=300, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=0, max_size=6))
def test_as_times_random_lists(times):
    try:
        out = as_times(times)
    except GlinterpError:
        return
    assert np.isfinite(out).all() and (np.diff(out) > 0).all()
    if len(out) > 1:
        span = out[-1] - out[0]
        assert span <= MAX_SPAN and np.diff(out).min() >= max(MIN_SPACING, MIN_SPACING_RATIO * span)


def test_every_fuzz_class_is_reached_for_every_function():
    classes = set(garbage((3,)))
    ids = [case.id for case in fuzz_cases()]
    for function, _, shapes in ARRAY_FUNCTIONS:
        for slot, label in itertools.product(range(len(shapes)), classes):
            assert f"{function.__name__}-{slot}-{label}" in ids
