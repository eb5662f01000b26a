"""Drop-in OpenGL-style functions acting on a *current interpolator*.

OpenGL keeps a current context and its calls act on it; this module keeps a
current :class:`~glinterp.Interpolator` and its functions act on that, so a
PyOpenGL program is ported by renaming calls::

    from glinterp.gl import *

    new_interpolator("natural")            # create one and make it current
    ILoadIdentity()
    IglTranslated(4, 0, 5.5)               # was glTranslated(4, 0, 5.5)
    IglRotated(120, 1, 0, 0)               # was glRotated(120, 1, 0, 0)
    IPushMatrix()                          # records the key
    ...
    IglMultInterpolated(t)                 # where glTranslated/glRotated applied it

Choosing the current interpolator is explicit: :func:`new_interpolator`
creates one and makes it current, :func:`make_current` switches to an existing
one, :func:`using` switches for a ``with`` block, :func:`current` returns it.
Calling a GL-style function with no current interpolator raises
:class:`NoCurrentInterpolatorError` saying how to create one. The current
interpolator is one per process (not per thread).

Every GL-style function also takes ``interp=``, an explicit interpolator to
act on instead of the current one, so a frame that draws several objects
needs no switching: ``IgluLookAt(t, interp=camera)``,
``IglMultInterpolated(t, interp=cube)``. ``from glinterp.gl import *``
imports only the GL-style names of ``__all__``; ``current``, ``using`` and
``apply_interpolated`` are imported by name.

Applying to a live legacy context: :func:`IgluLookAt` with one number ``t`` and
:func:`IglMultInterpolated` multiply the current GL matrix (of whatever
``glMatrixMode`` is active) by the interpolated matrix with ``glMultMatrixd``,
exactly where ``gluLookAt``/``glTranslated``/``glRotated`` applied their own,
when PyOpenGL (the ``glinterp[pyopengl]`` extra) is installed. PyOpenGL is
imported lazily, only then; the core library never needs it. Without PyOpenGL,
or with ``apply=False``, they only return the 4x4 matrix. For modern code,
:func:`column_major` and :func:`getGLInterpolation` give column-major arrays
for ``glUniformMatrix4fv``/moderngl uniforms.

Precision: the matrices are float64, but a GL implementation may keep its
matrix stack in float32 (Mesa does), so what ``glGetDoublev`` reads back agrees
to about 1e-6 relative to the matrix's largest entry, not to 1e-15.
"""

import contextlib

import numpy as np
from numpy.typing import ArrayLike, DTypeLike

from ._checks import as_gl_dtype, as_scalar
from .glmatrix import to_gl
from .interpolator import Interpolator

# What `from glinterp.gl import *` brings into a ported program: the GL-style
# names only. The generic ones (current, using, apply_interpolated) are
# importable explicitly but would shadow common names in the program.
__all__ = [
    # creating and choosing the current interpolator (as glXMakeCurrent)
    "new_interpolator", "make_current",
    # the paper's calls, forwarded to the current (or the given) interpolator
    "ILoadIdentity", "IglTranslated", "IglRotated", "IPushMatrix", "IgluLookAt",
    "inputdata", "getGLInterpolation",
    # applying the interpolated matrix, and modern (uniform) output
    "IglMultInterpolated", "column_major",
    # errors
    "NoCurrentInterpolatorError", "GLContextError",
]

_CREATE_HINT = ("create one with glinterp.gl.new_interpolator(method='natural') "
                "or select one with glinterp.gl.make_current(interp)")


class NoCurrentInterpolatorError(RuntimeError):
    """A GL-style function was called before any interpolator was made current.

    Examples
    --------
    >>> from glinterp import gl
    >>> issubclass(gl.NoCurrentInterpolatorError, RuntimeError)
    True
    """


