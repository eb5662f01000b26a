"""Headless screenshot tests: the paper's scene rendered through EGL, checked
by what is on screen (red where the keys project, dark along the path, the
background elsewhere) and against committed reference images."""

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

import glinterp
from glinterp import shaders
from glinterp.viewer.camera import project_points
from glinterp.viewer.geometry import DEFAULT_SAMPLES, Settings, build_geometry
from glinterp.viewer.headless import render_gif, render_scene
from glinterp.viewer.renderer import Renderer, Style
from glinterp.viewer.scene import paper_scene
from glinterp.viewer.targets import FramebufferSizeError, Offscreen, framebuffer_limit
from conftest import blue_mask, dark_mask, red_mask

pytestmark = pytest.mark.gl

REFERENCE_DIR = Path(__file__).parent / "reference"
SIZE = (640, 480)
# Set GLINTERP_UPDATE_REFERENCE=1 to rewrite the reference images (then look at them).
UPDATE = os.environ.get("GLINTERP_UPDATE_REFERENCE") == "1"
BACKGROUND = np.array(Style.background) * 255


def background_mask(pixels):
    return np.abs(pixels.astype(float) - BACKGROUND).max(axis=-1) <= 3


def neighbourhood(mask, pixel, radius):
    column, row = np.round(pixel).astype(int)
    return mask[max(row - radius, 0):row + radius + 1, max(column - radius, 0):column + radius + 1]


def view_projection(camera, size):
    return camera.projection_matrix(size[0] / size[1]) @ camera.view_matrix()


def projected_cube_pixels(camera, size, cube_size):
    """About how many pixels a cube edge spans at the scene's centre."""
    side = camera.view_matrix()[0, :3]
    a, b = project_points([camera.target, camera.target + cube_size * side], view_projection(camera, size), size)
    return float(np.linalg.norm(b - a))


@pytest.fixture(scope="module")
def renderer(egl_ctx):
    renderer = Renderer(egl_ctx)
    yield renderer
    renderer.release()


def render(egl_ctx, renderer, method, samples=DEFAULT_SAMPLES, size=SIZE):
    pixels, camera = render_scene(egl_ctx, paper_scene(), Settings(samples, method), size=size, renderer=renderer)
    assert egl_ctx.error == "GL_NO_ERROR"
    return pixels, camera


@pytest.mark.parametrize("method", glinterp.METHODS)
def test_red_cubes_where_the_keys_project(egl_ctx, renderer, method):
    pixels, camera = render(egl_ctx, renderer, method)
    keys = glinterp.paper_interpolator().keys[:, :3, 3]
    at = project_points(keys, view_projection(camera, SIZE), SIZE)
    red = red_mask(pixels)
    cube = projected_cube_pixels(camera, SIZE, build_geometry(paper_scene(), Settings(11)).cube_size)
    assert cube > 12   # cubes are big enough to read
    # The end keys are never hidden: their centre pixel is red.
    for pixel in (at[0], at[-1]):
        assert neighbourhood(red, pixel, 1).all(), f"no red at key projected to {pixel}"
    # The middle keys may be partly behind sample cubes, but show red around their centre.
    for pixel in at[1:-1]:
        assert neighbourhood(red, pixel, int(cube / 2)).mean() > 0.1
    # Red nowhere far from the keys.
    rows, columns = np.nonzero(red)
    distance = np.min(np.hypot(columns[:, None] - at[:, 0], rows[:, None] - at[:, 1]), axis=1)
    assert distance.max() < 1.2 * cube   # a corner of a near, rotated cube reaches ~0.9 edge


