#!/usr/bin/env python
"""glinterp speed, side by side with the straightforward numpy/scipy pipelines.

    python benchmarks/bench.py            # full run, ~1.5 minutes
    python benchmarks/bench.py --quick    # ~10 s, smaller sizes, fewer repeats
    python benchmarks/bench.py --json out.json   # also save the numbers (benchmarks/plot.py)
    python benchmarks/bench.py --backends numpy  # only these backends (default: every available one)

Every number is the best of several repeats, measured in this run, on one
core: BLAS is pinned to one thread before numpy loads (the targets are per
core; on a shared 2-core machine a second BLAS thread mostly adds noise).
The CPU is printed first, and again with the results.
Before anything is timed, each fast path is checked against its reference
(max |difference| <= 1e-10).

Every glinterp figure is measured under each available evaluation backend
(``numba``: the ``fast`` extra's compiled kernels; ``numpy``), switched with
``glinterp.backends.use_backend`` inside this one run, so every ratio compares
numbers of the same run. The write floor is the cost of a fresh
``np.empty((n, 4, 4))`` filled once: what any writer of n poses pays at least.
``workers=`` scaling, unsorted ``t``, the order-1 derivatives (when the
Interpolator has them), the float32 layout and the numba compile time of a
first call (fresh cache, in a child process) are reported too, with the load
average when the run started and ended (the machine is shared).

Peers:
- naive: the scipy curve of the same method on the 12 entries of the 3x4
  blocks (CubicSpline(bc_type="natural"), the cardinal CubicHermiteSpline,
  BPoly for Bezier), then batched np.linalg.svd with the determinant fix;
- slerp: scipy.spatial.transform.Slerp on the rotations plus np.interp on the
  positions, for the same keys and times (no spline, no projection);
- RotationSpline: scipy.spatial.transform.RotationSpline (C2 on SO(3)) plus a
  natural CubicSpline on the positions;
- pyrr (full mode only): one quaternion slerp per pose in a Python loop, on a
  few thousand poses;
- the viewer's frame (upload, draw, read back through EGL) of 10,000 sample
  cubes, against the paper's 11 cubes in the same run (needs the viewer extra).
"""

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import platform  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy.interpolate import BPoly, CubicHermiteSpline, CubicSpline  # noqa: E402
from scipy.spatial.transform import Rotation, RotationSpline, Slerp  # noqa: E402

from cpu import cpu_name  # noqa: E402  (benchmarks/cpu.py, beside this script)
import glinterp  # noqa: E402
from glinterp.backends import numba_available, use_backend  # noqa: E402

AMBIENT = ("natural", "cardinal", "bezier")
AGREEMENT = 1e-10
# The methods with a scipy peer built the same way (the naive pipeline, or Slerp for
# the geodesic). min_acceleration has no such peer: benchmarks/min_acceleration_build.py
# times its build and its sampling against the natural method in one run.
TIMED_METHODS = ("natural", "cardinal", "bezier", "geodesic")
FRAME_MS = 1000.0 / 60.0
# The bound for a viewer frame of 10,000 cubes on a software renderer (Mesa's
# llvmpipe, on one shared core); a GPU draws it in about a millisecond.
SOFTWARE_FRAME_LIMIT_MS = 2000.0


# ----------------------------------------------------------------------------
# Timing

# Seconds of extra repeats per measurement (--quick lowers it).
BUDGET_S = 0.3


def best_ms(function, repeats, budget_s=None, max_repeats=40):
    """Best wall time of ``function()`` in ms: at least ``repeats`` runs, and more
    (up to ``max_repeats``) while within ``budget_s``. Other processes on a shared
    machine only ever add time, so the minimum is the least noisy estimate."""
    budget_s = BUDGET_S if budget_s is None else budget_s
    best = np.inf
    start = time.perf_counter()
    count = 0
    while count < repeats or (count < max_repeats and time.perf_counter() - start < budget_s):
        t0 = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - t0)
        count += 1
    return best * 1e3


def repeats_for(n):
    return 7 if n <= 100_000 else 3


# ----------------------------------------------------------------------------
# Keys and the reference pipelines

