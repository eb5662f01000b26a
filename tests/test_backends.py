"""The numba and numpy backends agree, workers= changes nothing, and the choice is explained.

The numba kernels (glinterp/kernels.py) and the numpy path (glinterp/sampling.py,
glinterp/_polar.py) are two implementations of the same evaluation; the other
evaluation test modules run under both against independent references (scipy
splines, numpy SVD: see tests/conftest.py). Here they are compared with each
other on the hard cases, to 1e-12: reflections (det < 0), nearly singular and
ill-conditioned ambient matrices, extreme scales, unsorted and repeated t,
many keys, every layout. Both paths hand the matrices their Newton iteration
does not accept to the same SVD, so the determinant fix and the warning agree.
"""

import os
import subprocess
import sys
import warnings

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import glinterp
from glinterp.backends import numba_available, use_backend
from _reference import random_rigid, random_spd, svd_project_so3
from conftest import available_backends, child_env, may_pass_near_the_singular_set

BACKENDS = available_backends()
TOL = 1e-12
W_ILL = np.diag([1.0, 1e-3, 1e3])


def under(backend, function, *args, **kwargs):
    """``function(*args, **kwargs)`` evaluated under ``backend`` (restored after)."""
    use_backend(backend)
    try:
        return function(*args, **kwargs)
    finally:
        use_backend(None)


def both(function, *args, **kwargs):
    """The results of every available backend, numpy first."""
    return [under(name, function, *args, **kwargs) for name in ("numpy", *[b for b in BACKENDS if b != "numpy"])]


def assert_backends_agree(function, *args, tol=TOL, **kwargs):
    results = both(function, *args, **kwargs)
    for result in results[1:]:
        assert result.dtype == results[0].dtype and result.shape == results[0].shape
        np.testing.assert_allclose(result, results[0], rtol=0, atol=tol)
    assert np.isfinite(results[0]).all()
    return results[0]


def test_numba_runs_whenever_it_is_installed():
    # CI installs the fast extra: the numba parametrisation must then exist (no silent numpy-only run).
    assert ("numba" in BACKENDS) == numba_available()
    if numba_available():
        assert under("numba", glinterp.backend) == "numba"


def random_interpolator(method, count=9, seed=3, **options):
    rng = np.random.default_rng(seed)
    times = np.cumsum(rng.uniform(0.2, 2.0, count))
    return glinterp.Interpolator(method, keys=random_rigid(rng, count, spread=3.0), times=times, **options)


LAYOUTS = {
    "sample": lambda it: it.sample(2000),
    "gl64": lambda it: it.getGLInterpolation(2000),
    "gl32": lambda it: it.getGLInterpolation(2000, dtype=np.float32),
    "unsorted": lambda it: it(np.random.default_rng(1).uniform(*it.domain, 3000)),
    "repeated": lambda it: it(np.repeat(np.linspace(*it.domain, 7), 50)[::-1]),
    "scalar": lambda it: it(0.5 * sum(it.domain)),
}


OPTIONS = {"plain": {}, "inverse": {"interpolate_inverse": True}, "illW": {"W": W_ILL, "tension": 0.4}}
# min_acceleration is defined for the bi-invariant metric only (it refuses a W).
METHOD_OPTIONS = [(method, name) for method in glinterp.METHODS for name in OPTIONS
                  if not (method == "min_acceleration" and name == "illW")]


@may_pass_near_the_singular_set
@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("method, option", METHOD_OPTIONS)
def test_backends_agree_on_every_layout(method, option, layout):
    options = OPTIONS[option]
    interp = random_interpolator(method, **options)
    # float32 is rounded once from float64 results that agree to 1e-15: at most one float32 ulp apart.
    assert_backends_agree(LAYOUTS[layout], interp, tol=1e-6 if layout == "gl32" else TOL)


@may_pass_near_the_singular_set
@pytest.mark.parametrize("method", ["natural", "geodesic", "bezier"])
def test_backends_agree_with_many_keys(method):
    interp = random_interpolator(method, count=2000 if method != "bezier" else 300, seed=5)
    assert_backends_agree(lambda it: it.sample(20000), interp)
    assert_backends_agree(lambda it: it(np.random.default_rng(2).uniform(*it.domain, 5000)), interp)


