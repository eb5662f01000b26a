"""The minimum-acceleration curve on SE(3): a Riemannian cubic spline through every key.

Among all C2 curves through the keys at their times, :class:`MinAccelerationCurve`
is the one that minimises the paper's cost (14),

    integral of |d omega / dt|^2 + |d^2 p / dt^2|^2 dt,

with free end velocities (natural boundary conditions: zero acceleration at both
ends). ``omega`` is the body angular velocity, ``R^T dR/dt = hat(omega)``; in the
bi-invariant metric ``|d omega / dt|`` is the norm of the covariant acceleration,
the same in the body and the world frame.

- Translation: the natural cubic spline (``scipy.interpolate.CubicSpline``,
  ``bc_type="natural"``), which is the exact minimiser in R^3.
- Rotation: the Riemannian cubic spline on SO(3) (Noakes, Heinzinger & Paden,
  "Cubic splines on curved spaces", IMA J. Math. Control Inf. 6, 1989; Crouch &
  Silva Leite, "The dynamic interpolation problem: on Riemannian manifolds, Lie
  groups, and symmetric spaces", J. Dyn. Control Syst. 1, 1995), whose body
  velocity satisfies ``omega''' + omega x omega'' = 0`` between keys.

Representation (C2 by construction, exact analytic derivatives)
----------------------------------------------------------------
Each segment between two keys is cut into ``SUBDIVISIONS`` (4) equal pieces,
more where the solution turns fast (no piece may turn more than 0.6 pi). At
every node ``i`` (keys and sub-nodes) the curve stores the rotation ``R_i``, the
body angular velocity ``omega_i`` and the body angular acceleration
``alpha_i``. On the piece ``[t_i, t_i + h]``,

    R(t) = R_i exp(hat(r(t - t_i))),

with ``r`` the quintic Hermite polynomial in exponential coordinates that
matches ``r(0) = 0, r'(0) = omega_i, r''(0) = alpha_i`` (at ``r = 0`` these are
the body velocity and acceleration) and, at the end, ``r(h) = rho = log(R_i^T
R_{i+1})``, ``r'(h) = J_r(rho)^{-1} omega_{i+1}``, ``r''(h) = J_r(rho)^{-1}
(alpha_{i+1} - dJ_r) `` (``J_r`` the right Jacobian of SO(3), ``dJ_r`` its time
derivative applied to ``r'``), so that ``R``, ``omega`` and ``d omega / dt`` are
continuous at every node whatever the node data. The body velocity and
acceleration of a piece are ``omega = J_r(r) r'`` and ``d omega / dt = J_r(r) r''
+ (d J_r(r) / dt) r'``, evaluated in closed form.

Solver
------
The free node data (the sub-node rotations, every ``omega_i``, every
``alpha_i`` except the two ends, which natural boundary conditions fix at 0)
minimise the exact rotation cost of the represented curve, Gauss-Legendre
quadrature of ``|d omega / dt|^2`` on each piece, by a Levenberg-Marquardt
iteration whose normal equations are banded (each piece couples two nodes), so
one iteration costs O(K). The problem can have several local minima (keys near
180 degrees apart, uneven key times), so the iteration starts from several
curves (the geodesic, the geodesic with every near-180-degree segment taking
the long way, the projected natural spline of the rotation entries, and
scipy's ``RotationSpline``) and keeps the lowest minimum (ties: the first in
that order, so the result is deterministic).

The solve runs in the time unit of the mean key spacing (the minimiser does
not depend on the unit; badly scaled rates stalled the iteration), so one
iteration costs O(K) and the number of iterations does not grow with K: the
build is linear in K (``benchmarks/min_acceleration_build.py``).

Closed loops (``period=``): key 0 is repeated at ``t = period`` and its node is
identified with node 0 (the same rotation, ``omega`` and ``alpha`` variables),
so the curve is C2 at the seam like at every key and has no end conditions:
the periodic Riemannian cubic. The normal matrix is then banded plus the
corner blocks that couple the last piece to node 0.

Keys exactly 180 degrees apart have two geodesics; the geodesic start takes the
one :func:`glinterp.so3_log` returns (its sign rule: the axis points along
``vee(R - R^T)``, and at exactly pi along the largest diagonal entry of
``a a^T`` taken positive), the other start the opposite one, and the lower cost
wins.
"""

import math
import warnings

import numpy as np

from ._checks import as_float_array, as_scalar
from .backends import backend
from .curve_derivatives import check_rate_arguments, jet_rates, rate_arrays
from .errors import GlinterpError, ProjectionWarning
from .lie import so3_exp, so3_log
from .projection import project_so3
from .sampling import KERNEL_ROTATION_VECTOR, check_translations, write_compiled

__all__ = ["MinAccelerationCurve", "STARTS"]

# The starting curves of the multi-start minimisation, in tie-breaking order. "winding" is
# tried only when the others find no curve (see MinAccelerationCurve._minimise).
STARTS = ("geodesic", "geodesic_long", "natural", "rotation_spline", "winding")
# The winding start's pieces turn at most this much (radians) in its first solve.
_WINDING_PIECE_ANGLE = np.pi / 4
# A winding start that needs more pieces than this is refused at once: its curve spins
# that many eighths of a turn between the keys. Key times 1e-6 of their neighbours apart
# asked for 2e5-4e5 pieces, and the solver ran for minutes, then out of memory.
_WINDING_MAX_PIECES = 2048

# Costs closer than this (relative, with an absolute floor) are a tie, which the earlier
# start wins: the short-way geodesic's and the long way's constant-rate turns between two
# keys both cost 0, and a strict "<" let rounding pick the long way for some placements
# of the same keys (left-invariance broke).
_TIE = 1e-9
# A segment turning more than this (radians) also gets the long-way geodesic start.
_NEAR_PI = 5 * np.pi / 6

# Keys must be rigid to this precision (as the Interpolator's check).
_RIGID_TOL = 1e-6

# Quintic Hermite basis on s in [0, 1]: row k holds the power coefficients
# (s^0 .. s^5) of the basis function multiplying q_k, with
# q = [p0, h v0, h^2 a0, p1, h v1, h^2 a1].
_HERMITE = np.array([
    [1.0, 0.0, 0.0, -10.0, 15.0, -6.0],
    [0.0, 1.0, 0.0, -6.0, 8.0, -3.0],
    [0.0, 0.0, 0.5, -1.5, 1.5, -0.5],
    [0.0, 0.0, 0.0, 10.0, -15.0, 6.0],
    [0.0, 0.0, 0.0, -4.0, 7.0, -3.0],
    [0.0, 0.0, 0.0, 0.5, -1.0, 0.5],
])

# Taylor series in s = theta^2 (ascending powers) of the Jacobian coefficients,
# used below _TAYLOR_S where the closed forms cancel: b = (1 - cos t)/t^2,
# c = (t - sin t)/t^3, their s-derivatives, and the inverse-Jacobian
# coefficient d = (1 - (t/2) cot(t/2))/t^2.
_TAYLOR_S = 0.09
_B_SERIES = [1 / 2, -1 / 24, 1 / 720, -1 / 40320, 1 / 3628800, -1 / 479001600, 1 / 87178291200]
_C_SERIES = [1 / 6, -1 / 120, 1 / 5040, -1 / 362880, 1 / 39916800, -1 / 6227020800,
             1 / 1307674368000]
