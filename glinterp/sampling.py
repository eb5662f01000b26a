"""Fast chunked evaluation of SE(3) curves into a caller's array.

Every curve of the library is, per segment, a fixed matrix times a small basis
vector of ``t`` (:mod:`glinterp.piecewise`). A chunk of samples is evaluated
as one BLAS product per segment, written as structure of arrays (one row per
matrix entry) into the buffer of the Newton polar iteration
(:mod:`glinterp._polar`), projected there in place, and the poses are written
into the caller's output in the requested layout (4x4 math convention or
OpenGL column-major, float64 or float32, optionally inverted).

This module is the only one that knows the kernel's padded buffer layout. A
curve only fills the :data:`ROWS` evaluated rows, in this order: rows 0..2
the translation, rows 3..11 the rotation block, row-major (for an ambient
curve: the 3x3 block times the metric ``W``, see :func:`ambient_rows`).
Behind them, rows 12..17 are the periodic padding of the Newton kernel.

The same chunk driver projects plain batches of matrices for
:func:`glinterp.project_so3` (:func:`newton_rotations`): one Newton driver,
one set of acceptance rules, and the SVD for every matrix it hands back.
"""

import threading
from collections.abc import Callable

import numpy as np
from numpy.typing import DTypeLike

from ._polar import CHUNK, rotation_factor_scaled, scratch
from . import lie
from .backends import backend
from .errors import GlinterpError

__all__ = ["ROWS", "CHUNK", "SE3Curve", "PoseWriter", "ambient_rows",
           "newton_rotations", "KERNEL_CUBIC", "KERNEL_GEODESIC", "KERNEL_BEZIER", "KERNEL_ROTATION_VECTOR",
           "write_compiled", "scatter_rows", "sorting_order", "check_translations"]

#: Curve kinds of the compiled kernels (:mod:`glinterp.kernels`): a piecewise
#: cubic (``PPoly`` coefficients), the piecewise geodesic, a Bezier curve, a
#: rotation-vector curve (the minimum-acceleration method).
KERNEL_CUBIC, KERNEL_GEODESIC, KERNEL_BEZIER, KERNEL_ROTATION_VECTOR = 0, 1, 2, 3


def write_compiled(kernel: tuple, t: np.ndarray, out: np.ndarray, *, gl: bool = False,
                   inverse: bool = False) -> bool:
    """Write rigid poses by the compiled kernel if the ``"numba"`` backend is active.

    For curves whose rows are already a rigid transform (no projection).

    Parameters
    ----------
    kernel : tuple
        ``(kind, breaks, table, extra)`` (see :class:`PoseWriter`).
    t : ndarray, shape (n,), float64
    out : ndarray, shape (n, 4, 4) or (n, 16)
    gl, inverse : bool
        As for :meth:`PoseWriter.write`.

    Returns
    -------
    bool
        True if the poses were written, False under the numpy backend (the
        caller then runs its numpy path).

    Raises
    ------
    GlinterpError
        A pose that overflows float64.

    Examples
    --------
    >>> import numpy as np
    >>> table = np.zeros((1, 12, 4)); table[0, [3, 7, 11], 0] = 1.0      # identity rotation
    >>> table[0, 0, 3] = 2.0                                              # x = 2 u
    >>> out = np.empty((1, 4, 4))
    >>> kernel = (KERNEL_GEODESIC, np.array([0.0, 1.0]), table, np.zeros(1))
    >>> done = write_compiled(kernel, np.array([0.5]), out)
    >>> bool(not done or out[0, 0, 3] == 1.0)
    True
    """
    if backend() != "numba":
        return False
    PoseWriter(None, None, kernel=kernel).write(np.ascontiguousarray(t, dtype=np.float64), out,
                                                gl=gl, inverse=inverse)
    return True

#: Rows a curve evaluates per sample: translation (0..2), rotation row-major (3..11).
ROWS = 12
_TRANSLATION = 0
_ROTATION = 3
# The kernel's buffer: the rotation rows plus 6 rows of periodic padding.
_BUFFER_ROWS = ROWS + 6


