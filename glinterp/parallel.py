"""``workers=``: evaluate a curve's samples on several threads (as ``scipy.fft`` does).

The samples are cut into one contiguous piece per worker and each piece is
written by the curve's own ``write`` into its slice of the output, so the
result is the same, bit for bit, whatever the number of workers: every sample
is computed by the same code from the same inputs. The pieces start on chunk
boundaries, so that the numpy path evaluates exactly the chunks one worker
would (its Newton iteration stops per matrix, but a chunk's curve rows are one
BLAS product, whose rounding may depend on where a sample sits in it). The
threads run in parallel because numpy's ufuncs and BLAS release the GIL, and
so do the compiled kernels (``nogil``, one call per piece). The numpy path
makes ~130 ufunc calls per chunk (measured at 8,192 samples): each holds the GIL to
dispatch (~250 us per chunk in all, ~15% of the chunk's time) and takes it
back after a loop of only 2-20 us, shorter than a thread waiting for the GIL
takes to wake up on a virtual machine, so there two threads mostly take
turns (benchmarks/numpy_path.py measures it); ``einsum`` would hold the GIL
throughout, so the numpy path does not use it.
"""

import numbers
import os
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from .backends import backend
from .errors import GlinterpError
from .sampling import CHUNK, scatter_rows, sorting_order

__all__ = ["as_workers", "cpu_count", "write_parallel", "rates_parallel"]

# Below this many samples per worker a thread costs more than it saves.
_MIN_PER_WORKER = 4096

# One pool, kept: its threads keep their scratch buffers (glinterp/_polar.py's
# per-thread scratch), which fresh threads would allocate and page in every call.
_POOL = None
_POOL_SIZE = 0
_POOL_LOCK = threading.Lock()


def _pool(workers):
    global _POOL, _POOL_SIZE
    with _POOL_LOCK:
        if _POOL is None or _POOL_SIZE < workers:
            _POOL_SIZE = max(workers, cpu_count())
            _POOL = ThreadPoolExecutor(max_workers=_POOL_SIZE, thread_name_prefix="glinterp")
        return _POOL


def cpu_count() -> int:
    """The cores this process may run on (its affinity mask, else ``os.cpu_count()``).

    Returns
    -------
    int
        At least 1.

    Raises
    ------
    OSError
        Never in practice (falls back to ``os.cpu_count()``).

    Examples
    --------
    >>> cpu_count() >= 1
    True
    """
    try:
        return max(len(os.sched_getaffinity(0)), 1)
    except (AttributeError, OSError):
        return os.cpu_count() or 1


def as_workers(value, name: str = "workers") -> int:
    """Validate ``workers``: a positive integer, or -1 for every core.

    Parameters
    ----------
    value : int
        Number of threads; -1 means :func:`cpu_count`.
    name : str
        The argument's name, for the messages.

    Returns
    -------
    int
        The number of threads, at least 1.

    Raises
    ------
    TypeError
        ``value`` is not an integer (bool included).
    GlinterpError
        ``value`` is 0 or negative other than -1.

    Examples
    --------
    >>> as_workers(2), as_workers(-1) == cpu_count()
    (2, True)
    >>> as_workers(0)
    Traceback (most recent call last):
    ...
    glinterp.errors.GlinterpError: workers must be a positive integer or -1 (all cores), got 0
    """
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Integral):
        raise TypeError(f"{name} must be an integer (a positive count, or -1 for all cores), "
                        f"got {type(value).__name__}")
    value = int(value)
    if value == -1:
        return cpu_count()
    if value < 1:
        raise GlinterpError(f"{name} must be a positive integer or -1 (all cores), got {value}")
    return value


