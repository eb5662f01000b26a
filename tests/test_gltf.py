"""glTF export, checked by outside clients run with node: the Khronos
glTF-Validator (every issue counted) and three.js (GLTFLoader + AnimationMixer,
the poses a real player computes), plus scipy's Rotation for the rotations.

node and the npm packages pinned in tests/js/package-lock.json are required:
without them these tests fail (run tests/js/install.sh), they never skip.
"""

import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pygltflib
import pytest
from scipy.spatial.transform import Rotation

import glinterp
from glinterp.gltf import export_gltf
from glinterp.quaternion import rotation_to_quaternion

JS = Path(__file__).parent / "js"
FLOAT32_TOL = 1e-6


def run_node(script, request):
    """Run tests/js/``script`` with ``request`` as JSON on stdin; its JSON stdout."""
    node = shutil.which("node")
    if node is None:
        pytest.fail("node is not installed: run tests/js/install.sh", pytrace=False)
    for package in ("gltf-validator", "three"):
        if not (JS / "node_modules" / package / "package.json").is_file():
            pytest.fail(f"npm package {package} is missing: run tests/js/install.sh", pytrace=False)
    result = subprocess.run([node, script], cwd=JS, input=json.dumps(request), capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 0, f"node {script} failed:\n{result.stderr}"
    return json.loads(result.stdout)


# ----------------------------------------------------------------------
# Scenes.

def orbit_camera(method="natural", interpolate_inverse=True):
    """A camera circling the origin at radius 10, rising, always looking at the origin."""
    camera = glinterp.Interpolator(method, interpolate_inverse=interpolate_inverse)
    for k in range(5):
        angle = math.radians(80.0 * k)
        camera.look_at((10 * math.cos(angle), 10 * math.sin(angle), 2.0 + k), (0, 0, 0), (0, 0, 1))
    return camera


def tumbling_object():
    """Key times and large rotations between keys (up to ~170 degrees)."""
    rng = np.random.default_rng(7)
    keys = np.zeros((5, 4, 4))
    keys[:, 3, 3] = 1.0
    rotvecs = np.cumsum(rng.normal(size=(5, 3)) * 1.2, axis=0)
    keys[:, :3, :3] = Rotation.from_rotvec(rotvecs).as_matrix()
    keys[:, :3, 3] = rng.uniform(-3, 3, size=(5, 3))
    return glinterp.Interpolator("cardinal", tension=0.2, keys=keys, times=[0.0, 0.5, 2.0, 2.5, 4.0])


def closed_ring_and_static_camera():
    """A closed natural loop of 6 keys on a circle, and a one-key (static) camera."""
    ring = glinterp.Interpolator("natural", closed=True)
    for k in range(6):
        ring.ILoadIdentity()
        ring.IglRotated(60.0 * k, 0, 0, 1)
        ring.IglTranslated(5, 0, 0)
        ring.IPushMatrix()
    still = glinterp.Interpolator("geodesic")
    still.look_at((0, -12, 4), (0, 0, 0), (0, 0, 1))
    return [ring, still]


SCENES = {
    "paper.glb": (lambda: [glinterp.paper_interpolator()], {}),
    "paper.gltf": (lambda: [glinterp.paper_interpolator()], {}),
    "geodesic.gltf": (lambda: [glinterp.paper_interpolator("geodesic")], {"fps": 24, "duration": 2.5}),
    "tumbling.glb": (lambda: [tumbling_object()], {"fps": 30}),
    "camera.glb": (lambda: [orbit_camera()], {}),
    "camera.gltf": (lambda: [orbit_camera("geodesic", interpolate_inverse=False)], {"fps": 25}),
    "both.glb": (lambda: [glinterp.paper_interpolator("bezier"), orbit_camera()], {"duration": 2.0}),
    "loop.glb": (closed_ring_and_static_camera, {}),
}


def node_names(interpolators):
    return [f"glinterp_{'camera' if i.is_view_path else 'object'}_{k}" for k, i in enumerate(interpolators)]


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """Every scene of SCENES exported once: name -> (path, interpolators, options)."""
    folder = tmp_path_factory.mktemp("gltf")
    files = {}
    for name, (make, options) in SCENES.items():
        interpolators = make()
        files[name] = (export_gltf(folder / name, *interpolators, **options), interpolators, options)
    return files


@pytest.fixture(scope="module")
def validator_reports(exported):
    return run_node("validate.mjs", {"files": [str(path) for path, _, _ in exported.values()]})


def sample_seconds(interp, options):
    """The sample times the exporter promises: ceil(duration * fps) + 1, uniform on [0, duration]."""
    start, end = interp.domain
    inside = np.count_nonzero((interp.times >= start - 1e-12) & (interp.times <= end + 1e-12))
    # A closed loop has one segment more (back to key 0); one key still lasts 1 s.
    duration = options.get("duration", float(max(inside - 1 + interp.closed, 1)))
    return np.linspace(0.0, duration, math.ceil(duration * options.get("fps", 60)) + 1)


def glinterp_pose(interp, seconds, duration):
    """The node's pose at ``seconds``: the curve (objects) or its inverse (cameras)."""
    start, end = interp.domain
    poses = interp(np.clip(start + seconds / duration * (end - start), start, end))
    return np.linalg.inv(poses) if interp.is_view_path else poses


# ----------------------------------------------------------------------
# The Khronos glTF-Validator.

@pytest.mark.parametrize("name", SCENES)
def test_validator_finds_no_issue(validator_reports, exported, name):
    report = validator_reports[str(exported[name][0])]
    issues = report["issues"]
    assert (issues["numErrors"], issues["numWarnings"]) == (0, 0), issues["messages"]
    # Stricter than asked: no infos or hints either.
    assert (issues["numInfos"], issues["numHints"]) == (0, 0), issues["messages"]
    info = report["info"]
    assert info["version"] == "2.0"
    assert info["animationCount"] == 1
    assert info["hasDefaultScene"] and info["materialCount"] >= 2
    # One buffer, inside the file: the GLB's binary chunk, or a base64 data URI.
    storage = {".glb": "glb", ".gltf": "data-uri"}[Path(name).suffix]
    assert [r["storage"] for r in info["resources"]] == [storage]


def test_validator_catches_a_broken_file(exported, tmp_path):
    """The harness can fail: a position accessor with a wrong max is an error to the validator."""
    document = json.loads(exported["paper.gltf"][0].read_text())
    document["accessors"][document["meshes"][0]["primitives"][0]["attributes"]["POSITION"]]["max"] = [9, 9, 9]
    broken = tmp_path / "broken.gltf"
    broken.write_text(json.dumps(document))
    issues = run_node("validate.mjs", {"files": [str(broken)]})[str(broken)]["issues"]
    assert issues["numErrors"] >= 1
    assert "ACCESSOR_MAX_MISMATCH" in {m["code"] for m in issues["messages"]}


# ----------------------------------------------------------------------
# three.js: what a player shows.

def three_poses(path, names, seconds):
    """World matrices of ``names`` at ``seconds`` from three.js: name -> (n, 4, 4) math convention."""
    answer = run_node("animate.mjs", {"file": str(path), "nodes": names, "times": [float(s) for s in seconds]})
    poses = {name: np.array(m).reshape(-1, 4, 4).transpose(0, 2, 1) for name, m in answer["matrices"].items()}
    return answer, poses


def linear_error_bounds(interp, seconds, duration, points=8):
    """Per sample interval, the LINEAR bounds of glinterp.gltf's docstring:
    h^2/8 max |p''| for the translation and h^2/8 max |phi''| for the rotation
    angle, phi(s) = log(R(s_j)^T R(s)) (scipy's rotation vector), the second
    derivatives by central differences at ``points`` points inside each interval."""
    h = np.diff(seconds)
    step = h / (2 * points)
    centres = seconds[:-1, None] + h[:, None] * (np.arange(points) + 0.5) / points
    stencil = centres[..., None] + step[:, None, None] * np.array([-1.0, 0.0, 1.0])
    poses = glinterp_pose(interp, stencil.ravel(), duration).reshape(stencil.shape + (4, 4))
    p = poses[..., :3, 3]
    p2 = (p[..., 0, :] - 2 * p[..., 1, :] + p[..., 2, :]) / step[:, None, None] ** 2
    R_start = glinterp_pose(interp, seconds[:-1], duration)[:, None, None, :3, :3]
    phi = Rotation.from_matrix((np.swapaxes(R_start, -1, -2) @ poses[..., :3, :3]).reshape(-1, 3, 3)) \
        .as_rotvec().reshape(stencil.shape + (3,))
    phi2 = (phi[..., 0, :] - 2 * phi[..., 1, :] + phi[..., 2, :]) / step[:, None, None] ** 2
    return (h ** 2 / 8 * np.linalg.norm(p2, axis=-1).max(axis=1),
            h ** 2 / 8 * np.linalg.norm(phi2, axis=-1).max(axis=1))


def scale_of(poses):
    return max(1.0, float(np.abs(poses[:, :3, 3]).max()))


@pytest.mark.parametrize("name", SCENES)
def test_three_reproduces_the_poses_at_every_sample(exported, name):
    path, interpolators, options = exported[name]
    names = node_names(interpolators)
    seconds = {n: sample_seconds(i, options) for n, i in zip(names, interpolators)}
    everything = np.unique(np.concatenate(list(seconds.values())))
    answer, poses = three_poses(path, names, everything)
    assert {t["interpolation"] for t in answer["tracks"]} == {"LINEAR"}
    assert {t["interpolant"] for t in answer["tracks"] if t["name"].endswith(".quaternion")} \
        == {"QuaternionLinearInterpolant"}      # slerp, as glTF specifies for rotations
    for node, interp in zip(names, interpolators):
        own = seconds[node]
        expected = glinterp_pose(interp, own, own[-1])
        got = poses[node][np.searchsorted(everything, own)]
        assert np.abs(got - expected).max() <= FLOAT32_TOL * scale_of(expected), node
    assert answer["duration"] == pytest.approx(max(s[-1] for s in seconds.values()), abs=1e-6)


@pytest.mark.parametrize("name, curved", [("paper.glb", True), ("tumbling.glb", True), ("camera.glb", True),
                                          ("geodesic.gltf", False)])
def test_three_stays_within_the_linear_bound_between_samples(exported, name, curved):
    """Between samples the player's pose is off by no more than the LINEAR
    bound of glinterp.gltf's docstring, and the bound is tight. The geodesic
    scene has its keys on sample times (2.5 s, 3 segments, 24 fps), so each
    interval is a piece of one geodesic: slerp and lerp reproduce it exactly."""
    path, interpolators, options = exported[name]
    interp, node = interpolators[0], node_names(interpolators)[0]
    seconds = sample_seconds(interp, options)
    duration = seconds[-1]
    fractions = np.array([0.25, 0.5, 0.75])
    between = (seconds[:-1, None] + np.diff(seconds)[:, None] * fractions).ravel()
    _, poses = three_poses(path, [node], between)
    played = poses[node].reshape(-1, 3, 4, 4)
    truth = glinterp_pose(interp, between, duration).reshape(-1, 3, 4, 4)
    translation_bound, angle_bound = linear_error_bounds(interp, seconds, duration)
    # The bound's maxima are sampled at 8 points per interval: 5% for what
    # they can miss, plus float32 rounding.
    slack = FLOAT32_TOL * scale_of(truth.reshape(-1, 4, 4))
    translation_error = np.linalg.norm(played[..., :3, 3] - truth[..., :3, 3], axis=-1)
    assert np.all(translation_error <= 1.05 * translation_bound[:, None] + slack)
    angle = Rotation.from_matrix(
        (np.swapaxes(played[..., :3, :3], -1, -2) @ truth[..., :3, :3]).reshape(-1, 3, 3)
    ).magnitude().reshape(-1, 3)
    assert np.all(angle <= 1.05 * angle_bound[:, None] + FLOAT32_TOL)
    # Entry-wise, as the docstring states: a rotation entry is off by at most the angle.
    entry_error = np.abs(played[..., :3, :3] - truth[..., :3, :3]).max(axis=(-2, -1))
    assert np.all(entry_error <= angle + FLOAT32_TOL)
    # The bound is tight, not vacuous: at the midpoints the error reaches most
    # of it (where it is well above float32 rounding).
    ratios = [translation_error[:, 1][translation_bound > 1e-4] / translation_bound[translation_bound > 1e-4],
              angle[:, 1][angle_bound > 1e-4] / angle_bound[angle_bound > 1e-4]]
    if curved:
        assert np.concatenate(ratios).max() > 0.8
    else:
        assert max(translation_bound.max(), angle_bound.max()) < 1e-6


def test_camera_nodes_look_down_minus_z_at_the_target(exported):
    """An outside semantic check: at the key times the three.js camera's -Z axis
    points from the key eye to the look-at target (the origin)."""
    path, (camera,), options = exported["camera.glb"]
    duration = sample_seconds(camera, options)[-1]
    key_seconds = (camera.times - camera.times[0]) / (camera.times[-1] - camera.times[0]) * duration
    answer, poses = three_poses(path, ["glinterp_camera_0"], key_seconds)
    pose = poses["glinterp_camera_0"]
    eyes = np.array([[10 * math.cos(math.radians(80 * k)), 10 * math.sin(math.radians(80 * k)), 2.0 + k]
                     for k in range(5)])
    np.testing.assert_allclose(pose[:, :3, 3], eyes, atol=1e-5)
    forward = -pose[:, :3, 2]
    np.testing.assert_allclose(forward, -eyes / np.linalg.norm(eyes, axis=1, keepdims=True), atol=1e-6)


# ----------------------------------------------------------------------
# The file's contents (read back with pygltflib).

def test_rotations_stay_on_one_hemisphere(exported):
    """The paper's cube turns 360 degrees: Shepperd's sign choice flips the
    quaternion on the way, the exported samples must not."""
    path, (interp,), options = exported["paper.glb"]
    document = pygltflib.GLTF2().load(str(path))
    sampler = next(document.animations[0].samplers[c.sampler] for c in document.animations[0].channels
                   if c.target.path == "rotation")
    accessor = document.accessors[sampler.output]
    view = document.bufferViews[accessor.bufferView]
    data = document.binary_blob()[view.byteOffset:view.byteOffset + view.byteLength]
    q = np.frombuffer(data, dtype=np.float32).reshape(-1, 4).astype(np.float64)
    raw = rotation_to_quaternion(interp.sample(len(q))[:, :3, :3])
    assert np.einsum("ij,ij->i", raw[1:], raw[:-1]).min() < 0          # the flip is there to remove
    assert np.einsum("ij,ij->i", q[1:], q[:-1]).min() >= 0
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0, atol=1e-6)
    # Same rotations as scipy reads them (x, y, z, w order).
    np.testing.assert_allclose(Rotation.from_quat(q).as_matrix(), interp.sample(len(q))[:, :3, :3], atol=1e-6)


