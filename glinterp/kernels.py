"""Compiled kernels of the ``fast`` extra (numba): evaluate, project and write in one loop.

Imported lazily, on the first evaluation under the ``"numba"`` backend
(:mod:`glinterp.backends`), never by ``import glinterp``. Compiled with
``cache=True``: the first call of an install compiles (see the README for the
time), later processes load the cached machine code. numba checks a cached
kernel against its own file's time stamp only: the constants this module copies
from :mod:`glinterp._polar` and :mod:`glinterp.sampling` are frozen into the
machine code, and so is this module's code in :mod:`glinterp.rate_kernels`'
kernels. An install (pip, ``tests/setup.sh``) gives every file a new stamp; in an
editable checkout, after changing one of those files without this one, delete
the cache (``find glinterp -name '*.nb[ic]' -delete``).

Each kernel is a plain loop over blocks of :data:`BLOCK` samples: find the
samples' segments (:func:`_group_block`; unsorted ``t`` over many segments is
first grouped by :func:`evaluation_order`),
evaluate the 12 rows of the curve (translation, then the
rotation block row-major, as in :mod:`glinterp.sampling`), project the
rotation block by the scaled Newton polar iteration of :mod:`glinterp._polar`
(the same screening, stopping rule and step limit; see :func:`_polar_rows` for
the scaling), and write the pose in the caller's layout. A sample the
iteration does not accept is flagged; the caller computes it by the exact SVD
path, as the numpy path does, so both backends agree to ~1e-12 (determinant
fix, SVD fallback and ProjectionWarning included). :func:`cubic_rates` does
the same for the order-1 and order-2 rates of a projected piecewise cubic (the
recursion of :mod:`glinterp.polar_derivatives`).

The block is structure of arrays: one row of ``BLOCK`` numbers per entry, so
that every pass is one loop along the block that the compiler vectorises
across samples (4 doubles per AVX2 instruction; a pass over a block holds its
nine matrix entries in registers). What keeps the loops vectorised, each
measured: constant row offsets and full-block trip counts (a short block is
padded), no Python-semantics division checks (``error_model="numpy"``), the
``llvm.sqrt`` intrinsic instead of libm's ``sqrt``, selects instead of
branches, integer instead of float counters, a polynomial sine for the
geodesic, and a row stride that is not a multiple of 4 KB. Every kernel
releases the GIL (``nogil``), so :mod:`glinterp.parallel` runs them on
several threads.

Curve kinds (``kind``): 0 a piecewise cubic (scipy ``PPoly`` coefficients,
basis ``[dt^3, dt^2, dt, 1]``), 1 the piecewise geodesic (basis ``[1,
sin(u theta), 1 - cos(u theta), u]``), 2 a Bezier curve (Bernstein weights of
degree K-1, clamped to the domain), 3 a rotation-vector curve (the minimum
acceleration method: ``R_k exp(hat(r(dt)))`` with ``r`` a quintic without
constant term and a cubic translation; ``table[k, :, 0]`` holds ``R_k`` (9),
the coefficients of ``dt^1..dt^5`` of ``r`` (3 x 5) and of ``dt^0..dt^3`` of
``p`` (3 x 4), as :mod:`glinterp.min_acceleration` lays them out).
"""

import math

import numpy as np

try:
    from numba import njit
    from llvmlite import ir
    from numba.core import types
    from numba.extending import intrinsic
except ImportError:        # the module stays importable (and its doctests run) without the
    def njit(*args, **options):   # extra; backends.backend() never selects it then
        return args[0] if args and callable(args[0]) else (lambda function: function)
    _sqrt = math.sqrt

    def _fma(a, b, c):
        return a * b + c
else:
    @intrinsic
    def _sqrt(typing_context, x):
        """``sqrt(x)`` as LLVM's ``llvm.sqrt`` intrinsic, which vectorises: numba's
        ``math.sqrt``/``np.sqrt`` call libm's ``sqrt``, which may set ``errno`` and so
        keeps every loop that contains it scalar."""
        if not isinstance(x, types.Float):
            return None

        def codegen(context, builder, signature, arguments):
            function = builder.module.declare_intrinsic("llvm.sqrt", [arguments[0].type])
            return builder.call(function, arguments)
        return x(x), codegen

    @intrinsic
    def _fma(typing_context, a, b, c):
        """``a * b + c`` rounded once (LLVM's ``llvm.fma``; it vectorises): for the rate
        kernels, which are compiled without contraction (see ``_RATE_OPTIONS``), and the
        cubics' rows and jets (a pass, a run, a sample alone: ``_cubic_value``), so that
        every copy of a loop body fuses the same operations."""
        if not all(isinstance(x, types.Float) for x in (a, b, c)) or not a == b == c:
            return None

        def codegen(context, builder, signature, arguments):
            kind = arguments[0].type
            function = builder.module.declare_intrinsic("llvm.fma", [kind], ir.FunctionType(kind, [kind] * 3))
            return builder.call(function, arguments)
        return a(a, b, c), codegen


from . import _polar
from .sampling import KERNEL_BEZIER as BEZIER, KERNEL_CUBIC as CUBIC, KERNEL_GEODESIC as GEODESIC
from .sampling import KERNEL_ROTATION_VECTOR as ROTATION_VECTOR

__all__ = ["BLOCK", "first_step", "polar_block", "write_poses", "evaluation_order", "polar_batch", "cubic_rates", "bezier_block_rates",
           "geodesic_block_rates", "rotation_vector_block_rates", "segment",
           "sine_of", "exp_terms", "bernstein_log_weights",
           "projection_rates",
           "rate_rows", "skew_solve", "transposed_product", "apply", "cross"]

# The numpy path's constants, so that the two backends cannot drift apart.
_TAU = _polar.TAU
# Scaling (glinterp/_polar.py, module docstring): step 0 here takes the same scaling g
# (first_scale) and divides its result by y, the value that s_1 and s_3 then map to, so
# that a matrix with a double singular value lands on its rotation at step 0; step 1 is
# unscaled and untested (singular values may then lie below 1, where det X - 1 bounds
# nothing), later steps unscaled with the determinant test. glinterp/_polar.py scales
# step 1 by det^(-1/3) instead, which costs a cube root here (as a quadratic guess and
# two Newton steps, polar_batch took 1.93 against 1.85 ms sorted, measured with the
# Frobenius scaling of the previous kernels, not kept). Passes per block of 128 on
# the paper's natural curve: 3, against 4.1 sorted and 5 shuffled with Frobenius
# scaling at step 0 only; on bench.py's smooth curves 3.5-4 against 3.8-4 (simulated
# on the singular values). polar_batch on 100,000 samples, with the fused halves of
# _set_matrix, against the Frobenius kernels before both: the paper's natural curve
# 1.48-1.49 against 1.77-1.79 ms sorted and 1.48-1.49 against 1.94-1.97 shuffled; 4
# smooth keys 1.59 against 1.70-1.73 sorted, 1.66 against 1.73-1.77 shuffled; 100
# smooth keys 1.61-1.62 against 1.71-1.73, 1.64-1.65 against 1.81-1.84.
# Both plans converge to the polar factor (~1e-15), so the backends agree to 1e-12.
_MAX_STEPS = _polar.MAX_STEPS
_DET_MIN = _polar.DET_MIN
_DET_MAX = _polar.DET_MAX
_SQUARES_MIN = _polar.SQUARES_MIN
_SQUARES_MAX = _polar.SQUARES_MAX
_COND_MAX_SQUARED = _polar.COND_MAX * _polar.COND_MAX
_ISOTROPIC = _polar.ISOTROPIC
_BEZIER_DIRECT_MAX = 64
#: Samples per block (and matrices per call of :func:`polar_block`): the block's
#: work space (16 rows, 16 KB) stays in L1.
BLOCK = 128
# (-1)^i / (2i + 1)!, i = 0..10: the Taylor coefficients of sin(y) / y in y^2.
_SINE_TAYLOR = np.array([(-1.0) ** i / float(np.prod(np.arange(1, 2 * i + 2, dtype=np.float64)))
                         for i in range(11)])
# pi in two parts for the sine's range reduction: the high part has 32 significant bits,
# so k * _PI_HIGH is exact for k < 2^20.
_INVERSE_PI = 1.0 / np.pi
_PI_HIGH = float(np.float64(np.ldexp(np.round(np.ldexp(np.pi, 30)), -30)))
_PI_LOW = float(np.pi - _PI_HIGH)
# Up to this many segments the segment search is a branch-free count.
_LINEAR_SEARCH_MAX = 16
# Below this determinant (relative to scale^3) tr(S) I - S is singular to working
# precision: the numpy path's test (glinterp/polar_derivatives.py).
_SINGULAR_DET = 1e-13
# A block whose samples lie in at most this many segments (up to this many apart, when
# out of order) is evaluated one segment at a time over the whole block (vectorised
# passes, each sample kept from its own segment's); beyond, each sample gathers its own
# coefficients. A cubic's sorted blocks go by runs instead (_by_runs), whatever
# their number of segments.
_MASKED_SEGMENTS = 4
# evaluation_order's buckets: at most _BUCKETS (its counts stay in L1), and about
# _BUCKET_SAMPLES samples each, so that a block spans a few buckets only.
_BUCKETS = 4096
_BUCKET_SAMPLES = 16
# The pose kernel evaluates unsorted t in evaluation_order's order on curves of at least
# this many segments: cubics from where each sample's segment needs a search (each sample
# gathering its own coefficients is cheaper up to there), the curves whose samples cost
# more (geodesic, minimum acceleration) from where the masked passes end.
_ORDER_SEGMENTS_CUBIC = _LINEAR_SEARCH_MAX
_ORDER_SEGMENTS = _MASKED_SEGMENTS + 1
# The rate kernels group unsorted t over any two segments or more: a rate costs more per
# sample than a pose, so the masked passes and the gathers cost more, and grouping pays
# sooner. Order 1 of 100,000 shuffled samples, against as they came: natural 5.0-5.1
# against 5.2-6.3 ms from 4 to 16 keys, 5.1-5.8 against 10.9 at 100; the paper's
# geodesic (3 segments) 3.3-3.5 against 4.9; the paper's minimum-acceleration curve
# 4.5-4.9 against 11.2.
_RATE_ORDER_SEGMENTS = 2
# _group_block's count for a cubic's block over several segments in order (sorted t):
# evaluated by runs of samples in one segment (_by_runs, with _cubic_run for the poses
# and _cubic_jet_run for the rates). Natural sample(100000) of smooth keys, against
# masked passes or gathers in the same runs: 2.48-2.51 against 2.55-2.62 ms at 1,000
# keys, 3.09-3.12 against 3.20-3.27 at 10,000; order 1 3.96-4.06 against 4.22-4.25 and
# 4.90-5.00 against 5.11-5.25, order 2 4.40-4.56 against 4.84-5.03 and 5.50-5.61 against
# 5.69-5.93; as before from 4 to 100 keys, where a block seldom spans two segments.
_RUNS = -1

