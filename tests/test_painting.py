"""Painting (docs/painting.md): the paint grid, the deposit the spray leaves, and what it is
judged by.

Numbers the model predicts: a static spray normal to a face leaves the footprint itself
(peak beta / (pi R^2) per unit flow and time, the whole flow on the part); twice as far, a
footprint twice as wide and a quarter as high; tilted by theta, cos(theta) at its centre;
a straight pass at speed v leaves flow / v times the footprint's line integral.
"""

import dataclasses as dc
import math

import numpy as np
import pytest

import polystab_drake as ps
from polystab_drake import painting, scenarios
from polystab_drake.painting import _kernels

CUBE = ps.Polytope.box([0.0, 0.0, 0.0], [0.1, 0.1, 0.1])
TOP = int(np.argmax(CUBE.normals[:, 2]))
GRID = painting.MakePaintGrid(CUBE, 0.001)
BETA = painting.SprayModel(_kernels.BETA, 0.02, 2.0, 1.0e-6, 0.1)
CENTRE = np.array([0.05, 0.05, 0.1])
DOWN = np.array([0.0, 0.0, -1.0])


def Static(spray, point, axis, behind, seconds=1.0, samples=10):
    """The thickness of a spray held still for `seconds`."""
    return painting.ComputeThickness(
        GRID, CUBE, spray, np.tile(point, (samples, 1)), np.tile(axis, (samples, 1)),
        np.full(samples, TOP), np.full(samples, seconds / samples), behind,
    )  # fmt: skip


def AtCentre(thickness, point=CENTRE):
    return thickness[np.argmin(np.linalg.norm(GRID.centers - point, axis=1))]


def test_the_grid_tiles_every_facet_with_small_cells():
    assert GRID.areas.sum() == pytest.approx(0.06, rel=1e-12)
    np.testing.assert_allclose(np.bincount(GRID.facets, GRID.areas), CUBE.facet_areas, rtol=1e-12)
    edges = np.linalg.norm(GRID.triangles - np.roll(GRID.triangles, 1, axis=1), axis=2)
    assert edges.max() <= 0.001 + 1e-12
    # Every centre lies on its facet's plane.
    planes = np.einsum("ij,ij->i", CUBE.normals[GRID.facets], GRID.centers)
    np.testing.assert_allclose(planes + CUBE.offsets[GRID.facets], 0.0, atol=1e-12)


def test_a_static_normal_spray_leaves_the_footprint_and_the_whole_flow():
    thickness = Static(BETA, CENTRE, DOWN, behind=0.1)
    assert np.sum(thickness * GRID.areas) == pytest.approx(1.0e-6, rel=1e-4)
    assert AtCentre(thickness) == pytest.approx(1.0e-6 * 2 / (math.pi * 0.02**2), rel=2e-3)
    # Half the radius out: (1 - 1/4) of the peak (the parabola).
    assert AtCentre(thickness, CENTRE + [0.01, 0, 0]) == pytest.approx(
        0.75 * AtCentre(thickness), rel=2e-2
    )
    assert np.all(thickness[GRID.facets != TOP] == 0.0)  # the sides are outside the cone


def test_twice_as_far_the_footprint_is_twice_as_wide_and_a_quarter_as_high():
    near = Static(BETA, CENTRE, DOWN, behind=0.05)
    far = Static(BETA, CENTRE, DOWN, behind=0.1)
    near_model = dc.replace(BETA, reference_distance=0.05)
    near = Static(near_model, CENTRE, DOWN, behind=0.05)
    far = Static(near_model, CENTRE, DOWN, behind=0.1)
    assert AtCentre(far) == pytest.approx(AtCentre(near) / 4, rel=3e-3)
    radius = lambda t: np.max(np.linalg.norm(GRID.centers[t > 0] - CENTRE, axis=1))  # noqa: E731
    assert radius(far) == pytest.approx(2 * radius(near), abs=0.002)
    assert np.sum(far * GRID.areas) == pytest.approx(1.0e-6, rel=1e-3)


def test_a_tilted_spray_leaves_cos_theta_at_its_centre_and_the_whole_flow():
    theta = math.radians(30.0)
    axis = np.array([math.sin(theta), 0.0, -math.cos(theta)])
    thickness = Static(BETA, CENTRE, axis, behind=0.1)
    peak = 1.0e-6 * 2 / (math.pi * 0.02**2)
    # (the nearest cell is up to 0.5 mm off the centre, where h varies by tan(theta))
    assert AtCentre(thickness) == pytest.approx(peak * math.cos(theta), rel=1e-2)
    assert np.sum(thickness * GRID.areas) == pytest.approx(1.0e-6, rel=1e-3)


