"""The piecewise geodesic on SE(3) through keyframes (paper 8.1, metric G = alpha I)."""

import numpy as np

from .backends import backend
from .curve_derivatives import geodesic_jet, rate_arrays
from .motion import FRAMES
from .errors import GlinterpError
from .lie import so3_log
from .piecewise import Piecewise
from .sampling import KERNEL_GEODESIC, PoseWriter, SE3Curve
from .splines import closed_keys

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
    period : float, optional
        Closed loop: the time, after ``times[-1]``, at which the curve is back
        at ``keys[0]``; the closing segment from the last key to the first is
        added (the same geodesic formula), and the curve runs over
        ``[times[0], period]``.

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
    >>> loop = GeodesicCurve(np.array([0.0, 1.0]), np.stack([np.eye(4), rotation(90, 0, 0, 1)]), period=2.0)
    >>> bool(np.allclose(loop(1.5), rotation(45, 0, 0, 1)))
    True
    """

    def __init__(self, times: np.ndarray, keys: np.ndarray, *, period: float | None = None):
        if period is not None:
            times, keys = closed_keys(times, keys, period)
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
        #: The segment bounds (the key times): the velocity jumps there.
        self.breaks = times
        # geodesic_jet's layout: rotation rows first, then the translation.
        self._jet_table = np.ascontiguousarray(np.concatenate([self._pieces_table[:, 3:],
                                                               self._pieces_table[:, :3]], axis=1))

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

    def derivatives(self, t: np.ndarray, order: int) -> list:
        """Poses and their first ``order`` time derivatives at ``t``, analytic.

        Parameters
        ----------
        t : ndarray, shape (n,)
            At a key time, the segment that starts there (the last segment at
            the end): the velocity jumps at the keys.
        order : int
            0 to 3.

        Returns
        -------
        list of ndarray, each shape (n, 4, 4)
            ``[M, M', ...]`` (:func:`glinterp.curve_derivatives.geodesic_jet`);
            on segment k the body angular velocity is the constant
            ``log(R_k^T R_{k+1}) / (t_{k+1} - t_k)``.

        Raises
        ------
        GlinterpError
            ``order`` outside 0 .. 3 (TypeError if not an int).

        Examples
        --------
        >>> import numpy as np
        >>> from glinterp import rotation
        >>> curve = GeodesicCurve(np.array([0.0, 2.0]), np.stack([np.eye(4), rotation(90, 0, 0, 1)]))
        >>> dM = curve.derivatives(np.array([0.0]), 1)[1]
        >>> round(float(dM[0, 1, 0]), 12)          # pi/2 turned in 2 time units: rate pi/4
        0.785398163397
        """
        return geodesic_jet(self._times, self._angles, self._jet_table, t, order)

    def rates(self, t: np.ndarray, order: int, *, frame: str = "world", inverse: bool = False,
              out: list | None = None) -> list:
        """Angular and linear velocity (and acceleration) in closed form: the fast path.

        Parameters
        ----------
        t : ndarray, shape (n,)
            At a key time, the segment that starts there (the last one at the end).
        order : {1, 2}
        frame : {"world", "body"}
        inverse : bool
            The rates of the inverse poses (``interpolate_inverse``).
        out : list of ndarray, each shape (n, 6), optional
            Where to write the rates (:func:`glinterp.curve_derivatives.rate_arrays`);
            new arrays if not given.

        Returns
        -------
        list of ndarray, each shape (n, 6)
            ``[[omega, v]]`` or ``[[omega, v], [d omega/dt, d2p/dt2]]`` (``out``
            if given). On segment
            k the body rate ``w = log(R_k^T R_{k+1}) / h_k`` and ``p' = (p_{k+1} -
            p_k) / h_k`` are constant: ``omega_world = R w``, both accelerations
            are 0. For the inverse ``[[R^T, -R^T p], [0, 1]]``: ``omega_world =
            -w``, ``omega_body = -R w``, ``v = w x q - R^T p'`` and ``d2p/dt2 =
            -w x (w x q) + 2 w x (R^T p')`` with ``q = R^T p``; the angular
            acceleration is 0 again. Under the ``"numba"`` backend the same
            formulas run compiled, one pass per sample (glinterp/rate_kernels.py).

        Raises
        ------
        GlinterpError
            ``order`` not 1 or 2, ``frame`` not "world" or "body".

        Examples
        --------
        >>> import numpy as np
        >>> from glinterp import rotation
        >>> curve = GeodesicCurve(np.array([0.0, 2.0]), np.stack([np.eye(4), rotation(90, 0, 0, 1)]))
        >>> curve.rates(np.array([1.0]), 1)[0].round(12).tolist()
        [[0.0, 0.0, 0.785398163397, 0.0, 0.0, 0.0]]
        """
        if isinstance(order, (bool, np.bool_)) or order not in (1, 2):
            raise GlinterpError(f"order must be 1 or 2 for rates, got {order!r}")
        if frame not in FRAMES:
            raise GlinterpError(f"frame must be 'world' or 'body', got {frame!r}")
        t = np.asarray(t, dtype=np.float64).reshape(-1)
        out = rate_arrays(t.size, order, out)
        if backend() == "numba":
            return self._rates_compiled(t, order, frame, inverse, out)
        k = np.clip(np.searchsorted(self._times, t, side="right") - 1, 0, len(self._angles) - 1)
        h = (self._times[k + 1] - self._times[k])[:, None]
        w = self._omegas[k] / h
        dp = (self._translations[k + 1] - self._translations[k]) / h
        M = self(t)
        R = M[:, :3, :3]
        if not inverse:
            out[0][:, :3] = np.einsum("nij,nj->ni", R, w) if frame == "world" else w
            out[0][:, 3:] = dp
            if order == 2:
                out[1][:] = 0.0
            return out
        q = np.einsum("nji,nj->ni", R, M[:, :3, 3])              # R^T p
        u = np.einsum("nji,nj->ni", R, dp)                        # R^T p'
        out[0][:, :3] = -w if frame == "world" else -np.einsum("nij,nj->ni", R, w)
        out[0][:, 3:] = np.cross(w, q) - u
        if order == 2:
            out[1][:, :3] = 0.0
            out[1][:, 3:] = -np.cross(w, np.cross(w, q)) + 2.0 * np.cross(w, u)
        return out

    def _rates_compiled(self, t, order, frame, inverse, out):
        """:meth:`rates` by the compiled kernel (glinterp/rate_kernels.py), the same formulas."""
        from . import rate_kernels
        rate_kernels.geodesic_rates(np.ascontiguousarray(t), np.ascontiguousarray(self._times, dtype=np.float64),
                                    self._pieces_table, np.ascontiguousarray(self._angles),
                                    np.ascontiguousarray(self._omegas), order, frame == "world", bool(inverse),
                                    out[0], out[-1])
        return out
