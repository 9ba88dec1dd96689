"""Tests of polystab_drake.geometry: structure first, then numbers from the math."""

import pickle
import struct

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import shortest_path

from polystab_drake import geometry
from polystab_drake.geometry import Polytope, PolytopeError
from polystab_drake.geometry.distance import projection_facet_distance

METHODS = ("exact", "projection", "qp")
CUBE_CORNERS = np.array([[x, y, z] for x in (0.1, 0.2) for y in (0.1, 0.2) for z in (0.1, 0.2)])


@pytest.fixture(scope="module")
def cube() -> Polytope:
    return Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2])


def opposite_facets(polytope: Polytope) -> np.ndarray:
    """For each facet of a box, the facet with the opposite normal."""
    return np.argmin(polytope.normals @ polytope.normals.T, axis=1)


def check_invariants(polytope: Polytope) -> None:
    """Properties every polytope must have, asserted to the tolerances of the design."""
    size = np.linalg.norm(np.ptp(polytope.vertices, axis=0))
    np.testing.assert_allclose(np.linalg.norm(polytope.normals, axis=1), 1.0, atol=1e-12)
    for name in ("vertices", "normals", "offsets", "tangent_bases", "facet_centroids"):
        array = getattr(polytope, name)
        assert array.dtype == np.float64 and array.flags.c_contiguous
        assert not array.flags.writeable, name
    bases = polytope.tangent_bases
    gram = np.einsum("mij,mkj->mik", bases, bases)
    np.testing.assert_allclose(gram, np.broadcast_to(np.eye(2), gram.shape), atol=1e-12)
    np.testing.assert_allclose(np.cross(bases[:, 0], bases[:, 1]), polytope.normals, atol=1e-12)
    used = np.zeros(len(polytope.vertices), dtype=int)
    for i in range(polytope.num_facets):
        indices = polytope.facet_vertices(i)
        corners = polytope.vertices[indices]
        used[indices] += 1
        residual = corners @ polytope.normals[i] + polytope.offsets[i]
        assert np.max(np.abs(residual)) <= 1e-12 * size
        # Counter-clockwise seen from outside: every corner turns left about the normal.
        turn = np.cross(np.roll(corners, -1, 0) - corners, np.roll(corners, -2, 0) - corners)
        assert np.all(turn @ polytope.normals[i] > 0.0)
    assert np.all(used >= 3)  # only true vertices: each lies on at least 3 facets
    # Every vertex satisfies every inequality, so P = conv(vertices).
    assert np.max(polytope.signed_distances(polytope.vertices)) <= 1e-12 * size
    adjacency = polytope.adjacency.toarray()
    np.testing.assert_array_equal(adjacency, adjacency.T)
    assert np.all(np.diag(adjacency) == 0)
    assert len(polytope.ridges) == adjacency.sum() // 2
    for (i, j), ends in zip(polytope.ridge_facets, polytope.ridges, strict=True):
        assert set(ends) <= set(polytope.facet_vertices(i)) & set(polytope.facet_vertices(j))
    # Euler's formula for a convex polytope: V - E + F = 2.
    assert len(polytope.vertices) - len(polytope.ridges) + polytope.num_facets == 2


# --------------------------------------------------------------------- structure: the cube


