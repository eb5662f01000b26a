"""glTF 2.0 export: interpolated motion as baked LINEAR animation (needs pygltflib).

:func:`export_gltf` writes one animated node per interpolator, so a motion
keyed in glinterp plays in Blender, three.js or a game engine:

- an object (keys placed with ``IPushMatrix``/``inputdata``) is a cube of edge
  ``cube_size`` with the viewer's dark material, its node carrying the
  interpolated pose ``interp(t)``;
- a camera path (every key from ``IgluLookAt``, ``interp.is_view_path``) is a
  perspective camera whose node carries the camera pose, the inverse of the
  interpolated view matrix; glTF cameras look down -Z, as OpenGL's do;
- with ``keys``, static red cubes at the keys (for a camera path, at the key
  camera poses); with ``polyline``, the path of the node's origin as a
  LINE_STRIP.

Animation: each node has a translation and a rotation channel with LINEAR
samplers, baked from the curve at ``n = ceil(duration * fps) + 1`` uniformly
spaced times ``s_j`` in [0, duration] seconds (spacing ``h = duration / (n - 1)
<= 1 / fps``), the curve's domain ``[t0, t1]`` mapped linearly onto
[0, duration]. Rotations are unit quaternions ``(x, y, z, w)``
(:func:`~glinterp.quaternion.rotation_to_quaternion`) kept on one hemisphere
(:func:`~glinterp.quaternion.continuous_quaternions`), so a player's slerp
between samples takes the short way.

Error between samples. A player interpolates the translation linearly and the
rotation by slerp. With ``p(s)`` the translation and ``phi(s) = log(R(s_j)^T
R(s))`` the rotation relative to the sample before ``s`` (both in seconds),
linear interpolation of a C2 function on an interval of length ``h`` is off by
at most ``h^2 / 8 max |f''|`` (the Peano kernel of the linear interpolant has
``integral |G| <= h^2 / 8``; for vectors, apply it under the norm). Slerp is
``R(s_j) exp(lambda phi(s_{j+1}))`` and the exponential of SO(3) is
1-Lipschitz (its curvature is non-negative), so::

    |p_player(s) - p(s)|      <= h^2 / 8 * max |p''(s)|
    angle(R_player(s), R(s))  <= h^2 / 8 * max |phi''(s)|

with the maxima over the interval; ``phi'' = omega' + O(h)``, the body
angular acceleration, and derivatives in seconds are those in the curve's
parameter times ``((t1 - t0) / duration)^2``. Every entry of a rotation matrix
is then off by at most that angle (``|R_a - R_b|_2 = 2 sin(angle / 2)``). This
needs ``f''`` bounded on the interval (natural, cardinal and Bezier curves;
the geodesic inside a segment, where the error is 0). Where the velocity jumps
(the geodesic's interior keys), the first-order form holds, from the speeds
``v`` and ``omega`` alone: ``|f(s) - lerp| <= 2 lambda (1 - lambda) h max |f'|
<= h / 2 max |f'|``, i.e. ``h v / 2`` and ``h omega / 2`` (times
``(angle/2) / sin(angle/2)``, ~1, for the rotation). At the sample times a
player reproduces the poses to float32 precision.
"""

import base64
import math
import numbers
import os
import pathlib

import numpy as np

from .cube import cube_mesh
from .errors import GlinterpError
from .files import output_path, write_atomically
from .interpolator import Interpolator
from .lie import inverse
from .quaternion import continuous_quaternions, rotation_to_quaternion

__all__ = ["export_gltf", "SAMPLE_COLOR", "KEY_COLOR", "PATH_COLOR", "CAMERA_YFOV_DEGREES"]