_DB_SERIES = [k * c for k, c in enumerate(_B_SERIES)][1:]
_DC_SERIES = [k * c for k, c in enumerate(_C_SERIES)][1:]
_D_SERIES = [1 / 12, 1 / 720, 1 / 30240, 1 / 1209600, 1 / 47900160]
# The second s-derivatives of b and c, for the jerk. Their closed forms cancel
# worse (c'' loses ~1e4 eps / theta^6: 1e-12 at theta = 1), so their series run
# to s = 1, with terms to s^13 (the first one dropped is < 1e-25 of the sum).
_TAYLOR_S2 = 1.0
_DDB_SERIES = [k * (k - 1) * (-1) ** k / math.factorial(2 * k + 2) for k in range(2, 16)]
_DDC_SERIES = [k * (k - 1) * (-1) ** k / math.factorial(2 * k + 3) for k in range(2, 16)]
# b, c, db/ds, dc/ds zero-padded to one length, for the compiled rates (glinterp/kernels.py):
# tuples, whose length the compiler knows, so that it unrolls the loops over them.
_SERIES = tuple(tuple(series + [0.0] * (len(_B_SERIES) - len(series)))
                for series in (_B_SERIES, _C_SERIES, _DB_SERIES, _DC_SERIES))


class MinAccelerationCurve:
    """The C2 curve through rigid keys that minimises cost (14) (natural ends).

    Parameters
    ----------
    times : array_like, shape (K,)
        Strictly increasing key times.
    keys : array_like, shape (K, 4, 4)
        Rigid transforms, K >= 2.
    period : float, optional
        A closed loop: the curve returns to ``keys[0]`` at ``t = period``
        (after ``times[-1]``), C2 there like at every key: the periodic
        Riemannian cubic (no end conditions), translation scipy's periodic
        ``CubicSpline`` on the keys and ``keys[0]`` again at ``period``. The
        domain is ``[times[0], period]``; other ``t`` wrap modulo
        ``period - times[0]``. ``None`` (default): open, natural ends.
    starts : sequence of str, optional
        Which starting curves to minimise from (a subset of :data:`STARTS`, in
        any order); the lowest minimum is kept. All of them by default, with
        ``"winding"`` tried only if the others find no curve (see
        :meth:`_minimise`); named alone, it runs.
    subdivisions : int
        Pieces per segment (4 by default; more is closer to the continuous
        optimum and slower to build).

    Attributes
    ----------
    domain : tuple of float
        ``(times[0], times[-1])``, or ``(times[0], period)`` for a loop.
    period : float or None
        The time at which a loop closes, None for an open curve.
    breaks : ndarray, shape (P + 1,)
        The piece bounds (the key times and the sub-nodes).
    rotation_cost : float
        ``integral |d omega/dt|^2 dt`` of the represented curve (the minimised value).
    start : str
        The start whose minimum was kept.

    Raises
    ------
    TypeError
        ``period`` not a real number.
    GlinterpError
        ``keys`` not (K, 4, 4), fewer than 2, non-finite or not rigid;
        ``times`` not (K,), non-finite or not strictly increasing; ``period``
        not after ``times[-1]`` or not finite; or the
        minimisation did not converge (the message names the keys involved).

    Notes
    -----
    Keys are passed exactly: ``R(t_k) = R_k`` is stored, not computed.
    With two keys the result is the geodesic at a constant rate. Evaluation at
    a key time uses the piece that starts there (the last piece at the end);
    the curve is C2, so the value and both derivatives agree from either side.

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp import rotation
    >>> from glinterp.min_acceleration import MinAccelerationCurve
    >>> keys = np.stack([rotation(a, 1, 0, 0) for a in (0, 120, 240, 360)])
    >>> curve = MinAccelerationCurve(np.linspace(0, 1, 4), keys)
    >>> bool(curve.rotation_cost < 1e-12)
    True
    >>> np.allclose(curve(0.5), rotation(180, 1, 0, 0))
    True
    """

    SUBDIVISIONS = 4
    _GAUSS_POINTS = 6
    _CHUNK = 4096
    _MAX_ITERATIONS = 200
    _MAX_PIECE_ANGLE = 0.6 * np.pi
    _MAX_SUBDIVISIONS = 32
    # The winding start begins far from its minimum, which spins through a segment.
    _WINDING_ITERATIONS = 1000

    def __init__(self, times, keys, *, period=None, starts=None, subdivisions=None):
        keys = _checked_keys(keys)
        times = _checked_times(times, len(keys))
        m = self.SUBDIVISIONS if subdivisions is None else _checked_subdivisions(subdivisions)
        starts = _checked_starts(starts)
        self.period = None if period is None else _checked_period(period, times)
        self._key_times = times.copy()
        if self.period is not None:
            # The loop: key 0 again at t = period, its node identified with node 0.
            times = np.append(times, self.period)
            keys = np.concatenate([keys, keys[:1]])
        self.domain = (float(times[0]), float(times[-1]))
        # Solve in the time unit of the mean key spacing: with the key spacing
        # far from 1 the node rates (omega ~ 1/h, alpha ~ 1/h^2) are badly
        # scaled for the finite-difference Jacobian and the iteration crawls
        # (1000 keys on [0, 1] took minutes). The minimiser does not depend
        # on the unit: R is the same, omega scales by 1/c, alpha by 1/c^2 and
        # the cost by 1/c^3.
        unit = (times[-1] - times[0]) / (len(times) - 1)
        scaled = (times - times[0]) / unit
        nodes, cost, start, counts = self._minimise(scaled, keys[:, :3, :3], starts, m,
                                                    self.period is not None)
        nodes = (nodes[0], nodes[1] / unit, nodes[2] / unit ** 2)
        cost = cost / unit ** 3
        self.breaks, self._key_index = _node_times(times, counts)
        self.rotation_cost = cost
        self.start = start
        self._nodes = nodes
        from scipy.interpolate import CubicSpline      # on first use: import glinterp stays light
        self._translation = CubicSpline(times, keys[:, :3, 3], axis=0,
                                        bc_type="natural" if self.period is None else "periodic")
        self._table = self._evaluation_table(nodes)
        # The same table for the compiled kernel (glinterp/kernels.py): (P, 36, 1).
        self._kernel = (KERNEL_ROTATION_VECTOR, np.ascontiguousarray(self.breaks, dtype=np.float64),
                        np.ascontiguousarray(self._table.T[:, :, None]), np.zeros(1))

    # ------------------------------------------------------------------
    # Build

    def _minimise(self, times, rotations, starts, m, periodic):
        """Minimise from every start to 1e-6, then polish the lowest (the first of costs within
        a relative 1e-9: a tie).

        A piece must turn less than pi for its exponential coordinates to be
        continuous in the node data; when a start's minimum has a piece
        turning more than ``_MAX_PIECE_ANGLE`` (or the iteration fails, which
        is how a piece crossing pi shows), that start is solved again with
        twice the pieces in those segments (all segments after a failure), up
        to ``_MAX_SUBDIVISIONS`` per segment.

        The ``"winding"`` start runs only if no other start found a curve. Keys
        at very uneven times (a segment 30x or more shorter than the next, turning
        far) have a minimum that spins many turns through the longer segment,
        as a natural cubic spline overshoots; starts that turn less than pi
        per segment do not reach it. This start does: the natural cubic spline
        of the summed rotation increments between the keys (for a closed loop,
        :func:`_winding_spline`'s periodic form), with pieces that
        turn ``_WINDING_PIECE_ANGLE`` at most (and up to twice as many again).
        Solved again with more pieces, it starts from its last minimum, whose
        pieces are halved (:func:`_halved_pieces`), not from the spline again:
        that far from the minimum the finer problem may not converge.
        """
        problems = {}
        best = None
        failures = []
        for name in starts:
            if name == "winding":
                if best is not None:
                    continue
                counts = np.maximum(m, _winding_counts(times, rotations, periodic))
                _check_winding(counts, times)
            else:
                counts = np.full(len(times) - 1, m)
            most = max(self._MAX_SUBDIVISIONS, 2 * int(counts.max()))
            warm = None
            while True:
                key = counts.tobytes()
                if key not in problems:
                    node_times, key_index = _node_times(times, counts)
                    problems[key] = (_Problem(node_times, key_index, self._GAUSS_POINTS,
                                              periodic=periodic), node_times)
                problem, node_times = problems[key]
                if warm is None:
                    initial = _start_rotations(name, times, rotations, node_times, problem.key_index,
                                               periodic)
                else:
                    initial = warm
                if initial is None:
                    break
                failure = None
                try:
                    iterations = self._WINDING_ITERATIONS if name == "winding" else self._MAX_ITERATIONS
                    nodes, cost = problem.solve(problem.initial_nodes(initial), iterations)
                    wide = _wide_segments(nodes[0], problem.key_index, self._MAX_PIECE_ANGLE)
                    if not wide.any():
                        if best is None or cost < best[1] - _TIE * (1.0 + best[1]):
                            best = (nodes, cost, name, counts)
                        break
                except GlinterpError as error:
                    failure = error
                    wide = np.ones(len(counts), bool)
                if np.any(counts[wide] * 2 > most):
                    if failure is not None:
                        failures.append(failure)
                    break
                if name == "winding" and failure is None:
                    warm = _halved_pieces(problem, nodes, wide)
                counts = counts.copy()
                counts[wide] *= 2
        if best is None and failures:
            raise failures[0]
        if best is None:
            raise GlinterpError("keys: the minimum-acceleration solver found no curve whose pieces "
                                "turn less than pi; none is returned")
        nodes, cost, name, counts = best
        nodes, cost = problems[counts.tobytes()][0].solve(nodes, self._MAX_ITERATIONS, polish=True)
        return nodes, cost, name, counts

    def _evaluation_table(self, nodes):
        """Per piece: R_i (9), r's power coefficients of dt^1..dt^5 (3 x 5), p's (3 x 4)."""
        R, omega, alpha = nodes
        problem = _Problem(self.breaks, self._key_index, self._GAUSS_POINTS)
        q = problem.hermite_data(R[:-1], omega[:-1], alpha[:-1], R[1:], omega[1:], alpha[1:])
        h = problem.h
        powers = np.einsum("kp,skc->scp", _HERMITE, q)          # (P, 3, 6) in s
        powers = powers / h[:, None, None] ** np.arange(6)       # in dt = t - t_i
        spline = self._translation
        starts = self.breaks[:-1]
        p = np.stack([spline(starts, nu) / f for nu, f in enumerate((1.0, 1.0, 2.0, 6.0))], axis=-1)
        pieces = len(h)
        table = np.concatenate([R.reshape(-1, 9)[:-1], powers[:, :, 1:].reshape(pieces, 15),
                                p.reshape(pieces, 12)], axis=1)
        return np.ascontiguousarray(table.T)                     # (36, P)

    # ------------------------------------------------------------------
    # Evaluation

    def __call__(self, t):
        """Poses at ``t``, shape ``t.shape + (4, 4)``."""
        t = np.asarray(t, dtype=np.float64)
        out = np.empty(t.shape + (4, 4))
        self.write(t.reshape(-1), out.reshape(-1, 4, 4))
        return out

    def write(self, t, out, *, gl=False, inverse=False, zeroed=False):
        """Write the poses at ``t`` into ``out``.

        Parameters
        ----------
        t : ndarray, shape (n,)
            Parameters, sorted or not.
        out : ndarray, shape (n, 4, 4) or (n, 16), float64 or float32
            Math convention, or OpenGL column-major rows (``M.T.ravel()``)
            when ``gl``.
        gl : bool
        inverse : bool
            Write ``[[R^T, -R^T p], [0, 1]]``.
        zeroed : bool
            ``out`` already holds zeros: the three zero entries are not written.
        """
        t = np.asarray(t, dtype=np.float64).reshape(-1)
        flat = out.reshape(t.size, 16)
        wrapped = t if self.period is None else \
            self.domain[0] + np.mod(t - self.domain[0], self.period - self.domain[0])     # as _lookup
        if write_compiled(self._kernel, wrapped, flat, gl=gl, inverse=inverse):
            return
        rot_cols, trans_cols, constants = _placement(gl, inverse)
        for start in range(0, t.size, self._CHUNK):
            chunk = t[start:start + self._CHUNK]
            Q, p = self._poses_soa(chunk)
            if inverse:
                p = -np.einsum("ijm,im->jm", Q.reshape(3, 3, -1), p)
            check_translations(p, chunk, flat.dtype)
            dest = flat[start:start + chunk.size]
            for row, column in rot_cols:
                dest[:, column] = Q[row]
            for row, column in trans_cols:
                dest[:, column] = p[row]
            for column, value in constants:
                if value or not zeroed:
                    dest[:, column] = value

    def _lookup(self, t):
        if self.period is not None:
            start = self.domain[0]
            t = start + np.mod(t - start, self.period - start)
        j = np.searchsorted(self.breaks, t, side="right") - 1
        np.clip(j, 0, len(self.breaks) - 2, out=j)
        return np.take(self._table, j, axis=1), t - self.breaks[j]

    def _poses_soa(self, t):
        """Rotation rows (9, m) and translation rows (3, m) at ``t`` (m,)."""
        T, dt = self._lookup(t)
        r = _horner(T[9:24].reshape(3, 5, -1), dt) * dt
        p = _horner(T[24:36].reshape(3, 4, -1), dt)
        E = _exp_soa(r)
        R = T[:9].reshape(3, 3, -1)
        Q = np.empty((9, t.size))
        for a in range(3):
            for b in range(3):
                Q[3 * a + b] = R[a, 0] * E[0, b] + R[a, 1] * E[1, b] + R[a, 2] * E[2, b]
        return Q, p

    def derivatives(self, t, order):
        """``[M, dM/dt, d2M/dt2, d3M/dt3][:order + 1]`` at ``t``, each (n, 4, 4), analytic.

        Parameters
        ----------
        t : array_like, shape (n,)
        order : {0, 1, 2, 3}

        Returns
        -------
        list of ndarray, shape (n, 4, 4)
            ``dM/dt = [[R hat(omega), dp/dt], [0, 0]]``, ``d2M/dt2 =
            [[R (W^2 + A), d2p/dt2], [0, 0]]`` and ``d3M/dt3 = [[R (W^3 + 2 W A
            + A W + hat(d2 omega/dt2)), d3p/dt3], [0, 0]]`` with ``W =
            hat(omega)``, ``A = hat(domega/dt)``, ``omega = J_r(r) r'``,
            ``domega/dt = J_r(r) r'' + (dJ_r/dt) r'`` (:func:`_body_rates`) and
            ``d2 omega/dt2`` of :func:`_body_jerk`. The third derivative jumps
            at the nodes: the curve is C2.

        Examples
        --------
        The paper's keys turn at a constant rate, so ``d3R/dt3 = R hat(omega)^3``:

        >>> import numpy as np
        >>> from glinterp import PAPER_MATRICES
        >>> curve = MinAccelerationCurve(np.linspace(0.0, 1.0, 4), PAPER_MATRICES)
        >>> M, dM, ddM, dddM = curve.derivatives([0.5], 3)
        >>> W = M[0, :3, :3].T @ dM[0, :3, :3]
        >>> bool(np.allclose(dddM[0, :3, :3], M[0, :3, :3] @ W @ W @ W, atol=1e-9))
        True
        """
        if order not in (0, 1, 2, 3) or isinstance(order, bool):
            raise GlinterpError(f"order must be 0, 1, 2 or 3, got {order!r}")
        t = np.asarray(t, dtype=np.float64).reshape(-1)
        T, dt = self._lookup(t)
        c = T[9:24].reshape(3, 5, -1)
        r = _horner(c, dt) * dt
        E = _exp_soa(r)
        R = np.einsum("ijm,jkm->mik", T[:9].reshape(3, 3, -1), E)
        pc = T[24:36].reshape(3, 4, -1)
        M = np.zeros((t.size, 4, 4))
        M[:, :3, :3] = R
        M[:, :3, 3] = _horner(pc, dt).T
        M[:, 3, 3] = 1.0
        result = [M]
        if order == 0:
            return result
        powers = np.arange(1, 6)[None, :, None]
        dc = c * powers                                           # coefficients of r'
        dr = _horner(dc, dt)
        ddr = _horner(dc[:, 1:] * np.arange(1, 5)[None, :, None], dt)
        omega, alpha = _body_rates(r.T, dr.T, ddr.T)
        W = _hat(omega)
        dM = np.zeros_like(M)
        dM[:, :3, :3] = R @ W
        dM[:, :3, 3] = _horner(pc[:, 1:] * np.arange(1, 4)[None, :, None], dt).T
        result.append(dM)
        if order >= 2:
            A = _hat(alpha)
            ddM = np.zeros_like(M)
            ddM[:, :3, :3] = R @ (W @ W + A)
            ddM[:, :3, 3] = _horner(pc[:, 2:] * np.array([2.0, 6.0])[None, :, None], dt).T
            result.append(ddM)
        if order == 3:
            dddr = _horner(dc[:, 2:] * np.array([2.0, 6.0, 12.0])[None, :, None], dt)
            J = _hat(_body_jerk(r.T, dr.T, ddr.T, dddr.T))
            dddM = np.zeros_like(M)
            dddM[:, :3, :3] = R @ (W @ W @ W + 2 * W @ A + A @ W + J)
            dddM[:, :3, 3] = 6.0 * pc[:, 3].T
            result.append(dddM)
        return result

    def rates(self, t, order, *, frame="world", inverse=False, out=None):
        """Angular and linear velocity (and acceleration) at ``t``, analytic.

        Parameters
        ----------
        t : array_like, shape (n,)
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
            if given): under
            the ``"numba"`` backend the compiled kernel
            (glinterp/rate_kernels.py: body ``omega = J_r(r) r'``, ``d omega/dt
            = J_r(r) r'' + (dJ_r/dt) r'`` per sample), otherwise
            :func:`glinterp.curve_derivatives.jet_rates` of :meth:`derivatives`.

        Raises
        ------
        TypeError
            ``order`` not an int, ``frame`` not a str, ``inverse`` not a bool.
        GlinterpError
            ``order`` not 1 or 2, ``frame`` not "world" or "body".

        Examples
        --------
        The paper's keys turn about x at a constant rate, one turn per unit of time:

        >>> import numpy as np
        >>> from glinterp import PAPER_MATRICES
        >>> curve = MinAccelerationCurve(np.linspace(0.0, 1.0, 4), PAPER_MATRICES)
        >>> omega = curve.rates(np.array([0.5]), 1)[0][0, :3]
        >>> (omega / (2 * np.pi)).round(6).tolist()
        [1.0, 0.0, 0.0]
        """
        check_rate_arguments(order, frame, inverse)
        t = np.asarray(t, dtype=np.float64).reshape(-1)
        if backend() != "numba":
            return jet_rates(self.derivatives, t, order, frame, bool(inverse), out=out)
        from . import rate_kernels
        if self.period is not None:          # as _lookup
            t = self.domain[0] + np.mod(t - self.domain[0], self.period - self.domain[0])
        out = rate_arrays(t.size, order, out)
        rate_kernels.rotation_vector_rates(np.ascontiguousarray(t), self._kernel[1], self._kernel[2],
                                           _SERIES, _TAYLOR_S, order, frame == "world", bool(inverse),
                                           out[0], out[-1])
        return out


