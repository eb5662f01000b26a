"""The ``glinterp`` command line: exit codes and messages, run as a user runs it.

Every bad input ends in exit status 2 and one line on stderr, no traceback."""

import importlib.util
import re
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from PIL import Image

import glinterp
import glinterp.viewer.__main__
import glinterp.viewer.cli
import glinterp.viewer.headless
from glinterp.viewer.cli import main
from glinterp.viewer.dependencies import MissingExtraError
from conftest import VIEWER_EXTRA_MESSAGE, child_env, gl_unavailable, red_mask

ENTRY = [sys.executable, "-m", "glinterp.viewer"]
OVERFLOWING_SCENE = """
import glinterp
a = glinterp.Interpolator("natural")
a.IPushMatrix()
a.IglTranslated(1e308, 0, 0)
a.IPushMatrix()
a.IglTranslated(1e308, 0, 0)
a.IPushMatrix()
"""


def run(*args, cwd, env=None):
    return subprocess.run([*ENTRY, *args], capture_output=True, text=True, timeout=120, cwd=cwd,
                          env=env or child_env())


def assert_one_line_failure(result, *fragments):
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert result.stderr.count("\n") == 1, result.stderr       # one line, nothing else
    for fragment in fragments:
        assert fragment in result.stderr


def assert_error_line_after_warnings_only(result, *fragments):
    """Exit 2 and one error line, preceded by nothing but Python warnings (each a
    ``file:line: ...Warning: ...`` line and its source line)."""
    assert result.returncode == 2, result.stderr
    lines = result.stderr.splitlines()
    assert [line for line in lines if line.startswith("glinterp: error:")] == lines[-1:], result.stderr
    warnings = lines[:-1]
    assert all("Warning: " in line for line in warnings[0::2]) and len(warnings) % 2 == 0, result.stderr
    assert "Traceback" not in result.stderr
    for fragment in fragments:
        assert fragment in lines[-1]


def run_main(args, capsys):
    """``main(args)`` in this process, as (status, stderr)."""
    try:
        status = main(args)
    except SystemExit as exit_:
        status = exit_.code
    return status, capsys.readouterr().err


# -- arguments -----------------------------------------------------------------------

@pytest.mark.parametrize("args, fragment", [
    (["render", "out.png", "--size", "10by3"], "--size: must be WIDTHxHEIGHT"),
    (["render", "out.png", "--size", "0x100"], "width and height must be 1 .. 32767"),
    (["view", "--size", "40000x100"], "width and height must be 1 .. 32767"),
    (["render", "out.png", "--samples", "1"], "--samples: must be 2 .. 1,000,000"),
    (["render", "out.png", "--samples", "ten"], "--samples: must be a whole number"),
    (["render", "out.png", "--tension", "nan"], "--tension: must be finite"),
    (["render", "out.png", "--tension", "1e999"], "--tension: must be finite"),
    (["render", "out.png", "--method", "spline"], "invalid choice: 'spline'"),
    (["view", "--method", "spline"], "invalid choice: 'spline'"),
    (["render"], "the following arguments are required: OUT.png"),
    (["render", "out.png", "--frobnicate"], "unrecognized arguments: --frobnicate"),
])
def test_bad_arguments_exit_2_with_one_line(args, fragment, capsys):
    status, err = run_main(args, capsys)
    assert status == 2
    assert fragment in err and err.count("\n") == 1 and "usage:" not in err


