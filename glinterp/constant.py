"""The constant SE(3) curve: what an interpolator with a single key follows."""

import numpy as np

from .errors import GlinterpError
from .lie import inverse as se3_inverse
from .sampling import SE3Curve, check_translations

__all__ = ["ConstantCurve", "MAX_ORDER"]

#: The highest derivative order :meth:`ConstantCurve.derivatives` gives.
MAX_ORDER = 3


class ConstantCurve(SE3Curve):
    """The curve that stays at one pose: ``M(t) = pose`` for every ``t``.

    A single key is a static object or a static camera (ported code that keys
    one ``gluLookAt``); every method interpolates one key by this curve, whose
    derivatives are all zero.

    Parameters
    ----------
    pose : ndarray, shape (4, 4)
        A rigid transform (validated by the caller); copied.
    domain : tuple of float
        ``(t_start, t_end)`` the curve reports; the pose is the same over it.
    inverse_pose : ndarray, shape (4, 4), optional
        The exact inverse to write for ``inverse=True``. The interpolator
        passes the user's key here when it interpolates inverted keys, so that
        a single key comes back bit for bit, not as the inverse of its inverse
        (which can differ in the last bit). Default: ``inverse(pose)``.

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp import translation
    >>> curve = ConstantCurve(translation(1, 2, 3), (0.0, 1.0))
    >>> curve(np.array([0.0, 0.7]))[:, :3, 3].tolist()
    [[1.0, 2.0, 3.0], [1.0, 2.0, 3.0]]
    >>> [float(np.abs(d).max()) for d in curve.derivatives(np.array([0.5]), 2)[1:]]
    [0.0, 0.0]
    >>> curve.breaks.tolist()
    [0.0, 1.0]
    """

    def __init__(self, pose: np.ndarray, domain: tuple[float, float], *,
                 inverse_pose: np.ndarray | None = None):
        self._pose = np.array(pose, dtype=np.float64)
        self._inverse = se3_inverse(self._pose) if inverse_pose is None else np.array(inverse_pose, dtype=np.float64)
        self.domain = (float(domain[0]), float(domain[1]))
        #: The curve's piece bounds: one piece over the whole domain.
        self.breaks = np.array(self.domain)

    def write(self, t: np.ndarray, out: np.ndarray, *, gl: bool = False, inverse: bool = False,
              zeroed: bool = False) -> None:
        """The pose (or its inverse) at every ``t`` (n,), into ``out`` (n, 4, 4) or (n, 16).

        Parameters
        ----------
        t : ndarray, shape (n,)
            Only its length matters.
        out : ndarray, shape (n, 4, 4), or (n, 16) with ``gl`` (column-major)
        gl, inverse, zeroed : bool
            As for :meth:`glinterp.sampling.PoseWriter.write` (``zeroed`` needs
            no special case here).

        Returns
        -------
        None

        Raises
        ------
        ValueError
            If ``out`` cannot hold ``t.size`` poses (numpy's error).

        Examples
        --------
        >>> import numpy as np
        >>> from glinterp import translation
        >>> out = np.empty((2, 16), dtype=np.float32)
        >>> ConstantCurve(translation(1, 2, 3), (0.0, 1.0)).write(np.zeros(2), out, gl=True, inverse=True)
        >>> out[1, 12:].tolist()
        [-1.0, -2.0, -3.0, 1.0]
        """
        matrix = self._inverse if inverse else self._pose
        if np.size(t):
            check_translations(matrix[:3, 3:], np.ravel(t)[:1], out.dtype)
        out = out[:np.size(t)]
        out[...] = matrix.T.reshape(16) if gl else matrix

    def derivatives(self, t: np.ndarray, order: int) -> list:
        """``[M(t), dM/dt, d2M/dt2, ...][:order + 1]``: the pose, then zeros.

        Parameters
        ----------
        t : array_like, shape (n,)
        order : int
            0 to :data:`MAX_ORDER`.

        Returns
        -------
        list of ndarray, each shape (n, 4, 4)
            ``order + 1`` arrays: the pose repeated, then ``order`` zero
            arrays (every derivative of a constant is zero, including the
            bottom rows).

        Raises
        ------
        TypeError
            ``order`` not an int.
        GlinterpError
            ``order`` outside 0 .. :data:`MAX_ORDER`.

        Examples
        --------
        >>> import numpy as np
        >>> jet = ConstantCurve(np.eye(4), (0.0, 1.0)).derivatives(np.array([0.1, 0.9]), 1)
        >>> [d.shape for d in jet], float(jet[1].max())
        ([(2, 4, 4), (2, 4, 4)], 0.0)
        """
        if isinstance(order, (bool, np.bool_)) or not isinstance(order, (int, np.integer)):
            raise TypeError(f"order must be an int, got {type(order).__name__} {order!r}")
        if not 0 <= order <= MAX_ORDER:
            raise GlinterpError(f"order must be 0 .. {MAX_ORDER}, got {order}")
        n = np.asarray(t, dtype=np.float64).size
        return [np.repeat(self._pose[None], n, axis=0)] + [np.zeros((n, 4, 4)) for _ in range(int(order))]
