"""Speed of the analytic derivatives against order-0 evaluation, through the public API, in one run.

    python benchmarks/derivatives.py [--repeats N]
    (from a worktree: PYTHONPATH=. python benchmarks/derivatives.py)

The natural curve of the paper's keys at the same 100,000 parameters ``t``:
order 0 ``interp(t)`` (poses) is the baseline; ``interp(t, order=1)``
(``[omega, v]``, the fused structure-of-arrays path of the splines) and
``interp(t, order=2)`` (``[d omega/dt, d2p/dt2]``) are timed against it, and
the same for ``sample(n, order=...)``. Also ``interp.cost()`` on the paper's
keys (natural) and, for reference, the other methods' order 1. Targets: order
1 <= 3x order 0, order 2 <= 5x, cost <= 20 ms. Each figure is the minimum over
the repeats, in interleaved rounds (load bursts on a shared machine inflate
single runs).
"""

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.interpolate import CubicSpline  # noqa: E402

from cpu import cpu_name  # noqa: E402  (benchmarks/cpu.py, beside this script)
import glinterp  # noqa: E402

SAMPLES = 100_000


def best_of(function, repeats):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()

    interp = glinterp.paper_interpolator("natural")
    t = np.linspace(*interp.domain, SAMPLES)
    # Warm-up and a sanity check: the poses are the sampled ones.
    assert np.array_equal(interp(t), interp.sample(SAMPLES))
    assert interp(t, order=2).shape == (SAMPLES, 6)

    rounds = []
    for _ in range(3):     # interleaved rounds, so a load burst spoils a round, not a ratio
        rounds.append((best_of(lambda: interp(t), args.repeats),
                       best_of(lambda: interp(t, order=1), args.repeats),
                       best_of(lambda: interp(t, order=2), args.repeats),
                       best_of(lambda: interp.sample(SAMPLES), args.repeats),
                       best_of(lambda: interp.sample(SAMPLES, order=1), args.repeats),
                       best_of(lambda: interp.sample(SAMPLES, order=2), args.repeats),
                       best_of(lambda: glinterp.paper_interpolator("natural").cost(), args.repeats)))
    c0, c1, c2, s0, s1, s2, tc = np.min(np.array(rounds), axis=0)
    value = interp.cost()
    print(f"CPU: {cpu_name()}")
    print(f"numpy {np.__version__}, {SAMPLES:,} parameters, natural curve of the paper's keys, "
          f"min of {args.repeats} x 3 rounds")
    print(f"interp(t)            order 0  {c0 * 1e3:8.2f} ms   1.00x")
    print(f"interp(t, order=1)   [omega, v]      {c1 * 1e3:8.2f} ms   {c1 / c0:4.2f}x   (target <= 3x)")
    print(f"interp(t, order=2)   [domega, d2p]   {c2 * 1e3:8.2f} ms   {c2 / c0:4.2f}x   (target <= 5x)")
    print(f"sample(n)            order 0  {s0 * 1e3:8.2f} ms   1.00x")
    print(f"sample(n, order=1)   {s1 * 1e3:8.2f} ms   {s1 / s0:4.2f}x")
    print(f"sample(n, order=2)   {s2 * 1e3:8.2f} ms   {s2 / s0:4.2f}x")
    print(f"cost() (build + quadrature)  {tc * 1e3:8.2f} ms   (target <= 20 ms)"
          f"   = Cost(rotation={value.rotation:.10g}, translation={value.translation:.10g})")
    for method in glinterp.METHODS[1:]:
        other = glinterp.paper_interpolator(method)
        u = np.linspace(*other.domain, SAMPLES)
        base = best_of(lambda: other(u), max(3, args.repeats // 3))
        first = best_of(lambda: other(u, order=1), max(3, args.repeats // 3))
        second = best_of(lambda: other(u, order=2), max(3, args.repeats // 3))
        print(f"{method:17s} order 0 {base * 1e3:7.2f} ms, order 1 {first * 1e3:7.2f} ms ({first / base:4.2f}x), "
              f"order 2 {second * 1e3:7.2f} ms ({second / base:4.2f}x)")


if __name__ == "__main__":
    main()
