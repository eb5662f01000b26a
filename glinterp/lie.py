"""Lie-group maps of SO(3) and SE(3): ``hat``, ``vee``, ``exp``, ``log``, and the
group operations ``compose``, ``inverse``, ``between``.

Conventions follow the paper (section 5.3) and Sola, Deray & Atchuthan, "A micro
Lie theory for state estimation in robotics" (2018):

* a twist is ``xi = [omega, v]`` (rotation first, the paper's basis order
  L1..L6), its matrix ``hat(xi) = [[hat(omega), v], [0, 0]]``;
* ``between(a, b) = a^{-1} b``.

Every function is vectorized over leading axes. The closed forms are Rodrigues'
(corrected as in ``docs/errata.md``: the paper's section 6.2 formula is wrong),
with Taylor series below ``_SMALL`` radians and a separate branch near pi for the
logs, so they stay accurate to ~1e-12 at tiny angles and at pi.

Input checks. Every function takes a keyword-only ``check`` (default True):

* always: a value that is not an array of real numbers is a TypeError, a wrong
  shape a :class:`~glinterp.errors.GlinterpError`;
* with ``check=True``: every entry must be finite, and the group's membership is
  tested within :data:`RIGID_TOL` (rotations: ``max |R^T R - I| <= RIGID_TOL``
  and ``det R > 0``; rigid transforms: that, and a bottom row
  ``[0, 0, 0, 1]`` within ``RIGID_TOL``), skew-symmetry within :data:`SKEW_TOL`
  for :func:`vee`, and a result that overflows float64 is an error;
* ``check=False`` skips those value checks, for hot paths whose input is known
  to be valid (the library's own curves call ``inverse(T, check=False)`` and
  ``so3_log(R, check=False)``); garbage in is then garbage out.
"""

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._checks import as_flag, as_float_array, as_real_array
from .errors import GlinterpError

__all__ = [
    "hat", "vee", "so3_exp", "so3_log", "se3_exp", "se3_log",
    "compose", "inverse", "between", "RIGID_TOL", "SKEW_TOL",
]

#: A rotation block ``R`` counts as a rotation when ``max |R^T R - I|`` is at most
#: this (and ``det R > 0``); a 4x4 rigid transform also needs its bottom row within
#: this of ``[0, 0, 0, 1]``. Float32 round trips (errors ~1e-7) pass.
RIGID_TOL = 1e-6

#: :func:`vee` accepts ``Omega`` when ``max |A + A^T|`` (A its 3x3 block; and, for a
#: twist matrix, its bottom row) is at most this times its largest entry.
SKEW_TOL = 1e-6

# Below this angle the closed-form coefficients lose digits to cancellation
# ((theta - sin theta) / theta^3 loses ~log10(1/theta^2) digits); the Taylor
# series kept to theta^6 is exact to ~1e-22 here.
_SMALL = 1e-2

# Above this angle the log uses the symmetric part (R + R^T) / 2, because the
# skew part has norm sin(theta) -> 0 and carries no reliable axis near pi.
_NEAR_PI_COS = -0.5

# Rotation vectors with an entry beyond this use the unit-axis form of the
# exponential: hat(w)^2 and theta^3 would overflow near 1e103 and |w| near 1e154.
# Below it the Rodrigues coefficients on hat(w) are exact to rounding.
_HUGE = 1e50

Array = NDArray[np.float64]


