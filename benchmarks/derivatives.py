"""Speed of the analytic derivatives against order-0 sampling, measured in one run.

    python benchmarks/derivatives.py [--repeats N]
    (from a worktree: PYTHONPATH=. python benchmarks/derivatives.py)

Order 0 is ``glinterp.paper_interpolator("natural").sample(100000)``. Orders 1
and 2 evaluate the same curve's data (its natural cubic spline in scipy's
``PPoly`` layout, as the curve holds it) at the same 100,000 parameters:
the fused structure-of-arrays path :func:`glinterp.curve_derivatives.ppoly_rates`
(spline rows -> Newton projection -> projection jet -> ``[omega, v]`` /
``[d omega/dt, d2p/dt2]``, world frame); the generic ``(n, 4, 4)`` jet path
(``derivatives(t, order)`` of the curve protocol, then
:func:`glinterp.motion.angular_jet`) is timed too, for reference. Also the cost functional on the paper's keys. Targets: order 1
<= 3x order 0, order 2 <= 5x, cost <= 20 ms. Each figure is the minimum over
the repeats (load bursts on a shared machine inflate single runs).
"""

import os

for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import subprocess  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from scipy.interpolate import CubicSpline  # noqa: E402

import glinterp  # noqa: E402
from glinterp.curve_derivatives import ppoly_jet, ppoly_rate_table, ppoly_rates, projected_jet  # noqa: E402
from glinterp.motion import angular_jet, cost  # noqa: E402

SAMPLES = 100_000


def cpu_name():
    try:
        for line in subprocess.run(["lscpu"], capture_output=True, text=True, check=True).stdout.splitlines():
            if line.startswith("Model name"):
                return line.split(":", 1)[1].strip()
    except (OSError, subprocess.CalledProcessError):
        pass
    return platform.processor() or "unknown CPU"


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
    keys, times, W = interp.keys, interp.times, interp.W
    spline = CubicSpline(times, keys[:, :3, :].reshape(len(keys), 12), bc_type="natural")
    breaks, coefficients = spline.x, spline.c
    t = np.linspace(times[0], times[-1], SAMPLES)

    def derivatives(s, order):
        return projected_jet(ppoly_jet(breaks, coefficients, s, order), W)

    table = ppoly_rate_table(coefficients, W)       # once per curve, at build time

    def order(k):
        return ppoly_rates(breaks, table, t, k, frame="world")[k - 1]

    # Same answers as the shipped order 0 and the generic (n, 4, 4) jet path; warm-up.
    assert np.abs(derivatives(t, 0)[0] - interp.sample(SAMPLES)).max() < 1e-12
    generic = angular_jet(derivatives(t, 2), frame="world")
    assert all(np.abs(a - b).max() < 1e-9 * np.abs(a).max() for a, b in zip(generic, ppoly_rates(breaks, table, t, 2)))

    rounds = []
    for _ in range(3):     # interleaved rounds, so a load burst spoils a round, not a ratio
        rounds.append((best_of(lambda: interp.sample(SAMPLES), args.repeats),
                       best_of(lambda: order(1), args.repeats),
                       best_of(lambda: order(2), args.repeats),
                       best_of(lambda: cost(derivatives, times), args.repeats),
                       best_of(lambda: angular_jet(derivatives(t, 2), frame="world"), max(3, args.repeats // 3))))
    t0, t1, t2, tc, tg = np.min(np.array(rounds), axis=0)
    value = cost(derivatives, times)
    print(f"CPU: {cpu_name()}")
    print(f"numpy {np.__version__}, {SAMPLES:,} poses, natural curve of the paper's keys, "
          f"min of {args.repeats} x 3 rounds")
    print(f"order 0 sample(n)          {t0 * 1e3:8.2f} ms   1.00x")
    print(f"order 1 [omega, v]         {t1 * 1e3:8.2f} ms   {t1 / t0:4.2f}x   (target <= 3x)")
    print(f"order 2 [domega, d2p]      {t2 * 1e3:8.2f} ms   {t2 / t0:4.2f}x   (target <= 5x)")
    print(f"order 2, generic 4x4 path  {tg * 1e3:8.2f} ms   {tg / t0:4.2f}x   (derivatives(t, 2) + angular_jet)")
    print(f"cost('acceleration')       {tc * 1e3:8.2f} ms            (target <= 20 ms)"
          f"   = Cost(rotation={value.rotation:.10g}, translation={value.translation:.10g})")


if __name__ == "__main__":
    main()
