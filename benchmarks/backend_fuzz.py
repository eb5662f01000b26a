"""How far apart the numba and numpy backends are on random, badly spaced key sets.

    python benchmarks/backend_fuzz.py [--key-sets N] [--seed S]
    (from a worktree: PYTHONPATH=. python benchmarks/backend_fuzz.py)

Not a timing: a differential check that prints, for the poses and for the order-1
and order-2 derivatives (world and body frames) of natural and cardinal curves, the
largest difference between the backends as the tests measure it (max |difference|
over max(max |numpy result|, 1)), and the key set it came from. The key sets have 5 to
1,500 keys at even spacings, spacings spread over many decades, spacings of 1e-3, or
spacings mixing 1e-4 and 1; ``t`` holds every key time, its float neighbours on both
sides, repeats and random values, sorted. It also checks that reversed ``t`` and
``workers=2`` give the sorted, one-worker results bit for bit, and that every result is
finite; the numpy path's rates of reversed ``t``, which come from runs of samples, are
only close, and it prints how close. Key sets whose spacings the constructor refuses are counted, not checked.
Needs the ``fast`` extra (numba).
"""

import argparse
import warnings

import numpy as np
from scipy.spatial.transform import Rotation

import glinterp
from glinterp.backends import numba_available, use_backend

SPACINGS = ("even", "decades", "1e-3", "two scales")


def random_key_set(rng, trial):
    """``(method, keys, times, spacing)``: a random walk of rotations and positions."""
    count = int(rng.choice([5, 17, 40, 200, 1500]))
    spacing = SPACINGS[trial % 4]
    gaps = {"even": lambda: rng.uniform(0.1, 1.0, count - 1),
            "decades": lambda: 10.0 ** rng.uniform(-6, 2, count - 1),
            "1e-3": lambda: np.full(count - 1, 1e-3),
            "two scales": lambda: rng.choice([1e-4, 1.0], count - 1)}[spacing]()
    times = np.concatenate([[0.0], np.cumsum(gaps)]) + rng.uniform(-5, 5)
    keys = np.zeros((count, 4, 4))
    keys[:, :3, :3] = Rotation.from_rotvec(np.cumsum(rng.normal(0, 0.3, (count, 3)), axis=0)).as_matrix()
    keys[:, :3, 3] = rng.normal(0, 3, (count, 3))
    keys[:, 3, 3] = 1.0
    return ("natural", "cardinal")[trial % 2], keys, times, spacing


def parameters(rng, interp, times):
    lo, hi = interp.domain
    inner = times[(times > lo) & (times < hi)]
    return np.sort(np.concatenate([np.linspace(lo, hi, int(rng.integers(1, 5000))), times[(times >= lo) & (times <= hi)],
                                   np.repeat(inner[:50], 3), np.nextafter(inner, -np.inf),
                                   np.nextafter(inner, np.inf), rng.uniform(lo, hi, 2000)]))


def evaluations(interp, t):
    """``{name: result}`` under the active backend."""
    results = {"poses": interp(t)}
    for order in (1, 2):
        for frame in ("world", "body"):
            results[f"order {order}, {frame}"] = interp(t, order=order, frame=frame)
    return results


def difference(result, reference):
    """The tests' measure: max |result - reference| over max(max |reference|, 1)."""
    return np.abs(result - reference).max() / max(np.abs(reference).max(), 1.0)


def check_invariants(interp, t, results, backend):
    """Reversed ``t`` and ``workers=2`` give the same bits, and every result is finite;
    returns how far the order-1 rates of reversed ``t`` are from the sorted ones: 0 but
    on the numpy path, whose rates of unsorted ``t`` come from runs of samples."""
    assert np.array_equal(interp(t[::-1])[::-1], results["poses"]), "reversed t"
    assert np.array_equal(interp(t, workers=2), results["poses"]), "workers=2"
    assert np.array_equal(interp(t, order=2, workers=2), results["order 2, world"]), "workers=2, order 2"
    for name, value in results.items():
        assert np.isfinite(value).all(), name
    apart = difference(interp(t[::-1], order=1)[::-1], results["order 1, world"])
    assert apart == 0.0 or backend == "numpy", "reversed t, order 1"
    return apart


def keep_worst(worst, over, name, apart, where):
    """Record ``apart`` for ``name``: the largest in ``worst``, the count over 1e-12 in ``over``."""
    if apart >= worst.get(name, (-1.0,))[0]:
        worst[name] = (apart, where)
    over[name] = over.get(name, 0) + (apart > 1e-12)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--key-sets", type=int, default=60)
    parser.add_argument("--seed", type=int, default=7)
    args = parser.parse_args()
    if not numba_available():
        raise SystemExit("backend_fuzz.py compares the backends: install the fast extra (numba)")
    warnings.simplefilter("ignore", glinterp.ProjectionWarning)
    rng = np.random.default_rng(args.seed)
    worst, over = {}, {}
    refused = 0
    for trial in range(args.key_sets):
        method, keys, times, spacing = random_key_set(rng, trial)
        try:
            interp = glinterp.Interpolator(method, keys=keys, times=times)
        except glinterp.GlinterpError:
            refused += 1
            continue
        t = parameters(rng, interp, times)
        results = {}
        for backend in ("numpy", "numba"):
            use_backend(backend)
            results[backend] = evaluations(interp, t)
            apart = check_invariants(interp, t, results[backend], backend)
            if backend == "numpy":
                keep_worst(worst, over, "reversed", apart, f"{method}, {len(keys)} keys, spacings {spacing}, trial {trial}")
        use_backend(None)
        for name, reference in results["numpy"].items():
            keep_worst(worst, over, name, difference(results["numba"][name], reference),
                       f"{method}, {len(keys)} keys, spacings {spacing}, trial {trial}")
    checked = args.key_sets - refused
    print(f"{checked} key sets checked ({refused} refused by the constructor), seed {args.seed}: "
          "every result finite; workers=2 bit-identical on both backends, reversed t too "
          "but for the numpy path's rates")
    print("largest difference, max |diff| / max(max |reference|, 1):")
    reversed_numpy = worst.pop("reversed")
    for name, (apart, where) in worst.items():
        print(f"  numba against numpy, {name:<16} {apart:.1e}, over 1e-12 in {over.get(name, 0)} key sets   ({where})")
    print(f"  numpy, order 1 of reversed t against sorted  {reversed_numpy[0]:.1e}, over 1e-12 in "
          f"{over.get('reversed', 0)} key sets   ({reversed_numpy[1]})")


if __name__ == "__main__":
    main()