def hat(w: ArrayLike, *, check: bool = True) -> Array:
    """Skew matrix of a rotation vector, or the 4x4 matrix of a twist.

    Parameters
    ----------
    w : array_like, shape (..., 3) or (..., 6)
        A rotation vector ``omega``, or a twist ``[omega, v]``.
    check : bool, optional
        Require finite entries (default True).

    Returns
    -------
    ndarray, shape (..., 3, 3) or (..., 4, 4)
        ``hat(omega) = [[0, -w3, w2], [w3, 0, -w1], [-w2, w1, 0]]`` so that
        ``hat(omega) @ x == cross(omega, x)``; for a twist,
        ``[[hat(omega), v], [0, 0]]`` (the paper's section 5.3).

    Raises
    ------
    TypeError
        If ``w`` is not an array of real numbers.
    GlinterpError
        If its last axis is not 3 or 6, or (``check``) an entry is not finite.

    Examples
    --------
    >>> hat([1.0, 2.0, 3.0])
    array([[ 0., -3.,  2.],
           [ 3.,  0., -1.],
           [-2.,  1.,  0.]])
    >>> hat([1, 2, 3, 4, 5, 6])[:, 3]
    array([4., 5., 6., 0.])
    """
    w = _array(w, "w", None, check)
    if w.ndim == 0 or w.shape[-1] not in (3, 6):
        raise _shape_error("w", w.shape, "(..., 3) or (..., 6)")
    if w.shape[-1] == 6:
        out = np.zeros(w.shape[:-1] + (4, 4))
        out[..., :3, :3] = _hat3(w[..., :3])
        out[..., :3, 3] = w[..., 3:]
        return out
    return _hat3(w)


def vee(Omega: ArrayLike, *, check: bool = True) -> Array:
    """Inverse of :func:`hat`.

    Parameters
    ----------
    Omega : array_like, shape (..., 3, 3) or (..., 4, 4)
        A skew matrix, or a twist matrix ``[[hat(omega), v], [0, 0]]``.
    check : bool, optional
        Require finite entries and a skew-symmetric matrix within
        :data:`SKEW_TOL` (``max |A + A^T| <= SKEW_TOL * max |Omega|``, with a
        zero bottom row for a twist matrix); default True.

    Returns
    -------
    ndarray, shape (..., 3) or (..., 6)
        ``[A21 - A12, A02 - A20, A10 - A01] / 2`` (the vector of the
        antisymmetric part of the 3x3 block ``A``), then ``v`` for a twist.

    Raises
    ------
    TypeError
        If ``Omega`` is not an array of real numbers.
    GlinterpError
        If its shape is neither, or (``check``) it is not finite or not skew.

    Examples
    --------
    >>> vee([[0, -3, 2], [3, 0, -1], [-2, 1, 0]])
    array([1., 2., 3.])
    >>> vee(np.eye(3))
    Traceback (most recent call last):
    ...
    glinterp.errors.GlinterpError: Omega is not skew-symmetric: max |A + A^T| = 2 exceeds 1e-06 times its largest entry 1
    """
    Omega = _array(Omega, "Omega", None, check)
    if Omega.ndim < 2 or Omega.shape[-2:] not in ((3, 3), (4, 4)):
        raise _shape_error("Omega", Omega.shape, "(..., 3, 3) or (..., 4, 4)")
    if check:
        _check_skew(Omega, "Omega")
    w = _vee3(Omega[..., :3, :3])
    if Omega.shape[-1] == 4:
        return np.concatenate([w, Omega[..., :3, 3]], axis=-1)
    return w


def so3_exp(w: ArrayLike, *, check: bool = True) -> Array:
    """Rotation matrix of a rotation vector (Rodrigues' formula).

    Parameters
    ----------
    w : array_like, shape (..., 3)
        Rotation vector: axis times angle in radians. Any finite size: angles
        such as 1e300 are reduced modulo 2 pi (exactly, by ``sin``/``cos``).
        Beyond ``|w|`` ~ 1e16 the float spacing of ``|w|`` exceeds 2 pi, so only
        the axis is well defined: the result is a rotation about it, by the
        exact angle when ``w`` has a single non-zero entry.
    check : bool, optional
        Require finite entries (default True).

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``exp(hat(w)) = I + (sin t / t) W + ((1 - cos t) / t^2) W^2`` with
        ``t = |w|``, ``W = hat(w)`` (paper Prop. 6.1; Murray, Li & Sastry 1994,
        eq. 2.14). For an entry beyond 1e50 the same map is computed as
        ``I + sin t K + (1 - cos t) K^2`` with ``K = hat(w / t)``, ``t`` from the
        scaled vector, so nothing overflows.

    Raises
    ------
    TypeError
        If ``w`` is not an array of real numbers.
    GlinterpError
        If its last axis is not 3, or (``check``) an entry is not finite.

    Examples
    --------
    A quarter turn about z:

    >>> so3_exp([0, 0, np.pi / 2]).round(12)
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    >>> R = so3_exp([0.0, 0.0, 1e300])
    >>> bool(np.isfinite(R).all()), bool(np.allclose(R.T @ R, np.eye(3)))
    (True, True)
    """
    w = _array(w, "w", (3,), check)
    return _so3_exp(w)


