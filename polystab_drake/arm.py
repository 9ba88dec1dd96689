"""The polystab 4-DOF arm: loading, inverse kinematics and workspace conditioning.

The arm (``models/polystab_arm.urdf``, documented in ``models/README.md``) has a base yaw
joint and three parallel pitch joints, the last a wrist; its end-effector point is the tip
of the wrist link (frame ``"end_effector"``). The end-effector position y = h(q) is three
dimensional, so the arm is redundant by one joint: the thesis holds the wrist angle with a
PD loop and feedback-linearizes the rest through the decoupling matrix D = [J; e4^T]
(section 5.1), J the 3xN translational Jacobian of the end-effector point.

``RECOMMENDED_PLACEMENTS`` records, for each experiment of docs/design.md, where to put the task
frame T (the frame the polytope is given in) relative to the world, the wrist angle to hold,
and initial joint positions; ``benchmarks/workspace_report.py`` recomputes them.
"""

from __future__ import annotations

from importlib.resources import files

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Context

from polystab_drake.placement import ArmTask, SolveInitialPositions
from polystab_drake.systems.task_kinematics import DecouplingMatrix, TaskKinematicsCalculator

ARM_URL = "package://polystab_arm/polystab_arm.urdf"
"""The arm's URDF, resolvable once ``ConfigureParser`` has registered the package."""

END_EFFECTOR_FRAME = "end_effector"
"""Name of the (massless) frame whose origin is the end-effector point."""

BASE_FRAME = "base_link"
"""Name of the arm's base body, welded to the world by ``AddArm``."""

WRIST_POSITION_INDEX = 3
"""Index of the wrist joint's angle in the arm's position vector q."""

_PACKAGE_NAME = "polystab_arm"


def ConfigureParser(parser: Parser) -> None:
    """Registers the ``polystab_arm`` package (``models/package.xml``) with ``parser``.

    Afterwards ``parser.AddModels(url=ARM_URL)`` loads the arm. The package is found through
    ``importlib.resources``, so this works from a source checkout and from an installed wheel.
    Calling it twice on the same parser is harmless.
    """
    package_map = parser.package_map()
    if package_map.Contains(_PACKAGE_NAME):
        return
    package_xml = files("polystab_drake.models").joinpath("package.xml")
    package_map.AddPackageXml(filename=str(package_xml))


def AddArm(plant: MultibodyPlant, X_WB: RigidTransform | None = None) -> ModelInstanceIndex:
    """Adds the arm to ``plant`` (not yet finalized) and welds its base to the world.

    Args:
        plant: the plant to add to; if it is registered with a SceneGraph, the arm's visual
            geometry is registered too.
        X_WB: pose of the base frame (the pedestal's foot) in the world; identity by default.

    Returns:
        The arm's model instance.
    """
    parser = Parser(plant)
    ConfigureParser(parser)
    (model_instance,) = parser.AddModels(url=ARM_URL)
    plant.WeldFrames(
        plant.world_frame(),
        plant.GetFrameByName(BASE_FRAME, model_instance),
        RigidTransform() if X_WB is None else X_WB,
    )
    return model_instance


def MakeArmPlant(time_step: float = 0.0) -> MultibodyPlant:
    """Returns a finalized MultibodyPlant holding only the arm (no SceneGraph).

    Convenient for kinematics, workspace analysis and tests; a simulation diagram adds the
    arm with ``AddArm`` to a plant made by ``AddMultibodyPlantSceneGraph`` instead.
    """
    plant = MultibodyPlant(time_step=time_step)
    AddArm(plant)
    plant.Finalize()
    return plant


def _ArmTask(plant: MultibodyPlant, wrist_joint_index: int, wrist_angle: float) -> ArmTask:
    """The end-effector point task of the arm in `plant`, the wrist held at `wrist_angle`."""
    frame = plant.GetFrameByName(END_EFFECTOR_FRAME)
    return ArmTask(plant, frame, np.zeros(3), [wrist_joint_index], np.array([wrist_angle]))


