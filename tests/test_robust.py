"""Robust transversal control and friction in the loop: structure, laws, closed loops."""

import dataclasses as dc

import numpy as np
import pytest
from conftest import DIAGRAMS

import polystab_drake.systems.robust as robust
from polystab_drake.scenarios import PD, PID, LoadScenario
from polystab_drake.simulation import simulate

GRID = [(x1, x2) for x1 in np.linspace(-0.05, 0.05, 7) for x2 in np.linspace(-0.2, 0.2, 5)]


def _Evaluate(system, xi, integral):
    context = system.CreateDefaultContext()
    system.get_transversal_state_input_port().FixValue(context, np.asarray(xi, dtype=float))
    system.SetIntegral(context, integral)
    command = system.get_transversal_command_output_port().Eval(context)[0]
    derivative = system.EvalTimeDerivatives(context).CopyToVector()[0]
    return command, derivative


@pytest.mark.parametrize("make", [robust.TransversalPID, robust.TransversalLyapunovRedesign])
def test_structure(make):
    system = make()
    assert system.num_input_ports() == 1 and system.num_output_ports() == 1
    assert system.get_transversal_state_input_port().get_name() == "transversal_state"
    assert system.get_transversal_state_input_port().size() == 2
    assert system.get_transversal_command_output_port().get_name() == "transversal_command"
    assert system.get_transversal_command_output_port().size() == 1
    context = system.CreateDefaultContext()
    assert context.num_continuous_states() == 1 and context.num_discrete_state_groups() == 0
    with_reset = make(reset_on_facet_switch=True)
    assert with_reset.num_input_ports() == 2
    assert with_reset.get_facet_input_port().get_name() == "facet"
    assert with_reset.CreateDefaultContext().num_discrete_state_groups() == 1
    # No feedthrough from the facet input: a selector may read the controller.
    assert not with_reset.HasDirectFeedthrough(1, 0)


def test_pid_law_and_anti_windup():
    kp, ki, kd, limit = 9.0, 12.0, 6.0, 0.05
    system = robust.TransversalPID(kp, ki, kd, integral_limit=limit)
    for xi in GRID:
        for integral in [-0.03, 0.0, 0.02]:
            command, derivative = _Evaluate(system, xi, integral)
            assert command == pytest.approx(-kp * xi[0] - kd * xi[1] - ki * integral, abs=1e-12)
            assert derivative == pytest.approx(xi[0], abs=1e-12)
    # At the clamp the integral stops growing outward but may unwind.
    assert _Evaluate(system, (0.01, 0.0), limit)[1] == 0.0
    assert _Evaluate(system, (-0.01, 0.0), limit)[1] == pytest.approx(-0.01, abs=1e-12)
    assert _Evaluate(system, (-0.01, 0.0), -limit)[1] == 0.0


def test_lyapunov_matrix():
    for kp, kd in [(9.0, 6.0), (29.0, 6.0), (65.0, 16.0)]:
        P = robust.NominalLyapunovMatrix(kp, kd)
        A = np.array([[0.0, 1.0], [-kp, -kd]])
        np.testing.assert_allclose(A.T @ P + P @ A, -np.eye(2), atol=1e-12)
        np.testing.assert_allclose(P, P.T, atol=1e-15)
        assert np.all(np.linalg.eigvalsh(P) > 0)


def test_redesign_law():
    kp, ki, kd, rho, mu = 29.0, 12.0, 6.0, 0.2, 1e-4
    system = robust.TransversalLyapunovRedesign(kp, ki, kd, bound=rho, boundary_layer=mu)
    P = robust.NominalLyapunovMatrix(kp, kd)
    fine = [(x1, x2) for x1 in np.linspace(-1e-3, 1e-3, 9) for x2 in np.linspace(-2e-3, 2e-3, 5)]
    for xi in GRID + fine:
        w = 2.0 * np.array([0.0, 1.0]) @ P @ np.asarray(xi)
        expected = -rho * np.sign(w) if rho * abs(w) >= mu else -(rho**2) * w / mu
        expected += -kp * xi[0] - kd * xi[1] - ki * 0.01
        command, derivative = _Evaluate(system, xi, 0.01)
        assert command == pytest.approx(expected, abs=1e-12)
        assert derivative == pytest.approx(xi[0], abs=1e-12)


