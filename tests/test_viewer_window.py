"""The real glfw window under Xvfb (pytest-xvfb provides the display).

The first tests share one child process (this very file run as a script), a
clean process as a user's: it opens the viewer on a live scene file and runs
a list of steps - keys, mouse, resize, minimize, live reload, play - through
the very callbacks glfw calls, each step recording what it saw (or its
error) in a JSON report. Each test checks one step, so one failure does not
hide the others. The other tests open the window inside the pytest process,
next to the session's EGL context: with Mesa, glXMakeCurrent fails
(BadAccess, aborting the process) while an EGL context is current, so the
viewer takes it off the thread for the window's lifetime and restores it.
"""

import io
import json
import os
import re
import subprocess
import sys
import textwrap
import time
import traceback
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from conftest import blue_mask, child_env, dark_mask, gl_unavailable, red_mask

pytestmark = pytest.mark.gl

WINDOW_UNAVAILABLE = 3
SIZE = (640, 480)
SCENE = """
import glinterp
cube = glinterp.paper_interpolator()
moved = {moved}
if moved:
    cube_size = 0.6
    cube = glinterp.Interpolator("natural")
    for x in (0, 1, 2):
        cube.ILoadIdentity(); cube.IglTranslated(x, 0, 0); cube.IPushMatrix()
"""


# -- the child process -------------------------------------------------------------------

