"""The real glfw window under Xvfb (pytest-xvfb provides the display).

The main test runs the window in a child process (this very file run as a
script), a clean process as a user's: it opens the viewer, renders frames,
sends keys and mouse events through the very callbacks glfw calls, saves
screenshots and reports what happened as JSON; the test checks it all and
reads the screenshots back. A second test opens the window inside the pytest
process, next to the session's EGL context: with Mesa, glXMakeCurrent fails
(BadAccess, aborting the process) while an EGL context is current, so the
viewer takes it off the thread for the window's lifetime and restores it.
"""

import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

pytestmark = pytest.mark.gl

WINDOW_UNAVAILABLE = 3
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


def drive_window(out):
    """The child: open the viewer on a live scene and exercise it."""
    import io
    import glfw
    from viewer.geometry import Settings
    from viewer.scene import SceneWatcher
    from viewer.window import Viewer, WindowUnavailable
    out = Path(out)
    scene_path = out / "live.py"
    scene_path.write_text(SCENE.format(moved=False))
    messages = io.StringIO()
    watcher = SceneWatcher(scene_path, interval=0.05)
    try:
        viewer = Viewer(watcher.scene, Settings(11), size=(640, 480), watcher=watcher,
                        screenshot_dir=out, stream=messages)
    except WindowUnavailable as exc:
        print(exc, file=sys.stderr)
        sys.exit(WINDOW_UNAVAILABLE)
    window, report = viewer.window, {}

    def key(name, action=glfw.PRESS, mods=0):
        code = getattr(glfw, f"KEY_{name}")
        viewer.on_key(window, code, glfw.get_key_scancode(code), action, mods)

    def frames(count):
        return viewer.run(max_frames=viewer.frames + count)

    def title():
        return glfw.get_window_title(window) if hasattr(glfw, "get_window_title") else viewer.title()

    frames(3)
    report["first_title"] = title()
    report["framebuffer"] = list(viewer.framebuffer_size)
    key("3")                                  # bezier
    key("EQUAL"); key("EQUAL", glfw.REPEAT)    # 13 samples
    key("EQUAL", glfw.RELEASE)                # releases do nothing
    frames(2)
    report["title"] = title()
    report["samples"] = viewer.settings.samples
    report["method"] = viewer.method
    key("S")
    view, projection = viewer.matrices()
    report["view_projection"] = (projection @ view).tolist()
    report["view"], report["projection"] = view.tolist(), projection.tolist()

    key("M")                                  # bezier -> geodesic
    key("RIGHT_BRACKET"); key("RIGHT_BRACKET")
    report["after_m"], report["tension"] = viewer.method, viewer.tension

    # Mouse: a left drag orbits, the wheel zooms.
    azimuth, elevation, distance = viewer.camera.azimuth, viewer.camera.elevation, viewer.camera.distance
    glfw.set_cursor_pos(window, 100, 100)
    viewer.on_mouse_button(window, glfw.MOUSE_BUTTON_LEFT, glfw.PRESS, 0)
    viewer.on_cursor_pos(window, 160, 100)
    viewer.on_mouse_button(window, glfw.MOUSE_BUTTON_LEFT, glfw.RELEASE, 0)
    viewer.on_scroll(window, 0, 2)
    report["orbited"] = viewer.camera.azimuth != azimuth
    report["zoomed"] = viewer.camera.distance < distance
    key("R")
    # R frames the current curves again from the default direction.
    report["reset"] = (viewer.camera.azimuth, viewer.camera.elevation) == (azimuth, elevation)

    # Resize: the real window, the real framebuffer-size callback.
    glfw.set_window_size(window, 500, 400)
    for _ in range(50):
        frames(1)
        if tuple(viewer.framebuffer_size) == (500, 400):
            break
        time.sleep(0.02)
    report["resized"] = list(viewer.framebuffer_size)
    key("S")
    # Minimized: a 0 x 0 framebuffer draws nothing and does not fail.
    viewer.on_framebuffer_size(window, 0, 0)
    report["drew_minimized"] = viewer.draw()
    frames(1)
    viewer.on_framebuffer_size(window, *glfw.get_framebuffer_size(window))

    # Live mode: a saved edit replaces the scene, a broken one keeps it.
    time.sleep(0.06)
    scene_path.write_text(SCENE.format(moved=True))
    os.utime(scene_path, (time.time() + 5, time.time() + 5))
    time.sleep(0.06)
    frames(1)
    report["reloaded_keys"] = len(viewer.scene.objects[0])
    scene_path.write_text("raise RuntimeError('broken edit')\n")
    os.utime(scene_path, (time.time() + 10, time.time() + 10))
    time.sleep(0.06)
    frames(1)
    report["kept_keys"] = len(viewer.scene.objects[0])

    # Play, then close mid-animation: run() returns 0.
    key("SPACE")
    viewer.frame(seconds=1.0)
    report["playing"] = viewer.playing
    key("S")
    key("H")
    key("ESCAPE")
    report["run_after_escape"] = viewer.run()
    report["should_close"] = bool(glfw.window_should_close(window))
    viewer.close()
    report["messages"] = messages.getvalue()
    report["screenshots"] = sorted(str(p) for p in out.glob("glinterp-*.png"))
    print(json.dumps(report))


