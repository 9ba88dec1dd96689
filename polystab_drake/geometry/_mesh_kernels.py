"""Compiled queries of `MeshPart` (numba, cached on disk): a bounding-box tree of triangles.

The tree (`build_tree`, numpy) splits the triangles at the median centroid along the widest
axis until a leaf holds at most ``leaf_size``; a node is its axis-aligned box. A query
descends nearer child first and prunes a node whose box lies farther than the best distance
plus the tie tolerance, so the answer is exact. At a leaf each triangle's closest point is
Ericson's (Real-Time Collision Detection, section 5.1.5), which also names the feature
(interior, edge or vertex) whose pseudo-normal gives the sign.
"""

import numpy as np
from numba import njit, prange

_FACE, _VERTEX, _EDGE = 0, 1, 2
_STACK = 128


def build_tree(corners: np.ndarray, leaf_size: int = 8):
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
def _box_distance_squared(boxes, node, y0, y1, y2):
    total = 0.0
    for k, value in ((0, y0), (1, y1), (2, y2)):
        low, high = boxes[node, 0, k], boxes[node, 1, k]
        if value < low:
            total += (low - value) ** 2
        elif value > high:
            total += (value - high) ** 2
    return total


@njit(cache=True)
def _closest_on_triangle(corners, t, p):
    """(q (3,), kind, which) of triangle t; as `mesh_part.closest_on_triangles`."""
    a, b, c = corners[t, 0], corners[t, 1], corners[t, 2]
    ab, ac, ap = b - a, c - a, p - a
    d1, d2 = ab @ ap, ac @ ap
    if d1 <= 0.0 and d2 <= 0.0:
        return a.copy(), _VERTEX, 0
    bp = p - b
    d3, d4 = ab @ bp, ac @ bp
    if d3 >= 0.0 and d4 <= d3:
        return b.copy(), _VERTEX, 1
    vc = d1 * d4 - d3 * d2
    if vc <= 0.0 and d1 >= 0.0 and d3 <= 0.0:
        return a + ab * (d1 / (d1 - d3)), _EDGE, 0
    cp = p - c
    d5, d6 = ab @ cp, ac @ cp
    if d6 >= 0.0 and d5 <= d6:
        return c.copy(), _VERTEX, 2
    vb = d5 * d2 - d1 * d6
    if vb <= 0.0 and d2 >= 0.0 and d6 <= 0.0:
        return a + ac * (d2 / (d2 - d6)), _EDGE, 2
    va = d3 * d6 - d5 * d4
    if va <= 0.0 and d4 - d3 >= 0.0 and d5 - d6 >= 0.0:
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))), _EDGE, 1
    denominator = 1.0 / (va + vb + vc)
    return a + ab * (vb * denominator) + ac * (vc * denominator), _FACE, 0


@njit(cache=True)
def _nearest(p, corners, order, boxes, children, ranges, facet_of, tie, closest):
    """(facet, distance, triangle, kind, which) nearest p; writes the closest point."""
    stack = np.empty(_STACK, dtype=np.int64)
    stack[0], top = 0, 1
    best, best_facet, best_triangle, best_kind, best_which = np.inf, -1, -1, 0, 0
    while top > 0:
        top -= 1
        node = stack[top]
        reach = best + tie
        if _box_distance_squared(boxes, node, p[0], p[1], p[2]) > reach * reach:
            continue
        left, right = children[node, 0], children[node, 1]
        if left < 0:
            for position in range(ranges[node, 0], ranges[node, 1]):
                t = order[position]
                q, kind, which = _closest_on_triangle(corners, t, p)
                distance = np.sqrt((p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2)
                facet = facet_of[t]
                if distance < best - tie or (distance <= best + tie and facet < best_facet):
                    best_facet = facet
                if distance < best:
                    best, best_triangle, best_kind, best_which = distance, t, kind, which
                    closest[:] = q
            continue
        near_left = _box_distance_squared(boxes, left, p[0], p[1], p[2])
        near_right = _box_distance_squared(boxes, right, p[0], p[1], p[2])
        if near_left <= near_right:  # the nearer child is popped first
            stack[top], stack[top + 1] = right, left
        else:
            stack[top], stack[top + 1] = left, right
        top += 2
    return best_facet, best, best_triangle, best_kind, best_which


@njit(cache=True, parallel=True)
def query_points(
    points, corners, order, boxes, children, ranges, facet_of, triangles,
    triangle_normals, edge_normals, vertex_normals, tie, facets, signed, closest,
):  # fmt: skip
    """Nearest facet, signed distance (pseudo-normal sign) and closest point per point."""
    for n in prange(len(points)):
        p = points[n]
        q = closest[n]
        facet, distance, t, kind, which = _nearest(
            p, corners, order, boxes, children, ranges, facet_of, tie, q
        )
        if kind == _VERTEX:
            normal = vertex_normals[triangles[t, which]]
        elif kind == _EDGE:
            normal = edge_normals[3 * t + which]
        else:
            normal = triangle_normals[t]
        side = (p[0] - q[0]) * normal[0] + (p[1] - q[1]) * normal[1] + (p[2] - q[2]) * normal[2]
        facets[n] = facet
        signed[n] = -distance if side < 0.0 else distance


@njit(cache=True)
def triangles_within(p, radius, corners, order, boxes, children, ranges, out):
    """The triangles within ``radius`` of p (closed) into ``out``; returns how many (a
    count above len(out) means out was too short: call again with a longer one)."""
    stack = np.empty(_STACK, dtype=np.int64)
    stack[0], top, count = 0, 1, 0
    while top > 0:
        top -= 1
        node = stack[top]
        if _box_distance_squared(boxes, node, p[0], p[1], p[2]) > radius * radius:
            continue
        if children[node, 0] < 0:
            for position in range(ranges[node, 0], ranges[node, 1]):
                t = order[position]
                q, _, _ = _closest_on_triangle(corners, t, p)
                if (p[0] - q[0]) ** 2 + (p[1] - q[1]) ** 2 + (p[2] - q[2]) ** 2 <= radius**2:
                    if count < len(out):
                        out[count] = t
                    count += 1
            continue
        stack[top], stack[top + 1] = children[node, 1], children[node, 0]
        top += 2
    return count
