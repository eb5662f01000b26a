"""Keyframe files: exact round trips, the committed example, strict loading."""

import json
import os
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

import glinterp
from glinterp.keyframes import FIELDS, dumps, load, loads, save
from conftest import may_pass_near_the_singular_set

EXAMPLE = Path(__file__).parent.parent / "examples" / "keys" / "paper.json"
finite = st.floats(-1e6, 1e6, allow_nan=False, allow_infinity=False, allow_subnormal=True)


def same_interpolator(a, b):
    """Bit-for-bit equal keys, times and settings, and equal samples."""
    assert a.keys.tobytes() == b.keys.tobytes()                   # also tells -0.0 from 0.0
    assert (a.key_times is None) == (b.key_times is None)
    if a.key_times is not None:
        assert a.key_times.tobytes() == b.key_times.tobytes()
    assert (a.method, a.interpolate_inverse, a.from_look_at, a.is_view_path, a.closed) == \
        (b.method, b.interpolate_inverse, b.from_look_at, b.is_view_path, b.closed)
    assert (a.period is None) == (b.period is None)
    if a.period is not None:
        assert np.float64(a.period).tobytes() == np.float64(b.period).tobytes()
    assert a.W.tobytes() == b.W.tobytes()
    assert np.float64(a.tension).tobytes() == np.float64(b.tension).tobytes()
    if len(a) >= 4:
        assert sampled(a) == sampled(b)


def sampled(interp):
    """``sample(17)``'s bytes, or the error it raises: the minimum-acceleration solver
    refuses some random key sets (glinterp/min_acceleration.py says when), and a loaded
    copy must then refuse them alike."""
    try:
        return interp.sample(17).tobytes()
    except glinterp.GlinterpError as error:
        return str(error)


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), count=st.integers(0, 7),
       method=st.sampled_from(glinterp.METHODS), tension=finite, offset=finite,
       timed=st.booleans(), inverse=st.booleans(), flags=st.integers(0, 2**7 - 1), closed=st.booleans())
@may_pass_near_the_singular_set
def test_round_trip_is_exact(tmp_path_factory, seed, count, method, tension, offset, timed, inverse, flags,
                             closed):
    rng = np.random.default_rng(seed)
    keys = np.zeros((count, 4, 4))
    keys[:, 3, 3] = 1.0
    if count:
        keys[:, :3, :3] = Rotation.random(count, random_state=seed % 2**31).as_matrix()
    keys[:, :3, 3] = rng.normal(size=(count, 3)) * 10.0 ** rng.integers(-8, 8, size=(count, 1)) + offset
    A = rng.normal(size=(3, 3))
    W = A @ A.T + 0.5 * np.eye(3) if method != "min_acceleration" else None   # min_acceleration: W = I only
    times = np.cumsum(rng.uniform(1e-3, 5.0, size=count)) + offset if timed and count else None
    closed = closed and method != "bezier"
    period = float(max(times[-1], 0.0) + rng.uniform(1e-3, 5.0)) if closed and times is not None else None
    original = glinterp.Interpolator(method, W=W, tension=tension, interpolate_inverse=inverse,
                                     closed=closed, period=period,
                                     keys=keys if count else None, times=times,
                                     from_look_at=[bool(flags >> k & 1) for k in range(count)] if count else None)
    path = save(original, tmp_path_factory.mktemp("keys") / "keys.json")
    same_interpolator(load(path), original)
    assert dumps(load(path)) == path.read_text()


def test_view_keys_round_trip(tmp_path):
    camera = glinterp.Interpolator("cardinal", tension=0.25, interpolate_inverse=True)
    for k, eye in enumerate([(5, 0, 1), (0, 5, 2), (-5, 0, 3), (0, -5, 4), (5, 0, 5)]):
        camera.look_at(eye, (0, 0, 0), (0, 0, 1), time=0.5 * k)
    loaded = load(save(camera, tmp_path / "camera.json"))
    assert loaded.is_view_path and loaded.from_look_at == (True,) * 5
    same_interpolator(loaded, camera)


