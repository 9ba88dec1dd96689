"""The tool axis held normal to the facet (or along a fixed direction): two more exactly
linearized outputs, decoupled from (xi, eta) (systems/tool_orientation.py)."""

import dataclasses as dc

import numpy as np
import pytest
from test_arms import PANDA, needs_arms

import polystab_drake as ps
from polystab_drake.systems.tool_orientation import (
    BlendDirection,
    FacetNormalBlend,
    SmoothedNormalTarget,
)

ON_TOP = """
name: tool_on_top
polytope: !Box {lower: [0.1, 0.1, 0.1], upper: [0.2, 0.2, 0.2]}
selection: {fixed_facet_normal: [0.0, 0.0, 1.0]}
task_frame: !Auto {}
initial_end_effector_position: [0.15, 0.15, 0.23]
control_period: 0.0
log_period: 0.01
transversal: !PD {kp: 9.0, kd: 6.0}
tangential: !DampedMotion {damping: 1.0}
simulator: {integration_scheme: runge_kutta5, accuracy: 1.0e-10, max_step_size: 0.01}
"""


def _CriticallyDamped(x0, v0, pole, t):
    return (x0 + (v0 + pole * x0) * t) * np.exp(-pole * t)


def _OffTarget(scenario, turn=0.25):
    """The scenario resolved (placement, IK start with the axis on its target), then started
    with the last wrist joint but one turned by `turn` rad: the axis starts off its target."""
    resolved = ps.ResolveScenario(scenario)
    q0 = np.array(resolved.initial_positions)
    q0[-2] += turn
    return dc.replace(resolved, initial_positions=q0.tolist())


@needs_arms
@pytest.mark.parametrize(
    "orientation",
    [
        "tool_orientation: !NormalToFacet {axis: [0, 0, 1], kp: 16.0, kd: 8.0, smoothing: 0}",
        "tool_orientation: !NormalToFacet {axis: [0, 0, 1], kp: 16.0, kd: 8.0, smoothing: 0.01}",
        "tool_orientation: !FixedDirection {axis: [0, 0, 1], direction: [0.1, 0, -1],"
        " kp: 16.0, kd: 8.0}",
        "tool_orientation: !NormalToFacet {axis: [0, 0, 1], kp: 16.0, kd: 8.0,"
        " tilt_degrees: 20, tilt_towards: [1, 0, 0]}",
    ],
    ids=["facet_normal", "smoothed_normal", "fixed", "tilted"],
)
def test_axis_and_distance_follow_their_own_closed_forms(orientation):
    """Continuous control on a fixed facet: both axis angles follow theta'' = -16 theta -
    8 theta' (double pole at -4), and xi1 follows xi'' = -9 xi - 6 xi', each to 1e-6; the
    smoothed normal moves with the end-effector (weights exp(-s / L) of the side planes),
    and the angles still follow their closed form (its derivatives are in the law)."""
    scenario = _OffTarget(ps.LoadScenario(data=ON_TOP + PANDA + orientation + "\n"))
    log = ps.simulate(scenario, duration=5.0)
    t, angles = log.time, log.orientation_state
    assert np.max(np.abs(angles[0, :2])) > 0.05  # it starts off its target
    for k in range(2):
        expected = _CriticallyDamped(angles[0, k], angles[0, 2 + k], 4.0, t)
        assert np.max(np.abs(angles[:, k] - expected)) < 1e-6
    x0, v0 = log.transversal_state[0]
    expected = _CriticallyDamped(x0, v0, 3.0, t)
    assert np.max(np.abs(log.transversal_state[:, 0] - expected)) < 1e-6
    np.testing.assert_allclose(log.tool_axis[-1], log.tool_target[-1], atol=1e-6)
    assert log.tool_angle_error[-1] < 1e-6
    if "Fixed" in orientation:
        np.testing.assert_allclose(log.tool_target[-1], np.array([0.1, 0, -1]) / np.hypot(0.1, 1))
    elif "tilt" in orientation:  # 20 degrees from the normal, leaning towards +x
        tilt = np.radians(20.0)
        np.testing.assert_allclose(
            log.tool_target[-1], [np.sin(tilt), 0.0, -np.cos(tilt)], atol=1e-15
        )
    elif "smoothing: 0}" in orientation:
        np.testing.assert_allclose(log.tool_target[-1], [0.0, 0.0, -1.0], atol=1e-15)
    else:  # the smoothed normal moved with y (the side planes' weights): a moving target
        assert np.ptp(log.tool_target[:, 0]) > 1e-3
        field = SmoothedNormalTarget(log.polytope.normals, log.polytope.offsets, 0.01)
        np.testing.assert_allclose(
            log.tool_target[-1], -field.Normal(log.end_effector[-1]), atol=1e-12
        )


