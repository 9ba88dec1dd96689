"""The facet index's data: the one flat array `FacetLocator`'s kernels read (build only).

From the polygons of a convex polytope: the facet tree (a complete binary tree in heap order
over median splits of the facet centroids), one record per node (oriented box, cone of
normals, offset range: `_locator_kernels.node_records`), the facets and their polygon edges
in tree order, the ridges (each edge's twin on the neighbour facet) and vertex stars of the
walk over the surface, and the direction map; laid out as `_locator_kernels` describes.
"""

from __future__ import annotations

import numpy as np

from polystab_drake.geometry import _locator_kernels as kernels


def _edge_twins(start: np.ndarray, end: np.ndarray) -> np.ndarray:
    """For each polygon edge, the other facet's edge on the same ridge (-1 if not exactly one)."""
    low = np.minimum(start, end)
    high = np.maximum(start, end)
    order = np.lexsort((high, low))
    same = (low[order][1:] == low[order][:-1]) & (high[order][1:] == high[order][:-1])
    alone_before = np.concatenate(([True], ~same[:-1]))
    alone_after = np.concatenate((~same[1:], [True]))
    pair = np.flatnonzero(same & alone_before & alone_after)
    twins = np.full(len(start), -1, dtype=np.int64)
    twins[order[pair]] = order[pair + 1]
    twins[order[pair + 1]] = order[pair]
    return twins


def _tree_depth(facet_count: int, leaf_size: int) -> int:
    """Levels below the root: the fewest with at most leaf_size facets per leaf, and no more
    leaves than facets."""
    depth = 0
    while facet_count > leaf_size << depth and 2 << depth <= facet_count:
        depth += 1
    return depth


def _tree_layout(centroids: np.ndarray, leaf_size: int):
    """Median splits along the longest centroid extent, all nodes of a level at once, every
    node down to the same depth: a complete binary tree in heap order (node k's children are
    2k + 1 and 2k + 2), so that the search finds parents and children without loading them.

    Returns (order, node_start, node_count, first_child): order[t] is the facet at tree
    position t; node k holds the tree positions node_start[k] .. + node_count[k] - 1; a leaf
    has first_child -1.
    """
    facet_count = len(centroids)
    order = np.arange(facet_count)
    starts = np.array([0])
    counts = np.array([facet_count])
    nodes = np.array([0])
    node_start, node_count, parents, children_of = [starts], [counts], [], []
    node_total = 1
    for _ in range(_tree_depth(facet_count, leaf_size)):  # split every node of the level
        points = centroids[order]
        low = np.minimum.reduceat(points, starts, axis=0)
        extent = np.maximum.reduceat(points, starts, axis=0) - low
        axis = np.argmax(extent, axis=1)
        segment = np.repeat(np.arange(len(starts)), counts)
        span = extent[np.arange(len(starts)), axis]
        coordinate = points[np.arange(facet_count), axis[segment]] - low[segment, axis[segment]]
        key = segment + 0.5 * coordinate / np.where(span > 0.0, span, 1.0)[segment]
        order = order[np.argsort(key, kind="stable")]
        children = node_total + 2 * np.arange(len(starts))
        node_total += 2 * len(starts)
        half = counts // 2
        parents.append(nodes)
        children_of.append(children)
        starts = np.ravel(np.column_stack((starts, starts + half)))
        counts = np.ravel(np.column_stack((half, counts - half)))
        nodes = np.ravel(np.column_stack((children, children + 1)))
        node_start.append(starts)
        node_count.append(counts)
    first_child = np.full(node_total, -1, dtype=np.int64)
    if parents:
        first_child[np.concatenate(parents)] = np.concatenate(children_of)
    return order, np.concatenate(node_start), np.concatenate(node_count), first_child


