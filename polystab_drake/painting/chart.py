"""A curved region of the part flattened into course coordinates (docs/painting.md, "Curved
regions").

The region and a band of the part around it (its smooth neighbours: ridges that turn by less
than `SMOOTH_DEGREES`) are flattened as rigidly as possible: the local/global iteration of
Liu et al., "A local/global approach to mesh parameterization" (2008), each facet's chart
polygon its own polygon turned and moved to fit, the chart positions of shared vertices
shared. On each facet the chart and the facet are related by the affine map through its
vertices, so a straight line of the chart is straight on every facet and continuous across
every ridge, and a course laid out in the chart (passes, turns, the return leg) is laid on
the part facet by facet (`SurfaceChart.Lay`). The chart's stretch over the region (the
affine maps' singular values) is how far the passes' spacing on the part can differ from
the spacing in the chart: at most `MAX_STRETCH`.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sparse
from scipy.sparse.linalg import splu
from scipy.spatial import cKDTree

from polystab_drake.geometry import Polytope
from polystab_drake.geometry.vectors import Cross

SMOOTH_DEGREES = 10.0  # a ridge turning by less is inside a curved sheet
MAX_STRETCH = 0.05  # the chart's largest stretch over the region (5 %)
SAMPLE_STEP = 1e-4  # m: the course sampled this finely in the chart to lay it
BAND = 0.02  # the band's weight in the flattening, the region's 1: the region flattened best
LOCATE_TOLERANCE = 1e-4  # m: nearer a facet's polygon a chart point is on it (polygons of more
# than 3 vertices, fitted in the least squares, leave gaps of up to 2e-5 m between them)


class ChartError(ValueError):
    """The region cannot be flattened into one chart."""


class LeavesChartError(ChartError):
    """A course laid out in the chart leaves it."""


class SurfaceChart:
    """Course coordinates (a, u) over a curved region and a band around it (module
    docstring): a along the raster direction d, u along c = n x d (n the region's mean
    normal), from the region's centroid, at the region's centre facet exactly the facet's
    directions.

    Attributes: `facets` (the region's), `support` (the facets the chart covers), `edges`
    (the region's border in (a, u): (a0, u0, a1, u1) each), `stretch` (the largest relative
    stretch over the region), `direction`, `across`, `origins` (the centre facet's centroid).
    """

    def __init__(self, polytope: Polytope, facets, direction, reach: float):
        self.polytope = polytope
        region = sorted({int(f) for f in facets})
        normals = polytope.normals[region]
        mean = (polytope.facet_areas[region][:, None] * normals).sum(axis=0)
        if not np.linalg.norm(mean) > 1e-9:
            raise ChartError(f"the facets {region} face opposite ways (their mean normal is 0)")
        mean /= np.linalg.norm(mean)
        d = np.asarray(direction, dtype=float)
        d = d - (d @ mean) * mean
        if not np.linalg.norm(d) > 1e-9:
            raise ChartError(f"the raster direction {list(direction)} is normal to the region")
        d /= np.linalg.norm(d)
        self.direction, self.across, self.normal = d, np.cross(mean, d), mean
        self.facets = region
        self.name = f"the region of {len(region)} facets"
        self._Support(region, reach)
        self._Flatten()
        self._Maps()
        self._Align(region)
        jacobians = self.jacobians[[self.slot[f] for f in region]]
        singular = np.linalg.svd(jacobians, compute_uv=False)
        worst = np.abs(singular - 1.0).max(axis=1)
        self.stretch = float(worst.max())
        if self.stretch > MAX_STRETCH:
            raise ChartError(
                f"the region is too curved to flatten into one chart: facet "
                f"{region[int(np.argmax(worst))]} is stretched by {100 * self.stretch:.1f} % "
                f"(at most {100 * MAX_STRETCH:g} %): a smaller region"
            )
        counts = {}
        for f in region:
            loop = polytope.facet_vertices(f)
            for k in range(len(loop)):
                edge = (int(loop[k]), int(loop[(k + 1) % len(loop)]))
                counts[frozenset(edge)] = counts.get(frozenset(edge), 0) + 1
        self.edges = []
        for f in region:
            loop = polytope.facet_vertices(f)
            for k in range(len(loop)):
                v, w = int(loop[k]), int(loop[(k + 1) % len(loop)])
                if counts[frozenset((v, w))] == 1:
                    (a0, u0), (a1, u1) = self.chart[self.local[v]], self.chart[self.local[w]]
                    self.edges.append((a0, u0, a1, u1))
        centre = region[int(np.argmax(normals @ mean))]
        self.origins = [polytope.facet_centroids[centre]]

    def _Support(self, region, reach):
        """The region and every facet within `reach` of it joined to it by smooth ridges."""
        polytope = self.polytope
        smooth = math.cos(math.radians(SMOOTH_DEGREES))
        normals = polytope.normals
        pairs = polytope.ridge_facets
        turn = np.einsum("ij,ij->i", normals[pairs[:, 0]], normals[pairs[:, 1]])
        inside = set(region)
        member = np.zeros(polytope.num_facets, dtype=bool)
        member[region] = True
        sharp = np.flatnonzero(member[pairs[:, 0]] & member[pairs[:, 1]] & (turn < smooth))
        if len(sharp):
            i, j = (int(f) for f in pairs[sharp[0]])
            raise ChartError(
                f"the ridge of facets {i} and {j} turns by "
                f"{math.degrees(math.acos(min(1.0, turn[sharp[0]]))):.1f} degrees (a curved "
                f"region turns by less than {SMOOTH_DEGREES:g} at every ridge)"
            )
        neighbours = {}
        for i, j in pairs[turn >= smooth].tolist():
            neighbours.setdefault(i, []).append(j)
            neighbours.setdefault(j, []).append(i)
        tree = cKDTree(polytope.facet_centroids[region])
        seen = {region[0]}
        queue = [region[0]]
        while queue:
            f = queue.pop()
            for g in neighbours.get(f, []):
                if g in seen:
                    continue
                if g in inside or tree.query(polytope.facet_centroids[g])[0] <= reach:
                    seen.add(g)
                    queue.append(g)
        if not inside <= seen:
            apart = sorted(inside - seen)[0]
            raise ChartError(
                f"the region's facets are not connected: facet {apart} shares no ridge with "
                f"facet {region[0]}'s side of the region"
            )
        self.support = sorted(seen)
        self.slot = {f: k for k, f in enumerate(self.support)}

    def _Flatten(self, iterations: int = 20):
        """The chart positions of the support's vertices (local/global iteration)."""
        polytope = self.polytope
        loops = [polytope.facet_vertices(f) for f in self.support]
        used = np.unique(np.concatenate(loops))
        self.vertices = used
        self.local = {int(v): k for k, v in enumerate(used)}
        points = polytope.vertices[used]
        centre = polytope.facet_centroids[self.facets].mean(axis=0)
        basis = np.array([self.direction, self.across])
        chart = (points - centre) @ basis.T  # the start: the region's mean plane
        # Each facet's vertices in its own plane, centred: X_f (k x 2).
        groups = {}
        for slot, loop in enumerate(loops):
            groups.setdefault(len(loop), []).append((slot, [self.local[int(v)] for v in loop]))
        self._groups = []
        rows, cols, values = [], [], []
        for k, members in groups.items():
            index = np.array([m[1] for m in members])  # (F, k)
            slots = np.array([m[0] for m in members])
            Q = polytope.tangent_bases[np.array(self.support)[slots]]  # (F, 2, 3)
            local = np.einsum("fij,fkj->fki", Q, polytope.vertices[used[index]])
            local -= local.mean(axis=1, keepdims=True)
            weight = np.where(np.isin(np.array(self.support)[slots], self.facets), 1.0, BAND)
            self._groups.append((slots, index, local, weight))
            centring = np.eye(k) - 1.0 / k
            rows.append(np.repeat(index, k, axis=1).ravel())
            cols.append(np.tile(index, (1, k)).ravel())
            values.append((weight[:, None] * centring.ravel()[None, :]).ravel())
        n = len(used)
        L = sparse.csr_array(
            (np.concatenate(values), (np.concatenate(rows), np.concatenate(cols))), shape=(n, n)
        ).tocsc()
        free = np.arange(1, n)  # vertex 0 pinned (the chart's translation)
        solve = splu(L[free][:, free].tocsc())
        pinned = chart[0].copy()
        for _ in range(iterations):
            rhs = np.zeros((n, 2))
            for _slots, index, local, weight in self._groups:
                mine = chart[index]
                mine = mine - mine.mean(axis=1, keepdims=True)
                M = np.einsum("fki,fkj->fij", local, mine)  # X^T A
                W, _, Zt = np.linalg.svd(M)
                R = np.einsum("fji,fkj->fik", Zt, W)  # Z W^T
                flip = np.linalg.det(R) < 0
                if flip.any():
                    Zt[flip, -1, :] *= -1
                    R = np.einsum("fji,fkj->fik", Zt, W)
                target = weight[:, None, None] * np.einsum("fki,fji->fkj", local, R)  # X R^T
                np.add.at(rhs, index.ravel(), target.reshape(-1, 2))
            rhs = rhs[free] - L[free][:, [0]].toarray() @ pinned[None, :]
            chart = np.vstack([pinned, solve.solve(rhs)])
        self.chart = chart

    def _Maps(self):
        """Each support facet's affine maps: p = P + J (X - X0), X = X0 + K (p - P)."""
        polytope = self.polytope
        count = len(self.support)
        self.points3 = np.zeros((count, 3))
        self.points2 = np.zeros((count, 2))
        self.jacobians = np.zeros((count, 3, 2))
        self.inverses = np.zeros((count, 2, 3))
        for slots, index, _, _ in self._groups:
            P = polytope.vertices[self.vertices[index]]  # (F, k, 3)
            X = self.chart[index]  # (F, k, 2)
            P0, X0 = P.mean(axis=1), X.mean(axis=1)
            dP, dX = P - P0[:, None], X - X0[:, None]
            # Least squares (exact for a triangle): J = dP^T dX (dX^T dX)^-1, K = J^+.
            J = np.einsum("fki,fkj->fij", dP, dX) @ np.linalg.inv(
                np.einsum("fki,fkj->fij", dX, dX)
            )
            self.points3[slots], self.points2[slots] = P0, X0
            self.jacobians[slots] = J
            self.inverses[slots] = np.linalg.inv(np.einsum("fki,fkj->fij", J, J)) @ np.swapaxes(
                J, 1, 2
            )

    def _Align(self, region):
        """Turns and moves the chart: a along d at the region's centre facet, the origin at
        the region's chart centroid."""
        centre = region[int(np.argmax(self.polytope.normals[region] @ self.normal))]
        k = self.slot[centre]
        w = self.inverses[k] @ self.direction
        angle = math.atan2(w[1], w[0])
        c, s = math.cos(-angle), math.sin(-angle)
        R = np.array([[c, -s], [s, c]])
        slots = [self.slot[f] for f in region]
        origin = self.points2[slots].mean(axis=0)
        self.chart = (self.chart - origin) @ R.T
        self.points2 = (self.points2 - origin) @ R.T
        self.jacobians = self.jacobians @ R.T
        self.inverses = R @ self.inverses
        # Each support facet's chart polygon as half-planes n . X <= b (counter-clockwise).
        width = max(len(index[0]) for _, index, _, _ in self._groups)
        self.edge_normals = np.zeros((len(self.support), width, 2))
        self.edge_offsets = np.full((len(self.support), width), np.inf)
        self.radius2 = np.zeros(len(self.support))  # each chart polygon's reach from its centre
        for slots_, index, _, _ in self._groups:
            # The facet's own polygon through its own map (a triangle: its chart vertices;
            # a polygon, whose vertices the flattening fits in the least squares: convex).
            P = self.polytope.vertices[self.vertices[index]]
            corners = self.points2[slots_][:, None] + np.einsum(
                "fij,fkj->fki", self.inverses[slots_], P - self.points3[slots_][:, None]
            )  # (F, k, 2)
            step = np.roll(corners, -1, axis=1) - corners
            outward = np.stack([step[..., 1], -step[..., 0]], axis=-1)
            length = np.linalg.norm(outward, axis=-1, keepdims=True)
            short = length[..., 0] < 1e-9  # an edge of a vertex split by growing: no edge
            outward = np.where(short[..., None], 0.0, outward / np.maximum(length, 1e-300))
            k = index.shape[1]
            self.edge_normals[slots_, :k] = outward
            offsets = np.einsum("fki,fki->fk", outward, corners)
            self.edge_offsets[slots_, :k] = np.where(short, np.inf, offsets)
            self.radius2[slots_] = np.linalg.norm(
                corners - self.points2[slots_][:, None], axis=-1
            ).max(axis=1)
        self._tree = cKDTree(self.points2)

    def Coordinates(self, points, facet: int) -> tuple[np.ndarray, np.ndarray]:
        """(a, u) of points on `facet` (task frame; its affine map)."""
        k = self.slot[facet]
        local = np.asarray(points, dtype=float) - self.points3[k]
        flat = self.points2[k] + local @ self.inverses[k].T
        return flat[..., 0], flat[..., 1]

    def Point(self, a: float, u: float, facet: int) -> np.ndarray:
        """The point of `facet`'s plane at (a, u) (task frame; extrapolated beyond it)."""
        k = self.slot[facet]
        return self.points3[k] + self.jacobians[k] @ (np.array([a, u]) - self.points2[k])

    def Locate(self, flat: np.ndarray, grow: float = 0.0) -> np.ndarray:
        """(P,) the support facet (its slot) whose chart polygon, grown by `grow`, holds
        each chart point; -1 where none does."""
        flat = np.atleast_2d(flat)
        count = min(12, len(self.support))
        _, near = self._tree.query(flat, k=count)
        near = near.reshape(len(flat), count)
        # The candidate the point is least outside of: a polygon's own map and its
        # neighbours' agree on their edge to the flattening's fit (exactly for triangles).
        outside = (
            np.einsum("pcki,pi->pck", self.edge_normals[near], flat) - self.edge_offsets[near]
        ).max(axis=2)  # (P, count)
        best = np.argmin(outside, axis=1)
        found = near[np.arange(len(flat)), best]
        found[outside[np.arange(len(flat)), best] > grow + LOCATE_TOLERANCE] = -1
        return found

    def Map(self, flat: np.ndarray, slots: np.ndarray) -> np.ndarray:
        """(P, 3) chart points mapped by their facets' (slots') affine maps."""
        return self.points3[slots] + np.einsum(
            "pij,pj->pi", self.jacobians[slots], flat - self.points2[slots]
        )

    def _Osculating(self, element, flat, at, slot, cumulative, indices):
        """The arc's piece on a facet: the osculating circle, at the anchor `at` (the chart
        point `flat`), of the arc's image under the facet's affine map (an ellipse), so
        position, direction and curvature are exact there; it starts and ends where the
        part's arc length from the anchor says."""
        _, centre, radius, _, sweep = element
        first, anchor, last = indices
        turn = math.copysign(1.0, sweep)
        offset = flat - np.asarray(centre)
        tangent = turn * np.array([-offset[1], offset[0]]) / np.linalg.norm(offset)
        J = self.jacobians[slot]
        travel = J @ tangent
        speed = float(np.linalg.norm(travel))
        area = math.sqrt(max(float(np.linalg.det(J.T @ J)), 0.0))  # the facet's area scale
        curvature_radius = radius * speed**3 / area
        normal = self.polytope.normals[self.support[slot]]
        left = Cross(normal, travel / speed)  # the centre's side: left turning ccw
        centre3 = at + turn * curvature_radius * left
        back = float(cumulative[anchor] - cumulative[first]) / curvature_radius
        start = centre3 + _Rotate(at - centre3, normal, -turn * back)
        sweep3 = turn * float(cumulative[last] - cumulative[first]) / curvature_radius
        return ("arc", centre3, curvature_radius, start, sweep3)

    def Lay(self, elements, margin: float):
        """Lays chart elements on the part: ("line", X0, X1) and ("arc", centre, radius,
        start angle, sweep) in (a, u), in travel order, one after another.

        Returns ([(facet, element, arc)], starts, samples, length):
        - on every support facet whose chart polygon grown by `margin` an element crosses,
          that part of it mapped by the facet's affine map (a line stays a line; an arc
          becomes the osculating circle of its image, an ellipse, at a point it has on the
          facet itself, the anchor), with the course's arc length on the part where it
          begins (exact at the anchor);
        - each element's start: (arc length on the part (m), its first point, task frame);
        - the course's points on the part, every `SAMPLE_STEP`;
        - its length on the part (m).

        Raises:
            ChartError: the course leaves the chart (the part's smooth surface around the
                region).
        """
        laid, samples, starts = [], [], []
        arc = 0.0
        for element in elements:
            flat, length = _Samples(element)
            slots = self.Locate(flat)
            if (slots < 0).any():
                where = flat[int(np.argmax(slots < 0))]
                raise LeavesChartError(
                    f"the course leaves the part's smooth surface around the region at "
                    f"(a, u) = ({where[0]:.4g}, {where[1]:.4g}) m (a sharp ridge or the "
                    "part's border): a smaller region or spacing"
                )
            points = self.Map(flat, slots)
            cumulative = arc + np.concatenate(
                [[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=1))]
            )
            samples.append(points[:-1])
            starts.append((arc, points[0]))
            # The support facets near the element, and the samples inside each one, grown.
            coarse = flat[:: max(1, int(1e-3 / SAMPLE_STEP))]
            near = self._tree.query_ball_point(coarse, margin + self.radius2.max() + 1e-3)
            candidates = np.unique(np.concatenate([np.asarray(n, dtype=int) for n in near]))
            inside = (
                np.einsum("cki,pi->cpk", self.edge_normals[candidates], flat)
                <= self.edge_offsets[candidates][:, None, :] + margin
            ).all(axis=2)  # (C, K)
            for slot, row in zip(candidates.tolist(), inside, strict=True):
                if not row.any():
                    continue
                own = np.flatnonzero(slots == slot)  # the samples on the facet itself
                for first, last in _Runs(row):
                    if last == first:
                        continue
                    facet = self.support[slot]
                    mine = own[(own >= first) & (own <= last)]
                    # Exact at the anchor, a sample on the facet itself: beyond it, the
                    # facet's map extrapolated differs from its neighbours' by their stretch.
                    if len(mine):
                        anchor = int(mine[len(mine) // 2])
                    else:  # passing beside the facet: anchored where it comes nearest
                        gaps = np.linalg.norm(flat[first : last + 1] - self.points2[slot], axis=1)
                        anchor = first + int(np.argmin(gaps))
                    start = self.Point(*flat[first], facet)
                    at = self.Point(*flat[anchor], facet)
                    if element[0] == "line":
                        piece = ("line", start, self.Point(*flat[last], facet))
                        along = float(np.linalg.norm(at - start))
                    else:
                        piece = self._Osculating(element, flat[anchor], at, slot, cumulative,
                                                 (first, anchor, last))  # fmt: skip
                        along = float(cumulative[anchor] - cumulative[first])
                    laid.append((facet, piece, float(cumulative[anchor]) - along))
            arc = float(cumulative[-1])
        return laid, starts, np.vstack(samples), arc


def _Rotate(vector: np.ndarray, normal: np.ndarray, angle: float) -> np.ndarray:
    """`vector` (normal to `normal`) turned by `angle` about `normal`."""
    return math.cos(angle) * vector + math.sin(angle) * Cross(normal, vector)


def _Samples(element) -> tuple[np.ndarray, float]:
    """(K, 2) chart points along an element, at most SAMPLE_STEP apart, ends included; its
    chart length."""
    if element[0] == "line":
        _, X0, X1 = element
        length = float(np.linalg.norm(np.subtract(X1, X0)))
        count = max(2, int(math.ceil(length / SAMPLE_STEP)) + 1)
        t = np.linspace(0.0, 1.0, count)[:, None]
        return np.asarray(X0) + t * (np.asarray(X1) - np.asarray(X0)), length
    _, centre, radius, angle0, sweep = element
    length = abs(sweep) * radius
    count = max(2, int(math.ceil(length / SAMPLE_STEP)) + 1)
    angles = angle0 + np.linspace(0.0, sweep, count)
    return np.asarray(centre) + radius * np.column_stack([np.cos(angles), np.sin(angles)]), length


def _Runs(mask: np.ndarray) -> list[tuple[int, int]]:
    """(first, last) index of each run of True."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1) - 1
    return list(zip(starts.tolist(), stops.tolist(), strict=True))
