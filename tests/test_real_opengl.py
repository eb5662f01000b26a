"""glinterp against a real OpenGL: Mesa's fixed-function matrix stack and GLU.

A headless compatibility-profile context (EGL + PyOpenGL, tests/legacy_gl.py)
runs the same glTranslated/glRotated/gluLookAt calls as the Interpolator and
``glGetDoublev(GL_MODELVIEW_MATRIX)`` is compared with its keys; rows of
``getGLInterpolation`` go through ``glLoadMatrixd``; the module-level
``glinterp.gl`` calls multiply the live GL matrix; a frame is rendered with the
legacy pipeline and its pixels checked; the two examples run under Xvfb.

Tolerance: Mesa stores the matrix stack in float32 and converts the double
arguments of glTranslated/glRotated/glMultMatrixd to float (libGLU's gluLookAt
computes in float too). One float32 rounding is 2**-24 ~ 6e-8 relative; a chain
of up to 8 products of matrices with entries up to ~50, with angles up to 720
degrees quantized to float32 before the sine, measured at most 1.9e-6 of the
matrix's largest entry here (lookAt: 5e-7). For these we allow
``REL_TOL = 5e-6`` of ``max(1, max|M|)``, about 80 float32 roundings, yet more
than 1000x smaller than the error of a wrong convention (a transpose, a
pre-multiplication), as :func:`test_tolerance_rejects_a_convention_error`
checks. A glLoadMatrixd round trip is a single float32 rounding per entry and is
checked as exactly that.
"""

import ast
import os
import shutil
import subprocess
import sys
from pathlib import Path

import legacy_gl  # first: sets PYOPENGL_PLATFORM=egl before OpenGL is imported

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import glinterp
import glinterp.gl as ggl
from conftest import gl_unavailable

pytestmark = pytest.mark.gl

REL_TOL = 5e-6
# gluLookAt is ill-conditioned when up is nearly parallel to the view direction
# (it normalizes forward x up); keep the sine of their angle above this.
MIN_UP_SINE = 0.1
EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


# ----------------------------------------------------------------------
# Fixtures.

@pytest.fixture(scope="module")
def compat():
    try:
        context = legacy_gl.CompatContext(width=160, height=120)
    except legacy_gl.ContextUnavailable as exc:
        gl_unavailable(f"no EGL compatibility-profile context: {exc}")
    yield context
    context.release()


@pytest.fixture
def GL(compat):
    """PyOpenGL's GL module with the compatibility context current (restored after)."""
    from OpenGL import GL as gl_module
    with compat.current():
        gl_module.glMatrixMode(gl_module.GL_MODELVIEW)
        gl_module.glLoadIdentity()
        yield gl_module


@pytest.fixture(autouse=True)
def no_current_interpolator():
    """Each test starts and ends without a current interpolator."""
    ggl.make_current(None)
    yield
    ggl.make_current(None)


def modelview(GL):
    """The current modelview matrix in the math convention (glGetDoublev is column-major)."""
    return np.array(GL.glGetDoublev(GL.GL_MODELVIEW_MATRIX), dtype=np.float64).reshape(4, 4).T


def assert_gl_close(gl_matrix, expected, what):
    scale = max(1.0, np.abs(expected).max())
    error = np.abs(gl_matrix - expected).max()
    assert error <= REL_TOL * scale, (
        f"{what}: max |GL - glinterp| = {error:.3g} > {REL_TOL:g} * {scale:.3g}\n"
        f"GL:\n{gl_matrix}\nglinterp:\n{expected}")


# ----------------------------------------------------------------------
# Random calls, made on both sides.

def random_call(rng):
    """("translate", (x, y, z)) or ("rotate", (angle, x, y, z)): any axis
    direction and length (1e-2 .. 1e2, unnormalized), angles in [-720, 720]."""
    if rng.random() < 0.5:
        return "translate", tuple(rng.uniform(-10, 10, 3))
    axis = rng.normal(size=3) * 10 ** rng.uniform(-2, 2)
    return "rotate", (rng.uniform(-720, 720), *axis)


def random_look_at(rng):
    """Nine gluLookAt numbers, with up not nearly parallel to the view direction."""
    while True:
        eye, center = rng.uniform(-10, 10, (2, 3))
        up = rng.normal(size=3) * 10 ** rng.uniform(-1, 1)
        forward = (center - eye) / np.linalg.norm(center - eye)
        if np.linalg.norm(np.cross(forward, up / np.linalg.norm(up))) > MIN_UP_SINE:
            return (*eye, *center, *up)


