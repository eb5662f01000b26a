"""Motion quality: each method's rotation acceleration cost against the true optimum.

    python benchmarks/motion_quality.py [--plot OUT.png]

For every key set the table gives ``integral |d omega/dt|^2 dt`` (the rotation
part of the paper's cost (14), bi-invariant metric, on the curve's own domain)
divided by the optimum of the continuous problem. Both numbers come from
independent references in ``tests/_optimal_reference.py``, which uses no
glinterp code: each curve's cost by Gauss-Legendre quadrature per segment
(per key segment; min_acceleration is C2 across its internal pieces) with ``d omega/dt = vee(R^T d2R/dt2)`` from
8th-order central differences that stay inside the segment (so the geodesic's
and the cardinal spline's key instants, where they are not C2, are
excluded: the geodesic is 0 inside its segments, its true cost with velocity
jumps is infinite); the optimum by a discrete relaxation (16 and 32 nodes per
segment, several starts, Richardson-extrapolated).

Methods: glinterp's five, natural, cardinal, bezier, geodesic and
min_acceleration, each through ``glinterp.Interpolator(method, keys=...)``, and
the peer,
scipy's ``RotationSpline`` with a natural ``CubicSpline`` on positions.
Keys at uniform times on [0, 1]: the paper's 4 keys; uniformly random
rotations (K = 5..8, five seeded sets); random walks (20-60 degrees between
keys, three seeded sets).
"""

import argparse
import os
import sys
import warnings

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.spatial.transform import Rotation, RotationSpline

import glinterp

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests"))
from _optimal_reference import fd_rotation_cost, optimal_rotation_cost  # noqa: E402

METHODS = ("natural", "cardinal", "bezier", "geodesic", "min_acceleration", "scipy peer")


class Peer:
    """scipy RotationSpline on the rotations, natural CubicSpline on the positions."""

    def __init__(self, times, keys):
        self._rotation = RotationSpline(times, Rotation.from_matrix(keys[:, :3, :3]))
        self._position = CubicSpline(times, keys[:, :3, 3], axis=0, bc_type="natural")
        self.domain = (float(times[0]), float(times[-1]))

    def __call__(self, t):
        t = np.asarray(t, float)
        out = np.tile(np.eye(4), t.shape + (1, 1))
        out[..., :3, :3] = self._rotation(t.ravel()).as_matrix().reshape(t.shape + (3, 3))
        out[..., :3, 3] = self._position(t)
        return out


def curves(keys):
    """(name, callable, piece breaks) per method (near-singular projected curves are marked
    in the table from ``singular_intervals``, so their build-time warning is silenced)."""
    K = len(keys)
    times = np.linspace(0.0, 1.0, K)
    out = []
    for method in glinterp.METHODS:
        if method == "cardinal" and K < 4:
            continue
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", glinterp.ProjectionWarning)
            interp = glinterp.Interpolator(method, keys=keys)
            lo, hi = interp.domain
        if method == "bezier":
            breaks = np.linspace(lo, hi, K)
        else:
            breaks = times[(times >= lo - 1e-12) & (times <= hi + 1e-12)]
        out.append((method, interp, breaks))
    out.append(("scipy peer", Peer(times, keys), times))
    return out


def rigid(R, seed):
    keys = np.tile(np.eye(4), (len(R), 1, 1))
    keys[:, :3, :3] = R
    keys[:, :3, 3] = np.random.default_rng(seed).normal(size=(len(R), 3))
    return keys