def test_an_arm_with_fewer_than_five_joints_is_named():
    with pytest.raises(ps.ScenarioError, match="tool_orientation: .* at least 5 joints"):
        ps.LoadScenario(
            filename="plane_point", data="tool_orientation: !NormalToFacet {}\nredundant: null"
        )


def test_selected_joints_cannot_hold_the_axis():
    with pytest.raises(ps.ScenarioError, match="tool_orientation: needs the null-space"):
        ps.LoadScenario(
            data=ON_TOP + PANDA + "tool_orientation: !NormalToFacet {}\n"
            "redundant: !SelectedJoints {joints: [3, 4, 5, 6]}\n"
        )


@pytest.mark.parametrize(
    "data, key",
    [
        ("tool_orientation: !NormalToFacet {axis: [0, 0, 0]}", "tool_orientation.axis"),
        ("tool_orientation: !NormalToFacet {tilt_degrees: 95}", "tool_orientation.tilt_degrees"),
        ("tool_orientation: !NormalToFacet {kp: -1}", "tool_orientation.kp"),
        ("tool_orientation: !FixedDirection {direction: [0, 0, 0]}", "tool_orientation.direction"),
    ],
)
def test_bad_tool_orientation_values_are_named(data, key):
    with pytest.raises(ps.ScenarioError, match=key):
        ps.LoadScenario(data=ON_TOP + PANDA + data + "\n")


# -- the targets' derivatives ------------------------------------------------------------------


def _FiniteDifferences(f, h):
    """(f'(0), f''(0)) by central differences."""
    plus, zero, minus = f(h), f(0.0), f(-h)
    return (plus - minus) / (2 * h), (plus - 2 * zero + minus) / h**2


@pytest.mark.parametrize(
    "polytope, y0",
    [
        (ps.Polytope.box(np.full(3, 0.1), np.full(3, 0.2)), [0.203, 0.195, 0.15]),  # a ridge
        (ps.Polytope.sphere(np.full(3, 0.15), 0.05, 1200), [0.19, 0.18, 0.17]),
    ],
    ids=["cube_ridge", "sphere"],
)
def test_smoothed_normal_derivatives_match_finite_differences(polytope, y0):
    """d_0' = D ydot and d_0'' = L yddot + c along y(t) = y0 + v t + a t^2 / 2, and the frame
    (c_1, c_2) with its derivatives, against central differences (h = 1e-4 s)."""
    target = SmoothedNormalTarget(polytope.normals, polytope.offsets, 0.005, 0.3, [0, 0, 1])
    y0, v, a = np.array(y0), np.array([0.01, 0.05, -0.02]), np.array([0.3, -0.2, 0.1])
    direction = target.Direction(y0, v, None)

    def Normal(t):
        return -target.Normal(y0 + v * t + 0.5 * a * t * t)

    rate, acceleration = _FiniteDifferences(Normal, 1e-4)
    scale = np.abs(acceleration).max()
    np.testing.assert_allclose(direction.rate, rate, atol=1e-6 * max(1.0, scale))
    np.testing.assert_allclose(
        direction.linear @ a + direction.constant, acceleration, atol=3e-6 * max(1.0, scale)
    )

    def Frame(t):
        return target.Frame(target.Direction(y0 + v * t + 0.5 * a * t * t, v + a * t, None))[1]

    _, c, c_dot, c_ddot = target.Frame(direction)
    rate, acceleration = _FiniteDifferences(Frame, 1e-4)
    np.testing.assert_allclose(c_dot, rate, atol=1e-6 * max(1.0, scale))
    affine = c_ddot[:, :, 0] + (c_ddot[:, :, 1:] - c_ddot[:, :, :1]) @ a
    np.testing.assert_allclose(affine, acceleration, atol=3e-6 * max(1.0, scale))
    # (d, b_1, b_2) orthonormal: c_k normal to d and to each other
    d = target.Frame(direction)[0]
    np.testing.assert_allclose(c @ c.T, np.eye(2), atol=1e-14)
    np.testing.assert_allclose(c @ d, 0.0, atol=1e-14)


