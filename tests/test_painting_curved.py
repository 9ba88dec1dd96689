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
    # on a turn, rho 2e-6 m at most (each facet's piece the osculating circle of the
    # turn's image, exact at its anchor on the facet).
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
    assert rho[~on_pass].max() < 1e-5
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
    # The distance to the course (the metrics' PathDistances, through its points on the
    # part) is the path-following law's own eps1 with the height over the part: to the sag
    # of its 1 mm chords over the turns (3.65 mm: 34 um), but for 1 % of the samples, where
    # the selector keeps a facet the tool has left and eps1 is that facet's (0.09 mm).
    from polystab_drake.metrics import PathDistances

    distance_to_path = PathDistances(log.path, log.end_effector)[gate]
    height = log.polytope.distance_to_surface(log.end_effector[gate])
    difference = np.abs(distance_to_path - np.hypot(log.path_state[gate, 0], height))
    assert np.percentile(difference, 98) < 3.5e-5 and difference.max() < 1e-4
    straight = course.OnStraight(log.path_state[:, 2], 0.01) & gate
    speed = np.linalg.norm(log.end_effector_velocity[straight], axis=1)
    error = np.abs(speed / scenario.tangential.speed - 1)
    assert np.percentile(error, 95) < 0.02 and error.max() < 0.03


# --- the spiral -----------------------------------------------------------------------------
def _RingGaps(course, samples):
    """From each point of the course's samples to the nearest sample of another ring
    (samples more than 1.5 spacings of arc away along the course), on the part."""
    arcs = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(samples, axis=0), axis=1))])
    gaps = []
    for k in range(0, len(samples), 7):
        away = np.abs(arcs - arcs[k]) > 1.5 * course.spacing
        away &= np.abs(arcs - arcs[k]) < course.path.length - 1.5 * course.spacing
        gaps.append(np.linalg.norm(samples[away] - samples[k], axis=1).min())
    return np.array(gaps)


def test_a_spiral_on_a_facet_is_a_closed_smooth_double_spiral():
    box = ps.Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2])
    top = int(np.argmax(box.normals[:, 2]))
    course = painting.coverage.SpiralCourse(box, top, 0.006, [1.0, 0.0, 0.0], 0.015)
    # On a plane the chart is the facet: every half circle exact, rho 0 along the course.
    samples = course.path.Sample()
    Q = box.tangent_bases[top]
    piece = course.path.PieceOnFacet(top)
    rho = [piece.Evaluate(Q @ p, Q).transversal_error for p in samples]
    assert np.abs(rho).max() < 1e-12
    # Closed (the last sample 1 mm from the first), inside the facet less the clearance,
    # and its rings one spacing apart (the gap to the nearest other ring, everywhere).
    assert np.linalg.norm(samples[-1] - samples[0]) < 1.1e-3
    assert np.all(np.abs(samples[:, :2] - 0.15).max(axis=1) <= 0.05 - 0.015 + 1e-12)
    # (all but near the turn beyond the outermost ring, where the gap grows to 1.5 s).
    gaps = _RingGaps(course, samples)
    np.testing.assert_allclose(np.percentile(gaps, [5, 90]), 0.006, atol=2e-5)
    assert gaps.max() < 1.5 * 0.006 + 1e-4
    # The metrics' distance to a course: exact to its lines and arcs (a raster's pieces),
    # to 1 mm chords through its points on the part when it has them (the spiral's: the sag
    # of a chord over the innermost half circle, s / 2 = 3 mm: 42 um).
    from polystab_drake.metrics import PathDistances

    raster = painting.RasterCourse(box, top, 0.006, [1.0, 0.0, 0.0], 0.015)
    assert PathDistances(raster.path, raster.path.Sample()).max() < 1e-12
    assert PathDistances(course.path, piece.Sample()).max() < 1e-3**2 / (8 * 0.003)
    # The whole loop painted, from two half circles before its end.
    assert course.raster_length == course.path.length and course.straights == ()
    with pytest.raises(painting.coverage.CourseError, match="too small for a spiral"):
        painting.coverage.SpiralCourse(box, top, 0.02, [1.0, 0.0, 0.0], 0.015)


def test_the_spiral_over_the_cap_leaves_the_coat_its_geometry_predicts():
    # The cap of ur5_sphere_cap_paint, sprayed along its two courses by an ideal tool (on
    # the course at the set speed, the nozzle along the sphere's normal): the raster's
    # coat is even (CV 2.6 %), the spiral's is not (9.3 %, 90 % coverage): about each of
    # its two centres a half circle of radius s / 2 is the only pass, and the point at its
    # centre is within the footprint of all of it.
    from polystab_drake.painting.run import CellSize

    spray = ps.LoadScenario(filename="ur5_sphere_cap_paint").spray
    model = painting.MakeSprayModel(spray)
    grid = painting.MakePaintGrid(SPHERE, CellSize(spray))
    coats = {}
    for name, make in [
        ("raster", painting.RasterCourse),
        ("spiral", lambda *a: painting.coverage.SpiralCourse(*a[:4], 0.015)),
    ]:
        course = make(SPHERE, Cap(25.0), 0.0073, [1.0, 0.0, 0.0], 0.015)
        coarse = course.path.Sample()
        points = np.vstack(
            [
                np.linspace(a, b, 10, endpoint=False)
                for a, b in zip(coarse[:-1], coarse[1:], strict=True)
            ]
        )
        steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
        seconds = np.append(steps, steps[-1]) / 0.03
        axes = CENTRE - points
        axes /= np.linalg.norm(axes, axis=1, keepdims=True)
        facets = np.array([SPHERE.nearest_facet(p)[0] for p in points])
        thickness = painting.ComputeThickness(
            grid, SPHERE, model, points, axes, facets, seconds, model.reference_distance
        )
        region = painting.RegionCells(SPHERE, grid, np.array(course.facets), course.spacing)
        weights, coat = grid.areas[region], thickness[region]
        mean = np.average(coat, weights=weights)
        cv = math.sqrt(np.average((coat - mean) ** 2, weights=weights)) / mean
        covered = weights[coat >= 0.9 * mean].sum() / weights.sum()
        coats[name] = (mean, cv, covered)
    expected = spray.flow / (0.03 * 0.0073)
    assert coats["raster"][0] == pytest.approx(expected, rel=0.02)
    assert coats["raster"][1] < 0.04 and coats["raster"][2] > 0.99
    assert coats["spiral"][0] == pytest.approx(expected, rel=0.02)
    assert 0.07 < coats["spiral"][1] < 0.12 and coats["spiral"][2] < 0.95
