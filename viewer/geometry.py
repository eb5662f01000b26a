"""What the renderer draws, computed on the CPU from a scene and the settings.

Sampling is the expensive part (one SVD per sample), so a :class:`Geometry`
is built once per change of scene, method, sample count or tension and then
uploaded with one buffer write per kind of object.
"""

import dataclasses
import math
import numbers
from dataclasses import dataclass

import numpy as np

import glinterp

__all__ = ["DEFAULT_SAMPLES", "MAX_SAMPLES", "Geometry", "Settings", "build_geometry", "cube_corners"]

DEFAULT_SAMPLES = 11                # samples per curve, as in the paper's figures
MAX_SAMPLES = 1_000_000             # per curve: beyond, the window stops being interactive

DEFAULT_CUBE_SIZE_FRACTION = 0.075  # of the key positions' bounding-box diagonal
FALLBACK_CUBE_SIZE = 0.6            # a scene whose keys all sit at one point
CAMERA_MARKER_FRACTION = 0.5        # camera markers relative to the cubes
MIN_CAMERA_PATH_POINTS = 100        # eye paths are drawn smooth regardless of samples


@dataclass(frozen=True)
class Settings:
    """The user's choices; ``None`` keeps what each interpolator was built with.

    Parameters
    ----------
    samples : int
        Samples per curve, 2 .. :data:`MAX_SAMPLES`.
    method : str, optional
        One of ``glinterp.METHODS``, for every curve.
    tension : float, optional
        The cardinal tension, for every curve.

    Raises
    ------
    TypeError
        If a setting has the wrong type (a string for a number, a bool).
    glinterp.GlinterpError
        If a setting has a bad value.
    """

    samples: int = DEFAULT_SAMPLES
    method: object = None
    tension: object = None

    def __post_init__(self):
        samples = self.samples
        if isinstance(samples, bool) or not isinstance(samples, numbers.Integral):
            raise TypeError(f"samples must be an integer, got {type(samples).__name__} {samples!r}")
        if not 2 <= samples <= MAX_SAMPLES:
            raise glinterp.GlinterpError(f"samples must be 2 .. {MAX_SAMPLES:,}, got {samples}")
        object.__setattr__(self, "samples", int(samples))
        if self.method is not None:
            if not isinstance(self.method, str):
                raise TypeError(f"method must be a string, got {type(self.method).__name__} {self.method!r}")
            if self.method not in glinterp.METHODS:
                raise glinterp.GlinterpError(f"method must be one of {', '.join(glinterp.METHODS)}, "
                                             f"got {self.method!r}")
        if self.tension is not None:
            tension = self.tension
            if isinstance(tension, bool) or not isinstance(tension, numbers.Real):
                raise TypeError(f"tension must be a number, got {type(tension).__name__} {tension!r}")
            if not math.isfinite(tension):
                raise glinterp.GlinterpError(f"tension must be finite, got {tension!r}")
            object.__setattr__(self, "tension", float(tension))


@dataclass
class Geometry:
    """Arrays ready for upload (float32, column-major model matrices).

    Attributes
    ----------
    key_models : ndarray, shape (K, 16)
        Every object's keys (red cubes).
    sample_models : ndarray, shape (N, 16)
        ``getGLInterpolation(samples, float32)`` of every object, stacked (black cubes).
    paths : list of ndarray, shape (samples, 3)
        ``positions(samples)`` of each object (black polylines).
    eye_paths : list of ndarray, shape (m, 3)
        ``eye_positions(m)`` of each camera path, then a short sight line
        (2 points) from every camera-path key along its viewing direction.
    camera_markers : ndarray, shape (C, 16)
        Camera poses (inverse view matrices) at every camera-path key.
    cube_size : float
        Edge length of the cubes in world units.
    objects, camera_paths : list of Interpolator
        The interpolators with the settings applied (for the moving cube and the fly-through).
    notes : list of str
        Settings an interpolator could not take (e.g. cardinal with 3 keys): it keeps its own.
    refusals : list of (Interpolator, str)
        The same, per interpolator: the scene's own object and the library's reason.
    """

    key_models: np.ndarray
    sample_models: np.ndarray
    paths: list
    eye_paths: list
    camera_markers: np.ndarray
    cube_size: float
    objects: list
    camera_paths: list
    notes: list
    refusals: list = dataclasses.field(default_factory=list)

    def refusal(self, interp):
        """Why ``interp`` (one of :attr:`objects` / :attr:`camera_paths`) does not show
        the requested method, or None when it does."""
        return next((reason for refused, reason in self.refusals if refused is interp), None)

    def bounds_points(self):
        """Points that must stay in view: every cube's corners, every path vertex, shape (n, 3)."""
        centres = [m.reshape(-1, 4, 4)[:, 3, :3] for m in (self.key_models, self.sample_models,
                                                          self.camera_markers) if len(m)]
        pieces = [cube_corners(np.concatenate(centres), self.cube_size)] if centres else []
        pieces += [p.astype(np.float64) for p in self.paths + self.eye_paths]
        return np.concatenate(pieces)

    def moving_models(self, phase):
        """One model matrix per object at fraction ``phase`` in [0, 1] of its domain, shape (n, 16)."""
        models = []
        for interp in self.objects:
            start, end = interp.domain
            models.append(interp(start + float(phase) * (end - start)))
        return glinterp.to_gl(np.array(models).reshape(-1, 4, 4), dtype=np.float32)