def call_gl(GL, call):
    name, args = call
    (GL.glTranslated if name == "translate" else GL.glRotated)(*args)


def call_interp(interp, call):
    name, args = call
    (interp.IglTranslated if name == "translate" else interp.IglRotated)(*args)


def gl_after_calls(GL, calls):
    GL.glLoadIdentity()
    for call in calls:
        call_gl(GL, call)
    return modelview(GL)


def key_after_calls(calls):
    interp = glinterp.Interpolator()
    interp.ILoadIdentity()
    for call in calls:
        call_interp(interp, call)
    interp.IPushMatrix()
    return interp.keys[0]


# ----------------------------------------------------------------------
# The context really is what the tests claim.

def test_context_is_a_compatibility_profile(GL):
    version = GL.glGetString(GL.GL_VERSION).decode()
    mask = GL.glGetIntegerv(GL.GL_CONTEXT_PROFILE_MASK)
    assert mask & GL.GL_CONTEXT_COMPATIBILITY_PROFILE_BIT or "Compatibility" in version, version


# ----------------------------------------------------------------------
# Keys vs glGetDoublev(GL_MODELVIEW_MATRIX).

@pytest.mark.parametrize("seed", range(4))
def test_keys_match_gl_translate_rotate_sequences(GL, seed):
    rng = np.random.default_rng(seed)
    for sequence in range(100):
        calls = [random_call(rng) for _ in range(rng.integers(1, 9))]
        assert_gl_close(gl_after_calls(GL, calls), key_after_calls(calls),
                        f"seed {seed} sequence {sequence}: {calls}")


def test_tolerance_rejects_a_convention_error(GL):
    """The tolerance is tight enough to see a transposed or pre-multiplied result."""
    calls = [("translate", (1.0, 2.0, 3.0)), ("rotate", (30.0, 1.0, 2.0, 3.0)),
             ("translate", (-4.0, 0.5, 2.0))]
    gl_matrix = gl_after_calls(GL, calls)
    key = key_after_calls(calls)
    pre_multiplied = key_after_calls(calls[::-1])
    for wrong in (key.T, pre_multiplied):
        assert np.abs(gl_matrix - wrong).max() > 1e3 * REL_TOL * np.abs(key).max()
    assert_gl_close(gl_matrix, key, "the right convention")


@pytest.mark.parametrize("angle", [-720.0, -360.0, -180.0, -90.0, -1e-3, 0.0, 1e-3, 90.0, 180.0, 270.0, 720.0])
@pytest.mark.parametrize("axis", [(1, 0, 0), (0, -1, 0), (0, 0, 5), (1, 1, 1), (-3, 2, 1e-3), (1e-4, 0, 0),
                                  # Lengths far from 1 that Mesa's float32 squares still hold
                                  # (float32 spans 1e-38 .. 3e38). Mesa leaves the matrix alone
                                  # for a generic axis shorter than 1e-4 (a deviation from the
                                  # spec), so tiny generic axes are checked in test_glmatrix.py.
                                  (1e15, -1e15, 3e14), (1e-15, 0, 0), (0, 0, -1e-30), (1e18, 0, 1e18)])
def test_rotation_edge_angles_and_axes_match_gl(GL, angle, axis):
    call = [("rotate", (angle, *axis))]
    assert_gl_close(gl_after_calls(GL, call), key_after_calls(call), f"glRotated{(angle, *axis)}")


@pytest.mark.parametrize("scale", [1e-15, 1e-6, 1e6, 1e15])
def test_look_at_far_from_unit_scale_matches_glu(GL, scale):
    """Scenes at any scale GLU's float32 arithmetic holds: the rotation block to
    REL_TOL, the translation to REL_TOL of the scene's size."""
    from OpenGL.GLU import gluLookAt
    rng = np.random.default_rng(300)
    for sequence in range(20):
        args = np.array(random_look_at(rng))
        args[:6] *= scale
        GL.glLoadIdentity()
        gluLookAt(*args)
        gl_matrix = modelview(GL)
        V = glinterp.look_at(args[0:3], args[3:6], args[6:9])
        assert_gl_close(gl_matrix[:3, :3], V[:3, :3], f"gluLookAt{tuple(args)} rotation")
        assert_gl_close(gl_matrix[:3, 3] / scale, V[:3, 3] / scale, f"gluLookAt{tuple(args)} translation")


