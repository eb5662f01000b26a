"""Matrices exactly as OpenGL's fixed-function calls and GLU build them.

All results are float64 4x4 in the math convention (column vectors,
``M @ [x, y, z, 1]``); :func:`to_gl` and :func:`from_gl` convert to and from
OpenGL's column-major 16-element layout (what ``glLoadMatrixd`` reads and
``glGetDoublev(GL_MODELVIEW_MATRIX)`` writes).

Any finite input that defines a matrix gives it: an axis or a view direction
of any size from 1e-300 to 1e308 is scaled by its largest entry before its
length is taken, so no square overflows or underflows. A result that would
not fit in float64 (the translation of a view from an eye near 1e308) is a
:class:`~glinterp.errors.GlinterpError` naming the argument.

References: the OpenGL 2.1 specification, section 2.11.2 (glRotate,
glTranslate); the GLU 1.3 specification, section 4.1 and SGI's reference
implementation of ``gluLookAt`` (libGLU ``project.c``).
"""

import numpy as np
from numpy.typing import ArrayLike, DTypeLike, NDArray

from ._checks import as_float_array, as_gl_dtype, as_point3, as_scalar
from .errors import GlinterpError

__all__ = ["translation", "rotation", "look_at", "to_gl", "from_gl"]

# gluLookAt divides by |center - eye| and |forward x up|: below these relative
# sizes the view is undefined and the result would be noise, not a matrix.
_DEGENERATE = 1e-12

# Vectors whose largest entry lies in this range have a length numpy's norm
# computes without overflow or underflow of the squares; outside, they are
# scaled by that entry first.
_PLAIN_RANGE = (1e-100, 1e100)

Matrix = NDArray[np.float64]


def translation(x: float, y: float, z: float) -> Matrix:
    """The matrix ``glTranslated(x, y, z)`` multiplies onto the current matrix.

    Parameters
    ----------
    x, y, z : float
        The offset.

    Returns
    -------
    ndarray, shape (4, 4)
        ``[[I, (x, y, z)], [0, 1]]`` (OpenGL 2.1 spec, 2.11.2).

    Raises
    ------
    TypeError
        If an argument is not a real number (a bool is not one).
    GlinterpError
        If an argument is not finite.

    Examples
    --------
    >>> translation(1, 2, 3)
    array([[1., 0., 0., 1.],
           [0., 1., 0., 2.],
           [0., 0., 1., 3.],
           [0., 0., 0., 1.]])
    """
    out = np.eye(4)
    out[:3, 3] = [as_scalar(x, "x"), as_scalar(y, "y"), as_scalar(z, "z")]
    return out


def rotation(angle: float, x: float, y: float, z: float) -> Matrix:
    """The matrix ``glRotated(angle, x, y, z)`` multiplies onto the current matrix.

    Parameters
    ----------
    angle : float
        Degrees, counter-clockwise about the axis (right-hand rule).
    x, y, z : float
        Axis of any finite non-zero length (1e-300 and 1e300 work); normalized
        here, as OpenGL does. A zero axis is an error (OpenGL leaves it
        undefined).

    Returns
    -------
    ndarray, shape (4, 4)
        ``R = a a^T (1 - c) + c I + s hat(a)`` with ``c = cos(angle)``,
        ``s = sin(angle)``, ``a`` the unit axis (OpenGL 2.1 spec, 2.11.2).

    Raises
    ------
    TypeError
        If an argument is not a real number (a bool is not one).
    GlinterpError
        If an argument is not finite, or the axis is zero.

    Examples
    --------
    A quarter turn about z takes x to y:

    >>> rotation(90, 0, 0, 1).round(12)
    array([[ 0., -1.,  0.,  0.],
           [ 1.,  0.,  0.,  0.],
           [ 0.,  0.,  1.,  0.],
           [ 0.,  0.,  0.,  1.]])
    >>> bool(np.allclose(rotation(90, 1e300, 1e300, 0), rotation(90, 1, 1, 0)))
    True
    """
    angle = as_scalar(angle, "angle")
    axis = np.array([as_scalar(x, "x"), as_scalar(y, "y"), as_scalar(z, "z")])
    if not axis.any():
        raise GlinterpError(f"rotation axis (x, y, z) must be non-zero, got {tuple(axis.tolist())}")
    a = _unit(axis)
    radians = np.deg2rad(angle)
    c, s = np.cos(radians), np.sin(radians)
    skew = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    out = np.eye(4)
    out[:3, :3] = (1 - c) * np.outer(a, a) + c * np.eye(3) + s * skew
    return out