def smooth_keys(count, seed=0, step=0.8):
    """``count`` rigid keys, each turned ~``step`` rad from the previous one."""
    rng = np.random.default_rng(seed)
    turns = Rotation.from_rotvec(rng.normal(0, step / np.sqrt(3), (count, 3))).as_matrix()
    keys = np.zeros((count, 4, 4))
    rotation = np.eye(3)
    for k in range(count):
        rotation = rotation @ turns[k]
        keys[k, :3, :3] = rotation
    keys[:, :3, :3] = Rotation.from_matrix(keys[:, :3, :3]).as_matrix()   # re-orthonormalize
    keys[:, :3, 3] = np.cumsum(rng.normal(0, 1, (count, 3)), axis=0)
    keys[:, 3, 3] = 1.0
    return keys


def interpolator(method, keys=None):
    if keys is None:
        return glinterp.paper_interpolator(method)
    return glinterp.Interpolator(method, keys=keys)


def scipy_curve(method, interp):
    """The scipy construction of the same ambient curve, on the 12 entries."""
    knots, values = interp.times, interp.keys[:, :3, :].reshape(len(interp), 12)
    if method == "natural":
        return CubicSpline(knots, values, bc_type="natural")
    if method == "cardinal":
        slopes = (1 - interp.tension) * (values[2:] - values[:-2]) / (knots[2:] - knots[:-2])[:, None]
        return CubicHermiteSpline(knots[1:-1], values[1:-1], slopes)
    return BPoly(values[:, None, :], [knots[0], knots[-1]])


def naive_pipeline(method, interp, n):
    """scipy curve on the entries + batched np.linalg.svd with the determinant fix."""
    t = np.linspace(*interp.domain, n)
    entries = scipy_curve(method, interp)(t).reshape(n, 3, 4)
    U, _, Vt = np.linalg.svd(entries[:, :, :3])
    d = np.sign(np.linalg.det(U @ Vt))
    U[:, :, 2] *= d[:, None]
    out = np.zeros((n, 4, 4))
    out[:, :3, :3] = U @ Vt
    out[:, :3, 3] = entries[:, :, 3]
    out[:, 3, 3] = 1.0
    return out


def slerp_pipeline(interp, n):
    """scipy Slerp on the rotations + np.interp on the positions, same keys and times."""
    keys, knots = interp.keys, interp.times
    t = np.linspace(knots[0], knots[-1], n)
    out = np.zeros((n, 4, 4))
    out[:, :3, :3] = Slerp(knots, Rotation.from_matrix(keys[:, :3, :3]))(t).as_matrix()
    for axis in range(3):
        out[:, axis, 3] = np.interp(t, knots, keys[:, axis, 3])
    out[:, 3, 3] = 1.0
    return out


def rotation_spline_pipeline(interp, n):
    """scipy RotationSpline on the rotations + a natural CubicSpline on the positions."""
    keys, knots = interp.keys, interp.times
    t = np.linspace(knots[0], knots[-1], n)
    out = np.zeros((n, 4, 4))
    out[:, :3, :3] = RotationSpline(knots, Rotation.from_matrix(keys[:, :3, :3]))(t).as_matrix()
    out[:, :3, 3] = CubicSpline(knots, keys[:, :3, 3], bc_type="natural")(t)
    out[:, 3, 3] = 1.0
    return out


def write_floor(n):
    """A fresh (n, 4, 4) float64 array filled once: the least any writer of n poses pays."""
    out = np.empty((n, 4, 4))
    out.fill(1.0)
    return out


def pyrr_poses_per_second(interp, n=2000):
    """Per-pose quaternion slerp with pyrr in a Python loop (what per-call APIs cost)."""
    try:
        from pyrr import quaternion
    except ImportError:
        return None
    keys, knots = interp.keys, interp.times
    quats = Rotation.from_matrix(keys[:, :3, :3]).as_quat()          # x, y, z, w like pyrr
    t = np.linspace(knots[0], knots[-1], n)
    segment = np.clip(np.searchsorted(knots, t, side="right") - 1, 0, len(knots) - 2)
    u = (t - knots[segment]) / (knots[segment + 1] - knots[segment])

    def run():
        out = np.zeros((n, 4, 4))
        for i in range(n):
            k = segment[i]
            q = quaternion.slerp(quats[k], quats[k + 1], u[i])
            out[i, :3, :3] = Rotation.from_quat(q).as_matrix()
            out[i, :3, 3] = keys[k, :3, 3] + u[i] * (keys[k + 1, :3, 3] - keys[k, :3, 3])
            out[i, 3, 3] = 1.0
        return out
    return n / (best_ms(run, 2) / 1e3)