# --------------------------------------------------------------------------
# The minimisation problem.

class _Problem:
    """Exact rotation cost of the node representation and its Levenberg-Marquardt solve.

    Variables per node (in node order): the rotation increment ``delta``
    (``R <- R exp(hat(delta))``) unless the node is a key, ``omega``, and
    ``alpha`` unless the node is an end. The residuals of a piece are
    ``sqrt(h w_g) domega/dt(s_g)`` at its Gauss-Legendre points; they depend on
    the data of its two nodes only, so the Jacobian is computed per piece by
    central differences in all 18 local variables at once, and the normal
    matrix is banded.
    """

    _STEP = 1e-6

    def __init__(self, node_times, key_index, gauss_points, *, periodic=False):
        self.h = np.diff(node_times)
        self.key_index = key_index
        N = len(node_times)
        s, w = np.polynomial.legendre.leggauss(gauss_points)
        s = 0.5 * (s + 1.0)
        w = 0.5 * w
        powers = s[:, None] ** np.arange(6)
        d_powers = np.zeros_like(powers)
        d_powers[:, 1:] = powers[:, :-1] * np.arange(1, 6)
        dd_powers = np.zeros_like(powers)
        dd_powers[:, 2:] = powers[:, :-2] * (np.arange(2, 6) * np.arange(1, 5))
        self._basis = [powers @ _HERMITE.T, d_powers @ _HERMITE.T, dd_powers @ _HERMITE.T]
        self._weights = np.sqrt(self.h[:, None] * w[None, :])    # (P, G)
        is_key = np.zeros(N, bool)
        is_key[key_index] = True
        free = np.ones((N, 9), bool)
        free[is_key, 0:3] = False
        if periodic:
            free[-1] = False            # the closing node is node 0
        else:
            free[[0, -1], 6:9] = False  # natural ends: zero acceleration
        index = np.full((N, 9), -1)
        index[free] = np.arange(free.sum())
        if periodic:
            index[-1] = index[0]
        self.periodic = periodic
        self._index = index
        self._columns = np.concatenate([index[:-1], index[1:]], axis=1)   # (P, 18)
        self.variables = int(free.sum())
        self._bandwidth = int(max(1, np.max(self._columns.max(axis=1)
                                            - np.where(self._columns < 0, np.inf,
                                                       self._columns).min(axis=1))))
        local = np.zeros((25, 12))
        for i in range(12):
            local[1 + 2 * i, i] = self._STEP
            local[2 + 2 * i, i] = -self._STEP
        self._perturbations = local

    def hermite_data(self, R0, w0, a0, R1, w1, a1):
        """q = [0, h v0, h^2 a0, rho, h v1, h^2 a1] per piece, shape (..., 6, 3)."""
        h = np.broadcast_to(self.h, R0.shape[:-2])[..., None]
        rho = so3_log(np.swapaxes(R0, -1, -2) @ R1)
        v1 = _jr_inverse(rho, w1)
        a1_exp = _jr_inverse(rho, a1 - _djr_times(rho, v1))
        return np.stack([np.zeros_like(rho), h * w0, h * h * a0, rho, h * v1, h * h * a1_exp], axis=-2)

    def _points(self, q):
        """r, r', r'' at the Gauss points from Hermite data q (P, 6, 3): each (P, G, 3)."""
        h = self.h[:, None, None]
        r, d, dd = (np.matmul(B, q) for B in self._basis)
        return r, d / h, dd / (h * h)

    def residuals(self, R0, w0, a0, R1, w1, a1):
        """``sqrt(h w_g) domega/dt`` at the Gauss points, shape (P, G, 3)."""
        q = self.hermite_data(R0, w0, a0, R1, w1, a1)
        _, alpha = _body_rates(*self._points(q))
        return alpha * self._weights[..., None]

    def cost(self, nodes):
        R, w, a = nodes
        res = self.residuals(R[:-1], w[:-1], a[:-1], R[1:], w[1:], a[1:])
        return float(np.sum(res * res))

    def _local_jacobian(self, nodes):
        """Residuals (P, 3G) and their Jacobian (P, 3G, 18) in the piece's 18 node variables.

        Chain rule: residual = sqrt(h w) alpha(r, r', r''), with (r, r', r'')
        linear in the Hermite data q; d alpha / d r'' = J_r(r) and d alpha / d r'
        in closed form (alpha is quadratic in r'), d alpha / d r by central
        differences; dq / d(node data) by central differences of
        :meth:`hermite_data` (cheap: per piece, not per Gauss point).
        """
        R, w, a = nodes
        x = self._perturbations[:, None, :]                       # (25, 1, 12)
        dR0, dR1, dw1, da1 = (x[..., 3 * i:3 * i + 3] for i in range(4))
        q_all = self.hermite_data(R[:-1] @ so3_exp(dR0), w[:-1], a[:-1],
                                  R[1:] @ so3_exp(dR1), w[1:] + dw1, a[1:] + da1)
        q = q_all[0]                                              # (P, 6, 3)
        P = len(self.h)
        dq = np.zeros((P, 6, 3, 18))
        # q1 = h omega_0 and q2 = h^2 alpha_0 are linear; the rest by differences.
        dq[:, 1, :, 3:6] = self.h[:, None, None] * np.eye(3)
        dq[:, 2, :, 6:9] = (self.h ** 2)[:, None, None] * np.eye(3)
        numeric = np.transpose((q_all[1::2] - q_all[2::2]) / (2 * self._STEP), (1, 2, 3, 0))
        dq[..., 0:3] = numeric[..., 0:3]
        dq[..., 9:18] = numeric[..., 3:12]
        dq = dq.reshape(P, 6, 54)
        r, dr, ddr = self._points(q)
        _, alpha = _body_rates(r, dr, ddr)
        A_r, A_dr, A_ddr = _body_acceleration_jacobians(r, dr, ddr, self._STEP)
        h = self.h[:, None, None, None]
        G = r.shape[1]
        chains = [np.matmul(B, dq).reshape(len(self.h), G, 3, 18) for B in self._basis]
        J = A_r @ chains[0] + (A_dr @ chains[1]) / h + (A_ddr @ chains[2]) / (h * h)
        weights = self._weights[..., None]
        J *= weights[..., None]
        return (alpha * weights).reshape(P, -1), J.reshape(P, 3 * G, 18)

    def _normal_equations(self, nodes):
        """Cost, gradient J^T r and the sparse normal matrix J^T J (CSC)."""
        r, J = self._local_jacobian(nodes)
        cols = self._columns
        valid = cols >= 0
        J = np.where(valid[:, None, :], J, 0.0)
        H_local = np.matmul(np.swapaxes(J, 1, 2), J)
        g_local = np.matmul(np.swapaxes(J, 1, 2), r[..., None])[..., 0]
        n = self.variables
        g = np.bincount(cols[valid], weights=g_local[valid], minlength=n)
        i = np.broadcast_to(cols[:, :, None], H_local.shape)
        j = np.broadcast_to(cols[:, None, :], H_local.shape)
        keep = (i >= 0) & (j >= 0)
        from scipy.sparse import coo_matrix, diags      # on first use, as CubicSpline
        H = coo_matrix((H_local[keep], (i[keep], j[keep])), shape=(n, n)).tocsc()
        H.sum_duplicates()
        return float(np.sum(r * r)), g, H

    def _apply(self, nodes, step):
        R, w, a = nodes
        delta = np.zeros(self._index.shape)
        free = self._index >= 0
        delta[free] = step[self._index[free]]
        return (R @ so3_exp(delta[:, 0:3]), w + delta[:, 3:6], a + delta[:, 6:9])

    def initial_nodes(self, rotations):
        """Node data (R, omega, alpha) from node rotations, rates by finite differences."""
        rho = so3_log(np.swapaxes(rotations[:-1], -1, -2) @ rotations[1:])
        self._scale = float(np.sum(np.sum(rho * rho, axis=-1) / self.h ** 3)) + 1e-300
        return (rotations, *_initial_rates(rotations, self.h, self.periodic))

    def solve(self, nodes, max_iterations, *, polish=False):
        """Minimise from node data ``nodes``; return (nodes, cost).

        Stops when a step lowers the cost by at most 1e-6 of it (``polish``:
        when every rotation increment is below 1e-11 rad, or below 1e-8 and
        no longer shrinking), when the cost is
        below 1e-24 of the scale ``sum |rho|^2 / h^3`` of the node increments
        (a constant-rate turn), or when no damped step lowers it (the minimum
        to rounding). Raises when ``max_iterations`` are used up.
        """
        cost, g, H = self._normal_equations(nodes)
        damping = 1e-3
        rotation_columns = self._index[:, 0:3][self._index[:, 0:3] >= 0]
        previous_turn = np.inf
        for _ in range(max_iterations):
            diagonal = H.diagonal()
            shift = damping * diagonal + 1e-15 * max(diagonal.max(), 1e-300)
            # SuperLU in the natural order: the matrix is banded (each piece
            # couples two nodes), so there is no fill beyond the band, O(K).
            # (LAPACK's banded Cholesky calls threaded level-2 BLAS once per
            # column, which is 10-100x slower on a loaded machine.)
            from scipy.sparse import diags      # on first use, as CubicSpline
            from scipy.sparse.linalg import splu
            step = splu(H + diags(shift), permc_spec="NATURAL").solve(-g)
            trial = self._apply(nodes, step)
            trial_cost = self.cost(trial)
            # Near the minimum the cost is flat to rounding (a node error e
            # changes it by ~e^2), so the polish accepts a step that raises it
            # by rounding only: the Gauss-Newton steps, not the cost, then
            # locate the minimum to ~1e-11.
            slack = 1e-13 * cost if polish else 0.0
            if np.isfinite(trial_cost) and trial_cost <= cost + slack:
                decrease = cost - trial_cost
                nodes = trial
                turn = np.max(np.abs(step[rotation_columns]), initial=0.0)
                if polish:
                    # Done when the steps are tiny, or stop shrinking at the
                    # noise floor of the finite-difference Jacobian.
                    done = turn <= 1e-11 or (turn <= 1e-8 and turn >= 0.5 * previous_turn)
                    previous_turn = turn
                else:
                    done = decrease <= 1e-6 * cost
                cost, g, H = self._normal_equations(nodes)
                damping = max(damping / 5, 1e-12)
                if done or cost <= 1e-24 * self._scale:
                    return nodes, cost
            else:
                damping *= 4
                if damping > 1e12:
                    return nodes, cost
        if polish:           # already converged to 1e-6 of the cost; polishing is a bonus
            return nodes, cost
        self._fail(g)

    def _fail(self, gradient):
        """Raise naming the keys of the segment with the largest gradient."""
        per_node = np.zeros(self._index.shape)
        free = self._index >= 0
        per_node[free] = np.abs(gradient[self._index[free]])
        node = int(np.argmax(per_node.max(axis=1)[:-1]))
        segment = int(np.searchsorted(self.key_index, node, side="right")) - 1
        raise GlinterpError(
            f"keys: the minimum-acceleration solver did not converge near keys {segment} "
            f"and {segment + 1} (of {len(self.key_index)}); the curve would not be "
            f"optimal, so none is returned")


