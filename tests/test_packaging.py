"""The installed package: what the wheel holds, and glinterp installed without
the ``viewer`` extra, from the wheel and as an editable install, each in a fresh
virtual environment (no system site packages, run from an empty folder, so
nothing can come from the checkout)."""

import email
import stat
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from conftest import ROOT, VIEWER_EXTRA_MESSAGE, fresh_venv, run_checked, site_packages

pytestmark = pytest.mark.slow

VIEWER_PACKAGES = ("moderngl", "glfw", "pyrr", "PIL")
LOADED_VIEWER_MODULES = ("import glinterp, sys; print(sorted(m for m in sys.modules "
                         "if m.split('.')[0] in ('moderngl', 'glfw', 'pyrr', 'PIL')))")


def tracked_files(folder, suffixes):
    return sorted(p.name for p in (ROOT / folder).iterdir() if p.suffix in suffixes)


@pytest.fixture(scope="module")
def wheel_names(wheel):
    with zipfile.ZipFile(wheel) as archive:
        return {info.filename: info.external_attr >> 16 for info in archive.infolist()}


@pytest.fixture(scope="module")
def bare(wheel, tmp_path_factory):
    """A fresh venv with the wheel installed and no extras; returns (bin folder, empty work folder)."""
    root = tmp_path_factory.mktemp("bare")
    bin_dir = fresh_venv(root / "venv", str(wheel))
    work = root / "elsewhere"
    work.mkdir()
    return bin_dir, work


def run_in(bin_dir, work, *command):
    return subprocess.run([str(bin_dir / command[0]), *command[1:]], capture_output=True, text=True,
                          timeout=300, cwd=work)


def test_the_wheel_puts_the_viewer_and_shaders_inside_glinterp_as_regular_files(wheel_names):
    for name in tracked_files("viewer", {".py"}):
        assert f"glinterp/viewer/{name}" in wheel_names
    for name in tracked_files("shaders", {".py", ".vert", ".frag", ".glsl"}):
        assert f"glinterp/shaders/{name}" in wheel_names
    assert "glinterp/py.typed" in wheel_names
    assert not [n for n in wheel_names if n.split("/")[0] in ("viewer", "shaders")]
    links = [n for n, mode in wheel_names.items() if stat.S_ISLNK(mode)]
    assert links == []


def test_the_wheel_needs_only_numpy_and_scipy_and_names_the_extras(wheel):
    with zipfile.ZipFile(wheel) as archive:
        metadata_name = next(n for n in archive.namelist() if n.endswith(".dist-info/METADATA"))
        metadata = email.message_from_bytes(archive.read(metadata_name))
        entry_points = archive.read(metadata_name.replace("METADATA", "entry_points.txt")).decode()
    required = metadata.get_all("Requires-Dist")
    unconditional = sorted(r.split(">")[0].split("=")[0].strip() for r in required if ";" not in r)
    assert unconditional == ["numpy", "scipy"]
    for package in ("moderngl", "glfw", "pyrr", "Pillow"):
        assert any(r.startswith(package) and 'extra == "viewer"' in r for r in required), package
    assert {"viewer", "plot", "gltf", "fast", "pyopengl", "test", "all"} <= set(metadata.get_all("Provides-Extra"))
    assert "glinterp = glinterp.viewer.cli:main" in entry_points


def test_without_extras_import_glinterp_loads_no_viewer_package(bare):
    bin_dir, work = bare
    found = run_checked([str(bin_dir / "python"), "-c", "import importlib.util as u; print([m for m in "
                         f"{VIEWER_PACKAGES!r} if u.find_spec(m)])"], cwd=work).stdout.strip()
    assert found == "[]"    # the venv really lacks them, so nothing below can use them
    loaded = run_checked([str(bin_dir / "python"), "-c", LOADED_VIEWER_MODULES], cwd=work)
    print(f"loaded viewer modules after `import glinterp`: {loaded.stdout.strip()}")
    assert loaded.stdout.strip() == "[]"


