"""Time derivatives of every curve representation glinterp builds, in closed form.

Each function takes the data a curve already holds and returns a *jet*: a list
``[X(t), X'(t), X''(t), ...]`` of ``order + 1`` arrays.

* :func:`ppoly_jet`: piecewise cubics in scipy's ``PPoly`` layout
  (natural and cardinal splines), ``c[i, s, e]`` multiplying
  ``(t - x[s])^(3 - i)`` on segment ``s``; derivatives of the power basis.
* :func:`bezier_jet`: one Bernstein polynomial of degree ``n = K - 1`` on
  ``[t0, t1]``; its derivative is the Bernstein polynomial of degree ``n - 1``
  of the differences ``n (P_{j+1} - P_j) / (t1 - t0)`` (the hodograph; Farin,
  *Curves and Surfaces for CAGD*, 5th ed., section 5.3).
* :func:`geodesic_jet`: the per-segment table ``R(u) = R_k + sin(u theta) R_k
  A + (1 - cos(u theta)) R_k A^2``, ``u = (t - t_k) / h``: the basis
  ``[1, sin(u theta), 1 - cos(u theta), u]`` differentiates in closed form
  (the body angular velocity is the constant ``theta a / h``).
* :func:`projected_jet`: an ambient jet of 3x4 entries projected onto SE(3)
  under the metric ``W`` (:mod:`glinterp.polar_derivatives`); the translation
  is the ambient one.

Segment convention (as ``PPoly``): parameter ``t`` belongs to the segment
``s`` with ``x[s] <= t < x[s + 1]``, so at a key time the derivative is that of
the segment that starts there, and at the last time that of the last segment;
``t`` outside the breaks extrapolates the end segments.
"""

import math

import numpy as np

from ._polar import CHUNK, rotation_factor_soa
from .backends import backend
from .errors import GlinterpError
from .motion import FRAMES, angular_jet, inverse_jet
from .polar_derivatives import MAX_ORDER, rotation_jet_flat, rotation_jet_soa
from .projection import project_so3

__all__ = ["ppoly_jet", "bezier_jet", "bezier_derivative_controls", "geodesic_jet",
           "projected_jet", "ppoly_rate_table", "ppoly_rates", "ppoly_projected_jet", "bezier_rate_table",
           "bezier_rates", "jet_rates", "check_rate_arguments", "rate_arrays", "sum_of_products", "RATE_CHUNK",
           "MAX_ORDER"]

#: Samples per pass of :func:`jet_rates` (a multiple of the numpy path's chunk).
RATE_CHUNK = 1 << 15


def _check_order(order):
    if isinstance(order, (bool, np.bool_)) or not isinstance(order, (int, np.integer)):
        raise TypeError(f"order must be an int, got {type(order).__name__} {order!r}")
    if not 0 <= order <= MAX_ORDER:
        raise GlinterpError(f"order must be 0, 1, 2 or 3, got {order}")
    return int(order)


def ppoly_jet(breaks: np.ndarray, c: np.ndarray, t: np.ndarray, order: int) -> list:
    """Values and derivatives of a piecewise polynomial in ``PPoly`` layout.

    Parameters
    ----------
    breaks : ndarray, shape (S + 1,)
        Increasing segment bounds (``PPoly.x``).
    c : ndarray, shape (k, S, D)
        ``c[i, s, e]`` multiplies ``(t - breaks[s])^(k - 1 - i)`` (``PPoly.c``;
        ``k = 4`` for the cubic splines).
    t : ndarray, shape (n,)
    order : int
        0 to 3.

    Returns
    -------
    list of ndarray, each shape (n, D)
        ``[X, X', ..., X^(order)]``.

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp.curve_derivatives import ppoly_jet
    >>> c = np.array([1.0, 0.0, 0.0, 0.0])[:, None, None]     # t^3 on [0, 1]
    >>> [float(x[0, 0]) for x in ppoly_jet(np.array([0.0, 1.0]), c, np.array([0.5]), 3)]
    [0.125, 0.75, 3.0, 6.0]
    """
    order = _check_order(order)
    from scipy.interpolate import PPoly      # on first use: import glinterp stays light
    spline = PPoly.construct_fast(c, breaks)
    return [spline(t, nu) for nu in range(order + 1)]