def _initial_rates(R, h, periodic=False):
    """omega, alpha at the nodes from the finite differences of node rotations R (N, 3, 3).

    ``periodic``: node N - 1 is node 0 (the loop), which gets the differences across the seam.
    """
    v = so3_log(np.swapaxes(R[:-1], -1, -2) @ R[1:]) / h[:, None]   # (P, 3)
    N = len(R)
    omega = np.empty((N, 3))
    alpha = np.zeros((N, 3))
    omega[0], omega[-1] = v[0], v[-1]
    hl, hr = h[:-1, None], h[1:, None]
    omega[1:-1] = (hr * v[:-1] + hl * v[1:]) / (hl + hr)
    alpha[1:-1] = (v[1:] - v[:-1]) / (0.5 * (hl + hr))
    if periodic:
        hl, hr, vl, vr = h[-1], h[0], v[-1], v[0]
        omega[0] = omega[-1] = (hr * vl + hl * vr) / (hl + hr)
        alpha[0] = alpha[-1] = (vr - vl) / (0.5 * (hl + hr))
    return omega, alpha


def _wide_segments(R, key_index, limit):
    """Which segments have a piece turning more than ``limit`` (node rotations R)."""
    angle = np.linalg.norm(so3_log(np.swapaxes(R[:-1], -1, -2) @ R[1:]), axis=-1)
    return np.maximum.reduceat(angle, key_index[:-1]) > limit


