"""The feedback linearization and the state it reads, from a resolved scenario:

    plant state -> [measurement: noise, delay] -> [state_predictor: one period ahead]
        -> feedback_linearization (the model's torque, tool axis with tool_orientation)

One `Add...` per concern, each adding its systems to a builder and returning the ports it
creates (build stage, `diagram.py`).
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RigidTransform
from pydrake.systems.framework import DiagramBuilder, OutputPort

from polystab_drake import scenarios as schema
from polystab_drake.geometry import Polytope
from polystab_drake.scenarios import Scenario, ScenarioError
from polystab_drake.systems.constrained_torque import ConstrainedAccelerations, JointLimits
from polystab_drake.systems.disturbance_observer import JointDisturbanceObserver
from polystab_drake.systems.end_effector_position import EndEffectorPosition
from polystab_drake.systems.feedback_linearization import TransverseFeedbackLinearization
from polystab_drake.systems.measurement import MeasuredState
from polystab_drake.systems.sampled_data import OnePeriodStatePredictor

from .parts import MakeToolTarget
from .plant import ArmPlant


def AddFeedbackLinearization(
    builder: DiagramBuilder,
    scenario: Scenario,
    arm_plant: ArmPlant,
    X_WT: RigidTransform,
    polytope: Polytope,
) -> TransverseFeedbackLinearization:
    """Adds ``feedback_linearization`` on the controller's model: the decoupling of the
    resolved redundancy, the held torque of sampled-data control, the tool axis and its
    delay-compensated evaluation time with `tool_orientation`. Its ports are wired by the
    laws' `Add...` functions."""
    control_period = scenario.control_period
    null_space = isinstance(scenario.redundant, schema.NullSpace)
    tool_time = {}
    if (
        scenario.tool_orientation is not None
        and scenario.computation_delay
        and scenario.delay_compensation
    ):
        tool_time = {"tool_time_offset": control_period}
    return builder.AddNamedSystem(
        "feedback_linearization",
        TransverseFeedbackLinearization(
            arm_plant.model,
            arm_plant.model_arm.end_effector_frame,
            X_WT,
            redundant_joints=[] if null_space else scenario.redundant.joints,
            p_FE=arm_plant.arm.end_effector_offset,
            min_singular_value=scenario.min_singular_value,
            null_space=null_space,
            # sampled-data control: the held torque from mid-period model terms
            sampling_period=control_period if scenario.sampled_data_linearization else 0.0,
            **ToolAxisArguments(scenario.tool_orientation, polytope),
            **tool_time,
            constraints=MakeConstrainedSolve(scenario, arm_plant.model),
            # the observer's correction inside the constrained solve (docs/observer.md)
            disturbance_input=(
                scenario.constraints is not None and scenario.disturbance_observer is not None
            ),
        ),
    )


def ModelJointLimits(scenario: Scenario, model) -> JointLimits:
    """The limits `constraints` keeps on the controller's `model` (velocity order; inf for a
    kind switched off or a joint without one): positions less the margin, velocities,
    efforts.

    Raises:
        ScenarioError: a margin of half a joint's range or more (``constraints.margin``).
    """
    config = scenario.constraints
    num_v = model.num_velocities()
    lower, upper = model.GetPositionLowerLimits(), model.GetPositionUpperLimits()
    half_range = 0.5 * (upper - lower)
    if np.any(config.margin >= half_range):
        k = int(np.argmin(half_range))
        raise ScenarioError(
            f"scenario {scenario.name!r}: constraints.margin: {config.margin:g} is not less "
            f"than half joint {k}'s range ({half_range[k]:.4g})"
        )
    infinite = np.full(num_v, np.inf)
    torque = infinite.copy()
    for index in model.GetJointActuatorIndices():
        actuator = model.get_joint_actuator(index)
        torque[actuator.joint().velocity_start()] = actuator.effort_limit()
    return JointLimits(
        lower + config.margin if config.joint_limits else -infinite,
        upper - config.margin if config.joint_limits else infinite,
        model.GetVelocityUpperLimits() if config.velocity_limits else infinite,
        torque if config.torque_limits else infinite,
    )


def MakeConstrainedSolve(scenario: Scenario, model) -> ConstrainedAccelerations | None:
    """The constrained torque solve of `constraints` (None without)."""
    if scenario.constraints is None:
        return None
    return ConstrainedAccelerations(
        ModelJointLimits(scenario, model),
        scenario.control_period,
        braking=scenario.constraints.braking_acceleration,
    )


