"""The arm and what sits between the controller and it: the plant with the scenario's start
as its default, torque limits, LuGre joint friction, an external push; and the checks that
name an infeasible scenario before it runs.

    controller torque -> zero-order hold -> [Saturation at the effort limits]
        -> [LuGre: applied = tau - tau_F(qdot, z)] -> plant actuation

The controller does not know the friction: it feedback-linearizes the nominal plant.
"""

from __future__ import annotations

import functools
from importlib.resources import files

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import Demultiplexer, Multiplexer, Saturation

from polystab_drake.arm import (
    BASE_FRAME,
    END_EFFECTOR_FRAME,
    AddArm,
    ConfigureParser,
    MakeArmPlant,
    SolveArmPositions,
)
from polystab_drake.geometry import Polytope
from polystab_drake.scenarios import PointTarget, Scenario, ScenarioError
from polystab_drake.systems.disturbance import EndEffectorForce
from polystab_drake.systems.feedback_linearization import CalcTaskKinematics, DecouplingMatrix
from polystab_drake.systems.friction import (
    LuGreFriction,
    MakeLuGreFrictionSymbolic,
    MakeVelocitySelector,
)

from .parts import LuGreJointParameters

ARM_URDF = "polystab_arm.urdf"
"""The arm's URDF in ``polystab_drake.models`` (``arm.ARM_URL``)."""


def AddArmPlant(builder: DiagramBuilder, scenario: Scenario):
    """Adds the arm's MultibodyPlant and SceneGraph, finalized, with the scenario's initial
    joint positions as the plant's default positions. Returns (plant, scene_graph).

    This is the simulated arm: with an `uncertainty` that changes the links' masses or
    centres of mass, it is the perturbed arm (`AddPerturbedArm`), and the controller's model
    is a second, nominal plant (`MakeControllerPlant`)."""
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    if HasInertiaError(scenario.uncertainty):
        AddPerturbedArm(plant, scenario.uncertainty)
    else:
        AddArm(plant)
    plant.Finalize()
    if len(scenario.initial_positions) != plant.num_positions():
        raise ScenarioError(
            f"scenario {scenario.name!r}: initial_positions has "
            f"{len(scenario.initial_positions)} entries; the arm has {plant.num_positions()} "
            "joints"
        )
    plant.SetDefaultPositions(np.asarray(scenario.initial_positions, dtype=float))
    return plant, scene_graph


def HasInertiaError(uncertainty) -> bool:
    """Whether `uncertainty` (an ``Uncertainty`` or None) changes a link's mass or centre of
    mass (a perfect model builds the arm exactly as without one)."""
    if uncertainty is None:
        return False
    return bool(np.any(np.asarray(uncertainty.mass) != 0) or np.any(np.asarray(uncertainty.com)))


@functools.cache
def MovingLinkNames() -> tuple[str, ...]:
    """The arm's links moved by a joint, in the plant's velocity order (one per joint)."""
    plant = MakeArmPlant()
    joints = [plant.get_joint(index) for index in plant.GetJointIndices()]
    joints = sorted(
        (joint for joint in joints if joint.num_velocities() == 1),
        key=lambda joint: joint.velocity_start(),
    )
    return tuple(joint.child_body().name() for joint in joints)


def _PerLink(values, count: int) -> list:
    values = list(values)
    return values * count if len(values) == 1 else values


def PerturbedArmUrdf(uncertainty) -> str:
    """The arm's URDF with each moving link's mass and rotational inertia times (1 + mass)
    and its centre of mass moved by `com` (`uncertainty`: an ``Uncertainty``)."""
    import xml.etree.ElementTree as ET

    names = MovingLinkNames()
    masses = _PerLink(uncertainty.mass, len(names))
    offsets = _PerLink(uncertainty.com, len(names))
    if len(masses) != len(names) or len(offsets) != len(names):
        raise ScenarioError(
            f"uncertainty: give one entry per link ({len(names)}) or a single entry"
        )
    root = ET.fromstring((files("polystab_drake.models") / ARM_URDF).read_text())
    links = {link.get("name"): link for link in root.iter("link")}
    for name, relative, offset in zip(names, masses, offsets, strict=True):
        inertial = links[name].find("inertial")
        scale = 1.0 + float(relative)
        mass = inertial.find("mass")
        mass.set("value", repr(float(mass.get("value")) * scale))
        inertia = inertial.find("inertia")
        for key, value in inertia.attrib.items():
            inertia.set(key, repr(float(value) * scale))
        origin = inertial.find("origin")
        xyz = np.fromstring(origin.get("xyz"), sep=" ") + np.asarray(offset, dtype=float)
        origin.set("xyz", " ".join(repr(float(x)) for x in xyz))
    return ET.tostring(root, encoding="unicode")