def _node_times(times, counts):
    """Node times: segment k cut into ``counts[k]`` equal pieces; and the key nodes' indices."""
    segment = np.repeat(np.arange(len(counts)), counts)
    first = np.concatenate([[0], np.cumsum(counts)])
    u = (np.arange(len(segment)) - first[segment]) / counts[segment]
    inner = times[segment] + u * np.diff(times)[segment]
    return np.concatenate([inner, times[-1:]]), first


def _start_rotations(name, times, rotations, node_times, key_index, periodic):
    """Node rotations (N, 3, 3) of a starting curve, or None if it adds nothing."""
    K = len(rotations)
    segment = np.repeat(np.arange(K - 1), np.diff(key_index))
    u = (node_times[:-1] - times[segment]) / np.diff(times)[segment]
    if name in ("geodesic", "geodesic_long"):
        rho = so3_log(np.swapaxes(rotations[:-1], -1, -2) @ rotations[1:])
        if name == "geodesic_long":
            angle = np.linalg.norm(rho, axis=-1)
            long = angle > _NEAR_PI
            if not long.any():
                return None
            rho[long] *= (1 - 2 * np.pi / angle[long])[:, None]
        inner = rotations[segment] @ so3_exp(u[:, None] * rho[segment])
        nodes = np.concatenate([inner, rotations[-1:]])
    elif name == "natural":
        from scipy.interpolate import CubicSpline      # on first use
        spline = CubicSpline(times, rotations.reshape(K, 9), axis=0,
                             bc_type="periodic" if periodic else "natural")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ProjectionWarning)
            nodes = project_so3(spline(node_times).reshape(-1, 3, 3))
    elif name == "winding":
        spline, summed = _winding_spline(times, rotations, periodic)
        inner = rotations[segment] @ so3_exp(spline(node_times[:-1]) - summed[segment])
        nodes = np.concatenate([inner, rotations[-1:]])
    else:
        from scipy.spatial.transform import Rotation, RotationSpline      # on first use
        try:
            with np.errstate(all="ignore"):
                nodes = RotationSpline(times, Rotation.from_matrix(rotations))(node_times).as_matrix()
        except (ValueError, np.linalg.LinAlgError):
            # scipy's iteration for the rates diverges on some keys (turns near pi at
            # uneven times: NaN reaches its banded solve); the other starts remain.
            return None
    nodes[key_index] = rotations         # the keys themselves, exactly
    return np.ascontiguousarray(nodes)