def ToolAxisArguments(config, polytope) -> dict:
    """The feedback linearization's tool-axis arguments of a (resolved) `tool_orientation`
    config."""
    if config is None:
        return {}
    return {"tool_axis": config.axis, "tool_target": MakeToolTarget(config, polytope)}


def AddMeasurement(
    builder: DiagramBuilder, scenario: Scenario, plant, period: float
) -> OutputPort | None:
    """With measurement noise or delay (`uncertainty`), a `MeasuredState` (``measurement``)
    sampling the plant's state every `period`, and its output port; else None (the
    controller reads the plant's state)."""
    uncertainty = scenario.uncertainty
    state = plant.get_state_output_port()
    if uncertainty is None or not (
        uncertainty.position_noise > 0 or uncertainty.velocity_noise > 0 or uncertainty.delay > 0
    ):
        return None
    delay_steps = 0
    if uncertainty.delay > 0:
        delay_steps = max(1, int(round(uncertainty.delay / period)))
    initial_state = np.concatenate([scenario.initial_positions, scenario.initial_velocities])
    measurement = builder.AddNamedSystem(
        "measurement",
        MeasuredState(
            initial_state,
            period,
            delay_steps=delay_steps,
            position_noise=uncertainty.position_noise,
            velocity_noise=uncertainty.velocity_noise,
            seed=uncertainty.noise_seed,
        ),
    )
    builder.Connect(state, measurement.get_arm_state_input_port())
    return measurement.get_measured_state_output_port()


def AddStatePredictor(
    builder: DiagramBuilder,
    scenario: Scenario,
    model,
    state: OutputPort,
    linearization: TransverseFeedbackLinearization,
) -> OnePeriodStatePredictor | None:
    """Connects the controller's `state` (the plant's or the measured one) to the feedback
    linearization: with a one-sample computation delay and its compensation through a
    ``state_predictor`` (the state one period ahead, docs/sampled_data.md), which it returns
    (`AddControlHold` wires its held-torque input; with ``disturbance_observer``, the
    observer's estimate goes into its model: `_AddActuation` wires it); else directly
    (None)."""
    if not (scenario.computation_delay and scenario.delay_compensation):
        builder.Connect(state, linearization.get_arm_state_input_port())
        return None
    predictor = builder.AddNamedSystem(
        "state_predictor",
        OnePeriodStatePredictor(
            model,
            scenario.control_period,
            disturbance_input=scenario.disturbance_observer is not None,
        ),
    )
    builder.Connect(state, predictor.get_arm_state_input_port())
    builder.Connect(
        predictor.get_predicted_arm_state_output_port(),
        linearization.get_arm_state_input_port(),
    )
    return predictor


def AddTrueEndEffector(builder: DiagramBuilder, plant, arm, X_WT) -> OutputPort:
    """An `EndEffectorPosition` (``true_end_effector``) on the plant's state; its output
    port: the plant's end-effector point in the task frame (logged when the controller's
    state is measured or predicted, so metrics read the true distance)."""
    system = builder.AddNamedSystem(
        "true_end_effector",
        EndEffectorPosition(plant, arm.end_effector_frame, arm.end_effector_offset, X_WT),
    )
    builder.Connect(plant.get_state_output_port(), system.get_arm_state_input_port())
    return system.get_end_effector_position_output_port()


def AddDisturbanceObserver(
    builder: DiagramBuilder,
    scenario: Scenario,
    model,
    state: OutputPort,
    commanded_torque: OutputPort,
) -> JointDisturbanceObserver | None:
    """With ``disturbance_observer``, a `JointDisturbanceObserver` (``disturbance_observer``)
    on the controller's model, reading the controller's measured `state` (not the state
    predictor's) and the law's `commanded_torque`; None without. The caller connects its
    ``torque`` output to the hold and the actuators' torque to its ``applied_torque``."""
    config = scenario.disturbance_observer
    if config is None:
        return None
    observer = builder.AddNamedSystem(
        "disturbance_observer",
        JointDisturbanceObserver(
            model,
            config.bandwidth,
            scenario.control_period,
            initial_velocities=np.asarray(scenario.initial_velocities, dtype=float),
        ),
    )
    builder.Connect(state, observer.get_arm_state_input_port())
    builder.Connect(commanded_torque, observer.get_commanded_torque_input_port())
    return observer
