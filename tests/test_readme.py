"""The README's Python examples run as written and compute what the README says.

Every ```python block is executed; each has a checker below, matched by a phrase the
block contains, that compares what it computed with a reference built independently
(scipy's Rotation, finite differences of the poses, closed forms). A block without a
checker fails the test, so no example can rot unchecked. The README's errata table
(docs/errata.md) is checked too: every test it cites exists.
"""

import re
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

ROOT = Path(__file__).resolve().parent.parent
README = (ROOT / "README.md").read_text(encoding="utf-8")
BLOCKS = re.findall(r"```python\n(.*?)```", README, flags=re.S)
PAPER = [(0, (4, 0, 5.5)), (120, (2, 1, 1.5)), (240, (1, 2, 1.5)), (360, (0, 4, 5.5))]


def paper_key(index):
    """The paper's key ``index`` built from scipy's Rotation, not from glinterp."""
    angle, position = PAPER[index]
    key = np.eye(4)
    key[:3, :3] = Rotation.from_euler("x", angle, degrees=True).as_matrix()
    key[:3, 3] = position
    return key


def central_difference(f, t, h=1e-5):
    """4th-order central difference of ``f`` at ``t``."""
    return (-f(t + 2 * h) + 8 * f(t + h) - 8 * f(t - h) + f(t - 2 * h)) / (12 * h)


def check_ten_lines(ns):
    rows, poses, interp = ns["rows"], ns["poses"], ns["interp"]
    assert rows.shape == (11, 16) and poses.shape == (11, 4, 4)
    np.testing.assert_array_equal(rows, np.swapaxes(poses, 1, 2).reshape(11, 16))
    # The natural spline passes through every key at the uniform knots k/3.
    for k in range(4):
        np.testing.assert_allclose(interp(k / 3), paper_key(k), atol=1e-12)
    np.testing.assert_allclose(poses[0], paper_key(0), atol=1e-12)
    np.testing.assert_allclose(poses[-1], paper_key(3), atol=1e-12)


def check_motion(ns, capsys=None):
    interp, omega_v, accel, cost = ns["interp"], ns["omega_v"], ns["accel"], ns["cost"]
    assert omega_v.shape == (6,) and accel.shape == (5, 6)
    # World angular velocity vee(R' R^T) and dp/dt from finite differences of the poses.
    dM = central_difference(lambda s: interp(s), 0.25)
    R = interp(0.25)[:3, :3]
    W = dM[:3, :3] @ R.T
    np.testing.assert_allclose(omega_v[:3], [W[2, 1], W[0, 2], W[1, 0]], atol=1e-6)
    np.testing.assert_allclose(omega_v[3:], dM[:3, 3], atol=1e-6)
    # The rotation cost of the paper's natural curve, measured independently in the
    # issue that asked for cost() as 1555 (finite differences, bi-invariant metric).
    assert abs(cost.rotation - 1555) < 1.0
    assert cost.total == pytest.approx(cost.rotation + cost.translation)


def check_cameras(ns):
    orbit, view, path = ns["orbit"], ns["view"], ns["path"]
    # Every key looks at the origin from distance sqrt(104): the orbit keeps it there.
    target = view @ [0, 0, 0, 1]
    np.testing.assert_allclose(target[:3], [0, 0, -np.sqrt(104)], atol=1e-9)
    assert path.shape == (100, 3)
    np.testing.assert_allclose(path[0], [0, 2, 10], atol=1e-9)
    np.testing.assert_allclose(path[-1], [-10, 2, 0], atol=1e-9)
    assert len(orbit) == 4


def check_gltf(ns):
    out = ns["out"]
    data = Path(out).read_bytes()
    assert data[:4] == b"glTF"                       # the GLB magic
    import pygltflib
    gltf = pygltflib.GLTF2().load(str(out))
    assert len(gltf.animations) == 1
    channels = {c.target.path for c in gltf.animations[0].channels}
    assert channels == {"translation", "rotation"}


def check_modern(ns):
    model, instances, view = ns["model"], ns["instances"], ns["view"]
    cube, camera = ns["cube"], ns["camera"]
    np.testing.assert_allclose(model, cube(0.5).T.ravel(), rtol=1e-6, atol=1e-6)
    assert model.dtype == np.float32 and instances.shape == (11, 16)
    np.testing.assert_allclose(view, camera(0.5), atol=1e-15)


def check_scene_file(ns):
    # The README shows the scene file as it is in the repository.
    block = next(b for b in BLOCKS if b.startswith("# examples/scenes/paper.py"))
    shipped = (ROOT / "examples" / "scenes" / "paper.py").read_text(encoding="utf-8")
    assert block.split("\n", 1)[1].strip() == shipped[shipped.index("import glinterp"):].strip()
    assert ns["samples"] == 11
    np.testing.assert_allclose(ns["cube"].keys, [paper_key(k) for k in range(4)], atol=1e-12)


def check_closed_ring(ns):
    radius, ring = ns["radius"], ns["ring"]
    assert ns["same"] is True or ns["same"] == np.True_
    assert np.abs(radius - 5).max() <= 0.05          # within 1% of 5
    # Every key is on the loop, and t = 1 is back at key 0 (scipy-built keys).
    for k in range(8):
        key = np.eye(4)
        key[:3, :3] = Rotation.from_euler("z", 45 * k, degrees=True).as_matrix()
        key[:3, 3] = key[:3, :3] @ [5, 0, 0]
        np.testing.assert_allclose(ring(k / 8), key, atol=1e-12)
    np.testing.assert_allclose(ring(1.0), ring(0.0), atol=1e-12)


CHECKERS = {
    "ring = Interpolator(\"natural\", closed=True)": check_closed_ring,
    "# examples/scenes/paper.py": check_scene_file,
    "rows = interp.getGLInterpolation(11)": check_ten_lines,
    "cost = interp.cost()": check_motion,
    "orbit = Interpolator(": check_cameras,
    "glinterp.export_gltf(out": check_gltf,
    "model = column_major(0.5)": check_modern,
}


def checker_for(block):
    found = [check for phrase, check in CHECKERS.items() if phrase in block]
    assert len(found) == 1, f"README block needs exactly one checker in tests/test_readme.py:\n{block}"
    return found[0]


@pytest.mark.parametrize("index", range(len(BLOCKS)))
def test_readme_block_computes_what_it_says(index):
    block = BLOCKS[index]
    check = checker_for(block)
    namespace = {}
    exec(compile(block, f"README.md python block {index}", "exec"), namespace)
    check(namespace)


def test_readme_has_its_examples():
    assert len(BLOCKS) >= len(CHECKERS)
    for phrase in CHECKERS:
        assert any(phrase in block for block in BLOCKS), f"README lost the example with {phrase!r}"


def test_errata_cites_tests_that_exist():
    errata = (ROOT / "docs" / "errata.md").read_text(encoding="utf-8")
    cited = re.findall(r"`(tests/test_\w+\.py)(?:::(\w+))?(?:::(\w+))?`", errata)
    cited += [(path, name, "") for path, names in
              re.findall(r"`(tests/test_\w+\.py)` \(([^)]*)\)", errata)
              for name in re.findall(r"`(\w+)`", names)]
    assert len(cited) >= 8
    for path, first, second in cited:
        source = (ROOT / path).read_text(encoding="utf-8")
        for name in (first, second):
            if name:
                assert re.search(rf"\b(class|def) {name}\b", source), f"{path} has no {name}"