def _halved_pieces(problem, nodes, segments):
    """Node rotations of the curve of node data ``nodes`` (on ``problem``'s nodes), with
    a node added at the middle of every piece of the chosen ``segments`` (bool, per
    segment): ``R_i exp(hat r(1/2))``, r the piece's quintic Hermite polynomial."""
    R, omega, alpha = nodes
    q = problem.hermite_data(R[:-1], omega[:-1], alpha[:-1], R[1:], omega[1:], alpha[1:])
    middle = R[:-1] @ so3_exp(np.einsum("skc,k->sc", q, _HERMITE @ 0.5 ** np.arange(6)))
    split = np.repeat(segments, np.diff(problem.key_index))
    out = []
    for piece in range(len(R) - 1):
        out.append(R[piece])
        if split[piece]:
            out.append(middle[piece])
    out.append(R[-1])
    return np.ascontiguousarray(out)


def _winding_spline(times, rotations, periodic):
    """A cubic spline S through the summed rotation increments between the keys, natural
    ends (S(t_k) = sum_{i<k} log(R_i^T R_{i+1})), and those sums (K, 3): ``R_k exp(S(t) - S(t_k))``
    runs from key k to key k + 1, turning as far as S moves.

    ``periodic``: the keys close a loop (the last is the first again, at the period).
    The sums do not return to 0, so S is their drift at the mean rate plus the
    periodic spline of the rest, whose S' and S'' match across the seam."""
    from scipy.interpolate import CubicSpline      # on first use
    rho = so3_log(np.swapaxes(rotations[:-1], -1, -2) @ rotations[1:])
    summed = np.concatenate([np.zeros((1, 3)), np.cumsum(rho, axis=0)])
    if not periodic:
        return CubicSpline(times, summed, bc_type="natural"), summed
    rate = summed[-1] / (times[-1] - times[0])
    rest = summed - (times - times[0])[:, None] * rate
    rest[-1] = rest[0]            # zero to rounding; scipy's periodic spline asks for equal ends
    loop = CubicSpline(times, rest, bc_type="periodic")
    return (lambda t: loop(t) + (np.asarray(t) - times[0])[..., None] * rate), summed


