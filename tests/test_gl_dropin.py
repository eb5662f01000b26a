"""glinterp.gl in pure Python: the current interpolator, forwarding, errors,
and what applying sends to OpenGL (through a recording stand-in for PyOpenGL;
the real thing is tests/test_real_opengl.py)."""

import sys

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import glinterp
import glinterp.gl as ggl

FORWARDED_CALLS = [
    ("ILoadIdentity", ()),
    ("IglTranslated", (1, 2, 3)),
    ("IglRotated", (30, 0, 0, 1)),
    ("IPushMatrix", ()),
    ("IgluLookAt", (0, 0, 5, 0, 0, 0, 0, 1, 0)),
    ("IgluLookAt", (0.5,)),
    ("IglMultInterpolated", (0.5,)),
    ("inputdata", (np.eye(4),)),
    ("getGLInterpolation", (5,)),
    ("column_major", (0.5,)),
]


@pytest.fixture(autouse=True)
def no_current_interpolator():
    ggl.make_current(None)
    yield
    ggl.make_current(None)


@pytest.fixture
def without_pyopengl(monkeypatch):
    """`import OpenGL` raises ImportError, as on a machine without PyOpenGL."""
    monkeypatch.setitem(sys.modules, "OpenGL", None)


class RecordingGL:
    """Stands in for PyOpenGL: records glMultMatrixd, reports a context or none, and a profile:
    "compatibility", "core", or None (a context older than OpenGL 3.2 fails the query)."""

    class GLError(Exception):
        description = b"invalid operation"

    def __init__(self, context=12345, fail=False, profile="compatibility"):
        self.calls = []
        self.fail = fail
        outer = self

        class Platform:
            def GetCurrentContext(self):
                return context

        class PlatformModule:
            PLATFORM = Platform()

        class GLModule:
            GL_CONTEXT_PROFILE_MASK = 0x9126
            GL_CONTEXT_CORE_PROFILE_BIT = 0x1

            @staticmethod
            def glGetIntegerv(name):
                assert name == GLModule.GL_CONTEXT_PROFILE_MASK
                if profile is None:
                    raise RecordingGL.GLError()
                return np.array([{"compatibility": 0x2, "core": 0x1}[profile]])

            @staticmethod
            def glMultMatrixd(values):
                if outer.fail:
                    raise RecordingGL.GLError()
                outer.calls.append(np.array(values, dtype=np.float64))

        self.binding = (GLModule, PlatformModule, RecordingGL.GLError)


@pytest.fixture
def recording_gl(monkeypatch):
    def install(**options):
        fake = RecordingGL(**options)
        monkeypatch.setattr(ggl, "_pyopengl", lambda: fake.binding)
        return fake
    return install


def key_two_poses():
    """Two keys through the module functions: identity, then T(1, 2, 3) R_z(90)."""
    ggl.new_interpolator("natural")
    ggl.ILoadIdentity()
    ggl.IPushMatrix()
    ggl.IglTranslated(1, 2, 3)
    ggl.IglRotated(90, 0, 0, 1)
    ggl.IPushMatrix()
    return ggl.current()


# ----------------------------------------------------------------------
# The current interpolator.

@pytest.mark.parametrize("name, args", FORWARDED_CALLS)
def test_every_call_without_a_current_interpolator_says_how_to_create_one(name, args):
    with pytest.raises(ggl.NoCurrentInterpolatorError, match=r"new_interpolator\(.*make_current"):
        getattr(ggl, name)(*args)


def test_new_interpolator_creates_makes_current_and_passes_settings():
    interp = ggl.new_interpolator("cardinal", tension=0.25, interpolate_inverse=True)
    assert ggl.current() is interp
    assert (interp.method, interp.tension, interp.interpolate_inverse) == ("cardinal", 0.25, True)
    other = ggl.new_interpolator()
    assert ggl.current() is other and other is not interp and other.method == "natural"


def test_new_interpolator_rejects_bad_settings_and_keeps_the_current_one():
    interp = ggl.new_interpolator()
    with pytest.raises(glinterp.GlinterpError, match="method"):
        ggl.new_interpolator("linear")
    assert ggl.current() is interp


def test_make_current_switches_and_calls_act_on_the_current_one():
    a, b = glinterp.Interpolator(), glinterp.Interpolator()
    assert ggl.make_current(a) is a
    ggl.IglTranslated(1, 0, 0)
    ggl.make_current(b)
    ggl.IglTranslated(0, 2, 0)
    np.testing.assert_array_equal(a.active[:3, 3], [1, 0, 0])
    np.testing.assert_array_equal(b.active[:3, 3], [0, 2, 0])


def test_make_current_rejects_a_non_interpolator():
    with pytest.raises(TypeError, match=r"make_current\(interp\).*got dict"):
        ggl.make_current({})


