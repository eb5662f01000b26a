"""glinterp: rigid-body keyframe interpolation with OpenGL-style calls.

Keys are placed with ``IglTranslated``/``IglRotated``/``IPushMatrix``/
``IgluLookAt`` (or as 4x4 matrices), interpolated element-wise in the ambient
matrix space (natural cubic, cardinal, Bezier) and projected back onto SE(3) by
an SVD under a metric W (Belta & Kumar 2002), or joined by SE(3) geodesics.

Modules, one concept each:

- :mod:`glinterp.lie`: ``hat``, ``vee``, ``so3_exp``/``so3_log``, ``se3_exp``/``se3_log``,
  ``compose``, ``inverse``, ``between``
- :mod:`glinterp.projection`: ``project_so3``, ``project_se3``
- :mod:`glinterp.splines`: the ambient splines (natural, cardinal, Bezier)
- :mod:`glinterp.geodesic`: the piecewise SE(3) geodesic
- :mod:`glinterp.constant`: the constant curve of a single key
- :mod:`glinterp.piecewise`: segment look-up shared by every curve
- :mod:`glinterp.sampling`: the fast chunked writer (evaluate, project, lay out)
- :mod:`glinterp.backends`: ``backend()``, the numba kernels (:mod:`glinterp.kernels`,
  the ``fast`` extra) or the numpy path; :mod:`glinterp.parallel`: ``workers=``
- :mod:`glinterp.glmatrix`: OpenGL/GLU matrices, column-major conversion
- :mod:`glinterp.interpolator`: the :class:`Interpolator`
- :mod:`glinterp.motion`: velocities, accelerations, the cost functional (:class:`Cost`)
- :mod:`glinterp.singular_set`: where a projection is near its singular set (:class:`SingularInterval`)
- :mod:`glinterp.min_acceleration`: the minimum-acceleration curve (method ``min_acceleration``)
- :mod:`glinterp.paper`: the paper's example keyframes
- :mod:`glinterp.gl`: module-level drop-in calls on a current interpolator, for
  PyOpenGL-style programs (import it explicitly: ``from glinterp.gl import *``)
- :mod:`glinterp.errors`: :class:`GlinterpError`, :class:`SingularSetError`,
  :class:`CostConvergenceError`, :class:`ProjectionWarning`
- :mod:`glinterp.keyframes`: keyframe files (JSON), also as ``Interpolator.save``/``load``
- :mod:`glinterp.gltf`: :func:`export_gltf` (needs the ``gltf`` extra when called)
"""

from .backends import backend
from .errors import CostConvergenceError, GlinterpError, ProjectionWarning, SingularSetError
from .glmatrix import from_gl, look_at, rotation, to_gl, translation
from .gltf import export_gltf
from .interpolator import METHODS, Interpolator
from .motion import Cost
from .singular_set import SingularInterval
from .lie import between, compose, hat, inverse, se3_exp, se3_log, so3_exp, so3_log, vee
from .paper import PAPER_KEYS, PAPER_MATRICES, paper_interpolator
from .projection import project_se3, project_so3
from . import keyframes

__version__ = "0.1.0"

__all__ = [
    "Interpolator", "METHODS", "Cost", "SingularInterval",
    "hat", "vee", "so3_exp", "so3_log", "se3_exp", "se3_log", "compose", "inverse", "between",
    "project_so3", "project_se3",
    "translation", "rotation", "look_at", "to_gl", "from_gl",
    "PAPER_KEYS", "PAPER_MATRICES", "paper_interpolator",
    "GlinterpError", "SingularSetError", "CostConvergenceError", "ProjectionWarning",
    "export_gltf", "keyframes",
    "backend",
    "show",
]


def show(*interpolators: Interpolator, **options) -> None:
    """Open the live viewer on ``interpolators`` (see :func:`glinterp.viewer.show`).

    The viewer is imported only here, so ``import glinterp`` needs only numpy
    and scipy; it needs the ``viewer`` extra (moderngl, glfw, pyrr, Pillow).

    Parameters
    ----------
    *interpolators : Interpolator
        The curves to show.
    **options
        Passed to :func:`glinterp.viewer.show`.

    Returns
    -------
    None

    Raises
    ------
    ImportError
        Without the ``viewer`` extra.

    Examples
    --------
    >>> import glinterp
    >>> callable(glinterp.show)          # opening a window is not run here
    True
    """
    from .viewer import show as viewer_show
    return viewer_show(*interpolators, **options)
