"""How often the minimum-acceleration solver refuses random key sets, and how long a
build takes, by outcome (one core).

    python benchmarks/min_acceleration_refusals.py [--sets 300] [--seed 0] [--closed]

Key sets: 2-7 uniformly random rotations (scipy's ``Rotation.random``), translations
of random scale (1e-3 to 1e6), gaps between key times uniform in [0.01, 2] s: the
uneven gaps are what the solver finds hardest (see the README's min_acceleration
section). A refusal is glinterp's ``GlinterpError``; anything else escaping is a bug
and stops the script. ``--closed``: every key set a closed loop (3-7 keys, as
``closed=True`` needs), back at its first key one more random gap after the last.
"""

import argparse
import collections
import os
import sys
import time
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

# Measure the checkout this script is in, not whichever glinterp is installed.
sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from cpu import cpu_name  # benchmarks/cpu.py, beside this script
import glinterp
from glinterp import GlinterpError, Interpolator


def random_key_set(rng, closed):
    """Keys, their times and the settings of the loop (empty when open)."""
    count = int(rng.integers(3 if closed else 2, 8))
    keys = np.tile(np.eye(4), (count, 1, 1))
    keys[:, :3, :3] = Rotation.random(count, random_state=int(rng.integers(1 << 31))).as_matrix()
    keys[:, :3, 3] = rng.normal(size=(count, 3)) * 10 ** rng.uniform(-3, 6)
    times = np.cumsum(rng.uniform(0.01, 2, count + closed))
    loop = {"closed": True, "period": times[-1]} if closed else {}
    return keys, times[:count], loop


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sets", type=int, default=300)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--closed", action="store_true", help="closed loops")
    args = parser.parse_args()
    print(f"CPU: {cpu_name()} (os.cpu_count() = {os.cpu_count()}); glinterp from {glinterp.__file__}")
    rng = np.random.default_rng(args.seed)
    seconds = collections.defaultdict(list)
    reasons = collections.Counter()
    for _ in range(args.sets):
        keys, times, loop = random_key_set(rng, args.closed)
        start = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", glinterp.ProjectionWarning)
                Interpolator("min_acceleration", keys=keys, times=times, **loop).sample(2)
            outcome = "built"
        except GlinterpError as error:
            outcome = "refused"
            reasons[str(error).split(";")[0]] += 1
        seconds[outcome].append(time.perf_counter() - start)
    for outcome in ("built", "refused"):
        times_of = np.array(seconds[outcome])
        if times_of.size:
            print(f"{outcome}: {times_of.size} of {args.sets}; build time median {np.median(times_of):.2f} s, "
                  f"max {times_of.max():.2f} s")
        else:
            print(f"{outcome}: 0 of {args.sets}")
    for reason, count in reasons.most_common():
        print(f"  {count} x {reason}")


if __name__ == "__main__":
    main()
