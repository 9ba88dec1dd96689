"""The tool axis held normal to the selected facet: two more feedback-linearized outputs.

A tool axis `axis` (a unit vector in the end-effector frame E) is held along the target
direction d of the selected facet: its inward normal -a, or tilted by `tilt` (rad) towards
the facet's first tangent direction Q_1 (spray guns, milling leads):

    d = cos(tilt) (-a) + sin(tilt) Q_1,   b_1 = cos(tilt) Q_1 + sin(tilt) a,   b_2 = Q_2,

with (b_1, b_2) an orthonormal basis of the plane normal to d. With u = R_WE axis the tool
axis in world and c_k = d x b_k, the two outputs are

    theta_k = c_k . u             (zero iff u is along d, for u . d > 0; the spin about the
                                   axis is left free, for the null space),
    theta_k'  = (u x c_k) . omega,
    theta_k'' = (u x c_k) . (J_w qdd + Jdot_w v) + ((omega x u) x c_k) . omega,

so on a facet (d, b_k constant) theta'' = G J_w qdd + beta, with G = [u x c_1; u x c_2], the
rows the feedback linearization stacks under the position task's J: the closed loop is then
theta'' = v_orientation exactly, decoupled from (xi, eta) (docs/arms.md).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable

ORIENTATION_STATE_SIZE = 4
"""(theta_1, theta_2, theta_1', theta_2')."""


class ToolAxisTerms(NamedTuple):
    """The orientation outputs and their model terms at one state (world frame)."""

    angles: np.ndarray  # theta (2,)
    rates: np.ndarray  # theta' (2,)
    rows: np.ndarray  # G J_w (2, N): theta'' = rows qdd + bias
    bias: np.ndarray  # beta (2,)
    world_axis: np.ndarray  # u (3,)


def TargetDirection(normal, tangent_basis, tilt: float):
    """(d, b_1, b_2) of a facet (task frame): the target axis and the basis normal to it."""
    normal = np.asarray(normal, dtype=float)
    q1, q2 = np.asarray(tangent_basis, dtype=float).reshape(2, 3)
    d = -np.cos(tilt) * normal + np.sin(tilt) * q1
    b1 = np.cos(tilt) * q1 + np.sin(tilt) * normal
    return d, b1, q2


def FixedTarget(direction):
    """(d, b_1, b_2) for a fixed target direction (task frame)."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    helper = np.eye(3)[int(np.argmin(np.abs(d)))]
    b1 = np.cross(d, helper)
    b1 /= np.linalg.norm(b1)
    return d, b1, np.cross(d, b1)


def CalcToolAxisTerms(
    plant,
    plant_context,
    frame,
    axis_E,
    R_WT: np.ndarray,
    facet_signal,
    tilt: float,
    fixed_target=None,
) -> ToolAxisTerms:
    """The orientation outputs of the tool axis `axis_E` (end-effector frame) against the
    target of the facet in `facet_signal` (task frame; R_WT rotates it into world), or the
    fixed `(d, b_1, b_2)` of `FixedTarget`, at the plant context's state."""
    world = plant.world_frame()
    kV = JacobianWrtVariable.kV
    v = plant.GetVelocities(plant_context)
    u = frame.CalcRotationMatrixInWorld(plant_context).matrix() @ axis_E
    J_w = plant.CalcJacobianAngularVelocity(plant_context, kV, frame, world, world)
    omega = J_w @ v
    bias_spatial = plant.CalcBiasSpatialAcceleration(
        plant_context, kV, frame, np.zeros(3), world, world
    )
    alpha_bias = np.asarray(bias_spatial.rotational()).reshape(3)
    if fixed_target is None:
        d, b1, b2 = TargetDirection(facet_signal[1:4], facet_signal[5:11], tilt)
    else:
        d, b1, b2 = fixed_target
    c = np.array([np.cross(R_WT @ d, R_WT @ b) for b in (b1, b2)])  # c_k = d x b_k (world)
    g = np.cross(u, c)  # rows u x c_k
    omega_cross_u = np.cross(omega, u)
    bias = g @ alpha_bias + np.cross(omega_cross_u, c) @ omega
    return ToolAxisTerms(angles=c @ u, rates=g @ omega, rows=g @ J_w, bias=bias, world_axis=u)