def bezier_derivative_controls(control: np.ndarray, t0: float, t1: float, order: int) -> list:
    """Control points of the Bezier curve and of its first ``order`` derivatives.

    Parameters
    ----------
    control : ndarray, shape (K, D)
        Control points ``P_0 .. P_n`` (``n = K - 1``).
    t0, t1 : float
        The parameter range, ``t0 < t1``.
    order : int

    Returns
    -------
    list of ndarray
        Entry ``k`` has shape (max(K - k, 1), D): the derivative of order ``k``
        is the Bernstein polynomial of degree ``n - k`` with these controls,
        ``P^(k)_j = (n - k + 1) / (t1 - t0) * (P^(k-1)_{j+1} - P^(k-1)_j)``
        (a single zero row once ``k > n``).
    """
    order = _check_order(order)
    controls = [np.asarray(control, dtype=np.float64)]
    span = t1 - t0
    for _ in range(order):
        P = controls[-1]
        degree = len(P) - 1
        if degree == 0:
            controls.append(np.zeros_like(P))
        else:
            controls.append((degree / span) * np.diff(P, axis=0))
    return controls


def bezier_jet(control: np.ndarray, t0: float, t1: float, t: np.ndarray, order: int) -> list:
    """Values and derivatives of the Bezier curve with controls ``control`` on [t0, t1].

    Parameters
    ----------
    control : ndarray, shape (K, D)
    t0, t1 : float
    t : ndarray, shape (n,)
        Clipped to [t0, t1], as the curve itself clamps.
    order : int
        0 to 3.

    Returns
    -------
    list of ndarray, each shape (n, D)

    Notes
    -----
    The Bernstein weights ``C(m, j) s^j (1 - s)^(m - j)`` are computed in log
    space (``gammaln``, ``xlogy``, ``xlog1py``), without overflow or NaN for
    any degree (relative error ~1e-13 at degree 1000).

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp.curve_derivatives import bezier_jet
    >>> P = np.array([[0.0], [0.0], [1.0]])        # s^2 on [0, 2], s = t / 2
    >>> [float(x[0, 0]) for x in bezier_jet(P, 0.0, 2.0, np.array([1.0]), 2)]
    [0.25, 0.5, 0.5]
    """
    s = np.clip((np.asarray(t, dtype=np.float64) - t0) / (t1 - t0), 0.0, 1.0)
    out = []
    for P in bezier_derivative_controls(control, t0, t1, order):
        degree = len(P) - 1
        out.append(sum_of_products(P.T[:, :, None], _bernstein_weights(degree, s)).T)
    return out


def _bernstein_weights(degree, s):
    """``C(degree, j) s^j (1 - s)^(degree - j)``, shape (degree + 1, m)."""
    j = np.arange(degree + 1, dtype=np.float64)[:, None]
    from scipy.special import gammaln, xlog1py, xlogy      # on first use, as PPoly
    log_binomial = gammaln(degree + 1.0) - gammaln(j + 1.0) - gammaln(degree - j + 1.0)
    return np.exp(log_binomial + xlogy(j, s[None, :]) + xlog1py(degree - j, -s[None, :]))