def test_a_gaussian_keeps_the_flow_and_its_peak():
    gaussian = painting.SprayModel(_kernels.GAUSSIAN, 0.005, 0.0, 1.0e-6, 0.1)
    thickness = Static(gaussian, CENTRE, DOWN, behind=0.1)
    assert np.sum(thickness * GRID.areas) == pytest.approx(1.0e-6, rel=1e-3)
    mass = 1 - math.exp(-8)
    assert AtCentre(thickness) == pytest.approx(1e-6 / (2 * math.pi * 0.005**2 * mass), rel=1e-2)


def test_nothing_lands_behind_the_nozzle_or_on_faces_turned_away():
    assert np.all(Static(BETA, CENTRE, -DOWN, behind=0.1) == 0.0)  # sprayed up, away
    # From beside the +x face, pointing at it: only that face is painted.
    side = int(np.argmax(CUBE.normals[:, 0]))
    thickness = painting.ComputeThickness(
        GRID, CUBE, BETA, np.tile([0.1, 0.05, 0.05], (5, 1)), np.tile([-1.0, 0, 0], (5, 1)),
        np.full(5, side), np.full(5, 0.2), 0.1,
    )  # fmt: skip
    assert set(np.unique(GRID.facets[thickness > 0])) == {side}


def test_a_straight_pass_leaves_flow_over_speed_times_the_line_integral():
    speed, samples = 0.02, 400
    time = np.arange(samples) * 0.01  # 8 cm from x = 0.01 to 0.09
    points = np.stack([0.01 + speed * time, np.full(samples, 0.05), np.full(samples, 0.1)], 1)
    seconds = painting.SampleWeights(time, 0.0, math.inf)
    thickness = painting.ComputeThickness(
        GRID, CUBE, BETA, points, np.tile(DOWN, (samples, 1)), np.full(samples, TOP), seconds, 0.1
    )
    # On the line, away from its ends: flow / v * integral of f along x = 8 / (3 pi R).
    expected = 1.0e-6 / speed * 8 / (3 * math.pi * 0.02)
    assert AtCentre(thickness, [0.05, 0.05, 0.1]) == pytest.approx(expected, rel=5e-3)
    # Half the radius across: the integral of the parabola at y, (1 - y^2/R^2)^(3/2).
    assert AtCentre(thickness, [0.05, 0.06, 0.1]) == pytest.approx(expected * 0.75**1.5, rel=2e-2)


def test_sample_weights_are_the_trapezoid_clipped_to_the_gun():
    weights = painting.SampleWeights(np.arange(5) * 0.1, 0.1, 0.3)
    np.testing.assert_allclose(weights, [0.0, 0.05, 0.1, 0.05, 0.0], atol=1e-15)
    np.testing.assert_allclose(
        painting.SampleWeights(np.arange(5) * 0.1, 0.0, math.inf), [0.05, 0.1, 0.1, 0.1, 0.05]
    )


def test_the_region_interior_keeps_one_border_from_its_free_edges():
    interior = painting.RegionCells(CUBE, GRID, [TOP], 0.01)
    centres = GRID.centers[interior]
    assert np.all(GRID.facets[interior] == TOP)
    assert centres[:, :2].min() >= 0.01 - 1e-3 and centres[:, :2].max() <= 0.09 + 1e-3
    assert GRID.areas[interior].sum() == pytest.approx(0.08**2, rel=0.05)
    # The whole closed part has no border.
    assert painting.RegionCells(CUBE, GRID, range(6), 0.01).all()


def test_statistics_of_a_uniform_coat():
    thickness = np.where(GRID.facets == TOP, 2e-6, 0.0)
    region = GRID.facets == TOP
    deposit = painting.Deposit(GRID, thickness, 0.01**2 * 2e-6 * 100, region, np.array([TOP]))
    assert deposit.Coverage(0.9) == 1.0
    assert deposit.ThicknessCV() == pytest.approx(0.0, abs=1e-12)
    assert deposit.MeanThickness() == pytest.approx(2e-6)
    assert deposit.overspray_fraction == pytest.approx(0.0, abs=1e-12)


# --- through the scenario and the log ---------------------------------------------------------
def test_spray_config_errors_name_the_key(diagrams_dir):
    base = ps.LoadScenario(filename=diagrams_dir / "plane_point.yaml")
    for spray, key in [
        (scenarios.Spray(flow=0.0), "spray.flow"),
        (scenarios.Spray(footprint=scenarios.Beta(radius=-1.0)), "spray.footprint.radius"),
        (scenarios.Spray(footprint=scenarios.Beta(beta=0.5)), "spray.footprint.beta"),
        (scenarios.Spray(footprint=scenarios.Gaussian(sigma=0)), "spray.footprint.sigma"),
        (scenarios.Spray(start_time=2.0, end_time=1.0), "spray.end_time"),
        (scenarios.Spray(cell_size=0.0), "spray.cell_size"),
    ]:
        with pytest.raises(scenarios.ScenarioError, match=key.replace(".", r"\.")):
            scenarios.ValidateScenario(dc.replace(base, spray=spray))