# The block's work space is one flat array of rows of BLOCK numbers, row r starting at
# r * _STRIDE: with constant row offsets and loops over all BLOCK columns (a short last
# block is padded with identities) the compiler proves that the rows never overlap and
# vectorises every loop along the block, across matrices.
_P = 0              # rows 0..2: translation
_X = 3              # rows 3..11: the 3x3 matrices, row-major
_ACCEPTED = 12      # 1.0 where the Newton iteration accepts the matrix
_FROZEN = 13        # 1.0 once a matrix has stopped
_T = 14             # the block's parameters (a short block repeats its last one)
_DT = 15            # their offsets in their segments
_ROWS = 16
# Row stride: BLOCK plus 8 numbers, so that rows are never a multiple of 4 KB apart.
# At a stride of 1 KB, rows r and r + 4 alias in the CPU's store-to-load check (it
# compares address bits below 4 KB), and the passes, which load nine rows and store
# nine, stalled on false dependencies: up to 1.5x slower, by the arrays' placement.
_STRIDE = BLOCK + 8

# Compiler options of every kernel. error_model="numpy": a float division by zero gives
# inf (screened out below) instead of a Python exception, whose test on every division
# would keep the loops scalar. fastmath={"contract"} only lets the compiler fuse a
# multiply and an add into one FMA (one rounding instead of two); everything else
# stays IEEE (no reassociation; NaN and inf honoured).
_OPTIONS = dict(cache=True, nogil=True, error_model="numpy", fastmath={"contract"})
_INLINE = dict(_OPTIONS, inline="always")
# The rate kernels are compiled without contraction: their per-sample bodies are too
# large for the compiler to vectorise whole, and with contraction a multiply and an add
# were fused in some copies of a loop body but not in others, so that a sample's rates
# changed in the last bit with its place in the block, and so with the cut into workers
# (measured: tests/test_backends.py tests every place). Their dot products fuse
# explicitly instead (_fma), the same in every copy, which keeps the speed.
_RATE_OPTIONS = dict(cache=True, nogil=True, error_model="numpy")


@njit(**_OPTIONS)
def polar_block(X, ok, m):
    """Rotation factors of the first ``m`` (<= BLOCK) matrices of ``X`` (9, BLOCK), in place.

    Row ``e`` of ``X`` holds entry ``e`` (row-major) of every matrix. ``ok[j]``
    (BLOCK,) is set False where the iteration did not accept matrix ``j``
    (its column is then garbage: compute it by the exact SVD path). The
    iteration is :func:`_polar_rows`'s.
    """
    W = np.empty(_ROWS * _STRIDE)
    for e in range(9):
        for j in range(m):
            W[(_X + e) * _STRIDE + j] = X[e, j]
    _pad(W, m)
    _polar_rows(W)
    for e in range(9):
        for j in range(m):
            X[e, j] = W[(_X + e) * _STRIDE + j]
    for j in range(m):
        ok[j] = W[_ACCEPTED * _STRIDE + j] != 0.0


@njit(**_INLINE)
def _pad(W, m):
    """Columns ``m..BLOCK`` of a short block: identity rotations at the origin."""
    for j in range(m, BLOCK):
        for r in range(12):
            W[r * _STRIDE + j] = 1.0 if r in (_X, _X + 4, _X + 8) else 0.0


@njit(**_INLINE)
def _pick(condition, a, b):
    """``a if condition else b`` of values already computed: a select, not a branch."""
    return a if condition else b


@njit(**_INLINE)
def _matrix(W, j):
    """Matrix ``j`` of the block, its cofactors and its determinant."""
    x0, x1, x2 = W[_X * _STRIDE + j], W[(_X + 1) * _STRIDE + j], W[(_X + 2) * _STRIDE + j]
    x3, x4, x5 = W[(_X + 3) * _STRIDE + j], W[(_X + 4) * _STRIDE + j], W[(_X + 5) * _STRIDE + j]
    x6, x7, x8 = W[(_X + 6) * _STRIDE + j], W[(_X + 7) * _STRIDE + j], W[(_X + 8) * _STRIDE + j]
    c0 = x4 * x8 - x5 * x7
    c1 = x5 * x6 - x3 * x8
    c2 = x3 * x7 - x4 * x6
    c3 = x7 * x2 - x8 * x1
    c4 = x8 * x0 - x6 * x2
    c5 = x6 * x1 - x7 * x0
    c6 = x1 * x5 - x2 * x4
    c7 = x2 * x3 - x0 * x5
    c8 = x0 * x4 - x1 * x3
    det = x0 * c0 + x1 * c1 + x2 * c2
    return (x0, x1, x2, x3, x4, x5, x6, x7, x8), (c0, c1, c2, c3, c4, c5, c6, c7, c8), det


@njit(**_INLINE)
def _squares(v):
    return (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3] + v[4] * v[4] + v[5] * v[5]
            + v[6] * v[6] + v[7] * v[7] + v[8] * v[8])


@njit(**_INLINE)
def first_step(squares, c, det):
    """Step 0's coefficients ``(a, b)``: ``X_1 = a X + b cof X``, scaled and normalized.

    Parameters
    ----------
    squares : float
        ``p1 = ||X||_F^2``.
    c : tuple of 9 floats
        ``cof X``, row-major.
    det : float
        ``det X > 0``.

    Returns
    -------
    a, b : float
        ``g / (2 y)`` and ``1 / (2 g y det)``: the Newton step scaled by ``g`` (the
        estimate of the optimal scaling of :func:`glinterp._polar.first_scale`,
        ``g^2 = s / det`` with ``s^2 = l`` the estimate of ``s_2^2``), divided by
        ``y = (g^2 (p1 - l) + 2)^(1/2) / 2``, the value that ``(g s_i + 1 / (g
        s_i)) / 2`` takes for ``s_1`` and ``s_3`` when ``l = s_2^2`` (then ``g^2
        s_1 s_3 = 1``). With ``u = (s (s (p1 - l) + 2 det))^(-1/2)``, ``a = s u``
        and ``b = u``: two divisions and two square roots, as many as the
        Frobenius scaling that this replaced (they bound the loop's speed).

    Notes
    -----
    When two singular values coincide, ``l`` is exact and ``X_1`` is the rotation
    factor of ``X`` to ~1e-12; otherwise ``X_1``'s singular values straddle 1.

    Examples
    --------
    >>> import numpy as np
    >>> X = np.diag([1.0, 0.5, 0.5])             # a double singular value
    >>> C = np.linalg.det(X) * np.linalg.inv(X).T
    >>> a, b = first_step((X**2).sum(), tuple(C.ravel()), np.linalg.det(X))
    >>> bool(np.allclose(a * X + b * C, np.eye(3), rtol=0, atol=1e-12))
    True
    """
    p2 = _squares(c)
    p1_squared = squares * squares
    numerator = squares * (p2 + _ISOTROPIC / 3.0 * p1_squared) - 9.0 * (det * det)
    denominator = (2.0 + _ISOTROPIC) * p1_squared - 6.0 * p2
    l2 = numerator / denominator
    s2 = _sqrt(l2)
    u = 1.0 / _sqrt(s2 * (s2 * (squares - l2) + 2.0 * det))
    return s2 * u, u


@njit(**_INLINE)
def _set_matrix(W, j, x, c, a, b):
    """Matrix ``j`` <- ``a x + b c``, each entry one fused multiply-add (the callers
    pass the Newton step's halves: ``(g x + c / (g det)) / 2`` is ``a = g / 2``,
    ``b = 1 / (2 g det)``: the halving costs two multiplications per matrix, not nine)."""
    for e in range(9):
        W[(_X + e) * _STRIDE + j] = _fma(a, x[e], b * c[e])


@njit(**_INLINE)
def _unscaled_step(W, j, x, c, det, still):
    """Matrix ``j`` <- ``(X + cof X / det) / 2`` if ``still``, else unchanged (a select:
    ``1 X + 0 cof``)."""
    _set_matrix(W, j, x, c, _pick(still, 0.5, 1.0), _pick(still, 0.5 / det, 0.0))


@njit(**_OPTIONS)
def _polar_rows(W):
    """Replace every matrix of the block by its rotation factor; row ``_ACCEPTED``
    says which ones the iteration accepts (the others hold garbage).

    Newton ``X <- (g X + cof(X) / (g det X)) / 2`` (``X^-T = cof / det``) as in
    :mod:`glinterp._polar` (the same screening, stopping rule and step limit),
    with step 0 scaled and normalized (:func:`first_step`), step 1 unscaled and
    untested (:func:`_untested_pass`), later steps unscaled: the numpy path
    scales step 1 by ``det^(-1/3)`` instead (see the constants above); both
    plans converge to the polar factor to ~1e-15. Each matrix stops after the
    step (from step 2 on) at which its ``det X - 1 <= TAU``; a stopped
    matrix takes the step ``X <- X`` (a select), so a sample's result does not
    depend on its neighbours: sorted or not, whatever the number of workers, it
    is the same.
    Every flag is a float and every test a select, so that each pass is one
    branch-free loop along the block; the count of matrices still iterating is
    an integer sum (a float one could not be reordered, and so vectorised).
    """
    for j in range(BLOCK):
        x, c, det = _matrix(W, j)
        squares = _squares(x)
        good = ((det > _DET_MIN) & (det < _DET_MAX) & (squares > _SQUARES_MIN) & (squares < _SQUARES_MAX)
                & (squares * squares * squares <= _COND_MAX_SQUARED * (det * det)))
        a, b = first_step(squares, c, det)
        # Selects, not products: an excluded matrix may hold inf or NaN here. It becomes
        # the identity, frozen.
        for e in range(9):
            W[(_X + e) * _STRIDE + j] = _pick(good, _fma(a, x[e], b * c[e]), 1.0 if e % 4 == 0 else 0.0)
        W[_ACCEPTED * _STRIDE + j] = _pick(good, 1.0, 0.0)
        W[_FROZEN * _STRIDE + j] = _pick(good, 0.0, 1.0)
    _untested_pass(W)
    for step in range(2, _MAX_STEPS):
        remaining = _plain_pass(W, step == _MAX_STEPS - 1)
        if remaining == 0:
            return


