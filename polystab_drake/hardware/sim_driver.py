"""``polystab sim-driver``: the simulated arm of a scenario behind its LCM driver, in a process
of its own, paced at real time (`BuildSimulatedDriver`): it publishes the status at the
driver's rate (1 kHz), applies the commands it receives and holds the arm when they stop."""

from __future__ import annotations

import dataclasses as dc
import signal
import time as wall_clock

import numpy as np
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from polystab_drake.factory import SetInitialState
from polystab_drake.factory.drivers import BuildSimulatedDriver
from polystab_drake.scenarios import Scenario
from polystab_drake.simulation import CheckDuration

HOLD_WINDOW = 1.0
"""How long after a hold starts its motion is measured (s)."""


@dc.dataclass
class SimulatedDriverRun:
    """What the simulated driver saw.

    Attributes:
        time: (K,) sample times (s, every control period).
        end_effector: (K, 3) the end-effector (task frame, m).
        holding: (K,) whether the driver held the arm (no fresh commands).
        wall_time: wall seconds the run took.
        interrupted: stopped by Ctrl-C or SIGTERM.
    """

    time: np.ndarray
    end_effector: np.ndarray
    holding: np.ndarray
    wall_time: float
    interrupted: bool = False

    def Holds(self) -> list[tuple[float, float, float]]:
        """(start time, how long it held (s), the end-effector's largest motion (m) while
        it held, within `HOLD_WINDOW` of the start) of every hold that started after
        commands had come (commands stopped)."""
        holds = []
        starts = np.flatnonzero((self.holding[1:] == 1) & (self.holding[:-1] == 0)) + 1
        for k in starts:
            ends = np.flatnonzero(self.holding[k:] == 0)
            end = self.time[k + ends[0]] if len(ends) else self.time[-1]
            window = (self.time >= self.time[k]) & (
                self.time <= min(end, self.time[k] + HOLD_WINDOW)
            )
            motion = np.linalg.norm(self.end_effector[window] - self.end_effector[k], axis=1)
            holds.append((float(self.time[k]), float(end - self.time[k]), float(np.max(motion))))
        return holds


def RunSimulatedDriver(
    scenario: Scenario,
    *,
    lcm_url: str | None = None,
    duration: float | None = None,
    realtime_rate: float = 1.0,
    lcm: DrakeLcm | None = None,
) -> SimulatedDriverRun:
    """Simulates the arm of `scenario` behind its driver for `duration` seconds (default:
    the scenario's plus 2 s, so a hold after the controller's end is seen), paced at
    `realtime_rate`. Ctrl-C or SIGTERM ends it early (``interrupted``)."""
    duration = CheckDuration(scenario.duration + 2.0 if duration is None else duration)
    lcm = lcm or DrakeLcm(lcm_url or scenario.driver.lcm_url)
    built = BuildSimulatedDriver(scenario, lcm)
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(built.simulator_config, simulator)
    simulator.set_target_realtime_rate(realtime_rate)
    context = simulator.get_mutable_context()
    SetInitialState(built, context)
    interrupted = False
    previous = signal.signal(signal.SIGTERM, _RaiseInterrupt)
    start = wall_clock.perf_counter()
    try:
        simulator.Initialize()
        while context.get_time() < duration:  # in pieces: Ctrl-C and SIGTERM stop it
            simulator.AdvanceTo(min(duration, context.get_time() + 0.1))
    except KeyboardInterrupt:
        interrupted = True
    finally:
        signal.signal(signal.SIGTERM, previous)
    wall_time = wall_clock.perf_counter() - start
    ee = built.subsystem("true_end_effector_position_log").FindLog(context)
    holding = built.subsystem("holding_log").FindLog(context)
    k = min(ee.num_samples(), holding.num_samples())
    return SimulatedDriverRun(
        time=ee.sample_times()[:k],
        end_effector=ee.data().T[:k],
        holding=holding.data()[0, :k],
        wall_time=wall_time,
        interrupted=interrupted,
    )


def _RaiseInterrupt(signum, frame):
    raise KeyboardInterrupt
