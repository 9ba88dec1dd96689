"""Where to put the part, and how the arm starts: computed, not found by hand.

- `SolveInitialPositions`: the joint positions that put the end-effector at a point, with
  Drake's `InverseKinematics` (joint limits, held joints fixed), nearest a posture.
- `PlacePart`: the task-frame translation that maximizes the arm's worst conditioning over
  sampled points of the part (the margin: the smallest singular value of the decoupling
  matrix, m/rad), within joint limits. Coarse candidates around the arm, then a local
  refinement (docs/arms.md).

Both take a plant, frames and points; neither reads a scenario.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.inverse_kinematics import InverseKinematics
from pydrake.solvers import Solve

from polystab_drake.systems.task_kinematics import DecouplingMatrix, TaskKinematicsCalculator


class PlacementError(ValueError):
    """No start or placement satisfies the request; the message has the distance or margin."""


@dataclass
class ArmTask:
    """An arm's point task: the plant, the end-effector frame and point, the held joints."""

    plant: object
    frame: object
    end_effector_offset: np.ndarray  # the point in `frame`
    held_joints: list[int]  # joints held by the thesis's PD (SelectedJoints), else []
    held_positions: np.ndarray  # their positions
    tool_axis: np.ndarray | None = None  # the held tool axis in `frame` (tool_orientation)
    kinematics: TaskKinematicsCalculator = field(init=False, repr=False)  # in world

    def __post_init__(self):
        self.kinematics = TaskKinematicsCalculator(
            self.plant, self.frame, self.end_effector_offset
        )

    def Limits(self):
        lower = np.array(self.plant.GetPositionLowerLimits(), dtype=float)
        upper = np.array(self.plant.GetPositionUpperLimits(), dtype=float)
        return lower, upper

    def DefaultPosture(self) -> np.ndarray:
        """The middle of the finite joint ranges (0 where unlimited), held joints at theirs."""
        lower, upper = self.Limits()
        bounded = np.isfinite(lower) & np.isfinite(upper)
        posture = np.zeros(len(lower))
        posture[bounded] = 0.5 * (lower[bounded] + upper[bounded])
        posture[self.held_joints] = self.held_positions
        return posture


def SolveInitialPositions(
    task: ArmTask,
    context,
    target_W: np.ndarray,
    posture: np.ndarray,
    tolerance: float = 1e-6,
    axis=None,
    limit_margin: float = 0.0,
) -> np.ndarray:
    """q with the end-effector at `target_W` (world), within joint limits (at least
    `limit_margin` inside each finite one), held joints at their positions, nearest
    `posture`; with `axis` = (axis in the end-effector frame, direction in world), that
    axis along that direction too (within 1e-4 rad).

    Raises:
        PlacementError: IK fails; the message gives the distance it got within.
    """
    plant = task.plant
    ik = InverseKinematics(plant, context, with_joint_limits=True)
    target_W = np.asarray(target_W, dtype=float)
    ik.AddPositionConstraint(
        task.frame,
        task.end_effector_offset,
        plant.world_frame(),
        target_W - tolerance,
        target_W + tolerance,
    )
    if axis is not None:
        axis_E, direction_W = (np.asarray(x, dtype=float).reshape(3) for x in axis)
        ik.AddAngleBetweenVectorsConstraint(
            plant.world_frame(), direction_W, task.frame, axis_E, 0.0, 1e-4
        )
    q = ik.q()
    program = ik.prog()
    program.AddQuadraticErrorCost(np.eye(len(posture)), posture, q)
    for j, value in zip(task.held_joints, task.held_positions, strict=True):
        program.AddBoundingBoxConstraint(value, value, q[j])
    best_gap, best_turn = np.inf, np.inf
    lower, upper = task.Limits()
    if limit_margin > 0:
        held = set(task.held_joints)
        for j in range(len(posture)):
            if j not in held and np.isfinite(lower[j]) and np.isfinite(upper[j]):
                program.AddBoundingBoxConstraint(
                    lower[j] + limit_margin, upper[j] - limit_margin, q[j]
                )
    rng = np.random.default_rng(0)
    guesses = [posture] + [
        np.clip(posture + rng.normal(0.0, 0.5, len(posture)), lower, upper) for _ in range(5)
    ]
    for guess in guesses:
        program.SetInitialGuess(q, guess)
        result = Solve(program)
        solution = result.GetSolution(q)
        gap = float(np.linalg.norm(_EndEffector(task, context, solution) - target_W))
        turn = 0.0 if axis is None else _AxisAngle(task, context, axis_E, direction_W)
        if result.is_success() and gap <= 10 * tolerance and turn <= 1e-3:
            return solution
        if (gap, turn) < (best_gap, best_turn):
            best_gap, best_turn = gap, turn
    held = ""
    if task.held_joints:
        held = f", q{list(task.held_joints)} held at {np.round(task.held_positions, 4).tolist()}"
    if axis is None:
        raise PlacementError(
            f"inverse kinematics cannot reach {np.round(target_W, 4).tolist()} (world): the "
            f"best start found is {best_gap:.4f} m from it within the joint limits{held}"
        )
    raise PlacementError(
        f"inverse kinematics cannot reach {np.round(target_W, 4).tolist()} (world) with the "
        f"tool axis along its target: the best start found is {best_gap:.4f} m from it with "
        f"the axis {np.degrees(best_turn):.1f} degrees off, within the joint limits{held}"
    )


