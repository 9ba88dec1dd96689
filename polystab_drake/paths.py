"""Closed paths on a polytope's surface, partitioned into per-facet pieces (thesis section 4.2).

A path sigma: [0, L) -> surface is split into pieces I_j = [a_j, b_j) of arc length, each on one
facet i_j (Assumption 3: the path enters and leaves each facet once, never runs along a ridge).
On its facet a piece is described in the facet's tangent coordinates eta1 = Q_i y by

- rho(eta1): the path-transversal error, whose zero level set is the piece (eq. 4.3), and
- varpi(eta1): the arc coordinate, the projection of eta1 onto the piece (eq. 4.4),

each with its gradient and Hessian, which the nested feedback linearization (eq. 4.5) needs.
Pieces keep their geometry in task-frame coordinates and project it with the tangent basis
they are given, so they do not depend on how a facet's basis was chosen.
"""

import math
from typing import NamedTuple

import numpy as np

from polystab_drake.geometry.locator import TIE_TOLERANCE
from polystab_drake.geometry.mesh_part import MeshPart

LEVEL_SETS = ("distance", "squared")
"""A circle's level set rho (`CirclePiece`): |eta1 - c| - r, or the thesis's |eta1 - c|^2 - r^2."""

SURFACE_TOLERANCE = 1e-9
"""How far (m) a way-point may be from a facet's plane and still lie on it."""


class PathError(ValueError):
    """A path is not a valid closed path on the polytope's surface."""


class PathOffSurfaceError(PathError):
    """The path leaves the polytope's surface (a way-point off it, or a chord through P)."""


class PathReentersFacetError(PathError):
    """The path enters a facet twice (Assumption 3)."""


class PathAlongRidgeError(PathError):
    """A segment of the path runs along a ridge (Assumption 3)."""


class PathCoordinates(NamedTuple):
    """rho and varpi of one piece at eta1, with gradients (2,) and Hessians (2, 2)."""

    transversal_error: float  # rho, eq. (4.3)
    transversal_error_gradient: np.ndarray
    transversal_error_hessian: np.ndarray
    arc_length: float  # varpi, eq. (4.4), in the path's global arc coordinate
    arc_length_gradient: np.ndarray
    arc_length_hessian: np.ndarray


def _Handedness(tangent_basis: np.ndarray, normal: np.ndarray) -> float:
    """+1 if (Q_0, Q_1, a) is right-handed, so counter-clockwise in eta1 is about the normal."""
    return float(np.sign(np.linalg.det(np.vstack([tangent_basis, normal]))))