def test_using_restores_the_previous_interpolator_even_after_an_error():
    outer, inner = ggl.new_interpolator(), glinterp.Interpolator()
    with pytest.raises(glinterp.GlinterpError):
        with ggl.using(inner) as chosen:
            assert chosen is inner and ggl.current() is inner
            ggl.IglRotated(10, 0, 0, 0)  # zero axis
    assert ggl.current() is outer


def test_star_import_gives_exactly_the_gl_style_names():
    namespace = {}
    exec("from glinterp.gl import *", namespace)
    exported = set(namespace) - {"__builtins__"}
    assert exported == set(ggl.__all__) == {
        "new_interpolator", "make_current",
        "ILoadIdentity", "IglTranslated", "IglRotated", "IPushMatrix", "IgluLookAt",
        "inputdata", "getGLInterpolation", "IglMultInterpolated", "column_major",
        "NoCurrentInterpolatorError", "GLContextError"}
    # Generic names stay out of a ported program's namespace, but import by name.
    namespace = {}
    exec("from glinterp.gl import current, using, apply_interpolated", namespace)
    assert namespace["current"] is ggl.current and namespace["using"] is ggl.using
    assert namespace["apply_interpolated"] is ggl.IglMultInterpolated


# ----------------------------------------------------------------------
# interp=: an explicit interpolator instead of the current one.

def two_objects():
    """A camera and a cube keyed through the module calls with interp=, none current."""
    camera, cube = glinterp.Interpolator(interpolate_inverse=True), glinterp.Interpolator("geodesic")
    ggl.IgluLookAt(0, 0, 10, 0, 0, 0, 0, 1, 0, interp=camera)
    ggl.IgluLookAt(10, 0, 0, 0, 0, 0, 0, 1, 0, time=None, interp=camera)
    for k in range(3):
        ggl.ILoadIdentity(interp=cube)
        ggl.IglTranslated(k, 0, 0, interp=cube)
        ggl.IglRotated(45 * k, 0, 0, 1, interp=cube)
        ggl.IPushMatrix(interp=cube)
    ggl.inputdata(glinterp.translation(3, 0, 0), interp=cube)
    return camera, cube


def test_interp_keyword_keys_and_evaluates_without_a_current_interpolator(without_pyopengl):
    camera, cube = two_objects()
    with pytest.raises(ggl.NoCurrentInterpolatorError):
        ggl.current()
    assert len(camera) == 2 and camera.is_view_path and len(cube) == 4
    np.testing.assert_allclose(cube.keys[2], glinterp.translation(2, 0, 0) @ glinterp.rotation(90, 0, 0, 1),
                               rtol=0, atol=1e-15)
    for t in (0.0, 0.4, 1.0):
        assert ggl.IgluLookAt(t, interp=camera).tobytes() == camera(t).tobytes()
        assert ggl.IglMultInterpolated(t, interp=cube).tobytes() == cube(t).tobytes()
        assert ggl.column_major(t, interp=cube).tobytes() == cube(t).T.ravel().astype(np.float32).tobytes()
    assert ggl.getGLInterpolation(5, dtype=np.float32, interp=cube).tobytes() == \
        cube.getGLInterpolation(5, dtype=np.float32).tobytes()


def test_interp_keyword_leaves_the_current_interpolator_alone():
    current = ggl.new_interpolator()
    camera, cube = two_objects()
    assert ggl.current() is current and len(current) == 0
    ggl.IPushMatrix()
    assert len(current) == 1 and len(cube) == 4


def test_a_frame_with_two_objects_applies_each_where_it_belongs(recording_gl):
    fake = recording_gl()
    camera, cube = two_objects()
    view = ggl.IgluLookAt(0.5, interp=camera)
    model = ggl.IglMultInterpolated(0.5, interp=cube)
    assert len(fake.calls) == 2
    np.testing.assert_array_equal(fake.calls[0], view.T.ravel())
    np.testing.assert_array_equal(fake.calls[1], model.T.ravel())


@pytest.mark.parametrize("name, args", FORWARDED_CALLS)
def test_interp_keyword_must_be_an_interpolator(name, args):
    with pytest.raises(TypeError, match=r"interp must be a glinterp\.Interpolator or None \(the current one\), "
                                        r"got str"):
        getattr(ggl, name)(*args, interp="camera")


# ----------------------------------------------------------------------
# The calls record what OpenGL would build (independent reference: scipy).

