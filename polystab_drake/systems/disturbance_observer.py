"""`JointDisturbanceObserver`: the lumped disturbance of every linearized channel, estimated
in joint space and subtracted from the torque (docs/observer.md).

The arm is M(q) qdd + C(q, v) v = tau_g(q) + tau + tau_d, where tau_d lumps what the
controller's model does not hold: link masses and centres of mass, a tool, joint friction,
the hold's residual error. After the feedback linearization each channel the law linearizes
(transversal, tangential, redundant or null-space posture, tool axis) is y'' = v + d with
d = (its row of D M^-1) tau_d; subtracting an estimate of tau_d from the torque corrects all
of them at once, and a facet switch, which only rotates the channels, neither resets nor
kicks a joint-space estimate.

Sampled (``period`` T > 0): at each sample t_k the velocity change over the last period
under the torque that was applied over it (after the hold, the delay's hold and the torque
limits: the estimate does not wind up while the limits saturate) gives the disturbance
torque averaged over the period, the residual

    r_k = M(q_m) (v_k - v_(k-1)) / T + C(q_m, v_m) v_m - tau_g(q_m) - u_(k-1),
    q_m = (q_k + q_(k-1)) / 2,  v_m = (v_k + v_(k-1)) / 2                          (O1)

(a discrete generalized-momentum residual, second-order accurate in T), filtered by the
exact discretization of a first-order lag of bandwidth w:

    tau_d_hat_k = tau_d_hat_(k-1) + (1 - exp(-w T)) (r_k - tau_d_hat_(k-1)),            (O2)

started from the first residual, tau_d_hat_1 = r_1 (a tool or a mass error present from the
start is then known after one period, not learned over 1 / w while the arm sags under it).

The torque sampled at t_k is the commanded one minus tau_d_hat_k (computed from the same
inputs: no extra period of lag). For a constant tau_d and an exact model r_k = tau_d, so the
estimate's error decays as exp(-w T k) whatever the control law does (separation).

Continuous (``period`` 0): an extended-state observer in joint space, states (z, tau_d_hat),

    z' = M^-1 (u + tau_d_hat - C v + tau_g) + 2 w (v - z),  tau_d_hat' = w^2 M (v - z),  (O3)

whose error (v - z, M^-1 (tau_d - tau_d_hat)) has a double pole at -w; with an exact model
and z(0) = v(0) the estimate stays zero.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem, ValueProducer

from polystab_drake.systems.plant_context import DeclareScratchPlantContext, DenseActuationMatrix


class JointDisturbanceObserver(LeafSystem):
    """The generalized disturbance torque's estimate, and the torque corrected by it.

    .. pydrake_system::

        name: JointDisturbanceObserver
        input_ports:
        - arm_state
        - commanded_torque
        - applied_torque
        output_ports:
        - torque
        - disturbance_estimate
        - sample_estimate

    ``arm_state`` is the controller's measured (q, v) (not a prediction); ``applied_torque``
    the actuators' torque (after the holds and the limits); ``commanded_torque`` the law's.
    ``torque`` = ``commanded_torque`` - ``disturbance_estimate``; ``sample_estimate`` is the
    estimate that torque subtracts at this sample (for a constrained solve that keeps the
    limits for the corrected torque: `TransverseFeedbackLinearization`'s
    ``disturbance_input``). Sampled, the discrete state
    is ``[previous arm state (2N), estimate (N), samples]``, updated every period (samples:
    0 before the first, which only stores the state; 1 after it, so the next estimate is
    that sample's residual; 2 from then on); continuous, the state is (z, estimate),
    continuous.

    Args:
        plant: the controller's model (finalized; only read).
        bandwidth: w (rad/s, > 0).
        period: T (s, >= 0), the control period; 0 for the continuous observer.
        initial_velocities: v(0), the continuous observer's z(0) (default zeros).
    """

    def __init__(self, plant, bandwidth: float, period: float, initial_velocities=None):
        super().__init__()
        if not (np.isfinite(bandwidth) and bandwidth > 0):
            raise ValueError(f"the observer's bandwidth must be positive, got {bandwidth}")
        if not (np.isfinite(period) and period >= 0):
            raise ValueError(f"the observer's period must be >= 0, got {period}")
        self._plant = plant
        self._bandwidth = float(bandwidth)
        self._period = float(period)
        num_q, num_v = plant.num_positions(), plant.num_velocities()
        self._num_q, self._num_v = num_q, num_v
        self._actuation = DenseActuationMatrix(plant)
        self._arm_state_port = self.DeclareVectorInputPort("arm_state", num_q + num_v)
        self._commanded_torque_port = self.DeclareVectorInputPort(
            "commanded_torque", plant.num_actuators()
        )
        self._applied_torque_port = self.DeclareVectorInputPort(
            "applied_torque", plant.num_actuators()
        )
        self._scratch = DeclareScratchPlantContext(
            self, plant, "plant context of the observer's model terms"
        )
        if self._period > 0:
            self._gain = 1.0 - np.exp(-self._bandwidth * self._period)  # (O2)
            initial = np.zeros(num_q + 2 * num_v + 1)
            self._state_index = self.DeclareDiscreteState(BasicVector(initial))
            self.DeclarePeriodicDiscreteUpdateEvent(self._period, 0.0, self._Update)
            self._estimate_cache = self.DeclareCacheEntry(
                description="the estimate at this sample",
                value_producer=ValueProducer(
                    allocate=lambda: AbstractValue.Make(np.zeros(num_v)),
                    calc=self._CalcSampledEstimate,
                ),
                prerequisites_of_calc={
                    self.xd_ticket(),
                    self._arm_state_port.ticket(),
                    self._applied_torque_port.ticket(),
                },
            )
            torque_prerequisites = {
                self._estimate_cache.ticket(),
                self._commanded_torque_port.ticket(),
            }
            estimate_prerequisites = {self.xd_ticket()}
        else:
            z0 = np.zeros(num_v) if initial_velocities is None else initial_velocities
            z0 = np.asarray(z0, dtype=float)
            self.DeclareContinuousState(BasicVector(np.concatenate([z0, np.zeros(num_v)])))
            torque_prerequisites = {self.xc_ticket(), self._commanded_torque_port.ticket()}
            estimate_prerequisites = {self.xc_ticket()}
        self._torque_port = self.DeclareVectorOutputPort(
            "torque", plant.num_actuators(), self._CalcTorque, torque_prerequisites
        )
        self._estimate_port = self.DeclareVectorOutputPort(
            "disturbance_estimate", num_v, self._CalcEstimateOutput, estimate_prerequisites
        )
        self._sample_estimate_port = self.DeclareVectorOutputPort(
            "sample_estimate",
            num_v,
            lambda context, output: output.SetFromVector(self._Estimate(context)),
            torque_prerequisites - {self._commanded_torque_port.ticket()},
        )

    # -- model terms -------------------------------------------------------------------------
    def _ModelTerms(self, context, q, v):
        """(M, C v - tau_g) of the model at (q, v)."""
        plant, plant_context = self._plant, self._scratch.Eval(context)[0]
        plant.SetPositions(plant_context, q)
        plant.SetVelocities(plant_context, v)
        mass = plant.CalcMassMatrix(plant_context)
        bias = plant.CalcBiasTerm(plant_context) - plant.CalcGravityGeneralizedForces(
            plant_context
        )
        return mass, bias

    # -- sampled: eqs. (O1), (O2) ------------------------------------------------------------
    def _CalcSampledEstimate(self, context, abstract_value):
        state = context.get_discrete_state(self._state_index).get_value()
        n_q, n_v = self._num_q, self._num_v
        previous_estimate = state[n_q + n_v : n_q + 2 * n_v]
        if state[-1] == 0:  # the first sample: no period behind it yet
            abstract_value.set_value(np.array(previous_estimate))
            return
        x = self._arm_state_port.Eval(context)
        q, v = x[:n_q], x[n_q:]
        q_previous, v_previous = state[:n_q], state[n_q : n_q + n_v]
        mass, bias = self._ModelTerms(context, 0.5 * (q + q_previous), 0.5 * (v + v_previous))
        applied = self._actuation @ self._applied_torque_port.Eval(context)
        residual = mass @ (v - v_previous) / self._period + bias - applied  # (O1)
        if state[-1] == 1:  # the first residual: the filter starts from it, not from zero
            abstract_value.set_value(residual)
            return
        abstract_value.set_value(
            previous_estimate + self._gain * (residual - previous_estimate)  # (O2)
        )

    def _Update(self, context, discrete_state):
        x = self._arm_state_port.Eval(context)
        estimate = self._estimate_cache.Eval(context)
        samples = context.get_discrete_state(self._state_index).get_value()[-1]
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(
            np.concatenate([x, estimate, [min(samples + 1.0, 2.0)]])
        )
        return EventStatus.Succeeded()

    # -- continuous: eq. (O3) ----------------------------------------------------------------
    def DoCalcTimeDerivatives(self, context, derivatives):
        if self._period > 0:  # sampled: no continuous state
            return
        n_q, n_v = self._num_q, self._num_v
        observer = context.get_continuous_state_vector().CopyToVector()
        z, estimate = observer[:n_v], observer[n_v:]
        x = self._arm_state_port.Eval(context)
        mass, bias = self._ModelTerms(context, x[:n_q], x[n_q:])
        applied = self._actuation @ self._applied_torque_port.Eval(context)
        error = x[n_q:] - z
        w = self._bandwidth
        z_rate = np.linalg.solve(mass, applied + estimate - bias) + 2.0 * w * error
        derivatives.get_mutable_vector().SetFromVector(
            np.concatenate([z_rate, w * w * (mass @ error)])
        )

    # -- outputs -----------------------------------------------------------------------------
    def _Estimate(self, context) -> np.ndarray:
        if self._period > 0:
            return self._estimate_cache.Eval(context)
        return context.get_continuous_state_vector().CopyToVector()[self._num_v :]

    def _CalcTorque(self, context, output):
        correction = self._actuation.T @ self._Estimate(context)
        output.SetFromVector(self._commanded_torque_port.Eval(context) - correction)

    def _CalcEstimateOutput(self, context, output):
        # The stored estimate (the last sample's), not the feedthrough one: between samples
        # the arm state moves on, and a log reads this port at any time.
        if self._period > 0:
            state = context.get_discrete_state(self._state_index).get_value()
            output.SetFromVector(state[self._num_q + self._num_v : self._num_q + 2 * self._num_v])
            return
        output.SetFromVector(self._Estimate(context))

    # -- port handles ------------------------------------------------------------------------
    def get_arm_state_input_port(self):
        return self._arm_state_port

    def get_commanded_torque_input_port(self):
        return self._commanded_torque_port

    def get_applied_torque_input_port(self):
        return self._applied_torque_port

    def get_torque_output_port(self):
        return self._torque_port

    def get_disturbance_estimate_output_port(self):
        return self._estimate_port

    def get_sample_estimate_output_port(self):
        return self._sample_estimate_port

    @property
    def bandwidth(self) -> float:
        return self._bandwidth

    @property
    def period(self) -> float:
        return self._period


def SampledChannelLoop(
    bandwidth: float,
    period: float,
    kp: float,
    kd: float,
    plant_gain: float = 1.0,
    delay: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """(A, B) of one linearized channel's discrete closed loop with the observer
    (docs/observer.md, eq. (O4)): y'' = plant_gain u + d behind the hold of `period`, the PD
    u = -kp y - kd ydot - d_hat, the estimate of eqs. (O1)-(O2) (bandwidth 0: none), the torque
    applied `delay` (0 or 1) periods late; plant_gain 1 / (1 + mass error) is the model's
    error along the channel. The state is (y, ydot, d_hat, ydot_(k-1), u applied over the
    last period, u computed and not yet applied); B maps the measurement noise
    (position, velocity) at the sample into it."""
    a = 1.0 - np.exp(-bandwidth * period) if bandwidth > 0 else 0.0
    T, g = period, plant_gain

    def Step(state, noise):
        y, ydot, estimate, ydot_previous, applied, pending = state
        measured_y, measured_ydot = y + noise[0], ydot + noise[1]
        residual = (measured_ydot - ydot_previous) / T - applied  # (O1) on one channel
        estimate = estimate + a * (residual - estimate)  # (O2)
        u = -kp * measured_y - kd * measured_ydot - estimate
        acting = pending if delay else u
        return np.array(
            [
                y + T * ydot + g * T * T / 2 * acting,
                ydot + g * T * acting,
                estimate,
                measured_ydot,
                acting,
                u,
            ]
        )

    zero = np.zeros(2)
    A = np.column_stack([Step(column, zero) for column in np.eye(6)])
    B = np.column_stack([Step(np.zeros(6), column) for column in np.eye(2)])
    return A, B