# The viewer's colours (linear RGB, as glTF's baseColorFactor).
SAMPLE_COLOR = (0.34, 0.34, 0.36)
KEY_COLOR = (0.86, 0.09, 0.07)
PATH_COLOR = (0.03, 0.03, 0.03)
#: Vertical field of view of exported cameras (the viewer's default).
CAMERA_YFOV_DEGREES = 35.0
# The viewer's default cube edge: this fraction of the key positions'
# bounding-box diagonal, or FALLBACK_CUBE_SIZE when the keys coincide.
CUBE_SIZE_FRACTION = 0.075
FALLBACK_CUBE_SIZE = 0.6
# Key cubes are a little larger, as in the viewer, so that a moving cube
# passing through a key does not z-fight with it.
KEY_CUBE_SCALE = 1.03
SUFFIXES = (".glb", ".gltf")
#: Most samples baked per curve (duration * fps): 10^7 poses are ~280 MB of glTF buffer.
MAX_SAMPLES = 10_000_000
# glTF stores every number as float32: larger magnitudes would be inf in the file.
_FLOAT32_MAX = float(np.finfo(np.float32).max)

_FLOAT, _UINT16 = 5126, 5123                    # glTF componentType
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_TRIANGLES, _LINE_STRIP = 4, 3


def export_gltf(file: "str | os.PathLike", *interpolators: Interpolator, fps: float = 60,
                duration: "float | None" = None, keys: bool = True, polyline: bool = True,
                cube_size: "float | None" = None) -> pathlib.Path:
    """Write the interpolators' motion as an animated glTF 2.0 scene.

    Parameters
    ----------
    file : str or os.PathLike
        Ends in ``.glb`` (binary glTF) or ``.gltf`` (JSON, the buffer embedded
        as base64). Written atomically: a temporary file in the same folder,
        renamed when complete; an existing file is replaced.
    *interpolators : Interpolator
        One animated node each (see the module docstring), all in one
        animation named ``"glinterp"``.
    fps : float
        Samples per second of the baked animation (at least; the spacing is
        ``duration / ceil(duration * fps)``).
    duration : float, optional
        Seconds over which each curve's domain plays. Default: 1 s per key
        segment of each curve (``K - 1`` segments; ``K - 3`` for cardinal,
        whose end keys only shape tangents).
    keys : bool
        Add static red cubes at the keys.
    polyline : bool
        Add each path (the sampled positions of the node) as a LINE_STRIP.
    cube_size : float, optional
        Edge of the cubes in world units. Default: the viewer's, 7.5% of the
        diagonal of the bounding box of the key positions (of the objects;
        of the key eyes if there are only camera paths), 0.6 if they coincide.

    Returns
    -------
    pathlib.Path
        The file written.

    Raises
    ------
    TypeError
        An argument of the wrong type: ``file`` not a path, an interpolator
        that is not an :class:`~glinterp.Interpolator`, a non-number ``fps``,
        ``duration`` or ``cube_size``, a non-bool ``keys`` or ``polyline``.
    GlinterpError
        No interpolators; ``fps``, ``duration`` or ``cube_size`` not positive
        and finite (``cube_size`` also at most 1e38, inside float32, as glTF
        stores it); ``duration * fps`` above :data:`MAX_SAMPLES` samples per
        curve, or sample times too close together to increase in float32; a
        curve whose translations leave the float32 range; a suffix other than
        .glb/.gltf; a folder that does not exist or cannot be written; an
        interpolator with too few keys for its method.
    ImportError
        pygltflib is not installed (``pip install glinterp[gltf]``).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> import glinterp
    >>> from glinterp.gltf import export_gltf
    >>> out = pathlib.Path(tempfile.mkdtemp()) / "paper.glb"
    >>> export_gltf(out, glinterp.paper_interpolator(), fps=30).stat().st_size > 0
    True
    """
    path = output_path(file, "file", SUFFIXES)
    interpolators = _checked_interpolators(interpolators)
    fps = _positive(fps, "fps")
    duration = None if duration is None else _positive(duration, "duration")
    keys, polyline = _flag(keys, "keys"), _flag(polyline, "polyline")
    # The cubes' corners and the camera planes are float32 in the file.
    cube_size = None if cube_size is None else _positive(cube_size, "cube_size", 1e38)
    try:
        import pygltflib
    except ImportError as exc:
        raise ImportError("export_gltf needs pygltflib: pip install 'glinterp[gltf]'") from exc

    tracks = [_baked_track(k, interp, fps, duration) for k, interp in enumerate(interpolators)]
    if cube_size is None:
        cube_size = _default_cube_size(tracks)
    builder = _SceneBuilder(pygltflib, cube_size, _scene_extent(tracks))
    for track in tracks:
        builder.add_track(track, keys=keys, polyline=polyline)
    write_atomically(path, builder.encode(binary=path.suffix.lower() == ".glb"), "file")
    return path