def _check_winding(counts, times):
    """Refuse a winding start of more than ``_WINDING_MAX_PIECES`` pieces, naming the
    uneven key times that make it spin."""
    pieces = counts.sum()
    if pieces > _WINDING_MAX_PIECES:
        gaps = np.diff(times)
        raise GlinterpError(
            f"times: too uneven for the minimum-acceleration curve, whose rotation would spin about "
            f"{pieces * _WINDING_PIECE_ANGLE / (2 * np.pi):.3g} turns between the keys (key gaps "
            f"from {gaps.min():.3g} to {gaps.max():.3g} of the mean gap): space the keys more evenly, "
            "or use method 'natural' or 'geodesic'")


def _winding_counts(times, rotations, periodic, samples=64):
    """Pieces per segment for the winding start: its arc length in the segment (by
    ``samples`` chords) over ``_WINDING_PIECE_ANGLE``, rounded up."""
    spline, _ = _winding_spline(times, rotations, periodic)
    u = np.linspace(0.0, 1.0, samples + 1)
    t = times[:-1, None] + u[None, :] * np.diff(times)[:, None]
    lengths = np.linalg.norm(np.diff(spline(t), axis=1), axis=-1).sum(axis=1)
    return np.ceil(lengths / _WINDING_PIECE_ANGLE).astype(int)


# --------------------------------------------------------------------------
# SO(3) kinematics in exponential coordinates, vectorized over leading axes.

def _cross(a, b):
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def _hat(w):
    out = np.zeros(w.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2], out[..., 1, 2] = -w[..., 2], w[..., 1], -w[..., 0]
    out[..., 1, 0], out[..., 2, 0], out[..., 2, 1] = w[..., 2], -w[..., 1], w[..., 0]
    return out


def _coefficient(s, series, closed, below=_TAYLOR_S):
    """``closed(theta)`` for s = theta^2 >= ``below``, the Taylor ``series`` in s below."""
    small = s < below
    theta = np.sqrt(np.where(small, 1.0, s))
    return np.where(small, np.polynomial.polynomial.polyval(s, series), closed(theta))


def _b(theta):
    return 2 * np.sin(theta / 2) ** 2 / theta ** 2


def _c(theta):
    return (theta - np.sin(theta)) / theta ** 3


def _db(theta):
    return (theta * np.sin(theta) - 4 * np.sin(theta / 2) ** 2) / (2 * theta ** 4)


def _dc(theta):
    return (2 * np.sin(theta / 2) ** 2 * theta - 3 * (theta - np.sin(theta))) / (2 * theta ** 5)


def _jacobian_coefficients(s):
    """``(b, c, db/ds, dc/ds)`` of the right Jacobian at ``s = |r|^2`` (:func:`_body_rates`)."""
    return (_coefficient(s, _B_SERIES, _b), _coefficient(s, _C_SERIES, _c),
            _coefficient(s, _DB_SERIES, _db), _coefficient(s, _DC_SERIES, _dc))


def _ddb(theta):
    return (theta ** 2 * np.cos(theta) - 5 * theta * np.sin(theta) + 16 * np.sin(theta / 2) ** 2) / (4 * theta ** 6)


def _ddc(theta):
    return (theta ** 2 * np.sin(theta) + 7 * theta * np.cos(theta) + 8 * theta - 15 * np.sin(theta)) / (4 * theta ** 7)


def _d(theta):
    return (1 - (theta / 2) / np.tan(theta / 2)) / theta ** 2


def _body_rates(r, dr, ddr):
    """Body velocity and acceleration of ``R0 exp(hat(r(t)))`` from r, r', r'' (..., 3).

    ``omega = J_r(r) r'`` and ``domega/dt = J_r(r) r'' + dJ_r r'`` with
    ``J_r(r) x = x - b r x x + c r x (r x x)`` (Sola et al. 2018, eq. 143),
    b = (1 - cos t)/t^2, c = (t - sin t)/t^3, so ``dJ_r r' = -b' s' r x r'
    + c' s' r x (r x r') + c r' x (r x r')`` (primes on b, c: d/ds, s = |r|^2).
    """
    s = np.sum(r * r, axis=-1)
    ds = 2 * np.sum(r * dr, axis=-1)
    b, c, db, dc = (x[..., None] for x in _jacobian_coefficients(s))
    db, dc = db * ds[..., None], dc * ds[..., None]
    r_dr = _cross(r, dr)
    r_r_dr = _cross(r, r_dr)
    omega = dr - b * r_dr + c * r_r_dr
    r_ddr = _cross(r, ddr)
    alpha = ddr - b * r_ddr + c * _cross(r, r_ddr) - db * r_dr + dc * r_r_dr + c * _cross(dr, r_dr)
    return omega, alpha


def _body_jerk(r, dr, ddr, dddr):
    """``d2 omega/dt2`` (body) of ``R0 exp(hat(r(t)))`` from r and its first three
    derivatives r1, r2, r3 (each (..., 3)).

    The time derivative of :func:`_body_rates`'s ``domega/dt``::

        J_r(r) r3 - 2 b. r x r2 - b r1 x r2 - b.. r x r1 + c.. r x (r x r1)
        + 2 c. [r1 x (r x r1) + r x (r x r2)]
        + c [r2 x (r x r1) + 2 r1 x (r x r2) + r x (r1 x r2)]

    with dots d/dt: ``b. = b' s.``, ``b.. = b'' s.^2 + b' s..``, ``s. = 2 r.r1``,
    ``s.. = 2 (r1.r1 + r.r2)`` (primes on b, c: d/ds, s = |r|^2).
    """
    s = np.sum(r * r, axis=-1)
    ds = 2 * np.sum(r * dr, axis=-1)
    dds = 2 * (np.sum(dr * dr, axis=-1) + np.sum(r * ddr, axis=-1))
    b, c, db, dc = _jacobian_coefficients(s)
    ddb = _coefficient(s, _DDB_SERIES, _ddb, _TAYLOR_S2)
    ddc = _coefficient(s, _DDC_SERIES, _ddc, _TAYLOR_S2)
    b1, c1 = (db * ds)[..., None], (dc * ds)[..., None]
    b2, c2 = (ddb * ds * ds + db * dds)[..., None], (ddc * ds * ds + dc * dds)[..., None]
    b, c = b[..., None], c[..., None]
    r_dr, r_ddr, r_dddr = _cross(r, dr), _cross(r, ddr), _cross(r, dddr)
    jr_dddr = dddr - b * r_dddr + c * _cross(r, r_dddr)
    return (jr_dddr - 2 * b1 * r_ddr - b * _cross(dr, ddr) - b2 * r_dr + c2 * _cross(r, r_dr)
            + 2 * c1 * (_cross(dr, r_dr) + _cross(r, r_ddr))
            + c * (_cross(ddr, r_dr) + 2 * _cross(dr, r_ddr) + _cross(r, _cross(dr, ddr))))