def test_spray_loads_from_yaml(diagrams_dir):
    scenario = ps.LoadScenario(
        filename=diagrams_dir / "plane_point.yaml",
        data="spray: {footprint: !Gaussian {sigma: 0.004}, flow: 2.0e-6, distance: 0.05}",
    )
    assert scenario.spray == scenarios.Spray(scenarios.Gaussian(0.004), 2e-6, 0.05)


def test_a_run_with_a_spray_reports_its_paint(diagrams_dir):
    scenario = ps.LoadScenario(filename=diagrams_dir / "plane_point.yaml")
    assert ps.simulate(dc.replace(scenario, duration=0.05)).thickness is None
    spray = scenarios.Spray(
        footprint=scenarios.Beta(radius=0.1), flow=1e-6, distance=0.2, start_time=2.0,
        cell_size=0.02,  # the plane is a 2 m box: coarse cells
    )  # fmt: skip
    log = ps.simulate(dc.replace(scenario, duration=3.0, spray=spray))
    assert log.thickness.shape == (log.paint.grid.num_cells,)
    # The gun was open for the last second, the arm on the plane (y = -0.1), nearly still:
    # a one-second footprint, all of it on the plane's facet.
    assert log.paint.sprayed_volume == pytest.approx(1e-6, rel=1e-9)
    assert log.paint.deposited_volume == pytest.approx(1e-6, rel=5e-3)  # 2 cm cells
    assert log.overspray_fraction == pytest.approx(0.0, abs=5e-3)
    assert 0.0 < log.coverage(0.9) < 1.0 and log.thickness_cv > 0


# --- the pass spacing -----------------------------------------------------------------------
def test_a_pass_profile_is_the_footprints_line_integral():
    # The parabola (beta 2): g(y) = 8 / (3 pi R) (1 - y^2 / R^2)^(3/2).
    offsets = np.array([0.0, 0.01, 0.015])
    expected = 8 / (3 * math.pi * 0.02) * (1 - (offsets / 0.02) ** 2) ** 1.5
    np.testing.assert_allclose(painting.PassProfile(BETA, offsets), expected, rtol=1e-3)


def test_the_spacing_is_the_widest_local_minimum_of_the_predicted_variation():
    beta_15 = painting.SprayModel(_kernels.BETA, 0.01, 1.5, 1.0e-6, 0.05)
    beta_2 = dc.replace(beta_15, shape=2.0)
    # beta 1.5, whose pass profile is the parabola 1 - y^2/R^2: overlap 30 % (the literature's).
    spacing = painting.OptimalSpacing(beta_15)
    assert 1 - spacing / 0.02 == pytest.approx(0.30, abs=0.01)
    assert painting.PredictedCV(beta_15, spacing) == pytest.approx(0.053, abs=0.002)
    # beta 2 (a parabolic footprint): overlap 39 %, CV 2.7 %.
    spacing = painting.OptimalSpacing(beta_2)
    assert 1 - spacing / 0.02 == pytest.approx(0.392, abs=0.01)
    assert painting.PredictedCV(beta_2, spacing) == pytest.approx(0.027, abs=0.002)
    for offset in (-0.001, 0.001):  # a local minimum
        assert painting.PredictedCV(beta_2, spacing + offset) > painting.PredictedCV(
            beta_2, spacing
        )
    # A Gaussian has none: the widest spacing within 1 %, about 2 sigma.
    gaussian = painting.SprayModel(_kernels.GAUSSIAN, 0.004, 0.0, 1.0e-6, 0.05)
    assert painting.OptimalSpacing(gaussian) == pytest.approx(0.008, rel=0.02)


def test_straight_passes_at_that_spacing_leave_the_predicted_variation():
    # Passes across the cube's top at the beta-2 spacing, each overrunning the face by more
    # than the footprint, at 5 cm/s: the interior's CV is the 1-D prediction.
    spray = painting.SprayModel(_kernels.BETA, 0.01, 2.0, 1.0e-6, 0.05)
    spacing = painting.OptimalSpacing(spray)
    speed, period = 0.05, 0.002
    rows = np.arange(-0.02, 0.12 + spacing, spacing)
    x = np.arange(-0.015, 0.115, speed * period)
    points = np.concatenate(
        [np.stack([x, np.full_like(x, y), np.full_like(x, 0.1)], 1) for y in rows]
    )
    samples = len(points)
    thickness = painting.ComputeThickness(
        GRID, CUBE, spray, points, np.tile(DOWN, (samples, 1)), np.full(samples, TOP),
        np.full(samples, period), 0.05,
    )  # fmt: skip
    region = painting.RegionCells(CUBE, GRID, [TOP], 0.02)
    deposit = painting.Deposit(GRID, thickness, 0.0, region, np.array([TOP]))
    predicted = painting.PredictedCV(spray, spacing)
    assert deposit.ThicknessCV() == pytest.approx(predicted, abs=0.005)
    assert deposit.MeanThickness() == pytest.approx(1.0e-6 / speed / spacing, rel=0.01)
    assert deposit.Coverage(0.9) >= 0.99


