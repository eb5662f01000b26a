"""The viewer's orbit camera, its matrices built with pyrr.

pyrr's ``matrix44`` functions return matrices for *row* vectors
(``v @ M``): the transpose of the column-vector matrices the rest of the
project uses (``M @ v``, ``M[:3, 3]`` the translation). Every pyrr result is
converted once, here, by :func:`from_pyrr`; nothing else touches pyrr's layout.
"""

import numpy as np

from .dependencies import require

matrix44 = require("pyrr.matrix44")

__all__ = ["OrbitCamera", "from_pyrr", "look_at_matrix", "perspective_matrix", "project_points"]

WORLD_UP = np.array([0.0, 0.0, 1.0])
# The paper's keys lie near the plane x + y = 4 with z up; seen from the +x+y
# side the first key (4, 0, 5.5) is on the left, as in its figures, and a
# slight elevation shows the dip of the curve and the rotations about x.
DEFAULT_AZIMUTH = 45.0
DEFAULT_ELEVATION = 25.0
DEFAULT_FOVY = 35.0
# Fraction of the half field of view the framed scene may fill.
FRAME_FILL = 0.9
# The eye stays at least this many scene radii in front of the nearest point.
MIN_STANDOFF = 0.5


def from_pyrr(matrix):
    """A pyrr (row-vector) 4x4 as a column-vector float64 4x4: its transpose."""
    return np.array(matrix, dtype=np.float64).reshape(4, 4).T.copy()


def look_at_matrix(eye, target, up):
    """GLU's ``gluLookAt`` view matrix (column vectors), through pyrr, shape (4, 4)."""
    eye, target, up = (np.asarray(v, float) for v in (eye, target, up))
    # pyrr normalises by sqrt(sum(v ** 2)), whose squares underflow below ~1e-154 (NaN
    # out for a target 1e-293 from the eye) and overflow above ~1e154: it gets the same
    # directions at unit scale.
    target = eye + _unit_scaled(target - eye)
    return from_pyrr(matrix44.create_look_at(eye, target, _unit_scaled(up)))


def _unit_scaled(v):
    """``v`` divided by its largest magnitude (unchanged if that is 0 or not finite)."""
    largest = np.abs(v).max()
    return v / largest if 0.0 < largest < np.inf else v


def perspective_matrix(fovy, aspect, near, far):
    """``gluPerspective(fovy, aspect, near, far)`` (column vectors), through pyrr, shape (4, 4)."""
    return from_pyrr(matrix44.create_perspective_projection(fovy, aspect, near, far))


def project_points(points, view_projection, size):
    """Pixel coordinates of world points, origin top left (as in a saved image).

    Parameters
    ----------
    points : array_like, shape (n, 3)
    view_projection : ndarray, shape (4, 4)
        Column-vector ``projection @ view``.
    size : (width, height)

    Returns
    -------
    ndarray, shape (n, 2)
        ``(column, row)`` in pixels.
    """
    points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
    clip = np.c_[points, np.ones(len(points))] @ view_projection.T
    ndc = clip[:, :2] / clip[:, 3:4]
    width, height = size
    return np.c_[(ndc[:, 0] + 1) * 0.5 * width, (1 - ndc[:, 1]) * 0.5 * height]