def test_cube_facet_graph_is_example_2_3_4(cube: Polytope) -> None:
    assert cube.num_facets == 6 and len(cube.vertices) == 8 and len(cube.ridges) == 12
    assert all(len(cube.facet_vertices(i)) == 4 for i in range(6))
    adjacency = cube.adjacency.toarray()
    opposite = opposite_facets(cube)
    assert np.all(adjacency.sum(axis=1) == 4)
    assert np.all(adjacency[np.arange(6), opposite] == 0)
    # Example 2.3.4 up to facet order. The thesis's matrix is not symmetric: rows 4 and 5
    # lack their 1 in column 6 (column 6 has it). Symmetrized, it is the octahedron with
    # opposite facets (1, 6), (2, 4), (3, 5); ours has (-x, +x), (-y, +y), (-z, +z).
    thesis = np.array(
        [
            [0, 1, 1, 1, 1, 0],
            [1, 0, 1, 0, 1, 1],
            [1, 1, 0, 1, 0, 1],
            [1, 0, 1, 0, 1, 0],
            [1, 1, 0, 1, 0, 0],
            [0, 1, 1, 1, 1, 0],
        ]
    )
    assert not np.array_equal(thesis, thesis.T)
    ours_of_thesis = [0, 2, 4, 3, 5, 1]  # thesis facet k+1 is our facet ours_of_thesis[k]
    np.testing.assert_array_equal(
        adjacency[np.ix_(ours_of_thesis, ours_of_thesis)], thesis | thesis.T
    )
    check_invariants(cube)


def test_box_facet_order_normals_and_offsets(cube: Polytope) -> None:
    expected = [[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]]
    np.testing.assert_array_equal(cube.normals, expected)
    np.testing.assert_allclose(cube.offsets, [0.1, -0.2, 0.1, -0.2, 0.1, -0.2], atol=1e-15)
    np.testing.assert_allclose(cube.facet_areas, 0.01, rtol=1e-12)
    np.testing.assert_allclose(cube.facet_centroids, 0.15 + 0.05 * np.array(expected))
    # Axis-aligned tangent bases on a box: facet +z gets (x, y).
    np.testing.assert_allclose(cube.tangent_bases[5], [[1, 0, 0], [0, 1, 0]], atol=1e-15)


def test_cube_from_vertices_merges_coplanar_triangles_and_drops_redundant_points() -> None:
    extra = [[0.15, 0.15, 0.15], [0.15, 0.1, 0.1], [0.15, 0.15, 0.2]]  # inside, edge, facet
    points = np.vstack([CUBE_CORNERS, CUBE_CORNERS[:3], extra])  # with duplicates
    cube = Polytope.from_vertices(points)
    assert cube.num_facets == 6 and len(cube.ridges) == 12
    assert all(len(cube.facet_vertices(i)) == 4 for i in range(6))
    np.testing.assert_array_equal(np.sort(cube.vertices, axis=0), np.sort(CUBE_CORNERS, axis=0))
    check_invariants(cube)


def test_rotated_cube_from_vertices_has_six_facets() -> None:
    angle = 0.3
    rotation = np.array(
        [[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]]
    ) @ np.array([[1, 0, 0], [0, np.cos(1.1), -np.sin(1.1)], [0, np.sin(1.1), np.cos(1.1)]])
    cube = Polytope.from_vertices(CUBE_CORNERS @ rotation.T + [3.0, -2.0, 1.0])
    assert cube.num_facets == 6 and len(cube.ridges) == 12
    check_invariants(cube)


def test_from_halfspaces_drops_redundant_inequalities_and_keeps_order() -> None:
    normals = [[0, 0, -2], [1, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0]]
    offsets = [0.2, -0.2, -5.0, -0.2, -0.2, 0.1, 0.1]  # x <= 5 is redundant; -2z + 0.2 <= 0
    cube = Polytope.from_halfspaces(normals, offsets)
    assert cube.num_facets == 6
    np.testing.assert_allclose(
        cube.normals, [[0, 0, -1], [1, 0, 0], [0, 1, 0], [0, 0, 1], [-1, 0, 0], [0, -1, 0]]
    )
    np.testing.assert_allclose(cube.offsets, [0.1, -0.2, -0.2, -0.2, 0.1, 0.1], atol=1e-15)


def test_from_halfspaces_with_an_apex_of_four_planes() -> None:
    # A square pyramid: four planes meet at the apex (degenerate vertex).
    normals = [[0, 0, -1], [1, 0, 1], [-1, 0, 1], [0, 1, 1], [0, -1, 1]]
    pyramid = Polytope.from_halfspaces(normals, [0, -1, -1, -1, -1])
    assert pyramid.num_facets == 5 and len(pyramid.vertices) == 5 and len(pyramid.ridges) == 8
    assert len(pyramid.facet_vertices(0)) == 4
    np.testing.assert_allclose(pyramid.vertices[np.argmax(pyramid.vertices[:, 2])], [0, 0, 1])
    check_invariants(pyramid)


