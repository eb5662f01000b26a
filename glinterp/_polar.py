"""Fast rotation factor of many 3x3 matrices: scaled Newton polar iteration (internal).

The closest rotation to ``M`` (Frobenius norm) is the orthogonal polar factor
``Q = U V^T`` of ``M = U S V^T`` whenever ``det M > 0``. Newton's iteration

    X_0 = M,    X_{k+1} = (g_k X_k + (g_k X_k)^{-T}) / 2

converges to ``Q`` quadratically (Higham, *Functions of Matrices*, 2008, ch. 8;
Higham & Schreiber 1990). Each singular value evolves on its own,
``s <- (g s + 1 / (g s)) / 2``, and the singular vectors never change, so the
limit is exactly the polar factor that the SVD path computes.

Layout: structure of arrays. A chunk of ``m`` matrices is a ``(5, 3, m)``
float64 buffer ``E`` with ``E[i, j] = X[i % 3, j]`` (rows 3, 4 repeat rows 0,
1: "periodic" padding), so that each column of the cofactor matrix is two
products of shifted row blocks,
``cof[:, c] = X[1:4, c+1] X[2:5, c+2] - X[1:4, c+2] X[2:5, c+1]`` (column
indices mod 3), with no per-matrix Python work and no ``(m, 3, 3)`` matmul
temporaries; ``X^{-T} = cof / det``. Refreshing the padding is one contiguous
copy of two rows.

Scaling: step 0 uses the scaling that is optimal for a Newton step, ``g =
(s_1 s_3)^(-1/2) = (s_2 / det)^(1/2)`` (it maps ``s_1`` and ``s_3`` to one
value; Kenney & Laub 1992, Higham 2008 sec. 8.6), with ``s_2^2`` estimated
from three invariants that the screening and the cofactors give
(:func:`first_scale`); step 1 uses determinant scaling ``g = det(X)^(-1/3)``
(Byers & Xu 2008); later steps none (``g = 1``), where scaling no longer
helps. The estimate is exact when two singular values coincide, which every
sample of a curve whose rotations all turn about one axis satisfies (a
weighted sum, weights summing to one, of ``R_0 R_n(theta_k)`` has singular
values ``1, r, r``; the paper's curves among them): step 0 then maps all three
singular values to one, step 1 lands on the rotation, and the stopping test
below passes at once. Cofactor evaluations per chunk (the most any matrix of
it needs), simulated on the singular values and counted on this code: the
paper's natural, cardinal and Bezier curves 3, against 4, 4 and 5 with the
Frobenius scaling ``g = (||X^-1||_F / ||X||_F)^(1/2)`` (Higham 1986) at step 0;
``bench.py``'s smooth curves of 4 to 1,000 keys 4 or 5, as with Frobenius
scaling (the mean per block of 128 falls from 3.8-4.0 to 3.5-4.0); random
matrices of condition up to 10 and 1,000: 6 and 8, as with Frobenius scaling.
The compiled kernel (:mod:`glinterp.kernels`) goes one step further on the same
estimate.

Stopping criterion (free, and rigorous in exact arithmetic): after any Newton
step every singular value is ``>= 1`` (``(x + 1/x) / 2 >= 1``), so with
``e = max_i (s_i - 1) = ||X_k - Q||_2`` we get ``det X_k - 1 = prod(s_i) - 1 >=
e``. The determinant is computed anyway for the inverse, so at step ``k >= 1``
``det X_k - 1 <= TAU`` proves ``||X_k - Q||_2 <= TAU`` and the next step
``||X_{k+1} - Q||_2 <= e^2 / 2 <= TAU^2 / 2 = 5e-17``: below rounding, so
the result is as accurate as the SVD's (~1e-15). ``TAU = 1e-6`` would save
a step on a few chunks but leaves up to ~1e-12 of non-orthogonality; 1e-8
costs ~4% on the paper's curves and gives orthogonality to ~1e-15.
Each matrix stops after the step at which it passed (its later steps leave
it unchanged, as in the compiled kernel of :mod:`glinterp.kernels`), so its
result does not depend on the other matrices of its chunk; a chunk stops when
all have stopped. A matrix that has not passed after ``MAX_STEPS`` steps is
reported as not converged.

Excluded up front, and left to the caller's exact SVD path: ``det M <= 0``
(the closest rotation is then not the polar factor: it needs the determinant
fix), ``det M`` outside [1e-150, 1e150] or ``||M||_F^2`` outside [1e-95, 1e100]
(scales beyond ~1e-47 and 1e50), and
ill-conditioned ``M``: accepted only if ``||M||_F^3 / det M <= COND_MAX``,
which bounds ``cond_2(M) = s_1 / s_3 <= ||M||_F s_1 s_2 / det M <=
||M||_F^3 / det M``. This screen matters twice: the determinant that the
stopping test reads is only accurate to ~eps * ||X||_F^3 / det X, so on a
nearly singular input it can be wildly wrong and pass the test falsely;
with ``cond <= 1e6`` its relative error stays below ~1e-7 on every iterate
and is ~1e-15 near convergence. And it keeps every accepted matrix far from
the ``1e-8`` rank tolerance of the ProjectionWarning, so no matrix accepted
here ever needs one. Accepted matrices that have not passed the stopping
test after ``MAX_STEPS = 8`` cofactor evaluations are rejected too: measured
on random matrices, every one with ``cond <= 1e3`` converges (6-8
evaluations), some with ``cond ~ 1e4`` and more beyond do not and go to the
SVD. That is correct, only slower, and spline samples of rotations are far
better conditioned (cond <= 1.5 for the natural curve of the paper's keys,
4 evaluations).
"""

