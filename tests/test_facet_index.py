"""The facet index (`Polytope.locator`) against brute force: every query and its array form.

The reference here is independent of the index's kernels: numpy point-to-polygon distances
over every facet (project onto the plane; inside every edge, the plane's distance; otherwise
the nearest edge segment). Points are drawn near vertices and ridges (at scales from 1e-9 to
1e-2 of the part), inside and outside, and scattered; parts from 6 to 100 000 facets.
"""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from polystab_drake.geometry import Polytope, PolytopeError
from polystab_drake.geometry.locator import TIE_TOLERANCE

AGREEMENT = 1e-9


class Reference:
    """Brute-force answers for one polytope (numpy, every facet)."""

    def __init__(self, polytope: Polytope):
        self.polytope = polytope
        degrees = [len(polytope.facet_vertices(i)) for i in range(polytope.num_facets)]
        width = max(degrees)
        slot = np.arange(width)
        loops = np.array(
            [
                np.resize(polytope.facet_vertices(i), width)  # repeats the loop: same edges
                for i in range(polytope.num_facets)
            ]
        )
        self.valid = slot[None, :] < np.array(degrees)[:, None]
        self.start = polytope.vertices[loops]
        following = polytope.vertices[np.roll(loops, -1, axis=1)]
        for i, degree in enumerate(degrees):  # the last real edge closes the loop
            following[i, degree - 1] = self.start[i, 0]
        self.edge = following - self.start
        # Counter-clockwise seen from outside: normal x edge points into the polygon.
        self.inward = np.cross(polytope.normals[:, None, :], self.edge)

    def distances(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(d_i(y), a_i y + b_i, closest point of each facet polygon)."""
        polytope = self.polytope
        plane = polytope.normals @ y + polytope.offsets
        foot = y - plane[:, None] * polytope.normals
        side = np.einsum("mkj,mkj->mk", foot[:, None, :] - self.start, self.inward)
        inside = np.all((side >= 0.0) | ~self.valid, axis=1)
        length_squared = np.einsum("mkj,mkj->mk", self.edge, self.edge)
        along = np.einsum("mkj,mkj->mk", y - self.start, self.edge) / length_squared
        along = np.clip(along, 0.0, 1.0)
        points = self.start + along[..., None] * self.edge
        squared = np.einsum("mkj,mkj->mk", y - points, y - points)
        squared[~self.valid] = np.inf
        nearest_edge = np.argmin(squared, axis=1)
        rows = np.arange(len(plane))
        distance = np.where(inside, np.abs(plane), np.sqrt(squared[rows, nearest_edge]))
        closest = np.where(inside[:, None], foot, points[rows, nearest_edge])
        return distance, plane, closest

    def nearest(self, y):
        distance, plane, closest = self.distances(y)
        smallest = distance.min()
        index = int(np.flatnonzero(distance <= smallest + TIE_TOLERANCE)[0])
        signed = smallest if plane.max() > 0.0 else -smallest
        return index, signed, closest[index], distance


def assert_same_set(found, distance, threshold):
    """found == {i : distance_i <= threshold}, up to facets within round-off of it."""
    expected = set(np.flatnonzero(distance <= threshold).tolist())
    differ = expected.symmetric_difference(np.asarray(found).tolist())
    assert all(abs(distance[i] - threshold) <= 1e-12 for i in differ), (differ, threshold)
    assert list(found) == sorted(found)


SHAPES = {}


def shape(name: str) -> tuple[Polytope, Reference]:
    if name not in SHAPES:
        if name == "cube":
            polytope = Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2])
        elif name == "prism":  # hexagons and quads
            angles = np.arange(6) * np.pi / 3.0
            ring = np.column_stack((0.04 * np.cos(angles), 0.04 * np.sin(angles)))
            points = np.vstack([np.column_stack((ring, np.full(6, z))) for z in (0.0, 0.03)])
            polytope = Polytope.from_vertices(points)
        elif name == "slab":  # a thin rotated slab: small dihedral angles, sliver facets
            rng = np.random.default_rng(4)
            points = rng.uniform(-1.0, 1.0, (60, 3)) * [0.1, 0.06, 0.005]
            polytope = Polytope.from_vertices(points @ np.linalg.qr(rng.normal(size=(3, 3)))[0])
        else:
            polytope = Polytope.sphere([0.45, 0.0, 0.25], 0.05, int(name))
        SHAPES[name] = (polytope, Reference(polytope))
    return SHAPES[name]


def sample_points(polytope: Polytope, seed: int, count: int = 12) -> np.ndarray:
    """Near vertices, near ridges (at scales 1e-9 to 1e-2 of the part), inside and outside,
    and scattered in a box three times the part's size."""
    rng = np.random.default_rng(seed)
    size = float(np.linalg.norm(np.ptp(polytope.vertices, axis=0)))
    center = polytope.vertices.mean(axis=0)
    points = []
    for k in range(count):
        kind = k % 4
        scale = size * 10.0 ** rng.uniform(-9, -2)
        if kind == 0:
            base = polytope.vertices[rng.integers(len(polytope.vertices))]
        elif kind == 1:
            ends = polytope.vertices[polytope.ridges[rng.integers(len(polytope.ridges))]]
            base = ends[0] + rng.uniform() * (ends[1] - ends[0])
        elif kind == 2:  # deep inside
            base = center + (polytope.vertices[rng.integers(len(polytope.vertices))] - center) * (
                rng.uniform(0.0, 0.95)
            )
            scale = 0.0
        else:
            base = center + rng.uniform(-1.5, 1.5, 3) * size
            scale = 0.0
        points.append(base + scale * rng.normal(size=3))
    return np.array(points)


NAMES = st.sampled_from(["cube", "prism", "slab", "100", "1200", "12000"])


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(name=NAMES, seed=st.integers(0, 2**32 - 1), relative=st.sampled_from([0.0, 1e-6, 0.05]))
def test_every_query_agrees_with_brute_force(name, seed, relative):
    polytope, reference = shape(name)
    size = float(np.linalg.norm(np.ptp(polytope.vertices, axis=0)))
    tolerance = relative * size
    points = sample_points(polytope, seed)
    for y in points:
        index, signed, closest, distance = reference.nearest(y)
        found_index, found_signed, found_closest = polytope.nearest_facet(y)
        assert found_index == index
        assert abs(found_signed - signed) <= AGREEMENT
        assert np.linalg.norm(found_closest - closest) <= AGREEMENT
        assert abs(polytope.distance_to_surface(y) - abs(signed)) <= AGREEMENT
        assert np.linalg.norm(polytope.closest_point(y) - closest) <= AGREEMENT
        nearest = polytope.nearest_facets(y, tolerance)
        assert_same_set(nearest, distance, distance.min() + tolerance + TIE_TOLERANCE)
        if tolerance == 0.0:  # the first of the nearest is nearest_facet's
            assert nearest[0] == index or abs(distance[nearest[0]] - distance[index]) <= 1e-12
        radius = abs(signed) + tolerance
        assert_same_set(polytope.facets_within(y, radius), distance, radius)
        plane = polytope.normals @ y + polytope.offsets
        for margin in (0.0, tolerance):
            if abs(plane.max() - margin) > 1e-12:
                assert polytope.contains(y, margin) == bool(plane.max() <= margin)
    # The array forms answer as the single points do.
    np.testing.assert_allclose(
        polytope.distance_to_surface(points),
        [polytope.distance_to_surface(y) for y in points],
        rtol=0,
        atol=1e-15,
    )
    np.testing.assert_allclose(
        polytope.closest_point(points), [polytope.closest_point(y) for y in points], atol=1e-15
    )
    for single, many in zip(
        [polytope.nearest_facets(y, tolerance) for y in points],
        polytope.nearest_facets(points, tolerance),
        strict=True,
    ):
        np.testing.assert_array_equal(single, many)
    for single, many in zip(
        [polytope.facets_within(y, tolerance) for y in points],
        polytope.facets_within(points, tolerance),
        strict=True,
    ):
        np.testing.assert_array_equal(single, many)
    assert polytope.contains(points, tolerance).tolist() == [
        polytope.contains(y, tolerance) for y in points
    ]
    indices, signed, closest = polytope.locator.query_many(points)
    for k, y in enumerate(points):
        assert (indices[k], signed[k]) == polytope.nearest_facet(y)[:2]


@pytest.fixture(scope="module")
def large():
    return shape("100000")


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1))
def test_a_100000_facet_part_agrees_with_brute_force(large, seed):
    polytope, reference = large
    for y in sample_points(polytope, seed, count=8):
        index, signed, closest, distance = reference.nearest(y)
        assert polytope.nearest_facet(y)[0] == index
        assert abs(polytope.nearest_facet(y)[1] - signed) <= AGREEMENT
        assert np.linalg.norm(polytope.closest_point(y) - closest) <= AGREEMENT
        assert_same_set(
            polytope.nearest_facets(y, 1e-3), distance, distance.min() + 1e-3 + TIE_TOLERANCE
        )
        assert_same_set(polytope.facets_within(y, 0.01), distance, 0.01)


