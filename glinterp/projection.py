"""Projection of ambient matrices onto SO(3) and SE(3) under the metric W.

Belta & Kumar, "An SVD-based projection method for interpolation on SE(3)",
IEEE Trans. Robotics and Automation 18(3), 2002; the paper's Prop. 9.1 with
the determinant fix of ERRATA.md.

The SVD defines the result. Batches are computed by the scaled Newton polar
iteration of :mod:`glinterp._polar` (about 10x faster than batched
``np.linalg.svd``), which reaches the same matrix to ~1e-14 where
``det(A W) > 0`` and the matrix is well conditioned; every other matrix
(``det <= 0``, rank-deficient or ill-conditioned, extreme scales) is handed to
the exact SVD path, so the result equals the SVD projection everywhere.
"""

import warnings

import numpy as np
from numpy.typing import ArrayLike

from ._checks import as_float_array, as_metric
from .errors import GlinterpError, ProjectionWarning
from .sampling import newton_rotations

__all__ = ["project_so3", "project_se3"]

# sigma_2 + det * sigma_3 below this fraction of sigma_1 means the closest
# rotation is not unique (to working precision): warn, but still return one.
_RANK_TOL = 1e-8

# Below this many matrices one batched SVD call is cheaper than the ~60 numpy
# calls of the Newton iteration.
_NEWTON_MIN_BATCH = 64

# A matrix whose largest |entry| lies beyond 2^(+-_EXTREME_EXPONENT) is scaled by a
# power of two first: A W (W's largest entry lies in [1e-100, 1e100]) and the SVD's
# margins then stay far from overflow and underflow.
_EXTREME_EXPONENT = 300


def project_so3(A: ArrayLike, W: ArrayLike | None = None) -> np.ndarray:
    """Closest rotation to ``A`` in the metric ``<X, Y>_W = Tr(X^T Y W)``.

    Parameters
    ----------
    A : array_like, shape (..., 3, 3)
        Ambient matrices (finite).
    W : array_like, shape (3, 3), optional
        Symmetric positive definite metric matrix; identity by default.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``R = U diag(1, 1, det(U V^T)) V^T`` where ``A W = U S V^T`` with the
        singular values sorted descending. This maximizes ``Tr(A^T R W)``
        over SO(3) (paper Prop. 9.1, corrected: plain ``U V^T`` is a
        reflection when ``det(A W) < 0``).

    Raises
    ------
    TypeError
        ``A`` or ``W`` not numeric.
    GlinterpError
        ``A`` not finite or not (..., 3, 3); ``W`` not symmetric positive definite.

    Warns
    -----
    ProjectionWarning
        Once per call when some ``A W`` is rank-deficient so that the closest
        rotation is not unique; a valid rotation is returned all the same.

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp import project_so3
    >>> project_so3(np.diag([2.0, 3.0, 4.0])).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    >>> bool(np.allclose(project_so3(np.diag([3.0, 2.0, -1.0])), np.eye(3)))  # U V^T would reflect
    True
    """
    A = as_float_array(A, "A", (3, 3))
    W = as_metric(W)
    return _project_so3(A, W)


def project_se3(A: ArrayLike, W: ArrayLike | None = None) -> np.ndarray:
    """Closest rigid transform: rotation block projected, translation kept.

    Parameters
    ----------
    A : array_like, shape (..., 4, 4) or (..., 3, 4)
        Ambient matrices (finite); the bottom row, if present, is not read.
    W : array_like, shape (3, 3), optional
        Metric matrix, as in :func:`project_so3`.

    Returns
    -------
    ndarray, shape (..., 4, 4)
        ``[[project_so3(A[:3, :3], W), A[:3, 3]], [0, 0, 0, 1]]`` (paper 9.2).

    Raises
    ------
    TypeError
        ``A`` or ``W`` not numeric.
    GlinterpError
        ``A`` not finite or of another shape; a bad ``W``.

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp import project_se3
    >>> A = np.eye(4); A[0, 0] = 1.5; A[:3, 3] = [1.0, 2.0, 3.0]
    >>> project_se3(A)[0].tolist()
    [1.0, 0.0, 0.0, 1.0]
    """
    A = as_float_array(A, "A")
    if A.ndim < 2 or A.shape[-2:] not in ((4, 4), (3, 4)):
        raise GlinterpError(f"A must have shape (..., 4, 4) or (..., 3, 4), got shape {A.shape}")
    W = as_metric(W)
    return _project_se3(A, W)


def _project_se3(A, W):
    out = np.zeros(A.shape[:-2] + (4, 4))
    out[..., :3, :3] = _project_so3(A[..., :3, :3], W)
    out[..., :3, 3] = A[..., :3, 3]
    out[..., 3, 3] = 1.0
    return out


def _project_so3(A, W):
    identity = W is None or _is_identity(W)
    # Without a product, a tiny matrix is no danger: only huge ones need looking for.
    A = _moderated(A, huge_only=identity)
    M = A if identity else (A.reshape(-1, 3) @ W).reshape(A.shape)
    flat = M.reshape(-1, 3, 3)
    if len(flat) < _NEWTON_MIN_BATCH:
        return _svd_rotations(flat).reshape(M.shape)
    R = np.empty(flat.shape)
    rejected = newton_rotations(flat, R)
    if rejected.size:
        R[rejected] = _svd_rotations(flat[rejected])
    return R.reshape(M.shape)


def _moderated(A, *, huge_only: bool):
    """``A`` (..., 3, 3) with every matrix whose largest |entry| lies beyond
    ``2^(+-_EXTREME_EXPONENT)`` multiplied by a power of two into [0.5, 1).

    Exact (a power of two changes no significand), and the closest rotation to
    ``c A`` is that of ``A`` for any ``c > 0``; the other matrices, the usual case,
    are untouched, to the bit. With ``huge_only`` one pass over ``A`` finds that
    none is huge."""
    if A.size == 0 or (huge_only and not np.abs(A).max() > 2.0 ** _EXTREME_EXPONENT):
        return A
    largest = np.abs(A).reshape(A.shape[:-2] + (9,)).max(axis=-1)
    _, exponent = np.frexp(largest)
    shift = np.where((np.abs(exponent) > _EXTREME_EXPONENT) & (largest > 0.0), -exponent, 0)
    if not shift.any():
        return A
    return np.ldexp(A, shift[..., None, None])


def _svd_rotations(M):
    """The defining computation: ``U diag(1, 1, det(U V^T)) V^T``, warning if not unique."""
    U, S, Vt = np.linalg.svd(M)
    d = np.sign(np.linalg.det(U @ Vt))
    d = np.where(d == 0, 1.0, d)
    U[..., :, 2] *= d[..., None]
    _warn_if_degenerate(S, d)
    return U @ Vt


def _warn_if_degenerate(S, d):
    margin = S[..., 1] + d * S[..., 2]
    bad = margin <= _RANK_TOL * S[..., 0]
    if np.any(bad):
        count = int(np.count_nonzero(bad))
        warnings.warn(
            f"{count} of {bad.size} ambient matrices are rank-deficient (e.g. the linear "
            "midpoint of rotations 180 degrees apart): their closest rotation is not "
            "unique; returned one of them", ProjectionWarning, stacklevel=5)


def _is_identity(W):
    return W.shape == (3, 3) and np.array_equal(W, np.eye(3))