@pytest.mark.parametrize("seed", range(3))
def test_look_at_keys_match_glu(GL, seed):
    from OpenGL.GLU import gluLookAt
    rng = np.random.default_rng(100 + seed)
    for sequence in range(100):
        args = random_look_at(rng)
        GL.glLoadIdentity()
        gluLookAt(*args)
        interp = glinterp.Interpolator()
        interp.IgluLookAt(*args)
        assert_gl_close(modelview(GL), interp.keys[0], f"seed {seed} gluLookAt{args}")


def test_camera_then_object_matches_the_legacy_frame(GL):
    """The usual legacy frame: gluLookAt, then the object's glTranslated/glRotated.
    The camera key times the object key is what GL's modelview holds."""
    from OpenGL.GLU import gluLookAt
    rng = np.random.default_rng(7)
    for sequence in range(100):
        look = random_look_at(rng)
        calls = [random_call(rng) for _ in range(rng.integers(1, 6))]
        GL.glLoadIdentity()
        gluLookAt(*look)
        for call in calls:
            call_gl(GL, call)
        camera = glinterp.Interpolator()
        camera.IgluLookAt(*look)
        assert_gl_close(modelview(GL), camera.keys[0] @ key_after_calls(calls),
                        f"sequence {sequence}: gluLookAt{look} then {calls}")


calls_strategy = st.lists(
    st.one_of(
        st.tuples(st.just("translate"), st.tuples(*[st.floats(-100, 100)] * 3)),
        st.tuples(st.just("rotate"), st.tuples(st.floats(-720, 720), *[st.floats(-50, 50)] * 3))
        .filter(lambda call: np.linalg.norm(call[1][1:]) > 1e-3)),
    min_size=1, max_size=8)


@settings(max_examples=200, deadline=None)
@given(calls=calls_strategy)
def test_keys_match_gl_for_hypothesis_sequences(compat, calls):
    from OpenGL import GL
    with compat.current():
        GL.glMatrixMode(GL.GL_MODELVIEW)
        assert_gl_close(gl_after_calls(GL, calls), key_after_calls(calls), f"{calls}")


# ----------------------------------------------------------------------
# getGLInterpolation rows through glLoadMatrixd.

def random_keys(rng, count):
    keys = []
    for _ in range(count):
        calls = [random_call(rng) for _ in range(3)]
        keys.append(key_after_calls(calls))
    return np.array(keys)


@pytest.mark.parametrize("method", glinterp.METHODS)
def test_gl_interpolation_rows_load_back_as_the_samples(GL, method):
    rng = np.random.default_rng(11)
    interp = glinterp.Interpolator(method, keys=random_keys(rng, 5))
    rows = interp.getGLInterpolation(23)
    samples = interp.sample(23)
    for k, row in enumerate(rows):
        GL.glLoadMatrixd(row)
        read_back = np.array(GL.glGetDoublev(GL.GL_MODELVIEW_MATRIX)).reshape(4, 4).T
        # A pure load is one float32 rounding per entry (round to nearest:
        # relative 2**-24), far tighter than REL_TOL for chains of products.
        error = np.abs(read_back - samples[k])
        assert np.all(error <= 2.0**-24 * np.abs(samples[k])), (
            f"{method} sample {k}: max entry error {error.max():.3g} exceeds one float32 rounding")


# ----------------------------------------------------------------------
# glinterp.gl applying to the live context.

def test_iglu_look_at_t_applies_exactly_where_glu_look_at_did(GL):
    """At a key's time, IgluLookAt(t) leaves the same matrix as the original
    gluLookAt call, on top of whatever was already on the stack, in any matrix mode."""
    from OpenGL.GLU import gluLookAt
    rng = np.random.default_rng(3)
    looks = [random_look_at(rng) for _ in range(4)]
    ggl.new_interpolator("natural")
    for look in looks:
        ggl.IgluLookAt(*look)
    for mode, getter in ((GL.GL_MODELVIEW, GL.GL_MODELVIEW_MATRIX), (GL.GL_PROJECTION, GL.GL_PROJECTION_MATRIX)):
        GL.glMatrixMode(mode)
        for k, look in enumerate(looks):
            GL.glLoadIdentity()
            GL.glTranslated(0.5, -1.0, 2.0)
            gluLookAt(*look)
            original = np.array(GL.glGetDoublev(getter)).reshape(4, 4).T
            GL.glLoadIdentity()
            GL.glTranslated(0.5, -1.0, 2.0)
            returned = ggl.IgluLookAt(k / 3)
            ported = np.array(GL.glGetDoublev(getter)).reshape(4, 4).T
            assert_gl_close(ported, original, f"mode {mode} key {k}")
            assert_gl_close(ported, glinterp.translation(0.5, -1.0, 2.0) @ returned, f"mode {mode} key {k}")
    GL.glMatrixMode(GL.GL_MODELVIEW)


