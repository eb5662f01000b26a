"""The keyframes of the paper's figures (Garpestad 2009, section 12)."""

import numpy as np

from .glmatrix import rotation, translation
from .interpolator import Interpolator

__all__ = ["PAPER_KEYS", "PAPER_MATRICES", "paper_interpolator"]

#: The four red cubes of the paper's figures, left to right, as the paper
#: places them: ``(angle, (x, y, z))`` pairs, a rotation by ``angle`` degrees
#: about the x axis at position ``(x, y, z)``, i.e. the key
#: ``glTranslated(x, y, z); glRotated(angle, 1, 0, 0)``. Not matrices: see
#: :data:`PAPER_MATRICES` for the same keys as 4x4 transforms.
PAPER_KEYS = (
    (0.0, (4.0, 0.0, 5.5)),
    (120.0, (2.0, 1.0, 1.5)),
    (240.0, (1.0, 2.0, 1.5)),
    (360.0, (0.0, 4.0, 5.5)),
)

#: The same four keys as 4x4 rigid transforms, shape (4, 4, 4) (read-only),
#: ``translation(x, y, z) @ rotation(angle, 1, 0, 0)`` per entry of
#: :data:`PAPER_KEYS`: what ``Interpolator(keys=...)`` and ``inputdata`` accept.
PAPER_MATRICES = np.array([translation(*position) @ rotation(angle, 1, 0, 0)
                           for angle, position in PAPER_KEYS])
PAPER_MATRICES.flags.writeable = False


def paper_interpolator(method: str = "natural", **settings) -> Interpolator:
    """The paper's example keyed with the GL-style calls.

    Parameters
    ----------
    method : {"natural", "cardinal", "bezier", "geodesic"}
    **settings
        Keyword settings of :class:`~glinterp.Interpolator` (``W``,
        ``tension``, ``interpolate_inverse``). The figures use 11 samples and
        W = I.

    Returns
    -------
    Interpolator
        With the four keys of :data:`PAPER_KEYS`.

    Raises
    ------
    TypeError, GlinterpError
        As :class:`~glinterp.Interpolator`.

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp import Interpolator, PAPER_MATRICES, paper_interpolator
    >>> interp = paper_interpolator("cardinal", tension=0.5)
    >>> np.array_equal(interp.keys, PAPER_MATRICES)
    True
    >>> bool(np.allclose(interp.sample(11), Interpolator("cardinal", tension=0.5,
    ...                                                  keys=PAPER_MATRICES).sample(11)))
    True
    """
    interp = Interpolator(method, **settings)
    for angle, position in PAPER_KEYS:
        interp.ILoadIdentity()
        interp.IglTranslated(*position)
        interp.IglRotated(angle, 1, 0, 0)
        interp.IPushMatrix()
    return interp