import threading

import numpy as np

__all__ = ["rotation_factor_soa", "rotation_factor_scaled", "first_scale", "scratch", "aligned_empty", "CHUNK", "TAU",
           "SCALED_STEPS", "MAX_STEPS", "DET_MIN", "DET_MAX", "SQUARES_MIN", "SQUARES_MAX", "COND_MAX",
           "ISOTROPIC"]

#: Matrices per chunk. A chunk's working set is ~416 bytes per sample (the curve
#: rows, this module's scratch and the chunk's poses): at 5,120 samples, 2 MiB,
#: the L2 of the development machine's cores. Smaller chunks make more ufunc calls
#: per sample, larger ones spill to L3: benchmarks/chunk_sweep.py found the
#: numpy path's sample(100000) 0.92-0.99x as long as at 8,192, the size before,
#: within a plateau from 4,096 to 8,192 (1.08x at 3,072, 1.1-1.2x at 12,288-16,384).
#: A multiple of 8, so that every scratch row stays aligned (aligned_empty).
CHUNK = 5120

TAU = 1e-8
SCALED_STEPS = 2
MAX_STEPS = 8
# det M must lie well inside the float range, so that ||cof M||_F^2 (~det^(4/3)
# for a well-conditioned M) and cof / det neither overflow nor underflow:
# matrices of scale beyond ~1e+-50 go to the SVD.
DET_MIN = 1e-150
DET_MAX = 1e150
# ||M||_F^2 must lie inside these too, so that first_scale's invariants (up to
# ||M||_F^6) neither overflow nor fall to subnormal numbers.
SQUARES_MIN = 1e-95
SQUARES_MAX = 1e100
COND_MAX = 1e6
# The regularization of first_scale's estimate (relative to ||X||_F^4).
ISOTROPIC = 1e-12


_SCRATCH = threading.local()


def scratch(rows):
    """This thread's reusable ``(rows, CHUNK)`` buffer and ``(2, 3, 3, CHUNK)`` work space.

    Reused across calls because a fresh 2.4 MB of scratch costs ~1.4 ms of page
    faults per call here, more than 10% of sampling 100,000 poses. Slice
    ``[..., :m]`` for a shorter chunk (the kernel accepts strided rows).
    """
    cache = getattr(_SCRATCH, "buffers", None)
    if cache is None:
        cache = _SCRATCH.buffers = {}
    if rows not in cache:
        cache[rows] = (aligned_empty((rows, CHUNK)), aligned_empty((2, 3, 3, CHUNK)))
    return cache[rows]


