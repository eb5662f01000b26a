"""A headless OpenGL *compatibility-profile* context through EGL and PyOpenGL.

The fixed-function matrix stack (glMatrixMode, glRotated, gluLookAt,
glGetDoublev(GL_MODELVIEW_MATRIX)) only exists in a compatibility context;
moderngl's standalone contexts are core profile. Mesa gives a compatibility
context when ``eglBindAPI(EGL_OPENGL_API)`` is followed by ``eglCreateContext``
without a profile request.

PyOpenGL chooses its platform (GLX or EGL) once, when ``OpenGL`` is first
imported, so import this module before anything that imports OpenGL: it sets
``PYOPENGL_PLATFORM=egl`` unless the environment already chose one.

The context is made current only inside :meth:`CompatContext.current`, which
restores whatever EGL context was current before (the session's moderngl
context, for the screenshot tests that share the process).
"""

import contextlib
import ctypes
import os

os.environ.setdefault("PYOPENGL_PLATFORM", "egl")

# EGL_MESA_platform_surfaceless: a display needing no X server, no GPU device.
EGL_PLATFORM_SURFACELESS_MESA = 0x31DD


class ContextUnavailable(RuntimeError):
    """No compatibility context could be made; the message says why."""


class CompatContext:
    """A pbuffer-backed compatibility-profile context, ``width`` x ``height`` pixels."""

    def __init__(self, width=160, height=120):
        try:
            from OpenGL import EGL, platform
        except Exception as exc:
            raise ContextUnavailable(f"PyOpenGL's EGL platform does not load ({exc}); "
                                     "install libegl1 and libegl-mesa0") from exc
        # PyOpenGL 3 picks GLX or EGL once, when imported (EGLPlatform here); PyOpenGL 4's
        # LinuxPlatform serves both, asking each for the current context at run time.
        name = type(platform.PLATFORM).__name__
        if name != "EGLPlatform" and not (name == "LinuxPlatform" and getattr(platform.PLATFORM, "EGL", None)):
            raise ContextUnavailable(
                f"PyOpenGL was imported with the {type(platform.PLATFORM).__name__} platform before "
                "tests/legacy_gl.py could set PYOPENGL_PLATFORM=egl")
        self.EGL = EGL
        self.width, self.height = width, height
        self.display = self._initialized_display()
        config = self._pbuffer_config()
        self.surface = EGL.eglCreatePbufferSurface(
            self.display, config, _attribs(EGL.EGL_WIDTH, width, EGL.EGL_HEIGHT, height))
        if not EGL.eglBindAPI(EGL.EGL_OPENGL_API):
            raise ContextUnavailable("eglBindAPI(EGL_OPENGL_API) failed: no desktop OpenGL in this EGL")
        self.context = EGL.eglCreateContext(self.display, config, EGL.EGL_NO_CONTEXT, None)
        if not self.context:
            raise ContextUnavailable("eglCreateContext returned EGL_NO_CONTEXT")

    def _initialized_display(self):
        EGL = self.EGL
        errors = []
        for name, get in (("surfaceless", self._surfaceless_display),
                          ("default", lambda: EGL.eglGetDisplay(EGL.EGL_DEFAULT_DISPLAY))):
            try:
                display = get()
                major, minor = EGL.EGLint(), EGL.EGLint()
                if display and EGL.eglInitialize(display, ctypes.pointer(major), ctypes.pointer(minor)):
                    return display
                errors.append(f"{name}: eglInitialize failed")
            except Exception as exc:  # EGLError from PyOpenGL's error checking
                errors.append(f"{name}: {type(exc).__name__}")
        raise ContextUnavailable("no EGL display (" + "; ".join(errors) + "); install libegl-mesa0")

    def _surfaceless_display(self):
        from OpenGL.EGL.EXT.platform_base import eglGetPlatformDisplayEXT
        return eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, None, None)

    def _pbuffer_config(self):
        EGL = self.EGL
        wanted = _attribs(EGL.EGL_SURFACE_TYPE, EGL.EGL_PBUFFER_BIT,
                          EGL.EGL_RENDERABLE_TYPE, EGL.EGL_OPENGL_BIT,
                          EGL.EGL_RED_SIZE, 8, EGL.EGL_GREEN_SIZE, 8, EGL.EGL_BLUE_SIZE, 8,
                          EGL.EGL_DEPTH_SIZE, 24)
        config, count = EGL.EGLConfig(), EGL.EGLint()
        if not EGL.eglChooseConfig(self.display, wanted, ctypes.pointer(config), 1, ctypes.pointer(count)) \
                or count.value < 1:
            raise ContextUnavailable("no EGL config with an RGB8 + depth24 OpenGL pbuffer")
        return config

    @contextlib.contextmanager
    def current(self):
        """Make this context current for the block, then restore the previous one."""
        EGL = self.EGL
        previous = (EGL.eglGetCurrentDisplay(), EGL.eglGetCurrentSurface(EGL.EGL_DRAW),
                    EGL.eglGetCurrentSurface(EGL.EGL_READ), EGL.eglGetCurrentContext())
        if not EGL.eglMakeCurrent(self.display, self.surface, self.surface, self.context):
            raise ContextUnavailable("eglMakeCurrent failed on the compatibility context")
        try:
            yield self
        finally:
            if previous[3]:
                EGL.eglMakeCurrent(*previous)
            else:
                EGL.eglMakeCurrent(self.display, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE,
                                   EGL.EGL_NO_CONTEXT)

    @contextlib.contextmanager
    def nothing_current(self):
        """No context current for the block (restoring this one after)."""
        EGL = self.EGL
        EGL.eglMakeCurrent(self.display, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE, EGL.EGL_NO_CONTEXT)
        try:
            yield
        finally:
            EGL.eglMakeCurrent(self.display, self.surface, self.surface, self.context)

    def release(self):
        EGL = self.EGL
        EGL.eglDestroyContext(self.display, self.context)
        EGL.eglDestroySurface(self.display, self.surface)


def _attribs(*pairs):
    """An EGL_NONE-terminated EGLint attribute list."""
    from OpenGL import EGL
    values = list(pairs) + [EGL.EGL_NONE]
    return (EGL.EGLint * len(values))(*values)