class OrbitCamera:
    """A camera orbiting a target point, z up: azimuth/elevation/distance.

    Parameters
    ----------
    fovy : float
        Vertical field of view in degrees.
    """

    def __init__(self, fovy=DEFAULT_FOVY):
        self.fovy = float(fovy)
        self.target = np.zeros(3)
        self.distance = 10.0
        self.azimuth = DEFAULT_AZIMUTH
        self.elevation = DEFAULT_ELEVATION
        self.scene_radius = 1.0

    # -- where the camera is ----------------------------------------------------

    def direction(self):
        """Unit vector from the target to the eye, shape (3,)."""
        azimuth, elevation = np.deg2rad(self.azimuth), np.deg2rad(self.elevation)
        return np.array([np.cos(elevation) * np.cos(azimuth),
                         np.cos(elevation) * np.sin(azimuth),
                         np.sin(elevation)])

    def eye(self):
        """The camera position, shape (3,)."""
        return self.target + self.distance * self.direction()

    def view_matrix(self):
        """World -> eye, column vectors, shape (4, 4)."""
        return look_at_matrix(self.eye(), self.target, WORLD_UP)

    def clip_range(self):
        """``(near, far)`` enclosing the framed scene from the current distance."""
        near = max(self.distance - 2.0 * self.scene_radius, 0.02 * self.distance, 1e-3)
        far = self.distance + 4.0 * self.scene_radius + 1.0
        return near, far

    def projection_matrix(self, aspect):
        """Eye -> clip, column vectors, shape (4, 4)."""
        return perspective_matrix(self.fovy, aspect, *self.clip_range())

    # -- framing ---------------------------------------------------------------

    def frame(self, points, aspect):
        """Aim at the bounding box of ``points`` and back off until all fit.

        Keeps the view direction. For a camera at ``target + d * direction``, a
        point at depth ``a`` along the direction and lateral offsets ``(x, y)``
        is inside the frustum when ``|x| <= (d - a) tan(fovx / 2)`` and
        ``|y| <= (d - a) tan(fovy / 2)``; the smallest such ``d`` over all
        points frames them exactly (times :data:`FRAME_FILL`), unless the eye
        would come closer than :data:`MIN_STANDOFF` scene radii to a point.

        Parameters
        ----------
        points : array_like, shape (n, 3)
            Everything that must be visible (e.g. the corners of every cube).
        aspect : float
            Width / height of the viewport.
        """
        points = np.asarray(points, dtype=np.float64).reshape(-1, 3)
        low, high = points.min(axis=0), points.max(axis=0)
        self.target = (low + high) / 2
        self.scene_radius = max(np.linalg.norm(points - self.target, axis=1).max(), 1e-6)
        view = look_at_matrix(self.target + self.direction(), self.target, WORLD_UP)
        local = (points - self.target) @ view[:3, :3].T   # side, up, -direction
        tan_y = np.tan(np.deg2rad(self.fovy) / 2) * FRAME_FILL
        tan_x = tan_y * aspect
        along = local[:, 2]    # towards the eye (the third row of the view is -forward)
        needed = along + np.maximum(np.abs(local[:, 0]) / tan_x, np.abs(local[:, 1]) / tan_y)
        # Points lined up along the view direction need no lateral room but must
        # stay in front of the near plane: keep a standoff from the nearest one.
        standoff = along.max() + MIN_STANDOFF * self.scene_radius
        self.distance = float(max(needed.max(), standoff, 1e-3))

    def home(self, points, aspect):
        """The default view direction, framing ``points`` (the viewer's R key)."""
        self.azimuth, self.elevation = DEFAULT_AZIMUTH, DEFAULT_ELEVATION
        self.frame(points, aspect)

    # -- mouse -----------------------------------------------------------------

    def orbit(self, dx, dy):
        """Turn by a mouse drag of ``(dx, dy)`` pixels (0.3 degrees per pixel)."""
        self.azimuth = (self.azimuth - 0.3 * dx) % 360.0
        # Stop short of the poles, where the z-up look-at is undefined.
        self.elevation = float(np.clip(self.elevation + 0.3 * dy, -89.0, 89.0))

    def pan(self, dx, dy, viewport_height):
        """Slide the target so the scene follows a drag of ``(dx, dy)`` pixels."""
        view = self.view_matrix()
        side, up = view[0, :3], view[1, :3]
        world_per_pixel = 2 * self.distance * np.tan(np.deg2rad(self.fovy) / 2) / max(viewport_height, 1)
        self.target = self.target + world_per_pixel * (-dx * side + dy * up)

    def zoom(self, steps):
        """Move closer (``steps`` > 0) or away, 10 % per wheel step."""
        self.distance = float(np.clip(self.distance * 0.9 ** steps, 1e-3, 1e6))
