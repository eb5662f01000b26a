"""Where a projected curve passes through or near the singular set of the projection.

The closest rotation to ``X = A(t) W`` (determinant fix included) is unique
and smooth exactly where the *margin*

    m(X) = sigma_2 + sign(det X) sigma_3

is positive (:mod:`glinterp.polar_derivatives`: ``m`` is the smallest
eigenvalue of the matrix inverted to differentiate the projection, and
``|omega| <= 2 |B'| / m``). Where the curve crosses ``m = 0`` the projected
rotation jumps; near it, it turns so fast that samples look like a jump.

Threshold. A parameter ``t`` is *near* when ``m <= SINGULAR_RATIO * sigma_1``.
``SINGULAR_RATIO = 0.1``: jumps of more than 1 degree between consecutive
samples of ``sample(10**6)`` have been seen where the ratio was as large as
0.017, so the threshold sits a factor ~6 above that; outside the reported
intervals the angular speed is at most ``2 |A' W|_F / (0.1 sigma_1) = 20
|A' W|_F / sigma_1``. Natural and cardinal curves through keys up to 150
degrees apart stay well above it (the linear midpoint of two rotations 150
degrees apart has ratio ``2 cos 75deg = 0.52``; the tests check the splines).

Rigour (no luck in the scan). ``sigma_1 + sigma_2 + sign(det X) sigma_3 =
max over R in SO(3) of tr(R^T X)`` is a maximum of linear functions, hence
1-Lipschitz in the nuclear norm, and ``sigma_1`` is 1-Lipschitz in the
spectral norm (Weyl). So ``g(X) = m(X) - tau sigma_1(X)`` satisfies
``|g(X) - g(Y)| <= (sqrt(3) + 1 + tau) |X - Y|_F``, and along a segment
``|g(t) - g(s)| <= L |t - s|`` with
``L = (sqrt(3) + 1 + tau) |W|_2 max_segment |A'(t)|_F``; the maximum is bounded
from the segment's polynomial coefficients (:func:`ppoly_lipschitz`,
:func:`bezier_lipschitz`). On a cell ``[a, b]`` with end values ``g_a, g_b``,
``g`` is then at least ``(g_a + g_b - L (b - a)) / 2`` and at most
``(g_a + g_b + L (b - a)) / 2``. Cells are bisected until each is certified
clear (the lower bound is positive), certified near (the upper bound is
non-positive), or shorter than ``resolution`` times its segment (reported
as near: the result can only over-report, by less than that width). The
singular values come from a closed form accurate to ``2e-4 sigma_1``
(``_singular_values``, measured ~4e-9), whose error bound is added to every
certificate; points where that bound could decide are recomputed with
LAPACK's SVD (``_g``).
"""

from typing import Callable, NamedTuple

import numpy as np

from .errors import GlinterpError

__all__ = ["SINGULAR_RATIO", "ROTATION_ENTRIES", "SingularInterval", "singular_intervals",
           "ppoly_lipschitz", "bezier_lipschitz", "margin_ratio"]

#: Report t where (sigma_2 + sign(det) sigma_3) / sigma_1 of A(t) W is at most this.
SINGULAR_RATIO = 0.1

#: Columns of the 3x3 rotation block among the 12 entries of the 3x4 block (row-major).
ROTATION_ENTRIES = (0, 1, 2, 4, 5, 6, 8, 9, 10)

_LIPSCHITZ_FACTOR = np.sqrt(3.0) + 1.0
_MAX_LEVELS = 64
_SIGMA_ERROR = 2e-4


