"""The same keyed motion in modern OpenGL: moderngl, shaders, column-major uniforms.

The keys are recorded with the same glinterp.gl calls as the legacy example;
instead of multiplying a fixed-function matrix stack, the interpolated matrices
go to the shader as column-major float32 data:

- ``column_major(t)``: one matrix, 16 floats, for a ``mat4`` uniform
  (what ``glUniformMatrix4fv(loc, 1, GL_FALSE, m)`` expects);
- ``getGLInterpolation(n, np.float32)``: ``n`` samples, one column-major row
  each, used directly as a per-instance ``mat4`` attribute for the ghost cubes.

Run::

    python examples/modern_moderngl.py                     # a window, Esc quits
    python examples/modern_moderngl.py --frames 60 --screenshot last.png [--last-t 0.5]
"""

import argparse
import sys

import glfw
import moderngl
import numpy as np

from glinterp import to_gl
from glinterp.gl import (IglRotated, IglTranslated, IgluLookAt, ILoadIdentity, IPushMatrix,
                         column_major, getGLInterpolation, new_interpolator, using)

SIZE = (640, 480)
FOVY = 45.0  # degrees, for gluPerspective
NEAR = 1.0
FAR = 100.0
BACKGROUND = (0.2, 0.2, 0.4, 1.0)
PERIOD = 6.0
GHOSTS = 11  # the paper's figures show 11 samples
CUBE_HALF = 0.5  # half the cube's edge
# Face f lies at sign * CUBE_HALF along axis f // 2, sign = +1 for even f, -1 for odd.
FACE_COLOURS = [(0.9, 0.2, 0.2), (0.6, 0.1, 0.1), (0.2, 0.9, 0.2),
                (0.1, 0.6, 0.1), (0.2, 0.4, 0.9), (0.1, 0.2, 0.6)]
CUBE_KEYS = [(0.0, (4.0, 0.0, 5.5)), (120.0, (2.0, 1.0, 1.5)),
             (240.0, (1.0, 2.0, 1.5)), (360.0, (0.0, 4.0, 5.5))]
CAMERA_KEYS = [((12.0, 6.0, 9.0), (2.0, 2.0, 3.5), (0.0, 0.0, 1.0)),
               ((10.0, 10.0, 8.0), (2.0, 2.0, 3.5), (0.0, 0.0, 1.0)),
               ((6.0, 12.0, 9.0), (2.0, 2.0, 3.5), (0.0, 0.0, 1.0))]

VERTEX_SHADER = """
#version 330
uniform mat4 u_proj;
uniform mat4 u_view;
uniform mat4 u_model;      // the moving cube (instance 0 ignores i_model)
uniform bool u_ghosts;
in vec3 in_position;
in vec3 in_colour;
in mat4 i_model;           // per instance: one row of getGLInterpolation
out vec3 v_colour;
void main() {
    mat4 model = u_ghosts ? i_model : u_model;
    float size = u_ghosts ? 0.5 : 1.0;   // small ghosts, so the moving cube shows through
    gl_Position = u_proj * u_view * model * vec4(size * in_position, 1.0);
    v_colour = u_ghosts ? 0.35 * in_colour + 0.25 : in_colour;
}
"""

FRAGMENT_SHADER = """
#version 330
in vec3 v_colour;
out vec4 f_colour;
void main() { f_colour = vec4(v_colour, 1.0); }
"""


def key_the_motions():
    cube = new_interpolator("natural")
    for angle, position in CUBE_KEYS:
        ILoadIdentity()
        IglTranslated(*position)
        IglRotated(angle, 1, 0, 0)
        IPushMatrix()
    camera = new_interpolator("natural", interpolate_inverse=True)
    for eye, center, up in CAMERA_KEYS:
        IgluLookAt(*eye, *center, *up)
    return cube, camera


def perspective(fovy, aspect, near, far):
    """gluPerspective's matrix (GLU 1.3, 4.1), math convention."""
    f = 1.0 / np.tan(np.deg2rad(fovy) / 2)
    return np.array([[f / aspect, 0, 0, 0], [0, f, 0, 0],
                     [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)],
                     [0, 0, -1, 0]])