class Driver:
    """Drives one viewer window through the steps below, in order."""

    def __init__(self, out):
        import glfw
        from glinterp.viewer.geometry import Settings
        from glinterp.viewer.scene import SceneWatcher
        from glinterp.viewer.window import Viewer, WindowUnavailable
        self.glfw, self.out = glfw, Path(out)
        self.scene_path = self.out / "live.py"
        self.scene_path.write_text(SCENE.format(moved=False))
        self.messages = io.StringIO()
        watcher = SceneWatcher(self.scene_path, interval=0.05)
        try:
            self.viewer = Viewer(watcher.scene, Settings(11), size=SIZE, watcher=watcher,
                                 screenshot_dir=self.out, stream=self.messages)
        except WindowUnavailable as exc:
            print(exc, file=sys.stderr)
            sys.exit(WINDOW_UNAVAILABLE)
        self.app, self.window = self.viewer.app, self.viewer.window

    def key(self, name, action=None, mods=0):
        glfw = self.glfw
        code = getattr(glfw, f"KEY_{name}")
        self.viewer.on_key(self.window, code, glfw.get_key_scancode(code),
                           glfw.PRESS if action is None else action, mods)

    def frames(self, count):
        return self.viewer.run(max_frames=self.viewer.frames + count)

    def frames_while_loading(self):
        """Frames until the scene script started by the next frame has run (on its own thread)."""
        self.frames(1)
        deadline = time.monotonic() + 60
        while self.viewer.watcher.loading and time.monotonic() < deadline:
            time.sleep(0.01)
            self.frames(1)

    def title(self):
        glfw = self.glfw
        return glfw.get_window_title(self.window) if hasattr(glfw, "get_window_title") else self.viewer.title()

    def shot(self):
        """S, and the path of the screenshot it saved."""
        before = set(self.out.glob("glinterp-*.png"))
        self.key("S")
        (path,) = set(self.out.glob("glinterp-*.png")) - before
        return str(path)

    # -- steps: each returns what it saw ------------------------------------------

    def step_open(self):
        self.frames(3)
        return dict(title=self.title(), framebuffer=list(self.viewer.target.size))

    def step_method_and_samples_keys(self):
        glfw = self.glfw
        self.key("3")                                       # bezier
        self.key("EQUAL"); self.key("EQUAL", glfw.REPEAT)   # 13 samples
        self.key("EQUAL", glfw.RELEASE)                     # releases do nothing
        self.frames(2)
        view, projection = self.app.matrices(self.viewer.target.size)
        return dict(title=self.title(), samples=self.app.settings.samples, method=self.app.method,
                    screenshot=self.shot(), view=view.tolist(), projection=projection.tolist())

    def step_next_method_and_tension(self):
        self.key("M")                                       # bezier -> geodesic
        self.key("RIGHT_BRACKET"); self.key("RIGHT_BRACKET")
        return dict(method=self.app.method, tension=self.app.tension)

    def step_mouse_and_reset(self):
        glfw, viewer, camera = self.glfw, self.viewer, self.app.camera
        azimuth, elevation, distance = camera.azimuth, camera.elevation, camera.distance
        glfw.set_cursor_pos(self.window, 100, 100)
        viewer.on_mouse_button(self.window, glfw.MOUSE_BUTTON_LEFT, glfw.PRESS, 0)
        viewer.on_cursor_pos(self.window, 160, 100)
        viewer.on_mouse_button(self.window, glfw.MOUSE_BUTTON_LEFT, glfw.RELEASE, 0)
        viewer.on_scroll(self.window, 0, 2)
        orbited, zoomed = camera.azimuth != azimuth, camera.distance < distance
        self.key("R")                                       # the default direction, framed again
        return dict(orbited=orbited, zoomed=zoomed,
                    reset=[camera.azimuth, camera.elevation] == [azimuth, elevation])

    def step_resize(self):
        self.glfw.set_window_size(self.window, 500, 400)
        for _ in range(50):
            self.frames(1)
            if tuple(self.viewer.target.size) == (500, 400):
                break
            time.sleep(0.02)
        return dict(framebuffer=list(self.viewer.target.size), screenshot=self.shot())

    def step_minimized(self):
        viewer = self.viewer
        viewer.on_framebuffer_size(self.window, 0, 0)       # a 0 x 0 framebuffer draws nothing
        drew = viewer.app.draw(viewer.target)
        self.key("S")                                       # says why, saves nothing
        self.frames(1)
        viewer.on_framebuffer_size(self.window, *self.glfw.get_framebuffer_size(self.window))
        return dict(drew=drew, messages=self.messages.getvalue())

    def step_live_reload(self):
        time.sleep(0.06)
        self.scene_path.write_text(SCENE.format(moved=True))
        os.utime(self.scene_path, (time.time() + 5, time.time() + 5))
        time.sleep(0.06)
        self.frames_while_loading()
        reloaded = len(self.app.scene.objects[0].keys)
        self.scene_path.write_text("raise RuntimeError('broken edit')\n")
        os.utime(self.scene_path, (time.time() + 10, time.time() + 10))
        time.sleep(0.06)
        self.frames_while_loading()
        return dict(reloaded_keys=reloaded, kept_keys=len(self.app.scene.objects[0].keys))

    def step_play(self):
        self.key("SPACE")
        self.viewer.frame(seconds=1.0)
        return dict(playing=self.app.playing, phase=self.app.phase, title=self.title(), screenshot=self.shot())

    def step_help_and_escape(self):
        self.key("H")
        self.key("ESCAPE")
        status = self.viewer.run()
        should_close = bool(self.glfw.window_should_close(self.window))
        self.viewer.close()
        return dict(run_after_escape=status, should_close=should_close, messages=self.messages.getvalue())


STEPS = [name for name in vars(Driver) if name.startswith("step_")]


def drive_window(out):
    """The child: run every step, recording each one's result or its traceback."""
    driver, report = Driver(out), {}
    for name in STEPS:
        try:
            report[name] = getattr(driver, name)()
        except Exception:
            report[name] = dict(error=traceback.format_exc())
    print(json.dumps(report))


# -- the tests of the child's steps ---------------------------------------------------------

@pytest.fixture(scope="module")
def display(xvfb):
    if not os.environ.get("DISPLAY"):
        gl_unavailable("no X display: install Xvfb (pytest-xvfb starts it) or run under a desktop")
    return os.environ["DISPLAY"]


