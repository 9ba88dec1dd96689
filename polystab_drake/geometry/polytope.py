"""The convex polytope P = {y : a_i y + b_i <= 0} the end-effector is held on (thesis section 2.3).

A :class:`Polytope` is immutable: its arrays are float64 (indices int64), C-contiguous and
read-only, and its facet order is deterministic. Build one with a constructor
(``from_vertices``, ``from_halfspaces``, ``box``, ``sphere``, ``from_mesh``).
"""

from pathlib import Path
from typing import Literal, get_args

import numpy as np
from scipy.sparse import csr_array

from polystab_drake.geometry import distance, graph, hull
from polystab_drake.geometry.errors import PolytopeError, as_finite_array
from polystab_drake.geometry.mesh_io import read_mesh_vertices

Method = Literal["exact", "projection", "qp"]
METHODS = get_args(Method)
"""The distance methods: exact geometry (the facet index), thesis Algorithms B.1.1 and B.2.1."""


def _is_number(value: object) -> bool:
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool
    )


def _frozen(array: np.ndarray, dtype: type = np.float64) -> np.ndarray:
    array = np.ascontiguousarray(array, dtype=dtype)
    array.flags.writeable = False
    return array


def _frozen_sparse(matrix: csr_array) -> csr_array:
    matrix.sort_indices()
    for array in (matrix.data, matrix.indices, matrix.indptr):
        array.flags.writeable = False
    return matrix


_FLOAT64 = np.dtype(np.float64)


def _rows(indptr: np.ndarray, indices: np.ndarray) -> list[np.ndarray]:
    """The rows of a CSR index list: indices[indptr[k]:indptr[k + 1]] for each k."""
    bounds = indptr.tolist()
    return [indices[start:end] for start, end in zip(bounds[:-1], bounds[1:], strict=True)]


