"""SCENE files, live reloading and the CPU-side geometry (no GL needed)."""

import io
import os
import textwrap
import time

import numpy as np
import pytest

import glinterp
from glinterp.viewer.app import next_sample_count
from glinterp.viewer.geometry import MAX_SAMPLES, Settings, build_geometry, cube_corners
from glinterp.viewer.scene import SceneError, SceneWatcher, load_scene, paper_scene, scene_from_interpolators

TWO_KEYS = """
import glinterp
{name} = glinterp.Interpolator("natural")
{name}.IglTranslated({x}, 0, 0)
{name}.IPushMatrix()
{name}.IglTranslated(1, 0, 0)
{name}.IPushMatrix()
"""


def write(path, text):
    path.write_text(textwrap.dedent(text))
    return path


def test_scene_collects_interpolators_in_definition_order_and_splits_camera_paths(tmp_path):
    scene = load_scene(write(tmp_path / "s.py", """
        import glinterp
        second = glinterp.Interpolator("bezier")   # defined first, named second
        second.IPushMatrix(); second.IglTranslated(1, 0, 0); second.IPushMatrix()
        first = glinterp.Interpolator()
        first.IglRotated(90, 0, 0, 1); first.IPushMatrix(); first.IglTranslated(0, 2, 0); first.IPushMatrix()
        alias = first                              # the same object twice counts once
        cam = glinterp.Interpolator()
        cam.IgluLookAt(5, 0, 0, 0, 0, 0, 0, 0, 1)
        cam.IgluLookAt(0, 5, 0, 0, 0, 0, 0, 0, 1)
        samples = 7
        """))
    assert [i.method for i in scene.objects] == ["bezier", "natural"]
    assert len(scene.camera_paths) == 1 and scene.camera_paths[0].is_view_path
    assert scene.samples == 7


@pytest.mark.parametrize("name, text, message", [
    ("missing.py", None, "does not exist"),
    ("scene.txt", "x = 1", "is neither a Python file nor a keyframe file"),
    ("raises.py", "import glinterp\n\n1 / 0\n", "raised ZeroDivisionError: division by zero (line 3)"),
    ("syntax.py", "def (:\n", "raised SyntaxError"),
    ("empty.py", "x = 1\n", "defines no glinterp.Interpolator"),
    ("nokeys.py", "import glinterp\ni = glinterp.Interpolator()\n", "has no keys"),
    ("badsamples.py", TWO_KEYS.format(name="a", x=0) + "samples = 1\n", "samples must be an integer 2 .. 1,000,000"),
    ("cubesize.py", TWO_KEYS.format(name="a", x=0) + "cube_size = float('inf')\n", "cube_size must be a positive"),
])
def test_bad_scenes_raise_a_clear_scene_error(tmp_path, name, text, message):
    path = tmp_path / name
    if text is not None:
        path.write_text(text)
    with pytest.raises(SceneError) as info:
        load_scene(path)
    assert message in str(info.value)
    assert "\n" not in str(info.value)       # one line; the traceback is in .details


def test_raising_scene_keeps_its_traceback_for_live_mode(tmp_path):
    with pytest.raises(SceneError) as info:
        load_scene(write(tmp_path / "boom.py", "raise RuntimeError('boom')\n"))
    assert "Traceback" in info.value.details and "RuntimeError: boom" in info.value.details


class FakeClock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def touch_later(path, text, seconds):
    path.write_text(text)
    stat = path.stat()
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + int(seconds * 1e9)))


def settled_poll(watcher):
    """poll(), then again until a re-run it started has finished (the run has its own thread)."""
    result = watcher.poll()
    deadline = time.monotonic() + 60
    while result is None and watcher.loading and time.monotonic() < deadline:
        time.sleep(0.01)
        result = watcher.poll()
    return result