def check_agreement(method, interp, n):
    """Fast path vs its reference, before timing anything: max |difference|."""
    reference = slerp_pipeline(interp, n) if method == "geodesic" else naive_pipeline(method, interp, n)
    error = float(np.abs(interp.sample(n) - reference).max())
    gl_error = float(np.abs(interp.getGLInterpolation(n)
                            - np.swapaxes(reference, -1, -2).reshape(n, 16)).max())
    worst = max(error, gl_error)
    if not worst <= AGREEMENT:
        raise SystemExit(f"{method}: fast path differs from the reference by {worst:.3g} "
                         f"> {AGREEMENT:g}; not timing a wrong answer")
    return worst


# ----------------------------------------------------------------------------
# The measurements

def main_table(sizes, rounds, backends):
    """backend x method x N: glinterp sample(n) vs naive and slerp, same keys (the paper's four).

    The table is measured ``rounds`` times and each entry keeps its minimum:
    on a shared machine a burst of load then spoils one round of an entry,
    not the entry (nor a ratio).
    """
    interps = {method: interpolator(method) for method in TIMED_METHODS}
    for interp in interps.values():
        interp.sample(2)                                       # build once, outside the timing
    best = {}

    def keep(key, ms):
        best[key] = min(best.get(key, np.inf), ms)
    for round_ in range(rounds):
        # Later rounds skip the largest size: its runs are long enough to average
        # out short bursts of load, and they would double the benchmark's time.
        for n in (sizes if round_ == 0 else [n for n in sizes if n < 1_000_000]):
            keep(("slerp", n), best_ms(lambda: slerp_pipeline(interps["natural"], n), repeats_for(n)))
            for method, interp in interps.items():
                for backend in backends:
                    use_backend(backend)
                    keep((backend, method, n), best_ms(lambda: interp.sample(n), repeats_for(n)))
                if method in AMBIENT:
                    keep((method, "naive", n),
                         best_ms(lambda: naive_pipeline(method, interp, n), repeats_for(n)))
    use_backend(None)
    return [dict(backend=backend, method=method, n=n, ms=best[(backend, method, n)],
                 naive_ms=best.get((method, "naive", n)), slerp_ms=best[("slerp", n)])
            for n in sizes for method in TIMED_METHODS for backend in backends]


def fast_paths(n, backends, rounds):
    """At ``n`` poses, per backend: the paths the issue's targets name, next to the
    write floor and the peers, each entry the minimum over ``rounds`` rounds."""
    natural = interpolator("natural")
    geodesic = interpolator("geodesic")
    natural.sample(2)
    geodesic.sample(2)
    t_sorted = np.linspace(*natural.domain, n)
    t_unsorted = np.random.default_rng(0).permutation(t_sorted)
    has_order = "order" in natural.sample.__code__.co_varnames
    best = {}

    def keep(key, function, repeats=7):
        best[key] = min(best.get(key, np.inf), best_ms(function, repeats))
    for _ in range(rounds):
        keep("floor", lambda: write_floor(n))
        keep("naive", lambda: naive_pipeline("natural", natural, n))
        keep("slerp", lambda: slerp_pipeline(natural, n))
        keep("rotation_spline", lambda: rotation_spline_pipeline(natural, n))
        for backend in backends:
            use_backend(backend)
            keep((backend, "natural"), lambda: natural.sample(n))
            keep((backend, "sorted_t"), lambda: natural(t_sorted))
            keep((backend, "unsorted_t"), lambda: natural(t_unsorted))
            keep((backend, "geodesic"), lambda: geodesic.sample(n))
            keep((backend, "gl64"), lambda: natural.getGLInterpolation(n))
            keep((backend, "gl32"), lambda: natural.getGLInterpolation(n, dtype=np.float32))
            if has_order:
                keep((backend, "order1"), lambda: natural.sample(n, order=1))
    use_backend(None)
    return {" ".join(key) if isinstance(key, tuple) else key: ms for key, ms in best.items()}