def test_without_extras_the_paper_example_runs_and_prints_what_the_checkout_prints(bare):
    bin_dir, work = bare
    script = str(ROOT / "examples" / "paper_example.py")
    installed = run_checked([str(bin_dir / "python"), script], cwd=work).stdout
    here = run_checked([sys.executable, script], cwd=work).stdout
    assert "natural" in installed and installed == here


def test_site_packages_has_glinterp_viewer_and_shaders_and_no_top_level_ones(bare):
    bin_dir, work = bare
    folder = site_packages(bin_dir)
    assert not (folder / "viewer").exists() and not (folder / "shaders").exists()
    for name in ("viewer", "shaders"):
        inside = folder / "glinterp" / name
        assert inside.is_dir() and not inside.is_symlink()
    assert (folder / "glinterp" / "viewer" / "cli.py").is_file()
    assert (folder / "glinterp" / "shaders" / "cube.vert").read_text() == (ROOT / "shaders" / "cube.vert").read_text()
    assert (folder / "glinterp" / "py.typed").is_file()
    spec = run_checked([str(bin_dir / "python"), "-c", "import importlib.util as u; "
                        "print(u.find_spec('viewer'), u.find_spec('shaders'))"], cwd=work)
    assert spec.stdout.strip() == "None None"


@pytest.mark.parametrize("command", [
    ("glinterp", "render", "out.png"),
    ("glinterp", "view"),
    ("glinterp",),
    ("python", "-m", "glinterp.viewer", "render", "out.png", "--size", "64x48"),
    ("python", "-m", "glinterp.viewer"),
])
def test_without_the_viewer_extra_the_cli_names_it_in_one_line(bare, command):
    bin_dir, work = bare
    result = run_in(bin_dir, work, *command)
    assert result.returncode == 2, result.stderr
    assert result.stderr.count("\n") == 1 and "Traceback" not in result.stderr
    assert result.stderr.startswith("glinterp: error: the glinterp viewer needs moderngl, glfw, pyrr, Pillow")
    assert VIEWER_EXTRA_MESSAGE in result.stderr
    assert not (work / "out.png").exists()


def test_without_the_viewer_extra_the_cli_still_gives_its_help(bare):
    bin_dir, work = bare
    result = run_in(bin_dir, work, "glinterp", "render", "--help")
    assert result.returncode == 0 and "OUT.png" in result.stdout


def test_without_the_viewer_extra_show_and_imports_raise_an_import_error_naming_it(bare):
    bin_dir, work = bare
    script = """
import glinterp
from glinterp.viewer.dependencies import MissingExtraError
for attempt in (lambda: glinterp.show(), lambda: __import__("glinterp.viewer.headless")):
    try:
        attempt()
    except ImportError as exc:
        print(type(exc).__name__, isinstance(exc, MissingExtraError), exc)
"""
    lines = run_checked([str(bin_dir / "python"), "-c", script], cwd=work).stdout.strip().splitlines()
    assert len(lines) == 2
    for line in lines:
        assert line.startswith("MissingExtraError True the glinterp viewer needs") and VIEWER_EXTRA_MESSAGE in line


def test_an_editable_install_imports_the_viewer_and_shaders_from_the_checkout(source_copy, tmp_path):
    bin_dir = fresh_venv(tmp_path / "venv", "--editable", str(source_copy))
    work = tmp_path / "elsewhere"
    work.mkdir()
    shader = source_copy / "shaders" / "cube.vert"
    script = ("import importlib.util as u, glinterp.viewer.cli as cli; from glinterp import shaders; "
              f"print(cli.__file__); print(shaders.load('cube.vert') == open({str(shader)!r}).read()); "
              "print(u.find_spec('viewer'), u.find_spec('shaders'))")
    lines = run_checked([str(bin_dir / "python"), "-c", script], cwd=work).stdout.splitlines()
    assert Path(lines[0]) == source_copy / "glinterp" / "viewer" / "cli.py"
    assert lines[1:] == ["True", "None None"]
    result = run_in(bin_dir, work, "glinterp", "render", "out.png")
    assert result.returncode == 2 and VIEWER_EXTRA_MESSAGE in result.stderr and "Traceback" not in result.stderr