# --- the coverage course ----------------------------------------------------------------------
BOX = ps.Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2])
BOX_TOP = int(np.argmax(BOX.normals[:, 2]))


def test_the_course_is_a_closed_smooth_loop_on_the_facet():
    course = painting.RasterCourse(BOX, BOX_TOP, 0.006, [1.0, 0.0, 0.0], 0.015)
    assert len(course.passes) % 2 == 0 and len(course.passes) == 12
    assert course.spacing == pytest.approx(0.006)
    np.testing.assert_allclose(np.diff(course.passes[:, 0, 1]), 0.006, atol=1e-12)
    piece = course.path.pieces[0]
    Q = BOX.tangent_bases[BOX_TOP]
    points = piece.Sample()
    assert points[:, :2].min() >= 0.1 + 0.015 - 1e-12 and points[:, :2].max() <= 0.2 - 0.015
    coordinates = [piece.Evaluate(Q @ p, Q) for p in points]
    assert max(abs(c.transversal_error) for c in coordinates) < 1e-12  # every point on it
    arcs = np.array([c.arc_length for c in coordinates])
    assert np.all(np.diff(arcs[:-1]) >= 0)  # the arc coordinate runs forward (joints twice)
    assert arcs[-2] == pytest.approx(course.path.length, abs=2e-3)
    assert arcs[-1] == pytest.approx(0.0, abs=1e-12)  # and closes (L = 0)
    # Tangent where elements meet: no corner in the travel direction (the turns are smooth).
    directions = [c.arc_length_gradient for c in coordinates]
    turn = [
        math.degrees(math.acos(np.clip(a @ b, -1, 1)))
        for a, b in zip(directions[:-1], directions[1:], strict=True)
    ]
    assert max(turn) <= 10.0 + 1e-6  # the arcs' sampling step


def test_the_course_coordinates_have_their_derivatives():
    course = painting.RasterCourse(BOX, BOX_TOP, 0.006, [1.0, 0.0, 0.0], 0.015)
    piece = course.path.pieces[0]
    Q = BOX.tangent_bases[BOX_TOP]
    step = 1e-7
    for point in piece.Sample()[::7]:
        eta = Q @ point + np.array([3e-4, -2e-4])
        at = piece.Evaluate(eta, Q)
        for k in range(2):
            moved = piece.Evaluate(eta + step * np.eye(2)[k], Q)
            assert (moved.transversal_error - at.transversal_error) / step == pytest.approx(
                at.transversal_error_gradient[k], abs=1e-4
            )
            np.testing.assert_allclose(
                (moved.arc_length_gradient - at.arc_length_gradient) / step,
                at.arc_length_hessian[k], atol=2e-2 * (1 + np.abs(at.arc_length_hessian[k]).max()),
            )  # fmt: skip


GROWN = ps.Polytope.box([0.05, 0.05, 0.05], [0.25, 0.25, 0.25])  # BOX grown by 5 cm
SIDES = [1, 2, 0]  # +x, -y, -x: side by side across the passes


def _InTravelOrder(course):
    """(element, facet) of the whole course, sorted by the arc coordinate they start at."""
    elements = [(e, piece.facet) for piece in course.path.pieces for e in piece.elements]
    return sorted(elements, key=lambda item: item[0][-1])


