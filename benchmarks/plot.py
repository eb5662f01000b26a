#!/usr/bin/env python
"""Log-log plot of time vs number of samples, glinterp and its peers, from bench.py's JSON.

    python benchmarks/bench.py --json results.json
    python benchmarks/plot.py results.json --out perf.png
    python benchmarks/plot.py benchmarks/results.json --out benchmarks/perf.png --force   # the tracked figure

The output path is required, and an existing file (such as the tracked
benchmarks/perf.png) is only replaced with ``--force``.

Needs matplotlib (the ``plot`` extra: ``pip install glinterp[plot]``).
"""

import argparse
import json
from pathlib import Path


def series(rows, method, key, backend=None):
    points = sorted({(r["n"], r[key]) for r in rows if r["method"] == method and r.get(key)
                     and (backend is None or r.get("backend", "numpy") == backend)})
    return [n for n, _ in points], [ms for _, ms in points]


def plot(results, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = results["main"]
    backends = results.get("backends", ["numpy"])
    figure, axes = plt.subplots(figsize=(7.5, 5.6))
    for method, colour in (("natural", "C0"), ("cardinal", "C1"), ("bezier", "C2"), ("geodesic", "C3")):
        for backend in backends:
            n, ms = series(rows, method, "ms", backend)
            axes.loglog(n, ms, "o-" if backend == "numba" else "^-.", color=colour,
                        label=f"glinterp {method} ({backend}): sample(n)")
        if method != "geodesic":
            n, ms = series(rows, method, "naive_ms")
            axes.loglog(n, ms, "x--", color=colour, alpha=0.6,
                        label=f"naive {method}: scipy curve + batched SVD")
    n, ms = series(rows, "natural", "slerp_ms")
    axes.loglog(n, ms, "s:", color="k", label="scipy Slerp + np.interp (no spline, no projection)")
    fast = results.get("fast")
    if fast:
        n_fast = results["fast_n"]
        axes.loglog([n_fast], [fast["rotation_spline"]], "D", color="k",
                    label="scipy RotationSpline + CubicSpline")
        axes.loglog([n_fast], [fast["floor"]], "_", color="k", markersize=14,
                    label="write floor: np.empty((n, 4, 4)) filled once")
    if results.get("pyrr_poses_per_s"):
        rate = results["pyrr_poses_per_s"]
        axes.loglog(n, [x / rate * 1e3 for x in n], color="grey", lw=1,
                    label="pyrr per-pose slerp loop (extrapolated)")
    m = results["machine"]
    axes.set_title(f"SE(3) keyframe interpolation, paper's 4 keys, one core\n"
                   f"{m['cpu']}, numpy {m['numpy']}, scipy {m['scipy']}, numba {m.get('numba')}",
                   fontsize=10)
    axes.set_xlabel("samples n")
    axes.set_ylabel("time (ms, best of repeats)")
    axes.grid(True, which="both", alpha=0.3)
    axes.legend(fontsize=6.5, loc="upper left")
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    return path


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("results", help="JSON written by bench.py --json")
    parser.add_argument("--out", required=True, help="the PNG to write")
    parser.add_argument("--force", action="store_true", help="replace OUT if it exists")
    args = parser.parse_args(argv)
    if Path(args.out).exists() and not args.force:
        parser.error(f"{args.out} exists: pass --force to replace it")
    with open(args.results) as source:
        results = json.load(source)
    print(plot(results, args.out))


if __name__ == "__main__":
    main()
