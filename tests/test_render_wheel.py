"""The wheel with the ``viewer`` extra, installed into a fresh venv (no system
site packages, no source tree on the path): its ``glinterp`` console script
renders the paper's picture, which proves the GLSL files ship as package data."""

import subprocess

import numpy as np
import pytest
from PIL import Image

from conftest import ROOT, gl_unavailable, red_mask, run_checked, site_packages, fresh_venv

pytestmark = [pytest.mark.slow, pytest.mark.gl]


def test_wheel_with_the_viewer_extra_renders_with_its_shaders(wheel, tmp_path):
    bin_dir = fresh_venv(tmp_path / "venv", f"{wheel}[viewer]")
    folder = site_packages(bin_dir)
    assert not (folder / "viewer").exists() and not (folder / "shaders").exists()
    # Run from an empty folder, so nothing can come from the source checkout.
    work = tmp_path / "elsewhere"
    work.mkdir()
    where = run_checked([str(bin_dir / "python"), "-c", "from glinterp import shaders, viewer; "
                         "print(shaders.__file__, viewer.__file__)"], cwd=work).stdout
    assert str(ROOT) not in where and where.count(str(folder)) == 2
    out = work / "out.png"
    result = subprocess.run([str(bin_dir / "glinterp"), "render", str(out), "--size", "320x240"],
                            capture_output=True, text=True, timeout=300, cwd=work)
    if result.returncode == 2 and "EGL" in result.stderr:
        gl_unavailable(result.stderr.strip())
    assert result.returncode == 0, result.stderr
    pixels = np.asarray(Image.open(out).convert("RGB"))
    assert pixels.shape == (240, 320, 3)
    assert red_mask(pixels).sum() > 200
