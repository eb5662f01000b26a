"""Keyframe files: an :class:`~glinterp.Interpolator`'s keys and settings as JSON.

Schema (version 2); every field is required and no other is allowed::

    {
      "format": "glinterp-keyframes",
      "version": 2,
      "method": "natural",              # one of glinterp.METHODS
      "tension": 0.0,                   # cardinal tension (a number)
      "W": [[1.0, 0.0, 0.0], ...],      # 3x3 projection metric, row-major
      "interpolate_inverse": false,
      "closed": false,                  # a closed loop (Interpolator closed=)
      "period": null,                   # or the time a closed loop with times closes
      "keys": [                         # K keys, each 4x4 row-major (math convention,
        [[1.0, 0.0, 0.0, 4.0],          # column vectors: the last column is the
         [0.0, 1.0, 0.0, 0.0],          # translation), rigid to 1e-6
         [0.0, 0.0, 1.0, 5.5],
         [0.0, 0.0, 0.0, 1.0]], ...],
      "times": null,                    # or K strictly increasing key times
      "from_look_at": [false, ...]      # K flags: which keys came from IgluLookAt
    }

Version 1 files, written before closed loops, have no ``period`` field (it
is read as null) and are still read; files are always written as version 2.

Numbers are written with ``repr`` precision (the shortest decimal that reads
back as the same float64), so ``load(save(interp))`` reproduces the keys, the
times and the settings bit for bit, and therefore the same samples. Loading is
strict and safe: plain :func:`json.loads` (no pickle, no eval), NaN/Infinity
and duplicate names rejected, and every problem a
:class:`~glinterp.GlinterpError` naming the file, the field and the key index.
"""

import json
import numbers
import os
import pathlib
import re

import numpy as np

from .errors import GlinterpError
from .files import output_path, write_atomically
from .interpolator import Interpolator

__all__ = ["save", "load", "dumps", "loads", "FORMAT", "VERSION"]

FORMAT = "glinterp-keyframes"
VERSION = 2
FIELDS = ("format", "version", "method", "tension", "W", "interpolate_inverse", "closed", "period",
          "keys", "times", "from_look_at")
# The fields of each version this module reads.
_VERSION_FIELDS = {1: tuple(name for name in FIELDS if name != "period"), 2: FIELDS}


def dumps(interp: Interpolator) -> str:
    """The keyframe-file text of ``interp`` (see the module docstring for the schema).

    Parameters
    ----------
    interp : Interpolator

    Returns
    -------
    str
        JSON, one matrix row per line.

    Raises
    ------
    TypeError
        ``interp`` is not an :class:`~glinterp.Interpolator`.

    Examples
    --------
    >>> import glinterp
    >>> dumps(glinterp.paper_interpolator()).splitlines()[1:4]
    ['  "format": "glinterp-keyframes",', '  "version": 2,', '  "method": "natural",']
    """
    if not isinstance(interp, Interpolator):
        raise TypeError(f"interp must be a glinterp.Interpolator, got {type(interp).__name__} {interp!r}")
    key_times = interp.key_times
    document = {
        "format": FORMAT,
        "version": VERSION,
        "method": interp.method,
        "tension": float(interp.tension),
        "W": interp.W.tolist(),
        "interpolate_inverse": bool(interp.interpolate_inverse),
        "closed": bool(interp.closed),
        "period": interp.period,
        "keys": interp.keys.tolist(),
        "times": None if key_times is None else key_times.tolist(),
        "from_look_at": [bool(flag) for flag in interp.from_look_at],
    }
    # json writes floats with repr(), which reads back exactly.
    text = json.dumps(document, indent=2, allow_nan=False)
    # One innermost list (a matrix row, the times, the flags) per line.
    return re.sub(r"\[\s+([^\[\]]*?)\s+\]", lambda m: "[" + " ".join(m.group(1).split()) + "]", text) + "\n"