def test_igl_mult_interpolated_applies_the_object_matrix(GL):
    """Between keys IglMultInterpolated(t) post-multiplies the GL matrix by the
    sample; at a key it equals the original glTranslated/glRotated calls."""
    ggl.make_current(glinterp.paper_interpolator("natural"))
    camera = glinterp.look_at((10, 8, 12), (2, 2, 3.5), (0, 0, 1))
    for t in np.linspace(0, 1, 11):
        GL.glLoadMatrixd(glinterp.to_gl(camera))
        returned = ggl.IglMultInterpolated(float(t))
        assert_gl_close(modelview(GL), camera @ returned, f"t = {t}")
        assert_gl_close(returned, ggl.current()(t), f"t = {t}")
    for k, (angle, position) in enumerate(glinterp.PAPER_KEYS):
        GL.glLoadIdentity()
        GL.glTranslated(*position)
        GL.glRotated(angle, 1, 0, 0)
        original = modelview(GL)
        GL.glLoadIdentity()
        ggl.apply_interpolated(k / 3)
        assert_gl_close(modelview(GL), original, f"paper key {k}")


def test_apply_false_leaves_gl_alone(GL):
    ggl.make_current(glinterp.paper_interpolator())
    GL.glTranslated(1, 2, 3)
    before = modelview(GL)
    matrix = ggl.IglMultInterpolated(0.25, apply=False)
    np.testing.assert_array_equal(modelview(GL), before)
    np.testing.assert_allclose(matrix, ggl.current()(0.25), rtol=0, atol=1e-15)


def test_no_current_gl_context_is_a_clear_error(compat):
    ggl.make_current(glinterp.paper_interpolator())
    with compat.current(), compat.nothing_current():
        with pytest.raises(ggl.GLContextError, match="no OpenGL context is current"):
            ggl.IglMultInterpolated(0.5)
        with pytest.raises(ggl.GLContextError, match="apply=False"):
            ggl.IgluLookAt(0.5)
        assert ggl.IglMultInterpolated(0.5, apply=False).shape == (4, 4)


def test_core_profile_context_is_a_clear_error(egl_ctx):
    """moderngl's core-profile context has no glMultMatrixd: GL_INVALID_OPERATION
    is turned into an error that says so."""
    ggl.make_current(glinterp.paper_interpolator())
    # Make it current and leave it so: the session's screenshot tests expect it
    # current, and `with egl_ctx:` would release it on exit (glcontext does).
    egl_ctx.__enter__()
    with pytest.raises(ggl.GLContextError, match="core profile"):
        ggl.IglMultInterpolated(0.5)
    assert egl_ctx.error == "GL_NO_ERROR"  # PyOpenGL's check consumed the GL error


# ----------------------------------------------------------------------
# A frame through the legacy pipeline.

BACKGROUND = (0, 0, 0)
CUBE_HALF = 0.4


def glu_perspective(fovy, aspect, near, far):
    """gluPerspective's matrix from the GLU 1.3 specification, section 4.1."""
    f = 1.0 / np.tan(np.deg2rad(fovy) / 2)
    return np.array([[f / aspect, 0, 0, 0], [0, f, 0, 0],
                     [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)],
                     [0, 0, -1, 0]])


def cube_corners(half):
    return np.array([[x, y, z, 1.0] for x in (-half, half) for y in (-half, half) for z in (-half, half)])


def to_window(clip, width, height):
    """Clip coordinates (..., 4) -> window (x, y) pixels, y up as glReadPixels rows."""
    ndc = clip[..., :3] / clip[..., 3:]
    return np.stack([(ndc[..., 0] + 1) * width / 2, (ndc[..., 1] + 1) * height / 2], axis=-1)


def draw_cube(GL, half):
    """Six glBegin(GL_QUADS) faces, each its own non-black colour."""
    GL.glBegin(GL.GL_QUADS)
    for axis in range(3):
        for sign in (-1.0, 1.0):
            GL.glColor3f(*[0.3 + 0.7 * (i == axis) for i in range(3)])
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                corner = [0.0, 0.0, 0.0]
                corner[axis] = sign * half
                corner[(axis + 1) % 3], corner[(axis + 2) % 3] = a * half, sign * b * half
                GL.glVertex3d(*corner)
    GL.glEnd()