class _Track:
    """One interpolator's baked motion: node poses at the sample times."""

    def __init__(self, index, is_camera, seconds, poses, key_poses):
        self.index = index
        self.is_camera = is_camera
        self.seconds = seconds                      # (n,) float64
        self.translations = poses[:, :3, 3]         # (n, 3)
        self.rotations = poses[:, :3, :3]           # (n, 3, 3)
        self.key_poses = key_poses                  # (K, 4, 4)

    @property
    def name(self):
        return f"glinterp_{'camera' if self.is_camera else 'object'}_{self.index}"


def _baked_track(index, interp, fps, duration):
    try:
        start, end = interp.domain
    except GlinterpError as exc:
        raise GlinterpError(f"interpolators[{index}]: {exc}") from None
    if duration is None:
        duration = float(_segment_count(interp.times, start, end, closed=interp.closed))
    steps = _sample_count(duration, fps)
    seconds = np.linspace(0.0, duration, steps + 1)
    if not np.all(np.diff(seconds.astype(np.float32)) > 0.0):
        raise GlinterpError(f"duration {duration!r} s at fps {fps!r}: the {steps + 1} sample times are not "
                            "strictly increasing in float32, as glTF stores them (spacing "
                            f"{duration / steps:.3g} s): give a longer duration or a lower fps")
    t = np.clip(start + (seconds / duration) * (end - start), start, end)
    t[-1] = end
    poses, key_poses = interp(t), interp.keys
    if interp.is_view_path:
        # The camera's pose is the inverse of the view matrix.
        poses, key_poses = inverse(poses), inverse(key_poses)
    for what, values in (("poses", poses), ("keys", key_poses)):
        largest = float(np.abs(values[:, :3, 3]).max())
        if largest > _FLOAT32_MAX:
            raise GlinterpError(f"interpolators[{index}]: its {what} reach a translation of {largest:.3g}, "
                                f"beyond the float32 range ({_FLOAT32_MAX:.3g}) glTF stores: scale the keys down")
    return _Track(index, interp.is_view_path, seconds, poses, key_poses)


def _sample_count(duration, fps):
    """Sample intervals of one curve: ``ceil(duration * fps)``, at least 1, at most MAX_SAMPLES - 1."""
    product = duration * fps * (1.0 - 1e-12)
    if not product <= MAX_SAMPLES - 1:              # inf too
        raise GlinterpError(f"duration {duration!r} s at fps {fps!r} asks for {duration * fps + 1:.3g} samples "
                            f"per curve, more than the {MAX_SAMPLES:,} an export bakes: lower fps or duration")
    return max(1, math.ceil(product))


def _segment_count(knots, start, end, *, closed=False):
    """Key segments inside the domain (cardinal's outer keys lie outside it);
    a closed loop has one more, from its last key back to the first."""
    slack = 1e-12 * max(1.0, abs(start), abs(end))
    inside = np.count_nonzero((knots >= start - slack) & (knots <= end + slack))
    return max(inside - 1 + bool(closed), 1)


def _default_cube_size(tracks):
    objects = [t.key_poses[:, :3, 3] for t in tracks if not t.is_camera]
    centres = np.concatenate(objects or [t.key_poses[:, :3, 3] for t in tracks])
    diagonal = float(np.linalg.norm(centres.max(axis=0) - centres.min(axis=0)))
    return CUBE_SIZE_FRACTION * diagonal if diagonal > 1e-9 else FALLBACK_CUBE_SIZE