def aligned_empty(shape):
    """``np.empty(shape)`` (float64) starting on a 64-byte boundary.

    A large ``np.empty`` starts 16 bytes past a page (the allocator's header),
    so with AVX-512 every vector store into it spans two cache lines: the
    ufuncs writing into the scratch rows ran ~2x slower per entry. With
    ``CHUNK`` a multiple of 8 every row of a scratch buffer is aligned too.
    """
    size = int(np.prod(shape))
    raw = np.empty(size + 8)
    start = (-raw.ctypes.data % 64) // 8
    return raw[start:start + size].reshape(shape)


def fill_periodic(E):
    """Copy rows 0, 1 of ``E`` into rows 3, 4, so that ``E[i] = E[i % 3]``."""
    E[3:5] = E[0:2]


def rotation_factor_soa(E, work=None):
    """Replace the matrices in ``E[:3]`` by their rotation factors times ``inv_scale``, in place.

    Parameters
    ----------
    E : ndarray, shape (5, 3, m), float64, each row contiguous
        Periodic buffer (see module docstring) holding ``m`` finite matrices
        ``X = E[:3]``, one per last index; the padding rows ``E[3:]`` are
        filled here.
    work : ndarray, shape (2, 3, 3, m), optional
        Scratch space (see :func:`scratch`).

    Returns
    -------
    ok : ndarray of bool, shape (m,)
        As for :func:`rotation_factor_scaled`.
    inv_scale : float
        1.0: ``E[:3]`` holds the rotation factors themselves (the per-matrix
        factors of :func:`rotation_factor_scaled` are multiplied in here).
    """
    ok, scale = rotation_factor_scaled(E, work)
    E[:3] *= scale
    return ok, 1.0


def rotation_factor_scaled(E, work=None):
    """Replace the matrices in ``E[:3]`` by ``Y`` such that ``Y * scale`` are their rotation factors.

    Parameters
    ----------
    E : ndarray, shape (5, 3, m), float64, each row contiguous
        Periodic buffer (see module docstring) holding ``m`` finite matrices
        ``X = E[:3]``, one per last index; the padding rows ``E[3:]`` are
        filled here (so a caller evaluating curves straight into ``E``
        computes 9 rows, not 15).
    work : ndarray, shape (2, 3, 3, m), optional
        Scratch space (see :func:`scratch`).

    Returns
    -------
    ok : ndarray of bool, shape (m,)
        Where True, ``E[:3] * scale`` is the closest rotation (the polar
        factor) to within ~1e-15. Where False the input was excluded or did
        not converge; those entries hold finite garbage and must be computed
        by the exact SVD path from the original input.
    scale : ndarray, shape (m,)
        The iterates are kept as ``X_k = s_k Y_k`` (``Y_k`` in ``E[:3]``, one
        factor ``s_k`` per matrix), so that a step, scaled or not, costs one
        product and one sum per entry (:func:`_step`); the caller multiplies
        by ``s_k`` when it writes the result out (free: the write is a pass
        over every entry anyway).
    """
    m = E.shape[-1]
    if work is None:
        work = aligned_empty((2, 3, 3, m))
    cof, tmp = work[0], work[1]
    Y = E[:3]
    fill_periodic(E)
    ok, det, squares = _screen(E, cof, tmp)
    if not ok.all():
        _neutralize(E, cof, det, ~ok)
        squares[~ok] = 3.0
    # Step 0, scaled by the estimated optimal g (first_scale; ||cof||_F^2 costs one more pass).
    scale = _step(Y, cof, det, first_scale(squares, _sum_of_squares(cof, tmp), det))
    # Per matrix: after the step at which it passes the test, a matrix stops
    # (its later steps are no-ops), so its result depends on it alone, not on
    # the other matrices of the chunk (as in the compiled kernel).
    stopped = np.zeros(m, dtype=bool)
    for step in range(1, MAX_STEPS):
        fill_periodic(E)
        det = _cofactors_and_det(E, cof, tmp)
        # det(X_k) - 1 >= ||X_k - Q||_2, with det(X_k) = s_k^3 det(Y_k).
        excess = scale * scale
        excess *= scale
        excess *= det
        passed = excess <= 1.0 + TAU
        effective = scale                                  # unscaled: g = 1
        if step < SCALED_STEPS and not passed.all():
            # Determinant scaling g = det(X)^(-1/3), i.e. g s_k = det(Y_k)^(-1/3),
            # except on a matrix's last step (it has passed: scaling no longer helps).
            effective = np.cbrt(det)
            np.reciprocal(effective, out=effective)
            effective[passed] = scale[passed]
        scale = _step(Y, cof, det, effective, stopped)
        stopped |= passed
        if stopped.all():
            break
    return ok & stopped, scale


