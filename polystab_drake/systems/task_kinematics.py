"""The end-effector point's kinematics in a task frame: one computation for every caller.

For the point E (``p_FE`` in the end-effector frame F) and a task frame T (``X_TW`` maps the
world into it; the world itself when None), `TaskKinematicsCalculator` gives

- y = h(q) = R_TW p_WE + p_TW, the point in T (`Position`);
- J, the 3xN translational Jacobian wrt v, and Jdot v, in T (`Jacobian`, `Calc`);
- the end-effector frame's angular-velocity Jacobian and a frame-fixed axis in T
  (`AngularJacobian`, `Axis`: what a held tool axis needs);
- with the dynamics, M(q), C(q, v) v (plus joint damping) and tau_g(q): the `TaskKinematics`
  record the feedback linearization reads once a step.

The feedback linearization, the placement and IK (`placement.py`, `arm.py`), the factory's
checks and start, and the viewer all call it, so y and J are computed one way everywhere.
The two ways of handling the redundant joints start from J here too: `DecouplingMatrix` stacks
J on the rows that select the held joints (eq. 3.5), `NullSpaceAccelerations` resolves the
rest in the null space of J.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.math import RigidTransform
from pydrake.multibody.tree import JacobianWrtVariable

_KV = JacobianWrtVariable.kV


@dataclass
class TaskKinematics:
    """The model terms the feedback linearization needs, all in the task frame."""

    positions: np.ndarray  # q (N,)
    velocities: np.ndarray  # v (N,)
    end_effector: np.ndarray  # y = h(q) (3,)
    end_effector_velocity: np.ndarray  # ydot = J v (3,)
    jacobian: np.ndarray  # J (3, N)
    jacobian_dot_times_v: np.ndarray  # Jdot v (3,)
    mass_matrix: np.ndarray  # M(q) (N, N)
    bias: np.ndarray  # C(q, v) v, plus D v for joints with damping (N,)
    gravity: np.ndarray  # tau_g(q) (N,)


class TaskKinematicsCalculator:
    """The kinematics of one plant's end-effector point in one task frame, with the constant
    parts (world frame, R_TW and p_TW as arrays) hoisted out of the per-step call: the five
    plant queries cost ~28 us together, and RigidTransform calls from Python added ~40 us
    more per step (tests/test_fast_paths.py checks it against Drake's other routes).

    The `Position`, `Jacobian`, `AngularJacobian` and `Axis` queries read the plant
    context's positions as they are; `Calc` and `CalcWorldDynamicsTerms` set the state first.

    Args:
        plant: a finalized plant (only read).
        end_effector_frame: the frame F of the end-effector point.
        p_FE: the end-effector point in F (3 values).
        X_TW: the world in the task frame T; None for the world itself.
    """

    def __init__(self, plant, end_effector_frame, p_FE, X_TW: RigidTransform | None = None):
        self.plant = plant
        self.frame = end_effector_frame
        self.p_FE = np.asarray(p_FE, dtype=float).reshape(3, 1)
        self.world = plant.world_frame()
        # In world (X_TW None) the plant's own arrays are returned, not rotated by I.
        self.R_TW = None if X_TW is None else np.array(X_TW.rotation().matrix())
        self.p_TW = None if X_TW is None else np.array(X_TW.translation())
        self.num_q = plant.num_positions()
        # Joint damping of the model file (<dynamics damping>, D v opposing the motion) is
        # part of the plant's dynamics, so the linearization cancels it with C v.
        damping = np.zeros(plant.num_velocities())
        for index in plant.GetJointIndices():
            joint = plant.get_joint(index)
            if joint.num_velocities() > 0:
                start = joint.velocity_start()
                damping[start : start + joint.num_velocities()] = joint.default_damping_vector()
        self.damping = damping if np.any(damping) else None

    # -- kinematics at the context's positions ------------------------------------------------
    def Position(self, plant_context) -> np.ndarray:
        """y = R_TW p_WE + p_TW (3,)."""
        p_WE = self.plant.CalcPointsPositions(plant_context, self.frame, self.p_FE, self.world)
        return p_WE[:, 0] if self.R_TW is None else self.R_TW @ p_WE[:, 0] + self.p_TW

    def PositionsAt(self, plant_context, joint_positions) -> np.ndarray:
        """(K, 3): y at each row q of `joint_positions` (K, N), e.g. a log's; the context
        is left at the last row."""
        points = np.empty((len(joint_positions), 3))
        for k, q in enumerate(joint_positions):
            self.plant.SetPositions(plant_context, q)
            points[k] = self.Position(plant_context)
        return points

    def Jacobian(self, plant_context) -> np.ndarray:
        """J = R_TW J_W (3, N), the translational Jacobian of the point wrt v."""
        J_W = self._WorldJacobian(plant_context)
        return J_W if self.R_TW is None else self.R_TW @ J_W

    def AngularJacobian(self, plant_context) -> np.ndarray:
        """R_TW J_w (3, N): the end-effector frame's angular velocity wrt v, in T."""
        world = self.world
        J_w = self.plant.CalcJacobianAngularVelocity(plant_context, _KV, self.frame, world, world)
        return J_w if self.R_TW is None else self.R_TW @ J_w

    def Axis(self, plant_context, axis_F) -> np.ndarray:
        """R_TW R_WF axis_F: a direction fixed in the end-effector frame, in T (3,)."""
        R_WF = self.frame.CalcRotationMatrixInWorld(plant_context).matrix()
        u_W = R_WF @ np.asarray(axis_F, dtype=float).reshape(3)
        return u_W if self.R_TW is None else self.R_TW @ u_W

    def _WorldJacobian(self, plant_context) -> np.ndarray:
        world = self.world
        return self.plant.CalcJacobianTranslationalVelocity(
            plant_context, _KV, self.frame, self.p_FE, world, world
        )

    def _WorldBias(self, plant_context) -> np.ndarray:
        """Jdot v in world (3, 1)."""
        world = self.world
        return self.plant.CalcBiasTranslationalAcceleration(
            plant_context, _KV, self.frame, self.p_FE, world, world
        )

    # -- kinematics and dynamics at a state ---------------------------------------------------
    def _Bias(self, plant_context, v: np.ndarray) -> np.ndarray:
        """C(q, v) v, plus D v for joints with damping."""
        bias = self.plant.CalcBiasTerm(plant_context)
        return bias if self.damping is None else bias + self.damping * v

    def CalcWorldDynamicsTerms(self, plant_context, state: np.ndarray) -> tuple:
        """(J, Jdot v, M, C v, tau_g) at `state` as the plant gives them (J and Jdot v in
        world, Jdot v as (3, 1)): the terms of the torque, without the task-frame rotation
        and the TaskKinematics record (the mid-period torque's, once a step)."""
        plant = self.plant
        plant.SetPositionsAndVelocities(plant_context, state)
        return (
            self._WorldJacobian(plant_context),
            self._WorldBias(plant_context),
            plant.CalcMassMatrix(plant_context),
            self._Bias(plant_context, state[self.num_q :]),
            plant.CalcGravityGeneralizedForces(plant_context),
        )

    def Calc(self, plant_context, state: np.ndarray, dynamics: bool = True) -> TaskKinematics:
        """The record at `state`; with `dynamics` False without M, C v and tau_g (None, for
        `CompleteDynamics` to fill in when asked)."""
        plant = self.plant
        plant.SetPositionsAndVelocities(plant_context, state)
        J = self.Jacobian(plant_context)
        jdv = self._WorldBias(plant_context)[:, 0]
        v = state[self.num_q :]
        return TaskKinematics(
            positions=state[: self.num_q],
            velocities=v,
            end_effector=self.Position(plant_context),
            end_effector_velocity=J @ v,
            jacobian=J,
            jacobian_dot_times_v=jdv if self.R_TW is None else self.R_TW @ jdv,
            mass_matrix=plant.CalcMassMatrix(plant_context) if dynamics else None,
            bias=self._Bias(plant_context, v) if dynamics else None,
            gravity=plant.CalcGravityGeneralizedForces(plant_context) if dynamics else None,
        )

    def CompleteDynamics(self, plant_context, kinematics: TaskKinematics) -> None:
        """Fills in M, C v and tau_g of a record made by `Calc(..., dynamics=False)` from
        `plant_context`, still at the record's state."""
        if kinematics.mass_matrix is None:
            kinematics.mass_matrix = self.plant.CalcMassMatrix(plant_context)
            kinematics.bias = self._Bias(plant_context, kinematics.velocities)
            kinematics.gravity = self.plant.CalcGravityGeneralizedForces(plant_context)


def CalcTaskKinematics(
    plant, plant_context, end_effector_frame, p_FE, X_TW: RigidTransform | None = None
) -> TaskKinematics:
    """Evaluates y, J, Jdot v, M, C v and tau_g at the plant context's state."""
    calculator = TaskKinematicsCalculator(plant, end_effector_frame, p_FE, X_TW)
    return calculator.Calc(plant_context, plant.GetPositionsAndVelocities(plant_context))


def DecouplingMatrix(jacobian: np.ndarray, redundant_joints) -> np.ndarray:
    """D = [J; S] (eq. 3.5): the task Jacobian stacked on the rows selecting the redundant
    joints (the thesis's wrist output of section 5.1: S = e_4^T)."""
    selector = np.zeros((len(redundant_joints), jacobian.shape[1]))
    selector[np.arange(len(redundant_joints)), list(redundant_joints)] = 1.0
    return np.vstack([jacobian, selector])


def NullSpaceAccelerations(
    jacobian: np.ndarray, mass_matrix: np.ndarray, task_acceleration: np.ndarray, posture
) -> np.ndarray:
    """qdd = J# (yddot - Jdot v) + (I - J# J) qdd_0, with J# = M^-1 J' (J M^-1 J')^-1 the
    dynamically consistent generalized inverse (Khatib): J qdd = `task_acceleration` exactly
    (J (I - J# J) = 0), and the posture acceleration qdd_0 acts only in the null space of J.

    Args:
        jacobian: J (3, N).
        mass_matrix: M (N, N).
        task_acceleration: yddot - Jdot v (3,).
        posture: qdd_0 (N,).
    """
    inverse_mass_jacobian_t = np.linalg.solve(mass_matrix, jacobian.T)  # M^-1 J'
    pseudo_inverse = inverse_mass_jacobian_t @ np.linalg.inv(jacobian @ inverse_mass_jacobian_t)
    posture = np.asarray(posture, dtype=float)
    return pseudo_inverse @ task_acceleration + posture - pseudo_inverse @ (jacobian @ posture)