def save(interp: Interpolator, path: "str | os.PathLike") -> pathlib.Path:
    """Write ``interp``'s keys and settings to the keyframe file ``path`` (atomically).

    Parameters
    ----------
    interp : Interpolator
    path : str or os.PathLike
        Conventionally ending in ``.json``; an existing file is replaced.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    TypeError
        ``interp`` is not an Interpolator, or ``path`` is not a str or path.
    GlinterpError
        The folder does not exist or cannot be written, or the settings are
        inconsistent (a closed loop's ``period`` not after its last key time, say):
        what :func:`load` would refuse is not written, and a file already at
        ``path`` stays as it was.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import glinterp
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "paper.json"
    >>> interp = glinterp.paper_interpolator()
    >>> bool((load(save(interp, path)).keys == interp.keys).all())
    True
    """
    text = dumps(interp)
    target = output_path(path, "path")
    try:    # the settings' setters check each alone; the file must be one load accepts
        _interpolator(json.loads(text))
    except GlinterpError as exc:
        raise GlinterpError(f"interp: cannot save {str(target)!r}: {exc}") from None
    write_atomically(target, text.encode("utf-8"), "path")
    return target


def load(path: "str | os.PathLike") -> Interpolator:
    """Read a keyframe file: a new :class:`~glinterp.Interpolator`.

    Parameters
    ----------
    path : str or os.PathLike

    Returns
    -------
    Interpolator

    Raises
    ------
    TypeError
        ``path`` is not a str or path.
    GlinterpError
        The file cannot be read, or is not a valid keyframe file: the message
        names the file, the field and, for keys, times and flags, the index.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import glinterp
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "orbit.json"
    >>> orbit = glinterp.Interpolator("geodesic", interpolate_inverse=True)
    >>> for eye in [(5, 0, 1), (0, 5, 1), (-5, 0, 1)]:
    ...     orbit.look_at(eye, (0, 0, 0), (0, 0, 1))
    >>> loaded = load(save(orbit, path))
    >>> loaded.method, loaded.is_view_path, len(loaded)
    ('geodesic', True, 3)
    """
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or os.PathLike, got {type(path).__name__} {path!r}")
    try:
        data = pathlib.Path(path).read_bytes()
    except OSError as exc:
        raise GlinterpError(f"path: cannot read {str(path)!r}: {exc.strerror}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise GlinterpError(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    return loads(text, source=str(path))


def loads(text: str, *, source: str = "<string>") -> Interpolator:
    """Parse keyframe-file text (see :func:`load`); ``source`` names it in errors.

    Examples
    --------
    >>> import glinterp
    >>> loads(dumps(glinterp.paper_interpolator("geodesic"))).method
    'geodesic'
    """
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    try:
        document = json.loads(text, parse_constant=_reject_constant, object_pairs_hook=_unique_names)
    except json.JSONDecodeError as exc:
        raise GlinterpError(f"{source}: malformed JSON at line {exc.lineno} column {exc.colno}: "
                            f"{exc.msg}") from None
    except GlinterpError as exc:
        raise GlinterpError(f"{source}: {exc}") from None
    except RecursionError:
        raise GlinterpError(f"{source}: malformed keyframe file: JSON nested too deeply to read") from None
    except ValueError as exc:           # e.g. an integer of more digits than Python converts
        raise GlinterpError(f"{source}: malformed keyframe file: {exc}") from None
    try:
        return _interpolator(document)
    except GlinterpError as exc:
        raise GlinterpError(f"{source}: {exc}") from None


def _interpolator(document):
    version = _version(document)
    _check_fields(document, _VERSION_FIELDS[version])
    if document["format"] != FORMAT:
        raise GlinterpError(f"format must be {FORMAT!r}, got {document['format']!r}")
    method = document["method"]
    if not isinstance(method, str):
        raise GlinterpError(f"method must be a string, got {method!r}")
    tension = _number(document["tension"], "tension")
    W = _matrix(document["W"], "W", 3)
    interpolate_inverse = _bool(document["interpolate_inverse"], "interpolate_inverse")
    closed = _bool(document["closed"], "closed")
    period = document.get("period")
    period = None if period is None else _number(period, "period")
    settings = dict(W=W, tension=tension, interpolate_inverse=interpolate_inverse, closed=closed, period=period)
    keys = document["keys"]
    if not isinstance(keys, list):
        raise GlinterpError(f"keys must be a list of 4x4 matrices, got {type(keys).__name__}")
    keys = [_matrix(key, f"keys[{k}]", 4) for k, key in enumerate(keys)]
    times = _times(document["times"], len(keys))
    flags = _flags(document["from_look_at"], len(keys))
    if not keys:
        return Interpolator(method, **settings)
    return Interpolator(method, keys=np.array(keys), times=times, from_look_at=flags, **settings)


def _version(document):
    if not isinstance(document, dict):
        raise GlinterpError(f"the file must hold a JSON object, got {type(document).__name__}")
    if "version" not in document:
        raise GlinterpError("missing field(s) ['version']")
    version = document["version"]
    if isinstance(version, bool) or not isinstance(version, int):
        raise GlinterpError(f"version must be an integer, got {version!r}")
    if version not in _VERSION_FIELDS:
        raise GlinterpError(f"version {version} is not supported: this glinterp reads versions "
                            f"{', '.join(map(str, _VERSION_FIELDS))}")
    return version


def _check_fields(document, fields):
    unknown = [name for name in document if name not in fields]
    if unknown:
        raise GlinterpError(f"unknown field(s) {unknown}; the fields are {list(fields)}")
    missing = [name for name in fields if name not in document]
    if missing:
        raise GlinterpError(f"missing field(s) {missing}")


def _number(value, name):
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise GlinterpError(f"{name} must be a number, got {value!r}")
    try:
        value = float(value)
    except OverflowError:            # an integer beyond float64
        value = float("inf")
    if not np.isfinite(value):       # e.g. 1e400, which JSON reads as inf
        raise GlinterpError(f"{name} must be finite, got {value!r}")
    return value


def _bool(value, name):
    if not isinstance(value, bool):
        raise GlinterpError(f"{name} must be true or false, got {value!r}")
    return value


def _matrix(value, name, size):
    if not isinstance(value, list) or len(value) != size:
        raise GlinterpError(f"{name} must be a {size}x{size} matrix: a list of {size} rows, got {value!r:.80}")
    rows = []
    for i, row in enumerate(value):
        if not isinstance(row, list) or len(row) != size:
            raise GlinterpError(f"{name}[{i}] must be a row of {size} numbers, got {row!r:.80}")
        rows.append([_number(entry, f"{name}[{i}][{j}]") for j, entry in enumerate(row)])
    return rows


def _times(value, count):
    if value is None:
        return None
    if not isinstance(value, list) or len(value) != count:
        raise GlinterpError(f"times must be null or a list of {count} numbers (one per key), got {value!r:.80}")
    times = [_number(t, f"times[{k}]") for k, t in enumerate(value)]
    for k in range(1, count):
        if not times[k] > times[k - 1]:
            raise GlinterpError(f"times must be strictly increasing: times[{k}] = {times[k]!r} "
                                f"is not after times[{k - 1}] = {times[k - 1]!r}")
    return times


def _flags(value, count):
    if not isinstance(value, list) or len(value) != count:
        raise GlinterpError(f"from_look_at must be a list of {count} booleans (one per key), got {value!r:.80}")
    return [_bool(flag, f"from_look_at[{k}]") for k, flag in enumerate(value)]


def _reject_constant(name):
    raise GlinterpError(f"{name} is not a number JSON allows (numbers must be finite)")


def _unique_names(pairs):
    names = [name for name, _ in pairs]
    for name in names:
        if names.count(name) > 1:
            raise GlinterpError(f"field {name!r} appears more than once")
    return dict(pairs)
