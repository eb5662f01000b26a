"""The library's later methods and measures in the viewer: the minimum-acceleration
method drawn as the paper's constant-rate turn, the acceleration cost in the
title (checked against an independent finite-difference cost), and the closed
camera orbit of examples/scenes/closed_orbit.py, rendered headless and flown
in a window (Xvfb, pytest-xvfb)."""

import io
import os
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import glinterp
from glinterp.viewer.app import FLIGHT_SECONDS, ViewerApp
from glinterp.viewer.geometry import Settings, build_geometry
from glinterp.viewer.headless import render_scene
from glinterp.viewer.scene import load_scene, paper_scene
from conftest import dark_mask, gl_unavailable, red_mask

pytestmark = pytest.mark.gl

SCENES = Path(__file__).parents[1] / "examples" / "scenes"


def finite_difference_cost(interp, n=20001):
    """(rotation, translation) acceleration cost by second differences of dense samples:
    body angular velocity from scipy's rotation vectors of R_i^T R_{i+1}, positions by
    central second differences, integrated with the midpoint rule."""
    start, end = interp.domain
    t = np.linspace(start, end, n)
    h = t[1] - t[0]
    poses = interp(t)
    rotations = poses[:, :3, :3]
    relative = np.einsum("nji,njk->nik", rotations[:-1], rotations[1:])
    omega = Rotation.from_matrix(relative).as_rotvec() / h
    angular = np.diff(omega, axis=0) / h
    positions = poses[:, :3, 3]
    linear = (positions[2:] - 2 * positions[1:-1] + positions[:-2]) / h ** 2
    return float((angular ** 2).sum() * h), float((linear ** 2).sum() * h)


def test_the_fifth_method_has_key_5_and_is_a_choice_of_render():
    from glinterp.viewer.cli import build_parser
    from glinterp.viewer.window import HELP
    assert glinterp.METHODS[4] == "min_acceleration"
    assert "5" in HELP.split("method")[0] and "min_acceleration" in HELP
    args = build_parser().parse_args(["render", "out.png", "--method", "min_acceleration"])
    assert args.method == "min_acceleration"


def test_min_acceleration_draws_the_papers_example_as_a_constant_rate_turn(egl_ctx):
    geometry = build_geometry(paper_scene(), Settings(11, "min_acceleration"))
    poses = np.transpose(geometry.sample_models.reshape(-1, 4, 4), (0, 2, 1))   # from column-major
    # A constant-rate turn about x: 0 .. 2 pi in 10 equal steps, the x axis fixed.
    np.testing.assert_allclose(poses[:, :3, 0], np.tile([1.0, 0.0, 0.0], (11, 1)), atol=1e-6)
    angles = np.unwrap(np.arctan2(poses[:, 2, 1], poses[:, 1, 1]))
    np.testing.assert_allclose(np.diff(angles), 2 * np.pi / 10, atol=1e-5)
    pixels, _ = render_scene(egl_ctx, paper_scene(), Settings(11, "min_acceleration"), size=(640, 480))
    assert red_mask(pixels).sum() > 500 and dark_mask(pixels).sum() > 500


@pytest.mark.parametrize("method", ["natural", "min_acceleration"])
def test_the_title_shows_the_first_curves_acceleration_cost(egl_ctx, method):
    app = ViewerApp(egl_ctx, paper_scene(), Settings(11, method))
    try:
        status = app.status()
        cost = app.geometry.objects[0].cost("acceleration")
        assert app.cost == cost
        assert (f"acceleration cost {cost.total:.4g} (rotation {cost.rotation:.4g}, "
                f"translation {cost.translation:.4g})") in status
        rotation, translation = finite_difference_cost(app.geometry.objects[0])
        assert cost.rotation == pytest.approx(rotation, rel=2e-3, abs=1e-3)
        assert cost.translation == pytest.approx(translation, rel=2e-3)
        if method == "natural":
            assert cost.rotation == pytest.approx(1555, rel=5e-3)   # measured independently for the paper
        else:
            assert cost.rotation <= 1e-6                             # the constant-rate turn
    finally:
        app.release()


