"""Compiled search kernels of `FacetLocator` (numba, cached on disk).

The kernels read two flat arrays built by `_locator_layout.py`, one of floats and one of
integers. The layouts are:

floats: ``[0:3]`` the reference point o, ``[3]`` the tie tolerance, ``[4]`` and ``[5]`` the
absolute and relative (times |y - o|) rounding margins of the bounds, ``[6:9]`` the direction
map's scaling, ``[9]`` where the ints start; then one record of `NODE_WIDTH` floats per tree
node, one of `FACET_WIDTH` floats per facet (tree order), one of `EDGE_WIDTH` floats per
polygon edge, and `FLOAT_SCRATCH` floats of work space.

ints: a header of `HEADER` offsets (the ``H_*`` slots), then per node ``(first, count,
parent)``: a leaf holds the facets at tree positions ``first .. first + count - 1``, an inner
node (count 0) has the children ``first`` and ``first + 1``; per facet ``(first_edge,
edge_count, facet_index, leaf)``; the tree position of each facet index; per edge ``(twin,
start vertex, end vertex, facet)``; the facets around each vertex in CSR form; the direction
map (a tree position per cell); per node the tree positions of its facets, ``(first,
count)`` (contiguous under every node); and `INT_SCRATCH` integers of work space.

Both live in one float64 array (`split` views its tail as the ints), because every array
handed to a numba function costs about 0.1 us to unbox from Python and a query has a budget
of a few microseconds.
"""

import math

import numpy as np
from numba import njit, prange

TIE_TOLERANCE = 1e-12
"""Distances (and scores) within this many metres of the best tie; the lowest facet index
wins. The one tie tolerance of the package: the index's queries (``floats[3]``), the
selector's ridge rule and closest-facet rule, and the path-following routes read it."""

# Node: centre c (3), frame rows n, u, v (9), half-extents (3), cos alpha, sin alpha, offset
# range of a.o + b (2), then n.(c - o), u.(c - o), v.(c - o).
NODE_WIDTH = 22
FACET_WIDTH = 4  # unit normal a (3), offset b
EDGE_WIDTH = 10  # start vertex (3), edge vector (3), outward in-plane normal (3), 1/|edge|^2
NODE_INT_WIDTH = 3  # first (child or facet), facet count (0: inner node), parent (-1: root)
FACET_INT_WIDTH = 4  # first edge, edge count, facet index, leaf node
EDGE_INT_WIDTH = 4  # twin edge (-1: none), start vertex, end vertex, facet (tree position)
HEADER = 17
# Header slots of ints.
(
    H_NODES,
    H_FACETS,
    H_NODE_FLOATS,
    H_FACET_FLOATS,
    H_EDGE_FLOATS,
    H_NODE_INTS,
    H_FACET_INTS,
    H_TREE_POSITION,
    H_EDGE_INTS,
    H_STAR_INDPTR,
    H_STAR_INDICES,
    H_MAP,
    H_MAP_SIZE,
    H_FLOAT_SCRATCH,
    H_INT_SCRATCH,
    H_FIRST_LEAF,
    H_NODE_RANGES,
) = range(17)
# Float header: o (3), tie tolerance, absolute and relative margins, then 1 / half-extent of
# the vertices' bounding box per axis (the direction map's scaling).
F_MAP_SCALE = 6
F_INT_START = 9  # where the ints start in the combined array (see `split`)
FLOAT_HEADER = 10
STACK_SIZE = 128
CANDIDATE_CAPACITY = 64
# Work space of a query at the end of the floats and of the ints: allocating it costs more
# than a third of a microsecond per call. The kernels hold the GIL (no ``nogil``), so two
# queries never use it at once.
FLOAT_SCRATCH = STACK_SIZE + 2 * CANDIDATE_CAPACITY
INT_SCRATCH = STACK_SIZE + CANDIDATE_CAPACITY
WALK_STEPS = 64
# Query failures, returned in place of a facet index (the caller raises).
NOT_FINITE = -1
BAD_SHAPE = -2
BAD_HINT = -3
# Points per task of the parallel array queries (each task keeps its own work space and seeds
# each query with the previous answer).
CHUNK_POINTS = 256


# The small helpers below are inlined where they are called (``inline="always"``): numba does
# not inline one compiled function into another, and a call per facet or tree node made the
# queries 15-20 % slower (kernel time per query, measured against the same helpers not inlined).


@njit(cache=True, inline="always")
def _node_local(floats, base, x0, x1, x2):
    """The coordinates of x - c in the frame (n, u, v) of the node's record at base."""
    dx = x0 - floats[base]
    dy = x1 - floats[base + 1]
    dz = x2 - floats[base + 2]
    l0 = floats[base + 3] * dx + floats[base + 4] * dy + floats[base + 5] * dz
    l1 = floats[base + 6] * dx + floats[base + 7] * dy + floats[base + 8] * dz
    l2 = floats[base + 9] * dx + floats[base + 10] * dy + floats[base + 11] * dz
    return l0, l1, l2


@njit(cache=True, inline="always")
def _box_gap(floats, base, l0, l1, l2):
    """Distance to the node's oriented box from the point at local coordinates l."""
    e0 = max(abs(l0) - floats[base + 12], 0.0)
    e1 = max(abs(l1) - floats[base + 13], 0.0)
    e2 = max(abs(l2) - floats[base + 14], 0.0)
    return math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)


@njit(cache=True, inline="always")
def _plane_range(floats, base, l0, l1, l2, z_norm):
    """(lowest, highest) a.(y - o) over the node's cone of normals {angle(a, n) <= alpha},
    y at local coordinates l and |y - o| = z_norm (add the offset range for a.y + b)."""
    # z = y - o; its component along the cone axis n is n.(y - c) + n.(c - o).
    along = l0 + floats[base + 19]
    # |z - (n.z) n| from the in-frame components, without cancellation.
    across_u = l1 + floats[base + 20]
    across_v = l2 + floats[base + 21]
    across = math.sqrt(across_u * across_u + across_v * across_v)
    cos_alpha = floats[base + 15]
    sin_alpha = floats[base + 16]
    if along >= z_norm * cos_alpha:
        highest = z_norm
    else:
        highest = along * cos_alpha + across * sin_alpha
    if along <= -z_norm * cos_alpha:
        lowest = -z_norm
    else:
        lowest = along * cos_alpha - across * sin_alpha
    return lowest, highest


@njit(cache=True)
def _node_bound(floats, base, y0, y1, y2, z_norm):
    """Lower bound on the distance from y to every facet polygon held by one node.

    The larger of two bounds: the distance to the node's oriented box, and the smallest
    |a.y + b| over the normal cone {angle(a, n) <= alpha} and offset range of its facets
    (a point-to-polygon distance is at least the point-to-plane distance).
    """
    l0, l1, l2 = _node_local(floats, base, y0, y1, y2)
    box = _box_gap(floats, base, l0, l1, l2)
    lowest, highest = _plane_range(floats, base, l0, l1, l2, z_norm)
    plane_low = lowest + floats[base + 17]
    plane_high = highest + floats[base + 18]
    plane = 0.0
    if plane_low > 0.0:
        plane = plane_low
    elif plane_high < 0.0:
        plane = -plane_high
    return max(box, plane)


