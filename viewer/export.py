"""What the viewer writes besides pictures: the shown motion as a glTF scene
(:func:`glinterp.gltf.export_gltf`) or as keyframe files
(:mod:`glinterp.keyframes`), for ``glinterp export`` and the window's W key.

A keyframe file holds one interpolator. With one interpolator OUT.json is
written; with several, one file each: ``OUT-0.json``, ``OUT-1.json`` ... in
the order the viewer lists them (the objects in the scene's order, then the
camera paths), the same numbering as the glTF nodes ``glinterp_object_0`` ...
"""

from pathlib import Path

import glinterp
from glinterp import keyframes
from glinterp.files import output_path, write_all_atomically

__all__ = ["EXPORT_SUFFIXES", "GLTF_SUFFIXES", "shown_interpolators", "keyframe_paths", "save_keyframes",
           "export_geometry"]

GLTF_SUFFIXES = (".glb", ".gltf")
EXPORT_SUFFIXES = (*GLTF_SUFFIXES, ".json")


def shown_interpolators(geometry):
    """The interpolators as drawn (the method and tension settings applied): objects, then camera paths."""
    return [*geometry.objects, *geometry.camera_paths]


def keyframe_paths(out, count):
    """``[out]`` for one interpolator, else ``out`` with ``-0``, ``-1`` ... before its suffix.

    Examples
    --------
    >>> [str(p) for p in keyframe_paths("motion.json", 2)]
    ['motion-0.json', 'motion-1.json']
    """
    out = Path(out)
    if count == 1:
        return [out]
    return [out.with_name(f"{out.stem}-{k}{out.suffix}") for k in range(count)]


def save_keyframes(interpolators, out):
    """Write each interpolator to its keyframe file (:func:`keyframe_paths`); returns the paths.

    Every path is checked before the first is written, and every file is written
    in full (to a temporary file) before the first is renamed into place, so a
    failure while writing leaves every file there as it was.

    Raises
    ------
    glinterp.GlinterpError
        A path cannot be written (its folder is missing or read-only, it is a folder).
    """
    paths = [output_path(path, "OUT") for path in keyframe_paths(out, len(interpolators))]
    texts = [keyframes.dumps(interp) for interp in interpolators]
    # All or none: every file is written before the first replaces its old version.
    write_all_atomically([(path, text.encode("utf-8")) for path, text in zip(paths, texts)], "OUT")
    return paths


def export_geometry(out, geometry, *, fps=60, duration=None):
    """Export what the viewer shows to ``out``: a ``.glb``/``.gltf`` scene whose cubes
    have the viewer's size, or keyframe files for ``.json``; returns the paths written.

    Raises
    ------
    glinterp.GlinterpError
        A suffix other than .glb/.gltf/.json, an unwritable path, or fps /
        duration not positive and finite (glTF).
    ImportError
        pygltflib is missing (``pip install 'glinterp[gltf]'``).
    """
    suffix = Path(out).suffix.lower()
    if suffix not in EXPORT_SUFFIXES:
        raise glinterp.GlinterpError(f"OUT must end in {', '.join(EXPORT_SUFFIXES)}, got {str(out)!r}")
    interpolators = shown_interpolators(geometry)
    if suffix == ".json":
        return save_keyframes(interpolators, out)
    from glinterp.gltf import export_gltf
    out = output_path(out, "OUT")     # the library checks it too, but names it "file"
    return [export_gltf(out, *interpolators, fps=fps, duration=duration, cube_size=geometry.cube_size)]