def parallel_write_floor(n, workers):
    """The write floor of :func:`write_floor` with ``workers`` threads, each filling its
    share of one fresh array: what memory allows ``workers`` cores at best."""
    from concurrent.futures import ThreadPoolExecutor
    with ThreadPoolExecutor(workers) as pool:
        def fill():
            out = np.empty((n, 4, 4))
            bounds = np.linspace(0, n, workers + 1).astype(int)
            list(pool.map(lambda p: out[bounds[p]:bounds[p + 1]].fill(1.0), range(workers)))
            return out
        return best_ms(fill, 5)


def workers_scaling(n, backends, counts=(1, 2)):
    """sample(n, workers=w) per backend: the speed-up of all cores (results identical),
    next to the write floor with as many threads."""
    interp = interpolator("natural")
    interp.sample(2)
    rows = [dict(backend="floor", workers=workers, n=n, ms=parallel_write_floor(n, workers))
            for workers in counts]
    for backend in backends:
        use_backend(backend)
        reference = interp.sample(n)
        for workers in counts:
            if not np.array_equal(interp.sample(n, workers=workers), reference):
                raise SystemExit(f"{backend}: workers={workers} changed the result")
            rows.append(dict(backend=backend, workers=workers, n=n,
                             ms=best_ms(lambda: interp.sample(n, workers=workers), 9)))
    use_backend(None)
    return rows


def n_scaling(sizes, backends):
    """Natural sample(n) per backend from 10^3 to 10^7 poses: ns per pose."""
    interp = interpolator("natural")
    interp.sample(2)
    rows = []
    for backend in backends:
        use_backend(backend)
        for n in sizes:
            ms = best_ms(lambda: interp.sample(n), repeats_for(n), max_repeats=40 if n < 10**6 else 3)
            rows.append(dict(backend=backend, n=n, ms=ms, ns_per_pose=ms / n * 1e6))
    use_backend(None)
    return rows


COMPILE_CHILD = """
import time
start = time.perf_counter()
import numpy as np, glinterp
glinterp.backends.use_backend("numba")
imported = time.perf_counter()
for method in glinterp.METHODS:
    glinterp.paper_interpolator(method).sample(10)
glinterp.paper_interpolator().getGLInterpolation(10, dtype=np.float32)
glinterp.project_so3(np.tile(np.eye(3), (100, 1, 1)))
print(imported - start, time.perf_counter() - imported)
"""


IMPORT_CHILD = """
import time
import numpy, scipy.interpolate, scipy.spatial.transform
start = time.perf_counter()
import glinterp
print(time.perf_counter() - start)
"""