def SolveArmPositions(
    plant: MultibodyPlant,
    plant_context: Context,
    end_effector_position_world,
    wrist_angle: float,
    initial_guess,
    *,
    wrist_joint_index: int = WRIST_POSITION_INDEX,
    tolerance: float = 1e-10,
) -> np.ndarray:
    """Inverse kinematics for the end-effector point, the wrist angle held fixed.

    Solves h(q) = end_effector_position_world for the joints other than the wrist (as many
    unknowns as equations, three for this arm), with q[wrist_joint_index] = wrist_angle,
    inside the plant's joint position limits: `placement.SolveInitialPositions` (Drake's
    `InverseKinematics`) with the wrist held, nearest ``initial_guess`` (for this arm: the
    branch with the elbow on the same side). The positions in ``plant_context`` are
    restored before returning.

    Args:
        plant: a finalized plant holding the arm.
        plant_context: a context of ``plant``.
        end_effector_position_world: target point, world frame, metres (3 values).
        wrist_angle: the wrist joint's angle, radians; must be within its limits.
        initial_guess: joint positions to start from (num_positions values; its wrist entry
            is ignored).
        wrist_joint_index: index of the wrist angle in q.
        tolerance: largest accepted distance between the reached point and the target, m.

    Returns:
        The joint positions q (num_positions values).

    Raises:
        ValueError: if the wrist angle is outside its limits, or (a `PlacementError`) the
            target is not reached within ``tolerance`` inside the joint limits (the message
            names the target and how far from it the best start found is).
    """
    target = np.asarray(end_effector_position_world, dtype=float).reshape(3)
    lower = plant.GetPositionLowerLimits()
    upper = plant.GetPositionUpperLimits()
    if not lower[wrist_joint_index] <= wrist_angle <= upper[wrist_joint_index]:
        raise ValueError(
            f"wrist angle {wrist_angle} is outside the wrist joint's limits "
            f"[{lower[wrist_joint_index]}, {upper[wrist_joint_index]}]"
        )
    posture = np.asarray(initial_guess, dtype=float).reshape(plant.num_positions()).copy()
    posture[wrist_joint_index] = wrist_angle
    task = _ArmTask(plant, wrist_joint_index, wrist_angle)
    q_saved = plant.GetPositions(plant_context).copy()
    try:
        # SolveInitialPositions accepts 10 times its constraint's half-width.
        return SolveInitialPositions(task, plant_context, target, posture, tolerance / 10)
    finally:
        plant.SetPositions(plant_context, q_saved)


def DecouplingMatrixAt(
    plant: MultibodyPlant,
    plant_context: Context,
    q,
    wrist_joint_index: int = WRIST_POSITION_INDEX,
) -> np.ndarray:
    """Returns `DecouplingMatrix` D = [J; e_w^T] of the arm at q (eq. 3.5 with the wrist
    output of section 5.1).

    J is the 3xN translational Jacobian wrt v of the end-effector point, expressed in world,
    and e_w^T selects the wrist joint. D is NxN for an arm with N = 4 (one redundant joint).
    For a task frame that differs from the world by a rotation R_WT, the controller's matrix
    [a_i R_TW J; Q_i R_TW J; e_w^T] has the same singular values (it is D left-multiplied by
    an orthogonal matrix). The positions in ``plant_context`` are restored.
    """
    kinematics = TaskKinematicsCalculator(
        plant, plant.GetFrameByName(END_EFFECTOR_FRAME), [0, 0, 0]
    )
    q_saved = plant.GetPositions(plant_context).copy()
    try:
        plant.SetPositions(plant_context, np.asarray(q, dtype=float))
        jacobian = kinematics.Jacobian(plant_context)
    finally:
        plant.SetPositions(plant_context, q_saved)
    return DecouplingMatrix(jacobian, [wrist_joint_index])


def DecouplingMatrixSingularValues(
    plant: MultibodyPlant,
    plant_context: Context,
    q,
    wrist_joint_index: int = WRIST_POSITION_INDEX,
) -> np.ndarray:
    """Returns the singular values (descending) of D = [J; e_w^T] at q; see
    `DecouplingMatrixAt`.

    The smallest one measures the distance to a singularity of the feedback linearization:
    the rows of J are in metres per radian, so it is a length (m).
    """
    return np.linalg.svd(
        DecouplingMatrixAt(plant, plant_context, q, wrist_joint_index), compute_uv=False
    )


MIN_SINGULAR_VALUE_BOUND = 0.15
"""Lower bound (m) on the smallest singular value of D over every recommended experiment."""