def geodesic_jet(breaks: np.ndarray, angles: np.ndarray, table: np.ndarray, t: np.ndarray,
                 order: int) -> list:
    """Poses and derivatives of the piecewise SE(3) geodesic, shape (n, 4, 4) each.

    Parameters
    ----------
    breaks : ndarray, shape (S + 1,)
        The key times.
    angles : ndarray, shape (S,)
        ``theta_k = |log(R_k^T R_{k+1})|``.
    table : ndarray, shape (S, 12, 4)
        Rows 0..8 the rotation entries (row-major), 9..11 the translation, each
        a combination of the basis ``[1, sin(u theta), 1 - cos(u theta), u]``.
    t : ndarray, shape (n,)
    order : int
        0 to 3.

    Returns
    -------
    list of ndarray, each shape (n, 4, 4)
        ``[M, M', ...]``; bottom row ``[0, 0, 0, 1]`` for ``M``, zero for the
        derivatives.

    Notes
    -----
    With ``phi = u theta`` and ``r = theta / h``: ``d/dt [sin phi, 1 - cos
    phi] = r [cos phi, sin phi]``, ``d/dt u = 1 / h``, so derivative ``k`` of
    the basis is ``[0, r^k sin(phi + k pi/2), -r^k cos(phi + k pi/2), u_k]``
    with ``u_1 = 1/h`` and ``u_k = 0`` beyond.
    """
    order = _check_order(order)
    t = np.asarray(t, dtype=np.float64)
    k = np.clip(np.searchsorted(breaks, t, side="right") - 1, 0, len(angles) - 1)
    h = breaks[k + 1] - breaks[k]
    u = (t - breaks[k]) / h
    phi = u * angles[k]
    rate = angles[k] / h
    rows = table[k]                                      # (n, 12, 4)
    out = []
    for nu in range(order + 1):
        basis = np.zeros((t.size, 4))
        if nu == 0:
            basis[:, 0] = 1.0
            basis[:, 1] = np.sin(phi)
            basis[:, 2] = 2.0 * np.sin(0.5 * phi) ** 2   # 1 - cos, no cancellation
            basis[:, 3] = u
        else:
            shifted = phi + nu * (0.5 * math.pi)
            basis[:, 1] = rate ** nu * np.sin(shifted)
            basis[:, 2] = -rate ** nu * np.cos(shifted)
            if nu == 1:
                basis[:, 3] = 1.0 / h
        values = np.einsum("nrb,nb->nr", rows, basis)
        M = np.zeros((t.size, 4, 4))
        M[:, :3, :3] = values[:, :9].reshape(-1, 3, 3)
        M[:, :3, 3] = values[:, 9:]
        if nu == 0:
            M[:, 3, 3] = 1.0
        out.append(M)
    return out


def projected_jet(entries: list, W: np.ndarray, *, Q: np.ndarray = None) -> list:
    """Project an ambient jet of 3x4 entries onto SE(3), derivatives included.

    Parameters
    ----------
    entries : list of ndarray, each shape (n, 12)
        ``[E, E', ...]``: the 3x4 upper block, row-major, of the ambient curve
        (as :func:`ppoly_jet` and :func:`bezier_jet` return).
    W : ndarray, shape (3, 3)
        The projection metric (symmetric positive definite, validated).
    Q : ndarray, shape (n, 3, 3), optional
        The projected rotations if already known (the fast Newton path).

    Returns
    -------
    list of ndarray, each shape (n, 4, 4)
        ``[M, M', ...]`` with ``M = [[Q, p], [0, 1]]``, ``Q`` the closest
        rotation of ``A W`` (``A`` the 3x3 block) and ``p`` the translation;
        the rotation derivatives from :func:`~glinterp.polar_derivatives.projection_jet`.
    """
    blocks = [e.reshape(-1, 3, 4) for e in entries]
    B = [b[:, :, :3] @ W for b in blocks]
    if Q is None:
        Q = project_so3(B[0])
    rotations = rotation_jet_flat(Q, B)
    out = []
    for nu, (R, b) in enumerate(zip(rotations, blocks)):
        M = np.zeros((len(R), 4, 4))
        M[:, :3, :3] = R
        M[:, :3, 3] = b[:, :, 3]
        if nu == 0:
            M[:, 3, 3] = 1.0
        out.append(M)
    return out


# --------------------------------------------------------------------------
# The fused fast path for the piecewise-cubic projected curves: velocities and
# accelerations straight from the spline table, chunk by chunk, in
# structure-of-arrays layout (one row per matrix entry), with the projection
# computed by the same Newton kernel as order-0 sampling.

_RUN_MIN = 128      # samples per segment run above which per-segment BLAS beats a gather


def ppoly_rate_table(c: np.ndarray, W: np.ndarray) -> np.ndarray:
    """The per-segment table of :func:`ppoly_rates`: (S, 12, k) from ``PPoly.c`` (k, S, 12).

    Rows 0..8 are the rotation block times ``W`` (row-major), rows 9..11 the
    translation; column ``i`` multiplies ``(t - x_s)^(k - 1 - i)``. Build it
    once per curve.
    """
    blocks = np.transpose(c, (1, 0, 2)).reshape(c.shape[1], c.shape[0], 3, 4)     # (S, k, 3, 4)
    table = np.empty((c.shape[1], 12, c.shape[0]))
    table[:, :9] = np.transpose(blocks[..., :3] @ W, (0, 2, 3, 1)).reshape(c.shape[1], 9, c.shape[0])
    table[:, 9:] = np.transpose(blocks[..., 3], (0, 2, 1))
    return np.ascontiguousarray(table)