class GLContextError(RuntimeError):
    """The interpolated matrix could not be applied to OpenGL: PyOpenGL could not
    load, no GL context is current, or the current context has no fixed-function
    matrix stack (a core profile).

    Examples
    --------
    >>> from glinterp import gl
    >>> issubclass(gl.GLContextError, RuntimeError)
    True
    """


_current = None


# ----------------------------------------------------------------------
# Choosing the current interpolator.

def new_interpolator(method: str = "natural", **settings) -> Interpolator:
    """Create an :class:`~glinterp.Interpolator`, make it current and return it.

    Parameters
    ----------
    method : {"natural", "cardinal", "bezier", "geodesic"}
    **settings
        ``W``, ``tension``, ``interpolate_inverse``, ``keys``, ``times``,
        ``from_look_at``: keyword-only, as for :class:`~glinterp.Interpolator`.

    Returns
    -------
    Interpolator
        The new current interpolator.

    Raises
    ------
    TypeError, GlinterpError
        As :class:`~glinterp.Interpolator`.

    Examples
    --------
    >>> from glinterp import gl
    >>> gl.new_interpolator("geodesic") is gl.current()
    True
    """
    return make_current(Interpolator(method, **settings))


def make_current(interp: Interpolator | None) -> Interpolator | None:
    """Make ``interp`` the interpolator the GL-style functions act on; return it.

    ``make_current(None)`` clears it, like ``glXMakeCurrent(dpy, None, None)``.

    Parameters
    ----------
    interp : Interpolator or None

    Returns
    -------
    Interpolator or None
        ``interp``.

    Raises
    ------
    TypeError
        ``interp`` is neither an Interpolator nor None.

    Examples
    --------
    >>> from glinterp import Interpolator, gl
    >>> camera = gl.make_current(Interpolator("natural"))
    >>> gl.current() is camera
    True
    """
    global _current
    if interp is not None and not isinstance(interp, Interpolator):
        raise TypeError(f"make_current(interp): interp must be a glinterp.Interpolator or None, "
                        f"got {type(interp).__name__}")
    _current = interp
    return interp


def current() -> Interpolator:
    """The current interpolator.

    Returns
    -------
    Interpolator

    Raises
    ------
    NoCurrentInterpolatorError
        If none was made current, with how to create one.

    Examples
    --------
    >>> from glinterp import gl
    >>> _ = gl.make_current(None)
    >>> gl.current()
    Traceback (most recent call last):
    ...
    glinterp.gl.NoCurrentInterpolatorError: no current interpolator: create one with ...
    """
    if _current is None:
        raise NoCurrentInterpolatorError(f"no current interpolator: {_CREATE_HINT}")
    return _current


@contextlib.contextmanager
def using(interp: Interpolator | None):
    """``with using(camera): IgluLookAt(t)``: make ``interp`` current for the
    block, then restore the previous one (even if the block raises).

    Parameters
    ----------
    interp : Interpolator or None

    Returns
    -------
    context manager
        Yields ``interp``.

    Raises
    ------
    TypeError
        ``interp`` is neither an Interpolator nor None.

    Examples
    --------
    >>> from glinterp import Interpolator, gl
    >>> outer = gl.make_current(Interpolator())
    >>> with gl.using(Interpolator("bezier")) as inner:
    ...     gl.current().method
    'bezier'
    >>> gl.current() is outer
    True
    """
    previous = _current
    make_current(interp)
    try:
        yield interp
    finally:
        make_current(previous)


def _target(interp: Interpolator | None) -> Interpolator:
    """``interp`` if given (an Interpolator, else TypeError), else the current one."""
    if interp is None:
        return current()
    if not isinstance(interp, Interpolator):
        raise TypeError(f"interp must be a glinterp.Interpolator or None (the current one), "
                        f"got {type(interp).__name__}")
    return interp


# ----------------------------------------------------------------------
# The paper's calls on the current interpolator (or on interp=). Explicit
# signatures (not *args passthrough) so Python's own TypeError names these
# functions; the Interpolator methods raise the TypeErrors naming the OpenGL
# signatures.