class CirclePiece:
    """A circle on one facet: centre c (task frame), radius r, travelled counter-clockwise
    seen from outside P (about the facet's outward normal).

    ``level_set="distance"`` (default) uses rho = |eta1 - c| - r: it is the signed radial
    error in metres with a unit gradient, so the gains of table 5.3 give the same radial
    dynamics at any radius and the acceptance "radial error < 0.1 mm" reads rho directly.
    ``level_set="squared"`` is the thesis's eq. (5.1), rho = |eta1 - c|^2 - r^2 (with the
    r^2 fix of docs/thesis_corrections.md): same zero set, but eps is in m^2 and its gradient
    2|eta1 - c| scales the radial bandwidth with r. Both are smooth away from the centre,
    where varpi is undefined.
    """

    def __init__(self, facet: int, center, radius: float, normal, level_set: str = "distance"):
        if level_set not in LEVEL_SETS:
            raise PathError(f"circle level_set must be one of {LEVEL_SETS}, got {level_set!r}")
        self.facet = int(facet)
        self.center = np.asarray(center, dtype=float).reshape(3)
        self.radius = float(radius)
        self.normal = np.asarray(normal, dtype=float).reshape(3)
        self.level_set = level_set
        self.start_arc_length = 0.0
        self.length = 2.0 * np.pi * self.radius

    def Evaluate(self, eta1, tangent_basis) -> PathCoordinates:
        Q = np.asarray(tangent_basis).reshape(2, 3)
        d = np.asarray(eta1, dtype=float).reshape(2) - Q @ self.center
        x, y = d
        R2 = float(d @ d)
        R = np.sqrt(R2)
        if self.level_set == "distance":
            rho = R - self.radius
            rho_gradient = d / R
            rho_hessian = (np.eye(2) - np.outer(d, d) / R2) / R
        else:
            rho = R2 - self.radius**2
            rho_gradient = 2.0 * d
            rho_hessian = 2.0 * np.eye(2)
        # varpi = s r atan2(y, x): arc length at the path's radius (eq. 5.1's 0.05 arctan),
        # s = +1 when counter-clockwise in eta1 is counter-clockwise about the normal.
        scale = _Handedness(Q, self.normal) * self.radius
        varpi = scale * np.arctan2(y, x) % self.length
        varpi_gradient = scale * np.array([-y, x]) / R2
        varpi_hessian = scale * np.array([[2 * x * y, y * y - x * x], [y * y - x * x, -2 * x * y]])
        return PathCoordinates(
            rho, rho_gradient, rho_hessian, varpi, varpi_gradient, varpi_hessian / R2**2
        )

    def Sample(self, count: int = 64) -> np.ndarray:
        """(count, 3) points of the circle, in travel order."""
        e1 = np.cross(self.normal, [1.0, 0.0, 0.0])
        if np.linalg.norm(e1) < 1e-6:
            e1 = np.cross(self.normal, [0.0, 1.0, 0.0])
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(self.normal, e1)
        angle = np.linspace(0.0, 2 * np.pi, count, endpoint=False)[:, None]
        return self.center + self.radius * (np.cos(angle) * e1 + np.sin(angle) * e2)


class PolylinePiece:
    """Consecutive straight segments of a polyline on one facet.

    On each segment rho is the signed distance to the segment's line (positive to the left of
    the travel direction, seen from outside P) and varpi the arc length; the segment is the
    one nearest eta1 (eq. 4.4's arg-min). Both are affine, so their Hessians are zero.
    """

    def __init__(self, facet: int, points, normal, start_arc_length: float):
        self.facet = int(facet)
        self.points = np.asarray(points, dtype=float).reshape(-1, 3)
        self.normal = np.asarray(normal, dtype=float).reshape(3)
        lengths = np.linalg.norm(np.diff(self.points, axis=0), axis=1)
        self.start_arc_length = float(start_arc_length)
        self._segment_starts = self.start_arc_length + np.concatenate([[0.0], np.cumsum(lengths)])
        self.length = float(lengths.sum())
        # Tangent basis (bytes) -> its projected segments: a memo of the pure function
        # `_Segments` (the controller evaluates the piece with its facet's one basis every
        # control step), not state.
        self._segments: dict[bytes, list[tuple]] = {}

    def _Segments(self, Q: np.ndarray) -> list[tuple]:
        """Per segment, in eta1 coordinates of the basis Q: (start, direction, length, arc
        at start, left normal) with start and direction as floats and arrays."""
        key = Q.tobytes()
        segments = self._segments.get(key)
        if segments is None:
            handedness = _Handedness(Q, self.normal)
            segments = []
            for k in range(len(self.points) - 1):
                start, end = Q @ self.points[k], Q @ self.points[k + 1]
                length = float(np.linalg.norm(end - start))
                direction = (end - start) / length
                left = handedness * np.array([-direction[1], direction[0]])
                segments.append((start, direction, length, float(self._segment_starts[k]), left))
            self._segments[key] = segments
        return segments

    def Evaluate(self, eta1, tangent_basis) -> PathCoordinates:
        Q = np.asarray(tangent_basis, dtype=float).reshape(2, 3)
        e0, e1 = float(eta1[0]), float(eta1[1])
        best = None
        # Scalar arithmetic: numpy's per-call overhead on 2-vectors cost ~70 us a step.
        for start, direction, length, arc0, left in self._Segments(Q):
            s0, s1 = float(start[0]), float(start[1])
            d0, d1 = float(direction[0]), float(direction[1])
            along = d0 * (e0 - s0) + d1 * (e1 - s1)
            clamped = min(max(along, 0.0), length)
            gap = math.hypot(e0 - (s0 + clamped * d0), e1 - (s1 + clamped * d1))
            if best is None or gap < best[0] - TIE_TOLERANCE:
                best = (gap, s0, s1, direction, along, arc0, left)
        _, s0, s1, direction, along, arc0, left = best
        zero = np.zeros((2, 2))
        rho = float(left[0]) * (e0 - s0) + float(left[1]) * (e1 - s1)
        return PathCoordinates(rho, left.copy(), zero, arc0 + along, direction.copy(), zero)

    def Sample(self, count: int = 0) -> np.ndarray:
        return self.points


