"""Order-1 and order-2 derivatives against order-0 poses, every method, both backends, in one run.

    python benchmarks/rate_kernels.py [--repeats N] [--samples N]
    (from a worktree: PYTHONPATH=. python benchmarks/rate_kernels.py)

For each method, the paper's keys (``glinterp.paper_interpolator``) at the same
``n`` (100,000) parameters ``t = linspace``: ``interp(t)`` (poses) is the
baseline, ``interp(t, order=1)`` and ``interp(t, order=2)`` are timed against
it, under the numba backend (the compiled kernels of glinterp/kernels.py and
glinterp/rate_kernels.py) and the numpy backend, each ratio against the same
backend's order 0 measured in the same run. Target with numba: order 1 <= 2x
order 0. Then the derivatives' ``workers=`` scaling at 10x the samples.
Each figure is the minimum over the repeats, in interleaved rounds (load bursts
on a shared machine inflate single runs). Pin it to one core for the
single-thread figures: ``taskset -c 1 python benchmarks/rate_kernels.py``.
"""

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from cpu import cpu_name  # noqa: E402  (benchmarks/cpu.py, beside this script)
import glinterp  # noqa: E402
from glinterp.backends import numba_available, use_backend  # noqa: E402
from glinterp.parallel import cpu_count  # noqa: E402


def timed(function):
    start = time.perf_counter()
    function()
    return time.perf_counter() - start


def best_interleaved(cases, repeats):
    """{name: best time} of the zero-argument callables ``cases``, run in interleaved rounds."""
    for function in cases.values():          # warm up: compile (or load the cache), page in
        function()
    best = dict.fromkeys(cases, float("inf"))
    for _ in range(repeats):
        for name, function in cases.items():
            best[name] = min(best[name], timed(function))
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    parser.add_argument("--samples", type=int, default=100_000)
    args = parser.parse_args()
    backends = ["numba", "numpy"] if numba_available() else ["numpy"]
    print(f"CPU: {cpu_name()}; {cpu_count()} core(s) available; n = {args.samples}; "
          f"best of {args.repeats}; backends: {', '.join(backends)}")
    print(f"{'method':<17} {'backend':<7} {'order 0':>9} {'order 1':>9} {'order 2':>9} "
          f"{'o1/o0':>6} {'o2/o0':>6}")
    for method in glinterp.METHODS:
        interp = glinterp.paper_interpolator(method)
        t = np.linspace(*interp.domain, args.samples)
        for backend in backends:
            use_backend(backend)
            best = best_interleaved({order: (lambda order=order: interp(t, order=order)) for order in (0, 1, 2)},
                                    args.repeats)
            print(f"{method:<17} {backend:<7} {best[0] * 1e3:8.2f}ms {best[1] * 1e3:8.2f}ms {best[2] * 1e3:8.2f}ms "
                  f"{best[1] / best[0]:6.2f} {best[2] / best[0]:6.2f}")
    workers = cpu_count()
    if workers > 1:
        n = 10 * args.samples
        print(f"\nworkers= for order 1 at n = {n} (speed-up of workers={workers} over workers=1):")
        for method in glinterp.METHODS:
            interp = glinterp.paper_interpolator(method)
            t = np.linspace(*interp.domain, n)
            for backend in backends:
                use_backend(backend)
                best = best_interleaved({w: (lambda w=w: interp(t, order=1, workers=w)) for w in (1, workers)},
                                        max(args.repeats // 3, 3))
                print(f"{method:<17} {backend:<7} {best[1] * 1e3:8.2f}ms -> {best[workers] * 1e3:8.2f}ms  "
                      f"x{best[1] / best[workers]:.2f}")
    use_backend(None)


if __name__ == "__main__":
    main()