class SingularInterval(NamedTuple):
    """An interval of t where the projected curve is near its singular set.

    :attr:`glinterp.Interpolator.singular_intervals` holds these.

    Examples
    --------
    Two keys 179 degrees apart about z: the natural curve (a straight line in
    the ambient space) passes near the singular set half-way.

    >>> import warnings
    >>> from glinterp import Interpolator, ProjectionWarning, rotation
    >>> interp = Interpolator("natural", keys=[rotation(0, 0, 0, 1), rotation(179, 0, 0, 1)])
    >>> with warnings.catch_warnings():
    ...     warnings.simplefilter("ignore", ProjectionWarning)
    ...     (interval,) = interp.singular_intervals
    >>> interval.key_before, interval.key_after, interval.start < 0.5 < interval.stop
    (0, 1, True)
    """

    start: float
    stop: float
    key_before: int          #: index of the key at or before ``start``
    key_after: int           #: ``key_before + 1``
    min_ratio: float         #: smallest (sigma_2 + sign(det) sigma_3) / sigma_1 sampled in it


def margin_ratio(X) -> np.ndarray:
    """``(sigma_2 + sign(det X) sigma_3) / sigma_1`` of matrices (..., 3, 3).

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp.singular_set import margin_ratio
    >>> float(margin_ratio(np.diag([1.0, 0.5, -0.5])))     # the midpoint of two keys 180 deg apart
    0.0
    """
    sigma = np.linalg.svd(X, compute_uv=False)
    margin = sigma[..., 1] + np.sign(np.linalg.det(X)) * sigma[..., 2]
    return margin / np.maximum(sigma[..., 0], np.finfo(float).tiny)


def _g(block, W, t, threshold):
    """``m - threshold sigma_1`` at ``t``, a bound on its rounding error, and the ratio.

    The closed-form singular values (error <= ``_SIGMA_ERROR sigma_1``) decide
    most points; the few within ``10 _SIGMA_ERROR sigma_1`` of the threshold
    or below it, where that error could matter, are recomputed by LAPACK's SVD
    (error ~1e-15 sigma_1), so the intervals' ends are as sharp as the
    bisection and their ``min_ratio`` exact at the sampled points.
    """
    X = block(t) @ W
    sigma = _singular_values(X)
    sign = np.sign(np.linalg.det(X))
    g = sigma[:, 1] + sign * sigma[:, 2] - threshold * sigma[:, 0]
    error = _SIGMA_ERROR * sigma[:, 0]
    close = g <= 10.0 * error      # near the threshold, or near: the reported min_ratio is exact
    if np.any(close):
        sigma[close] = np.linalg.svd(X[close], compute_uv=False)
        g[close] = sigma[close, 1] + sign[close] * sigma[close, 2] - threshold * sigma[close, 0]
        error[close] = 1e-12 * sigma[close, 0]
    ratio = (g + threshold * sigma[:, 0]) / np.maximum(sigma[:, 0], np.finfo(float).tiny)
    return g, error, ratio


def _singular_values(X):
    """Singular values (n, 3), descending, from the eigenvalues of ``X^T X`` in closed form.

    Smith's trigonometric solution of the characteristic cubic (Comm. ACM
    4(4), 1961), vectorized: ~20x faster than batched LAPACK SVD on 3x3
    matrices. Its eigenvalues are accurate to ~1e-8 |X|_2^2 even when two
    coincide (arccos amplifies rounding there), so the singular values are
    accurate to ``sqrt(1e-8) |X|_2 = 1e-4 |X|_2``: :data:`_SIGMA_ERROR`, which
    the scan adds to its certificates.
    """
    G = np.swapaxes(X, -1, -2) @ X
    g00, g11, g22 = G[:, 0, 0], G[:, 1, 1], G[:, 2, 2]
    g01, g02, g12 = G[:, 0, 1], G[:, 0, 2], G[:, 1, 2]
    q = (g00 + g11 + g22) / 3.0
    off = g01 * g01 + g02 * g02 + g12 * g12
    p = np.sqrt(((g00 - q) ** 2 + (g11 - q) ** 2 + (g22 - q) ** 2 + 2.0 * off) / 6.0)
    safe = np.where(p > 0, p, 1.0)
    a, b, c = (g00 - q) / safe, (g11 - q) / safe, (g22 - q) / safe
    d, e, f = g01 / safe, g02 / safe, g12 / safe
    half_det = 0.5 * (a * (b * c - f * f) - d * (d * c - f * e) + e * (d * f - b * e))
    phi = np.arccos(np.clip(half_det, -1.0, 1.0)) / 3.0
    largest = q + 2.0 * p * np.cos(phi)
    smallest = q + 2.0 * p * np.cos(phi + 2.0 * np.pi / 3.0)
    middle = 3.0 * q - largest - smallest
    return np.sqrt(np.maximum(np.stack([largest, middle, smallest], axis=-1), 0.0))