def cube_corners(centres, size):
    """The corners of axis-aligned boxes of edge ``size * sqrt(3)`` around ``centres``.

    A rotated cube of edge ``size`` fits in its circumscribed sphere of radius
    ``size * sqrt(3) / 2``, hence inside such a box, whatever its rotation.

    Returns
    -------
    ndarray, shape (8 * len(centres), 3)
    """
    half = size * np.sqrt(3.0) / 2
    signs = np.array([[x, y, z] for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)], dtype=np.float64)
    return (np.asarray(centres, dtype=np.float64)[:, None, :] + half * signs).reshape(-1, 3)


def build_geometry(scene, settings):
    """Sample every interpolator of ``scene`` under ``settings``.

    Parameters
    ----------
    scene : glinterp.viewer.scene.Scene
    settings : Settings

    Returns
    -------
    Geometry

    Raises
    ------
    glinterp.GlinterpError
        If a curve cannot be built or sampled (the library's message says why).
    """
    notes, refusals = [], []
    objects = [_configured(i, settings, notes, refusals) for i in scene.objects]
    camera_paths = [_configured(i, settings, notes, refusals) for i in scene.camera_paths]
    n = settings.samples
    empty = np.zeros((0, 16), dtype=np.float32)
    key_models = [glinterp.to_gl(i.keys, dtype=np.float32) for i in objects]
    sample_models = [i.getGLInterpolation(n, dtype=np.float32) for i in objects]
    paths = [i.positions(n).astype(np.float32) for i in objects]
    eye_paths = [i.eye_positions(max(n, MIN_CAMERA_PATH_POINTS)).astype(np.float32) for i in camera_paths]
    poses = np.concatenate([np.linalg.inv(i.keys) for i in camera_paths]) if camera_paths else np.zeros((0, 4, 4))
    camera_markers = glinterp.to_gl(poses, dtype=np.float32)
    all_keys = np.concatenate(key_models) if key_models else empty
    # Size the cubes by the objects; camera eyes usually stand far off.
    cube_size = scene.cube_size or _default_cube_size(all_keys if len(all_keys) else camera_markers)
    # A short sight line from each key eye along its viewing direction (-z of the pose).
    eye_paths += [np.array([p[:3, 3], p[:3, 3] - 2.0 * cube_size * p[:3, 2]], dtype=np.float32) for p in poses]
    return Geometry(key_models=all_keys,
                    sample_models=np.concatenate(sample_models) if sample_models else empty,
                    paths=paths, eye_paths=eye_paths, camera_markers=camera_markers,
                    cube_size=cube_size, objects=objects, camera_paths=camera_paths, notes=notes,
                    refusals=refusals)


def _configured(interp, settings, notes, refusals):
    """A copy with the method/tension overrides applied.

    An interpolator that cannot take the method (cardinal with 3 keys) is noted
    and keeps its own settings; a tension the curve cannot take is the user's
    error and raises.
    """
    changes = {}
    if settings.method is not None and settings.method != interp.method:
        changes["method"] = settings.method
    if settings.tension is not None and settings.tension != interp.tension:
        changes["tension"] = settings.tension
    if not changes:
        return interp
    try:
        return _built(interp.copy(**changes))
    except glinterp.GlinterpError as exc:
        if "method" not in changes or _takes_method(interp, settings.method):
            raise
        notes.append(f"{interp!r} keeps method {interp.method!r}: {exc}")
        refusals.append((interp, str(exc)))
        return interp


def _takes_method(interp, method):
    try:
        _built(interp.copy(method=method))
    except glinterp.GlinterpError:
        return False
    return True


def _built(interp):
    interp.domain   # builds the curve: too few keys, or a tension that overflows, fail here
    return interp


def _default_cube_size(models):
    centres = models.reshape(-1, 4, 4)[:, 3, :3]
    if len(centres) < 2:
        return FALLBACK_CUBE_SIZE
    diagonal = float(np.linalg.norm(centres.max(axis=0) - centres.min(axis=0)))
    return DEFAULT_CUBE_SIZE_FRACTION * diagonal if diagonal > 1e-9 else FALLBACK_CUBE_SIZE
