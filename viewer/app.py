"""The viewer application: the state behind the picture and the frame code.

One :class:`ViewerApp` owns the scene, the settings, the sampled geometry, the
orbit camera and the animation, and draws a frame into a target (upload,
draw, read). It has two backends, as moderngl-window's window classes share
one application: the glfw window (:mod:`glinterp.viewer.window`, which adds
events and a loop) and headless rendering through EGL
(:mod:`glinterp.viewer.headless`, which adds an offscreen framebuffer).
"""

import dataclasses
import sys

import glinterp

from .camera import OrbitCamera, perspective_matrix
from .geometry import MAX_SAMPLES, Settings, build_geometry
from .renderer import Renderer
from .scene import SceneError

__all__ = ["ViewerApp", "scene_geometry", "next_sample_count", "ANIMATION_SECONDS", "FLIGHT_SECONDS",
           "TENSION_STEP"]

ANIMATION_SECONDS = 4.0      # one pass of the moving cube along the curve
FLIGHT_SECONDS = 6.0         # one flight along the camera path
TENSION_STEP = 0.1
FALLBACK_ASPECT = 4 / 3      # for framing while the target is 0 x 0 (minimized)


def next_sample_count(samples, direction):
    """The sample count one ``+`` (direction 1) or ``-`` (-1) press away: steps of
    1 up to 20, then 25 % steps, so that thousands are a few presses away."""
    if direction > 0:
        return min(samples + 1 if samples < 20 else int(round(samples * 1.25)), MAX_SAMPLES)
    return max(samples - 1 if samples <= 20 else int(round(samples / 1.25)), 2)


def scene_geometry(scene, settings):
    """:func:`~glinterp.viewer.geometry.build_geometry`, with the library's verdict on a
    scene it cannot sample (an overflowing key or tension ...) as a :class:`SceneError`.

    Raises
    ------
    SceneError
        One line: "cannot draw the scene: " and the library's message.
    """
    try:
        return build_geometry(scene, settings)
    except (glinterp.GlinterpError, ValueError, TypeError) as exc:
        raise SceneError(f"cannot draw the scene: {exc}") from None


class ViewerApp:
    """A scene, its settings and its picture, on a moderngl context.

    Parameters
    ----------
    ctx : moderngl.Context
        OpenGL 3.3 core or later (a window's or a standalone EGL one).
    scene : glinterp.viewer.scene.Scene
    settings : glinterp.viewer.geometry.Settings
    renderer : Renderer, optional
        Shared with the caller (not released by :meth:`release`); a new one by default.

    Raises
    ------
    SceneError
        From :meth:`update` (and so from :meth:`draw`) when the first geometry
        cannot be built; later failures keep the last picture.
    """

    def __init__(self, ctx, scene, settings=Settings(), *, renderer=None):
        self.ctx = ctx
        self._own_renderer = renderer is None
        self.renderer = renderer or Renderer(ctx)
        self.scene = scene
        self.settings = settings
        self.camera = OrbitCamera()
        self.geometry = None
        self.playing = False
        self.phase = None           # the moving cube's fraction of each curve; None: not shown
        self.flying = False
        self.flight_phase = 0.0
        self._needs_build = True

    # -- what is shown -------------------------------------------------------------

    @property
    def method(self):
        """The method shown: the override, or the first object's own."""
        self.update()
        return self.settings.method or (self.geometry.objects[0].method if self.geometry.objects else "-")

    @property
    def tension(self):
        """The tension shown: the override, or the first object's own."""
        self.update()
        if self.settings.tension is not None:
            return self.settings.tension
        return self.geometry.objects[0].tension if self.geometry.objects else 0.0

    def change(self, **changes):
        """Replace settings (``samples``, ``method``, ``tension``); re-sampled on the next frame."""
        self.settings = dataclasses.replace(self.settings, **changes)
        self._needs_build = True

    def set_scene(self, scene):
        """Show ``scene`` instead (live reloading); the camera stays where it is."""
        self.scene = scene
        self._needs_build = True

    def update(self, aspect=FALLBACK_ASPECT):
        """Re-sample and upload if the scene or the settings changed (only then).

        The first geometry also frames the camera for ``aspect`` (width / height).
        """
        if not self._needs_build:
            return
        self._needs_build = False
        try:
            geometry = scene_geometry(self.scene, self.settings)
        except SceneError as exc:
            if self.geometry is None:
                raise
            print(f"glinterp: {exc}; keeping the last picture", file=sys.stderr)
            return
        for note in geometry.notes:
            print(f"glinterp: {note}", file=sys.stderr)
        first = self.geometry is None
        self.geometry = geometry
        self.renderer.upload(geometry)
        if first:
            self.home(aspect)

    def home(self, aspect):
        """The default view of the current curves (at start, and the window's R key)."""
        self.update(aspect)
        self.flying = False
        self.camera.home(self.geometry.bounds_points(), aspect)

    # -- animation -----------------------------------------------------------------

    def toggle_play(self):
        """Start or pause the moving cube (shown from the first start on)."""
        self.playing = not self.playing
        if self.phase is None:
            self.phase = 0.0

    def toggle_flight(self):
        """Start or stop flying the first camera path; False when the scene has none."""
        self.update()
        if not self.geometry.camera_paths:
            return False
        self.flying = not self.flying
        self.flight_phase = 0.0
        return True

    def advance(self, seconds):
        """Move the animation on by ``seconds``."""
        if self.playing:
            self.phase = (self.phase + seconds / ANIMATION_SECONDS) % 1.0
        if self.flying:
            self.flight_phase += seconds / FLIGHT_SECONDS
            if self.flight_phase >= 1.0:
                self.flying, self.flight_phase = False, 0.0

    def status(self):
        """Method, samples, tension and the animation state, as the window title shows them."""
        return (f"glinterp - {self.method} - {self.settings.samples} samples - "
                f"tension {self.tension:.1f}{' - playing' if self.playing else ''}"
                f"{' - flying' if self.flying else ''}")

    # -- the frame -----------------------------------------------------------------

    def matrices(self, size):
        """``(view, projection)`` for a ``size`` = (width, height) frame, column vectors."""
        aspect = size[0] / size[1]
        self.update(aspect)
        if self.flying:
            path = self.geometry.camera_paths[0]
            start, end = path.domain
            view = path(start + self.flight_phase * (end - start))
            radius = self.camera.scene_radius
            return view, perspective_matrix(self.camera.fovy, aspect, 0.01 * radius, 100.0 * radius)
        return self.camera.view_matrix(), self.camera.projection_matrix(aspect)

    def draw(self, target):
        """Draw the current state into ``target``; False when it is 0 x 0 (nothing drawn)."""
        width, height = target.size
        if width <= 0 or height <= 0:
            return False
        view, projection = self.matrices(target.size)
        self.renderer.set_moving(None if self.phase is None else self.geometry.moving_models(self.phase))
        target.use()
        self.renderer.draw(view, projection, target.size)
        return True

    def read(self, target):
        """Draw into ``target`` and read it back, shape (height, width, 3) uint8, top row first."""
        if not self.draw(target):
            raise RuntimeError("the target is 0 x 0 (a minimized window): nothing to read")
        return target.read_rgb()

    def release(self):
        """Free the renderer if this app made it."""
        if self._own_renderer:
            self.renderer.release()