# Task-frame placements, wrist angles and initial joint positions for the experiments of
# docs/design.md, from benchmarks/workspace_report.py (grid search, then the table in
# models/README.md). Per experiment:
#   task_frame_translation: p_WT (m); the task frame T has the world's orientation
#       (R_WT = I), so the experiments' coordinates keep their meaning ("the plane y = -0.1" is
#       T's y, "vertical" is T's z).
#   wrist_angle: q4 (rad), held constant by the wrist PD along the whole experiment.
#   nominal_end_effector_position / nominal_positions: a central target (task frame) and
#       its joint positions: the branch (elbow up, elbow q3 > 0) to continue the IK from.
#   initial_end_effector_positions / initial_positions: each start named by the scenario
#       that uses it (task frame, and the joint positions that reach it; zero velocity).
#   min_singular_value: smallest singular value of D over the experiment's sampled targets
#       (surface, path and the run from each start), recomputed by the report script.
#   min_joint_limit_margin: smallest distance (rad) of any joint to its limits over them.
# Tracking plane (plane_tracking): a = [0, 0, 1], b = 0.15 (z = -0.15), segment from
# (0.025, -0.1, -0.15) to (0.125, -0.1, -0.15). Sphere: centre (0.15, 0.15, 0.15), radius 0.05.
RECOMMENDED_PLACEMENTS: dict[str, dict] = {
    "plane_point": {
        "task_frame_translation": [0.075, -0.15, 0.6],
        "wrist_angle": 0.6,
        "nominal_end_effector_position": [0.075, -0.1, -0.15],
        "nominal_positions": [-1.030376827, -0.001372092, 1.891325418, 0.6],
        "initial_end_effector_positions": {
            "off_plane": [0.035, -0.05, -0.12],
        },
        "initial_positions": {
            "off_plane": [-1.067953116, -0.27495643, 2.027942923, 0.6],
        },
        "min_singular_value": 0.208,
        "min_joint_limit_margin": 0.57,
    },
    "plane_circle": {
        "task_frame_translation": [0.075, -0.15, 0.6],
        "wrist_angle": 0.6,
        "nominal_end_effector_position": [0.075, -0.1, -0.15],
        "nominal_positions": [-1.030376827, -0.001372092, 1.891325418, 0.6],
        "initial_end_effector_positions": {
            "off_plane": [0.125, -0.05, -0.15],
        },
        "initial_positions": {
            "off_plane": [-0.785398163, -0.030633576, 1.920105837, 0.6],
        },
        "min_singular_value": 0.209,
        "min_joint_limit_margin": 0.59,
    },
    "plane_tracking": {
        "task_frame_translation": [0.075, -0.15, 0.6],
        "wrist_angle": 0.6,
        "nominal_end_effector_position": [0.075, -0.1, -0.15],
        "nominal_positions": [-1.030376827, -0.001372092, 1.891325418, 0.6],
        "initial_end_effector_positions": {
            "off_plane": [0.025, -0.1, -0.1],
        },
        "initial_positions": {
            "off_plane": [-1.19028995, -0.148593314, 1.862965942, 0.6],
        },
        "min_singular_value": 0.207,
        "min_joint_limit_margin": 0.55,
    },
    "cube": {
        "task_frame_translation": [0.2, -0.15, 0.15],
        "wrist_angle": 0.0,
        "nominal_end_effector_position": [0.15, 0.15, 0.15],
        "nominal_positions": [0.0, 0.479604769, 1.990350071, 0.0],
        "initial_end_effector_positions": {
            "off_cube": [0.24, 0.13, 0.15],
            "on_cube": [0.2, 0.15, 0.15],
            "off_cube_damped": [0.15, 0.06, 0.17],
        },
        "initial_positions": {
            "off_cube": [-0.045423279, 0.690886759, 1.62768976, 0.0],
            "on_cube": [0.0, 0.5943858, 1.796230337, 0.0],
            "off_cube_damped": [-0.251689972, 0.451475689, 1.945166367, 0.0],
        },
        "min_singular_value": 0.195,
        "min_joint_limit_margin": 0.42,
    },
    "sphere": {
        "task_frame_translation": [0.2, -0.15, 0.15],
        "wrist_angle": 0.0,
        "nominal_end_effector_position": [0.15, 0.15, 0.15],
        "nominal_positions": [0.0, 0.479604769, 1.990350071, 0.0],
        "initial_end_effector_positions": {
            "off_sphere": [0.2, 0.2, 0.2],
        },
        "initial_positions": {
            "off_sphere": [0.124354995, 0.485495079, 1.771153741, 0.0],
        },
        "min_singular_value": 0.204,
        "min_joint_limit_margin": 0.42,
    },
}