@pytest.mark.parametrize("count", [4, 30, 64, 80])
def test_a_bezier_curves_values_and_jets_do_not_depend_on_the_samples_beside_them(count):
    # The numpy path's weighted sums of control points (the ambient curve, the exact
    # path's samples, the jets): a BLAS product would round each sample by its place in
    # the product's blocks (measured on OpenBLAS: shuffled rows, or a few of them, came
    # out different in the last bit), so they are sums in one fixed order. Above 64
    # control points the weights come from logarithms (splines.BezierCurve).
    from glinterp.curve_derivatives import bezier_jet
    from glinterp.splines import BezierCurve
    rng = np.random.default_rng(count)
    control = rng.standard_normal((count, 12))
    curve = BezierCurve(np.array([0.0, 2.0]), control)
    # Sizes that are no multiple of a BLAS kernel's rows: 9,999 samples, parts of 7 to 2,450.
    t = np.concatenate([np.linspace(0.0, 2.0, 9001), rng.uniform(0.0, 2.0, 998)])
    places = rng.permutation(t.size)
    values = curve(t)
    jets = bezier_jet(control, 0.0, 2.0, t, 2)
    assert np.array_equal(curve(t[places]), values[places])
    for shuffled, whole in zip(bezier_jet(control, 0.0, 2.0, t[places], 2), jets):
        assert np.array_equal(shuffled, whole[places])
    for size in (7, 9, 127, 2450):
        few = places[:size]
        assert np.array_equal(curve(t[few]), values[few]), size
        for part, whole in zip(bezier_jet(control, 0.0, 2.0, t[few], 2), jets):
            assert np.array_equal(part, whole[few]), size
    # and they are the sums themselves (an independent evaluation: de Casteljau's)
    s = t / 2.0
    points = np.repeat(control[None], t.size, axis=0)
    for _ in range(count - 1):
        points = (1.0 - s)[:, None, None] * points[:, :-1] + s[:, None, None] * points[:, 1:]
    np.testing.assert_allclose(values, points[:, 0], rtol=0, atol=1e-12 * np.abs(control).sum(axis=0).max())


@may_pass_near_the_singular_set
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("method", glinterp.METHODS)
@pytest.mark.parametrize("count", [5, 60])
@pytest.mark.parametrize("option", ["plain", "inverse"])
def test_unsorted_t_gives_the_sorted_poses_and_rates_bit_for_bit(backend, method, count, option):
    # The kernels evaluate unsorted t over many segments in a bucketed order
    # (kernels.evaluation_order), the poses' and the rates' alike, and over few in place
    # by masked passes; repeats, the keys' times and both ends included. Every sample is
    # computed on its own. (The numpy path's rates of up to one chunk of unsorted t come
    # from runs of samples, so they are only close: tests/test_rate_kernels.py.)
    if method == "min_acceleration" and option == "inverse" or method == "bezier" and count > 5:
        count = min(count, 30)
    interp = random_interpolator(method, count=count, seed=count, **OPTIONS[option])
    low, high = interp.domain
    key_times = interp.times[(interp.times >= low) & (interp.times <= high)]
    t = np.concatenate([np.linspace(low, high, 9001), np.full(300, 0.5 * (low + high)), key_times])
    places = np.random.default_rng(count).permutation(t.size)
    for order in (0, 1, 2) if backend == "numba" else (0,):
        ordered = under(backend, interp, t, order=order)
        assert np.array_equal(under(backend, interp, t[places], order=order), ordered[places]), order
        assert np.array_equal(under(backend, interp, t[::-1], order=order), ordered[::-1]), order