def test_scene_contents_and_options(tmp_path):
    interp = glinterp.paper_interpolator()
    full = pygltflib.GLTF2().load(str(export_gltf(tmp_path / "full.gltf", interp, cube_size=0.5)))
    names = [n.name for n in full.nodes]
    assert names == ["glinterp_object_0"] + [f"glinterp_object_0_key_{k}" for k in range(4)] \
        + ["glinterp_object_0_path"]
    assert full.buffers[0].uri.startswith("data:application/octet-stream;base64,")
    position = full.accessors[full.meshes[full.nodes[0].mesh].primitives[0].attributes.POSITION]
    assert position.max == [0.25, 0.25, 0.25] and position.min == [-0.25, -0.25, -0.25]
    key_position = full.accessors[full.meshes[full.nodes[1].mesh].primitives[0].attributes.POSITION]
    assert key_position.max[0] == pytest.approx(0.25 * 1.03)
    colours = {m.name: m.pbrMetallicRoughness.baseColorFactor for m in full.materials}
    assert colours["sample"] == [0.34, 0.34, 0.36, 1.0] and colours["key"][0] == 0.86
    assert full.meshes[full.nodes[-1].mesh].primitives[0].mode == pygltflib.LINE_STRIP
    np.testing.assert_allclose(full.nodes[2].translation, interp.keys[1, :3, 3])
    bare = pygltflib.GLTF2().load(str(export_gltf(tmp_path / "bare.glb", interp, keys=False, polyline=False)))
    assert [n.name for n in bare.nodes] == ["glinterp_object_0"]
    # The viewer's default cube: 7.5% of the key positions' bounding-box diagonal.
    position = bare.accessors[bare.meshes[0].primitives[0].attributes.POSITION]
    diagonal = np.linalg.norm(np.ptp(interp.keys[:, :3, 3], axis=0))
    assert position.max[0] == pytest.approx(0.075 * diagonal / 2, rel=1e-6)


