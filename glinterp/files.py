"""Output files: checked paths and atomic writes.

A file the library writes (a glTF scene, a keyframe file) is written to a
temporary file in the target's folder and renamed over the target only once
it is complete, so a failed or interrupted write never leaves a half-written
file, and an existing file is replaced in one step (``os.replace``).
"""

import os
import pathlib
import stat
import tempfile

from .errors import GlinterpError

__all__ = ["output_path", "write_atomically", "write_all_atomically", "replace_atomically"]


def output_path(file: "str | os.PathLike", name: str,
                suffixes: "tuple[str, ...] | None" = None) -> pathlib.Path:
    """``file`` as a :class:`pathlib.Path` to write, checked before any work is done.

    Parameters
    ----------
    file : str or os.PathLike
        Where to write.
    name : str
        The argument's name, for error messages.
    suffixes : tuple of str, optional
        The accepted suffixes (lower case, with the dot), compared case-insensitively.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    TypeError
        ``file`` is not a str or path.
    GlinterpError
        The suffix is not one of ``suffixes``, the folder does not exist or is
        not writable, or ``file`` is a folder.

    Examples
    --------
    >>> output_path("scene.glb", "file", (".glb", ".gltf")).suffix
    '.glb'
    """
    if not isinstance(file, (str, os.PathLike)):
        raise TypeError(f"{name} must be a str or os.PathLike, got {type(file).__name__} {file!r}")
    path = pathlib.Path(file)
    if suffixes is not None and path.suffix.lower() not in suffixes:
        raise GlinterpError(f"{name} must end in {' or '.join(suffixes)}, got {str(path)!r}")
    folder = path.parent
    if not folder.is_dir():
        raise GlinterpError(f"{name}: cannot write {str(path)!r}: folder {str(folder)!r} does not exist")
    if path.is_dir():
        raise GlinterpError(f"{name}: cannot write {str(path)!r}: it is a folder")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise GlinterpError(f"{name}: cannot write {str(path)!r}: folder {str(folder)!r} is not writable")
    return path


def write_atomically(path: pathlib.Path, data: bytes, name: str = "file") -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename.

    The file ends up as a plain ``open(path, "wb")`` would leave it: an existing
    file keeps its permissions, a symbolic link stays a link and its target is
    replaced, a new file gets ``0o666`` less the umask. On any failure the
    temporary file is removed and ``path`` is left as it was.

    Parameters
    ----------
    path : pathlib.Path
        The target, as returned by :func:`output_path`.
    data : bytes
        The whole content.
    name : str
        The argument's name, for error messages.

    Raises
    ------
    GlinterpError
        The operating system refused the write (the message says why).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.txt"
    >>> write_atomically(target, b"hello")
    >>> target.read_bytes()
    b'hello'
    """
    try:
        replace_atomically(path, data)
    except OSError as exc:
        raise GlinterpError(f"{name}: cannot write {str(path)!r}: {exc.strerror or exc}") from None


def replace_atomically(path: "str | os.PathLike", data: bytes) -> None:
    """:func:`write_atomically`, raising the operating system's :class:`OSError` as it is
    (for callers that word their own message from its ``errno``).

    Parameters
    ----------
    path : str or os.PathLike
        The target.
    data : bytes
        The whole content.

    Raises
    ------
    OSError
        The temporary file could not be made, written or renamed; ``path`` is then
        as it was, and the temporary file removed.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "out.bin"
    >>> target.write_bytes(b"old")
    3
    >>> replace_atomically(target, b"new")
    >>> target.read_bytes()
    b'new'
    """
    _rename_all([_staged(path, data)])


def write_all_atomically(files: "list[tuple[pathlib.Path, bytes]]", name: str = "file") -> None:
    """:func:`write_atomically` for several files at once: every file is written in full
    (to its temporary file) before the first is renamed into place, so a failure while
    writing, a full disk say, leaves every target as it was.

    Parameters
    ----------
    files : list of (pathlib.Path, bytes)
        The targets, as returned by :func:`output_path`, and their whole contents.
    name : str
        The argument's name, for error messages.

    Raises
    ------
    GlinterpError
        The operating system refused a write (the message names the file and says why).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> folder = pathlib.Path(tempfile.mkdtemp())
    >>> write_all_atomically([(folder / "a.txt", b"1"), (folder / "b.txt", b"2")])
    >>> sorted(p.read_text() for p in folder.iterdir())
    ['1', '2']
    """
    staged = []
    try:
        for path, data in files:
            try:
                staged.append(_staged(path, data))
            except OSError as exc:
                raise GlinterpError(f"{name}: cannot write {str(path)!r}: {exc.strerror or exc}") from None
    except BaseException:
        for temporary, _ in staged:
            os.unlink(temporary)
        raise
    try:
        _rename_all(staged)
    except OSError as exc:
        raise GlinterpError(f"{name}: cannot write {str(exc.filename)!r}: {exc.strerror or exc}") from None


def _staged(path, data):
    """``data`` in full in a new temporary file beside ``path``'s target (through
    symbolic links, as ``open`` goes), with the mode the target has or a new file
    would get; returns (temporary, target). On failure nothing is left behind."""
    target = pathlib.Path(os.path.realpath(path))
    try:
        mode = stat.S_IMODE(os.stat(target).st_mode)
    except FileNotFoundError:
        mode = 0o666 & ~_umask()
    handle, temporary = tempfile.mkstemp(dir=target.parent, prefix=f".{target.name}.", suffix=".tmp")
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
            stream.flush()
            os.fsync(stream.fileno())
        os.chmod(temporary, mode)
    except BaseException:
        os.unlink(temporary)
        raise
    return temporary, target


def _rename_all(staged):
    """Rename each staged temporary file over its target; on a failure the ones not yet
    renamed are removed (a rename in one folder does not fail for want of space)."""
    for index, (temporary, target) in enumerate(staged):
        try:
            os.replace(temporary, target)
        except BaseException as exc:
            for left, _ in staged[index:]:
                os.unlink(left)
            if isinstance(exc, OSError):    # named by the target, not by the temporary file
                raise OSError(exc.errno, exc.strerror, str(target)) from None
            raise


def _umask():
    # The umask can only be read by setting it; set it straight back.
    mask = os.umask(0o022)
    os.umask(mask)
    return mask
