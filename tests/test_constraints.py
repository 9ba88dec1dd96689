"""The constrained torque solve (``constraints``): one QP per control step that is today's
law whenever that law keeps every limit, and otherwise keeps the joint position, velocity
and torque limits with the channels giving way lowest priority first
(systems/constrained_torque.py)."""

import numpy as np
import pytest
from test_arms import needs_arms

import polystab_drake as ps
from polystab_drake.factory import BuildPolytopeStabilization
from polystab_drake.systems.constrained_torque import ConstrainedAccelerations, JointLimits

NULL_SPACE = "redundant: !NullSpace {kp: 16.0, kd: 8.0}\n"


def _Problem(seed=0, n=7):
    rng = np.random.default_rng(seed)
    B = rng.normal(size=(n, n))
    mass = B @ B.T + n * np.eye(n)
    bias = rng.normal(size=n)
    rows, targets = rng.normal(size=(5, n)), rng.normal(size=5)
    law = np.linalg.lstsq(rows, targets, rcond=None)[0]
    channels = [(rows[:1], targets[:1]), (rows[1:3], targets[1:3]), (rows[3:], targets[3:])]
    return mass, bias, channels, law


def _Limits(n=7, torque=1e3):
    return JointLimits(np.full(n, -2.0), np.full(n, 2.0), np.full(n, 2.0), np.full(n, torque))


def test_the_law_is_returned_as_it_is_when_it_keeps_every_limit():
    mass, bias, channels, law = _Problem()
    solve = ConstrainedAccelerations(_Limits(), 0.01)
    solution = solve.Solve(np.zeros(7), np.zeros(7), mass, bias, channels, law)
    assert not solution.solved and np.all(solution.active == 0)
    assert np.array_equal(solution.accelerations, law)


def test_near_a_limit_the_limits_hold_and_the_lower_priorities_give_way_first():
    """Joint 0 at 1.9 rad moving out at 1.5 rad/s: the QP keeps the barrier (the distance
    to the limit less the margin shrinks by at most 10 % a period), the velocity and torque
    bounds; the surface row is met best, then the tangential rows, then the tool axis."""
    mass, bias, channels, law = _Problem()
    solve = ConstrainedAccelerations(_Limits(), 0.01)
    q, v = np.zeros(7), np.zeros(7)
    q[0], v[0] = 1.9, 1.5
    solution = solve.Solve(q, v, mass, bias, channels, law)
    assert solution.solved and solution.active[0] == 1
    C, lower, upper = solve.Bounds(q, v, mass, bias)
    values = C @ solution.accelerations
    assert np.all(values >= lower - 1e-7) and np.all(values <= upper + 1e-7)
    residuals = [
        np.linalg.norm(rows @ solution.accelerations - target) for rows, target in channels
    ]
    assert residuals[0] < 1e-2 * residuals[1] and residuals[1] < 0.5 * residuals[2]
    q_next = q + 0.01 * v + 0.5e-4 * solution.accelerations
    assert 2.0 - q_next[0] >= 0.9 * (2.0 - q[0]) - 1e-9


def test_past_a_limit_with_too_little_torque_the_barriers_turn_soft_not_the_torque_bounds():
    """Joint 0 already 0.01 rad past its limit less the margin, moving out at 1 rad/s, with
    5 N m: no acceleration keeps the barrier, so its slack gives way and the torque bounds
    hold; the joint is decelerated as hard as the bounds allow (the torque at a bound)."""
    mass, bias, channels, law = _Problem()
    solve = ConstrainedAccelerations(_Limits(torque=5.0), 0.01)
    q, v = np.zeros(7), np.zeros(7)
    q[0], v[0] = 2.01, 1.0
    solution = solve.Solve(q, v, mass, bias, channels, law)
    torque = mass @ solution.accelerations + bias
    assert np.all(np.abs(torque) <= 5.0 + 1e-6)
    assert solution.accelerations[0] < 0 and np.isclose(np.abs(torque).max(), 5.0, atol=1e-6)


def test_a_braking_acceleration_slows_a_joint_while_it_can_still_stop():
    """Joint 0 at 1.5 rad moving out at 1.8 rad/s (limit 2): the barrier alone allows it (the
    law keeps every limit); with a braking acceleration of 2 rad/s^2 the speed after the
    period is within sqrt(2 a d), d the room left after a period at 1.8 rad/s."""
    mass, bias, channels, law = _Problem()
    q, v = np.zeros(7), np.zeros(7)
    q[0], v[0] = 1.5, 1.8
    law = law.copy()
    law[0] = 0.0  # the law keeps the speed
    free = ConstrainedAccelerations(_Limits(), 0.01).Solve(q, v, mass, bias, channels, law)
    assert not free.solved
    braked = ConstrainedAccelerations(_Limits(), 0.01, braking=2.0)
    solution = braked.Solve(q, v, mass, bias, channels, law)
    room = 2.0 - 1.5 - 0.01 * 1.8
    speed = v[0] + 0.01 * solution.accelerations[0]
    assert solution.solved and solution.active[1] >= 1
    assert speed <= np.sqrt(2 * 2.0 * room) + 1e-7 and speed < 1.5
    with pytest.raises(ValueError, match="braking acceleration must be > 0"):
        ConstrainedAccelerations(_Limits(), 0.01, braking=0.0)