def so3_log(R: ArrayLike, *, check: bool = True) -> Array:
    """Rotation vector of a rotation matrix, the inverse of :func:`so3_exp`.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
        Rotation matrices.
    check : bool, optional
        Require finite rotations: ``max |R^T R - I| <= RIGID_TOL`` and
        ``det R > 0`` (default True). Without the check a matrix that is not a
        rotation gives a meaningless vector.

    Returns
    -------
    ndarray, shape (..., 3)
        ``w`` with ``|w| = theta`` in ``[0, pi]`` and ``so3_exp(w) == R``.
        The angle is ``atan2(|s|, (tr R - 1) / 2)`` with ``s = vee(R - R^T) / 2``;
        away from pi, ``w = theta / sin(theta) * s``; near pi the axis comes
        from the symmetric part ``(R + R^T) / 2 = cos(theta) I + (1 - cos theta) a a^T``
        and its sign from ``s``. At exactly pi both signs are logs of ``R``.

    Raises
    ------
    TypeError
        If ``R`` is not an array of real numbers.
    GlinterpError
        If its shape is not (..., 3, 3), or (``check``) it is not finite or not
        a rotation (a scaled matrix, a shear, a singular matrix, a reflection).

    Examples
    --------
    >>> so3_log(so3_exp([0.1, -0.2, 0.3])).round(12)
    array([ 0.1, -0.2,  0.3])
    >>> so3_log(-np.eye(3))
    Traceback (most recent call last):
    ...
    glinterp.errors.GlinterpError: R is not a rotation: det R = -1, it must be +1 (a reflection or a singular matrix is no rotation)
    """
    return _so3_log(_group_array(R, "R", (3, 3), check))


def se3_exp(xi: ArrayLike, *, check: bool = True) -> Array:
    """Rigid transform of a twist ``[omega, v]``.

    Parameters
    ----------
    xi : array_like, shape (..., 6)
        Twist, rotation part first (the paper's basis L1..L6). Any finite
        rotation part, as in :func:`so3_exp`.
    check : bool, optional
        Require finite entries, and a translation that does not overflow
        (default True).

    Returns
    -------
    ndarray, shape (..., 4, 4)
        ``[[exp(hat(omega)), J(omega) v], [0, 1]]`` with the left Jacobian
        ``J = I + ((1 - cos t) / t^2) W + ((t - sin t) / t^3) W^2`` (the
        correction of the paper's section 6.2 in ``docs/errata.md``; Sola et
        al. 2018, eq. 174). For huge angles, ``J = I + ((1 - cos t) / t) K +
        (1 - sin t / t) K^2`` with the unit-axis ``K``.

    Raises
    ------
    TypeError
        If ``xi`` is not an array of real numbers.
    GlinterpError
        If its last axis is not 6, or (``check``) an entry is not finite or the
        translation ``J v`` overflows float64.

    Examples
    --------
    A screw motion: a half turn about z while moving 2 along it.

    >>> se3_exp([0, 0, np.pi, 0, 0, 2]).round(12)
    array([[-1., -0.,  0.,  0.],
           [ 0., -1.,  0.,  0.],
           [ 0.,  0.,  1.,  2.],
           [ 0.,  0.,  0.,  1.]])
    """
    out = _se3_exp(_array(xi, "xi", (6,), check))
    return _checked_result(out, check, "xi", "se3_exp(xi): the translation J(omega) v")


