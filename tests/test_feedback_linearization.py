"""Transverse feedback linearization on one facet: structure, then exactness (section 3.1).

On a facet the closed loop is exactly linear (eq. 3.8): xi1'' = v_transversal,
eta1'' = v_tangential, q4'' = v_wrist. With PD laws each is a linear ODE with a closed-form
solution, so the simulated states must match it to integrator accuracy.
"""

import dataclasses as dc

import numpy as np
import pytest
from test_arms import PANDA, needs_arms

import polystab_drake as ps
from polystab_drake.scenarios import SimulatorSettings
from polystab_drake.systems.controllers import LqrGains
from polystab_drake.systems.facet_signal import UnpackFacet


@pytest.fixture(scope="module")
def plane_point(diagrams_dir):
    return ps.LoadScenario(filename=diagrams_dir / "plane_point.yaml")


def CriticallyDampedSolution(x0, xdot0, pole, t):
    """x'' = -pole^2 x - 2 pole x' (double root at -pole) from (x0, xdot0)."""
    return (x0 + (xdot0 + pole * x0) * t) * np.exp(-pole * t)


def test_ports_and_no_feedthrough_from_commands_to_states(plane_point):
    built = ps.BuildPolytopeStabilization(plane_point)
    linearization = built.subsystem("feedback_linearization")
    sizes = {
        linearization.get_input_port(i).get_name(): linearization.get_input_port(i).size()
        for i in range(linearization.num_input_ports())
    }
    assert sizes == {
        "arm_state": 8,
        "facet": 11,
        "transversal_command": 1,
        "tangential_command": 2,
        "redundant_command": 1,
    }
    commands = [
        linearization.get_transversal_command_input_port(),
        linearization.get_tangential_command_input_port(),
        linearization.get_redundant_command_input_port(),
    ]
    states = [
        linearization.get_transversal_state_output_port(),
        linearization.get_tangential_state_output_port(),
        linearization.get_redundant_state_output_port(),
        linearization.get_end_effector_state_output_port(),
    ]
    for command in commands:
        for state in states:
            assert not linearization.HasDirectFeedthrough(command.get_index(), state.get_index())
        assert linearization.HasDirectFeedthrough(
            command.get_index(), linearization.get_torque_output_port().get_index()
        )


def test_the_tool_target_signal_port_is_none_unless_the_target_has_a_signal(plane_point):
    linearization = ps.BuildPolytopeStabilization(plane_point).subsystem("feedback_linearization")
    assert not linearization.has_tool_axis()
    assert linearization.get_tool_target_signal_input_port() is None
    assert not linearization.HasInputPort("tool_target_signal")


@needs_arms
@pytest.mark.parametrize("blend_time, has_signal", [(0.0, False), (0.5, True)])
def test_a_held_tool_axis_has_the_signal_port_only_for_a_blend(blend_time, has_signal):
    scenario = ps.LoadScenario(
        data="polytope: !Box {lower: [0.1, 0.1, 0.1], upper: [0.2, 0.2, 0.2]}\n"
        "selection: {fixed_facet_normal: [0.0, 0.0, 1.0]}\ntask_frame: !Auto {}\n"
        "initial_end_effector_position: [0.15, 0.15, 0.23]\n"
        f"{PANDA}tool_orientation: !NormalToFacet {{blend_time: {blend_time}}}\n"
    )
    built = ps.BuildPolytopeStabilization(scenario)
    linearization = built.subsystem("feedback_linearization")
    assert linearization.has_tool_axis()
    port = linearization.get_tool_target_signal_input_port()
    assert linearization.HasInputPort("tool_target_signal") == has_signal
    assert (port is not None) == has_signal
    if has_signal:
        assert port.get_name() == "tool_target_signal" and port.size() > 0


