"""A coverage course over a curved region (docs/painting.md, "Curved regions"): the region
flattened into one chart, the course laid out in it and laid on the part facet by facet."""

import math

import numpy as np
import pytest
from test_arms import needs_arms

import polystab_drake as ps
from polystab_drake import painting
from polystab_drake.painting.chart import ChartError, SurfaceChart

SPHERE = ps.Polytope.sphere([0.15, 0.15, 0.15], 0.05, 12000)
CENTRE = np.array([0.15, 0.15, 0.15])


def Cap(degrees: float) -> np.ndarray:
    """The sphere's facets within `degrees` of the top."""
    cosine = SPHERE.normals @ np.array([0.0, 0.0, 1.0])
    return np.flatnonzero(cosine >= math.cos(math.radians(degrees)) - 1e-12)


def test_a_plane_flattens_exactly_and_a_cap_by_its_curvature():
    # A facet of the box: its chart is the facet itself (no smooth neighbour to add).
    box = ps.Polytope.box([0.0, 0.0, 0.0], [0.1, 0.1, 0.1])
    top = int(np.argmax(box.normals[:, 2]))
    flat = SurfaceChart(box, [top], [1.0, 0.0, 0.0], reach=0.05)
    assert flat.support == [top] and flat.stretch < 1e-12
    # A spherical cap cannot be flattened without stretch: the least stretch grows as its
    # Gaussian curvature times its area, the square of its angle theta; the azimuthal
    # equidistant chart stretches its rim by 1 - sin(theta) / theta ~ theta^2 / 6, and the
    # flattening shares that out (0.14 theta^2 at 10 degrees, 0.16 at 25).
    for degrees in (10.0, 25.0):
        stretch = SurfaceChart(SPHERE, Cap(degrees), [1.0, 0.0, 0.0], reach=0.0).stretch
        assert 0.12 < stretch / math.radians(degrees) ** 2 < 1 / 6


@pytest.fixture(scope="module")
def cap_course():
    return painting.RasterCourse(SPHERE, Cap(25.0), 0.0073, [1.0, 0.0, 0.0], 0.015)


def test_the_course_on_a_cap_is_exact_on_each_facet(cap_course):
    course = cap_course
    assert len(course.passes) == 6 and course.spacing == 0.0073
    assert course.strip.stretch < 0.03
    samples = course.path.Sample()
    # Every point of the course on the part (its facets' planes), and no jump along it.
    assert np.abs(SPHERE.distance_to_surface(samples)).max() < 1e-12
    steps = np.linalg.norm(np.diff(samples, axis=0), axis=1)
    assert steps.max() < 1.2e-3  # 1 mm in the chart (the band around the cap is stretched)
    # On each sample's facet the path's coordinates: on a pass, rho 0 to rounding and
    # varpi growing by the distance travelled (a line maps to a line on every facet);
    # on a turn, rho within the chart's stretch of the turn's radius.
    facets = np.array([SPHERE.nearest_facet(p)[0] for p in samples])
    rho, varpi = [], []
    for point, facet in zip(samples, facets, strict=True):
        Q = SPHERE.tangent_bases[facet]
        coordinates = course.path.PieceOnFacet(facet).Evaluate(Q @ point, Q)
        rho.append(coordinates.transversal_error)
        varpi.append(coordinates.arc_length)
    rho, varpi = np.abs(rho), np.array(varpi)
    arcs = np.concatenate([[0.0], np.cumsum(steps)])
    on_pass = course.OnStraight(arcs, 1e-4)
    assert rho[on_pass].max() < 1e-12
    assert rho[~on_pass].max() < course.strip.stretch * course.spacing / 2
    same = on_pass[1:] & on_pass[:-1] & (facets[1:] == facets[:-1])
    assert same.sum() > 50
    np.testing.assert_allclose(np.diff(varpi)[same], steps[same], atol=1e-12)
    # The passes on the part one spacing apart, to the chart's stretch: from the middle of
    # each pass to the pass before it (its samples 1 mm apart: 0.2 % more, at most).
    passes = [samples[(arcs >= a) & (arcs <= a + n)] for a, n in course.straights[:-1]]
    gaps = [
        np.linalg.norm(previous - here[len(here) // 2], axis=1).min()
        for previous, here in zip(passes[:-1], passes[1:], strict=True)
    ]
    np.testing.assert_allclose(gaps, course.spacing, rtol=course.strip.stretch + 0.003)


def test_regions_that_do_not_flatten_are_named():
    box = ps.Polytope.box([0.05, 0.05, 0.05], [0.25, 0.25, 0.25])
    # The cube's corner: neither side by side nor curved (its ridges are sharp).
    with pytest.raises(painting.coverage.CourseError, match=r"turns by 90\.0 degrees"):
        painting.RasterCourse(box, [1, 3, 5], 0.018, [1.0, 0.0, 0.0], 0.015)
    # Half the sphere: too curved for one chart.
    with pytest.raises(painting.coverage.CourseError, match=r"too curved .* stretched by"):
        painting.RasterCourse(SPHERE, Cap(60.0), 0.0073, [1.0, 0.0, 0.0], 0.015)
    with pytest.raises(ChartError, match="not connected"):
        SurfaceChart(SPHERE, [int(Cap(5.0)[0]), int(np.argmin(SPHERE.normals[:, 2]))],
                     [1.0, 0.0, 0.0], reach=0.0)  # fmt: skip


@pytest.fixture(scope="module")
def cap_run(diagrams_dir):
    return ps.simulate(ps.LoadScenario(filename=diagrams_dir / "ur5_sphere_cap_paint.yaml"))


@needs_arms
def test_ur5_sphere_cap_paint_meets_its_targets(cap_run):
    log = cap_run
    scenario = log.resolved_scenario
    course = log.paint.course
    assert len(course.passes) == 6 and len(course.facets) == 561
    # The coat on the cap: >= 99 % at >= 90 % of the mean, CV <= 10 % (2.6 %), the mean
    # flow / (v s) to 2 % (the chart's stretch spreads the passes by up to 2.5 %).
    expected = scenario.spray.flow / (scenario.tangential.speed * course.spacing)
    assert log.paint.MeanThickness() == pytest.approx(expected, rel=0.02)
    assert log.coverage(0.9) >= 0.99
    assert log.thickness_cv <= 0.05
    gate = painting.CourseGate(course, log.path_state) > 0
    # While the gun is open: the tool point within 0.5 mm of the sphere (no standoff), the
    # nozzle within 1 degree of the sphere's true normal (0.02), the speed on the passes 1 cm
    # from the turns within 2 % (95 % of the samples; 0.6 %).
    outward = log.end_effector - CENTRE
    distance = np.linalg.norm(outward, axis=1) - 0.05
    assert np.abs(distance[gate]).max() < 5e-4
    outward /= np.linalg.norm(outward, axis=1, keepdims=True)
    cosine = np.clip(-np.einsum("ij,ij->i", log.tool_axis, outward), -1.0, 1.0)
    assert np.degrees(np.arccos(cosine))[gate].max() < 1.0
    straight = course.OnStraight(log.path_state[:, 2], 0.01) & gate
    speed = np.linalg.norm(log.end_effector_velocity[straight], axis=1)
    error = np.abs(speed / scenario.tangential.speed - 1)
    assert np.percentile(error, 95) < 0.02 and error.max() < 0.03
