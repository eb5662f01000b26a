#!/usr/bin/env python
"""The numpy backend's speed targets, each against its baseline measured in the same run.

    python benchmarks/numpy_path.py              # ~1 minute
    python benchmarks/numpy_path.py --rounds 5   # more interleaved rounds on a busy machine
    (from a worktree: PYTHONPATH=. python benchmarks/numpy_path.py)

Everything runs under ``use_backend("numpy")`` (the path without the ``fast``
extra), BLAS pinned to one thread. Printed, with the CPU's name and the load
average at the start and the end (the machine may be shared):

1. natural ``sample(100000)`` on the paper's keys against the naive pipeline
   of ``benchmarks/bench.py`` (scipy ``CubicSpline`` on the 12 entries, then
   batched ``np.linalg.svd`` with the determinant fix); target <= 0.1x;
2. where its time goes, per stage: a ``cProfile`` of the real call (C
   functions not profiled, so the overhead is one hook per Python call),
   cumulative time in the curve rows (``rows_into``), the Newton polar
   iteration, the transposed write into the output (which includes its page
   faults), and the page faults alone (a fresh ``np.zeros((n, 4, 4))`` touched
   once per page, against the same touch on an array already in memory);
3. ``interp(t)`` on the same ``t`` shuffled against sorted; target <= 1.2x;
4. ``sample(10**6, workers=2)`` against ``workers=1`` (results checked
   identical); target >= 1.7x. This needs both cores: on a machine where other
   work runs, the load average says how much of the second core was free.
   Next to it, what two threads gain for plain numpy calls of a given loop
   length, and for the Newton iteration alone (the GIL is held to dispatch
   each call and taken back after its loop: when the loops are short next to
   a thread's wake-up, threads take turns instead of overlapping).

Each figure is the minimum over several repeats, in interleaved rounds, so
that a burst of other work on the machine inflates neither side of a ratio.
"""

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import cProfile  # noqa: E402
import mmap  # noqa: E402
import multiprocessing  # noqa: E402
import pstats  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from concurrent.futures import ThreadPoolExecutor  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import glinterp  # noqa: E402
from glinterp.backends import use_backend  # noqa: E402
from glinterp._polar import aligned_empty, rotation_factor_scaled  # noqa: E402
from glinterp.sampling import CHUNK  # noqa: E402

from bench import best_ms, machine, naive_pipeline  # noqa: E402

N = 100_000
N_WORKERS = 1_000_000
# (file, function) of each stage in the profile of sample(n) on the numpy path.
STAGES = {
    "rows (the curve's rows_into)": ("sampling.py", "fill"),
    "Newton polar iteration": ("_polar.py", "rotation_factor_scaled"),
    "transposed write (with its page faults)": ("sampling.py", "emit"),
}


def stage_profile(interp, n, repeats):
    """Per stage, the least cumulative time over ``repeats`` profiled calls (ms)."""
    best = {}
    for _ in range(repeats):
        profile = cProfile.Profile(builtins=False)
        profile.enable()
        interp.sample(n)
        profile.disable()
        stats = pstats.Stats(profile).stats
        found = {label: 0.0 for label in STAGES}
        total = 0.0
        for (path, _, name), (_, _, _, cumulative, _) in stats.items():
            for label, (file, function) in STAGES.items():
                if os.path.basename(path) == file and name == function:
                    found[label] += cumulative
            if name == "sample" and os.path.basename(path) == "interpolator.py":
                total = cumulative
        found["total (profiled)"] = total
        for label, seconds in found.items():
            best[label] = min(best.get(label, np.inf), seconds * 1e3)
    missing = [label for label in STAGES if best[label] == 0.0]
    if missing:
        raise SystemExit(f"profile: no time found for {missing}: the stage functions were renamed")
    return best


def page_faults_ms(n, repeats=15):
    """Fresh zeroed output touched once per 4 KiB page, minus the same on resident memory."""
    resident = np.zeros((n, 16))
    resident[:] = 0.0
    rows_per_page = 4096 // resident[0].nbytes

    def fresh():
        np.zeros((n, 16))[::rows_per_page, 0] = 1.0

    def warm():
        resident[::rows_per_page, 0] = 1.0
    return best_ms(fresh, repeats) - best_ms(warm, repeats)


def thread_gain(make_call, calls=400, rounds=5):
    """(us per call, speed-up) of two threads each running ``calls`` calls of its own
    ``make_call()`` (each on its own arrays), against one thread running both batches."""
    own = [make_call() for _ in range(2)]

    def job(call):
        for _ in range(calls):
            call()
    serial = parallel = np.inf
    with ThreadPoolExecutor(2) as pool:
        for _ in range(rounds):
            start = time.perf_counter()
            job(own[0])
            job(own[1])
            serial = min(serial, time.perf_counter() - start)
            start = time.perf_counter()
            for future in [pool.submit(job, call) for call in own]:
                future.result()
            parallel = min(parallel, time.perf_counter() - start)
    return serial / (2 * calls) * 1e6, serial / parallel