def ILoadIdentity(*, interp: Interpolator | None = None) -> None:
    """Reset the current interpolator's active matrix (like ``glLoadIdentity``).

    Parameters
    ----------
    interp : Interpolator, optional
        Act on this interpolator instead of the current one (then none
        needs to be current); a TypeError if it is not an Interpolator.

    Returns
    -------
    None

    Raises
    ------
    NoCurrentInterpolatorError
        No current interpolator.

    Examples
    --------
    >>> from glinterp import gl
    >>> interp = gl.new_interpolator()
    >>> gl.IglTranslated(1, 0, 0); gl.ILoadIdentity()
    >>> interp.active[0, 3]
    np.float64(0.0)
    """
    _target(interp).ILoadIdentity()


def IglTranslated(*args: float, interp: Interpolator | None = None) -> None:
    """``IglTranslated(x, y, z)``: C <- C . T(x, y, z) on the current
    interpolator's active matrix, exactly as ``glTranslated``. Records only;
    nothing is sent to OpenGL.

    Parameters
    ----------
    *args : float
        ``x, y, z``.
    interp : Interpolator, optional
        Act on this interpolator instead of the current one (then none
        needs to be current); a TypeError if it is not an Interpolator.

    Returns
    -------
    None

    Raises
    ------
    NoCurrentInterpolatorError, TypeError, GlinterpError
        As :meth:`glinterp.Interpolator.IglTranslated`.

    Examples
    --------
    >>> from glinterp import gl
    >>> interp = gl.new_interpolator()
    >>> gl.IglTranslated(1, 2, 3)
    >>> interp.active[:3, 3].tolist()
    [1.0, 2.0, 3.0]
    """
    _target(interp).IglTranslated(*args)


def IglRotated(*args: float, interp: Interpolator | None = None) -> None:
    """``IglRotated(angle, x, y, z)``: C <- C . R(angle in degrees, axis), exactly
    as ``glRotated`` (the axis is normalized; a zero axis is an error). Records
    only; nothing is sent to OpenGL.

    Parameters
    ----------
    *args : float
        ``angle, x, y, z``.
    interp : Interpolator, optional
        Act on this interpolator instead of the current one (then none
        needs to be current); a TypeError if it is not an Interpolator.

    Returns
    -------
    None

    Raises
    ------
    NoCurrentInterpolatorError, TypeError, GlinterpError
        As :meth:`glinterp.Interpolator.IglRotated`.

    Examples
    --------
    >>> from glinterp import gl
    >>> interp = gl.new_interpolator()
    >>> gl.IglRotated(180, 0, 0, 1)
    >>> interp.active[0, 0].round(12)
    np.float64(-1.0)
    """
    _target(interp).IglRotated(*args)


def IPushMatrix(time: float | None = None, *, interp: Interpolator | None = None) -> None:
    """Append the active matrix to the current interpolator as a keyframe
    (unlike ``glPushMatrix``, which saves it on the GL stack).

    Parameters
    ----------
    time : float, optional
        The key's time; give every key a time or none, strictly increasing.
    interp : Interpolator, optional
        Act on this interpolator instead of the current one (then none
        needs to be current); a TypeError if it is not an Interpolator.

    Returns
    -------
    None

    Raises
    ------
    NoCurrentInterpolatorError, TypeError, GlinterpError
        As :meth:`glinterp.Interpolator.IPushMatrix`.

    Examples
    --------
    >>> from glinterp import gl
    >>> interp = gl.new_interpolator()
    >>> gl.IPushMatrix()
    >>> len(interp)
    1
    """
    _target(interp).IPushMatrix(time=time)