def se3_log(T: ArrayLike, *, check: bool = True) -> Array:
    """Twist of a rigid transform, the inverse of :func:`se3_exp`.

    Parameters
    ----------
    T : array_like, shape (..., 4, 4)
        Rigid transforms.
    check : bool, optional
        Require finite rigid transforms (rotation block as in :func:`so3_log`,
        bottom row ``[0, 0, 0, 1]``, both within ``RIGID_TOL``) and a twist
        that does not overflow (default True). Without it the bottom row is
        not read.

    Returns
    -------
    ndarray, shape (..., 6)
        ``[omega, v]`` with ``omega = so3_log(R)`` and ``v = J(omega)^{-1} t``,
        ``J^{-1} = I - W / 2 + (1 - (t / 2) cot(t / 2)) / t^2 W^2``
        (Sola et al. 2018, eq. 175).

    Raises
    ------
    TypeError
        If ``T`` is not an array of real numbers.
    GlinterpError
        If its shape is not (..., 4, 4), or (``check``) it is not finite, not
        rigid, or its twist overflows float64.

    Examples
    --------
    >>> se3_log(se3_exp([0.1, 0.2, 0.3, 1.0, 2.0, 3.0])).round(12)
    array([0.1, 0.2, 0.3, 1. , 2. , 3. ])
    >>> se3_log(np.diag([2.0, 2.0, 2.0, 1.0]))
    Traceback (most recent call last):
    ...
    glinterp.errors.GlinterpError: T is not a rigid transform: max |R^T R - I| = 3 exceeds 1e-06
    """
    out = _se3_log(_group_array(T, "T", (4, 4), check))
    return _checked_result(out, check, "T", "se3_log(T): the twist")


def compose(a: ArrayLike, b: ArrayLike, *, check: bool = True) -> Array:
    """Group product ``a @ b`` of rotations or of rigid transforms.

    Parameters
    ----------
    a, b : array_like, shape (..., 3, 3) or (..., 4, 4)
        Both rotations or both rigid transforms; leading axes broadcast.
    check : bool, optional
        Require finite group members (as in :func:`so3_log` / :func:`se3_log`)
        and a product that does not overflow (default True).

    Returns
    -------
    ndarray, shape (..., n, n)
        ``a @ b``: first ``b``, then ``a`` (column vectors).

    Raises
    ------
    TypeError
        If ``a`` or ``b`` is not an array of real numbers.
    GlinterpError
        If the shapes do not match or broadcast, or (``check``) either is not
        finite, not a group member, or the product overflows.

    Examples
    --------
    >>> from glinterp import translation, rotation
    >>> compose(translation(1, 0, 0), rotation(90, 0, 0, 1)).round(12)
    array([[ 0., -1.,  0.,  1.],
           [ 1.,  0.,  0.,  0.],
           [ 0.,  0.,  1.,  0.],
           [ 0.,  0.,  0.,  1.]])
    """
    a, b = _pair(a, b, check)
    with np.errstate(over="ignore", invalid="ignore"):   # reported by the result check
        out = np.matmul(a, b)
    return _checked_result(out, check, "a and b", "compose(a, b)")


def inverse(T: ArrayLike, *, check: bool = True) -> Array:
    """Inverse of rotations or rigid transforms, ``[[R^T, -R^T t], [0, 1]]``.

    Parameters
    ----------
    T : array_like, shape (..., 4, 4) or (..., 3, 3)
        Rigid transforms or rotations. Uses the group structure, not a general
        matrix inverse, so it is exact for rigid input, and wrong for anything
        else: hence the check.
    check : bool, optional
        Require finite group members (as in :func:`so3_log` / :func:`se3_log`)
        and an inverse that does not overflow (default True).

    Returns
    -------
    ndarray, same shape as ``T``

    Raises
    ------
    TypeError
        If ``T`` is not an array of real numbers.
    GlinterpError
        If its shape is neither, or (``check``) it is not finite, not a group
        member (``2 R`` is not rigid), or the inverse overflows.

    Examples
    --------
    >>> from glinterp import translation
    >>> inverse(translation(1, 2, 3))[:3, 3]
    array([-1., -2., -3.])
    >>> inverse(2 * np.eye(3))
    Traceback (most recent call last):
    ...
    glinterp.errors.GlinterpError: T is not a rotation: max |R^T R - I| = 3 exceeds 1e-06
    """
    T = _group_array(T, "T", None, check)
    if T.shape[-1] == 3:
        return np.swapaxes(T, -1, -2).copy()
    return _checked_result(_se3_inverse(T), check, "T", "inverse(T): the translation -R^T t")