@pytest.fixture(scope="module")
def child(display, tmp_path_factory):
    """The child's report and stderr, from one run of every step."""
    out = tmp_path_factory.mktemp("window")
    result = subprocess.run([sys.executable, __file__, str(out)], capture_output=True, text=True,
                            timeout=180, cwd=out, env=child_env())
    if result.returncode == WINDOW_UNAVAILABLE:
        gl_unavailable(f"glfw could not open a window: {result.stderr.strip()}")
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1]), result.stderr


def step(child, name):
    report, _ = child
    assert "error" not in report[name], report[name].get("error")
    return report[name]


def test_the_window_opens_with_the_paper_scene_and_its_title(child):
    seen = step(child, "step_open")
    assert seen["framebuffer"] == list(SIZE)
    assert "natural" in seen["title"] and "11 samples" in seen["title"] and "H: help" in seen["title"]


def test_number_and_plus_keys_change_the_method_and_the_samples(child):
    seen = step(child, "step_method_and_samples_keys")
    assert (seen["method"], seen["samples"]) == ("bezier", 13)
    assert "bezier" in seen["title"] and "13 samples" in seen["title"]


def test_the_screenshot_is_the_bezier_curve_seen_by_the_window_camera(child):
    import glinterp
    from glinterp.viewer.camera import project_points
    seen = step(child, "step_method_and_samples_keys")
    first = np.asarray(Image.open(seen["screenshot"]).convert("RGB"))
    assert first.shape == (SIZE[1], SIZE[0], 3)
    vp = np.array(seen["projection"]) @ np.array(seen["view"])
    keys = glinterp.paper_interpolator().keys[:, :3, 3]
    for pixel in project_points(keys[[0, -1]], vp, SIZE):
        column, row = np.round(pixel).astype(int)
        assert red_mask(first[row - 1:row + 2, column - 1:column + 2]).all()
    assert dark_mask(first).mean() > 0.02
    assert blue_mask(first).sum() == 0           # no moving cube before play


def test_the_window_shows_the_headless_picture_for_the_same_camera(child, egl_ctx):
    """One app, two backends: the window's screenshot and an offscreen render agree."""
    from glinterp.viewer.geometry import Settings
    from glinterp.viewer.headless import render_scene
    from glinterp.viewer.scene import paper_scene

    class Fixed:
        def __init__(self, view, projection):
            self._view, self._projection = np.array(view), np.array(projection)

        def view_matrix(self):
            return self._view

        def projection_matrix(self, aspect):
            return self._projection

    seen = step(child, "step_method_and_samples_keys")
    first = np.asarray(Image.open(seen["screenshot"]).convert("RGB"))
    headless, _ = render_scene(egl_ctx, paper_scene(), Settings(13, "bezier"), size=SIZE,
                               camera=Fixed(seen["view"], seen["projection"]))
    difference = np.abs(headless.astype(int) - first.astype(int)).max(axis=-1)
    assert difference.mean() < 3 and (difference > 48).mean() < 0.01


def test_m_steps_to_the_next_method_and_brackets_change_the_tension(child):
    seen = step(child, "step_next_method_and_tension")
    assert seen["method"] == "geodesic" and seen["tension"] == pytest.approx(0.2)


def test_mouse_orbits_and_zooms_and_r_resets_the_direction(child):
    seen = step(child, "step_mouse_and_reset")
    assert seen["orbited"] and seen["zoomed"] and seen["reset"]


def test_the_picture_follows_a_resize(child):
    seen = step(child, "step_resize")
    assert seen["framebuffer"] == [500, 400]
    assert np.asarray(Image.open(seen["screenshot"])).shape[:2] == (400, 500)


def test_a_minimized_window_draws_nothing_and_s_explains(child):
    seen = step(child, "step_minimized")
    assert seen["drew"] is False
    assert "the window is minimized: no screenshot" in seen["messages"]


