"""Compiled queries of `MeshPart` (numba, cached on disk): a bounding-volume tree of triangles.

The tree (`BuildTree`, numpy) splits the triangles at the median centroid along the widest
axis until a leaf holds at most ``leaf_size``. A node is bounded twice: by its axis-aligned
box and by an oriented box along the principal axes of its corners (`NodeFrames`; for a flat
patch, its normal and two directions in its plane), and the larger of the two distances is
the node's lower bound. A query starts from the triangle nearest the centre of its cell of a
coarse grid round the part (`StartCells`), descends nearer child first and prunes a node
whose bound lies farther than the best distance plus the tie tolerance, so the answer is
exact. At a leaf each triangle's closest point is Ericson's (Real-Time Collision Detection,
section 5.1.5), which also names the feature (interior, edge or vertex) whose pseudo-normal
gives the sign. Containment of a solid is the winding number counted along a ray
(`_Crossings`), with the query's sign where the ray is too close to call.

Everything lives in one float64 array (`Pack`; the ints' bytes at its end), because each
array handed to a compiled function from Python costs a fraction of a microsecond to unbox.
"""

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

_FACE, _VERTEX, _EDGE = 0, 1, 2
_STACK = 128


def BuildTree(corners: np.ndarray, leaf_size: int = 8):
    """(order, node boxes (N, 2, 3), children (N, 2), leaf ranges (N, 2), node spans (N, 2))
    of triangles given by their corners (T, 3, 3); a leaf has children (-1, -1) and holds the
    triangles order[start:end]; an inner node has an empty leaf range. A node's span is the
    run of tree positions under it (its leaves' triangles are contiguous)."""
    centroid = corners.mean(axis=1)
    lower, upper = corners.min(axis=1), corners.max(axis=1)
    order = np.arange(len(corners))
    boxes, children, ranges, spans = [], [], [], []
    pending = [(0, len(corners), -1, 0)]  # start, end, parent, which child
    while pending:
        start, end, parent, side = pending.pop()
        node = len(boxes)
        if parent >= 0:
            children[parent][side] = node
        members = order[start:end]
        boxes.append((lower[members].min(axis=0), upper[members].max(axis=0)))
        children.append([-1, -1])
        spans.append((start, end))
        if end - start <= leaf_size:
            ranges.append((start, end))
            continue
        ranges.append((start, start))
        spread = centroid[members].max(axis=0) - centroid[members].min(axis=0)
        axis = int(np.argmax(spread))
        half = (end - start) // 2
        split = np.argpartition(centroid[members, axis], half)
        order[start:end] = members[split]
        pending.append((start + half, end, node, 1))
        pending.append((start, start + half, node, 0))
    return (
        order.astype(np.int64),
        np.array(boxes, dtype=np.float64),
        np.array(children, dtype=np.int64),
        np.array(ranges, dtype=np.int64),
        np.array(spans, dtype=np.int64),
    )


@njit(cache=True)
def _SpanMoments(points, spans):
    """Per node, the mean (N, 3) and covariance (N, 3, 3) of the corner points (3 per
    triangle, tree order) under it."""
    count = spans.shape[0]
    mean, covariance = np.zeros((count, 3)), np.zeros((count, 3, 3))
    for node in range(count):
        first, last = 3 * spans[node, 0], 3 * spans[node, 1]
        for k in range(first, last):
            for i in range(3):
                mean[node, i] += points[k, i]
        mean[node] /= last - first
        for k in range(first, last):
            for i in range(3):
                di = points[k, i] - mean[node, i]
                for j in range(3):
                    covariance[node, i, j] += di * (points[k, j] - mean[node, j])
        covariance[node] /= last - first
    return mean, covariance


@njit(cache=True)
def _SpanFrames(points, spans, axes, frames):
    """Fill frames (N, 15): per node and per axis k of ``axes`` (N, 3, 3, columns), the axis
    (3) and the range [low, high] of axis . x over the corner points under the node."""
    for node in range(spans.shape[0]):
        for k in range(3):
            n0, n1, n2 = axes[node, 0, k], axes[node, 1, k], axes[node, 2, k]
            low, high = np.inf, -np.inf
            for j in range(3 * spans[node, 0], 3 * spans[node, 1]):
                s = n0 * points[j, 0] + n1 * points[j, 1] + n2 * points[j, 2]
                low, high = min(low, s), max(high, s)
            frames[node, 5 * k : 5 * k + 5] = n0, n1, n2, low, high