def import_time(runs=5):
    """``import glinterp`` in a fresh process (numpy and scipy already imported, as in any
    program that uses them): the best of ``runs``."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [os.path.dirname(os.path.dirname(glinterp.__file__)), os.environ.get("PYTHONPATH", "")]))
    return min(float(subprocess.run([sys.executable, "-c", IMPORT_CHILD], capture_output=True, text=True,
                                    env=env, check=True).stdout) for _ in range(runs))


def compile_time():
    """First numba call in a fresh process: with an empty cache (the once-per-install
    compile) and again with the cache it left (every later process)."""
    if not numba_available():
        return None
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, PYTHONPATH=os.pathsep.join(
            [os.path.dirname(os.path.dirname(glinterp.__file__)), os.environ.get("PYTHONPATH", "")]))
        seconds = []
        for _ in range(2):
            out = subprocess.run([sys.executable, "-c", COMPILE_CHILD], capture_output=True, text=True,
                                 env=env, check=True)
            seconds.append(float(out.stdout.split()[1]))
    return dict(first_s=seconds[0], cached_s=seconds[1])


def k_scaling(counts, bezier_counts, n, backends):
    """sample(n) time vs the number of keys, per backend (precompute excluded, reported apart),
    and the same n samples in random order (``interp(t)``; not for Bezier)."""
    rows = []
    for count in sorted(set(counts) | set(bezier_counts)):
        keys = smooth_keys(count, seed=count)
        for method in TIMED_METHODS:
            if method == "bezier" and count not in bezier_counts:
                continue
            if method != "bezier" and count not in counts:
                continue
            if count < glinterp.interpolator.MIN_KEYS[method]:
                continue
            build_start = time.perf_counter()
            interp = interpolator(method, keys)
            interp.sample(2)
            build_ms = (time.perf_counter() - build_start) * 1e3
            shuffled = np.random.default_rng(count).permutation(np.linspace(*interp.domain, n))
            for backend in backends:
                use_backend(backend)
                ms = best_ms(lambda: interp.sample(n), 5)
                unsorted_ms = best_ms(lambda: interp(shuffled), 5) if method != "bezier" else None
                rows.append(dict(backend=backend, method=method, keys=count, n=n, ms=ms,
                                 unsorted_ms=unsorted_ms, build_ms=build_ms))
    use_backend(None)
    return rows


def peak_memory(n):
    """tracemalloc peak of sample(n) and getGLInterpolation(n, float32) vs their outputs."""
    rows = []
    interp = interpolator("natural")
    interp.sample(2)
    for label, call, itemsize, width in (
            ("sample (n,4,4) float64", lambda: interp.sample(n), 8, 16),
            ("getGLInterpolation float32", lambda: interp.getGLInterpolation(n, dtype=np.float32), 4, 16),
            ("naive pipeline (natural)", lambda: naive_pipeline("natural", interp, n), 8, 16)):
        tracemalloc.start()
        result = call()
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
        del result
        output = n * width * itemsize
        rows.append(dict(what=label, n=n, peak_mb=peak / 2**20, output_mb=output / 2**20,
                         ratio=peak / output))
    return rows


def gl_table(n):
    interp = interpolator("natural")
    interp.sample(2)
    return dict(
        n=n,
        sample_ms=best_ms(lambda: interp.sample(n), 7),
        gl64_ms=best_ms(lambda: interp.getGLInterpolation(n), 7),
        gl32_ms=best_ms(lambda: interp.getGLInterpolation(n, dtype=np.float32), 7),
    )


def frame_budget(n=10_000):
    """Key edit -> rebuild the curve, re-sample n poses as float32 and upload to the GPU."""
    try:
        import moderngl
        ctx = moderngl.create_standalone_context(backend="egl")
    except Exception as exc:   # no libEGL / Mesa here
        return dict(n=n, skipped=f"no EGL context ({exc})")
    try:
        interp = interpolator("natural")
        buffer = ctx.buffer(reserve=n * 16 * 4)

        def edit_resample_upload():
            interp.W = interp.W                    # any setting change rebuilds the curve
            buffer.write(interp.getGLInterpolation(n, dtype=np.float32))
            ctx.finish()
        ms = best_ms(edit_resample_upload, 15)
        upload_ms = best_ms(lambda: (buffer.write(np.zeros((n, 16), np.float32)), ctx.finish()), 15)
        renderer = ctx.info.get("GL_RENDERER", "?")
    finally:
        ctx.release()
    return dict(n=n, ms=ms, upload_ms=upload_ms, renderer=renderer)


def viewer_frame(n=10_000, size=(640, 480)):
    """The viewer's frame, headless: upload the geometry, draw, read the pixels back,
    for ``n`` sample cubes and for the paper's 11 (the baseline of the same run)."""
    try:
        from glinterp.viewer.app import ViewerApp
        from glinterp.viewer.geometry import DEFAULT_SAMPLES, Settings
        from glinterp.viewer.headless import create_context
        from glinterp.viewer.scene import paper_scene
        from glinterp.viewer.targets import Offscreen
        ctx = create_context()
    except Exception as exc:   # no viewer extra, no libEGL / Mesa here
        return dict(n=n, skipped=f"{type(exc).__name__}: {exc}")
    try:
        rows = {}
        for samples in (DEFAULT_SAMPLES, n):
            app = ViewerApp(ctx, paper_scene(), Settings(samples))
            app.update(size[0] / size[1])
            target = Offscreen(ctx, size)

            def frame():
                app.renderer.upload(app.geometry)
                app.read(target)
            frame()                                 # compile and warm up outside the timing
            rows[samples] = best_ms(frame, 5)
            target.release()
            app.release()
        renderer = ctx.info.get("GL_RENDERER", "?")
    finally:
        ctx.release()
    return dict(n=n, size=list(size), baseline_samples=DEFAULT_SAMPLES, baseline_ms=rows[DEFAULT_SAMPLES],
                ms=rows[n], renderer=renderer)


# ----------------------------------------------------------------------------
# Reporting

