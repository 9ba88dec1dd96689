"""The thesis's point-to-surface distance methods, kept for comparison with the facet index.

- ``"projection"``: Algorithm B.1.1 of the thesis (projection onto each facet's plane, then
  onto the nearest edge), generalized to convex polygons; a per-facet Python loop.
- ``"qp"``: Algorithm B.2.1 (inside test by the signed distances; outside, the closest point
  as a convex combination of the vertices) with cvxpy and Clarabel.

The default method, ``"exact"``, is the compiled facet index (`locator.FacetLocator`). Each
method here returns a :class:`SurfaceQuery` for points (K x 3). A facet's distance is the
distance from the point to the facet polygon; the nearest facets of a point are those whose
distance is within ``tolerance`` of the minimum, ascending, ties decided with the index's
round-off slack (`locator.TIE_TOLERANCE`, 1e-12 m).
"""

from typing import NamedTuple

import numpy as np

from polystab_drake.geometry.errors import PolytopeError
from polystab_drake.geometry.locator import TIE_TOLERANCE

QP_SLACK = 1e-7  # the QP solution's accuracy, relative to the part's size


class FacetArrays(NamedTuple):
    """The arrays the thesis's methods need (read-only)."""

    vertices: np.ndarray  # (V, 3)
    normals: np.ndarray  # (M, 3) unit, outward
    offsets: np.ndarray  # (M,)
    facet_ptr: np.ndarray  # (M + 1,)
    polygon_vertices: np.ndarray  # (E,)
    center: np.ndarray  # (3,) centre of the bounding box
    size: float  # diagonal of the bounding box


def facet_arrays(
    vertices: np.ndarray,
    facet_ptr: np.ndarray,
    polygon_vertices: np.ndarray,
    normals: np.ndarray,
    offsets: np.ndarray,
) -> FacetArrays:
    """Build the :class:`FacetArrays` of a polytope's facet polygons (read-only arrays)."""
    lower, upper = vertices.min(axis=0), vertices.max(axis=0)
    center = 0.5 * (lower + upper)
    center.flags.writeable = False
    return FacetArrays(
        vertices=vertices,
        normals=normals,
        offsets=offsets,
        facet_ptr=facet_ptr,
        polygon_vertices=polygon_vertices,
        center=center,
        size=float(np.linalg.norm(upper - lower)),
    )


class SurfaceQuery(NamedTuple):
    """Distances (K,), closest points on the surface (K x 3) and nearest facets (K arrays)."""

    distances: np.ndarray
    closest_points: np.ndarray
    nearest_facets: list[np.ndarray]


def projection_facet_distance(
    point: np.ndarray, normal: np.ndarray, polygon: np.ndarray
) -> tuple[float, np.ndarray]:
    """Distance from a point to one convex facet polygon, and the closest point (Alg. B.1.1).

    Parameters
    ----------
    point : (3,) array
    normal : (3,) array, the facet's unit outward normal a_i.
    polygon : (q, 3) array, the facet's vertices counter-clockwise seen from outside.
    """
    distance = float(normal @ (point - polygon[0]))  # step 1: d (unit normal)
    foot = point - distance * normal  # step 2: y', the projection onto the plane
    following = np.roll(polygon, -1, axis=0)
    previous = np.roll(polygon, 1, axis=0)
    to_previous = polygon - previous  # e_{i-1,i}
    to_following = polygon - following  # e_{i+1,i}
    bisector = (
        to_previous / np.linalg.norm(to_previous, axis=1)[:, None]
        + to_following / (np.linalg.norm(to_following, axis=1)[:, None])
    )  # s_i, the outward bisector at v_i
    side = np.cross(bisector, foot - polygon) @ normal  # f_i
    # < 0: y' lies beyond the line of edge (v_i, v_{i+1}), i.e. outside the facet.
    orientation = np.cross(polygon - foot, following - foot) @ normal
    q = len(polygon)
    for i in range(q):
        # y' lies in edge i's sector (between the bisectors at v_i and v_{i+1}) and beyond
        # edge i: the closest point is on that edge.
        if side[i] >= 0.0 and side[(i + 1) % q] <= 0.0 and orientation[i] < 0.0:
            start, end = polygon[i], following[i]
            r = np.cross(np.cross(end - foot, start - foot), end - start)
            r_norm = np.linalg.norm(r)
            if r_norm == 0.0:
                break
            r /= r_norm
            # y'' = y' + <v_i - y', r> r: the thesis's minus sign and extra 1/||r|| are slips
            # (its example B.1.1 reaches y'' = (200, 49, 100) with this sign).
            foot_on_edge = foot + ((start - foot) @ r) * r
            t = float((foot_on_edge - start) @ (end - start) / ((end - start) @ (end - start)))
            if t < 0.0:
                return float(np.linalg.norm(point - start)), start.copy()
            if t > 1.0:
                return float(np.linalg.norm(point - end)), end.copy()
            gap = foot_on_edge - foot
            return float(np.sqrt(gap @ gap + distance**2)), foot_on_edge
    return abs(distance), foot