@pytest.mark.parametrize("method", glinterp.METHODS)
def test_dark_cubes_and_path_where_the_samples_project(egl_ctx, renderer, method):
    pixels, camera = render(egl_ctx, renderer, method)
    interp = glinterp.paper_interpolator(method)
    vp = view_projection(camera, SIZE)
    dark_or_red = dark_mask(pixels) | red_mask(pixels)
    positions = interp.positions(11)
    for pixel in project_points(positions, vp, SIZE):
        assert neighbourhood(dark_or_red, pixel, 1).all(), f"sample at {pixel} is not drawn"
    # The path: points on each polyline segment between the cubes (a third of
    # the way, clear of both ends) are dark where no red key cube covers them.
    geometry = build_geometry(paper_scene(), Settings(11, method))
    keys = interp.keys[:, :3, 3]
    on_segments = positions[:-1] + (positions[1:] - positions[:-1]) / 2
    far_from_keys = np.linalg.norm(on_segments[:, None] - keys, axis=2).min(axis=1) > geometry.cube_size
    dark = dark_mask(pixels)
    checked = 0
    for pixel in project_points(on_segments[far_from_keys], vp, SIZE):
        assert neighbourhood(dark, pixel, 2).any(), f"no path at {pixel}"
        checked += 1
    assert checked >= 3


def test_the_path_is_a_visible_line_between_cubes(egl_ctx, renderer):
    """Between the first key and the first sample of the natural curve the
    polyline runs over empty background: a thin dark line, background beside it."""
    pixels, camera = render(egl_ctx, renderer, "natural")
    positions = glinterp.paper_interpolator().positions(11)
    a, b = project_points(positions[:2], view_projection(camera, SIZE), SIZE)
    middle = (a + b) / 2
    normal = np.array([-(b - a)[1], (b - a)[0]]) / np.linalg.norm(b - a)
    dark = dark_mask(pixels)
    assert neighbourhood(dark, middle, 1).any()
    for offset in (8, -8):
        assert background_mask(pixels)[tuple(np.round(middle + offset * normal).astype(int)[::-1])]


@pytest.mark.parametrize("method", glinterp.METHODS)
def test_more_samples_more_dark_pixels(egl_ctx, renderer, method):
    few, _ = render(egl_ctx, renderer, method, samples=11)
    many, _ = render(egl_ctx, renderer, method, samples=41)
    # The cardinal curve only spans the two close middle keys, where 41 cubes
    # mostly overlap: +13 % there, +65 % to +120 % for the others.
    assert dark_mask(many).sum() > 1.08 * dark_mask(few).sum()


@pytest.mark.parametrize("method", glinterp.METHODS)
def test_background_in_the_corners_and_nothing_clipped_at_the_default_size(egl_ctx, renderer, method):
    pixels, _ = render(egl_ctx, renderer, method, size=(1024, 768))
    background = background_mask(pixels)
    for corner in (background[:20, :20], background[:20, -20:], background[-20:, :20], background[-20:, -20:]):
        assert corner.all()
    # Nothing touches the border: the framing leaves a margin on every side.
    border = np.concatenate([background[:4].ravel(), background[-4:].ravel(),
                             background[:, :4].ravel(), background[:, -4:].ravel()])
    assert border.all()
    assert 0.03 < (~background).mean() < 0.5     # a real picture, neither empty nor swamped


def compare_to_reference(pixels, name, failed_image_dir):
    path = REFERENCE_DIR / f"{name}.png"
    if UPDATE:
        REFERENCE_DIR.mkdir(exist_ok=True)
        Image.fromarray(pixels).save(path)
    if not path.exists():
        pytest.fail(f"no reference image {path}; create it with GLINTERP_UPDATE_REFERENCE=1 and look at it")
    reference = np.asarray(Image.open(path).convert("RGB"))
    assert reference.shape == pixels.shape
    difference = np.abs(reference.astype(int) - pixels.astype(int)).max(axis=-1)
    mean, differing = difference.mean(), (difference > 48).mean()
    if mean > 2.0 or differing > 0.01:
        failed = failed_image_dir / f"{name}.png"
        Image.fromarray(pixels).save(failed)
        pytest.fail(f"{name}: mean abs difference {mean:.2f} (limit 2.0), {differing:.2%} of pixels "
                    f"differ by > 48 (limit 1%) from {path}; this render is at {failed}")


