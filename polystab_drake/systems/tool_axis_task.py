"""The tool axis as a task of the feedback linearization: the two angles' terms at a state
(`CalcToolAxisTerms`: theta, theta', and theta'' = rows qdd + bias), the rows of theta' in the
joint velocities (`ToolAxisRateRows`), and the task stacked under the point task
(`ToolAxisTask`). The targets and their blends are `tool_orientation`'s.

The two outputs are the tangential parts of the tool axis u (world: u = R_WE axis):

    theta_1 = c_1 . u,  theta_2 = c_2 . u,   c_1 = d x b_1 = b_2,  c_2 = d x b_2 = -b_1

(zero iff u = d, for u . d > 0; the spin about the axis is left free for the null space),

    theta_k'  = c_k' . u + (u x c_k) . omega,
    theta_k'' = c_k'' . u + 2 c_k' . (omega x u) + (u x c_k) . (J_w qdd + Jdot_w v)
                + ((omega x u) x c_k) . omega.

A moving target's c_k'' is affine in the end-effector acceleration, c_k'' = M_k yddot + c_k0
with yddot = J qdd + Jdot v, so theta'' = rows qdd + bias with

    rows_k = (u x c_k)^T J_w + u^T M_k J,
    bias_k = (u x c_k) . alpha_bias + ((omega x u) x c_k) . omega + u . (M_k Jdot v + c_k0)
             + 2 c_k' . (omega x u),

the rows the feedback linearization stacks under the position task's J: the closed loop is
theta'' = v_orientation exactly, on a facet and across ridges alike, decoupled from (xi, eta)
(docs/arms.md, "The tool axis"). Everything here is in the task frame.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

from polystab_drake.geometry.vectors import Cross
from polystab_drake.systems.tool_orientation import (
    CrossRows,
    FacetNormalTarget,
    ToolTarget,
)


class ToolAxisTerms(NamedTuple):
    """The orientation outputs and their model terms at one state (task frame)."""

    angles: np.ndarray  # theta (2,)
    rates: np.ndarray  # theta' (2,)
    rows: np.ndarray  # (2, N): theta'' = rows qdd + bias
    bias: np.ndarray  # beta (2,)
    axis: np.ndarray  # u (3,)
    target: np.ndarray  # d (3,)


def CalcToolAxisTerms(
    plant,
    plant_context,
    frame,
    p_FE,
    axis_E,
    X_TW,
    signal,
    target: ToolTarget,
    t: float = 0.0,
) -> ToolAxisTerms:
    """The orientation outputs of the tool axis `axis_E` (end-effector frame) against
    `target` (with its `signal`: the facet signal, or its own), at the plant context's state
    and time t; X_TW maps world into the task frame, p_FE is the end-effector point in
    `frame`."""
    world = plant.world_frame()
    kV = JacobianWrtVariable.kV
    v = plant.GetVelocities(plant_context)
    R_TW = X_TW.rotation().matrix()
    X_WF = frame.CalcPoseInWorld(plant_context)
    u = R_TW @ (X_WF.rotation().matrix() @ axis_E)
    J_W = plant.CalcJacobianSpatialVelocity(plant_context, kV, frame, p_FE, world, world)
    J = R_TW @ J_W.reshape(2, 3, -1)  # (angular, translational) rows, task frame
    bias_spatial = plant.CalcBiasSpatialAcceleration(plant_context, kV, frame, p_FE, world, world)
    alpha_bias = R_TW @ np.asarray(bias_spatial.rotational()).reshape(3)
    omega = J[0] @ v
    d, c, c_dot, c_ddot = target.TargetFrame(
        target.Direction(X_TW.multiply(X_WF.multiply(p_FE)), J[1] @ v, signal, t)
        if target.moving
        else target.Direction(None, None, signal, t),
        signal,
        t,
    )
    g = CrossRows(u, c)  # rows u x c_k
    omega_cross_u = Cross(omega, u)
    rows = g @ J[0]
    bias = g @ alpha_bias + CrossRows(omega_cross_u, c) @ omega + 2.0 * c_dot @ omega_cross_u
    bias += c_ddot[:, :, 0] @ u
    if target.moving:
        acceleration_bias = R_TW @ np.asarray(bias_spatial.translational()).reshape(3)
        M_u = np.einsum("i,kij->kj", u, c_ddot[:, :, 1:] - c_ddot[:, :, :1])  # u^T M_k
        rows = rows + M_u @ J[1]
        bias = bias + M_u @ acceleration_bias
    return ToolAxisTerms(
        angles=c @ u, rates=c_dot @ u + g @ omega, rows=rows, bias=bias, axis=u, target=d
    )


def ToolAxisRateRows(
    plant, plant_context, frame, p_FE, axis_E, X_TW, signal, target: ToolTarget
) -> np.ndarray:
    """R (2, N) with theta' = R v at the context's positions (theta' is linear in v: the
    target's rate is linear in the end-effector velocity); the plant context's velocities
    are left at zero."""
    num_v = plant.num_velocities()
    rows = np.zeros((2, num_v))
    for j in range(num_v):
        plant.SetVelocities(plant_context, np.eye(num_v)[j])
        rows[:, j] = CalcToolAxisTerms(
            plant, plant_context, frame, p_FE, axis_E, X_TW, signal, target
        ).rates
    plant.SetVelocities(plant_context, np.zeros(num_v))
    return rows


class ToolAxisTask:
    """The tool axis `axis` (end-effector frame, normalized) held along `target` (default:
    the selected facet's inward normal), as the null-space feedback linearization stacks it
    under the point task: its terms at a state (`Terms`) and the stacked task (`Stack`).

    Args:
        plant, frame, p_FE: the plant, the end-effector frame and the point in it.
        axis: the tool axis in `frame`.
        X_TW: the world in the task frame.
        target: a `ToolTarget`; its helper direction defaults to the task frame's z.
        time_offset: added to the time a time-dependent target is evaluated at.
    """

    def __init__(self, plant, frame, p_FE, axis, X_TW, target=None, time_offset: float = 0.0):
        axis = np.asarray(axis, dtype=float).reshape(3)
        self.axis = axis / np.linalg.norm(axis)
        self.target = FacetNormalTarget() if target is None else target
        if self.target.helper is None:
            self.target.helper = np.array([0.0, 0.0, 1.0])
        self.time_offset = float(time_offset)
        self._plant, self._frame, self._X_TW = plant, frame, X_TW
        self._p_FE = np.asarray(p_FE, dtype=float).reshape(3)

    def Terms(self, plant_context, signal, t: float, delay: float = 0.0) -> ToolAxisTerms:
        """`CalcToolAxisTerms` at the plant context's state, at time t + offset + delay."""
        time = t + self.time_offset + delay
        arguments = (self._plant, plant_context, self._frame, self._p_FE, self.axis, self._X_TW)
        return CalcToolAxisTerms(*arguments, signal, self.target, time)

    @staticmethod
    def Stack(jacobian, jacobian_dot_times_v, position_command, terms, command) -> tuple:
        """(A, b) with A qdd = b the point task (J qdd = yddot* - Jdot v) over the axis's
        (rows qdd = v_orientation - bias)."""
        return (
            np.vstack([jacobian, terms.rows]),
            np.concatenate([position_command - jacobian_dot_times_v, command - terms.bias]),
        )
