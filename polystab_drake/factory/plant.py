"""The arm and what sits between the controller and it: the plant with the scenario's start
as its default, the zero-order hold (and a computation delay), torque limits, LuGre joint
friction, an external push; the controller's nominal model of the arm.

    controller torque -> zero-order hold [-> computation-delay hold]
        -> [Saturation at the effort limits] -> [LuGre: applied = tau - tau_F(qdot, z)]
        -> plant actuation

The controller does not know the friction: it feedback-linearizes the nominal plant.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.geometry import Cylinder, SceneGraph, Sphere
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import RotationalInertia, SpatialInertia
from pydrake.systems.framework import DiagramBuilder, InputPort, OutputPort
from pydrake.systems.primitives import Demultiplexer, Multiplexer, Saturation, ZeroOrderHold

from polystab_drake import scenarios as schema
from polystab_drake.arm_model import AddArmFromFile, ArmModel, ArmModelError
from polystab_drake.scenarios import Scenario, ScenarioError, ValidateForArm
from polystab_drake.systems.disturbance import EndEffectorForce
from polystab_drake.systems.friction import (
    LuGreFriction,
    MakeLuGreFrictionSymbolic,
    MakeVelocitySelector,
)

from .parts import LuGreJointParameters


class ArmPlant(NamedTuple):
    """The simulated arm in the diagram and the controller's model of it."""

    plant: MultibodyPlant
    """The simulated arm (perturbed with an inertia `uncertainty`)."""
    scene_graph: SceneGraph
    arm: ArmModel
    """The simulated arm's frames and joints."""
    model: MultibodyPlant
    """The controller's model: `plant` itself, or the nominal arm in no diagram."""
    model_arm: ArmModel
    """The model's frames and joints."""


def AddArmPlant(
    builder: DiagramBuilder, scenario: Scenario, nominal: tuple | None = None
) -> ArmPlant:
    """Adds the arm of a resolved `scenario` (a MultibodyPlant and its SceneGraph, named
    ``plant`` and ``scene_graph``), finalized, its default positions the start (so the
    diagram's default context is the experiment's start).

    This is the simulated arm: with an `uncertainty` that changes the links' masses or
    centres of mass, the perturbed arm (its model file rewritten, so its default parameters
    are the perturbed ones), and the controller's model is a second, nominal plant
    (`nominal`, the compute stage's, or `MakeControllerModel`'s); otherwise the controller
    reads the simulated plant itself.

    Raises:
        ScenarioError: the arm cannot be loaded (the message names the key: ``arm.filename``,
            ``arm.end_effector_frame``, ...).
    """
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    perturbation = None
    model = model_arm = None
    if HasInertiaError(scenario.uncertainty):
        model, model_arm = nominal if nominal is not None else MakeControllerModel(scenario)
        if HasLinkInertiaError(scenario.uncertainty):
            perturbation = InertiaPerturbation(
                scenario.uncertainty, MovingLinkNames(model, model_arm)
            )
    arm = _LoadArm(plant, scenario, perturbation, simulated=True)
    if scenario.tool_orientation is not None:
        AddToolAxisGeometry(plant, arm, scenario.tool_orientation.axis)
    plant.Finalize()
    start = np.asarray(scenario.initial_positions, dtype=float)
    plant.SetDefaultPositions(start)
    if model is None:
        return ArmPlant(plant, scene_graph, arm, plant, arm)
    model.SetDefaultPositions(start)
    return ArmPlant(plant, scene_graph, arm, model, model_arm)


def CheckFullyActuated(scenario: Scenario, plant: MultibodyPlant) -> None:
    """Raises a `ScenarioError` unless the arm has one actuator per joint and the scenario's
    per-joint lists (``initial_positions``, ``redundant.joints``, ...) fit its joints."""
    if plant.num_actuators() != plant.num_velocities():
        raise ScenarioError(
            f"scenario {scenario.name!r}: arm: {plant.num_velocities()} joints but "
            f"{plant.num_actuators()} actuators: the arm must be fully actuated"
        )
    ValidateForArm(scenario, plant.num_positions(), where=f"scenario {scenario.name!r}")