def test_sphere_facet_counts_and_radius() -> None:
    for requested in (1200, 12000):
        sphere = Polytope.sphere([0.1, -0.2, 0.3], 0.05, requested)
        assert abs(sphere.num_facets - requested) <= 0.05 * requested
        np.testing.assert_allclose(
            np.linalg.norm(sphere.vertices - [0.1, -0.2, 0.3], axis=1), 0.05, rtol=1e-12
        )
        # Inscribed: the centre is about a radius from every facet, a bit less.
        depth = -sphere.signed_distances([0.1, -0.2, 0.3])
        assert np.all(depth < 0.05) and np.all(depth > 0.05 * 0.98)
    check_invariants(Polytope.sphere([0, 0, 0], 1.0, 1200))
    assert Polytope.sphere([0, 0, 0], 1.0, 1200).num_facets == 1200


def test_construction_is_deterministic() -> None:
    first, second = (Polytope.sphere([0, 0, 0], 1.0, 600) for _ in range(2))
    np.testing.assert_array_equal(first.vertices, second.vertices)
    np.testing.assert_array_equal(first.normals, second.normals)
    np.testing.assert_array_equal(first.ridges, second.ridges)


def test_polytope_is_immutable_and_pickles(cube: Polytope) -> None:
    with pytest.raises(ValueError):
        cube.normals[0, 0] = 2.0
    with pytest.raises(AttributeError):
        cube.normals = np.zeros((6, 3))
    with pytest.raises(ValueError):
        cube.adjacency.data[0] = 5
    copy = pickle.loads(pickle.dumps(cube))
    np.testing.assert_array_equal(copy.normals, cube.normals)
    np.testing.assert_array_equal(copy.facet_vertices(3), cube.facet_vertices(3))
    assert not copy.vertices.flags.writeable


def test_mesh_files(tmp_path) -> None:
    faces = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5), (0, 4, 5), (0, 5, 1)]
    faces += [(2, 3, 7), (2, 7, 6), (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]
    obj = tmp_path / "cube.obj"
    obj.write_text(
        "# cube\n"
        + "".join(f"v {x} {y} {z}\n" for x, y, z in CUBE_CORNERS)
        + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces)
    )
    ascii_stl = tmp_path / "cube_ascii.stl"
    ascii_stl.write_text(
        "solid cube\n"
        + "".join(
            "facet normal 0 0 0\nouter loop\n"
            + "".join("vertex {} {} {}\n".format(*CUBE_CORNERS[k]) for k in face)
            + "endloop\nendfacet\n"
            for face in faces
        )
        + "endsolid cube\n"
    )
    binary_stl = tmp_path / "cube_binary.stl"
    binary_stl.write_bytes(
        b"\0" * 80
        + struct.pack("<I", len(faces))
        + b"".join(
            struct.pack("<12fH", 0, 0, 0, *CUBE_CORNERS[list(face)].ravel(), 0) for face in faces
        )
    )
    for path in (obj, ascii_stl, binary_stl):
        cube = Polytope.from_mesh(path)
        assert cube.num_facets == 6 and len(cube.vertices) == 8, path.name
        np.testing.assert_allclose(np.sort(np.abs(cube.offsets)), [0.1] * 3 + [0.2] * 3, rtol=1e-6)


# ------------------------------------------------------------------------------ bad input


