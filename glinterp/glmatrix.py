"""Matrices exactly as OpenGL's fixed-function calls and GLU build them.

All results are float64 4x4 in the math convention (column vectors,
``M @ [x, y, z, 1]``); :func:`to_gl` and :func:`from_gl` convert to and from
OpenGL's column-major 16-element layout (what ``glLoadMatrixd`` reads and
``glGetDoublev(GL_MODELVIEW_MATRIX)`` writes).

References: the OpenGL 2.1 specification, section 2.11.2 (glRotate,
glTranslate); the GLU 1.3 specification, section 4.1 and SGI's reference
implementation of ``gluLookAt`` (libGLU ``project.c``).
"""

import numpy as np

from ._checks import as_float_array, as_scalar
from .errors import GlinterpError

__all__ = ["translation", "rotation", "look_at", "to_gl", "from_gl"]

# gluLookAt divides by |center - eye| and |forward x up|: below these relative
# sizes the view is undefined and the result would be noise, not a matrix.
_DEGENERATE = 1e-12


def translation(x, y, z):
    """The matrix ``glTranslated(x, y, z)`` multiplies onto the current matrix.

    Returns
    -------
    ndarray, shape (4, 4)
        ``[[I, (x, y, z)], [0, 1]]``.
    """
    out = np.eye(4)
    out[:3, 3] = [as_scalar(x, "x"), as_scalar(y, "y"), as_scalar(z, "z")]
    return out


def rotation(angle, x, y, z):
    """The matrix ``glRotated(angle, x, y, z)`` multiplies onto the current matrix.

    Parameters
    ----------
    angle : float
        Degrees, counter-clockwise about the axis (right-hand rule).
    x, y, z : float
        Axis; normalized here, as OpenGL does. A zero axis is an error
        (OpenGL leaves it undefined).

    Returns
    -------
    ndarray, shape (4, 4)
        ``R = a a^T (1 - c) + c I + s hat(a)`` with ``c = cos(angle)``,
        ``s = sin(angle)``, ``a`` the unit axis (OpenGL 2.1 spec, 2.11.2).
    """
    angle = as_scalar(angle, "angle")
    axis = np.array([as_scalar(x, "x"), as_scalar(y, "y"), as_scalar(z, "z")])
    norm = np.linalg.norm(axis)
    if norm == 0.0 or not np.isfinite(norm):
        raise GlinterpError(f"rotation axis (x, y, z) must be non-zero and finite, got {tuple(axis.tolist())}")
    a = axis / norm
    radians = np.deg2rad(angle)
    c, s = np.cos(radians), np.sin(radians)
    skew = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    out = np.eye(4)
    out[:3, :3] = (1 - c) * np.outer(a, a) + c * np.eye(3) + s * skew
    return out


def look_at(eye, center, up):
    """The view matrix ``gluLookAt(*eye, *center, *up)`` multiplies onto the current matrix.

    Parameters
    ----------
    eye, center, up : array_like, shape (3,)
        Camera position, the point it looks at, and the up direction.

    Returns
    -------
    ndarray, shape (4, 4)
        ``[[s, 0], [u, 0], [-f, 0], [0, 0, 0, 1]] @ translation(-eye)`` with
        ``f = (center - eye) / |center - eye|``, ``s = f x up / |f x up|``,
        ``u = s x f`` (GLU 1.3, 4.1). The world moves so that the camera sits at
        the origin looking down -z.

    Raises
    ------
    GlinterpError
        If eye == center or up is parallel to the view direction.
    """
    eye = _point(eye, "eye")
    center = _point(center, "center")
    up = _point(up, "up")
    forward = center - eye
    distance = np.linalg.norm(forward)
    if distance <= _DEGENERATE * max(np.linalg.norm(eye), np.linalg.norm(center), 1.0):
        raise GlinterpError(f"gluLookAt: eye and center must differ, both are {tuple(eye.tolist())}")
    forward /= distance
    up_norm = np.linalg.norm(up)
    if up_norm == 0.0:
        raise GlinterpError("gluLookAt: up must be non-zero, got (0, 0, 0)")
    side = np.cross(forward, up)
    side_norm = np.linalg.norm(side)
    if side_norm <= _DEGENERATE * up_norm:
        raise GlinterpError(f"gluLookAt: up {tuple(up.tolist())} must not be parallel to the view "
                            f"direction center - eye = {tuple((center - eye).tolist())}")
    side /= side_norm
    true_up = np.cross(side, forward)
    out = np.eye(4)
    out[0, :3], out[1, :3], out[2, :3] = side, true_up, -forward
    out[:3, 3] = -out[:3, :3] @ eye
    return out


def to_gl(M, dtype=np.float64):
    """Matrices in OpenGL's column-major order, ready for ``glLoadMatrixd`` or a uniform.

    Parameters
    ----------
    M : array_like, shape (..., 4, 4)
    dtype : numpy dtype, optional
        ``np.float32`` for GPU upload (moderngl uniforms, instance buffers).

    Returns
    -------
    ndarray, shape (..., 16), C-contiguous
        Row ``k`` holds ``M[k].T.ravel()``: the first four entries are column 0.
    """
    M = as_float_array(M, "M", (4, 4))
    return np.ascontiguousarray(np.swapaxes(M, -1, -2), dtype=dtype).reshape(M.shape[:-2] + (16,))


def from_gl(array):
    """Inverse of :func:`to_gl`: (..., 16) column-major -> (..., 4, 4) float64."""
    array = as_float_array(array, "array", (16,))
    return np.swapaxes(array.reshape(array.shape[:-1] + (4, 4)), -1, -2).copy()


def _point(value, name):
    array = as_float_array(value, name)
    if array.shape != (3,):
        raise GlinterpError(f"{name} must be 3 numbers (x, y, z), got shape {array.shape}")
    return array.copy()