def _AxisAngle(task: ArmTask, context, axis_E, direction_W) -> float:
    """The angle (rad) between the end-effector's `axis_E` and `direction_W` at the context."""
    u = task.kinematics.Axis(context, axis_E)
    cosine = u @ direction_W / (np.linalg.norm(u) * np.linalg.norm(direction_W))
    return float(np.arccos(np.clip(cosine, -1.0, 1.0)))


def ArmReach(task: ArmTask, context) -> tuple[np.ndarray, float]:
    """(shoulder position in world, reach) at the context's positions: the chain length from
    the second joint (the first one's axis passes through it on a yaw base) over the joint
    origins to the end-effector point, plus the travel of each prismatic joint with limits
    (a slide moves its origins, or the shoulder, by up to that), so the reach bounds how far
    the end-effector gets from the shoulder on prismatic and mixed arms too."""
    plant = task.plant
    joints = [plant.get_joint(index) for index in plant.GetJointIndices()]
    joints = [joint for joint in joints if joint.num_velocities() == 1]
    points = [joint.frame_on_child().CalcPoseInWorld(context).translation() for joint in joints]
    points = points[1:] + [
        plant.CalcPointsPositions(
            context, task.frame, task.end_effector_offset.reshape(3, 1), plant.world_frame()
        )[:, 0]
    ]
    reach = sum(np.linalg.norm(b - a) for a, b in zip(points[:-1], points[1:], strict=True))
    for joint in joints:
        if joint.type_name() == "prismatic":
            travel = joint.position_upper_limits()[0] - joint.position_lower_limits()[0]
            reach += travel if np.isfinite(travel) else 0.0
    return points[0], float(reach)


def _EndEffector(task: ArmTask, context, q) -> np.ndarray:
    """The end-effector point in world at q (the context is left at q)."""
    task.plant.SetPositions(context, q)
    return task.kinematics.Position(context)


def _Jacobian(task: ArmTask, context) -> np.ndarray:
    """The point's translational Jacobian (world) at the context's positions."""
    return task.kinematics.Jacobian(context)


def Margin(task: ArmTask, J: np.ndarray, axis_rows: np.ndarray | None = None) -> float:
    """The smallest singular value of the decoupling matrix: [J; S] with held joints S, or
    [J; G] with the tool axis's rows G (`_AxisRows`)."""
    if axis_rows is None:
        decoupling = DecouplingMatrix(J, task.held_joints)
    else:
        decoupling = np.vstack([J, axis_rows])
    return float(np.linalg.svd(decoupling, compute_uv=False)[-1])


def _ToolAxis(task: ArmTask, context) -> tuple[np.ndarray, np.ndarray]:
    """(u, J_w): the tool axis in world and the end-effector frame's angular Jacobian."""
    return task.kinematics.Axis(context, task.tool_axis), task.kinematics.AngularJacobian(context)


def _AxisRows(task: ArmTask, context) -> np.ndarray | None:
    """G = B^T J_w with B an orthonormal basis normal to the tool axis u: the rates of the
    axis's two angles (their rank does not depend on B); None without a tool axis."""
    if task.tool_axis is None:
        return None
    u, J_w = _ToolAxis(task, context)
    basis = np.linalg.svd(u.reshape(1, 3))[2][1:]  # (2, 3), rows normal to u
    return basis @ J_w


