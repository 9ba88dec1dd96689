"""The null-space torque law of `TransverseFeedbackLinearization` (its ``null_space``
redundancy): the point task (and the tool axis's two angles stacked under it) solved for the
joint accelerations with the posture command in the null space of the task
(`NullSpaceAccelerations`), at the sample's state or the predicted mid-period one
(docs/sampled_data.md), and with ``constraints`` through the constrained solve
(systems/constrained_torque.py). A mixin: the attributes it reads are the linearization's.
"""

from __future__ import annotations

import numpy as np

from polystab_drake.systems._kernels import (
    MidPeriodState,
)
from polystab_drake.systems.task_kinematics import (
    NullSpaceAccelerations,
)
from polystab_drake.systems.tool_axis_task import ToolAxisTask


class NullSpaceTorqueLaw:
    """The null-space law's methods, mixed into `TransverseFeedbackLinearization`."""

    def _Task(self, jacobian, jacobian_dot_times_v, position_command, orientation):
        """(A, A qdd target): J, over the tool axis rows when the axis is held."""
        if orientation is None:
            return jacobian, position_command - jacobian_dot_times_v
        return ToolAxisTask.Stack(jacobian, jacobian_dot_times_v, position_command, *orientation)

    def _CalcConstrainedCache(self, context, abstract_value):
        abstract_value.set_value(self._NullSpaceTorque(context, None, constrained=True))

    def _ConstrainedTorque(
        self, context, mass, bias, gravity, jacobian, jdv, rotation, commands, orientation,
        accelerations,
    ):  # fmt: skip
        """(torque, active) of the constrained solve, from the law's `accelerations`. With
        the observer's estimate d (``disturbance_input``) the torque is M qdd + h - d, and
        the solve keeps the limits for it, as the observer corrects the command."""
        state = self._arm_state_port.Eval(context)
        transversal, tangential = commands
        channels = [
            (rotation[:1] @ jacobian, transversal - rotation[:1] @ jdv),
            (rotation[1:] @ jacobian, tangential - rotation[1:] @ jdv),
        ]
        if orientation is not None:
            terms, command = orientation
            channels.append((terms.rows, command - terms.bias))
        model_bias = bias - gravity
        disturbance = None
        if self._disturbance_port is not None:
            disturbance = self._disturbance_port.Eval(context)
            model_bias = model_bias - disturbance
        solution = self._constraints.Solve(
            state[: self._num_q], state[self._num_q :], mass, model_bias, channels,
            accelerations,
        )  # fmt: skip
        if disturbance is None:
            return mass @ solution.accelerations + bias - gravity, solution.active
        return mass @ solution.accelerations + model_bias, solution.active

    def _CalcNullSpaceTorque(self, context, output):
        output.SetFromVector(self._NullSpaceTorque(context)[0])

    def _NullSpaceTorque(self, context, _=None, constrained: bool = False):
        """(torque, active constraints) of the null-space law (constrained: through the
        constrained solve)."""
        kin = self.EvalTaskKinematics(context)
        signal = self._facet_port.Eval(context)
        rotation = np.vstack([signal[1:4], signal[5:11].reshape(2, 3)])  # [a; Q]
        transversal = self._transversal_command_port.Eval(context)
        tangential = self._tangential_command_port.Eval(context)
        task_acceleration = rotation.T @ np.concatenate([transversal, tangential])  # yddot*
        posture = self._redundant_command_port.Eval(context)
        orientation = None
        if self._tool is not None:
            orientation_command = self._orientation_command_port.Eval(context)
            orientation = (self._tool_axis_cache.Eval(context), orientation_command)
        task, target = self._Task(
            kin.jacobian, kin.jacobian_dot_times_v, task_acceleration, orientation
        )
        self._CheckRank(task, context, kin)
        accelerations = NullSpaceAccelerations(task, kin.mass_matrix, target, posture)
        if self._sampling_period == 0:
            if constrained:
                return self._ConstrainedTorque(
                    context, kin.mass_matrix, kin.bias, kin.gravity, kin.jacobian,
                    kin.jacobian_dot_times_v, rotation, (transversal, tangential), orientation,
                    accelerations,
                )  # fmt: skip
            return kin.mass_matrix @ accelerations + kin.bias - kin.gravity, np.zeros(3)
        # Sampled data: the same law at the state predicted for mid-period under the
        # accelerations commanded at the sample (docs/sampled_data.md).
        holder = self._kinematics_cache.Eval(context)
        middle = MidPeriodState(holder[3], accelerations, self._sampling_period)
        jacobian_W, jacobian_dot_times_v_W, mass, bias, gravity = (
            self._kinematics.CalcWorldDynamicsTerms(holder[2], middle)
        )
        if orientation is not None:
            orientation = (
                self._ToolAxisTerms(context, holder[2], 0.5 * self._sampling_period),
                orientation[1],
            )
        jacobian, jdv = self._R_TW @ jacobian_W, self._R_TW @ jacobian_dot_times_v_W[:, 0]
        task, target = self._Task(jacobian, jdv, task_acceleration, orientation)
        accelerations = NullSpaceAccelerations(task, mass, target, posture)
        if constrained:
            return self._ConstrainedTorque(
                context, mass, bias, gravity, jacobian, jdv, rotation, (transversal, tangential),
                orientation, accelerations,
            )  # fmt: skip
        return mass @ accelerations + bias - gravity, np.zeros(3)
