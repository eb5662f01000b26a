"""The one renderer, shared by the window and headless rendering.

It draws into whatever framebuffer is bound on the moderngl context it is
given: red key cubes, dark sample cubes (one instanced draw call each, the
per-instance model matrices straight from ``getGLInterpolation``), the paths as
line strips widened by a geometry shader, camera paths with small camera
markers, and the moving cube.
"""

import numpy as np

import glinterp
from glinterp import shaders
from glinterp.cube import cube_mesh

from .dependencies import require

moderngl = require("moderngl")

__all__ = ["Renderer", "Style", "cube_vertices"]


class Style:
    """Colours (linear RGB in [0, 1]) and sizes of the picture."""

    background = (0.96, 0.96, 0.94)
    key_color = (0.86, 0.09, 0.07)
    key_edge = (0.42, 0.0, 0.0)
    sample_color = (0.34, 0.34, 0.36)
    sample_edge = (0.0, 0.0, 0.0)
    path_color = (0.03, 0.03, 0.03)
    moving_color = (0.15, 0.45, 0.90)
    moving_edge = (0.02, 0.12, 0.35)
    camera_color = (0.10, 0.40, 0.85)
    ambient = 0.35
    edge_width = 0.05          # of the cube edge, on each side of an edge
    line_width = 3.0           # pixels at a 768-pixel-high picture
    # Towards the light, in eye space: upper left, in front. A headlight keeps
    # the faces readable from any orbit angle.
    light_in_eye = (-0.45, 0.65, 0.62)
    # Key cubes are drawn a little larger, so a sample that coincides with a
    # key (the ends of natural and Bezier curves) cannot z-fight with it.
    key_scale = 1.03


def cube_vertices():
    """The 36 vertices (12 triangles, counter-clockwise outside) of the unit cube.

    Returns
    -------
    ndarray, shape (36, 6), float32
        Position (components +-0.5) and outward normal per vertex.
    """
    positions, normals, indices = cube_mesh()
    return np.concatenate([positions[indices], normals[indices]], axis=1).astype(np.float32)


class _InstancedCubes:
    """Cubes sharing one vertex buffer, their model matrices in one instance buffer."""

    def __init__(self, ctx, program, cube_buffer):
        self._ctx, self._program, self._cube_buffer = ctx, program, cube_buffer
        self._instances = None
        self._vao = None
        self.count = 0

    def set(self, models):
        """Replace the instances with ``models``, shape (n, 16) column-major: one buffer write."""
        models = np.ascontiguousarray(models, dtype=np.float32).reshape(-1, 16)
        self.count = len(models)
        if not self.count:
            return
        if self._instances is None or self._instances.size < models.nbytes:
            self.release()
            # Room to grow: dragging the sample count up should not reallocate every step.
            self._instances = self._ctx.buffer(reserve=max(2 * models.nbytes, 64 * 64))
            self._vao = self._ctx.vertex_array(self._program, [
                (self._cube_buffer, "3f 3f", "in_position", "in_normal"),
                (self._instances, "16f/i", "in_model"),
            ])
        self._instances.write(models.tobytes())

    def draw(self):
        if self.count:
            self._vao.render(instances=self.count)

    def release(self):
        for item in (self._vao, self._instances):
            if item is not None:
                item.release()
        self._vao = self._instances = None


class _LineStrips:
    """Polylines in one vertex buffer, drawn as line strips."""

    def __init__(self, ctx, program):
        self._ctx, self._program = ctx, program
        self._buffer = self._vao = None
        self._ranges = []

    def set(self, polylines):
        """Replace the strips with ``polylines``, a list of (n, 3) arrays: one buffer write."""
        polylines = [np.asarray(p, dtype=np.float32).reshape(-1, 3) for p in polylines]
        counts = [len(p) for p in polylines]
        ranges = [(first, count) for first, count in zip(np.cumsum([0] + counts[:-1]), counts) if count >= 2]
        self._ranges = []
        if not ranges:
            return
        data = np.concatenate(polylines)
        if self._buffer is None or self._buffer.size < data.nbytes:
            self.release()
            self._buffer = self._ctx.buffer(reserve=max(2 * data.nbytes, 1024))
            self._vao = self._ctx.vertex_array(self._program, [(self._buffer, "3f", "in_position")])
        self._buffer.write(data.tobytes())
        self._ranges = ranges

    def draw(self):
        for first, count in self._ranges:
            self._vao.render(moderngl.LINE_STRIP, vertices=int(count), first=int(first))

    def release(self):
        for item in (self._vao, self._buffer):
            if item is not None:
                item.release()
        self._vao = self._buffer = None
        self._ranges = []