def test_camera_is_a_perspective_camera(exported):
    document = pygltflib.GLTF2().load(str(exported["both.glb"][0]))
    camera_node = next(n for n in document.nodes if n.name == "glinterp_camera_1")
    assert camera_node.mesh is None
    camera = document.cameras[camera_node.camera]
    assert camera.type == "perspective" and camera.perspective.yfov == pytest.approx(math.radians(35))


def test_default_duration_is_one_second_per_key_segment(exported):
    answer, _ = three_poses(exported["tumbling.glb"][0], ["glinterp_object_0"], [0.0])
    # 5 cardinal keys: the curve runs over keys 1..3 (times 0.5, 2.0, 2.5), 2 segments.
    assert answer["duration"] == pytest.approx(2.0)
    answer, _ = three_poses(exported["paper.gltf"][0], ["glinterp_object_0"], [0.0])
    assert answer["duration"] == pytest.approx(3.0)       # 4 keys, 3 segments
    answer, _ = three_poses(exported["loop.glb"][0], ["glinterp_object_0"], [0.0])
    assert answer["duration"] == pytest.approx(6.0)       # a closed loop of 6 keys: 6 segments


# ----------------------------------------------------------------------
# Bad input, and no half-written files.

@pytest.mark.parametrize("options, error, match", [
    ({"fps": 0}, glinterp.GlinterpError, r"fps must be positive and finite, got 0\.0"),
    ({"fps": -30}, glinterp.GlinterpError, r"fps must be positive and finite"),
    ({"fps": math.inf}, glinterp.GlinterpError, r"fps must be positive and finite, got inf"),
    ({"fps": math.nan}, glinterp.GlinterpError, r"fps must be positive and finite, got nan"),
    ({"fps": "60"}, TypeError, r"fps must be a real number, got str '60'"),
    ({"fps": True}, TypeError, r"fps must be a real number, got bool"),
    ({"duration": 0.0}, glinterp.GlinterpError, r"duration must be positive and finite"),
    ({"duration": -1}, glinterp.GlinterpError, r"duration must be positive and finite"),
    ({"duration": math.inf}, glinterp.GlinterpError, r"duration must be positive and finite"),
    ({"duration": [2.0]}, TypeError, r"duration must be a real number, got list"),
    ({"cube_size": 0}, glinterp.GlinterpError, r"cube_size must be positive and finite"),
    ({"cube_size": 1e300}, glinterp.GlinterpError, r"cube_size must be at most 1e\+38, got 1e\+300"),
    ({"fps": 10 ** 400}, glinterp.GlinterpError, r"fps must be positive and finite, got an integer of 401 digits, beyond float64"),
    ({"fps": 1e308}, glinterp.GlinterpError,
     r"duration 3\.0 s at fps 1e\+308 asks for inf samples per curve, more than the 10,000,000"),
    ({"fps": 1e300}, glinterp.GlinterpError, r"asks for 3e\+300 samples per curve, more than the 10,000,000"),
    ({"duration": 1e-50}, glinterp.GlinterpError,
     r"duration 1e-50 s at fps 60\.0: the 2 sample times are not strictly increasing in float32"),
    ({"keys": 1}, TypeError, r"keys must be True or False, got int"),
    ({"polyline": "no"}, TypeError, r"polyline must be True or False, got str"),
])
def test_bad_options(tmp_path, options, error, match):
    with pytest.raises(error, match=match):
        export_gltf(tmp_path / "out.glb", glinterp.paper_interpolator(), **options)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("method", ["natural", "geodesic"])