def AddPerturbedArm(plant: MultibodyPlant, uncertainty) -> None:
    """`AddArm` for the perturbed arm of `uncertainty` (`PerturbedArmUrdf`): the plant's
    default parameters are the perturbed ones, so its default context is the experiment."""
    parser = Parser(plant)
    ConfigureParser(parser)
    (model_instance,) = parser.AddModelsFromString(PerturbedArmUrdf(uncertainty), "urdf")
    plant.WeldFrames(
        plant.world_frame(), plant.GetFrameByName(BASE_FRAME, model_instance), RigidTransform()
    )


def MakeControllerPlant(scenario: Scenario) -> MultibodyPlant:
    """The controller's model: a nominal arm plant, finalized, not in any diagram (the
    feedback linearization keeps its own context of it), the scenario's start as default."""
    plant = MakeArmPlant()
    plant.SetDefaultPositions(np.asarray(scenario.initial_positions, dtype=float))
    return plant


def InitialVelocities(
    scenario: Scenario, plant: MultibodyPlant, X_WT: RigidTransform
) -> np.ndarray:
    """The joint velocities at t = 0: `initial_velocities`, or the ones that give the
    end-effector `initial_end_effector_velocity` (task frame) with the redundant joints at
    rest (D v = (ydot, 0), D = [J; S] at the initial pose)."""
    if scenario.initial_end_effector_velocity is None:
        if scenario.initial_velocities is None:
            return np.zeros(plant.num_velocities())
        return np.asarray(scenario.initial_velocities, dtype=float)
    context = plant.CreateDefaultContext()
    decoupling = _Decoupling(scenario, plant, context, X_WT)
    rhs = np.concatenate(
        [scenario.initial_end_effector_velocity, np.zeros(len(scenario.redundant.joints))]
    )
    return np.linalg.solve(decoupling, rhs)


def _Decoupling(scenario, plant, plant_context, X_WT) -> np.ndarray:
    kinematics = CalcTaskKinematics(
        plant,
        plant_context,
        plant.GetFrameByName(END_EFFECTOR_FRAME),
        np.zeros((3, 1)),
        X_WT.inverse(),
    )
    return DecouplingMatrix(kinematics.jacobian, scenario.redundant.joints)


def CheckDecouplingRank(scenario, plant, plant_context, X_WT, what: str) -> float:
    """The decoupling matrix's smallest singular value at `plant_context`.

    Raises:
        ScenarioError: it is below `scenario.min_singular_value` (the Jacobian loses rank).
    """
    decoupling = _Decoupling(scenario, plant, plant_context, X_WT)
    smallest = float(np.linalg.svd(decoupling, compute_uv=False)[-1])
    if smallest < scenario.min_singular_value:
        raise ScenarioError(
            f"scenario {scenario.name!r}: at {what} the Jacobian loses rank: the decoupling "
            f"matrix [J; S] has smallest singular value {smallest:.2e} (< "
            f"min_singular_value {scenario.min_singular_value:.1e})"
        )
    return smallest


def _ArmReach(plant, plant_context, end_effector_frame):
    """(shoulder position in world, reach): the chain length from joint 2 to the end-effector."""
    world = plant.world_frame()
    joints = [plant.get_joint(index) for index in plant.GetJointIndices()]
    joints = [joint for joint in joints if joint.num_velocities() == 1]
    points = [
        joint.frame_on_child().CalcPoseInWorld(plant_context).translation() for joint in joints[1:]
    ]
    points.append(
        plant.CalcPointsPositions(plant_context, end_effector_frame, np.zeros(3), world)[:, 0]
    )
    reach = sum(np.linalg.norm(b - a) for a, b in zip(points[:-1], points[1:], strict=True))
    return points[0], reach