def test_a_saved_scene_reloads_and_a_broken_edit_keeps_the_last_one(child):
    seen = step(child, "step_live_reload")
    assert seen["reloaded_keys"] == 3 and seen["kept_keys"] == 3
    _, stderr = child
    assert "RuntimeError: broken edit" in stderr and "keeping the last good scene" in stderr


def test_space_plays_the_moving_cube(child):
    seen = step(child, "step_play")
    assert seen["playing"] and seen["phase"] == pytest.approx(1.0 / 4.0) and "playing" in seen["title"]
    assert blue_mask(np.asarray(Image.open(seen["screenshot"]).convert("RGB"))).sum() > 50


def test_h_prints_the_help_and_escape_closes(child):
    seen = step(child, "step_help_and_escape")
    assert seen["run_after_escape"] == 0 and seen["should_close"]
    assert "Esc, Q" in seen["messages"]


# -- windows in this process ----------------------------------------------------------------

def open_viewer(scene, settings=None, **options):
    from glinterp.viewer.geometry import Settings
    from glinterp.viewer.window import Viewer, WindowUnavailable
    try:
        return Viewer(scene, settings or Settings(), visible=False, **options)
    except WindowUnavailable as exc:
        gl_unavailable(f"glfw could not open a window: {exc}")


def test_window_in_the_same_process_as_the_egl_context_and_egl_keeps_working(display, egl_ctx, tmp_path):
    import glfw
    from glinterp.viewer.geometry import Settings
    from glinterp.viewer.headless import render_scene
    from glinterp.viewer.scene import paper_scene

    before, _ = render_scene(egl_ctx, paper_scene(), Settings(11), size=(320, 240))
    viewer = open_viewer(paper_scene(), Settings(11), size=(320, 240), screenshot_dir=tmp_path)
    try:
        viewer.run(max_frames=2)
        viewer.on_key(viewer.window, glfw.KEY_2, 0, glfw.PRESS, 0)      # cardinal
        viewer.on_key(viewer.window, glfw.KEY_MINUS, 0, glfw.PRESS, 0)
        viewer.run(max_frames=4)
        assert (viewer.app.method, viewer.app.settings.samples) == ("cardinal", 10)
        shot = viewer.screenshot()
        assert red_mask(shot).sum() > 100 and dark_mask(shot).sum() > 100
    finally:
        viewer.close()
    after, _ = render_scene(egl_ctx, paper_scene(), Settings(11), size=(320, 240))
    assert egl_ctx.error == "GL_NO_ERROR"
    assert np.array_equal(before, after)


def test_c_flies_the_camera_along_the_scenes_camera_path(display):
    import glfw
    from glinterp.viewer.app import FLIGHT_SECONDS
    from glinterp.viewer.geometry import Settings
    from glinterp.viewer.scene import load_scene

    scene = load_scene(Path(__file__).parents[1] / "examples" / "scenes" / "camera_flythrough.py")
    path = scene.camera_paths[0]
    viewer = open_viewer(scene, Settings(21), size=(320, 240), stream=io.StringIO())
    size = viewer.target.size
    try:
        orbit_view = viewer.app.matrices(size)[0]
        viewer.on_key(viewer.window, glfw.KEY_C, 0, glfw.PRESS, 0)
        assert viewer.app.flying and "flying" in viewer.title()
        viewer.frame(seconds=FLIGHT_SECONDS / 2)
        start, end = path.domain
        view = viewer.app.matrices(size)[0]
        assert np.allclose(view, path.IgluLookAt(start + 0.5 * (end - start)))
        assert not np.allclose(view, orbit_view)
        viewer.frame(seconds=FLIGHT_SECONDS)            # the flight ends, the orbit camera is back
        assert not viewer.app.flying and np.allclose(viewer.app.matrices(size)[0], orbit_view)
        assert "flying" not in viewer.title()
    finally:
        viewer.close()