def _ReachWithin(
    task: ArmTask, context, target_W, q_start, iterations: int = 60, direction_W=None
) -> tuple[np.ndarray, float]:
    """(q, distance) of a damped least-squares walk to `target_W` within joint limits; with
    `direction_W`, the tool axis along it too (distance: the larger of metres and the axis
    error's norm). The walk's arithmetic is written out for its small arrays (numpy's general
    functions cost more in their calls than in their arithmetic): the same operations, the
    same bits."""
    lower, upper = task.Limits()
    free = np.ones(len(q_start), dtype=bool)
    free[task.held_joints] = False
    low, high = lower[free], upper[free]
    q = np.array(q_start, dtype=float)
    error = np.inf
    rows = 3 if direction_W is None else 6
    damping = 1e-4 * np.eye(rows)
    J = np.empty((rows, int(np.count_nonzero(free))))
    residual = np.empty(rows)
    solve, maximum, minimum = np.linalg.solve, np.maximum, np.minimum
    for _ in range(iterations):
        y = _EndEffector(task, context, q)
        np.subtract(target_W, y, out=residual[:3])
        J[:3] = _Jacobian(task, context)[:, free]
        if direction_W is not None:
            u, J_w = _ToolAxis(task, context)
            # u' = omega x u = -[u]x J_w v
            skew = np.array([[0.0, -u[2], u[1]], [u[2], 0.0, -u[0]], [-u[1], u[0], 0.0]])
            np.subtract(direction_W, u, out=residual[3:])
            J[3:] = -skew @ J_w[:, free]
            error = float(np.abs(residual).max())
        else:
            error = float(np.sqrt(residual @ residual))
        if error < 1e-5:
            break
        step = J.T @ solve(J @ J.T + damping, residual)
        q[free] = minimum(maximum(q[free] + minimum(maximum(step, -0.3), 0.3), low), high)
    return q, error


def _Seeds(task: ArmTask, q_previous, posture, count: int = 4):
    """Starts for the walk, made as they are asked for (most points need only the first):
    the previous solution, the posture, and fixed random joint vectors within the limits
    (the same ones every call, so placement is deterministic)."""
    yield np.asarray(q_previous, float)
    yield np.asarray(posture, float)
    lower, upper = task.Limits()
    low = np.where(np.isfinite(lower), lower, -np.pi)
    high = np.where(np.isfinite(upper), upper, np.pi)
    rng = np.random.default_rng(1)
    for _ in range(count):
        seed = low + rng.uniform(0.1, 0.9, len(low)) * (high - low)
        seed[task.held_joints] = task.held_positions
        yield seed


def _PlacementMargin(
    task,
    context,
    R_WT,
    p_WT,
    points_T,
    q_seed,
    posture=None,
    limit_margin=0.05,
    directions_T=None,
):
    """The worst margin over the points at task-frame translation p_WT (0 if one is not
    reached within 1 mm, and its tool axis within 1e-3 along `directions_T`, away from the
    joint limits by `limit_margin` rad), and the last q."""
    lower, upper = task.Limits()
    worst = np.inf
    q = q_seed
    posture = q_seed if posture is None else posture
    for k, point in enumerate(points_T):
        target = R_WT @ point + p_WT
        direction = None if directions_T is None else R_WT @ directions_T[k]
        for seed in _Seeds(task, q, posture):
            candidate, error = _ReachWithin(task, context, target, seed, direction_W=direction)
            near_limit = np.minimum(candidate - lower, upper - candidate)
            if error <= 1e-3 and np.all(near_limit >= limit_margin):
                break
        else:
            return 0.0, q_seed
        q = candidate
        _EndEffector(task, context, q)
        worst = min(worst, Margin(task, _Jacobian(task, context), _AxisRows(task, context)))
    return worst, q


def _ShellCandidates(shoulder, reach) -> list[np.ndarray]:
    """Part centres (world) on shells around a shoulder: 4 radii from 0.35 to 0.8 of the
    reach, 6 azimuths, 3 heights (a revolute arm works best at mid reach)."""
    centres = []
    for radius in np.linspace(0.35, 0.8, 4) * reach:
        for azimuth in np.radians([0.0, 45.0, -45.0, 90.0, -90.0, 180.0]):
            for height in np.array([-0.3, 0.0, 0.3]) * reach:
                centres.append(
                    shoulder
                    + np.array([radius * np.cos(azimuth), radius * np.sin(azimuth), height])
                )
    return centres


def _WorkspaceCandidates(
    task: ArmTask, context, posture, count: int = 16, samples: int = 200
) -> list[np.ndarray]:
    """Part centres (world) where the arm itself is best conditioned: the end-effector point
    at the posture, then at the `count` best of `samples` joint vectors drawn from the middle
    half of each limited joint's range (-pi to pi on an unlimited side; held joints at
    theirs; the same draw every call), by the margin there. Any chain of revolute and
    prismatic joints has them, a gantry's box of travel as much as an elbow arm's sphere."""
    lower, upper = task.Limits()
    low = np.where(np.isfinite(lower), lower, -np.pi)
    high = np.where(np.isfinite(upper), upper, np.pi)
    quarter = np.where(np.isfinite(lower) & np.isfinite(upper), 0.25, 0.0) * (high - low)
    low, high = low + quarter, high - quarter
    rng = np.random.default_rng(2)
    scored = []
    for _ in range(samples):
        q = low + rng.uniform(0.0, 1.0, len(low)) * (high - low)
        q[task.held_joints] = task.held_positions
        point = _EndEffector(task, context, q)
        scored.append((Margin(task, _Jacobian(task, context), _AxisRows(task, context)), point))
    scored.sort(key=lambda item: -item[0])
    return [_EndEffector(task, context, posture)] + [point for _, point in scored[:count]]