TOOL_AXIS_LENGTH = 0.08
"""The drawn tool's length (m), from the end-effector point back along the axis."""


def AddToolAxisGeometry(plant: MultibodyPlant, arm: ArmModel, axis) -> None:
    """Draws the held tool axis (visual only, before Finalize): an orange rod ending at the
    end-effector point along `axis` (end-effector frame), with a ball at the tip."""
    frame = arm.end_effector_frame
    body = frame.body()
    X_BF = frame.GetFixedPoseInBodyFrame()
    axis_F = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    tip_F = np.asarray(arm.end_effector_offset, dtype=float).reshape(3)
    R_FG = RotationMatrix.MakeFromOneVector(axis_F, 2)  # the rod's z along the axis
    orange = np.array([1.0, 0.45, 0.0, 1.0])
    rod = RigidTransform(R_FG, tip_F - 0.5 * TOOL_AXIS_LENGTH * axis_F)
    plant.RegisterVisualGeometry(
        body, X_BF.multiply(rod), Cylinder(0.004, TOOL_AXIS_LENGTH), "tool_axis", orange
    )
    plant.RegisterVisualGeometry(
        body, X_BF.multiply(RigidTransform(tip_F)), Sphere(0.007), "tool_tip", orange
    )


def HasInertiaError(uncertainty) -> bool:
    """Whether `uncertainty` (an ``Uncertainty`` or None) changes a link's mass or centre of
    mass, or adds a tool the controller does not know (a perfect model builds the arm exactly
    as without one)."""
    if uncertainty is None:
        return False
    return HasLinkInertiaError(uncertainty) or uncertainty.payload_mass > 0


def HasLinkInertiaError(uncertainty) -> bool:
    """Whether `uncertainty` changes a link's mass or centre of mass (a model file rewrite)."""
    return bool(np.any(np.asarray(uncertainty.mass) != 0) or np.any(np.asarray(uncertainty.com)))


def PayloadInertia(mass: float, center_of_mass, inertia=None) -> SpatialInertia:
    """A tool's spatial inertia about the end-effector frame's origin, its axes: `mass` (kg)
    at `center_of_mass` (m) with the rotational `inertia` [Ixx, Iyy, Izz, Ixy, Ixz, Iyz]
    about the centre of mass (kg m^2; None or zeros: a point mass)."""
    p = np.asarray(center_of_mass, dtype=float)
    if inertia is None or not np.any(inertia):
        inertia = [0.0] * 6  # a point mass
    return SpatialInertia.MakeFromCentralInertia(
        float(mass), p, RotationalInertia(*(float(value) for value in inertia))
    )


def AddPayload(plant: MultibodyPlant, arm: ArmModel, name: str, inertia: SpatialInertia) -> None:
    """Welds a rigid body of `inertia` (about the end-effector frame's origin) to the arm's
    end-effector frame (before Finalize): it adds no state, only mass to the last link."""
    body = plant.AddRigidBody(name, arm.model_instance, inertia)
    plant.WeldFrames(arm.end_effector_frame, body.body_frame(), RigidTransform())


def MovingLinkNames(plant: MultibodyPlant, arm: ArmModel) -> list[str]:
    """The arm's links moved by a joint, in the plant's velocity order (one per joint)."""
    joints = [plant.get_joint(index) for index in plant.GetJointIndices(arm.model_instance)]
    joints = sorted(
        (joint for joint in joints if joint.num_velocities() == 1),
        key=lambda joint: joint.velocity_start(),
    )
    return [joint.child_body().name() for joint in joints]


def _PerLink(values, count: int) -> list:
    values = list(values)
    return values * count if len(values) == 1 else values