def run_child(tmp_path, *args):
    return subprocess.run([sys.executable, __file__, *args, str(tmp_path)], capture_output=True, text=True,
                          timeout=120, cwd=tmp_path)


@pytest.fixture
def display(xvfb):
    from conftest import gl_unavailable
    if not os.environ.get("DISPLAY"):
        gl_unavailable("no X display: install Xvfb (pytest-xvfb starts it) or run under a desktop")
    return os.environ["DISPLAY"]


def child_report(tmp_path, *args):
    from conftest import gl_unavailable
    result = run_child(tmp_path, *args)
    if result.returncode == WINDOW_UNAVAILABLE:
        gl_unavailable(f"glfw could not open a window: {result.stderr.strip()}")
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout.strip().splitlines()[-1]), result


def test_real_window_keys_mouse_resize_live_reload_and_screenshots(display, tmp_path, egl_ctx):
    import glinterp
    from test_render_paper import dark_mask, red_mask
    from viewer.camera import project_points
    from viewer.geometry import Settings, build_geometry
    from viewer.headless import Offscreen
    from viewer.renderer import Renderer
    from viewer.scene import paper_scene

    report, result = child_report(tmp_path, "drive")
    assert report["framebuffer"] == [640, 480]
    assert "natural" in report["first_title"] and "11 samples" in report["first_title"]
    assert "H: help" in report["first_title"]
    assert (report["method"], report["samples"]) == ("bezier", 13)
    assert "bezier" in report["title"] and "13 samples" in report["title"]
    assert report["after_m"] == "geodesic" and report["tension"] == pytest.approx(0.2)
    assert report["orbited"] and report["zoomed"] and report["reset"]
    assert report["resized"] == [500, 400]
    assert report["drew_minimized"] is False
    assert report["reloaded_keys"] == 3 and report["kept_keys"] == 3
    assert "RuntimeError: broken edit" in result.stderr and "keeping the last good scene" in result.stderr
    assert report["playing"] and report["run_after_escape"] == 0 and report["should_close"]
    assert "Esc, Q" in report["messages"]           # H printed the help
    first, resized, playing = (np.asarray(Image.open(p).convert("RGB")) for p in report["screenshots"])
    assert first.shape == (480, 640, 3) and resized.shape == (400, 500, 3)

    # The screenshot shows the bezier curve: red where its keys project, dark samples.
    vp = np.array(report["view_projection"])
    keys = glinterp.paper_interpolator().keys[:, :3, 3]
    for pixel in project_points(keys[[0, -1]], vp, (640, 480)):
        column, row = np.round(pixel).astype(int)
        assert red_mask(first[row - 1:row + 2, column - 1:column + 2]).all()
    assert dark_mask(first).mean() > 0.02
    # ... and it is the headless renderer's picture with the same camera: one renderer.
    renderer, target = Renderer(egl_ctx), Offscreen(egl_ctx, (640, 480))
    renderer.upload(build_geometry(paper_scene(), Settings(13, "bezier")))
    target.use()
    renderer.draw(np.array(report["view"]), np.array(report["projection"]), (640, 480))
    headless = target.read_rgb()
    target.release()
    renderer.release()
    difference = np.abs(headless.astype(int) - first.astype(int)).max(axis=-1)
    assert difference.mean() < 3 and (difference > 48).mean() < 0.01
    # The moving cube (blue) shows while playing, and only then.
    def blue(image):
        image = image.astype(int)
        return ((image[..., 2] > 150) & (image[..., 2] > image[..., 0] + 60)).sum()
    assert blue(playing) > 50 and blue(first) == 0