class SE3Curve:
    """Base of curves on SE(3) that write their samples into a caller's buffer.

    A subclass defines ``domain`` and ``write(t, out, *, gl=False,
    inverse=False, zeroed=False)``; calling the curve allocates the buffer.

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp.geodesic import GeodesicCurve
    >>> curve = GeodesicCurve(np.array([0.0, 1.0]), np.stack([np.eye(4)] * 2))
    >>> curve(np.array([0.5])).shape
    (1, 4, 4)
    """

    domain: tuple[float, float]

    def __call__(self, t: np.ndarray) -> np.ndarray:
        """Poses at ``t`` (...), shape (..., 4, 4): ``write`` into a new array.

        Parameters
        ----------
        t : ndarray
            Curve parameters, any shape, inside ``domain`` (not checked here).

        Returns
        -------
        ndarray, shape t.shape + (4, 4)

        Raises
        ------
        NotImplementedError
            If the subclass does not define ``write``.

        Examples
        --------
        >>> import numpy as np
        >>> from glinterp.geodesic import GeodesicCurve
        >>> GeodesicCurve(np.array([0.0, 1.0]), np.stack([np.eye(4)] * 2))(0.5)[3].tolist()
        [0.0, 0.0, 0.0, 1.0]
        """
        t = np.asarray(t, dtype=np.float64)
        out = np.empty(t.shape + (4, 4))
        self.write(t.reshape(-1), out.reshape(-1, 4, 4))
        return out

    def write(self, t: np.ndarray, out: np.ndarray, *, gl: bool = False, inverse: bool = False,
              zeroed: bool = False) -> None:
        """Write the poses at ``t`` into ``out`` (see :meth:`PoseWriter.write`).

        Parameters
        ----------
        t : ndarray, shape (n,)
        out : ndarray, shape (n, 4, 4) or (n, 16)
        gl, inverse, zeroed : bool

        Returns
        -------
        None

        Raises
        ------
        NotImplementedError
            Always, in the base class.

        Examples
        --------
        >>> SE3Curve().write(None, None)
        Traceback (most recent call last):
        ...
        NotImplementedError: SE3Curve subclasses define write()
        """
        raise NotImplementedError("SE3Curve subclasses define write()")