def _BestPlacement(
    task, context, R, candidates, points_T, coarse_points, posture, directions_T, coarse_dirs
):
    """(margin, p_WT) of the best task-frame translation among `candidates`, refined (margin
    0 and None if no candidate reaches the part): each scored on `coarse_points`, the best
    three on every point, the best of those refined by Nelder-Mead."""
    from scipy.optimize import minimize

    scored = []
    for p_WT in candidates:
        margin, q = _PlacementMargin(
            task, context, R, p_WT, coarse_points, posture, posture, directions_T=coarse_dirs
        )
        scored.append((margin, tuple(p_WT), q))
    scored.sort(key=lambda item: -item[0])
    best_margin, best_p, best_q = 0.0, None, posture
    for margin, p_WT, q in scored[:3]:
        if margin <= 0:
            continue
        full, q_full = _PlacementMargin(
            task, context, R, np.array(p_WT), points_T, q, posture, directions_T=directions_T
        )
        if full > best_margin:
            best_margin, best_p, best_q = full, np.array(p_WT), q_full
    if best_p is not None:
        seed_q = best_q

        def negative_margin(p):
            return -_PlacementMargin(
                task, context, R, p, points_T, seed_q, posture, directions_T=directions_T
            )[0]

        refined = minimize(
            negative_margin,
            best_p,
            method="Nelder-Mead",
            options={"xatol": 2e-3, "fatol": 1e-4, "maxfev": 60, "initial_simplex": None},
        )
        if -refined.fun > best_margin:
            best_margin, best_p = -refined.fun, refined.x
    return best_margin, best_p


def PlacePart(
    task: ArmTask,
    context,
    points_T: np.ndarray,
    R_WT: RotationMatrix,
    posture: np.ndarray,
    min_margin: float,
    directions_T: np.ndarray | None = None,
) -> tuple[RigidTransform, float]:
    """X_WT maximizing the worst margin over `points_T` (task frame); returns it and the
    margin. With a tool axis (`ArmTask.tool_axis`), each point's axis is held along its
    `directions_T` row too, and the margin is that of [J; G].

    The part's centre is tried on shells around the arm's shoulder (`ArmReach`) first; if
    no shell keeps `min_margin` (an arm without a shoulder: prismatic or mixed, such as a
    gantry, or a part the shells miss), where the arm's sampled workspace is best
    conditioned (`_WorkspaceCandidates`). docs/arms.md.

    Raises:
        PlacementError: no candidate reaches the part with `min_margin`; the message gives
            the best margin and the part's size against the arm's reach.
    """
    plant = task.plant
    R = np.array(R_WT.matrix())
    points_T = np.asarray(points_T, dtype=float)
    center_T = points_T.mean(axis=0)
    plant.SetPositions(context, posture)
    shoulder, reach = ArmReach(task, context)
    reach = max(reach, 1e-3)
    size = float(np.max(np.linalg.norm(points_T - center_T, axis=1)))
    # Coarse: a few points each (the centre and the farthest), the full set on the best.
    farthest = np.argsort(-np.linalg.norm(points_T - center_T, axis=1))[:4]
    coarse_points = points_T[farthest]
    coarse_directions = None if directions_T is None else directions_T[farthest]
    if directions_T is None:  # the centre too (a point inside the part has no normal)
        coarse_points = np.vstack([center_T, coarse_points])

    def search(centres_W):
        candidates = [centre_W - R @ center_T for centre_W in centres_W]
        return _BestPlacement(
            task,
            context,
            R,
            candidates,
            points_T,
            coarse_points,
            posture,
            directions_T,
            coarse_directions,
        )

    best_margin, best_p = search(_ShellCandidates(shoulder, reach))
    if best_margin < min_margin:
        margin, p_WT = search(_WorkspaceCandidates(task, context, posture))
        if margin > best_margin:
            best_margin, best_p = margin, p_WT
    if best_p is None or best_margin < min_margin:
        raise PlacementError(
            f"no placement of the part keeps the arm's margin >= {min_margin:g} (best "
            f"{best_margin:.4f}): the part spans {2 * size:.3f} m, the arm reaches about "
            f"{reach:.3f} m from its shoulder"
        )
    return RigidTransform(R_WT, best_p), best_margin