def test_legacy_frame_shows_cubes_at_the_projected_samples(GL, compat, failed_image_dir):
    width, height, samples = compat.width, compat.height, 11
    cube = glinterp.paper_interpolator("natural")
    camera = glinterp.Interpolator("natural", interpolate_inverse=True)
    camera.IgluLookAt(10, 8, 6, 2, 2, 3.5, 0, 0, 1)
    camera.IgluLookAt(8, 10, 7, 2, 2, 3.5, 0, 0, 1)
    t_camera = 0.3
    projection = glu_perspective(50.0, width / height, 1.0, 60.0)

    GL.glViewport(0, 0, width, height)
    GL.glClearColor(*BACKGROUND, 1)
    GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
    GL.glEnable(GL.GL_DEPTH_TEST)
    GL.glMatrixMode(GL.GL_PROJECTION)
    GL.glLoadMatrixd(glinterp.to_gl(projection))
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadIdentity()
    with ggl.using(camera):
        view = ggl.IgluLookAt(t_camera)              # was gluLookAt(...)
    with ggl.using(cube):
        for t in np.linspace(0, 1, samples):
            GL.glPushMatrix()
            ggl.IglMultInterpolated(float(t))         # was glTranslated + glRotated
            draw_cube(GL, CUBE_HALF)
            GL.glPopMatrix()
    GL.glFinish()
    pixels = np.frombuffer(GL.glReadPixels(0, 0, width, height, GL.GL_RGB, GL.GL_UNSIGNED_BYTE),
                           np.uint8).reshape(height, width, 3)
    GL.glDisable(GL.GL_DEPTH_TEST)

    # Independent prediction: numpy's projection of the library's samples.
    models = cube.sample(samples)
    centres = to_window((projection @ view @ models)[:, :, 3], width, height)
    corners = to_window(np.einsum("ij,njk,mk->nmi", projection @ view, models, cube_corners(CUBE_HALF)),
                        width, height)
    covered = np.zeros((height, width), bool)
    for box in corners:
        x0, y0 = np.floor(box.min(axis=0)).astype(int) - 1
        x1, y1 = np.ceil(box.max(axis=0)).astype(int) + 1
        covered[max(y0, 0):max(y1 + 1, 0), max(x0, 0):max(x1 + 1, 0)] = True
    is_background = (pixels == BACKGROUND).all(axis=-1)
    try:
        assert np.all((centres >= 1) & (centres < [width - 1, height - 1])), "a sample left the view"
        for k, (x, y) in enumerate(centres):
            assert not is_background[int(y), int(x)], f"sample {k}: background at its centre {(x, y)}"
        stray = ~is_background & ~covered
        assert not stray.any(), f"{stray.sum()} cube pixels outside every projected cube's box"
        assert is_background.mean() > 0.3, "the cubes fill the frame: the check would be vacuous"
    except AssertionError:
        from PIL import Image
        Image.fromarray(pixels[::-1]).save(failed_image_dir / "legacy_frame.png")
        raise


# ----------------------------------------------------------------------
# The examples, each in its own process under Xvfb (their PyOpenGL uses GLX,
# which must not meet this process's EGL platform).

