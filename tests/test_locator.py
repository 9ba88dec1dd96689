"""FacetLocator: exact nearest facet, signed distance and closest point, against brute force.

The shapes are generated here (not through the Polytope class): the cube [0.1, 0.2]^3 as six
quads, a hexagonal prism (triangles would do, so it mixes hexagons and quads), and Fibonacci
sphere approximations of radius 0.05 m from scipy's ConvexHull.
"""

import numpy as np
import pytest
import scipy.sparse
from hypothesis import given, settings
from hypothesis import strategies as st

from polystab_drake.geometry import Polytope
from polystab_drake.geometry.locator import TIE_TOLERANCE, FacetLocator, PolytopeArrays

AGREEMENT = 1e-9


def sphere_shape(facet_count, radius=0.05, centre=(0.45, 0.0, 0.25)):
    return PolytopeArrays(Polytope.sphere(centre, radius, facet_count))


def cube_shape(low=0.1, high=0.2):
    vertices = np.array([[x, y, z] for x in (low, high) for y in (low, high) for z in (low, high)])
    quads = np.array(
        [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    )
    normals = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1.0]])
    offsets = np.array([low, -high, low, -high, low, -high])
    return vertices, normals, offsets, quads


def prism_shape(radius=0.04, height=0.03):
    angles = np.arange(6) * np.pi / 3.0
    ring = np.column_stack((radius * np.cos(angles), radius * np.sin(angles)))
    vertices = np.vstack(
        (np.column_stack((ring, np.zeros(6))), np.column_stack((ring, np.full(6, height))))
    )
    facets = [np.arange(6)[::-1], np.arange(6, 12)]  # bottom (seen from below), top
    normals = [[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]
    offsets = [0.0, -height]
    for k in range(6):
        j = (k + 1) % 6
        facets.append(np.array([k, j, 6 + j, 6 + k]))
        middle = 0.5 * (angles[k] + angles[k] + np.pi / 3.0)
        normal = np.array([np.cos(middle), np.sin(middle), 0.0])
        normals.append(normal)
        offsets.append(-normal @ vertices[k])
    return vertices, np.array(normals), np.array(offsets), facets


@pytest.fixture(scope="module")
def cube():
    return FacetLocator(*cube_shape())


SPHERE = sphere_shape(1200)


@pytest.fixture(scope="module")
def sphere():
    return FacetLocator(*SPHERE)


@pytest.fixture(scope="module")
def fine_sphere():
    return FacetLocator(*sphere_shape(12000))


@pytest.fixture(scope="module")
def prism():
    return FacetLocator(*prism_shape())


def assert_agrees(locator, y, hint=-1):
    """query(y, hint) equals brute_force(y): same facet, distance and closest point."""
    index, signed, closest = locator.query(y, hint)
    expected_index, expected_signed, expected_closest = locator.brute_force(y)
    assert index == expected_index, (y, index, expected_index)
    assert abs(signed - expected_signed) <= AGREEMENT
    assert np.linalg.norm(closest - expected_closest) <= AGREEMENT
    return index, signed, closest


# Structure.


def test_query_returns_index_signed_distance_and_a_fresh_point(cube):
    y = np.array([0.25, 0.15, 0.15])
    index, signed, closest = cube.query(y)
    assert isinstance(index, int) and isinstance(signed, float)
    assert closest.shape == (3,) and closest is not y
    np.testing.assert_array_equal(y, [0.25, 0.15, 0.15])  # the input is not overwritten
    assert (index, signed) == (1, pytest.approx(0.05))
    np.testing.assert_allclose(closest, [0.2, 0.15, 0.15])


def test_query_many_shapes_and_list_inputs(cube):
    indices, signed, closest = cube.query_many([[0.25, 0.15, 0.15], [0.15, 0.15, 0.12]])
    assert indices.shape == (2,) and signed.shape == (2,) and closest.shape == (2, 3)
    assert list(indices) == [1, 4]
    np.testing.assert_allclose(signed, [0.05, -0.02])
    assert cube.query([0.15, 0.15, 0.12])[0] == 4


@pytest.mark.parametrize(
    "arguments, message",
    [
        ((np.zeros((2, 3)), np.eye(3)[:1], np.zeros(1), [[0, 1]]), "vertices must be"),
        ((np.eye(3), 2.0 * np.eye(3)[:1], np.zeros(1), [[0, 1, 2]]), "unit vectors"),
        ((np.eye(3), np.eye(3)[:1], np.zeros(2), [[0, 1, 2]]), "offsets must be"),
        ((np.eye(3), np.eye(3)[:1], np.zeros(1), [[0, 1]]), "at least 3"),
        ((np.eye(3), np.eye(3)[:1], np.zeros(1), [[0, 1, 5]]), "out of range"),
        ((np.eye(3), np.eye(3)[:2], np.zeros(2), [[0, 1, 2]]), "1 facets for 2"),
    ],
)
def test_bad_polytopes_are_rejected(arguments, message):
    with pytest.raises(ValueError, match=message):
        FacetLocator(*arguments)


def test_bad_queries_are_rejected(cube):
    with pytest.raises(ValueError, match="shape"):
        cube.query([0.1, 0.2])
    with pytest.raises(ValueError, match="finite"):
        cube.query([np.nan, 0.1, 0.1])
    with pytest.raises(ValueError, match="finite"):
        cube.query_many([[np.inf, 0.1, 0.1]])
    with pytest.raises(ValueError, match="adjacency"):
        FacetLocator(*cube_shape(), adjacency=scipy.sparse.eye(5))
    with pytest.raises(ValueError, match="map_density"):
        FacetLocator(*cube_shape(), map_density=0.0)


def test_adjacency_is_accepted_and_orientation_does_not_matter():
    vertices, normals, offsets, quads = cube_shape()
    graph = scipy.sparse.csr_matrix(
        np.ones((6, 6)) - np.eye(6) - np.kron(np.eye(3), [[0, 1], [1, 0]])
    )
    clockwise = FacetLocator(vertices, normals, offsets, [q[::-1] for q in quads], graph)
    rng = np.random.default_rng(0)
    for y in rng.uniform(0.05, 0.25, size=(200, 3)):
        assert_agrees(clockwise, y)


# Numbers the geometry predicts.


def test_cube_matches_the_closed_form(cube):
    rng = np.random.default_rng(1)
    for y in rng.uniform(0.0, 0.3, size=(500, 3)):
        index, signed, closest = assert_agrees(cube, y)
        clamped = np.clip(y, 0.1, 0.2)
        if np.any(clamped != y):  # outside: the closest point of the box, by clamping
            assert signed == pytest.approx(np.linalg.norm(y - clamped), abs=1e-12)
            np.testing.assert_allclose(closest, clamped, atol=1e-12)
        else:
            assert signed == pytest.approx(-np.min(np.abs(np.concatenate((y - 0.1, 0.2 - y)))))


def test_thesis_example_b11():
    # Ex. B.1.1 (docs/thesis_corrections.md): the closest point clamps each coordinate.
    big = FacetLocator(*cube_shape(100.0, 200.0))
    index, signed, closest = big.query([560.0, 49.0, -424.0])
    np.testing.assert_allclose(closest, [200.0, 100.0, 100.0])
    assert signed == pytest.approx(637.79, abs=0.01)


def test_sphere_distance_is_the_radius_gap(fine_sphere):
    centre = np.array([0.45, 0.0, 0.25])
    rng = np.random.default_rng(2)
    directions = rng.normal(size=(100, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    for direction in directions:
        signed = fine_sphere.query(centre + 0.07 * direction)[1]
        # The polytope lies inside the 5 cm sphere and contains a slightly smaller one.
        assert 0.02 - 1e-12 <= signed <= 0.02 + 2e-4


# Ties: the lowest facet index within TIE_TOLERANCE of the minimum.


def test_ties_go_to_the_lowest_facet_index(cube):
    assert cube.query([0.15, 0.15, 0.15])[0] == 0  # centre: all six tie
    assert cube.query([0.25, 0.25, 0.15])[0] == 1  # outside an edge: x = 0.2 and y = 0.2
    assert cube.query([0.25, 0.25, 0.25])[0] == 1  # outside a corner: three tie
    assert cube.query([0.18, 0.18, 0.15])[0] == 1  # inside, equidistant from two faces
    assert cube.query([0.18, 0.18 + 0.3 * TIE_TOLERANCE, 0.15])[0] == 1  # still a tie
    assert cube.query([0.18, 0.18 + 1e-9, 0.15])[0] == 3  # no longer a tie
    assert cube.query([0.2, 0.2, 0.2])[0] == 1  # on the corner itself


def test_hint_never_changes_the_answer(cube, sphere, prism):
    rng = np.random.default_rng(3)
    for locator in (cube, sphere, prism):
        points = locator.vertices.mean(axis=0) + rng.uniform(-0.1, 0.1, size=(60, 3))
        for y in points:
            expected = locator.brute_force(y)[0]
            for hint in rng.integers(-1, locator.facet_count, size=5):
                assert locator.query(y, int(hint))[0] == expected


def test_mixed_polygons(prism):
    rng = np.random.default_rng(4)
    for y in rng.uniform(-0.06, 0.06, size=(400, 3)) + [0.0, 0.0, 0.015]:
        assert_agrees(prism, y)


# Agreement with brute force on hypothesis-chosen points.


@st.composite
def near_surface_points(draw):
    direction = np.array(draw(st.tuples(*[st.floats(-1.0, 1.0)] * 3)))
    if np.linalg.norm(direction) < 1e-3:
        direction = np.array([0.0, 0.0, 1.0])
    gap = draw(st.floats(-0.05, 0.05))
    return np.array([0.45, 0.0, 0.25]) + (0.05 + gap) * direction / np.linalg.norm(direction)


@settings(max_examples=300, deadline=None)
@given(y=near_surface_points())
def test_random_points_agree_with_brute_force(sphere, y):
    assert_agrees(sphere, y)


@settings(max_examples=300, deadline=None)
@given(
    vertex=st.integers(0, 601),
    offset=st.tuples(*[st.floats(-1.0, 1.0)] * 3),
    scale=st.sampled_from([0.0, 1e-14, 1e-12, 1e-10, 1e-7, 1e-4, 1e-2]),
)
def test_points_near_vertices_agree_with_brute_force(sphere, vertex, offset, scale):
    assert_agrees(sphere, sphere.vertices[vertex] + scale * np.array(offset))


@settings(max_examples=300, deadline=None)
@given(
    facet=st.integers(0, 1199),
    side=st.integers(0, 2),
    along=st.floats(0.0, 1.0),
    offset=st.tuples(*[st.floats(-1.0, 1.0)] * 3),
    scale=st.sampled_from([0.0, 1e-13, 1e-11, 1e-9, 1e-6, 1e-3, 3e-2]),
)
def test_points_near_ridges_agree_with_brute_force(sphere, facet, side, along, offset, scale):
    corners = SPHERE[0][SPHERE[3][facet]]
    start, end = corners[side], corners[(side + 1) % 3]
    assert_agrees(sphere, start + along * (end - start) + scale * np.array(offset))


@settings(max_examples=100, deadline=None)
@given(
    offset=st.tuples(*[st.floats(-1.0, 1.0)] * 3),
    scale=st.sampled_from([0.0, 1e-12, 1e-9, 1e-6, 1e-4, 1e-3]),
)
def test_points_deep_inside_agree_with_brute_force(fine_sphere, offset, scale):
    # Near the centre almost every plane is nearly equidistant.
    assert_agrees(fine_sphere, np.array([0.45, 0.0, 0.25]) + scale * np.array(offset))


def test_fine_sphere_random_points(fine_sphere):
    rng = np.random.default_rng(5)
    directions = rng.normal(size=(300, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    gaps = rng.uniform(-0.05, 0.05, size=300)
    for y in np.array([0.45, 0.0, 0.25]) + (0.05 + gaps)[:, None] * directions:
        assert_agrees(fine_sphere, y)


def test_trajectory_sequence_agrees_with_brute_force(fine_sphere):
    # 1 kHz samples of a curve crossing the surface, at up to 0.5 m/s.
    t = np.arange(0.0, 0.6, 1e-3)
    angle = 10.0 * t
    radius = 0.05 + 0.01 * np.sin(2.0 * np.pi * 2.0 * t)
    path = np.array([0.45, 0.0, 0.25]) + radius[:, None] * np.column_stack(
        (np.cos(angle), np.sin(angle) * np.cos(0.5), np.sin(angle) * np.sin(0.5))
    )
    indices, signed, closest = fine_sphere.query_many(path)
    hint = -1
    for k, y in enumerate(path):
        expected = fine_sphere.brute_force(y)
        assert indices[k] == expected[0]
        assert abs(signed[k] - expected[1]) <= AGREEMENT
        assert np.linalg.norm(closest[k] - expected[2]) <= AGREEMENT
        assert fine_sphere.query(y, hint)[0] == indices[k]
        hint = indices[k]


# The start without a hint (direction map) and the local tie certificates outside P.


def ellipsoid_shape(axes, count, seed, centre=(0.3, -0.1, 0.2)):
    """The hull of random points on an ellipsoid: no symmetry, facets of every shape."""
    rng = np.random.default_rng(seed)
    directions = rng.normal(size=(count, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    return PolytopeArrays(Polytope.from_vertices(np.asarray(centre) + directions * axes))


ELONGATED = ellipsoid_shape((0.2, 0.05, 0.02), 800, 11)
FLAT = ellipsoid_shape((0.1, 0.1, 0.001), 300, 12)


@pytest.fixture(scope="module")
def elongated():
    return FacetLocator(*ELONGATED)


@pytest.fixture(scope="module")
def flat():
    return FacetLocator(*FLAT)


@st.composite
def points_around(draw, shape):
    """Points inside, on and outside a shape: a vertex pulled toward or past the centre."""
    vertices = shape[0]
    centre = vertices.mean(axis=0)
    vertex = vertices[draw(st.integers(0, len(vertices) - 1))]
    scale = draw(st.sampled_from([0.0, 0.3, 0.9, 0.99, 0.999999, 1.0, 1.000001, 1.01, 1.3, 4.0]))
    offset = np.array(draw(st.tuples(*[st.floats(-1.0, 1.0)] * 3)))
    jitter = draw(st.sampled_from([0.0, 1e-12, 1e-9, 1e-5, 1e-3]))
    return centre + scale * (vertex - centre) + jitter * offset


@settings(max_examples=300, deadline=None)
@given(y=points_around(ELONGATED))
def test_elongated_shape_agrees_with_brute_force(elongated, y):
    assert_agrees(elongated, y)


@settings(max_examples=300, deadline=None)
@given(y=points_around(FLAT))
def test_flat_shape_agrees_with_brute_force(flat, y):
    # 2 mm thick: the interior point is close to the two big sides, far from the rim.
    assert_agrees(flat, y)


def star_facets(shape, vertex):
    return [i for i, facet in enumerate(shape[3]) if vertex in set(np.asarray(facet).tolist())]


@settings(max_examples=300, deadline=None)
@given(
    vertex=st.integers(0, 601),
    weights=st.lists(st.floats(0.0, 1.0), min_size=8, max_size=8),
    distance=st.sampled_from([1e-12, 1e-9, 1e-6, 1e-4, 1e-2, 5e-2]),
    jitter=st.tuples(*[st.floats(-1.0, 1.0)] * 3),
    jitter_scale=st.sampled_from([0.0, 1e-13, 1e-11, 1e-8]),
)
def test_points_in_vertex_normal_cones_agree_with_brute_force(
    sphere, vertex, weights, distance, jitter, jitter_scale
):
    # Outside, the closest point of P is the vertex: the tie among the facets around it is
    # settled by the local certificate (or the ball query when that fails).
    normals = SPHERE[1][star_facets(SPHERE, vertex)]
    direction = np.asarray(weights[: len(normals)]) @ normals
    if np.linalg.norm(direction) < 1e-6:
        direction = normals[0]
    direction /= np.linalg.norm(direction)
    y = SPHERE[0][vertex] + distance * direction + jitter_scale * np.array(jitter)
    assert_agrees(sphere, y)


@settings(max_examples=300, deadline=None)
@given(
    ridge=st.integers(0, 1799),
    along=st.sampled_from([0.0, 1e-9, 1e-6, 0.1, 0.5, 0.9, 1.0 - 1e-6, 1.0]),
    weight=st.floats(0.0, 1.0),
    distance=st.sampled_from([1e-12, 1e-9, 1e-6, 1e-4, 1e-2, 5e-2]),
    jitter=st.tuples(*[st.floats(-1.0, 1.0)] * 3),
    jitter_scale=st.sampled_from([0.0, 1e-13, 1e-11, 1e-8]),
)
def test_points_in_ridge_normal_cones_agree_with_brute_force(
    sphere, ridge, along, weight, distance, jitter, jitter_scale
):
    polytope = Polytope.sphere((0.45, 0.0, 0.25), 0.05, 1200)
    first, second = polytope.ridge_facets[ridge]
    start, end = polytope.vertices[polytope.ridges[ridge]]
    direction = weight * polytope.normals[first] + (1.0 - weight) * polytope.normals[second]
    direction /= np.linalg.norm(direction)
    y = start + along * (end - start) + distance * direction + jitter_scale * np.array(jitter)
    assert_agrees(sphere, y)


@pytest.mark.parametrize("map_density", [1e-3, 0.3, 8.0])
def test_the_direction_map_never_changes_the_answer(map_density):
    locator = FacetLocator(*ELONGATED, map_density=map_density)
    rng = np.random.default_rng(8)
    centre = ELONGATED[0].mean(axis=0)
    for y in centre + rng.uniform(-0.3, 0.3, size=(150, 3)) * [1.0, 0.3, 0.15]:
        assert_agrees(locator, y)


@pytest.mark.parametrize("leaf_size", [1, 3, 16])
def test_leaf_size_never_changes_the_answer(leaf_size):
    locator = FacetLocator(*SPHERE, leaf_size=leaf_size)
    rng = np.random.default_rng(9)
    for y in np.array([0.45, 0.0, 0.25]) + rng.uniform(-0.08, 0.08, size=(150, 3)):
        assert_agrees(locator, y)


def test_far_points_agree_with_brute_force(elongated, fine_sphere):
    # Far away the walk from the map's facet may be long; the tree takes over when it is.
    rng = np.random.default_rng(10)
    for locator in (elongated, fine_sphere):
        centre = locator.vertices.mean(axis=0)
        directions = rng.normal(size=(40, 3))
        for y in centre + 10.0 * directions:
            assert_agrees(locator, y)


# Inputs and outputs of a query from Python (the fast path skips numpy's conversions).


def test_inputs_of_every_kind_give_the_same_answer(sphere):
    y = np.array([0.47, 0.01, 0.26])
    expected = sphere.query(y)
    rows = np.array([[9.0, 9.0, 9.0], y, [9.0, 9.0, 9.0]])
    read_only = y.copy()
    read_only.flags.writeable = False
    for same in (
        list(y),
        tuple(y),
        rows[1],
        np.asfortranarray(rows)[1],
        rows.T[:, 1],
        read_only,
        y.reshape(1, 3)[0],
    ):
        index, signed, closest = sphere.query(same)
        assert index == expected[0] and signed == expected[1]
        np.testing.assert_array_equal(closest, expected[2])
    assert sphere.query(np.array([47, 1, 26]) / 100.0)[0] == expected[0]
    assert sphere.query(np.array([1, 0, 0]))[1] > 0.0  # an integer array
    with pytest.raises(ValueError, match="shape"):
        sphere.query(np.zeros(4))
    with pytest.raises(ValueError, match="shape"):
        sphere.query(np.zeros((3, 1)))
    with pytest.raises(ValueError, match="finite"):
        sphere.query(np.array([0.4, np.inf, 0.2]))


def test_each_query_returns_a_new_closest_point(sphere):
    points = [sphere.query([0.45, 0.0, 0.25 + 0.001 * k])[2] for k in range(600)]
    assert len({id(p) for p in points}) == 600
    for k, closest in enumerate(points):
        np.testing.assert_allclose(closest, sphere.brute_force([0.45, 0.0, 0.25 + 0.001 * k])[2])
        assert closest.shape == (3,) and closest.dtype == np.float64 and closest.flags.writeable


def test_locator_pickles(sphere):
    import pickle

    copy = pickle.loads(pickle.dumps(sphere))
    y = np.array([0.47, 0.01, 0.26])
    assert copy.query(y)[:2] == sphere.query(y)[:2]


def test_polytope_nearest_facet_agrees_with_the_exact_method():
    """`Polytope.nearest_facet` (the locator) against the vectorized exact geometry."""
    from polystab_drake.geometry import Polytope

    polytope = Polytope.sphere([0.15, 0.15, 0.15], 0.05, 1200)
    rng = np.random.default_rng(3)
    directions = rng.normal(size=(200, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    points = 0.15 + directions * rng.uniform(0.0, 0.1, size=(200, 1))
    hint = -1
    for y in points:
        facet, signed, closest = polytope.nearest_facet(y, hint)
        hint = facet
        assert abs(abs(signed) - polytope.distance_to_surface(y)) < 1e-9
        assert (signed > 0) == (not polytope.contains(y))
        assert facet == polytope.nearest_facets(y)[0]
        np.testing.assert_allclose(closest, polytope.closest_point(y), atol=1e-9)