class Renderer:
    """Draws a :class:`~glinterp.viewer.geometry.Geometry` on an existing moderngl context.

    Parameters
    ----------
    ctx : moderngl.Context
        OpenGL 3.3 core or later: a window's context or a standalone EGL one.
    style : Style, optional
    """

    def __init__(self, ctx, style=None):
        self.ctx = ctx
        self.style = style or Style()
        self._cube_program = ctx.program(vertex_shader=shaders.load("cube.vert"),
                                         fragment_shader=shaders.load("cube.frag"))
        self._line_program = ctx.program(vertex_shader=shaders.load("line.vert"),
                                         geometry_shader=shaders.load("line_geometry.glsl"),
                                         fragment_shader=shaders.load("line.frag"))
        self._cube_buffer = ctx.buffer(cube_vertices().tobytes())
        make = lambda: _InstancedCubes(ctx, self._cube_program, self._cube_buffer)  # noqa: E731
        self._keys, self._samples, self._markers, self._moving = make(), make(), make(), make()
        self._paths = _LineStrips(ctx, self._line_program)
        self._eye_paths = _LineStrips(ctx, self._line_program)
        self.cube_size = 0.6

    def upload(self, geometry):
        """Send a new geometry to the GPU (call only when it changed)."""
        self._keys.set(geometry.key_models)
        self._samples.set(geometry.sample_models)
        self._markers.set(geometry.camera_markers)
        self._paths.set(geometry.paths)
        self._eye_paths.set(geometry.eye_paths)
        self.cube_size = geometry.cube_size

    def set_moving(self, models):
        """The moving cube(s), shape (n, 16) column-major; ``None`` hides them."""
        self._moving.set(np.zeros((0, 16), np.float32) if models is None else models)

    def draw(self, view, projection, size, *, cameras=True):
        """Clear and draw into the bound framebuffer.

        Parameters
        ----------
        view, projection : ndarray, shape (4, 4)
            Column-vector camera matrices (see :mod:`glinterp.viewer.camera`).
        size : (width, height)
            The framebuffer size in pixels.
        cameras : bool
            Draw the camera paths' markers and eye paths; off while flying
            one, whose eye passes through its own key markers.
        """
        ctx, style = self.ctx, self.style
        ctx.viewport = (0, 0, int(size[0]), int(size[1]))
        ctx.clear(*style.background, 1.0, depth=1.0)
        ctx.enable(moderngl.DEPTH_TEST)
        ctx.disable(moderngl.CULL_FACE)
        view_projection = glinterp.to_gl(np.asarray(projection) @ np.asarray(view), dtype=np.float32).tobytes()

        cube = self._cube_program
        cube["u_view_projection"].write(view_projection)
        light = np.asarray(view)[:3, :3].T @ np.asarray(style.light_in_eye)
        cube["u_light_direction"].value = tuple(light / np.linalg.norm(light))
        cube["u_ambient"].value = style.ambient
        cube["u_edge_width"].value = style.edge_width
        self._draw_cubes(self._keys, self.cube_size * style.key_scale, style.key_color, style.key_edge)
        self._draw_cubes(self._samples, self.cube_size, style.sample_color, style.sample_edge)
        self._draw_cubes(self._moving, self.cube_size * 1.06, style.moving_color, style.moving_edge)
        if cameras:
            self._draw_cubes(self._markers, self.cube_size * 0.5, style.camera_color, style.moving_edge)

        line = self._line_program
        line["u_view_projection"].write(view_projection)
        line["u_viewport"].value = (float(size[0]), float(size[1]))
        line["u_width"].value = max(1.5, style.line_width * size[1] / 768)
        line["u_color"].value = style.path_color
        self._paths.draw()
        if cameras:
            line["u_color"].value = style.camera_color
            self._eye_paths.draw()

    def _draw_cubes(self, cubes, size, color, edge):
        if not cubes.count:
            return
        program = self._cube_program
        program["u_size"].value = float(size)
        program["u_color"].value = color
        program["u_edge_color"].value = edge
        cubes.draw()

    def release(self):
        """Free the GPU objects (the context stays the caller's)."""
        for part in (self._keys, self._samples, self._markers, self._moving, self._paths, self._eye_paths):
            part.release()
        for item in (self._cube_buffer, self._cube_program, self._line_program):
            item.release()