def _power_basis(dt, degree, nu):
    """Derivative ``nu`` of ``[dt^degree, ..., dt, 1]``, shape (degree + 1, m)."""
    out = np.zeros((degree + 1, dt.size))
    for i in range(degree + 1 - nu):
        power = degree - i
        factor = math.factorial(power) / math.factorial(power - nu)
        out[i] = factor * dt ** (power - nu) if power > nu else factor
    return out


def _rows(breaks, table, t, order, runs=True):
    """Entry rows (12, m) of derivatives 0..order at ``t``: one BLAS product per run of
    samples in one segment (with ``runs``, where the runs are long), else each sample
    on its own (a gather and a sum in a fixed order, whose result for a sample does
    not depend on the others; a BLAS product's rounding depends on its run's length)."""
    S, _, width = table.shape
    degree = width - 1
    k = np.clip(np.searchsorted(breaks, t, side="right") - 1, 0, S - 1)
    dt = t - breaks[k]
    bases = [_power_basis(dt, degree, nu) for nu in range(order + 1)]
    cuts = np.flatnonzero(np.diff(k)) + 1
    if runs and np.all(k[cuts] > k[cuts - 1]) and (cuts.size + 1) * _RUN_MIN <= t.size:
        out = [np.empty((12, t.size)) for _ in range(order + 1)]
        edges = [0] + cuts.tolist() + [t.size]
        for lo, hi in zip(edges[:-1], edges[1:]):
            segment = table[k[lo]]
            for nu in range(order + 1):
                np.matmul(segment, bases[nu][:, lo:hi], out=out[nu][:, lo:hi])
        return out
    gathered = np.transpose(table, (1, 2, 0))[:, :, k]                  # (12, width, m)
    return [sum_of_products(gathered, basis) for basis in bases]


def sum_of_products(gathered: np.ndarray, basis: np.ndarray) -> np.ndarray:
    """``sum_b gathered[:, b] * basis[b]``, added in the order of ``b``.

    Each sample's result is rounded alike wherever it lies among the others. Not
    ``np.einsum``, which picks its loop by the arrays' shapes (for one sample it
    added the four products in another order than for many: rounding differed,
    measured), nor a BLAS product, whose rounding of a sample depends on its place
    in the product's blocks (a Bezier curve's samples, rows of one ``(m, K) @ (K,
    12)`` product, differed in the last bit between sorted and shuffled ``t`` on an
    AMD EPYC with OpenBLAS, measured).

    Parameters
    ----------
    gathered : ndarray, shape (r, B, m) or (r, B, 1)
        Per-sample (or shared) coefficients: the rows at ``t``, or ``M`` per sample.
    basis : ndarray, shape (B, m)

    Returns
    -------
    ndarray, shape (r, m)

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp.curve_derivatives import sum_of_products
    >>> controls = np.array([[[1.0], [3.0]]])           # one row, two control values
    >>> weights = np.array([[0.75, 0.5], [0.25, 0.5]])  # two samples' weights
    >>> sum_of_products(controls, weights).tolist()
    [[1.5, 2.0]]
    """
    out = gathered[:, 0] * basis[0]
    product = np.empty_like(out)
    for b in range(1, basis.shape[0]):
        np.multiply(gathered[:, b], basis[b], out=product)
        out += product
    return out


def _projected_chunks(breaks, table, t, order, runs=True):
    """Per chunk of ``t``: (start, stop, (Q, [Q, Q', ...], w, P, [p, p', ...])) in SoA layout
    (``runs`` as for :func:`_rows`)."""
    E = np.empty((5, 3, CHUNK))
    work = np.empty((2, 3, 3, CHUNK))
    for start in range(0, t.size, CHUNK):
        stop = min(start + CHUNK, t.size)
        m = stop - start
        rows = _rows(breaks, table, t[start:stop], order, runs)
        B = [r[:9].reshape(3, 3, m) for r in rows]
        Em = E[:, :, :m]
        Em[:3] = B[0]
        ok, scale = rotation_factor_soa(Em, work[..., :m])
        Q = Em[:3] * scale
        if not ok.all():
            bad = np.flatnonzero(~ok)
            Q[:, :, bad] = np.transpose(project_so3(np.transpose(B[0][:, :, bad], (2, 0, 1))), (1, 2, 0))
        derivatives, w, P = rotation_jet_soa(Q, B)
        yield start, stop, (Q, derivatives, w, P, [r[9:] for r in rows])