def test_module_calls_build_the_matrices_opengl_does():
    ggl.new_interpolator()
    ggl.ILoadIdentity()
    ggl.IglTranslated(1, -2, 3)
    ggl.IglRotated(-75, 2, 0, -1)  # unnormalized axis
    ggl.IPushMatrix()
    expected = np.eye(4)
    expected[:3, 3] = [1, -2, 3]
    expected[:3, :3] = Rotation.from_rotvec(np.deg2rad(-75) * np.array([2, 0, -1]) / np.sqrt(5)).as_matrix()
    np.testing.assert_allclose(ggl.current().keys[0], expected, rtol=0, atol=1e-14)


def test_module_look_at_key_puts_the_eye_at_the_origin_looking_down_minus_z():
    ggl.new_interpolator()
    ggl.IgluLookAt(3, 4, 5, 1, 1, 1, 0, 1, 0)
    view = ggl.current().keys[0]
    np.testing.assert_allclose(view @ [3, 4, 5, 1], [0, 0, 0, 1], atol=1e-14)
    forward = np.array([1, 1, 1]) - [3, 4, 5]
    np.testing.assert_allclose(view[:3, :3] @ forward / np.linalg.norm(forward), [0, 0, -1], atol=1e-14)
    assert ggl.current().is_view_path


def test_getGLInterpolation_and_column_major_are_column_major():
    interp = key_two_poses()
    rows = ggl.getGLInterpolation(5, dtype=np.float32)
    assert rows.shape == (5, 16) and rows.dtype == np.float32
    samples = interp.sample(5)
    np.testing.assert_allclose(rows, [m.T.ravel() for m in samples], rtol=1e-7, atol=1e-7)
    np.testing.assert_array_equal(rows[-1][12:15], [1, 2, 3])  # translation = last column
    single = ggl.column_major(0.25)
    assert single.shape == (16,) and single.dtype == np.float32
    np.testing.assert_allclose(single, interp(0.25).T.ravel(), rtol=1e-7, atol=1e-7)


def test_inputdata_forwards_time_and_projection():
    ggl.new_interpolator()
    near_rigid = np.eye(4)
    near_rigid[0, 1] = 1e-3
    ggl.inputdata(np.eye(4), time=0.0)
    ggl.inputdata(near_rigid, time=2.0, project=True)
    interp = ggl.current()
    np.testing.assert_array_equal(interp.times, [0.0, 2.0])
    R = interp.keys[1][:3, :3]
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)


# ----------------------------------------------------------------------
# Bad input: TypeErrors naming the OpenGL signature, the core's value rules.

@pytest.mark.parametrize("name, args, signature", [
    ("IglTranslated", (1, 2), r"IglTranslated\(x, y, z\) takes 3 numbers, got 2"),
    ("IglTranslated", (1, 2, "3"), r"IglTranslated\(x, y, z\): z must be a real number"),
    ("IglRotated", (1, 2, 3), r"IglRotated\(angle, x, y, z\) takes 4 numbers, got 3"),
    ("IglRotated", (None, 0, 0, 1), r"IglRotated\(angle, x, y, z\): angle must be a real number"),
    ("IgluLookAt", (1, 2), r"IgluLookAt takes 9 numbers \(eyeX, eyeY, eyeZ, centerX"),
    ("IgluLookAt", ("0.5",), r"IgluLookAt\(t\): t must be a real number"),
    ("IgluLookAt", (1, 2, 3, 4, 5, 6, 7, 8, [9]), r"IgluLookAt\(eyeX, .* upZ\): upZ must be a real number"),
    ("IglMultInterpolated", ("x",), r"IglMultInterpolated\(t\): t must be a real number"),
    ("IglMultInterpolated", (True,), r"IglMultInterpolated\(t\): t must be a real number"),
    ("column_major", (None,), r"column_major\(t\): t must be a real number"),
    ("ILoadIdentity", (1,), r"ILoadIdentity\(\) takes 0 positional arguments"),
])
def test_wrong_calls_raise_type_error_naming_the_signature(name, args, signature):
    key_two_poses()
    with pytest.raises(TypeError, match=signature):
        getattr(ggl, name)(*args)


@pytest.mark.parametrize("name, args, message", [
    ("IglTranslated", (np.nan, 0, 0), "x must be finite"),
    ("IglRotated", (np.inf, 0, 0, 1), "angle must be finite"),
    ("IglRotated", (30, 0, 0, 0), "axis .* must be non-zero"),
    ("IgluLookAt", (1, 1, 1, 1, 1, 1, 0, 1, 0), "eye and center must differ"),
    ("IgluLookAt", (0, 0, 0, 0, 0, -1, 0, 0, 2), "must not be parallel"),
    ("IglMultInterpolated", (1.5,), r"t must lie in the curve's range \[0, 1\]"),
    ("IglMultInterpolated", (np.nan,), "t must be finite"),
])
def test_bad_values_raise_glinterp_error_and_change_nothing(name, args, message):
    interp = key_two_poses()
    keys, active = interp.keys, interp.active
    with pytest.raises(glinterp.GlinterpError, match=message):
        getattr(ggl, name)(*args, **({"apply": False} if name == "IglMultInterpolated" else {}))
    np.testing.assert_array_equal(interp.keys, keys)
    np.testing.assert_array_equal(interp.active, active)


