"""``polystab hardware``: the controller part of a scenario in real time against an arm's
LCM driver (a real one, or ``polystab sim-driver`` in another process).

The loop is clocked by the driver, as drake-iiwa-driver expects an answer to each status:
it waits for the first status at or after each control tick (the driver's ``utime``), puts
its (q, v) on the controller's ``arm_state`` input, advances the controller's diagram to the
tick (its zero-order hold samples there, as in a simulated run), and sends the torque at
once through the `CommandGuard`. The status-to-command latency is the time from handling the
status to sending the command.

Safety: no status within ``driver.startup_timeout``, the first status too far from the
scenario's start, a status older than ``driver.watchdog_periods`` control periods, or a
non-finite torque stops the loop: one zero-torque command (the driver's gravity-compensated
rest; the driver holds when commands stop) and `SafeStopError` naming what was late.
"""

from __future__ import annotations

import dataclasses as dc
import math
import time as wall_clock
from collections.abc import Callable
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

from polystab_drake.factory.drivers import BuildController, DriverMessages
from polystab_drake.hardware.lcm_log import LcmLogWriter
from polystab_drake.hardware.safety import CommandGuard, SafeStopError
from polystab_drake.scenarios import Scenario, ScenarioError
from polystab_drake.simulation import CheckDuration, SimulationLog, _ReadLogs

SCENARIO_CHANNEL = "POLYSTAB_SCENARIO"
"""The LCM log's first event: the resolved scenario that ran, as YAML."""


@dc.dataclass
class HardwareRun:
    """What a run against a driver produced.

    Attributes:
        log: the controller's logs (the measured state, facets, torques), as a simulated
            run's.
        latency: (K,) status-to-command latency of each command sent (s).
        command_times: (K,) wall time of each command sent (s, from the first).
        statuses: status messages received.
        missed_ticks: control ticks skipped because the loop was late.
        clipped: commands clipped at the effort limits.
        rate_limited: commands the torque-rate limit changed.
        stopped: the watchdog's one line, or None when the run ended normally.
        interrupted: stopped by Ctrl-C.
    """

    log: SimulationLog
    latency: np.ndarray
    command_times: np.ndarray
    statuses: int
    missed_ticks: int = 0
    clipped: int = 0
    rate_limited: int = 0
    stopped: str | None = None
    interrupted: bool = False

    def LatencySummary(self) -> str:
        """Median, 99th percentile and largest latency, and the command period's jitter."""
        if len(self.latency) == 0:
            return "no command sent"
        ms = self.latency * 1e3
        period = np.diff(self.command_times) * 1e3
        jitter = f"; command period {np.std(period):.3f} ms std" if len(period) > 1 else ""
        return (
            f"median {np.median(ms):.3f} ms, p99 {np.percentile(ms, 99):.3f} ms, "
            f"max {np.max(ms):.3f} ms{jitter}"
        )


class _Inbox:
    """The newest status and when it was handled (the LCM callback's bookkeeping)."""

    def __init__(self):
        self.status = None
        self.wall = -math.inf
        self.count = 0