@pytest.mark.parametrize(
    ("points", "message"),
    [
        (CUBE_CORNERS[:3], "at least 4 points"),
        ([[0, 0, 0], [1, 0, 0], [0, 1, 0], [1, 1, 0], [0.5, 0.2, 0]], "coplanar"),
        ([[0, 0, 0], [1, 1, 1], [2, 2, 2], [3, 3, 3]], "collinear"),
        (np.vstack([CUBE_CORNERS, [[np.nan, 0, 0]]]), "NaN"),
        (np.vstack([CUBE_CORNERS, [[np.inf, 0, 0]]]), "infinite"),
        (np.zeros((8, 2)), "shape"),
        (np.zeros(12), "shape"),
        ([[1, 1, 1]] * 5, "all equal"),
        ([["a", "b", "c"]] * 4, "numbers"),
    ],
)
def test_bad_points(points, message: str) -> None:
    with pytest.raises(PolytopeError, match=message):
        Polytope.from_vertices(points)


@pytest.mark.parametrize(
    ("normals", "offsets", "message"),
    [
        (np.eye(3), [0, 0, 0], "unbounded"),
        (np.vstack([np.eye(3), -np.eye(3)[:2]]), [-1, -1, -1, 0, 0], "unbounded"),
        (np.vstack([np.eye(3), -np.eye(3)]), [1, -1, -1, 0, 0, 0], "empty"),  # x <= -1, x >= 0
        (np.vstack([np.eye(3), -np.eye(3)]), [0, -1, -1, 0, 0, 0], "empty"),  # 0 <= x <= 0
        (np.vstack([np.eye(3), [[0, 0, 0]]]), [0, 0, 0, 1], "zero"),
        (np.eye(3), [0, 0], "shape"),
        ([[0, 0, np.nan]] * 4, [0] * 4, "NaN"),
    ],
)
def test_bad_halfspaces(normals, offsets, message: str) -> None:
    with pytest.raises(PolytopeError, match=message):
        Polytope.from_halfspaces(normals, offsets)


def test_bad_mesh_files(tmp_path) -> None:
    garbage = tmp_path / "garbage.stl"
    garbage.write_bytes(b"solid x\nvertex 1 2\n")
    cases = [
        (tmp_path / "missing.obj", "cannot read mesh"),
        (tmp_path / "cube.ply", "expected an .obj or .stl"),
        (garbage, "three coordinates"),
    ]
    empty = tmp_path / "empty.obj"
    empty.write_text("# nothing\n")
    cases.append((empty, "no vertices"))
    for path, message in cases:
        with pytest.raises(PolytopeError, match=message):
            Polytope.from_mesh(path)


def test_other_bad_input(cube: Polytope) -> None:
    assert issubclass(PolytopeError, ValueError)
    with pytest.raises(PolytopeError, match="lower < upper"):
        Polytope.box([0, 0, 0], [1, 0, 1])
    with pytest.raises(PolytopeError, match="n_facets"):
        Polytope.sphere([0, 0, 0], 1.0, 3)
    with pytest.raises(PolytopeError, match="n_facets"):
        Polytope.sphere([0, 0, 0], 1.0, 1200.5)
    with pytest.raises(PolytopeError, match="radius"):
        Polytope.sphere([0, 0, 0], -1.0, 100)
    with pytest.raises(PolytopeError, match="radius"):
        Polytope.sphere([0, 0, 0], "one", 100)
    with pytest.raises(PolytopeError, match="tolerance"):
        cube.nearest_facets([0.0, 0.0, 1.0], tolerance="wide")
    with pytest.raises(PolytopeError, match="shape"):
        cube.distance_to_surface([0.0, 1.0])
    with pytest.raises(PolytopeError, match="NaN"):
        cube.closest_point([0.0, np.nan, 1.0])
    with pytest.raises(PolytopeError, match="unknown method"):
        cube.nearest_facets([0.0, 0.0, 1.0], method="simplex")
    with pytest.raises(PolytopeError, match="tolerance"):
        cube.nearest_facets([0.0, 0.0, 1.0], tolerance=-1.0)
    with pytest.raises(PolytopeError, match="not adjacent"):
        cube.ridge_midpoint(0, 1)
    with pytest.raises(PolytopeError, match="facet index"):
        cube.route(0, 6)


