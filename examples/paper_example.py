"""The paper's example (Garpestad 2009, section 12), keyed with the GL-style calls.

Prints, for each method, the 11 interpolated placements the paper's figures show:
the position and the rotation about x (all keys rotate about x, so every
projected sample does too). Run:  python examples/paper_example.py [--samples N]
"""

import argparse

import numpy as np

from glinterp import METHODS, Interpolator


def paper_keys(method):
    interp = Interpolator(method)          # W = I, tension 0: the paper's settings
    for angle, position in [(0, (4, 0, 5.5)), (120, (2, 1, 1.5)),
                            (240, (1, 2, 1.5)), (360, (0, 4, 5.5))]:
        interp.ILoadIdentity()
        interp.IglTranslated(*position)
        interp.IglRotated(angle, 1, 0, 0)
        interp.IPushMatrix()
    return interp


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=11, help="samples per curve (default 11, as in the paper)")
    args = parser.parse_args(argv)
    if args.samples < 1:
        parser.error("--samples must be at least 1")
    for method in METHODS:
        interp = paper_keys(method)
        samples = interp.sample(args.samples)
        print(f"\n{method}  (t over {interp.domain}, {args.samples} samples)")
        print("     t        x        y        z   angle about x (deg)")
        for t, M in zip(np.linspace(*interp.domain, args.samples), samples):
            angle = np.degrees(np.arctan2(M[2, 1], M[1, 1])) % 360
            print(f"{t:6.3f} {M[0, 3]:8.4f} {M[1, 3]:8.4f} {M[2, 3]:8.4f} {angle:10.3f}")


if __name__ == "__main__":
    main()