def RunController(
    scenario: Scenario,
    *,
    lcm_url: str | None = None,
    duration: float | None = None,
    log_path: str | Path | None = None,
    progress: bool = False,
    lcm: DrakeLcm | None = None,
    clock: Callable[[], float] = wall_clock.monotonic,
    poll: Callable[[float], None] | None = None,
) -> HardwareRun:
    """Runs the controller of `scenario` (driver ``!PandaLcm`` or ``!IiwaLcm``) against its
    driver for `duration` seconds of driver time.

    Args:
        scenario: the experiment; its ``driver`` says the channels and the limits.
        lcm_url: overrides ``driver.lcm_url``.
        duration: driver seconds (default: the scenario's).
        log_path: write an LCM log of every status seen and every command sent here.
        progress: a progress line on stderr.
        lcm: an LCM instance to use (``memq://`` tests); default: one on the URL.
        clock: the watchdog's and the latency's clock (s).
        poll: handles LCM messages for up to the given seconds (default:
            ``lcm.HandleSubscriptions``); a one-process test steps its driver here.

    Raises:
        ScenarioError: the scenario is not an LCM driver's, or malformed.
        SafeStopError: the watchdog stopped the loop (the safe command was sent).
    """
    built = BuildController(scenario)
    resolved = built.resolved_scenario
    driver = resolved.driver
    messages = DriverMessages(driver)
    duration = CheckDuration(resolved.duration if duration is None else duration)
    if lcm is None:
        lcm = DrakeLcm(lcm_url or driver.lcm_url)
    if poll is None:

        def poll(seconds: float) -> None:
            lcm.HandleSubscriptions(max(0, int(math.ceil(seconds * 1e3))))

    writer = LcmLogWriter(log_path) if log_path is not None else None
    if writer is not None:  # the log says what ran (`polystab replay` reads it)
        writer.Write(SCENARIO_CHANNEL, yaml_dump_typed(resolved).encode())
    inbox = _Inbox()

    def on_status(data: bytes) -> None:
        inbox.wall = clock()
        inbox.status = messages.ReadStatus(messages.status_type.decode(data))
        inbox.count += 1
        if writer is not None:
            writer.Write(driver.status_channel, data)

    lcm.Subscribe(driver.status_channel, on_status)
    period = resolved.control_period
    guard = CommandGuard(
        built.plant, driver.torque_rate_limit, period, driver.gravity_compensation
    )
    bound = driver.watchdog_periods * period
    n = built.plant.num_positions()

    def send(status, torque) -> None:
        message = messages.MakeCommand(status.utime, status.positions, torque)
        data = message.encode()
        lcm.Publish(driver.command_channel, data)
        if writer is not None:
            writer.Write(driver.command_channel, data)

    def stop(status, reason: str):
        if status is not None:
            send(status, np.zeros(n))
        raise SafeStopError(reason)

    diagram = built.diagram
    simulator = Simulator(diagram)
    context = simulator.get_mutable_context()
    state_input = diagram.GetInputPort("arm_state")
    torque_output = diagram.GetOutputPort("torque")
    latency, command_times = [], []
    missed = 0
    result = dict(stopped=None, interrupted=False)
    bar = None
    try:
        # Initialized and evaluated once before the first status: the first command's
        # latency is then a command's, not the first evaluation's.
        state_input.FixValue(
            context, np.concatenate([built.plant.GetDefaultPositions(), built.initial_velocities])
        )
        simulator.Initialize()
        torque_output.Eval(context)
        first = _WaitForFirstStatus(inbox, poll, clock, driver, lcm_url or driver.lcm_url)
        _CheckStart(first, resolved, built.plant, driver.start_tolerance)
        t0 = first.utime
        if progress:
            from tqdm import tqdm

            bar = tqdm(total=duration, desc=f"{resolved.name} (hardware)", unit=" s", leave=False)
        tick_count = 0
        while tick_count * period <= duration + 1e-9:
            tick = tick_count * period
            # The first status at or after the tick (the driver's clock), or the watchdog.
            while (inbox.status.utime - t0) * 1e-6 < tick - 1e-7:
                age = clock() - inbox.wall
                if age > bound:  # what waits in the socket first: the newest status's age
                    poll(0.0)
                    age = clock() - inbox.wall
                if age > bound and (inbox.status.utime - t0) * 1e-6 < tick - 1e-7:
                    stop(
                        inbox.status,
                        f"status on {driver.status_channel} late: {age * 1e3:.1f} ms since the "
                        f"last, of t = {(inbox.status.utime - t0) * 1e-6:.3f} s (bound "
                        f"{bound * 1e3:.1f} ms, {driver.watchdog_periods:g} control periods)",
                    )
                poll(bound - age)
            status = inbox.status
            if len(status.positions) != n or len(status.velocities) != n:
                stop(
                    None,
                    f"status on {driver.status_channel} has {len(status.positions)} joints; "
                    f"the arm has {n}",
                )
            status_time = (status.utime - t0) * 1e-6
            if status_time >= tick + period:  # late by a period or more: skip to the newest
                skipped = int(math.floor(status_time / period + 1e-9)) - tick_count
                missed += skipped
                tick_count += skipped
                tick = tick_count * period
            state_input.FixValue(context, status.state)
            simulator.AdvanceTo(tick)
            simulator.AdvancePendingEvents()
            command = guard(torque_output.Eval(context), status.positions, tick, status.velocities)
            send(status, command)
            now = clock()
            latency.append(now - inbox.wall)
            command_times.append(now)
            if bar is not None and tick_count % 10 == 0:
                bar.update(tick - bar.n)
            tick_count += 1
    except SafeStopError as error:
        result["stopped"] = str(error)
    except KeyboardInterrupt:
        result["interrupted"] = True
        if inbox.status is not None:
            send(inbox.status, np.zeros(n))
    finally:
        if bar is not None:
            bar.close()
        if writer is not None:
            writer.Close()
    if inbox.status is None or len(command_times) == 0:
        raise SafeStopError(result["stopped"] or "no command was sent")
    command_times = np.asarray(command_times)
    log = SimulationLog(
        **_ReadLogs(built, context),
        polytope=built.polytope,
        scenario=built.scenario,
        wall_time=float(command_times[-1] - command_times[0]),
        path=built.path,
        reference=built.reference,
        interrupted=result["interrupted"],
        resolved_scenario=resolved,
        placement_margin=built.placement_margin,
    )
    return HardwareRun(
        log=log,
        latency=np.asarray(latency),
        command_times=command_times - command_times[0],
        statuses=inbox.count,
        missed_ticks=missed,
        clipped=guard.clipped,
        rate_limited=guard.rate_limited,
        **result,
    )


def _WaitForFirstStatus(inbox: _Inbox, poll, clock, driver, url: str):
    deadline = clock() + driver.startup_timeout
    while inbox.status is None:
        remaining = deadline - clock()
        if remaining <= 0:
            raise SafeStopError(
                f"no status on {driver.status_channel} within {driver.startup_timeout:g} s "
                f"({url}): is the driver running?"
            )
        poll(min(remaining, 0.1))
    return inbox.status


def _CheckStart(status, scenario: Scenario, model, tolerance: float) -> None:
    """Refuses to start unless the arm is at the scenario's start (within `tolerance`)."""
    n = model.num_positions()
    if len(status.positions) != n:
        raise SafeStopError(f"the driver reports {len(status.positions)} joints; the arm has {n}")
    error = np.abs(status.positions - np.asarray(scenario.initial_positions, float))
    joint = int(np.argmax(error))
    if not error[joint] <= tolerance:
        raise SafeStopError(
            f"the arm is {error[joint]:.3f} rad from the scenario's start at joint {joint + 1} "
            f"(driver.start_tolerance {tolerance:g} rad): move it to the start first "
            "(polystab resolve SCENARIO prints initial_positions)"
        )


__all__ = ["SafeStopError", "HardwareRun", "RunController", "ScenarioError"]
