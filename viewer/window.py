"""The live viewer window, the window backend of the viewer app: glfw (OpenGL
3.3 core), keys and mouse mapped onto :class:`~glinterp.viewer.app.ViewerApp`,
live reloading of the SCENE file, and the event loop.

Every glfw callback is a plain method taking exactly what glfw passes
(``on_key(window, key, scancode, action, mods)`` ...), so a test can drive the
real window through the very same functions.
"""

import sys
import time
from datetime import datetime
from pathlib import Path

import glinterp

from .app import TENSION_STEP, ViewerApp, next_sample_count
from .dependencies import require
from .geometry import Settings
from .output import write_encoded
from .targets import ScreenTarget, check_framebuffer_size

__all__ = ["Viewer", "WindowUnavailable", "HELP"]

def _method_keys():
    """Key 1 is glinterp.METHODS[0], and so on: as many number keys as there are methods."""
    return {str(k + 1): method for k, method in enumerate(glinterp.METHODS[:9])}


def _help():
    methods = " / ".join(glinterp.METHODS[:9])
    numbers = " ".join(_method_keys())
    return f"""\
glinterp viewer keys
  mouse      left drag: orbit   right/middle drag: pan   wheel: zoom
  {numbers:<10} method {methods}   (M: next method)
  + -        more / fewer samples
  [ ]        cardinal tension down / up (by 0.1)
  space      play / pause the moving cube
  C          fly the camera along the scene's camera path (IgluLookAt keys)
  R          reset the view
  S          save a screenshot PNG
  W          write the shown curves (current method and tension) as keyframe JSON files
  H, F1      this help
  Esc, Q     quit
The title shows the method drawn (and why, if not the one chosen), the samples, the tension
and the first curve's acceleration cost (rotation and translation, as Interpolator.cost())."""


HELP = _help()
# The title bar is the viewer's only always-visible text, so it carries the keys too.
KEYS_SUMMARY = (f"keys: 1-{len(_method_keys())} method, +/- samples, [ ] tension, space play, C fly, "
                "R reset, S screenshot, W save keys, H: help")
MINIMIZED_WAIT_SECONDS = 0.25


class WindowUnavailable(RuntimeError):
    """No window could be opened (no display, no OpenGL 3.3); the message says why."""