def projection_query(arrays: FacetArrays, points: np.ndarray, tolerance: float) -> SurfaceQuery:
    """Algorithm B.1.1 on every facet, for every point, then (B.1) (method ``"projection"``)."""
    polygons = [
        arrays.vertices[arrays.polygon_vertices[arrays.facet_ptr[i] : arrays.facet_ptr[i + 1]]]
        for i in range(len(arrays.offsets))
    ]
    tie = np.full(len(points), TIE_TOLERANCE)
    distances, closest, nearest = np.empty(len(points)), np.empty((len(points), 3)), []
    for k, point in enumerate(points):
        results = [
            projection_facet_distance(point, normal, polygon)
            for normal, polygon in zip(arrays.normals, polygons, strict=True)
        ]
        facet_distance = np.array([result[0] for result in results])
        best = int(np.argmin(facet_distance))
        distances[k], closest[k] = results[best]
        nearest.append(np.nonzero(facet_distance <= distances[k] + tolerance + tie[k])[0])
    return SurfaceQuery(distances, closest, nearest)


class VertexQP:
    """Algorithm B.2.1's program: min ||y - sum_k lambda_k v_k|| s.t. sum lambda = 1, lambda >= 0.

    Built once per polytope with y as a cvxpy Parameter (compiled on the first solve), in
    coordinates centred on the part and scaled by its size, and solved by Clarabel (cvxpy's
    default here would be MOSEK, which has no licence). Not thread-safe.
    """

    # Clarabel's defaults are 1e-8; tighter gaps give closest points to ~1e-9 of the size.
    SETTINGS = {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12}

    def __init__(self, vertices: np.ndarray, center: np.ndarray, size: float) -> None:
        import cvxpy

        self._cvxpy, self._center, self._size = cvxpy, center, size
        self._vertices = (vertices - center) / size
        self._point = cvxpy.Parameter(3)
        self._weights = cvxpy.Variable(len(vertices), nonneg=True)
        residual = self._vertices.T @ self._weights - self._point
        self._problem = cvxpy.Problem(
            cvxpy.Minimize(cvxpy.sum_squares(residual)), [cvxpy.sum(self._weights) == 1]
        )

    def closest_point(self, point: np.ndarray) -> np.ndarray:
        """The point of conv(vertices) closest to ``point``."""
        self._point.value = (point - self._center) / self._size
        try:
            self._problem.solve(solver=self._cvxpy.CLARABEL, **self.SETTINGS)
        except self._cvxpy.SolverError as error:
            raise PolytopeError(f"the QP of Algorithm B.2.1 failed: {error}") from error
        if self._problem.status not in ("optimal", "optimal_inaccurate"):
            raise PolytopeError(f"the QP of Algorithm B.2.1 ended {self._problem.status}")
        return self._center + self._size * (self._vertices.T @ self._weights.value)


def qp_query(
    arrays: FacetArrays, points: np.ndarray, tolerance: float, program: VertexQP
) -> SurfaceQuery:
    """Algorithm B.2.1 (method ``"qp"``), with the inside test's sign corrected.

    Inside P: the distance is min_i |a_i y + b_i|. Outside: the QP's closest point p; the
    nearest facets are those whose plane passes through p. With ``tolerance > 0`` the other
    facets whose plane is near enough get a QP over their own vertices each.
    """
    signed = points @ arrays.normals.T + arrays.offsets
    tie = np.full(len(points), TIE_TOLERANCE)
    qp_slack = QP_SLACK * arrays.size
    distances, closest, nearest = np.empty(len(points)), np.empty((len(points), 3)), []
    for k, point in enumerate(points):
        top = int(np.argmax(signed[k]))
        if signed[k, top] <= 0.0:
            distances[k] = -signed[k, top]
            closest[k] = point - signed[k, top] * arrays.normals[top]
            # Every facet whose plane is nearest holds its projection (it lies in P).
            facets = np.nonzero(np.abs(signed[k]) <= distances[k] + tie[k])[0]
        else:
            closest[k] = program.closest_point(point)
            distances[k] = np.linalg.norm(point - closest[k])
            plane_gap = np.abs(arrays.normals @ closest[k] + arrays.offsets)
            facets = np.nonzero(plane_gap <= qp_slack)[0]
        if tolerance > 0.0:
            near = np.abs(signed[k]) <= distances[k] + tolerance + tie[k]
            near[facets] = False
            extra = [
                i
                for i in np.nonzero(near)[0]
                if _facet_qp_distance(arrays, point, i) <= distances[k] + tolerance + qp_slack
            ]
            facets = np.union1d(facets, np.array(extra, dtype=np.int64))
        nearest.append(facets.astype(np.int64))
    return SurfaceQuery(distances, closest, nearest)


def _facet_qp_distance(arrays: FacetArrays, point: np.ndarray, facet: int) -> float:
    """Distance from a point to one facet polygon by the QP over the facet's vertices."""
    indices = arrays.polygon_vertices[arrays.facet_ptr[facet] : arrays.facet_ptr[facet + 1]]
    program = VertexQP(arrays.vertices[indices], arrays.center, arrays.size)
    return float(np.linalg.norm(point - program.closest_point(point)))