@pytest.mark.parametrize("out, fragment", [
    ("out.jpg", "OUT must end in .png, got 'out.jpg'"),
    ("no/such/dir/out.png", "the folder of OUT (no/such/dir) does not exist"),
    ("/proc/x.png", "cannot write OUT /proc/x.png: its folder /proc does not take new files"),
    ("/etc/hostname/x.png", "the folder of OUT (/etc/hostname) is not a folder"),
])
def test_an_output_that_cannot_be_written_fails_before_rendering(out, fragment, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, err = run_main(["render", out], capsys)
    assert status == 2 and fragment in err and err.count("\n") == 1


def test_an_output_that_is_a_folder_is_refused(capsys, tmp_path):
    folder = tmp_path / "picture.png"
    folder.mkdir()
    for out in (str(folder), str(tmp_path) + "/"):
        status, err = run_main(["render", out], capsys)
        assert status == 2 and "is a folder: give a file name" in err and err.count("\n") == 1


def test_gif_needs_a_gif_name(capsys, tmp_path):
    status, err = run_main(["render", str(tmp_path / "out.png"), "--gif"], capsys)
    assert status == 2 and "OUT must end in .gif with --gif" in err


def test_a_gif_too_large_to_hold_in_memory_is_refused_before_rendering(tmp_path):
    # Refused before any GL work: no context is needed to find out.
    from glinterp.viewer.headless import render_gif
    from glinterp.viewer.targets import FramebufferSizeError
    out = tmp_path / "big.gif"
    with pytest.raises(FramebufferSizeError, match=r"an animated GIF keeps its 48 frames in memory until it is "
                       r"written: 4000x4000 would take 2\.9 GiB, more than 1"):
        render_gif(None, None, out, size=(4000, 4000))
    assert not out.exists()


def test_a_failed_render_leaves_an_existing_output_as_it_was(tmp_path, capsys):
    out = tmp_path / "keep.png"
    out.write_bytes(b"the user's file")
    scene = tmp_path / "broken.py"
    scene.write_text("raise RuntimeError('no')\n")
    status, err = run_main(["render", str(out), "--scene", str(scene)], capsys)
    assert status == 2 and out.read_bytes() == b"the user's file"
    assert not [p for p in tmp_path.iterdir() if p.name not in ("keep.png", "broken.py")]


def test_a_gif_that_fails_while_saving_leaves_the_file_there_as_it_was(egl_ctx, tmp_path, monkeypatch):
    # Encoded in memory, then renamed into place (viewer/output.py): a full disk in the
    # middle of the write leaves the previous file whole, and no temporary file.
    from glinterp.viewer.headless import render_gif
    from glinterp.viewer.scene import paper_scene
    out = tmp_path / "loop.gif"
    out.write_bytes(b"the previous loop")

    def half_a_gif_then_a_full_disk(image, stream, *args, **options):
        stream.write(b"GIF89a half")
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(Image.Image, "save", half_a_gif_then_a_full_disk)
    with pytest.raises(OSError, match="No space left on device"):
        render_gif(egl_ctx, paper_scene(), out, size=(64, 48), frames=2)
    assert out.read_bytes() == b"the previous loop"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["loop.gif"]


# -- scenes --------------------------------------------------------------------------

@pytest.mark.parametrize("name, text, fragment", [
    ("missing.py", None, "does not exist"),
    ("notes.txt", "hello", "is neither a Python file nor a keyframe file"),
    ("raises.py", "import glinterp\nx = 1 / 0\n", "raised ZeroDivisionError: division by zero (line 2)"),
    ("empty.py", "import glinterp\n", "defines no glinterp.Interpolator"),
    ("onekey.py", "import glinterp\ni = glinterp.Interpolator('cardinal')\ni.IPushMatrix()\ni.IPushMatrix()\n",
     "needs at least 4 keys"),
    ("toomany.py", "import glinterp\ni = glinterp.paper_interpolator()\nsamples = 10**9\n",
     "samples must be an integer 2 .. 1,000,000"),
])
@pytest.mark.parametrize("command", ["render", "view"])
def test_bad_scenes_exit_2_with_a_clear_message(tmp_path, name, text, fragment, command):
    scene = tmp_path / name
    if text is not None:
        scene.write_text(text)
    args = ["render", str(tmp_path / "out.png"), "--scene", str(scene)] if command == "render" else ["view", str(scene)]
    assert_one_line_failure(run(*args, cwd=tmp_path), "glinterp: error:", fragment)


@pytest.mark.parametrize("command", ["render", "view"])
def test_a_scene_whose_keys_overflow_exits_2_with_one_line(tmp_path, command):
    scene = tmp_path / "overflow.py"
    scene.write_text(OVERFLOWING_SCENE)
    args = ["render", str(tmp_path / "out.png"), "--scene", str(scene)] if command == "render" else ["view", str(scene)]
    assert_error_line_after_warnings_only(run(*args, cwd=tmp_path))


def test_a_tension_that_overflows_exits_2_with_one_line(tmp_path):
    result = run("render", str(tmp_path / "out.png"), "--method", "cardinal", "--tension", "1e308", cwd=tmp_path)
    assert_error_line_after_warnings_only(result, "glinterp: error: cannot draw the scene:")
    assert not (tmp_path / "out.png").exists()


class Borrowed:
    """The session's EGL context, lent to the CLI: releasing a context of its own
    would leave no context current for the tests that follow."""

    def __init__(self, ctx):
        self._ctx = ctx

    def __getattr__(self, name):
        return getattr(self._ctx, name)

    def release(self):
        pass


@pytest.mark.gl
@pytest.mark.parametrize("error", [glinterp.GlinterpError("key 3 overflows"), TypeError("time must be a number")])
def test_errors_from_building_the_scene_are_one_line(monkeypatch, capsys, tmp_path, error, egl_ctx):
    def failing(scene, settings):
        raise error

    monkeypatch.setattr(glinterp.viewer.app, "build_geometry", failing)
    monkeypatch.setattr(glinterp.viewer.headless, "create_context", lambda: Borrowed(egl_ctx))
    status, err = run_main(["render", str(tmp_path / "out.png")], capsys)
    assert status == 2 and err == f"glinterp: error: cannot draw the scene: {error}\n"


# -- the picture's size against the GL's limits ---------------------------------------

@pytest.mark.gl
def test_a_size_beyond_the_gl_limits_names_the_maximum(egl_ctx, tmp_path):
    from glinterp.viewer.targets import framebuffer_limit
    width, height = framebuffer_limit(egl_ctx)
    result = run("render", str(tmp_path / "out.png"), "--size", f"{width + 1}x16", cwd=tmp_path)
    assert_one_line_failure(result, f"--size: {width + 1}x16 pixels is more than", f"at most {width}x{height}")


@pytest.mark.gl
def test_a_framebuffer_the_gl_cannot_make_is_one_line(egl_ctx, tmp_path):
    """Mesa's llvmpipe (the GL of this project's machines and CI) allows 16384
    pixels a side, but reports a 16384 x 16384 framebuffer with 4x multisampling
    (4 GiB per attachment) incomplete, at once."""
    result = run("render", str(tmp_path / "out.png"), "--size", "16384x16384", cwd=tmp_path)
    assert_one_line_failure(result, "--size: 16384x16384 pixels with 4x multisampling is more than llvmpipe",
                            "its limit is 16384x16384", "try a smaller size")
    assert not (tmp_path / "out.png").exists()


# -- no display, no EGL, no extra -----------------------------------------------------

def test_view_without_a_display_says_to_use_render(tmp_path):
    result = run("view", cwd=tmp_path, env=child_env(DISPLAY=None, WAYLAND_DISPLAY=None))
    assert_one_line_failure(result, "cannot open a window", "glinterp render")


def test_view_when_glfw_cannot_open_the_display(tmp_path):
    result = run(cwd=tmp_path, env=child_env(DISPLAY=":987654"))   # no such X server; no subcommand: view
    assert_one_line_failure(result, "cannot open a window", "glinterp render")


def test_no_egl_names_the_system_packages(monkeypatch, tmp_path, capsys):
    import moderngl

    def no_egl(**kwargs):
        raise Exception("libEGL.so: cannot open shared object file")   # what glcontext raises

    monkeypatch.setattr(moderngl, "create_standalone_context", no_egl)
    status, err = run_main(["render", str(tmp_path / "out.png")], capsys)
    assert status == 2 and "libegl1" in err and "libgl1-mesa-dri" in err and "libEGL.so" in err
    with pytest.raises(glinterp.viewer.headless.HeadlessUnavailable, match="libegl1"):
        glinterp.viewer.headless.create_context()


@pytest.fixture
def without_pyrr_and_pillow(monkeypatch):
    """As if the ``viewer`` extra were half installed: pyrr and Pillow missing."""
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *args: None if name in ("pyrr", "PIL") else real(name, *args))