def ppoly_projected_jet(breaks: np.ndarray, table: np.ndarray, t: np.ndarray, order: int) -> list:
    """``derivatives(t, order)`` of a projected piecewise cubic, by the fused SoA path.

    Parameters
    ----------
    breaks : ndarray, shape (S + 1,)
    table : ndarray, shape (S, 12, 4)
        From :func:`ppoly_rate_table`.
    t : ndarray, shape (n,)
    order : int
        0 to 3.

    Returns
    -------
    list of ndarray, each shape (n, 4, 4)
        ``[M, M', ...]``: equal to :func:`projected_jet` of :func:`ppoly_jet`
        (to rounding), the rotation from the Newton kernel of order-0 sampling.
    """
    order = _check_order(order)
    t = np.asarray(t, dtype=np.float64)
    out = [np.zeros((t.size, 4, 4)) for _ in range(order + 1)]
    out[0][:, 3, 3] = 1.0
    for start, stop, (_, derivatives, _, _, p) in _projected_chunks(breaks, table, t, order):
        for M, R, x in zip(out, derivatives, p):
            M[start:stop, :3, :3] = np.transpose(R, (2, 0, 1))
            M[start:stop, :3, 3] = x.T
    return out


def ppoly_rates(breaks: np.ndarray, table: np.ndarray, t: np.ndarray, order: int, *,
                frame: str = "world", inverse: bool = False, out: list | None = None) -> list:
    """Angular and linear velocity (and acceleration) of a projected piecewise cubic.

    Parameters
    ----------
    breaks : ndarray, shape (S + 1,)
        The spline's breaks (``PPoly.x``).
    table : ndarray, shape (S, 12, 4)
        From :func:`ppoly_rate_table` (the spline's coefficients, ``W`` folded in).
    t : ndarray, shape (n,)
    order : {1, 2}
    frame : {"world", "body"}
        As :func:`glinterp.motion.angular_jet`.
    inverse : bool
        The rates of the inverse poses ``N(t)^{-1}`` (``interpolate_inverse``;
        the spline then holds the inverted keys).
    out : list of ndarray, each shape (n, 6), optional
        Where to write the rates (:func:`rate_arrays`); new arrays if not given.

    Returns
    -------
    list of ndarray, each shape (n, 6)
        ``out`` if given. ``[[omega, v]]`` for order 1, ``[[omega, v], [d omega/dt, d2p/dt2]]``
        for order 2: equal to :func:`~glinterp.motion.angular_jet` (and
        :func:`~glinterp.motion.inverse_jet`) of :func:`projected_jet`.

    Notes
    -----
    With ``w_k`` the skew parts of the projection's Taylor coefficients
    (:func:`~glinterp.polar_derivatives.rotation_jet_soa`): body ``omega =
    w_1``, ``omega' = 2 w_2``; world: ``Q w_1``, ``2 Q w_2``. For the inverse
    ``M = N^{-1}``: its world rates are minus ``N``'s body rates and its body
    rates minus ``N``'s world rates (``vee(d(Q^T)/dt Q) = -vee(Q^T Q')``), and
    its translation ``-Q^T p`` has derivatives
    ``-sum_j C(k, j) j! P_j^T Q^T p^(k - j)``.
    """
    check_rate_arguments(order, frame, inverse)
    t = np.asarray(t, dtype=np.float64)
    out = rate_arrays(t.size, order, out)
    if backend() == "numba" and table.shape[2] == 4:
        return _rates_compiled(breaks, table, t, order, frame, inverse, out)
    return _rates_numpy(breaks, table, t, order, frame, inverse, out=out)