def test_the_committed_example_is_the_papers_keys():
    paper = glinterp.paper_interpolator()
    assert EXAMPLE.read_text() == dumps(paper)
    loaded = load(EXAMPLE)
    same_interpolator(loaded, paper)
    # Against the paper's table itself (section 12): positions and x-rotations.
    for key, (angle, position) in zip(loaded.keys, glinterp.PAPER_KEYS):
        np.testing.assert_array_equal(key[:3, 3], position)
        np.testing.assert_allclose(key[:3, :3], Rotation.from_euler("x", angle, degrees=True).as_matrix(),
                                   atol=1e-15)


def test_schema_fields_in_the_file():
    document = json.loads(dumps(glinterp.paper_interpolator()))
    assert tuple(document) == FIELDS
    assert document["version"] == 2 and document["closed"] is False and document["period"] is None
    assert document["times"] is None


# ----------------------------------------------------------------------
# Strict loading.

def paper_document(**changes):
    document = json.loads(EXAMPLE.read_text())
    document.update(changes)
    return document


def rejected(document_or_text, match, tmp_path):
    text = document_or_text if isinstance(document_or_text, str) else json.dumps(document_or_text)
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(glinterp.GlinterpError, match=match):
        load(path)


def test_malformed_json(tmp_path):
    text = EXAMPLE.read_text()
    rejected(text[:200], r"bad\.json: malformed JSON at line \d+ column \d+", tmp_path)
    rejected("[1, 2]", r"the file must hold a JSON object, got list", tmp_path)
    rejected(text.replace('"tension": 0.0', '"tension": NaN'), r"NaN is not a number JSON allows", tmp_path)
    rejected(text.replace('"tension": 0.0', '"tension": 0.0, "tension": 1.0'),
             r"field 'tension' appears more than once", tmp_path)


@pytest.mark.parametrize("changes, match", [
    ({"version": 3}, r"version 3 is not supported: this glinterp reads versions 1, 2"),
    ({"version": "1"}, r"version must be an integer, got '1'"),
    ({"version": True}, r"version must be an integer, got True"),
    ({"format": "something"}, r"format must be 'glinterp-keyframes', got 'something'"),
    ({"method": "spline"}, r"method must be one of .*got 'spline'"),
    ({"method": 3}, r"method must be a string, got 3"),
    ({"tension": "0.5"}, r"tension must be a number, got '0\.5'"),
    ({"tension": False}, r"tension must be a number, got False"),
    ({"interpolate_inverse": 0}, r"interpolate_inverse must be true or false, got 0"),
    ({"closed": "no"}, r"closed must be true or false, got 'no'"),
    ({"period": "2"}, r"period must be a number, got '2'"),
    ({"period": True}, r"period must be a number, got True"),
    ({"period": 2.0}, r"period=2\.0 was given but closed is False"),
    ({"closed": True, "period": 2.0}, r"period=2\.0 was given but the keys have no times"),
    ({"closed": True, "times": [0, 1, 2, 3]}, r"period is missing: a closed loop whose keys have times"),
    ({"closed": True, "times": [0, 1, 2, 3], "period": 2.5}, r"period must be after the last key time 3\.0, got 2\.5"),
    ({"closed": True, "times": [0, 1, 2, 3], "period": 3.000000000000001},
     r"period must be at least 3e-12 after the last key time 3\.0"),
    ({"closed": True, "method": "bezier"}, r"closed: method 'bezier' cannot be closed"),
    ({"W": [[1, 0, 0], [0, 1, 0]]}, r"W must be a 3x3 matrix"),
    ({"W": [[1, 0, 0], [0, 1, 0], [0, 0, -1]]}, r"W must be positive definite"),
    ({"W": [[1, 0, 0], [0, 1, 0], [0, 0, None]]}, r"W\[2\]\[2\] must be a number, got None"),
    ({"keys": {"0": 1}}, r"keys must be a list of 4x4 matrices, got dict"),
    ({"times": [0, 1, 2]}, r"times must be null or a list of 4 numbers \(one per key\)"),
    ({"times": [0, 1, 1, 2]}, r"times must be strictly increasing: times\[2\] = 1\.0 is not after times\[1\] = 1\.0"),
    ({"times": [0, 2, 1, 3]}, r"times\[2\] = 1\.0 is not after times\[1\] = 2\.0"),
    ({"times": [0, 1, "2", 3]}, r"times\[2\] must be a number, got '2'"),
    ({"from_look_at": [False] * 3}, r"from_look_at must be a list of 4 booleans \(one per key\)"),
    ({"from_look_at": [False, 1, False, False]}, r"from_look_at\[1\] must be true or false, got 1"),
])
def test_bad_fields(tmp_path, changes, match):
    rejected(paper_document(**changes), match, tmp_path)