def look_at(eye: ArrayLike, center: ArrayLike, up: ArrayLike) -> Matrix:
    """The view matrix ``gluLookAt(*eye, *center, *up)`` multiplies onto the current matrix.

    Parameters
    ----------
    eye, center, up : array_like, shape (3,)
        Camera position, the point it looks at, and the up direction (any
        finite non-zero length).

    Returns
    -------
    ndarray, shape (4, 4)
        ``[[s, 0], [u, 0], [-f, 0], [0, 0, 0, 1]] @ translation(-eye)`` with
        ``f = (center - eye) / |center - eye|``, ``s = f x up / |f x up|``,
        ``u = s x f`` (GLU 1.3, 4.1). The world moves so that the camera sits at
        the origin looking down -z.

    Raises
    ------
    TypeError
        If an argument holds a non-number.
    GlinterpError
        If an argument is not 3 finite numbers, eye == center (``|center -
        eye| <= 1e-12 max(|eye|, |center|)``), up is zero or parallel to the view direction, or
        ``center - eye`` or the matrix's translation overflows float64.

    Examples
    --------
    A camera on the +z axis looking at the origin sees the origin 5 ahead:

    >>> V = look_at([0, 0, 5], [0, 0, 0], [0, 1, 0])
    >>> V @ [0, 0, 0, 1]
    array([ 0.,  0., -5.,  1.])
    >>> look_at([1, 2, 3], [1, 2, 3], [0, 1, 0])
    Traceback (most recent call last):
    ...
    glinterp.errors.GlinterpError: gluLookAt: eye and center must differ by more than 1e-12 of their size, got eye (1.0, 2.0, 3.0) and center (1.0, 2.0, 3.0)
    """
    eye = as_point3(eye, "eye")
    center = as_point3(center, "center")
    up = as_point3(up, "up")
    with np.errstate(over="ignore", invalid="ignore"):
        forward = center - eye
    if not np.isfinite(forward).all():
        raise GlinterpError(f"gluLookAt: center - eye overflows float64 (eye {tuple(eye.tolist())}, "
                            f"center {tuple(center.tolist())})")
    distance = _norm(forward)
    if _coincide(eye, center, forward, distance):
        raise GlinterpError(f"gluLookAt: eye and center must differ by more than {_DEGENERATE:g} of "
                            f"their size, got eye {tuple(eye.tolist())} and center {tuple(center.tolist())}")
    forward = _unit(forward, distance)
    if not up.any():
        raise GlinterpError("gluLookAt: up must be non-zero, got (0, 0, 0)")
    side = np.cross(forward, _in_plain_range(up))
    side_norm = _norm(side)
    if side_norm <= _DEGENERATE * _norm(_in_plain_range(up)):
        raise GlinterpError(f"gluLookAt: up {tuple(up.tolist())} must not be parallel to the view "
                            f"direction center - eye = {tuple((center - eye).tolist())}")
    side = _unit(side, side_norm)
    true_up = np.cross(side, forward)
    out = np.eye(4)
    out[0, :3], out[1, :3], out[2, :3] = side, true_up, -forward
    with np.errstate(over="ignore", invalid="ignore"):
        out[:3, 3] = -out[:3, :3] @ eye
    if not np.isfinite(out).all():
        raise GlinterpError(f"gluLookAt: eye {tuple(eye.tolist())} is too large: the view's translation "
                            "-R eye overflows float64")
    return out