def subtract_call(rows, columns):
    """One in-place subtract of two (rows, columns) arrays of this call's own."""
    a, b = np.random.rand(rows, columns), np.random.rand(rows, columns)
    return lambda: np.subtract(a, b, out=a)


def newton_call(rng):
    """The numpy path's Newton iteration on one chunk of its own: CHUNK matrices near rotations."""
    X = np.linalg.qr(rng.normal(size=(CHUNK, 3, 3)))[0] + 0.05 * rng.normal(size=(CHUNK, 3, 3))
    X = np.moveaxis(X, 0, -1).copy()
    E, work = aligned_empty((5, 3, CHUNK)), aligned_empty((2, 3, 3, CHUNK))

    def call():
        E[:3] = X
        rotation_factor_scaled(E, work)
    return call


# The curve the forked processes evaluate: set before the pool forks, so each inherits it.
_FORKED_CURVE = None


def _write_share(task):
    """In a forked process: write samples ``lo:hi`` of ``n`` into the shared output ``path``."""
    path, n, lo, hi = task
    descriptor = os.open(path, os.O_RDWR)
    try:
        shared = mmap.mmap(descriptor, 0)
    finally:
        os.close(descriptor)
    out = np.frombuffer(shared, dtype=np.float64).reshape(n, 4, 4)
    _FORKED_CURVE.write(np.linspace(*_FORKED_CURVE.domain, n)[lo:hi], out[lo:hi])
    del out
    shared.close()


def shared_output(n):
    """A fresh (n, 4, 4) float64 array in a memfd, and the path other processes open it by."""
    descriptor = os.memfd_create("glinterp-bench")
    os.ftruncate(descriptor, n * 128)
    shared = mmap.mmap(descriptor, n * 128)
    return np.frombuffer(shared, dtype=np.float64).reshape(n, 4, 4), descriptor


def forked_pool(interp):
    """Two processes forked now (before any thread of this script starts) holding ``interp``'s curve."""
    global _FORKED_CURVE
    if not hasattr(os, "memfd_create") or "fork" not in multiprocessing.get_all_start_methods():
        return None
    # The built curve, as glinterp's own workers get it (glinterp/parallel.py): the design
    # measured hands each process its piece of the output, which needs the curve's write.
    _FORKED_CURVE = interp._build()
    return multiprocessing.get_context("fork").Pool(2)


