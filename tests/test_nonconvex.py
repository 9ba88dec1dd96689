"""Non-convex parts in the loop (docs/nonconvex.md, "Switching across a concave ridge"): the
selector's rule at concave ridges, the closed loop after such a switch, and the shipped
scenarios on the L-bracket, U-channel, stepped part, tray, bowl and a Panda link."""

import dataclasses as dc
import math

import numpy as np
import pytest

import polystab_drake as ps
from polystab_drake import MeshPart, metrics
from polystab_drake.paths import CirclePath, PathOffSurfaceError, PolylinePath
from polystab_drake.systems.selector import FacetSelector


def Facet(part, normal, offset) -> int:
    """The facet of `part` with this plane."""
    match = np.flatnonzero(
        np.all(np.isclose(part.normals, normal, atol=1e-12), axis=1)
        & np.isclose(part.offsets, offset, atol=1e-12)
    )
    assert len(match) == 1, (normal, offset)
    return int(match[0])


@pytest.fixture(scope="module")
def bracket(diagrams_dir):
    """The L-bracket at half size: the foot's top z = 0.02 meets the wall's inner face
    x = 0.02 at a concave ridge."""
    part = MeshPart.FromFile(diagrams_dir / "meshes/l_bracket.obj", scale=0.5)
    return part, Facet(part, [0, 0, 1], -0.02), Facet(part, [1, 0, 0], -0.02)


# --- the rule -------------------------------------------------------------------------------
def test_the_wall_is_taken_when_approached_within_epsilon(bracket):
    part, foot, wall = bracket
    assert not part.RidgeIsConvex(foot, wall)
    selector = FacetSelector(part, period=0.01, epsilon=0.01)
    on_foot = np.array([0.025, 0.05, 0.02])  # 5 mm from the wall's plane, on the foot
    towards, away, along = [-0.05, 0.0, 0.0], [0.05, 0.0, 0.0], [0.0, 0.05, 0.0]
    assert selector.SelectFacet(on_foot, towards, foot) == wall  # it rises in front
    assert selector.SelectFacet(on_foot, away, foot) == foot
    assert selector.SelectFacet(on_foot, along, foot) == foot  # parallel to the wall
    # Slower than the hysteresis speed (5 mm/s): not approached.
    assert selector.SelectFacet(on_foot, [-0.004, 0.0, 0.0], foot) == foot
    # Beyond epsilon the wall is not in J.
    assert selector.SelectFacet(np.array([0.035, 0.05, 0.02]), towards, foot) == foot
    # Into the wall's material by more than a tenth of the hysteresis (0.1 mm): the wall;
    # at rest (the selector's settling) by more than 10 um.
    assert selector.SelectFacet(np.array([0.0198, 0.05, 0.02]), np.zeros(3), foot) == wall
    assert selector.SelectFacet(np.array([0.0199, 0.05, 0.02]), np.zeros(3), foot) == foot
    assert selector._SettleOnSurface(np.array([0.01998, 0.05, 0.02]), foot) == wall
    assert selector._SettleOnSurface(np.array([0.019995, 0.05, 0.02]), foot) == foot
    # The same from the wall: the foot rises in front of it.
    on_wall = np.array([0.02, 0.05, 0.025])
    assert selector.SelectFacet(on_wall, [0.0, 0.0, -0.05], wall) == foot
    assert selector.SelectFacet(on_wall, [0.0, 0.0, 0.05], wall) == wall
    # No current facet (the start) or far: the facet holding the closest point.
    assert selector.SelectFacet(np.array([0.06, 0.05, 0.05]), towards, None) == foot


def test_in_a_concave_corner_the_plane_crossed_first_wins(diagrams_dir):
    """The tray's pocket corner: two walls and the floor within epsilon."""
    tray = MeshPart.FromFile(diagrams_dir / "meshes/tray.obj")
    wall_y = Facet(tray, [0, 1, 0], -0.02)  # y = 0.02, facing +y
    wall_x = Facet(tray, [1, 0, 0], -0.02)  # x = 0.02, facing +x
    floor = Facet(tray, [0, 0, 1], -0.01)
    selector = FacetSelector(tray, period=0.01, epsilon=0.01)
    y = np.array([0.025, 0.028, 0.015])  # 5 mm from wall_x, 8 mm from wall_y, 5 mm up
    # Heading for the corner: wall_x's plane is 5 mm / 0.05 = 0.1 s away, wall_y's 0.16 s.
    assert selector.SelectFacet(y, [-0.05, -0.05, 0.0], floor) == wall_x
    assert selector.SelectFacet(y, [-0.02, -0.05, 0.0], floor) == wall_y  # 0.25 s, 0.16 s
    assert selector.SelectFacet(y, [-0.05, -0.05, -0.02], wall_y) == wall_x  # 0.1 s vs 0.25


