"""Independent references for the minimum-acceleration curve (helper module, not tests).

Nothing here uses glinterp: rotations go through ``scipy.spatial.transform``.

- :func:`optimal_rotation_cost`: the optimum of the continuous problem
  ``min integral |d omega/dt|^2 dt`` over rotation curves through the keys at
  their times (natural ends), by a discrete relaxation (Zefran, Kumar & Croke
  1998, the paper's reference [3]): m nodes per segment, the node rotations
  the unknowns, the residual at node i ``(log(R_i^T R_{i+1})/h_i -
  log(R_{i-1}^T R_i)/h_{i-1}) / sqrt((h_{i-1} + h_i)/2)``, solved by
  a Levenberg-Marquardt iteration with a sparse finite-difference Jacobian and
  ``scipy.sparse.linalg.spsolve``, from several starts
  (lowest kept), then Richardson-extrapolated in m (error O(1/m^2), checked
  on the single-axis closed form by the tests).
- :func:`fd_rotation_cost`: ``integral |d omega/dt|^2`` of any curve given as a
  callable, by Gauss-Legendre per piece with ``d omega/dt = vee(R^T d2R/dt2)``
  (the skew part; ``R^T d2R/dt2 = hat(omega)^2 + hat(domega/dt)``) and d2R/dt2
  from an 8th-order central finite difference that stays inside the piece.
- :func:`natural_angle_cost`: the closed form for keys about one axis.
"""

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.sparse import csc_matrix, identity
from scipy.sparse.linalg import spsolve
from scipy.spatial.transform import Rotation, RotationSpline, Slerp

# 8th-order central differences of the second derivative, offsets -4..4.
_D2_STENCIL = np.array([-1 / 560, 8 / 315, -1 / 5, 8 / 5, -205 / 72, 8 / 5, -1 / 5, 8 / 315, -1 / 560])


def _log(R):
    return Rotation.from_matrix(R).as_rotvec()


def _exp(v):
    return Rotation.from_rotvec(v).as_matrix()


def _node_times(times, m):
    u = np.arange(m) / m
    return np.concatenate([(times[:-1, None] + u * np.diff(times)[:, None]).ravel(), times[-1:]])


def _starts(times, rotations, nodes, m):
    """Node rotations of the starting curves: geodesic (both branches when near pi), RotationSpline."""
    starts = []
    rot = Rotation.from_matrix(rotations)
    starts.append(Slerp(times, rot)(nodes).as_matrix())
    starts.append(RotationSpline(times, rot)(nodes).as_matrix())
    rel = (rot[:-1].inv() * rot[1:]).as_rotvec()
    angle = np.linalg.norm(rel, axis=1)
    near = angle > 0.8 * np.pi
    if near.any():
        rel[near] *= (1 - 2 * np.pi / angle[near])[:, None]
        u = np.arange(m) / m
        inner = rotations[:-1, None] @ _exp((u[None, :, None] * rel[:, None, :]).reshape(-1, 3)).reshape(
            len(rel), m, 3, 3)
        starts.append(np.concatenate([inner.reshape(-1, 3, 3), rotations[-1:]]))
    return starts


