"""Reloading as users expect: the scene's own settings, the camera, a method a
scene cannot take, a script that blocks, and one-line syntax errors.

The app tests draw on the session's headless EGL context; the window tests
open a hidden glfw window under Xvfb (pytest-xvfb), in this process.
"""

import io
import os
import textwrap
import time

import numpy as np
import pytest

import glinterp
from glinterp.viewer.app import ViewerApp
from glinterp.viewer.geometry import Settings
from glinterp.viewer.scene import SceneError, SceneWatcher, load_scene
from conftest import gl_unavailable

LINE = """
import glinterp
line = glinterp.Interpolator({method!r})
for x in {xs}:
    line.ILoadIdentity(); line.IglTranslated(x, 0, 0); line.IglRotated(30 * x, 1, 0, 0); line.IPushMatrix()
"""
SLEEPING = "import time\ntime.sleep({seconds})\n" + LINE


def scene_text(method="natural", xs=(0, 1, 2, 3), extra=""):
    return LINE.format(method=method, xs=tuple(xs)) + textwrap.dedent(extra)


def scene(tmp_path, text, name="scene.py"):
    path = tmp_path / name
    path.write_text(text)
    return load_scene(path)


def later(path, text, seconds):
    """Write ``text`` and move the modification time ``seconds`` on (coarse file-system clocks)."""
    path.write_text(text)
    stat = path.stat()
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + int(seconds * 1e9)))


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


@pytest.fixture
def app(egl_ctx, tmp_path):
    viewer_app = ViewerApp(egl_ctx, scene(tmp_path, scene_text(), "first.py"), Settings(11))
    viewer_app.update()
    yield viewer_app
    viewer_app.release()


# -- the scene's own settings ---------------------------------------------------------------

def test_a_reload_takes_the_scenes_new_sample_count_and_cube_size(app, tmp_path):
    app.set_scene(scene(tmp_path, scene_text(extra="samples = 5\ncube_size = 0.3\n")))
    app.update()
    assert app.settings.samples == 5 and len(app.geometry.sample_models) == 5
    assert app.geometry.cube_size == 0.3 and app.renderer.cube_size == 0.3
    app.change(samples=8)                                   # the user's + and - still work
    app.set_scene(scene(tmp_path, scene_text(xs=(0, 1, 2, 4), extra="samples = 5\n"), "moved.py"))
    app.update()
    assert app.settings.samples == 8                        # samples unchanged in the file: the user's stay


def test_a_method_changed_in_the_file_wins_over_the_viewers_choice(app, tmp_path):
    app.change(method="bezier")
    app.set_scene(scene(tmp_path, scene_text(xs=(0, 1, 2, 5))))   # keys moved, method the same
    assert app.method == "bezier"
    another = scene_text(xs=(0, 1, 2, 5)) + LINE.replace("line", "other").format(method="natural", xs=(0, 1))
    app.set_scene(scene(tmp_path, another, "another.py"))        # one more curve of the same method
    assert app.method == "bezier" and len(app.geometry.objects) == 2
    app.set_scene(scene(tmp_path, scene_text("geodesic", xs=(0, 1, 2, 5)), "geodesic.py"))
    assert app.settings.method is None and app.method == "geodesic"
    assert app.geometry.objects[0].method == "geodesic"


# -- the camera -------------------------------------------------------------------------------

def test_the_camera_reframes_to_the_new_scene_unless_the_user_moved_it(app, tmp_path):
    far = scene(tmp_path, scene_text(xs=(100, 110, 120, 130)), "far.py")
    app.set_scene(far)
    app.update()
    low, high = app.geometry.bounds_points().min(axis=0), app.geometry.bounds_points().max(axis=0)
    np.testing.assert_allclose(app.camera.target, (low + high) / 2)
    assert app.camera.distance > 10                        # backed off to fit the larger scene

    app.camera.orbit(40, 0)
    app.camera_moved = True                                 # what the window's mouse handlers set
    target, azimuth = app.camera.target.copy(), app.camera.azimuth
    app.set_scene(scene(tmp_path, scene_text(), "near.py"))
    app.update()
    assert np.array_equal(app.camera.target, target) and app.camera.azimuth == azimuth
    app.home(4 / 3)                                         # R: framed again, and reloads reframe again
    assert not app.camera_moved


# -- a method the scene cannot take ------------------------------------------------------------

def test_the_title_shows_the_method_drawn_and_why_not_the_one_chosen(app, tmp_path):
    app.set_scene(scene(tmp_path, scene_text("geodesic", xs=(0, 1, 2)), "three.py"))
    app.change(method="cardinal")
    status = app.status()
    assert app.method == "geodesic" and app.requested_method == "cardinal"
    assert "glinterp - geodesic (cardinal cannot be drawn: method 'cardinal' needs at least 4 keys" in status
    assert "got 3)" in status
    assert np.array_equal(app.geometry.sample_models,
                          app.scene.objects[0].getGLInterpolation(11, dtype=np.float32))   # what is drawn
    app.change(method="natural")
    assert app.status().startswith("glinterp - natural - 11 samples")


# -- scripts that block or do not parse ---------------------------------------------------------

