"""The installed-wheel path: build the wheel, install it into a fresh venv (no
system site packages, no source tree on the path) and render with its
``glinterp`` console script. Proves the GLSL files ship as package data."""

import subprocess
import sys
import venv
import zipfile
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

pytestmark = [pytest.mark.slow, pytest.mark.gl]

ROOT = Path(__file__).resolve().parents[1]


def check(command, **kwargs):
    result = subprocess.run(command, capture_output=True, text=True, timeout=900, **kwargs)
    assert result.returncode == 0, f"{command} failed:\n{result.stdout[-2000:]}\n{result.stderr[-4000:]}"
    return result


def test_wheel_installed_in_a_fresh_venv_renders_with_its_shaders(tmp_path):
    wheels = tmp_path / "wheels"
    check([sys.executable, "-m", "pip", "wheel", "--no-deps", "--wheel-dir", str(wheels), str(ROOT)])
    (wheel,) = wheels.glob("glinterp-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    for shader in ("cube.vert", "cube.frag", "line.vert", "line.frag", "line_geometry.glsl"):
        assert f"shaders/{shader}" in names

    environment = tmp_path / "venv"
    venv.EnvBuilder(with_pip=True, system_site_packages=False).create(environment)
    python = environment / "bin" / "python"
    check([str(python), "-m", "pip", "install", "--quiet", str(wheel)])

    # Run from an empty folder, so nothing can come from the source checkout.
    workdir = tmp_path / "elsewhere"
    workdir.mkdir()
    where = check([str(python), "-c", "import shaders, viewer; print(shaders.__file__, viewer.__file__)"],
                  cwd=workdir).stdout
    assert str(ROOT) not in where and str(environment) in where
    out = workdir / "out.png"
    result = subprocess.run([str(environment / "bin" / "glinterp"), "render", str(out), "--size", "320x240"],
                            capture_output=True, text=True, timeout=300, cwd=workdir)
    if result.returncode == 2 and "EGL" in result.stderr:
        from conftest import gl_unavailable
        gl_unavailable(result.stderr.strip())
    assert result.returncode == 0, result.stderr
    pixels = np.asarray(Image.open(out).convert("RGB")).astype(int)
    red = (pixels[..., 0] > 70) & (pixels[..., 0] > 2.5 * pixels[..., 1]) & (pixels[..., 0] > 2.5 * pixels[..., 2])
    assert red.sum() > 200