def NodeFrames(corners_in_order: np.ndarray, spans: np.ndarray) -> np.ndarray:
    """Per node (N, 15): an oriented box of its triangles, along the principal axes of their
    corners (for a flat patch: its normal and two directions in its plane), as three axes
    each with the range of the corners along it. The distance to it is a lower bound of the
    distance to the node's triangles; where the surface is flat on the node's scale it is
    nearly the distance itself, while an axis-aligned box is as thick as its patch is wide
    (tested beside the box alone and a normal slab: 30-40 % fewer nodes and triangles a
    query, docs/nonconvex.md)."""
    points = np.ascontiguousarray(corners_in_order.reshape(-1, 3))
    _, covariance = _SpanMoments(points - points.mean(axis=0), spans)
    axes = np.ascontiguousarray(np.linalg.eigh(covariance)[1])
    frames = np.empty((len(spans), 15))
    _SpanFrames(points, spans, axes, frames)
    return frames


@njit(cache=True, inline="always")
def _LowerBoundSquared(boxes, frames, node, y0, y1, y2):
    """A lower bound of the squared distance from y to the triangles under a node: the
    larger of its axis-aligned box's and its oriented box's (`NodeFrames`)."""
    aligned = 0.0
    gap = max(boxes[6 * node] - y0, y0 - boxes[6 * node + 3], 0.0)
    aligned += gap * gap
    gap = max(boxes[6 * node + 1] - y1, y1 - boxes[6 * node + 4], 0.0)
    aligned += gap * gap
    gap = max(boxes[6 * node + 2] - y2, y2 - boxes[6 * node + 5], 0.0)
    aligned += gap * gap
    oriented = 0.0
    for at in range(15 * node, 15 * node + 15, 5):
        s = frames[at] * y0 + frames[at + 1] * y1 + frames[at + 2] * y2
        gap = max(frames[at + 3] - s, s - frames[at + 4], 0.0)
        oriented += gap * gap
    return max(aligned, oriented)


@njit(cache=True, inline="always")
def _ClosestOnTriangle(corners, t, p0, p1, p2):
    """(q0, q1, q2, kind, which) of triangle t; scalars only (no allocation per triangle)."""
    a0, a1, a2 = corners[9 * t], corners[9 * t + 1], corners[9 * t + 2]
    b0, b1, b2 = corners[9 * t + 3], corners[9 * t + 4], corners[9 * t + 5]
    c0, c1, c2 = corners[9 * t + 6], corners[9 * t + 7], corners[9 * t + 8]
    ab0, ab1, ab2 = b0 - a0, b1 - a1, b2 - a2
    ac0, ac1, ac2 = c0 - a0, c1 - a1, c2 - a2
    ap0, ap1, ap2 = p0 - a0, p1 - a1, p2 - a2
    d1 = ab0 * ap0 + ab1 * ap1 + ab2 * ap2
    d2 = ac0 * ap0 + ac1 * ap1 + ac2 * ap2
    if d1 <= 0.0 and d2 <= 0.0:
        return a0, a1, a2, _VERTEX, 0
    bp0, bp1, bp2 = p0 - b0, p1 - b1, p2 - b2
    d3 = ab0 * bp0 + ab1 * bp1 + ab2 * bp2
    d4 = ac0 * bp0 + ac1 * bp1 + ac2 * bp2
    if d3 >= 0.0 and d4 <= d3:
        return b0, b1, b2, _VERTEX, 1
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        v = d1 / (d1 - d3)
        return a0 + v * ab0, a1 + v * ab1, a2 + v * ab2, _EDGE, 0
    cp0, cp1, cp2 = p0 - c0, p1 - c1, p2 - c2
    d5 = ab0 * cp0 + ab1 * cp1 + ab2 * cp2
    d6 = ac0 * cp0 + ac1 * cp1 + ac2 * cp2
    if d6 >= 0.0 and d5 <= d6:
        return c0, c1, c2, _VERTEX, 2
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        w = d2 / (d2 - d6)
        return a0 + w * ac0, a1 + w * ac1, a2 + w * ac2, _EDGE, 2
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and d4 - d3 >= 0.0 and d5 - d6 >= 0.0:
        w = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        return b0 + w * (c0 - b0), b1 + w * (c1 - b1), b2 + w * (c2 - b2), _EDGE, 1
    denominator = 1.0 / (va + vb + vc)
    v, w = vb * denominator, vc * denominator
    return (
        a0 + ab0 * v + ac0 * w, a1 + ab1 * v + ac1 * w, a2 + ab2 * v + ac2 * w, _FACE, 0
    )  # fmt: skip