def test_with_no_limit_near_the_constrained_run_is_the_unconstrained_one():
    """plane_point (the null-space posture held at the start, as without constraints):
    constraints on, nothing active, the same torques and states to 1e-9."""
    free = ps.simulate(ps.LoadScenario(filename="plane_point", data=NULL_SPACE))
    start = free.resolved_scenario.initial_positions
    posture = f"redundant: !NullSpace {{kp: 16.0, kd: 8.0, posture: {list(start)}}}\n"
    kept = ps.simulate(ps.LoadScenario(filename="plane_point", data=posture + "constraints: {}\n"))
    assert np.all(kept.signals["active_constraints"] == 0)
    assert np.max(np.abs(kept.torque - free.torque)) <= 1e-9
    assert np.max(np.abs(kept.q - free.q)) <= 1e-9


OBSERVER = "disturbance_observer: {bandwidth: 20.0}\n"


def test_with_the_observer_and_no_limit_near_the_constrained_run_is_the_observer_law():
    """plane_point with the disturbance observer and every link 2 % heavier than the model:
    the solve subtracts the estimate itself (as the observer would, after it), nothing is
    active, the same torques and states to 1e-9."""
    tool = "uncertainty: {mass: [0.02]}\n"
    free = ps.simulate(ps.LoadScenario(filename="plane_point", data=NULL_SPACE + OBSERVER + tool))
    start = free.resolved_scenario.initial_positions
    posture = f"redundant: !NullSpace {{kp: 16.0, kd: 8.0, posture: {list(start)}}}\n"
    kept = ps.simulate(
        ps.LoadScenario(
            filename="plane_point", data=posture + OBSERVER + tool + "constraints: {}\n"
        )
    )
    assert np.all(kept.signals["active_constraints"] == 0)
    assert np.max(np.abs(free.signals["disturbance_estimate"])) > 0.05  # the error is felt
    assert np.max(np.abs(kept.torque - free.torque)) <= 1e-9
    assert np.max(np.abs(kept.q - free.q)) <= 1e-9


@needs_arms
def test_with_the_observer_the_solve_keeps_the_limits_for_the_corrected_torque():
    """panda_cube_damped_normal with the observer and a 1 kg tool the controller does not
    know: the torque bounds hold for the torque the observer's correction makes (joint 1 at
    its 87 N m, not beyond: subtracted after the solve, the correction went 4.8 mN m past it)."""
    data = OBSERVER + "uncertainty: {payload_mass: 1.0, payload_center_of_mass: [0, 0, 0.05]}\n"
    scenario = ps.LoadScenario(filename="panda_cube_damped_normal", data=data)
    built = BuildPolytopeStabilization(scenario)
    effort = built.plant.GetEffortUpperLimits()
    log = ps.simulate(scenario, duration=3.0)
    commanded = np.abs(log.signals["commanded_torque"])  # before the actuators' own limits
    assert np.all(commanded <= effort + 1e-9)
    assert np.max(commanded[:, 0]) >= effort[0] - 1e-9  # the bound binds
    assert log.saturated_time == 0.0


@pytest.mark.parametrize(
    "data, message",
    [
        ("constraints: {margin: -0.1}", "constraints.margin: must be >= 0"),
        ("constraints: {joint_limits: maybe}", "joint_limits"),
        ("constraints: {}\ncontrol_period: 0.0", "constraints: needs control_period"),
        ("constraints: {}\nredundant: null", "constraints: needs the null-space"),
        ("constraints: {braking_acceleration: 0.0}", "constraints.braking_acceleration"),
        (
            "constraints: {braking_acceleration: 5.0, joint_limits: false}",
            "braking_acceleration: needs joint_limits",
        ),
    ],
)
def test_bad_constraints_are_named(data, message):
    with pytest.raises(ps.ScenarioError, match=message):
        ps.LoadScenario(filename="plane_point", data=NULL_SPACE + data + "\n")


def test_a_margin_of_half_a_range_is_named():
    scenario = ps.LoadScenario(
        filename="plane_point", data=NULL_SPACE + "constraints: {margin: 10.0}\n"
    )
    with pytest.raises(ps.ScenarioError, match="constraints.margin: 10 is not less than half"):
        ps.BuildPolytopeStabilization(scenario)


@needs_arms
def test_the_panda_slides_over_the_cube_with_the_tool_normal_inside_its_limits():
    """panda_cube_damped_normal's first 4 s: without constraints joint 2 passes its limit at
    0.29 s; with them every joint stays inside its limits (less most of the margin), the
    torques inside the effort limits, and the log says which limits were active."""
    log = ps.simulate(ps.LoadScenario(filename="panda_cube_damped_normal"), duration=4.0)
    built = ps.BuildPolytopeStabilization(log.resolved_scenario)
    plant = built.diagram.GetSubsystemByName("plant")
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    assert np.all(log.q >= lower + 0.04) and np.all(log.q <= upper - 0.04)
    efforts = ps.factory.PlantEffortLimits(plant)
    assert np.all(np.abs(log.torque) <= efforts + 1e-9)
    assert log.signals["active_constraints"].max() >= 1


@needs_arms
def test_the_command_line_and_the_plot_report_the_active_limits(capsys, tmp_path):
    from polystab_drake.cli import main
    from polystab_drake.plotting import PlotRun

    assert main(["run", "panda_cube_damped_normal", "--duration", "0.5"]) == 0
    line = [x for x in capsys.readouterr().out.splitlines() if x.startswith("constraints")]
    assert len(line) == 1 and "active in" in line[0] and "velocity" in line[0]
    log = ps.simulate(
        ps.LoadScenario(filename="plane_point", data=NULL_SPACE + "constraints: {}\n"),
        duration=0.5,
    )
    figure = PlotRun(log, tmp_path / "run.png")
    assert any(ax.get_ylabel() == "active\nlimits" for ax in figure.axes)
