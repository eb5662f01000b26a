"""``glinterp export`` and keyframe files as scenes, run as a user runs them.

The exported glTF files go through the Khronos glTF-Validator (the npm package
pinned in tests/js/package-lock.json, run with node: these tests fail, never
skip, without it - run tests/js/install.sh); the poses and cube sizes are read
back with pygltflib and compared with the library's own interpolators and the
viewer's geometry, and keyframe files with glinterp.keyframes.load.
"""

import json
import os
import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pygltflib
import pytest
from PIL import Image
from scipy.spatial.transform import Rotation

import glinterp
from glinterp import keyframes
from glinterp.viewer.cli import main
from glinterp.viewer.geometry import Settings, build_geometry
from glinterp.viewer.scene import SceneError, SceneWatcher, load_scene
from conftest import child_env, red_mask

JS = Path(__file__).parent / "js"
THREE_KEYS = """
import glinterp
three = glinterp.Interpolator("geodesic")
for x in (0, 2, 4):
    three.ILoadIdentity(); three.IglTranslated(x, 0, 0); three.IglRotated(40 * x, 0, 0, 1); three.IPushMatrix()
"""
WITH_CAMERA = THREE_KEYS + """
cube_size = 0.25
camera = glinterp.Interpolator("natural", interpolate_inverse=True)
for eye in [(10, 0, 2), (0, 10, 3), (-10, 0, 4), (0, -10, 5)]:
    camera.IgluLookAt(*eye, 0, 0, 0, 0, 0, 1)
"""