@njit(cache=True)
def _Nearest(p, corners, order, boxes, frames, children, ranges, facet_of, tie, closest, stack,
             gaps, start):  # fmt: skip
    """(facet, distance, triangle, kind, which) nearest p; writes the closest point.

    `corners` and `facet_of` are in the tree's order (a leaf's triangles contiguous);
    `order` maps a position back to the triangle. A child's bound is computed once, when its
    parent is opened, and kept on the stack (`stack`, `gaps`: the caller's work space)
    beside it. ``start`` (a tree position, or -1) is a triangle likely near, measured
    first so the search prunes from its first node; it changes the time, not the answer:
    the facet is the lowest among the triangles within the tie tolerance of the nearest,
    whatever the order they are met in."""
    p0, p1, p2 = p[0], p[1], p[2]
    stack[0], gaps[0], top = 0, 0.0, 1
    best, best_facet, best_position, best_kind, best_which = np.inf, -1, -1, 0, 0
    if start >= 0:
        q0, q1, q2, best_kind, best_which = _ClosestOnTriangle(corners, start, p0, p1, p2)
        best = math.sqrt((p0 - q0) ** 2 + (p1 - q1) ** 2 + (p2 - q2) ** 2)
        best_facet, best_position = facet_of[start], start
        closest[0], closest[1], closest[2] = q0, q1, q2
    while top > 0:
        top -= 1
        node = stack[top]
        reach = best + tie
        if gaps[top] > reach * reach:
            continue
        left, right = children[2 * node], children[2 * node + 1]
        if left < 0:
            for position in range(ranges[2 * node], ranges[2 * node + 1]):
                q0, q1, q2, kind, which = _ClosestOnTriangle(corners, position, p0, p1, p2)
                squared = (p0 - q0) ** 2 + (p1 - q1) ** 2 + (p2 - q2) ** 2
                if squared > reach * reach:  # farther than the best and its ties
                    continue
                distance = math.sqrt(squared)
                facet = facet_of[position]
                if distance < best - tie or (distance <= best + tie and facet < best_facet):
                    best_facet = facet
                if distance < best:
                    best, best_position, best_kind, best_which = distance, position, kind, which
                    closest[0], closest[1], closest[2] = q0, q1, q2
            continue
        near_left = _LowerBoundSquared(boxes, frames, left, p0, p1, p2)
        near_right = _LowerBoundSquared(boxes, frames, right, p0, p1, p2)
        if near_left <= near_right:  # the nearer child is popped first
            stack[top], gaps[top], stack[top + 1], gaps[top + 1] = (
                right,
                near_right,
                left,
                near_left,
            )
        else:
            stack[top], gaps[top], stack[top + 1], gaps[top + 1] = (
                left,
                near_left,
                right,
                near_right,
            )
        top += 2
    return best_facet, best, order[best_position], best_kind, best_which


# The ray of `_Crossings` leaves along one of six directions, each tilted off its axis by
# irrational-looking amounts so that it runs parallel to no edge or face of a CAD part drawn on
# a grid (a ray through an edge or a vertex, or along a face, is detected and answered by the
# query instead, but rarely happens).
RAY_DIRECTIONS = np.array(
    [
        [1.0, 0.0123456789, 0.0098765432],
        [-1.0, 0.0111111117, -0.0087654321],
        [0.0134567891, 1.0, 0.0076543219],
        [-0.0145678912, -1.0, 0.0065432198],
        [0.0156789123, -0.0054321987, 1.0],
        [-0.0167891234, 0.0043219876, -1.0],
    ]
)
RAY_DIRECTIONS /= np.linalg.norm(RAY_DIRECTIONS, axis=1)[:, None]
RAY_MARGIN = 1e-9
"""A crossing within this fraction of the part's size from the ray's start, or within this
barycentric distance of a triangle's edge, is too close to call: the query answers."""