# ------------------------------------------------------------------------------- queries


def test_example_b_1_1_by_all_methods() -> None:
    """Example B.1.1, corrected (docs/thesis_corrections.md): closest point (200, 100, 100),
    637.79.

    The thesis's square is flat, and a Polytope must be full-dimensional, so it is the bottom
    facet of the box [100, 200]^2 x [100, 101]. The point lies below the square's plane, so
    the box's closest point is the square's: the numbers do not depend on the thickness.
    The per-facet routine of Algorithm B.1.1 is also checked on the square itself, with the
    thesis's normal (0, 0, 1).
    """
    point = np.array([560.0, 49.0, -424.0])
    expected_distance = np.sqrt(360.0**2 + 51.0**2 + 524.0**2)
    assert expected_distance == pytest.approx(637.79, abs=5e-3)
    slab = Polytope.box([100, 100, 100], [200, 200, 101])
    for method in METHODS:
        assert slab.distance_to_surface(point, method=method) == pytest.approx(
            expected_distance, rel=1e-9
        )
        np.testing.assert_allclose(
            slab.closest_point(point, method=method), [200, 100, 100], rtol=1e-9
        )
        np.testing.assert_array_equal(slab.nearest_facets(point, method=method), [1, 2, 4])
    square = np.array([[100, 100, 100], [200, 100, 100], [200, 200, 100], [100, 200, 100.0]])
    distance, closest = projection_facet_distance(point, np.array([0, 0, 1.0]), square)
    assert distance == pytest.approx(expected_distance, rel=1e-12)
    np.testing.assert_allclose(closest, [200, 100, 100])


def test_projection_facet_distance_edge_and_inside_branches() -> None:
    # Example B.1.1 ends in the vertex branch (t > 1 on the edge x = 200); these points take
    # the edge branch (0 <= t <= 1) and the inside branch of Algorithm B.1.1.
    square = np.array([[100, 100, 100], [200, 100, 100], [200, 200, 100], [100, 200, 100.0]])
    point = np.array([560.0, 149.0, 130.0])  # beside the edge x = 200, inside its extent
    distance, closest = projection_facet_distance(point, np.array([0, 0, 1.0]), square)
    np.testing.assert_allclose(closest, [200, 149, 100])
    assert distance == pytest.approx(np.hypot(360.0, 30.0), rel=1e-12)
    distance, closest = projection_facet_distance(
        np.array([120.0, 180.0, -50.0]), np.array([0, 0, 1.0]), square
    )
    np.testing.assert_allclose(closest, [120, 180, 100])
    assert distance == pytest.approx(150.0, rel=1e-12)


@pytest.mark.parametrize("method", METHODS)
def test_cube_queries_by_hand(cube: Polytope, method: str) -> None:
    # Inside, near the -x facet: distance 0.01, closest point on x = 0.1.
    inside = [0.11, 0.12, 0.15]
    assert cube.distance_to_surface(inside, method=method) == pytest.approx(0.01, rel=1e-9)
    np.testing.assert_allclose(cube.closest_point(inside, method=method), [0.1, 0.12, 0.15])
    np.testing.assert_array_equal(cube.nearest_facets(inside, method=method), [0])
    # Within 0.015 of the minimum: also -y at 0.02, not -z at 0.05.
    np.testing.assert_array_equal(cube.nearest_facets(inside, 0.015, method=method), [0, 2])
    # Outside beside +x: the y and z planes are 0.05 away but their facets sqrt(2) 0.05.
    outside = [0.25, 0.15, 0.15]
    assert cube.distance_to_surface(outside, method=method) == pytest.approx(0.05, rel=1e-9)
    np.testing.assert_array_equal(cube.nearest_facets(outside, 0.01, method=method), [1])
    np.testing.assert_array_equal(
        cube.nearest_facets(outside, 0.03, method=method), [1, 2, 3, 4, 5]
    )
    # Outside beyond a corner: the corner, on three facets.
    corner = [0.3, 0.3, -0.1]
    assert cube.distance_to_surface(corner, method=method) == pytest.approx(
        np.sqrt(0.1**2 + 0.1**2 + 0.2**2), rel=1e-9
    )
    np.testing.assert_allclose(
        cube.closest_point(corner, method=method), [0.2, 0.2, 0.1], atol=1e-9
    )
    np.testing.assert_array_equal(cube.nearest_facets(corner, method=method), [1, 3, 4])
    # The centre is equidistant from all six facets.
    np.testing.assert_array_equal(cube.nearest_facets([0.15] * 3, method=method), range(6))