def khronos_reports(paths):
    """The glTF-Validator's report of every file (tests/js/validate.mjs)."""
    node = shutil.which("node")
    if node is None or not (JS / "node_modules" / "gltf-validator" / "package.json").is_file():
        pytest.fail("node or the npm package gltf-validator is missing: run tests/js/install.sh", pytrace=False)
    result = subprocess.run([node, "validate.mjs"], cwd=JS, input=json.dumps({"files": [str(p) for p in paths]}),
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


def export(args, capsys):
    """``glinterp export *args`` in this process: (status, stderr)."""
    try:
        status = main(["export", *args])
    except SystemExit as exit_:
        status = exit_.code
    return status, capsys.readouterr().err


def scene_file(folder, text, name="scene.py"):
    path = Path(folder) / name
    path.write_text(textwrap.dedent(text))
    return path


def node_pose(document, name, sample):
    """The animated node's pose at its ``sample``-th baked sample, from the file's own buffers."""
    node_index = next(k for k, n in enumerate(document.nodes) if n.name == name)
    values = {}
    for channel in document.animations[0].channels:
        if channel.target.node == node_index:
            accessor = document.accessors[document.animations[0].samplers[channel.sampler].output]
            values[channel.target.path] = accessor_data(document, accessor)[sample]
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_quat(values["rotation"]).as_matrix()   # scipy: (x, y, z, w), as glTF
    pose[:3, 3] = values["translation"]
    return pose


def accessor_data(document, accessor):
    view = document.bufferViews[accessor.bufferView]
    width = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[accessor.type]
    data = np.frombuffer(document.binary_blob(), dtype=np.float32, count=accessor.count * width,
                         offset=view.byteOffset + (accessor.byteOffset or 0))
    return data.reshape(accessor.count, width).astype(np.float64)


# -- glTF ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The CLI's exports: the paper (.glb), a cardinal paper (.gltf), a scene with a camera path."""
    folder = tmp_path_factory.mktemp("export")
    scene = scene_file(folder, WITH_CAMERA)
    runs = {"paper.glb": [], "cardinal.gltf": ["--method", "cardinal", "--fps", "24", "--duration", "2.5"],
            "camera.glb": ["--scene", str(scene), "--fps", "10"]}
    for name, options in runs.items():
        assert main(["export", str(folder / name), *options]) == 0
    return folder, scene


def test_the_khronos_validator_finds_no_error_or_warning(exported):
    folder, _ = exported
    files = sorted(folder.glob("*.gl*"))
    assert len(files) == 3
    for path, report in khronos_reports(files).items():
        issues = report["issues"]
        assert (issues["numErrors"], issues["numWarnings"]) == (0, 0), (path, issues["messages"])
        assert report["info"]["animationCount"] == 1


def test_the_export_is_the_shown_curve_with_the_viewers_cube_size(exported):
    folder, scene_path = exported
    document = pygltflib.GLTF2().load(str(folder / "camera.glb"))
    scene = load_scene(scene_path)
    geometry = build_geometry(scene, Settings())
    cube = document.meshes[document.nodes[0].mesh].primitives[0].attributes.POSITION
    assert geometry.cube_size == 0.25
    np.testing.assert_allclose(document.accessors[cube].max, [0.125] * 3, rtol=1e-6)
    # Objects first, then camera paths; the last sample is each curve's end.
    names = [n.name for n in document.nodes if n.name in ("glinterp_object_0", "glinterp_camera_1")]
    assert names == ["glinterp_object_0", "glinterp_camera_1"]
    three, camera = scene.objects[0], scene.camera_paths[0]
    np.testing.assert_allclose(node_pose(document, "glinterp_object_0", -1), three(three.domain[1]), atol=1e-6)
    camera_pose = np.linalg.inv(camera(camera.domain[0]))    # a camera node carries the inverse view
    np.testing.assert_allclose(node_pose(document, "glinterp_camera_1", 0), camera_pose, atol=1e-5)


def test_method_fps_and_duration_reach_the_exported_animation(exported):
    folder, _ = exported
    document = pygltflib.GLTF2().load(str(folder / "cardinal.gltf"))
    document.convert_buffers(pygltflib.BufferFormat.BINARYBLOB)
    times = accessor_data(document, document.accessors[document.animations[0].samplers[0].input])[:, 0]
    np.testing.assert_allclose(times, np.linspace(0, 2.5, 61), atol=1e-6)   # ceil(2.5 * 24) + 1
    cardinal = glinterp.paper_interpolator("cardinal")
    start, end = cardinal.domain
    middle = cardinal(start + 0.5 * (end - start))
    np.testing.assert_allclose(node_pose(document, "glinterp_object_0", 30), middle, atol=1e-5)
    assert not np.allclose(middle, glinterp.paper_interpolator()(0.5), atol=1e-3)   # not the natural curve


# -- keyframe files ----------------------------------------------------------------------

def test_one_curve_exports_to_out_json_and_loads_back_with_the_chosen_method(tmp_path, capsys):
    out = tmp_path / "paper.json"
    status, err = export([str(out), "--method", "bezier"], capsys)
    assert status == 0 and f"wrote {out}" in err
    loaded = keyframes.load(out)
    assert loaded.method == "bezier"
    assert np.array_equal(loaded.keys, glinterp.paper_interpolator().keys)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["paper.json"]


def test_several_curves_export_to_numbered_files_objects_first(tmp_path, capsys):
    scene = scene_file(tmp_path, WITH_CAMERA)
    status, err = export([str(tmp_path / "motion.json"), "--scene", str(scene)], capsys)
    assert status == 0
    first, second = keyframes.load(tmp_path / "motion-0.json"), keyframes.load(tmp_path / "motion-1.json")
    assert not (tmp_path / "motion.json").exists()
    assert (first.method, first.is_view_path) == ("geodesic", False)
    assert second.is_view_path and second.interpolate_inverse
    assert "motion-0.json" in err and "motion-1.json" in err


@pytest.mark.parametrize("command", ["render", "export", "view"])
def test_keyframe_files_are_scenes_for_every_command(tmp_path, command, capsys):
    keys = keyframes.save(glinterp.paper_interpolator("geodesic"), tmp_path / "keys.json")
    scene = load_scene(keys)
    assert scene.source == keys and [i.method for i in scene.objects] == ["geodesic"]
    assert np.array_equal(scene.objects[0].keys, glinterp.paper_interpolator().keys)
    if command == "export":
        status, _ = export([str(tmp_path / "again.json"), "--scene", str(keys)], capsys)
        assert status == 0 and keyframes.load(tmp_path / "again.json").method == "geodesic"
    else:   # a broken keyframe file is refused by view and render alike, naming the field
        broken = tmp_path / "broken.json"
        broken.write_text(keys.read_text().replace('"geodesic"', "42"))
        args = ["view", str(broken)] if command == "view" else ["render", str(tmp_path / "o.png"), "--scene",
                                                                 str(broken)]
        try:
            status = main(args)
        except SystemExit as exit_:
            status = exit_.code
        err = capsys.readouterr().err
        assert status == 2 and "keyframe file" in err and "method must be a string" in err
        assert err.count("\n") == 1


def test_a_keyframe_scene_reloads_when_saved(tmp_path):
    path = keyframes.save(glinterp.paper_interpolator(), tmp_path / "live.json")
    clock = Clock()
    watcher = SceneWatcher(path, interval=0.1, clock=clock)
    keyframes.save(glinterp.paper_interpolator("cardinal"), path)
    bump_mtime(path)
    clock.now = 1.0
    reloaded = watcher.poll()        # a keyframe file runs no code: loaded at once
    assert reloaded is not None and reloaded.objects[0].method == "cardinal"


# -- bad input ---------------------------------------------------------------------------

@pytest.mark.parametrize("name, options, fragment", [
    ("out.obj", [], "OUT must end in .glb, .gltf, .json, got"),
    ("out", [], "OUT must end in .glb, .gltf, .json"),
    ("out.glb", ["--fps", "0"], "--fps: must be positive and finite, got '0'"),
    ("out.glb", ["--fps", "-24"], "--fps: must be positive and finite"),
    ("out.glb", ["--fps", "nan"], "--fps: must be positive and finite"),
    ("out.glb", ["--duration", "inf"], "--duration: must be positive and finite"),
    ("out.glb", ["--duration", "two"], "--duration: must be a number, got 'two'"),
    ("out.json", ["--fps", "30"], "--fps and --duration are for glTF"),
    ("no/such/folder/out.glb", [], "folder 'no/such/folder' does not exist"),
    ("no/such/folder/out.json", [], "folder 'no/such/folder' does not exist"),
    ("a_folder.glb", [], "it is a folder"),
    ("/proc/out.glb", [], "cannot write '/proc/out.glb'"),
    ("/proc/out.json", [], "cannot write '/proc/out.json'"),
    ("out.glb", ["--method", "spline"], "invalid choice: 'spline'"),
])
def test_bad_exports_exit_2_with_one_line_and_write_nothing(tmp_path, monkeypatch, capsys, name, options, fragment):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "a_folder.glb").mkdir()
    status, err = export([name, *options], capsys)
    assert status == 2 and fragment in err and err.count("\n") == 1, err
    assert [p.name for p in tmp_path.iterdir()] == ["a_folder.glb"]
    assert not list((tmp_path / "a_folder.glb").iterdir())