def CheckScenarioFeasible(
    scenario: Scenario, plant: MultibodyPlant, polytope: Polytope, X_WT: RigidTransform
) -> None:
    """Named errors before simulating: polytope out of reach, singular initial pose or target.

    Raises:
        ScenarioError: with the distance or singular value that fails.
    """
    context = plant.CreateDefaultContext()
    frame = plant.GetFrameByName(END_EFFECTOR_FRAME)
    shoulder_W, reach = _ArmReach(plant, context, frame)
    shoulder_T = X_WT.inverse().multiply(shoulder_W)
    gap = 0.0 if polytope.contains(shoulder_T) else float(polytope.distance_to_surface(shoulder_T))
    if gap > reach:
        raise ScenarioError(
            f"scenario {scenario.name!r}: the polytope lies outside the arm's reach: its "
            f"nearest point is {gap:.3f} m from the shoulder, the arm reaches {reach:.3f} m"
        )
    CheckDecouplingRank(scenario, plant, context, X_WT, "the initial pose")
    if isinstance(scenario.tangential, PointTarget):
        target_W = X_WT.multiply(np.asarray(scenario.tangential.target, dtype=float))
        if np.linalg.norm(target_W - shoulder_W) > reach:
            raise ScenarioError(
                f"scenario {scenario.name!r}: tangential.target {scenario.tangential.target} "
                f"is {np.linalg.norm(target_W - shoulder_W):.3f} m from the shoulder; the arm "
                f"reaches {reach:.3f} m"
            )
        wrist = [scenario.initial_positions[j] for j in scenario.redundant.joints]
        if scenario.redundant.setpoints is not None:
            wrist = scenario.redundant.setpoints
        try:
            q_target = SolveArmPositions(
                plant, context, target_W, wrist[0], np.asarray(scenario.initial_positions)
            )
        except ValueError as error:
            raise ScenarioError(
                f"scenario {scenario.name!r}: tangential.target: {error}"
            ) from error
        plant.SetPositions(context, q_target)
        CheckDecouplingRank(
            scenario, plant, context, X_WT, f"the target {scenario.tangential.target}"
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
    velocities = builder.AddNamedSystem(
        "joint_velocity_selector", MakeVelocitySelector(plant.num_positions(), num_joints)
    )
    builder.Connect(plant.get_state_output_port(), velocities.get_input_port())
    if friction.implementation == "python":
        lugre = builder.AddNamedSystem("joint_friction", LuGreFriction(parameters))
        builder.Connect(velocities.get_output_port(), lugre.get_joint_velocities_input_port())
        builder.Connect(torque_output, lugre.get_commanded_torque_input_port())
        return lugre.get_applied_torque_output_port(), lugre.get_friction_torque_output_port()
    if friction.implementation == "symbolic":
        lugre = builder.AddNamedSystem("joint_friction", MakeLuGreFrictionSymbolic(parameters))
        inputs = builder.AddNamedSystem("friction_inputs", Multiplexer([num_joints, num_joints]))
        outputs = builder.AddNamedSystem(
            "friction_outputs", Demultiplexer([num_joints, num_joints])
        )
        builder.Connect(velocities.get_output_port(), inputs.get_input_port(0))
        builder.Connect(torque_output, inputs.get_input_port(1))
        builder.Connect(inputs.get_output_port(), lugre.get_input_port())
        builder.Connect(lugre.get_output_port(), outputs.get_input_port())
        return outputs.get_output_port(0), outputs.get_output_port(1)
    raise ScenarioError(
        f"friction.implementation {friction.implementation!r}: use 'symbolic' or 'python'"
    )


def AddExternalForce(
    builder: DiagramBuilder, plant: MultibodyPlant, force, X_WT: RigidTransform
) -> EndEffectorForce:
    """Adds the scenario's `external_force` push as ``external_force``."""
    push = builder.AddNamedSystem(
        "external_force",
        EndEffectorForce(
            plant.GetFrameByName(END_EFFECTOR_FRAME), force.force, force.start, force.end, X_WT
        ),
    )
    builder.Connect(
        push.get_spatial_forces_output_port(), plant.get_applied_spatial_force_input_port()
    )
    return push