def walk(K, seed):
    rng = np.random.default_rng(seed)
    axes = rng.normal(size=(K - 1, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    steps = Rotation.from_rotvec(axes * np.radians(rng.uniform(20, 60, K - 1))[:, None])
    R = [Rotation.identity()]
    for step in steps:
        R.append(R[-1] * step)
    return rigid(Rotation.concatenate(R).as_matrix(), seed)


def key_sets():
    yield "paper's 4 keys", glinterp.paper_interpolator().keys
    for seed, K in enumerate((5, 6, 7, 8, 6)):
        yield f"uniform random, K={K}, seed {seed}", rigid(Rotation.random(K, random_state=seed).as_matrix(), seed)
    for seed, K in zip((10, 11, 12), (6, 8, 10)):
        yield f"random walk, K={K}, seed {seed}", walk(K, seed)


def angular_speed(curve, t, step=1e-5):
    """|omega(t)| by 8th-order central differences of the curve (t inside its domain)."""
    D1 = np.array([1 / 280, -4 / 105, 1 / 5, -4 / 5, 0, 4 / 5, -1 / 5, 4 / 105, -1 / 280])
    samples = curve((t[None, :] + step * np.arange(-4, 5)[:, None]).ravel()).reshape(9, len(t), 4, 4)
    R = samples[4, :, :3, :3]
    dR = np.tensordot(D1, samples[..., :3, :3], axes=1) / step
    X = np.swapaxes(R, 1, 2) @ dR
    return np.linalg.norm(0.5 * np.stack([X[:, 2, 1] - X[:, 1, 2], X[:, 0, 2] - X[:, 2, 0],
                                          X[:, 1, 0] - X[:, 0, 1]], 1), axis=1)


def plot_speed(path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    keys = glinterp.paper_interpolator().keys
    fig, ax = plt.subplots(figsize=(7, 4), dpi=120)
    for name, curve, breaks in curves(keys):
        if name == "scipy peer":
            continue
        lo, hi = curve.domain
        t = np.linspace(lo + 1e-4, hi - 1e-4, 1201)
        cost = fd_rotation_cost(curve, breaks)
        # The geodesic and min_acceleration coincide here (both 2 pi): dashes show both.
        style = dict(ls="--", lw=3, dashes=(4, 4)) if name == "geodesic" else dict(lw=1.5)
        ax.plot(t, angular_speed(curve, t), label=f"{name}  (cost {cost:.4g})", **style)
    for k in np.linspace(0, 1, 4):
        ax.axvline(k, color="red", lw=0.5, alpha=0.5)
    ax.set_xlabel("t")
    ax.set_ylabel("|omega(t)|  [rad per unit t]")
    ax.set_title("Angular speed, the paper's example (keys: red lines); "
                 "legend: integral |d omega/dt|^2", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path)
    print(f"wrote {path}")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plot", help="save the angular-speed figure of the paper's example (PNG)")
    args = parser.parse_args()
    header = f"| keys | optimum | " + " | ".join(METHODS) + " |"
    print("Rotation cost integral |d omega/dt|^2 dt divided by the independent optimum")
    print("(geodesic: inside its segments; its true cost, with velocity jumps, is infinite;")
    print(" *: the projected curve passes near its singular set, Interpolator.singular_intervals)")
    print(header)
    print("|" + "---|" * (len(METHODS) + 2))
    for label, keys in key_sets():
        optimum = optimal_rotation_cost(np.linspace(0, 1, len(keys)), keys[:, :3, :3])
        built = curves(keys)
        costs = {name: fd_rotation_cost(curve, breaks) for name, curve, breaks in built}
        near = {name for name, curve, _ in built if getattr(curve, "singular_intervals", ())}
        if optimum < 1e-6:
            cells = [f"{costs[m]:.3g}" for m in METHODS]
            print(f"| {label} (absolute costs) | {optimum:.2g} | " + " | ".join(cells) + " |")
        else:
            cells = [(f"{costs[m] / optimum:.4f}" if m != "geodesic" else f"({costs[m] / optimum:.2g})")
                     + ("*" if m in near else "") for m in METHODS]
            print(f"| {label} | {optimum:.6g} | " + " | ".join(cells) + " |")
    if args.plot:
        plot_speed(args.plot)


if __name__ == "__main__":
    main()