@pytest.fixture(scope="module")
def x_display():
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        gl_unavailable("Xvfb is not installed (apt-get install xvfb)")
    read_end, write_end = os.pipe()
    server = subprocess.Popen([xvfb, "-displayfd", str(write_end), "-screen", "0", "800x600x24",
                               "-nolisten", "tcp"], pass_fds=(write_end,),
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    os.close(write_end)
    with os.fdopen(read_end) as reader:
        number = reader.readline().strip()
    if not number:
        server.kill()
        server.wait()
        gl_unavailable("Xvfb did not start")
    yield f":{number}"
    server.terminate()
    server.wait(timeout=10)


def run_example(name, display, tmp_path, frames, t):
    """Run an example for ``frames`` frames ending at parameter ``t``; its last
    frame as an (height, width, 3) uint8 image, row 0 at the top."""
    screenshot = tmp_path / f"{name}.png"
    env = dict(os.environ, DISPLAY=display)
    env.pop("PYOPENGL_PLATFORM", None)          # the examples use GLX windows
    result = subprocess.run([sys.executable, str(EXAMPLES / f"{name}.py"), "--frames", str(frames),
                             "--last-t", repr(t), "--screenshot", str(screenshot)],
                            env=env, capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, f"{name} failed:\n{result.stdout}\n{result.stderr}"
    from PIL import Image
    return np.asarray(Image.open(screenshot).convert("RGB"))


def example_constants(name, *names):
    """Literal constants of an example, read from its source without importing it."""
    tree = ast.parse((EXAMPLES / f"{name}.py").read_text())
    found = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and len(node.targets) == 1 and isinstance(node.targets[0], ast.Name):
            if node.targets[0].id in names:
                found[node.targets[0].id] = ast.literal_eval(node.value)
    missing = set(names) - set(found)
    assert not missing, f"{name}.py has no literal {sorted(missing)}"
    return found


def example_scene(name, t):
    """The example's moving cube at ``t`` as the library and GLU's formulas put
    it, from the example's literal constants (its GL or shader pipeline unused).

    Returns (clip, model, eye, constants): ``clip`` = projection . view, the
    cube's model matrix, the camera's eye position."""
    c = example_constants(name, "CUBE_KEYS", "CAMERA_KEYS", "FOVY", "NEAR", "FAR", "SIZE",
                          "BACKGROUND", "CUBE_HALF", "FACE_COLOURS")
    cube = glinterp.Interpolator("natural")
    for angle, position in c["CUBE_KEYS"]:
        cube.ILoadIdentity()
        cube.IglTranslated(*position)
        cube.IglRotated(angle, 1, 0, 0)
        cube.IPushMatrix()
    camera = glinterp.Interpolator("natural", interpolate_inverse=True)
    for eye, center, up in c["CAMERA_KEYS"]:
        camera.look_at(eye, center, up)
    width, height = c["SIZE"]
    projection = glu_perspective(c["FOVY"], width / height, c["NEAR"], c["FAR"])
    view = camera(t)
    return projection @ view, cube(t), glinterp.inverse(view)[:3, 3], c


def visible_face_points(model, eye, half):
    """For each face turned towards the eye (not edge-on): its index and five
    points on it (centre and four half-way to the corners), homogeneous, world.
    Face f lies at sign * half along axis f // 2, sign = +1 for even f (the
    examples' layout)."""
    faces = []
    for face in range(6):
        axis, sign = face // 2, (1.0, -1.0)[face % 2]
        normal = model[:3, :3][:, axis] * sign
        centre_local = np.zeros(3)
        centre_local[axis] = sign * half
        to_eye = eye - (model @ [*centre_local, 1.0])[:3]
        if normal @ to_eye / np.linalg.norm(to_eye) < 0.3:
            continue
        points = []
        for a, b in ((0, 0), (0.5, 0.5), (-0.5, 0.5), (0.5, -0.5), (-0.5, -0.5)):
            local = centre_local.copy()
            local[(axis + 1) % 3], local[(axis + 2) % 3] = a * half, b * half
            points.append(model @ [*local, 1.0])
        faces.append((face, np.array(points)))
    return faces


@pytest.mark.parametrize("frames, t", [(1, 0.0), (3, 0.55), (4, 1.0)])
@pytest.mark.parametrize("name", ["legacy_pyopengl", "modern_moderngl"])
def test_example_renders_the_cube_where_the_library_puts_it(name, frames, t, x_display, tmp_path,
                                                           failed_image_dir):
    """Each face of the moving cube turned to the camera shows its own colour
    where the library's matrices project it (4 of 5 points per face, as a
    ghost cube or the path line may cover one); the corner is background."""
    image = run_example(name, x_display, tmp_path, frames, t)
    clip, model, eye, c = example_scene(name, t)
    width, height = c["SIZE"]
    background = np.round(255 * np.array(c["BACKGROUND"][:3]))
    faces = visible_face_points(model, eye, c["CUBE_HALF"])
    try:
        assert image.shape[:2] == (height, width)
        assert np.abs(image[0, 0] - background).max() <= 1, "top-left corner is not background"
        assert len(faces) >= 1
        for face, points in faces:
            colour = np.round(255 * np.array(c["FACE_COLOURS"][face]))
            pixels = [image[height - 1 - int(y), int(x)].astype(int)
                      for x, y in to_window(points @ clip.T, width, height)]
            matches = sum(np.abs(p - colour).max() <= 2 for p in pixels)
            assert matches >= 4, f"face {face}: expected colour {colour}, got {pixels}"
    except AssertionError:
        from PIL import Image
        Image.fromarray(image).save(failed_image_dir / f"{name}_t{t:g}.png")
        raise
