#!/usr/bin/env python
"""glinterp speed, side by side with the straightforward numpy/scipy pipelines.

    python benchmarks/bench.py            # full run, ~1.5 minutes
    python benchmarks/bench.py --quick    # ~10 s, smaller sizes, fewer repeats
    python benchmarks/bench.py --json out.json   # also save the numbers (benchmarks/plot.py)

Every number is the best of several repeats, measured in this run, on one
core: BLAS is pinned to one thread before numpy loads (the targets are per
core; on a shared 2-core machine a second BLAS thread mostly adds noise).
The CPU is printed first, and again with the results.
Before anything is timed, each fast path is checked against its reference
(max |difference| <= 1e-10).

Peers:
- naive: the scipy curve of the same method on the 12 entries of the 3x4
  blocks (CubicSpline(bc_type="natural"), the cardinal CubicHermiteSpline,
  BPoly for Bezier), then batched np.linalg.svd with the determinant fix;
- slerp: scipy.spatial.transform.Slerp on the rotations plus np.interp on the
  positions, for the same keys and times (no spline, no projection);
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
import time  # noqa: E402
import tracemalloc  # noqa: E402

import numpy as np  # noqa: E402
import scipy  # noqa: E402
from scipy.interpolate import BPoly, CubicHermiteSpline, CubicSpline  # noqa: E402
from scipy.spatial.transform import Rotation, Slerp  # noqa: E402

import glinterp  # noqa: E402

AMBIENT = ("natural", "cardinal", "bezier")
AGREEMENT = 1e-10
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

def main_table(sizes, rounds):
    """method x N: glinterp sample(n) vs naive and slerp, same keys (the paper's four).

    The table is measured ``rounds`` times and each entry keeps its minimum:
    on a shared machine a burst of load then spoils one round of an entry,
    not the entry (nor a ratio).
    """
    interps = {method: interpolator(method) for method in glinterp.METHODS}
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
                keep((method, n), best_ms(lambda: interp.sample(n), repeats_for(n)))
                if method in AMBIENT:
                    keep((method, "naive", n),
                         best_ms(lambda: naive_pipeline(method, interp, n), repeats_for(n)))
    return [dict(method=method, n=n, ms=best[(method, n)], naive_ms=best.get((method, "naive", n)),
                 slerp_ms=best[("slerp", n)])
            for n in sizes for method in glinterp.METHODS]


def k_scaling(counts, bezier_counts, n):
    """sample(n) time vs the number of keys (precompute excluded, reported apart)."""
    rows = []
    for count in sorted(set(counts) | set(bezier_counts)):
        keys = smooth_keys(count, seed=count)
        for method in glinterp.METHODS:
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
            ms = best_ms(lambda: interp.sample(n), 5)
            rows.append(dict(method=method, keys=count, n=n, ms=ms, build_ms=build_ms))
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
    model = platform.processor() or "?"
    try:
        with open("/proc/cpuinfo") as info:
            for line in info:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return dict(cpu=model, cores=os.cpu_count(), python=platform.python_version(),
                numpy=np.__version__, scipy=scipy.__version__, glinterp=glinterp.__version__,
                blas_threads=os.environ.get("OPENBLAS_NUM_THREADS"),
                openblas_coretype=os.environ.get("OPENBLAS_CORETYPE"))


def verdict(ok):
    return "met" if ok else "NOT met"


def print_report(results):
    m = results["machine"]
    print(f"machine: {m['cpu']}, {m['cores']} cores (BLAS threads: {m['blas_threads']}; "
          f"OPENBLAS_CORETYPE={m['openblas_coretype']}), Python {m['python']}, "
          f"numpy {m['numpy']}, scipy {m['scipy']}, glinterp {m['glinterp']}")
    print("agreement with the reference before timing (max |diff|): "
          + ", ".join(f"{k} {v:.1e}" for k, v in results["agreement"].items()))
    print()
    print("sample(n), the paper's four keys: glinterp vs naive (scipy curve + batched SVD) "
          "and scipy Slerp + np.interp")
    print(f"{'method':9} {'n':>9} {'ms':>9} {'poses/s':>10} {'naive ms':>9} {'x naive':>8} "
          f"{'slerp ms':>9} {'x slerp':>8}")
    for r in results["main"]:
        naive = f"{r['naive_ms']:9.2f} {r['ms'] / r['naive_ms']:8.3f}" if r["naive_ms"] else f"{'-':>9} {'-':>8}"
        print(f"{r['method']:9} {r['n']:9d} {r['ms']:9.2f} {r['n'] / r['ms'] * 1e3:10.3g} {naive} "
              f"{r['slerp_ms']:9.2f} {r['ms'] / r['slerp_ms']:8.3f}")
    if results.get("pyrr_poses_per_s"):
        print(f"pyrr, one quaternion slerp per pose in a loop: {results['pyrr_poses_per_s']:.3g} poses/s")
    print()
    print("targets at n = 100,000 (ratios measured above, same run):")
    for r in results["main"]:
        if r["n"] != 100_000:
            continue
        if r["method"] in AMBIENT:
            a, b = r["ms"] / r["naive_ms"], r["ms"] / r["slerp_ms"]
            print(f"  {r['method']:9} {a:.3f}x naive (<= 0.1: {verdict(a <= 0.1)}), "
                  f"{b:.3f}x slerp (<= 0.5: {verdict(b <= 0.5)})")
        else:
            b = r["ms"] / r["slerp_ms"]
            print(f"  {r['method']:9} {b:.3f}x slerp (<= 0.5: {verdict(b <= 0.5)})")
    print()
    print("N scaling (natural): time per pose should stay flat")
    for r in results["main"]:
        if r["method"] == "natural":
            print(f"  n = {r['n']:>9,}: {r['ms'] / r['n'] * 1e6:7.1f} ns/pose")
    print()
    print(f"K scaling: sample({results['k'][0]['n']:,}) vs number of keys "
          "(build = curve precompute, once per key set)")
    print(f"  {'method':9} {'keys':>6} {'ms':>9} {'build ms':>9}")
    for r in results["k"]:
        print(f"  {r['method']:9} {r['keys']:6d} {r['ms']:9.2f} {r['build_ms']:9.2f}")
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


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="smaller sizes, fewer repeats, ~10 s")
    parser.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    args = parser.parse_args(argv)
    started = time.perf_counter()
    print(f"CPU: {machine()['cpu']}", flush=True)
    if args.quick:
        global BUDGET_S
        BUDGET_S = 0.1
        sizes, counts, bezier_counts, memory_n = [1_000, 10_000, 100_000], [2, 10, 100, 1000], [2, 4, 16], 200_000
    else:
        sizes = [1_000, 3_000, 10_000, 30_000, 100_000, 300_000, 1_000_000]
        counts, bezier_counts, memory_n = [2, 4, 10, 100, 1000, 10_000], [2, 4, 8, 16, 32, 64], 1_000_000
    results = dict(machine=machine(), quick=args.quick)
    results["agreement"] = {method: check_agreement(method, interpolator(method), 20_001)
                            for method in glinterp.METHODS}
    for count in (2, 1000):
        check_agreement("natural", interpolator("natural", smooth_keys(count, seed=count)), 20_001)
    results["main"] = main_table(sizes, rounds=2 if args.quick else 3)
    results["pyrr_poses_per_s"] = None if args.quick else pyrr_poses_per_second(interpolator("natural"))
    results["k"] = k_scaling(counts, bezier_counts, 100_000)
    results["memory"] = peak_memory(memory_n)
    results["gl"] = gl_table(100_000)
    results["frame"] = frame_budget()
    results["viewer"] = viewer_frame()
    results["seconds"] = time.perf_counter() - started
    print_report(results)
    print(f"\n(benchmark ran in {results['seconds']:.0f} s)")
    if args.json:
        with open(args.json, "w") as out:
            json.dump(results, out, indent=1)


if __name__ == "__main__":
    main()