class Viewer:
    """The window backend of :class:`~glinterp.viewer.app.ViewerApp`: one glfw window
    showing a scene, its events mapped onto the app, and the event loop.

    Parameters
    ----------
    scene : glinterp.viewer.scene.Scene
    settings : glinterp.viewer.geometry.Settings
    size : (width, height)
        Window size in screen coordinates.
    watcher : glinterp.viewer.scene.SceneWatcher, optional
        Polled every frame; a changed SCENE file replaces the scene (live mode).
    screenshot_dir : path-like, optional
        Where ``S`` saves (the current directory by default).
    visible : bool
        False opens a hidden window (tests on a real display).
    stream : file, optional
        Where the help and the key messages go (stdout by default).

    Raises
    ------
    WindowUnavailable
        If glfw cannot initialise or create an OpenGL 3.3 core window.
    glinterp.viewer.targets.FramebufferSizeError
        If the window is larger than its OpenGL context can draw.
    glinterp.viewer.scene.SceneError
        If the scene cannot be drawn.
    """

    def __init__(self, scene, settings=Settings(), size=(1024, 768), watcher=None,
                 screenshot_dir=None, visible=True, stream=None):
        glfw = self._glfw = require("glfw")
        moderngl = require("moderngl")
        self.stream = stream or sys.stdout
        self._egl = _ReleasedEGLContext()
        try:
            self.window = _open_window(glfw, size, visible)
        except WindowUnavailable:
            self._egl.restore()
            raise
        try:
            self.ctx = moderngl.create_context(require=330)
            self.app = ViewerApp(self.ctx, scene, settings)
        except Exception as exc:
            self._destroy_window()
            raise WindowUnavailable(f"the window has no usable OpenGL 3.3 core context ({exc})") from None
        self.target = ScreenTarget(self.ctx, glfw.get_framebuffer_size(self.window))
        try:
            check_framebuffer_size(self.ctx, self.target.size)
            self.app.update(self._aspect())   # a scene that cannot be drawn fails here
        except BaseException:
            self.app.release()
            self._destroy_window()
            raise
        self.watcher = watcher
        self.screenshot_dir = Path(screenshot_dir) if screenshot_dir is not None else Path.cwd()
        self.frames = 0
        self._drag = None          # (button, x, y) while a mouse button is held
        self._last_time = None
        self._title = None
        glfw.set_key_callback(self.window, self.on_key)
        glfw.set_mouse_button_callback(self.window, self.on_mouse_button)
        glfw.set_cursor_pos_callback(self.window, self.on_cursor_pos)
        glfw.set_scroll_callback(self.window, self.on_scroll)
        glfw.set_framebuffer_size_callback(self.window, self.on_framebuffer_size)
        self._update_title()

    def _aspect(self):
        width, height = self.target.size
        return width / height if width > 0 and height > 0 else 4 / 3

    def title(self):
        """The app's status, the live scene's state and the keys, as the window title shows them."""
        return f"{self.app.status()}{self._scene_state()} - {KEYS_SUMMARY}"

    def _scene_state(self):
        if self.watcher is None:
            return ""
        if self.watcher.loading:
            return " - loading the scene..."
        if self.watcher.problem:
            return f" - last edit not shown: {self.watcher.problem[:160]}"
        return ""

    def _update_title(self):
        title = self.title()
        if title != self._title:
            self._glfw.set_window_title(self.window, title)
            self._title = title

    # -- glfw callbacks ----------------------------------------------------------

    def on_key(self, window, key, scancode, action, mods):
        """glfw key callback: see :data:`HELP`."""
        glfw, app = self._glfw, self.app
        if action not in (glfw.PRESS, glfw.REPEAT):
            return
        pressed = action == glfw.PRESS
        methods = {}
        for number, method in _method_keys().items():
            methods[getattr(glfw, f"KEY_{number}")] = methods[getattr(glfw, f"KEY_KP_{number}")] = method
        if key in methods:
            app.change(method=methods[key])
        elif key == glfw.KEY_M:
            requested = app.requested_method
            index = glinterp.METHODS.index(requested) if requested in glinterp.METHODS else -1
            app.change(method=glinterp.METHODS[(index + 1) % len(glinterp.METHODS)])
        elif key in (glfw.KEY_EQUAL, glfw.KEY_KP_ADD):
            app.change(samples=next_sample_count(app.settings.samples, +1))
        elif key in (glfw.KEY_MINUS, glfw.KEY_KP_SUBTRACT):
            app.change(samples=next_sample_count(app.settings.samples, -1))
        elif key in (glfw.KEY_LEFT_BRACKET, glfw.KEY_RIGHT_BRACKET):
            step = TENSION_STEP if key == glfw.KEY_RIGHT_BRACKET else -TENSION_STEP
            app.change(tension=round(min(max(app.tension + step, -1.0), 1.0), 6))
        elif key == glfw.KEY_SPACE and pressed:
            app.toggle_play()
        elif key == glfw.KEY_C and pressed:
            if not app.toggle_flight():
                print("glinterp: this scene has no camera path: key an Interpolator with "
                      "IgluLookAt(eye..., center..., up...) to fly one", file=self.stream)
        elif key == glfw.KEY_R:
            app.home(self._aspect())
        elif key == glfw.KEY_S and pressed:
            if 0 in self.target.size:
                print("glinterp: the window is minimized: no screenshot", file=self.stream)
            else:
                print(f"glinterp: saved {self.save_screenshot()}", file=self.stream)
        elif key == glfw.KEY_W and pressed:
            self._save_keyframes()
        elif key in (glfw.KEY_H, glfw.KEY_F1) and pressed:
            print(HELP, file=self.stream)
        elif key in (glfw.KEY_ESCAPE, glfw.KEY_Q):
            glfw.set_window_should_close(window, True)
        self._update_title()

    def _save_keyframes(self):
        try:
            paths = self.app.save_keyframes(self.screenshot_dir)
        except glinterp.GlinterpError as exc:
            print(f"glinterp: cannot save the keyframes: {exc}", file=self.stream)
            return
        print(f"glinterp: saved {', '.join(map(str, paths))}", file=self.stream)

    def on_mouse_button(self, window, button, action, mods):
        """glfw mouse-button callback: a press starts a drag, a release ends it."""
        glfw = self._glfw
        if action == glfw.PRESS:
            x, y = glfw.get_cursor_pos(window)
            self._drag = (button, x, y)
        elif action == glfw.RELEASE:
            self._drag = None

    def on_cursor_pos(self, window, x, y):
        """glfw cursor callback: orbit (left drag) or pan (right/middle drag)."""
        if self._drag is None:
            return
        button, last_x, last_y = self._drag
        dx, dy = x - last_x, y - last_y
        self._drag = (button, x, y)
        if button == self._glfw.MOUSE_BUTTON_LEFT:
            self.app.camera.orbit(dx, dy)
        else:
            self.app.camera.pan(dx, dy, self._glfw.get_window_size(window)[1])
        self.app.flying = False
        self.app.camera_moved = True

    def on_scroll(self, window, dx, dy):
        """glfw scroll callback: zoom."""
        self.app.camera.zoom(dy)
        self.app.camera_moved = True

    def on_framebuffer_size(self, window, width, height):
        """glfw framebuffer-size callback: the picture follows; 0 x 0 (minimized) skips drawing."""
        self.target.size = (width, height)

    # -- the loop ----------------------------------------------------------------

    def frame(self, seconds=None):
        """One frame: live reload, animate, draw (re-sampled if needed), swap.

        Parameters
        ----------
        seconds : float, optional
            Time since the last frame (measured when not given).
        """
        now = time.monotonic()
        if seconds is None:
            seconds = 0.0 if self._last_time is None else now - self._last_time
        self._last_time = now
        if self.watcher is not None:
            scene = self.watcher.poll()
            if scene is not None:
                self.app.set_scene(scene)
        self.app.advance(seconds)
        if self.app.draw(self.target):
            self._glfw.swap_buffers(self.window)
        self._update_title()
        self.frames += 1

    def run(self, max_frames=None):
        """Run until the window is closed (or ``max_frames`` frames); returns 0."""
        glfw = self._glfw
        while not glfw.window_should_close(self.window):
            if max_frames is not None and self.frames >= max_frames:
                break
            if glfw.get_window_attrib(self.window, glfw.ICONIFIED):
                glfw.wait_events_timeout(MINIMIZED_WAIT_SECONDS)   # minimized: do not spin
                self._last_time = None
            else:
                glfw.poll_events()
            self.frame()
        return 0

    def screenshot(self):
        """Draw the current state and read it back, shape (height, width, 3) uint8, top row first."""
        return self.app.read(self.target)

    def save_screenshot(self, path=None):
        """Save :meth:`screenshot` as PNG (Pillow); returns the path."""
        image = require("PIL.Image")
        if path is None:
            stamp = datetime.now().strftime("%Y%m%d-%H%M%S-%f")
            path = self.screenshot_dir / f"glinterp-{stamp}.png"
        path = Path(path)
        pixels = self.screenshot()
        write_encoded(path, lambda stream: image.fromarray(pixels).save(stream, format="PNG"))
        return path

    def close(self):
        """Release the GL objects, the window and glfw (safe to call twice)."""
        if self.window is None:
            return
        self.app.release()
        self._destroy_window()

    def _destroy_window(self):
        self._glfw.destroy_window(self.window)
        self._glfw.terminate()
        self.window = None
        self._egl.restore()