# --- the closed loop after a concave switch --------------------------------------------------
def test_the_approach_follows_the_pd_closed_form_and_its_predicted_overshoot():
    """Continuous control, thesis gains (PD 9 / 6, double pole -3): after the switch to the
    wall its xi1 = s is (s0 + (v0 + 3 s0) t) exp(-3 t), so an approach faster than
    lambda epsilon overshoots into the wall by (u / lambda - s0) exp(-u / (u - lambda s0))."""
    scenario = ps.LoadScenario(filename="l_bracket_damped_thesis_gains")
    log = ps.simulate(dc.replace(scenario, control_period=0.0, duration=3.0))
    part = log.polytope
    ((time, _, wall),) = log.switches
    k = int(np.searchsorted(log.time, time))
    s = part.normals[wall] @ log.end_effector.T + part.offsets[wall]
    v = part.normals[wall] @ log.end_effector_velocity.T
    lam, s0, v0 = 3.0, s[k], v[k]
    t = log.time[k:] - log.time[k]
    np.testing.assert_allclose(s[k:], (s0 + (v0 + lam * s0) * t) * np.exp(-lam * t), atol=1e-7)
    u = -v0
    assert u > lam * s0  # faster than lambda epsilon: into the wall
    predicted = (u / lam - s0) * math.exp(-u / (u - lam * s0))
    assert -s[k:].min() == pytest.approx(predicted, abs=1e-7)
    assert predicted == pytest.approx(1.455e-3, abs=1e-5)


# --- the shipped scenarios --------------------------------------------------------------------
REST = ("l_bracket_damped", "u_channel_push", "stepped_push", "bowl_damped")


@pytest.fixture(scope="module")
def rest_runs():
    return {name: ps.simulate(ps.LoadScenario(filename=name)) for name in REST}


@pytest.mark.parametrize("name", REST)
def test_damped_motion_and_pushes_rest_on_the_true_surface(rest_runs, name):
    log = rest_runs[name]
    part = log.polytope
    assert isinstance(part, MeshPart) and not part.is_convex
    signed = part.SignedDistance(log.end_effector)
    assert abs(signed[-1]) < 2e-5  # on the true surface within 20 um
    assert np.linalg.norm(log.end_effector_velocity[-1]) < 2e-4  # at rest
    # At most 3 switches across any ridge, and none in the run's last 3 s.
    assert max(metrics.SwitchesPerRidge(log).values()) <= 3
    assert log.switch_times[-1] < log.time[-1] - 3.0
    # Every concave ridge crossed has the switch before the ridge (never more than the
    # push's coupling into the material: 1.1 mm).
    assert signed.min() > -1.1e-3


def test_the_l_bracket_switches_once_and_never_enters_the_wall(rest_runs):
    log = rest_runs["l_bracket_damped"]
    part = log.polytope
    foot, wall = Facet(part, [0, 0, 1], -0.02), Facet(part, [1, 0, 0], -0.02)
    assert [(a, b) for _, a, b in log.switches] == [(foot, wall)]
    # The approach (6 cm/s at the switch) is below lambda epsilon = 10 cm/s: on the wall's
    # plane within the hold's sampling (2.6 um), against 1.3 mm with the thesis's gains.
    assert part.SignedDistance(log.end_effector).min() > -5e-6
    thesis = ps.simulate(ps.LoadScenario(filename="l_bracket_damped_thesis_gains"))
    assert part.SignedDistance(thesis.end_effector).min() == pytest.approx(-1.31e-3, abs=2e-5)


def test_the_u_channel_and_the_step_cross_their_ridges_in_order(rest_runs):
    channel = rest_runs["u_channel_push"]
    part = channel.polytope
    floor, wall = Facet(part, [0, 0, 1], -0.04 / 3), Facet(part, [-1, 0, 0], 0.26 / 3)
    assert [(a, b) for _, a, b in channel.switches] == [(floor, wall)]
    top = channel.end_effector[-1, 2]
    assert 0.04 / 3 + 0.015 < top < 0.05 - 0.01  # pushed up the wall, short of its top
    step = rest_runs["stepped_push"]
    part = step.polytope
    lower, riser = Facet(part, [0, 0, 1], -0.025), Facet(part, [1, 0, 0], -0.1)
    middle = Facet(part, [0, 0, 1], -0.05)
    assert [(a, b) for _, a, b in step.switches] == [(lower, riser), (riser, middle)]
    assert not part.RidgeIsConvex(lower, riser) and part.RidgeIsConvex(riser, middle)