@pytest.mark.parametrize("method", glinterp.METHODS)
def test_matches_the_reference_image(egl_ctx, renderer, method, failed_image_dir):
    pixels, _ = render(egl_ctx, renderer, method)
    compare_to_reference(pixels, f"paper_{method}", failed_image_dir)


def test_reference_comparison_rejects_a_different_picture(egl_ctx, renderer, failed_image_dir):
    """The tolerance is not so loose that another method would pass."""
    pixels, _ = render(egl_ctx, renderer, "bezier")
    if UPDATE:
        pytest.skip("updating references")
    with pytest.raises(pytest.fail.Exception, match="mean abs difference"):
        compare_to_reference(pixels, "paper_natural", failed_image_dir)
    assert (failed_image_dir / "paper_natural.png").exists()
    (failed_image_dir / "paper_natural.png").unlink()


def test_multisampled_and_plain_offscreen_targets_agree(egl_ctx, renderer):
    geometry = build_geometry(paper_scene(), Settings(11))
    _, camera = render(egl_ctx, renderer, "natural")
    images = []
    for samples in (4, 0):
        target = Offscreen(egl_ctx, SIZE, samples=samples)
        renderer.upload(geometry)
        target.use()
        renderer.draw(camera.view_matrix(), camera.projection_matrix(SIZE[0] / SIZE[1]), SIZE)
        images.append(target.read_rgb())
        target.release()
    smooth, plain = images
    assert egl_ctx.max_samples < 4 or not np.array_equal(smooth, plain)   # antialiased edges differ
    assert np.abs(smooth.astype(int) - plain.astype(int)).mean() < 3      # the same picture


def test_ten_thousand_cubes_fill_the_path(egl_ctx, renderer):
    """The interactive case (its speed is measured in benchmarks/bench.py): 10,000
    sample cubes, one instanced draw call, cover the path densely."""
    few, _ = render(egl_ctx, renderer, "natural")
    many, camera = render(egl_ctx, renderer, "natural", samples=10_000)
    assert dark_mask(many).mean() > 0.02 and dark_mask(many).sum() > 1.5 * dark_mask(few).sum()
    vp = view_projection(camera, SIZE)
    for pixel in project_points(glinterp.paper_interpolator().positions(101)[5:-5], vp, SIZE):
        assert not neighbourhood(background_mask(many), pixel, 1).any()


def test_offscreen_refuses_a_size_beyond_the_context_limits(egl_ctx):
    width, height = framebuffer_limit(egl_ctx)
    assert width >= 1024 and height >= 768
    for size in ((width + 1, 8), (8, height + 1), (0, 8)):
        with pytest.raises(FramebufferSizeError, match=f"at most {width}x{height}"):
            Offscreen(egl_ctx, size)
    assert egl_ctx.error == "GL_NO_ERROR"


def test_gif_shows_the_cube_moving_along_the_curve(egl_ctx, tmp_path):
    path = tmp_path / "moving.gif"
    render_gif(egl_ctx, paper_scene(), path, Settings(11), size=(320, 240), frames=6)
    centres = []
    with Image.open(path) as gif:
        assert gif.n_frames == 6
        for index in (0, 5):
            gif.seek(index)
            rows, columns = np.nonzero(blue_mask(np.asarray(gif.convert("RGB"))))
            assert len(rows) > 20
            centres.append((columns.mean(), rows.mean()))
    assert centres[0][0] < 160 < centres[1][0]    # from the left key to the right one


def test_shaders_load_by_name_and_reject_unknown_ones():
    assert "#version 330 core" in shaders.load("cube.vert")
    assert "in mat4 in_model" in shaders.load("cube.vert")
    with pytest.raises(FileNotFoundError, match="cube.frag"):
        shaders.load("nope.vert")
    with pytest.raises(ValueError, match="plain file name"):
        shaders.load("../viewer/cli.py")
    assert shaders.load("line.frag") == (Path(shaders.__file__).parent / "line.frag").read_text()
