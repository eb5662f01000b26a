"""A camera path next to the paper's cubes: press C in the viewer to fly it.

    glinterp view examples/scenes/camera_flythrough.py

Every key of ``camera`` comes from ``IgluLookAt``, so the viewer treats it as a
camera path: it draws the eye positions in blue with a small marker at each
key, and ``C`` flies the view along ``camera.IgluLookAt(t)``.
``interpolate_inverse=True`` interpolates the camera poses, keeping the eye on
a spline through the key eye positions.
"""

import glinterp

samples = 21

cubes = glinterp.paper_interpolator("natural")

camera = glinterp.Interpolator("natural", interpolate_inverse=True)
# eye, then the point looked at, then up: an arc from the left, over, to the right.
camera.IgluLookAt(9, -3, 4, 2, 2, 3, 0, 0, 1)
camera.IgluLookAt(9, 5, 8, 2, 2, 3, 0, 0, 1)
camera.IgluLookAt(4, 9, 6, 2, 2, 3, 0, 0, 1)
camera.IgluLookAt(-2, 9, 3, 2, 2, 3, 0, 0, 1)