def InertiaPerturbation(uncertainty, link_names: list[str]) -> dict:
    """link name -> (1 + mass error, centre-of-mass offset) of `uncertainty`, per moving link."""
    masses = _PerLink(uncertainty.mass, len(link_names))
    offsets = _PerLink(uncertainty.com, len(link_names))
    if len(masses) != len(link_names) or len(offsets) != len(link_names):
        raise ScenarioError(
            f"uncertainty: give one entry per link ({len(link_names)}) or a single entry"
        )
    return {
        name: (1.0 + float(relative), np.asarray(offset, dtype=float))
        for name, relative, offset in zip(link_names, masses, offsets, strict=True)
    }


def _LoadArm(
    plant: MultibodyPlant, scenario: Scenario, inertia_perturbation=None, simulated=False
) -> ArmModel:
    """The scenario's arm in `plant` with its known `payload`; the `simulated` arm also
    carries the tool of `uncertainty.payload_mass`, which the controller does not know."""
    arm = _LoadArmFile(plant, scenario, inertia_perturbation)
    payload = scenario.payload
    if payload is not None and payload.mass > 0:
        AddPayload(
            plant,
            arm,
            "payload",
            PayloadInertia(payload.mass, payload.center_of_mass, payload.inertia),
        )
    uncertainty = scenario.uncertainty
    if simulated and uncertainty is not None and uncertainty.payload_mass > 0:
        AddPayload(
            plant,
            arm,
            "unknown_payload",
            PayloadInertia(uncertainty.payload_mass, uncertainty.payload_center_of_mass),
        )
    return arm


def _LoadArmFile(plant: MultibodyPlant, scenario: Scenario, inertia_perturbation=None) -> ArmModel:
    config = scenario.arm
    pose = config.base_pose
    X_WB = RigidTransform(RollPitchYaw(np.radians(pose.rpy_degrees)), pose.translation)
    try:
        return AddArmFromFile(
            plant,
            config.filename,
            file_format="sdf" if isinstance(config, schema.Sdf) else "urdf",
            end_effector_frame=config.end_effector_frame,
            end_effector_offset=config.end_effector_offset,
            base_frame=config.base_frame,
            X_WB=X_WB,
            weld_joints=config.weld_joints,
            source_directory=scenario.source_directory,
            inertia_perturbation=inertia_perturbation,
        )
    except ArmModelError as error:
        raise ScenarioError(f"scenario {scenario.name!r}: arm: {error}") from error


def MakeControllerModel(scenario: Scenario) -> tuple[MultibodyPlant, ArmModel]:
    """The controller's model: the nominal arm in a plant of its own, finalized, not in any
    diagram (the feedback linearization keeps its own context of it)."""
    plant = MultibodyPlant(time_step=0.0)
    arm = _LoadArm(plant, scenario)
    plant.Finalize()
    return plant, arm


def MakeControllerPlant(scenario: Scenario) -> MultibodyPlant:
    """`MakeControllerModel`'s plant, with the scenario's initial positions (if given) as
    its default."""
    plant, _ = MakeControllerModel(scenario)
    if scenario.initial_positions is not None:
        plant.SetDefaultPositions(np.asarray(scenario.initial_positions, dtype=float))
    return plant


def AddControlHold(
    builder: DiagramBuilder,
    scenario: Scenario,
    plant: MultibodyPlant,
    torque_output: OutputPort,
    held_torque_input: InputPort | None = None,
) -> OutputPort:
    """With sampled control (``control_period`` > 0), the controller's torque held over each
    period (``zero_order_hold``), and with ``computation_delay`` 1 held one period more
    (``computation_delay_hold``); the torque the plant side receives. `held_torque_input`
    (the state predictor's) reads the first hold's torque: the torque acting over the
    coming period, not yet taken over by the delay's hold."""
    period = scenario.control_period
    if period <= 0:
        return torque_output
    hold = builder.AddNamedSystem("zero_order_hold", ZeroOrderHold(period, plant.num_actuators()))
    builder.Connect(torque_output, hold.get_input_port())
    torque_output = hold.get_output_port()
    if not scenario.computation_delay:
        return torque_output
    # A second hold samples the first's output before it updates: one period later.
    delay = builder.AddNamedSystem(
        "computation_delay_hold", ZeroOrderHold(period, plant.num_actuators())
    )
    builder.Connect(torque_output, delay.get_input_port())
    if held_torque_input is not None:
        builder.Connect(torque_output, held_torque_input)
    return delay.get_output_port()