@njit(cache=True, inline="always")
def _plane_value(floats, f, x0, x1, x2):
    """a.x + b for the facet record (`FACET_WIDTH` floats) at f."""
    return floats[f] * x0 + floats[f + 1] * x1 + floats[f + 2] * x2 + floats[f + 3]


@njit(cache=True, inline="always")
def _depth_of_reference(floats, f):
    """-(a.o + b): how far the reference point o lies below the plane of the facet at f."""
    return -_plane_value(floats, f, floats[0], floats[1], floats[2])


@njit(cache=True)
def _facet_distance(floats, ints, position, y0, y1, y2, cutoff):
    """(distance, a.y + b) from y to the facet polygon at a tree position; the distance is inf
    when the facet's plane alone is farther than cutoff.

    `_closest_feature`'s arithmetic without the closest point's bookkeeping: this
    distance-only loop is what the radius and tie queries run per facet, and calling (or
    inlining) `_closest_feature` here made the selector's J query 4-6 % slower (measured).
    """
    facet = ints[H_FACET_FLOATS] + FACET_WIDTH * position
    a0 = floats[facet]
    a1 = floats[facet + 1]
    a2 = floats[facet + 2]
    plane = _plane_value(floats, facet, y0, y1, y2)
    if abs(plane) > cutoff:
        return np.inf, plane
    p0 = y0 - plane * a0
    p1 = y1 - plane * a1
    p2 = y2 - plane * a2
    first_edge = ints[ints[H_FACET_INTS] + FACET_INT_WIDTH * position]
    edge_count = ints[ints[H_FACET_INTS] + FACET_INT_WIDTH * position + 1]
    inside = True
    nearest_squared = np.inf
    for edge in range(first_edge, first_edge + edge_count):
        e = ints[H_EDGE_FLOATS] + EDGE_WIDTH * edge
        v0 = floats[e]
        v1 = floats[e + 1]
        v2 = floats[e + 2]
        if (p0 - v0) * floats[e + 6] + (p1 - v1) * floats[e + 7] + (p2 - v2) * floats[e + 8] > 0.0:
            inside = False
            d0 = floats[e + 3]
            d1 = floats[e + 4]
            d2 = floats[e + 5]
            t = ((y0 - v0) * d0 + (y1 - v1) * d1 + (y2 - v2) * d2) * floats[e + 9]
            t = min(max(t, 0.0), 1.0)
            r0 = y0 - (v0 + t * d0)
            r1 = y1 - (v1 + t * d1)
            r2 = y2 - (v2 + t * d2)
            squared = r0 * r0 + r1 * r1 + r2 * r2
            if squared < nearest_squared:
                nearest_squared = squared
    if inside:
        return abs(plane), plane
    return math.sqrt(nearest_squared), plane


@njit(cache=True, inline="always")
def _closest_feature(floats, ints, position, y0, y1, y2):
    """The point q of the facet polygon at a tree position closest to y, and where it lies.

    Returns (distance, a.y + b, q0, q1, q2, edge, where) with where 0 when q is the projection
    of y (inside the polygon), 1 when q is inside the edge `edge`, 2 and 3 when q is the start
    and the end vertex of `edge`. The polygon's closest point is the projection p of y when p
    passes every edge's outward test; otherwise it lies on an edge whose outward test p fails
    (the polygon is convex). The same arithmetic as `_facet_distance`.
    """
    facet = ints[H_FACET_FLOATS] + FACET_WIDTH * position
    a0 = floats[facet]
    a1 = floats[facet + 1]
    a2 = floats[facet + 2]
    plane = _plane_value(floats, facet, y0, y1, y2)
    p0 = y0 - plane * a0
    p1 = y1 - plane * a1
    p2 = y2 - plane * a2
    first_edge = ints[ints[H_FACET_INTS] + FACET_INT_WIDTH * position]
    edge_count = ints[ints[H_FACET_INTS] + FACET_INT_WIDTH * position + 1]
    nearest_squared = np.inf
    c0 = p0
    c1 = p1
    c2 = p2
    nearest_edge = -1
    where = 0
    for edge in range(first_edge, first_edge + edge_count):
        e = ints[H_EDGE_FLOATS] + EDGE_WIDTH * edge
        v0 = floats[e]
        v1 = floats[e + 1]
        v2 = floats[e + 2]
        if (p0 - v0) * floats[e + 6] + (p1 - v1) * floats[e + 7] + (p2 - v2) * floats[e + 8] > 0.0:
            d0 = floats[e + 3]
            d1 = floats[e + 4]
            d2 = floats[e + 5]
            t = ((y0 - v0) * d0 + (y1 - v1) * d1 + (y2 - v2) * d2) * floats[e + 9]
            t = min(max(t, 0.0), 1.0)
            q0 = v0 + t * d0
            q1 = v1 + t * d1
            q2 = v2 + t * d2
            r0 = y0 - q0
            r1 = y1 - q1
            r2 = y2 - q2
            squared = r0 * r0 + r1 * r1 + r2 * r2
            if squared < nearest_squared:
                nearest_squared = squared
                c0 = q0
                c1 = q1
                c2 = q2
                nearest_edge = edge
                where = 2 if t == 0.0 else (3 if t == 1.0 else 1)
    if where == 0:
        return abs(plane), plane, c0, c1, c2, nearest_edge, where
    return math.sqrt(nearest_squared), plane, c0, c1, c2, nearest_edge, where


@njit(cache=True, inline="always")
def _record(found, count, best, tolerance, position, distance, plane):
    """Keep (position, distance) if it may end within the tie tolerance of the minimum, in
    `found` = (candidates, distances, planes), the work space's candidate buffers.

    Returns (count, best); count is -1 once more candidates tie than the buffer holds.
    """
    candidates, distances, planes = found
    if distance > best + tolerance:
        return count, best
    if distance < best:
        best = distance
    if count == candidates.shape[0]:
        kept = 0
        for j in range(count):
            if distances[j] <= best + tolerance:
                candidates[kept] = candidates[j]
                distances[kept] = distances[j]
                planes[kept] = planes[j]
                kept += 1
        count = kept
        if count == candidates.shape[0]:
            return -1, best
    candidates[count] = position
    distances[count] = distance
    planes[count] = plane
    return count + 1, best


@njit(cache=True, inline="always")
def _consider(floats, ints, facet, y0, y1, y2, slack, tolerance, found, count, best):
    """Evaluate facet `facet` and `_record` it if it can be (among) the nearest; with
    count < 0 only the best distance is kept. Returns (count, best) as `_record` does."""
    distance, plane = _facet_distance(floats, ints, facet, y0, y1, y2, best + slack)
    if distance <= best + tolerance:
        if count >= 0:
            count, best = _record(found, count, best, tolerance, facet, distance, plane)
        elif distance < best:
            best = distance
    return count, best


@njit(cache=True, inline="always")
def _leaf_positions(ints, leaf):
    """(first, end): the facets of a leaf node are at tree positions first .. end - 1."""
    first = ints[ints[H_NODE_INTS] + NODE_INT_WIDTH * leaf]
    return first, first + ints[ints[H_NODE_INTS] + NODE_INT_WIDTH * leaf + 1]