def index_data(
    vertices: np.ndarray,
    normals: np.ndarray,
    offsets: np.ndarray,
    degrees: np.ndarray,
    corners: np.ndarray,
    normal_error: float,
    leaf_size: int,
    map_density: float,
) -> tuple[np.ndarray, int, float]:
    """(the flat array, the number of tree nodes, the vertices' bounding-box diameter) of the
    polytope with facet planes (normals, offsets) and polygons `corners` (vertex indices,
    facet after facet, `degrees` each), checked by `FacetLocator`; `normal_error` is the
    largest |1 - |a_i|| (a rounding margin of the bounds).
    """
    facet_count = len(normals)
    corner_starts = np.concatenate(([0], np.cumsum(degrees)))
    centroids = np.add.reduceat(vertices[corners], corner_starts[:-1], axis=0) / degrees[:, None]
    reference = centroids.mean(axis=0)
    order, node_start, node_count, first_child = _tree_layout(centroids, leaf_size)
    first_leaf = len(node_start) // 2  # heap order: the leaves are the last half plus one
    inner_nodes = np.arange(first_leaf)
    if not (
        np.array_equal(first_child[inner_nodes], 2 * inner_nodes + 1)
        and np.all(first_child[first_leaf:] < 0)
    ):
        raise AssertionError("the facet tree is not a complete binary tree in heap order")
    tree_position = np.empty(facet_count, dtype=np.int64)
    tree_position[order] = np.arange(facet_count)

    # Facet polygons in tree order: corners, edges, outward in-plane edge normals.
    tree_degrees = degrees[order]
    tree_corner_starts = np.concatenate(([0], np.cumsum(tree_degrees)))
    source = np.repeat(corner_starts[order] - tree_corner_starts[:-1], tree_degrees)
    tree_corners = corners[source + np.arange(len(corners))]
    points = vertices[tree_corners]
    following = np.arange(1, len(points) + 1)
    following[tree_corner_starts[1:] - 1] = tree_corner_starts[:-1]
    edge_vectors = points[following] - points
    tree_normals = normals[order]
    corner_owner = np.repeat(np.arange(facet_count), tree_degrees)
    outward = np.cross(edge_vectors, tree_normals[corner_owner])
    flip = np.einsum("ij,ij->i", centroids[order][corner_owner] - points, outward) > 0.0
    outward[flip] *= -1.0
    length_squared = np.einsum("ij,ij->i", edge_vectors, edge_vectors)
    inverse_length_squared = np.divide(
        1.0, length_squared, out=np.zeros_like(length_squared), where=length_squared > 0.0
    )
    edges = np.column_stack((points, edge_vectors, outward, inverse_length_squared))
    del edge_vectors, outward, flip, length_squared, inverse_length_squared
    # Ridges and vertex stars for the walk over the surface (see kernels._walk).
    end_vertex = tree_corners[following]
    edge_ints = np.column_stack(
        (_edge_twins(tree_corners, end_vertex), tree_corners, end_vertex, corner_owner)
    )
    by_vertex = np.argsort(tree_corners, kind="stable")
    star_facets = corner_owner[by_vertex]
    star_indptr = np.concatenate(
        ([0], np.cumsum(np.bincount(tree_corners, minlength=len(vertices))))
    )
    del end_vertex, by_vertex, corner_owner, source

    offset_from_reference = (normals @ reference + offsets)[order]
    records = np.zeros((len(node_start), kernels.NODE_WIDTH))
    kernels.node_records(
        node_start, node_count, tree_normals, offset_from_reference, points, tree_corner_starts,
        records,
    )  # fmt: skip
    records[:, 19:22] = np.einsum(
        "skj,sj->sk", records[:, 3:12].reshape(-1, 3, 3), records[:, 0:3] - reference
    )
    parent = np.full(len(node_start), -1, dtype=np.int64)
    inner = np.flatnonzero(first_child >= 0)
    parent[first_child[inner]] = inner
    parent[first_child[inner] + 1] = inner
    is_leaf = first_child < 0
    node_ints = np.column_stack(
        (
            np.where(is_leaf, node_start, first_child),
            np.where(is_leaf, node_count, 0),
            parent,
        )
    )
    leaves = np.flatnonzero(is_leaf)
    leaf_of = np.empty(facet_count, dtype=np.int64)
    for_leaf = np.repeat(leaves, node_count[leaves])
    leaf_of[
        node_start[for_leaf]
        + np.arange(facet_count)
        - np.repeat(np.cumsum(node_count[leaves]) - node_count[leaves], node_count[leaves])
    ] = for_leaf
    facet_ints = np.column_stack((tree_corner_starts[:-1], tree_degrees, order, leaf_of))

    diameter = float(np.linalg.norm(vertices.max(axis=0) - vertices.min(axis=0)))
    scale = 1.0 + diameter + float(np.linalg.norm(reference)) + float(np.abs(offsets).max())
    half_extent = 0.5 * (vertices.max(axis=0) - vertices.min(axis=0))
    header_floats = np.array(
        [
            *reference,
            kernels.TIE_TOLERANCE,
            1e-10 * scale,
            1e-13 + normal_error,
            *(1.0 / np.maximum(half_extent, 1e-12 * diameter)),
            0.0,  # kernels.F_INT_START, set below
        ]
    )
    # Direction map: about `map_density` cube-map cells per facet.
    map_size = max(1, int(np.ceil(np.sqrt(map_density * facet_count / 6.0))))
    float_parts = [
        header_floats,
        records.ravel(),
        np.column_stack((tree_normals, offsets[order])).ravel(),
        edges.ravel(),
        np.zeros(kernels.FLOAT_SCRATCH),
    ]
    int_parts = [
        np.zeros(kernels.HEADER, dtype=np.int64),
        node_ints.ravel(),
        facet_ints.ravel(),
        tree_position,
        edge_ints.ravel(),
        star_indptr,
        star_facets,
        np.full(6 * map_size * map_size, -1, dtype=np.int64),
        np.column_stack((node_start, node_count)).ravel(),
        np.zeros(kernels.INT_SCRATCH, dtype=np.int64),
    ]
    float_offsets = np.cumsum([0] + [len(p) for p in float_parts])
    int_offsets = np.cumsum([0] + [len(p) for p in int_parts])
    header = int_parts[0]
    header[kernels.H_NODES] = len(node_start)
    header[kernels.H_FACETS] = facet_count
    header[kernels.H_NODE_FLOATS] = float_offsets[1]
    header[kernels.H_FACET_FLOATS] = float_offsets[2]
    header[kernels.H_EDGE_FLOATS] = float_offsets[3]
    header[kernels.H_NODE_INTS] = int_offsets[1]
    header[kernels.H_FACET_INTS] = int_offsets[2]
    header[kernels.H_TREE_POSITION] = int_offsets[3]
    header[kernels.H_EDGE_INTS] = int_offsets[4]
    header[kernels.H_STAR_INDPTR] = int_offsets[5]
    header[kernels.H_STAR_INDICES] = int_offsets[6]
    header[kernels.H_MAP] = int_offsets[7]
    header[kernels.H_MAP_SIZE] = map_size
    header[kernels.H_FIRST_LEAF] = first_leaf
    header[kernels.H_FLOAT_SCRATCH] = float_offsets[4]
    header[kernels.H_NODE_RANGES] = int_offsets[8]
    header[kernels.H_INT_SCRATCH] = int_offsets[9]
    header_floats[kernels.F_INT_START] = float_offsets[-1]
    # One array, filled part by part (two concatenations would hold three copies of the
    # data at once: 1.3 GB more at a million facets).
    data = np.empty(float_offsets[-1] + int_offsets[-1])
    for start, part in zip(float_offsets, float_parts, strict=False):
        data[start : start + len(part)] = part
    del float_parts, records, edges
    int_view = data[float_offsets[-1] :].view(np.int64)
    for start, part in zip(int_offsets, int_parts, strict=False):
        int_view[start : start + len(part)] = part
    del int_parts, edge_ints, facet_ints, node_ints
    floats, ints = kernels.split(data)
    kernels.direction_map(floats, ints, map_size, ints[int_offsets[7] : int_offsets[8]])
    return data, len(node_start), diameter
