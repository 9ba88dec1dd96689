"""A one-sample computation delay's compensation: the arm state one control period ahead.

A real controller samples the state at t_k, computes, and its torque takes effect at the
next sample t_{k+1} (a delay of one period, ``computation_delay: 1``). The torque that acts
over [t_k, t_{k+1}) is then the one computed at t_{k-1}, already known at t_k, so the state
at t_{k+1} can be predicted from the model: the controller computes its torque for the state
it will act on (docs/sampled_data.md, "Computation delay").
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from polystab_drake.systems.plant_context import DeclareScratchPlantContext, DenseActuationMatrix


class OnePeriodStatePredictor(LeafSystem):
    """x(t + T) of the nominal arm model under a torque held over [t, t + T).

    .. pydrake_system::

        name: OnePeriodStatePredictor
        input_ports:
        - arm_state
        - held_torque
        output_ports:
        - predicted_arm_state

    ``held_torque`` is the torque that acts over the coming period (with a one-sample delay:
    the output of the hold that samples the controller, which the delay's hold takes over at
    the next sample). The prediction integrates M(q) qdd + C(q, v) v = tau_g(q) + tau with
    one classical Runge-Kutta step of length T (local error O(T^5)); friction, saturation
    and disturbances, unknown to the controller, are not predicted, except the disturbance
    observer's estimate d (generalized forces, input ``disturbance_estimate`` with
    `disturbance_input`): then tau = B u + d. The held torque has the estimate subtracted
    (the observer's correction); without d in the model the prediction would take that
    correction for a deceleration, M^-1 d, and the law would act on a state off by
    T M^-1 d in velocity: a steady error the observer cannot see (docs/observer.md,
    "With a computation delay").

    Args:
        plant: the finalized arm plant (it is only read).
        period: T (s), the control period.
        disturbance_input: declare the ``disturbance_estimate`` input (N generalized forces).
    """

    def __init__(self, plant, period: float, disturbance_input: bool = False):
        super().__init__()
        if not (np.isfinite(period) and period > 0):
            raise ValueError(f"the prediction period must be positive, got {period}")
        self._plant = plant
        self._period = float(period)
        self._num_q = plant.num_positions()
        num_x = plant.num_positions() + plant.num_velocities()
        self._arm_state_port = self.DeclareVectorInputPort("arm_state", num_x)
        self._held_torque_port = self.DeclareVectorInputPort("held_torque", plant.num_actuators())
        self._disturbance_port = None
        if disturbance_input:
            self._disturbance_port = self.DeclareVectorInputPort(
                "disturbance_estimate", plant.num_velocities()
            )
        self._scratch = DeclareScratchPlantContext(self, plant, "plant context for the prediction")
        self._actuation = DenseActuationMatrix(plant)
        self._predicted_port = self.DeclareVectorOutputPort(
            "predicted_arm_state", num_x, self._CalcPrediction
        )

    def _Derivative(self, plant_context, x, tau):
        plant, n = self._plant, self._num_q
        plant.SetPositionsAndVelocities(plant_context, x)
        rhs = tau - plant.CalcBiasTerm(plant_context)
        rhs += plant.CalcGravityGeneralizedForces(plant_context)
        return np.concatenate([x[n:], np.linalg.solve(plant.CalcMassMatrix(plant_context), rhs)])

    def _CalcPrediction(self, context, output):
        plant_context = self._scratch.Eval(context)[0]  # this context's scratch plant context
        x = np.array(self._arm_state_port.Eval(context))
        tau = self._actuation @ self._held_torque_port.Eval(context)
        if self._disturbance_port is not None:
            tau = tau + self._disturbance_port.Eval(context)
        T = self._period
        k1 = self._Derivative(plant_context, x, tau)
        k2 = self._Derivative(plant_context, x + 0.5 * T * k1, tau)
        k3 = self._Derivative(plant_context, x + 0.5 * T * k2, tau)
        k4 = self._Derivative(plant_context, x + T * k3, tau)
        output.SetFromVector(x + (T / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4))

    def get_arm_state_input_port(self):
        return self._arm_state_port

    def get_held_torque_input_port(self):
        return self._held_torque_port

    def get_disturbance_estimate_input_port(self):
        """The observer's estimate (N generalized forces), or None without
        `disturbance_input`."""
        return self._disturbance_port

    def get_predicted_arm_state_output_port(self):
        return self._predicted_port