def Pack(corners, tree, frames, facet_of, triangles, triangle_normals, edge_normals,
         vertex_normals, size, grid=None):  # fmt: skip
    """The index as one flat float64 array: the floats, then the ints' bytes viewed as
    float64 (`_Split`). A compiled call unboxes each argument at a cost (about 0.1-0.3 us an
    array), so a query passes one. The tail of each part is a query's work space (a stack of
    `_STACK` nodes and their bounds): allocating it costs more than the rest of the call
    on a small part. The kernels hold the GIL (no ``nogil``), so two single queries never
    use it at once; the parallel ones allocate their own."""
    order, boxes, children, ranges, _ = tree
    if grid is None:
        grid = StartGrid(np.zeros(3), 1.0, np.zeros((0, 0, 0), dtype=np.int64))
    sizes = np.array(
        [len(corners), len(boxes), len(vertex_normals), *grid.cells.shape], dtype=np.int64
    )
    # The leaves' triangles contiguous (the tree's order): a query reads a leaf's corners
    # and facets in one run of memory; normals stay by triangle (read once, for the sign).
    floats = np.concatenate(
        [[0.0, size], RAY_DIRECTIONS.ravel(), grid.origin, [1.0 / grid.cell]]
        + [
            a.ravel()
            for a in (
                corners[order],
                boxes,
                frames,
                triangle_normals,
                edge_normals,
                vertex_normals,
            )
        ]  # fmt: skip
        + [np.zeros(_STACK)]
    )
    floats[0] = len(floats)  # where the ints start
    ints = np.concatenate(
        [
            sizes,
            order,
            children.ravel(),
            ranges.ravel(),
            facet_of[order],
            triangles.ravel(),
            grid.cells.ravel(),
            np.zeros(_STACK, dtype=np.int64),
        ]  # fmt: skip
    )
    return np.ascontiguousarray(np.concatenate([floats, ints.astype(np.int64).view(np.float64)]))


@njit(cache=True, inline="always")
def _Split(data):
    start = int(data[0])
    return data[:start], data[start:].view(np.int64)


# Floats: where the ints start, the part's size, the ray directions (6, 3), the start grid's
# origin (3) and 1 / its cell's size. Ints: triangles, nodes, vertices, the grid's shape (3).
_F_SIZE, _F_RAYS, _F_GRID_ORIGIN, _F_GRID_SCALE, _F_HEADER = 1, 2, 20, 23, 24
_I_HEADER = 6


@njit(cache=True, inline="always")
def _Unpack(data):
    """The index's arrays, flat (1-D views; a reshape in a compiled call costs as much as
    the search of a small part): per tree position 9 corner coordinates; per node a box
    (lower 3, upper 3), an oriented box (15), children (2), a leaf range (2); per triangle
    its normal (3) and corners (3); per half-edge and per vertex a pseudo-normal (3)."""
    floats, ints = _Split(data)
    t, n, k = ints[0], ints[1], ints[2]
    at = _F_HEADER
    corners = floats[at : at + 9 * t]
    at += 9 * t
    boxes = floats[at : at + 6 * n]
    at += 6 * n
    frames = floats[at : at + 15 * n]
    at += 15 * n
    triangle_normals = floats[at : at + 3 * t]
    at += 3 * t
    edge_normals = floats[at : at + 9 * t]
    at += 9 * t
    vertex_normals = floats[at : at + 3 * k]
    at = _I_HEADER
    order = ints[at : at + t]
    at += t
    children = ints[at : at + 2 * n]
    at += 2 * n
    ranges = ints[at : at + 2 * n]
    at += 2 * n
    facet_of = ints[at : at + t]
    at += t
    triangles = ints[at : at + 3 * t]
    return (corners, boxes, frames, triangle_normals, edge_normals, vertex_normals, order,
            children, ranges, facet_of, triangles)  # fmt: skip


class StartGrid(NamedTuple):
    """Cells over a box round the part; per cell (C0, C1, C2) the tree position of the
    triangle nearest the cell's centre (`StartCells`), the start of a query from it."""

    origin: np.ndarray
    cell: float
    cells: np.ndarray