def test_the_bowl_is_worked_from_inside(rest_runs):
    log = rest_runs["bowl_damped"]
    part = log.polytope
    assert not part.is_solid and not part.ridge_convex.any()  # every ridge concave
    assert len(set(log.facet)) >= 4  # it crossed rings
    # In front but for the sideways drift into a neighbour of its ring, caught at a tenth
    # of the hysteresis (0.1 mm) and the dwell after it: 0.17 mm.
    assert part.SignedDistance(log.end_effector[log.time > 1.0]).min() > -2e-4


def test_the_tray_path_turns_its_concave_corners_as_the_cube_its_convex_ones():
    """The same gains as cube_path: the corner excursion (the largest distance from the path
    within 0.5 s of a switch, from the second switch on) no larger than the cube's, and the
    surface within 1 mm away from the switches."""
    runs = {
        name: ps.simulate(ps.LoadScenario(filename=name), duration=12.0)
        for name in ("cube_path", "tray_path", "tray_path_stiff")
    }

    from polystab_drake.claims.nonconvex import CornerExcursion

    cube_corner, _ = CornerExcursion(runs["cube_path"])
    tray = runs["tray_path"]
    corner, surface = CornerExcursion(tray)
    assert corner <= cube_corner  # 3.50 mm against 3.51 mm
    assert surface < 1e-3
    walls = tray.path.facets
    visited = [int(tray.facet[0])] + [b for _, _, b in tray.switches]
    start = walls.index(visited[0])
    assert visited == [walls[(start + k) % 4] for k in range(len(visited))]  # once a corner
    part = tray.polytope
    assert all(not part.RidgeIsConvex(a, b) for _, a, b in tray.switches)
    # Thesis gains: 0.50 mm into the next wall at each corner (5 cm/s > lambda epsilon);
    # poles at -6 never enter it.
    into = part.SignedDistance(tray.end_effector[tray.time >= tray.switch_times[1]]).min()
    assert -6e-4 < into < -4e-4
    stiff = runs["tray_path_stiff"]
    assert part.SignedDistance(stiff.end_effector[stiff.time >= 2.0]).min() > 0.0


def test_routing_from_a_facet_off_the_path_on_a_non_convex_part():
    """Started 1 cm above the pocket's floor (no piece of the path on it), the nested law
    routes through the ridge midpoint of the facet graph to the nearest wall and joins the
    loop there; the floor rises in front of no wall, the wall in front of the floor."""
    scenario = ps.LoadScenario(filename="tray_path")
    start = dc.replace(scenario, initial_end_effector_position=[0.05, 0.05, 0.02], duration=8.0)
    log = ps.simulate(start)
    part = log.polytope
    floor = Facet(part, [0, 0, 1], -0.01)
    assert int(log.facet[0]) == floor and floor not in log.path.facets
    first = log.switches[0]
    assert first[1] == floor and first[2] in log.path.facets
    assert part.route(floor, first[2]) == [floor, first[2]]  # one ridge away
    distance = metrics.PathDistances(log.path, log.end_effector)
    assert distance[log.time >= 5.0].max() < 4e-3  # on the loop, its corners included
    assert part.SignedDistance(log.end_effector).min() > -1e-3


def test_tracking_crosses_concave_ridges_once_each():
    from polystab_drake.plotting import CalcTrackingError

    log = ps.simulate(ps.LoadScenario(filename="tray_tracking"))
    part = log.polytope
    wall_y, wall_x = Facet(part, [0, 1, 0], -0.02), Facet(part, [-1, 0, 0], 0.08)
    floor = Facet(part, [0, 0, 1], -0.01)
    assert [(a, b) for _, a, b in log.switches] == [(wall_y, wall_x), (wall_x, floor)]
    assert CalcTrackingError(log).max() < 5e-5  # 35 um
    assert part.SignedDistance(log.end_effector).min() > -5e-6  # 1.4 um into the part
    # With cube_tracking's hysteresis speed 0 the parked end-effector switches at every
    # dwell at each corner (5 switches a ridge): why the scenario keeps 5 mm/s.
    scenario = ps.LoadScenario(filename="tray_tracking")
    selection = dc.replace(scenario.selection, hysteresis_speed=0.0)
    chattering = ps.simulate(dc.replace(scenario, selection=selection))
    assert max(metrics.SwitchesPerRidge(chattering).values()) >= 4