@njit(cache=True, inline="always")
def _consider_leaf(floats, ints, leaf, y0, y1, y2, slack, found, count, best):
    """`_consider` every facet of a leaf node. Returns (count, best) as `_record` does."""
    tolerance = floats[3]
    first, end = _leaf_positions(ints, leaf)
    for facet in range(first, end):
        count, best = _consider(
            floats, ints, facet, y0, y1, y2, slack, tolerance, found, count, best
        )
    return count, best


@njit(cache=True)
def _box_distance(floats, base, x0, x1, x2):
    """Distance from x to a node's oriented box."""
    l0, l1, l2 = _node_local(floats, base, x0, x1, x2)
    return _box_gap(floats, base, l0, l1, l2)


@njit(cache=True)
def _far_corner(floats, base, y0, y1, y2):
    """Distance from y to the farthest point of a node's oriented box."""
    l0, l1, l2 = _node_local(floats, base, y0, y1, y2)
    e0 = abs(l0) + floats[base + 12]
    e1 = abs(l1) + floats[base + 13]
    e2 = abs(l2) + floats[base + 14]
    return math.sqrt(e0 * e0 + e1 * e1 + e2 * e2)


@njit(cache=True)
def _plane_high(floats, base, y0, y1, y2, z_norm):
    """Upper bound on a.y + b over a node's facets: the largest over its cone of normals and
    range of offsets (the upper half of `_node_bound`'s plane bound)."""
    l0, l1, l2 = _node_local(floats, base, y0, y1, y2)
    return _plane_range(floats, base, l0, l1, l2, z_norm)[1] + floats[base + 18]


@njit(cache=True)
def _walk(floats, ints, position, y0, y1, y2):
    """Walk over the surface from a facet toward the closest point of P.

    At each step q is the closest point of the current facet polygon. q is the closest point
    of P (certified) iff y - q lies in P's normal cone at q: y above the facet's plane when q is
    the projection; y on the outer side of the neighbour facet's edge when q is inside an edge;
    (y - q).(u - q) <= 0 for every vertex u of the facets around q when q is a vertex. If the
    test fails, a neighbour facet is strictly nearer and the walk moves there.

    Returns (position, distance, plane, q0, q1, q2, certified, edge, where), the last two
    as `_closest_feature` returns them.
    """
    edge_floats = ints[H_EDGE_FLOATS]
    edge_ints = ints[H_EDGE_INTS]
    facet_ints = ints[H_FACET_INTS]
    for _ in range(WALK_STEPS):
        distance, plane, q0, q1, q2, edge, where = _closest_feature(
            floats, ints, position, y0, y1, y2
        )
        if where == 0:
            return position, distance, plane, q0, q1, q2, plane > 0.0, edge, where
        if where == 1:
            twin = ints[edge_ints + EDGE_INT_WIDTH * edge]
            if twin < 0:
                break
            e = edge_floats + EDGE_WIDTH * twin
            outer = (
                (y0 - floats[e]) * floats[e + 6]
                + (y1 - floats[e + 1]) * floats[e + 7]
                + (y2 - floats[e + 2]) * floats[e + 8]
            )
            if outer >= 0.0:
                return position, distance, plane, q0, q1, q2, True, edge, where
            position = ints[edge_ints + EDGE_INT_WIDTH * twin + 3]
            continue
        vertex = ints[edge_ints + EDGE_INT_WIDTH * edge + where - 1]
        w0 = y0 - q0
        w1 = y1 - q1
        w2 = y2 - q2
        star = ints[H_STAR_INDPTR] + vertex
        star_facets = ints[H_STAR_INDICES]
        # Tangent cone at the vertex: generated by u - q over the vertices u of its facets.
        steepest = 0.0
        step = -1
        for s in range(ints[star], ints[star + 1]):
            facet = ints[star_facets + s]
            first = ints[facet_ints + FACET_INT_WIDTH * facet]
            for k in range(first, first + ints[facet_ints + FACET_INT_WIDTH * facet + 1]):
                e = edge_floats + EDGE_WIDTH * k
                u0 = floats[e] - q0
                u1 = floats[e + 1] - q1
                u2 = floats[e + 2] - q2
                slope = w0 * u0 + w1 * u1 + w2 * u2
                if slope > 0.0:
                    slope = slope * slope / (u0 * u0 + u1 * u1 + u2 * u2)
                    if slope > steepest:
                        steepest = slope
                        step = facet
        if step < 0:
            return position, distance, plane, q0, q1, q2, True, edge, where
        # Moving from q toward u brings the surface nearer: u's facet is strictly nearer.
        position = step
    distance, plane, q0, q1, q2, edge, where = _closest_feature(floats, ints, position, y0, y1, y2)
    return position, distance, plane, q0, q1, q2, False, edge, where


@njit(cache=True)
def _alone_near(floats, ints, position, q0, q1, q2, radius, slack):
    """Whether no other facet can hold a point x of P with |x - y| <= d + slack, when q (in
    the facet at a tree position) is the certified closest point of P to y, at distance d.

    Such an x lies within `radius` of q and, with t its depth below the facet's plane,
    |x - y|^2 = |x' - q|^2 + (d + t)^2 (x' its projection on the plane) gives t <= slack.
    P contains the cone C over the facet polygon F from the interior point o (depth h below
    the plane). If x' is in F at in-plane distance rho' from F's boundary, the segment from x'
    down to depth h rho' / (rho' + |x' - o|) lies in C's interior, so in P's interior, and a
    point of another facet (on P's boundary) cannot be on it. With rho the in-plane distance
    from q to F's boundary (so rho' >= rho - radius), the test below is therefore a
    certificate: a local one, three edges, instead of a ball query in the tree.
    """
    height = _depth_of_reference(floats, ints[H_FACET_FLOATS] + FACET_WIDTH * position)
    if not height > 0.0:
        return False
    first_edge = ints[ints[H_FACET_INTS] + FACET_INT_WIDTH * position]
    edge_count = ints[ints[H_FACET_INTS] + FACET_INT_WIDTH * position + 1]
    # Distance to the edge lines in the plane: -(q - v).m / |m| with |m| <= |edge| (the
    # outward normal m is edge x a), so dividing by |edge| can only under-estimate it.
    nearest_squared = np.inf
    for edge in range(first_edge, first_edge + edge_count):
        e = ints[H_EDGE_FLOATS] + EDGE_WIDTH * edge
        inward = (
            (floats[e] - q0) * floats[e + 6]
            + (floats[e + 1] - q1) * floats[e + 7]
            + (floats[e + 2] - q2) * floats[e + 8]
        )
        if not inward > 0.0:
            return False
        nearest_squared = min(nearest_squared, inward * inward * floats[e + 9])
    rho = math.sqrt(nearest_squared)
    o0 = q0 - floats[0]
    o1 = q1 - floats[1]
    o2 = q2 - floats[2]
    reach = math.sqrt(o0 * o0 + o1 * o1 + o2 * o2)  # >= |x' - o| - radius
    margin = rho - 2.0 * radius - slack
    return margin > 0.0 and slack * (rho + reach + radius) < height * margin


@njit(cache=True)
def _side_clearance(floats, e, q0, q1, q2):
    """Distance from q to the plane through an edge (`EDGE_WIDTH` record at e) and o."""
    d0 = floats[e + 3]
    d1 = floats[e + 4]
    d2 = floats[e + 5]
    o0 = floats[0] - floats[e]
    o1 = floats[1] - floats[e + 1]
    o2 = floats[2] - floats[e + 2]
    n0 = d1 * o2 - d2 * o1
    n1 = d2 * o0 - d0 * o2
    n2 = d0 * o1 - d1 * o0
    length = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
    if not length > 0.0:
        return 0.0
    return (
        abs((q0 - floats[e]) * n0 + (q1 - floats[e + 1]) * n1 + (q2 - floats[e + 2]) * n2) / length
    )