def first_scale(squares, cof_squares, det):
    """Step 0's scaling ``g = (s_2 / det)^(1/2)``, ``s_2`` estimated from three invariants, shape (m,).

    Parameters
    ----------
    squares, cof_squares, det : ndarray, shape (m,)
        ``p1 = ||X||_F^2``, ``p2 = ||cof X||_F^2`` and ``det X > 0``: the squared
        singular values ``l_i = s_i^2`` of ``X`` have the elementary symmetric
        functions ``p1``, ``p2`` and ``p3 = det^2``; within the screening's
        bounds (``SQUARES_MIN < p1 < SQUARES_MAX``, ``DET_MIN < det < DET_MAX``).

    Returns
    -------
    g : ndarray, shape (m,)
        ``(l^(1/2) / det)^(1/2)`` with ``l = (N + d p1 / 3) / (D + d)``, ``N = p1 p2 - 9
        p3``, ``D = 2 (p1^2 - 3 p2)`` and ``d = ISOTROPIC p1^2``: the optimal scaling
        ``(s_1 s_3)^(-1/2) = (s_2 / det)^(1/2)`` with ``l`` for ``s_2^2``.

    Notes
    -----
    ``N = l_1 (l_2 - l_3)^2 + l_2 (l_1 - l_3)^2 + l_3 (l_1 - l_2)^2`` and ``D =
    (l_2 - l_3)^2 + (l_1 - l_3)^2 + (l_1 - l_2)^2`` (expand both), so ``N / D`` is a
    mean of the three ``l_i`` weighted by the squared gaps of the other two, the
    middle one weighted most, and equals ``l_2`` when two of them coincide. ``d``
    only matters for a nearly isotropic ``X``, whose ``N`` and ``D`` are rounding
    noise (~1e-15 ``p1^3`` and ~1e-14 ``p1^2``, against ``d p1 / 3 = 3e-13 p1^3`` and
    ``d = 1e-12 p1^2``): it holds ``l`` within ~1% of ``p1 / 3 > 0`` there, and moves
    it by a relative ~1e-12 elsewhere. Every ``l`` (a convex combination of ``N /
    D`` and ``p1 / 3``) lies in ``[l_3, l_1]``, so ``g`` lies between ``(s_1 s_2)^(-1/2)`` and ``(s_2 s_3)^(-1/2)``; and
    any ``g > 0`` keeps the limit (the polar factor of ``g X`` is that of ``X``).

    Examples
    --------
    >>> import numpy as np
    >>> s = np.array([[1.0, 0.5, 0.5], [1.0, 1.0, 0.5]])    # double singular values
    >>> l = s**2
    >>> p2 = l[:, 0] * l[:, 1] + l[:, 1] * l[:, 2] + l[:, 0] * l[:, 2]
    >>> g = first_scale(l.sum(1), p2, s.prod(1))
    >>> bool(np.allclose(g, 1 / np.sqrt(s[:, 0] * s[:, 2]), rtol=1e-11))
    True
    """
    # In place where it can: a ufunc call on a CHUNK-long row costs 2-9 us here.
    # The screening's bounds on p1 and det keep every term a normal float.
    p1 = squares
    p1_squared = p1 * p1
    numerator = p1_squared * (ISOTROPIC / 3.0)
    numerator += cof_squares
    numerator *= p1
    numerator -= 9.0 * (det * det)                      # N + d p1 / 3
    denominator = np.multiply(p1_squared, 2.0 + ISOTROPIC, out=p1_squared)
    denominator -= 6.0 * cof_squares                    # D + d
    middle = np.divide(numerator, denominator, out=numerator)      # l
    np.sqrt(middle, out=middle)
    middle /= det
    return np.sqrt(middle, out=middle)