def test_smoothed_normal_is_the_facet_normal_away_from_ridges_and_the_sphere_normal():
    """On a cube face 4 cm from every ridge, L = 2 mm: within exp(-20) of the face's normal;
    on the 12000-facet sphere, L = 0.5 mm: within 0.02 degrees of the radial direction."""
    cube = ps.Polytope.box(np.full(3, 0.1), np.full(3, 0.2))
    field = SmoothedNormalTarget(cube.normals, cube.offsets, 0.002)
    np.testing.assert_allclose(field.Normal(np.array([0.2, 0.16, 0.14])), [1, 0, 0], atol=3e-9)
    sphere = ps.Polytope.sphere(np.full(3, 0.15), 0.05, 12000)
    field = SmoothedNormalTarget(sphere.normals, sphere.offsets, 0.0005)
    rng = np.random.default_rng(3)
    directions = rng.normal(size=(50, 3))
    directions /= np.linalg.norm(directions, axis=1)[:, None]
    worst = max(
        np.degrees(np.arccos(np.clip(field.Normal(0.15 + 0.05 * u) @ u, -1, 1)))
        for u in directions
    )
    assert worst < 0.02


def test_blend_is_a_quintic_great_circle_turn():
    """BlendDirection: d(t) on the great circle from d_s to d_j, its rate and acceleration
    against central differences, peak rate 1.875 phi / T_b, at rest at both ends."""
    d_s, d_j = np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0])
    signal = np.concatenate([d_s, d_j, [2.0, 0.5]])
    for t in (2.05, 2.2, 2.25, 2.4):
        blend = BlendDirection(signal, t)
        rate, acceleration = _FiniteDifferences(
            lambda h, t=t: BlendDirection(signal, t + h).direction, 1e-5
        )
        np.testing.assert_allclose(blend.rate, rate, atol=1e-7)
        np.testing.assert_allclose(blend.constant, acceleration, atol=1e-3)
        assert abs(np.linalg.norm(blend.direction) - 1) < 1e-15 and abs(blend.direction[2]) == 0
    peak = max(np.linalg.norm(BlendDirection(signal, t).rate) for t in np.linspace(2, 2.5, 501))
    assert peak == pytest.approx(1.875 * (np.pi / 2) / 0.5, rel=1e-5)
    for t in (1.9, 2.0, 2.5, 3.0):
        still = BlendDirection(signal, t)
        assert np.linalg.norm(still.rate) < 1e-12 and np.linalg.norm(still.constant) < 1e-12
    np.testing.assert_allclose(BlendDirection(signal, 2.5).direction, d_j, atol=1e-15)


# -- across switches: the shipped scenarios ----------------------------------------------------


@needs_arms
def test_axis_follows_its_closed_form_through_a_switch_and_its_blend():
    """Continuous control on the cube's meridian: the facet switches at ~0.97 s and the
    target turns 90 degrees in 0.5 s, yet both axis angles follow their PD's closed form
    (theta'' = -16 theta - 8 theta', from the IK start's 1e-4 rad) to 1e-6 rad: the blend's
    rate and acceleration are in the law. After it, the axis is on the new facet's normal."""
    scenario = ps.LoadScenario(
        filename="panda_cube_path_normal",
        data="control_period: 0.0\nlog_period: 0.005\nsimulator: {integration_scheme: "
        "runge_kutta5, accuracy: 1.0e-10, max_step_size: 0.005}\n",
    )
    log = ps.simulate(scenario, duration=2.2)
    t, angles = log.time, log.orientation_state
    assert len(log.switch_times) == 1 and 0.9 < log.switch_times[0] < 1.0
    for k in range(2):
        expected = _CriticallyDamped(angles[0, k], angles[0, 2 + k], 4.0, t)
        assert np.max(np.abs(angles[:, k] - expected)) < 1e-6
    turning = (t > log.switch_times[0]) & (t < log.switch_times[0] + 0.5)
    assert np.degrees(log.tool_angle_to_facet_normal[turning]).max() > 80  # it did turn
    assert np.degrees(log.tool_angle_to_facet_normal[t > log.switch_times[0] + 0.5]).max() < 1e-3