def to_gl(M: ArrayLike, dtype: DTypeLike = np.float64) -> NDArray[np.floating]:
    """Matrices in OpenGL's column-major order, ready for ``glLoadMatrixd`` or a uniform.

    Parameters
    ----------
    M : array_like, shape (..., 4, 4)
    dtype : {np.float64, np.float32}, optional
        ``np.float32`` for GPU upload (moderngl uniforms, instance buffers).

    Returns
    -------
    ndarray, shape (..., 16), C-contiguous
        Row ``k`` holds ``M[k].T.ravel()``: the first four entries are column 0.

    Raises
    ------
    TypeError
        If ``M`` holds non-numbers or ``dtype`` is not a dtype.
    GlinterpError
        If ``M`` is not (..., 4, 4) or not finite, ``dtype`` is another dtype
        than float32 or float64, or an entry overflows float32.

    Examples
    --------
    >>> to_gl(translation(1, 2, 3))
    array([1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0., 1., 2., 3., 1.])
    """
    M = as_float_array(M, "M", (4, 4))
    dtype = as_gl_dtype(dtype)
    with np.errstate(over="ignore"):
        out = np.ascontiguousarray(np.swapaxes(M, -1, -2), dtype=dtype).reshape(M.shape[:-2] + (16,))
    if dtype != np.float64 and not np.isfinite(out).all():
        raise GlinterpError(f"M has entries beyond the float32 range (max |M| = "
                            f"{np.abs(M).max():.3g}): they overflow in to_gl(M, dtype=float32)")
    return out


def from_gl(array: ArrayLike) -> Matrix:
    """Inverse of :func:`to_gl`: (..., 16) column-major -> (..., 4, 4) float64.

    Parameters
    ----------
    array : array_like, shape (..., 16)
        Column-major matrices, e.g. from ``glGetDoublev(GL_MODELVIEW_MATRIX)``.

    Returns
    -------
    ndarray, shape (..., 4, 4)
        Math convention: ``M[i, j] = array[4 j + i]``.

    Raises
    ------
    TypeError
        If ``array`` holds non-numbers.
    GlinterpError
        If it is not (..., 16) or not finite.

    Examples
    --------
    >>> from_gl([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 7, 8, 9, 1])[:3, 3]
    array([7., 8., 9.])
    """
    array = as_float_array(array, "array", (16,))
    return np.swapaxes(array.reshape(array.shape[:-1] + (4, 4)), -1, -2).copy()


def _coincide(eye, center, forward, distance):
    """Whether ``|center - eye| <= _DEGENERATE * max(|eye|, |center|)``: the view
    direction is then rounding noise. Sizes are compared after scaling by the
    largest entry, so eyes near 1e308 compare right."""
    scale = max(np.abs(eye).max(), np.abs(center).max())
    if scale <= _PLAIN_RANGE[1]:
        return distance <= _DEGENERATE * max(np.linalg.norm(eye), np.linalg.norm(center))
    return _norm(forward / scale) <= _DEGENERATE * max(_norm(eye / scale), _norm(center / scale))


def _in_plain_range(v):
    """``v`` itself when its largest entry is in _PLAIN_RANGE, else ``v`` divided
    by its largest entry (same direction, length in [1, sqrt 3])."""
    scale = np.abs(v).max()
    if _PLAIN_RANGE[0] <= scale <= _PLAIN_RANGE[1] or scale == 0.0:
        return v
    return v / scale


def _norm(v):
    """|v| without overflow or underflow of the squares (inf only if |v| is)."""
    scale = np.abs(v).max()
    if _PLAIN_RANGE[0] <= scale <= _PLAIN_RANGE[1] or scale == 0.0:
        return np.linalg.norm(v)
    with np.errstate(over="ignore"):
        return scale * np.linalg.norm(v / scale)


def _unit(v, length=None):
    """``v / |v|``; a vector already of plain size is divided by ``length``
    (or its norm) directly, as before, so ordinary input keeps its bits."""
    scale = np.abs(v).max()
    if _PLAIN_RANGE[0] <= scale <= _PLAIN_RANGE[1]:
        return v / (np.linalg.norm(v) if length is None else length)
    scaled = v / scale
    return scaled / np.linalg.norm(scaled)
