"""The paint grid: every facet of a part cut into small triangles, one thickness per cell.

Each facet polygon is fanned into triangles from its first vertex, and each triangle into
n^2 congruent sub-triangles (n = ceil(longest edge / cell_size)); a cell is one
sub-triangle, carried by its centroid, its area and its facet. On a cube face of 0.1 m at
1 mm this is 2 x 100^2 cells; on the 12 000-facet sphere of radius 5 cm (edges near 1.6 mm)
at 0.5 mm, about 16 cells a facet.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np

from polystab_drake.geometry import Polytope


@dc.dataclass(frozen=True)
class PaintGrid:
    """Cells over a part's facets (task frame)."""

    centers: np.ndarray  # (C, 3) cell centroids (m)
    areas: np.ndarray  # (C,) cell areas (m^2)
    facets: np.ndarray  # (C,) the facet of each cell
    triangles: np.ndarray  # (C, 3, 3) each cell's corners (m), for drawing
    cell_size: float  # the largest cell edge allowed (m)

    @property
    def num_cells(self) -> int:
        """C, the number of cells."""
        return len(self.areas)


def _Subdivide(corners: np.ndarray, n: int) -> np.ndarray:
    """(T, n^2, 3, 3): each triangle of `corners` (T, 3, 3) cut into n^2 sub-triangles."""
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    up = (i + j) <= n - 1
    down = (i + j) <= n - 2
    # Barycentric steps along AB and AC of each sub-triangle's corners: the upward
    # triangles (i, j), (i + 1, j), (i, j + 1) and the downward ones between them.
    corner = lambda di, dj: np.stack([i + di, j + dj], -1)  # noqa: E731
    upward = np.stack([corner(0, 0), corner(1, 0), corner(0, 1)], 2)[up]
    downward = np.stack([corner(1, 0), corner(1, 1), corner(0, 1)], 2)[down]
    steps = np.concatenate([upward, downward]).astype(float) / n  # (n^2, 3, 2)
    a = corners[:, 0]
    ab = corners[:, 1] - a
    ac = corners[:, 2] - a
    return (
        a[:, None, None, :]
        + steps[None, :, :, 0:1] * ab[:, None, None, :]
        + steps[None, :, :, 1:2] * ac[:, None, None, :]
    )


def MakePaintGrid(polytope: Polytope, cell_size: float) -> PaintGrid:
    """The cells of `polytope`'s facets, no edge longer than `cell_size` (m, > 0)."""
    if not cell_size > 0:
        raise ValueError(f"cell_size must be > 0, got {cell_size}")
    vertices = polytope.vertices
    corners, facets = [], []
    for facet in range(polytope.num_facets):
        polygon = polytope.facet_vertices(facet)
        for k in range(1, len(polygon) - 1):
            corners.append(vertices[[polygon[0], polygon[k], polygon[k + 1]]])
            facets.append(facet)
    corners = np.asarray(corners)  # (T, 3, 3)
    facets = np.asarray(facets, dtype=np.int64)
    edges = np.linalg.norm(corners - np.roll(corners, 1, axis=1), axis=2).max(axis=1)
    divisions = np.maximum(1, np.ceil(edges / cell_size - 1e-9)).astype(int)
    cells, cell_facets = [], []
    for n in np.unique(divisions):
        chosen = np.flatnonzero(divisions == n)
        pieces = _Subdivide(corners[chosen], int(n))  # (t, n^2, 3, 3)
        cells.append(pieces.reshape(-1, 3, 3))
        cell_facets.append(np.repeat(facets[chosen], int(n) ** 2))
    triangles = np.concatenate(cells)
    cell_facets = np.concatenate(cell_facets)
    order = np.argsort(cell_facets, kind="stable")  # cells grouped by facet
    triangles, cell_facets = triangles[order], cell_facets[order]
    areas = 0.5 * np.linalg.norm(
        np.cross(triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]), axis=1
    )
    return PaintGrid(
        centers=triangles.mean(axis=1),
        areas=areas,
        facets=cell_facets,
        triangles=triangles,
        cell_size=float(cell_size),
    )
