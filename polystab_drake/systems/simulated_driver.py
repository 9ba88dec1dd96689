"""`SimulatedDriver`: what an arm's LCM driver does, for a simulated arm: it applies the
commanded torque (plus gravity, which both drivers compensate themselves in torque mode),
holds the arm when commands stop, and reports the arm's state as status messages.

    command (LCM message) --> SimulatedDriver --> actuation --> plant
    plant state ------------^          |
                                       +--> status (LCM message), holding

The driver's loop runs once per status period, as a driver's 1 kHz loop does: it latches
the newest command and computes the actuation (command plus gravity, or the hold), held
until its next tick. Before the
first command, and from `command_timeout` after the last one, the arm is held where it was:
gravity compensation plus a computed-torque joint PD to the latched position,
M(q) (hold_kp (q_hold - q) - hold_kd v): the same poles on every joint whatever its inertia
(a plain joint PD sampled at 1 kHz would shake the light wrist joints).
"""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import BasicVector, LeafSystem

from polystab_drake.systems.plant_context import DeclarePlantContextCache

# Discrete state layout: [last command utime, when it changed (s), holding (0/1),
# held positions (N), latched command torque (N), actuation (N)].
_UTIME, _CHANGED, _HOLDING, _FIXED = 0, 1, 2, 3


class SimulatedDriver(LeafSystem):
    """The driver side of an LCM arm, for a simulated `plant`.

    .. pydrake_system::

        name: SimulatedDriver
        input_ports:
        - command
        - arm_state
        output_ports:
        - actuation
        - status
        - holding

    Args:
        plant: the simulated arm, finalized (its gravity torque is what the driver adds).
        messages: a message codec (`polystab_drake.hardware.messages`): ``command_type``,
            ``ReadCommandTorque``, ``MakeStatus``.
        status_period: the driver's loop period (s): when commands are latched.
        command_timeout: how long after the last new command the driver holds (s).
        hold_kp: the hold's stiffness (1/s^2).
        hold_kd: the hold's damping (1/s).
        gravity_compensation: add the arm's gravity torque to the command.
    """

    def __init__(
        self,
        plant: MultibodyPlant,
        messages,
        status_period: float,
        command_timeout: float,
        hold_kp: float,
        hold_kd: float,
        gravity_compensation: bool = True,
    ):
        super().__init__()
        self._plant = plant
        self._messages = messages
        self._n = n = plant.num_velocities()
        self._timeout = float(command_timeout)
        self._kp, self._kd = float(hold_kp), float(hold_kd)
        self._gravity = bool(gravity_compensation)
        self._limits = np.full(n, np.inf)
        for index in plant.GetJointActuatorIndices():
            actuator = plant.get_joint_actuator(index)
            self._limits[actuator.input_start()] = actuator.effort_limit()
        self._command_port = self.DeclareAbstractInputPort(
            "command", AbstractValue.Make(messages.command_type())
        )
        self._arm_state_port = self.DeclareVectorInputPort("arm_state", 2 * n)
        initial = np.concatenate(
            [[-1.0, -np.inf, 1.0], plant.GetDefaultPositions(), np.zeros(n), np.zeros(n)]
        )
        self._state = self.DeclareDiscreteState(initial)
        self.DeclarePeriodicDiscreteUpdateEvent(status_period, 0.0, self._Latch)
        self._plant_context_cache = DeclarePlantContextCache(self, plant, self._arm_state_port)
        self.DeclareVectorOutputPort("actuation", n, self._CalcActuation, {self.xd_ticket()})
        self.DeclareAbstractOutputPort(
            "status",
            lambda: AbstractValue.Make(messages.status_type()),
            self._CalcStatus,
            {self.all_sources_ticket()},
        )
        self.DeclareVectorOutputPort("holding", 1, self._CalcHolding, {self.xd_ticket()})

    def get_command_input_port(self):
        return self._command_port

    def get_arm_state_input_port(self):
        return self._arm_state_port

    def _Latch(self, context, discrete_state):
        x = context.get_discrete_state(self._state).get_value().copy()
        n, t = self._n, context.get_time()
        message = self._command_port.Eval(context)
        torque = self._messages.ReadCommandTorque(message)
        fresh = len(torque) == n and float(message.utime) != x[_UTIME]
        if fresh and np.all(np.isfinite(torque)):
            x[_UTIME], x[_CHANGED], x[_HOLDING] = float(message.utime), t, 0.0
            x[_FIXED + n : _FIXED + 2 * n] = torque
        elif x[_HOLDING] == 0.0 and t - x[_CHANGED] > self._timeout:
            x[_HOLDING] = 1.0
            x[_FIXED : _FIXED + n] = self._arm_state_port.Eval(context)[:n]
        x[_FIXED + 2 * n :] = self._Actuation(context, x)
        discrete_state.get_mutable_vector(self._state).SetFromVector(x)

    def _Actuation(self, context, x) -> np.ndarray:
        """The driver loop's torque: the command plus gravity, or the hold."""
        n = self._n
        state = self._arm_state_port.Eval(context)
        torque = np.zeros(n)
        if self._gravity:
            plant_context = self._plant_context_cache.Eval(context)
            torque -= self._plant.CalcGravityGeneralizedForces(plant_context)
        if x[_HOLDING]:
            plant_context = self._plant_context_cache.Eval(context)
            mass = self._plant.CalcMassMatrix(plant_context)
            acceleration = self._kp * (x[_FIXED : _FIXED + n] - state[:n]) - self._kd * state[n:]
            torque += mass @ acceleration
        else:
            torque += x[_FIXED + n : _FIXED + 2 * n]
        return np.clip(torque, -self._limits, self._limits)

    def _CalcActuation(self, context, output: BasicVector):
        x = context.get_discrete_state(self._state).get_value()
        output.SetFromVector(x[_FIXED + 2 * self._n :])

    def _CalcStatus(self, context, abstract_value):
        state = self._arm_state_port.Eval(context)
        n = self._n
        torque = self.get_output_port(0).Eval(context)
        abstract_value.set_value(
            self._messages.MakeStatus(
                round(context.get_time() * 1e6), state[:n], state[n:], torque
            )
        )

    def _CalcHolding(self, context, output: BasicVector):
        output.SetAtIndex(0, context.get_discrete_state(self._state).get_value()[_HOLDING])
