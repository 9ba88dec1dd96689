"""A coverage course on one facet: a boustrophedon of straight passes joined by smooth turns,
closed by a return leg, as a `SurfacePath` (docs/painting.md, "The coverage course").

On the facet's plane, with d the raster direction (projected onto the facet) and n the
cross direction (n = normal x d), the passes run at cross offsets c_1 < ... < c_N (N even,
`spacing` apart, centred in the facet's extent less `clearance`), alternately along +d and
-d. Pass k and k + 1 are joined by a half circle of radius spacing / 2 beyond their common
end; after pass N (which ends on the first pass's side) a quarter circle of radius
`spacing` turns onto the return leg along -n, one spacing beyond the half circles, and a
quarter circle turns it back into pass 1. The raster (arc length 0 to `raster_length`) comes
first on the path, the return leg after it; the gun is open on the raster only
(`CourseGate`).
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from polystab_drake.geometry import Polytope
from polystab_drake.painting.chart import ChartError, LeavesChartError, SurfaceChart
from polystab_drake.paths import CoursePiece, SurfacePath


class CourseError(ValueError):
    """A coverage course cannot be laid on the facet."""


class _NotSideBySideError(CourseError):
    """Several facets not all parallel to the slicing direction: a curved region, maybe."""


class _Strip:
    """The region unrolled flat: course coordinates (a, u) on it, a along the passes and u
    across them (docs/painting.md, "Several facets").

    One facet: its plane, a along the raster direction d projected onto it and u along
    n = normal x d, from the facet's centroid. Several facets: every normal is normal to one
    direction c (the slicing direction, the mean normal x d), so the region is a strip of
    facets side by side whose ridges all run along c, and it unrolls without stretching;
    on facet f, a runs along e_f = c x n_f (the passes' travel) from an offset that makes
    it continuous across each ridge, and u = c . p.
    """

    def __init__(self, polytope: Polytope, facets, direction):
        facets = [int(f) for f in facets]
        normals = polytope.normals[facets]
        areas = polytope.facet_areas[facets]
        mean = normals[0] if len(facets) == 1 else (areas[:, None] * normals).sum(axis=0)
        if not np.linalg.norm(mean) > 1e-9:
            raise CourseError(f"the facets {facets} face opposite ways (their mean normal is 0)")
        mean = mean / np.linalg.norm(mean)
        d = np.asarray(direction, dtype=float)
        d = d - (d @ mean) * mean
        if not np.linalg.norm(d) > 1e-9:
            where = f"facet {facets[0]}" if len(facets) == 1 else "the region's mean normal"
            raise CourseError(f"the raster direction {list(direction)} is normal to {where}")
        d /= np.linalg.norm(d)
        c = np.cross(mean, d)
        self.polytope, self.direction, self.across = polytope, d, c
        corners = {f: polytope.vertices[polytope.facet_vertices(f)] for f in facets}
        # The region's own ridges: (facet, facet, vertex, vertex), both facets in it.
        inside = set(facets)
        ridges = [
            (int(i), int(j), int(v), int(w))
            for (i, j), (v, w) in zip(polytope.ridge_facets, polytope.ridges, strict=True)
            if int(i) in inside and int(j) in inside
        ]
        if len(facets) == 1:
            self.facets, self.along = facets, [d]
            self.origins, self.offsets = [corners[facets[0]].mean(axis=0)], [0.0]
        else:
            c /= np.linalg.norm(c)
            self.across = c
            tilted = np.abs(normals @ c)
            if tilted.max() > 1e-9:
                raise _NotSideBySideError(
                    f"facet {facets[int(np.argmax(tilted))]} is not parallel to the slicing "
                    f"direction {np.round(c, 6).tolist()} (the region's mean normal x the "
                    "raster direction): a course over several facets needs facets side by "
                    "side whose ridges all run across the passes"
                )
            self._Unroll(facets, normals, corners, ridges)
        self.slot = {f: k for k, f in enumerate(self.facets)}
        self.name = f"facet {facets[0]}" if len(facets) == 1 else f"the region {self.facets}"
        # u of each facet's origin: what u = c . (p - first origin) adds to c . (p - origin).
        self.shifts = [float((o - self.origins[0]) @ self.across) for o in self.origins]
        # Each facet's extent along a, and the region's border: the facets' edges that no
        # other facet of the region shares, in (a, u).
        points = {f: self.Coordinates(corners[f], f) for f in self.facets}
        self.bounds = np.array([(points[f][0].min(), points[f][0].max()) for f in self.facets])
        if len(self.facets) > 1:
            self._CheckSideBySide(ridges)
        shared = {frozenset((v, w)) for _, _, v, w in ridges}
        self.edges = []
        for f in self.facets:
            a, u = points[f]
            loop = polytope.facet_vertices(f)
            for k in range(len(loop)):
                following = (k + 1) % len(loop)
                if frozenset((int(loop[k]), int(loop[following]))) not in shared:
                    self.edges.append((a[k], u[k], a[following], u[following]))

    def _Unroll(self, facets, normals, corners, ridges):
        """Orders the facets along a and sets each one's offset from its neighbour's across
        their common ridge (breadth first from the first facet)."""
        polytope, c = self.polytope, self.across
        along = {f: np.cross(c, n) for f, n in zip(facets, normals, strict=True)}
        origins = {f: corners[f].mean(axis=0) for f in facets}
        neighbours = {}
        for i, j, vertex, _ in ridges:
            neighbours.setdefault(i, []).append((j, vertex))
            neighbours.setdefault(j, []).append((i, vertex))
        offsets = {facets[0]: 0.0}
        queue = [facets[0]]
        while queue:
            f = queue.pop(0)
            for g, vertex in neighbours.get(f, []):
                if g not in offsets:
                    q = polytope.vertices[vertex]
                    offsets[g] = (
                        offsets[f] + along[f] @ (q - origins[f]) - along[g] @ (q - origins[g])
                    )
                    queue.append(g)
        if len(offsets) < len(facets):
            apart = sorted(set(facets) - set(offsets))
            raise CourseError(
                f"the region's facets are not connected: facet {apart[0]} shares no ridge "
                f"with facet {facets[0]}'s side of the region"
            )
        self.facets = sorted(
            facets,
            key=lambda f: offsets[f] + float(np.min((corners[f] - origins[f]) @ along[f])),
        )
        self.along = [along[f] for f in self.facets]
        self.origins = [origins[f] for f in self.facets]
        self.offsets = [offsets[f] for f in self.facets]

    def _CheckSideBySide(self, ridges):
        """Each facet's a-interval starts where the previous one's ends, across a ridge."""
        adjacent = {frozenset((i, j)) for i, j, _, _ in ridges}
        for (_, high), (low, _), f, g in zip(
            self.bounds[:-1], self.bounds[1:], self.facets[:-1], self.facets[1:], strict=True
        ):
            if abs(high - low) > 1e-9 or frozenset((f, g)) not in adjacent:
                raise CourseError(
                    f"the region's facets do not lie side by side across the passes (facets "
                    f"{f} and {g} overlap or leave a gap when unrolled; a ring of facets all "
                    "round the part: leave one out)"
                )

    def Coordinates(self, points, facet: int) -> tuple[np.ndarray, np.ndarray]:
        """(a, u) of points on `facet` (task frame)."""
        k = self.slot[facet]
        local = np.asarray(points, dtype=float) - self.origins[k]
        return self.offsets[k] + local @ self.along[k], local @ self.across + self.shifts[k]

    def Point(self, a: float, u: float, facet: int) -> np.ndarray:
        """The point of `facet` at (a, u) (task frame)."""
        k = self.slot[facet]
        return (
            self.origins[k]
            + (a - self.offsets[k]) * self.along[k]
            + (u - self.shifts[k]) * self.across
        )

    def FacetAt(self, low: float, high: float, what: str) -> int:
        """The facet whose a-interval holds [low, high] (a turn, the return leg)."""
        for f, (a0, a1) in zip(self.facets, self.bounds, strict=True):
            if a0 - 1e-12 <= low and high <= a1 + 1e-12:
                return f
        raise CourseError(
            f"{what} does not fit on one facet of the region (it spans a = {low:.4g} to "
            f"{high:.4g} m, across a ridge): a larger facet at the passes' ends, or a "
            "smaller spacing"
        )

    def Split(self, a0: float, a1: float) -> list[tuple[int, float, float]]:
        """(facet, from, to) of the straight run from a0 to a1 (either way), cut at ridges."""
        cuts = [float(b) for b in self.bounds[:-1, 1] if min(a0, a1) < b < max(a0, a1)]
        cuts = sorted(cuts, reverse=bool(a1 < a0))
        stops = [a0, *cuts, a1]
        runs = []
        for start, stop in zip(stops[:-1], stops[1:], strict=True):
            middle = 0.5 * (start + stop)
            runs.append((self.FacetAt(middle, middle, "a pass"), start, stop))
        return runs


@dc.dataclass(frozen=True)
class Course:
    """A coverage course and what the deposit needs of it."""

    path: SurfacePath
    facet: int  # the first of `facets` (one facet: the facet)
    spacing: float  # the passes' spacing (m)
    raster_length: float  # arc length of the raster, from 0 (m)
    passes: np.ndarray  # (N, 2, 3) each pass's straight part, start and end (task frame)
    frame: np.ndarray  # (3, 3) rows: the first facet's centre, the raster direction d, across
    extent: np.ndarray  # (2, 2) the passes' rectangle in (a, u): along (near, far), across
    facets: tuple  # the region's facets, in order along the passes
    start: np.ndarray  # the return leg's first point: a start at full speed (task frame)
    straights: tuple  # (arc at start, length) of each pass and of the return leg
    strip: _Strip | SurfaceChart = dc.field(repr=False, compare=False)  # the region unrolled

    def Interior(self, points: np.ndarray, facets=None) -> np.ndarray:
        """(P,) bool: the points (on the region's facets: `facets`, each point's, needed
        with several) one spacing inside the passes' rectangle in course coordinates, the
        region the coat is judged on (outside it the passes' ends and the outer passes'
        edges fall off). On a curved region, whose passes run beyond it: the region."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        if isinstance(self.strip, SurfaceChart):  # a curved region: all of it (its border
            return np.isin(facets, self.facets)  # is left out by the deposit, `RegionCells`)
        if facets is None:
            if len(self.facets) > 1:
                raise ValueError("a course over several facets needs each point's facet")
            facets = np.full(len(points), self.facet)
        along, across = self.Unroll(points, facets).T
        (a0, a1), (c0, c1) = self.extent
        s = self.spacing
        return (along >= a0 + s) & (along <= a1 - s) & (across >= c0 + s) & (across <= c1 - s)

    def Unroll(self, points: np.ndarray, facets) -> np.ndarray:
        """(P, 2) course coordinates (a along the passes, u across them; m) of points on the
        region's facets, the region unrolled flat (NaN for a point on another facet). With a
        standoff the points may be on the part itself: its facets are the grown ones moved
        along their normals, which leaves (a, u) as they are."""
        points = np.atleast_2d(np.asarray(points, dtype=float))
        facets = np.broadcast_to(np.asarray(facets, dtype=int), (len(points),))
        flat = np.full((len(points), 2), np.nan)
        for f in self.facets:
            on = facets == f
            if on.any():
                flat[on] = np.column_stack(self.strip.Coordinates(points[on], f))
        return flat

    def OnStraight(self, arc: np.ndarray, margin: float) -> np.ndarray:
        """(K,) bool: arc coordinates on a straight part of the course (a pass or the return
        leg), at least `margin` (m) past its start and before its end (away from the turns;
        a pass over several facets is one straight part, its ridges included)."""
        arc = np.asarray(arc, dtype=float) % self.path.length
        inside = np.zeros(arc.shape, dtype=bool)
        for start, length in self.straights:
            inside |= (arc >= start + margin) & (arc <= start + length - margin)
        return inside


def RasterCourse(
    polytope: Polytope,
    facet,
    spacing: float,
    direction,
    clearance: float,
    standoff: float = 0.0,
) -> Course:
    """The boustrophedon over `facet` (module docstring), or over several facets side by
    side (a list: docs/painting.md, "Several facets"), or over a curved region ("Curved
    regions"): passes along `direction` (task frame, projected onto the facet or the
    region's mean plane), `spacing` apart (m, shrunk to give an even count), every point
    at least `clearance` (m) inside the region's border (on a curved region the course
    runs beyond it, on the part around it). `standoff` (m): the polytope is the part grown
    by it; the passes then reach at most one spacing beyond the part's own border across
    them.

    Raises:
        CourseError: the region is too small for two passes and their turns, the direction
            is normal to it, its facets neither lie side by side across the passes nor form
            a curved region that flattens into one chart.
    """
    if not spacing > 0:
        raise CourseError(f"the spacing must be > 0, got {spacing}")
    facets = [int(facet)] if np.ndim(facet) == 0 else [int(f) for f in facet]
    try:
        strip = _Strip(polytope, facets, direction)
    except _NotSideBySideError as error:
        return _CurvedCourse(polytope, facets, spacing, direction, str(error))
    edges = strip.edges
    across_all = np.array([[e[1], e[3]] for e in edges]).ravel()
    # The passes' cross offsets: N even, spacing apart, within [low, high].
    low = max(across_all.min() + clearance, across_all.min() + standoff - spacing)
    high = min(across_all.max() - clearance, across_all.max() - standoff + spacing)
    width = high - low
    count = int(math.floor(width / spacing + 1e-9)) + 1
    if count % 2:
        count += 1
        spacing = width / (count - 1)
    if count < 4 or width <= 0:
        raise CourseError(
            f"{strip.name} is too small for a raster at spacing {spacing:.4g} m "
            f"({width:.4g} m across inside the clearance)"
        )
    offsets = low + 0.5 * (width - (count - 1) * spacing) + spacing * np.arange(count)
    radius = spacing / 2
    # Each pass's extent along d inside the region (less the clearance) at its offset, at
    # the half circles' room on the far side and the return leg's on the near side.
    ends = []
    for c in offsets:
        lo, hi = _Extent(edges, c, radius)
        ends.append((lo + clearance + 2 * spacing, hi - clearance - radius))
    near = max(e[0] for e in ends)  # one near end for all: the return leg runs straight
    far = np.array([e[1] for e in ends])
    for k in range(0, count - 1, 2):  # half circles on the far side: a common end per pair
        far[k] = far[k + 1] = min(far[k], far[k + 1])
    if np.any(far <= near):
        raise CourseError(f"{strip.name} is too short along the raster direction")
    elements = _RasterElements(offsets, np.full(count, near), far, spacing)
    laid, starts = _LayOnStrip(strip, elements)
    passes = [(laid[a][0][1], laid[b - 1][0][2]) for a, b in _PassSlices(laid, starts, elements)]
    # One piece per facet, holding every element of the course on it with its arc.
    pieces = []
    for f in strip.facets:
        mine = [(e, a) for e, g, a in laid if g == f]
        pieces.append(
            CoursePiece(f, [e for e, _ in mine], polytope.normals[f], arcs=[a for _, a in mine])
        )
    arc = laid[-1][2] + _ElementLength(laid[-1][0])
    return Course(
        path=SurfacePath(pieces, length=arc),
        facet=int(strip.facets[0]),
        spacing=float(spacing),
        raster_length=float(starts[2 * count - 1][0]),
        passes=np.array(passes),
        frame=np.array([strip.origins[0], strip.direction, strip.across]),
        extent=np.array([[near, float(far.min())], [offsets[0], offsets[-1]]]),
        facets=tuple(int(f) for f in strip.facets),
        start=laid[starts[2 * count - 1][1]][0][3],
        straights=_Straights(starts, elements, arc),
        strip=strip,
    )


def _RasterElements(offsets, near, far, spacing) -> list[tuple]:
    """The boustrophedon in course coordinates, in travel order: ("pass", a0, a1, u) along
    a, ("turn", a, u, radius, sweep, what) about (a, u) from the previous element's end, and
    ("leg", a, u0, u1) along u. Pass k runs from near[k] to far[k] (k even) or back; pass N
    ends at near[N - 1] = near[0], where the return leg starts."""
    count = len(offsets)
    radius = spacing / 2
    elements = []
    for k in range(count):
        c = offsets[k]
        a0, a1 = (near[k], far[k]) if k % 2 == 0 else (far[k], near[k])
        elements.append(("pass", a0, a1, c))
        if k < count - 1:
            # Turning from +d to -d towards +n is counter-clockwise about the normal (n = a x d).
            sweep = math.pi if k % 2 == 0 else -math.pi
            side = far[k] if k % 2 == 0 else near[k]
            elements.append(("turn", side, c + radius, radius, sweep, "a turn between passes"))
    # The return: pass N ends at near heading -d; a quarter turn towards -n (counter-
    # clockwise: -n is left of -d), the leg along -n, and a quarter turn into pass 1 (+d is
    # left of -n).
    top, bottom = offsets[-1], offsets[0]
    end = near[count - 1]
    leg = end - spacing
    elements.append(("turn", end, top - spacing, spacing, math.pi / 2, "the return leg"))
    elements.append(("leg", leg, top - spacing, bottom + spacing))
    elements.append(("turn", end, bottom + spacing, spacing, math.pi / 2, "the return leg"))
    return elements


def _LayOnStrip(strip: _Strip, elements):
    """([(element, facet, arc)], [(arc, index into the first list)] per course element):
    the elements on the strip's facets, a pass or the leg cut at the ridges, a turn on
    the facet that holds it."""
    laid, starts = [], []
    arc = 0.0
    for element in elements:
        starts.append((arc, len(laid)))
        if element[0] == "pass":
            _, a0, a1, u = element
            pieces = [
                (("line", strip.Point(start, u, f), strip.Point(stop, u, f)), f)
                for f, start, stop in strip.Split(a0, a1)
            ]
        elif element[0] == "leg":
            _, a, u0, u1 = element
            first = strip.facets[0]
            pieces = [(("line", strip.Point(a, u0, first), strip.Point(a, u1, first)), first)]
        else:
            _, a_center, u_center, radius, sweep, what = element
            f = strip.FacetAt(a_center - radius, a_center + radius, what)
            start = laid[-1][0][2]  # after a pass or the leg: that line's end
            pieces = [(("arc", strip.Point(a_center, u_center, f), radius, start, sweep), f)]
        for piece, f in pieces:
            laid.append((piece, f, arc))
            arc += _ElementLength(piece)
    return laid, starts


def _ElementLength(element) -> float:
    if element[0] == "line":
        return float(np.linalg.norm(element[2] - element[1]))
    return abs(element[4]) * element[2]


def _PassSlices(laid, starts, elements):
    """(first, end) indices into `laid` of each pass."""
    bounds = [index for _, index in starts] + [len(laid)]
    return [(bounds[k], bounds[k + 1]) for k, e in enumerate(elements) if e[0] == "pass"]


def _Straights(starts, elements, length) -> tuple:
    """(arc at start, length) of each pass and of the return leg."""
    arcs = [arc for arc, _ in starts] + [length]
    return tuple(
        (arcs[k], arcs[k + 1] - arcs[k]) for k, e in enumerate(elements) if e[0] in ("pass", "leg")
    )


def _CurvedCourse(polytope, facets, spacing, direction, why: str) -> Course:
    """The raster over a curved region, laid out in its chart (docs/painting.md, "Curved
    regions"): the chart over the region and a band of the part around it wide enough for
    the course (from the turns' room and the margin, widened until the course fits)."""
    margin = 1.5 * spacing
    reach = 2 * spacing + margin
    for _ in range(4):
        try:
            chart = SurfaceChart(polytope, facets, direction, reach=reach)
        except ChartError as error:
            raise CourseError(f"{why}; nor is it a curved region: {error}") from error
        try:
            return _CourseInChart(polytope, chart, spacing, margin)
        except LeavesChartError as error:
            if len(chart.support) == polytope.num_facets:
                raise CourseError(str(error)) from error
            reach *= 1.5
            leaves = error
    raise CourseError(str(leaves)) from leaves


def _CourseInChart(polytope, chart: SurfaceChart, spacing: float, margin: float) -> Course:
    """The raster in a curved region's chart: N even passes centred across the region,
    the outer ones within a spacing of its border, each spanning the region's chord over
    its band (pairs sharing the ends their turn joins), the outer two running on to the
    return leg; on the part around the region where they leave it."""
    edges = chart.edges
    across = np.array([[e[1], e[3]] for e in edges]).ravel()
    bottom, top = float(across.min()), float(across.max())
    width = top - bottom
    # N even, the outer passes within a spacing of the border (the fewest that do), centred.
    count = max(4, int(math.ceil((width - 2 * spacing) / spacing - 1e-9)) + 1)
    count += count % 2
    offsets = bottom + 0.5 * (width - (count - 1) * spacing) + spacing * np.arange(count)
    near, far = np.empty(count), np.empty(count)
    for k, c in enumerate(offsets):
        band = np.linspace(max(bottom, c - spacing / 2), min(top, c + spacing / 2), 9)
        hits = [_Chord(edges, u) for u in band]
        near[k] = min(h[0] for h in hits if h is not None)
        far[k] = max(h[1] for h in hits if h is not None)
    for k in range(0, count - 1, 2):  # the far turns join pairs (0, 1), (2, 3), ...
        far[k] = far[k + 1] = max(far[k], far[k + 1])
    for k in range(1, count - 2, 2):  # the near ones (1, 2), (3, 4), ...
        near[k] = near[k + 1] = min(near[k], near[k + 1])
    near[0] = near[-1] = near.min()  # the return leg runs straight
    elements = _RasterElements(offsets, near, far, spacing)
    flat = []
    end = None
    for element in elements:
        if element[0] == "pass":
            _, a0, a1, u = element
            flat.append(("line", np.array([a0, u]), np.array([a1, u])))
        elif element[0] == "leg":
            _, a, u0, u1 = element
            flat.append(("line", np.array([a, u0]), np.array([a, u1])))
        else:
            _, a_center, u_center, radius, sweep, _ = element
            start = end - (a_center, u_center)
            flat.append(("arc", np.array([a_center, u_center]), radius,
                         math.atan2(start[1], start[0]), sweep))  # fmt: skip
        end = _FlatEnd(flat[-1])
    laid, starts, samples, length = chart.Lay(flat, margin)
    pieces = _Pieces(polytope, laid)
    ends = [starts[k][1] for k in range(len(elements))] + [samples[0]]
    passes = [(ends[k], ends[k + 1]) for k, e in enumerate(elements) if e[0] == "pass"]
    return Course(
        path=SurfacePath(pieces, length=length, samples=samples[::10]),
        facet=int(chart.facets[0]),
        spacing=float(spacing),
        raster_length=float(starts[2 * count - 1][0]),
        passes=np.array(passes),
        frame=np.array([chart.origins[0], chart.direction, chart.across]),
        extent=np.array([[near.min(), far.max()], [offsets[0], offsets[-1]]]),
        facets=tuple(chart.facets),
        start=starts[2 * count - 1][1],
        straights=_Straights([(a, None) for a, _ in starts], elements, length),
        strip=chart,
    )


def SpiralCourse(polytope: Polytope, facet, spacing: float, direction, clearance: float) -> Course:
    """A closed double spiral over `facet` or a region (docs/painting.md, "The spiral"):
    half circles about two centres A and B one spacing apart along `direction` (either
    side of the region's chart centroid), out counter-clockwise at radii s / 2, 3 s / 2,
    ... (about A above the line, about B below it), a half circle of radius s / 2 beyond
    the outermost, and back in clockwise between its own rings into its start: rings
    `spacing` apart, the travel direction never jumping. On a curved region the outermost
    ring comes within a spacing of the region's border (the course runs on the part around
    it); on a region with no smooth neighbour, every point stays `clearance` inside its
    border. The whole loop is painted (`raster_length` is its length); a run starts two
    half circles before its end (`Course.start`), at rest, the gun opening as it begins.

    Raises:
        CourseError: the region is too small for the spiral, or it does not flatten into
            one chart.
    """
    if not spacing > 0:
        raise CourseError(f"the spacing must be > 0, got {spacing}")
    facets = [int(facet)] if np.ndim(facet) == 0 else [int(f) for f in facet]
    margin = 1.5 * spacing
    reach = 2 * spacing + margin
    s = float(spacing)
    for _ in range(4):
        try:
            chart = SurfaceChart(polytope, facets, direction, reach=reach)
        except ChartError as error:
            raise CourseError(f"a spiral needs one chart of the region: {error}") from error
        edges = np.array(chart.edges)
        curved = len(chart.support) > len(chart.facets)
        if curved:  # the outer ring on the far side of its centre within s of the border
            outer = float(np.linalg.norm(edges[:, :2], axis=1).max())
            count = max(1, int(math.ceil(outer / s - 1e-9)))
        else:  # all of it, out to (count + 1) s from the centre, `clearance` inside
            room = _DistanceToEdges(edges, np.zeros(2)) - clearance
            count = int(math.floor(room / s - 1 + 1e-9))
            if count < 1:
                raise CourseError(
                    f"{chart.name} is too small for a spiral at spacing {s:.4g} m (its "
                    f"centre is {room + clearance:.4g} m from its border)"
                )
        try:
            laid, starts, samples, length = chart.Lay(_SpiralElements(s, count), margin)
        except LeavesChartError as error:
            if not curved or len(chart.support) == polytope.num_facets:
                raise CourseError(str(error)) from error
            reach *= 1.5
            leaves = error
            continue
        outer = (count + 1) * s
        return Course(
            path=SurfacePath(_Pieces(polytope, laid), length=length, samples=samples[::10]),
            facet=int(chart.facets[0]),
            spacing=s,
            raster_length=float(length),
            passes=np.zeros((0, 2, 3)),
            frame=np.array([chart.origins[0], chart.direction, chart.across]),
            extent=np.array([[-outer, outer], [-outer, outer]]),
            facets=tuple(chart.facets),
            start=starts[-2][1],
            straights=(),
            strip=chart,
        )
    raise CourseError(str(leaves)) from leaves


def _SpiralElements(s: float, count: int) -> list[tuple]:
    """The double spiral's half circles in the chart, ("arc", centre, radius, start angle,
    sweep), about A = (-s / 2, 0) and B = (s / 2, 0): out counter-clockwise, about A above
    the line and about B below it, at radii s / 2 + k s (k = 0 .. count - 1); a turn of
    radius s / 2 beyond the last; back clockwise from its centre at one spacing more, about
    the two centres in turn, s less each time, to s / 2 about B, into the first."""
    A, B = np.array([-s / 2, 0.0]), np.array([s / 2, 0.0])
    inner = s / 2
    elements = []
    for k in range(count):
        up = k % 2 == 0
        elements.append(("arc", A if up else B, inner + k * s, 0.0 if up else math.pi, math.pi))
    last = inner + (count - 1) * s
    if (count - 1) % 2 == 0:  # last about A, ending at A - (last, 0) heading -u
        turn, start, first = A - (last + s / 2, 0.0), 0.0, A
    else:  # last about B, ending at B + (last, 0) heading +u
        turn, start, first = B + (last + s / 2, 0.0), math.pi, B
    elements.append(("arc", turn, s / 2, start, -math.pi))
    for k in range(count + 1):
        centre = first if k % 2 == 0 else (B if first is A else A)
        angle = math.pi if centre is A else 0.0  # above the line about A, below about B
        elements.append(("arc", centre, last + s - k * s, angle, -math.pi))
    return elements


def _DistanceToEdges(edges: np.ndarray, point: np.ndarray) -> float:
    """The distance (m) from a chart point to the nearest of the border's edges."""
    p0, step = edges[:, :2], edges[:, 2:] - edges[:, :2]
    t = np.clip(np.einsum("ij,ij->i", point - p0, step) / np.einsum("ij,ij->i", step, step), 0, 1)
    return float(np.linalg.norm(p0 + t[:, None] * step - point, axis=1).min())


def _Pieces(polytope, laid) -> list[CoursePiece]:
    """One piece per facet, holding every element laid on it with its arc."""
    on = {}
    for f, element, arc in laid:
        on.setdefault(f, ([], []))
        on[f][0].append(element)
        on[f][1].append(arc)
    return [CoursePiece(f, on[f][0], polytope.normals[f], arcs=on[f][1]) for f in sorted(on)]


def _FlatEnd(element) -> np.ndarray:
    """The last point of a chart element."""
    if element[0] == "line":
        return element[2]
    _, centre, radius, angle, sweep = element
    return centre + radius * np.array([math.cos(angle + sweep), math.sin(angle + sweep)])


def _Chord(edges, u):
    """(lowest, highest) a where the region's border crosses the level u; None if it does
    not."""
    hits = []
    for a0, c0, a1, c1 in edges:
        if (c0 - u) * (c1 - u) <= 0 and c0 != c1:
            hits.append(a0 + (u - c0) / (c1 - c0) * (a1 - a0))
    return (min(hits), max(hits)) if hits else None


def _Extent(edges, c, margin):
    """The region's extent along d over the cross band [c - margin, c + margin] (`edges`:
    its border in (a, u), (a0, u0, a1, u1) each)."""
    lows, highs = [], []
    for offset in (c - margin, c, c + margin):
        hits = []
        for a0, c0, a1, c1 in edges:
            if (c0 - offset) * (c1 - offset) <= 0 and c0 != c1:
                hits.append(a0 + (offset - c0) / (c1 - c0) * (a1 - a0))
        lows.append(min(hits))
        highs.append(max(hits))
    return max(lows), min(highs)


def CourseGate(course: Course, path_state: np.ndarray) -> np.ndarray:
    """(K,) 1 while the gun is open: from the first time the tool passes the raster's start
    (the path's arc coordinate wraps from the return leg to 0) for one raster length of arc,
    0 elsewhere (the approach, the return leg, later laps)."""
    arc = np.asarray(path_state, dtype=float)[:, 2]
    finite = np.isfinite(arc)
    gate = np.zeros(len(arc))
    if not finite.any():
        return gate
    length = course.path.length
    unwrapped = np.full(len(arc), np.nan)
    unwrapped[finite] = np.unwrap(arc[finite], period=length)
    # The raster starts where the unwrapped arc first reaches a multiple of the length
    # after the first sample (a start on the return leg reaches it at full speed).
    lap_start = (math.floor(unwrapped[finite][0] / length) + 1) * length
    progress = unwrapped - lap_start
    gate[finite] = ((progress[finite] >= 0) & (progress[finite] < course.raster_length)).astype(
        float
    )
    return gate