def _step(Y, cof, det, effective, stopped=None):
    """One Newton step on ``X = s Y`` with scaling ``g``, given ``effective = g s`` (m,).

    ``X_{k+1} = (g X + (g X)^{-T}) / 2 = (g s / 2) (Y + cof(Y) / ((g s)^2 det Y))``
    (``cof(c Y) = c^2 cof(Y)``, ``det(c Y) = c^3 det(Y)``): ``Y`` is updated in
    place (``cof`` is overwritten), and the new factor ``s_{k+1} = g s / 2``
    returned. Where ``stopped``, ``Y`` and ``s`` stay as they are (``Y + 0 cof``
    is ``Y`` exactly).
    """
    factor = effective * effective
    factor *= det
    np.reciprocal(factor, out=factor)
    new_scale = effective * 0.5
    if stopped is not None and stopped.any():
        factor[stopped] = 0.0
        new_scale[stopped] = effective[stopped]
    np.multiply(cof, factor, out=cof)
    Y += cof
    return new_scale


def _sum_of_squares(X, tmp):
    """``sum_ij X[i, j]^2``, shape (m,), for ``X`` (3, 3, m) (``tmp`` is overwritten).

    Explicit ufuncs rather than ``einsum``, which keeps the GIL while it runs.
    """
    np.multiply(X, X, out=tmp)
    if tmp.shape[-1] == 1:
        # One matrix's nine squares lie contiguous, and numpy sums those pairwise; for
        # m >= 2 it adds each matrix's in order (0, 0), (0, 1), ..., (2, 2). The same
        # order here, so that a matrix's result does not depend on its chunk's size
        # (the Newton-rejected samples of a compiled rate call are recomputed together).
        squares = tmp.reshape(9)
        total = squares[0:1].copy()
        for e in range(1, 9):
            total += squares[e:e + 1]
        return total
    return np.add.reduce(tmp, axis=(0, 1))


def _screen(E, cof, tmp):
    """Cofactors and determinants of the inputs, and which ones to iterate on.

    Extreme scales overflow here (and only here): those matrices are rejected,
    so the floating-point warnings are expected and silenced.
    """
    with np.errstate(over="ignore", invalid="ignore"):
        det = _cofactors_and_det(E, cof, tmp)
        squares = _sum_of_squares(E[:3], tmp)
        # ||M||_F^3 <= COND_MAX det, squared: no square root.
        ok = ((det > DET_MIN) & (det < DET_MAX) & (squares > SQUARES_MIN) & (squares < SQUARES_MAX)
              & (squares * squares * squares <= COND_MAX * COND_MAX * (det * det)))
    return ok, det, squares


def _cofactors_and_det(E, cof, tmp):
    """``cof`` <- cofactor matrix of ``E[:3]``; returns ``det``, shape (m,)."""
    for c, c1, c2 in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        np.multiply(E[1:4, c1], E[2:5, c2], out=cof[:, c])
        np.multiply(E[1:4, c2], E[2:5, c1], out=tmp[:, c])
    cof -= tmp
    # Laplace expansion along row 0: det X = sum_c X[0, c] cof[0, c].
    products = np.multiply(E[0], cof[0], out=tmp[0])
    det = products[0] + products[1]
    det += products[2]
    return det


def _neutralize(E, cof, det, bad):
    """Make excluded matrices the identity, so they iterate harmlessly."""
    eye = np.eye(3)
    E[:3, :, bad] = eye[:, :, None]
    cof[:, :, bad] = eye[:, :, None]
    det[bad] = 1.0
