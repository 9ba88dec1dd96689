"""The controller and the simulated driver in one process over ``memq://``, stepped in
turn: the driver one status period at a time, the controller answering each status. The
clock is the driver's simulated time, so the run is deterministic and as fast as the CPU
allows (tests and CI; ``polystab sim-driver`` + ``polystab hardware`` is the two-process,
real-time pair)."""

from __future__ import annotations

import dataclasses as dc
import math

from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from polystab_drake.factory import SetInitialState
from polystab_drake.factory.drivers import BuildSimulatedDriver
from polystab_drake.hardware.controller import HardwareRun, RunController
from polystab_drake.scenarios import Scenario


@dc.dataclass
class Loopback:
    """A loopback run: the controller's `HardwareRun`, the driver's diagram and context."""

    run: HardwareRun
    driver: object
    driver_context: object


def RunLoopback(
    scenario: Scenario,
    *,
    duration: float | None = None,
    driver_stops_at: float = math.inf,
    log_path=None,
    clock=None,
) -> Loopback:
    """Runs the pair in one process; the simulated driver stops (as if killed) at
    `driver_stops_at` (s): from then on the clock runs on without it, so the controller's
    watchdog sees the status age grow. `clock`: the controller's clock (default the
    driver's simulated time; a wall clock measures the controller's own latency,
    benchmarks/bench_hardware_latency.py)."""
    lcm = DrakeLcm("memq://")
    scenario = dc.replace(scenario, driver=dc.replace(scenario.driver, lcm_url="memq://"))
    driver = BuildSimulatedDriver(scenario, lcm)
    simulator = Simulator(driver.diagram)
    ApplySimulatorConfig(driver.simulator_config, simulator)
    context = simulator.get_mutable_context()
    SetInitialState(driver, context)
    simulator.Initialize()
    period = scenario.driver.status_period
    # The clock: the driver's time while it runs (read inside its step too, where its LCM
    # handling delivers the status), then time running on without it.
    stopped_for = [0.0]

    def DriverClock() -> float:
        return context.get_time() + stopped_for[0]

    def poll(seconds: float) -> None:
        if context.get_time() < driver_stops_at - 1e-9:
            simulator.AdvanceTo(context.get_time() + period)
        else:
            stopped_for[0] += max(seconds, period)
        lcm.HandleSubscriptions(0)

    run = RunController(
        scenario,
        lcm=lcm,
        duration=duration,
        log_path=log_path,
        clock=DriverClock if clock is None else clock,
        poll=poll,
    )
    return Loopback(run, driver, context)
