"""Where the experiment starts, computed: the task frame placed (``task_frame: !Auto``), the
joint positions solved (``initial_end_effector_position``), the redundancy chosen, the tool
target's helper direction, the joint velocities of ``initial_end_effector_velocity``. Part
of the compute stage (`resolve.py`): it reads a controller `MultibodyPlant` (kinematics
only) and builds no diagram.
"""

from __future__ import annotations

import dataclasses as dc

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant

from polystab_drake import scenarios as schema
from polystab_drake.arm_model import ArmModel, ArmModelError, CheckMassMatrix
from polystab_drake.geometry import Polytope
from polystab_drake.placement import ArmTask, PlacementError, PlacePart, SolveInitialPositions
from polystab_drake.scenarios import Scenario, ScenarioError
from polystab_drake.systems.task_kinematics import DecouplingMatrix, TaskKinematicsCalculator
from polystab_drake.systems.tool_axis_task import ToolAxisRateRows
from polystab_drake.systems.tool_orientation import ToolTargetError

from .parts import (
    FixedFacetIndex,
    MakeToolTarget,
    RestFacetSignal,
    StartToolDirection,
    TaskFrameTransform,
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


def MakeArmTask(plant, arm: ArmModel, redundancy, positions=None) -> ArmTask:
    """The arm's point task of placement and IK: the end-effector point, the selected
    joints held at their set-points (or at `positions`, else at zero)."""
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


class _HelperError(ScenarioError):
    """The picked helper direction came near a target (``angles_frame: auto`` then
    transports the frame instead)."""


def _AnglesFrameChoice(orientation) -> str:
    """ "helper", "transported", or "auto" for a ``!NormalToFacet`` that could have either."""
    if not isinstance(orientation, schema.NormalToFacet):
        return "helper"
    frame = orientation.angles_frame
    if frame == "auto" and (
        orientation.tilt_towards is not None
        or orientation.tilt_degrees != 0
        or orientation.smoothing > 0
    ):
        return "helper"
    return frame


def ResolveStart(
    scenario: Scenario, plant: MultibodyPlant, arm: ArmModel, polytope: Polytope, path=None
):
    """(resolved scenario, placement margin or None): the task frame placed (``!Auto``), the
    initial positions solved (``initial_end_effector_position``), the redundancy resolved,
    the tool target's helper direction chosen (or, ``angles_frame: auto``, the frame
    transported if no helper picked at the start holds over the placement's points and the
    start); the plant's default positions set to the start.

    Raises:
        ScenarioError: no placement reaches the part, IK cannot reach the start, or the
            scenario gives no start; with the distance or margin.
    """
    orientation = scenario.tool_orientation
    choice = _AnglesFrameChoice(orientation)
    if choice == "auto":
        try:
            return _ResolveStart(
                dc.replace(
                    scenario, tool_orientation=dc.replace(orientation, angles_frame="helper")
                ),
                plant,
                arm,
                polytope,
                path,
                helper_error=_HelperError,
            )
        except _HelperError:
            choice = "transported"
    if isinstance(orientation, schema.NormalToFacet) and choice != orientation.angles_frame:
        scenario = dc.replace(
            scenario, tool_orientation=dc.replace(orientation, angles_frame=choice)
        )
    return _ResolveStart(scenario, plant, arm, polytope, path)


def _ResolveStart(
    scenario: Scenario,
    plant: MultibodyPlant,
    arm: ArmModel,
    polytope: Polytope,
    path=None,
    helper_error=ScenarioError,
):
    name = f"scenario {scenario.name!r}"
    redundancy = ResolveRedundancy(scenario, plant.num_positions())
    context = plant.CreateDefaultContext()
    task = MakeArmTask(plant, arm, redundancy, scenario.initial_positions)
    posture = task.DefaultPosture()
    if (
        scenario.constraints is not None
        and isinstance(redundancy, schema.NullSpace)
        and redundancy.posture is None
    ):
        # with the limits kept, the null space leans to the middle of the joint ranges
        redundancy = dc.replace(redundancy, posture=[float(x) for x in posture])
    if isinstance(redundancy, schema.NullSpace) and redundancy.posture is not None:
        posture = np.asarray(redundancy.posture, dtype=float)
    elif scenario.initial_positions is not None:
        posture = np.asarray(scenario.initial_positions, dtype=float)
    direction = None
    if scenario.tool_orientation is not None:
        direction = _StartDirection(scenario, polytope, helper_error)
    if direction is not None and scenario.initial_end_effector_position is not None:
        direction(scenario.initial_end_effector_position)
    frame, margin = _PlaceTaskFrame(scenario, task, context, polytope, path, posture, direction)
    X_WT = TaskFrameTransform(dc.replace(scenario, task_frame=frame))
    q0 = _SolveStart(scenario, task, context, X_WT, posture, direction)
    plant.SetDefaultPositions(q0)
    try:
        CheckMassMatrix(plant, plant.CreateDefaultContext(), arm.model_instance)
    except ArmModelError as error:
        raise ScenarioError(f"{name}: arm: {error}") from error
    orientation = scenario.tool_orientation
    if (
        isinstance(orientation, schema.NormalToFacet)
        and orientation.tilt_towards is None
        and orientation.angles_frame != "transported"
    ):
        # the helper direction picked at the start, recorded in the resolved scenario
        if direction.target.helper is None:
            plant.SetPositions(context, q0)
            direction(_Kinematics(plant, arm, X_WT).Position(context))
        helper = [float(x) for x in direction.target.helper]
        orientation = dc.replace(orientation, tilt_towards=helper)
    resolved = dc.replace(
        scenario,
        tool_orientation=orientation,
        task_frame=frame,
        initial_positions=[float(x) for x in q0],
        initial_end_effector_position=None,
        redundant=redundancy,
    )
    return resolved, margin


class _StartDirection:
    """The tool target's direction at rest at a point y (task frame), its ToolTargetError a
    ScenarioError naming ``tool_orientation``; `target` keeps the helper it picks."""

    def __init__(self, scenario: Scenario, polytope: Polytope, helper_error=ScenarioError):
        self.name = f"scenario {scenario.name!r}"
        self.helper_error = helper_error
        self.target = MakeToolTarget(scenario.tool_orientation, polytope)
        self.polytope = polytope
        self.fixed_facet = FixedFacetIndex(scenario, polytope)

    def __call__(self, y) -> np.ndarray:
        try:
            return StartToolDirection(self.target, self.polytope, y, self.fixed_facet)
        except ToolTargetError as error:
            raise self.helper_error(f"{self.name}: tool_orientation: {error}") from error


def _PlaceTaskFrame(scenario, task, context, polytope, path, posture, direction):
    """(task frame config, margin): ``!Auto`` placed by `PlacePart` (the tool axis held
    along its target at each point with `direction`), an explicit frame as given (None)."""
    frame = scenario.task_frame
    if not isinstance(frame, schema.Auto):
        return frame, None
    R_WT = RotationMatrix(RollPitchYaw(np.radians(frame.rpy_degrees)))
    points = PartSamplePoints(polytope, frame.samples, path, FixedFacetIndex(scenario, polytope))
    directions = None
    if direction is not None:
        # The axis held along each point's target too: on the path's points only when
        # there is a path (the rest of the part is never touched).
        axis = scenario.tool_orientation.axis
        task.tool_axis = np.asarray(axis, float) / np.linalg.norm(axis)
        if path is not None:
            samples = path.Sample()
            points = samples[:: max(1, len(samples) // frame.samples)]
        directions = np.array([direction(p) for p in points])
    try:
        X_WT, margin = PlacePart(
            task, context, points, R_WT, posture, frame.min_margin, directions
        )
    except PlacementError as error:
        raise ScenarioError(f"scenario {scenario.name!r}: task_frame: !Auto: {error}") from error
    placed = schema.TaskFrame(
        translation=[float(x) for x in X_WT.translation()],
        rpy_degrees=list(frame.rpy_degrees),
    )
    return placed, margin


def _SolveStart(scenario, task, context, X_WT, posture, direction) -> np.ndarray:
    """q0: `initial_positions`, or solved by IK for `initial_end_effector_position` (the
    tool axis on its target too), or our arm's start."""
    name = f"scenario {scenario.name!r}"
    if scenario.initial_positions is not None:
        return np.asarray(scenario.initial_positions, dtype=float)
    if scenario.initial_end_effector_position is not None:
        start = np.asarray(scenario.initial_end_effector_position, float)
        target_W = X_WT.multiply(start)
        axis = None
        if direction is not None:  # the tool axis starts on its target too
            axis = (scenario.tool_orientation.axis, X_WT.rotation().matrix() @ direction(start))
        try:
            margin = 0.0 if scenario.constraints is None else scenario.constraints.margin
            return SolveInitialPositions(
                task, context, target_W, posture, axis=axis, limit_margin=margin
            )
        except PlacementError as error:
            raise ScenarioError(f"{name}: initial_end_effector_position: {error}") from error
    if schema.IsOurArm(scenario.arm):
        return np.asarray(schema.OUR_ARM_START, dtype=float)
    raise ScenarioError(
        f"{name}: initial_positions: give the start, as initial_positions (one angle per "
        f"joint, {task.plant.num_positions()}) or initial_end_effector_position (task frame)"
    )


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