def test_hostile_json_is_a_clear_error_naming_the_file(tmp_path):
    # What json itself cannot read: nesting beyond the interpreter's recursion limit, an
    # integer beyond Python's conversion limit (4,300 digits).
    rejected("[" * 100000 + "]" * 100000, r"bad\.json: malformed keyframe file: JSON nested too deeply", tmp_path)
    rejected('{"version": 1' + "0" * 5000 + "}", r"bad\.json: malformed keyframe file: .*digits", tmp_path)


def test_bad_keys(tmp_path):
    keys = paper_document()["keys"]
    rejected(paper_document(keys=keys[:2] + [keys[2][:3]] + keys[3:]),
             r"keys\[2\] must be a 4x4 matrix: a list of 4 rows", tmp_path)
    broken_row = [row[:] for row in keys[1]]
    broken_row[3] = [0.0, 0.0, 1.0]
    rejected(paper_document(keys=[keys[0], broken_row] + keys[2:]), r"keys\[1\]\[3\] must be a row of 4 numbers",
             tmp_path)
    sheared = [row[:] for row in keys[3]]
    sheared[0][1] = 0.1
    rejected(paper_document(keys=keys[:3] + [sheared]), r"keys\[3\] is not a rigid transform", tmp_path)
    mirrored = [row[:] for row in keys[0]]
    mirrored[0][0] = -1.0
    rejected(paper_document(keys=[mirrored] + keys[1:]), r"keys\[0\] is not a rigid transform.*determinant",
             tmp_path)
    text = EXAMPLE.read_text().replace("[1.0, 0.0, 0.0, 4.0]", "[1.0, 0.0, 0.0, 1e400]")
    rejected(text, r"keys\[0\]\[0\]\[3\] must be finite, got inf", tmp_path)
    text = EXAMPLE.read_text().replace("[1.0, 0.0, 0.0, 4.0]", "[1.0, 0.0, 0.0, " + "9" * 400 + "]")
    rejected(text, r"keys\[0\]\[0\]\[3\] must be finite", tmp_path)


def test_missing_and_unknown_fields(tmp_path):
    document = paper_document()
    del document["times"]
    rejected(document, r"missing field\(s\) \['times'\]", tmp_path)
    rejected(paper_document(speed=2.0), r"unknown field\(s\) \['speed'\]", tmp_path)
    document = paper_document()
    del document["version"]
    rejected(document, r"missing field\(s\) \['version'\]", tmp_path)


def test_closed_loops_round_trip_exactly(tmp_path):
    loop = glinterp.Interpolator("cardinal", closed=True, period=7.1, tension=0.2)
    for k, time in enumerate([0.0, 1.3, 2.9, 5.0]):
        loop.ILoadIdentity()
        loop.IglRotated(90 * k, 0, 0, 1)
        loop.IglTranslated(3, 0, 0)
        loop.IPushMatrix(time=time)
    path = loop.save(tmp_path / "loop.json")
    document = json.loads(path.read_text())
    assert document["closed"] is True and document["period"] == 7.1
    loaded = glinterp.Interpolator.load(path)
    same_interpolator(loaded, loop)
    assert (loaded.closed, loaded.period, loaded.domain) == (True, 7.1, (0.0, 7.1))
    uniform = glinterp.Interpolator("natural", keys=loop.keys, closed=True)
    same_interpolator(glinterp.Interpolator.load(uniform.save(tmp_path / "uniform.json")), uniform)


def test_version_1_files_are_still_read(tmp_path):
    """Files written before closed loops: version 1, no period field."""
    document = paper_document(version=1, closed=True)
    del document["period"]
    path = tmp_path / "v1.json"
    path.write_text(json.dumps(document))
    loaded = load(path)
    assert (loaded.closed, loaded.period) == (True, None)
    np.testing.assert_array_equal(loaded.keys, glinterp.paper_interpolator().keys)
    rejected(paper_document(version=1), r"unknown field\(s\) \['period'\]", tmp_path)
    # Saving writes the current version.
    assert json.loads(dumps(loaded))["version"] == 2