def IgluLookAt(*args: float, time: float | None = None, apply: bool | None = None,
               interp: Interpolator | None = None) -> np.ndarray | None:
    """Add a ``gluLookAt`` key, or apply the interpolated view where ``gluLookAt`` was.

    ``IgluLookAt(eyeX, eyeY, eyeZ, centerX, centerY, centerZ, upX, upY, upZ)``
    appends GLU's view matrix to the current interpolator as a key (``time``
    optional); nothing is sent to OpenGL and ``None`` is returned.

    ``IgluLookAt(t)`` evaluates the current interpolator at ``t`` and, like
    ``gluLookAt``, multiplies the current GL matrix by it with
    ``glMultMatrixd`` (see :func:`IglMultInterpolated` for ``apply``). Without
    PyOpenGL installed it only returns the matrix.

    Parameters
    ----------
    *args : float
        Nine numbers (a key) or one (``t``).
    time : float, optional
        The new key's time (only with nine numbers).
    apply : bool or None
        As for :func:`IglMultInterpolated` (only with ``t``).
    interp : Interpolator, optional
        Act on this interpolator instead of the current one (then none
        needs to be current); a TypeError if it is not an Interpolator.

    Returns
    -------
    ndarray, shape (4, 4) or None
        The interpolated view matrix at ``t`` (math convention, float64), or
        None when a key was added.

    Raises
    ------
    TypeError
        Wrong number of arguments or non-numeric ones, naming the signature.
    GLContextError
        PyOpenGL is installed but no GL context is current (or it is a core
        profile without ``glMultMatrixd``); pass ``apply=False`` to only get
        the matrix.

    Examples
    --------
    >>> from glinterp import gl
    >>> camera = gl.new_interpolator()
    >>> gl.IgluLookAt(0, 0, 5, 0, 0, 0, 0, 1, 0)
    >>> gl.IgluLookAt(0, 0, 7, 0, 0, 0, 0, 1, 0)
    >>> gl.IgluLookAt(1.0, apply=False)[2, 3]
    np.float64(-7.0)
    """
    interp = _target(interp)
    if len(args) != 1:
        if apply is not None:
            raise TypeError("IgluLookAt(eyeX, eyeY, eyeZ, centerX, centerY, centerZ, upX, upY, upZ) "
                            "adds a key; apply= is only for IgluLookAt(t)")
        interp.IgluLookAt(*args, time=time)
        return None
    matrix = interp.IgluLookAt(*args, time=time)
    _maybe_apply(matrix, apply, "IgluLookAt(t)")
    return matrix


def IglMultInterpolated(t: float, apply: bool | None = None, *,
                        interp: Interpolator | None = None) -> np.ndarray:
    """Apply the current interpolator's matrix at ``t`` where the keyed calls applied theirs.

    The object equivalent of ``IgluLookAt(t)``: put it where the original
    program called ``glTranslated``/``glRotated`` (usually between
    ``glPushMatrix`` and ``glPopMatrix``). It multiplies the current GL matrix
    C <- C . M(t) with ``glMultMatrixd`` (column-major), as those calls did.

    Parameters
    ----------
    t : float
        The curve parameter, inside the current interpolator's ``domain``.
    apply : bool or None
        None (default): apply when PyOpenGL is installed, else only return the
        matrix. True: apply, PyOpenGL required. False: only return the matrix.
    interp : Interpolator, optional
        Act on this interpolator instead of the current one (then none
        needs to be current); a TypeError if it is not an Interpolator.

    Returns
    -------
    ndarray, shape (4, 4)
        The interpolated matrix at ``t`` (math convention, float64).

    Raises
    ------
    GLContextError
        Applying was asked for (or PyOpenGL is installed) but PyOpenGL cannot
        load, no GL context is current, or it has no fixed-function matrices.
    TypeError
        ``t`` not a number, ``apply`` not a bool or None.
    GlinterpError
        ``t`` non-finite or outside the domain.

    Examples
    --------
    >>> from glinterp import gl, paper_interpolator
    >>> _ = gl.make_current(paper_interpolator())
    >>> gl.IglMultInterpolated(0.0, apply=False)[:3, 3].tolist()
    [4.0, 0.0, 5.5]
    >>> gl.IglMultInterpolated(1.0, apply=False, interp=paper_interpolator())[:3, 3].round(12).tolist()
    [0.0, 4.0, 5.5]
    """
    interp = _target(interp)
    matrix = interp(_gl_parameter(t, "IglMultInterpolated(t)"))
    _maybe_apply(matrix, apply, "IglMultInterpolated(t)")
    return matrix