class _ReleasedEGLContext:
    """Takes the caller's current EGL context off this thread while the window lives.

    With Mesa, glXMakeCurrent fails (BadAccess, an X error that aborts the
    process) while a standalone EGL context - e.g. from ``glinterp render``'s
    code or a test fixture - is current on the same thread. This releases it
    and :meth:`restore` makes it current again, so both can share a process.
    Does nothing when libEGL is not loaded or no EGL context is current.
    """

    def __init__(self):
        self._egl = self._saved = None
        try:
            import ctypes
            import os
            egl = ctypes.CDLL("libEGL.so.1", mode=getattr(os, "RTLD_NOLOAD", 0) | ctypes.RTLD_GLOBAL)
        except (OSError, AttributeError):
            return   # libEGL not loaded: nobody holds an EGL context
        for name in ("eglGetCurrentDisplay", "eglGetCurrentContext", "eglGetCurrentSurface"):
            getattr(egl, name).restype = ctypes.c_void_p
        egl.eglGetCurrentSurface.argtypes = [ctypes.c_int]
        egl.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
        egl.eglMakeCurrent.restype = ctypes.c_uint
        display, context = egl.eglGetCurrentDisplay(), egl.eglGetCurrentContext()
        if not display or not context:
            return
        draw, read = egl.eglGetCurrentSurface(0x3059), egl.eglGetCurrentSurface(0x305A)   # EGL_DRAW, EGL_READ
        if egl.eglMakeCurrent(display, None, None, None):
            self._egl, self._saved = egl, (display, draw, read, context)

    def restore(self):
        if self._saved is not None:
            self._egl.eglMakeCurrent(*self._saved)
            self._saved = None


def _open_window(glfw, size, visible):
    """An OpenGL 3.3 core, forward-compatible glfw window, made current."""
    import os
    if sys.platform.startswith("linux") and not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        raise WindowUnavailable("no display (DISPLAY and WAYLAND_DISPLAY are unset)")
    previous = glfw.ERROR_REPORTING
    glfw.ERROR_REPORTING = "raise"
    try:
        if not glfw.init():
            raise WindowUnavailable("glfw could not initialise")
        for hint, value in ((glfw.CONTEXT_VERSION_MAJOR, 3), (glfw.CONTEXT_VERSION_MINOR, 3),
                            (glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE),
                            (glfw.OPENGL_FORWARD_COMPAT, True), (glfw.SAMPLES, 4),
                            (glfw.VISIBLE, bool(visible))):
            glfw.window_hint(hint, value)
        window = glfw.create_window(int(size[0]), int(size[1]), "glinterp", None, None)
        if not window:
            glfw.terminate()
            raise WindowUnavailable("glfw could not create an OpenGL 3.3 core window")
        glfw.make_context_current(window)
        glfw.swap_interval(1)
        return window
    except glfw.GLFWError as exc:
        glfw.terminate()
        raise WindowUnavailable(f"glfw: {exc}") from None
    finally:
        glfw.ERROR_REPORTING = previous