@may_pass_near_the_singular_set
@pytest.mark.skipif("numba" not in BACKENDS, reason="numba is not installed (pip install 'glinterp[fast]')")
@pytest.mark.parametrize("method", glinterp.METHODS)
@pytest.mark.parametrize("count", [7, 300])
def test_a_compiled_sample_does_not_depend_on_its_place_in_a_block(method, count):
    # The kernels evaluate 128 samples per block: a sample's pose and rates must come out
    # the same bits at every place in one, with any neighbours (what makes workers= and
    # unsorted t exact; glinterp/kernels.py, _RATE_OPTIONS). Not so on the numpy path,
    # whose curve rows are one BLAS product per run of samples (glinterp/sampling.py).
    # 7 keys: blocks in one segment and in two; 300: blocks over many (each sample gathers its
    # own coefficients); shuffled: masked passes, or the bucketed order.
    backend = "numba"
    count = {"bezier": 7, "min_acceleration": min(count, 40)}.get(method, count)   # their builds grow fast
    interp = random_interpolator(method, count=count, seed=11)
    t = np.linspace(*interp.domain, 1001)
    shuffled = np.random.default_rng(count).permutation(t)
    for order in (0, 1, 2):
        for values in (t, shuffled):
            whole = under(backend, interp, values, order=order)
            for shift in range(1, 128):         # every sample at every place in its block
                assert np.array_equal(under(backend, interp, values[shift:], order=order), whole[shift:]), \
                    (shift, order)
            for i in (0, 1, 500, 999, 1000):    # and alone, in calls of one or a few samples
                assert np.array_equal(under(backend, interp, values[i:i + 1], order=order), whole[i:i + 1]), \
                    (i, order)
                assert np.array_equal(under(backend, interp, values[i:i + 3], order=order), whole[i:i + 3]), \
                    (i, order)