def test_translations_beyond_float32_are_refused_naming_the_interpolator(tmp_path, method):
    far = np.eye(4)
    far[0, 3] = 1e39                       # fits float64; glTF's float32 would store inf
    interp = glinterp.Interpolator(method, keys=[np.eye(4), far])
    with pytest.raises(glinterp.GlinterpError, match=r"interpolators\[1\]: its poses reach a translation "
                       r"of 1e\+39, beyond the float32 range \(3\.4e\+38\) glTF stores"):
        export_gltf(tmp_path / "out.glb", glinterp.paper_interpolator(), interp)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("file, error, match", [
    ("out.obj", glinterp.GlinterpError, r"file must end in \.glb or \.gltf, got '.*out\.obj'"),
    ("out", glinterp.GlinterpError, r"file must end in \.glb or \.gltf"),
    ("missing/out.glb", glinterp.GlinterpError, r"file: cannot write .*folder '.*missing' does not exist"),
    ("folder.glb", glinterp.GlinterpError, r"file: cannot write .*folder\.glb': it is a folder"),
])
def test_bad_paths(tmp_path, file, error, match):
    (tmp_path / "folder.glb").mkdir()
    with pytest.raises(error, match=match):
        export_gltf(tmp_path / file, glinterp.paper_interpolator())
    assert [p.name for p in tmp_path.iterdir()] == ["folder.glb"]