def _relax(nodes_times, key_index, initial, periodic=False):
    """Minimise the discrete cost from node rotations ``initial`` (N, 3, 3).

    ``periodic``: the last node is the first (a loop), and the residual at it
    compares the velocities on either side of the seam.
    """
    N = len(nodes_times)
    h = np.diff(nodes_times)
    weight = 1 / np.sqrt(0.5 * (h[:-1] + h[1:]))
    seam_weight = 1 / np.sqrt(0.5 * (h[-1] + h[0]))
    free = np.ones(N, bool)
    free[key_index] = False
    free_index = np.flatnonzero(free)

    def rotations(x):
        R = initial.copy()
        R[free_index] = initial[free_index] @ _exp(x.reshape(-1, 3))
        return R

    def residuals(x):
        R = rotations(x)
        v = _log(np.swapaxes(R[:-1], 1, 2) @ R[1:]) / h[:, None]
        inner = ((v[1:] - v[:-1]) * weight[:, None]).ravel()
        if not periodic:
            return inner
        return np.concatenate([inner, (v[0] - v[-1]) * seam_weight])

    # Residual block i (node i) depends on nodes i-1, i, i+1: colour the free
    # nodes by index mod 3 and difference each colour's 3 components at once.
    n = 3 * len(free_index)
    rows, cols, colour = [], [], free_index % 3
    if periodic:       # the seam couples the first and last free nodes: one colour each
        colour = np.arange(len(free_index))
    for j, node in enumerate(free_index):
        for i in (node - 1, node, node + 1):
            if 1 <= i <= N - 2:
                for a in range(3):
                    rows.append(np.arange(3 * (i - 1), 3 * i))
                    cols.append(np.full(3, 3 * j + a))
        if periodic and node in (1, N - 2):
            for a in range(3):
                rows.append(np.arange(3 * (N - 2), 3 * (N - 1)))
                cols.append(np.full(3, 3 * j + a))
    rows, cols = np.concatenate(rows), np.concatenate(cols)

    def jacobian(x, f0):
        values = np.empty(len(rows))
        step = 1e-7
        for c in np.unique(colour):
            for a in range(3):
                dx = np.zeros(n)
                dx[3 * np.flatnonzero(colour == c) + a] = step
                df = (residuals(x + dx) - residuals(x - dx)) / (2 * step)
                mask = (colour[cols // 3] == c) & (cols % 3 == a)
                values[mask] = df[rows[mask]]
        return csc_matrix((values, (rows, cols)), shape=(3 * (N - 1 if periodic else N - 2), n))

    x = np.zeros(n)
    f = residuals(x)
    cost = f @ f
    damping = 1e-6
    for _ in range(200):
        J = jacobian(x, f)
        A = (J.T @ J).tocsc()
        g = J.T @ f
        while True:
            step = spsolve(A + damping * identity(n, format="csc") * max(A.diagonal().max(), 1e-300), -g)
            trial = residuals(x + step)
            trial_cost = trial @ trial
            if trial_cost <= cost:
                break
            damping *= 10
            if damping > 1e10:
                break
        if trial_cost > cost:
            break
        done = cost - trial_cost <= 1e-14 * cost
        x, f, cost = x + step, trial, trial_cost
        damping = max(damping / 10, 1e-15)
        if done:
            break
    result = type("Result", (), {"x": x})
    R = rotations(result.x)
    return R, float(np.sum(residuals(result.x) ** 2))


def discrete_optimum(times, rotations, m, initial=None, period=None):
    """(cost, node rotations) of the discrete relaxation with m nodes per segment, lowest start.

    ``period``: a loop closing back to the first key at t = period.
    """
    times = np.asarray(times, float)
    if period is not None:
        times = np.append(times, period)
        rotations = np.concatenate([rotations, rotations[:1]])
    nodes = _node_times(times, m)
    key_index = np.arange(len(times)) * m
    candidates = _starts(times, rotations, nodes, m) if initial is None else [initial]
    best = None
    for start in candidates:
        start = start.copy()
        start[key_index] = rotations
        R, cost = _relax(nodes, key_index, start, period is not None)
        if best is None or cost < best[0]:
            best = (cost, R)
    return best


def optimal_rotation_cost(times, rotations, m=16, period=None):
    """Richardson extrapolation (order 2) of the discrete optimum at m and 2m nodes per segment."""
    times = np.asarray(times, float)
    if len(times) == 2 and period is None:
        return 0.0             # the geodesic at a constant rate
    coarse, R = discrete_optimum(times, rotations, m, period=period)
    # Warm start the fine problem from the coarse solution (a geodesic between its nodes).
    loop = times if period is None else np.append(times, period)
    fine_nodes = _node_times(loop, 2 * m)
    start = Slerp(_node_times(loop, m), Rotation.from_matrix(R))(fine_nodes).as_matrix()
    fine, _ = discrete_optimum(times, rotations, 2 * m, initial=start, period=period)
    return fine + (fine - coarse) / 3


def fd_rotation_cost(curve, breaks, *, sub=4, points=8):
    """integral |d omega/dt|^2 of ``curve(t) -> (n, 4, 4)`` over the pieces between ``breaks``.

    Each piece is cut into ``sub`` parts with ``points`` Gauss-Legendre nodes
    each; d2R/dt2 by the 8th-order central stencil with a step that keeps it
    inside the piece (so a curve that is smooth only inside pieces is fine).
    """
    breaks = np.asarray(breaks, float)
    s, w = np.polynomial.legendre.leggauss(points)
    s, w = 0.5 * (s + 1), 0.5 * w
    total = 0.0
    for a, b in zip(breaks[:-1], breaks[1:]):
        edges = np.linspace(a, b, sub + 1)
        lo, hi = edges[:-1, None], edges[1:, None]
        t = (lo + s * (hi - lo)).ravel()
        weights = ((hi - lo) * w).ravel()
        margin = min(t.min() - a, b - t.max())
        step = min(margin / 5, 1e-3 * (b - a) + margin / 10)
        offsets = np.arange(-4, 5) * step
        samples = curve((t[None, :] + offsets[:, None]).ravel()).reshape(9, len(t), 4, 4)[..., :3, :3]
        R = samples[4]
        ddR = np.tensordot(_D2_STENCIL, samples, axes=1) / step ** 2
        X = np.swapaxes(R, 1, 2) @ ddR
        alpha = 0.5 * np.stack([X[:, 2, 1] - X[:, 1, 2], X[:, 0, 2] - X[:, 2, 0], X[:, 1, 0] - X[:, 0, 1]], 1)
        total += float(np.sum(weights * np.sum(alpha ** 2, axis=1)))
    return total


def natural_angle_cost(times, angles):
    """integral theta''^2 of the natural cubic spline in angle (keys about one axis)."""
    spline = CubicSpline(times, angles, bc_type="natural")
    second = spline.derivative(2)
    # theta'' is linear on each segment: integral = h (a^2 + a b + b^2) / 3.
    a, b = second(times[:-1]), second(times[1:])
    return float(np.sum(np.diff(times) * (a * a + a * b + b * b) / 3))
