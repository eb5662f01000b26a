"""The paper's figures (Garpestad 2009, section 12), keyed with the GL-style calls.

    glinterp view examples/scenes/paper.py      # edit and save: the window follows

Four red key cubes rotated about x by 0, 120, 240, 360 degrees; 11 samples; W = I.
"""

import glinterp

samples = 11

cube = glinterp.Interpolator("natural")
for angle, position in [(0, (4, 0, 5.5)), (120, (2, 1, 1.5)), (240, (1, 2, 1.5)), (360, (0, 4, 5.5))]:
    cube.ILoadIdentity()
    cube.IglTranslated(*position)
    cube.IglRotated(angle, 1, 0, 0)
    cube.IPushMatrix()