def test_evaluation_order_groups_unsorted_t_into_buckets():
    from glinterp import kernels
    rng = np.random.default_rng(4)
    for n in (2, 17, 1000, 100_000):
        t = rng.uniform(-3.0, 5.0, n)
        places = kernels.evaluation_order(t, kernels.CUBIC, 100)
        assert np.array_equal(np.sort(places), np.arange(n))
        grouped = t[places]
        # Each sample lies at most one bucket width below every sample before it.
        width = (t.max() - t.min()) / min(max(n // 16, 1), 4096)
        assert (np.maximum.accumulate(grouped) - grouped).max() <= width * (1 + 1e-12)


@pytest.mark.skipif("numba" not in BACKENDS, reason="numba is not installed (pip install 'glinterp[fast]')")
@pytest.mark.parametrize("segments", [1, 2, 3, 15, 16, 17, 1000])
def test_the_kernels_segment_search_is_numpys_searchsorted_from_every_hint(segments):
    from glinterp import kernels
    rng = np.random.default_rng(segments)
    breaks = np.cumsum(rng.uniform(0.1, 1.0, segments + 1))
    values = np.concatenate([breaks, np.nextafter(breaks, -np.inf), rng.uniform(breaks[0] - 1, breaks[-1] + 1, 200),
                             [-np.inf, np.inf]])
    expected = np.clip(np.searchsorted(breaks, values, side="right") - 1, 0, segments - 1)
    for hint in {0, segments // 2, segments - 1}:
        found = [kernels.segment(breaks, value, hint) for value in values]
        assert np.array_equal(found, expected), hint
    # As sorted t walks through the breaks, each search starts from the last one's segment.
    hint = 0
    for value, segment in zip(np.sort(values), np.sort(expected)):
        hint = kernels.segment(breaks, value, hint)
        assert hint == segment


@pytest.mark.parametrize("t, segments", [
    (np.linspace(0.0, 1.0, 1000), 100),                   # sorted: evaluated as it comes
    (np.random.default_rng(0).random(1000), 3),           # few segments: masked passes do better
    (np.empty(0), 100), (np.array([2.0]), 100), (np.full(50, 3.0), 100),
    (np.array([1e308, -1e308, 0.0] * 40), 100),            # the span overflows: as it comes
    (np.array([0.0, 5e-324, 0.0] * 40), 100),             # a subnormal span: its scale overflows
])
def test_evaluation_order_keeps_t_as_it_comes(t, segments):
    from glinterp import kernels
    assert kernels.evaluation_order(t, kernels.CUBIC, segments).size == 0


@pytest.mark.parametrize("scale", [1e-150, 1e-60, 1e60, 1e150])
def test_backends_agree_at_extreme_translation_scales(scale):
    keys = random_rigid(np.random.default_rng(4), 6, spread=1.0)
    keys[:, :3, 3] *= scale
    interp = glinterp.Interpolator("natural", keys=keys)
    out = assert_backends_agree(lambda it: it.sample(500) / np.array([1, 1, 1, scale]), interp)
    assert np.isfinite(out).all()


def test_backends_agree_where_the_ambient_curve_reflects():
    # Keys 180 degrees apart about different axes: the natural curve's ambient samples pass
    # through det <= 0 and near-singular matrices, which both paths hand to the SVD.
    keys = np.stack([np.eye(4), glinterp.rotation(180, 0, 0, 1), glinterp.rotation(180, 1, 0, 0),
                     glinterp.rotation(180, 0, 1, 0), np.eye(4)])
    interp = glinterp.Interpolator("natural", keys=keys)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", glinterp.ProjectionWarning)
        t = np.linspace(*interp.domain, 4001)
        out = assert_backends_agree(lambda it: it(t), interp)
    np.testing.assert_allclose(np.linalg.det(out[:, :3, :3]), 1.0, atol=1e-12)


def hard_matrices(rng):
    """Ambient 3x3 matrices of every difficulty, with their kind."""
    R = Rotation.random(400, random_state=7).as_matrix()
    cases = {
        "rotations": R,
        "scaled": R * rng.uniform(0.5, 2.0, (400, 1, 1)),
        "reflections": -R * rng.uniform(0.5, 2.0, (400, 1, 1)),           # det < 0
        "ill": R @ np.diag([1.0, 1e-3, 1e-5]) @ R[::-1],                  # cond 1e5 (rejected by the screen)
        "moderate": R @ np.diag([1.0, 0.1, 0.01]) @ R[::-1],              # cond 100, accepted
        "near_singular": R @ np.diag([1.0, 0.5, 1e-13]),
        "tiny": R * 1e-150,
        "huge": R * 1e150,
        "random": rng.normal(size=(400, 3, 3)),
    }
    return np.concatenate(list(cases.values())), cases


def test_projection_agrees_between_backends_and_with_the_svd():
    rng = np.random.default_rng(11)
    A, cases = hard_matrices(rng)
    for W in (None, random_spd(rng, condition=1e3)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", glinterp.ProjectionWarning)
            R = assert_backends_agree(glinterp.project_so3, A, W)
            reference = svd_project_so3(A, W)
        good = np.ones(len(A), dtype=bool)
        # Rank-deficient inputs have no unique closest rotation: only a valid one is required there.
        offset = 0
        for name, block in cases.items():
            if name == "near_singular":
                good[offset:offset + len(block)] = False
            offset += len(block)
        np.testing.assert_allclose(R[good], reference[good], atol=1e-12)
        np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)


def test_projection_warning_under_both_backends():
    A = np.repeat(np.diag([1.0, 0.0, 0.0])[None], 200, axis=0)   # rank 1: not unique
    for backend in BACKENDS:
        with pytest.warns(glinterp.ProjectionWarning, match="rank-deficient"):
            under(backend, glinterp.project_so3, A)


def test_project_se3_agrees_on_large_batches():
    rng = np.random.default_rng(12)
    A = np.concatenate([random_rigid(rng, 300), random_rigid(rng, 300) * 1.7])
    A[:, 3] = 0.0
    assert_backends_agree(glinterp.project_se3, A, np.diag([1.0, 2.0, 3.0]))


# ----------------------------------------------------------------------
# workers=

@may_pass_near_the_singular_set
@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize("method", glinterp.METHODS)
def test_results_are_identical_whatever_the_workers(backend, method):
    interp = random_interpolator(method, count=12)
    t = np.random.default_rng(9).uniform(*interp.domain, 30000)
    calls = [lambda w: interp.sample(50001, workers=w),
             lambda w: interp.getGLInterpolation(40000, dtype=np.float32, workers=w),
             lambda w: interp(t, workers=w),
             lambda w: interp(np.sort(t), workers=w)]
    for call in calls:
        first = under(backend, call, 1)
        for workers in (2, 3, -1):
            assert np.array_equal(under(backend, call, workers), first), workers


@pytest.mark.parametrize("value, error, match", [
    (0, glinterp.GlinterpError, r"workers must be a positive integer or -1 \(all cores\), got 0"),
    (-2, glinterp.GlinterpError, r"workers must be a positive integer or -1 \(all cores\), got -2"),
    (1.5, TypeError, "workers must be an integer .*got float"),
    ("2", TypeError, "workers must be an integer .*got str"),
    (True, TypeError, "workers must be an integer .*got bool"),
    (None, TypeError, "workers must be an integer .*got NoneType"),
])
def test_bad_workers(value, error, match):
    interp = glinterp.paper_interpolator()
    for call in (lambda: interp.sample(10, workers=value), lambda: interp(0.5, workers=value),
                 lambda: interp.getGLInterpolation(10, workers=value)):
        with pytest.raises(error, match=match):
            call()


def test_workers_accepts_numpy_integers():
    interp = glinterp.paper_interpolator()
    assert np.array_equal(interp.sample(10, workers=np.int64(2)), interp.sample(10))


# ----------------------------------------------------------------------
# Choosing the backend, and the import boundary.

def run_child(code, **env):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          env=child_env(**env), timeout=300)


def test_environment_variable_chooses_numpy():
    out = run_child("import glinterp; glinterp.paper_interpolator().sample(3); print(glinterp.backend())",
                    GLINTERP_BACKEND="numpy")
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "numpy"


def test_default_backend_is_numba_when_installed():
    out = run_child("import glinterp; print(glinterp.backend())", GLINTERP_BACKEND=None)
    assert out.stdout.strip() == ("numba" if numba_available() else "numpy"), out.stderr


def test_unknown_backend_is_a_clear_error():
    out = run_child("import glinterp; glinterp.paper_interpolator().sample(3)", GLINTERP_BACKEND="cuda")
    assert out.returncode != 0
    assert "GLINTERP_BACKEND='cuda' is not a backend" in out.stderr
    assert "glinterp[fast]" in out.stderr and "GlinterpError" in out.stderr


def test_numba_asked_without_numba_names_the_extra():
    code = ("import sys; sys.modules['numba'] = None\n"     # numba not importable
            "import glinterp; glinterp.paper_interpolator().sample(3)")
    out = run_child(code, GLINTERP_BACKEND="numba")
    assert out.returncode != 0
    assert "GLINTERP_BACKEND=numba but numba is not installed: pip install 'glinterp[fast]'" in out.stderr
    # Without numba and without the variable, the numpy path runs.
    out = run_child("import sys; sys.modules['numba'] = None\nimport glinterp\n"
                    "glinterp.paper_interpolator().sample(3); print(glinterp.backend())", GLINTERP_BACKEND=None)
    assert out.stdout.strip() == "numpy", out.stderr


def test_use_backend_checks_its_argument():
    with pytest.raises(TypeError, match="backend name must be a string or None, got int"):
        use_backend(3)
    with pytest.raises(glinterp.GlinterpError, match="backend name='gpu' is not a backend"):
        use_backend("gpu")


def test_import_glinterp_does_not_import_numba():
    # Its time (< 0.3 s) is measured by benchmarks/bench.py, not here: a timed test fails
    # whenever the machine is busy.
    out = run_child("import sys, glinterp; "
                    "print(any(m.split('.')[0] in ('numba', 'llvmlite') for m in sys.modules))")
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[0] == "False"


# ----------------------------------------------------------------------
# The minimum-acceleration curve's evaluation (its own write, the rotation-vector kernel).

@pytest.fixture(scope="module")
def min_acceleration_curve():
    from glinterp.min_acceleration import MinAccelerationCurve
    return MinAccelerationCurve(glinterp.paper_interpolator().times, glinterp.PAPER_MATRICES)


@pytest.mark.parametrize("layout", [dict(), dict(gl=True), dict(inverse=True), dict(gl=True, inverse=True)],
                         ids=["math", "gl", "inverse", "gl-inverse"])
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_min_acceleration_evaluation_agrees_between_backends(min_acceleration_curve, layout, dtype):
    curve = min_acceleration_curve
    t = np.concatenate([np.linspace(*curve.domain, 3001), np.random.default_rng(3).uniform(*curve.domain, 999)])

    def write():
        out = np.full((t.size, 16), np.nan, dtype=dtype)
        curve.write(t, out, **layout)
        return out
    assert_backends_agree(write, tol=1e-6 if dtype == np.float32 else TOL)
    # An independent check of the layout: the math-convention result is a rotation + translation.
    poses = under(BACKENDS[0], curve, t)
    np.testing.assert_allclose(np.swapaxes(poses[:, :3, :3], -1, -2) @ poses[:, :3, :3],
                               np.broadcast_to(np.eye(3), (t.size, 3, 3)), atol=1e-12)


# ----------------------------------------------------------------------
# Order-1 and order-2 rates of projected piecewise cubics (ppoly_rates).

@pytest.mark.parametrize("inverse", [False, True])
@pytest.mark.parametrize("frame", ["world", "body"])
@pytest.mark.parametrize("case", ["paper", "illW-unsorted", "many-keys", "reflected"])
def test_rates_agree_between_backends(case, frame, inverse):
    from scipy.interpolate import CubicSpline
    from glinterp.curve_derivatives import ppoly_rate_table, ppoly_rates
    rng = np.random.default_rng(21)
    W = W_ILL if case.startswith("illW") else np.eye(3)
    keys = random_rigid(rng, 400 if case == "many-keys" else 6, spread=0.5)
    values = keys[:, :3, :].reshape(len(keys), 12)
    if case == "paper":
        values = glinterp.PAPER_MATRICES[:, :3, :].reshape(4, 12)
    if case == "reflected":      # det < 0 everywhere (margin ~1): every sample from the SVD fallback
        blocks = values.reshape(-1, 3, 4).copy()
        blocks[:, :, :3] = blocks[:, :, :3] @ np.diag([2.0, 1.5, -0.5])
        values = blocks.reshape(-1, 12)
    spline = CubicSpline(np.linspace(0.0, 1.0, len(values)), values, bc_type="natural")
    t = np.linspace(0.0, 1.0, 6000)
    if case.endswith("unsorted"):
        t = rng.permutation(t)
    table = ppoly_rate_table(spline.c, W)
    results = both(ppoly_rates, spline.x, table, t, 2, frame=frame, inverse=inverse)
    for rates in results[1:]:
        for a, b in zip(results[0], rates):
            assert np.abs(a - b).max() <= 1e-12 * max(np.abs(a).max(), 1.0)


def test_rates_on_the_singular_set_raise_the_same_error_under_both_backends():
    from glinterp.curve_derivatives import ppoly_rate_table, ppoly_rates
    from scipy.interpolate import CubicSpline
    # The linear midpoint of rotations 180 degrees apart is rank-deficient: no derivative there.
    values = np.stack([np.eye(4), glinterp.rotation(180, 0, 0, 1)])[:, :3, :].reshape(2, 12)
    spline = CubicSpline([0.0, 1.0], values, bc_type="natural")
    table = ppoly_rate_table(spline.c, np.eye(3))
    for backend in BACKENDS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", glinterp.ProjectionWarning)
            with pytest.raises(glinterp.GlinterpError, match="lies on the singular set of the projection"):
                under(backend, ppoly_rates, spline.x, table, np.linspace(0.0, 1.0, 201), 1)


def test_closed_min_acceleration_loop_agrees_between_backends():
    from glinterp.min_acceleration import MinAccelerationCurve
    times = glinterp.paper_interpolator().times
    curve = MinAccelerationCurve(times, glinterp.PAPER_MATRICES, period=float(times[-1]) + 0.4)
    t = np.concatenate([np.linspace(*curve.domain, 2001), np.linspace(-3.0, 5.0, 999)])   # wraps
    assert_backends_agree(curve, t)


@pytest.mark.parametrize("order", [1, 2])
def test_rates_of_newton_rejected_samples_do_not_depend_on_the_call(order):
    # Where the curve comes near the projection's singular set, the compiled kernels'
    # Newton iteration rejects some samples that the numpy path's accepts (these keys:
    # 32 of 200,001 over the domain [0, 1]), and the kernels recompute those together by the
    # numpy path: whatever their number (the call's, each worker's piece's), every
    # sample must get the bits it gets alone.
    rng = np.random.default_rng(2)
    keys = np.tile(np.eye(4), (12, 1, 1))
    keys[:, :3, :3] = Rotation.from_rotvec(rng.normal(size=(12, 3)) * 2.0).as_matrix()
    keys[:, :3, 3] = rng.normal(size=(12, 3))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", glinterp.ProjectionWarning)
        interp = glinterp.Interpolator("natural", keys=keys)
        # Around the curve's one singular interval, [0.4071, 0.4104], where those 32 lie
        # (in 3 of them the bits differed before numpy's one-matrix sums were fixed).
        (interval,) = interp.singular_intervals
        assert 0.4065 < interval.start < interval.stop < 0.411
        t = np.random.default_rng(order).permutation(np.linspace(0.4065, 0.411, 2000))
        for backend in BACKENDS:
            whole = under(backend, interp, t, order=order)
            assert np.isfinite(whole).all()
            for workers in (2, 3):
                assert np.array_equal(under(backend, interp, t, order=order, workers=workers), whole)
            if backend == "numba":        # each sample on its own (the numpy path's rates come from runs)
                alone = np.concatenate([under(backend, interp, t[i:i + 1], order=order) for i in range(t.size)])
                assert np.array_equal(alone, whole)