def between(a: ArrayLike, b: ArrayLike, *, check: bool = True) -> Array:
    """Relative transform ``a^{-1} b`` (manif's ``between``): ``a @ between(a, b) == b``.

    Parameters
    ----------
    a, b : array_like, shape (..., 3, 3) or (..., 4, 4)
        Both rotations or both rigid transforms; leading axes broadcast.
    check : bool, optional
        As in :func:`compose` (default True).

    Returns
    -------
    ndarray, shape (..., n, n)
        ``inverse(a) @ b``.

    Raises
    ------
    TypeError
        If ``a`` or ``b`` is not an array of real numbers.
    GlinterpError
        If the shapes do not match or broadcast, or (``check``) either is not
        finite, not a group member, or the result overflows.

    Examples
    --------
    >>> from glinterp import translation
    >>> between(translation(1, 0, 0), translation(1, 5, 0))[:3, 3]
    array([0., 5., 0.])
    >>> between(np.eye(4), np.eye(3))
    Traceback (most recent call last):
    ...
    glinterp.errors.GlinterpError: a and b must both be rotations (..., 3, 3) or both rigid transforms (..., 4, 4), got shapes (4, 4) and (3, 3)
    """
    a, b = _pair(a, b, check)
    with np.errstate(over="ignore", invalid="ignore"):   # reported by the result check
        out = np.matmul(inverse(a, check=False), b)
    return _checked_result(out, check, "a and b", "between(a, b)")


# --------------------------------------------------------------------------
# Checks.

def _array(value, name, tail, check):
    """``value`` as float64 with trailing shape ``tail``; finite when ``check``."""
    if as_flag(check, "check"):
        return as_float_array(value, name, tail)
    return as_real_array(value, name, tail)


def _group_array(value, name, tail, check):
    """``value`` as float64 rotations (tail (3, 3)), rigid transforms ((4, 4)),
    or either (None); finite group members when ``check``."""
    array = _array(value, name, tail, check)
    if array.ndim < 2 or array.shape[-2:] not in ((3, 3), (4, 4)):
        raise _shape_error(name, array.shape, "(..., 3, 3) or (..., 4, 4)")
    if check:
        _check_member(array, name)
    return array


def _shape_error(name, shape, want):
    return GlinterpError(f"{name} must have shape {want}, got shape {shape}")


def _pair(a, b, check):
    """``a`` and ``b`` as float64 stacks of the same group, checked when ``check``."""
    a = _array(a, "a", None, check)
    b = _array(b, "b", None, check)
    kinds = {(3, 3), (4, 4)}
    if a.ndim < 2 or b.ndim < 2 or a.shape[-2:] != b.shape[-2:] or a.shape[-2:] not in kinds:
        raise GlinterpError("a and b must both be rotations (..., 3, 3) or both rigid transforms "
                            f"(..., 4, 4), got shapes {a.shape} and {b.shape}")
    try:
        np.broadcast_shapes(a.shape[:-2], b.shape[:-2])
    except ValueError:
        raise GlinterpError(f"a and b must have leading axes that broadcast, got shapes "
                            f"{a.shape} and {b.shape}") from None
    if check:
        _check_member(a, "a")
        _check_member(b, "b")
    return a, b


def _where(array, index, tail_ndim):
    """`` at index (i, j)`` for a stack, nothing for a single matrix."""
    return f" at index {tuple(int(i) for i in index)}" if array.ndim > tail_ndim else ""


