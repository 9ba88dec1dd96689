"""A CAD part as it is: a triangle mesh, convex or not, closed (a solid) or open (a surface).

A closed mesh is a solid: its triangles, counter-clockwise seen from outside, bound the
material. An open mesh (a panel, a section, a bowl) is a surface with a front side, the side
its triangle normals face. Either way:

- Neighbouring triangles whose planes agree to ``merge_tolerance`` (unit normals component
  by component, offsets over the part's size: the rule of `hull.hull_polygons`) merge into
  one planar facet; a facet is a set of triangles, its polygon need not be convex.
- A ridge is the set of triangle edges between two facets. It is convex when the material
  (the back side) is locally convex there, concave when the next facet rises in front of
  the surface: with n_i, n_j the facets' normals and e the edge direction in facet i's
  counter-clockwise order, convex iff (n_i x n_j) . e >= -merge_tolerance |e| (a ridge
  flatter than the tolerance counts as convex).
- The signed distance is the distance to the nearest triangle, positive on the front side
  (outside a solid): the sign is that of (y - q) . N at the closest point q, N the
  angle-weighted pseudo-normal of the feature holding q (a triangle's normal, the sum of an
  edge's two triangle normals, the angle-weighted sum of a vertex's; Baerentzen and Aanaes,
  IEEE TVCG 11(3), 2005), which is exact for a closed manifold mesh. ``contains`` is
  signed distance <= tolerance (for a solid at tolerance 0, the same answer from the
  winding number along a ray).

Named errors (`PolytopeError`): degenerate triangles, non-manifold edges (three or more
triangles on one edge), inconsistently oriented neighbours, holes (boundary edges) in a mesh
used as a solid, a solid whose triangles face inward, and a solid of several shells that
overlap.

Queries go through a compiled tree of the triangles (`_mesh_kernels`: exact branch and
bound on axis-aligned and oriented boxes from a start grid, Ericson's point-triangle closest
point; containment of a solid by the winding number along a ray); `mesh_reference`'s
`BruteForceDistance` and `WindingNumbers` are the independent checks over every triangle.
"""

from pathlib import Path
from typing import NamedTuple

import numpy as np
from scipy.sparse import coo_array, csr_array
from scipy.sparse.csgraph import connected_components
from scipy.spatial import ConvexHull, QhullError, cKDTree

from polystab_drake.geometry import _mesh_kernels as kernels
from polystab_drake.geometry import graph, hull
from polystab_drake.geometry._locator_kernels import TIE_TOLERANCE
from polystab_drake.geometry.errors import PolytopeError, as_finite_array
from polystab_drake.geometry.locator import FreshPointSupply
from polystab_drake.geometry.mesh_io import read_mesh
from polystab_drake.geometry.mesh_reference import WindingNumbers

_FLOAT64 = np.dtype(np.float64)

_SORT_ABOVE = 512  # `QueryMany` orders more points than this by their start triangles

DEGENERATE_TOLERANCE = 1e-12
"""A triangle whose area is below this times the square of the part's size is degenerate."""


class NearestAnswer(NamedTuple):
    """Per point: nearest facet (N,), signed distance (N,), closest point (N, 3)."""

    facets: np.ndarray
    signed: np.ndarray
    closest: np.ndarray


def _FailMesh(name: str, message: str) -> None:
    raise PolytopeError(f"mesh {name}: {message}")


def Weld(vertices: np.ndarray, triangles: np.ndarray, tolerance: float):
    """Merge vertices closer than ``tolerance`` (CAD exporters split them at seams)."""
    pairs = cKDTree(vertices).query_pairs(tolerance, output_type="ndarray")
    if len(pairs) == 0:
        return vertices, triangles
    size = len(vertices)
    links = coo_array((np.ones(len(pairs)), (pairs[:, 0], pairs[:, 1])), shape=(size, size))
    _, label = connected_components(links, directed=False)
    _, first, new = np.unique(label, return_index=True, return_inverse=True)
    return vertices[first], new[triangles].astype(np.int64)