class SurfacePath:
    """A closed path on a polytope's surface, as per-facet pieces in travel order.

    Build one with `CirclePath` or `PolylinePath`.
    """

    def __init__(self, pieces, length: float | None = None, samples=None):
        self.pieces = list(pieces)
        # A coverage course's pieces hold many visits each, not one interval each: its
        # length is given (`painting.coverage`); otherwise the pieces' sum.
        self.length = float(sum(p.length for p in self.pieces) if length is None else length)
        self._piece_of_facet = {piece.facet: piece for piece in self.pieces}
        # A course on a curved region: its points on the part in travel order, 1 mm apart
        # (its pieces overlap, each extended beyond its facet); None: the pieces' own.
        self.samples = None if samples is None else np.asarray(samples, dtype=float)

    @property
    def facets(self) -> list[int]:
        """The facets the path passes through, in travel order (i_1, ..., i_q)."""
        return [piece.facet for piece in self.pieces]

    @property
    def intervals(self) -> list[tuple[float, float]]:
        """The arc-length intervals I_j = [a_j, b_j) of the pieces."""
        return [(p.start_arc_length, p.start_arc_length + p.length) for p in self.pieces]

    def PieceOnFacet(self, facet: int):
        """The piece on `facet`, or None if the path does not pass through it."""
        return self._piece_of_facet.get(int(facet))

    def Sample(self) -> np.ndarray:
        """(K, 3) points along the path (task frame), for drawing and nearest-point queries."""
        if self.samples is not None:
            return self.samples
        return np.vstack([piece.Sample() for piece in self.pieces])


def _FacetsHolding(polytope, point, tolerance) -> list[int]:
    """The facets whose closed polygon holds `point`, to `tolerance` (empty if it is off the
    surface): inside P to the tolerance, and within it of the polygon (the facet index)."""
    point = np.asarray(point, dtype=float)
    if not polytope.contains(point, tolerance):
        return []
    return [int(i) for i in polytope.facets_within(point, tolerance)]


def _FirstOffFacet(part, points: np.ndarray, facet: int, tolerance: float):
    """The first of `points` (K x 3) farther than `tolerance` from `facet` of `part` (its
    outline may be non-convex: `part.facets_within`), or None."""
    for point, held in zip(points, part.facets_within(points, tolerance), strict=True):
        if facet not in held:
            return point
    return None


def _CheckSegmentsOnFacets(part, points, segment_facets, tolerance, spacing=1e-3) -> None:
    """Each segment of a closed polyline stays on its facet (checked at points `spacing`
    apart): on a non-convex facet (an L-shaped face) two ends on it do not make a chord on it.

    Raises:
        PathOffSurfaceError: a segment leaves its facet."""
    count = len(points)
    for k, facet in enumerate(segment_facets):
        following = (k + 1) % count
        start, end = points[k], points[following]
        steps = max(2, int(np.ceil(np.linalg.norm(end - start) / spacing)))
        samples = start + np.linspace(0.0, 1.0, steps + 1)[1:-1, None] * (end - start)
        off = _FirstOffFacet(part, samples, facet, tolerance)
        if off is not None:
            raise PathOffSurfaceError(
                f"the segment from way-point {k} {start.tolist()} to {following} "
                f"{end.tolist()} leaves facet {facet} at {np.round(off, 6).tolist()} "
                "(its outline is not convex: put a way-point where the path turns on it)"
            )


