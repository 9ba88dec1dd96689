"""What stands between the controller's torque and the driver: the limits checked before
anything is sent, the driver's gravity convention and a torque-rate limit; and
`SafeStopError`, the watchdog's verdict."""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant


class SafeStopError(RuntimeError):
    """The loop stopped for safety (a late or missing status, a bad torque); the message is
    the one line that says what was late or wrong. The safe command has been sent."""


class CommandGuard:
    """The controller's joint torque -> the command sent to the driver.

    1. a non-finite torque stops the loop (`SafeStopError`);
    2. the torque is clipped at the model's effort limits (whatever ``torque_limits`` says:
       nothing beyond them is ever sent);
    3. with `gravity_compensation` (the driver adds the arm's gravity torque itself, at
       its 1 kHz loop) the model's gravity torque is taken off, at the mid-period positions
       q + v T/2: the driver's gravity then averages over the period what the held torque
       (designed with mid-period terms, docs/sampled_data.md) contains;
    4. each joint's command moves by at most `rate_limit` N m/s times the period from the
       last one sent (starting from zero: the driver's own gravity-compensated rest).

    Args:
        model: the controller's model of the arm (its effort limits and gravity).
        rate_limit: the largest torque rate (N m/s; inf: none).
        period: the command period (s).
        gravity_compensation: take the model's gravity torque off the command.
    """

    def __init__(
        self, model: MultibodyPlant, rate_limit: float, period: float, gravity_compensation: bool
    ):
        self._model = model
        self._context = model.CreateDefaultContext()
        self._gravity = bool(gravity_compensation)
        n = model.num_actuators()
        self.effort_limits = np.full(n, np.inf)
        for index in model.GetJointActuatorIndices():
            actuator = model.get_joint_actuator(index)
            self.effort_limits[actuator.input_start()] = actuator.effort_limit()
        self._period = float(period)
        self._step = float(rate_limit) * float(period)
        self.last_command = np.zeros(n)
        self.clipped = 0
        """Commands clipped at the effort limits."""
        self.rate_limited = 0
        """Commands the rate limit changed."""

    def GravityTorque(self, positions) -> np.ndarray:
        """The torque that holds the arm against gravity at `positions` (N m)."""
        self._model.SetPositions(self._context, positions)
        return -self._model.CalcGravityGeneralizedForces(self._context)

    def __call__(self, torque, positions, time: float, velocities=None) -> np.ndarray:
        torque = np.asarray(torque, dtype=float)
        if not np.all(np.isfinite(torque)):
            raise SafeStopError(f"the controller's torque is not finite at t = {time:.3f} s")
        limited = np.clip(torque, -self.effort_limits, self.effort_limits)
        self.clipped += int(np.any(limited != torque))
        if self._gravity:
            middle = np.asarray(positions, dtype=float)
            if velocities is not None:
                middle = middle + 0.5 * self._period * np.asarray(velocities, dtype=float)
            command = limited - self.GravityTorque(middle)
        else:
            command = limited
        low, high = self.last_command - self._step, self.last_command + self._step
        rated = np.clip(command, low, high)
        self.rate_limited += int(np.any(rated != command))
        self.last_command = rated
        return rated