class MeshPart(FreshPointSupply):
    """A triangle-mesh part with planar facets, convex and concave ridges, and exact queries.

    Build one with `MeshPart.FromFile` or `MeshPart(vertices, triangles)`.

    Attributes (read-only)
    ----------------------
    vertices (K, 3), triangles (T, 3): the welded mesh, counter-clockwise from the front.
    is_solid: closed (a solid) or open (a surface with a front side).
    triangle_facet (T,): each triangle's facet; normals (M, 3), offsets (M,): facet planes
        (a_i y + b_i = 0, a_i towards the front); tangent_bases (M, 2, 3); facet_centroids
        (M, 3); facet_areas (M,).
    ridge_facets (R, 2): adjacent facet pairs (i < j), sorted; ridge_convex (R,) bool;
        ridge_midpoints (R, 3); adjacency (M, M) sparse facet graph.
    """

    def __init__(
        self,
        vertices: np.ndarray,
        triangles: np.ndarray,
        merge_tolerance: float = 1e-6,
        solid: bool = True,
        name: str = "part",
    ) -> None:
        vertices = as_finite_array(vertices, "vertices", (None, 3))
        triangles = np.ascontiguousarray(triangles, dtype=np.int64)
        if triangles.ndim != 2 or triangles.shape[1] != 3 or len(triangles) == 0:
            _FailMesh(name, f"triangles must have shape (T, 3), T >= 1, got {triangles.shape}")
        if triangles.min() < 0 or triangles.max() >= len(vertices):
            _FailMesh(name, "a triangle names a vertex that does not exist")
        size = float(np.linalg.norm(vertices.max(axis=0) - vertices.min(axis=0)))
        if size == 0.0:
            _FailMesh(name, "all its vertices are equal")
        vertices, triangles = Weld(vertices, triangles, 1e-9 * size)
        used = np.unique(triangles)
        new = np.full(len(vertices), -1, dtype=np.int64)
        new[used] = np.arange(len(used))
        vertices, triangles = vertices[used], new[triangles]
        self._name, self._size = name, size
        self._vertices, self._triangles = vertices, triangles

        a, b, c = (vertices[triangles[:, k]] for k in range(3))
        cross = np.cross(b - a, c - a)
        double_area = np.linalg.norm(cross, axis=1)
        degenerate = np.flatnonzero(double_area <= 2.0 * DEGENERATE_TOLERANCE * size**2)
        if len(degenerate):
            t = int(degenerate[0])
            _FailMesh(
                name,
                f"{len(degenerate)} degenerate triangles (zero area or repeated corners), "
                f"e.g. triangle {t} with corners {vertices[triangles[t]].tolist()}",
            )
        self._triangle_normals = cross / double_area[:, None]
        self._triangle_areas = 0.5 * double_area

        # Half-edge h = 3 t + k runs from corner k to corner k + 1 of triangle t.
        head = triangles.ravel()
        tail = triangles[:, [1, 2, 0]].ravel()
        lo, hi = np.minimum(head, tail), np.maximum(head, tail)
        key = lo * len(vertices) + hi
        order = np.argsort(key, kind="stable")
        sorted_key = key[order]
        starts = np.flatnonzero(np.concatenate([[True], sorted_key[1:] != sorted_key[:-1]]))
        counts = np.diff(np.concatenate([starts, [len(key)]]))
        if np.any(counts > 2):
            e = order[starts[np.argmax(counts > 2)]]
            _FailMesh(
                name,
                f"{int(np.sum(counts > 2))} non-manifold edges (three or more triangles on one "
                f"edge), e.g. the edge between {vertices[head[e]].tolist()} and "
                f"{vertices[tail[e]].tolist()}",
            )
        twin = np.full(len(key), -1, dtype=np.int64)
        paired = starts[counts == 2]
        first, second = order[paired], order[paired + 1]
        twin[first], twin[second] = second, first
        same_direction = head[first] == head[second]
        if np.any(same_direction):
            e = first[np.argmax(same_direction)]
            _FailMesh(
                name,
                f"{int(np.sum(same_direction))} edges join inconsistently oriented triangles "
                f"(both run the edge the same way), e.g. triangles {e // 3} and "
                f"{second[np.argmax(same_direction)] // 3}",
            )
        self._twin = twin
        boundary = twin < 0
        self._is_solid = not boundary.any()
        if solid and not self._is_solid:
            e = int(np.argmax(boundary))
            _FailMesh(
                name,
                f"has holes: {int(boundary.sum())} boundary edges (one triangle each), e.g. "
                f"the edge between {vertices[head[e]].tolist()} and "
                f"{vertices[tail[e]].tolist()}; a solid must be closed (solid: false takes "
                "it as an open surface)",
            )
        if self._is_solid:
            volume = float(np.sum(np.einsum("ij,ij->i", a, np.cross(b, c)))) / 6.0
            if volume <= 0.0:
                _FailMesh(name, f"its triangles face inward (enclosed volume {volume:.3g})")
            self._volume = volume
        else:
            self._volume = float("nan")

        # Facets: connected components of neighbours on one plane.
        triangle_offsets = -np.einsum("ij,ij->i", self._triangle_normals, a)
        h = np.flatnonzero(twin >= 0)
        t, u = h // 3, twin[h] // 3
        normal_gap = np.max(np.abs(self._triangle_normals[t] - self._triangle_normals[u]), axis=1)
        offset_gap = np.abs(triangle_offsets[t] - triangle_offsets[u]) / size
        same = (normal_gap <= merge_tolerance) & (offset_gap <= merge_tolerance)
        links = coo_array(
            (np.ones(int(same.sum())), (t[same], u[same])), shape=(len(triangles),) * 2
        )
        num_facets, label = connected_components(links, directed=False)
        label = label.astype(np.int64)  # int32 from scipy: the pair keys below would overflow
        self._triangle_facet = label
        area = self._triangle_areas
        weighted = np.stack(
            [
                np.bincount(label, area * self._triangle_normals[:, k], num_facets)
                for k in range(3)
            ],
            axis=1,
        )
        normals = weighted / np.linalg.norm(weighted, axis=1)[:, None]
        facet_area = np.bincount(label, area, num_facets)
        centroid = (a + b + c) / 3.0
        centroids = (
            np.stack([np.bincount(label, area * centroid[:, k], num_facets) for k in range(3)], 1)
            / facet_area[:, None]
        )
        self._normals = normals
        self._offsets = -np.einsum("ij,ij->i", normals, centroids)
        self._areas, self._centroids = facet_area, centroids
        self._tangent_bases = hull.tangent_bases(normals)

        # Ridges: half-edges between facets, grouped by facet pair.
        h = np.flatnonzero(twin >= 0)
        fi, fj = label[h // 3], label[twin[h] // 3]
        h, fi, fj = h[fi < fj], fi[fi < fj], fj[fi < fj]
        direction = vertices[tail[h]] - vertices[head[h]]
        turn = np.einsum("ij,ij->i", np.cross(normals[fi], normals[fj]), direction)
        pair = fi * num_facets + fj
        keys, ridge_of = np.unique(pair, return_inverse=True)
        self._ridge_facets = np.stack([keys // num_facets, keys % num_facets], axis=1)
        length = np.linalg.norm(direction, axis=1)
        # (n_i x n_j) . e = sin(angle) |e|: a ridge flatter than the merge tolerance (float32
        # rounding of a convex STL) counts as convex, not as a concave notch.
        self._ridge_convex = np.bincount(ridge_of, turn, len(keys)) >= -merge_tolerance * (
            np.bincount(ridge_of, length, len(keys))
        )
        middle = 0.5 * (vertices[tail[h]] + vertices[head[h]])
        self._ridge_midpoints = (
            np.stack(
                [np.bincount(ridge_of, length * middle[:, k], len(keys)) for k in range(3)], axis=1
            )
            / np.bincount(ridge_of, length, len(keys))[:, None]
        )
        rows = np.concatenate([self._ridge_facets[:, 0], self._ridge_facets[:, 1]])
        cols = np.concatenate([self._ridge_facets[:, 1], self._ridge_facets[:, 0]])
        shape = (num_facets, num_facets)
        self._adjacency = csr_array((np.ones(len(rows), dtype=np.int64), (rows, cols)), shape)
        hops = np.linalg.norm(centroids[self._ridge_facets[:, 0]] - self._ridge_midpoints, axis=1)
        hops += np.linalg.norm(self._ridge_midpoints - centroids[self._ridge_facets[:, 1]], axis=1)
        self._route_graph = csr_array((np.concatenate([hops, hops]), (rows, cols)), shape)
        self._num_components = connected_components(
            coo_array((np.ones(len(h)), (h // 3, twin[h] // 3)), shape=(len(triangles),) * 2),
            directed=False,
        )[0]

        if self._is_solid and self._num_components > 1:
            self._CheckShellsApart()

        # Pseudo-normals of edges (per half-edge) and vertices (angle-weighted).
        n = self._triangle_normals
        edge_normal = np.repeat(n, 3, axis=0)
        has_twin = twin >= 0
        edge_normal[has_twin] += n[twin[has_twin] // 3]
        self._edge_normals = edge_normal
        vertex_normal = np.zeros_like(vertices)
        corners = (a, b, c)
        for k in range(3):
            u, v = corners[(k + 1) % 3] - corners[k], corners[(k + 2) % 3] - corners[k]
            cosine = np.einsum("ij,ij->i", u, v) / (
                np.linalg.norm(u, axis=1) * np.linalg.norm(v, axis=1)
            )
            angle = np.arccos(np.clip(cosine, -1.0, 1.0))
            np.add.at(vertex_normal, triangles[:, k], angle[:, None] * n)
        self._vertex_normals = vertex_normal
        self._corners = np.ascontiguousarray(np.stack(corners, axis=1))  # (T, 3 corners, 3)
        tree = kernels.BuildTree(self._corners)
        parts = (
            self._corners, tree, kernels.NodeFrames(self._corners[tree[0]], tree[4]),
            self._triangle_facet, self._triangles, self._triangle_normals,
            self._edge_normals, self._vertex_normals, size,
        )  # fmt: skip
        grid = kernels.StartCells(
            kernels.Pack(*parts), tree[0], vertices.min(axis=0), vertices.max(axis=0),
            TIE_TOLERANCE,
        )  # fmt: skip
        self._data = kernels.Pack(*parts, grid)
        self._StartFreshPoints()
        self._convex = None
        self._within_size = 64  # `facets_within`'s triangle buffer, grown as answers need

    def _CheckShellsApart(self) -> None:
        """A solid of several closed shells (a hollow part whose cavity shell faces inward,
        separate bodies) is fine; shells that overlap (a union never merged by a boolean,
        common in collision meshes) are not: their inner sheets are no surface and the
        pseudo-normal sign fails there. The test: just in front of a triangle the mesh's
        winding number must be 0, just behind it 1 (overlapping material reads 2 behind an
        inner sheet, 1 in front). Costs two winding numbers per triangle (only with several
        shells), on at most 4000 triangles (evenly spaced beyond)."""
        count = len(self._triangles)
        sample = np.unique(np.linspace(0, count - 1, min(count, 4000)).astype(np.int64))
        corners = self._vertices[self._triangles[sample]]
        centroid = corners.mean(axis=1)
        step = 1e-6 * self._size * self._triangle_normals[sample]
        winding = WindingNumbers(
            self._vertices, self._triangles, np.vstack([centroid + step, centroid - step])
        )
        front, behind = winding[: len(sample)], winding[len(sample) :]
        wrong = np.flatnonzero((np.abs(front) > 0.5) | (np.abs(behind - 1.0) > 0.5))
        if len(wrong):
            _FailMesh(
                self._name,
                f"its {self._num_components} shells overlap (triangle {int(sample[wrong[0]])} "
                f"lies inside another shell, at {np.round(centroid[wrong[0]], 6).tolist()}): "
                "merge them with a boolean union, or take the convex hull (convex_hull: true)",
            )

    @classmethod
    def FromFile(
        cls,
        path: str | Path,
        merge_tolerance: float = 1e-6,
        solid: bool = True,
        scale: float = 1.0,
    ) -> "MeshPart":
        """The part of an OBJ or STL file, its coordinates times ``scale``.

        ``merge_tolerance`` defaults as `Polytope.from_mesh` (STL stores float32).
        """
        mesh = read_mesh(path)
        return cls(mesh.vertices * scale, mesh.triangles, merge_tolerance, solid, str(path))

    def __repr__(self) -> str:
        kind = "solid" if self._is_solid else "surface"
        return (
            f"MeshPart({kind}, num_triangles={len(self._triangles)}, "
            f"num_facets={self.num_facets}, concave_ridges={int((~self._ridge_convex).sum())})"
        )

    # ------------------------------------------------------------------------- attributes

    vertices = property(lambda self: self._vertices, doc="(K, 3) welded vertex positions.")
    triangles = property(lambda self: self._triangles, doc="(T, 3) triangles, ccw from front.")
    is_solid = property(lambda self: self._is_solid, doc="Closed (a solid) or open (a surface).")
    num_shells = property(lambda self: self._num_components, doc="Connected pieces of the mesh.")
    volume = property(lambda self: self._volume, doc="Enclosed volume of a solid (NaN if open).")
    triangle_facet = property(lambda self: self._triangle_facet, doc="(T,) facet of each.")
    normals = property(lambda self: self._normals, doc="(M, 3) unit facet normals a_i.")
    offsets = property(lambda self: self._offsets, doc="(M,) offsets b_i.")
    tangent_bases = property(lambda self: self._tangent_bases, doc="(M, 2, 3) Q_i.")
    facet_centroids = property(lambda self: self._centroids, doc="(M, 3) area centroids.")
    facet_areas = property(lambda self: self._areas, doc="(M,) facet areas.")
    ridge_facets = property(lambda self: self._ridge_facets, doc="(R, 2) facet pairs i < j.")
    ridge_convex = property(lambda self: self._ridge_convex, doc="(R,) convex (True) or not.")
    ridge_midpoints = property(lambda self: self._ridge_midpoints, doc="(R, 3) midpoints.")
    adjacency = property(lambda self: self._adjacency, doc="(M, M) sparse facet graph.")

    @property
    def num_facets(self) -> int:
        """M, the number of planar facets."""
        return len(self._offsets)

    @property
    def is_convex(self) -> bool:
        """A closed, connected mesh with convex ridges only that fills its convex hull."""
        if self._convex is None:
            convex = (
                self._is_solid and self._num_components == 1 and bool(self._ridge_convex.all())
            )
            if convex:
                try:
                    hull_volume = ConvexHull(self._vertices).volume
                except QhullError:
                    hull_volume = np.inf
                convex = abs(hull_volume - self._volume) <= 1e-6 * hull_volume
            self._convex = convex
        return self._convex

    def ConvexityProblem(self) -> str:
        """Why the part is not convex, in one sentence ("" when it is)."""
        if self.is_convex:
            return ""
        if not self._is_solid:
            return "it is an open surface, not a convex solid"
        concave = np.flatnonzero(~self._ridge_convex)
        if len(concave):
            i, j = self._ridge_facets[concave[0]]
            return (
                f"it is not convex: {len(concave)} concave ridges, e.g. between facets {i} and "
                f"{j} at {np.round(self._ridge_midpoints[concave[0]], 6).tolist()}"
            )
        if self._num_components > 1:
            return f"it is not convex: {self._num_components} separate pieces"
        return "it is not convex: it does not fill its convex hull"

    def TrianglesOf(self, facet: int) -> np.ndarray:
        """The triangles of a facet, ascending."""
        return np.flatnonzero(self._triangle_facet == facet)

    def RidgeIsConvex(self, i: int, j: int) -> bool:
        """Whether the ridge between facets i and j is convex (PolytopeError: not adjacent)."""
        return bool(
            self._ridge_convex[graph.ridge_index(self._ridge_facets, self.num_facets, i, j)]
        )

    def ridge_midpoint(self, i: int, j: int) -> np.ndarray:
        """The midpoint of the ridge between facets i and j (PolytopeError: not adjacent),
        as `Polytope.ridge_midpoint`."""
        return self._ridge_midpoints[
            graph.ridge_index(self._ridge_facets, self.num_facets, int(i), int(j))
        ].copy()

    def route(self, from_facet: int, to_facet: int) -> list[int]:
        """A shortest facet sequence (centroid -> ridge midpoint -> centroid lengths), as
        `Polytope.route`."""
        for name, facet in (("from_facet", from_facet), ("to_facet", to_facet)):
            if not (isinstance(facet, int | np.integer) and 0 <= facet < self.num_facets):
                raise PolytopeError(f"{name} must be a facet index in [0, {self.num_facets})")
        return graph.shortest_route(self._route_graph, int(from_facet), int(to_facet))

    # ---------------------------------------------------------------------------- queries

    def _points(self, y) -> tuple[np.ndarray, bool]:
        array = np.asarray(y)
        if array.shape == (3,):
            return as_finite_array(array, "y", (3,))[None], True
        return as_finite_array(array, "y", (None, 3)), False

    def QueryMany(self, points: np.ndarray) -> NearestAnswer:
        """Nearest facet, signed distance (positive in front of the surface) and closest
        point for points (N, 3). The facet holds the closest point (ties within
        `TIE_TOLERANCE`: the lowest index)."""
        points, _ = self._points(points)
        facets = np.empty(len(points), dtype=np.int64)
        signed, closest = np.empty(len(points)), np.empty((len(points), 3))
        if len(points) < _SORT_ABOVE:
            kernels.QueryPoints(points, self._data, TIE_TOLERANCE, facets, signed, closest)
            return NearestAnswer(facets, signed, closest)
        # Many points go in the tree order of their start triangles: neighbours read the
        # same nodes and triangles from the cache (20-30 % faster on scattered points). Each
        # point's answer is its own, so the order changes no answer.
        start = np.empty(len(points), dtype=np.int64)
        kernels.StartPositions(points, self._data, start)
        order = np.argsort(start, kind="stable")
        kernels.QueryPoints(
            np.ascontiguousarray(points[order]), self._data, TIE_TOLERANCE, facets, signed,
            closest,
        )  # fmt: skip
        answer = NearestAnswer(
            np.empty_like(facets), np.empty_like(signed), np.empty_like(closest)
        )
        answer.facets[order], answer.signed[order], answer.closest[order] = (
            facets, signed, closest
        )  # fmt: skip
        return answer

    def Query(self, y: np.ndarray) -> tuple[int, float, np.ndarray]:
        """(nearest facet, signed distance, closest point) for one point (3,)."""
        if not (type(y) is np.ndarray and y.dtype is _FLOAT64 and y.shape == (3,)):
            y = self._points(y)[0][0]
        closest = next(self._fresh_points)
        facet, signed = kernels.QueryPoint(y, self._data, TIE_TOLERANCE, closest)
        if facet < 0:
            raise PolytopeError("y holds NaN or infinite values")
        return facet, signed, closest

    def SignedDistance(self, y: np.ndarray) -> float | np.ndarray:
        """Distance to the surface, positive in front (outside a solid), negative behind."""
        if type(y) is np.ndarray and y.dtype is _FLOAT64 and y.shape == (3,):
            return self.Query(y)[1]
        points, single = self._points(y)
        if single:
            return self.Query(points[0])[1]
        return self.QueryMany(points).signed

    def distance_to_surface(self, y: np.ndarray) -> float | np.ndarray:
        """Distance (>= 0) from y to the surface."""
        signed = self.SignedDistance(y)
        return abs(signed) if isinstance(signed, float) else np.abs(signed)

    def closest_point(self, y: np.ndarray) -> np.ndarray:
        """The point of the surface closest to y: (3,), or (N, 3)."""
        points, single = self._points(y)
        return self.Query(points[0])[2] if single else self.QueryMany(points).closest

    def nearest_facet(self, y: np.ndarray) -> tuple[int, float, np.ndarray]:
        """As `Polytope.nearest_facet`: (facet, signed distance, closest point)."""
        return self.Query(y)

    def contains(self, y: np.ndarray, tolerance: float = 0.0) -> bool | np.ndarray:
        """Whether the signed distance is <= tolerance (inside a solid, behind a surface).

        With the default tolerance 0 a solid is answered by the winding number along a ray
        (`_mesh_kernels.ContainsPoint`: a few microseconds, the query's sign where the ray
        is too close to call); any other tolerance, or an open surface, by the query."""
        if type(y) is np.ndarray and y.dtype is _FLOAT64 and y.shape == (3,):
            point, single = y, True
        else:
            points, single = self._points(y)
            point = points[0]
        if tolerance != 0.0 or not single:
            if not -np.inf < tolerance < np.inf:
                raise PolytopeError(f"tolerance must be a finite number, got {tolerance}")
            if single:
                return bool(self.Query(point)[1] <= tolerance)
            return self.QueryMany(points).signed <= tolerance
        answer = kernels.ContainsPoint(point, self._data, TIE_TOLERANCE, self._is_solid)
        if answer < 0:
            raise PolytopeError("y holds NaN or infinite values")
        return answer == 1

    def facets_within(self, y: np.ndarray, radius: float) -> np.ndarray | list[np.ndarray]:
        """The facets with a triangle within ``radius`` of y (closed), ascending."""
        if not (np.isfinite(radius) and radius >= 0.0):
            raise PolytopeError(f"radius must be finite and >= 0, got {radius}")
        radius = float(radius)
        if type(y) is np.ndarray and y.dtype is _FLOAT64 and y.shape == (3,):
            points, single = y[None], True  # the selector's case: no copy, no checks
        else:
            points, single = self._points(y)
        found = []
        for point in points:
            # The buffer sized by the largest answer so far (a size, not a shared buffer:
            # safe across threads), so a query runs the kernel once.
            out = np.empty(self._within_size, dtype=np.int64)
            count = kernels.FacetsWithin(point, radius, self._data, out)
            if count > len(out):
                self._within_size = max(self._within_size, 2 * count)
                out = np.empty(self._within_size, dtype=np.int64)
                count = kernels.FacetsWithin(point, radius, self._data, out)
            if count < 0:
                raise PolytopeError("y holds NaN or infinite values")
            found.append(out[:count])  # a view of this call's own buffer
        return found[0] if single else found
