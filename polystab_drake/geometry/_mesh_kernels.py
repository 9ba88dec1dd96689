"""Compiled queries of `MeshPart` (numba, cached on disk): a bounding-box tree of triangles.

The tree (`BuildTree`, numpy) splits the triangles at the median centroid along the widest
axis until a leaf holds at most ``leaf_size``; a node is its axis-aligned box. A query
descends nearer child first and prunes a node whose box lies farther than the best distance
plus the tie tolerance, so the answer is exact. At a leaf each triangle's closest point is
Ericson's (Real-Time Collision Detection, section 5.1.5), which also names the feature
(interior, edge or vertex) whose pseudo-normal gives the sign.
"""

import math

import numpy as np
from numba import njit, prange

_FACE, _VERTEX, _EDGE = 0, 1, 2
_STACK = 128


def BuildTree(corners: np.ndarray, leaf_size: int = 8):
    """(order, node boxes (N, 2, 3), children (N, 2), leaf ranges (N, 2)) of triangles
    given by their corners (T, 3, 3); a leaf has children (-1, -1) and holds the triangles
    order[start:end]; an inner node has an empty range."""
    centroid = corners.mean(axis=1)
    lower, upper = corners.min(axis=1), corners.max(axis=1)
    order = np.arange(len(corners))
    boxes, children, ranges = [], [], []
    pending = [(0, len(corners), -1, 0)]  # start, end, parent, which child
    while pending:
        start, end, parent, side = pending.pop()
        node = len(boxes)
        if parent >= 0:
            children[parent][side] = node
        members = order[start:end]
        boxes.append((lower[members].min(axis=0), upper[members].max(axis=0)))
        children.append([-1, -1])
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
    )


@njit(cache=True, inline="always")
def _BoxDistanceSquared(boxes, node, y0, y1, y2):
    total = 0.0
    gap = max(boxes[node, 0, 0] - y0, y0 - boxes[node, 1, 0], 0.0)
    total += gap * gap
    gap = max(boxes[node, 0, 1] - y1, y1 - boxes[node, 1, 1], 0.0)
    total += gap * gap
    gap = max(boxes[node, 0, 2] - y2, y2 - boxes[node, 1, 2], 0.0)
    return total + gap * gap


@njit(cache=True, inline="always")
def _ClosestOnTriangle(corners, t, p0, p1, p2):
    """(q0, q1, q2, kind, which) of triangle t; scalars only (no allocation per triangle)."""
    a0, a1, a2 = corners[t, 0, 0], corners[t, 0, 1], corners[t, 0, 2]
    b0, b1, b2 = corners[t, 1, 0], corners[t, 1, 1], corners[t, 1, 2]
    c0, c1, c2 = corners[t, 2, 0], corners[t, 2, 1], corners[t, 2, 2]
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
def _Nearest(p, corners, order, boxes, children, ranges, facet_of, tie, closest):
    """(facet, distance, triangle, kind, which) nearest p; writes the closest point.

    `corners` and `facet_of` are in the tree's order (a leaf's triangles contiguous);
    `order` maps a position back to the triangle. A child's box distance is computed once,
    when its parent is opened, and kept on the stack beside it."""
    stack = np.empty(_STACK, dtype=np.int64)
    gaps = np.empty(_STACK, dtype=np.float64)  # squared box distance of each stacked node
    p0, p1, p2 = p[0], p[1], p[2]
    stack[0], gaps[0], top = 0, 0.0, 1
    best, best_facet, best_position, best_kind, best_which = np.inf, -1, -1, 0, 0
    while top > 0:
        top -= 1
        node = stack[top]
        reach = best + tie
        if gaps[top] > reach * reach:
            continue
        left, right = children[node, 0], children[node, 1]
        if left < 0:
            for position in range(ranges[node, 0], ranges[node, 1]):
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
        near_left = _BoxDistanceSquared(boxes, left, p0, p1, p2)
        near_right = _BoxDistanceSquared(boxes, right, p0, p1, p2)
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


