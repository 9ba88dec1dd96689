"""The arm and what sits between the controller and it: the plant with the scenario's start
as its default, torque limits, LuGre joint friction, an external push; and the checks that
name an infeasible scenario before it runs.

    controller torque -> zero-order hold -> [Saturation at the effort limits]
        -> [LuGre: applied = tau - tau_F(qdot, z)] -> plant actuation

The controller does not know the friction: it feedback-linearizes the nominal plant.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.geometry import Cylinder, Sphere
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import Demultiplexer, Multiplexer, Saturation

from polystab_drake import scenarios as schema
from polystab_drake.arm_model import AddArmFromFile, ArmModel, ArmModelError, CheckMassMatrix
from polystab_drake.geometry import Polytope
from polystab_drake.placement import (
    ArmReach,
    ArmTask,
    PlacementError,
    PlacePart,
    SolveInitialPositions,
)
from polystab_drake.scenarios import PointTarget, Scenario, ScenarioError, ValidateForArm
from polystab_drake.systems.disturbance import EndEffectorForce
from polystab_drake.systems.friction import (
    LuGreFriction,
    MakeLuGreFrictionSymbolic,
    MakeVelocitySelector,
)
from polystab_drake.systems.task_kinematics import DecouplingMatrix, TaskKinematicsCalculator
from polystab_drake.systems.tool_orientation import ToolAxisRateRows, ToolTargetError

from .parts import (
    FixedFacetIndex,
    LuGreJointParameters,
    MakeToolTarget,
    RestFacetSignal,
    StartToolDirection,
    TaskFrameTransform,
)


def AddArmPlant(builder: DiagramBuilder, scenario: Scenario):
    """Adds the scenario's arm (a MultibodyPlant and its SceneGraph), finalized. Returns
    (plant, scene_graph, arm model, controller's plant, controller's arm model);
    `ResolveStart` then sets the start as the defaults.

    This is the simulated arm: with an `uncertainty` that changes the links' masses or
    centres of mass, the perturbed arm (its model file rewritten, so its default parameters
    are the perturbed ones), and the controller's model is a second, nominal plant
    (`MakeControllerModel`); otherwise the controller reads the simulated plant itself.

    Raises:
        ScenarioError: the arm cannot be loaded (the message names the key: ``arm.filename``,
            ``arm.end_effector_frame``, ...).
    """
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    perturbation = None
    model = model_arm = None
    if HasInertiaError(scenario.uncertainty):
        model, model_arm = MakeControllerModel(scenario)
        perturbation = InertiaPerturbation(scenario.uncertainty, MovingLinkNames(model, model_arm))
    arm = _LoadArm(plant, scenario, perturbation)
    if scenario.tool_orientation is not None:
        AddToolAxisGeometry(plant, arm, scenario.tool_orientation.axis)
    plant.Finalize()
    if plant.num_actuators() != plant.num_velocities():
        raise ScenarioError(
            f"scenario {scenario.name!r}: arm: {plant.num_velocities()} joints but "
            f"{plant.num_actuators()} actuators: the arm must be fully actuated"
        )
    ValidateForArm(scenario, plant.num_positions(), where=f"scenario {scenario.name!r}")
    if model is None:
        model, model_arm = plant, arm
    return plant, scene_graph, arm, model, model_arm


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


def ResolveRedundancy(scenario: Scenario, num_joints: int):
    """The scenario's redundancy, or the default: our arm's wrist PD, no redundancy for
    N = 3, the null-space posture for any other arm."""
    if scenario.redundant is not None:
        return scenario.redundant
    if num_joints == 3:
        return schema.SelectedJoints(joints=[])
    if schema.IsOurArm(scenario.arm):
        return schema.SelectedJoints()
    return schema.NullSpace()


def _ArmTask(plant, arm: ArmModel, redundancy, positions=None) -> ArmTask:
    held = list(redundancy.joints) if isinstance(redundancy, schema.SelectedJoints) else []
    if isinstance(redundancy, schema.SelectedJoints) and redundancy.setpoints is not None:
        held_positions = np.asarray(redundancy.setpoints, dtype=float)
    elif positions is not None:
        held_positions = np.asarray(positions, dtype=float)[held]
    else:
        held_positions = np.zeros(len(held))
    return ArmTask(plant, arm.end_effector_frame, arm.end_effector_offset, held, held_positions)


def PartSamplePoints(
    polytope: Polytope, count: int, path=None, facet: int | None = None
) -> np.ndarray:
    """Points of the part for the placement margin, spread over it (farthest-point order):
    the facet centroids and vertices, or only `facet`'s polygon (a fixed facet: the rest of
    the part is never touched), plus the path's samples when there is one."""
    if facet is not None:
        loop = polytope.vertices[polytope.facet_vertices(facet)]
        center = loop.mean(axis=0)
        candidates = np.vstack(
            [center, loop, 0.5 * (loop + center), 0.5 * (loop + np.roll(loop, 1, 0))]
        )
    else:
        candidates = np.vstack([polytope.facet_centroids, polytope.vertices])
    if len(candidates) > 4000:
        candidates = candidates[np.random.default_rng(0).choice(len(candidates), 4000, False)]
    chosen = [int(np.argmax(np.linalg.norm(candidates - candidates.mean(axis=0), axis=1)))]
    distance = np.linalg.norm(candidates - candidates[chosen[0]], axis=1)
    while len(chosen) < min(count, len(candidates)):
        chosen.append(int(np.argmax(distance)))
        distance = np.minimum(
            distance, np.linalg.norm(candidates - candidates[chosen[-1]], axis=1)
        )
    points = candidates[chosen]
    if path is not None:
        samples = path.Sample()
        points = np.vstack([points, samples[:: max(1, len(samples) // count)]])
    return points


def ResolveStart(
    scenario: Scenario, plant: MultibodyPlant, arm: ArmModel, polytope: Polytope, path=None
):
    """(resolved scenario, placement margin or None): the task frame placed (``!Auto``), the
    initial positions solved (``initial_end_effector_position``), the redundancy resolved;
    the plant's default positions set to the start.

    Raises:
        ScenarioError: no placement reaches the part, IK cannot reach the start, or the
            scenario gives no start; with the distance or margin.
    """
    name = f"scenario {scenario.name!r}"
    num_joints = plant.num_positions()
    redundancy = ResolveRedundancy(scenario, num_joints)
    context = plant.CreateDefaultContext()
    task = _ArmTask(plant, arm, redundancy, scenario.initial_positions)
    posture = task.DefaultPosture()
    if isinstance(redundancy, schema.NullSpace) and redundancy.posture is not None:
        posture = np.asarray(redundancy.posture, dtype=float)
    elif scenario.initial_positions is not None:
        posture = np.asarray(scenario.initial_positions, dtype=float)
    frame = scenario.task_frame
    margin = None
    orientation = scenario.tool_orientation
    tool_target = None if orientation is None else MakeToolTarget(orientation, polytope)
    fixed_facet = FixedFacetIndex(scenario, polytope)

    def StartDirection(y):
        try:
            return StartToolDirection(tool_target, polytope, y, fixed_facet)
        except ToolTargetError as error:
            raise ScenarioError(f"{name}: tool_orientation: {error}") from error

    if tool_target is not None and scenario.initial_end_effector_position is not None:
        StartDirection(scenario.initial_end_effector_position)
    if isinstance(frame, schema.Auto):
        R_WT = RotationMatrix(RollPitchYaw(np.radians(frame.rpy_degrees)))
        points = PartSamplePoints(polytope, frame.samples, path, fixed_facet)
        directions = None
        if tool_target is not None:
            # The axis held along each point's target too: on the path's points only when
            # there is a path (the rest of the part is never touched).
            task.tool_axis = np.asarray(orientation.axis, float) / np.linalg.norm(orientation.axis)
            if path is not None:
                samples = path.Sample()
                points = samples[:: max(1, len(samples) // frame.samples)]
            directions = np.array([StartDirection(p) for p in points])
        try:
            X_WT, margin = PlacePart(
                task, context, points, R_WT, posture, frame.min_margin, directions
            )
        except PlacementError as error:
            raise ScenarioError(f"{name}: task_frame: !Auto: {error}") from error
        frame = schema.TaskFrame(
            translation=[float(x) for x in X_WT.translation()],
            rpy_degrees=list(frame.rpy_degrees),
        )
    X_WT = TaskFrameTransform(dc.replace(scenario, task_frame=frame))
    if scenario.initial_positions is not None:
        q0 = np.asarray(scenario.initial_positions, dtype=float)
    elif scenario.initial_end_effector_position is not None:
        start = np.asarray(scenario.initial_end_effector_position, float)
        target_W = X_WT.multiply(start)
        axis = None
        if tool_target is not None:  # the tool axis starts on its target too
            direction = StartDirection(start)
            axis = (orientation.axis, X_WT.rotation().matrix() @ direction)
        try:
            q0 = SolveInitialPositions(task, context, target_W, posture, axis=axis)
        except PlacementError as error:
            raise ScenarioError(f"{name}: initial_end_effector_position: {error}") from error
    elif schema.IsOurArm(scenario.arm):
        q0 = np.asarray(schema.OUR_ARM_START, dtype=float)
    else:
        raise ScenarioError(
            f"{name}: initial_positions: give the start, as initial_positions (one angle per "
            f"joint, {num_joints}) or initial_end_effector_position (task frame)"
        )
    plant.SetDefaultPositions(q0)
    try:
        CheckMassMatrix(plant, plant.CreateDefaultContext(), arm.model_instance)
    except ArmModelError as error:
        raise ScenarioError(f"{name}: arm: {error}") from error
    if isinstance(orientation, schema.NormalToFacet) and orientation.tilt_towards is None:
        # the helper direction picked at the start, recorded in the resolved scenario
        if tool_target.helper is None:
            plant.SetPositions(context, q0)
            StartDirection(_Kinematics(plant, arm, X_WT).Position(context))
        orientation = dc.replace(orientation, tilt_towards=[float(x) for x in tool_target.helper])
    resolved = dc.replace(
        scenario,
        tool_orientation=orientation,
        task_frame=frame,
        initial_positions=[float(x) for x in q0],
        initial_end_effector_position=None,
        redundant=redundancy,
    )
    return resolved, margin


def HasInertiaError(uncertainty) -> bool:
    """Whether `uncertainty` (an ``Uncertainty`` or None) changes a link's mass or centre of
    mass (a perfect model builds the arm exactly as without one)."""
    if uncertainty is None:
        return False
    return bool(np.any(np.asarray(uncertainty.mass) != 0) or np.any(np.asarray(uncertainty.com)))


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


def _LoadArm(plant: MultibodyPlant, scenario: Scenario, inertia_perturbation=None) -> ArmModel:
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


def InitialVelocities(
    scenario: Scenario,
    plant: MultibodyPlant,
    arm: ArmModel,
    X_WT: RigidTransform,
    polytope: Polytope | None = None,
) -> np.ndarray:
    """The joint velocities at t = 0: `initial_velocities`, or the ones that give the
    end-effector `initial_end_effector_velocity` (task frame): with selected joints at rest
    (D v = (ydot, 0), D = [J; S]), or the least-norm ones (null space), with a held tool
    axis (and the `polytope`) also turning with its target."""
    if scenario.initial_end_effector_velocity is None:
        if scenario.initial_velocities is None:
            return np.zeros(plant.num_velocities())
        return np.asarray(scenario.initial_velocities, dtype=float)
    context = plant.CreateDefaultContext()
    ydot = np.asarray(scenario.initial_end_effector_velocity, dtype=float)
    if isinstance(scenario.redundant, schema.NullSpace):
        jacobian = _Kinematics(plant, arm, X_WT).Jacobian(context)
        if polytope is not None and scenario.tool_orientation is not None:
            # the tool axis starts moving with its target: theta' = R v = 0
            jacobian = np.vstack(
                [jacobian, _ToolAxisRates(scenario, plant, arm, context, X_WT, polytope)]
            )
            ydot = np.concatenate([ydot, np.zeros(2)])
        return np.linalg.lstsq(jacobian, ydot, rcond=None)[0]
    decoupling = _Decoupling(scenario, plant, arm, context, X_WT)
    rhs = np.concatenate([ydot, np.zeros(len(scenario.redundant.joints))])
    return np.linalg.solve(decoupling, rhs)


def _ToolAxisRates(scenario, plant, arm: ArmModel, plant_context, X_WT, polytope) -> np.ndarray:
    """`ToolAxisRateRows` at the start, on the facet nearest the start (or the fixed one)."""
    target = MakeToolTarget(scenario.tool_orientation, polytope)
    y0 = _Kinematics(plant, arm, X_WT).Position(plant_context)
    signal = RestFacetSignal(polytope, y0, FixedFacetIndex(scenario, polytope))
    return ToolAxisRateRows(
        plant,
        plant_context,
        arm.end_effector_frame,
        np.asarray(arm.end_effector_offset, dtype=float).reshape(3),
        np.asarray(scenario.tool_orientation.axis, float)
        / np.linalg.norm(scenario.tool_orientation.axis),
        X_WT.inverse(),
        target.RestSignal(signal),
        target,
    )


def _Kinematics(plant, arm: ArmModel, X_WT) -> TaskKinematicsCalculator:
    """The end-effector point's kinematics in the task frame X_WT."""
    return TaskKinematicsCalculator(
        plant, arm.end_effector_frame, arm.end_effector_offset, X_WT.inverse()
    )


def _Decoupling(scenario, plant, arm, plant_context, X_WT) -> np.ndarray:
    jacobian = _Kinematics(plant, arm, X_WT).Jacobian(plant_context)
    if isinstance(scenario.redundant, schema.NullSpace):
        return jacobian
    return DecouplingMatrix(jacobian, scenario.redundant.joints)


def CheckDecouplingRank(scenario, plant, arm, plant_context, X_WT, what: str) -> float:
    """The decoupling matrix's smallest singular value at `plant_context` ([J; S], or J for
    the null-space redundancy).

    Raises:
        ScenarioError: it is below `scenario.min_singular_value` (the Jacobian loses rank).
    """
    decoupling = _Decoupling(scenario, plant, arm, plant_context, X_WT)
    smallest = float(np.linalg.svd(decoupling, compute_uv=False)[-1])
    if smallest < scenario.min_singular_value:
        raise ScenarioError(
            f"scenario {scenario.name!r}: at {what} the Jacobian loses rank: the decoupling "
            f"matrix has smallest singular value {smallest:.2e} (< min_singular_value "
            f"{scenario.min_singular_value:.1e})"
        )
    return smallest


def CheckScenarioFeasible(
    scenario: Scenario,
    plant: MultibodyPlant,
    arm: ArmModel,
    polytope: Polytope,
    X_WT: RigidTransform,
) -> None:
    """Named errors before simulating (on the resolved scenario): polytope out of reach,
    singular initial pose or target.

    Raises:
        ScenarioError: with the distance or singular value that fails.
    """
    context = plant.CreateDefaultContext()
    q0 = np.asarray(scenario.initial_positions, dtype=float)
    task = _ArmTask(plant, arm, scenario.redundant, q0)
    shoulder_W, reach = ArmReach(task, context)
    shoulder_T = X_WT.inverse().multiply(shoulder_W)
    gap = 0.0 if polytope.contains(shoulder_T) else float(polytope.distance_to_surface(shoulder_T))
    if gap > reach:
        raise ScenarioError(
            f"scenario {scenario.name!r}: the polytope lies outside the arm's reach: its "
            f"nearest point is {gap:.3f} m from the shoulder, the arm reaches {reach:.3f} m"
        )
    CheckDecouplingRank(scenario, plant, arm, context, X_WT, "the initial pose")
    if isinstance(scenario.tangential, PointTarget):
        target_W = X_WT.multiply(np.asarray(scenario.tangential.target, dtype=float))
        if np.linalg.norm(target_W - shoulder_W) > reach:
            raise ScenarioError(
                f"scenario {scenario.name!r}: tangential.target {scenario.tangential.target} "
                f"is {np.linalg.norm(target_W - shoulder_W):.3f} m from the shoulder; the arm "
                f"reaches {reach:.3f} m"
            )
        try:
            q_target = SolveInitialPositions(task, context, target_W, q0)
        except PlacementError as error:
            raise ScenarioError(
                f"scenario {scenario.name!r}: tangential.target: {error}"
            ) from error
        plant.SetPositions(context, q_target)
        CheckDecouplingRank(
            scenario, plant, arm, context, X_WT, f"the target {scenario.tangential.target}"
        )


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