def test_window_in_the_same_process_as_the_egl_context_and_egl_keeps_working(display, egl_ctx, tmp_path):
    import glfw
    from conftest import gl_unavailable
    from test_render_paper import dark_mask, red_mask
    from viewer.geometry import Settings
    from viewer.headless import render_scene
    from viewer.scene import paper_scene
    from viewer.window import Viewer, WindowUnavailable

    before, _ = render_scene(egl_ctx, paper_scene(), Settings(11), size=(320, 240))
    try:
        viewer = Viewer(paper_scene(), Settings(11), size=(320, 240), screenshot_dir=tmp_path, visible=False)
    except WindowUnavailable as exc:
        gl_unavailable(f"glfw could not open a window: {exc}")
    try:
        viewer.run(max_frames=2)
        viewer.on_key(viewer.window, glfw.KEY_2, 0, glfw.PRESS, 0)      # cardinal
        viewer.on_key(viewer.window, glfw.KEY_MINUS, 0, glfw.PRESS, 0)
        viewer.run(max_frames=4)
        assert (viewer.method, viewer.settings.samples) == ("cardinal", 10)
        shot = viewer.screenshot()
        assert red_mask(shot).sum() > 100 and dark_mask(shot).sum() > 100
        # Minimized: S explains instead of failing inside the glfw callback.
        viewer.on_framebuffer_size(viewer.window, 0, 0)
        viewer.on_key(viewer.window, glfw.KEY_S, 0, glfw.PRESS, 0)
        viewer.frame()
        assert list(tmp_path.glob("*.png")) == []
    finally:
        viewer.close()
    after, _ = render_scene(egl_ctx, paper_scene(), Settings(11), size=(320, 240))
    assert egl_ctx.error == "GL_NO_ERROR"
    assert np.array_equal(before, after)


def test_c_flies_the_camera_along_the_scenes_camera_path(display, tmp_path):
    import glfw
    from conftest import gl_unavailable
    from viewer.geometry import Settings
    from viewer.scene import load_scene
    from viewer.window import FLIGHT_SECONDS, Viewer, WindowUnavailable

    scene = load_scene(Path(__file__).parents[1] / "examples" / "scenes" / "camera_flythrough.py")
    path = scene.camera_paths[0]
    messages = __import__("io").StringIO()
    try:
        viewer = Viewer(scene, Settings(21), size=(320, 240), visible=False, stream=messages)
    except WindowUnavailable as exc:
        gl_unavailable(f"glfw could not open a window: {exc}")
    try:
        orbit_view = viewer.matrices()[0]
        viewer.on_key(viewer.window, glfw.KEY_C, 0, glfw.PRESS, 0)
        assert viewer.flying and "flying" in viewer.title()
        viewer.frame(seconds=FLIGHT_SECONDS / 2)
        start, end = path.domain
        view = viewer.matrices()[0]
        assert np.allclose(view, path.IgluLookAt(start + 0.5 * (end - start)))
        assert not np.allclose(view, orbit_view)
        viewer.frame(seconds=FLIGHT_SECONDS)            # the flight ends, the orbit camera is back
        assert not viewer.flying and np.allclose(viewer.matrices()[0], orbit_view)
    finally:
        viewer.close()


def test_c_without_a_camera_path_says_how_to_make_one(display):
    import glfw
    import io
    from conftest import gl_unavailable
    from viewer.scene import paper_scene
    from viewer.window import Viewer, WindowUnavailable
    messages = io.StringIO()
    try:
        viewer = Viewer(paper_scene(), size=(160, 120), visible=False, stream=messages)
    except WindowUnavailable as exc:
        gl_unavailable(f"glfw could not open a window: {exc}")
    try:
        viewer.on_key(viewer.window, glfw.KEY_C, 0, glfw.PRESS, 0)
        assert not viewer.flying and "IgluLookAt" in messages.getvalue()
    finally:
        viewer.close()


def test_glinterp_show_opens_and_closes_the_window(display, tmp_path):
    result = subprocess.run([sys.executable, "-c", textwrap.dedent("""
        import glinterp
        interp = glinterp.paper_interpolator("cardinal")
        print("status", glinterp.show(interp, samples=5, max_frames=3))
        """)], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    if "cannot open" in result.stderr or "WindowUnavailable" in result.stderr:
        from conftest import gl_unavailable
        gl_unavailable(f"glfw could not open a window: {result.stderr.strip()[-300:]}")
    assert result.returncode == 0, result.stderr
    assert "status 0" in result.stdout


if __name__ == "__main__":
    drive_window(sys.argv[-1])