@njit(**_INLINE)
def _stop_test(W, j, det, final):
    """Whether matrix ``j`` still iterates, and whether it takes this step as its last."""
    still = W[_FROZEN * _STRIDE + j] == 0.0
    passed = det - 1.0 <= _TAU
    # A matrix that reaches the step limit without passing is not accepted.
    W[_ACCEPTED * _STRIDE + j] = _pick(still & final & ~passed, 0.0, W[_ACCEPTED * _STRIDE + j])
    going_on = still & ~(passed | final)
    W[_FROZEN * _STRIDE + j] = _pick(going_on, 0.0, 1.0)
    return still, passed | final, _pick(going_on, 1, 0)


@njit(**_OPTIONS)
def _plain_pass(W, final):
    """An unscaled step of every matrix still iterating; returns how many go on."""
    remaining = 0
    for j in range(BLOCK):
        x, c, det = _matrix(W, j)
        still, last, going_on = _stop_test(W, j, det, final)
        _unscaled_step(W, j, x, c, det, still)
        remaining += going_on
    return remaining


@njit(**_OPTIONS)
def _untested_pass(W):
    """Step 1: an unscaled step of every matrix not excluded, with no stopping test
    (after step 0's normalization singular values may lie below 1, where ``det X - 1``
    bounds nothing; after this step they are all ``>= 1`` again)."""
    for j in range(BLOCK):
        x, c, det = _matrix(W, j)
        still = W[_FROZEN * _STRIDE + j] == 0.0
        _unscaled_step(W, j, x, c, det, still)


@njit(**_INLINE)
def segment(breaks, value, hint):
    """Segment ``k`` with ``breaks[k] <= value < breaks[k + 1]``, clipped to the ends
    (as ``searchsorted(side="right") - 1``); ``hint`` and the next segment are tried first
    (sorted input)."""
    last = breaks.size - 2
    if breaks[hint] <= value and (hint == last or value < breaks[hint + 1]):
        return hint
    # Sorted t over many segments moves on to the next one: no bisection (5% of the
    # natural curve's time at 10^4 keys, measured).
    if hint < last and breaks[hint + 1] <= value and (hint + 1 == last or value < breaks[hint + 2]):
        return hint + 1
    if last < _LINEAR_SEARCH_MAX:
        # Few segments: count the inner breaks <= value, without branches (unsorted t
        # would mispredict the bisection's branches at every sample).
        count = 0
        for index in range(1, last + 1):
            count += breaks[index] <= value
        return count
    lo, hi = 0, breaks.size
    while lo < hi:                 # first index with breaks[index] > value
        mid = (lo + hi) // 2
        if breaks[mid] <= value:
            lo = mid + 1
        else:
            hi = mid
    return min(max(lo - 1, 0), last)


@njit(**_OPTIONS)
def bernstein_log_weights(s, log_binomials, w):
    """Bernstein weights of degree ``w.size - 1`` at ``s`` into ``w``, beyond
    ``_BEZIER_DIRECT_MAX`` control points, where ``C(n, i)`` overflows: from the
    binomials' logarithms."""
    count = w.size
    n = count - 1
    log_s = np.log(s)
    log_r = np.log1p(-s)
    for j in range(count):
        value = log_binomials[j]
        if j > 0:
            value += j * log_s
        if n - j > 0:
            value += (n - j) * log_r
        w[j] = np.exp(value)


@njit(**_INLINE)
def sine_of(x):
    """``sin(x)`` for ``0 <= x`` up to ~1e6: ``x = k pi + y`` with ``|y| <= pi / 2`` (``pi``
    in two parts, so that ``k pi`` is exact for ``k < 2^20``), then :func:`_sine_taylor`
    of ``y`` with the sign of ``k``'s parity. Within 2e-16 of libm for ``x <= pi`` (a
    piece's turn), and k * 1.2e-16 beyond (``np.pi``'s own rounding)."""
    k = np.int64(x * _INVERSE_PI + 0.5)
    y = (x - k * _PI_HIGH) - k * _PI_LOW
    value = _sine_taylor(y)
    return _pick((k & 1) == 1, -value, value)


@njit(**_INLINE)
def exp_terms(r):
    """``(exp(hat(r)), s, theta, sin(theta), 1 - cos(theta))`` of a rotation vector ``r``
    (3-tuple; the matrix a row-major 9-tuple), branch-free.

    ``exp(hat(r)) = (1 - B s) I + B r r^T + A hat(r)`` with ``s = |r|^2``,
    ``A = sin(theta) / theta`` and ``B = (sin(theta / 2) / (theta / 2))^2 / 2``
    (no cancellation; exact at ``theta = 0``); ``1 - cos = 2 sin^2(theta / 2)``.
    """
    s = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    theta = _sqrt(s)
    zero = theta == 0.0
    safe = _pick(zero, 1.0, theta)
    sine = sine_of(theta)
    half_sine = sine_of(0.5 * theta)
    A = _pick(zero, 1.0, sine / safe)
    half = _pick(zero, 1.0, half_sine / (0.5 * safe))
    B = 0.5 * half * half
    diagonal = 1.0 - B * s
    xy, xz, yz = B * r[0] * r[1], B * r[0] * r[2], B * r[1] * r[2]
    E = (diagonal + B * r[0] * r[0], xy - A * r[2], xz + A * r[1],
         xy + A * r[2], diagonal + B * r[1] * r[1], yz - A * r[0],
         xz - A * r[1], yz + A * r[0], diagonal + B * r[2] * r[2])
    return E, s, theta, sine, 2.0 * half_sine * half_sine


@njit(**_INLINE)
def _rotation_vector_sample(table, k, dt):
    """``p(dt)`` and ``R_k exp(hat(r(dt)))`` (row-major) of piece ``k`` (see module notes)."""
    r = (_rotation_vector_coordinate(table, k, 0, dt), _rotation_vector_coordinate(table, k, 1, dt),
         _rotation_vector_coordinate(table, k, 2, dt))
    p = (_rotation_vector_position(table, k, 0, dt), _rotation_vector_position(table, k, 1, dt),
         _rotation_vector_position(table, k, 2, dt))
    E = exp_terms(r)[0]
    R = (table[k, 0, 0], table[k, 1, 0], table[k, 2, 0], table[k, 3, 0], table[k, 4, 0],
         table[k, 5, 0], table[k, 6, 0], table[k, 7, 0], table[k, 8, 0])
    X = (R[0] * E[0] + R[1] * E[3] + R[2] * E[6], R[0] * E[1] + R[1] * E[4] + R[2] * E[7],
         R[0] * E[2] + R[1] * E[5] + R[2] * E[8],
         R[3] * E[0] + R[4] * E[3] + R[5] * E[6], R[3] * E[1] + R[4] * E[4] + R[5] * E[7],
         R[3] * E[2] + R[4] * E[5] + R[5] * E[8],
         R[6] * E[0] + R[7] * E[3] + R[8] * E[6], R[6] * E[1] + R[7] * E[4] + R[8] * E[7],
         R[6] * E[2] + R[7] * E[5] + R[8] * E[8])
    return p, X


@njit(**_INLINE)
def _rotation_vector_coordinate(table, k, a, dt):
    """Coordinate ``a`` of ``r(dt)``: ``dt (c1 + dt (c2 + ... + dt c5))``."""
    base = 9 + 5 * a
    return dt * (table[k, base, 0] + dt * (table[k, base + 1, 0] + dt * (table[k, base + 2, 0] + dt * (
        table[k, base + 3, 0] + dt * table[k, base + 4, 0]))))


@njit(**_INLINE)
def _rotation_vector_position(table, k, a, dt):
    """Coordinate ``a`` of ``p(dt)``, a cubic."""
    base = 24 + 4 * a
    return table[k, base, 0] + dt * (table[k, base + 1, 0] + dt * (table[k, base + 2, 0] + dt * table[k, base + 3, 0]))


@njit(**_INLINE)
def _rotation_vector_store(W, j, k, dt, keep, data):
    """Rows of sample ``j`` <- piece ``k`` of the minimum-acceleration curve at ``dt``, if
    ``keep`` (a select); ``data = (table,)``."""
    p, X = _rotation_vector_sample(data[0], k, dt)
    for a in range(3):
        W[(_P + a) * _STRIDE + j] = _pick(keep, p[a], W[(_P + a) * _STRIDE + j])
    for e in range(9):
        W[(_X + e) * _STRIDE + j] = _pick(keep, X[e], W[(_X + e) * _STRIDE + j])


@njit(**_INLINE)
def _by_segment(store, count, passes, segments, breaks, W, data):
    """``store(W, j, k, dt, keep, data)`` for every sample ``j`` of the block (segment ``k``,
    offset ``dt`` in it), in the ``count`` passes of :func:`_group_block`: each a loop
    over the whole block with ``k`` a loop constant, whose samples keep its values
    (``keep``, a select) if they lie in ``k`` (the first pass writes all); with no
    passes, each sample in its own segment. ``store`` is inlined, so every pass is
    one vectorisable loop."""
    if count == 0:
        for j in range(BLOCK):
            k = segments[j]
            store(W, j, k, W[_T * _STRIDE + j] - breaks[k], True, data)
        return
    for p in range(count):
        k = passes[p]
        origin = breaks[k]
        for j in range(BLOCK):
            store(W, j, k, W[_T * _STRIDE + j] - origin, (p == 0) | (segments[j] == k), data)


@njit(**_OPTIONS)
def _group_block(m, breaks, segments, passes, W, hint, runs=False):
    """The segments of the block's parameters (row ``_T``, :func:`_load_parameters`):
    returns how many passes evaluate the block, one per segment in ``passes``, or 0.

    One pass: every sample lies in segment ``passes[0]`` (most blocks of sorted
    ``t``; one vectorised test finds them, with no search per sample). Several
    (up to ``_MASKED_SEGMENTS``): each pass runs over the whole block with its
    segment's coefficients as loop constants, and a sample keeps the values of
    its own segment's (``segments[j]``). None: each sample gathers the
    coefficients of its ``segments[j]``. ``_RUNS`` (only with ``runs``, for a cubic's
    poses and rates): the segments do not decrease, and :func:`_by_runs` evaluates each
    run of samples in one segment. Every pass and the gathers are loops
    over all BLOCK samples: then every sample is computed by the same
    vectorised code wherever it lies in the block (a loop over part of the block
    leaves a remainder to scalar code, whose fused multiply-adds need not round
    as the vector code's do: results then changed with the cut into workers), but
    for the runs, whose fused multiply-adds are explicit.
    """
    last = breaks.size - 2
    k = segment(breaks, W[_T * _STRIDE], hint)
    lo = breaks[k] if k > 0 else -np.inf
    hi = breaks[k + 1] if k < last else np.inf
    inside = 0
    for j in range(BLOCK):
        value = W[_T * _STRIDE + j]
        inside += _pick((value >= lo) & (value < hi), 1, 0)
    if inside == BLOCK:
        passes[0] = k
        return 1
    _find_segments(m, breaks, segments, W, k)
    rising = 0
    for j in range(1, BLOCK):
        rising += _pick(segments[j] >= segments[j - 1], 1, 0)
    if rising == BLOCK - 1:           # sorted: by runs, or the distinct segments in order
        if runs:
            return _RUNS
        count = 0
        for j in range(BLOCK):
            if j == 0 or segments[j] != segments[j - 1]:
                if count == _MASKED_SEGMENTS:
                    return 0
                passes[count] = segments[j]
                count += 1
        return count
    low, high = segments[0], segments[0]
    for j in range(BLOCK):
        low = min(low, segments[j])
        high = max(high, segments[j])
    if high - low >= _MASKED_SEGMENTS:
        return 0
    for p in range(high - low + 1):
        passes[p] = low + p
    return high - low + 1