def _check_member(M, name):
    """Raise unless every finite (..., n, n) ``M`` is a rotation (n = 3) or a
    rigid transform (n = 4) within RIGID_TOL."""
    with np.errstate(all="ignore"):           # huge entries: the errors become inf, still caught
        orth, det, bottom = _membership_errors(M)
    bad = ~(orth <= RIGID_TOL) | ~(det > 0)
    if bottom is not None:
        bad |= ~(bottom <= RIGID_TOL)
    if not bad.any():
        return
    index = np.unravel_index(np.argmax(bad), bad.shape) if bad.ndim else ()
    kind = "a rotation" if M.shape[-1] == 3 else "a rigid transform"
    where = _where(M, index, 2)
    if bottom is not None and not bottom[index] <= RIGID_TOL:
        raise GlinterpError(f"{name} is not {kind}{where}: its bottom row must be [0, 0, 0, 1] "
                            f"(within {RIGID_TOL:g}), got {M[index][3].tolist()}")
    if not orth[index] <= RIGID_TOL:
        raise GlinterpError(f"{name} is not {kind}{where}: max |R^T R - I| = {orth[index]:.3g} "
                            f"exceeds {RIGID_TOL:g}")
    raise GlinterpError(f"{name} is not {kind}{where}: det R = {det[index]:.6g}, it must be +1 "
                        "(a reflection or a singular matrix is no rotation)")


def _membership_errors(M):
    """Per matrix of the (..., n, n) stack: ``max |R^T R - I|``, ``det R`` and, for
    n = 4, ``max |bottom row - [0, 0, 0, 1]|`` (else None).

    Written on the entries as flat arrays (dot products of the columns, their
    triple product): several times faster than batched matmul and LAPACK's det
    on stacks of small matrices.
    """
    n = M.shape[-1]
    flat = M.reshape(-1, n * n)
    r = [[flat[:, n * i + j] for j in range(3)] for i in range(3)]      # r[i][j] = R_ij

    def column_dot(i, j):
        return r[0][i] * r[0][j] + r[1][i] * r[1][j] + r[2][i] * r[2][j]
    orth = np.maximum.reduce([np.abs(column_dot(i, j) - (i == j)) for i in range(3) for j in range(i, 3)])
    det = (r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
           - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
           + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]))
    shape = M.shape[:-2]
    bottom = None
    if n == 4:
        bottom = np.maximum.reduce([np.abs(flat[:, 12]), np.abs(flat[:, 13]), np.abs(flat[:, 14]),
                                    np.abs(flat[:, 15] - 1.0)]).reshape(shape)
    return orth.reshape(shape), det.reshape(shape), bottom


def _check_skew(Omega, name):
    A = Omega[..., :3, :3]
    with np.errstate(over="ignore"):      # A + A^T overflows only for a non-skew A: caught
        asym = np.abs(A + np.swapaxes(A, -1, -2)).max(axis=(-2, -1))
    scale = np.abs(Omega).max(axis=(-2, -1))
    bad = ~(asym <= SKEW_TOL * scale)
    if Omega.shape[-1] == 4:
        bottom = np.abs(Omega[..., 3, :]).max(axis=-1)
        bad |= ~(bottom <= SKEW_TOL * scale)
    if not bad.any():
        return
    index = np.unravel_index(np.argmax(bad), bad.shape) if bad.ndim else ()
    where = _where(Omega, index, 2)
    if Omega.shape[-1] == 4 and not bottom[index] <= SKEW_TOL * scale[index]:
        raise GlinterpError(f"{name} is not a twist matrix{where}: its bottom row must be zero, "
                            f"got {Omega[index][3].tolist()}")
    raise GlinterpError(f"{name} is not skew-symmetric{where}: max |A + A^T| = {asym[index]:.3g} "
                        f"exceeds {SKEW_TOL:g} times its largest entry {scale[index]:.3g}")


def _checked_result(out, check, names, what):
    """``out``, after raising (when ``check``) if it overflowed float64."""
    if check and not np.isfinite(out).all():
        raise GlinterpError(f"{what} overflows float64: {names} too large")
    return out


# --------------------------------------------------------------------------
# Kernels on float64 arrays.

def _hat3(w):
    out = np.zeros(w.shape[:-1] + (3, 3))
    out[..., 0, 1] = -w[..., 2]
    out[..., 0, 2] = w[..., 1]
    out[..., 1, 0] = w[..., 2]
    out[..., 1, 2] = -w[..., 0]
    out[..., 2, 0] = -w[..., 1]
    out[..., 2, 1] = w[..., 0]
    return out