def test_a_path_under_a_file_is_unwritable(tmp_path):
    (tmp_path / "plain").write_text("x")
    with pytest.raises(glinterp.GlinterpError, match=r"file: cannot write .*plain/out\.glb'"):
        export_gltf(tmp_path / "plain" / "out.glb", glinterp.paper_interpolator())


def test_file_must_be_a_path():
    with pytest.raises(TypeError, match=r"file must be a str or os\.PathLike, got int"):
        export_gltf(3, glinterp.paper_interpolator())


def test_interpolators_are_required_and_checked(tmp_path):
    with pytest.raises(glinterp.GlinterpError, match=r"needs at least one interpolator after file, got none"):
        export_gltf(tmp_path / "out.glb")
    with pytest.raises(TypeError, match=r"interpolators\[1\] must be a glinterp\.Interpolator, got ndarray"):
        export_gltf(tmp_path / "out.glb", glinterp.paper_interpolator(), np.eye(4))
    too_few = glinterp.Interpolator("cardinal", keys=glinterp.paper_interpolator().keys[:3])
    with pytest.raises(glinterp.GlinterpError, match=r"interpolators\[1\]: method 'cardinal' needs at least 4"):
        export_gltf(tmp_path / "out.glb", glinterp.paper_interpolator(), too_few)
    assert list(tmp_path.iterdir()) == []


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "out.gltf"
    target.write_bytes(b"the user's old file")

    def refuse(source, destination):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(os, "replace", refuse)
    with pytest.raises(glinterp.GlinterpError, match=r"file: cannot write .*out\.gltf': Permission denied"):
        export_gltf(target, glinterp.paper_interpolator())
    assert [p.name for p in tmp_path.iterdir()] == ["out.gltf"]
    assert target.read_bytes() == b"the user's old file"


def test_an_export_replaces_a_file_with_ordinary_permissions(tmp_path):
    target = tmp_path / "out.glb"
    target.write_bytes(b"old")
    export_gltf(target, glinterp.paper_interpolator())
    assert target.read_bytes()[:4] == b"glTF"
    umask = os.umask(0o022)
    os.umask(umask)
    assert target.stat().st_mode & 0o777 == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == ["out.glb"]