def test_a_course_over_three_sides_unrolls_them():
    course = painting.RasterCourse(GROWN, SIDES, 0.018, [-1.0, 0.0, 0.0], 0.015, standoff=0.05)
    assert course.facets == (1, 2, 0)  # in travel order of the first pass
    # The levels: horizontal (z = const: the slicing direction is -z), `spacing` apart, at
    # most one spacing beyond the part's sides (z in [0.1, 0.2]) and clear of the grown edges.
    levels = course.passes[:, 0, 2]
    assert len(levels) % 2 == 0 and len(levels) == 8
    np.testing.assert_allclose(np.diff(levels), -course.spacing, atol=1e-12)
    np.testing.assert_allclose(course.passes[:, 1, 2], levels, atol=1e-12)
    assert levels.max() <= 0.2 + course.spacing + 1e-12 and levels.min() >= 0.1 - course.spacing
    elements = _InTravelOrder(course)
    arcs = np.array([e[-1] for e, _ in elements])
    assert arcs[0] == 0.0 and np.all(np.diff(arcs) > 0)
    # Every pass is one straight run round the three sides, cut at the two ridges: a line
    # on +x, one on -y, one on -x (or back), joined end to start, on the grown surface.
    lines = [(e, f) for e, f in elements if e[0] == "line"]
    for k in range(len(levels)):
        run = lines[3 * k : 3 * k + 3]
        assert [f for _, f in run] == ([1, 2, 0] if k % 2 == 0 else [0, 2, 1])
        for (first, _), (second, _) in zip(run[:-1], run[1:], strict=True):
            np.testing.assert_allclose(first[2], second[1], atol=1e-12)  # at the ridge
        ridge_points = np.array([run[0][0][2], run[1][0][2]])
        assert np.all(np.abs(np.abs(ridge_points[:, :2] - 0.15) - 0.1) < 1e-12)  # on grown edges
        length = sum(np.linalg.norm(e[2] - e[1]) for e, _ in run)
        start, straight_length = course.straights[k]
        assert start == pytest.approx(run[0][0][3], abs=1e-12)
        assert straight_length == pytest.approx(length, abs=1e-12)
    points = np.vstack([piece.Sample() for piece in course.path.pieces])
    assert np.abs(GROWN.distance_to_surface(points)).max() < 1e-12
    # Each facet's piece sees its own visits: on every sampled point of a facet's elements
    # rho = 0 and varpi is the course's arc coordinate (the pieces' arcs are global).
    for piece in course.path.pieces:
        Q = GROWN.tangent_bases[piece.facet]
        for element in piece.elements:
            if element[0] != "line":
                continue
            middle = 0.5 * (element[1] + element[2])
            at = piece.Evaluate(Q @ middle, Q)
            assert abs(at.transversal_error) < 1e-12
            half = 0.5 * np.linalg.norm(element[2] - element[1])
            assert at.arc_length == pytest.approx(element[3] + half, abs=1e-12)
    assert course.path.length == pytest.approx(arcs[-1] + 2 * math.pi * course.spacing / 4)
    # The unrolled coordinates: a point on -y at x = 0.2 is 0.05 m past the +x/-y ridge.
    a_ridge = course.Unroll(lines[0][0][2], 1)[0, 0]
    assert course.Unroll([0.2, 0.05, 0.15], 2)[0, 0] - a_ridge == pytest.approx(0.05, abs=1e-12)
    np.testing.assert_allclose(course.Unroll([0.2, 0.05, 0.15], 2)[0, 1],
                               course.Unroll([0.25, 0.05, 0.15], 1)[0, 1], atol=1e-12)  # fmt: skip


def test_a_course_over_facets_that_do_not_unroll_is_named():
    for facets, direction, message in [
        ([1, 3, 5], [1.0, 0.0, 0.0], "is not parallel to the slicing direction"),
        ([0, 1], [0.0, 1.0, 0.0], "face opposite ways"),
        ([2, 3, 5], [1.0, 0.0, 0.0], "is not parallel"),  # passes along the ridges
    ]:
        with pytest.raises(painting.coverage.CourseError, match=message):
            painting.RasterCourse(GROWN, facets, 0.018, direction, 0.015)
    # The top and two opposite sides, passes across the two ridges: a strip (no error).
    course = painting.RasterCourse(GROWN, [2, 3, 5], 0.018, [0.0, 1.0, 0.0], 0.015)
    assert course.facets == (2, 5, 3)


def CoverageScenario(diagrams_dir, **changes):
    scenario = ps.LoadScenario(filename=diagrams_dir / "cube_top_paint.yaml")
    return dc.replace(scenario, tangential=dc.replace(scenario.tangential, **changes))


def test_coverage_errors_are_named(diagrams_dir):
    for changes, key in [
        ({"spacing": 0.0}, "tangential.spacing"),
        ({"spacing": -0.01}, "tangential.spacing"),
        ({"speed": 0.0}, "tangential.speed"),
        ({"clearance": 0.005}, "tangential.clearance"),
        ({"facets": []}, "tangential.facets"),
        ({"pattern": scenarios.Spiral(direction=[0.0, 0.0, 0.0])}, "tangential.pattern"),
    ]:
        with pytest.raises(scenarios.ScenarioError, match=key.replace(".", r"\.")):
            scenarios.ValidateScenario(CoverageScenario(diagrams_dir, **changes))
    no_spray = dc.replace(CoverageScenario(diagrams_dir), spray=None)
    with pytest.raises(
        scenarios.ScenarioError, match=r"tangential\.spacing: null .* needs a spray"
    ):
        scenarios.ValidateScenario(no_spray)
    # Facets: one that does not exist, and an empty region (the course is made at resolve).
    for changes, message in [
        ({"facets": [6]}, "facet 6 does not exist"),
        ({"facets": scenarios.AllFacetsFacing([1.0, 1.0, 1.0], 10.0)}, "empty region"),
        ({"facets": [0, 1]}, "face opposite ways"),
        # The cube's corner: no direction runs across all three ridges.
        ({"facets": [1, 3, 5]}, "is not parallel to the slicing direction"),
        ({"spacing": 0.2}, "too small"),
        ({"pattern": scenarios.Spiral(), "spacing": 0.03}, "too small for a spiral"),
    ]:
        with pytest.raises(scenarios.ScenarioError, match=message):
            painting.MakeCoverageCourse(CoverageScenario(diagrams_dir, **changes), BOX)