def test_a_real_cad_link_is_worked_as_it_is():
    from polystab_drake.arm_model import ExampleRobotDataRoot

    if ExampleRobotDataRoot() is None:
        pytest.skip("example-robot-data is not installed (the [arms] extra)")
    log = ps.simulate(ps.LoadScenario(filename="panda_link_damped"))
    part = log.polytope
    assert part.num_facets == 300 and int((~part.ridge_convex).sum()) == 15
    signed = part.SignedDistance(log.end_effector)
    assert abs(signed[-1]) < 2e-5 and signed[log.time > 1.0].min() > -1e-6
    assert max(metrics.SwitchesPerRidge(log).values()) <= 3
    assert log.switch_times[-1] < log.time[-1] - 3.0


def test_placement_and_the_tool_axis_on_a_non_convex_part():
    from polystab_drake.arm_model import ExampleRobotDataRoot

    if ExampleRobotDataRoot() is None:
        pytest.skip("example-robot-data is not installed (the [arms] extra)")
    log = ps.simulate(ps.LoadScenario(filename="panda_l_bracket_normal"))
    part = log.polytope
    assert log.resolved_scenario.task_frame.translation != [0.0, 0.0, 0.0]  # placed
    signed = part.SignedDistance(log.end_effector)
    assert abs(signed[-1]) < 2e-5 and signed.min() > -1e-3
    assert max(metrics.SwitchesPerRidge(log).values()) <= 3
    cosine = -np.einsum("ij,ij->i", log.tool_axis, part.normals[log.facet])
    angle = np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))
    assert angle[metrics.AwayFromSwitches(log, 1.0)].max() < 1.0  # 0.86 degrees
    assert angle[-1] < 1e-3


# --- paths on non-convex facets --------------------------------------------------------------
def test_a_path_that_leaves_a_non_convex_facet_is_named(diagrams_dir):
    step = MeshPart.FromFile(diagrams_dir / "meshes/stepped.obj", scale=0.5)
    side = Facet(step, [0, -1, 0], 0.0)  # the stair-shaped face y = 0
    # Up the steps at y = 0.05, then back down the side face in one chord: both its ends
    # are on the side face, the chord passes over the middle step's corner.
    loop = [
        [0.125, 0.0, 0.025], [0.1, 0.05, 0.025], [0.1, 0.05, 0.05], [0.05, 0.05, 0.05],
        [0.05, 0.05, 0.075], [0.025, 0.0, 0.075],
    ]  # fmt: skip
    with pytest.raises(PathOffSurfaceError, match=f"way-point 5 .* leaves facet {side} at"):
        PolylinePath(step, loop)
    with pytest.raises(PathOffSurfaceError, match="the circle of radius 0.03"):
        CirclePath(step, [0.025, 0.02, 0.075], 0.03)  # the top step is 5 cm wide
    assert CirclePath(step, [0.025, 0.05, 0.075], 0.02).facets == [Facet(step, [0, 0, 1], -0.075)]


def test_what_is_not_built_on_a_non_convex_part_is_named():
    from polystab_drake import scenarios

    bracket = ps.LoadScenario(filename="l_bracket_damped")
    ps.simulate(bracket, duration=0.1)  # the part cached: the checks hold on it too
    for change, named in (
        (dict(standoff=0.01), "standoff: a standoff on a non-convex part is not built yet"),
        (dict(spray=scenarios.Spray()), "spray: paint on a non-convex part is not built yet"),
        (
            dict(tangential=scenarios.Coverage(facets=[4], spacing=0.006)),
            "tangential: a coverage course on a non-convex part is not built yet",
        ),
    ):
        with pytest.raises(ps.ScenarioError, match=named):
            ps.simulate(dc.replace(bracket, **change), duration=0.1)


def test_the_part_is_drawn_with_its_ridges(bracket):
    from pydrake.math import RigidTransform

    from polystab_drake.visualization import TASK, DrawPolytope, StartLocalMeshcat

    part, _, _ = bracket
    meshcat = StartLocalMeshcat()
    patches = DrawPolytope(meshcat, part, RigidTransform())
    assert sorted(patches) == list(range(part.num_facets))
    assert meshcat.HasPath(f"{TASK}/polytope/faces") and meshcat.HasPath(f"{TASK}/polytope/ridges")