@njit(cache=True, inline="always")
def _holding(ints, edge, where):
    """The facets holding q, the closest point of a facet polygon inside its edge `edge`
    (where 1) or at one of its ends (2, 3), as (twin edge or -1, vertex or -1, first, last):
    facet s of them, for s in range(first, last), is `_holder` (s 0 of an edge: its own)."""
    edge_ints = ints[H_EDGE_INTS]
    if where == 1:
        return ints[edge_ints + EDGE_INT_WIDTH * edge], -1, 0, 2
    vertex = ints[edge_ints + EDGE_INT_WIDTH * edge + where - 1]
    star = ints[H_STAR_INDPTR] + vertex
    return -1, vertex, ints[star], ints[star + 1]


@njit(cache=True, inline="always")
def _holder(ints, position, twin, where, s):
    """Facet s (tree position) of `_holding`; `position` is the facet of the edge."""
    if where == 1:
        return position if s == 0 else ints[ints[H_EDGE_INTS] + EDGE_INT_WIDTH * twin + 3]
    return ints[ints[H_STAR_INDICES] + s]


@njit(cache=True)
def _star_alone(floats, ints, position, edge, where, q0, q1, q2, radius):
    """Whether only the facets holding q can hold a point of P within `radius` of q, where q,
    the certified closest point of P, is inside an edge (where 1) or is a vertex (2, 3).

    Let S be the facets holding q and C_j the pyramid over facet j from the interior point
    o (o below every plane of S). The planes through o and the edges at q cut the space
    around the line o-q into wedges, one per facet of S (its corner at q, seen along the
    line, spans less than a half turn); near q, P lies in the tangent cone, so a point of P
    in facet j's wedge is in C_j unless it is beyond one of C_j's other side planes (through
    o and an edge of facet j away from q). When `radius` is below q's distance to all those
    side planes, P's points within `radius` of q are in the union of the C_j, whose interior
    is P's interior, or on the facets of S near q: no other facet comes that close.
    """
    edge_ints = ints[H_EDGE_INTS]
    facet_ints = ints[H_FACET_INTS]
    twin, vertex, first_star, last_star = _holding(ints, edge, where)
    for s in range(first_star, last_star):
        facet = _holder(ints, position, twin, where, s)
        height = _depth_of_reference(floats, ints[H_FACET_FLOATS] + FACET_WIDTH * facet)
        if not height > 0.0:
            return False
        first = ints[facet_ints + FACET_INT_WIDTH * facet]
        for k in range(first, first + ints[facet_ints + FACET_INT_WIDTH * facet + 1]):
            if where == 1:
                if k == edge or k == twin:
                    continue
            elif (
                ints[edge_ints + EDGE_INT_WIDTH * k + 1] == vertex
                or ints[edge_ints + EDGE_INT_WIDTH * k + 2] == vertex
            ):
                continue
            clearance = _side_clearance(floats, ints[H_EDGE_FLOATS] + EDGE_WIDTH * k, q0, q1, q2)
            if not clearance > radius:
                return False
    return True


@njit(cache=True)
def _record_star(floats, ints, position, edge, where, y0, y1, y2, slack, found, count, best):
    """Evaluate and `_record` the facets holding q (see `_star_alone`) other than the one at
    `position`, which is recorded already."""
    tolerance = floats[3]
    twin, _, first_star, last_star = _holding(ints, edge, where)
    for s in range(first_star, last_star):
        facet = _holder(ints, position, twin, where, s)
        if facet != position:
            count, best = _consider(
                floats, ints, facet, y0, y1, y2, slack, tolerance, found, count, best
            )
    return count, best


@njit(cache=True)
def _ball_query(
    floats, ints, position, q0, q1, q2, radius, y0, y1, y2, slack, stack, found, count, best
):
    """Evaluate every facet in a tree node whose box meets the ball (q, radius).

    Bottom-up from the leaf of the facet at `position` (which holds q, so its ancestors'
    boxes do): each ancestor's other child is opened only if its box meets the ball.
    Returns (count, best) as `_record` does.
    """
    node_floats = ints[H_NODE_FLOATS]
    first_leaf = ints[H_FIRST_LEAF]
    node = ints[ints[H_FACET_INTS] + FACET_INT_WIDTH * position + 3]
    stack[0] = node
    top = 1
    while True:
        while top > 0:
            top -= 1
            opened = stack[top]
            if opened >= first_leaf:
                count, best = _consider_leaf(
                    floats, ints, opened, y0, y1, y2, slack, found, count, best
                )
            else:
                for child in range(2 * opened + 1, 2 * opened + 3):
                    if (
                        _box_distance(floats, node_floats + NODE_WIDTH * child, q0, q1, q2)
                        <= radius
                    ):
                        stack[top] = child
                        top += 1
        if node == 0:
            return count, best
        sibling = node + 1 if node & 1 else node - 1
        if _box_distance(floats, node_floats + NODE_WIDTH * sibling, q0, q1, q2) <= radius:
            stack[0] = sibling
            top = 1
        node = (node - 1) >> 1  # the parent


@njit(cache=True)
def _map_cell(floats, ints, y0, y1, y2):
    """The direction map's cell of y: the cube-map cell of the scaled direction s * (y - o)."""
    size = ints[H_MAP_SIZE]
    w0 = (y0 - floats[0]) * floats[F_MAP_SCALE]
    w1 = (y1 - floats[1]) * floats[F_MAP_SCALE + 1]
    w2 = (y2 - floats[2]) * floats[F_MAP_SCALE + 2]
    m0 = abs(w0)
    m1 = abs(w1)
    m2 = abs(w2)
    if m0 >= m1 and m0 >= m2:
        face = 0 if w0 >= 0.0 else 1
        largest, s, t = m0, w1, w2
    elif m1 >= m2:
        face = 2 if w1 >= 0.0 else 3
        largest, s, t = m1, w2, w0
    else:
        face = 4 if w2 >= 0.0 else 5
        largest, s, t = m2, w0, w1
    if not largest > 0.0:
        return 0
    row = int((s / largest + 1.0) * 0.5 * size)
    column = int((t / largest + 1.0) * 0.5 * size)
    row = min(max(row, 0), size - 1)
    column = min(max(column, 0), size - 1)
    return (face * size + row) * size + column


@njit(cache=True)
def _exit_rate(floats, f, u0, u1, u2):
    """(a.u) / h, h = -(a.o + b), for the facet at f: the largest over the facets is the one
    through which the ray o + t u leaves P."""
    return (floats[f] * u0 + floats[f + 1] * u1 + floats[f + 2] * u2) / max(
        _depth_of_reference(floats, f), 1e-300
    )


