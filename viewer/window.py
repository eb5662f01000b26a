"""The live viewer window: glfw (OpenGL 3.3 core), the shared renderer, orbit
camera, keys, live reloading of the SCENE file.

Every glfw callback is a plain method taking exactly what glfw passes
(``on_key(window, key, scancode, action, mods)`` ...), so a test can drive the
real window through the very same functions.
"""

import dataclasses
import sys
import time
from datetime import datetime
from pathlib import Path

import numpy as np

import glinterp

from .camera import OrbitCamera, perspective_matrix
from .geometry import Settings, build_geometry
from .renderer import Renderer

__all__ = ["Viewer", "WindowUnavailable", "HELP"]

HELP = """\
glinterp viewer keys
  mouse      left drag: orbit   right/middle drag: pan   wheel: zoom
  1 2 3 4    method natural / cardinal / bezier / geodesic   (M: next method)
  + -        more / fewer samples
  [ ]        cardinal tension down / up (by 0.1)
  space      play / pause the moving cube
  C          fly the camera along the scene's camera path (IgluLookAt keys)
  R          reset the view
  S          save a screenshot PNG
  H, F1      this help
  Esc, Q     quit"""

# The title bar is the viewer's only always-visible text, so it carries the keys too.
KEYS_SUMMARY = ("keys: 1-4 method, +/- samples, [ ] tension, space play, C fly, "
                "R reset, S screenshot, H: help")

ANIMATION_SECONDS = 4.0      # one pass of the moving cube along the curve
FLIGHT_SECONDS = 6.0         # one flight along the camera path
TENSION_STEP = 0.1
MAX_SAMPLES = 1_000_000


class WindowUnavailable(RuntimeError):
    """No window could be opened (no display, no OpenGL 3.3); the message says why."""


def next_sample_count(samples, direction):
    """The sample count one ``+`` (direction 1) or ``-`` (-1) press away: steps of
    1 up to 20, then 25 % steps, so that thousands are a few presses away."""
    if direction > 0:
        return min(samples + 1 if samples < 20 else int(round(samples * 1.25)), MAX_SAMPLES)
    return max(samples - 1 if samples <= 20 else int(round(samples / 1.25)), 2)