@needs_arms
def test_panda_cube_path_normal_holds_the_tool_normal_to_each_side():
    """As shipped (10 ms): three ridges; from 1 s after each switch the axis is within
    0.5 degrees of the side's normal (measured 0.010); no torque saturation; peak axis rate
    at the ridges the blend's 1.875 x 90 degrees / 0.5 s; the distance from the path no worse
    than without the axis held (same arm, frame and start)."""
    scenario = ps.LoadScenario(filename="panda_cube_path_normal")
    log = ps.simulate(scenario)
    t = log.time
    assert len(log.switch_times) == 3
    settled = t > log.switch_times[0] + 1.0
    for switch in log.switch_times:
        settled &= ~((t >= switch) & (t < switch + 1.0))
    assert settled.sum() > 150
    assert np.degrees(log.tool_angle_to_facet_normal[settled]).max() < 0.05
    assert np.degrees(log.tool_angle_error).max() < 0.1
    assert log.saturated_time == 0.0
    rate = np.linalg.norm(np.gradient(log.tool_axis, t, axis=0), axis=1)
    assert rate.max() == pytest.approx(1.875 * (np.pi / 2) / 0.5, rel=0.03)
    point_only = ps.simulate(dc.replace(log.resolved_scenario, tool_orientation=None))
    np.testing.assert_allclose(point_only.switch_times, log.switch_times, atol=0.011)

    way_points = np.array(scenario.tangential.path.way_points)

    def PathDistance(run):  # from the polyline, once on the part (t > 2 s)
        y = run.end_effector[run.time > 2.0]
        distance = np.full(len(y), np.inf)
        for a, b in zip(way_points, np.roll(way_points, -1, axis=0), strict=True):
            s = np.clip((y - a) @ (b - a) / ((b - a) @ (b - a)), 0.0, 1.0)
            distance = np.minimum(distance, np.linalg.norm(y - a - s[:, None] * (b - a), axis=1))
        return distance.max()

    # measured 3.80 mm with the axis held against 3.87 mm without (the corners'); the
    # in-facet offset eps1 grows from 6.5 to 23 um (the sampled turns of the wrist)
    assert PathDistance(log) <= 1.02 * PathDistance(point_only)
    assert np.abs(log.path_state[t > 2.0, 0]).max() < 5e-5


@needs_arms
def test_ur5_sphere_normal_follows_the_smoothed_normal_without_chattering():
    """As shipped (10 ms, 12000 facets, 30-odd switches): the axis within 0.5 degrees of the
    smoothed normal throughout (measured 0.034) and of the sphere's own normal after 1 s; it
    starts turning with its target (theta' = 0 at t = 0), and the angle rates stay below
    0.01 rad/s (no chattering at the switches)."""
    log = ps.simulate(ps.LoadScenario(filename="ur5_sphere_normal"))
    t = log.time
    assert len(log.switch_times) > 20
    assert np.degrees(log.tool_angle_error).max() < 0.5
    center = np.full(3, 0.15)
    radial = -(log.end_effector - center)
    radial /= np.linalg.norm(radial, axis=1)[:, None]
    to_sphere = np.arccos(np.clip(np.einsum("ij,ij->i", radial, log.tool_axis), -1, 1))
    assert np.degrees(to_sphere[t > 1.0]).max() < 0.5
    assert np.abs(log.orientation_state[0, 2:]).max() < 1e-6
    assert np.abs(log.orientation_state[:, 2:]).max() < 0.01
    assert log.saturated_time == 0.0


# -- the scenario's checks and the drawing -------------------------------------------------------


@pytest.mark.parametrize(
    "data, key",
    [
        ("tool_orientation: !NormalToFacet {blend_time: -1}", "tool_orientation.blend_time"),
        ("tool_orientation: !NormalToFacet {smoothing: -0.1}", "tool_orientation.smoothing"),
        ("tool_orientation: !NormalToFacet {tilt_towards: [0, 0, 0]}", "tool_orientation.tilt"),
        # a value Drake's YAML loader cannot convert: the key is named too
        ("tool_orientation: !NormalToFacet {blend_time: fast}", "tool_orientation.blend_time: "),
    ],
)
def test_bad_blend_values_are_named(data, key):
    with pytest.raises(ps.ScenarioError, match=key):
        ps.LoadScenario(data=ON_TOP + PANDA + data + "\n")