def test_query_shapes(cube: Polytope) -> None:
    points = np.array([[0.15, 0.15, 0.15], [0.3, 0.15, 0.15], [0.1, 0.1, 0.1]])
    assert cube.signed_distances(points[0]).shape == (6,)
    np.testing.assert_allclose(
        cube.signed_distances(points)[1], [-0.2, 0.1, -0.05, -0.05, -0.05, -0.05]
    )
    assert cube.contains(points[0]) is True and cube.contains(points[1]) is False
    np.testing.assert_array_equal(cube.contains(points), [True, False, True])
    assert isinstance(cube.distance_to_surface(points[0]), float)
    np.testing.assert_allclose(cube.distance_to_surface(points), [0.05, 0.1, 0.0], atol=1e-15)
    assert cube.closest_point(points).shape == (3, 3)
    facets = cube.nearest_facets(points)
    assert len(facets) == 3 and list(facets[2]) == [0, 2, 4]
    assert cube.distance_to_surface(np.empty((0, 3))).shape == (0,)


# ----------------------------------------------------------- random polytopes (hypothesis)

CLOUDS = st.sampled_from(["uniform", "sphere", "flat-ish"])


def random_polytope(seed: int, num_points: int, cloud: str) -> Polytope:
    rng = np.random.default_rng(seed)
    if cloud == "uniform":
        points = rng.uniform(-1.0, 1.0, (num_points, 3))
    elif cloud == "sphere":
        points = rng.normal(size=(num_points, 3))
        points /= np.linalg.norm(points, axis=1)[:, None]
    else:  # a thin, rotated slab: small dihedral angles and sliver facets
        points = rng.uniform(-1.0, 1.0, (num_points, 3)) * [1.0, 0.6, 0.05]
        points = points @ np.linalg.qr(rng.normal(size=(3, 3)))[0]
    return Polytope.from_vertices(points * rng.uniform(0.05, 2.0) + rng.uniform(-1, 1, 3))


