"""The cube drawn at every key and sample: one mesh for the viewer's draw calls
(glinterp/viewer/renderer.py) and the glTF export (glinterp/gltf.py)."""

import numpy as np

__all__ = ["cube_mesh"]


def cube_mesh(edge: float = 1.0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A cube of edge ``edge`` centred at the origin, with flat normals.

    Parameters
    ----------
    edge : float

    Returns
    -------
    positions : ndarray, shape (24, 3), float64
        Four corners per face, faces in the order -x, +x, -y, +y, -z, +z.
    normals : ndarray, shape (24, 3), float64
        The outward normal of each corner's face.
    indices : ndarray, shape (36,), uint16
        Two triangles per face, counter-clockwise seen from outside (the front
        faces of OpenGL and glTF).

    Examples
    --------
    >>> positions, normals, indices = cube_mesh(2.0)
    >>> positions[indices[:3]].tolist()
    [[-1.0, -1.0, -1.0], [-1.0, -1.0, 1.0], [-1.0, 1.0, 1.0]]
    >>> normals[indices[0]].tolist()
    [-1.0, 0.0, 0.0]
    """
    positions, normals, indices = [], [], []
    for axis in range(3):
        for sign in (-1.0, 1.0):
            normal = np.zeros(3)
            normal[axis] = sign
            u, v = np.zeros(3), np.zeros(3)
            u[(axis + 1) % 3], v[(axis + 2) % 3] = 1.0, 1.0
            if sign < 0:
                u, v = v, u         # keeps the winding counter-clockwise seen from outside
            base = len(positions)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                positions.append(0.5 * edge * (normal + a * u + b * v))
                normals.append(normal)
            indices += [base + i for i in (0, 1, 2, 0, 2, 3)]
    return np.array(positions), np.array(normals), np.array(indices, dtype=np.uint16)
