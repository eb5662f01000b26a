"""The viewer application: the state behind the picture and the frame code.

One :class:`ViewerApp` owns the scene, the settings, the sampled geometry, the
orbit camera and the animation, and draws a frame into a target (upload,
draw, read). It has two backends, as moderngl-window's window classes share
one application: the glfw window (:mod:`glinterp.viewer.window`, which adds
events and a loop) and headless rendering through EGL
(:mod:`glinterp.viewer.headless`, which adds an offscreen framebuffer).
"""

import dataclasses
import re
import sys
from datetime import datetime
from pathlib import Path

import glinterp

from .camera import OrbitCamera, perspective_matrix
from .export import save_keyframes, shown_interpolators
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
        self.camera_moved = False   # orbited, panned or zoomed since the last framing
        self.cost = None            # the first curve's acceleration cost (glinterp.Cost), if known
        self._needs_build = True
        self._reframe = False

    # -- what is shown -------------------------------------------------------------

    @property
    def method(self):
        """The method drawn: the first curve's (which keeps its own when it cannot take the setting)."""
        first = self._first_curve()
        return first.method if first is not None else "-"

    @property
    def requested_method(self):
        """The method asked for: the setting, else the one drawn."""
        return self.settings.method or self.method

    @property
    def method_refusal(self):
        """Why the first curve does not show the requested method, or None."""
        first = self._first_curve()
        return None if first is None else self.geometry.refusal(first)

    @property
    def tension(self):
        """The tension shown: the override, or the first object's own."""
        self.update()
        if self.settings.tension is not None:
            return self.settings.tension
        return self.geometry.objects[0].tension if self.geometry.objects else 0.0

    def _first_curve(self):
        """The first object as drawn, else the first camera path; None for an empty geometry."""
        self.update()
        curves = self.geometry.objects or self.geometry.camera_paths
        return curves[0] if curves else None

    def change(self, **changes):
        """Replace settings (``samples``, ``method``, ``tension``); re-sampled on the next frame."""
        self.settings = dataclasses.replace(self.settings, **changes)
        self._needs_build = True

    def set_scene(self, scene):
        """Show ``scene`` instead (live reloading).

        What the scene file itself changed wins over the viewer's settings: a
        new ``samples`` value is taken, and a change of the methods (tensions)
        its curves use drops the method (tension) chosen in the viewer. The camera
        reframes to the new scene unless the user moved it since the last
        framing.
        """
        old, self.scene = self.scene, scene
        changes = {}
        if scene.samples is not None and scene.samples != old.samples:
            changes["samples"] = scene.samples
        if _curve_settings(scene, "method") != _curve_settings(old, "method"):
            changes["method"] = None
        if _curve_settings(scene, "tension") != _curve_settings(old, "tension"):
            changes["tension"] = None
        self.settings = dataclasses.replace(self.settings, **changes)
        self._needs_build = True
        self._reframe = not self.camera_moved

    def save_keyframes(self, folder):
        """Write the shown curves (with the current method and tension) as keyframe files
        in ``folder``, named after the scene and the time; returns the paths."""
        self.update()
        stamp = datetime.now().strftime("%Y%m%d-%H%M%S-%f")
        name = Path(self.scene.source).stem if self.scene.source else "glinterp"
        return save_keyframes(shown_interpolators(self.geometry), Path(folder) / f"{name}-{stamp}.json")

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
        self.cost = _acceleration_cost(geometry)
        self.renderer.upload(geometry)
        if first or (self._reframe and not self.camera_moved):
            self.home(aspect)
        self._reframe = False

    def home(self, aspect):
        """The default view of the current curves (at start, on reload, and the window's R key)."""
        self.update(aspect)
        self.flying = False
        self.camera_moved = False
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
        """Method (the one drawn, and why not the one asked for), samples, tension,
        the acceleration cost and the animation state, as the window title shows them."""
        refusal = self.method_refusal
        method = self.method if refusal is None else \
            f"{self.method} ({self.requested_method} cannot be drawn: {_first_clause(refusal)})"
        return (f"glinterp - {method} - {self.settings.samples} samples - "
                f"tension {self.tension:.1f}{_describe_cost(self.cost)}{' - playing' if self.playing else ''}"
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
        self.renderer.draw(view, projection, target.size, cameras=not self.flying)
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


def _curve_settings(scene, name):
    """The methods (or tensions) the scene's curves use: adding a curve like the others changes nothing."""
    return frozenset(getattr(i, name) for i in (*scene.objects, *scene.camera_paths))


def _acceleration_cost(geometry):
    """``cost()`` of the first curve as drawn (:class:`glinterp.Cost`); None when the
    library has no cost or the curve cannot give one."""
    curves = geometry.objects or geometry.camera_paths
    if not curves or not hasattr(curves[0], "cost"):
        return None
    try:
        return curves[0].cost("acceleration")
    except glinterp.GlinterpError as exc:
        print(f"glinterp: no acceleration cost: {exc}", file=sys.stderr)
        return None


def _describe_cost(cost):
    if cost is None:
        return ""
    return (f" - acceleration cost {cost.total:.4g} (rotation {cost.rotation:.4g}, "
            f"translation {cost.translation:.4g})")


def _first_clause(reason, limit=100):
    """The library's reason up to its advice (after the first ': '), without its
    parenthetical asides (a title bar has little room), at most ``limit`` characters."""
    clause = re.sub(r" \([^()]*\)", "", reason.split(": ")[0])
    return clause if len(clause) <= limit else clause[:limit - 3] + "..."
