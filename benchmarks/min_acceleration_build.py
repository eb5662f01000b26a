"""Build time of the minimum-acceleration curve against the number of keys, and its
sampling speed against the natural method's, in one run (one core).

    python benchmarks/min_acceleration_build.py [--plot OUT.png] [--max-keys 1000]

Keys: random walks (20-60 degrees between neighbours, random translations), plus
uniformly random rotations at K = 100 (the hardest case for the solver's
starts) and the paper's 4 keys. Each build is timed once (the slowest builds
take seconds; the minimum of 3 for K <= 30).
"""

import argparse
import os
import time

import sys

import numpy as np
from scipy.spatial.transform import Rotation

# Measure the checkout this script is in, not whichever glinterp is installed.
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from cpu import cpu_name  # benchmarks/cpu.py, beside this script
import glinterp
from glinterp.min_acceleration import MinAccelerationCurve


def walk_keys(K, seed):
    rng = np.random.default_rng(seed)
    axes = rng.normal(size=(K - 1, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    steps = Rotation.from_rotvec(axes * np.radians(rng.uniform(20, 60, K - 1))[:, None])
    R = [Rotation.identity()]
    for step in steps:
        R.append(R[-1] * step)
    keys = np.tile(np.eye(4), (K, 1, 1))
    keys[:, :3, :3] = Rotation.concatenate(R).as_matrix()
    keys[:, :3, 3] = np.cumsum(rng.normal(size=(K, 3)), axis=0)
    return keys


def uniform_keys(K, seed):
    keys = np.tile(np.eye(4), (K, 1, 1))
    keys[:, :3, :3] = Rotation.random(K, random_state=seed).as_matrix()
    keys[:, :3, 3] = np.random.default_rng(seed).normal(size=(K, 3))
    return keys


def build_time(keys, repeats):
    times = np.linspace(0.0, 1.0, len(keys))
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        MinAccelerationCurve(times, keys)
        best = min(best, time.perf_counter() - start)
    return best


def sample_times(curve, n, repeats=7):
    """Best time of an Interpolator-style sample(n): np.zeros + write(zeroed=True)."""
    t = np.linspace(*curve.domain, n)
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        out = np.zeros((n, 4, 4))
        curve.write(t, out, zeroed=True)
        best = min(best, time.perf_counter() - start)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", help="save a PNG of build time against K")
    parser.add_argument("--max-keys", type=int, default=1000)
    args = parser.parse_args()
    print(f"CPU: {cpu_name()} (os.cpu_count() = {os.cpu_count()}); numpy {np.__version__}")

    paper = glinterp.paper_interpolator("natural")
    natural_best = np.inf
    for _ in range(7):
        start = time.perf_counter()
        paper.sample(100000)
        natural_best = min(natural_best, time.perf_counter() - start)
    curve = MinAccelerationCurve(np.linspace(0, 1, 4), paper.keys)
    ours = sample_times(curve, 100000)
    print(f"sample(100000): natural {natural_best * 1e3:.1f} ms, min_acceleration "
          f"{ours * 1e3:.1f} ms, ratio {ours / natural_best:.2f} (limit 2)")

    print(f"build, the paper's 4 keys: {build_time(paper.keys, 3) * 1e3:.0f} ms (limit 250 ms)")
    print(f"build, 100 uniformly random keys: {build_time(uniform_keys(100, 1), 1):.2f} s (limit 5 s)")
    loop = walk_keys(100, 7)
    start = time.perf_counter()
    MinAccelerationCurve(np.linspace(0.0, 0.99, 100), loop, period=1.0)
    print(f"build, a 100-key closed loop (period=): {time.perf_counter() - start:.2f} s")
    counts = [k for k in (2, 5, 10, 30, 100, 300, 1000) if k <= args.max_keys]
    results = []
    print(f"{'K':>6} {'build s':>9} {'ms per key':>11}   (random walks, 20-60 deg)")
    for K in counts:
        seconds = build_time(walk_keys(K, K), 3 if K <= 30 else 1)
        results.append(seconds)
        print(f"{K:>6} {seconds:>9.3f} {seconds / K * 1e3:>11.2f}")
    if args.plot:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(figsize=(6, 4), dpi=120)
        ax.loglog(counts, results, "o-", label="min_acceleration build (random walks)")
        ref = np.array(counts, float)
        ax.loglog(ref, results[-1] * ref / ref[-1], "--", color="gray", label="linear in K")
        ax.set_xlabel("number of keys K")
        ax.set_ylabel("build time [s]")
        ax.set_title(f"MinAccelerationCurve build time\n{cpu_name()}", fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(args.plot)
        print(f"wrote {args.plot}")


if __name__ == "__main__":
    main()
