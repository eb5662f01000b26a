"""A classic fixed-function PyOpenGL program, ported to glinterp.

A cube flies along the paper's four keyframes while the camera glides between
its own keyed positions. The program is written the way fixed-function programs
are (glfw window, glMatrixMode, gluPerspective, glBegin/glEnd). The lines marked
``# glinterp:`` are the only ones that changed from the original, which placed
the cube with ``glTranslated``/``glRotated`` and the camera with ``gluLookAt``:
the same calls now record keys (at start-up), and ``IglMultInterpolated(t)`` /
``IgluLookAt(t)`` apply the interpolated matrices exactly where the original
calls applied theirs.

Run::

    python examples/legacy_pyopengl.py                     # a window, Esc quits
    python examples/legacy_pyopengl.py --frames 60 --screenshot last.png [--last-t 0.5]

Needs PyOpenGL (``pip install 'glinterp[pyopengl]'``) and a display.
"""

import argparse
import sys

import glfw
import numpy as np
from OpenGL.GL import *   # noqa: F401,F403  (the classic style)
from OpenGL.GLU import *  # noqa: F401,F403

from glinterp.gl import *  # glinterp: IglTranslated, IglRotated, IgluLookAt, ...  # noqa: F401,F403

SIZE = (640, 480)
FOVY = 45.0  # degrees, for gluPerspective
NEAR = 1.0
FAR = 100.0
BACKGROUND = (0.2, 0.2, 0.4, 1.0)
PERIOD = 6.0  # seconds for one pass along the path
# (angle about x in degrees, position): the paper's four cubes.
CUBE_KEYS = [(0.0, (4.0, 0.0, 5.5)), (120.0, (2.0, 1.0, 1.5)),
             (240.0, (1.0, 2.0, 1.5)), (360.0, (0.0, 4.0, 5.5))]
# (eye, center, up) of gluLookAt at each camera key.
CAMERA_KEYS = [((12.0, 6.0, 9.0), (2.0, 2.0, 3.5), (0.0, 0.0, 1.0)),
               ((10.0, 10.0, 8.0), (2.0, 2.0, 3.5), (0.0, 0.0, 1.0)),
               ((6.0, 12.0, 9.0), (2.0, 2.0, 3.5), (0.0, 0.0, 1.0))]
CUBE_HALF = 0.5  # half the cube's edge
# Face f lies at sign * CUBE_HALF along axis f // 2, sign = +1 for even f, -1 for odd.
FACE_COLOURS = [(0.9, 0.2, 0.2), (0.6, 0.1, 0.1), (0.2, 0.9, 0.2),
                (0.1, 0.6, 0.1), (0.2, 0.4, 0.9), (0.1, 0.2, 0.6)]


def key_the_motions():
    """Record the keys with the same calls the original frame used."""
    cube = new_interpolator("natural")                 # glinterp: a path, made current
    for angle, position in CUBE_KEYS:
        ILoadIdentity()                                # glinterp: was glLoadIdentity()
        IglTranslated(*position)                       # glinterp: was glTranslated(*position)
        IglRotated(angle, 1, 0, 0)                     # glinterp: was glRotated(angle, 1, 0, 0)
        IPushMatrix()                                  # glinterp: records the key
    # interpolate_inverse: the eye itself travels along a spline through the key eyes.
    camera = new_interpolator("natural", interpolate_inverse=True)  # glinterp: the camera path
    for eye, center, up in CAMERA_KEYS:
        IgluLookAt(*eye, *center, *up)                 # glinterp: was gluLookAt(*eye, *center, *up)
    return cube, camera


def draw_cube(half=CUBE_HALF):
    glBegin(GL_QUADS)
    for face, colour in enumerate(FACE_COLOURS):
        axis, sign = face // 2, (1.0, -1.0)[face % 2]
        glColor3f(*colour)
        for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            corner = [0.0, 0.0, 0.0]
            corner[axis] = sign * half
            corner[(axis + 1) % 3], corner[(axis + 2) % 3] = a * half, sign * b * half
            glVertex3d(*corner)
    glEnd()


def draw_path(cube):
    glColor3f(0.9, 0.9, 0.9)
    glBegin(GL_LINE_STRIP)
    for point in cube.positions(64):
        glVertex3d(*point)
    glEnd()


def display(cube, camera, t, width, height):
    glViewport(0, 0, width, height)
    glClearColor(*BACKGROUND)
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
    glEnable(GL_DEPTH_TEST)
    glMatrixMode(GL_PROJECTION)
    glLoadIdentity()
    gluPerspective(FOVY, width / height, NEAR, FAR)
    glMatrixMode(GL_MODELVIEW)
    glLoadIdentity()
    make_current(camera)                               # glinterp: choose the camera path
    IgluLookAt(t)                                      # glinterp: was gluLookAt(*eye, *center, *up)
    draw_path(cube)
    glPushMatrix()
    make_current(cube)                                 # glinterp: choose the cube path
    IglMultInterpolated(t)                             # glinterp: was glTranslated(...); glRotated(...)
    draw_cube()
    glPopMatrix()


def save_screenshot(path, width, height):
    from PIL import Image
    glReadBuffer(GL_BACK)
    data = glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE)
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
    glfw.window_hint(glfw.RESIZABLE, False)
    window = glfw.create_window(*SIZE, "glinterp: a legacy PyOpenGL program", None, None)
    if not window:
        glfw.terminate()
        sys.exit("glfw.create_window failed: no OpenGL 2.1 compatibility context")
    glfw.make_context_current(window)
    cube, camera = key_the_motions()
    frame = 0
    try:
        while not glfw.window_should_close(window):
            width, height = glfw.get_framebuffer_size(window)
            display(cube, camera, parameter(frame, args.frames, args.last_t, glfw.get_time()), width, height)
            frame += 1
            last = args.frames is not None and frame >= args.frames
            if last and args.screenshot:
                save_screenshot(args.screenshot, width, height)
            glfw.swap_buffers(window)
            glfw.poll_events()
            if last or glfw.get_key(window, glfw.KEY_ESCAPE) == glfw.PRESS:
                break
    finally:
        glfw.terminate()


if __name__ == "__main__":
    main()
