"""A closed camera orbit round the paper's cubes, and a cube circling on a loop.

    glinterp view examples/scenes/closed_orbit.py        # C flies the orbit

``closed=True`` makes each curve a loop: it comes back to its first key as
smoothly as it passes every other one (the natural spline is periodic, C2 at
the seam), so playing it over and over never jerks at the join. The six
camera keys are only 60 degrees apart, yet the eye stays within 0.5 percent
of the 12-unit circle all the way round, including between the last key and
the first.
"""

import math

import glinterp

samples = 33
cube_size = 0.4

cubes = glinterp.paper_interpolator("natural")

# A loop of a cube, eight keys round a circle of radius 5 above the paper's
# cubes, each turned to face along the circle: no kink at the first key.
ring = glinterp.Interpolator("natural", closed=True)
for k in range(8):
    angle = 360.0 * k / 8
    ring.ILoadIdentity()
    ring.IglTranslated(2 + 5 * math.cos(math.radians(angle)), 2 + 5 * math.sin(math.radians(angle)), 8)
    ring.IglRotated(angle, 0, 0, 1)
    ring.IPushMatrix()

# The camera orbits the cubes' centre (2, 2, 3) at radius 12, 6 units up.
camera = glinterp.Interpolator("natural", closed=True, interpolate_inverse=True)
for k in range(6):
    angle = math.radians(360.0 * k / 6)
    camera.IgluLookAt(2 + 12 * math.cos(angle), 2 + 12 * math.sin(angle), 9, 2, 2, 3, 0, 0, 1)