def test_torque_makes_facet_dynamics_double_integrators(plane_point):
    """At random states, the plant's accelerations under the torque satisfy eq. (3.8)."""
    built = ps.BuildPolytopeStabilization(dc.replace(plane_point, control_period=0.0))
    plant, diagram = built.plant, built.diagram
    linearization = built.subsystem("feedback_linearization")
    context = diagram.CreateDefaultContext()
    plant_context = plant.GetMyMutableContextFromRoot(context)
    lin_context = linearization.GetMyContextFromRoot(context)
    rng = np.random.default_rng(7)
    for _ in range(10):
        q = np.array(plane_point.initial_positions) + rng.uniform(-0.2, 0.2, 4)
        v = rng.uniform(-1.0, 1.0, 4)
        plant.SetPositions(plant_context, q)
        plant.SetVelocities(plant_context, v)
        derivatives = diagram.EvalTimeDerivatives(context)
        accelerations = derivatives.get_vector().CopyToVector()[-4:]
        kinematics = linearization.EvalTaskKinematics(lin_context)
        facet = UnpackFacet(linearization.get_facet_input_port().Eval(lin_context))
        task_acceleration = kinematics.jacobian @ accelerations + kinematics.jacobian_dot_times_v
        xi = linearization.get_transversal_state_output_port().Eval(lin_context)
        eta = linearization.get_tangential_state_output_port().Eval(lin_context)
        zeta = linearization.get_redundant_state_output_port().Eval(lin_context)
        target = np.asarray(plane_point.tangential.target)
        Q = facet.tangent_basis
        np.testing.assert_allclose(
            facet.normal @ task_acceleration, -9.0 * xi[0] - 6.0 * xi[1], atol=1e-9
        )
        np.testing.assert_allclose(
            Q @ task_acceleration, -1.0 * (eta[:2] - Q @ target) - 2.0 * eta[2:], atol=1e-9
        )
        np.testing.assert_allclose(
            accelerations[3],
            -16.0 * (zeta[0] - plane_point.initial_positions[3]) - 8.0 * zeta[1],
            atol=1e-9,
        )


def test_closed_loop_on_plane_is_exactly_linear(plane_point):
    """Continuous controller: xi1, eta1 and the wrist follow their closed forms to 1e-6."""
    wrist_setpoint = plane_point.initial_positions[3] + 0.2
    scenario = dc.replace(
        plane_point,
        control_period=0.0,
        log_period=0.01,
        redundant=dc.replace(plane_point.redundant, setpoints=[wrist_setpoint]),
        simulator=SimulatorSettings(
            integration_scheme="runge_kutta5", accuracy=1e-12, max_step_size=0.01
        ),
    )
    log = ps.simulate(scenario, duration=5.0)
    t = log.time
    xi1 = log.transversal_state[:, 0]
    assert xi1[0] == pytest.approx(0.05, abs=2e-4)  # starts 5 cm off the plane
    expected_xi1 = CriticallyDampedSolution(xi1[0], log.transversal_state[0, 1], 3.0, t)
    assert np.max(np.abs(xi1 - expected_xi1)) < 1e-6
    Q = log.polytope.tangent_bases[log.facet[0]]
    eta_target = Q @ np.asarray(plane_point.tangential.target)
    for k in range(2):
        expected = eta_target[k] + CriticallyDampedSolution(
            log.tangential_state[0, k] - eta_target[k], log.tangential_state[0, 2 + k], 1.0, t
        )
        assert np.max(np.abs(log.tangential_state[:, k] - expected)) < 1e-6
    expected_wrist = wrist_setpoint + CriticallyDampedSolution(-0.2, 0.0, 4.0, t)
    assert np.max(np.abs(log.q[:, 3] - expected_wrist)) < 1e-6
    assert abs(log.q[-1, 3] - wrist_setpoint) < 1e-6


def test_zero_order_hold_at_10_ms_reaches_the_plane(plane_point):
    log = ps.simulate(plane_point)
    distance = np.abs(log.transversal_state[:, 0])
    assert np.diff(log.time)[0] == pytest.approx(0.01)
    assert distance[-1] < 1e-4
    assert log.time_to_reach(1e-4) < plane_point.duration
    # the tangential PD brings the end-effector to the target point too
    assert np.linalg.norm(log.end_effector[-1] - plane_point.tangential.target) < 1e-3


def test_simulate_twice_gives_identical_logs(plane_point):
    first = ps.simulate(plane_point, duration=1.0)
    second = ps.simulate(plane_point, duration=1.0)
    for name in ["time", "q", "v", "end_effector", "facet", "torque", "transversal_state"]:
        np.testing.assert_array_equal(getattr(first, name), getattr(second, name))


def test_log_shapes(plane_point):
    log = ps.simulate(plane_point, duration=0.5)
    k = len(log.time)
    assert k == 51
    assert log.q.shape == log.v.shape == log.torque.shape == (k, 4)
    assert log.end_effector.shape == (k, 3)
    assert log.facet.shape == (k,)
    assert log.polytope.num_facets == 6


def test_lqr_gains_match_the_closed_form():
    # Double integrator, Q = diag(q1, q2), R = 1: k1 = sqrt(q1), k2 = sqrt(q2 + 2 sqrt(q1)).
    kp, kd = LqrGains(10.0, 1.0)
    assert kp == pytest.approx(np.sqrt(10.0), rel=1e-9)
    assert kd == pytest.approx(np.sqrt(10.0 + 2.0 * np.sqrt(10.0)), rel=1e-9)