def PlantEffortLimits(plant: MultibodyPlant) -> np.ndarray:
    """Each actuator's effort limit (N m), in actuation-input order (inf if unlimited)."""
    limits = np.full(plant.num_actuators(), np.inf)
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        limits[actuator.input_start()] = actuator.effort_limit()
    return limits


def AddTorqueLimits(
    builder: DiagramBuilder, plant: MultibodyPlant, torque_output: OutputPort
) -> OutputPort:
    """Saturates `torque_output` at the plant's effort limits (``torque_limits``); returns the
    limited torque."""
    limits = PlantEffortLimits(plant)
    saturation = builder.AddNamedSystem("torque_limits", Saturation(-limits, limits))
    builder.Connect(torque_output, saturation.get_input_port())
    return saturation.get_output_port()


def AddJointFriction(
    builder: DiagramBuilder, plant: MultibodyPlant, friction, torque_output: OutputPort
) -> tuple[OutputPort, OutputPort]:
    """Puts LuGre friction (`friction`, a ``JointFriction`` config) between `torque_output`
    and the plant.

    Adds ``joint_friction`` (and, for the symbolic implementation, ``friction_inputs`` and
    ``friction_outputs``); returns (applied torque tau - tau_F, friction torque tau_F).
    """
    num_joints = plant.num_velocities()
    if plant.num_actuators() != num_joints:
        raise ScenarioError("friction: joint friction needs one actuator per joint")
    parameters = LuGreJointParameters(friction, num_joints)
    if friction.implementation == "python":
        velocities = builder.AddNamedSystem(
            "joint_velocity_selector", MakeVelocitySelector(plant.num_positions(), num_joints)
        )
        builder.Connect(plant.get_state_output_port(), velocities.get_input_port())
        lugre = builder.AddNamedSystem("joint_friction", LuGreFriction(parameters))
        builder.Connect(velocities.get_output_port(), lugre.get_joint_velocities_input_port())
        builder.Connect(torque_output, lugre.get_commanded_torque_input_port())
        return lugre.get_applied_torque_output_port(), lugre.get_friction_torque_output_port()
    if friction.implementation == "symbolic":
        # The symbolic system reads the plant's whole state (q unused): no velocity selector.
        num_states = plant.num_positions() + num_joints
        lugre = builder.AddNamedSystem(
            "joint_friction", MakeLuGreFrictionSymbolic(parameters, plant.num_positions())
        )
        inputs = builder.AddNamedSystem("friction_inputs", Multiplexer([num_states, num_joints]))
        outputs = builder.AddNamedSystem(
            "friction_outputs", Demultiplexer([num_joints, num_joints])
        )
        builder.Connect(plant.get_state_output_port(), inputs.get_input_port(0))
        builder.Connect(torque_output, inputs.get_input_port(1))
        builder.Connect(inputs.get_output_port(), lugre.get_input_port())
        builder.Connect(lugre.get_output_port(), outputs.get_input_port())
        return outputs.get_output_port(0), outputs.get_output_port(1)
    raise ScenarioError(
        f"friction.implementation {friction.implementation!r}: use 'symbolic' or 'python'"
    )


def AddExternalForce(
    builder: DiagramBuilder, plant: MultibodyPlant, arm: ArmModel, force, X_WT: RigidTransform
) -> EndEffectorForce:
    """Adds the scenario's `external_force` push as ``external_force``."""
    push = builder.AddNamedSystem(
        "external_force",
        EndEffectorForce(
            arm.end_effector_frame,
            force.force,
            force.start,
            force.end,
            X_WT,
            end_effector_offset=arm.end_effector_offset,
        ),
    )
    builder.Connect(
        push.get_spatial_forces_output_port(), plant.get_applied_spatial_force_input_port()
    )
    return push
