"""The triangles of a glTF 2.0 file (`.glb` or `.gltf`), node transforms applied, read with
pygltflib: Mitsuba reads OBJ and PLY but not glTF.

As scene-format.md says for `shape = "mesh"`: every triangle primitive reachable from the
default scene (or the first scene), each node's matrix or translation-rotation-scale applied.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pygltflib

from .scene import SceneError

_COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
_WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
_TRIANGLES = 4


def _accessor(g: pygltflib.GLTF2, blob: bytes, index: int) -> np.ndarray:
    a = g.accessors[index]
    view = g.bufferViews[a.bufferView]
    dtype = np.dtype(_COMPONENTS[a.componentType])
    width = _WIDTH[a.type]
    start = (view.byteOffset or 0) + (a.byteOffset or 0)
    stride = view.byteStride or dtype.itemsize * width
    if stride == dtype.itemsize * width:
        return np.frombuffer(blob, dtype, a.count * width, start).reshape(a.count, width)
    # Interleaved attributes: one row per element, `stride` bytes apart.
    return np.array([np.frombuffer(blob, dtype, width, start + k * stride) for k in range(a.count)])


def _quat_matrix(q) -> np.ndarray:
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def _node_matrix(node) -> np.ndarray:
    if node.matrix:
        return np.array(node.matrix, dtype=np.float64).reshape(4, 4).T  # glTF stores columns
    m = np.eye(4)
    s = np.array(node.scale or [1, 1, 1], dtype=np.float64)
    m[:3, :3] = _quat_matrix(node.rotation or [0, 0, 0, 1]) * s[None, :]
    m[:3, 3] = node.translation or [0, 0, 0]
    return m


def triangles(path: Path) -> np.ndarray:
    """The file's triangles in its own space, shape (n, 3, 3), metres."""
    try:
        g = pygltflib.GLTF2().load(str(path))
    except Exception as e:  # pygltflib raises whatever its JSON or file reading raised
        raise SceneError(f"{path}: not a glTF file ({e})") from e
    if g is None:
        raise SceneError(f"{path}: not a glTF file")
    blob = g.binary_blob()
    if blob is None and g.buffers:
        uri = g.buffers[0].uri
        blob = (path.parent / uri).read_bytes() if uri and not uri.startswith("data:") else g.get_data_from_buffer_uri(uri)
    scene = g.scenes[g.scene or 0]
    out: list[np.ndarray] = []

    def walk(index: int, parent: np.ndarray) -> None:
        node = g.nodes[index]
        m = parent @ _node_matrix(node)
        if node.mesh is not None:
            for prim in g.meshes[node.mesh].primitives:
                if (prim.mode if prim.mode is not None else _TRIANGLES) != _TRIANGLES:
                    continue
                p = _accessor(g, blob, prim.attributes.POSITION).astype(np.float64)
                p = p @ m[:3, :3].T + m[:3, 3]
                idx = _accessor(g, blob, prim.indices).reshape(-1) if prim.indices is not None else np.arange(len(p))
                out.append(p[idx.reshape(-1, 3)])
        for child in node.children or []:
            walk(child, m)

    for root in scene.nodes:
        walk(root, np.eye(4))
    if not out:
        raise SceneError(f"{path}: no triangles")
    return np.concatenate(out)