@njit(cache=True)
def direction_map(floats, ints, size, cells):
    """Fill the direction map: per cube-map cell, the facet (tree position) hit by the ray from
    o through the cell's centre direction (build; see `_map_cell` for the cells).

    The ray o + t u leaves P through the facet maximizing (a.u) / h, h = -(a.o + b) > 0: a
    linear function of the polar polytope's vertices a / h, whose edges are P's ridges, so a
    greedy walk over the ridges from the previous cell's answer finds it. The map only seeds
    the search: exactness never depends on it.
    """
    facet_floats = ints[H_FACET_FLOATS]
    facet_ints = ints[H_FACET_INTS]
    edge_ints = ints[H_EDGE_INTS]
    facet_count = ints[H_FACETS]
    position = 0
    for face in range(6):
        axis = face // 2
        sign = 1.0 if face % 2 == 0 else -1.0
        for row in range(size):
            if row > 0:
                position = cells[(face * size + row - 1) * size]
            for column in range(size):
                w = np.zeros(3)
                w[axis] = sign
                w[(axis + 1) % 3] = -1.0 + (2.0 * row + 1.0) / size
                w[(axis + 2) % 3] = -1.0 + (2.0 * column + 1.0) / size
                u0 = w[0] / floats[F_MAP_SCALE]
                u1 = w[1] / floats[F_MAP_SCALE + 1]
                u2 = w[2] / floats[F_MAP_SCALE + 2]
                for _ in range(facet_count):
                    value = _exit_rate(floats, facet_floats + FACET_WIDTH * position, u0, u1, u2)
                    better = -1
                    first = ints[facet_ints + FACET_INT_WIDTH * position]
                    for edge in range(
                        first, first + ints[facet_ints + FACET_INT_WIDTH * position + 1]
                    ):
                        twin = ints[edge_ints + EDGE_INT_WIDTH * edge]
                        if twin < 0:
                            continue
                        other = ints[edge_ints + EDGE_INT_WIDTH * twin + 3]
                        other_value = _exit_rate(
                            floats, facet_floats + FACET_WIDTH * other, u0, u1, u2
                        )
                        if other_value > value:
                            value = other_value
                            better = other
                    if better < 0:
                        break
                    position = better
                cells[(face * size + row) * size + column] = position


@njit(cache=True)
def _branch_and_bound(
    floats, ints, position, y0, y1, y2, z_norm, slack, stack, stack_bounds, found, count, best
):
    """Evaluate every facet whose node bound does not exclude it, bottom-up from the leaf of
    the facet at a tree position: the leaf, then each ancestor's other child, each searched
    depth first, nearer child first. Returns (count, best) as `_record` does.

    Every facet is in the leaf or under one of those children, so none is missed; starting
    at the walk's facet, whose distance is already near the best, most children are pruned
    by one bound each.
    """
    node_floats = ints[H_NODE_FLOATS]
    first_leaf = ints[H_FIRST_LEAF]
    node = ints[ints[H_FACET_INTS] + FACET_INT_WIDTH * position + 3]
    stack[0] = node
    stack_bounds[0] = 0.0
    top = 1
    while True:
        while top > 0:
            top -= 1
            if stack_bounds[top] > best + slack:
                continue
            opened = stack[top]
            if opened >= first_leaf:
                count, best = _consider_leaf(
                    floats, ints, opened, y0, y1, y2, slack, found, count, best
                )
            else:
                first = 2 * opened + 1
                near = _node_bound(floats, node_floats + NODE_WIDTH * first, y0, y1, y2, z_norm)
                far = _node_bound(
                    floats, node_floats + NODE_WIDTH * (first + 1), y0, y1, y2, z_norm
                )
                near_child = first
                far_child = first + 1
                if far < near:
                    near, far = far, near
                    near_child, far_child = far_child, near_child
                if far <= best + slack:
                    stack[top] = far_child
                    stack_bounds[top] = far
                    top += 1
                if near <= best + slack:
                    stack[top] = near_child
                    stack_bounds[top] = near
                    top += 1
        if node == 0:
            return count, best
        sibling = node + 1 if node & 1 else node - 1
        bound = _node_bound(floats, node_floats + NODE_WIDTH * sibling, y0, y1, y2, z_norm)
        if bound <= best + slack:
            stack[0] = sibling
            stack_bounds[0] = bound
            top = 1
        node = (node - 1) >> 1  # the parent


@njit(cache=True, inline="always")
def _rounding(floats, y0, y1, y2):
    """(|y - o|, the rounding margin of the bounds at y: absolute plus relative to |y - o|)."""
    z0 = y0 - floats[0]
    z1 = y1 - floats[1]
    z2 = y2 - floats[2]
    z_norm = math.sqrt(z0 * z0 + z1 * z1 + z2 * z2)
    return z_norm, floats[4] + floats[5] * z_norm


@njit(cache=True, inline="always")
def _push_children(stack, top, node):
    """Push an inner node's two children on a depth-first stack; returns the new top."""
    stack[top] = 2 * node + 1
    stack[top + 1] = 2 * node + 2
    return top + 2


@njit(cache=True)
def _search(floats, ints, y0, y1, y2, hint, work):
    """(tree position, signed distance, candidate count) of the answer for y; `work` is a
    work space (`_work_space`), whose candidate buffers hold the candidates afterwards.

    1. `_walk` from the hint, or (no hint) from the direction map's facet for y.
    2. If the walk certifies the closest point q of P (y outside P, distance d), every facet
    within d + tol of y has a point within sqrt(2 d tol + tol^2) of q (|y - x|^2 >= d^2 +
    |x - q|^2 for x in P). Usually a local certificate (`_alone_near`, `_star_alone`) shows
    that only the facets holding q come that close; otherwise the tree nodes whose box meets
    that small ball around q are opened (`_ball_query`).
    3. Otherwise (y inside P, or no certificate), branch and bound over the whole tree with
    `_node_bound`, depth first, nearer child first, from the walk's bound. Nodes are skipped
    only when their bound exceeds the best distance by more than the tie tolerance plus a
    rounding margin, so every facet that could tie is evaluated.
    """
    stack, stack_bounds, candidates, distances, planes = work
    found = (candidates, distances, planes)
    tolerance = floats[3]
    z_norm, _ = _rounding(floats, y0, y1, y2)
    slack = tolerance + floats[4] + floats[5] * z_norm
    facet_count = ints[H_FACETS]
    if 0 <= hint < facet_count:
        start = ints[ints[H_TREE_POSITION] + hint]
    else:
        start = ints[ints[H_MAP] + _map_cell(floats, ints, y0, y1, y2)]
    position, best, plane, q0, q1, q2, certified, edge, where = _walk(
        floats, ints, start, y0, y1, y2
    )
    count, best = _record(found, 0, np.inf, tolerance, position, best, plane)
    radius = math.sqrt(2.0 * best * slack + slack * slack) + slack
    if not certified:
        count, best = _branch_and_bound(
            floats, ints, position, y0, y1, y2, z_norm, slack, stack, stack_bounds, found,
            count, best,
        )  # fmt: skip
    elif where == 0 and _alone_near(floats, ints, position, q0, q1, q2, radius, slack):
        pass  # the only facet within reach
    elif where > 0 and _star_alone(
        floats, ints, position, edge, where, q0, q1, q2, 2.0 * radius + slack
    ):
        count, best = _record_star(
            floats, ints, position, edge, where, y0, y1, y2, slack, found, count, best
        )
    else:
        count, best = _ball_query(
            floats, ints, position, q0, q1, q2, radius, y0, y1, y2, slack, stack, found,
            count, best,
        )  # fmt: skip
    # Tie rule: the lowest facet index among the facets within the tolerance of the minimum;
    # outside P iff one of them has a.y + b > 0 (some facet holding the closest point of P
    # does, since y - q is a nonnegative combination of their normals).
    facet_ints = ints[H_FACET_INTS]
    answer = -1
    answer_index = facet_count
    outside = False
    if count >= 0:
        for j in range(count):
            if distances[j] <= best + tolerance:
                index = ints[facet_ints + FACET_INT_WIDTH * candidates[j] + 2]
                if index < answer_index:
                    answer_index = index
                    answer = candidates[j]
                if planes[j] > 0.0:
                    outside = True
    else:  # more near-ties than the buffer holds (a point equidistant from many facets)
        for position in range(facet_count):
            distance, plane = _facet_distance(floats, ints, position, y0, y1, y2, best + slack)
            if distance <= best + tolerance:
                index = ints[facet_ints + FACET_INT_WIDTH * position + 2]
                if index < answer_index:
                    answer_index = index
                    answer = position
                if plane > 0.0:
                    outside = True
    # count (-1 after an overflow) says how many of the candidates hold the facets evaluated
    # within the tie tolerance of the best: every facet of the answer's tie set is among them.
    if outside:
        return answer, best, count
    return answer, -best, count


