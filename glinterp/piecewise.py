"""Segment look-up: evaluate ``table[k(t)] @ basis(t, k(t))`` for many ``t`` at once.

Every curve of the library is, on segment ``k``, a fixed coefficient matrix
times a small basis vector of ``t`` (cubic powers, Bernstein weights, or
``[1, sin, 1 - cos, u]`` for the geodesic). :class:`Piecewise` finds the
segment of each sample and combines, with one BLAS product per segment on
sorted parameters, like scipy's ``PPoly``.
"""

from collections.abc import Callable

import numpy as np

__all__ = ["Piecewise", "cubic_basis"]


class Piecewise:
    """``rows(t) = table[k(t)] @ basis(t, k(t))``, ``k`` the segment of ``t``.

    Parameters
    ----------
    breaks : ndarray, shape (S + 1,)
        Increasing segment bounds; ``t`` outside is extrapolated from the end
        segments (as ``PPoly`` does).
    table : ndarray, shape (S, R, B)
        Per-segment coefficient matrices.
    basis : callable
        ``basis(t, k)`` -> (B, m) for parameters ``t`` (m,) in segments ``k``
        (an int array like ``t``, or one int for a run of one segment).

    Notes
    -----
    On sorted parameters (``sample``, ``getGLInterpolation``) the samples of a
    segment are contiguous, so a chunk costs one BLAS product per segment it
    touches. When segments are short (many keys, few samples each) that loop
    would cost a Python call per segment, so the chunk instead repeats each
    segment's coefficients over its run, or, for unsorted ``t``, gathers them
    per sample: O(R B) per sample either way, independent of S.

    Examples
    --------
    >>> import numpy as np
    >>> breaks = np.array([0.0, 1.0, 2.0])
    >>> table = np.array([[[0.0, 1.0]], [[1.0, -1.0]]])   # t on [0, 1], then 2 - t
    >>> lines = Piecewise(breaks, table, lambda t, k: np.stack([np.ones_like(t), t - breaks[k]]))
    >>> out = np.empty((1, 3))
    >>> lines.into(np.array([0.5, 1.5, 0.25]), out)
    >>> out.tolist()
    [[0.5, 0.5, 0.25]]
    """

    # Use per-segment BLAS when a segment holds at least this many samples on
    # average: below, the ~8 us of Python per segment outweighs the gather.
    _MIN_RUN = 128

    def __init__(self, breaks: np.ndarray, table: np.ndarray,
                 basis: Callable[[np.ndarray, np.ndarray | int], np.ndarray]):
        self._breaks = np.ascontiguousarray(breaks, dtype=np.float64)
        self._table = table
        self._gather_table = np.ascontiguousarray(np.transpose(table, (1, 2, 0)))  # (R, B, S)
        self._basis = basis

    def into(self, t: np.ndarray, out: np.ndarray) -> None:
        """Evaluate at ``t`` (m,) into ``out`` (R, m).

        Parameters
        ----------
        t : ndarray, shape (m,), float64
            Parameters, sorted or not.
        out : ndarray, shape (R, m)
            Receives the rows.

        Returns
        -------
        None

        Raises
        ------
        ValueError
            If ``out`` has the wrong shape (numpy's error).

        Examples
        --------
        >>> import numpy as np
        >>> constant = Piecewise(np.array([0.0, 1.0]), np.ones((1, 1, 1)),
        ...                      lambda t, k: np.ones((1, t.size)))
        >>> out = np.empty((1, 2))
        >>> constant.into(np.array([0.0, 1.0]), out)
        >>> out.tolist()
        [[1.0, 1.0]]
        """
        if t.size > 1 and np.all(t[1:] >= t[:-1]):
            self._into_sorted(t, out)
        else:
            k = self._segment_of(t)
            self._combine(self._gather_table[:, :, k], self._basis(t, k), out)

    def _segment_of(self, t):
        k = np.searchsorted(self._breaks, t, side="right") - 1
        return np.clip(k, 0, len(self._table) - 1)

    def _into_sorted(self, t, out):
        """Sorted ``t``: its samples come in runs, one per segment."""
        first, last = (int(k) for k in self._segment_of(t[[0, -1]]))
        # Sample i is in segment k when breaks[k] <= t_i < breaks[k + 1] (as PPoly).
        cuts = np.searchsorted(t, self._breaks[first + 1:last + 1], side="left")
        edges = np.concatenate([[0], cuts, [t.size]])
        if (last - first + 1) * self._MIN_RUN <= t.size:
            for segment, lo, hi in zip(range(first, last + 1), edges[:-1].tolist(), edges[1:].tolist()):
                if hi > lo:
                    np.matmul(self._table[segment], self._basis(t[lo:hi], segment), out=out[:, lo:hi])
            return
        # Short runs: repeat each segment's coefficients over its run (2x faster
        # than a per-sample gather by index).
        counts = np.diff(edges)
        k = np.repeat(np.arange(first, last + 1), counts)
        G = np.repeat(self._gather_table[:, :, first:last + 1], counts, axis=2)
        self._combine(G, self._basis(t, k), out)

    @staticmethod
    def _combine(G, P, out):
        """``out[r] = sum_b G[r, b] P[b]``: per-sample coefficients G (R, B, m), basis P (B, m)."""
        np.multiply(G[:, 0], P[0], out=out)
        for b in range(1, P.shape[0]):
            out += G[:, b] * P[b]


def cubic_basis(breaks: np.ndarray) -> Callable[[np.ndarray, np.ndarray | int], np.ndarray]:
    """The basis of a ``PPoly`` of order 4: ``[dt^3, dt^2, dt, 1]``, ``dt = t - breaks[k]``.

    Parameters
    ----------
    breaks : ndarray, shape (S + 1,)
        The segment bounds.

    Returns
    -------
    callable
        ``basis(t, k)`` -> (4, m), in scipy ``PPoly``'s coefficient order.

    Raises
    ------
    IndexError
        When called with a segment outside ``breaks`` (internal use).

    Examples
    --------
    >>> import numpy as np
    >>> cubic_basis(np.array([1.0, 3.0]))(np.array([3.0]), 0).ravel().tolist()
    [8.0, 4.0, 2.0, 1.0]
    """
    def basis(t, k):
        dt = t - breaks[k]
        out = np.empty((4, t.size))
        out[3] = 1.0
        out[2] = dt
        np.multiply(dt, dt, out=out[1])
        np.multiply(out[1], dt, out=out[0])
        return out
    return basis