def machine():
    return dict(cpu=cpu_name(), cores=os.cpu_count(), python=platform.python_version(),
                load=list(os.getloadavg()), numba=_numba_version(),
                numpy=np.__version__, scipy=scipy.__version__, glinterp=glinterp.__version__,
                blas_threads=os.environ.get("OPENBLAS_NUM_THREADS"),
                openblas_coretype=os.environ.get("OPENBLAS_CORETYPE"))


def _numba_version():
    if not numba_available():
        return None
    import numba
    return numba.__version__


def verdict(ok):
    return "met" if ok else "NOT met"


def print_report(results):
    m = results["machine"]
    print(f"machine: {m['cpu']}, {m['cores']} cores (BLAS threads: {m['blas_threads']}; "
          f"OPENBLAS_CORETYPE={m['openblas_coretype']}), Python {m['python']}, "
          f"numpy {m['numpy']}, scipy {m['scipy']}, numba {m['numba']}, glinterp {m['glinterp']}")
    print(f"load average (1, 5, 15 min) at the start: {', '.join(f'{x:.2f}' for x in m['load'])}; "
          f"at the end: {', '.join(f'{x:.2f}' for x in results['load_at_end'])}")
    print("agreement with the reference before timing (max |diff|): "
          + ", ".join(f"{k} {v:.1e}" for k, v in results["agreement"].items()))
    print()
    print("sample(n), the paper's four keys: glinterp (per backend) vs naive (scipy curve + batched SVD) "
          "and scipy Slerp + np.interp")
    print(f"{'backend':7} {'method':9} {'n':>9} {'ms':>9} {'poses/s':>10} {'naive ms':>9} {'x naive':>8} "
          f"{'slerp ms':>9} {'x slerp':>8}")
    for r in results["main"]:
        naive = f"{r['naive_ms']:9.2f} {r['ms'] / r['naive_ms']:8.3f}" if r["naive_ms"] else f"{'-':>9} {'-':>8}"
        print(f"{r['backend']:7} {r['method']:9} {r['n']:9d} {r['ms']:9.2f} {r['n'] / r['ms'] * 1e3:10.3g} "
              f"{naive} {r['slerp_ms']:9.2f} {r['ms'] / r['slerp_ms']:8.3f}")
    if results.get("pyrr_poses_per_s"):
        print(f"pyrr, one quaternion slerp per pose in a loop: {results['pyrr_poses_per_s']:.3g} poses/s")
    print()
    print("targets at n = 100,000 (ratios measured above, same run):")
    for r in results["main"]:
        if r["n"] != 100_000:
            continue
        limit = 0.03 if r["backend"] == "numba" else 0.1
        if r["method"] in AMBIENT:
            a, b = r["ms"] / r["naive_ms"], r["ms"] / r["slerp_ms"]
            print(f"  {r['backend']:7} {r['method']:9} {a:.3f}x naive (<= {limit}: {verdict(a <= limit)}), "
                  f"{b:.3f}x slerp (<= 0.5: {verdict(b <= 0.5)})")
        else:
            b = r["ms"] / r["slerp_ms"]
            print(f"  {r['backend']:7} {r['method']:9} {b:.3f}x slerp (<= 0.5: {verdict(b <= 0.5)})")
    print_fast_paths(results)
    print()
    print("N scaling (natural sample(n)): time per pose should stay flat")
    for r in results["n"]:
        print(f"  {r['backend']:7} n = {r['n']:>11,}: {r['ms']:10.2f} ms {r['ns_per_pose']:7.1f} ns/pose")
    print()
    print(f"K scaling: sample({results['k'][0]['n']:,}) vs number of keys "
          "(build = curve precompute, once per key set)")
    print(f"  {'backend':7} {'method':9} {'keys':>6} {'ms':>9} {'unsorted':>9} {'build ms':>9}")
    for r in results["k"]:
        unsorted = r.get("unsorted_ms")
        unsorted = f"{unsorted:9.2f}" if unsorted is not None else f"{'-':>9}"
        print(f"  {r['backend']:7} {r['method']:9} {r['keys']:6d} {r['ms']:9.2f} {unsorted} {r['build_ms']:9.2f}")
    print("  (Bezier is one polynomial of degree K-1 through all keys: O(K) per sample by "
          "definition, so it is measured for small K only.)")
    print()
    print("peak memory (tracemalloc) vs the output array:")
    for r in results["memory"]:
        print(f"  {r['what']:28} n = {r['n']:,}: peak {r['peak_mb']:7.1f} MB, output "
              f"{r['output_mb']:6.1f} MB, ratio {r['ratio']:.2f}"
              + (f" (<= 3: {verdict(r['ratio'] <= 3)})" if "naive" not in r["what"] else ""))
    print()
    g = results["gl"]
    print(f"getGLInterpolation at n = {g['n']:,}: float64 {g['gl64_ms']:.2f} ms, float32 "
          f"{g['gl32_ms']:.2f} ms, sample {g['sample_ms']:.2f} ms "
          f"(same speed: {verdict(max(g['gl64_ms'], g['gl32_ms']) <= 1.25 * g['sample_ms'])})")
    f = results["frame"]
    if "skipped" in f:
        print(f"60 Hz frame: skipped, {f['skipped']}")
    else:
        print(f"60 Hz frame: rebuild + getGLInterpolation({f['n']:,}, float32) + buffer.write "
              f"+ finish on {f['renderer']}: {f['ms']:.2f} ms of {FRAME_MS:.1f} ms "
              f"({verdict(f['ms'] <= FRAME_MS)}; the upload alone {f['upload_ms']:.2f} ms)")
    v = results.get("viewer")
    if v is None or "skipped" in v:
        print(f"viewer frame: skipped, {v['skipped'] if v else 'not measured'}")
    else:
        print(f"viewer frame (upload + draw + read back, {v['size'][0]}x{v['size'][1]}, {v['renderer']}): "
              f"{v['n']:,} cubes {v['ms']:.1f} ms, {v['baseline_samples']} cubes {v['baseline_ms']:.1f} ms "
              f"({v['ms'] / v['baseline_ms']:.1f}x; <= {SOFTWARE_FRAME_LIMIT_MS:.0f} ms on a software "
              f"renderer: {verdict(v['ms'] <= SOFTWARE_FRAME_LIMIT_MS)})")