def random_points(polytope: Polytope, seed: int) -> np.ndarray:
    """Points around the polytope: inside, outside, and near its vertices and ridges."""
    rng = np.random.default_rng(seed)
    lower, upper = polytope.vertices.min(axis=0), polytope.vertices.max(axis=0)
    span = upper - lower
    scattered = rng.uniform(lower - 0.5 * span, upper + 0.5 * span, (8, 3))
    near_vertex = polytope.vertices[rng.integers(len(polytope.vertices), size=2)]
    ends = polytope.vertices[polytope.ridges[rng.integers(len(polytope.ridges), size=2)]]
    near_ridge = ends.mean(axis=1)
    nudge = rng.normal(size=(4, 3)) * 0.1 * np.linalg.norm(span)
    return np.vstack([scattered, np.vstack([near_vertex, near_ridge]) + nudge])


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), num_points=st.integers(4, 40), cloud=CLOUDS)
def test_random_polytope_invariants(seed: int, num_points: int, cloud: str) -> None:
    try:
        polytope = random_polytope(seed, num_points, cloud)
    except PolytopeError:
        assume(False)  # a degenerate draw (probability ~0)
    check_invariants(polytope)


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), num_points=st.integers(4, 30), cloud=CLOUDS)
def test_random_polytope_methods_agree(seed: int, num_points: int, cloud: str) -> None:
    polytope = random_polytope(seed, num_points, cloud)
    points = random_points(polytope, seed + 1)
    size = np.linalg.norm(np.ptp(polytope.vertices, axis=0))
    exact = polytope.distance_to_surface(points)
    closest = polytope.closest_point(points)
    facets = polytope.nearest_facets(points)
    signed = polytope.signed_distances(points)
    inside = polytope.contains(points)

    # The closest point lies on the surface, at the reported distance.
    on_surface = np.max(polytope.signed_distances(closest), axis=1)
    np.testing.assert_allclose(on_surface, 0.0, atol=1e-12 * size)
    np.testing.assert_allclose(
        np.linalg.norm(points - closest, axis=1), exact, rtol=1e-12, atol=1e-14
    )
    # Inside: the distance is the nearest plane's and the nearest facet the arg-max of a y + b.
    np.testing.assert_allclose(exact[inside], -np.max(signed[inside], axis=1), atol=1e-14 * size)
    for k in np.nonzero(inside)[0]:
        assert np.argmax(signed[k]) in facets[k]
        assert np.all(signed[k, facets[k]] >= np.max(signed[k]) - 1e-11 * size)
    # Outside: between the farthest plane and the nearest vertex.
    outside = ~inside
    vertex_distance = np.linalg.norm(points[:, None] - polytope.vertices[None], axis=2).min(1)
    assert np.all(exact[outside] >= np.max(signed[outside], axis=1) - 1e-12 * size)
    assert np.all(exact[outside] <= vertex_distance[outside] + 1e-12 * size)
    # The closest point's facet is among the nearest ones, and holds it.
    for k in range(len(points)):
        assert abs(polytope.signed_distances(closest[k])[facets[k][0]]) <= 1e-9 * size

    # One point at a time (the single-point code path) gives the same answers.
    for k in range(0, len(points), 3):
        assert polytope.distance_to_surface(points[k]) == pytest.approx(exact[k], 1e-13, 1e-15)
        np.testing.assert_allclose(polytope.closest_point(points[k]), closest[k], atol=1e-14)
        np.testing.assert_array_equal(polytope.nearest_facets(points[k]), facets[k])

    for method, tolerance in (("projection", 1e-9), ("qp", 1e-6)):
        other = polytope.distance_to_surface(points, method=method)
        np.testing.assert_allclose(other, exact, atol=tolerance * size, err_msg=method)
        np.testing.assert_allclose(
            polytope.closest_point(points, method=method), closest, atol=tolerance * size
        )
        for point, mine, theirs in zip(
            points, facets, polytope.nearest_facets(points, method=method), strict=True
        ):
            if method == "projection":
                np.testing.assert_array_equal(mine, theirs, err_msg=method)
                continue
            # The QP's closest point is accurate to ~1e-9 of the size, so it counts the facets
            # within 1e-7 of the size of the nearest (QP_SLACK) as nearest too.
            assert set(mine) <= set(theirs)
            distances = polytope.locator.facet_distances(point)[0]
            assert np.all(distances[theirs] <= distances.min() + 1e-7 * size)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), tolerance=st.floats(0.0, 0.5))
def test_random_nearest_facets_with_tolerance(seed: int, tolerance: float) -> None:
    polytope = random_polytope(seed, 12, "uniform")
    points = random_points(polytope, seed + 7)[:6]
    size = float(np.linalg.norm(np.ptp(polytope.vertices, axis=0)))
    exact = polytope.nearest_facets(points, tolerance * size)
    projection = polytope.nearest_facets(points, tolerance * size, method="projection")
    for mine, theirs in zip(exact, projection, strict=True):
        np.testing.assert_array_equal(mine, theirs)
    # Widening the tolerance can only add facets.
    wider = polytope.nearest_facets(points, 2 * tolerance * size + 1e-3)
    for narrow, wide in zip(exact, wider, strict=True):
        assert set(narrow) <= set(wide)