def CirclePath(
    polytope,
    center,
    radius: float,
    *,
    level_set: str = "distance",
    tolerance: float = SURFACE_TOLERANCE,
) -> SurfacePath:
    """A circle on one facet of `polytope` (section 5.2.1): one piece, I_1 = [0, 2 pi r).

    Raises:
        PathOffSurfaceError: the centre is not on a facet, or the circle leaves its facet.
    """
    center = np.asarray(center, dtype=float).reshape(3)
    if not radius > 0:
        raise PathError(f"the circle's radius must be positive, got {radius}")
    facets = _FacetsHolding(polytope, center, tolerance)
    if len(facets) != 1:
        raise PathOffSurfaceError(
            f"the circle's centre {center.tolist()} is not inside one facet of the polytope "
            f"(it lies on facets {facets})"
        )
    (facet,) = facets
    normal = polytope.normals[facet]
    if isinstance(polytope, MeshPart):  # a facet's outline may be non-convex: its ring, 1 mm
        Q = polytope.tangent_bases[facet]
        angles = np.linspace(0.0, 2 * np.pi, max(16, int(np.ceil(2 * np.pi * radius / 1e-3))))
        ring = center + radius * (np.cos(angles)[:, None] * Q[0] + np.sin(angles)[:, None] * Q[1])
        off = _FirstOffFacet(polytope, ring, facet, tolerance)
        if off is not None:
            raise PathOffSurfaceError(
                f"the circle of radius {radius} about {center.tolist()} leaves facet "
                f"{facet} at {np.round(off, 6).tolist()}"
            )
        return SurfacePath([CirclePiece(facet, center, radius, normal, level_set)])
    # The circle stays on the facet iff its centre is at least r from every edge's line.
    corners = polytope.vertices[polytope.facet_vertices(facet)]
    for a, b in zip(corners, np.roll(corners, -1, axis=0), strict=True):
        edge = (b - a) / np.linalg.norm(b - a)
        offset = center - a
        clearance = np.linalg.norm(offset - (offset @ edge) * edge)
        if clearance < radius - tolerance:
            raise PathOffSurfaceError(
                f"the circle of radius {radius} about {center.tolist()} leaves facet {facet}: "
                f"an edge is {clearance:.4g} m from its centre"
            )
    return SurfacePath([CirclePiece(facet, center, radius, normal, level_set)])


