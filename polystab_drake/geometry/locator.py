"""Exact nearest facet and signed distance to the surface of a convex polytope, fast.

P = {y : a_i y + b_i <= 0} with unit outward normals a_i. For every point y, the nearest facet
is the arg-min over the facet *polygons* of the Euclidean point-to-polygon distance d_i(y):
inside P the minimum is min_i |a_i y + b_i| (the projection onto the nearest plane lies in P),
outside it is the distance to P (the facet holding the closest point). The signed distance to
the surface is +min_i d_i(y) outside P and -min_i d_i(y) inside.

Tie rule (points on ridges and vertices, equidistant facets): the answer is the lowest facet
index i with d_i(y) <= min_j d_j(y) + 1e-12 (`TIE_TOLERANCE`, metres), exactly as
`FacetLocator.brute_force` computes it.

Technique (chosen on measurement, see ``benchmarks/bench_locator.py``), in numba-compiled
kernels (`_locator_kernels`):

0. Start: the hint (the previous answer) or, without one, a direction map: a cube map of the
   directions from the interior point o (scaled by the bounding box), about two cells per
   facet, each holding the facet by which the ray from o through the cell's centre leaves P.
   For a point near the surface that facet is usually the answer or a neighbour of it. The
   start only changes how long the search takes, never its answer.
1. A walk over the surface from the start certifies the closest point q of P when y is
   outside: q is the closest point of P iff y - q lies in P's normal cone at q, a local test
   (y above the facet plane; outside the neighbour's edge; inside the vertex's polar cone).
   When the test fails a neighbour facet is strictly nearer and the walk steps there.
2. Ties, outside: every facet within d + tol of y passes within sqrt(2 d tol + tol^2) of q.
   P contains the pyramid over each facet from o, so near q it is filled by the pyramids of
   the facets holding q; when q is farther than that radius from their other side planes
   (usually: the radius is micrometres), those facets are the only candidates, a local
   certificate of a few edges. Otherwise a bottom-up query of the tiny ball around q in the
   facet tree finishes the job.
3. Inside P, or without a certificate: branch and bound over a bounding-volume tree of the
   facets (median splits of the facet centroids, 8 facets per leaf), bottom-up from the
   walk's leaf, so that the walk's near-optimal distance prunes most of the tree at once. A
   node's lower bound is the larger of the distance to its oriented box (axes from its mean
   normal, thin across the surface) and the smallest |a.y + b| over its cone of normals and
   range of offsets; the second bound is what prunes deep inside P, where many planes are
   nearly equidistant.

Nodes are pruned only when their bound exceeds the best distance by more than the tie
tolerance plus a rounding margin, so the answer is exact, not approximate.

The same tree answers the other queries of `Polytope`: the facets within a tolerance of the
nearest one's distance (Algorithm 3.2.3's J; at tolerance 0 the search's own tie set) and the
facets within a radius, by one top-down pass that opens a node unless its lower bound
exceeds the reach (outside P also unless its box misses the small ball around the closest
point that holds every such facet) and takes a node whole when its box lies within reach;
containment, by depth-first search on the nodes' upper bounds of a.y + b; and each of them
for an (N, 3) array in parallel (numba ``prange``, tasks of `kernels.CHUNK_POINTS` rows).
The index is one flat array (`_locator_layout` builds it, `_locator_kernels` reads it).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
import scipy.sparse

from polystab_drake.geometry import _locator_kernels as kernels
from polystab_drake.geometry._locator_kernels import TIE_TOLERANCE
from polystab_drake.geometry._locator_layout import index_data
from polystab_drake.geometry.errors import PolytopeError

__all__ = ["FacetLocator", "TIE_TOLERANCE"]


_FLOAT64 = np.dtype(np.float64)


def _as_point(y) -> np.ndarray:
    """y as a float64 vector, or PolytopeError naming its shape (finiteness is the kernels')."""
    if type(y) is np.ndarray and y.dtype is _FLOAT64 and y.shape == (3,):
        return y
    try:
        point = np.asarray(y, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise PolytopeError(f"y must be an array of numbers: {error}") from error
    if point.shape != (3,):
        raise PolytopeError(f"y must have shape (3,), got {point.shape}")
    return point


def _fresh_points():
    """An endless supply of new (3,) float64 arrays, handed out as rows of (256, 3) blocks.

    next() on it is C code only (no Python frame), about 5x cheaper than np.empty(3).
    """
    return itertools.chain.from_iterable(map(np.empty, itertools.repeat((256, 3))))


class FreshPointSupply:
    """A mixin for the indexes whose queries return a new closest point on every call: sets
    ``self._fresh_points`` (`_fresh_points`), and pickles without it (an iterator)."""

    def _StartFreshPoints(self) -> None:
        self._fresh_points = _fresh_points()

    def __getstate__(self) -> dict:
        state = self.__dict__.copy()
        del state["_fresh_points"]  # an iterator: made anew on unpickling
        return state

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._StartFreshPoints()


class FacetLocator(FreshPointSupply):
    """Exact nearest facet, signed distance and closest surface point of a convex polytope.

    Args:
        vertices: (K, 3) vertex positions.
        normals: (M, 3) unit outward facet normals a_i.
        offsets: (M,) facet offsets b_i; P = {y : a_i y + b_i <= 0}.
        facets: M integer arrays, each facet's vertex indices in polygon order (either
            orientation is accepted; counter-clockwise seen from outside is the convention),
            or an (M, k) integer array when all facets have k vertices.
        adjacency: the facet graph (M x M, nonzero for facets sharing a ridge) as a scipy
            sparse matrix, or None. Checked and kept as `adjacency`; the search itself
            derives ridges (shared polygon edges) and vertex stars from `facets`.
        leaf_size: facets per tree leaf, at most (the leaves of the complete tree hold
            between half of it and all of it).
        map_density: direction-map cells per facet (the start of a query without a hint).

    Tie rule: see `TIE_TOLERANCE`; the answer equals `brute_force`'s.
    """

    def __init__(
        self,
        vertices: np.ndarray,
        normals: np.ndarray,
        offsets: np.ndarray,
        facets: Sequence[np.ndarray] | np.ndarray,
        adjacency: scipy.sparse.spmatrix | scipy.sparse.sparray | None = None,
        *,
        leaf_size: int = 8,
        map_density: float = 2.0,
    ) -> None:
        vertices = np.ascontiguousarray(vertices, dtype=np.float64)
        normals = np.ascontiguousarray(normals, dtype=np.float64)
        offsets = np.ascontiguousarray(offsets, dtype=np.float64)
        facet_count = len(normals)
        if vertices.ndim != 2 or vertices.shape[1] != 3 or len(vertices) < 3:
            raise PolytopeError(f"vertices must be (K, 3) with K >= 3, got {vertices.shape}")
        if normals.shape != (facet_count, 3) or facet_count == 0:
            raise PolytopeError(f"normals must be (M, 3) with M >= 1, got {normals.shape}")
        if offsets.shape != (facet_count,):
            raise PolytopeError(f"offsets must be ({facet_count},), got {offsets.shape}")
        if not (np.all(np.isfinite(vertices)) and np.all(np.isfinite(normals))):
            raise PolytopeError("vertices and normals must be finite")
        if not np.all(np.isfinite(offsets)):
            raise PolytopeError("offsets must be finite")
        normal_error = np.abs(np.linalg.norm(normals, axis=1) - 1.0)
        if normal_error.max() > 1e-9:
            raise PolytopeError(
                f"normals must be unit vectors (worst |1 - |a_i||: {normal_error.max():.2e})"
            )
        if leaf_size < 1:
            raise PolytopeError(f"leaf_size must be positive, got {leaf_size}")
        if not (np.isfinite(map_density) and map_density > 0.0):
            raise PolytopeError(f"map_density must be positive and finite, got {map_density}")
        if isinstance(facets, np.ndarray) and facets.ndim == 2:
            degrees = np.full(len(facets), facets.shape[1], dtype=np.int64)
            corners = np.ascontiguousarray(facets, dtype=np.int64).ravel()
        else:
            degrees = np.fromiter((len(f) for f in facets), dtype=np.int64, count=len(facets))
            corners = np.concatenate([np.asarray(f, dtype=np.int64).ravel() for f in facets])
        if len(degrees) != facet_count:
            raise PolytopeError(f"{len(degrees)} facets for {facet_count} normals")
        if degrees.min() < 3:
            raise PolytopeError("every facet needs at least 3 vertices")
        if corners.min() < 0 or corners.max() >= len(vertices):
            raise PolytopeError("facet vertex index out of range")
        if adjacency is not None:
            adjacency = scipy.sparse.csr_matrix(adjacency)
            if adjacency.shape != (facet_count, facet_count):
                raise PolytopeError(
                    f"adjacency must be ({facet_count}, {facet_count}), got {adjacency.shape}"
                )
        self.vertices = vertices
        self.normals = normals
        self.offsets = offsets
        self.adjacency = adjacency
        self._data, self.node_count, diameter = index_data(
            vertices, normals, offsets, degrees, corners, float(normal_error.max()), leaf_size,
            map_density,
        )  # fmt: skip
        self._StartFreshPoints()
        # query_many seeds a row with the previous answer when the rows are this close.
        self._seed_step = 4.0 * diameter / math.sqrt(facet_count)

    @property
    def compiled_data(self) -> np.ndarray:
        """The index as the one flat array its numba kernels read (read it, never write it):
        for compiled callers that query the index inside their own kernel."""
        return self._data

    @property
    def facet_count(self) -> int:
        """Number of facets M."""
        return len(self.normals)

    def _check(self, code: int, y: np.ndarray, hint: int) -> None:
        """Raise the PolytopeError of a kernel's failure code (see `kernels._point_error`)."""
        if code == kernels.BAD_SHAPE:
            raise PolytopeError(f"y must have shape (3,), got {np.shape(y)}")
        if code == kernels.NOT_FINITE:
            raise PolytopeError(f"y holds NaN or infinite values: {y}")
        if code == kernels.BAD_HINT:
            raise PolytopeError(
                f"hint must be -1 (none) or a facet index in [0, {self.facet_count}), got {hint}"
            )

    def query(self, y: np.ndarray, hint: int = -1) -> tuple[int, float, np.ndarray]:
        """(nearest facet index, signed distance to the surface, closest surface point).

        `hint` is a facet expected to be near, normally the previous answer (-1: none); it
        only speeds the search up. The closest point is a new array on every call.

        Raises:
            PolytopeError: y is not 3 finite numbers, or hint is neither -1 nor a facet.
        """
        # A query costs a few microseconds, so the checks are the cheapest that keep every
        # input safe: a float64 vector goes to the kernel as it is (which checks its length,
        # finiteness and the hint), anything else through numpy first.
        if type(y) is not np.ndarray or y.dtype is not _FLOAT64 or y.ndim != 1:
            y = _as_point(y)
        if type(hint) is not int:
            hint = self._integer_hint(hint)
        closest = next(self._fresh_points)
        index, signed = kernels.query_point(y, hint, self._data, closest)
        if index < 0:
            self._check(index, y, hint)
        return index, signed, closest

    def query_many(
        self, Y: np.ndarray, hint: int = -1
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """`query` for each row of Y, in parallel (numba). A row within a few facet sizes
        of the one before is seeded with that row's answer (a trajectory), others as `query`
        without a hint; the first row with `hint`. Seeds change the time, never the answer.

        Returns (indices (K,), signed distances (K,), closest points (K, 3)).
        """
        points = self._as_points(Y)
        self._check_hint(hint)
        indices = np.empty(len(points), dtype=np.int64)
        signed = np.empty(len(points))
        closest = np.empty((len(points), 3))
        kernels.query_points(
            points, int(hint), self._seed_step, self._data, indices, signed, closest
        )
        return indices, signed, closest

    def nearest_facets(self, y: np.ndarray, tolerance: float = 0.0, hint: int = -1) -> np.ndarray:
        """The facets whose polygon distance to y is within tolerance (plus `TIE_TOLERANCE`)
        of the smallest, ascending (Algorithm 3.2.3's set J). The first is `query`'s facet."""
        tolerance = self._check_length(tolerance, "tolerance")
        y = _as_point(y)
        if type(hint) is not int:
            hint = self._integer_hint(hint)
        count, facets = kernels.near_facets(y, hint, tolerance, -1.0, True, self._data)
        if count < 0:
            self._check(count, y, hint)
        return facets

    def facets_within(self, y: np.ndarray, radius: float, ascending: bool = True) -> np.ndarray:
        """The facets whose polygon is within `radius` of y (closed), ascending (or, with
        ``ascending=False``, in no particular order, which saves the sort)."""
        radius = self._check_length(radius, "radius")
        y = _as_point(y)
        count, facets = kernels.near_facets(y, -1, 0.0, radius, bool(ascending), self._data)
        if count < 0:
            self._check(count, y, -1)
        return facets

    def nearest_facets_many(
        self, Y: np.ndarray, tolerance: float = 0.0
    ) -> tuple[np.ndarray, np.ndarray]:
        """`nearest_facets` for each row of Y, in CSR form: (indptr (K + 1,), indices); row
        k's facets are indices[indptr[k]:indptr[k + 1]]."""
        tolerance = self._check_length(tolerance, "tolerance")
        points = self._as_points(Y)
        indptr = np.zeros(len(points) + 1, dtype=np.int64)
        return indptr, kernels.near_facets_many(points, tolerance, -1.0, self._data, indptr)

    def facets_within_many(self, Y: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """`facets_within` for each row of Y, in CSR form as `nearest_facets_many`."""
        radius = self._check_length(radius, "radius")
        points = self._as_points(Y)
        indptr = np.zeros(len(points) + 1, dtype=np.int64)
        return indptr, kernels.near_facets_many(points, 0.0, radius, self._data, indptr)

    def contains(self, y: np.ndarray, tolerance: float = 0.0) -> bool:
        """Whether a_i y + b_i <= tolerance for every facet (branch and bound on the tree)."""
        y = _as_point(y)
        if not -math.inf < tolerance < math.inf:
            raise PolytopeError(f"tolerance must be a finite number, got {tolerance}")
        answer = kernels.contains_point(y, float(tolerance), self._data)
        if answer < 0:
            self._check(answer, y, -1)
        return answer == 1

    def contains_many(self, Y: np.ndarray, tolerance: float = 0.0) -> np.ndarray:
        """`contains` for each row of Y: (K,) bools."""
        points = self._as_points(Y)
        inside = np.empty(len(points), dtype=bool)
        kernels.contains_points(points, float(tolerance), self._data, inside)
        return inside

    def facet_distances(
        self, y: np.ndarray, facets: np.ndarray | None = None
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(distance from y to each facet polygon, a_i y + b_i, closest point of each polygon)
        for the facet indices `facets` (default: every facet), by the kernel the queries use.
        """
        y = _as_point(y)
        if not np.all(np.isfinite(y)):
            raise PolytopeError(f"y holds NaN or infinite values: {y}")
        if facets is None:
            facets = np.arange(self.facet_count)
        facets = np.ascontiguousarray(facets, dtype=np.int64).ravel()
        if len(facets) and (facets.min() < 0 or facets.max() >= self.facet_count):
            raise PolytopeError(f"facet indices must be in [0, {self.facet_count})")
        distances = np.empty(len(facets))
        planes = np.empty(len(facets))
        closest = np.empty((len(facets), 3))
        kernels.facet_distances(y, facets, self._data, distances, planes, closest)
        return distances, planes, closest

    def brute_force(self, y: np.ndarray) -> tuple[int, float, np.ndarray]:
        """Reference answer by checking every facet polygon (slow, for tests).

        Same tie rule as `query`; the sign is + iff some a_i y + b_i > 0.
        """
        distance, plane, closest = self.facet_distances(y)
        smallest = distance.min()
        index = int(np.flatnonzero(distance <= smallest + TIE_TOLERANCE)[0])
        signed = float(smallest) if plane.max() > 0.0 else -float(smallest)
        return index, signed, closest[index].copy()

    def _as_points(self, Y: np.ndarray) -> np.ndarray:
        points = np.ascontiguousarray(Y, dtype=np.float64)
        if points.ndim != 2 or points.shape[1] != 3:
            raise PolytopeError(f"Y must have shape (K, 3), got {points.shape}")
        if not np.all(np.isfinite(points)):
            raise PolytopeError("Y holds NaN or infinite values")
        return points

    def _integer_hint(self, hint) -> int:
        """hint as a Python int (numpy integers too), or the PolytopeError of a bad hint."""
        if isinstance(hint, np.integer):
            return int(hint)
        self._check(kernels.BAD_HINT, None, hint)

    def _check_hint(self, hint: int) -> None:
        if not (isinstance(hint, int | np.integer) and -1 <= hint < self.facet_count):
            self._check(kernels.BAD_HINT, None, hint)

    @staticmethod
    def _check_length(value: float, name: str) -> float:
        if type(value) is float and 0.0 <= value < math.inf:  # the common case, cheaply
            return value
        if not (isinstance(value, int | float | np.integer | np.floating) and value == value):
            raise PolytopeError(f"{name} must be a finite number >= 0, got {value!r}")
        value = float(value)
        if not (np.isfinite(value) and value >= 0.0):
            raise PolytopeError(f"{name} must be finite and >= 0, got {value}")
        return value


def PolytopeArrays(polytope) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[np.ndarray]]:
    """(vertices, normals, offsets, facets) of a `Polytope`: FacetLocator's arguments."""
    facets = [polytope.facet_vertices(i) for i in range(polytope.num_facets)]
    return polytope.vertices, polytope.normals, polytope.offsets, facets