def cube_vertices(half=CUBE_HALF):
    """36 vertices (two triangles per face), position and colour interleaved."""
    rows = []
    for face, colour in enumerate(FACE_COLOURS):
        axis, sign = face // 2, (1.0, -1.0)[face % 2]
        quad = []
        for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            corner = [0.0, 0.0, 0.0]
            corner[axis] = sign * half
            corner[(axis + 1) % 3], corner[(axis + 2) % 3] = a * half, sign * b * half
            quad.append(corner)
        for index in (0, 1, 2, 0, 2, 3):
            rows.append(quad[index] + list(colour))
    return np.array(rows, dtype="f4")


class Scene:
    def __init__(self, ctx, cube, camera):
        self.ctx, self.cube, self.camera = ctx, cube, camera
        self.program = ctx.program(vertex_shader=VERTEX_SHADER, fragment_shader=FRAGMENT_SHADER)
        vertices = ctx.buffer(cube_vertices().tobytes())
        with using(cube):
            # Column-major rows are exactly the 4 column vec4s of a mat4 attribute.
            ghosts = ctx.buffer(getGLInterpolation(GHOSTS, dtype=np.float32).tobytes())
        self.vao = ctx.vertex_array(self.program, [(vertices, "3f 3f", "in_position", "in_colour"),
                                                   (ghosts, "16f/i", "i_model")])

    def render(self, t, width, height):
        ctx = self.ctx
        ctx.viewport = (0, 0, width, height)
        ctx.clear(*BACKGROUND)
        ctx.enable(moderngl.DEPTH_TEST)
        self.program["u_proj"].write(to_gl(perspective(FOVY, width / height, NEAR, FAR), np.float32))
        with using(self.camera):
            self.program["u_view"].write(column_major(t))
        with using(self.cube):
            self.program["u_model"].write(column_major(t))
        self.program["u_ghosts"].value = True
        self.vao.render(moderngl.TRIANGLES, instances=GHOSTS)
        self.program["u_ghosts"].value = False
        self.vao.render(moderngl.TRIANGLES, instances=1)


def save_screenshot(ctx, path, width, height):
    from PIL import Image
    data = ctx.screen.read(viewport=(0, 0, width, height), components=3)
    image = np.frombuffer(data, np.uint8).reshape(height, width, 3)[::-1]  # GL rows go bottom-up
    Image.fromarray(image).save(path)


def parameter(frame, frames, last_t, seconds):
    """The curve parameter in [0, 1]. With --frames: from 0 at the first frame to
    ``last_t`` at the last (one frame: ``last_t``), so a screenshot is
    reproducible; otherwise by the clock, back and forth along the path."""
    if frames is not None:
        return last_t * (frame / (frames - 1) if frames > 1 else 1.0)
    phase = (seconds / PERIOD) % 2.0
    return phase if phase <= 1.0 else 2.0 - phase


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, help="render this many frames, then quit")
    parser.add_argument("--screenshot", help="save the last frame to this PNG")
    parser.add_argument("--last-t", type=float, default=1.0,
                        help="with --frames: the curve parameter of the last frame (default 1)")
    args = parser.parse_args(argv)
    if args.frames is not None and args.frames < 1:
        parser.error("--frames must be at least 1")
    if not 0.0 <= args.last_t <= 1.0:
        parser.error("--last-t must lie in [0, 1]")

    if not glfw.init():
        sys.exit("glfw.init() failed: no display? (set DISPLAY, or run under xvfb-run)")
    glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 3)
    glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 3)
    glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
    glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
    glfw.window_hint(glfw.RESIZABLE, False)
    window = glfw.create_window(*SIZE, "glinterp: moderngl with column-major uniforms", None, None)
    if not window:
        glfw.terminate()
        sys.exit("glfw.create_window failed: no OpenGL 3.3 core context")
    glfw.make_context_current(window)
    try:
        ctx = moderngl.create_context()
        scene = Scene(ctx, *key_the_motions())
        frame = 0
        while not glfw.window_should_close(window):
            width, height = glfw.get_framebuffer_size(window)
            scene.render(parameter(frame, args.frames, args.last_t, glfw.get_time()), width, height)
            frame += 1
            last = args.frames is not None and frame >= args.frames
            if last and args.screenshot:
                save_screenshot(ctx, args.screenshot, width, height)
            glfw.swap_buffers(window)
            glfw.poll_events()
            if last or glfw.get_key(window, glfw.KEY_ESCAPE) == glfw.PRESS:
                break
    finally:
        glfw.terminate()


if __name__ == "__main__":
    main()