def _vee3(M):
    with np.errstate(over="ignore", invalid="ignore"):
        w = 0.5 * _skew_differences(M)
    overflowed = ~np.isfinite(w)
    if overflowed.any():
        # a - b overflows for entries near 1e308 of opposite signs; a / 2 - b / 2
        # does not (halving first is exact there, though not for subnormals).
        w[overflowed] = _skew_differences(0.5 * M)[overflowed]
    return w


def _skew_differences(M):
    return np.stack([M[..., 2, 1] - M[..., 1, 2],
                     M[..., 0, 2] - M[..., 2, 0],
                     M[..., 1, 0] - M[..., 0, 1]], axis=-1)


def _series(theta, closed_form, taylor):
    """``closed_form(theta)`` where theta >= _SMALL, ``taylor(theta^2)`` below."""
    small = theta < _SMALL
    safe = np.where(small, 1.0, theta)
    return np.where(small, taylor(theta * theta), closed_form(safe))


def _sinc(theta):
    """sin(t) / t."""
    return _series(theta, lambda t: np.sin(t) / t,
                   lambda t2: 1 - t2 / 6 * (1 - t2 / 20 * (1 - t2 / 42)))


def _one_minus_cos_over_t2(theta):
    """(1 - cos t) / t^2, written 2 sin^2(t/2) / t^2 to avoid cancellation."""
    return _series(theta, lambda t: 2 * np.sin(t / 2) ** 2 / (t * t),
                   lambda t2: 0.5 - t2 / 24 * (1 - t2 / 30 * (1 - t2 / 56)))


def _t_minus_sin_over_t3(theta):
    """(t - sin t) / t^3."""
    return _series(theta, lambda t: (t - np.sin(t)) / t ** 3,
                   lambda t2: 1 / 6 - t2 / 120 * (1 - t2 / 42 * (1 - t2 / 72)))


def _t_over_sin(theta):
    """t / sin(t), for t away from pi."""
    return _series(theta, lambda t: t / np.sin(t),
                   lambda t2: 1 + t2 / 6 + 7 * t2 * t2 / 360 + 31 * t2 ** 3 / 15120)


def _jinv_coefficient(theta):
    """(1 - (t/2) cot(t/2)) / t^2, the W^2 coefficient of the inverse left Jacobian."""
    return _series(theta, lambda t: (1 - (t / 2) / np.tan(t / 2)) / (t * t),
                   lambda t2: 1 / 12 + t2 / 720 + t2 * t2 / 30240 + t2 ** 3 / 1209600)


def _huge_rows(w):
    """Mask of the rotation vectors with an entry beyond _HUGE, and ``w`` with
    those rows zeroed (so the closed forms never see them)."""
    huge = np.abs(w).max(axis=-1) > _HUGE
    if huge.any():
        return huge, np.where(huge[..., None], 0.0, w)
    return None, w


def _huge_axis_form(w):
    """For huge rotation vectors (m, 3): the unit-axis ``K = hat(a)``, ``K^2``, and
    ``sin t``, ``1 - cos t``, ``(1 - cos t) / t``, ``1 - sin t / t`` without
    forming t^2 or t (t itself may exceed the float range: |(1e308, 1e308, 0)|).

    With ``h = t / 2`` (computed from the scaled vector, always finite):
    sin t = 2 sin h cos h, 1 - cos t = 2 sin^2 h, (1 - cos t) / t = sin^2 h / h,
    sin t / t = sin h cos h / h. ``np.sin`` reduces any finite argument exactly.
    """
    scale = np.abs(w).max(axis=-1, keepdims=True)
    unit = w / scale
    length = np.linalg.norm(unit, axis=-1, keepdims=True)      # in [1, sqrt(3)]
    K = _hat3(unit / length)
    half = (0.5 * scale[:, 0]) * length[:, 0]
    sh, ch = np.sin(half), np.cos(half)
    return K, K @ K, 2 * sh * ch, 2 * sh * sh, sh * sh / half, 1 - sh * ch / half


