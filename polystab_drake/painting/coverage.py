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
from polystab_drake.paths import CoursePiece, SurfacePath


class CourseError(ValueError):
    """A coverage course cannot be laid on the facet."""


@dc.dataclass(frozen=True)
class Course:
    """A coverage course and what the deposit needs of it."""

    path: SurfacePath
    facet: int
    spacing: float  # the passes' spacing (m)
    raster_length: float  # arc length of the raster, from 0 (m)
    passes: np.ndarray  # (N, 2, 3) each pass's straight part, start and end (task frame)
    frame: np.ndarray  # (3, 3) rows: the facet's centre, the raster direction d, across n
    extent: np.ndarray  # (2, 2) the passes' rectangle: along d (near, far), across n

    def Interior(self, points: np.ndarray) -> np.ndarray:
        """(P,) bool: the points (on the facet) one spacing inside the passes' rectangle,
        the region the coat is judged on (outside it the passes' ends and the outer passes'
        edges fall off)."""
        origin, d, n = self.frame
        local = np.asarray(points, dtype=float) - origin
        along, across = local @ d, local @ n
        (a0, a1), (c0, c1) = self.extent
        s = self.spacing
        return (along >= a0 + s) & (along <= a1 - s) & (across >= c0 + s) & (across <= c1 - s)

    def OnStraight(self, arc: np.ndarray, margin: float) -> np.ndarray:
        """(K,) bool: arc coordinates on a straight part of the course, at least `margin`
        (m) past its start and before its end (away from the turns)."""
        arc = np.asarray(arc, dtype=float) % self.path.length
        inside = np.zeros(arc.shape, dtype=bool)
        for element in self.path.pieces[0].elements:
            if element[0] == "line":
                length = float(np.linalg.norm(element[2] - element[1]))
                start = element[3]
                inside |= (arc >= start + margin) & (arc <= start + length - margin)
        return inside

    @property
    def start(self) -> np.ndarray:
        """The return leg's first point: a start at full speed by the raster (task frame)."""
        return self.path.pieces[0].elements[-3][3]


def RasterCourse(
    polytope: Polytope, facet: int, spacing: float, direction, clearance: float
) -> Course:
    """The boustrophedon over `facet` (module docstring): passes along `direction` (task
    frame, projected onto the facet), `spacing` apart (m, shrunk to give an even count),
    every point at least `clearance` (m) inside the facet's edges.

    Raises:
        CourseError: the facet is too small for two passes and their turns, or the direction
            is normal to it.
    """
    if not spacing > 0:
        raise CourseError(f"the spacing must be > 0, got {spacing}")
    normal = polytope.normals[facet]
    d = np.asarray(direction, dtype=float)
    d = d - (d @ normal) * normal
    if not np.linalg.norm(d) > 1e-9:
        raise CourseError(f"the raster direction {list(direction)} is normal to facet {facet}")
    d /= np.linalg.norm(d)
    n = np.cross(normal, d)
    corners = polytope.vertices[polytope.facet_vertices(facet)]
    origin = corners.mean(axis=0)
    along = (corners - origin) @ d
    across = (corners - origin) @ n
    # The passes' cross offsets: N even, spacing apart, within [low, high].
    low, high = across.min() + clearance, across.max() - clearance
    width = high - low
    count = int(math.floor(width / spacing + 1e-9)) + 1
    if count % 2:
        count += 1
        spacing = width / (count - 1)
    if count < 4 or width <= 0:
        raise CourseError(
            f"facet {facet} is too small for a raster at spacing {spacing:.4g} m "
            f"({width:.4g} m across inside the clearance)"
        )
    offsets = low + 0.5 * (width - (count - 1) * spacing) + spacing * np.arange(count)
    radius = spacing / 2
    # Each pass's extent along d inside the facet (less the clearance) at its offset, at
    # the half circles' room on the far side and the return leg's on the near side.
    ends = []
    for c in offsets:
        lo, hi = _Extent(along, across, c, radius)
        ends.append((lo + clearance + 2 * spacing, hi - clearance - radius))
    near = max(e[0] for e in ends)  # one near end for all: the return leg runs straight
    far = np.array([e[1] for e in ends])
    for k in range(0, count - 1, 2):  # half circles on the far side: a common end per pair
        far[k] = far[k + 1] = min(far[k], far[k + 1])
    if np.any(far <= near):
        raise CourseError(f"facet {facet} is too short along the raster direction")

    def Point(a, c):
        return origin + a * d + c * n

    elements = []
    passes = []
    for k in range(count):
        c = offsets[k]
        start, end = (Point(near, c), Point(far[k], c)) if k % 2 == 0 else (
            Point(far[k], c), Point(near, c)
        )  # fmt: skip
        elements.append(("line", start, end))
        passes.append((start, end))
        if k < count - 1:
            # Turning from +d to -d towards +n is counter-clockwise about the normal (n = a x d).
            sweep = math.pi if k % 2 == 0 else -math.pi
            side = far[k] if k % 2 == 0 else near
            elements.append(("arc", Point(side, c + radius), radius, end, sweep))
    raster_length = sum(
        np.linalg.norm(e[2] - e[1]) if e[0] == "line" else abs(e[4]) * e[2] for e in elements
    )
    # The return: pass N ends at `near` heading -d; a quarter turn towards -n (counter-
    # clockwise: -n is left of -d), the leg along -n, and a quarter turn into pass 1 (+d is
    # left of -n).
    top, bottom = offsets[-1], offsets[0]
    elements.append(("arc", Point(near, top - spacing), spacing, Point(near, top), math.pi / 2))
    elements.append(
        ("line", Point(near - spacing, top - spacing), Point(near - spacing, bottom + spacing))
    )
    corner = Point(near - spacing, bottom + spacing)
    elements.append(("arc", Point(near, bottom + spacing), spacing, corner, math.pi / 2))
    return Course(
        path=SurfacePath([CoursePiece(facet, elements, normal)]),
        facet=int(facet),
        spacing=float(spacing),
        raster_length=float(raster_length),
        passes=np.array(passes),
        frame=np.array([origin, d, n]),
        extent=np.array([[near, float(far.min())], [bottom, top]]),
    )


def _Extent(along, across, c, margin):
    """The facet polygon's extent along d over the cross band [c - margin, c + margin]."""
    lows, highs = [], []
    for offset in (c - margin, c, c + margin):
        hits = []
        for k in range(len(along)):
            a0, c0 = along[k], across[k]
            a1, c1 = along[(k + 1) % len(along)], across[(k + 1) % len(along)]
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
