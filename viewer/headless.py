"""Rendering without a display: a standalone EGL context and an offscreen framebuffer."""

import numpy as np

from .camera import OrbitCamera
from .geometry import Settings, build_geometry
from .renderer import Renderer

__all__ = ["HeadlessUnavailable", "create_context", "Offscreen", "framed_camera", "render_scene", "render_gif"]

MSAA_SAMPLES = 4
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
    """
    import moderngl
    try:
        return moderngl.create_standalone_context(backend="egl", require=330)
    except Exception as exc:   # glcontext raises plain Exceptions for a missing libEGL/driver
        raise HeadlessUnavailable(f"cannot create a headless OpenGL 3.3 context through EGL ({exc}); "
                                  f"{NO_EGL_HINT}") from None


class Offscreen:
    """A framebuffer of ``size`` pixels, multisampled when the driver allows,
    resolved into a plain one for reading.

    Parameters
    ----------
    ctx : moderngl.Context
    size : (width, height)
    samples : int
        Requested MSAA samples, capped at the context's ``max_samples``.
    """

    def __init__(self, ctx, size, samples=MSAA_SAMPLES):
        self.ctx = ctx
        # Rebound on release: deleting the bound framebuffer would leave moderngl
        # restoring a dead name (GL_INVALID_OPERATION) on its next framebuffer call.
        self._previous = ctx.fbo or ctx.detect_framebuffer()
        self.size = (int(size[0]), int(size[1]))
        self.samples = min(int(samples), ctx.max_samples) if samples > 1 else 0
        self._resolved = ctx.framebuffer(color_attachments=[ctx.texture(self.size, 4)],
                                         depth_attachment=ctx.depth_renderbuffer(self.size))
        if self.samples > 1:
            self.framebuffer = ctx.framebuffer(
                color_attachments=[ctx.renderbuffer(self.size, 4, samples=self.samples)],
                depth_attachment=ctx.depth_renderbuffer(self.size, samples=self.samples))
        else:
            self.framebuffer = self._resolved

    def use(self):
        self.framebuffer.use()

    def read_rgb(self):
        """The picture, top row first, shape (height, width, 3) uint8."""
        if self.framebuffer is not self._resolved:
            self.ctx.copy_framebuffer(self._resolved, self.framebuffer)
        data = self._resolved.read(components=3, alignment=1)
        width, height = self.size
        # OpenGL's first row is the bottom one; images start at the top.
        return np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3)[::-1].copy()

    def release(self):
        self._previous.use()
        for fbo in {id(self.framebuffer): self.framebuffer, id(self._resolved): self._resolved}.values():
            for attachment in list(fbo.color_attachments) + [fbo.depth_attachment]:
                if attachment is not None:
                    attachment.release()
            fbo.release()


def framed_camera(geometry, size):
    """The default camera, framing everything in ``geometry`` for a ``size`` picture."""
    camera = OrbitCamera()
    camera.frame(geometry.bounds_points(), size[0] / size[1])
    return camera


def render_scene(ctx, scene, settings=Settings(), size=(1024, 768), camera=None, renderer=None,
                 phase=None):
    """Render ``scene`` offscreen and return the pixels.

    Parameters
    ----------
    ctx : moderngl.Context
        An existing context (e.g. from :func:`create_context` or a test fixture).
    scene : viewer.scene.Scene
    settings : viewer.geometry.Settings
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
    """
    geometry = build_geometry(scene, settings)
    camera = camera or framed_camera(geometry, size)
    own_renderer = renderer is None
    renderer = renderer or Renderer(ctx)
    target = Offscreen(ctx, size)
    try:
        renderer.upload(geometry)
        renderer.set_moving(None if phase is None else geometry.moving_models(phase))
        target.use()
        renderer.draw(camera.view_matrix(), camera.projection_matrix(size[0] / size[1]), size)
        return target.read_rgb(), camera
    finally:
        target.release()
        if own_renderer:
            renderer.release()


def render_gif(ctx, scene, path, settings=Settings(), size=(640, 480), frames=48, seconds=3.0):
    """Write an animated GIF of the moving cube travelling along each curve (Pillow)."""
    from PIL import Image
    geometry = build_geometry(scene, settings)
    camera = framed_camera(geometry, size)
    renderer = Renderer(ctx)
    target = Offscreen(ctx, size)
    try:
        renderer.upload(geometry)
        images = []
        for phase in np.linspace(0.0, 1.0, frames):
            renderer.set_moving(geometry.moving_models(phase))
            target.use()
            renderer.draw(camera.view_matrix(), camera.projection_matrix(size[0] / size[1]), size)
            images.append(Image.fromarray(target.read_rgb()))
    finally:
        target.release()
        renderer.release()
    images[0].save(path, save_all=True, append_images=images[1:], loop=0,
                   duration=int(1000 * seconds / frames), optimize=False)
