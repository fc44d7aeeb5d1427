"""Collision (convex pieces) and visual meshes written once to a content-addressed OBJ cache.

Visual meshes go through files too: ``createVisualShape(vertices=...)`` leaks about 4 MB per
call across ``resetSimulation`` in pybullet 3.2.7 (measured), while file-based shapes do not.

pybullet turns each ``o`` group of an OBJ file given to ``createCollisionShape(GEOM_MESH)`` into
one convex hull of a compound shape; that is how a waisted bottle keeps its waist. The cache
folder is ``$GRASPCHAIN_CACHE/meshes`` (default ``~/.cache/graspchain/meshes``); files are named
by the sha256 of their text and written atomically, so concurrent workers never see a partial
file. They are not fsynced (a procedural bottle of a dataset scene is a new 1 MB file, and two
fsyncs cost more than making it): instead every use compares the file with the text it should
hold and rewrites it when it differs, so a file a power cut left empty or short is repaired.

Texts are formatted one block at a time (one ``%`` pass per block of lines, the same text as
value by value); the face lines, which every bottle shares, are formatted once per process.
"""

from __future__ import annotations

import functools
import hashlib
import os
import tempfile
from pathlib import Path
from typing import Sequence

import numpy as np
import trimesh
from scipy.spatial import ConvexHull, QhullError

from graspchain.io import atomic_write_bytes


def cache_dir() -> Path:
    root = os.environ.get("GRASPCHAIN_CACHE")
    base = Path(root) if root else Path.home() / ".cache" / "graspchain"
    path = base / "meshes"
    try:
        path.mkdir(parents=True, exist_ok=True)
        if os.access(path, os.W_OK):
            return path
    except OSError:
        pass
    path = Path(tempfile.gettempdir()) / "graspchain-meshes"
    path.mkdir(parents=True, exist_ok=True)
    return path


def _rows(fmt: str, values: np.ndarray) -> str:
    """``fmt`` (a ``%`` format ending in a newline) applied to every row of ``values``: one
    C-level formatting pass, the same text as formatting row by row."""
    values = np.asarray(values)
    return (fmt * len(values)) % tuple(values.ravel().tolist())


def _cached(kind: str, text: str) -> str:
    """Path of ``text`` in the cache as ``{kind}-{sha256 prefix}.obj``; written when the file is
    missing or does not hold exactly ``text``."""
    data = text.encode()
    path = cache_dir() / f"{kind}-{hashlib.sha256(data).hexdigest()[:24]}.obj"
    try:
        with open(path, "rb") as fh:
            if fh.read(len(data) + 1) == data:
                return str(path)
    except OSError:
        pass
    atomic_write_bytes(path, data, sync=False)
    return str(path)


@functools.lru_cache(maxsize=8)
def _faces(indices: bytes, style: str) -> str:
    """The ``f`` lines of a visual OBJ (``style`` is the ``%d`` group of one corner, e.g.
    ``%d/%d/%d``) for 1-based int64 corner indices; meshes of one family share them (every
    bottle has the same rows and sections), so they are formatted once."""
    f = np.frombuffer(indices, dtype=np.int64).reshape(-1, 3)
    return _rows(f"f {style} {style} {style}\n", np.repeat(f, style.count("%d"), axis=1))


def convex_hull(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(vertices (k, 3), faces (m, 3))`` of the convex hull of ``points`` (n, 3), faces wound
    outwards: what ``trimesh.convex.convex_hull`` returns, computed without building a Trimesh
    (2.5x faster). When qhull fails or the winding comes out inconsistent, trimesh itself
    computes it (it then retries and repairs)."""
    points = np.asarray(points, dtype=np.float64)
    try:
        hull = ConvexHull(points, qhull_options=str(trimesh.convex.QHULL_DEFAULT))
    except QhullError:
        hull = None
    if hull is not None:
        used = np.sort(hull.vertices)  # hull vertices in input order
        remap = np.zeros(len(points), dtype=np.int64)
        remap[used] = np.arange(len(used))
        vertices, faces = points[used], remap[hull.simplices]
        tri = vertices[faces]
        cross = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        norm = np.sqrt((cross**2).sum(axis=1))
        keep = norm > 1e-12  # qhull returns zero-area faces
        faces, cross, norm = faces[keep], cross[keep], norm[keep]
        centers = vertices[faces].mean(axis=1)
        centroid = np.average(centers, weights=norm / 2, axis=0)
        backwards = np.einsum("ij,ij->i", cross / norm[:, None], centers - centroid) < 0
        faces[backwards] = faces[backwards][:, ::-1]
        edges = faces[:, [0, 1, 1, 2, 2, 0]].reshape(-1, 2)
        code = edges[:, 0] * len(vertices) + edges[:, 1]
        back = edges[:, 1] * len(vertices) + edges[:, 0]
        if len(np.unique(code)) == len(code) and np.isin(back, code).all():  # each edge once each way
            return vertices, faces
    mesh = trimesh.convex.convex_hull(points)
    return np.asarray(mesh.vertices), np.asarray(mesh.faces)


def convex_pieces_obj(pieces: Sequence[np.ndarray]) -> str:
    """Write the convex hulls of ``pieces`` (each an ``(n, 3)`` point array, metres, body frame)
    as one OBJ with one ``o`` group per piece; return its path."""
    parts: list[str] = []
    offset = 1
    for i, pts in enumerate(pieces):
        vertices, faces = convex_hull(pts)
        parts.append(f"o piece{i}\n")
        parts.append(_rows("v %.6f %.6f %.6f\n", vertices))
        parts.append(_rows("f %d %d %d\n", faces + offset))
        offset += len(vertices)
    return _cached("pieces", "".join(parts))


def visual_obj(vertices: np.ndarray, indices: np.ndarray, normals: np.ndarray | None = None,
               uvs: np.ndarray | None = None) -> str:
    """Write a triangle mesh (``vertices`` (n, 3) m, ``indices`` (3m,), optional per-vertex
    ``normals`` (n, 3) and texture ``uvs`` (n, 2)) as an OBJ for ``createVisualShape``; return
    its path."""
    parts = [_rows("v %.6f %.6f %.6f\n", np.asarray(vertices, dtype=float))]
    if uvs is not None:
        parts.append(_rows("vt %.5f %.5f\n", np.asarray(uvs, dtype=float)))
    if normals is not None:
        parts.append(_rows("vn %.5f %.5f %.5f\n", np.asarray(normals, dtype=float)))
    style = {(True, True): "%d/%d/%d", (False, True): "%d//%d", (True, False): "%d/%d", (False, False): "%d"}
    corners = (np.asarray(indices, dtype=np.int64).reshape(-1, 3) + 1).tobytes()
    parts.append(_faces(corners, style[uvs is not None, normals is not None]))
    return _cached("visual", "".join(parts))
