#!/usr/bin/env python
"""The numpy path's chunk size against this CPU's caches: which size samples fastest.

    python benchmarks/chunk_sweep.py                       # ~3 minutes
    python benchmarks/chunk_sweep.py --rounds 7 --sizes 4096,6144,8192
    (from a worktree: PYTHONPATH=. python benchmarks/chunk_sweep.py)

The numpy path (no ``fast`` extra) evaluates, projects and writes its samples a
chunk at a time (``glinterp._polar.CHUNK`` matrices): a larger chunk makes fewer
ufunc calls per sample, a smaller one keeps its working set (the curve rows, the
Newton iteration's scratch and the chunk's poses, ~420 bytes per sample) in a
faster cache. Each candidate size runs in a fresh process, with the constant
patched in every glinterp module that holds it before the first evaluation (it
sizes the per-thread scratch buffers); the rounds interleave the candidates, so
that a burst of other work on the machine inflates none of them more than the
others. Printed with the CPU's name and cache sizes, per size: the best time of
natural ``sample(100000)`` on the paper's keys, on 4 and on 100 smooth keys,
and of the paper's keys at shuffled ``t``, each against the shipped size's.
Everything runs under ``use_backend("numpy")``, BLAS pinned to one thread.
"""

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
N = 100_000
CASES = ("paper", "smooth 4", "smooth 100", "paper shuffled")
BYTES_PER_SAMPLE = 8 * (18 + 18 + 16)     # curve rows, Newton scratch, the chunk's poses


def cache_sizes():
    """``{"L1d": bytes, "L2": ..., "L3": ...}`` of CPU 0, from Linux's sysfs (0 where unknown)."""
    sizes = {"L1d": 0, "L2": 0, "L3": 0}
    root = "/sys/devices/system/cpu/cpu0/cache"
    for index in sorted(os.listdir(root)) if os.path.isdir(root) else []:
        try:
            with open(os.path.join(root, index, "level")) as f:
                level = f.read().strip()
            with open(os.path.join(root, index, "type")) as f:
                kind = f.read().strip()
            with open(os.path.join(root, index, "size")) as f:
                size = f.read().strip()
        except OSError:
            continue
        label = "L1d" if (level, kind) == ("1", "Data") else f"L{level}" if kind == "Unified" else None
        if label:
            sizes[label] = int(size.rstrip("KMG")) * {"K": 1024, "M": 2**20, "G": 2**30}.get(size[-1], 1)
    return sizes


def set_chunk(size):
    """Set the chunk size in every loaded glinterp module (and class) that copied it."""
    from glinterp import _polar
    shipped = _polar.CHUNK
    for name, module in list(sys.modules.items()):
        if name.startswith("glinterp") and getattr(module, "CHUNK", None) == shipped:
            module.CHUNK = size
    from glinterp.sampling import PoseWriter
    PoseWriter.CHUNK = size


def child(size, repeats):
    """Time the cases with chunks of ``size``; prints their best times (ms) as JSON."""
    import numpy as np
    sys.path.insert(0, HERE)
    import glinterp
    from glinterp.backends import use_backend
    from bench import best_ms, smooth_keys
    set_chunk(size)
    use_backend("numpy")
    paper = glinterp.paper_interpolator("natural")
    curves = {"paper": paper,
              "smooth 4": glinterp.Interpolator("natural", keys=smooth_keys(4, seed=4)),
              "smooth 100": glinterp.Interpolator("natural", keys=smooth_keys(100, seed=100))}
    shuffled = np.random.default_rng(0).permutation(np.linspace(*paper.domain, N))
    calls = {name: (lambda c=curve: c.sample(N)) for name, curve in curves.items()}
    calls["paper shuffled"] = lambda: paper(shuffled)
    times = {}
    for name, call in calls.items():
        call()
        times[name] = best_ms(call, repeats)
    print(json.dumps(times))


def run_child(size, repeats):
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [os.path.dirname(HERE), env.get("PYTHONPATH")]))
    done = subprocess.run([sys.executable, os.path.abspath(__file__), "--child", str(size), "--repeats", str(repeats)],
                          capture_output=True, text=True, env=env, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="3072,4096,5120,6144,7168,8192,12288,16384",
                        help="comma-separated chunk sizes, each a multiple of 8")
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=11)
    parser.add_argument("--child", type=int, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        child(args.child, args.repeats)
        return
    sizes = [int(s) for s in args.sizes.split(",")]
    if any(s <= 0 or s % 8 for s in sizes):
        parser.error("--sizes: every size must be a positive multiple of 8 (the scratch rows' alignment)")
    sys.path.insert(0, HERE)
    from bench import machine
    from glinterp._polar import CHUNK
    if CHUNK not in sizes:
        sizes.append(CHUNK)
    m = machine()
    caches = cache_sizes()
    print(f"CPU: {m['cpu']}, {m['cores']} cores; caches of one core (sysfs): "
          + ", ".join(f"{k} {v / 1024:.0f} KiB" for k, v in caches.items()))
    print(f"Python {m['python']}, numpy {m['numpy']}, BLAS threads {m['blas_threads']}; "
          f"load average at the start {', '.join(f'{x:.2f}' for x in m['load'])}")
    best = {size: {} for size in sizes}
    for _ in range(args.rounds):
        for size in sizes:
            for name, ms in run_child(size, args.repeats).items():
                best[size][name] = min(best[size].get(name, float("inf")), ms)
    print(f"load average at the end {', '.join(f'{x:.2f}' for x in os.getloadavg())}")
    print(f"\nnumpy path, sample({N:,}) best of {args.rounds} x {args.repeats}, ms "
          f"(x the shipped CHUNK = {CHUNK:,}'s time):")
    print(f"  {'chunk':>6} {'working set':>12} " + " ".join(f"{name:>20}" for name in CASES))
    for size in sizes:
        cells = " ".join(f"{best[size][name]:9.2f} ({best[size][name] / best[CHUNK][name]:5.3f}x)" + " " * 2
                         for name in CASES)
        print(f"  {size:6d} {size * BYTES_PER_SAMPLE / 2**20:9.2f} MiB {cells}")


if __name__ == "__main__":
    main()
