"""SCENE files: Python scripts that build Interpolators, run and re-run live.

A scene is executed with :func:`runpy.run_path`; every
:class:`glinterp.Interpolator` among its module globals is collected, in
definition order. Those whose keys all came from ``IgluLookAt`` are camera
paths; the others are drawn as cubes. A scene may also set ``samples = N``
(the sample count to start with) and ``cube_size = s`` (the cube edge).
"""

import os
import runpy
import sys
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import glinterp

from .geometry import DEFAULT_SAMPLES, MAX_SAMPLES

__all__ = ["Scene", "SceneError", "SceneWatcher", "load_scene", "paper_scene", "scene_from_interpolators"]


class SceneError(glinterp.GlinterpError):
    """A scene that cannot be shown; ``str()`` is the one-line reason,
    ``details`` the full traceback of the scene's own error, if any."""

    def __init__(self, message, details=""):
        super().__init__(message)
        self.details = details


@dataclass
class Scene:
    """What a scene defines.

    Attributes
    ----------
    objects : list of Interpolator
        Drawn as red key cubes, black sample cubes and a path.
    camera_paths : list of Interpolator
        ``is_view_path`` interpolators: drawn as an eye path, flown with ``C``.
    samples : int or None
        The scene's preferred sample count.
    cube_size : float or None
        The scene's cube edge length, world units.
    source : Path or None
        The file it came from.
    """

    objects: list
    camera_paths: list = field(default_factory=list)
    samples: object = None
    cube_size: object = None
    source: object = None


def scene_from_interpolators(interpolators, samples=None, cube_size=None, source=None):
    """Sort Interpolators into objects and camera paths; at least one is needed.

    Raises
    ------
    TypeError
        If an item is not a :class:`glinterp.Interpolator`.
    SceneError
        If there is none, one has no keys, or ``samples``/``cube_size`` is bad.
    """
    unique = []
    for interp in interpolators:
        if not isinstance(interp, glinterp.Interpolator):
            raise TypeError(f"expected glinterp.Interpolator objects, got {type(interp).__name__} {interp!r}")
        if not any(interp is seen for seen in unique):
            unique.append(interp)
    if not unique:
        where = f"scene {source}" if source else "the scene"
        raise SceneError(f"{where} defines no glinterp.Interpolator: build one at module level, "
                         "e.g. interp = glinterp.Interpolator('natural') and key it with IPushMatrix()")
    for interp in unique:
        if len(interp.keys) == 0:
            raise SceneError(f"{_where(source)}: {interp!r} has no keys; add keys with IPushMatrix(), "
                             "IgluLookAt(...) or inputdata(M)")
    return Scene(objects=[i for i in unique if not i.is_view_path],
                 camera_paths=[i for i in unique if i.is_view_path],
                 samples=_optional_count(samples, "samples", source),
                 cube_size=_optional_size(cube_size, source),
                 source=source)


def paper_scene():
    """The paper's example (``glinterp.paper_interpolator()``), 11 samples as in its figures."""
    return scene_from_interpolators([glinterp.paper_interpolator()], samples=DEFAULT_SAMPLES)


def load_scene(path):
    """Run the SCENE file ``path`` and collect its Interpolators.

    Raises
    ------
    SceneError
        If the file is missing, not a ``.py`` file, raises, or defines no Interpolator.
    """
    path = Path(path)
    if path.suffix != ".py":
        raise SceneError(f"scene {path} is not a Python file: a SCENE is a .py script that builds "
                         "glinterp.Interpolator objects")
    if not path.is_file():
        raise SceneError(f"scene {path} does not exist" if not path.exists() else f"scene {path} is not a file")
    try:
        namespace = runpy.run_path(str(path), run_name="__glinterp_scene__")
    except BaseException as exc:  # the user's code: report anything, even SystemExit
        if isinstance(exc, KeyboardInterrupt):
            raise
        raise SceneError(f"scene {path} raised {_describe(exc, path)}",
                         details="".join(traceback.format_exception(type(exc), exc, exc.__traceback__))) from None
    interpolators = [value for value in namespace.values() if isinstance(value, glinterp.Interpolator)]
    return scene_from_interpolators(interpolators, samples=namespace.get("samples"),
                                    cube_size=namespace.get("cube_size"), source=path)


class SceneWatcher:
    """Re-runs a SCENE file when it is saved; a broken edit keeps the last good scene.

    Parameters
    ----------
    path : path-like
    interval : float
        Seconds between modification-time checks (0.25: 4 Hz).
    clock : callable
        Returns seconds; injectable for tests.
    stream : file
        Where a broken edit's traceback goes (stderr).
    """

    def __init__(self, path, interval=0.25, clock=time.monotonic, stream=None):
        self.path = Path(path)
        self.interval = interval
        self.clock = clock
        self.stream = stream
        self.scene = load_scene(self.path)     # the first load must succeed
        self._stamp = self._mtime()
        self._next_check = self.clock() + interval

    def _mtime(self):
        try:
            stat = os.stat(self.path)
        except OSError:
            return None
        return (stat.st_mtime_ns, stat.st_size)

    def poll(self):
        """The new scene if the file changed and runs, else None (errors go to ``stream``)."""
        now = self.clock()
        if now < self._next_check:
            return None
        self._next_check = now + self.interval
        stamp = self._mtime()
        if stamp == self._stamp:
            return None
        self._stamp = stamp
        try:
            self.scene = load_scene(self.path)
        except SceneError as exc:
            stream = self.stream or sys.stderr
            if exc.details:
                stream.write(exc.details)
            stream.write(f"glinterp: {exc}; keeping the last good scene\n")
            stream.flush()
            return None
        return self.scene


def _where(source):
    return f"scene {source}" if source else "the scene"


def _describe(exc, path):
    """``Type: message (line N)``, N the deepest line of the scene file itself."""
    line = None
    if isinstance(exc, SyntaxError) and exc.lineno:
        line = exc.lineno
    for frame in traceback.extract_tb(exc.__traceback__):
        if Path(frame.filename).resolve() == path.resolve():
            line = frame.lineno
    text = f"{type(exc).__name__}: {exc}"
    return f"{text} (line {line})" if line else text


def _optional_count(value, name, source):
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or not 2 <= value <= MAX_SAMPLES:
        raise SceneError(f"{_where(source)}: {name} must be an integer 2 .. {MAX_SAMPLES:,}, got {value!r}")
    return value


def _optional_size(value, source):
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value < float("inf"):
        raise SceneError(f"{_where(source)}: cube_size must be a positive number, got {value!r}")
    return float(value)