@njit(cache=True)
def split(data):
    """(floats, ints) of the combined array: the floats, then the ints' bytes as float64.

    One array instead of two saves the unboxing of an argument on every call from Python.
    """
    start = int(data[F_INT_START])
    return data[:start], data[start:].view(np.int64)


@njit(cache=True)
def _work_space(data):
    """The query work space kept at the end of the combined array (one query at a time)."""
    floats, ints = split(data)
    integers = ints[ints[H_INT_SCRATCH] : ints[H_INT_SCRATCH] + INT_SCRATCH]
    reals = floats[ints[H_FLOAT_SCRATCH] : ints[H_FLOAT_SCRATCH] + FLOAT_SCRATCH]
    return (
        integers[:STACK_SIZE],
        reals[:STACK_SIZE],
        integers[STACK_SIZE:],
        reals[STACK_SIZE : STACK_SIZE + CANDIDATE_CAPACITY],
        reals[STACK_SIZE + CANDIDATE_CAPACITY :],
    )


@njit(cache=True)
def _fresh_work_space():
    """A work space of one's own (a task of a parallel array query)."""
    return (
        np.empty(STACK_SIZE, dtype=np.int64),
        np.empty(STACK_SIZE),
        np.empty(CANDIDATE_CAPACITY, dtype=np.int64),
        np.empty(CANDIDATE_CAPACITY),
        np.empty(CANDIDATE_CAPACITY),
    )


@njit(cache=True)
def _point_error(point, hint, facet_count):
    """0 when `point` holds 3 finite numbers and `hint` is -1 or a facet index, else the
    failure code (`BAD_SHAPE`, `NOT_FINITE`, `BAD_HINT`)."""
    if point.shape[0] != 3:
        return BAD_SHAPE
    if not (math.isfinite(point[0]) and math.isfinite(point[1]) and math.isfinite(point[2])):
        return NOT_FINITE
    if hint < -1 or hint >= facet_count:
        return BAD_HINT
    return 0


@njit(cache=True)
def _nearest(floats, ints, y0, y1, y2, hint, work):
    """(facet index, signed distance, closest point q) of one point (see `_search`)."""
    index, signed, q0, q1, q2, _ = _nearest_and_ties(floats, ints, y0, y1, y2, hint, work)
    return index, signed, q0, q1, q2


@njit(cache=True)
def _nearest_and_ties(floats, ints, y0, y1, y2, hint, work):
    """`_nearest` and the number of candidates left in the work space (-1: overflowed)."""
    position, signed, count = _search(floats, ints, y0, y1, y2, hint, work)
    _, _, q0, q1, q2, _, _ = _closest_feature(floats, ints, position, y0, y1, y2)
    index = ints[ints[H_FACET_INTS] + FACET_INT_WIDTH * position + 2]
    return index, signed, q0, q1, q2, count


@njit(cache=True)
def _ties(floats, ints, work, count, best, out):
    """The facets of `_search`'s `count` candidates within the tie tolerance of the best
    distance (the nearest facets at tolerance 0), into out (room for `count`) ascending and
    once each (the search may evaluate a facet twice); returns how many."""
    candidates = work[2]
    distances = work[3]
    facet_ints = ints[H_FACET_INTS]
    tied = 0
    for j in range(count):
        if distances[j] <= best + floats[3]:
            out[tied] = ints[facet_ints + FACET_INT_WIDTH * candidates[j] + 2]
            tied += 1
    _ascending(out[:tied])
    unique = min(tied, 1)
    for j in range(1, tied):
        if out[j] != out[unique - 1]:
            out[unique] = out[j]
            unique += 1
    return unique


@njit(cache=True)
def query_point(point, hint, data, closest):
    """Answer one query: y is read from `point`, `closest` receives the closest point.

    Returns (facet index, signed distance), or (a failure code, nan) for a point that is not 3
    finite numbers or a hint that is neither -1 nor a facet index (see `_point_error`).
    """
    floats, ints = split(data)
    error = _point_error(point, hint, ints[H_FACETS])
    if error < 0:
        return error, np.nan
    index, signed, closest[0], closest[1], closest[2] = _nearest(
        floats, ints, float(point[0]), float(point[1]), float(point[2]), hint, _work_space(data)
    )
    return index, signed