def test_the_spacing_comes_from_the_footprint(diagrams_dir):
    course = painting.MakeCoverageCourse(CoverageScenario(diagrams_dir), BOX)
    spray = painting.MakeSprayModel(CoverageScenario(diagrams_dir).spray)
    assert course.spacing == pytest.approx(painting.OptimalSpacing(spray), rel=1e-12)
    assert course.spacing == pytest.approx(0.00608, abs=1e-5)


# --- the shipped scenario -------------------------------------------------------------------
@pytest.fixture(scope="module")
def cube_top(diagrams_dir):
    return ps.simulate(ps.LoadScenario(filename=diagrams_dir / "cube_top_paint.yaml"))


def test_cube_top_paint_meets_its_targets(cube_top):
    log = cube_top
    scenario = log.resolved_scenario
    course = painting.MakeCoverageCourse(scenario, log.polytope)
    assert course.path is log.path  # asked for again, the course the run followed
    assert set(np.unique(log.facet)) == {BOX_TOP} and log.switches == []
    # The coat: flow / (v s) on the interior, >= 99 % of it at >= 90 % of the mean, CV 4 %.
    expected = scenario.spray.flow / (scenario.tangential.speed * course.spacing)
    assert log.paint.MeanThickness() == pytest.approx(expected, rel=0.02)
    assert log.coverage(0.9) >= 0.99
    assert log.thickness_cv <= 0.05
    assert log.overspray_fraction == pytest.approx(0.0, abs=1e-6)  # all of it on the facet
    # The gun was open for one raster at about the set speed (the arc rate runs 3 % fast in
    # the turns, whose transients it leaves on the passes: 24.9 s for 25.4 s).
    gate = painting.CourseGate(course, log.path_state) > 0
    open_time = gate.sum() * scenario.control_period
    assert open_time == pytest.approx(course.raster_length / scenario.tangential.speed, rel=0.03)
    # On the course within 0.5 mm and on the surface within 0.01 mm while painting; the
    # speed within 2 % of the set speed from 1.5 cm (0.5 s) after each turn.
    assert np.abs(log.path_state[gate, 0]).max() < 5e-4
    assert log.distance_to_surface()[gate].max() < 1e-5
    away = course.OnStraight(log.path_state[:, 2], 0.015) & gate
    speed = np.linalg.norm(log.end_effector_velocity[away], axis=1)
    assert np.abs(speed / scenario.tangential.speed - 1).max() < 0.02


def test_the_hand_written_way_points_are_the_courses_and_miss_its_interior(cube_top):
    """cube_top_paint_by_hand is the same scenario along a `!Polyline` of the course's pass
    ends and return-leg corners, the gun open from the course run's raster start for as long
    as it paints; the nested law's arg-min jumps between passes 6 mm apart at the hairpins, so
    the paint misses the course's interior (docs/painting.md, "Measured: cube_top_paint")."""
    import dataclasses as dc

    by_hand = ps.LoadScenario(filename="cube_top_paint_by_hand")
    scenario = cube_top.resolved_scenario
    course = painting.MakeCoverageCourse(scenario, cube_top.polytope)
    near, spacing = course.extent[0, 0], course.spacing
    origin, d, n = course.frame
    corners = [origin + (near - spacing) * d + course.extent[1, k] * n for k in (1, 0)]
    expected = [point for straight in course.passes for point in straight] + corners
    np.testing.assert_allclose(by_hand.tangential.path.way_points, expected, atol=1e-9)
    gate = painting.CourseGate(course, cube_top.path_state) > 0
    assert by_hand.spray.start_time == pytest.approx(cube_top.time[np.argmax(gate)], abs=1e-9)
    assert by_hand.spray.end_time - by_hand.spray.start_time == pytest.approx(
        course.raster_length / scenario.tangential.speed, rel=1e-12
    )
    given = ps.LoadScenario(filename="cube_top_paint")
    same = dc.replace(by_hand, name=given.name, description=given.description)
    assert dc.replace(same, tangential=given.tangential, spray=given.spray) == given
    log = ps.simulate(by_hand)
    hand = dc.replace(
        painting.LogDeposit(log, region_facets=course.facets), region=cube_top.paint.region
    )
    assert hand.sprayed_volume == pytest.approx(cube_top.paint.sprayed_volume, rel=0.03)
    assert hand.Coverage(0.9) < 0.05 < 0.99 <= cube_top.coverage(0.9)
    # Cut across: 19 mm off the polyline (NaN while a side facet, off the path, is selected).
    assert np.nanmax(np.abs(log.path_state[:, 0])) > 0.01


def test_the_paint_is_drawn_on_the_part(cube_top):
    from pydrake.math import RigidTransform

    from polystab_drake.painting.drawing import DrawThickness
    from polystab_drake.visualization import TASK, StartLocalMeshcat

    meshcat = StartLocalMeshcat()
    drawn = DrawThickness(meshcat, cube_top, RigidTransform())
    assert drawn == int(np.count_nonzero(cube_top.thickness > 0)) > 1000
    assert meshcat.HasPath(f"{TASK}/paint")