@njit(cache=True, inline="always")
def _StartPosition(p, data):
    """The start grid's triangle for p (a tree position), or -1 outside the grid."""
    floats, ints = _Split(data)
    shape0, shape1, shape2 = ints[3], ints[4], ints[5]
    if shape0 == 0:
        return -1
    scale, o = floats[_F_GRID_SCALE], _F_GRID_ORIGIN
    i = math.floor((p[0] - floats[o]) * scale)
    j = math.floor((p[1] - floats[o + 1]) * scale)
    k = math.floor((p[2] - floats[o + 2]) * scale)
    if not (0 <= i < shape0 and 0 <= j < shape1 and 0 <= k < shape2):
        return -1
    t, n = ints[0], ints[1]
    at = _I_HEADER + 5 * t + 4 * n  # after order, children, ranges, facet_of, triangles
    return ints[at + (int(i) * shape1 + int(j)) * shape2 + int(k)]


@njit(cache=True)
def StartPositions(points, data, out):
    """The start grid's triangle (a tree position, -1 outside the grid) of each point into
    `out`: an order for many points in which neighbours read the same nodes (`QueryMany`)."""
    for n in range(points.shape[0]):
        out[n] = _StartPosition(points[n], data)


@njit(cache=True, parallel=True)
def _NearestTriangles(points, data, tie, triangles):
    """The nearest triangle of each point (the start grid's build)."""
    (corners, boxes, frames, _, _, _, order, children, ranges, facet_of, _) = _Unpack(data)
    count = points.shape[0]
    for task in prange((count + _CHUNK - 1) // _CHUNK):
        stack, gaps, q = np.empty(_STACK, dtype=np.int64), np.empty(_STACK), np.empty(3)
        for n in range(task * _CHUNK, min(count, (task + 1) * _CHUNK)):
            triangles[n] = _Nearest(points[n], corners, order, boxes, frames, children, ranges,
                                    facet_of, tie, q, stack, gaps, -1)[2]  # fmt: skip


def StartCells(data, order, lower, upper, tie, cells_per_triangle=1.0, margin=0.5):
    """The start grid of a packed index: cubic cells over the part's box grown by
    ``margin`` times its size on every side, about ``cells_per_triangle`` cells per
    triangle (at most 64 per axis), each holding the triangle nearest its centre."""
    t = int(_Split(data)[1][0])
    extent = upper - lower
    grown_lower = lower - margin * extent.max()
    grown = extent + 2.0 * margin * extent.max()
    cell = float(np.cbrt(np.prod(grown) / max(cells_per_triangle * t, 1.0)))
    cell = max(cell, float(grown.max()) / 64.0)
    shape = np.maximum(np.ceil(grown / cell).astype(np.int64), 1)
    axes = [grown_lower[k] + cell * (np.arange(shape[k]) + 0.5) for k in range(3)]
    centres = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
    nearest = np.empty(len(centres), dtype=np.int64)
    _NearestTriangles(np.ascontiguousarray(centres), data, tie, nearest)
    position = np.empty_like(order)
    position[order] = np.arange(len(order))
    return StartGrid(grown_lower, cell, position[nearest].reshape(tuple(shape)))


@njit(cache=True, inline="always")
def _WorkSpace(data):
    floats, ints = _Split(data)
    return ints[ints.size - _STACK :], floats[floats.size - _STACK :]


@njit(cache=True)
def _Answer(p, data, tie, q, stack, gaps):
    """(facet, signed distance) of one point; writes its closest point into q. A point that
    is not finite gives facet -1."""
    if not (np.isfinite(p[0]) and np.isfinite(p[1]) and np.isfinite(p[2])):
        return -1, np.nan
    (corners, boxes, frames, triangle_normals, edge_normals, vertex_normals, order, children,
     ranges, facet_of, triangles) = _Unpack(data)  # fmt: skip
    facet, distance, t, kind, which = _Nearest(
        p,
        corners,
        order,
        boxes,
        frames,
        children,
        ranges,
        facet_of,
        tie,
        q,
        stack,
        gaps,
        _StartPosition(p, data),
    )
    if kind == _VERTEX:
        normals, at = vertex_normals, 3 * triangles[3 * t + which]
    elif kind == _EDGE:
        normals, at = edge_normals, 3 * (3 * t + which)
    else:
        normals, at = triangle_normals, 3 * t
    side = (
        (p[0] - q[0]) * normals[at] + (p[1] - q[1]) * normals[at + 1]
        + (p[2] - q[2]) * normals[at + 2]
    )  # fmt: skip
    return facet, -distance if side < 0.0 else distance


@njit(cache=True)
def QueryPoint(point, data, tie, closest):
    """Nearest facet and signed distance of one point (3,); its closest point into closest."""
    stack, gaps = _WorkSpace(data)
    return _Answer(point, data, tie, closest, stack, gaps)


_CHUNK = 64  # points per parallel task (each allocates its own work space)


@njit(cache=True, parallel=True)
def QueryPoints(points, data, tie, facets, signed, closest):
    """Nearest facet, signed distance (pseudo-normal sign) and closest point per point."""
    count = points.shape[0]
    for task in prange((count + _CHUNK - 1) // _CHUNK):
        stack, gaps = np.empty(_STACK, dtype=np.int64), np.empty(_STACK)
        for n in range(task * _CHUNK, min(count, (task + 1) * _CHUNK)):
            facets[n], signed[n] = _Answer(points[n], data, tie, closest[n], stack, gaps)


@njit(cache=True)
def _Crossings(p, data, stack):
    """The winding number of a closed mesh about p counted along a ray from p: the sum over
    the triangles it crosses of the sign of (direction . triangle normal), 1 inside and 0
    outside (Moeller and Trumbore's ray-triangle test at each leaf the ray's box test lets
    through). The ray leaves through the nearest face of the part's bounding box, so it
    meets the fewest nodes. Returns (winding, False), or (0, True) when a crossing is too
    close to call (`RAY_MARGIN`)."""
    floats, _ = _Split(data)
    corners, boxes, _, _, _, _, _, children, ranges, _, _ = _Unpack(data)
    p0, p1, p2 = p[0], p[1], p[2]
    exits = (boxes[3] - p0, p0 - boxes[0], boxes[4] - p1,
             p1 - boxes[1], boxes[5] - p2, p2 - boxes[2])  # fmt: skip
    which, shortest = 0, exits[0]
    for k in range(1, 6):
        if exits[k] < shortest:
            which, shortest = k, exits[k]
    if shortest < 0.0:
        return 0, False  # outside the part's box
    at = _F_RAYS + 3 * which
    d0, d1, d2 = floats[at], floats[at + 1], floats[at + 2]
    i0, i1, i2 = 1.0 / d0, 1.0 / d1, 1.0 / d2
    near = RAY_MARGIN * floats[_F_SIZE]
    winding = 0
    stack[0], top = 0, 1
    while top > 0:
        top -= 1
        node = stack[top]
        # The ray's parameter interval inside the node's box (slab tests; 1/d is never 0 or inf).
        a, b = (boxes[6 * node] - p0) * i0, (boxes[6 * node + 3] - p0) * i0
        enter, leave = min(a, b), max(a, b)
        a, b = (boxes[6 * node + 1] - p1) * i1, (boxes[6 * node + 4] - p1) * i1
        enter, leave = max(enter, min(a, b)), min(leave, max(a, b))
        a, b = (boxes[6 * node + 2] - p2) * i2, (boxes[6 * node + 5] - p2) * i2
        enter, leave = max(enter, min(a, b)), min(leave, max(a, b))
        if leave < max(enter, 0.0) - near:
            continue
        if children[2 * node] >= 0:
            stack[top], stack[top + 1] = children[2 * node + 1], children[2 * node]
            top += 2
            continue
        for position in range(ranges[2 * node], ranges[2 * node + 1]):
            a0, a1, a2 = (
                corners[9 * position],
                corners[9 * position + 1],
                corners[9 * position + 2],
            )
            e0 = corners[9 * position + 3] - a0
            e1 = corners[9 * position + 4] - a1
            e2 = corners[9 * position + 5] - a2
            f0 = corners[9 * position + 6] - a0
            f1 = corners[9 * position + 7] - a1
            f2 = corners[9 * position + 8] - a2
            h0, h1, h2 = d1 * f2 - d2 * f1, d2 * f0 - d0 * f2, d0 * f1 - d1 * f0
            det = e0 * h0 + e1 * h1 + e2 * h2  # = -d . (e x f): the ray against the normal
            s0, s1, s2 = p0 - a0, p1 - a1, p2 - a2
            scale = math.sqrt(e0 * e0 + e1 * e1 + e2 * e2) * math.sqrt(f0 * f0 + f1 * f1 + f2 * f2)
            if abs(det) <= RAY_MARGIN * scale:
                # The ray runs along the triangle's plane: too close to call if it passes
                # near the triangle itself (its distance to the triangle's box is small).
                if _LineNearBox(corners, position, p0, p1, p2, d0, d1, d2, near):
                    return 0, True
                continue
            inverse = 1.0 / det
            u = (s0 * h0 + s1 * h1 + s2 * h2) * inverse
            if u < -RAY_MARGIN or u > 1.0 + RAY_MARGIN:
                continue
            r0, r1, r2 = s1 * e2 - s2 * e1, s2 * e0 - s0 * e2, s0 * e1 - s1 * e0
            v = (d0 * r0 + d1 * r1 + d2 * r2) * inverse
            if v < -RAY_MARGIN or u + v > 1.0 + RAY_MARGIN:
                continue
            t = (f0 * r0 + f1 * r1 + f2 * r2) * inverse
            if t < -near:
                continue  # behind the start
            if t <= near or u <= RAY_MARGIN or v <= RAY_MARGIN or u + v >= 1.0 - RAY_MARGIN:
                return 0, True  # p on the triangle, or the ray through an edge or a vertex
            winding += 1 if det < 0.0 else -1  # leaving through a front face counts +1
    return winding, False


@njit(cache=True, inline="always")
def _LineNearBox(corners, position, p0, p1, p2, d0, d1, d2, near):
    """Whether the ray p + t d (t >= 0) passes within ``near`` of triangle ``position``'s
    bounding box (the case of a ray in the triangle's plane)."""
    enter, leave = 0.0, np.inf
    for axis in range(3):
        low = min(corners[9 * position + axis], corners[9 * position + 3 + axis],
                  corners[9 * position + 6 + axis]) - near  # fmt: skip
        high = max(corners[9 * position + axis], corners[9 * position + 3 + axis],
                   corners[9 * position + 6 + axis]) + near  # fmt: skip
        start = p0 if axis == 0 else (p1 if axis == 1 else p2)
        direction = d0 if axis == 0 else (d1 if axis == 1 else d2)
        a, b = (low - start) / direction, (high - start) / direction
        enter, leave = max(enter, min(a, b)), min(leave, max(a, b))
    return enter <= leave


@njit(cache=True)
def ContainsPoint(p, data, tie, solid):
    """1 if p is inside the solid (the signed distance <= 0), 0 if not, -1 if p is not
    finite. A solid is answered by `_Crossings` (a ray, a few microseconds at any size),
    falling back on the signed distance of the query when the ray is too close to call; an
    open surface by the query's sign."""
    if not (np.isfinite(p[0]) and np.isfinite(p[1]) and np.isfinite(p[2])):
        return -1
    stack, gaps = _WorkSpace(data)
    if solid:
        winding, unsure = _Crossings(p, data, stack)
        if not unsure:
            return 1 if winding > 0 else 0
    q = np.empty(3)
    _, signed = _Answer(p, data, tie, q, stack, gaps)
    return 1 if signed <= 0.0 else 0


@njit(cache=True)
def FacetsWithin(p, radius, data, out):
    """The facets with a triangle within ``radius`` of p (closed), ascending and unique, into
    ``out``; returns how many (above len(out): out was too short, call again with a longer
    one; -1: p is not finite)."""
    if not (np.isfinite(p[0]) and np.isfinite(p[1]) and np.isfinite(p[2])):
        return -1
    corners, boxes, frames, _, _, _, _, children, ranges, facet_of, _ = _Unpack(data)
    stack, _ = _WorkSpace(data)
    stack[0], top, count = 0, 1, 0
    while top > 0:
        top -= 1
        node = stack[top]
        if _LowerBoundSquared(boxes, frames, node, p[0], p[1], p[2]) > radius * radius:
            continue
        if children[2 * node] < 0:
            for position in range(ranges[2 * node], ranges[2 * node + 1]):
                q0, q1, q2, _, _ = _ClosestOnTriangle(corners, position, p[0], p[1], p[2])
                if (p[0] - q0) ** 2 + (p[1] - q1) ** 2 + (p[2] - q2) ** 2 <= radius * radius:
                    if count < len(out):
                        out[count] = facet_of[position]
                    count += 1
            continue
        stack[top], stack[top + 1] = children[2 * node + 1], children[2 * node]
        top += 2
    if count > len(out):
        return count
    out[:count].sort()
    unique = 0
    for n in range(count):
        if unique == 0 or out[n] != out[unique - 1]:
            out[unique] = out[n]
            unique += 1
    return unique
