"""The tool axis held normal to the facet (or along a fixed direction): two more exactly
linearized outputs, decoupled from (xi, eta) (systems/tool_orientation.py)."""

import dataclasses as dc

import numpy as np
import pytest
from test_arms import PANDA, needs_arms

import polystab_drake as ps
from polystab_drake.systems.tool_orientation import SmoothedNormalTarget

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
    resolved = ps.BuildPolytopeStabilization(scenario).scenario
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
    ],
    ids=["facet_normal", "smoothed_normal", "fixed"],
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
