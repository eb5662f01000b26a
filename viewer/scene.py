"""SCENE files: Python scripts that build Interpolators, or keyframe files,
loaded and re-loaded live.

A ``.py`` scene is executed with :func:`runpy.run_path` on a thread of its own
with a deadline (:data:`LOAD_TIMEOUT_SECONDS`), so a script that blocks never
freezes the caller: a load past its deadline is abandoned (the thread is left
to finish on its own, its result dropped) and reported. Every
:class:`glinterp.Interpolator` among the script's module globals is collected,
in definition order. Those whose keys all came from ``IgluLookAt`` are camera
paths; the others are drawn as cubes. A scene may also set ``samples = N``
(the sample count to start with) and ``cube_size = s`` (the cube edge).

A ``.json`` scene is a glinterp keyframe file (:mod:`glinterp.keyframes`):
one interpolator, read strictly, no code run.
"""

import os
import runpy
import sys
import threading
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import glinterp
from glinterp import keyframes

from .geometry import DEFAULT_SAMPLES, MAX_SAMPLES

__all__ = ["Scene", "SceneError", "SceneWatcher", "load_scene", "paper_scene", "scene_from_interpolators",
           "LOAD_TIMEOUT_SECONDS", "SCENE_SUFFIXES"]

LOAD_TIMEOUT_SECONDS = 10.0      # a scene script still running after this is abandoned
SCENE_SUFFIXES = (".py", ".json")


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


def load_scene(path, timeout=LOAD_TIMEOUT_SECONDS):
    """Load the SCENE file ``path``: run a ``.py`` script and collect its
    Interpolators, or read a ``.json`` keyframe file.

    Parameters
    ----------
    path : path-like
    timeout : float
        Seconds a script may run; past them it is abandoned and this raises.

    Raises
    ------
    SceneError
        If the file is missing, neither ``.py`` nor ``.json``, raises, does
        not finish within ``timeout``, or defines no Interpolator; for a
        keyframe file, the keyframe reader's message (field and key index).
    """
    path = _checked_path(path)
    if path.suffix.lower() == ".json":
        return _keyframe_scene(path)
    load = _ScriptLoad(path, time.monotonic())
    load.thread.join(timeout)
    return load.outcome(timeout)


def _checked_path(path):
    path = Path(path)
    if path.suffix.lower() not in SCENE_SUFFIXES:
        raise SceneError(f"scene {path} is neither a Python file nor a keyframe file: a SCENE is a .py "
                         "script that builds glinterp.Interpolator objects, or a .json keyframe file "
                         "(glinterp.keyframes.save)")
    if not path.is_file():
        raise SceneError(f"scene {path} does not exist" if not path.exists() else f"scene {path} is not a file")
    return path


def _keyframe_scene(path):
    try:
        interp = keyframes.load(path)
    except (glinterp.GlinterpError, TypeError) as exc:
        raise SceneError(f"keyframe file {exc}" if str(exc).startswith(str(path)) else
                         f"keyframe file {path}: {exc}") from None
    return scene_from_interpolators([interp], source=path)


def _run_script(path):
    try:
        namespace = runpy.run_path(str(path), run_name="__glinterp_scene__")
    except BaseException as exc:  # the user's code: report anything, even SystemExit
        raise SceneError(f"scene {path} raised {_describe(exc, path)}",
                         details="".join(traceback.format_exception(type(exc), exc, exc.__traceback__))) from None
    interpolators = [value for value in namespace.values() if isinstance(value, glinterp.Interpolator)]
    return scene_from_interpolators(interpolators, samples=namespace.get("samples"),
                                    cube_size=namespace.get("cube_size"), source=path)


