"""GLSL sources of the viewer, shipped as package data.

One loader, in the style of ``vispy/glsl/__init__.py``: the files sit next to
this module and are read through :mod:`importlib.resources`, so they are found
from a source checkout, an editable install and a plain ``pip install .``
(``pyproject.toml`` lists ``*.vert``/``*.frag``/``*.glsl`` as package data).
"""

from importlib import resources

__all__ = ["load"]


def load(name):
    """The source text of the shader file ``name`` (e.g. ``"cube.vert"``).

    Raises
    ------
    FileNotFoundError
        If no such shader ships with the package; the message lists those that do.
    """
    if not isinstance(name, str) or "/" in name or "\\" in name:
        raise ValueError(f"shader name must be a plain file name like 'cube.vert', got {name!r}")
    folder = resources.files(__name__)
    path = folder.joinpath(name)
    if not path.is_file():
        available = sorted(p.name for p in folder.iterdir() if p.name.endswith((".vert", ".frag", ".glsl")))
        raise FileNotFoundError(f"no shader {name!r} in package {__name__!r}; available: {', '.join(available)}")
    return path.read_text(encoding="utf-8")
