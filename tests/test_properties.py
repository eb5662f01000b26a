"""Invariants with hypothesis: samples in SE(3), idempotent projection,
left-invariance, and which keys each method interpolates."""

import warnings

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import glinterp
from glinterp import Interpolator, ProjectionWarning
from _reference import random_spd, se3_error
from conftest import may_pass_near_the_singular_set

finite = st.floats(-10, 10, allow_nan=False, allow_infinity=False)
angles = st.floats(-720, 720, allow_nan=False, allow_infinity=False)
axes = st.tuples(finite, finite, finite).filter(lambda a: np.linalg.norm(a) > 1e-3)


@st.composite
def rigid(draw):
    """A rigid transform built the OpenGL way: translate, then rotate twice."""
    M = glinterp.translation(*draw(st.tuples(finite, finite, finite)))
    for _ in range(2):
        M = M @ glinterp.rotation(draw(angles), *draw(axes))
    return M


@st.composite
def keyed(draw, method=None):
    method = method or draw(st.sampled_from(glinterp.METHODS))
    count = draw(st.integers(4 if method == "cardinal" else 2, 7))
    keys = np.array([draw(rigid()) for _ in range(count)])
    W = random_spd(np.random.default_rng(draw(st.integers(0, 2 ** 32 - 1))), 50.0) if draw(st.booleans()) else None
    if method == "min_acceleration":
        W = None       # defined for the bi-invariant metric only
    return Interpolator(method, W=W, keys=keys, tension=draw(st.floats(-1, 1)))


common = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def quietly(call, *args):
    """Rank-deficient samples may warn (and are still rigid): not what these tests check."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ProjectionWarning)
        return call(*args)


@common
@given(keyed(), st.integers(1, 300))
def test_every_sample_is_rigid(interp, n):
    samples = quietly(interp.sample, n)
    assert samples.shape == (n, 4, 4)
    assert np.isfinite(samples).all()
    assert se3_error(samples) < 1e-12


@common
@given(arrays(np.float64, (5, 4, 4), elements=finite))
def test_projection_is_idempotent(A):
    once = quietly(glinterp.project_se3, A)
    np.testing.assert_allclose(glinterp.project_se3(once), once, atol=1e-13)


@common
@given(keyed(), rigid())
def test_left_invariance(interp, g):
    moved = Interpolator(interp.method, W=interp.W, tension=interp.tension, keys=g @ interp.keys)
    expected = g @ quietly(interp.sample, 23)
    # The minimum-acceleration curve is a minimiser's result: its polish stops when the
    # node steps fall below 1e-11 rad or stop shrinking below 1e-8 (glinterp/min_acceleration.py),
    # so the moved keys' curve may differ at that level (2.1e-9 seen).
    tolerance = 1e-8 if interp.method == "min_acceleration" else 1e-9
    np.testing.assert_allclose(quietly(moved.sample, 23), expected, atol=tolerance)


@may_pass_near_the_singular_set
@common
@given(st.sampled_from(["natural", "geodesic"]).flatmap(keyed))
def test_natural_and_geodesic_hit_every_key_at_its_knot(interp):
    np.testing.assert_allclose(interp(interp.times), interp.keys, atol=1e-11)


@may_pass_near_the_singular_set
@common
@given(keyed("cardinal"))
def test_cardinal_hits_keys_1_to_K_minus_2(interp):
    inner = slice(1, len(interp) - 1)
    np.testing.assert_allclose(interp(interp.times[inner]), interp.keys[inner], atol=1e-11)
    np.testing.assert_allclose(interp.sample(2), interp.keys[[1, -2]], atol=1e-11)


@common
@given(keyed("bezier"))
def test_bezier_hits_first_and_last(interp):
    np.testing.assert_allclose(quietly(interp.sample, 2), interp.keys[[0, -1]], atol=1e-11)
