"""Where a frame is drawn and read back: the window's screen or an offscreen framebuffer.

Both targets have ``size``, ``use()`` and ``read_rgb()``; the frame code of
:mod:`glinterp.viewer.app` draws into either. :func:`read_rgb` is the one
readback (and row flip) of the viewer.
"""

import numpy as np

from .dependencies import require

moderngl = require("moderngl")

__all__ = ["FramebufferSizeError", "Offscreen", "ScreenTarget", "check_framebuffer_size", "framebuffer_limit",
           "read_rgb"]

MSAA_SAMPLES = 4


class FramebufferSizeError(ValueError):
    """A framebuffer size the OpenGL implementation cannot make; the message says the maximum."""


def read_rgb(framebuffer, size):
    """The ``size`` = (width, height) pixels of ``framebuffer``, top row first.

    Returns
    -------
    ndarray, shape (height, width, 3) uint8
    """
    width, height = size
    data = framebuffer.read(viewport=(0, 0, width, height), components=3, alignment=1)
    # OpenGL's first row is the bottom one; images start at the top.
    return np.frombuffer(data, dtype=np.uint8).reshape(height, width, 3)[::-1].copy()


def framebuffer_limit(ctx):
    """The largest (width, height) of a framebuffer on ``ctx``: the smallest of its
    maximum texture, renderbuffer and viewport sizes."""
    info = ctx.info
    side = min(int(info["GL_MAX_TEXTURE_SIZE"]), int(info["GL_MAX_RENDERBUFFER_SIZE"]))
    viewport = info["GL_MAX_VIEWPORT_DIMS"]
    return min(side, int(viewport[0])), min(side, int(viewport[1]))


def check_framebuffer_size(ctx, size):
    """Raise :class:`FramebufferSizeError` if ``size`` = (width, height) exceeds :func:`framebuffer_limit`."""
    width, height = size
    max_width, max_height = framebuffer_limit(ctx)
    if not (1 <= width <= max_width and 1 <= height <= max_height):
        renderer = ctx.info.get("GL_RENDERER", "this OpenGL implementation")
        raise FramebufferSizeError(f"{width}x{height} pixels is more than {renderer} can render: "
                                   f"at most {max_width}x{max_height}")


class ScreenTarget:
    """The window's default framebuffer; ``size`` follows the window (0 x 0 when minimized)."""

    def __init__(self, ctx, size):
        self.ctx = ctx
        self.size = (int(size[0]), int(size[1]))

    def use(self):
        self.ctx.screen.use()

    def read_rgb(self):
        """The picture, top row first, shape (height, width, 3) uint8."""
        return read_rgb(self.ctx.screen, self.size)


class Offscreen:
    """A framebuffer of ``size`` pixels, multisampled when the driver allows,
    resolved into a plain one for reading.

    Parameters
    ----------
    ctx : moderngl.Context
    size : (width, height)
    samples : int
        Requested MSAA samples, capped at the context's ``max_samples``.

    Raises
    ------
    FramebufferSizeError
        If ``size`` exceeds the context's limits (the message gives them), or the
        driver cannot make a framebuffer that large (e.g. out of memory).
    """

    def __init__(self, ctx, size, samples=MSAA_SAMPLES):
        self.ctx = ctx
        self.size = (int(size[0]), int(size[1]))
        check_framebuffer_size(ctx, self.size)
        self.samples = min(int(samples), ctx.max_samples) if samples > 1 else 0
        # Rebound on release: deleting the bound framebuffer would leave moderngl
        # restoring a dead name (GL_INVALID_OPERATION) on its next framebuffer call.
        self._previous = ctx.fbo or ctx.detect_framebuffer()
        self._resolved = self.framebuffer = None
        try:
            self._resolved = self._framebuffer(0)
            self.framebuffer = self._framebuffer(self.samples) if self.samples > 1 else self._resolved
        except moderngl.Error as exc:
            self.release()
            width, height = self.size
            renderer = ctx.info.get("GL_RENDERER", "this OpenGL implementation")
            multisampled = f" with {self.samples}x multisampling" if self.samples > 1 else ""
            raise FramebufferSizeError(
                f"{width}x{height} pixels{multisampled} is more than {renderer} can make ({exc}), although its "
                "limit is {}x{}: probably too much memory; try a smaller size".format(*framebuffer_limit(ctx))
            ) from None

    def _framebuffer(self, samples):
        ctx = self.ctx
        color = ctx.renderbuffer(self.size, 4, samples=samples) if samples else ctx.texture(self.size, 4)
        depth = ctx.depth_renderbuffer(self.size, samples=samples)
        try:
            return ctx.framebuffer(color_attachments=[color], depth_attachment=depth)
        except moderngl.Error:
            color.release()
            depth.release()
            raise

    def use(self):
        self.framebuffer.use()

    def read_rgb(self):
        """The picture, top row first, shape (height, width, 3) uint8."""
        if self.framebuffer is not self._resolved:
            self.ctx.copy_framebuffer(self._resolved, self.framebuffer)
        return read_rgb(self._resolved, self.size)

    def release(self):
        """Free the framebuffers (safe to call twice)."""
        self._previous.use()
        for fbo in {id(f): f for f in (self.framebuffer, self._resolved) if f is not None}.values():
            for attachment in list(fbo.color_attachments) + [fbo.depth_attachment]:
                if attachment is not None:
                    attachment.release()
            fbo.release()
        self.framebuffer = self._resolved = None