def test_arrays_match_single_points() -> None:
    polytope = Polytope.sphere([0, 0, 0], 1.0, 200)
    points = np.random.default_rng(3).uniform(-1.5, 1.5, (600, 3))  # several parallel tasks
    for tolerance in (0.0, 0.05):
        batch = polytope.nearest_facets(points, tolerance)
        for point, facets in zip(points[::7], batch[::7], strict=True):
            np.testing.assert_array_equal(polytope.nearest_facets(point, tolerance), facets)
    single = [polytope.distance_to_surface(point) for point in points]
    np.testing.assert_array_equal(polytope.distance_to_surface(points), single)
    within = polytope.facets_within(points, 0.2)
    for point, facets in zip(points[::7], within[::7], strict=True):
        np.testing.assert_array_equal(polytope.facets_within(point, 0.2), facets)
    inside = polytope.contains(points, 0.01)
    assert [polytope.contains(point, 0.01) for point in points] == inside.tolist()
    assert polytope.facets_within(np.empty((0, 3)), 0.1) == []
    assert polytope.nearest_facets(np.empty((0, 3))) == []


# --------------------------------------------------------------------------------- graph


def test_cube_routes_and_ridge_midpoints(cube: Polytope) -> None:
    assert cube.route(2, 2) == [2]
    assert cube.route(0, 2) == [0, 2]
    route = cube.route(0, 1)  # -x to +x: through one of the four side facets
    assert len(route) == 3 and route[1] in (2, 3, 4, 5)
    np.testing.assert_allclose(cube.ridge_midpoint(0, 2), [0.1, 0.1, 0.15])
    np.testing.assert_allclose(cube.ridge_midpoint(2, 0), [0.1, 0.1, 0.15])
    assert set(cube.ridge(5, 3)) == set(np.nonzero(np.all(cube.vertices[:, 1:] == 0.2, 1))[0])
    np.testing.assert_array_equal(cube.neighbors(4), [0, 1, 2, 3])


def test_route_is_geometrically_short() -> None:
    # A long bar: from -y to +y the short way is over -z or +z (length 2 via the midpoints),
    # not over the far end caps -x or +x (length 11), though both take two hops.
    bar = Polytope.box([0, 0, 0], [10, 1, 1])
    assert bar.route(2, 3) in ([2, 4, 3], [2, 5, 3])
    # The route's steps are adjacent facets, from start to goal.
    sphere = Polytope.sphere([0, 0, 0], 1.0, 1200)
    start = int(np.argmax(sphere.normals[:, 2]))
    goal = int(np.argmin(sphere.normals[:, 2]))
    route = sphere.route(start, goal)
    assert route[0] == start and route[-1] == goal
    assert all(sphere.adjacency[i, j] == 1 for i, j in zip(route, route[1:], strict=False))
    # Dijkstra on the documented weights: the route's way-point length (centroid, ridge
    # midpoint, centroid, ...) is no longer than that of a fewest-hops route; pole to pole it
    # is at least pi (the zig-zag through ridge midpoints adds up to a fifth).
    length = route_length(sphere, route)
    hops = shortest_path(
        sphere.adjacency, unweighted=True, indices=start, return_predecessors=True
    )
    fewest = [goal]
    while fewest[-1] != start:
        fewest.append(int(hops[1][fewest[-1]]))
    assert len(fewest) <= len(route)
    assert length <= route_length(sphere, fewest[::-1]) + 1e-12
    assert np.pi < length < 1.25 * np.pi


def route_length(polytope: Polytope, route: list[int]) -> float:
    waypoints = [polytope.facet_centroids[route[0]]]
    for i, j in zip(route, route[1:], strict=False):
        waypoints += [polytope.ridge_midpoint(i, j), polytope.facet_centroids[j]]
    return float(np.sum(np.linalg.norm(np.diff(waypoints, axis=0), axis=1)))


def test_package_exports() -> None:
    assert geometry.__all__ == ["MeshPart", "Polytope", "PolytopeError"]