def _body_acceleration_jacobians(r, dr, ddr, step):
    """d alpha / d r, d r', d r'' (each (..., 3, 3)) of :func:`_body_rates`'s alpha.

    d alpha / d r'' = J_r(r); alpha is quadratic in r', so in the direction e
    its derivative is -2 b' [(r.e) r x r' + (r.r') r x e] + 2 c' [(r.e) r x (r x r')
    + (r.r') r x (r x e)] + c [e x (r x r') + r' x (r x e)]; d alpha / d r by
    central differences of step ``step``.
    """
    s = np.sum(r * r, axis=-1)
    b, c, db, dc = (x[..., None, None] for x in _jacobian_coefficients(s))
    Rh = _hat(r)
    Rh2 = Rh @ Rh
    A_ddr = np.eye(3) - b * Rh + c * Rh2
    r_dr = _cross(r, dr)
    r_r_dr = _cross(r, r_dr)
    rdr = np.sum(r * dr, axis=-1)[..., None, None]
    outer = r[..., None, :]
    A_dr = (-2 * db * (r_dr[..., :, None] * outer + rdr * Rh)
            + 2 * dc * (r_r_dr[..., :, None] * outer + rdr * Rh2)
            + c * (-_hat(r_dr) + _hat(dr) @ Rh))
    A_r = np.empty(r.shape + (3,))
    for i in range(3):
        e = np.zeros(3)
        e[i] = step
        plus = _body_rates(r + e, dr, ddr)[1]
        minus = _body_rates(r - e, dr, ddr)[1]
        A_r[..., i] = (plus - minus) / (2 * step)
    return A_r, A_dr, A_ddr


def _djr_times(r, v):
    """``(dJ_r/dt) v`` along ``r' = v``."""
    s = np.sum(r * r, axis=-1)
    ds = 2 * np.sum(r * v, axis=-1)[..., None]
    c = _coefficient(s, _C_SERIES, _c)[..., None]
    db = _coefficient(s, _DB_SERIES, _db)[..., None]
    dc = _coefficient(s, _DC_SERIES, _dc)[..., None]
    r_v = _cross(r, v)
    return -db * ds * r_v + dc * ds * _cross(r, r_v) + c * _cross(v, r_v)


def _jr_inverse(r, x):
    """``J_r(r)^{-1} x = x + r x x / 2 + d r x (r x x)`` (Sola et al. 2018, eq. 144)."""
    d = _coefficient(np.sum(r * r, axis=-1), _D_SERIES, _d)[..., None]
    r_x = _cross(r, x)
    return x + 0.5 * r_x + d * _cross(r, r_x)


def _exp_soa(r):
    """exp(hat(r)) for rows r (3, m), as (3, 3, m): (1 - B s) I + B r r^T + A hat(r).

    A = sin(t)/t and B = (1 - cos t)/t^2 = (sin(t/2)/(t/2))^2 / 2 have no
    cancellation, so no Taylor branch is needed (t = 0 is set exactly).
    """
    s = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    theta = np.sqrt(s)
    zero = theta == 0.0
    safe = np.where(zero, 1.0, theta)
    A = np.where(zero, 1.0, np.sin(safe) / safe)
    half = np.where(zero, 1.0, np.sin(0.5 * safe) / (0.5 * safe))
    B = 0.5 * half * half
    E = np.empty((3, 3, r.shape[1]))
    diagonal = 1.0 - B * s
    Br0, Br1 = B * r[0], B * r[1]
    Ar0, Ar1, Ar2 = A * r[0], A * r[1], A * r[2]
    E[0, 0] = diagonal + Br0 * r[0]
    E[1, 1] = diagonal + Br1 * r[1]
    E[2, 2] = diagonal + B * r[2] * r[2]
    xy, xz, yz = Br0 * r[1], Br0 * r[2], Br1 * r[2]
    E[0, 1], E[1, 0] = xy - Ar2, xy + Ar2
    E[0, 2], E[2, 0] = xz + Ar1, xz - Ar1
    E[1, 2], E[2, 1] = yz - Ar0, yz + Ar0
    return E


def _horner(c, x):
    """sum_p c[:, p] x^p for coefficients c (D, P, m) ascending, x (m,) -> (D, m)."""
    out = c[:, -1].copy()
    for p in range(c.shape[1] - 2, -1, -1):
        out *= x
        out += c[:, p]
    return out


def _placement(gl, inverse):
    """(rotation row, column), (translation row, column), (column, value) of an output row."""
    def column(a, b):
        return 4 * b + a if gl else 4 * a + b
    rotation = [(3 * j + i if inverse else 3 * i + j, column(i, j)) for i in range(3) for j in range(3)]
    translation = [(i, column(i, 3)) for i in range(3)]
    constants = [(column(3, j), 0.0) for j in range(3)] + [(column(3, 3), 1.0)]
    return rotation, translation, constants


# --------------------------------------------------------------------------
# Validation of what this class itself needs.

def _checked_keys(keys):
    keys = as_float_array(keys, "keys", (4, 4))
    if keys.ndim != 3:
        raise GlinterpError(f"keys must have shape (K, 4, 4), got shape {keys.shape}")
    if len(keys) < 2:
        raise GlinterpError(f"keys: the minimum-acceleration curve needs at least 2 keys, got {len(keys)}")
    R = keys[:, :3, :3]
    error = np.abs(np.swapaxes(R, -1, -2) @ R - np.eye(3)).max(axis=(-1, -2))
    det = np.linalg.det(R)
    bottom = np.abs(keys[:, 3] - [0.0, 0.0, 0.0, 1.0]).max(axis=-1)
    bad = np.flatnonzero((error > _RIGID_TOL) | (det <= 0) | (bottom > 0))
    if bad.size:
        k = int(bad[0])
        raise GlinterpError(f"keys[{k}] is not rigid: |R^T R - I| = {error[k]:.3g}, det R = "
                            f"{det[k]:.6g}, bottom row {keys[k, 3].tolist()} (need [0, 0, 0, 1])")
    return keys.copy()


def _checked_times(times, count):
    times = as_float_array(times, "times")
    if times.shape != (count,):
        raise GlinterpError(f"times must have shape ({count},), one per key, got shape {times.shape}")
    steps = np.diff(times)
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0])
        raise GlinterpError(f"times must be strictly increasing, got times[{k}] = {times[k]} "
                            f"then times[{k + 1}] = {times[k + 1]}")
    return times.copy()


def _checked_period(value, times):
    period = as_scalar(value, "period")
    if period <= times[-1]:
        raise GlinterpError(f"period must be after the last key time {times[-1]!r}, got {period!r}")
    return period


def _checked_subdivisions(value):
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"subdivisions must be an int, got {type(value).__name__}")
    if value < 1:
        raise GlinterpError(f"subdivisions must be at least 1, got {value}")
    return int(value)


def _checked_starts(starts):
    if starts is None:
        return STARTS
    if isinstance(starts, str):
        raise TypeError("starts must be a sequence of names, not a str")
    starts = tuple(starts)
    unknown = [s for s in starts if s not in STARTS]
    if unknown or not starts:
        raise GlinterpError(f"starts must be a non-empty subset of {STARTS}, got {starts!r}")
    return tuple(s for s in STARTS if s in starts)