def test_redesign_continuous_at_boundary_layer():
    rho, mu = 0.2, 1e-4
    w_edge = mu / rho
    for sign in [-1.0, 1.0]:
        for eps in [1e-9, 1e-12]:
            inside = robust.LyapunovRedesignCommand(sign * (w_edge - eps), rho, mu)
            outside = robust.LyapunovRedesignCommand(sign * (w_edge + eps), rho, mu)
            assert abs(inside - outside) < 1e-12 + rho**2 / mu * 2 * eps
        assert robust.LyapunovRedesignCommand(sign * w_edge, rho, mu) == pytest.approx(-sign * rho)


def _SteadyDistance(log, start, stop):
    window = (log.time >= start) & (log.time <= stop)
    return float(np.abs(log.transversal_state[window, 0]).mean())


@pytest.fixture(scope="module")
def nominal_friction_log():
    return simulate(LoadScenario(filename=DIAGRAMS / "plane_friction.yaml"))


def test_friction_drift_does_not_decay(nominal_friction_log):
    log = nominal_friction_log
    late = _SteadyDistance(log, log.time[-1] - 2.0, log.time[-1])
    early = _SteadyDistance(log, 3.0, 5.0)
    # Measured: 4.63 mm in both windows: the joints stick.
    assert late / early > 0.5
    assert 3e-3 < late < 7e-3


def test_robust_removes_drift(nominal_friction_log):
    log = simulate(LoadScenario(filename=DIAGRAMS / "plane_friction_robust.yaml"))
    nominal = _SteadyDistance(
        nominal_friction_log, nominal_friction_log.time[-1] - 2.0, nominal_friction_log.time[-1]
    )
    late = _SteadyDistance(log, log.time[-1] - 2.0, log.time[-1])
    # Measured: 0.06 mm against 4.63 mm (about 80x).
    assert late < nominal / 10.0
    from polystab_drake.factory import BuildPolytopeStabilization, PlantEffortLimits

    limits = PlantEffortLimits(BuildPolytopeStabilization(log.scenario).plant)
    assert np.all(np.abs(log.torque).max(axis=0) < limits)
    assert log.saturated_time == 0.0
    # Smooth: no chattering of the held torque once settled.
    late_steps = np.abs(np.diff(log.torque[log.time > log.time[-1] / 2], axis=0))
    assert late_steps.max() < 1e-3


@pytest.mark.parametrize("transversal", ["pid", "redesign"])
def test_converges_without_friction(transversal):
    """Without friction the loop is linear near the plane: xi1 -> 0 (the slowest pole, the
    integral's, is about -0.4 1/s, so the run is long)."""
    if transversal == "pid":
        scenario = LoadScenario(filename=DIAGRAMS / "plane_point.yaml")
        scenario = dc.replace(scenario, transversal=PID(kp=9.0, ki=12.0, kd=6.0))
    else:
        scenario = LoadScenario(filename=DIAGRAMS / "plane_friction_robust.yaml")
        scenario = dc.replace(scenario, friction=None)
    log = simulate(scenario, duration=30.0)
    assert abs(log.transversal_state[-1, 0]) < 1e-6


def test_torque_limits_saturate():
    scenario = LoadScenario(filename=DIAGRAMS / "plane_point.yaml")
    scenario = dc.replace(scenario, transversal=PD(kp=4000.0, kd=120.0))
    log = simulate(scenario, duration=0.2)
    assert log.saturated_time > 0.0
    assert np.all(np.abs(log.torque).max(axis=0) <= [40.0, 40.0, 15.0, 5.0])
