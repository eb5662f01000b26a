"""The viewer camera: pyrr's transposed (row-vector) matrices converted to the
project's column-vector convention, checked against glinterp.look_at (GLU's
math), a hand-written gluPerspective, and the framing of point clouds."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from pyrr import matrix44

import glinterp
from glinterp.viewer.camera import DEFAULT_AZIMUTH, DEFAULT_ELEVATION, MIN_STANDOFF, OrbitCamera, from_pyrr, look_at_matrix, perspective_matrix, project_points

coordinate = st.floats(-50, 50, allow_nan=False)
point = st.tuples(coordinate, coordinate, coordinate).map(np.array)


def glu_perspective(fovy, aspect, near, far):
    """gluPerspective as printed in the GLU 1.3 specification, section 4.2."""
    f = 1.0 / np.tan(np.deg2rad(fovy) / 2)
    return np.array([[f / aspect, 0, 0, 0],
                     [0, f, 0, 0],
                     [0, 0, (far + near) / (near - far), 2 * far * near / (near - far)],
                     [0, 0, -1, 0]])


def test_pyrr_stores_translation_in_the_last_row_and_from_pyrr_moves_it_to_the_column():
    raw = np.asarray(matrix44.create_from_translation([1.0, 2.0, 3.0]))
    assert np.allclose(raw[3, :3], [1, 2, 3])          # pyrr: row vectors
    converted = from_pyrr(raw)
    assert np.allclose(converted[:3, 3], [1, 2, 3])    # ours: column vectors
    assert np.allclose(converted @ [0, 0, 0, 1], [1, 2, 3, 1])


@settings(max_examples=60, deadline=None)
@given(eye=point, center=point, up=point)
def test_look_at_through_pyrr_equals_glu(eye, center, up):
    try:
        expected = glinterp.look_at(eye, center, up)
    except glinterp.GlinterpError:
        return  # degenerate input: GLU's view is undefined, nothing to compare
    if np.linalg.norm(np.cross(center - eye, up)) < 1e-3 * np.linalg.norm(center - eye) * np.linalg.norm(up):
        return  # nearly parallel up: both are ill-conditioned there
    assert np.allclose(look_at_matrix(eye, center, up), expected, atol=1e-9)


@pytest.mark.parametrize("center, up", [
    ((0.0, 0.0, 4.355995867037804e-293), (0.0, 1.0, 0.0)),   # hypothesis found NaN here (pyrr's squares underflow)
    ((0.0, 0.0, 3e200), (0.0, 1.0, 0.0)),                    # and they overflow
    ((1.0, 2.0, 3.0), (0.0, 1e-300, 0.0)),
    ((1.0, 2.0, 3.0), (0.0, 1e300, 1e299)),
])
def test_look_at_at_extreme_scales_equals_glu(center, up):
    eye, center, up = np.zeros(3), np.array(center), np.array(up)
    assert np.allclose(look_at_matrix(eye, center, up), glinterp.look_at(eye, center, up), atol=1e-9)


@pytest.mark.parametrize("fovy, aspect, near, far", [(35, 4 / 3, 0.1, 100), (90, 1.0, 1, 2), (10, 0.5, 3, 1000)])
def test_perspective_through_pyrr_equals_glu_perspective(fovy, aspect, near, far):
    assert np.allclose(perspective_matrix(fovy, aspect, near, far), glu_perspective(fovy, aspect, near, far))


def test_near_and_far_plane_map_to_minus_one_and_one():
    projection = perspective_matrix(40, 1.5, 2.0, 50.0)
    for depth, ndc in ((2.0, -1.0), (50.0, 1.0)):
        clip = projection @ [0.3, -0.2, -depth, 1.0]
        assert clip[2] / clip[3] == pytest.approx(ndc)


def test_project_points_puts_the_target_at_the_centre_and_x_right_y_up():
    camera = OrbitCamera()
    camera.target = np.array([1.0, 2.0, 3.0])
    camera.distance = 10.0
    size = (640, 480)
    vp = camera.projection_matrix(640 / 480) @ camera.view_matrix()
    view = camera.view_matrix()
    side, up = view[0, :3], view[1, :3]
    centre, right, above = project_points([camera.target, camera.target + side, camera.target + up], vp, size)
    assert np.allclose(centre, [320, 240])
    assert right[0] > 330 and right[1] == pytest.approx(240)
    assert above[1] < 230 and above[0] == pytest.approx(320)   # image rows grow downwards


@settings(max_examples=40, deadline=None)
@given(cloud=st.lists(point, min_size=2, max_size=30), aspect=st.floats(0.3, 3.0),
       azimuth=st.floats(0, 360), elevation=st.floats(-80, 80))
def test_frame_fits_every_point_tightly(cloud, aspect, azimuth, elevation):
    points = np.array(cloud)
    if np.ptp(points, axis=0).max() < 1e-3:
        return
    camera = OrbitCamera()
    camera.azimuth, camera.elevation = azimuth, elevation
    camera.frame(points, aspect)
    size = (1000 * aspect, 1000)
    vp = camera.projection_matrix(aspect) @ camera.view_matrix()
    pixels = project_points(points, vp, size)
    depth = (np.c_[points, np.ones(len(points))] @ camera.view_matrix().T)[:, 2]
    near, far = camera.clip_range()
    assert np.all(-depth >= near * (1 - 1e-9)) and np.all(-depth <= far)
    margin = (1 - 0.9) / 2   # FRAME_FILL = 0.9 of the half extent
    assert np.all(pixels >= -1e-6) and np.all(pixels <= np.array(size) + 1e-6)
    # Tight: some point reaches the 90 % boundary on one axis, or (a cloud
    # lined up along the view) the eye stands off half a radius from the nearest point.
    edge_distance = np.minimum(pixels, np.array(size) - pixels) / np.array(size)
    nearest = (-depth).min()
    assert (edge_distance.min() == pytest.approx(margin, abs=1e-6)
            or nearest == pytest.approx(MIN_STANDOFF * camera.scene_radius))


def test_default_view_shows_the_first_key_on_the_left_as_in_the_paper():
    camera = OrbitCamera()
    keys = glinterp.paper_interpolator().keys[:, :3, 3]
    camera.frame(keys, 4 / 3)
    pixels = project_points(keys, camera.projection_matrix(4 / 3) @ camera.view_matrix(), (1024, 768))
    assert pixels[0, 0] < pixels[1, 0] < pixels[2, 0] < pixels[3, 0]
    assert pixels[0, 1] < pixels[1, 1]   # the high end keys above the low middle ones


def test_orbit_keeps_distance_and_target_zoom_and_pan_move_as_expected():
    camera = OrbitCamera()
    camera.frame(np.array([[0, 0, 0], [1, 1, 1.0]]), 1.0)
    eye_before, distance = camera.eye(), camera.distance
    camera.orbit(100, 40)
    assert np.linalg.norm(camera.eye() - camera.target) == pytest.approx(distance)
    assert not np.allclose(camera.eye(), eye_before)
    camera.orbit(0, 10_000)
    assert camera.elevation == 89.0            # clamped short of the pole
    camera.zoom(2)
    assert camera.distance == pytest.approx(distance * 0.81)
    before = camera.target.copy()
    camera.pan(10, 0, 500)
    moved = camera.target - before
    assert abs(moved @ camera.direction()) < 1e-12 and np.linalg.norm(moved) > 0


def test_home_restores_the_default_direction_and_frames_the_points_again():
    points = np.array([[0, 0, 0], [1, 1, 1.0]])
    framed = OrbitCamera()
    framed.frame(points, 1.0)
    camera = OrbitCamera()
    camera.orbit(100, 40)
    camera.zoom(3)
    camera.pan(10, 5, 500)
    camera.home(points, 1.0)
    assert (camera.azimuth, camera.elevation) == (DEFAULT_AZIMUTH, DEFAULT_ELEVATION)
    assert np.allclose(camera.target, framed.target) and camera.distance == pytest.approx(framed.distance)