def ppoly_lipschitz(breaks: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Per-segment bound on ``|X'(t)|_F`` of a piecewise polynomial in ``PPoly`` layout.

    Parameters
    ----------
    breaks : ndarray, shape (S + 1,)
    c : ndarray, shape (k, S, D)
        ``c[i, s]`` multiplies ``(t - breaks[s])^(k - 1 - i)``; pass the
        rotation entries only (``c[..., ROTATION_ENTRIES]``).

    Returns
    -------
    ndarray, shape (S,)
        ``sum_i (k - 1 - i) |c[i, s]|_F h_s^(k - 2 - i)`` (triangle inequality
        on ``X' = sum_i (k - 1 - i) c_i (t - x_s)^(k - 2 - i)``, ``0 <= t - x_s
        <= h_s``).
    """
    k = c.shape[0]
    h = np.diff(breaks)
    norms = np.linalg.norm(c, axis=-1)                 # (k, S)
    bound = np.zeros(len(h))
    for i in range(k - 1):
        power = k - 1 - i
        bound += power * norms[i] * h ** (power - 1)
    return bound


def bezier_lipschitz(control: np.ndarray, t0: float, t1: float) -> np.ndarray:
    """Bound on ``|X'(t)|_F`` of a Bezier curve on [t0, t1], shape (1,).

    The derivative is the Bernstein polynomial of the controls ``n (P_{j+1} -
    P_j) / (t1 - t0)``; it lies in their convex hull, so its norm is at most
    their largest norm. Pass the rotation entries only.
    """
    n = len(control) - 1
    if n == 0:
        return np.zeros(1)
    return np.array([np.linalg.norm(np.diff(control, axis=0), axis=-1).max() * n / (t1 - t0)])


def singular_intervals(block: Callable, breaks, lipschitz, *, W=None, knots=None,
                       threshold: float = SINGULAR_RATIO, resolution: float = 1e-7) -> list:
    """Every interval of t where ``(sigma_2 + sign(det) sigma_3) / sigma_1`` of ``A(t) W``
    is at most ``threshold``, certified by a Lipschitz bisection (module docstring).

    Parameters
    ----------
    block : callable
        ``block(t)`` -> (n, 3, 3): the ambient rotation block ``A(t)`` at ``t`` (n,).
    breaks : ndarray, shape (S + 1,)
        The polynomial pieces' bounds (one piece for a Bezier curve).
    lipschitz : ndarray, shape (S,)
        A bound on ``|A'(t)|_F`` per piece (:func:`ppoly_lipschitz`,
        :func:`bezier_lipschitz`).
    W : ndarray, shape (3, 3), optional
        The projection metric (validated by the caller); identity by default.
    knots : ndarray, shape (K,), optional
        The key times that name the keys an interval lies between; default
        ``breaks``. Intervals are split at knots.
    threshold : float
        The ratio below which t counts as near; default :data:`SINGULAR_RATIO`.
    resolution : float
        Cells shorter than this fraction of their piece that are still
        uncertain are reported (conservatively).

    Returns
    -------
    list of SingularInterval
        Sorted, disjoint, each within one key interval ``[knots[k], knots[k+1]]``.
        Empty when the curve stays clear.

    Examples
    --------
    Two keys 180 degrees apart about z, joined by a straight line
    ``diag(1 - 2t, 1 - 2t, 1)``: the ratio is ``2 |1 - 2t|``, at most 0.1 on
    [0.475, 0.525].

    >>> import numpy as np
    >>> from glinterp.singular_set import singular_intervals
    >>> R0, R1 = np.eye(3), np.diag([-1.0, -1.0, 1.0])
    >>> line = lambda t: R0 + t[:, None, None] * (R1 - R0)
    >>> [(round(i.start, 4), round(i.stop, 4)) for i in singular_intervals(
    ...     line, np.array([0.0, 1.0]), np.array([np.linalg.norm(R1 - R0)]))]
    [(0.475, 0.525)]
    """
    W = np.eye(3) if W is None else np.asarray(W, dtype=np.float64)
    breaks = np.asarray(breaks, dtype=np.float64)
    knots = breaks if knots is None else np.asarray(knots, dtype=np.float64)
    L = _LIPSCHITZ_FACTOR + threshold
    L = L * np.linalg.norm(W, 2) * np.asarray(lipschitz, dtype=np.float64)
    if not np.all(np.isfinite(L)):
        raise GlinterpError("lipschitz must be finite")
    a, b = breaks[:-1].copy(), breaks[1:].copy()
    piece = np.arange(len(a))
    g_end, err_end, ratio_end = _g(block, W, breaks, threshold)
    ga, gb = g_end[:-1], g_end[1:]
    ea, eb = err_end[:-1], err_end[1:]
    ra, rb = ratio_end[:-1], ratio_end[1:]
    minimum = resolution * np.diff(breaks)
    near = []
    for _ in range(_MAX_LEVELS):
        if a.size == 0:
            break
        slack = L[piece] * (b - a)
        low = 0.5 * (ga + gb - slack) - np.maximum(ea, eb)
        high = 0.5 * (ga + gb + slack) + np.maximum(ea, eb)
        certain_near = high <= 0.0
        tiny = (b - a) <= minimum[piece]
        report = certain_near | ((low <= 0.0) & tiny)
        if np.any(report):
            near.append((a[report], b[report], np.minimum(ra[report], rb[report])))
        split = (low <= 0.0) & ~report
        if not np.any(split):
            a = a[:0]
            break
        a, b, ga, gb, ea, eb, ra, rb, piece = (x[split] for x in (a, b, ga, gb, ea, eb, ra, rb, piece))
        mid = 0.5 * (a + b)
        gm, em, rm = _g(block, W, mid, threshold)
        a, b = np.concatenate([a, mid]), np.concatenate([mid, b])
        ga, gb = np.concatenate([ga, gm]), np.concatenate([gm, gb])
        ea, eb = np.concatenate([ea, em]), np.concatenate([em, eb])
        ra, rb = np.concatenate([ra, rm]), np.concatenate([rm, rb])
        piece = np.concatenate([piece, piece])
    if a.size:
        near.append((a, b, np.minimum(ra, rb)))
    return _merged(near, knots)


def _merged(cells, knots):
    """Union of the near cells, split at the knots, as SingularIntervals."""
    if not cells:
        return []
    a = np.concatenate([c[0] for c in cells])
    b = np.concatenate([c[1] for c in cells])
    r = np.concatenate([c[2] for c in cells])
    order = np.argsort(a)
    a, b, r = a[order], b[order], r[order]
    intervals = []
    start, stop, ratio = a[0], b[0], r[0]
    for lo, hi, rr in zip(a[1:].tolist(), b[1:].tolist(), r[1:].tolist()):
        if lo <= stop:
            stop, ratio = max(stop, hi), min(ratio, rr)
        else:
            intervals.append((start, stop, ratio))
            start, stop, ratio = lo, hi, rr
    intervals.append((start, stop, ratio))
    out = []
    last = len(knots) - 2
    for start, stop, ratio in intervals:
        k = int(np.clip(np.searchsorted(knots, start, side="right") - 1, 0, last))
        while True:
            end = stop if k == last else min(stop, float(knots[k + 1]))
            if end > start or k == last:
                out.append(SingularInterval(float(start), float(end), k, k + 1, float(ratio)))
            if end >= stop:
                break
            start, k = end, k + 1
    return out
