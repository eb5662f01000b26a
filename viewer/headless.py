"""The headless backend of the viewer app: a standalone EGL context and an
offscreen framebuffer, for pictures without a display (``glinterp render``)."""

import numpy as np

from .app import ViewerApp
from .dependencies import require
from .geometry import Settings
from .output import write_encoded
from .targets import FramebufferSizeError, Offscreen

__all__ = ["HeadlessUnavailable", "create_context", "render_scene", "render_gif", "DEFAULT_SIZE"]

DEFAULT_SIZE = (1024, 768)
NO_EGL_HINT = ("install the system packages libegl1 and libgl1-mesa-dri (Debian/Ubuntu; "
               "mesa-libEGL and mesa-dri-drivers on Fedora)")


class HeadlessUnavailable(RuntimeError):
    """No EGL OpenGL 3.3 context could be created; the message names what to install."""


def create_context():
    """A standalone moderngl context through EGL, OpenGL 3.3 core or later.

    Raises
    ------
    HeadlessUnavailable
        If libEGL or a Mesa/GPU driver is missing.
    glinterp.viewer.dependencies.MissingExtraError
        If the ``viewer`` extra is not installed.
    """
    moderngl = require("moderngl")
    try:
        return moderngl.create_standalone_context(backend="egl", require=330)
    except Exception as exc:   # glcontext raises plain Exceptions for a missing libEGL/driver
        raise HeadlessUnavailable(f"cannot create a headless OpenGL 3.3 context through EGL ({exc}); "
                                  f"{NO_EGL_HINT}") from None


def render_scene(ctx, scene, settings=Settings(), size=DEFAULT_SIZE, camera=None, renderer=None,
                 phase=None):
    """Render ``scene`` offscreen and return the pixels.

    Parameters
    ----------
    ctx : moderngl.Context
        An existing context (e.g. from :func:`create_context` or a test fixture).
    scene : glinterp.viewer.scene.Scene
    settings : glinterp.viewer.geometry.Settings
    size : (width, height)
    camera : OrbitCamera, optional
        Framed on the scene when not given.
    renderer : Renderer, optional
        Reused when given (its geometry is replaced).
    phase : float, optional
        Show the moving cube at this fraction of the curve.

    Returns
    -------
    pixels : ndarray, shape (height, width, 3) uint8
    camera : OrbitCamera
        The camera used, for projecting points onto the picture.

    Raises
    ------
    glinterp.viewer.scene.SceneError
        If the scene cannot be drawn.
    glinterp.viewer.targets.FramebufferSizeError
        If ``size`` is more than the context can render.
    """
    app = ViewerApp(ctx, scene, settings, renderer=renderer)
    try:
        app.update(size[0] / size[1])
        if camera is not None:
            app.camera = camera
        app.phase = phase
        target = Offscreen(ctx, size)
        try:
            return app.read(target), app.camera
        finally:
            target.release()
    finally:
        app.release()


# An animated GIF holds every frame in memory until it is written (4 bytes a pixel).
GIF_MAX_BYTES = 1 << 30


def render_gif(ctx, scene, path, settings=Settings(), size=(640, 480), frames=48, seconds=3.0):
    """Write an animated GIF of the moving cube travelling along each curve (Pillow).

    Raises
    ------
    glinterp.viewer.scene.SceneError, glinterp.viewer.targets.FramebufferSizeError
        As :func:`render_scene`.
        Also ``frames`` frames of ``size`` beyond :data:`GIF_MAX_BYTES` of memory.
    OSError
        If ``path`` cannot be written.
    """
    needed = 4 * frames * size[0] * size[1]
    if needed > GIF_MAX_BYTES:
        raise FramebufferSizeError(f"an animated GIF keeps its {frames} frames in memory until it is written: "
                                   f"{size[0]}x{size[1]} would take {needed / 2**30:.1f} GiB, more than "
                                   f"{GIF_MAX_BYTES / 2**30:.0f}; ask for a smaller --size")
    image = require("PIL.Image")
    app = ViewerApp(ctx, scene, settings)
    try:
        app.update(size[0] / size[1])
        target = Offscreen(ctx, size)
        try:
            images = []
            for phase in np.linspace(0.0, 1.0, frames):
                app.phase = phase
                images.append(image.fromarray(app.read(target)))
        finally:
            target.release()
    finally:
        app.release()
    write_encoded(path, lambda stream: images[0].save(stream, format="GIF", save_all=True,
                                                      append_images=images[1:], loop=0,
                                                      duration=int(1000 * seconds / frames), optimize=False))