def test_a_blocking_script_is_abandoned_after_the_timeout(tmp_path):
    path = tmp_path / "sleeps.py"
    path.write_text(SLEEPING.format(seconds=30, method="natural", xs=(0, 1)))
    started = time.monotonic()
    with pytest.raises(SceneError, match=r"did not finish within 0.2 s .*abandoned"):
        load_scene(path, timeout=0.2)
    assert time.monotonic() - started < 10                 # not the script's 30 s


def test_a_blocking_reload_never_blocks_poll_and_keeps_the_last_good_scene(tmp_path):
    path = tmp_path / "live.py"
    path.write_text(scene_text())
    clock, errors = Clock(), io.StringIO()
    watcher = SceneWatcher(path, interval=0.1, clock=clock, stream=errors, timeout=5.0)
    good = watcher.scene
    later(path, SLEEPING.format(seconds=30, method="natural", xs=(0, 1)), 1)
    clock.now = 1.0
    started = time.monotonic()
    assert watcher.poll() is None and watcher.loading
    assert watcher.poll() is None
    assert time.monotonic() - started < 5                  # the script sleeps 30 s; poll does not wait
    clock.now = 7.0                                         # past the 5 s deadline
    assert watcher.poll() is None and not watcher.loading
    assert watcher.scene is good and "did not finish within 5 s" in watcher.problem
    assert "keeping the last good scene" in errors.getvalue()
    later(path, scene_text(xs=(0, 1, 2, 7)), 2)             # the next save loads again
    clock.now = 8.0
    deadline = time.monotonic() + 60
    reloaded = watcher.poll()
    while reloaded is None and watcher.loading and time.monotonic() < deadline:
        time.sleep(0.01)
        reloaded = watcher.poll()
    assert reloaded.objects[0].keys[-1, 0, 3] == 7.0 and watcher.problem is None


def test_a_syntax_error_names_its_line_once(tmp_path):
    path = tmp_path / "typo.py"
    path.write_text("import glinterp\nx = (1,\n")
    with pytest.raises(SceneError) as info:
        load_scene(path)
    message = str(info.value)
    assert message.count("line") == 1 and message.endswith("(line 2)"), message
    assert "SyntaxError: " in message and "typo.py, line" not in message


# -- in the window --------------------------------------------------------------------------------

@pytest.fixture
def window(xvfb, tmp_path):
    from glinterp.viewer.window import Viewer, WindowUnavailable
    if not os.environ.get("DISPLAY"):
        gl_unavailable("no X display: install Xvfb (pytest-xvfb starts it)")
    path = tmp_path / "live.py"
    path.write_text(scene_text("geodesic", xs=(0, 1, 2)))
    watcher = SceneWatcher(path, interval=0.01, timeout=30.0, stream=io.StringIO())
    messages = io.StringIO()
    try:
        viewer = Viewer(watcher.scene, Settings(11), size=(320, 240), watcher=watcher, visible=False,
                        screenshot_dir=tmp_path, stream=messages)
    except WindowUnavailable as exc:
        gl_unavailable(f"glfw could not open a window: {exc}")
    yield viewer, path, messages
    viewer.close()


def press(viewer, name):
    import glfw
    viewer.on_key(viewer.window, getattr(glfw, f"KEY_{name}"), 0, glfw.PRESS, 0)


def test_the_window_keeps_drawing_while_a_scene_script_blocks(window):
    import glfw
    viewer, path, _ = window
    viewer.run(max_frames=2)
    later(path, SLEEPING.format(seconds=30, method="natural", xs=(0, 1)), 1)
    time.sleep(0.05)
    start, frames = time.monotonic(), viewer.frames
    while time.monotonic() - start < 1.0:
        glfw.poll_events()
        viewer.frame()
    assert viewer.frames - frames >= 5                     # frames went on during the 30 s sleep
    assert "loading the scene" in glfw.get_window_title(viewer.window)
    assert len(viewer.app.scene.objects[0].keys) == 3     # the last good scene is drawn


def test_the_window_title_says_why_cardinal_is_not_drawn(window):
    import glfw
    viewer, _, _ = window
    press(viewer, "2")
    viewer.frame()
    title = glfw.get_window_title(viewer.window)
    assert title.startswith("glinterp - geodesic (cardinal cannot be drawn: method 'cardinal' needs at least 4")


def test_w_writes_the_shown_curves_as_keyframe_files(window, tmp_path):
    viewer, _, messages = window
    press(viewer, "1")                                      # natural, a method the 3 keys can take
    press(viewer, "W")
    (saved,) = tmp_path.glob("live-*.json")
    assert f"saved {saved}" in messages.getvalue()
    loaded = glinterp.keyframes.load(saved)
    assert loaded.method == "natural"
    assert np.array_equal(loaded.keys, viewer.app.scene.objects[0].keys)


def test_a_syntax_error_in_a_module_the_scene_imports_names_both_places(tmp_path, monkeypatch):
    (tmp_path / "helper_with_typo.py").write_text("x = (1,\n")
    path = tmp_path / "uses.py"
    path.write_text("import sys\nimport glinterp\nimport helper_with_typo\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    with pytest.raises(SceneError) as info:
        load_scene(path)
    message = str(info.value)
    assert "helper_with_typo.py, line 1)" in message and message.endswith("(line 3)"), message
