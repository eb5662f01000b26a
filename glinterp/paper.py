"""The keyframes of the paper's figures (Garpestad 2009, section 12)."""

from .interpolator import Interpolator

__all__ = ["PAPER_KEYS", "paper_interpolator"]

#: (angle about x in degrees, position) of the four red cubes, left to right.
PAPER_KEYS = (
    (0.0, (4.0, 0.0, 5.5)),
    (120.0, (2.0, 1.0, 1.5)),
    (240.0, (1.0, 2.0, 1.5)),
    (360.0, (0.0, 4.0, 5.5)),
)


def paper_interpolator(method="natural", **settings):
    """The paper's example keyed with the GL-style calls; ``settings`` go to
    :class:`~glinterp.Interpolator` (``W``, ``tension``, ...). The figures use 11
    samples and W = I."""
    interp = Interpolator(method, **settings)
    for angle, position in PAPER_KEYS:
        interp.ILoadIdentity()
        interp.IglTranslated(*position)
        interp.IglRotated(angle, 1, 0, 0)
        interp.IPushMatrix()
    return interp