# --- three sides at a standoff --------------------------------------------------------------
@pytest.fixture(scope="module")
def three_sides(diagrams_dir):
    return ps.simulate(ps.LoadScenario(filename=diagrams_dir / "panda_cube_sides_paint.yaml"))


def test_panda_cube_sides_paint_meets_its_targets(three_sides):
    from polystab_drake.metrics import AwayFromSwitches

    log = three_sides
    scenario = log.resolved_scenario
    course = painting.MakeCoverageCourse(scenario, log.polytope)
    assert course.facets == (1, 2, 0) and len(course.passes) == 8
    assert len(log.switch_times) == 16  # two ridges a pass
    # The coat on the part's three sides: >= 99 % of the interior at >= 90 % of the mean,
    # CV <= 10 % (3.5 %); the mean near flow / (v s) (3 % above it: the grazing spray that
    # lands on a side from the passes' ends beyond its ridges).
    expected = scenario.spray.flow / (scenario.tangential.speed * course.spacing)
    assert log.paint.MeanThickness() == pytest.approx(expected, rel=0.05)
    assert set(log.paint.region_facets) == {0, 1, 2}
    assert log.coverage(0.9) >= 0.99
    assert log.thickness_cv <= 0.05
    gate = painting.CourseGate(course, log.path_state) > 0
    away = AwayFromSwitches(log, 0.5) & gate
    # The tool point on the part grown by 5 cm (the standoff) within 0.5 mm, the nozzle
    # within 1 degree of the side's normal, 0.5 s from switches.
    assert np.abs(log.distance_to_surface())[away].max() < 5e-4
    normals = -log.polytope.normals[log.facet]
    cosine = np.clip(np.einsum("ij,ij->i", normals, log.tool_axis), -1.0, 1.0)
    assert np.degrees(np.arccos(cosine))[away].max() < 1.0
    # The speed on the passes, 1.5 cm from the turns and 0.5 s from switches: 95 % of the
    # samples within 2 % of the set speed (0.08 %; at worst 2.7 %, 0.5 s after a switch).
    straight = course.OnStraight(log.path_state[:, 2], 0.015) & away
    speed = np.linalg.norm(log.end_effector_velocity[straight], axis=1)
    error = np.abs(speed / scenario.tangential.speed - 1)
    assert np.percentile(error, 95) < 0.02 and error.max() < 0.03


def test_the_trigger_closes_the_gun(three_sides):
    from polystab_drake.painting.run import Part, ToolAxes, TriggerGate

    log = three_sides
    spray = log.resolved_scenario.spray
    part, facets = Part(log), np.asarray(log.facet)
    gate = TriggerGate(spray, part, log.end_effector, ToolAxes(log), facets)
    never = dc.replace(spray, close_beyond_degrees=math.inf, close_beyond_edge=math.inf)
    assert np.all(TriggerGate(never, part, log.end_effector, ToolAxes(log), facets) == 1)
    # Closed for the axis's turn after each switch (blend 0.5 s) and while aimed off the part.
    after = np.searchsorted(log.time, np.asarray(log.switch_times) + 0.1)
    assert np.all(gate[after] == 0)
    # One sample by hand on the +x side's facet, closed by the shipped trigger and open
    # under the relaxed one: the nozzle 5 cm off the side, 2 degrees off its normal (closed
    # at 1 degree, open at 3); aimed 2 cm beyond the part's edge, at y = 0.22 on the side's
    # plane (closed at 15 mm, open at 25 mm).
    tilt = math.radians(2.0)
    for point, axis, relaxed in [
        (
            [0.25, 0.15, 0.15],
            [-math.cos(tilt), math.sin(tilt), 0.0],
            {"close_beyond_degrees": 3.0},
        ),
        ([0.25, 0.22, 0.15], [-1.0, 0.0, 0.0], {"close_beyond_edge": 0.025}),
    ]:
        sample = (part, np.array([point]), np.array([axis]), np.array([1]))
        assert TriggerGate(spray, *sample)[0] == 0
        assert TriggerGate(dc.replace(spray, **relaxed), *sample)[0] == 1


def test_trigger_errors_are_named(diagrams_dir):
    scenario = ps.LoadScenario(filename=diagrams_dir / "panda_cube_sides_paint.yaml")
    for changes, key in [
        ({"close_beyond_degrees": 0.0}, "spray.close_beyond_degrees"),
        ({"close_beyond_degrees": 90.0}, "spray.close_beyond_degrees"),
        ({"close_beyond_edge": -0.01}, "spray.close_beyond_edge"),
        ({"close_beyond_edge": float("nan")}, "spray.close_beyond_edge"),
    ]:
        changed = dc.replace(scenario, spray=dc.replace(scenario.spray, **changes))
        with pytest.raises(scenarios.ScenarioError, match=key.replace(".", r"\.")):
            scenarios.ValidateScenario(changed)