def _rates_compiled(breaks, table, t, order, frame, inverse, out):
    """The compiled kernel (glinterp/kernels.py); the samples its Newton iteration does
    not accept, and the error of a sample on the singular set, come from the numpy path."""
    from . import kernels
    flat = np.ascontiguousarray(t.reshape(-1))
    rejected = np.zeros(flat.size, dtype=bool)
    singular = kernels.cubic_rates(flat, np.ascontiguousarray(breaks, dtype=np.float64),
                                   np.ascontiguousarray(table), order, frame == "world", bool(inverse),
                                   out[0], out[-1], rejected)
    if singular >= 0:
        return _rates_numpy(breaks, table, t, order, frame, inverse, out=out)     # raises its error
    # Each sample on its own (runs=False): the rejected ones differ with the cut into workers.
    _recompute(out, rejected, lambda bad: _rates_numpy(breaks, table, flat[bad], order, frame, inverse,
                                                       runs=False))
    return out


def _recompute(out, rejected, exact):
    """``out[k][bad] = exact(bad)[k]`` for the samples ``bad`` the Newton iteration rejected."""
    bad = np.flatnonzero(rejected)
    if bad.size:
        for rates, values in zip(out, exact(bad)):
            rates[bad] = values


def _rates_numpy(breaks, table, t, order, frame, inverse, runs=True, out=None):
    out = rate_arrays(t.size, order, out)
    for start, stop, (Q, _, w, P, p) in _projected_chunks(breaks, table, t, order, runs):
        for k in range(1, order + 1):
            angular = float(math.factorial(k)) * w[k]           # body rate of N (order k - 1)
            if inverse:
                QT = np.swapaxes(Q, 0, 1)
                q = [sum_of_products(QT, x) for x in p]        # Q^T p^(j)
                linear = -q[k]
                for j in range(1, k + 1):
                    factor = math.comb(k, j) * math.factorial(j)
                    linear -= factor * sum_of_products(np.swapaxes(P[j], 0, 1), q[k - j])
                if frame == "world":
                    angular = -angular
                else:
                    angular = -sum_of_products(Q, angular)
            else:
                linear = p[k]
                if frame == "world":
                    angular = sum_of_products(Q, angular)
            out[k - 1][start:stop, :3] = angular.T
            out[k - 1][start:stop, 3:] = linear.T
    return out


def check_rate_arguments(order, frame, inverse=False) -> None:
    """Validate the arguments of a curve's ``rates(t, order, *, frame, inverse)``.

    Parameters
    ----------
    order : {1, 2}
    frame : {"world", "body"}
    inverse : bool

    Returns
    -------
    None

    Raises
    ------
    TypeError
        ``order`` not an int, ``frame`` not a str, ``inverse`` not a bool.
    GlinterpError
        ``order`` not 1 or 2, ``frame`` not "world" or "body".

    Examples
    --------
    >>> check_rate_arguments(3, "world")
    Traceback (most recent call last):
    ...
    glinterp.errors.GlinterpError: order must be 1 or 2 for rates, got 3
    """
    if isinstance(order, (bool, np.bool_)) or not isinstance(order, (int, np.integer)):
        raise TypeError(f"order must be an int, got {type(order).__name__} {order!r}")
    if order not in (1, 2):
        raise GlinterpError(f"order must be 1 or 2 for rates, got {order!r}")
    if not isinstance(frame, str):
        raise TypeError(f"frame must be a str, 'world' or 'body', got {type(frame).__name__} {frame!r}")
    if frame not in FRAMES:
        raise GlinterpError(f"frame must be 'world' or 'body', got {frame!r}")
    if not isinstance(inverse, (bool, np.bool_)):
        raise TypeError(f"inverse must be a bool, got {type(inverse).__name__} {inverse!r}")