def test_watcher_reruns_on_save_and_keeps_the_last_good_scene_on_a_broken_edit(tmp_path):
    path = write(tmp_path / "live.py", TWO_KEYS.format(name="a", x=0))
    clock, errors = FakeClock(), io.StringIO()
    watcher = SceneWatcher(path, interval=0.25, clock=clock, stream=errors)
    first = watcher.scene
    assert watcher.poll() is None                       # nothing changed
    touch_later(path, TWO_KEYS.format(name="a", x=5), 1)
    assert watcher.poll() is None                       # not yet 0.25 s later: no check
    clock.now = 0.3
    changed = settled_poll(watcher)
    assert changed is not None and changed is not first
    assert changed.objects[0].keys[0, 0, 3] == 5.0

    touch_later(path, "import glinterp\nraise ValueError('half-typed edit')\n", 2)
    clock.now = 0.6
    assert settled_poll(watcher) is None
    assert watcher.scene is changed                     # the last good scene stays
    assert "ValueError: half-typed edit" in errors.getvalue()
    assert "keeping the last good scene" in errors.getvalue()

    touch_later(path, TWO_KEYS.format(name="b", x=9), 3)
    clock.now = 0.9
    assert settled_poll(watcher).objects[0].keys[0, 0, 3] == 9.0   # recovers once fixed


def test_geometry_is_getglinterpolation_and_positions_of_every_object():
    interp = glinterp.paper_interpolator("bezier")
    geometry = build_geometry(scene_from_interpolators([interp]), Settings(samples=13))
    assert geometry.sample_models.dtype == np.float32
    assert np.array_equal(geometry.sample_models, interp.getGLInterpolation(13, dtype=np.float32))
    assert np.array_equal(geometry.key_models, glinterp.to_gl(interp.keys, dtype=np.float32))
    assert np.allclose(geometry.paths[0], interp.positions(13))
    assert 0.5 <= geometry.cube_size <= 0.7     # a paper-sized cube, not swamping the ~4-unit scene


def test_settings_override_method_and_tension_on_copies():
    interp = glinterp.paper_interpolator("natural")
    geometry = build_geometry(scene_from_interpolators([interp]), Settings(11, "cardinal", 0.5))
    shown = geometry.objects[0]
    assert (shown.method, shown.tension) == ("cardinal", 0.5)
    assert interp.method == "natural"                     # the scene's own object is untouched
    expected = interp.copy(method="cardinal", tension=0.5).getGLInterpolation(11, dtype=np.float32)
    assert np.array_equal(geometry.sample_models, expected)


def test_a_method_an_interpolator_cannot_take_is_noted_and_it_keeps_its_own():
    three = glinterp.Interpolator("natural", keys=glinterp.paper_interpolator().keys[:3])
    geometry = build_geometry(scene_from_interpolators([three]), Settings(11, "cardinal"))
    assert geometry.objects[0].method == "natural"
    assert "needs at least 4 keys" in geometry.notes[0]


def test_camera_paths_give_eye_paths_and_markers_at_the_key_eyes():
    cam = glinterp.Interpolator()
    eyes = [(5, 0, 1), (0, 5, 2), (-5, 0, 3)]
    for eye in eyes:
        cam.look_at(eye, (0, 0, 0), (0, 0, 1))
    scene = scene_from_interpolators([glinterp.paper_interpolator(), cam])
    geometry = build_geometry(scene, Settings(11))
    markers = glinterp.from_gl(geometry.camera_markers)
    assert np.allclose(markers[:, :3, 3], eyes, atol=1e-6)
    assert np.allclose(geometry.eye_paths[0], cam.eye_positions(100), atol=1e-5)
    # A sight line per key, from the eye towards the point looked at.
    for eye, line in zip(eyes, geometry.eye_paths[1:]):
        assert np.allclose(line[0], eye, atol=1e-5)
        assert np.linalg.norm(line[1]) < np.linalg.norm(line[0])