# --- the standoff -----------------------------------------------------------------------------
def test_standoff_errors_are_named(diagrams_dir):
    scenario = ps.LoadScenario(filename=diagrams_dir / "cube_top_paint.yaml")
    for changes, key in [
        ({"standoff": -0.01}, "standoff"),
        ({"standoff": 0.06}, "spray.distance"),  # the nozzle would be past the tool point
    ]:
        with pytest.raises(scenarios.ScenarioError, match=key.replace(".", r"\.")):
            scenarios.ValidateScenario(dc.replace(scenario, **changes))
    spiral = dc.replace(scenario.tangential, pattern=scenarios.Spiral())
    with pytest.raises(scenarios.ScenarioError, match="a spiral at a standoff"):
        painting.MakeCoverageCourse(dc.replace(scenario, standoff=0.02, tangential=spiral), BOX)


def test_a_standoff_holds_the_tool_off_the_part(diagrams_dir):
    from polystab_drake.factory.parts import MakePolytope

    scenario = dc.replace(
        ps.LoadScenario(filename=diagrams_dir / "cube_top_paint.yaml"), standoff=0.02
    )
    grown = MakePolytope(scenario)
    np.testing.assert_allclose(grown.vertices.min(axis=0), 0.08)
    np.testing.assert_allclose(grown.vertices.max(axis=0), 0.22)
    np.testing.assert_allclose(
        grown.offsets, MakePolytope(dc.replace(scenario, standoff=0)).offsets - 0.02
    )
    course = painting.MakeCoverageCourse(scenario, grown)
    start = [float(x) for x in course.start]
    log = ps.simulate(dc.replace(scenario, initial_end_effector_position=start, duration=4.0))
    part = painting.run.Part(log)
    assert part.num_facets == 6 and np.allclose(part.vertices.max(axis=0), 0.2)
    distance = np.asarray(part.distance_to_surface(log.end_effector))
    # 2 cm above the part's top, within 0.63 mm from 2 s on (the solved start itself is
    # 0.62 mm off: our arm near the top of its reach at z = 0.22).
    assert np.abs(distance - 0.02)[log.time > 2].max() < 1e-3


def test_a_standoff_grows_any_part_facet_by_facet(diagrams_dir):
    from polystab_drake.factory.parts import MakePolytope

    # The 1200-facet sphere grown by 1 cm: the same facets in the same order, each b_i - d;
    # each facet's centroid moved out by d is d from the part, to rounding (its closest
    # point is the centroid: inside the facet's normal cone).
    sphere = ps.LoadScenario(filename=diagrams_dir / "sphere_damped_1200.yaml")
    grown_scenario = dc.replace(sphere, standoff=0.01)
    scenarios.ValidateScenario(grown_scenario)
    part, grown = MakePolytope(sphere), MakePolytope(grown_scenario)
    assert grown.num_facets == part.num_facets == 1200
    np.testing.assert_allclose(grown.normals, part.normals, atol=1e-12)
    np.testing.assert_allclose(grown.offsets, part.offsets - 0.01, atol=1e-12)
    moved = part.facet_centroids + 0.01 * part.normals
    np.testing.assert_allclose(part.distance_to_surface(moved), 0.01, atol=1e-12)
    np.testing.assert_allclose(grown.distance_to_surface(moved), 0.0, atol=1e-12)
    # Damped motion on the grown sphere comes to rest on it (as on the part itself: 1e-8 m
    # after 10 s), 1 cm off the part (to the grown part's ridges: d / sin(phi / 2) - d,
    # phi ~ 175 degrees: 1e-5 m at most).
    log = ps.simulate(grown_scenario)
    assert abs(log.distance_to_surface()[-1]) < 1e-7
    assert part.distance_to_surface(log.end_effector[-1]) == pytest.approx(0.01, abs=2e-5)


def test_the_thickness_map_is_shaped_like_its_region(cube_top, three_sides, tmp_path):
    """One facet: a square figure; three sides unrolled (3 x 1 and the gaps of the grown
    corners): a wide one with the colour bar below. Every cell of the region is drawn, its
    colour the cell's thickness."""
    import matplotlib

    matplotlib.use("Agg")
    from matplotlib.collections import PolyCollection

    from polystab_drake.plotting import PlotThickness

    for log, wide in ((cube_top, False), (three_sides, True)):
        figure = PlotThickness(log, path=tmp_path / f"{log.scenario.name}.png")
        width, height = figure.get_size_inches()
        assert (width / height > 2.0) == wide
        cells = next(c for c in figure.axes[0].collections if isinstance(c, PolyCollection))
        shown = np.isin(log.paint.grid.facets, log.paint.region_facets)
        np.testing.assert_allclose(cells.get_array(), log.paint.thickness[shown] * 1e6)
        colour_bar = figure.axes[1]
        assert (colour_bar.get_position().width > colour_bar.get_position().height) == wide
        assert (tmp_path / f"{log.scenario.name}.png").stat().st_size > 10_000