def PolylinePath(polytope, way_points, *, tolerance: float = SURFACE_TOLERANCE) -> SurfacePath:
    """A closed polyline through `way_points` (K x 3, task frame; the last joins the first).

    Each segment must lie on one facet: way-points on the surface, and every ridge crossing a
    way-point (a chord between two facets cuts through P). Consecutive segments on the same
    facet form one piece; the pieces are in travel order from the first way-point's segment.

    Raises:
        PathOffSurfaceError: a way-point is off the surface or a segment leaves it.
        PathAlongRidgeError: a segment lies on a ridge (on two facets at once).
        PathReentersFacetError: the path enters a facet twice.
        PathError: fewer than three way-points, or two consecutive ones coincide.
    """
    points = np.asarray(way_points, dtype=float)
    if points.ndim != 2 or points.shape[1] != 3 or len(points) < 3:
        raise PathError(
            f"a closed polyline needs at least 3 way-points (K x 3), got {points.shape}"
        )
    holders = []
    for k, point in enumerate(points):
        facets = _FacetsHolding(polytope, point, tolerance)
        if not facets:
            raise PathOffSurfaceError(
                f"way-point {k} {point.tolist()} is not on the polytope's surface (distance "
                f"{float(polytope.distance_to_surface(point)):.4g} m)"
            )
        holders.append(set(facets))
    segment_facets = []
    count = len(points)
    for k in range(count):
        following = (k + 1) % count
        if np.linalg.norm(points[following] - points[k]) <= tolerance:
            raise PathError(f"way-points {k} and {following} coincide")
        common = holders[k] & holders[following]
        if not common:
            raise PathOffSurfaceError(
                f"the segment from way-point {k} {points[k].tolist()} to {following} "
                f"{points[following].tolist()} leaves the surface: its ends share no facet "
                "(put a way-point where it crosses the ridge)"
            )
        if len(common) > 1:
            raise PathAlongRidgeError(
                f"the segment from way-point {k} to {following} runs along the ridge of "
                f"facets {sorted(common)} (Assumption 3)"
            )
        segment_facets.append(common.pop())
    if isinstance(polytope, MeshPart):  # a facet's outline may be non-convex
        _CheckSegmentsOnFacets(polytope, points, segment_facets, tolerance)
    # Start at a facet change so that no piece wraps around the first way-point.
    changes = [k for k in range(count) if segment_facets[k] != segment_facets[k - 1]]
    first = changes[0] if changes else 0
    order = [(first + k) % count for k in range(count)]
    runs = []
    for k in order:
        if runs and runs[-1][0] == segment_facets[k]:
            runs[-1][1].append(k)
        else:
            runs.append((segment_facets[k], [k]))
    seen = set()
    pieces = []
    arc = 0.0
    for facet, segments in runs:
        if facet in seen:
            raise PathReentersFacetError(
                f"the path enters facet {facet} twice (Assumption 3): a path may cross each "
                "facet once"
            )
        seen.add(facet)
        corners = [points[k] for k in segments] + [points[(segments[-1] + 1) % count]]
        piece = PolylinePiece(facet, corners, polytope.normals[facet], arc)
        pieces.append(piece)
        arc += piece.length
    return SurfacePath(pieces)