def test_the_closed_orbit_renders_headless(egl_ctx):
    scene = load_scene(SCENES / "closed_orbit.py")
    assert scene.camera_paths and all(path.closed for path in scene.camera_paths)
    pixels, _ = render_scene(egl_ctx, scene, Settings(scene.samples or 11), size=(480, 360))
    assert egl_ctx.error == "GL_NO_ERROR"
    assert (~(np.abs(pixels.astype(int) - pixels[0, 0].astype(int)).max(axis=-1) <= 3)).mean() > 0.01


def test_c_flies_the_closed_orbit_round_to_its_start(xvfb):
    import glfw
    from glinterp.viewer.window import Viewer, WindowUnavailable
    if not os.environ.get("DISPLAY"):
        gl_unavailable("no X display: install Xvfb (pytest-xvfb starts it)")
    scene = load_scene(SCENES / "closed_orbit.py")
    path = scene.camera_paths[0]
    try:
        viewer = Viewer(scene, Settings(scene.samples or 11), size=(320, 240), visible=False, stream=io.StringIO())
    except WindowUnavailable as exc:
        gl_unavailable(f"glfw could not open a window: {exc}")
    try:
        size = viewer.target.size
        viewer.on_key(viewer.window, glfw.KEY_C, 0, glfw.PRESS, 0)
        assert viewer.app.flying
        start, end = path.domain
        seen = []
        for _ in range(4):
            viewer.frame(seconds=FLIGHT_SECONDS / 4 * 0.999)
            seen.append(viewer.app.matrices(size)[0])
        phases = np.arange(1, 5) * 0.999 / 4
        for view, phase in zip(seen, phases):
            np.testing.assert_allclose(view, path(start + phase * (end - start)), atol=1e-9)
        # Closed: the flight ends where it began, as smoothly as it went.
        np.testing.assert_allclose(path(end), path(start), atol=1e-9)
        assert red_mask(viewer.screenshot()).sum() + dark_mask(viewer.screenshot()).sum() > 100
    finally:
        viewer.close()


def test_a_flight_starts_at_the_first_key_eye_without_its_marker_filling_the_view(egl_ctx):
    """The eye sits inside its key's camera marker at the start of a flight: markers and
    eye paths are hidden while flying, so the scene is what is seen."""
    from glinterp.viewer.targets import Offscreen
    scene = load_scene(SCENES / "camera_flythrough.py")
    app = ViewerApp(egl_ctx, scene, Settings(21))
    target = Offscreen(egl_ctx, (320, 240))
    try:
        orbit = app.read(target)
        assert app.toggle_flight()
        flying = app.read(target)
    finally:
        target.release()
        app.release()
    def camera_blue(pixels):    # the markers' and eye paths' blue, lit or in shadow
        channels = pixels.astype(int)
        return (channels[..., 2] > channels[..., 0] + 40).mean()

    assert camera_blue(orbit) > 0.001          # the markers are drawn in the orbit view
    assert camera_blue(flying) == 0.0
    assert red_mask(flying).sum() > 100


def test_a_single_key_scene_is_one_still_cube(egl_ctx, tmp_path):
    """A one-key interpolator is a constant curve: every sample sits on the key."""
    path = tmp_path / "still.py"
    path.write_text("import glinterp\ni = glinterp.Interpolator()\ni.IglRotated(30, 0, 0, 1)\ni.IPushMatrix()\n")
    scene = load_scene(path)
    geometry = build_geometry(scene, Settings(5))
    key = glinterp.to_gl(scene.objects[0].keys, dtype=np.float32)
    assert np.array_equal(geometry.sample_models, np.repeat(key, 5, axis=0))
    pixels, _ = render_scene(egl_ctx, scene, Settings(5), size=(320, 240))
    assert red_mask(pixels).sum() > 200
