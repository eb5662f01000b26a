"""Files the viewer writes (PNG renders, GIF loops, plots, screenshots).

Each is encoded in memory first and then written through a temporary file and a
rename (:func:`glinterp.files.replace_atomically`), so a failed or interrupted
save (a full disk, a missing font, Ctrl-C) leaves a file already at the path
as it was, and never a truncated image.
"""

import io
import os
from typing import BinaryIO, Callable

from glinterp.files import replace_atomically

__all__ = ["write_encoded"]


def write_encoded(path: "str | os.PathLike", encode: Callable[[BinaryIO], object]) -> None:
    """Write the bytes that ``encode(stream)`` writes to ``stream`` to ``path``, atomically.

    Parameters
    ----------
    path : str or os.PathLike
    encode : callable
        Writes the whole file to the binary stream it is given, e.g.
        ``lambda stream: image.save(stream, format="PNG")``.

    Raises
    ------
    OSError
        The write or the rename failed; ``path`` is as it was.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> target = pathlib.Path(tempfile.mkdtemp()) / "note.txt"
    >>> write_encoded(target, lambda stream: stream.write(b"done"))
    >>> target.read_bytes()
    b'done'
    """
    buffer = io.BytesIO()
    encode(buffer)
    replace_atomically(path, buffer.getvalue())