@njit(**_INLINE)
def _block(t, places, start, m, breaks, segments, passes, W, hint, runs=False):
    """Load the block of samples ``start:start + m`` (:func:`_load_parameters`) and find its
    passes (:func:`_group_block`, ``runs`` passed on); returns their number and the next
    block's hint."""
    _load_parameters(t, places, start, m, W)
    count = _group_block(m, breaks, segments, passes, W, hint, runs)
    return count, passes[count - 1] if count > 0 else segments[m - 1]


@njit(**_INLINE)
def _place(places, i):
    """Where sample ``i`` of the evaluation order lies in ``t`` and ``out``: ``places[i]``,
    or ``i`` itself when ``places`` is empty (``t`` evaluated as it comes)."""
    return places[i] if places.size else i


@njit(**_OPTIONS)
def _load_parameters(t, places, start, m, W):
    """Row ``_T`` <- the block's parameters, samples ``start:start + m`` of the evaluation
    order (a short block repeats its last one)."""
    if places.size:
        for j in range(m):
            W[_T * _STRIDE + j] = t[places[start + j]]
    else:
        for j in range(m):
            W[_T * _STRIDE + j] = t[start + j]
    for j in range(m, BLOCK):
        W[_T * _STRIDE + j] = W[_T * _STRIDE + m - 1]


@njit(**_OPTIONS)
def _find_segments(m, breaks, segments, W, hint):
    """``segments[j]`` <- the segment of the block's sample ``j`` (the padding's is the last
    sample's): up to ``_LINEAR_SEARCH_MAX`` segments a vectorised count of the breaks
    below each, else a search from the previous sample's."""
    if breaks.size - 2 < _LINEAR_SEARCH_MAX:
        for j in range(BLOCK):
            segments[j] = 0
        for index in range(1, breaks.size - 1):
            edge = breaks[index]
            for j in range(BLOCK):
                segments[j] += _pick(W[_T * _STRIDE + j] >= edge, 1, 0)
        return
    k = hint
    for j in range(m):
        k = segment(breaks, W[_T * _STRIDE + j], k)
        segments[j] = k
    for j in range(m, BLOCK):
        segments[j] = segments[m - 1]


@njit(**_INLINE)
def _cubic_value(c0, c1, c2, c3, dt):
    """``c0 dt^3 + c1 dt^2 + c2 dt + c3`` by Horner's rule, each step one explicit fused
    multiply-add, so that every path (a pass, a run, a sample alone) rounds it alike."""
    return _fma(_fma(_fma(c0, dt, c1), dt, c2), dt, c3)


@njit(**_INLINE)
def _cubic_slope(c0, c1, c2, dt):
    """``d/dt`` of :func:`_cubic_value`: ``3 c0 dt^2 + 2 c1 dt + c2``, fused alike."""
    return _fma(_fma(3.0 * c0, dt, 2.0 * c1), dt, c2)


@njit(**_INLINE)
def _cubic_curvature(c0, c1, dt):
    """``d^2/dt^2`` of :func:`_cubic_value`: ``6 c0 dt + 2 c1``, fused alike."""
    return _fma(6.0 * c0, dt, 2.0 * c1)


@njit(**_INLINE)
def _cubic_sample(table, k, r, dt):
    """Entry ``r`` of segment ``k`` of a piecewise cubic at ``dt`` (:func:`_cubic_value`)."""
    return _cubic_value(table[k, r, 0], table[k, r, 1], table[k, r, 2], table[k, r, 3], dt)


@njit(**_OPTIONS)
def _cubic_rows(count, passes, segments, breaks, table, W):
    """A piecewise cubic's 12 rows at the block's parameters (scipy ``PPoly`` order), in the
    passes of :func:`_by_segment`, but each pass one loop per row with the coefficients
    as loop constants (one loop over the 12 rows per sample, selected per row, does not
    vectorise in the masked passes: 1.6x the time of the whole unsorted call, measured)."""
    if count == _RUNS:
        _by_runs(_cubic_run, segments, breaks, W, (table,))
        return
    if count == 0:
        _by_segment(_cubic_store, count, passes, segments, breaks, W, (table,))
        return
    for p in range(count):
        k = _offsets(W, passes[p], breaks)
        for r in range(12):
            c0, c1, c2, c3 = table[k, r, 0], table[k, r, 1], table[k, r, 2], table[k, r, 3]
            for j in range(BLOCK):
                dt = W[_DT * _STRIDE + j]
                value = _cubic_value(c0, c1, c2, c3, dt)
                W[r * _STRIDE + j] = _pick((p == 0) | (segments[j] == k), value, W[r * _STRIDE + j])


@njit(**_INLINE)
def _by_runs(evaluate, segments, breaks, W, data):
    """``evaluate(W, k, start, end, origin, data)`` for each run ``start:end`` of the
    block's samples in one segment ``k`` (``origin = breaks[k]``): for a block whose
    samples' segments do not decrease, one pass with each run's coefficients as loop
    constants, not one pass per segment (the cubics' explicit fused multiply-adds
    round a run's scalar remainder as its vector body)."""
    start = 0
    while start < BLOCK:
        k = segments[start]
        end = start + 1
        while end < BLOCK and segments[end] == k:
            end += 1
        evaluate(W, k, start, end, breaks[k], data)
        start = end


@njit(**_INLINE)
def _cubic_run(W, k, start, end, origin, data):
    """A piecewise cubic's 12 rows at the samples ``start:end`` of segment ``k``
    (:func:`_by_runs`); ``data = (table,)``."""
    table, = data
    times = _row_view(W, _T)[start:end]
    for r in range(12):
        c0, c1, c2, c3 = table[k, r, 0], table[k, r, 1], table[k, r, 2], table[k, r, 3]
        row = _row_view(W, r)[start:end]
        for j in range(end - start):
            row[j] = _cubic_value(c0, c1, c2, c3, times[j] - origin)


@njit(**_INLINE)
def _offsets(W, k, breaks):
    """Row ``_DT`` <- the block's parameters' offsets in segment ``k``; returns ``k``."""
    origin = breaks[k]
    for j in range(BLOCK):
        W[_DT * _STRIDE + j] = W[_T * _STRIDE + j] - origin
    return k


@njit(**_INLINE)
def _cubic_store(W, j, k, dt, keep, data):
    """Rows of sample ``j`` <- segment ``k`` of a piecewise cubic at ``dt``, if ``keep`` (a
    select); ``data = (table,)``."""
    table = data[0]
    for r in range(12):
        W[r * _STRIDE + j] = _pick(keep, _cubic_sample(table, k, r, dt), W[r * _STRIDE + j])


@njit(**_INLINE)
def _sine(x):
    """``sin(x)`` for ``x`` in [0, pi] (a geodesic's angles), to ~2e-16: :func:`_sine_taylor`
    of ``min(x, pi - x)``. Unlike libm's ``sin`` it vectorises."""
    return _sine_taylor(_pick(x <= 0.5 * np.pi, x, np.pi - x))


@njit(**_INLINE)
def _sine_taylor(y):
    """``sin(y)`` for ``|y| <= pi / 2``: the odd Taylor polynomial of degree 21 (its next
    term is < 2e-18 at pi / 2)."""
    y2 = y * y
    value = _SINE_TAYLOR[10]
    for i in range(9, -1, -1):
        value = value * y2 + _SINE_TAYLOR[i]
    return value * y


@njit(**_INLINE)
def _geodesic_store(W, j, k, dt, keep, data):
    """Rows of sample ``j`` <- segment ``k`` of the piecewise geodesic (basis ``[1, sin(u theta),
    1 - cos(u theta), u]``, ``u = dt / h_k``; ``1 - cos = 2 sin^2(phi/2)``: no cancellation),
    if ``keep`` (a select); ``data = (table, breaks, angles)``."""
    table, breaks, angles = data
    u, sine, versine = _geodesic_terms(breaks, angles, k, dt)
    for r in range(12):
        W[r * _STRIDE + j] = _pick(keep, _geodesic_entry(table, k, r, u, sine, versine), W[r * _STRIDE + j])


@njit(**_INLINE)
def _geodesic_entry(table, k, r, u, sine, versine):
    """Entry ``r`` of segment ``k`` of the piecewise geodesic on its basis terms."""
    return table[k, r, 0] + table[k, r, 1] * sine + table[k, r, 2] * versine + table[k, r, 3] * u


@njit(**_INLINE)
def _geodesic_terms(breaks, angles, k, dt):
    """``(u, sin(u theta_k), 1 - cos(u theta_k))`` at ``dt`` in segment ``k``."""
    u = dt * (1.0 / (breaks[k + 1] - breaks[k]))
    phi = u * angles[k]
    half = _sine(0.5 * phi)
    return u, _sine(phi), 2.0 * half * half


@njit(**_OPTIONS)
def _rows(kind, m, count, passes, segments, breaks, table, extra, weights, W):
    """The 12 evaluated rows of the block at its parameters (row ``_T``): translation,
    then the rotation block row-major (rows ``_P``, ``_X`` of ``W``); ``count``,
    ``passes`` and ``segments`` from :func:`_group_block` (not for Bezier curves)."""
    if kind == CUBIC:
        _cubic_rows(count, passes, segments, breaks, table, W)
    elif kind == GEODESIC:
        _by_segment(_geodesic_store, count, passes, segments, breaks, W, (table, breaks, extra))
    elif kind == ROTATION_VECTOR:
        _by_segment(_rotation_vector_store, count, passes, segments, breaks, W, (table,))
    elif table.shape[2] > _BEZIER_DIRECT_MAX:
        for j in range(m):
            s = (W[_T * _STRIDE + j] - breaks[0]) / (breaks[1] - breaks[0])
            bernstein_log_weights(min(max(s, 0.0), 1.0), extra, weights[0])
            for r in range(12):
                total = 0.0
                for i in range(table.shape[2]):
                    total += table[0, r, i] * weights[0, i]
                W[r * _STRIDE + j] = total
    else:
        _bezier_rows(breaks, table, extra, weights, W)