@needs_arms
def test_a_helper_direction_along_the_normal_is_named():
    """tilt_towards along the held facet's normal leaves the angles' frame undefined."""
    scenario = ps.LoadScenario(
        data=ON_TOP + PANDA + "tool_orientation: !NormalToFacet {tilt_towards: [0, 0, 1]}\n"
    )
    with pytest.raises(ps.ScenarioError, match="tool_orientation: .*tilt_towards"):
        ps.BuildPolytopeStabilization(scenario)


@needs_arms
def test_the_tool_axis_is_drawn_on_the_end_effector():
    built = ps.BuildPolytopeStabilization(ps.LoadScenario(filename="panda_cube_path_normal"))
    inspector = built.diagram.GetSubsystemByName("scene_graph").model_inspector()
    names = [inspector.GetName(g) for g in inspector.GetAllGeometryIds()]
    assert any(name.endswith("tool_axis") for name in names)
    assert any(name.endswith("tool_tip") for name in names)


@needs_arms
def test_the_command_line_reports_the_tool_axis(capsys):
    from polystab_drake.cli import main

    assert main(["run", "panda_cube_path_normal", "--duration", "0.2"]) == 0
    line = [x for x in capsys.readouterr().out.splitlines() if x.startswith("tool axis")]
    assert len(line) == 1 and "deg from its target at most" in line[0]


def test_a_switch_during_a_blend_starts_the_next_one_where_the_target_is():
    """FacetNormalBlend: passes the facet's normal through before its first update; a switch
    starts a blend at its update time; a second switch mid-blend starts from the current
    direction (no jump), and the target ends on the last facet's normal."""
    from polystab_drake.systems.facet_signal import PackPolytopeFacet

    cube = ps.Polytope.box(np.full(3, 0.1), np.full(3, 0.2))
    facet = {tuple(n): i for i, n in enumerate(np.round(cube.normals).astype(int).tolist())}
    blend = FacetNormalBlend(0.01, 0.5)
    context = blend.CreateDefaultContext()
    port = blend.get_facet_input_port()

    def Show(normal, t):
        context.SetTime(t)
        port.FixValue(context, PackPolytopeFacet(cube, facet[normal]))
        blend.ExecuteForcedEvents(context)
        return BlendDirection(blend.get_blend_output_port().Eval(context), t).direction

    port.FixValue(context, PackPolytopeFacet(cube, facet[(1, 0, 0)]))
    signal = blend.get_blend_output_port().Eval(context)
    np.testing.assert_allclose(BlendDirection(signal, 0.0).direction, [-1, 0, 0])  # passes
    np.testing.assert_allclose(Show((1, 0, 0), 0.0), [-1, 0, 0])
    np.testing.assert_allclose(Show((0, -1, 0), 1.0), [-1, 0, 0], atol=1e-15)  # starts
    middle = BlendDirection(blend.get_blend_output_port().Eval(context), 1.2).direction
    assert 10 < np.degrees(np.arccos(-middle[0])) < 80
    np.testing.assert_allclose(Show((0, 0, 1), 1.2), middle, atol=1e-15)  # no jump
    np.testing.assert_allclose(Show((0, 0, 1), 1.7), [0, 0, -1], atol=1e-15)


@needs_arms
def test_a_start_out_of_reach_with_the_axis_names_both_gaps():
    scenario = ps.LoadScenario(
        data=PANDA + "polytope: !Box {lower: [0.1, 0.1, 0.1], upper: [0.2, 0.2, 0.2]}\n"
        "task_frame: {translation: [0.5, 0.0, -0.3]}\n"
        "initial_end_effector_position: [0.15, 0.15, 0.05]\n"
        "tangential: !DampedMotion {damping: 1.0}\n"
        "tool_orientation: !NormalToFacet {}\n"
    )
    with pytest.raises(
        ps.ScenarioError,
        match=r"initial_end_effector_position: .* with the tool axis along its target: the best "
        r"start found is [0-9.]+ m from it with the axis [0-9.]+ degrees off",
    ):
        ps.BuildPolytopeStabilization(scenario)