@pytest.mark.parametrize("args", [["render", "out.png"], ["view"], []])
def test_without_the_viewer_extra_the_cli_names_it_in_one_line(without_pyrr_and_pillow, capsys, tmp_path,
                                                               monkeypatch, args):
    monkeypatch.chdir(tmp_path)
    status, err = run_main(args, capsys)
    assert status == 2
    assert err == f"glinterp: error: the glinterp viewer needs pyrr, Pillow, which are not installed: " \
                  f"{VIEWER_EXTRA_MESSAGE}\n"
    assert not (tmp_path / "out.png").exists()


def test_without_the_viewer_extra_show_raises_an_import_error(without_pyrr_and_pillow):
    with pytest.raises(ImportError, match=r"needs pyrr, Pillow, .*pip install 'glinterp\[viewer\]'") as info:
        glinterp.show(glinterp.paper_interpolator(), max_frames=1)
    assert isinstance(info.value, MissingExtraError) and info.value.name == "pyrr"


# -- rendering -------------------------------------------------------------------------

@pytest.mark.gl
def test_render_writes_the_paper_figure(tmp_path):
    out = tmp_path / "natural.png"
    result = run("render", str(out), "--size", "400x300", "--samples", "15", cwd=tmp_path)
    if result.returncode == 2 and "EGL" in result.stderr:
        gl_unavailable(result.stderr.strip())
    assert result.returncode == 0, result.stderr
    pixels = np.asarray(Image.open(out).convert("RGB"))
    assert pixels.shape == (300, 400, 3)
    assert red_mask(pixels).sum() > 500


@pytest.mark.gl
def test_render_a_scene_file_and_a_gif(tmp_path):
    scene = tmp_path / "two.py"
    scene.write_text(textwrap.dedent("""
        import glinterp
        a = glinterp.Interpolator("geodesic")
        a.IPushMatrix()
        a.IglTranslated(3, 0, 0); a.IglRotated(90, 0, 0, 1); a.IPushMatrix()
        samples = 5
        """))
    out = tmp_path / "two.png"
    result = run("render", str(out), "--scene", str(scene), "--size", "320x240", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    with Image.open(out) as image:
        assert image.size == (320, 240)
    gif = tmp_path / "two.gif"
    result = run("render", str(gif), "--scene", str(scene), "--size", "160x120", "--gif", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    with Image.open(gif) as image:
        assert image.n_frames > 10


@pytest.mark.gl
def test_render_overwrites_an_existing_picture(tmp_path):
    out = tmp_path / "again.png"
    out.write_bytes(b"old")
    result = run("render", str(out), "--size", "64x48", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    with Image.open(out) as image:
        assert image.size == (64, 48)


def test_console_script_and_python_m_share_main():
    assert glinterp.viewer.__main__.main is glinterp.viewer.cli.main is main