def test_c_without_a_camera_path_says_how_to_make_one(display):
    import glfw
    from glinterp.viewer.scene import paper_scene
    messages = io.StringIO()
    viewer = open_viewer(paper_scene(), size=(160, 120), stream=messages)
    try:
        viewer.on_key(viewer.window, glfw.KEY_C, 0, glfw.PRESS, 0)
        assert not viewer.app.flying and "IgluLookAt" in messages.getvalue()
    finally:
        viewer.close()


def test_a_window_larger_than_the_gl_can_draw_is_refused(display):
    from glinterp.viewer.scene import paper_scene
    from glinterp.viewer.targets import FramebufferSizeError
    with pytest.raises(FramebufferSizeError, match=r"20000x100 pixels is more than .* at most"):
        open_viewer(paper_scene(), size=(20000, 100))


def test_glinterp_show_opens_and_closes_the_window(display, tmp_path):
    result = subprocess.run([sys.executable, "-c", textwrap.dedent("""
        import glinterp
        interp = glinterp.paper_interpolator("cardinal")
        print("status", glinterp.show(interp, samples=5, max_frames=3))
        """)], capture_output=True, text=True, timeout=120, cwd=tmp_path, env=child_env())
    if "cannot open" in result.stderr or "WindowUnavailable" in result.stderr:
        gl_unavailable(f"glfw could not open a window: {result.stderr.strip()[-300:]}")
    assert result.returncode == 0, result.stderr
    assert "status 0" in result.stdout


@pytest.mark.parametrize("options, error, message", [
    (dict(samples="many"), TypeError, "samples must be an integer"),
    (dict(samples=1), "GlinterpError", "samples must be 2 .. 1,000,000"),
    (dict(method="spline"), "GlinterpError", "method must be one of"),
    (dict(tension=float("nan")), "GlinterpError", "tension must be finite"),
    (dict(tension="0.5"), TypeError, "tension must be a number"),
    (dict(size=(640,)), TypeError, "size must be"),
    (dict(size=(0, 480)), "GlinterpError", "size must be positive"),
    (dict(max_frames=True), TypeError, "max_frames must be an integer"),
])
def test_show_rejects_bad_options_before_opening_a_window(options, error, message):
    import glinterp
    error = getattr(glinterp, error) if isinstance(error, str) else error
    with pytest.raises(error, match=message):
        glinterp.show(glinterp.paper_interpolator(), **options)


def test_show_rejects_what_is_not_an_interpolator():
    import glinterp
    with pytest.raises(TypeError, match="expected glinterp.Interpolator objects, got str"):
        glinterp.show("paper")


def test_every_method_has_a_number_key_in_the_help_the_title_and_the_window(display):
    import glfw
    import glinterp
    from glinterp.viewer.scene import paper_scene
    from glinterp.viewer.window import HELP, KEYS_SUMMARY
    numbers = " ".join(str(k + 1) for k in range(len(glinterp.METHODS)))
    assert re.search(rf"\n  {numbers} +method {' / '.join(glinterp.METHODS)} ", HELP), HELP
    assert f"keys: 1-{len(glinterp.METHODS)} method" in KEYS_SUMMARY and "W save keys" in KEYS_SUMMARY
    assert "W          write the shown curves" in HELP
    viewer = open_viewer(paper_scene(), size=(160, 120), stream=io.StringIO())
    try:
        for k, method in enumerate(glinterp.METHODS):
            viewer.on_key(viewer.window, getattr(glfw, f"KEY_{k + 1}"), 0, glfw.PRESS, 0)
            assert viewer.app.method == method and f"glinterp - {method} -" in viewer.title()
        viewer.on_key(viewer.window, glfw.KEY_M, 0, glfw.PRESS, 0)      # M wraps to the first method
        assert viewer.app.method == glinterp.METHODS[0]
    finally:
        viewer.close()


if __name__ == "__main__":
    drive_window(sys.argv[-1])