def _scene_extent(tracks):
    points = np.concatenate([t.translations for t in tracks] + [t.key_poses[:, :3, 3] for t in tracks])
    return max(float(np.linalg.norm(points.max(axis=0) - points.min(axis=0))), 1e-3)


class _SceneBuilder:
    """Accumulates glTF objects and one binary buffer, then encodes .glb or .gltf."""

    def __init__(self, gltf_module, cube_size, extent):
        self._g = gltf_module
        self._doc = gltf_module.GLTF2(
            asset=gltf_module.Asset(version="2.0", generator="glinterp"),
            scene=0, scenes=[gltf_module.Scene(name="glinterp", nodes=[])],
            animations=[gltf_module.Animation(name="glinterp", samplers=[], channels=[])])
        self._blob = bytearray()
        self._materials = {}
        self._meshes = {}
        self._cube_size = cube_size
        self._extent = extent

    # -- scene contents ------------------------------------------------

    def add_track(self, track, *, keys, polyline):
        g, doc = self._g, self._doc
        quaternions = continuous_quaternions(
            rotation_to_quaternion(track.rotations).astype(np.float32).astype(np.float64))
        node = g.Node(name=track.name, translation=_floats(track.translations[0]),
                      rotation=_floats(quaternions[0]))
        if track.is_camera:
            node.camera = self._camera(track.name)
        else:
            node.mesh = self._cube_mesh("sample", SAMPLE_COLOR, self._cube_size)
        node_index = self._add_node(node)
        times = self._accessor(track.seconds, "SCALAR", bounds=True)
        for path, values, kind in (("translation", track.translations, "VEC3"),
                                   ("rotation", quaternions, "VEC4")):
            sampler = len(doc.animations[0].samplers)
            doc.animations[0].samplers.append(g.AnimationSampler(
                input=times, output=self._accessor(values, kind), interpolation="LINEAR"))
            doc.animations[0].channels.append(g.AnimationChannel(
                sampler=sampler, target=g.AnimationChannelTarget(node=node_index, path=path)))
        if keys:
            mesh = self._cube_mesh("key", KEY_COLOR, self._cube_size * KEY_CUBE_SCALE)
            key_quaternions = rotation_to_quaternion(track.key_poses[:, :3, :3])
            for k, (pose, q) in enumerate(zip(track.key_poses, key_quaternions)):
                self._add_node(g.Node(name=f"{track.name}_key_{k}", mesh=mesh,
                                      translation=_floats(pose[:3, 3]), rotation=_floats(q)))
        if polyline:
            self._add_node(g.Node(name=f"{track.name}_path", mesh=self._line_mesh(track)))

    def _add_node(self, node):
        self._doc.nodes.append(node)
        index = len(self._doc.nodes) - 1
        self._doc.scenes[0].nodes.append(index)
        return index

    def _camera(self, name):
        self._doc.cameras.append(self._g.Camera(
            name=name, type="perspective",
            perspective=self._g.Perspective(yfov=math.radians(CAMERA_YFOV_DEGREES),
                                            znear=1e-3 * self._extent)))
        return len(self._doc.cameras) - 1

    def _material(self, role, color):
        if role not in self._materials:
            self._doc.materials.append(self._g.Material(
                name=role, pbrMetallicRoughness=self._g.PbrMetallicRoughness(
                    baseColorFactor=[*color, 1.0], metallicFactor=0.0, roughnessFactor=0.8)))
            self._materials[role] = len(self._doc.materials) - 1
        return self._materials[role]

    def _cube_mesh(self, role, color, edge):
        if role not in self._meshes:
            positions, normals, indices = cube_mesh(edge)
            primitive = self._g.Primitive(
                attributes=self._g.Attributes(
                    POSITION=self._accessor(positions, "VEC3", bounds=True, target=_ARRAY_BUFFER),
                    NORMAL=self._accessor(normals, "VEC3", target=_ARRAY_BUFFER)),
                indices=self._accessor(indices, "SCALAR", target=_ELEMENT_ARRAY_BUFFER),
                material=self._material(role, color), mode=_TRIANGLES)
            self._doc.meshes.append(self._g.Mesh(name=f"{role}_cube", primitives=[primitive]))
            self._meshes[role] = len(self._doc.meshes) - 1
        return self._meshes[role]

    def _line_mesh(self, track):
        primitive = self._g.Primitive(
            attributes=self._g.Attributes(POSITION=self._accessor(
                track.translations, "VEC3", bounds=True, target=_ARRAY_BUFFER)),
            material=self._material("path", PATH_COLOR), mode=_LINE_STRIP)
        self._doc.meshes.append(self._g.Mesh(name=f"{track.name}_path", primitives=[primitive]))
        return len(self._doc.meshes) - 1

    # -- binary data ---------------------------------------------------

    def _accessor(self, values, kind, *, bounds=False, target=None):
        """Append ``values`` (float32, or uint16 indices) as a bufferView and its accessor."""
        integer = np.issubdtype(np.asarray(values).dtype, np.integer)
        data = np.ascontiguousarray(values, dtype=np.uint16 if integer else np.float32)
        offset = len(self._blob)
        self._blob += data.tobytes()
        self._blob += bytes(-len(self._blob) % 4)       # keep every view 4-byte aligned
        self._doc.bufferViews.append(self._g.BufferView(
            buffer=0, byteOffset=offset, byteLength=data.nbytes, target=target))
        rows = data.reshape(len(data), -1)
        accessor = self._g.Accessor(
            bufferView=len(self._doc.bufferViews) - 1, byteOffset=0,
            componentType=_UINT16 if integer else _FLOAT, count=len(data), type=kind)
        if bounds:
            accessor.min = _floats(rows.min(axis=0))
            accessor.max = _floats(rows.max(axis=0))
        self._doc.accessors.append(accessor)
        return len(self._doc.accessors) - 1

    def encode(self, *, binary):
        """The whole file: GLB bytes, or glTF JSON with the buffer as a base64 data URI."""
        blob = bytes(self._blob)
        if binary:
            self._doc.buffers = [self._g.Buffer(byteLength=len(blob))]
            self._doc.set_binary_blob(blob)
            return b"".join(self._doc.save_to_bytes())
        uri = "data:application/octet-stream;base64," + base64.b64encode(blob).decode("ascii")
        self._doc.buffers = [self._g.Buffer(byteLength=len(blob), uri=uri)]
        return self._doc.gltf_to_json().encode("utf-8")