def print_fast_paths(results):
    f = results["fast"]
    n = results["fast_n"]
    print()
    print(f"the write floor and the peers at n = {n:,} (natural, the paper's keys; same run):")
    print(f"  write floor (fresh np.empty((n, 4, 4)) filled once) {f['floor']:8.2f} ms")
    print(f"  naive CubicSpline + batched SVD                     {f['naive']:8.2f} ms")
    print(f"  scipy Slerp + np.interp                             {f['slerp']:8.2f} ms")
    print(f"  scipy RotationSpline + CubicSpline                  {f['rotation_spline']:8.2f} ms")
    for backend in results["backends"]:
        def ms(path):
            return f.get(f"{backend} {path}")
        limit = 0.03 if backend == "numba" else 0.1
        print(f"  {backend}:")
        print(f"    natural sample      {ms('natural'):8.2f} ms  {ms('natural') / f['naive']:.3f}x naive "
              f"(<= {limit}: {verdict(ms('natural') <= limit * f['naive'])}), "
              f"{ms('natural') / f['floor']:.1f}x the write floor"
              + (f" (<= 5: {verdict(ms('natural') <= 5 * f['floor'])})" if backend == "numba" else "")
              + f", {ms('natural') / f['rotation_spline']:.3f}x RotationSpline")
        print(f"    unsorted t          {ms('unsorted_t'):8.2f} ms  {ms('unsorted_t') / ms('sorted_t'):.2f}x "
              f"the same t sorted ({ms('sorted_t'):.2f} ms; <= 1.2: "
              f"{verdict(ms('unsorted_t') <= 1.2 * ms('sorted_t'))})")
        # The issue sets these three targets for the fast extra only ("with [fast], the
        # other paths"): the numpy path prints its ratios without a verdict.
        def target(text, met):
            return f" ({text}: {verdict(met)})" if backend == "numba" else ""
        print(f"    geodesic sample     {ms('geodesic'):8.2f} ms  {ms('geodesic') / ms('natural'):.2f}x natural"
              + target("<= 1", ms('geodesic') <= ms('natural')))
        print(f"    getGL float64       {ms('gl64'):8.2f} ms")
        print(f"    getGL float32       {ms('gl32'):8.2f} ms  {ms('gl32') / ms('gl64'):.2f}x float64"
              + target("<= 0.8", ms('gl32') <= 0.8 * ms('gl64')))
        if ms("order1") is not None:
            print(f"    order-1 sample      {ms('order1'):8.2f} ms  {ms('order1') / ms('natural'):.2f}x order 0"
                  + target("<= 2", ms('order1') <= 2 * ms('natural')))
        else:
            print("    order-1 sample      not measured (this Interpolator has no order=)")
    print()
    print("workers= (natural sample, results identical to workers=1, checked), and the write floor "
          "with as many threads:")
    rows = results["workers"]
    for r in rows:
        one = next(x["ms"] for x in rows if x["backend"] == r["backend"] and x["workers"] == 1)
        print(f"  {r['backend']:7} workers={r['workers']} n = {r['n']:,}: {r['ms']:8.2f} ms, "
              f"speed-up {one / r['ms']:.2f}x" + (f" (>= 1.7: {verdict(one / r['ms'] >= 1.7)})"
                                                  if r["workers"] == 2 and r["backend"] != "floor" else ""))
    if results.get("import_s") is not None:
        print(f"import glinterp (fresh process, numpy and scipy loaded; best of 5): "
              f"{results['import_s']:.3f} s (<= 0.3: {verdict(results['import_s'] <= 0.3)}; numba not imported)")
    c = results.get("compile")
    if c:
        print(f"numba first call (compile, fresh cache, every method + float32 + projection): "
              f"{c['first_s']:.1f} s; with the cache it left: {c['cached_s']:.2f} s")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes, fewer repeats, ~10 s")
    parser.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    parser.add_argument("--backends", nargs="+", choices=["numba", "numpy"],
                        default=["numba", "numpy"] if numba_available() else ["numpy"])
    args = parser.parse_args(argv)
    backends = args.backends
    started = time.perf_counter()
    print(f"CPU: {machine()['cpu']}", flush=True)
    if args.quick:
        global BUDGET_S
        BUDGET_S = 0.1
        sizes, counts, bezier_counts, memory_n = [1_000, 10_000, 100_000], [2, 10, 100, 1000], [2, 4, 16], 200_000
        n_sizes, workers_n = [1_000, 10_000, 100_000, 1_000_000], 300_000
    else:
        sizes = [1_000, 3_000, 10_000, 30_000, 100_000, 300_000, 1_000_000]
        counts, bezier_counts, memory_n = [2, 4, 10, 100, 1000, 10_000], [2, 4, 8, 16, 32, 64], 1_000_000
        n_sizes, workers_n = [1_000, 10_000, 100_000, 1_000_000, 10_000_000], 1_000_000
    results = dict(machine=machine(), quick=args.quick, backends=backends)
    results["import_s"] = import_time()
    results["compile"] = compile_time() if "numba" in backends else None
    agreement = {}
    for backend in backends:
        use_backend(backend)
        for method in TIMED_METHODS:
            agreement[f"{backend} {method}"] = check_agreement(method, interpolator(method), 20_001)
        for count in (2, 1000):
            check_agreement("natural", interpolator("natural", smooth_keys(count, seed=count)), 20_001)
    use_backend(None)
    results["agreement"] = agreement
    results["main"] = main_table(sizes, rounds=2 if args.quick else 3, backends=backends)
    results["fast_n"] = 100_000
    results["fast"] = fast_paths(100_000, backends, rounds=2 if args.quick else 3)
    results["workers"] = workers_scaling(workers_n, backends)
    results["n"] = n_scaling(n_sizes, backends)
    results["pyrr_poses_per_s"] = None if args.quick else pyrr_poses_per_second(interpolator("natural"))
    results["k"] = k_scaling(counts, bezier_counts, 100_000, backends)
    results["memory"] = peak_memory(memory_n)
    results["gl"] = gl_table(100_000)
    results["frame"] = frame_budget()
    results["viewer"] = viewer_frame()
    results["seconds"] = time.perf_counter() - started
    results["load_at_end"] = list(os.getloadavg())
    print_report(results)
    print(f"\n(benchmark ran in {results['seconds']:.0f} s)")
    if args.json:
        with open(args.json, "w") as out:
            json.dump(results, out, indent=1)


if __name__ == "__main__":
    main()
