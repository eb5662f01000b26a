"""One key: a constant curve for every method (a static object or camera in
ported code), through every output, with zero derivatives."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import glinterp
import glinterp.gl as ggl
from glinterp import GlinterpError, Interpolator
from glinterp.constant import ConstantCurve
from _reference import random_rigid

EYE, CENTER, UP = (3.0, -2.0, 7.0), (0.5, 1.0, -1.0), (0.0, 0.0, 1.0)


def one_key(seed=1):
    return random_rigid(np.random.default_rng(seed), 1, spread=10.0)[0]


def numpy_inverse(M):
    """[R^T, -R^T p], written out."""
    out = np.eye(4)
    out[:3, :3] = M[:3, :3].T
    out[:3, 3] = -M[:3, :3].T @ M[:3, 3]
    return out


@pytest.mark.parametrize("inverse", [False, True])
@pytest.mark.parametrize("method", glinterp.METHODS)
def test_every_output_of_a_single_key_is_that_key(method, inverse):
    key = one_key()
    W = np.eye(3) if method == "min_acceleration" else np.diag([1.0, 2.0, 5.0])   # (it takes W = I only)
    interp = Interpolator(method, keys=[key], interpolate_inverse=inverse, W=W, tension=0.4)
    assert interp.domain == (0.0, 1.0) and interp.times.tolist() == [0.0]
    samples = interp.sample(7)
    assert samples.shape == (7, 4, 4)
    # Bit for bit: nothing the user gave is altered (not even by inverting twice).
    assert all(sample.tobytes() == key.tobytes() for sample in samples)
    t = np.array([[0.0, 0.25], [0.5, 1.0]])
    assert interp(t).shape == (2, 2, 4, 4) and (interp(t) == key).all()
    assert interp(0.3).tobytes() == key.tobytes()
    gl64 = interp.getGLInterpolation(3)
    assert (gl64 == key.T.ravel()).all()
    gl32 = interp.getGLInterpolation(3, dtype=np.float32)
    assert gl32.dtype == np.float32 and (gl32 == key.T.ravel().astype(np.float32)).all()
    assert (interp.positions(4) == key[:3, 3]).all()
    np.testing.assert_allclose(interp.eye_positions(4), np.tile(numpy_inverse(key)[:3, 3], (4, 1)),
                               rtol=0, atol=1e-13)


@pytest.mark.parametrize("method", glinterp.METHODS)
def test_a_single_key_with_a_time_has_the_domain_of_that_instant(method):
    key = one_key(2)
    interp = Interpolator(method, keys=[key], times=[2.5])
    assert interp.domain == (2.5, 2.5) and interp.key_times.tolist() == [2.5]
    assert (interp.sample(3) == key).all() and (interp(2.5) == key).all()
    with pytest.raises(GlinterpError, match=r"t must lie in the curve's range \[2\.5, 2\.5\], got 3\.0"):
        interp(3.0)


@pytest.mark.parametrize("method", ["natural", "cardinal", "geodesic", "min_acceleration"])
def test_a_single_closed_key_is_constant_round_the_loop(method):
    key = one_key(3)
    loop = Interpolator(method, keys=[key], closed=True)
    assert loop.domain == (0.0, 1.0) and (loop(np.array([-3.2, 0.5, 7.0])) == key).all()
    timed = Interpolator(method, keys=[key], times=[1.0], closed=True, period=4.0)
    assert timed.domain == (1.0, 4.0) and (timed(np.array([0.0, 2.0, 9.5])) == key).all()
    with pytest.raises(GlinterpError, match=r"period must be after the last key time 1\.0"):
        Interpolator(method, keys=[key], times=[1.0], closed=True, period=0.5).sample(2)


def test_a_static_camera_in_ported_code():
    """One gluLookAt at start-up, IgluLookAt(t) in the frame: the same view every frame."""
    ggl.make_current(None)
    camera = ggl.new_interpolator("natural", interpolate_inverse=True)
    ggl.IgluLookAt(*EYE, *CENTER, *UP)
    view = camera.keys[0]
    # The view matrix from its definition: rows s, u, -f, and the eye moved to the origin.
    f = np.subtract(CENTER, EYE) / np.linalg.norm(np.subtract(CENTER, EYE))
    s = np.cross(f, UP) / np.linalg.norm(np.cross(f, UP))
    u = np.cross(s, f)
    expected = np.eye(4)
    expected[:3, :3] = [s, u, -f]
    expected[:3, 3] = -expected[:3, :3] @ EYE
    np.testing.assert_allclose(view, expected, rtol=0, atol=1e-14)
    for t in (0.0, 0.37, 1.0):
        assert ggl.IgluLookAt(t, apply=False).tobytes() == view.tobytes()
        assert camera.IgluLookAt(t).tobytes() == view.tobytes()
        assert (ggl.column_major(t) == view.T.ravel().astype(np.float32)).all()
    np.testing.assert_allclose(camera.eye_positions(2), [EYE, EYE], rtol=0, atol=1e-13)
    assert camera.is_view_path
    ggl.make_current(None)


@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), order=st.integers(0, 3), n=st.integers(1, 20))
def test_constant_curve_derivatives_are_zero(seed, order, n):
    key = one_key(seed)
    t = np.random.default_rng(seed).uniform(-5, 5, n)
    jet = ConstantCurve(key, (0.0, 1.0)).derivatives(t, order)
    assert len(jet) == order + 1
    assert jet[0].shape == (n, 4, 4) and (jet[0] == key).all()
    for derivative in jet[1:]:
        assert derivative.shape == (n, 4, 4) and not derivative.any()


def test_constant_curve_derivatives_match_finite_differences_of_the_interpolator():
    # The zero derivatives agree with what sampling the single-key interpolator shows.
    key = one_key(4)
    interp = Interpolator("natural", keys=[key])
    h = 1e-3
    t = np.array([0.2, 0.5, 0.8])
    first = (interp(t + h) - interp(t - h)) / (2 * h)
    second = (interp(t + h) - 2 * interp(t) + interp(t - h)) / h ** 2
    jet = ConstantCurve(key, interp.domain).derivatives(t, 2)
    np.testing.assert_array_equal(first, jet[1])
    np.testing.assert_array_equal(second, jet[2])


def test_constant_curve_bad_orders():
    curve = ConstantCurve(np.eye(4), (0.0, 1.0))
    with pytest.raises(TypeError, match=r"order must be an int, got float"):
        curve.derivatives(np.zeros(2), 1.0)
    with pytest.raises(TypeError, match=r"order must be an int, got bool"):
        curve.derivatives(np.zeros(2), True)
    with pytest.raises(GlinterpError, match=r"order must be 0 \.\. 3, got 4"):
        curve.derivatives(np.zeros(2), 4)


def test_no_keys_is_still_an_error_saying_how_to_add_keys():
    with pytest.raises(GlinterpError, match=r"needs at least 2 keys for a motion \(one key gives a constant "
                                            r"pose\), got 0.*IPushMatrix"):
        Interpolator().sample(5)


@pytest.mark.parametrize("method, needed", [("cardinal", 4), ("natural", 2)])
def test_between_one_key_and_what_the_method_needs_is_an_error(method, needed):
    keys = random_rigid(np.random.default_rng(5), needed - 1 if method == "cardinal" else 1)
    interp = Interpolator(method, keys=keys[:2] if method == "cardinal" else keys)
    if method == "cardinal":
        with pytest.raises(GlinterpError, match=r"method 'cardinal' needs at least 4 keys.*got 2"):
            interp.sample(3)
    else:
        assert (interp.sample(2) == keys[0]).all()


def test_adding_a_second_key_turns_the_constant_into_a_motion():
    interp = Interpolator("geodesic")
    interp.IPushMatrix()
    assert (interp.sample(3) == np.eye(4)).all()
    interp.IglTranslated(2, 0, 0)
    interp.IPushMatrix()
    np.testing.assert_allclose(interp.positions(3)[:, 0], [0.0, 1.0, 2.0], rtol=0, atol=1e-15)


@pytest.mark.parametrize("inverse", [False, True])
@pytest.mark.parametrize("method", glinterp.METHODS)
def test_velocities_and_accelerations_of_a_single_key_are_zero(method, inverse):
    interp = Interpolator(method, keys=[one_key(6)], interpolate_inverse=inverse)
    for order in (1, 2):
        for frame in ("world", "body"):
            rates = interp(np.array([0.0, 0.5, 1.0]), order=order, frame=frame)
            assert rates.shape == (3, 6) and not rates.any()
            sampled = interp.sample(4, order=order, frame=frame)
            assert sampled.shape == (4, 6) and not sampled.any()
    # So is every cost of the constant curve (those of a motion need 2 keys or more).
    for kind in ("acceleration", "distance", "jerk"):
        assert interp.cost(kind) == glinterp.Cost(0.0, 0.0)