@njit(**_OPTIONS)
def _bezier_rows(breaks, table, binomials, weights, W):
    """A Bezier curve's 12 rows at the block's parameters, up to ``_BEZIER_DIRECT_MAX``
    control points: the Bernstein weights ``C(n, i) s^i (1 - s)^(n - i)`` as rows of
    ``weights`` (K, _STRIDE), each by one vectorised pass (the products of
    ``glinterp.splines.BezierCurve``'s numpy path), then each row a sum of K passes."""
    degree = table.shape[2] - 1
    _unit_parameters(W, breaks)
    _bernstein_rows(W, degree, binomials, weights)
    for r in range(12):
        _bernstein_sum(_row_view(W, r), table, 0, r, degree, weights)


@njit(**_INLINE)
def _unit_parameters(W, breaks):
    """Row ``_T`` <- the block's parameters mapped onto [0, 1] by the domain ``breaks``
    (a Bezier curve's), clamped."""
    origin, inverse_span = breaks[0], 1.0 / (breaks[1] - breaks[0])
    for j in range(BLOCK):
        W[_T * _STRIDE + j] = min(max((W[_T * _STRIDE + j] - origin) * inverse_span, 0.0), 1.0)


@njit(**_INLINE)
def _row_view(W, row):
    """Row ``row`` of the block's work space ``W``, as a view of BLOCK numbers.

    Passes over a row chosen at run time (not a constant of the loop) go through a
    view: indexed as ``W[row * _STRIDE + j]`` they did not vectorise, and the rate
    kernels' Bezier jets took 4.5x and natural's order-1 call 1.4x the time (measured;
    the likely cause: numba wraps negative indices, and the compiler does not always
    prove such an index non-negative, while a view's index from ``range(BLOCK)`` is)."""
    return W[row * _STRIDE:row * _STRIDE + BLOCK]


@njit(**_INLINE)
def _bernstein_sum(destination, table, d, e, degree, weights):
    """``destination`` (a row of the block, :func:`_row_view`) ``<- sum_i table[d, e, i]
    weights[i]``, ``i = 0..degree``, one vectorised pass per control point."""
    c = table[d, e, 0]
    for j in range(BLOCK):
        destination[j] = c * weights[0, j]
    for i in range(1, degree + 1):
        c = table[d, e, i]
        for j in range(BLOCK):
            destination[j] += c * weights[i, j]


@njit(**_OPTIONS)
def _invert(W):
    """Translation rows <- ``-R^T p`` (the rotation rows hold ``R``)."""
    for j in range(BLOCK):
        p0, p1, p2 = W[_P * _STRIDE + j], W[(_P + 1) * _STRIDE + j], W[(_P + 2) * _STRIDE + j]
        for a in range(3):
            W[(_P + a) * _STRIDE + j] = -(W[(_X + a) * _STRIDE + j] * p0 + W[(_X + 3 + a) * _STRIDE + j] * p1
                                        + W[(_X + 6 + a) * _STRIDE + j] * p2)


@njit(**_OPTIONS)
def _first_beyond(W, m, start, places, limit):
    """The lowest index (in ``t``) of the block's samples whose translation is not
    finite or beyond ``limit`` in magnitude, or -1: position ``j`` is sample
    ``_place(places, start + j)``."""
    within = 0
    for j in range(BLOCK):
        # False for NaN and inf too (limit is finite): one test for all three.
        for a in range(3):
            within += _pick(abs(W[(_P + a) * _STRIDE + j]) <= limit, 1, 0)
    if within == 3 * BLOCK:
        return -1
    first = -1
    for j in range(m):
        i = _place(places, start + j)
        for a in range(3):
            if not abs(W[(_P + a) * _STRIDE + j]) <= limit and (first < 0 or i < first):
                first = i
    return first


@njit(**_OPTIONS)
def _store(W, m, start, places, out, gl, inverse):
    """Write the block's poses ``[[R, p], [0, 1]]`` (with ``inverse``, ``[[R^T, p]]``:
    the translation rows then hold ``-R^T p``) into ``out`` (n * 16,), the sample at
    position ``j`` into row ``_place(places, start + j)``: math convention,
    or column-major when ``gl``.

    Samples in order go by :func:`_store_run`, compiled once per layout, so that
    every entry's place is a constant there, not a select per entry and pose (the
    stores stay scalar either way). 100,000 poses on an AMD EPYC (Zen 5), in one
    process: 0.20-0.21 ms against 0.25-0.28 ms with the layout tested per pose,
    the write floor (a fresh array filled once) 0.19 ms; ``sample(100000)`` 0.97-0.99
    against 1.04-1.07 ms."""
    transposed = gl != inverse            # entry (a, b) of R goes to 4 b + a
    if places.size:
        for j in range(m):
            _store_pose(W, j, out, 16 * places[start + j], gl, transposed)
    elif gl:
        if transposed:
            _store_run(W, m, out, 16 * start, True, True)
        else:
            _store_run(W, m, out, 16 * start, True, False)
    elif transposed:
        _store_run(W, m, out, 16 * start, False, True)
    else:
        _store_run(W, m, out, 16 * start, False, False)


@njit(**_INLINE)
def _store_run(W, m, out, o, gl, transposed):
    """Poses ``0..m-1`` of the block into ``out[o:o + 16 m]``, unrolled by 8."""
    whole = m - m % 8
    for j in range(0, whole, 8):
        for k in range(8):
            _store_pose(W, j + k, out, o + 16 * (j + k), gl, transposed)
    for j in range(whole, m):
        _store_pose(W, j, out, o + 16 * j, gl, transposed)


@njit(**_INLINE)
def _store_pose(W, j, out, o, gl, transposed):
    """Pose ``j`` of the block into ``out[o:o + 16]``."""
    for a in range(3):
        for b in range(3):
            out[o + (4 * b + a if transposed else 4 * a + b)] = W[(_X + 3 * a + b) * _STRIDE + j]
        out[o + (12 + a if gl else 4 * a + 3)] = W[(_P + a) * _STRIDE + j]
        out[o + (4 * a + 3 if gl else 12 + a)] = 0.0
    out[o + 15] = 1.0


@njit(**_OPTIONS)
def write_poses(t, places, kind, breaks, table, extra, out, gl, inverse, project, rejected, limit):
    """Evaluate, project (if ``project``) and write the poses at ``t`` (n,) into ``out`` (n * 16,).

    ``places`` (n,) is the order of evaluation (:func:`evaluation_order`):
    sample ``places[i]`` of ``t`` is the ``i``-th evaluated and written to row
    ``places[i]``; empty, ``t`` is evaluated as it comes. ``rejected[i]`` is set
    to True where the Newton iteration did not accept sample ``i`` (its row is
    garbage; the caller recomputes it exactly). Returns the index of a sample
    whose translation is not finite or beyond ``limit`` (the largest finite value
    of ``out``'s dtype, so that no entry rounds to inf; the lowest of its block),
    or -1.
    """
    W = np.empty(_ROWS * _STRIDE)
    segments, passes = _grouping_space()
    points = table.shape[2]
    direct = kind == BEZIER and points <= _BEZIER_DIRECT_MAX
    weights = np.empty((points, _STRIDE)) if direct else np.empty((1, points))
    hint = 0
    for start in range(0, t.size, BLOCK):
        m = min(BLOCK, t.size - start)
        if kind == BEZIER:
            _load_parameters(t, places, start, m, W)
            count = 0
        else:
            count, hint = _block(t, places, start, m, breaks, segments, passes, W, hint, kind == CUBIC)
        _rows(kind, m, count, passes, segments, breaks, table, extra, weights, W)
        _pad(W, m)
        if project:
            _polar_rows(W)
            for j in range(m):
                rejected[_place(places, start + j)] = W[_ACCEPTED * _STRIDE + j] == 0.0
        if inverse:
            _invert(W)
        bad = _first_beyond(W, m, start, places, limit)
        if bad >= 0:
            return bad
        _store(W, m, start, places, out, gl, inverse)
    return -1