def test_apply_must_be_a_bool_or_none():
    key_two_poses()
    with pytest.raises(TypeError, match="apply must be True, False or None"):
        ggl.IglMultInterpolated(0.5, apply="yes")


def test_apply_is_only_for_evaluating_look_at():
    ggl.new_interpolator()
    with pytest.raises(TypeError, match="apply= is only for IgluLookAt"):
        ggl.IgluLookAt(0, 0, 5, 0, 0, 0, 0, 1, 0, apply=False)
    assert len(ggl.current()) == 0


def test_look_at_key_returns_none_and_time_is_recorded():
    ggl.new_interpolator()
    assert ggl.IgluLookAt(0, 0, 5, 0, 0, 0, 0, 1, 0, time=1.0) is None
    ggl.IgluLookAt(5, 0, 0, 0, 0, 0, 0, 1, 0, time=3.0)
    np.testing.assert_array_equal(ggl.current().times, [1.0, 3.0])


# ----------------------------------------------------------------------
# Applying: without PyOpenGL, with it, with no context, with no matrix stack.

def test_without_pyopengl_the_matrix_is_returned(without_pyopengl):
    interp = key_two_poses()
    for call in (ggl.IgluLookAt, ggl.IglMultInterpolated, ggl.apply_interpolated):
        matrix = call(0.5)
        np.testing.assert_array_equal(matrix, interp(0.5))
        assert np.isfinite(matrix).all()


def test_without_pyopengl_apply_true_says_what_to_install(without_pyopengl):
    key_two_poses()
    with pytest.raises(ggl.GLContextError, match=r"needs PyOpenGL.*glinterp\[pyopengl\]"):
        ggl.IglMultInterpolated(0.5, apply=True)


def test_applying_sends_the_column_major_matrix_to_glMultMatrixd(recording_gl):
    fake = recording_gl()
    interp = key_two_poses()
    returned = ggl.IglMultInterpolated(1.0)
    look = ggl.IgluLookAt(0.3)
    assert len(fake.calls) == 2
    # Column-major: OpenGL reads 16 numbers column by column; the translation
    # (1, 2, 3) of the last key is entries 12..14.
    np.testing.assert_allclose(fake.calls[0], returned.T.ravel(), rtol=0, atol=1e-15)
    np.testing.assert_allclose(fake.calls[0][12:15], [1, 2, 3], atol=1e-12)
    np.testing.assert_allclose(fake.calls[1], interp(0.3).T.ravel(), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(look, interp(0.3))


def test_apply_false_sends_nothing(recording_gl):
    fake = recording_gl()
    key_two_poses()
    ggl.IglMultInterpolated(0.5, apply=False)
    ggl.IgluLookAt(0.5, apply=False)
    assert fake.calls == []


def test_no_current_gl_context_is_an_error_before_any_gl_call(recording_gl):
    fake = recording_gl(context=None)
    key_two_poses()
    with pytest.raises(ggl.GLContextError, match="no OpenGL context is current.*apply=False"):
        ggl.IgluLookAt(0.5)
    assert fake.calls == []


def test_a_context_without_matrix_stack_is_named(recording_gl):
    recording_gl(fail=True)
    key_two_poses()
    with pytest.raises(ggl.GLContextError, match="core profile"):
        ggl.IglMultInterpolated(0.5)


def test_a_core_profile_is_named_before_any_gl_call(recording_gl):
    # PyOpenGL 4 (GLVND) makes glMultMatrixd a silent no-op there: no GL error to catch.
    fake = recording_gl(profile="core")
    key_two_poses()
    with pytest.raises(ggl.GLContextError, match="is a core profile, which has no fixed-function matrix stack"):
        ggl.IglMultInterpolated(0.5)
    assert fake.calls == []


def test_a_context_older_than_profiles_gets_the_matrix(recording_gl):
    fake = recording_gl(profile=None)
    key_two_poses()
    ggl.IglMultInterpolated(0.5)
    assert len(fake.calls) == 1


def test_the_core_library_does_not_import_pyopengl():
    import subprocess
    code = ("import sys, glinterp, glinterp.gl; "
            "assert not any(m == 'OpenGL' or m.startswith('OpenGL.') for m in sys.modules), "
            "sorted(m for m in sys.modules if m.startswith('OpenGL'))")
    subprocess.run([sys.executable, "-c", code], check=True)