def ambient_rows(entries: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Ambient 3x4 entries (..., 12) -> the evaluated rows (..., 12) to project under ``W``.

    Parameters
    ----------
    entries : ndarray, shape (..., 12)
        The 3x4 upper block of ambient matrices, row-major.
    W : ndarray, shape (3, 3)
        The projection metric.

    Returns
    -------
    ndarray, shape (..., 12)
        Translation, then the rotation block times ``W`` (row-major). Every
        ambient curve is linear in its key values, so the curve of ``A_k W``
        is the curve of ``A_k`` times ``W``, and the projection of ``A`` under
        ``W`` is the rotation factor of ``A W``.

    Raises
    ------
    ValueError
        If the shapes do not match (numpy's error; internal use).

    Examples
    --------
    >>> import numpy as np
    >>> ambient_rows(np.arange(12.0), np.eye(3)).tolist()[:4]
    [3.0, 7.0, 11.0, 0.0]
    """
    blocks = entries.reshape(entries.shape[:-1] + (3, 4))
    rotation = (blocks[..., :3] @ W).reshape(entries.shape[:-1] + (9,))
    return np.concatenate([blocks[..., 3], rotation], axis=-1)


def _chunks(n, fill, emit, project):
    """The one chunk driver: ``fill(start, stop, V)`` writes the evaluated rows
    of samples ``start:stop`` into ``V`` (ROWS, m); with ``project`` the
    rotation rows are replaced by ``Y`` with ``Y * scale`` (scale (m,)) the
    rotation factors; ``emit(start, stop, V, scale)`` consumes the chunk.
    Returns the sample indices the Newton iteration did not accept (their rows
    are garbage)."""
    V, work = scratch(_BUFFER_ROWS)
    rejected = []
    for start in range(0, n, CHUNK):
        stop = min(start + CHUNK, n)
        m = stop - start
        Vm = V[:, :m]
        fill(start, stop, Vm[:ROWS])
        scale = 1.0
        if project:
            ok, scale = rotation_factor_scaled(Vm[_ROTATION:].reshape(5, 3, m), work[..., :m])
            if not ok.all():
                rejected.append(start + np.flatnonzero(~ok))
        emit(start, stop, Vm, scale)
    return np.concatenate(rejected) if rejected else np.empty(0, dtype=np.intp)


def newton_rotations(M: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Rotation factors of ``M`` (n, 3, 3) into ``out`` by the Newton polar iteration.

    Parameters
    ----------
    M : ndarray, shape (n, 3, 3), float64
        Finite matrices.
    out : ndarray, shape (n, 3, 3), float64
        Receives the orthogonal polar factors.

    Returns
    -------
    ndarray of intp
        The indices the iteration did not accept (``det <= 0``, ill
        conditioned, extreme scale, not converged): ``out`` is garbage
        there and the caller computes them by the SVD.

    Raises
    ------
    ValueError
        If the shapes do not match (numpy's error; internal use).

    Examples
    --------
    >>> import numpy as np
    >>> out = np.empty((2, 3, 3))
    >>> newton_rotations(np.stack([2 * np.eye(3), -np.eye(3)]), out).tolist()
    [1]
    >>> bool(np.allclose(out[0], np.eye(3)))
    True
    """
    if backend() == "numba":
        from . import kernels
        rejected = np.zeros(len(M), dtype=bool)
        # The kernel reads and writes flat C-ordered rows: reshaping a stack in another
        # layout (a transposed one, say) copies it, so the results go through one.
        target = out if out.flags.c_contiguous else np.empty(out.shape)
        kernels.polar_batch(np.ascontiguousarray(M).reshape(-1, 9), target.reshape(-1, 9), rejected)
        if target is not out:
            out[...] = target
        return np.flatnonzero(rejected)

    def fill(start, stop, V):
        V[_ROTATION:].reshape(3, 3, stop - start)[...] = M[start:stop].transpose(1, 2, 0)

    def emit(start, stop, V, scale):
        rotation = V[_ROTATION:ROWS].reshape(3, 3, stop - start)
        np.multiply(rotation.transpose(2, 0, 1), scale[:, None, None], out=out[start:stop])

    return _chunks(len(M), fill, emit, project=True)


class PoseWriter:
    """Chunked SE(3) samples written straight into an output array.

    Parameters
    ----------
    rows_into : callable
        ``rows_into(t, V)`` fills ``V`` (:data:`ROWS`, m) for parameters ``t``
        (m,): translation rows, then rotation rows (see the module notes).
    exact : callable or None
        ``exact(t)`` -> (m, 4, 4), the reference evaluation and SVD
        projection, for the samples the Newton iteration does not accept.
        None: the rows are already a rigid transform (no projection).
    kernel : tuple, optional
        ``(kind, breaks, table, extra)``: the same curve described for the
        compiled kernels of :mod:`glinterp.kernels` (the ``"numba"`` backend,
        :mod:`glinterp.backends`); without it the numpy path always runs.

    Notes
    -----
    The last step, structure of arrays (one row per entry) to the caller's
    row-per-pose layout, is a transposition: each of the 16 output columns is
    written from its source row in one strided ufunc call (the Newton scale
    multiplied in on the way, float32 cast on the way), ~1 ns per entry, the
    cost of numpy's transposed copy without its intermediate. (A BLAS product
    with a 0/1 placement matrix is exact too but slower on one core.)

    Examples
    --------
    >>> import numpy as np
    >>> def rows(t, V):                    # the identity rotation, translation (t, 0, 0)
    ...     V[:] = 0.0
    ...     V[0] = t
    ...     V[[3, 7, 11]] = 1.0
    >>> out = np.empty((2, 4, 4))
    >>> PoseWriter(rows, None).write(np.array([0.0, 2.0]), out)
    >>> out[1, :3, 3].tolist()
    [2.0, 0.0, 0.0]
    """

    #: Samples per chunk, as the Newton kernel's scratch.
    CHUNK = CHUNK

    def __init__(self, rows_into: Callable[[np.ndarray, np.ndarray], None],
                 exact: Callable[[np.ndarray], np.ndarray] | None, *, kernel: tuple | None = None):
        self._rows_into = rows_into
        self._exact = exact
        self._kernel = kernel

    def write(self, t: np.ndarray, out: np.ndarray, *, gl: bool = False, inverse: bool = False,
              zeroed: bool = False) -> None:
        """Write the poses at ``t`` into ``out``.

        Parameters
        ----------
        t : ndarray, shape (n,), float64
        out : ndarray, shape (n, 4, 4) or (n, 16), C-contiguous, float dtype
            Math convention when ``gl`` is False; OpenGL column-major rows
            (``M.T.ravel()``) when True. Float32 is rounded once, from the
            float64 result.
        gl : bool
        inverse : bool
            Write ``[[R^T, -R^T p], [0, 1]]`` instead of ``[[R, p], [0, 1]]``.
        zeroed : bool
            ``out`` is known to hold zeros (``np.zeros``). Part of every curve's
            ``write`` protocol, for writers that write entry by entry and may
            skip the zero ones; this one writes every pose whole either way
            (its chunks are built as rows, then copied once).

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
        >>> from glinterp.geodesic import GeodesicCurve
        >>> keys = np.stack([np.eye(4)] * 2); keys[1, 0, 3] = 2.0
        >>> out = np.zeros((1, 16), dtype=np.float32)
        >>> GeodesicCurve(np.array([0.0, 1.0]), keys).write(np.array([0.5]), out, gl=True)
        >>> out[0, 12:].tolist()
        [1.0, 0.0, 0.0, 1.0]
        """
        n = t.size
        flat = out.reshape(n, 16)
        if self._kernel is not None and backend() == "numba":
            bad = self._write_compiled(t, flat, gl, inverse)
        else:
            bad = self._write_numpy(t, flat, gl, inverse)
        if bad.size:
            poses = self._exact(t[bad])
            if inverse:
                poses = lie.inverse(poses, check=False)
            check_translations(poses[:, :3, 3].T, t[bad], flat.dtype)
            flat[bad] = (np.swapaxes(poses, -1, -2) if gl else poses).reshape(-1, 16)

    def _write_compiled(self, t, flat, gl, inverse):
        """The fused kernel; returns the samples to recompute by the exact path."""
        from . import kernels
        kind, breaks, table, extra = self._kernel
        rejected = np.zeros(t.size, dtype=bool)
        first_bad = kernels.write_poses(t, kernels.evaluation_order(t, kind, breaks.size - 1), kind, breaks, table, extra,
                                        flat.reshape(-1), gl, inverse, self._exact is not None, rejected,
                                        float(np.finfo(flat.dtype).max))
        if first_bad >= 0:
            at = t[first_bad:first_bad + 1]
            pose = np.full((1, 4, 4), np.inf)
            if flat.dtype != np.float64:
                self.write(at, pose, inverse=inverse)    # raises if float64 overflows too
            raise _beyond_error(pose[0, :3, 3], float(at[0]), flat.dtype)
        return np.flatnonzero(rejected)

    def _write_numpy(self, t, flat, gl, inverse):
        """The chunked numpy path; returns the samples to recompute by the exact path.

        Unsorted ``t`` is sorted once (one chunk of output then comes from a
        few segments, one BLAS product each) and each chunk scattered back.
        The sort is exact, not a coarser grouping that would also give each
        chunk few segments: a sample's rows are one column of a BLAS product,
        and OpenBLAS rounds a column differently with the run's length and
        the column's place in it (a run of one sample is even a matrix-vector
        product), so only the sorted chunks give the sorted evaluation's bits.
        """
        n = t.size
        order = None
        if n > 1 and not np.all(t[1:] >= t[:-1]):
            order, t = sorting_order(t)
        rotation_columns, translation_columns, constant_columns = _placement(gl, inverse)

        def fill(start, stop, V):
            self._rows_into(t[start:stop], V)

        def emit(start, stop, V, scale):
            if inverse:
                _invert_translation(V, scale)
            check_translations(V[_TRANSLATION:_TRANSLATION + 3], t[start:stop], flat.dtype)
            m = stop - start
            # The 16 entries as contiguous rows, then one transposed copy: 146 against
            # 218 us per chunk of 8,192 poses for 16 strided column writes (measured).
            for row, column in rotation_columns:
                np.multiply(V[row], scale, out=pose_rows[column, :m])
            for row, column in translation_columns:
                pose_rows[column, :m] = V[row]
            if order is None:
                np.copyto(flat[start:stop], pose_rows[:, :m].T)
            else:
                np.copyto(chunk_buffer[:m], pose_rows[:, :m].T)
                scatter_rows(flat, order[start:stop], chunk_buffer[:m])

        pose_rows = _pose_rows(flat.dtype, constant_columns)
        chunk_buffer = None if order is None else np.empty((min(n, CHUNK), 16), dtype=flat.dtype)
        bad = _chunks(n, fill, emit, project=self._exact is not None)
        return bad if order is None else order[bad]


def sorting_order(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The stable sorting order of ``t``, and ``t`` in that order, by one sort of integer keys.

    Parameters
    ----------
    t : ndarray, shape (n,), float64
        Values to sort (NaN sorts last, though not always in its original order).

    Returns
    -------
    order : ndarray of int64, shape (n,)
        ``np.argsort(t, kind="stable")``: ``t[order]`` is non-decreasing and
        equal values keep their original order, except that every -0.0
        comes before every 0.0.
    sorted_t : ndarray, shape (n,), float64
        ``t[order]``.

    Raises
    ------
    ValueError
        If ``t`` cannot be read as float64 (numpy's error).

    Notes
    -----
    ``np.argsort`` of 100,000 floats costs ~1.3 ms on one core of the
    development machine (the stable one ~8 ms), ``np.sort`` of as many 64-bit
    integers ~0.5 ms: numpy's vectorized sort, which only sorts values. So
    the index rides in the keys: the float's bits mapped to an unsigned
    integer of the same order (sign bit set for ``t >= 0``, every bit
    flipped for ``t < 0``), their low ``b = bit_length(n - 1)`` bits replaced
    by the sample's index. The keys are distinct, so the sort is stable by
    construction and the low bits of the sorted keys are the order. Values
    that share all but those low bits (within ``2**b`` ulps of each other:
    a few pairs among 10^6 uniform random samples) come out in index order
    rather than value order; one pass finds them, and a stable sort of the
    nearly sorted values (timsort: a merge of long runs) puts them right.

    Examples
    --------
    >>> import numpy as np
    >>> order, sorted_t = sorting_order(np.array([0.5, -1.0, 0.5, 0.0, -0.0, 2.0]))
    >>> order.tolist(), sorted_t.tolist()
    ([1, 4, 3, 0, 2, 5], [-1.0, -0.0, 0.0, 0.5, 0.5, 2.0])
    """
    t = np.ascontiguousarray(t, dtype=np.float64)
    n = t.size
    low = np.int64((1 << max((n - 1).bit_length(), 1)) - 1)
    bits = t.view(np.int64)
    keys = bits >> 63                       # 0 for t >= 0, -1 (every bit) for t < 0
    keys |= np.int64(-1 << 63)
    keys ^= bits
    keys &= ~low
    keys |= np.arange(n, dtype=np.int64)
    keys.view(np.uint64).sort()
    order = np.bitwise_and(keys, low, out=keys)
    sorted_t = t[order]
    if not np.all(sorted_t[1:] >= sorted_t[:-1]):
        fix = np.argsort(sorted_t, kind="stable")
        order, sorted_t = order[fix], sorted_t[fix]
    return order, sorted_t


def scatter_rows(out: np.ndarray, where: np.ndarray, rows: np.ndarray) -> None:
    """``out[where] = rows`` for C-contiguous (n, ...) arrays, each row copied as one block.

    Parameters
    ----------
    out : ndarray, shape (n, ...), C-contiguous
    where : ndarray of int, shape (m,)
    rows : ndarray, shape (m, ...), same dtype and row shape as ``out``, C-contiguous

    Returns
    -------
    None

    Raises
    ------
    ValueError
        If the shapes or dtypes differ (numpy's error).

    Notes
    -----
    Viewing each row as one opaque item (a numpy ``void`` of the row's bytes)
    makes the scatter one copy per row instead of one per entry: about 2x
    faster for rows of 16 numbers.

    Examples
    --------
    >>> import numpy as np
    >>> out = np.zeros((3, 2))
    >>> scatter_rows(out, np.array([2, 0]), np.array([[1.0, 2.0], [3.0, 4.0]]))
    >>> out.tolist()
    [[3.0, 4.0], [0.0, 0.0], [1.0, 2.0]]
    """
    item = np.dtype((np.void, out[0].nbytes))
    out.reshape(len(out), -1).view(item)[:, 0][where] = rows.reshape(len(rows), -1).view(item)[:, 0]


def check_translations(p: np.ndarray, t: np.ndarray, dtype: DTypeLike = np.float64) -> None:
    """The final guard of every curve's ``write``: no pose leaves the library whose
    translation is not finite, or would round to inf in the output's dtype.

    Rotation rows are bounded by construction; translations can overflow for
    extreme keys, and beyond ~3.4e38 they do not fit float32.

    Parameters
    ----------
    p : ndarray, shape (3, m)
        The translations, one column per sample (float64).
    t : ndarray, shape (m,)
        Their parameters, for the message.
    dtype : numpy float dtype
        The output's.

    Returns
    -------
    None

    Raises
    ------
    GlinterpError
        Naming the first ``t`` whose translation is not finite or beyond ``dtype``'s range.

    Examples
    --------
    >>> import numpy as np
    >>> check_translations(np.array([[1e39], [0.0], [0.0]]), np.array([0.5]), np.float32)
    Traceback (most recent call last):
    ...
    glinterp.errors.GlinterpError: the pose at t = 0.5 has a translation of 1e+39, beyond the float32 range (3.4e+38): ask for float64, or scale the keys down
    """
    within = np.isfinite(p) if dtype == np.float64 else np.abs(p) <= np.finfo(dtype).max
    if not within.all():
        where = int(np.flatnonzero(~within.all(axis=0))[0])
        raise _beyond_error(p[:, where], float(t[where]), dtype)


def _beyond_error(p, t, dtype):
    """The error for the pose at ``t`` whose translation ``p`` (3,) does not fit ``dtype``."""
    if np.isfinite(p).all():
        name = np.dtype(dtype).name
        return GlinterpError(f"the pose at t = {t!r} has a translation of {np.abs(p).max():.3g}, beyond the "
                             f"{name} range ({np.finfo(dtype).max:.3g}): ask for float64, or scale the keys down")
    return GlinterpError(f"the pose at t = {t!r} overflows float64: the keys' translations (or W, tension) "
                         "are too large; scale the keys down")


def _invert_translation(V, scale):
    """Replace the translation rows by ``-R^T p`` (``R = scale *`` the rotation rows)."""
    m = V.shape[1]
    R = V[_ROTATION:ROWS].reshape(3, 3, m)
    p = V[_TRANSLATION:_TRANSLATION + 3]
    # q_j = sum_i R_ij p_i, by ufuncs (einsum would hold the GIL, see glinterp/parallel.py).
    q = R[0] * p[0]
    q += R[1] * p[1]
    q += R[2] * p[2]
    np.multiply(q, -scale, out=p)


def _pose_rows(dtype, constant_columns):
    """This thread's ``(16, CHUNK)`` buffer of ``dtype`` for one chunk's poses, entry by
    entry, with the constant entries filled in (reused across calls, as the Newton
    scratch is: a fresh 1 MB buffer would add its page faults to every call)."""
    buffers = getattr(_POSE_ROWS, "buffers", None)
    if buffers is None:
        buffers = _POSE_ROWS.buffers = {}
    key = np.dtype(dtype)
    if key not in buffers:
        buffers[key] = np.empty((16, CHUNK), dtype=key)
    rows = buffers[key]
    for column, value in constant_columns:
        rows[column] = value
    return rows


_POSE_ROWS = threading.local()


def _placement(gl, inverse):
    """Where each entry of the pose goes in an output row of 16.

    Returns (source row, output column) pairs for the rotation (to be
    multiplied by the Newton scale) and the translation, and (output column,
    value) pairs for the constant entries.
    """
    def column(a, b):          # where entry (a, b) of the pose goes
        return 4 * b + a if gl else 4 * a + b
    rotation = [(_ROTATION + (3 * j + i if inverse else 3 * i + j), column(i, j))
                for i in range(3) for j in range(3)]
    translation = [(_TRANSLATION + i, column(i, 3)) for i in range(3)]
    constants = [(column(3, j), 0.0) for j in range(3)] + [(column(3, 3), 1.0)]
    return rotation, translation, constants