class _ScriptLoad:
    """One run of a scene script on its own (daemon) thread; ``started`` on the caller's clock."""

    def __init__(self, path, started):
        self.path, self.started = path, started
        self.scene = self.error = None
        self.thread = threading.Thread(target=self._run, name=f"glinterp scene {path.name}", daemon=True)
        self.thread.start()

    def _run(self):
        try:
            self.scene = _run_script(self.path)
        except SceneError as exc:
            self.error = exc
        except BaseException as exc:   # a TypeError from scene_from_interpolators, ...
            self.error = SceneError(f"scene {self.path}: {type(exc).__name__}: {exc}")

    def outcome(self, timeout):
        """The scene; SceneError if the script failed or is still running."""
        if self.thread.is_alive():
            raise SceneError(f"scene {self.path} did not finish within {timeout:g} s (is it waiting or "
                             "looping?): its run was abandoned")
        if self.error is not None:
            raise self.error
        return self.scene


class SceneWatcher:
    """Re-loads a SCENE file when it is saved; a broken edit keeps the last good scene.

    A re-run of a ``.py`` scene happens on a thread of its own: :meth:`poll`
    never waits for it, and returns the new scene from the first poll after it
    finished. A run still going after ``timeout`` seconds is abandoned and
    reported; the next save starts a new one.

    Parameters
    ----------
    path : path-like
    interval : float
        Seconds between modification-time checks (0.25: 4 Hz).
    clock : callable
        Returns seconds; injectable for tests.
    stream : file
        Where a broken edit's traceback goes (stderr).
    timeout : float
        Seconds a scene script may run (the first load too).

    Attributes
    ----------
    scene : Scene
        The last good scene.
    problem : str or None
        Why the last reload failed (one line), None after a good one.
    """

    def __init__(self, path, interval=0.25, clock=time.monotonic, stream=None, timeout=LOAD_TIMEOUT_SECONDS):
        self.path = Path(path)
        self.interval = interval
        self.clock = clock
        self.stream = stream
        self.timeout = timeout
        self.problem = None
        self._pending = None
        self.scene = load_scene(self.path, timeout)     # the first load must succeed
        self._stamp = self._mtime()
        self._next_check = self.clock() + interval

    @property
    def loading(self):
        """True while a re-run of the scene script is going on."""
        return self._pending is not None

    def _mtime(self):
        try:
            stat = os.stat(self.path)
        except OSError:
            return None
        return (stat.st_mtime_ns, stat.st_size)

    def poll(self):
        """The new scene if the file changed and loads, else None (errors go to ``stream``)."""
        if self._pending is not None:
            return self._collect()
        now = self.clock()
        if now < self._next_check:
            return None
        self._next_check = now + self.interval
        stamp = self._mtime()
        if stamp == self._stamp:
            return None
        self._stamp = stamp
        try:
            path = _checked_path(self.path)
            if path.suffix.lower() == ".json":
                return self._loaded(_keyframe_scene(path))
        except SceneError as exc:
            return self._failed(exc)
        self._pending = _ScriptLoad(path, now)
        return self._collect()

    def _collect(self):
        load = self._pending
        if load.thread.is_alive() and self.clock() - load.started <= self.timeout:
            return None
        self._pending = None
        try:
            return self._loaded(load.outcome(self.timeout))
        except SceneError as exc:
            return self._failed(exc)

    def _loaded(self, scene):
        self.scene, self.problem = scene, None
        return scene

    def _failed(self, exc):
        stream = self.stream or sys.stderr
        if exc.details:
            stream.write(exc.details)
        stream.write(f"glinterp: {exc}; keeping the last good scene\n")
        stream.flush()
        self.problem = str(exc)
        return None


def _where(source):
    return f"scene {source}" if source else "the scene"


def _describe(exc, path):
    """``Type: message (line N)``, N the deepest line of the scene file itself."""
    line, message = None, exc
    if isinstance(exc, SyntaxError) and exc.filename and exc.lineno and _same_file(exc.filename, path):
        # str() would end in "(scene.py, line N)" too: the bare message, and the line once.
        line, message = exc.lineno, exc.msg
    for frame in traceback.extract_tb(exc.__traceback__):
        if _same_file(frame.filename, path):
            line = frame.lineno
    text = f"{type(exc).__name__}: {message}"
    return f"{text} (line {line})" if line else text


def _same_file(name, path):
    try:
        return Path(name).resolve() == path.resolve()
    except (OSError, ValueError):
        return False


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