class Polytope:
    """A bounded, full-dimensional convex polytope in R^3 with its facets and facet graph.

    Attributes (read-only properties)
    ---------------------------------
    vertices : (K, 3) the vertices (only true vertices: redundant points are dropped).
    normals : (M, 3) unit outward normals a_i.
    offsets : (M,) offsets b_i, so that facet i lies on the plane a_i y + b_i = 0.
    tangent_bases : (M, 2, 3) Q_i, orthonormal rows with cross(t1, t2) = a_i.
    facet_centroids : (M, 3) area centroids; facet_areas : (M,) areas.
    adjacency : (M, M) sparse (scipy ``csr_array``, int64) facet graph of section 2.3: 1 where
        two facets share an edge. Sparse because a dense 100000-facet graph is 80 GB; use
        ``adjacency.toarray()`` for small polytopes.
    ridge_facets : (R, 2) the adjacent facet pairs (i < j), sorted.
    ridges : (R, 2) the two end vertices of each ridge, aligned with ``ridge_facets``.
    """

    __slots__ = (
        "_vertices", "_normals", "_offsets", "_facet_ptr", "_polygon_vertices",
        "_tangent_bases", "_centroids", "_areas", "_ridge_facets", "_ridges",
        "_adjacency", "_route_graph", "_arrays", "_qp_program", "_locator",
    )  # fmt: skip

    def __init__(self, polygons: hull.FacetPolygons) -> None:
        """Derive everything from vertices and facet polygons (use the constructors)."""
        vertices = _frozen(polygons.vertices)
        facet_ptr = _frozen(polygons.facet_ptr, np.int64)
        polygon_vertices = _frozen(polygons.polygon_vertices, np.int64)
        planes = hull.facet_planes(vertices, facet_ptr, polygon_vertices)
        self._vertices, self._facet_ptr, self._polygon_vertices = (
            vertices, facet_ptr, polygon_vertices,
        )  # fmt: skip
        self._normals = _frozen(planes.normals)
        self._offsets = _frozen(planes.offsets)
        self._areas = _frozen(planes.areas)
        self._centroids = _frozen(planes.centroids)
        self._tangent_bases = _frozen(hull.tangent_bases(planes.normals))
        facet_graph = graph.facet_graph(vertices, facet_ptr, polygon_vertices, self._centroids)
        self._ridge_facets = _frozen(facet_graph.ridge_facets, np.int64)
        self._ridges = _frozen(facet_graph.ridges, np.int64)
        self._adjacency = _frozen_sparse(facet_graph.adjacency)
        self._route_graph = facet_graph.route_lengths
        self._arrays = distance.facet_arrays(
            vertices, facet_ptr, polygon_vertices, self._normals, self._offsets
        )
        self._qp_program = None
        self._locator = None

    def __reduce__(self) -> tuple:
        parts = hull.FacetPolygons(self._vertices, self._facet_ptr, self._polygon_vertices)
        return (Polytope, (parts,))

    def __repr__(self) -> str:
        return f"Polytope(num_vertices={len(self._vertices)}, num_facets={self.num_facets})"

    # ----------------------------------------------------------------------- constructors

    @classmethod
    def from_vertices(cls, points: np.ndarray, merge_tolerance: float = 1e-9) -> "Polytope":
        """The convex hull of points (K x 3, K >= 4; duplicates and interior points allowed).

        Parameters
        ----------
        points : (K, 3) array_like
        merge_tolerance : float
            Adjacent hull triangles whose unit normals and offsets (over the part's size)
            agree to this are one facet, so a cube has 6 facets of 4 vertices.

        Raises
        ------
        PolytopeError
            Fewer than 4 points, NaN or infinite coordinates, a wrong shape, or points that
            are coplanar or collinear (not full-dimensional).
        """
        points = as_finite_array(points, "points", (None, 3))
        return cls(hull.hull_polygons(points, merge_tolerance))

    @classmethod
    def from_halfspaces(cls, normals: np.ndarray, offsets: np.ndarray) -> "Polytope":
        """The polytope {y : a_i y + b_i <= 0} for normals a_i (N x 3) and offsets b_i (N,).

        Normals need not be unit; redundant inequalities are removed. Facets keep the order
        of the inequalities they come from.

        Raises
        ------
        PolytopeError
            Wrong shapes, NaN, a zero normal, or half-spaces that are empty (no interior) or
            unbounded; the message says which.
        """
        normals = as_finite_array(normals, "normals", (None, 3))
        offsets = as_finite_array(offsets, "offsets", (len(normals),))
        norm = np.linalg.norm(normals, axis=1)
        if np.any(norm == 0.0):
            raise PolytopeError(f"normal {int(np.argmin(norm))} is zero")
        normals, offsets = normals / norm[:, None], offsets / norm
        points = hull.halfspace_vertices(normals, offsets)
        polygons = hull.hull_polygons(hull.merge_close_points(points, 1e-10), 1e-9)
        unordered = cls(polygons)
        source = hull.match_halfspaces(
            unordered.normals, unordered.offsets, normals, offsets, unordered._arrays.size
        )
        return cls(hull.reorder_facets(polygons, np.argsort(source, kind="stable")))

    @classmethod
    def box(cls, lower: np.ndarray, upper: np.ndarray) -> "Polytope":
        """The box [lower, upper]; facets in the order -x, +x, -y, +y, -z, +z."""
        lower = as_finite_array(lower, "lower", (3,))
        upper = as_finite_array(upper, "upper", (3,))
        if np.any(lower >= upper):
            raise PolytopeError(f"a box needs lower < upper in every coordinate: {lower}, {upper}")
        normals = np.repeat(np.eye(3), 2, axis=0) * np.tile([-1.0, 1.0], 3)[:, None]
        offsets = np.ravel(np.stack([lower, -upper], axis=1))
        return cls.from_halfspaces(normals, offsets)

    @classmethod
    def sphere(cls, center: np.ndarray, radius: float, n_facets: int) -> "Polytope":
        """A polytope inscribed in a sphere, with n_facets triangles (n_facets + 1 if odd).

        Its n_facets / 2 + 2 vertices are a Fibonacci lattice on the sphere (deterministic),
        whose hull has 2 (n_facets / 2 + 2) - 4 = n_facets triangular facets.
        """
        center = as_finite_array(center, "center", (3,))
        if not (_is_number(radius) and np.isfinite(radius) and radius > 0.0):
            raise PolytopeError(f"the radius must be positive and finite, got {radius!r}")
        if not (isinstance(n_facets, int | np.integer) and n_facets >= 4):
            raise PolytopeError(f"n_facets must be an integer >= 4, got {n_facets!r}")
        num_points = (int(n_facets) + 1) // 2 + 2
        return cls.from_vertices(center + radius * hull.fibonacci_sphere(num_points))

    @classmethod
    def from_mesh(
        cls, path: str | Path, merge_tolerance: float = 1e-6, convex_hull: bool = False
    ) -> "Polytope":
        """The convex part an OBJ or STL mesh bounds, never silently its hull.

        The mesh is checked as a solid (`mesh_part.MeshPart`: closed, manifold, consistently
        oriented, no degenerate triangles) and must be convex; its polytope is then the hull
        of its vertices, the same facets as the mesh's merged triangles. ``convex_hull=True``
        takes the hull of the vertices of any file, faces or not, unchecked.
        ``merge_tolerance`` defaults looser than ``from_vertices``: STL stores float32.

        Raises
        ------
        PolytopeError
            The file is unreadable, the mesh is not a valid solid, or it is not convex (the
            message names a concave ridge; `MeshPart.FromFile` takes it as it is).
        """
        if not convex_hull:
            from polystab_drake.geometry.mesh_part import MeshPart

            part = MeshPart.FromFile(path, merge_tolerance)
            if not part.is_convex:
                raise PolytopeError(
                    f"mesh {path}: {part.ConvexityProblem()}; a polytope is convex "
                    "(convex_hull: true holds the hull of its vertices instead)"
                )
        return cls.from_vertices(read_mesh_vertices(path), merge_tolerance)

    # ------------------------------------------------------------------------- attributes

    @property
    def vertices(self) -> np.ndarray:
        """(K, 3) vertex positions."""
        return self._vertices

    @property
    def normals(self) -> np.ndarray:
        """(M, 3) unit outward normals a_i."""
        return self._normals

    @property
    def offsets(self) -> np.ndarray:
        """(M,) offsets b_i: P = {y : a_i y + b_i <= 0}."""
        return self._offsets

    @property
    def tangent_bases(self) -> np.ndarray:
        """(M, 2, 3) Q_i: orthonormal rows spanning facet i's plane, cross(t1, t2) = a_i."""
        return self._tangent_bases

    @property
    def num_facets(self) -> int:
        """M, the number of facets."""
        return len(self._offsets)

    @property
    def facet_centroids(self) -> np.ndarray:
        """(M, 3) area centroids of the facets."""
        return self._centroids

    @property
    def facet_areas(self) -> np.ndarray:
        """(M,) facet areas."""
        return self._areas

    @property
    def adjacency(self) -> csr_array:
        """(M, M) sparse facet graph: 1 where two facets share an edge (do not modify)."""
        return self._adjacency

    @property
    def ridge_facets(self) -> np.ndarray:
        """(R, 2) adjacent facet pairs (i, j), i < j, sorted."""
        return self._ridge_facets

    @property
    def ridges(self) -> np.ndarray:
        """(R, 2) the end vertices (indices into ``vertices``) of each ridge of ridge_facets."""
        return self._ridges

    def facet_vertices(self, i: int) -> np.ndarray:
        """Vertex indices of facet i, counter-clockwise seen from outside."""
        i = self._check_facet(i, "facet")
        return self._polygon_vertices[self._facet_ptr[i] : self._facet_ptr[i + 1]]

    @property
    def locator(self):
        """The facet index (`FacetLocator`) every "exact" query goes through, built on first
        use: nearest facet, signed distance, closest point, the facets within a tolerance of
        the nearest or within a radius, and containment, for one point or an (N, 3) array."""
        if self._locator is None:
            from polystab_drake.geometry.locator import FacetLocator

            degrees = np.diff(self._facet_ptr)
            if np.all(degrees == degrees[0]):  # one (M, k) array: no M small arrays to make
                facets = self._polygon_vertices.reshape(-1, int(degrees[0]))
            else:
                facets = np.split(self._polygon_vertices, self._facet_ptr[1:-1])
            self._locator = FacetLocator(
                self._vertices, self._normals, self._offsets, facets, self._adjacency
            )
        return self._locator

    def nearest_facet(self, y: np.ndarray, hint: int = -1) -> tuple[int, float, np.ndarray]:
        """(facet, signed distance to the surface, closest point) for one point, fast.

        The facet holds the closest point of the surface (ties: the lowest index); the
        distance is positive outside P and negative inside. `hint`, the previous answer for a
        point that moved a little, makes the query cheaper, never different. Exact: it agrees
        with `nearest_facets(y)[0]` and `distance_to_surface(y)`.

        Raises:
            PolytopeError: y is not 3 finite numbers, or `hint` is neither -1 nor a facet.
        """
        locator = self._locator
        if locator is None:
            locator = self.locator
        return locator.query(y, hint)

    def neighbors(self, i: int) -> np.ndarray:
        """The facets adjacent to facet i, ascending."""
        i = self._check_facet(i, "facet")
        return self._adjacency.indices[self._adjacency.indptr[i] : self._adjacency.indptr[i + 1]]

    def _check_facet(self, i: int, name: str) -> int:
        if not (isinstance(i, int | np.integer) and 0 <= i < self.num_facets):
            raise PolytopeError(f"{name} must be a facet index in [0, {self.num_facets}), got {i}")
        return int(i)

    # ---------------------------------------------------------------------------- queries

    def _points(self, y: np.ndarray) -> tuple[np.ndarray, bool]:
        array = np.asarray(y)
        if array.shape == (3,):
            return as_finite_array(array, "y", (3,)), True
        return as_finite_array(array, "y", (None, 3)), False

    @staticmethod
    def _check_tolerance(tolerance: float, name: str = "tolerance") -> float:
        if not (_is_number(tolerance) and np.isfinite(tolerance) and tolerance >= 0.0):
            raise PolytopeError(f"{name} must be finite and >= 0, got {tolerance}")
        return float(tolerance)

    def _thesis_query(self, points: np.ndarray, method: str, tolerance: float):
        """The thesis's methods (B.1.1 "projection", B.2.1 "qp") on points (K, 3)."""
        if method == "projection":
            return distance.projection_query(self._arrays, points, tolerance)
        if method != "qp":
            raise PolytopeError(f"unknown method {method!r}: use one of {METHODS}")
        if self._qp_program is None:
            self._qp_program = distance.VertexQP(
                self._vertices, self._arrays.center, self._arrays.size
            )
        return distance.qp_query(self._arrays, points, tolerance, self._qp_program)

    def _is_plain_point(self, y: object) -> bool:
        """Whether y is a float64 (3,) array: the kernels take it as it is (and check it)."""
        return type(y) is np.ndarray and y.dtype is _FLOAT64 and y.shape == (3,)

    def _nearest(self, y: np.ndarray, method: str) -> tuple[np.ndarray, np.ndarray, bool]:
        """(distances (K,), closest points (K, 3), single) of distance_to_surface and
        closest_point."""
        points, single = self._points(y)
        if method == "exact":
            if single:
                _, signed, closest = self.locator.query(points)
                return np.array([abs(signed)]), closest[None], True
            _, signed, closest = self.locator.query_many(points)
            return np.abs(signed), closest, False
        if len(points) == 0 and method in METHODS:
            return np.empty(0), np.empty((0, 3)), False
        result = self._thesis_query(np.atleast_2d(points), method, 0.0)
        return result.distances, result.closest_points, single

    def signed_distances(self, y: np.ndarray) -> np.ndarray:
        """a_i y + b_i for every facet: (M,) for one point (3,), (K, M) for points (K, 3)."""
        points, single = self._points(y)
        return points @ self._normals.T + self._offsets

    def contains(self, y: np.ndarray, tolerance: float = 0.0) -> bool | np.ndarray:
        """Whether a_i y + b_i <= tolerance for all i: a bool, or (K,) bools for (K, 3).

        Through the facet index (branch and bound over the facet tree, not all M planes).
        """
        if self._is_plain_point(y) and type(tolerance) is float:
            return self.locator.contains(y, tolerance)
        points, single = self._points(y)
        if not (_is_number(tolerance) and np.isfinite(tolerance)):
            raise PolytopeError(f"tolerance must be a finite number, got {tolerance}")
        if single:
            return self.locator.contains(points, float(tolerance))
        return self.locator.contains_many(points, float(tolerance))

    def distance_to_surface(self, y: np.ndarray, method: Method = "exact") -> float | np.ndarray:
        """Distance (>= 0) from y to the surface of P, inside or outside.

        Inside P it is min_i |a_i y + b_i|; outside, the distance to P.
        """
        if method == "exact" and self._is_plain_point(y):  # the controller's case, cheaply
            return abs(self.locator.query(y)[1])
        distances, _, single = self._nearest(y, method)
        return float(distances[0]) if single else distances

    def closest_point(self, y: np.ndarray, method: Method = "exact") -> np.ndarray:
        """The point of the surface of P closest to y: (3,), or (K, 3) for points (K, 3)."""
        if method == "exact" and self._is_plain_point(y):
            return self.locator.query(y)[2]
        _, closest, single = self._nearest(y, method)
        return closest[0] if single else closest

    def nearest_facets(
        self, y: np.ndarray, tolerance: float = 0.0, method: Method = "exact"
    ) -> np.ndarray | list[np.ndarray]:
        """The facets whose distance to y is within ``tolerance`` of the minimum, ascending.

        This is the set J of Algorithm 3.2.3; a facet's distance is the distance from y to the
        facet polygon. Ties are decided with a round-off slack of 1e-12 m
        (`locator.TIE_TOLERANCE`; 1e-7 times the part's size for the QP's closest point).
        One point gives an int array, points (K, 3) a list.
        """
        if method == "exact" and self._is_plain_point(y):
            return self.locator.nearest_facets(y, tolerance)
        points, single = self._points(y)
        tolerance = self._check_tolerance(tolerance)
        if method == "exact":
            if single:
                return self.locator.nearest_facets(points, tolerance)
            indptr, facets = self.locator.nearest_facets_many(points, tolerance)
            return _rows(indptr, facets)
        if len(points) == 0 and method in METHODS:
            return []
        result = self._thesis_query(np.atleast_2d(points), method, tolerance)
        return result.nearest_facets[0] if single else result.nearest_facets

    def facets_within(self, y: np.ndarray, radius: float) -> np.ndarray | list[np.ndarray]:
        """The facets whose polygon is within ``radius`` of y (closed), ascending: an int
        array for one point (3,), a list of them for points (K, 3)."""
        if self._is_plain_point(y):
            return self.locator.facets_within(y, radius)
        points, single = self._points(y)
        radius = self._check_tolerance(radius, "radius")
        if single:
            return self.locator.facets_within(points, radius)
        indptr, facets = self.locator.facets_within_many(points, radius)
        return _rows(indptr, facets)

    # ------------------------------------------------------------------------------ graph

    def _ridge_index(self, i: int, j: int) -> int:
        i, j = self._check_facet(i, "i"), self._check_facet(j, "j")
        return graph.ridge_index(self._ridge_facets, self.num_facets, i, j)

    def ridge(self, i: int, j: int) -> np.ndarray:
        """The two end vertices (indices into ``vertices``) of the ridge of facets i and j."""
        return self._ridges[self._ridge_index(i, j)]

    def ridge_midpoint(self, i: int, j: int) -> np.ndarray:
        """The midpoint of the ridge shared by facets i and j (a way-point, section 4.2)."""
        ends = self._vertices[self._ridges[self._ridge_index(i, j)]]
        return 0.5 * (ends[0] + ends[1])

    def route(self, from_facet: int, to_facet: int) -> list[int]:
        """The facets of a shortest path from ``from_facet`` to ``to_facet``, both included.

        Dijkstra (appendix A) on the facet graph, weighting the edge between adjacent facets
        i and j by the length of centroid_i -> ridge midpoint -> centroid_j, so that the
        route, followed through the ridge midpoints (section 4.2), is short on the surface
        (not merely in hops).
        """
        start = self._check_facet(from_facet, "from_facet")
        goal = self._check_facet(to_facet, "to_facet")
        return graph.shortest_route(self._route_graph, start, goal)
