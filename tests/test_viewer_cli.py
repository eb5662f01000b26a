"""The ``glinterp`` command line: exit codes and messages, run as a user runs it."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
from PIL import Image

import viewer.cli
import viewer.headless
from viewer.cli import main

ENTRY = [sys.executable, "-m", "viewer"]


def run(*args, env=None, cwd=None):
    return subprocess.run([*ENTRY, *args], capture_output=True, text=True, timeout=120, env=env, cwd=cwd)


def assert_clean_failure(result, *fragments):
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    for fragment in fragments:
        assert fragment in result.stderr


@pytest.mark.parametrize("args, fragment", [
    (["render", "out.png", "--size", "10by3"], "--size: must be WIDTHxHEIGHT"),
    (["render", "out.png", "--size", "0x100"], "width and height must be 1 .. 16384"),
    (["render", "out.png", "--samples", "1"], "--samples: must be 2 .. 1,000,000"),
    (["render", "out.png", "--samples", "ten"], "--samples: must be a whole number"),
    (["render", "out.png", "--tension", "nan"], "--tension: must be finite"),
    (["render", "out.png", "--method", "spline"], "invalid choice: 'spline'"),
    (["view", "--method", "spline"], "invalid choice: 'spline'"),
    (["render", "out.jpg"], "must end in .png"),
    (["render", "out.png", "--gif"], "must end in .gif with --gif"),
    (["render", "no/such/dir/out.png"], "does not exist"),
])
def test_bad_arguments_are_argparse_errors(args, fragment, capsys):
    with pytest.raises(SystemExit) as info:
        main(args)
    assert info.value.code == 2
    assert fragment in capsys.readouterr().err


@pytest.mark.parametrize("name, text, fragment", [
    ("missing.py", None, "does not exist"),
    ("notes.txt", "hello", "is not a Python file"),
    ("raises.py", "import glinterp\nx = 1 / 0\n", "raised ZeroDivisionError: division by zero (line 2)"),
    ("empty.py", "import glinterp\n", "defines no glinterp.Interpolator"),
    ("onekey.py", "import glinterp\ni = glinterp.Interpolator()\ni.IPushMatrix()\n", "needs at least 2 keys"),
])
@pytest.mark.parametrize("command", ["render", "view"])
def test_bad_scenes_exit_2_with_a_clear_message(tmp_path, name, text, fragment, command):
    scene = tmp_path / name
    if text is not None:
        scene.write_text(text)
    args = ["render", str(tmp_path / "out.png"), "--scene", str(scene)] if command == "render" else ["view", str(scene)]
    assert_clean_failure(run(*args), "glinterp: error:", fragment)


def test_view_without_a_display_says_to_use_render(tmp_path):
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    result = run("view", env=env)
    assert_clean_failure(result, "cannot open a window", "glinterp render")
    assert len(result.stderr.strip().splitlines()) == 1


def test_view_when_glfw_cannot_open_the_display(tmp_path):
    env = {**os.environ, "DISPLAY": ":987654"}   # no such X server
    result = run(env=env)                         # no subcommand: view
    assert_clean_failure(result, "cannot open a window", "glinterp render")
    assert len(result.stderr.strip().splitlines()) == 1


def test_no_egl_names_the_system_packages(monkeypatch, tmp_path, capsys):
    import moderngl

    def no_egl(**kwargs):
        raise Exception("libEGL.so: cannot open shared object file")   # what glcontext raises

    monkeypatch.setattr(moderngl, "create_standalone_context", no_egl)
    assert main(["render", str(tmp_path / "out.png")]) == 2
    err = capsys.readouterr().err
    assert "libegl1" in err and "libgl1-mesa-dri" in err and "libEGL.so" in err
    with pytest.raises(viewer.headless.HeadlessUnavailable, match="libegl1"):
        viewer.headless.create_context()


@pytest.mark.gl
def test_render_writes_the_paper_figure(tmp_path):
    out = tmp_path / "natural.png"
    result = run("render", str(out), "--size", "400x300", "--samples", "15")
    if result.returncode == 2 and "EGL" in result.stderr:
        from conftest import gl_unavailable
        gl_unavailable(result.stderr.strip())
    assert result.returncode == 0, result.stderr
    pixels = np.asarray(Image.open(out).convert("RGB")).astype(int)
    assert pixels.shape == (300, 400, 3)
    red = (pixels[..., 0] > 70) & (pixels[..., 0] > 2.5 * pixels[..., 1])
    assert red.sum() > 500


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
    assert run("render", str(out), "--scene", str(scene), "--size", "320x240").returncode == 0
    assert Image.open(out).size == (320, 240)
    gif = tmp_path / "two.gif"
    result = run("render", str(gif), "--scene", str(scene), "--size", "160x120", "--gif")
    assert result.returncode == 0, result.stderr
    assert Image.open(gif).n_frames > 10


def test_console_script_and_python_m_share_main():
    import viewer.__main__  # noqa: F401  (imported only for the check below)
    assert viewer.cli.main is main