def processes_sample(pool, n):
    """``sample(n)`` by the two forked processes, each its half (on chunk boundaries)."""
    out, descriptor = shared_output(n)
    path = f"/proc/{os.getpid()}/fd/{descriptor}"
    chunks = -(-n // CHUNK)
    bounds = [min(n, CHUNK * (chunks * p // 2)) for p in range(3)]
    try:
        pool.map(_write_share, [(path, n, bounds[p], bounds[p + 1]) for p in range(2)])
    finally:
        os.close(descriptor)
    return out


def first_touch_ms(n, repeats=7):
    """(fresh np.empty filled once, fresh memfd output filled once), each (n, 4, 4), in ms."""
    def shared():
        out, descriptor = shared_output(n)
        os.close(descriptor)
        out.fill(1.0)
    return best_ms(lambda: np.empty((n, 4, 4)).fill(1.0), repeats), best_ms(shared, repeats)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=3, help="interleaved rounds (default 3)")
    args = parser.parse_args(argv)
    use_backend("numpy")
    info = machine()
    print(f"CPU: {info['cpu']}, {info['cores']} cores; numpy {info['numpy']}, scipy {info['scipy']}, "
          f"Python {info['python']}; backend {glinterp.backend()}, CHUNK = {CHUNK}")
    print(f"glinterp from {os.path.dirname(glinterp.__file__)}")
    print("load average (1, 5, 15 min) at the start: " + ", ".join(f"{x:.2f}" for x in os.getloadavg()))

    natural = glinterp.paper_interpolator("natural")
    pool = forked_pool(natural)
    t_sorted = np.linspace(*natural.domain, N)
    t_unsorted = np.random.default_rng(0).permutation(t_sorted)
    error = np.abs(natural.sample(N) - naive_pipeline("natural", natural, N)).max()
    if not error <= 1e-12:
        raise SystemExit(f"natural sample differs from the naive SVD pipeline by {error:.2e}")
    reference = natural.sample(N_WORKERS)
    if not np.array_equal(natural.sample(N_WORKERS, workers=2), reference):
        raise SystemExit("workers=2 changed the result")
    if pool is not None and not np.array_equal(processes_sample(pool, N_WORKERS), reference):
        raise SystemExit("the two processes changed the result")
    del reference

    best = {}

    def keep(key, function, repeats):
        best[key] = min(best.get(key, np.inf), best_ms(function, repeats))
    for _ in range(args.rounds):
        keep("natural", lambda: natural.sample(N), 15)
        keep("naive", lambda: naive_pipeline("natural", natural, N), 5)
        keep("sorted", lambda: natural(t_sorted), 15)
        keep("unsorted", lambda: natural(t_unsorted), 15)
        keep("workers=1", lambda: natural.sample(N_WORKERS), 3)
        keep("workers=2", lambda: natural.sample(N_WORKERS, workers=2), 3)
        if pool is not None:
            keep("processes", lambda: processes_sample(pool, N_WORKERS), 3)
    if pool is not None:
        pool.close()
        pool.join()
        touch = first_touch_ms(N_WORKERS)
    stages = stage_profile(natural, N, 10)
    threads = {f"{rows}-row subtract, {columns:6} columns": thread_gain(lambda r=rows, c=columns: subtract_call(r, c))
               for rows, columns in ((1, CHUNK), (9, CHUNK), (9, 4 * CHUNK), (9, 8 * CHUNK))}
    rng = np.random.default_rng(0)
    threads["Newton iteration on one chunk"] = thread_gain(lambda: newton_call(rng), calls=20)
    faults = page_faults_ms(N)
    load_at_end = os.getloadavg()

    print(f"\nagreement with the naive SVD pipeline: max |diff| = {error:.1e}; workers=2 identical to 1")
    print(f"\n1. natural sample({N:,}): {best['natural']:.2f} ms = {N / best['natural'] / 1e3:.2f}M poses/s; "
          f"naive {best['naive']:.1f} ms; ratio {best['natural'] / best['naive']:.3f}x "
          f"(target <= 0.1x: {'met' if best['natural'] <= 0.1 * best['naive'] else 'NOT met'})")
    print(f"\n2. where the time goes: cProfile of sample({N:,}), least of 10 calls (its hooks add time: "
          f"the last column is the stage's share of the profiled total times the unprofiled "
          f"{best['natural']:.2f} ms):")
    for label, ms in stages.items():
        share = ms / stages["total (profiled)"]
        print(f"   {label:42} {ms:7.2f} ms profiled, {share:4.0%}: {share * best['natural']:6.2f} ms "
              f"= {share * best['natural'] * 1e6 / N:5.1f} ns/pose")
    print(f"   {'page faults of a fresh (n, 4, 4) output':42} {faults:7.2f} ms unprofiled "
          f"= {faults * 1e6 / N:5.1f} ns/pose (part of the write above)")
    ratio = best["unsorted"] / best["sorted"]
    print(f"\n3. interp(t), t shuffled: {best['unsorted']:.2f} ms vs sorted {best['sorted']:.2f} ms: "
          f"{ratio:.2f}x (target <= 1.2x: {'met' if ratio <= 1.2 else 'NOT met'})")
    speedup = best["workers=1"] / best["workers=2"]
    print(f"\n4. sample({N_WORKERS:,}): workers=1 {best['workers=1']:.1f} ms, "
          f"workers=2 {best['workers=2']:.1f} ms: speed-up {speedup:.2f}x "
          f"(target >= 1.7x: {'met' if speedup >= 1.7 else 'NOT met'})")
    print("   what two threads gain on this machine for numpy calls of one loop length, each "
          "thread on its own arrays (2 x 400 calls; the Newton iteration, whose calls are mostly "
          "on single rows, 2 x 20):")
    for label, (call_us, gain) in threads.items():
        print(f"   {label:34} {call_us:8.1f} us per call: 2-thread speed-up {gain:.2f}x")
    if pool is None:
        print("\n5. two processes: not measured (needs Linux: fork and memfd_create)")
    else:
        print(f"\n5. sample({N_WORKERS:,}) by two forked processes into one shared output: "
              f"{best['processes']:.1f} ms, {best['workers=1'] / best['processes']:.2f}x workers=1 "
              f"(results identical)")
        print(f"   first touch of a fresh ({N_WORKERS:,}, 4, 4) output: np.empty {touch[0]:.1f} ms, "
              f"shared memfd {touch[1]:.1f} ms")
    print("\nload average (1, 5, 15 min) at the end: " + ", ".join(f"{x:.2f}" for x in load_at_end))


if __name__ == "__main__":
    main()