class Viewer:
    """One glfw window showing a scene.

    Parameters
    ----------
    scene : viewer.scene.Scene
    settings : viewer.geometry.Settings
    size : (width, height)
        Window size in screen coordinates.
    watcher : viewer.scene.SceneWatcher, optional
        Polled every frame; a changed SCENE file replaces the scene (live mode).
    screenshot_dir : path-like, optional
        Where ``S`` saves (the current directory by default).
    visible : bool
        False opens a hidden window (tests on a real display).

    Raises
    ------
    WindowUnavailable
        If glfw cannot initialise or create an OpenGL 3.3 core window.
    """

    def __init__(self, scene, settings=Settings(), size=(1024, 768), watcher=None,
                 screenshot_dir=None, visible=True, stream=None):
        import glfw
        import moderngl
        self._glfw = glfw
        self.stream = stream or sys.stdout
        self._egl = _ReleasedEGLContext()
        try:
            self.window = _open_window(glfw, size, visible)
        except WindowUnavailable:
            self._egl.restore()
            raise
        try:
            self.ctx = moderngl.create_context(require=330)
            self.renderer = Renderer(self.ctx)
        except Exception as exc:
            glfw.destroy_window(self.window)
            glfw.terminate()
            self._egl.restore()
            raise WindowUnavailable(f"the window has no usable OpenGL 3.3 core context ({exc})") from None
        self.scene = scene
        self.settings = settings
        self.watcher = watcher
        self.screenshot_dir = Path(screenshot_dir) if screenshot_dir is not None else Path.cwd()
        self.camera = OrbitCamera()
        self.geometry = None
        self.playing = False
        self.phase = 0.0
        self.flying = False
        self.flight_phase = 0.0
        self.frames = 0
        self._needs_build = True
        self._framed = False
        self._drag = None          # (button, x, y) while a mouse button is held
        self._last_time = None
        self.framebuffer_size = glfw.get_framebuffer_size(self.window)
        glfw.set_key_callback(self.window, self.on_key)
        glfw.set_mouse_button_callback(self.window, self.on_mouse_button)
        glfw.set_cursor_pos_callback(self.window, self.on_cursor_pos)
        glfw.set_scroll_callback(self.window, self.on_scroll)
        glfw.set_framebuffer_size_callback(self.window, self.on_framebuffer_size)
        self._rebuild()

    # -- the model behind the picture -------------------------------------------

    @property
    def method(self):
        """The method shown: the override, or the first object's own."""
        return self.settings.method or (self.geometry.objects[0].method if self.geometry.objects else "-")

    @property
    def tension(self):
        if self.settings.tension is not None:
            return self.settings.tension
        return self.geometry.objects[0].tension if self.geometry.objects else 0.0

    def _change(self, **changes):
        self.settings = dataclasses.replace(self.settings, **changes)
        self._needs_build = True

    def _rebuild(self):
        """Re-sample (only here: on a change of scene, method, samples or tension) and upload."""
        self._needs_build = False
        try:
            geometry = build_geometry(self.scene, self.settings)
        except glinterp.GlinterpError as exc:
            if self.geometry is None:
                raise
            print(f"glinterp: cannot show the scene with these settings ({exc}); keeping the last picture",
                  file=sys.stderr)
            return
        for note in geometry.notes:
            print(f"glinterp: {note}", file=sys.stderr)
        self.geometry = geometry
        self.renderer.upload(geometry)
        if not self._framed:
            self._frame_camera()
        self._update_title()

    def _frame_camera(self):
        """The default view of the current curves (at start and on R)."""
        width, height = self.framebuffer_size
        self.camera.home(self.geometry.bounds_points(), width / height if width and height else 4 / 3)
        self._framed = True

    def title(self):
        """Method, samples, tension and the help hint, as the window title shows them."""
        return (f"glinterp - {self.method} - {self.settings.samples} samples - "
                f"tension {self.tension:.1f}{' - playing' if self.playing else ''}"
                f"{' - flying' if self.flying else ''} - {KEYS_SUMMARY}")

    def _update_title(self):
        self._glfw.set_window_title(self.window, self.title())

    # -- glfw callbacks ----------------------------------------------------------

    def on_key(self, window, key, scancode, action, mods):
        """glfw key callback: see :data:`HELP`."""
        glfw = self._glfw
        if action not in (glfw.PRESS, glfw.REPEAT):
            return
        methods = {glfw.KEY_1: 0, glfw.KEY_2: 1, glfw.KEY_3: 2, glfw.KEY_4: 3,
                   glfw.KEY_KP_1: 0, glfw.KEY_KP_2: 1, glfw.KEY_KP_3: 2, glfw.KEY_KP_4: 3}
        if key in methods:
            self._change(method=glinterp.METHODS[methods[key]])
        elif key == glfw.KEY_M:
            index = glinterp.METHODS.index(self.method) if self.method in glinterp.METHODS else -1
            self._change(method=glinterp.METHODS[(index + 1) % len(glinterp.METHODS)])
        elif key in (glfw.KEY_EQUAL, glfw.KEY_KP_ADD):
            self._change(samples=next_sample_count(self.settings.samples, +1))
        elif key in (glfw.KEY_MINUS, glfw.KEY_KP_SUBTRACT):
            self._change(samples=next_sample_count(self.settings.samples, -1))
        elif key in (glfw.KEY_LEFT_BRACKET, glfw.KEY_RIGHT_BRACKET):
            step = TENSION_STEP if key == glfw.KEY_RIGHT_BRACKET else -TENSION_STEP
            self._change(tension=round(float(np.clip(self.tension + step, -1.0, 1.0)), 6))
        elif key == glfw.KEY_SPACE and action == glfw.PRESS:
            self.playing = not self.playing
        elif key == glfw.KEY_C and action == glfw.PRESS:
            self._toggle_flight()
        elif key == glfw.KEY_R:
            self.flying = False
            self._frame_camera()
        elif key == glfw.KEY_S and action == glfw.PRESS:
            if 0 in self.framebuffer_size:
                print("glinterp: the window is minimized: no screenshot", file=self.stream)
            else:
                print(f"glinterp: saved {self.save_screenshot()}", file=self.stream)
        elif key in (glfw.KEY_H, glfw.KEY_F1) and action == glfw.PRESS:
            print(HELP, file=self.stream)
        elif key in (glfw.KEY_ESCAPE, glfw.KEY_Q):
            glfw.set_window_should_close(window, True)
        self._update_title()

    def _toggle_flight(self):
        if not self.geometry.camera_paths:
            print("glinterp: this scene has no camera path: key an Interpolator with "
                  "IgluLookAt(eye..., center..., up...) to fly one", file=self.stream)
            return
        self.flying = not self.flying
        self.flight_phase = 0.0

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
            self.camera.orbit(dx, dy)
        else:
            self.camera.pan(dx, dy, self._glfw.get_window_size(window)[1])
        self.flying = False

    def on_scroll(self, window, dx, dy):
        """glfw scroll callback: zoom."""
        self.camera.zoom(dy)

    def on_framebuffer_size(self, window, width, height):
        """glfw framebuffer-size callback: the viewport follows; 0 x 0 (minimized) skips drawing."""
        self.framebuffer_size = (width, height)

    # -- frames ------------------------------------------------------------------

    def matrices(self):
        """``(view, projection)`` for the current frame (flying or orbiting), column vectors."""
        width, height = self.framebuffer_size
        aspect = width / height
        if self.flying:
            path = self.geometry.camera_paths[0]
            start, end = path.domain
            view = path.IgluLookAt(start + self.flight_phase * (end - start))
            radius = self.camera.scene_radius
            return view, perspective_matrix(self.camera.fovy, aspect, 0.01 * radius, 100.0 * radius)
        return self.camera.view_matrix(), self.camera.projection_matrix(aspect)

    def _advance(self, seconds):
        if self.playing:
            self.phase = (self.phase + seconds / ANIMATION_SECONDS) % 1.0
        if self.flying:
            self.flight_phase += seconds / FLIGHT_SECONDS
            if self.flight_phase >= 1.0:
                self.flying, self.flight_phase = False, 0.0
                self._update_title()

    def draw(self):
        """Draw the current state into the back buffer; False when minimized (nothing drawn)."""
        width, height = self.framebuffer_size
        if width <= 0 or height <= 0:
            return False
        self.renderer.set_moving(self.geometry.moving_models(self.phase) if self.playing or self.phase else None)
        self.ctx.screen.use()
        view, projection = self.matrices()
        self.renderer.draw(view, projection, (width, height))
        return True

    def frame(self, seconds=None):
        """One frame: live reload, re-sample if needed, animate, draw, swap."""
        now = time.monotonic()
        if seconds is None:
            seconds = 0.0 if self._last_time is None else now - self._last_time
        self._last_time = now
        if self.watcher is not None:
            scene = self.watcher.poll()
            if scene is not None:
                self.scene = scene
                self._needs_build = True
        if self._needs_build:
            self._rebuild()
        self._advance(seconds)
        if self.draw():
            self._glfw.swap_buffers(self.window)
        self.frames += 1

    def run(self, max_frames=None):
        """Run until the window is closed (or ``max_frames`` frames); returns 0."""
        glfw = self._glfw
        while not glfw.window_should_close(self.window):
            if max_frames is not None and self.frames >= max_frames:
                break
            if glfw.get_window_attrib(self.window, glfw.ICONIFIED):
                glfw.wait_events_timeout(0.25)   # minimized: do not spin
                self._last_time = None
            else:
                glfw.poll_events()
            self.frame()
        return 0

    def screenshot(self):
        """Draw the current state and read it back, shape (height, width, 3) uint8, top row first."""
        if not self.draw():
            raise RuntimeError("the window is minimized: nothing to take a screenshot of")
        width, height = self.framebuffer_size
        data = self.ctx.screen.read(viewport=(0, 0, width, height), components=3, alignment=1)
        return np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3)[::-1].copy()

    def save_screenshot(self, path=None):
        """Save :meth:`screenshot` as PNG (Pillow); returns the path."""
        from PIL import Image
        if path is None:
            stamp = datetime.now().strftime("%Y%m%d-%H%M%S-%f")
            path = self.screenshot_dir / f"glinterp-{stamp}.png"
        path = Path(path)
        Image.fromarray(self.screenshot()).save(path)
        return path

    def close(self):
        """Release the GL objects, the window and glfw (safe to call twice)."""
        if self.window is None:
            return
        self.renderer.release()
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