def _floats(values):
    return [float(v) for v in np.asarray(values, dtype=np.float32)]


def _checked_interpolators(interpolators):
    if not interpolators:
        raise GlinterpError("export_gltf needs at least one interpolator after file, got none")
    for k, interp in enumerate(interpolators):
        if not isinstance(interp, Interpolator):
            raise TypeError(f"interpolators[{k}] must be a glinterp.Interpolator, "
                            f"got {type(interp).__name__} {interp!r}")
    return interpolators


def _positive(value, name, limit=math.inf):
    """``value`` as a float in (0, ``limit``], or the error naming ``name``."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise TypeError(f"{name} must be a real number, got {type(value).__name__} {value!r}")
    try:
        number = float(value)
    except OverflowError:
        raise GlinterpError(f"{name} must be positive and finite, got an integer of "
                            f"{len(str(abs(value)))} digits, beyond float64") from None
    if not (math.isfinite(number) and number > 0.0):
        raise GlinterpError(f"{name} must be positive and finite, got {number!r}")
    if number > limit:
        raise GlinterpError(f"{name} must be at most {limit:.3g}, got {number!r}")
    return number


def _flag(value, name):
    if not isinstance(value, (bool, np.bool_)):
        raise TypeError(f"{name} must be True or False, got {type(value).__name__} {value!r}")
    return bool(value)
