"""Read an OBJ or STL (ASCII or binary) mesh file: its vertex positions, or its triangles."""

from pathlib import Path
from typing import NamedTuple

import numpy as np

from polystab_drake.geometry.errors import PolytopeError

_STL_HEADER_BYTES = 84  # 80-byte header and a uint32 triangle count
_STL_TRIANGLE = np.dtype(
    [("normal", "<f4", (3,)), ("corners", "<f4", (3, 3)), ("attribute", "<u2")]
)


class TriangleMesh(NamedTuple):
    """Vertex positions (K x 3, float64) and triangles (T x 3 vertex indices, int64), as read.

    STL corners are shared by exact equality (the file repeats them per triangle); OBJ
    polygons are split into fans. Nothing is welded, checked or reoriented here
    (`mesh_part` does that)."""

    vertices: np.ndarray
    triangles: np.ndarray


def read_mesh(path: str | Path) -> TriangleMesh:
    """The vertices and triangles of an OBJ or STL file.

    Raises
    ------
    PolytopeError
        As `read_mesh_vertices`, and if the file holds no faces or a face names a vertex
        that does not exist.
    """
    path = Path(path)
    data, suffix = _read(path)
    try:
        if suffix == ".obj":
            vertices = _parse_text(data, "v")
            triangles = _parse_obj_faces(data, len(vertices))
        else:
            if _is_binary_stl(data):
                corners = np.frombuffer(data, _STL_TRIANGLE, offset=_STL_HEADER_BYTES)
                corners = corners["corners"].reshape(-1, 3).astype(np.float64)
            else:
                corners = _parse_text(data, "vertex")
            if len(corners) % 3:
                raise ValueError(f"{len(corners)} corners is not a whole number of triangles")
            vertices, inverse = np.unique(corners, axis=0, return_inverse=True)
            triangles = inverse.reshape(-1, 3).astype(np.int64)
    except (ValueError, UnicodeDecodeError) as error:
        raise PolytopeError(f"cannot read mesh {path}: {error}") from error
    if len(vertices) == 0:
        raise PolytopeError(f"cannot read mesh {path}: it holds no vertices")
    if len(triangles) == 0:
        raise PolytopeError(
            f"cannot read mesh {path}: it holds no faces (convex_hull: true takes the hull "
            "of its vertices)"
        )
    return TriangleMesh(vertices, triangles)


def _read(path: Path) -> tuple[bytes, str]:
    suffix = path.suffix.lower()
    if suffix not in (".obj", ".stl"):
        raise PolytopeError(f"cannot read mesh {path}: expected an .obj or .stl file")
    try:
        return path.read_bytes(), suffix
    except OSError as error:
        raise PolytopeError(f"cannot read mesh {path}: {error.strerror or error}") from error


def _parse_obj_faces(data: bytes, num_vertices: int) -> np.ndarray:
    """Rows ``f a b c ...`` (``a``, ``a/t``, ``a/t/n`` or ``a//n``; 1-based, negative counts
    back from the last vertex read so far), polygons split into fans from their first corner."""
    rows, seen = [], 0
    for number, line in enumerate(data.decode("utf-8").splitlines(), start=1):
        fields = line.split()
        if not fields:
            continue
        if fields[0] == "v":
            seen += 1
        elif fields[0] == "f":
            if len(fields) < 4:
                raise ValueError(f"line {number}: a face needs at least three corners")
            try:
                corners = [int(field.split("/")[0]) for field in fields[1:]]
            except ValueError as error:
                raise ValueError(f"line {number}: {error}") from error
            corners = [c - 1 if c > 0 else seen + c for c in corners]
            if any(not 0 <= c < num_vertices for c in corners):
                raise ValueError(f"line {number}: a face names a vertex that does not exist")
            rows.extend(
                [corners[0], corners[k], corners[k + 1]] for k in range(1, len(corners) - 1)
            )
    return np.array(rows, dtype=np.int64).reshape(-1, 3)


def read_mesh_vertices(path: str | Path) -> np.ndarray:
    """The vertex positions (K x 3) of an OBJ or STL file; faces are ignored.

    Raises
    ------
    PolytopeError
        If the file is missing or unreadable, has another extension, or holds no vertices.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".obj", ".stl"):
        raise PolytopeError(f"cannot read mesh {path}: expected an .obj or .stl file")
    try:
        data = path.read_bytes()
    except OSError as error:
        raise PolytopeError(f"cannot read mesh {path}: {error.strerror or error}") from error
    try:
        if suffix == ".obj":
            vertices = _parse_text(data, "v")
        elif _is_binary_stl(data):
            vertices = _parse_binary_stl(data)
        else:
            vertices = _parse_text(data, "vertex")
    except (ValueError, UnicodeDecodeError) as error:
        raise PolytopeError(f"cannot read mesh {path}: {error}") from error
    if len(vertices) == 0:
        raise PolytopeError(f"cannot read mesh {path}: it holds no vertices")
    return vertices


def _is_binary_stl(data: bytes) -> bool:
    if len(data) < _STL_HEADER_BYTES:
        return False
    count = int(np.frombuffer(data, "<u4", count=1, offset=80)[0])
    return len(data) == _STL_HEADER_BYTES + count * _STL_TRIANGLE.itemsize


def _parse_binary_stl(data: bytes) -> np.ndarray:
    triangles = np.frombuffer(data, _STL_TRIANGLE, offset=_STL_HEADER_BYTES)
    return triangles["corners"].reshape(-1, 3).astype(np.float64)


def _parse_text(data: bytes, keyword: str) -> np.ndarray:
    """Rows ``keyword x y z [...]`` of an OBJ (``v``) or ASCII STL (``vertex``) file."""
    rows = []
    for number, line in enumerate(data.decode("utf-8").splitlines(), start=1):
        fields = line.split()
        if fields and fields[0] == keyword:
            if len(fields) < 4:
                raise ValueError(f"line {number}: a vertex needs three coordinates")
            try:
                rows.append([float(field) for field in fields[1:4]])
            except ValueError as error:
                raise ValueError(f"line {number}: {error}") from error
    return np.array(rows, dtype=np.float64).reshape(-1, 3)