def rate_arrays(n: int, order: int, out: list | None = None) -> list:
    """Where a curve's ``rates`` of ``n`` samples go: ``out`` if given, else ``order`` new arrays.

    Parallel evaluation hands each thread its piece of the result
    (glinterp/parallel.py), so that the rates are written in place once
    instead of into new arrays that are then copied: at 10^6 samples those
    copies, and the fresh pages they touch, cost a fifth of the time on two
    threads (natural order 1 under numba: 38 against 30 ms on the
    development machine; benchmarks/rate_kernels.py measures the scaling).

    Parameters
    ----------
    n : int
        The number of samples.
    order : {1, 2}
    out : list of ndarray, each shape (n, 6), float64, C-contiguous, optional

    Returns
    -------
    list of ndarray, each shape (n, 6)
        ``out``, or new (uninitialised) arrays.

    Raises
    ------
    ValueError
        ``out`` of another length, shape, dtype or layout.

    Examples
    --------
    >>> [a.shape for a in rate_arrays(3, 2)]
    [(3, 6), (3, 6)]
    """
    if out is None:
        return [np.empty((n, 6)) for _ in range(order)]
    if len(out) != order or any(a.shape != (n, 6) or a.dtype != np.float64 or not a.flags.c_contiguous
                                for a in out):
        raise ValueError(f"out must be {order} C-contiguous float64 arrays of shape ({n}, 6), got "
                         f"{[(a.shape, str(a.dtype), a.flags.c_contiguous) for a in out]}")
    return out


def jet_rates(derivatives, t: np.ndarray, order: int, frame: str, inverse: bool, *,
              out: list | None = None) -> list:
    """``[[omega, v], ...]`` of any curve from its ``derivatives`` jets, in passes of RATE_CHUNK samples.

    Parameters
    ----------
    derivatives : callable
        ``derivatives(t, order) -> [M, M', ...]`` (n, 4, 4) each (the SE(3) curve protocol).
    t : ndarray, shape (n,)
    order : {1, 2}
    frame : {"world", "body"}
    inverse : bool
        The rates of the inverse poses (:func:`~glinterp.motion.inverse_jet`).
    out : list of ndarray, each shape (n, 6), optional
        Where to write the rates (:func:`rate_arrays`); new arrays if not given.

    Returns
    -------
    list of ndarray, each shape (n, 6)
        :func:`~glinterp.motion.angular_jet` of the jets (``out`` if given).

    Raises
    ------
    GlinterpError
        Whatever ``derivatives`` raises.

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp.geodesic import GeodesicCurve
    >>> from glinterp import rotation
    >>> curve = GeodesicCurve(np.array([0.0, 2.0]), np.stack([np.eye(4), rotation(90, 0, 0, 1)]))
    >>> jet_rates(curve.derivatives, np.array([1.0]), 1, "world", False)[0].round(12).tolist()
    [[0.0, 0.0, 0.785398163397, 0.0, 0.0, 0.0]]
    """
    out = rate_arrays(t.size, order, out)
    for start in range(0, t.size, RATE_CHUNK):
        stop = min(start + RATE_CHUNK, t.size)
        jet = derivatives(t[start:stop], order)
        if inverse:
            jet = inverse_jet(jet, check=False)
        # Unchecked: the caller checks the rates (glinterp/interpolator.py names the t of an overflow).
        for target, rates in zip(out, angular_jet(jet, frame=frame, check=False)):
            target[start:stop] = rates
    return out


def bezier_rate_table(control: np.ndarray, t0: float, t1: float, W: np.ndarray) -> tuple:
    """The compiled Bezier rates' data (:func:`bezier_rates`): build it once per curve and ``W``.

    Parameters
    ----------
    control : ndarray, shape (K, 12)
        The control points: the 3x4 upper blocks, row-major.
    t0, t1 : float
        The domain.
    W : ndarray, shape (3, 3)

    Returns
    -------
    tuple
        ``(table, degrees, factors, logarithmic)``: ``table`` (3, 12, K) the
        controls of derivatives 0, 1, 2 (:func:`bezier_derivative_controls`),
        rows 0..8 the rotation block times ``W``, 9..11 the translation;
        ``degrees`` (3,) their degrees; ``factors`` (3, K) the binomials
        ``C(degree, j)`` (exact integers), or their logarithms where
        ``logarithmic`` (3,) (beyond 64 control points, as the order-0 kernel).

    Raises
    ------
    ValueError
        ``control`` not (K, 12) (numpy's reshape error).

    Examples
    --------
    >>> import numpy as np
    >>> table, degrees, factors, _ = bezier_rate_table(np.zeros((4, 12)), 0.0, 1.0, np.eye(3))
    >>> table.shape, degrees.tolist(), factors[0].tolist()
    ((3, 12, 4), [3, 2, 1], [1.0, 3.0, 3.0, 1.0])
    """
    from scipy.special import gammaln      # on first use, as PPoly
    control = np.asarray(control, dtype=np.float64)
    K = len(control)
    table = np.zeros((3, 12, K))
    degrees = np.zeros(3, dtype=np.int64)
    factors = np.zeros((3, K))
    logarithmic = np.zeros(3, dtype=bool)
    for d, P in enumerate(bezier_derivative_controls(control, t0, t1, 2)):
        blocks = P.reshape(-1, 3, 4)
        table[d, :9, :len(P)] = (blocks[..., :3] @ W).reshape(-1, 9).T
        table[d, 9:, :len(P)] = blocks[..., 3].T
        degree = len(P) - 1
        j = np.arange(degree + 1, dtype=np.float64)
        log_binomial = gammaln(degree + 1.0) - gammaln(j + 1.0) - gammaln(degree - j + 1.0)
        degrees[d] = degree
        logarithmic[d] = degree + 1 > _BEZIER_DIRECT_MAX
        factors[d, :degree + 1] = log_binomial if logarithmic[d] else np.round(np.exp(log_binomial))
    return table, degrees, factors, logarithmic