class CoursePiece:
    """Straight segments joined by circular arcs on one facet, tangent where they meet (a
    course with smooth turns: `painting.coverage`'s raster).

    `elements` are ("line", start, end) and ("arc", center, radius, start, sweep) tuples in
    travel order (task frame; `sweep` in rad, positive counter-clockwise about the facet's
    outward normal), one after another from `start_arc_length`, or, for a course over several
    facets that visits this one many times, each from its own arc coordinate in `arcs`. On
    the element nearest eta1, rho is the signed distance to it (positive to the left of
    travel, seen from outside P) and varpi the arc length along the course; on an arc both
    are the circle's (`CirclePiece`), with their Hessians.
    """

    def __init__(self, facet: int, elements, normal, start_arc_length: float = 0.0, arcs=None):
        self.facet = int(facet)
        self.normal = np.asarray(normal, dtype=float).reshape(3)
        self.elements = []
        arc = float(start_arc_length)
        total = 0.0
        for k, element in enumerate(elements):
            if arcs is not None:  # a course's elements on this facet, not one after another
                arc = float(arcs[k])
            if element[0] == "line":
                start, end = (np.asarray(p, dtype=float) for p in element[1:])
                length = float(np.linalg.norm(end - start))
                self.elements.append(("line", start, end, arc))
            else:
                center, radius, start, sweep = element[1:]
                center, start = np.asarray(center, dtype=float), np.asarray(start, dtype=float)
                length = abs(float(sweep)) * float(radius)
                self.elements.append(("arc", center, float(radius), start, float(sweep), arc))
            arc += length
            total += length
        if arcs is None:
            self.start_arc_length = float(start_arc_length)
            self.length = arc - self.start_arc_length
        else:
            self.start_arc_length = float(min(arcs))
            self.length = total  # of this facet's elements (the course's is its path's)

    def _Coordinates(self, element, eta, Q, handedness):
        """(gap, PathCoordinates) of one element at eta."""
        zero = np.zeros((2, 2))
        if element[0] == "line":
            _, start, end, arc0 = element
            s, e = Q @ start, Q @ end
            length = float(np.linalg.norm(e - s))
            direction = (e - s) / length
            left = handedness * np.array([-direction[1], direction[0]])
            along = float(direction @ (eta - s))
            clamped = min(max(along, 0.0), length)
            gap = float(np.linalg.norm(eta - (s + clamped * direction)))
            rho = float(left @ (eta - s))
            return gap, PathCoordinates(rho, left, zero, arc0 + along, direction, zero)
        _, center, radius, start, sweep, arc0 = element
        c = Q @ center
        u0 = Q @ start - c
        d = eta - c
        x, y = d
        R2 = float(d @ d)
        R = math.sqrt(R2)
        if R < 1e-12:  # at the centre: the arc is `radius` away, never the nearest element
            zero2 = np.zeros(2)
            return radius, PathCoordinates(radius, zero2, zero, arc0, zero2, zero)
        turn = math.copysign(1.0, sweep) * handedness  # +1: counter-clockwise in eta
        angle = math.atan2(u0[0] * y - u0[1] * x, float(u0 @ d)) * turn  # along the travel
        if angle < abs(sweep) / 2 - math.pi:  # nearer the end than the start: past it
            angle += 2 * math.pi
        within = 0.0 <= angle <= abs(sweep)
        ends = (Q @ start, c + _Rotate(u0, turn * abs(sweep)))
        gap = abs(R - radius) if within else min(float(np.linalg.norm(eta - p)) for p in ends)
        # Turning left (counter-clockwise about the normal) the centre is on the left.
        side = 1.0 if sweep > 0 else -1.0
        rho = side * (radius - R)
        rho_gradient = -side * d / R
        rho_hessian = -side * (np.eye(2) - np.outer(d, d) / R2) / R
        scale = turn * radius
        varpi_gradient = scale * np.array([-y, x]) / R2
        varpi_hessian = (
            scale * np.array([[2 * x * y, y * y - x * x], [y * y - x * x, -2 * x * y]]) / R2**2
        )
        return gap, PathCoordinates(
            rho, rho_gradient, rho_hessian, arc0 + radius * angle, varpi_gradient, varpi_hessian
        )

    def Evaluate(self, eta1, tangent_basis) -> PathCoordinates:
        Q = np.asarray(tangent_basis, dtype=float).reshape(2, 3)
        eta = np.asarray(eta1, dtype=float).reshape(2)
        handedness = _Handedness(Q, self.normal)
        best = None
        for element in self.elements:
            gap, coordinates = self._Coordinates(element, eta, Q, handedness)
            if best is None or gap < best[0] - TIE_TOLERANCE:
                best = (gap, coordinates)
        return best[1]

    def Sample(self, count: int = 0) -> np.ndarray:
        """Points along the course (task frame), every arc in steps of at most 10 degrees."""
        points = []
        for element in self.elements:
            if element[0] == "line":
                points += [element[1], element[2]]
            else:
                _, center, radius, start, sweep, _ = element
                steps = max(2, int(math.ceil(abs(sweep) / math.radians(10))) + 1)
                u = start - center
                v = np.cross(self.normal, u)
                for angle in np.linspace(0.0, sweep, steps):
                    points.append(center + math.cos(angle) * u + math.sin(angle) * v)
        return np.asarray(points)


def _Rotate(vector: np.ndarray, angle: float) -> np.ndarray:
    """A 2-vector turned counter-clockwise by `angle`."""
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * vector[0] - s * vector[1], s * vector[0] + c * vector[1]])