def write_parallel(curve, t: np.ndarray, out: np.ndarray, workers: int, **flags) -> None:
    """``curve.write(t, out, **flags)``, cut into pieces written on ``workers`` threads.

    Parameters
    ----------
    curve : SE3Curve
        Any curve of the protocol (``write(t, out, *, gl, inverse, zeroed)``).
    t : ndarray, shape (n,), float64
    out : ndarray, shape (n, 4, 4) or (n, 16)
    workers : int
        Validated thread count (:func:`as_workers`).
    **flags
        Passed to ``curve.write``.

    Returns
    -------
    None

    Raises
    ------
    GlinterpError
        Whatever ``curve.write`` raises (the first piece's error).

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp.geodesic import GeodesicCurve
    >>> curve = GeodesicCurve(np.array([0.0, 1.0]), np.stack([np.eye(4)] * 2))
    >>> out = np.empty((10000, 4, 4))
    >>> write_parallel(curve, np.linspace(0.0, 1.0, 10000), out, 2)
    >>> bool(np.array_equal(out[-1], np.eye(4)))
    True
    """
    n = t.size
    pieces = min(workers, max(n // _MIN_PER_WORKER, 1))
    if pieces <= 1:
        curve.write(t, out, **flags)
        return
    # The compiled kernels compute every sample on its own, so any cut gives the same
    # bits; the numpy path's curve rows are one BLAS product per chunk, so its pieces
    # must hold the chunks one writer would: sort once, as that writer does, and have
    # each piece write its chunks one at a time into a buffer of one chunk, scattered
    # into place, as that writer does too (a sorted copy of the whole output, scattered
    # at the end, cost ~5 ms of page faults per 100,000 poses here).
    order = None
    if backend() != "numba" and not np.all(t[1:] >= t[:-1]):
        order, t = sorting_order(t)
        flags["zeroed"] = False
    chunks = -(-n // CHUNK)
    bounds = [min(n, CHUNK * (chunks * p // pieces)) for p in range(pieces + 1)]

    def piece(p):
        lo, hi = bounds[p], bounds[p + 1]
        if hi <= lo:
            return
        if order is None:
            curve.write(t[lo:hi], out[lo:hi], **flags)
            return
        buffer = np.empty((min(CHUNK, hi - lo),) + out.shape[1:], dtype=out.dtype)
        for start in range(lo, hi, CHUNK):
            stop = min(start + CHUNK, hi)
            curve.write(t[start:stop], buffer[:stop - start], **flags)
            scatter_rows(out, order[start:stop], buffer[:stop - start])

    pool = _pool(pieces)
    for future in [pool.submit(piece, p) for p in range(pieces)]:
        future.result()


def rates_parallel(rates, t: np.ndarray, count: int, workers: int, *, chunk: int | None) -> list:
    """``rates(t)`` (a list of (n, 6) arrays), cut into pieces computed on ``workers`` threads.

    Parameters
    ----------
    rates : callable
        ``rates(t_piece, out) -> [array (m, 6), ...]`` (``count`` arrays), a curve's
        derivative path. ``out`` is ``None`` (new arrays) or the piece's views of the
        result, which ``rates`` fills and returns: each thread writes its piece in
        place, so no piece is copied (:func:`glinterp.curve_derivatives.rate_arrays`
        gives what the copies cost).
    t : ndarray, shape (n,), float64
    count : int
        How many arrays ``rates`` returns (the derivative order).
    workers : int
        Validated thread count (:func:`as_workers`).
    chunk : int or None
        ``None``: ``rates`` computes every sample alone (the compiled kernels),
        so any cut gives the same bits. Otherwise ``rates`` works per chunk
        of ``chunk`` samples (the numpy path): the pieces start on multiples
        of ``chunk``, and an unsorted ``t`` longer than one chunk is sorted
        once (whatever ``workers``, so that every chunk holds the same
        samples) and the rates scattered back.

    Returns
    -------
    list of ndarray, each shape (n, 6)
        Identical, bit for bit, whatever ``workers``.

    Raises
    ------
    GlinterpError
        Whatever ``rates`` raises (the first piece's error).

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp.geodesic import GeodesicCurve
    >>> from glinterp import rotation
    >>> curve = GeodesicCurve(np.array([0.0, 1.0]), np.stack([np.eye(4), rotation(90, 0, 0, 1)]))
    >>> t = np.linspace(0.0, 1.0, 20000)
    >>> one = rates_parallel(lambda x, out: curve.rates(x, 1, out=out), t, 1, 1, chunk=None)
    >>> two = rates_parallel(lambda x, out: curve.rates(x, 1, out=out), t, 1, 2, chunk=None)
    >>> bool(np.array_equal(one[0], two[0]))
    True
    """
    n = t.size
    if chunk is not None and n > chunk and not np.all(t[1:] >= t[:-1]):
        order, sorted_t = sorting_order(t)
        sorted_rates = rates_parallel(rates, sorted_t, count, workers, chunk=chunk)
        out = [np.empty_like(values) for values in sorted_rates]
        for target, values in zip(out, sorted_rates):
            target[order] = values
        return out
    step = 1 if chunk is None else chunk
    steps = -(-n // step)
    pieces = min(workers, max(n // _MIN_PER_WORKER, 1), steps)
    if pieces <= 1:
        return rates(t, None)
    bounds = [min(n, step * (steps * p // pieces)) for p in range(pieces + 1)]
    out = [np.empty((n, 6)) for _ in range(count)]

    def piece(p):
        lo, hi = bounds[p], bounds[p + 1]
        rates(t[lo:hi], [target[lo:hi] for target in out])
    pool = _pool(pieces)
    for future in [pool.submit(piece, p) for p in range(pieces)]:
        future.result()
    return out