@njit(**_OPTIONS)
def evaluation_order(t, kind, segments, fewest=0):
    """The order in which to evaluate ``t`` (n,) on a curve of kind ``kind`` and
    ``segments`` segments: empty (evaluate ``t`` as it comes) if ``t`` is sorted, the
    curve a Bezier curve or of fewer than ``fewest`` segments (0: the poses'
    thresholds, ``_ORDER_SEGMENTS_CUBIC`` for cubics, else ``_ORDER_SEGMENTS``), else
    ``places`` (n,) such that ``t[places]`` is grouped into up to ``_BUCKETS`` equal
    intervals of ``[min t, max t]`` (a counting sort, O(n)).

    The kernels are fastest on sorted parameters: each block then lies in one
    segment (one vectorised pass with its coefficients as constants) or a few
    (found by one search each), and its matrices take alike numbers of Newton
    steps. In random order over many segments, every sample needs its own
    search and gathers its own coefficients: natural 3.4x the sorted time at
    100 keys and 4x at 10^4, the minimum-acceleration curve of the paper's
    keys (12 pieces) 2.6x (benchmarks/bench.py); grouped, a block's samples
    lie within a few buckets, nearly as close as sorted ones, for 1.6-2.5x,
    the reads and writes out of order included. Over few segments the masked
    passes of :func:`_group_block`, and for cubics over up to 16 the gathers,
    cost less than that. A full sort is not needed, and ``np.argsort`` costs
    3x this one. The results do not depend on the order: every sample is
    computed on its own. The rate kernels (:func:`cubic_rates`,
    :func:`_block_rates`) group from ``_RATE_ORDER_SEGMENTS`` on.
    """
    n = t.size
    if fewest == 0:
        fewest = _ORDER_SEGMENTS_CUBIC if kind == CUBIC else _ORDER_SEGMENTS
    if kind == BEZIER or segments < fewest:
        return np.empty(0, dtype=np.int64)
    rising = 0
    for i in range(1, n):
        rising += _pick(t[i] >= t[i - 1], 1, 0)
    if rising == n - 1:
        return np.empty(0, dtype=np.int64)
    low, high = t[0], t[0]
    for i in range(n):
        low = min(low, t[i])
        high = max(high, t[i])
    buckets = min(max(n // _BUCKET_SAMPLES, 1), _BUCKETS)
    scale = buckets / (high - low) if high > low else 0.0
    # A span that overflows gives scale 0, a subnormal one an infinite scale: as it comes.
    if not (scale > 0.0) or not np.isfinite(scale):
        return np.empty(0, dtype=np.int64)
    keys = np.empty(n, dtype=np.int64)
    counts = np.zeros(buckets + 1, dtype=np.int64)
    for i in range(n):
        x = (t[i] - low) * scale
        keys[i] = int(x) if (x >= 0.0) & (x < buckets) else buckets - 1
        counts[keys[i] + 1] += 1
    for b in range(buckets):
        counts[b + 1] += counts[b]
    places = np.empty(n, dtype=np.int64)
    for i in range(n):
        k = keys[i]
        places[counts[k]] = i
        counts[k] += 1
    return places


@njit(**_INLINE)
def _grouping_space():
    """The work space of :func:`_group_block`: the samples' segments and the passes'."""
    return np.zeros(BLOCK, dtype=np.int64), np.zeros(_MASKED_SEGMENTS, dtype=np.int64)


@njit(**_OPTIONS)
def polar_batch(M, out, rejected):
    """Rotation factors of ``M`` (n, 9) into ``out`` (n, 9); ``rejected`` as in :func:`write_poses`."""
    W = np.empty(_ROWS * _STRIDE)
    for start in range(0, M.shape[0], BLOCK):
        m = min(BLOCK, M.shape[0] - start)
        for j in range(m):
            for e in range(9):
                W[(_X + e) * _STRIDE + j] = M[start + j, e]
        _pad(W, m)
        _polar_rows(W)
        for j in range(m):
            rejected[start + j] = W[_ACCEPTED * _STRIDE + j] == 0.0
            for e in range(9):
                out[start + j, e] = W[(_X + e) * _STRIDE + j]


# The evaluation order "as it comes" of _place.
_IDENTITY_ORDER = np.empty(0, dtype=np.int64)

# The rates kernel's extra rows, after the pose rows: the ambient rotation block's
# value and first two derivatives, the translation's derivatives, and the outputs.
_B0 = _ROWS             # 9 rows each
_B1 = _B0 + 9
_B2 = _B1 + 9
_DP = _B2 + 9           # 3 rows: p'; then 3 rows: p''
_OUT = _DP + 6          # 6 rows: [omega, v]; then 6 rows: [omega', p'']
_SINGULAR = _OUT + 12   # 1.0 where the sample lies on the projection's singular set
_RATE_ROWS = _SINGULAR + 1


@njit(**_OPTIONS)
def _cubic_jet_rows(count, passes, segments, breaks, table, W, order):
    """The jet rows of a piecewise cubic (:func:`_cubic_jet_store`) at the block's parameters,
    in the passes of :func:`_by_segment`, but each pass one loop per entry with the
    coefficients as loop constants, as :func:`_cubic_rows` does (one loop over the 12
    entries per sample took 1.2x the whole order-1 call, measured)."""
    if count == _RUNS:
        _by_runs(_cubic_jet_run, segments, breaks, W, (table, order))
        return
    if count == 0:
        _by_segment(_cubic_jet_store, count, passes, segments, breaks, W, (table, order))
        return
    for p in range(count):
        k = _offsets(W, passes[p], breaks)
        for e in range(12):
            c0, c1, c2, c3 = table[k, e, 0], table[k, e, 1], table[k, e, 2], table[k, e, 3]
            value_row, first_row, second_row = _jet_row_numbers(e)
            value, first, second = _row_view(W, value_row), _row_view(W, first_row), _row_view(W, second_row)
            for j in range(BLOCK):
                keep = (p == 0) | (segments[j] == k)
                dt = W[_DT * _STRIDE + j]
                value[j] = _pick(keep, _cubic_value(c0, c1, c2, c3, dt), value[j])
                first[j] = _pick(keep, _cubic_slope(c0, c1, c2, dt), first[j])
                if order == 2:
                    second[j] = _pick(keep, _cubic_curvature(c0, c1, dt), second[j])


@njit(**_INLINE)
def _jet_row_numbers(e):
    """The rows of entry ``e``'s value, first and second derivative in the rates' work
    space: entries 0..8 (the rotation block) in ``_B0``, ``_B1``, ``_B2``, entries
    9..11 (the translation) in ``_P``, ``_DP``, ``_DP + 3``."""
    if e < 9:
        return _B0 + e, _B1 + e, _B2 + e
    return _P + e - 9, _DP + e - 9, _DP + 3 + e - 9


@njit(**_INLINE)
def _cubic_jet_run(W, k, start, end, origin, data):
    """The jet rows of a piecewise cubic at the samples ``start:end`` of segment ``k``
    (:func:`_by_runs`); ``data = (table, order)``."""
    table, order = data
    times = _row_view(W, _T)[start:end]
    for e in range(12):
        c0, c1, c2, c3 = table[k, e, 0], table[k, e, 1], table[k, e, 2], table[k, e, 3]
        value_row, first_row, second_row = _jet_row_numbers(e)
        value = _row_view(W, value_row)[start:end]
        first = _row_view(W, first_row)[start:end]
        second = _row_view(W, second_row)[start:end]
        for j in range(end - start):
            dt = times[j] - origin
            value[j] = _cubic_value(c0, c1, c2, c3, dt)
            first[j] = _cubic_slope(c0, c1, c2, dt)
            if order == 2:
                second[j] = _cubic_curvature(c0, c1, dt)


@njit(**_INLINE)
def _cubic_jet_store(W, j, k, dt, keep, data):
    """Value, first and second derivative (``order`` 2) of the 12 entries of segment ``k`` of a
    piecewise cubic at ``dt`` into the jet rows of sample ``j``, if ``keep`` (a select);
    ``data = (table, order)``, ``table`` (S, 12, 4): rows 0..8 the rotation block, 9..11
    the translation."""
    table, order = data
    # Indexed in place, not through _row_view: this runs once per sample, where a view
    # per row cost more than it saved (order 1 of 100,000 shuffled samples at 100 keys,
    # evaluated as they came: 29 against 10.5 ms, measured).
    for e in range(12):
        c0, c1, c2, c3 = table[k, e, 0], table[k, e, 1], table[k, e, 2], table[k, e, 3]
        value_row, first_row, second_row = _jet_row_numbers(e)
        value, first, second = value_row * _STRIDE + j, first_row * _STRIDE + j, second_row * _STRIDE + j
        W[value] = _pick(keep, _cubic_value(c0, c1, c2, c3, dt), W[value])
        W[first] = _pick(keep, _cubic_slope(c0, c1, c2, dt), W[first])
        if order == 2:
            W[second] = _pick(keep, _cubic_curvature(c0, c1, dt), W[second])


@njit(**_INLINE)
def _row9(W, row, j):
    return (W[row * _STRIDE + j], W[(row + 1) * _STRIDE + j], W[(row + 2) * _STRIDE + j],
            W[(row + 3) * _STRIDE + j], W[(row + 4) * _STRIDE + j], W[(row + 5) * _STRIDE + j],
            W[(row + 6) * _STRIDE + j], W[(row + 7) * _STRIDE + j], W[(row + 8) * _STRIDE + j])


@njit(**_INLINE)
def _row3(W, row, j):
    return W[row * _STRIDE + j], W[(row + 1) * _STRIDE + j], W[(row + 2) * _STRIDE + j]


# The per-sample helpers take and return tuples of floats (values, not arrays): numba
# keeps them in registers, with no reference counting per call.

@njit(**_INLINE)
def transposed_product(X, Y):
    """``X^T Y`` for row-major 3x3 9-tuples (each entry two fused multiply-adds)."""
    return (_dot3(X[0], Y[0], X[3], Y[3], X[6], Y[6]), _dot3(X[0], Y[1], X[3], Y[4], X[6], Y[7]),
            _dot3(X[0], Y[2], X[3], Y[5], X[6], Y[8]), _dot3(X[1], Y[0], X[4], Y[3], X[7], Y[6]),
            _dot3(X[1], Y[1], X[4], Y[4], X[7], Y[7]), _dot3(X[1], Y[2], X[4], Y[5], X[7], Y[8]),
            _dot3(X[2], Y[0], X[5], Y[3], X[8], Y[6]), _dot3(X[2], Y[1], X[5], Y[4], X[8], Y[7]),
            _dot3(X[2], Y[2], X[5], Y[5], X[8], Y[8]))


@njit(**_INLINE)
def _dot3(a0, b0, a1, b1, a2, b2):
    """``a0 b0 + a1 b1 + a2 b2`` by two fused multiply-adds."""
    return _fma(a2, b2, _fma(a1, b1, a0 * b0))


@njit(**_INLINE)
def apply(R, x, transpose):
    """``R x`` (``R^T x`` when ``transpose``): R a row-major 9-tuple, x a 3-tuple."""
    if transpose:
        return (_dot3(R[0], x[0], R[3], x[1], R[6], x[2]), _dot3(R[1], x[0], R[4], x[1], R[7], x[2]),
                _dot3(R[2], x[0], R[5], x[1], R[8], x[2]))
    return (_dot3(R[0], x[0], R[1], x[1], R[2], x[2]), _dot3(R[3], x[0], R[4], x[1], R[5], x[2]),
            _dot3(R[6], x[0], R[7], x[1], R[8], x[2]))


@njit(**_INLINE)
def cross(a, b):
    """``a x b`` of 3-tuples."""
    return a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]


@njit(**_INLINE)
def rate_rows(R, p, dp, ddp, w, alpha, world, inverse):
    """``([omega, v], [omega', p''])`` (two 6-tuples) from the pose ``(R, p)``, ``p'``, ``p''``
    and the body rate ``w`` and its derivative ``alpha`` (see the module notes)."""
    if not inverse:
        x = apply(R, w, False) if world else w
        y = apply(R, alpha, False) if world else alpha
        return ((x[0], x[1], x[2], dp[0], dp[1], dp[2]), (y[0], y[1], y[2], ddp[0], ddp[1], ddp[2]))
    q = apply(R, p, True)                  # R^T p
    u = apply(R, dp, True)                 # R^T p'
    z = apply(R, ddp, True)                # R^T p''
    wq = cross(w, q)
    x = w if world else apply(R, w, False)
    y = alpha if world else apply(R, alpha, False)
    aq = cross(alpha, q)
    wwq = cross(w, wq)
    wu = cross(w, u)
    return ((-x[0], -x[1], -x[2], wq[0] - u[0], wq[1] - u[1], wq[2] - u[2]),
            (-y[0], -y[1], -y[2], aq[0] - wwq[0] + 2.0 * wu[0] - z[0], aq[1] - wwq[1] + 2.0 * wu[1] - z[1],
             aq[2] - wwq[2] + 2.0 * wu[2] - z[2]))


@njit(**_INLINE)
def skew_solve(adjugate, inverse_det, T):
    """``(tr(S) I - S)^{-1} vee(T - T^T)`` by the adjugate (a 6-tuple: 00, 11, 22, 01, 02, 12)
    and ``1 / det``."""
    x, y, z = T[7] - T[5], T[2] - T[6], T[3] - T[1]
    a0, a1, a2, a3, a4, a5 = adjugate
    return (_dot3(a0, x, a3, y, a4, z) * inverse_det, _dot3(a3, x, a1, y, a5, z) * inverse_det,
            _dot3(a4, x, a5, y, a2, z) * inverse_det)


@njit(**_INLINE)
def projection_rates(Q, B0, B1, B2, order):
    """``(ok, w, alpha)``: the body rate ``w = w_1`` and ``alpha = 2 w_2`` of the projection
    (polar factor ``Q``) of the ambient jet ``B0, B1, B2`` (9-tuples; ``alpha`` 0 for order
    1; the recursion of :mod:`glinterp.polar_derivatives`); ``ok`` False where
    ``tr(S) I - S`` is singular to working precision (``w`` and ``alpha`` then are
    garbage). Branch-free but for ``order``, so that a loop over samples vectorises."""
    T = transposed_product(Q, B0)
    S = (T[0], 0.5 * (T[1] + T[3]), 0.5 * (T[2] + T[6]), 0.5 * (T[3] + T[1]), T[4], 0.5 * (T[5] + T[7]),
         0.5 * (T[6] + T[2]), 0.5 * (T[7] + T[5]), T[8])
    trace = S[0] + S[4] + S[8]
    ma, mb, mc = trace - S[0], trace - S[4], trace - S[8]
    md, me, mf = -S[1], -S[2], -S[5]
    adjugate = (mb * mc - mf * mf, ma * mc - me * me, ma * mb - md * md,
                me * mf - mc * md, md * mf - mb * me, md * me - ma * mf)
    det = ma * adjugate[0] + md * adjugate[3] + me * adjugate[4]
    scale = max(abs(ma), abs(mb), abs(mc))
    ok = det > _SINGULAR_DET * scale * scale * scale
    inverse_det = 1.0 / det
    C1 = transposed_product(Q, B1)
    w = skew_solve(adjugate, inverse_det, C1)
    if order < 2:
        return ok, w, (0.0, 0.0, 0.0)
    C2 = transposed_product(Q, B2)
    P1 = (0.0, -w[2], w[1], w[2], 0.0, -w[0], -w[1], w[0], 0.0)
    PC = transposed_product(P1, C1)
    N = transposed_product(P1, P1)
    # R_2 = C_2 / 2 + P_1^T C_1 - N S / 2 (C_2 = Q^T B''), N = P_1^T P_1
    R2 = (0.5 * C2[0] + PC[0] - 0.5 * (N[0] * S[0] + N[1] * S[3] + N[2] * S[6]),
          0.5 * C2[1] + PC[1] - 0.5 * (N[0] * S[1] + N[1] * S[4] + N[2] * S[7]),
          0.5 * C2[2] + PC[2] - 0.5 * (N[0] * S[2] + N[1] * S[5] + N[2] * S[8]),
          0.5 * C2[3] + PC[3] - 0.5 * (N[3] * S[0] + N[4] * S[3] + N[5] * S[6]),
          0.5 * C2[4] + PC[4] - 0.5 * (N[3] * S[1] + N[4] * S[4] + N[5] * S[7]),
          0.5 * C2[5] + PC[5] - 0.5 * (N[3] * S[2] + N[4] * S[5] + N[5] * S[8]),
          0.5 * C2[6] + PC[6] - 0.5 * (N[6] * S[0] + N[7] * S[3] + N[8] * S[6]),
          0.5 * C2[7] + PC[7] - 0.5 * (N[6] * S[1] + N[7] * S[4] + N[8] * S[7]),
          0.5 * C2[8] + PC[8] - 0.5 * (N[6] * S[2] + N[7] * S[5] + N[8] * S[8]))
    w2 = skew_solve(adjugate, inverse_det, R2)
    return ok, w, (2.0 * w2[0], 2.0 * w2[1], 2.0 * w2[2])



@njit(**_RATE_OPTIONS)
def _rates_pass(W, order, world, inverse):
    """Rows ``_OUT``: the rates of every sample of the block (see :func:`cubic_rates`),
    one loop along the block; row ``_SINGULAR`` marks the accepted samples on the
    projection's singular set."""
    for j in range(BLOCK):
        Q = _row9(W, _X, j)
        ok, w, alpha = projection_rates(Q, _row9(W, _B0, j), _row9(W, _B1, j), _row9(W, _B2, j), order)
        W[_SINGULAR * _STRIDE + j] = _pick((W[_ACCEPTED * _STRIDE + j] != 0.0) & ~ok, 1.0, 0.0)
        second_derivative = _row3(W, _DP + 3, j) if order == 2 else (0.0, 0.0, 0.0)
        first, second = rate_rows(Q, _row3(W, _P, j), _row3(W, _DP, j), second_derivative, w, alpha,
                                  world, inverse)
        for a in range(6):
            W[(_OUT + a) * _STRIDE + j] = first[a]
        if order == 2:
            for a in range(6):
                W[(_OUT + 6 + a) * _STRIDE + j] = second[a]


@njit(**_RATE_OPTIONS)
def _project_block_rates(W, start, m, places, order, world, inverse, out1, out2, rejected):
    """From the block's jets (rows ``_B0.._B2``, ``_P``, ``_DP``): the Newton projection,
    the rates of every sample, and their rows of ``out1``/``out2`` and ``rejected``
    (sample ``j`` of the block to row ``_place(places, start + j)``). Returns the index
    of an accepted sample on the singular set (the first met), or -1."""
    for e in range(9):
        for j in range(BLOCK):
            W[(_X + e) * _STRIDE + j] = W[(_B0 + e) * _STRIDE + j]
    _polar_rows(W)
    _rates_pass(W, order, world, inverse)
    for j in range(m):
        i = _place(places, start + j)
        rejected[i] = W[_ACCEPTED * _STRIDE + j] == 0.0
        if W[_SINGULAR * _STRIDE + j] != 0.0:
            return i
        _store_rates_of(W, j, out1, out2, i, order)
    return -1


@njit(**_INLINE)
def _store_rates_of(W, j, out1, out2, i, order):
    """Row ``i`` of ``out1`` (and of ``out2`` for order 2) <- sample ``j``'s rows ``_OUT``."""
    for a in range(6):
        out1[i, a] = W[(_OUT + a) * _STRIDE + j]
    if order == 2:
        for a in range(6):
            out2[i, a] = W[(_OUT + 6 + a) * _STRIDE + j]


@njit(**_RATE_OPTIONS)
def cubic_rates(t, breaks, table, order, world, inverse, out1, out2, rejected):
    """Angular and linear rates of a projected piecewise cubic (see
    ``glinterp.curve_derivatives.ppoly_rates``, whose numpy path this follows).

    ``table`` (S, 12, 4): rows 0..8 the rotation block times ``W``, rows 9..11
    the translation, columns the coefficients of ``dt^3 .. 1``. ``out1`` (and
    ``out2`` for ``order`` 2) (n, 6) receive ``[omega, v]`` and ``[omega',
    p'']``. ``rejected[i]`` is set where the Newton iteration did not accept
    the sample (the caller recomputes it). Returns the index of the first
    sample on the singular set of the projection (no derivative), or -1.

    Per block: the jets of the 12 entries (vectorised passes; by runs where the
    block's segments do not decrease, :func:`_by_runs`), the Newton
    projection of the rotation block, then the recursion of
    :mod:`glinterp.polar_derivatives` for every sample in one branch-free loop.
    Unsorted ``t`` over two segments or more is evaluated in
    :func:`evaluation_order`'s order (``_RATE_ORDER_SEGMENTS``).
    """
    W = np.empty(_RATE_ROWS * _STRIDE)
    segments, passes = _grouping_space()
    places = evaluation_order(t, CUBIC, breaks.size - 1, _RATE_ORDER_SEGMENTS)
    hint = 0
    for start in range(0, t.size, BLOCK):
        m = min(BLOCK, t.size - start)
        count, hint = _block(t, places, start, m, breaks, segments, passes, W, hint, True)
        _cubic_jet_rows(count, passes, segments, breaks, table, W, order)
        singular = _project_block_rates(W, start, m, places, order, world, inverse, out1, out2, rejected)
        if singular >= 0:
            return singular
    return -1


@njit(**_OPTIONS)
def _bernstein_rows(W, degree, binomials, weights):
    """Rows ``0..degree`` of ``weights``: the Bernstein weights ``C(n, i) s^i (1 - s)^(n - i)``
    of degree ``n = degree`` at the block's parameters ``s`` (row ``_T``), one vectorised
    pass each (the products of ``glinterp.splines.BezierCurve``'s numpy path)."""
    for j in range(BLOCK):
        weights[0, j] = 1.0
        W[_DT * _STRIDE + j] = 1.0
    for i in range(1, degree + 1):
        for j in range(BLOCK):
            weights[i, j] = weights[i - 1, j] * W[_T * _STRIDE + j]
    for i in range(degree, -1, -1):
        factor = binomials[i]
        for j in range(BLOCK):
            weights[i, j] *= W[_DT * _STRIDE + j] * factor
            W[_DT * _STRIDE + j] *= 1.0 - W[_T * _STRIDE + j]


@njit(**_RATE_OPTIONS)
def bezier_block_rates(t, breaks, table, degrees, factors, order, world, inverse, out1, out2, rejected):
    """Rates of a projected Bezier curve of up to ``_BEZIER_DIRECT_MAX`` control points in
    the block layout of :func:`cubic_rates` (arguments as
    ``glinterp.rate_kernels.bezier_rates``, whose control tables already carry the
    chain rule): per block the jets of the 12 entries from the Bernstein weights of each
    derivative's degree, the Newton projection, then the shared rate recursion."""
    W = np.empty(_RATE_ROWS * _STRIDE)
    weights = np.empty((table.shape[2], _STRIDE))
    for start in range(0, t.size, BLOCK):
        m = min(BLOCK, t.size - start)
        _load_parameters(t, _IDENTITY_ORDER, start, m, W)
        _unit_parameters(W, breaks)
        for d in range(order + 1):
            _bernstein_rows(W, degrees[d], factors[d], weights)
            for e in range(12):
                if e < 9:
                    row = _B0 + 9 * d + e
                else:
                    row = _P + e - 9 if d == 0 else _DP + 3 * (d - 1) + e - 9
                _bernstein_sum(_row_view(W, row), table, d, e, degrees[d], weights)
        singular = _project_block_rates(W, start, m, _IDENTITY_ORDER, order, world, inverse, out1, out2,
                                        rejected)
        if singular >= 0:
            return singular
    return -1


@njit(**_INLINE)
def _quintic_jet(table, k, base, dt):
    """``dt (c_1 + c_2 dt + ... + c_5 dt^4)`` (coefficients ``table[k, base..base + 4, 0]``)
    and its first two derivatives, by Horner as the numpy path."""
    c1, c2, c3, c4, c5 = (table[k, base, 0], table[k, base + 1, 0], table[k, base + 2, 0],
                          table[k, base + 3, 0], table[k, base + 4, 0])
    value = (((c5 * dt + c4) * dt + c3) * dt + c2) * dt + c1
    first = (((c5 * 5.0 * dt + c4 * 4.0) * dt + c3 * 3.0) * dt + c2 * 2.0) * dt + c1
    second = ((c5 * 20.0 * dt + c4 * 12.0) * dt + c3 * 6.0) * dt + c2 * 2.0
    return value * dt, first, second


@njit(**_INLINE)
def _cubic_position_jet(table, k, base, dt):
    """A cubic ``c_0 + c_1 dt + c_2 dt^2 + c_3 dt^3`` (``table[k, base..base + 3, 0]``) and its
    first two derivatives."""
    c0, c1, c2, c3 = table[k, base, 0], table[k, base + 1, 0], table[k, base + 2, 0], table[k, base + 3, 0]
    return (((c3 * dt + c2) * dt + c1) * dt + c0, (c3 * 3.0 * dt + c2 * 2.0) * dt + c1,
            c3 * 6.0 * dt + c2 * 2.0)


@njit(**_INLINE)
def _series(coefficients, s):
    """``sum_q coefficients[q] s^q`` (a tuple: its length is known when compiling, so the
    loop unrolls and the loop around it stays vectorisable)."""
    value = coefficients[len(coefficients) - 1]
    for q in range(len(coefficients) - 2, -1, -1):
        value = value * s + coefficients[q]
    return value


@njit(**_INLINE)
def _right_jacobian_terms(s, theta, sine, versine, series, s_small):
    """``(b, c, db/ds, dc/ds)`` of ``J_r(r) = I - b hat(r) + c hat(r)^2`` (glinterp/min_acceleration.py):
    ``b = (1 - cos theta) / s``, ``c = (theta - sin theta) / theta^3`` and their
    s-derivatives in closed form, or their Taylor series (``series``, four tuples)
    below ``s_small``, where the closed forms cancel. Both are computed and one
    selected, so that a loop over samples stays branch-free."""
    small = s < s_small
    s_ = _pick(small, 1.0, s)
    theta_ = _pick(small, 1.0, theta)
    theta3 = s_ * theta_
    b = _pick(small, _series(series[0], s), versine / s_)
    c = _pick(small, _series(series[1], s), (theta_ - sine) / theta3)
    db = _pick(small, _series(series[2], s), (theta_ * sine - 2.0 * versine) / (2.0 * s_ * s_))
    dc = _pick(small, _series(series[3], s), (versine * theta_ - 3.0 * (theta_ - sine)) / (2.0 * s_ * theta3))
    return b, c, db, dc


@njit(**_INLINE)
def _rotation_vector_rates_store(W, j, k, dt, keep, data):
    """Rows ``_OUT`` of sample ``j`` <- the rates of piece ``k`` of the minimum-acceleration
    curve at ``dt``, if ``keep`` (a select): body velocity ``J_r(r) r'`` and acceleration
    ``J_r(r) r'' + (dJ_r/dt) r'`` (Sola et al. 2018, eqs. 143-144); ``data = (table,
    series, s_small, order, world, inverse)``."""
    table, series, s_small, order, world, inverse = data
    r0, dr0, ddr0 = _quintic_jet(table, k, 9, dt)
    r1, dr1, ddr1 = _quintic_jet(table, k, 14, dt)
    r2, dr2, ddr2 = _quintic_jet(table, k, 19, dt)
    p0, dp0, ddp0 = _cubic_position_jet(table, k, 24, dt)
    p1, dp1, ddp1 = _cubic_position_jet(table, k, 28, dt)
    p2, dp2, ddp2 = _cubic_position_jet(table, k, 32, dt)
    r, dr, ddr = (r0, r1, r2), (dr0, dr1, dr2), (ddr0, ddr1, ddr2)
    E, s, theta, sine, versine = exp_terms(r)
    b, c, db, dc = _right_jacobian_terms(s, theta, sine, versine, series, s_small)
    Rk = (table[k, 0, 0], table[k, 3, 0], table[k, 6, 0], table[k, 1, 0], table[k, 4, 0], table[k, 7, 0],
          table[k, 2, 0], table[k, 5, 0], table[k, 8, 0])           # R_k^T, so that the product is R_k E
    R = transposed_product(Rk, E)
    ds = 2.0 * (r[0] * dr[0] + r[1] * dr[1] + r[2] * dr[2])
    db, dc = db * ds, dc * ds
    r_dr = cross(r, dr)
    r_r_dr = cross(r, r_dr)
    w = (dr[0] - b * r_dr[0] + c * r_r_dr[0], dr[1] - b * r_dr[1] + c * r_r_dr[1],
         dr[2] - b * r_dr[2] + c * r_r_dr[2])
    alpha = (0.0, 0.0, 0.0)
    if order == 2:
        r_ddr = cross(r, ddr)
        r_r_ddr = cross(r, r_ddr)
        dr_r_dr = cross(dr, r_dr)
        alpha = (ddr[0] - b * r_ddr[0] + c * r_r_ddr[0] - db * r_dr[0] + dc * r_r_dr[0] + c * dr_r_dr[0],
                 ddr[1] - b * r_ddr[1] + c * r_r_ddr[1] - db * r_dr[1] + dc * r_r_dr[1] + c * dr_r_dr[1],
                 ddr[2] - b * r_ddr[2] + c * r_r_ddr[2] - db * r_dr[2] + dc * r_r_dr[2] + c * dr_r_dr[2])
    first, second = rate_rows(R, (p0, p1, p2), (dp0, dp1, dp2), (ddp0, ddp1, ddp2), w, alpha, world, inverse)
    _keep_rates(W, j, first, second, order, keep)


@njit(**_RATE_OPTIONS)
def rotation_vector_block_rates(t, breaks, table, series, s_small, order, world, inverse, out1, out2):
    """Rates of the minimum-acceleration curve ``R_k exp(hat(r(dt)))`` in the block layout
    (arguments as ``glinterp.rate_kernels.rotation_vector_rates``; ``table`` the pose
    kernel's (P, 36, 1), ``series`` four tuples): per block, the samples grouped by
    piece (:func:`_group_block`), then branch-free passes (:func:`_by_segment`)."""
    _block_rates(t, breaks, ROTATION_VECTOR, _rotation_vector_rates_store,
                 (table, series, s_small, order, world, inverse), order, out1, out2)


@njit(**_INLINE)
def _block_rates(t, breaks, kind, store, data, order, out1, out2):
    """Rates of a curve of kernel kind ``kind`` whose rates need no projection, block by
    block (in :func:`evaluation_order`'s order): ``store(W, j, k, dt, keep, data)``
    writes sample ``j``'s rows ``_OUT`` (see :func:`_by_segment`)."""
    W = np.empty(_RATE_ROWS * _STRIDE)
    segments, passes = _grouping_space()
    places = evaluation_order(t, kind, breaks.size - 1, _RATE_ORDER_SEGMENTS)
    hint = 0
    for start in range(0, t.size, BLOCK):
        m = min(BLOCK, t.size - start)
        count, hint = _block(t, places, start, m, breaks, segments, passes, W, hint)
        _by_segment(store, count, passes, segments, breaks, W, data)
        for j in range(m):
            _store_rates_of(W, j, out1, out2, _place(places, start + j), order)


@njit(**_INLINE)
def _geodesic_rates_store(W, j, k, dt, keep, data):
    """Rows ``_OUT`` of sample ``j`` <- the rates of segment ``k`` of the piecewise geodesic at
    ``dt``, if ``keep`` (a select): the body rate ``log(R_k^T R_{k+1}) / h_k`` and the
    translation's velocity are constant per segment; ``data = (table, breaks, angles,
    omegas, order, world, inverse)``."""
    table, breaks, angles, omegas, order, world, inverse = data
    u, sine, versine = _geodesic_terms(breaks, angles, k, dt)
    x = (_geodesic_entry(table, k, 0, u, sine, versine), _geodesic_entry(table, k, 1, u, sine, versine),
         _geodesic_entry(table, k, 2, u, sine, versine), _geodesic_entry(table, k, 3, u, sine, versine),
         _geodesic_entry(table, k, 4, u, sine, versine), _geodesic_entry(table, k, 5, u, sine, versine),
         _geodesic_entry(table, k, 6, u, sine, versine), _geodesic_entry(table, k, 7, u, sine, versine),
         _geodesic_entry(table, k, 8, u, sine, versine), _geodesic_entry(table, k, 9, u, sine, versine),
         _geodesic_entry(table, k, 10, u, sine, versine), _geodesic_entry(table, k, 11, u, sine, versine))
    inverse_length = 1.0 / (breaks[k + 1] - breaks[k])
    dp = (table[k, 0, 3] * inverse_length, table[k, 1, 3] * inverse_length, table[k, 2, 3] * inverse_length)
    w = (omegas[k, 0] * inverse_length, omegas[k, 1] * inverse_length, omegas[k, 2] * inverse_length)
    zero = (0.0, 0.0, 0.0)          # p'' and the body acceleration: constant rates per segment
    first, second = rate_rows(x[3:], x[:3], dp, zero, w, zero, world, inverse)
    _keep_rates(W, j, first, second, order, keep)


@njit(**_INLINE)
def _keep_rates(W, j, first, second, order, keep):
    """Rows ``_OUT`` of sample ``j`` <- the 6-tuples ``first`` (and ``second``, order 2), if
    ``keep`` (a select)."""
    for a in range(6):
        W[(_OUT + a) * _STRIDE + j] = _pick(keep, first[a], W[(_OUT + a) * _STRIDE + j])
    if order == 2:
        for a in range(6):
            W[(_OUT + 6 + a) * _STRIDE + j] = _pick(keep, second[a], W[(_OUT + 6 + a) * _STRIDE + j])


@njit(**_RATE_OPTIONS)
def geodesic_block_rates(t, breaks, table, angles, omegas, order, world, inverse, out1, out2):
    """Rates of the piecewise geodesic in the block layout (arguments as
    ``glinterp.rate_kernels.geodesic_rates``): per block, the samples grouped by
    segment (:func:`_group_block`), then branch-free passes (:func:`_by_segment`)."""
    _block_rates(t, breaks, GEODESIC, _geodesic_rates_store,
                 (table, breaks, angles, omegas, order, world, inverse), order, out1, out2)