@njit(cache=True, parallel=True)
def query_points(points, hint, seed_step, data, indices, signed, closest):
    """`query_point` for each row of points (finite, checked by the caller), in parallel
    tasks of `CHUNK_POINTS` rows. A row within `seed_step` of the previous one is seeded with
    its answer (rows along a trajectory), any other with none (the direction map)."""
    floats, ints = split(data)
    count = points.shape[0]
    for task in prange((count + CHUNK_POINTS - 1) // CHUNK_POINTS):
        work = _fresh_work_space()
        seed = hint
        for k in range(task * CHUNK_POINTS, min(count, (task + 1) * CHUNK_POINTS)):
            if k > task * CHUNK_POINTS:
                d0 = points[k, 0] - points[k - 1, 0]
                d1 = points[k, 1] - points[k - 1, 1]
                d2 = points[k, 2] - points[k - 1, 2]
                if not d0 * d0 + d1 * d1 + d2 * d2 <= seed_step * seed_step:
                    seed = -1
            seed, signed[k], closest[k, 0], closest[k, 1], closest[k, 2] = _nearest(
                floats, ints, points[k, 0], points[k, 1], points[k, 2], seed, work
            )
            indices[k] = seed


@njit(cache=True)
def _collect(floats, ints, y0, y1, y2, reach, q0, q1, q2, ball, stack, out, start, fill):
    """The facets whose polygon is within `reach` of y: their indices go to out[start:] when
    `fill` is 1 (ascending) or 2 (in tree order; out grows when it must); returns (out,
    count).

    Top-down over the facet tree. A node is opened unless its lower bound (`_node_bound`)
    exceeds `reach`, or, with `ball` >= 0, its box is farther than `ball` from q (outside P
    the facets within reach lie near the closest point q, see `_near_reach`); both tests
    keep a rounding margin, so no facet within reach is missed. A node whose box lies within
    `reach` of y (minus the margin) is taken whole, its facets without a distance each.
    """
    z_norm, margin = _rounding(floats, y0, y1, y2)
    node_floats = ints[H_NODE_FLOATS]
    facet_ints = ints[H_FACET_INTS]
    first_leaf = ints[H_FIRST_LEAF]
    node_ranges = ints[H_NODE_RANGES]
    count = 0
    stack[0] = 0
    top = 1
    while top > 0:
        top -= 1
        node = stack[top]
        base = node_floats + NODE_WIDTH * node
        # Cheapest tests first: the box from y, the ball around q, the box within reach; the
        # full bound (its plane part prunes deep inside P) only for what is left.
        if _box_distance(floats, base, y0, y1, y2) > reach + margin:
            continue
        if ball >= 0.0 and _box_distance(floats, base, q0, q1, q2) > ball + margin:
            continue
        whole = _far_corner(floats, base, y0, y1, y2) < reach - margin
        if not whole and _node_bound(floats, base, y0, y1, y2, z_norm) > reach + margin:
            continue
        if whole:  # every facet under the node, by its range of tree positions
            first = ints[node_ranges + 2 * node]
            size = ints[node_ranges + 2 * node + 1]
            if fill:
                if start + count + size > out.shape[0]:
                    out = _grown(out, start + count + size)
                for k in range(size):
                    out[start + count + k] = ints[facet_ints + FACET_INT_WIDTH * (first + k) + 2]
            count += size
            continue
        if node < first_leaf:
            top = _push_children(stack, top, node)
            continue
        first, end = _leaf_positions(ints, node)
        for position in range(first, end):
            distance, _ = _facet_distance(floats, ints, position, y0, y1, y2, reach)
            if not distance <= reach:
                continue
            if fill:
                if start + count == out.shape[0]:
                    out = _grown(out, start + count + 1)
                out[start + count] = ints[facet_ints + FACET_INT_WIDTH * position + 2]
            count += 1
    if fill == 1:
        _ascending(out[start : start + count])
    return out, count


@njit(cache=True)
def _grown(out, needed):
    """out copied into a larger array holding at least `needed` entries."""
    grown = np.empty(max(needed, 2 * out.shape[0] + 16), dtype=np.int64)
    grown[: out.shape[0]] = out
    return grown


@njit(cache=True)
def _ascending(values):
    """Sort nonnegative integers in place: insertion sort when few, else an LSD radix sort
    with 11-bit digits (linear: a set J of thousands of facets is sorted in microseconds)."""
    count = values.shape[0]
    if count <= 32:
        for i in range(1, count):
            value = values[i]
            j = i - 1
            while j >= 0 and values[j] > value:
                values[j + 1] = values[j]
                j -= 1
            values[j + 1] = value
        return
    largest = 0
    for i in range(count):
        largest = max(largest, values[i])
    source = values
    target = np.empty(count, dtype=np.int64)
    buckets = np.empty(2048, dtype=np.int64)
    shift = 0
    swapped = False
    while (largest >> shift) > 0:
        buckets[:] = 0
        for i in range(count):
            buckets[(source[i] >> shift) & 2047] += 1
        total = 0
        for b in range(2048):
            total, buckets[b] = total + buckets[b], total
        for i in range(count):
            digit = (source[i] >> shift) & 2047
            target[buckets[digit]] = source[i]
            buckets[digit] += 1
        source, target = target, source
        swapped = not swapped
        shift += 11
    if swapped:
        values[:] = source


@njit(cache=True)
def _near_reach(floats, ints, y0, y1, y2, hint, tolerance, radius, work):
    """(reach, q0, q1, q2, ball) of `_collect` for one point: with radius >= 0 the facets
    within radius; otherwise the facets within tolerance (plus the tie tolerance) of the
    nearest one's distance d, which outside P, with q the closest point of P, lie within
    sqrt(2 d s + s^2) of q (s the extra distance: |y - x|^2 >= d^2 + |x - q|^2 on P)."""
    if radius >= 0.0:
        return radius, y0, y1, y2, -1.0
    _, signed, q0, q1, q2 = _nearest(floats, ints, y0, y1, y2, hint, work)
    extra = tolerance + floats[3]
    best = abs(signed)
    ball = math.sqrt(2.0 * best * extra + extra * extra) if signed > 0.0 else -1.0
    return best + extra, q0, q1, q2, ball


@njit(cache=True)
def near_facets(point, hint, tolerance, radius, ascending, data):
    """The facets within `radius` of y (radius >= 0), or within `tolerance` of the nearest
    facet's distance (radius < 0; ties: the tie tolerance), ascending (or, if not
    `ascending`, in no particular order); (failure code, empty) as `query_point` for bad
    input, else (count, the indices)."""
    floats, ints = split(data)
    error = _point_error(point, hint, ints[H_FACETS])
    if error < 0:
        return error, np.empty(0, dtype=np.int64)
    y0 = float(point[0])
    y1 = float(point[1])
    y2 = float(point[2])
    work = _work_space(data)
    if radius < 0.0 and tolerance == 0.0:  # the nearest facets: the search's tie set
        _, signed, _, _, _, candidates = _nearest_and_ties(floats, ints, y0, y1, y2, hint, work)
        if candidates >= 0:
            out = np.empty(candidates, dtype=np.int64)
            count = _ties(floats, ints, work, candidates, abs(signed), out)
            return count, out[:count]
    reach, q0, q1, q2, ball = _near_reach(floats, ints, y0, y1, y2, hint, tolerance, radius, work)
    out, count = _collect(
        floats, ints, y0, y1, y2, reach, q0, q1, q2, ball, work[0],
        np.empty(16, dtype=np.int64), 0, 1 if ascending else 2,
    )  # fmt: skip
    return count, out[:count]


TIES_KEPT = 8  # nearest facets per row kept between the passes of `near_facets_many`


@njit(cache=True, parallel=True)
def near_facets_many(points, tolerance, radius, data, indptr):
    """`near_facets` for each row of points (finite): returns the indices of all rows one
    after the other, row k's at indptr[k]:indptr[k + 1] (indptr, of length K + 1, is filled).
    Two parallel passes: reaches and counts, then the indices. At tolerance 0 the first pass
    keeps the search's tie sets (up to `TIES_KEPT` a row; larger ones are collected again)."""
    floats, ints = split(data)
    count = points.shape[0]
    tasks = (count + CHUNK_POINTS - 1) // CHUNK_POINTS
    reaches = np.empty((count, 5))
    ties_only = radius < 0.0 and tolerance == 0.0
    ties = np.empty((count if ties_only else 0, TIES_KEPT), dtype=np.int64)
    tie_count = np.full(count, -1, dtype=np.int64)
    empty = np.empty(0, dtype=np.int64)
    for task in prange(tasks):
        work = _fresh_work_space()
        row = np.empty(CANDIDATE_CAPACITY, dtype=np.int64)
        for k in range(task * CHUNK_POINTS, min(count, (task + 1) * CHUNK_POINTS)):
            y0 = points[k, 0]
            y1 = points[k, 1]
            y2 = points[k, 2]
            if ties_only:
                _, signed, _, _, _, candidates = _nearest_and_ties(
                    floats, ints, y0, y1, y2, -1, work
                )
                if candidates >= 0:
                    tied = _ties(floats, ints, work, candidates, abs(signed), row)
                    if tied <= TIES_KEPT:
                        ties[k, :tied] = row[:tied]
                        tie_count[k] = tied
                        indptr[k + 1] = tied
                        continue
            reach, q0, q1, q2, ball = _near_reach(
                floats, ints, y0, y1, y2, -1, tolerance, radius, work
            )
            reaches[k, 0] = reach
            reaches[k, 1] = q0
            reaches[k, 2] = q1
            reaches[k, 3] = q2
            reaches[k, 4] = ball
            _, indptr[k + 1] = _collect(
                floats, ints, y0, y1, y2, reach, q0, q1, q2, ball, work[0], empty, 0, 0
            )
    indptr[0] = 0
    for k in range(count):
        indptr[k + 1] += indptr[k]
    out = np.empty(indptr[count], dtype=np.int64)
    for task in prange(tasks):
        stack = np.empty(STACK_SIZE, dtype=np.int64)
        for k in range(task * CHUNK_POINTS, min(count, (task + 1) * CHUNK_POINTS)):
            if tie_count[k] >= 0:
                out[indptr[k] : indptr[k] + tie_count[k]] = ties[k, : tie_count[k]]
                continue
            _collect(
                floats, ints, points[k, 0], points[k, 1], points[k, 2], reaches[k, 0],
                reaches[k, 1], reaches[k, 2], reaches[k, 3], reaches[k, 4], stack, out,
                indptr[k], 1,
            )  # fmt: skip
    return out


@njit(cache=True)
def _exceeds(floats, ints, y0, y1, y2, tolerance, stack):
    """Whether a.y + b > tolerance for some facet: depth first over the facet tree, a node
    skipped when its upper bound (`_plane_high`, plus a rounding margin) is <= tolerance."""
    z_norm, margin = _rounding(floats, y0, y1, y2)
    node_floats = ints[H_NODE_FLOATS]
    facet_floats = ints[H_FACET_FLOATS]
    first_leaf = ints[H_FIRST_LEAF]
    stack[0] = 0
    top = 1
    while top > 0:
        top -= 1
        node = stack[top]
        if _plane_high(floats, node_floats + NODE_WIDTH * node, y0, y1, y2, z_norm) + margin <= (
            tolerance
        ):
            continue
        if node < first_leaf:
            top = _push_children(stack, top, node)
            continue
        first, end = _leaf_positions(ints, node)
        for position in range(first, end):
            plane = _plane_value(floats, facet_floats + FACET_WIDTH * position, y0, y1, y2)
            if plane > tolerance:
                return True
    return False


@njit(cache=True)
def contains_point(point, tolerance, data):
    """1 if a.y + b <= tolerance for every facet, 0 if not, or a failure code (bad point)."""
    floats, ints = split(data)
    error = _point_error(point, -1, ints[H_FACETS])
    if error < 0:
        return error
    stack = _work_space(data)[0]
    return 0 if _exceeds(floats, ints, point[0], point[1], point[2], tolerance, stack) else 1


@njit(cache=True, parallel=True)
def contains_points(points, tolerance, data, inside):
    """`contains_point` for each row of points (finite), in parallel."""
    floats, ints = split(data)
    count = points.shape[0]
    for task in prange((count + CHUNK_POINTS - 1) // CHUNK_POINTS):
        stack = np.empty(STACK_SIZE, dtype=np.int64)
        for k in range(task * CHUNK_POINTS, min(count, (task + 1) * CHUNK_POINTS)):
            inside[k] = not _exceeds(
                floats, ints, points[k, 0], points[k, 1], points[k, 2], tolerance, stack
            )


@njit(cache=True)
def facet_distances(point, facets, data, distances, planes, closest):
    """For each facet index of `facets`: the distance from y to its polygon, a.y + b and the
    polygon's closest point (the one point-to-polygon kernel, `_closest_feature`)."""
    floats, ints = split(data)
    tree_position = ints[H_TREE_POSITION]
    y0 = point[0]
    y1 = point[1]
    y2 = point[2]
    for s in range(facets.shape[0]):
        position = ints[tree_position + facets[s]]
        distances[s], planes[s], closest[s, 0], closest[s, 1], closest[s, 2], _, _ = (
            _closest_feature(floats, ints, position, y0, y1, y2)
        )


@njit(cache=True)
def node_records(node_start, node_count, normals, offsets, points, corner_starts, records):
    """Fill one `NODE_WIDTH` record per node (build).

    normals and offsets (a.o + b) are in tree order; points are the polygon corners in tree
    order, facet t owning points[corner_starts[t]:corner_starts[t + 1]].
    """
    for node in range(node_start.shape[0]):
        first = node_start[node]
        last = first + node_count[node]
        n0 = 0.0
        n1 = 0.0
        n2 = 0.0
        offset_low = np.inf
        offset_high = -np.inf
        for t in range(first, last):
            n0 += normals[t, 0]
            n1 += normals[t, 1]
            n2 += normals[t, 2]
            offset_low = min(offset_low, offsets[t])
            offset_high = max(offset_high, offsets[t])
        length = math.sqrt(n0 * n0 + n1 * n1 + n2 * n2)
        if length <= 1e-9 * (last - first):
            n0, n1, n2 = 0.0, 0.0, 1.0
        else:
            n0, n1, n2 = n0 / length, n1 / length, n2 / length
        # u = n x helper, helper = e_x unless n is close to it, then e_y; v = n x u.
        if abs(n0) < 0.9:
            u0, u1, u2 = 0.0, n2, -n1
        else:
            u0, u1, u2 = -n2, 0.0, n0
        length = math.sqrt(u0 * u0 + u1 * u1 + u2 * u2)
        u0, u1, u2 = u0 / length, u1 / length, u2 / length
        v0 = n1 * u2 - n2 * u1
        v1 = n2 * u0 - n0 * u2
        v2 = n0 * u1 - n1 * u0
        frame = records[node, 3:12]
        frame[0], frame[1], frame[2] = n0, n1, n2
        frame[3], frame[4], frame[5] = u0, u1, u2
        frame[6], frame[7], frame[8] = v0, v1, v2
        cosine = 1.0
        for t in range(first, last):
            cosine = min(cosine, normals[t, 0] * n0 + normals[t, 1] * n1 + normals[t, 2] * n2)
        # Widen the cone a little so that rounding cannot make the bound exceed the truth.
        cosine = min(max(cosine - 1e-12, -1.0), 1.0)
        records[node, 15] = cosine
        records[node, 16] = math.sqrt(1.0 - cosine * cosine)
        records[node, 17] = offset_low
        records[node, 18] = offset_high
        for row in range(3):
            f0 = frame[3 * row]
            f1 = frame[3 * row + 1]
            f2 = frame[3 * row + 2]
            lowest = np.inf
            highest = -np.inf
            for c in range(corner_starts[first], corner_starts[last]):
                x = f0 * points[c, 0] + f1 * points[c, 1] + f2 * points[c, 2]
                lowest = min(lowest, x)
                highest = max(highest, x)
            records[node, 12 + row] = 0.5 * (highest - lowest)
            middle = 0.5 * (highest + lowest)
            records[node, 0] += middle * f0
            records[node, 1] += middle * f1
            records[node, 2] += middle * f2