#: snake_case alias of :func:`IglMultInterpolated`.
apply_interpolated = IglMultInterpolated


def inputdata(M: ArrayLike, *, time: float | None = None, project: bool = False,
              interp: Interpolator | None = None) -> None:
    """Append a 4x4 rigid transform (math convention) to the current interpolator
    as a keyframe; see :meth:`glinterp.Interpolator.inputdata`.

    Parameters
    ----------
    M : array_like, shape (4, 4)
    time : float, optional
    project : bool
    interp : Interpolator, optional
        Act on this interpolator instead of the current one (then none
        needs to be current); a TypeError if it is not an Interpolator.

    Returns
    -------
    None

    Raises
    ------
    NoCurrentInterpolatorError
        No current interpolator.
    TypeError, GlinterpError
        As :meth:`glinterp.Interpolator.inputdata`.

    Examples
    --------
    >>> import numpy as np
    >>> from glinterp import gl
    >>> interp = gl.new_interpolator("natural")
    >>> gl.inputdata(np.eye(4))
    >>> len(interp)
    1
    """
    _target(interp).inputdata(M, time=time, project=project)


def getGLInterpolation(n: int, *, dtype: DTypeLike = np.float64, workers: int = 1,
                       interp: Interpolator | None = None) -> np.ndarray:
    """``n`` samples of the current interpolator, shape (n, 16), column-major:
    row k is ready for ``glLoadMatrixd``/``glMultMatrixd`` or a uniform
    (``dtype=np.float32`` for GPU upload).

    Parameters
    ----------
    n : int
    dtype : {numpy.float64, numpy.float32}
    workers : int
        Threads (-1: every core), as :meth:`glinterp.Interpolator.getGLInterpolation`.
    interp : Interpolator, optional
        Act on this interpolator instead of the current one (then none
        needs to be current); a TypeError if it is not an Interpolator.

    Returns
    -------
    ndarray, shape (n, 16)

    Raises
    ------
    NoCurrentInterpolatorError
        No current interpolator.
    TypeError, GlinterpError
        As :meth:`glinterp.Interpolator.getGLInterpolation`.

    Examples
    --------
    >>> from glinterp import gl, paper_interpolator
    >>> _ = gl.make_current(paper_interpolator())
    >>> gl.getGLInterpolation(11).shape
    (11, 16)
    """
    return _target(interp).getGLInterpolation(n, dtype=dtype, workers=workers)


def column_major(t: float, dtype: DTypeLike = np.float32, *,
                 interp: Interpolator | None = None) -> np.ndarray:
    """The current interpolator's matrix at ``t`` as 16 column-major numbers.

    What ``glUniformMatrix4fv(loc, 1, GL_FALSE, ...)`` and a moderngl ``mat4``
    uniform (``prog["model"].write(column_major(t))``) expect.

    Parameters
    ----------
    t : float
        Inside the current interpolator's domain.
    dtype : {numpy.float32, numpy.float64}
    interp : Interpolator, optional
        Act on this interpolator instead of the current one (then none
        needs to be current); a TypeError if it is not an Interpolator.

    Returns
    -------
    ndarray, shape (16,)

    Raises
    ------
    NoCurrentInterpolatorError
        No current interpolator.
    TypeError, GlinterpError
        A bad ``t`` or ``dtype``.

    Examples
    --------
    >>> from glinterp import gl, paper_interpolator
    >>> _ = gl.make_current(paper_interpolator())
    >>> gl.column_major(0.0)[12:].tolist()
    [4.0, 0.0, 5.5, 1.0]
    """
    matrix = _target(interp)(_gl_parameter(t, "column_major(t)"))
    return to_gl(matrix, dtype=as_gl_dtype(dtype, "column_major(t): dtype"))