def test_a_trajectory_of_points_agrees_with_single_queries():
    """Rows close to each other are seeded with the previous answer: same answers."""
    polytope, _ = shape("12000")
    t = np.linspace(0.0, 3.0, 3000)
    path = np.array([0.45, 0.0, 0.25]) + (0.05 + 0.01 * np.sin(5 * t))[:, None] * np.stack(
        [np.cos(t), np.sin(t), 0.3 * np.ones_like(t)], axis=1
    ) / np.sqrt(1.09)
    indices, signed, _ = polytope.locator.query_many(path)
    for k in range(0, len(path), 37):
        assert (indices[k], signed[k]) == polytope.nearest_facet(path[k])[:2]


def test_edge_cases():
    polytope, _ = shape("cube")
    # Ties go to the lowest index: the corner (0.1, 0.1, 0.1) is on facets 0, 2 and 4.
    corner = np.array([0.1, 0.1, 0.1])
    assert polytope.nearest_facet(corner)[0] == 0
    assert polytope.nearest_facets(corner).tolist() == [0, 2, 4]
    assert polytope.nearest_facets(corner - 1e-3).tolist() == [0, 2, 4]
    with pytest.raises(PolytopeError, match="NaN"):
        polytope.nearest_facet(np.array([np.nan, 0.1, 0.1]))
    with pytest.raises(PolytopeError, match="NaN"):
        polytope.nearest_facets(np.array([np.nan, 0.1, 0.1]), 0.01)
    with pytest.raises(PolytopeError, match="NaN"):
        polytope.contains(np.array([0.1, np.inf, 0.1]))
    with pytest.raises(PolytopeError, match="hint"):
        polytope.nearest_facet(corner, 6)
    with pytest.raises(PolytopeError, match="hint"):
        polytope.nearest_facet(corner, -2)
    with pytest.raises(PolytopeError, match="hint"):
        polytope.locator.query_many(corner[None], 6)
    with pytest.raises(PolytopeError, match="hint"):
        polytope.nearest_facet(corner, 2.0)
    assert polytope.nearest_facet(corner, np.int64(3))[0] == 0
    with pytest.raises(PolytopeError, match="radius"):
        polytope.facets_within(corner, -1.0)
    with pytest.raises(PolytopeError, match="tolerance"):
        polytope.contains(corner, np.nan)
    assert polytope.nearest_facet(corner, 5)[0] == 0  # a valid hint changes nothing
    assert polytope.facets_within(corner + [0.05, 0.05, 0.05], 0.0).tolist() == []
    assert polytope.facets_within(corner + [0.05, 0.05, 0.05], 0.06).tolist() == list(range(6))
    assert polytope.contains(corner) and not polytope.contains(corner - 1e-12)
    assert polytope.contains(corner - 5e-4, 1e-3) and not polytope.contains(corner - 2e-3, 1e-3)
