"""`MeasuredState`: what the controller sees of the arm's state, with noise and a delay.

    arm_state (true q, v) --> [sample every period, keep `delay_steps` samples]
                          --> oldest sample + Gaussian noise --> measured_state

The noise is seeded and a pure function of (seed, sample index): the same seed gives the
same noise whatever else runs in the process, so a sweep's table does not depend on which
worker ran a row.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, EventStatus, LeafSystem


class MeasuredState(LeafSystem):
    """The arm state as the controller measures it: sampled, delayed, noisy.

    .. pydrake_system::

        name: MeasuredState
        input_ports:
        - arm_state
        output_ports:
        - measured_state

    Discrete state: ``[sample index k, noise (2N), delayed samples (delay_steps x 2N)]``,
    updated every `period`. With ``delay_steps = m > 0`` the output at the update times
    ``t_k`` is the state sampled at ``t_(k-m)``: a zero-order hold sampling ``measured_state``
    at ``t_k`` sees it ``m`` periods late. With ``m = 0`` the state passes through and only
    the noise (held for a period) is added.

    Args:
        initial_state: (q, v) at t = 0; the delay line starts full of it, so the controller
            sees the start, not zeros, during the first `delay_steps` periods.
        period: sampling period (s), the control period.
        delay_steps: whole periods of delay (>= 0).
        position_noise: standard deviation of the noise on q (rad).
        velocity_noise: standard deviation of the noise on v (rad/s).
        seed: the noise's seed.
    """

    def __init__(
        self,
        initial_state,
        period: float,
        delay_steps: int = 0,
        position_noise: float = 0.0,
        velocity_noise: float = 0.0,
        seed: int = 0,
    ):
        super().__init__()
        initial_state = np.asarray(initial_state, dtype=float)
        size = initial_state.size
        if size % 2:
            raise ValueError(f"initial_state must be (q, v), got {size} numbers")
        if not period > 0:
            raise ValueError(f"period must be > 0, got {period}")
        if delay_steps < 0:
            raise ValueError(f"delay_steps must be >= 0, got {delay_steps}")
        self._size = size
        self._delay_steps = int(delay_steps)
        num_q = size // 2
        self._deviation = np.concatenate(
            [np.full(num_q, float(position_noise)), np.full(num_q, float(velocity_noise))]
        )
        self._seed = int(seed)
        self._arm_state_port = self.DeclareVectorInputPort("arm_state", size)
        initial = np.concatenate(
            [[0.0], self._Noise(0), np.tile(initial_state, self._delay_steps)]
        )
        self._state_index = self.DeclareDiscreteState(BasicVector(initial))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._Update)
        prerequisites = {self.xd_ticket()}
        if self._delay_steps == 0:
            prerequisites.add(self._arm_state_port.ticket())
        self._measured_state_port = self.DeclareVectorOutputPort(
            "measured_state", size, self._CalcMeasuredState, prerequisites
        )

    def get_arm_state_input_port(self):
        return self._arm_state_port

    def get_measured_state_output_port(self):
        return self._measured_state_port

    def _Noise(self, k: int) -> np.ndarray:
        if not np.any(self._deviation > 0):
            return np.zeros(self._size)
        return self._deviation * np.random.default_rng([self._seed, k]).standard_normal(self._size)

    def _Update(self, context, discrete_state):
        state = context.get_discrete_state(self._state_index).get_value()
        k = int(round(state[0])) + 1
        updated = np.empty_like(state)
        updated[0] = k
        updated[1 : 1 + self._size] = self._Noise(k)
        if self._delay_steps:
            samples = state[1 + self._size :]
            x = self._arm_state_port.Eval(context)
            # Newest first: shift the line by one sample, drop the oldest.
            updated[1 + self._size :] = np.concatenate([x, samples[: -self._size]])
        discrete_state.get_mutable_vector(self._state_index).SetFromVector(updated)
        return EventStatus.Succeeded()

    def _CalcMeasuredState(self, context, output):
        state = context.get_discrete_state(self._state_index).get_value()
        noise = state[1 : 1 + self._size]
        if self._delay_steps:
            measured = state[-self._size :]
        else:
            measured = self._arm_state_port.Eval(context)
        output.SetFromVector(measured + noise)