# ----------------------------------------------------------------------
# Applying to OpenGL (PyOpenGL imported lazily, only here).

def _gl_parameter(t, signature):
    """``t`` as a float: TypeError for a non-number, GlinterpError if not finite,
    both naming ``signature``."""
    return as_scalar(t, f"{signature}: t")


def _maybe_apply(matrix, apply, call):
    if apply is not None and not isinstance(apply, (bool, np.bool_)):
        raise TypeError(f"{call}: apply must be True, False or None, got {type(apply).__name__} {apply!r}")
    if apply is not None and not apply:
        return
    gl = _pyopengl()
    if gl is None:
        if apply:
            raise GLContextError(f"{call} with apply=True needs PyOpenGL: "
                                 "pip install 'glinterp[pyopengl]'")
        return
    _mult_matrix(gl, matrix, call)


def _pyopengl():
    """PyOpenGL's ``OpenGL.GL`` and ``OpenGL.platform``, or None if not installed."""
    try:
        import OpenGL  # noqa: F401  (only to tell "not installed" from "broken")
    except ImportError:
        return None
    try:
        from OpenGL import GL, platform
        from OpenGL.error import GLError
    except Exception as exc:  # installed, but no usable libGL/libEGL
        raise GLContextError(f"PyOpenGL is installed but could not load its GL platform ({exc}); "
                             "pass apply=False to only get the matrix") from exc
    return GL, platform, GLError


def _current_gl_context(platform):
    """The opaque current-context handle of PyOpenGL's platform (GLX, EGL, WGL...), or None."""
    try:
        return platform.PLATFORM.GetCurrentContext()
    except Exception as exc:  # a platform without the query
        raise GLContextError(f"cannot tell whether a GL context is current on PyOpenGL's "
                             f"platform {type(platform.PLATFORM).__name__} ({exc})") from exc


def _mult_matrix(gl, matrix, call):
    GL, platform, GLError = gl
    # Calling GL with nothing current can crash the process inside the driver:
    # ask the window-system layer first.
    if not _current_gl_context(platform):
        raise GLContextError(
            f"{call}: no OpenGL context is current on PyOpenGL's {type(platform.PLATFORM).__name__} "
            "(create a window/context and make it current first; if your context is EGL, set "
            "PYOPENGL_PLATFORM=egl before importing OpenGL), or pass apply=False to only get the matrix")
    if _core_profile(GL, GLError):
        raise GLContextError(
            f"{call}: the current context is a core profile, which has no fixed-function matrix "
            "stack; in modern code upload column_major(t) as a uniform, or pass apply=False")
    try:
        GL.glMultMatrixd(to_gl(matrix, np.float64))
    except GLError as exc:
        raise GLContextError(
            f"{call}: glMultMatrixd failed ({exc.description!r}): the current context has no "
            "fixed-function matrix stack (a core profile?); in modern code upload "
            "column_major(t) as a uniform, or pass apply=False") from exc


def _core_profile(GL, GLError):
    """Whether the current context is a core profile (OpenGL 3.2 and later; older contexts
    have no profile and fail the query). Asked before glMultMatrixd: through PyOpenGL 4's
    GLVND dispatch that call is a silent no-op in a core profile, with no GL error to catch
    (PyOpenGL 3 raised GL_INVALID_OPERATION)."""
    try:
        mask = GL.glGetIntegerv(GL.GL_CONTEXT_PROFILE_MASK)
    except GLError:
        return False
    return bool(int(np.asarray(mask).ravel()[0]) & GL.GL_CONTEXT_CORE_PROFILE_BIT)