def _so3_exp(w):
    huge, w_safe = _huge_rows(w)
    theta = np.linalg.norm(w_safe, axis=-1)
    W = _hat3(w_safe)
    W2 = W @ W
    a = _sinc(theta)[..., None, None]
    b = _one_minus_cos_over_t2(theta)[..., None, None]
    out = np.eye(3) + a * W + b * W2
    if huge is not None:
        K, K2, sin_t, one_minus_cos, _, _ = _huge_axis_form(w[huge])
        out[huge] = np.eye(3) + sin_t[:, None, None] * K + one_minus_cos[:, None, None] * K2
    return out


def _so3_log(R):
    s = _vee3(R)                                  # sin(theta) * axis
    sin_theta = np.linalg.norm(s, axis=-1)
    cos_theta = np.clip((np.trace(R, axis1=-2, axis2=-1) - 1) / 2, -1.0, 1.0)
    theta = np.arctan2(sin_theta, cos_theta)
    w = _t_over_sin(np.where(cos_theta < _NEAR_PI_COS, 0.0, theta))[..., None] * s
    near_pi = cos_theta < _NEAR_PI_COS
    if np.any(near_pi):
        w[near_pi] = _so3_log_near_pi(R[near_pi], s[near_pi], theta[near_pi], cos_theta[near_pi])
    return w


def _so3_log_near_pi(R, s, theta, cos_theta):
    """Rotation vectors of rotations by more than 2pi/3, from a a^T."""
    sym = 0.5 * (R + np.swapaxes(R, -1, -2))
    aat = (sym - cos_theta[:, None, None] * np.eye(3)) / (1 - cos_theta)[:, None, None]
    # The column of a a^T with the largest diagonal entry a_i^2 >= 1/3 is a_i * a.
    i = np.argmax(np.diagonal(aat, axis1=-2, axis2=-1), axis=-1)
    axis = aat[np.arange(len(i)), :, i]
    axis /= np.linalg.norm(axis, axis=-1, keepdims=True)
    # sin(theta) >= 0, so the axis points along s = sin(theta) * axis.
    sign = np.where(np.einsum("...i,...i->...", axis, s) < 0, -1.0, 1.0)
    return (sign * theta)[:, None] * axis


def _se3_exp(xi):
    w, v = xi[..., :3], xi[..., 3:]
    huge, w_safe = _huge_rows(w)
    theta = np.linalg.norm(w_safe, axis=-1)
    W = _hat3(w_safe)
    W2 = W @ W
    a = _sinc(theta)[..., None, None]
    b = _one_minus_cos_over_t2(theta)[..., None, None]
    c = _t_minus_sin_over_t3(theta)[..., None, None]
    out = np.zeros(xi.shape[:-1] + (4, 4))
    out[..., :3, :3] = np.eye(3) + a * W + b * W2
    J = np.eye(3) + b * W + c * W2
    if huge is not None:
        K, K2, sin_t, one_minus_cos, j1, j2 = _huge_axis_form(w[huge])
        out[huge, :3, :3] = np.eye(3) + sin_t[:, None, None] * K + one_minus_cos[:, None, None] * K2
        J[huge] = np.eye(3) + j1[:, None, None] * K + j2[:, None, None] * K2
    with np.errstate(over="ignore", invalid="ignore"):   # a huge v: se3_exp's check reports it
        out[..., :3, 3] = np.einsum("...ij,...j->...i", J, v)
    out[..., 3, 3] = 1.0
    return out


def _se3_log(T):
    w = _so3_log(T[..., :3, :3])
    theta = np.linalg.norm(w, axis=-1)
    W = _hat3(w)
    Jinv = np.eye(3) - 0.5 * W + _jinv_coefficient(theta)[..., None, None] * (W @ W)
    with np.errstate(over="ignore", invalid="ignore"):   # a huge t: se3_log's check reports it
        v = np.einsum("...ij,...j->...i", Jinv, T[..., :3, 3])
    return np.concatenate([w, v], axis=-1)


def _se3_inverse(T):
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out = np.zeros(T.shape)
    out[..., :3, :3] = Rt
    with np.errstate(over="ignore", invalid="ignore"):   # a huge t: inverse's check reports it
        out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out