def Pack(corners, tree, facet_of, triangles, triangle_normals, edge_normals, vertex_normals):
    """The index as two flat arrays (one float64, one int64): a compiled call unboxes each
    argument at a cost (about 0.3 us an array), so a query passes two, not thirteen."""
    order, boxes, children, ranges = tree
    sizes = np.array([len(corners), len(boxes), len(vertex_normals)], dtype=np.int64)
    # The leaves' triangles contiguous (the tree's order): a query reads a leaf's corners
    # and facets in one run of memory; normals stay by triangle (read once, for the sign).
    floats = np.concatenate(
        [
            a.ravel()
            for a in (corners[order], boxes, triangle_normals, edge_normals, vertex_normals)
        ]
    )
    ints = np.concatenate(
        [sizes, order, children.ravel(), ranges.ravel(), facet_of[order], triangles.ravel()]
    )
    return np.ascontiguousarray(floats), np.ascontiguousarray(ints, dtype=np.int64)


@njit(cache=True, inline="always")
def _Unpack(floats, ints):
    t, n, k = ints[0], ints[1], ints[2]
    corners = floats[: 9 * t].reshape((t, 3, 3))
    at = 9 * t
    boxes = floats[at : at + 6 * n].reshape((n, 2, 3))
    at += 6 * n
    triangle_normals = floats[at : at + 3 * t].reshape((t, 3))
    at += 3 * t
    edge_normals = floats[at : at + 9 * t].reshape((3 * t, 3))
    at += 9 * t
    vertex_normals = floats[at : at + 3 * k].reshape((k, 3))
    at = 3
    order = ints[at : at + t]
    at += t
    children = ints[at : at + 2 * n].reshape((n, 2))
    at += 2 * n
    ranges = ints[at : at + 2 * n].reshape((n, 2))
    at += 2 * n
    facet_of = ints[at : at + t]
    at += t
    triangles = ints[at : at + 3 * t].reshape((t, 3))
    return (corners, boxes, triangle_normals, edge_normals, vertex_normals, order, children,
            ranges, facet_of, triangles)  # fmt: skip


@njit(cache=True)
def _Answer(p, floats, ints, tie, q):
    """(facet, signed distance) of one point; writes its closest point into q. A point that
    is not finite gives facet -1."""
    if not (np.isfinite(p[0]) and np.isfinite(p[1]) and np.isfinite(p[2])):
        return -1, np.nan
    (corners, boxes, triangle_normals, edge_normals, vertex_normals, order, children,
     ranges, facet_of, triangles) = _Unpack(floats, ints)  # fmt: skip
    facet, distance, t, kind, which = _Nearest(
        p, corners, order, boxes, children, ranges, facet_of, tie, q
    )
    if kind == _VERTEX:
        normal = vertex_normals[triangles[t, which]]
    elif kind == _EDGE:
        normal = edge_normals[3 * t + which]
    else:
        normal = triangle_normals[t]
    side = (p[0] - q[0]) * normal[0] + (p[1] - q[1]) * normal[1] + (p[2] - q[2]) * normal[2]
    return facet, -distance if side < 0.0 else distance


@njit(cache=True)
def QueryPoint(point, floats, ints, tie, closest):
    """Nearest facet and signed distance of one point (3,); its closest point into closest."""
    return _Answer(point, floats, ints, tie, closest)


@njit(cache=True, parallel=True)
def QueryPoints(points, floats, ints, tie, facets, signed, closest):
    """Nearest facet, signed distance (pseudo-normal sign) and closest point per point."""
    for n in prange(len(points)):
        facets[n], signed[n] = _Answer(points[n], floats, ints, tie, closest[n])


@njit(cache=True)
def FacetsWithin(p, radius, floats, ints, out):
    """The facets with a triangle within ``radius`` of p (closed), ascending and unique, into
    ``out``; returns how many (above len(out): out was too short, call again with a longer
    one; -1: p is not finite)."""
    if not (np.isfinite(p[0]) and np.isfinite(p[1]) and np.isfinite(p[2])):
        return -1
    corners, boxes, _, _, _, _, children, ranges, facet_of, _ = _Unpack(floats, ints)
    stack = np.empty(_STACK, dtype=np.int64)
    stack[0], top, count = 0, 1, 0
    while top > 0:
        top -= 1
        node = stack[top]
        if _BoxDistanceSquared(boxes, node, p[0], p[1], p[2]) > radius * radius:
            continue
        if children[node, 0] < 0:
            for position in range(ranges[node, 0], ranges[node, 1]):
                q0, q1, q2, _, _ = _ClosestOnTriangle(corners, position, p[0], p[1], p[2])
                if (p[0] - q0) ** 2 + (p[1] - q1) ** 2 + (p[2] - q2) ** 2 <= radius * radius:
                    if count < len(out):
                        out[count] = facet_of[position]
                    count += 1
            continue
        stack[top], stack[top + 1] = children[node, 1], children[node, 0]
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