def test_unreadable_files(tmp_path):
    with pytest.raises(glinterp.GlinterpError, match=r"path: cannot read '.*nowhere\.json': No such file"):
        load(tmp_path / "nowhere.json")
    (tmp_path / "latin1.json").write_bytes(b'{"method": "caf\xe9"}')
    with pytest.raises(glinterp.GlinterpError, match=r"latin1\.json: not UTF-8 text"):
        load(tmp_path / "latin1.json")
    with pytest.raises(TypeError, match=r"path must be a str or os\.PathLike, got int"):
        load(5)
    with pytest.raises(TypeError, match=r"text must be a str, got bytes"):
        loads(b"{}")


def test_save_errors_and_atomicity(tmp_path, monkeypatch):
    paper = glinterp.paper_interpolator()
    with pytest.raises(TypeError, match=r"interp must be a glinterp\.Interpolator, got dict"):
        save({}, tmp_path / "x.json")
    with pytest.raises(glinterp.GlinterpError, match=r"path: cannot write .*folder '.*missing' does not exist"):
        save(paper, tmp_path / "missing" / "x.json")
    target = tmp_path / "keys.json"
    target.write_text("old")

    def refuse(source, destination):
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "replace", refuse)
    with pytest.raises(glinterp.GlinterpError, match=r"path: cannot write .*No space left on device"):
        save(paper, target)
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["keys.json"]


def test_save_refuses_settings_that_load_would_refuse_and_keeps_the_file(tmp_path):
    # Each setter checks its value alone (closed and period may be set in either
    # order); a period before the last key time is only found out together.
    loop = glinterp.Interpolator("natural", keys=[np.eye(4), glinterp.translation(1, 0, 0),
                                                  glinterp.translation(0, 1, 0)],
                                 times=[0.0, 1.0, 2.0], closed=True, period=3.0)
    target = save(loop, tmp_path / "loop.json")
    good = target.read_bytes()
    loop.period = 1.5
    with pytest.raises(glinterp.GlinterpError, match=r"interp: cannot save .*loop\.json': period must be after "
                       r"the last key time 2\.0, got 1\.5"):
        save(loop, target)
    assert target.read_bytes() == good
    assert [p.name for p in tmp_path.iterdir()] == ["loop.json"]


def test_save_over_a_file_keeps_its_mode_and_a_link_stays_a_link(tmp_path):
    # As a plain open(path, "wb") would (glinterp/files.py).
    paper = glinterp.paper_interpolator()
    private = tmp_path / "private.json"
    private.write_text("old")
    private.chmod(0o600)
    save(paper, private)
    assert private.stat().st_mode & 0o777 == 0o600
    assert load(private).keys.shape == paper.keys.shape
    real = tmp_path / "real.json"
    real.write_text("old")
    link = tmp_path / "link.json"
    link.symlink_to(real)
    save(paper, link)
    assert link.is_symlink() and os.readlink(link) == str(real)
    assert load(real).keys.shape == paper.keys.shape
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link.json", "private.json", "real.json"]


def test_the_committed_closed_orbit_is_the_example_scenes_camera():
    import runpy
    root = Path(__file__).parent.parent
    scene = runpy.run_path(str(root / "examples" / "scenes" / "closed_orbit.py"))
    path = root / "examples" / "keys" / "closed_orbit.json"
    loaded = glinterp.Interpolator.load(path)
    # (Not bit for bit: the scene's math.cos may differ in the last bit on another libm.)
    np.testing.assert_allclose(loaded.keys, scene["camera"].keys, rtol=0, atol=1e-14)
    assert loaded.from_look_at == scene["camera"].from_look_at
    assert loaded.closed and loaded.is_view_path and loaded.interpolate_inverse
    # The eye circles the cubes' centre at radius 12 within 0.5 %, through the seam.
    eyes = loaded.eye_positions(2001)
    radius = np.linalg.norm(eyes[:, :2] - 2.0, axis=-1)
    assert np.all(np.abs(radius - 12.0) <= 0.005 * 12.0)
    np.testing.assert_allclose(eyes[-1], eyes[0], rtol=0, atol=1e-12)