# Up to this many control points the Bernstein weights are products of powers (as order 0).
_BEZIER_DIRECT_MAX = 64


def bezier_rates(control: np.ndarray, t0: float, t1: float, W: np.ndarray, t: np.ndarray, order: int, *,
                 frame: str = "world", inverse: bool = False, table: tuple | None = None,
                 out: list | None = None) -> list:
    """Angular and linear velocity (and acceleration) of a Bezier curve projected onto SE(3).

    Parameters
    ----------
    control : ndarray, shape (K, 12)
        The control points (3x4 upper blocks, row-major).
    t0, t1 : float
        The domain; ``t`` is clamped to it, as the curve itself.
    W : ndarray, shape (3, 3)
        The projection metric (validated by the caller).
    t : ndarray, shape (n,)
    order : {1, 2}
    frame : {"world", "body"}
    inverse : bool
        The rates of the inverse poses (``interpolate_inverse``).
    table : tuple, optional
        :func:`bezier_rate_table` of the same curve and ``W`` (built here if not given).
    out : list of ndarray, each shape (n, 6), optional
        Where to write the rates (:func:`rate_arrays`); new arrays if not given.

    Returns
    -------
    list of ndarray, each shape (n, 6)
        As :func:`ppoly_rates`. Under the ``"numba"`` backend the compiled
        kernel (glinterp/rate_kernels.py); under ``"numpy"``, and for the
        samples the Newton iteration rejects, :func:`jet_rates` of
        :func:`projected_jet` of :func:`bezier_jet`.

    Raises
    ------
    GlinterpError
        A bad ``order`` or ``frame``; a sample on the projection's singular set.

    Examples
    --------
    >>> import numpy as np
    >>> control = np.tile(np.eye(4)[:3].ravel(), (3, 1)); control[2, 3] = 4.0   # x from 0 to 4
    >>> bezier_rates(control, 0.0, 2.0, np.eye(3), np.array([2.0]), 1)[0].tolist()
    [[0.0, 0.0, 0.0, 4.0, 0.0, 0.0]]
    """
    check_rate_arguments(order, frame, inverse)
    t = np.ascontiguousarray(np.asarray(t, dtype=np.float64).reshape(-1))

    out = rate_arrays(t.size, order, out)

    def exact(samples, into=None):
        return jet_rates(lambda x, k: projected_jet(bezier_jet(control, t0, t1, x, k), W), samples, order,
                         frame, bool(inverse), out=into)
    if backend() != "numba":
        return exact(t, out)
    from . import rate_kernels
    data = bezier_rate_table(control, t0, t1, W) if table is None else table
    rejected = np.zeros(t.size, dtype=bool)
    singular = rate_kernels.bezier_rates(t, np.array([t0, t1], dtype=np.float64), *data, order,
                                         frame == "world", bool(inverse), out[0], out[-1], rejected)
    if singular >= 0:
        return exact(t, out)                # raises the numpy path's error
    _recompute(out, rejected, lambda bad: exact(t[bad]))
    return out