def test_bounds_hold_every_cube_whatever_its_rotation():
    geometry = build_geometry(paper_scene(), Settings(11))
    box = geometry.bounds_points()
    low, high = box.min(axis=0), box.max(axis=0)
    samples = glinterp.from_gl(geometry.sample_models.astype(np.float64))
    unit = np.array([[x, y, z, 1] for x in (-.5, .5) for y in (-.5, .5) for z in (-.5, .5)])
    corners = np.einsum("nij,kj->nki", samples, unit * np.r_[[geometry.cube_size] * 3, 1.0])[..., :3]
    corners = corners.reshape(-1, 3)
    assert np.all(corners >= low - 1e-6) and np.all(corners <= high + 1e-6)
    assert cube_corners(np.zeros((1, 3)), 2.0).max() == pytest.approx(np.sqrt(3))


def test_moving_models_run_from_the_first_to_the_last_sample():
    geometry = build_geometry(paper_scene(), Settings(11))
    assert np.allclose(geometry.moving_models(0.0), geometry.sample_models[:1], atol=1e-6)
    assert np.allclose(geometry.moving_models(1.0), geometry.sample_models[-1:], atol=1e-6)


def test_sample_count_steps():
    assert next_sample_count(11, +1) == 12 and next_sample_count(11, -1) == 10
    assert next_sample_count(2, -1) == 2
    assert next_sample_count(1000, +1) == 1250 and next_sample_count(1250, -1) == 1000
    assert next_sample_count(MAX_SAMPLES - 1, +1) == MAX_SAMPLES == next_sample_count(MAX_SAMPLES, +1)


def test_scene_errors_are_glinterp_errors_and_non_interpolators_type_errors():
    assert issubclass(SceneError, glinterp.GlinterpError)
    with pytest.raises(TypeError, match="expected glinterp.Interpolator objects, got int 3"):
        scene_from_interpolators([glinterp.paper_interpolator(), 3])


@pytest.mark.parametrize("changes, error, message", [
    (dict(samples=1), glinterp.GlinterpError, "samples must be 2 .. 1,000,000, got 1"),
    (dict(samples=MAX_SAMPLES + 1), glinterp.GlinterpError, "samples must be 2 .. 1,000,000"),
    (dict(samples=2.5), TypeError, "samples must be an integer, got float 2.5"),
    (dict(samples=True), TypeError, "samples must be an integer, got bool"),
    (dict(method="spline"), glinterp.GlinterpError, "method must be one of natural, cardinal"),
    (dict(method=3), TypeError, "method must be a string"),
    (dict(tension=float("inf")), glinterp.GlinterpError, "tension must be finite"),
    (dict(tension=False), TypeError, "tension must be a number, got bool"),
])
def test_settings_reject_bad_values_and_types(changes, error, message):
    with pytest.raises(error, match=message):
        Settings(**changes)


def test_settings_keep_good_values_as_plain_numbers():
    settings = Settings(np.int64(40), "bezier", np.float32(0.5))
    assert (settings.samples, settings.method, settings.tension) == (40, "bezier", 0.5)
    assert type(settings.samples) is int and type(settings.tension) is float


def test_a_tension_the_curve_cannot_take_raises_but_a_method_it_cannot_take_is_noted(monkeypatch):
    """The tension is the user's own error; a method is a request some objects may not meet."""
    three = glinterp.Interpolator("natural", keys=glinterp.paper_interpolator().keys[:3])
    four = glinterp.paper_interpolator("cardinal")
    real_copy = glinterp.Interpolator.copy

    def copy(self, **changes):
        if changes.get("tension") == 123.0:
            raise glinterp.GlinterpError("tension 123.0 overflows")
        return real_copy(self, **changes)

    monkeypatch.setattr(glinterp.Interpolator, "copy", copy)
    for interp, settings in ((four, Settings(11, tension=123.0)),
                             (glinterp.paper_interpolator("natural"), Settings(11, "cardinal", 123.0))):
        with pytest.raises(glinterp.GlinterpError, match="tension 123.0 overflows"):
            build_geometry(scene_from_interpolators([interp]), settings)
    geometry = build_geometry(scene_from_interpolators([three]), Settings(11, "cardinal", 123.0))
    assert geometry.objects == [three] and "keeps method 'natural'" in geometry.notes[0]
