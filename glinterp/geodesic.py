"""The piecewise geodesic on SE(3) through keyframes (paper 8.1, metric G = alpha I)."""

import numpy as np

from .lie import so3_log
from .piecewise import Piecewise
from .sampling import KERNEL_GEODESIC, PoseWriter, SE3Curve

__all__ = ["GeodesicCurve"]


class GeodesicCurve(SE3Curve):
    """Piecewise minimum-distance curve on SE(3) (paper 8.1, metric G = alpha I).

    On segment k, with ``u = (t - t_k) / (t_{k+1} - t_k)``:
    ``R(u) = R_k exp(u log(R_k^T R_{k+1}))`` and the translation is linear.
    Keys 180 degrees apart have two such geodesics; the one ``so3_log`` picks
    is used.

    Parameters
    ----------
    times : ndarray, shape (K,)
        Strictly increasing knots, K >= 2.
    keys : ndarray, shape (K, 4, 4)
        Rigid transforms (validated by the caller).

    Notes
    -----
    With ``log(R_k^T R_{k+1}) = theta_k hat(a_k)``, ``|a_k| = 1``, Rodrigues'
    formula gives ``R(u) = R_k + sin(u theta_k) R_k A_k + (1 - cos(u theta_k))
    R_k A_k^2`` (``A_k = hat(a_k)``): per segment a fixed 12x4 matrix times
    ``[1, sin, 1 - cos, u]``, precomputed once, so a sample costs a sine, a
    cosine and a few multiply-adds, whatever the number of keys.

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp import rotation
    >>> curve = GeodesicCurve(np.array([0.0, 1.0]), np.stack([np.eye(4), rotation(90, 0, 0, 1)]))
    >>> bool(np.allclose(curve(0.5), rotation(45, 0, 0, 1)))
    True
    """

    def __init__(self, times: np.ndarray, keys: np.ndarray):
        self._times = times
        self._rotations = keys[:, :3, :3]
        self._translations = keys[:, :3, 3]
        relative = np.swapaxes(self._rotations[:-1], -1, -2) @ self._rotations[1:]
        self._omegas = so3_log(relative, check=False)
        self.domain = (float(times[0]), float(times[-1]))
        self._angles = np.linalg.norm(self._omegas, axis=-1)
        self._pieces_table = self._segment_table()
        self._pieces = Piecewise(times, self._pieces_table, self._basis)
        kernel = (KERNEL_GEODESIC, np.ascontiguousarray(times, dtype=np.float64), self._pieces_table,
                  np.ascontiguousarray(self._angles))
        self._poses = PoseWriter(self._pieces.into, None, kernel=kernel)

    def _segment_table(self):
        """(S, 12, 4): rows 0..2 the translation, 3..11 the rotation entries."""
        segments = len(self._angles)
        safe = np.where(self._angles > 0.0, self._angles, 1.0)
        skew = np.zeros((segments, 3, 3))
        a = self._omegas / safe[:, None]
        skew[:, 0, 1], skew[:, 0, 2], skew[:, 1, 2] = -a[:, 2], a[:, 1], -a[:, 0]
        skew -= np.swapaxes(skew, -1, -2)
        R = self._rotations[:-1]
        RA = R @ skew
        table = np.zeros((segments, 12, 4))
        table[:, :3, 0] = self._translations[:-1]
        table[:, :3, 3] = self._translations[1:] - self._translations[:-1]
        table[:, 3:, 0] = R.reshape(segments, 9)
        table[:, 3:, 1] = RA.reshape(segments, 9)
        table[:, 3:, 2] = (RA @ skew).reshape(segments, 9)
        return table

    def coefficient_bound(self) -> np.ndarray:
        """Bounds of ``|curve(t)|`` entries per segment: ``|c_0| + |c_1| + 2 |c_2| + |c_3|``
        for the basis ``[1, sin, 1 - cos, u]`` (each term at most 1, 1, 2, 1).

        Returns
        -------
        ndarray, shape (S, 12)

        Raises
        ------
        FloatingPointError
            Never under numpy's default error state (overflow gives inf).

        Examples
        --------
        >>> import numpy as np
        >>> keys = np.stack([np.eye(4)] * 2); keys[1, 0, 3] = 2.0
        >>> float(GeodesicCurve(np.array([0.0, 1.0]), keys).coefficient_bound().max())
        2.0
        """
        table = np.abs(self._pieces_table)
        with np.errstate(over="ignore", invalid="ignore"):
            return table[..., 0] + table[..., 1] + 2.0 * table[..., 2] + table[..., 3]

    def _basis(self, t, k):
        """``[1, sin(u theta), 1 - cos(u theta), u]`` per sample, shape (4, m)."""
        knots = self._times
        u = (t - knots[k]) / (knots[k + 1] - knots[k])
        phi = u * self._angles[k]
        out = np.empty((4, t.size))
        out[0] = 1.0
        np.sin(phi, out=out[1])
        np.sin(0.5 * phi, out=out[2])
        out[2] *= out[2]
        out[2] *= 2.0                # 1 - cos(phi) = 2 sin^2(phi / 2), no cancellation
        out[3] = u
        return out

    def write(self, t: np.ndarray, out: np.ndarray, *, gl: bool = False, inverse: bool = False,
              zeroed: bool = False) -> None:
        """Samples at ``t`` (m,) into ``out`` (m, 4, 4) or (m, 16).

        Parameters
        ----------
        t : ndarray, shape (m,), float64
        out : ndarray, shape (m, 4, 4) or (m, 16)
        gl, inverse, zeroed : bool
            As for :meth:`glinterp.sampling.PoseWriter.write`.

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
        >>> keys = np.stack([np.eye(4)] * 2); keys[1, 2, 3] = 4.0
        >>> out = np.empty((1, 4, 4))
        >>> GeodesicCurve(np.array([0.0, 1.0]), keys).write(np.array([0.25]), out, inverse=True)
        >>> (out[0, :3, 3] + 0.0).tolist()          # + 0.0: -0.0 prints as 0.0
        [0.0, 0.0, -1.0]
        """
        self._poses.write(t, out, gl=gl, inverse=inverse, zeroed=zeroed)