def test_a_write_that_fails_midway_leaves_the_old_file_and_no_temporary(tmp_path, capsys, monkeypatch):
    out = tmp_path / "scene.glb"
    out.write_bytes(b"the user's file")

    def full_disk(source, target):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", full_disk)
    status, err = export([str(out)], capsys)
    assert status == 2 and "No space left on device" in err and err.count("\n") == 1
    assert out.read_bytes() == b"the user's file"
    assert [p.name for p in tmp_path.iterdir()] == ["scene.glb"]


def test_several_keyframe_files_are_written_all_or_none(tmp_path, capsys, monkeypatch):
    # Every file is written in full before the first replaces its old version
    # (glinterp/files.py, write_all_atomically): a disk that fills up on the second
    # leaves both old files, not a new first file beside an old second one.
    scene = scene_file(tmp_path, WITH_CAMERA)
    olds = {name: f"old {name}".encode() for name in ("motion-0.json", "motion-1.json")}
    for name, data in olds.items():
        (tmp_path / name).write_bytes(data)
    real_fdopen, opened = os.fdopen, []

    def full_on_the_second_file(handle, mode="r", *args, **kwargs):
        opened.append(handle)
        if len(opened) == 2:
            raise OSError(28, "No space left on device")
        return real_fdopen(handle, mode, *args, **kwargs)
    monkeypatch.setattr(os, "fdopen", full_on_the_second_file)
    status, err = export([str(tmp_path / "motion.json"), "--scene", str(scene)], capsys)
    assert status == 2 and "No space left on device" in err and "motion-1.json" in err
    assert {name: (tmp_path / name).read_bytes() for name in olds} == olds
    assert sorted(p.name for p in tmp_path.iterdir() if p.suffix != ".py") == sorted(olds)


def test_a_keyframe_file_that_cannot_be_renamed_into_place_is_named_by_its_own_name(tmp_path, capsys, monkeypatch):
    scene = scene_file(tmp_path, WITH_CAMERA)

    def refuse(source, target):
        raise OSError(13, "Permission denied", source, None, target)
    monkeypatch.setattr(os, "replace", refuse)
    status, err = export([str(tmp_path / "motion.json"), "--scene", str(scene)], capsys)
    assert status == 2 and re.search(r"cannot write '.*/motion-0\.json': Permission denied", err), err
    assert ".tmp" not in err
    assert not [p for p in tmp_path.iterdir() if p.suffix != ".py"]


def test_a_scene_that_cannot_be_drawn_exports_nothing(tmp_path, capsys):
    scene = scene_file(tmp_path, "import glinterp\nx = 1 / 0\n")
    status, err = export([str(tmp_path / "out.glb"), "--scene", str(scene)], capsys)
    assert status == 2 and "ZeroDivisionError" in err and err.count("\n") == 1
    assert not (tmp_path / "out.glb").exists()


# -- helpers -------------------------------------------------------------------------------

class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def bump_mtime(path, seconds=5):
    stat = path.stat()
    os.utime(path, ns=(stat.st_atime_ns, stat.st_mtime_ns + int(seconds * 1e9)))


def test_scene_errors_for_keyframe_files_name_the_file(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text("{")
    with pytest.raises(SceneError, match=r"keyframe file .*bad.json: malformed JSON at line 1"):
        load_scene(path)


def test_the_export_modules_examples_run():
    import doctest
    import glinterp.viewer.export
    result = doctest.testmod(glinterp.viewer.export)
    assert result.attempted > 0 and result.failed == 0


@pytest.mark.gl
def test_render_draws_a_keyframe_scene(tmp_path):
    keys = keyframes.save(glinterp.paper_interpolator("bezier"), tmp_path / "keys.json")
    out = tmp_path / "keys.png"
    result = subprocess.run([sys.executable, "-m", "glinterp.viewer", "render", str(out), "--scene", str(keys),
                             "--size", "320x240"], capture_output=True, text=True, timeout=120, cwd=tmp_path,
                            env=child_env())
    assert result.returncode == 0, result.stderr
    assert red_mask(np.asarray(Image.open(out).convert("RGB"))).sum() > 200
