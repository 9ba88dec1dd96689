"""The hardware targets of docs/hardware.md, measured: a scenario (default
``panda_cube_path``) simulated in process with ``computation_delay`` 0 and 1, then run as a
pair over udpm on this host (the simulated driver, `polystab sim-driver`, in a process of its
own at real time; the controller, what `polystab hardware` runs, in this one). Prints, per
run, the facet sequence, the distance from the path (the mean after the first switch, the
largest away from switches after the second) and, for the pair, the status-to-command
latency and the missed ticks.

    python benchmarks/bench_hardware_pair.py [SCENARIO] [--duration T] [--realtime-priority]
        [--pin] [--kill]

``--realtime-priority`` runs both processes under SCHED_FIFO (the commands'
``--realtime-priority``, as a real arm's control process is run; needs root or
CAP_SYS_NICE): on a shared machine it keeps the pair ahead of everything else, which is what
a cell's controller PC gives its control process. ``--pin`` puts the driver on the first core
and the controller on the last (``--cpu``). ``--kill`` then runs both as `polystab sim-driver`
and `polystab hardware` processes and kills the driver after 3 s: prints the controller's exit
status, its one line, and how long after the kill (and after the last status) it sent its
safe command; then kills the controller and prints how far the held arm moved.
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed

from polystab_drake.factory import ResolveScenario
from polystab_drake.hardware.controller import RunController
from polystab_drake.hardware.realtime import SetRealtime
from polystab_drake.metrics import AwayFromSwitches, PathDistances
from polystab_drake.scenarios import LoadScenario, PandaLcm
from polystab_drake.simulation import simulate

PRIORITY = 50  # SCHED_FIFO priority of both processes with --realtime-priority


def FacetSequence(log) -> list[int]:
    """The facets in the order the selector held them."""
    facets = np.asarray(log.facet, dtype=int)
    return [int(facets[0])] + [int(f) for f in facets[1:][np.diff(facets) != 0]]


def PathErrors(log) -> tuple[float, float]:
    """(mean after the first switch, largest away from switches after the second) of the
    end-effector's distance from the path (m): the first side of the path is where the
    arm comes onto it from its start, so its largest is the approach's, not the loop's."""
    switches = log.switch_times
    distance = PathDistances(log.path, log.end_effector)
    after = log.time >= (switches[0] if len(switches) else 0.0)
    away = AwayFromSwitches(log, 0.5, switches[1] if len(switches) > 1 else 0.0)
    return float(np.mean(distance[after])), float(np.max(distance[away]))


def _Row(name: str, log, extra: str = "") -> str:
    mean, largest = PathErrors(log)
    facets = FacetSequence(log)
    return (
        f"{name:<34} {len(facets) - 1:>3} switches  mean {mean * 1e3:6.3f} mm  "
        f"largest away {largest * 1e3:6.3f} mm{extra}"
    )


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("scenario", nargs="?", default="panda_cube_path")
    parser.add_argument("--duration", type=float, default=None)
    parser.add_argument("--realtime-priority", action="store_true")
    parser.add_argument("--pin", action="store_true")
    parser.add_argument("--kill", action="store_true")
    arguments = parser.parse_args(argv)
    scenario = LoadScenario(filename=arguments.scenario)
    if arguments.duration is not None:
        scenario = dc.replace(scenario, duration=arguments.duration)
    print(f"{scenario.name}, {scenario.duration:g} s, control period {scenario.control_period} s")
    reference = {}
    for delay in (0, 1):
        log = simulate(dc.replace(scenario, computation_delay=delay), progress=False)
        reference[delay] = log
        print(_Row(f"in process, computation_delay {delay}", log))

    url = f"udpm://239.255.76.68:{random.randint(20000, 40000)}?ttl=0"
    pair = dc.replace(
        ResolveScenario(scenario), driver=PandaLcm(lcm_url=url, startup_timeout=60.0)
    )
    folder = Path(tempfile.mkdtemp())
    scenario_file = folder / "pair.yaml"
    scenario_file.write_text(yaml_dump_typed(pair))
    command = [sys.executable, "-m", "polystab_drake.cli", "sim-driver", str(scenario_file)]
    command += ["--duration", str(pair.duration + 5.0)]
    priority = PRIORITY if arguments.realtime_priority else None
    cores = list(range(os.cpu_count() or 1))
    if priority is not None:
        command += ["--realtime-priority", str(priority)]
    if arguments.pin:
        command += ["--cpu", str(cores[0])]
    driver = subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:  # after the driver starts: it does not inherit the controller's core
        SetRealtime(priority, cores[-1] if arguments.pin else None)
    except ValueError as error:
        driver.kill()
        raise SystemExit(str(error)) from None
    try:
        start = time.perf_counter()
        run = RunController(pair)
        wall = time.perf_counter() - start
    except Exception:
        driver.send_signal(signal.SIGINT)
        print(f"sim-driver: {driver.communicate(timeout=60)[1].strip()[-2000:]}")
        raise
    finally:
        if driver.poll() is None:
            driver.send_signal(signal.SIGINT)
        out, err = driver.communicate(timeout=60)
        shutil.rmtree(folder, ignore_errors=True)
    same = FacetSequence(run.log) == FacetSequence(reference[0])
    print(
        _Row(
            "two processes, udpm",
            run.log,
            f"  (facet sequence {'the same' if same else 'DIFFERENT'})",
        )
    )
    for delay in (0, 1):
        ratio = np.divide(PathErrors(run.log), PathErrors(reference[delay]))
        print(
            f"  ratio to computation_delay {delay}: mean {ratio[0]:.2f}x, "
            f"largest away {ratio[1]:.2f}x"
        )
    print(f"  latency: {run.LatencySummary()}")
    ticks = len(run.latency) + run.missed_ticks
    print(
        f"  {run.missed_ticks} of {ticks} control ticks missed; controller {wall:.1f} s wall "
        f"for {pair.duration:g} s; load average {os.getloadavg()[0]:.1f}"
    )
    if run.stopped:
        print(f"  stopped: {run.stopped}")
    if driver.returncode not in (0, 130, -signal.SIGINT):
        print(f"  sim-driver exit {driver.returncode}: {err.strip()[-300:]}")
    if arguments.kill:
        flags = ["--realtime-priority", str(PRIORITY)] if priority is not None else []
        pins = [["--cpu", str(cores[0])], ["--cpu", str(cores[-1])]] if arguments.pin else [[], []]
        KillRuns(pair, flags + pins[0], flags + pins[1])


def _Cli(*arguments, realtime: list[str]) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "polystab_drake.cli", *map(str, arguments), *realtime],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def _WaitForCommands(log_path: Path, count: int, process, timeout: float = 120.0) -> None:
    from polystab_drake.hardware.lcm_log import ReadLcmLog

    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and process.poll() is None:
        if log_path.exists():
            if sum(e.channel.endswith("COMMAND") for e in ReadLcmLog(log_path)) >= count:
                return
        time.sleep(0.05)
    raise SystemExit(f"the controller sent fewer than {count} commands")


def KillRuns(pair, realtime_driver: list[str], realtime_controller: list[str]) -> None:
    """The two kill targets, as a user's processes meet them."""
    from polystab_drake.hardware.lcm_log import ReadLcmLog

    folder = Path(tempfile.mkdtemp())
    scenario_file = folder / "pair.yaml"
    scenario_file.write_text(yaml_dump_typed(dc.replace(pair, duration=60.0)))
    try:
        log = folder / "kill_driver.lcmlog"
        driver = _Cli("sim-driver", scenario_file, "--duration", 90, realtime=realtime_driver)
        controller = _Cli(
            "hardware", scenario_file, "--log", log, "--no-progress", realtime=realtime_controller
        )
        _WaitForCommands(log, 300, controller)
        killed = time.time()
        driver.kill()
        driver.communicate()
        _, err = controller.communicate(timeout=60)
        events = ReadLcmLog(log)
        last_status = max(e.utime for e in events if e.channel == pair.driver.status_channel)
        safe = events[-1].utime
        lines = [line for line in err.strip().splitlines() if " runs on " not in line]
        print(
            f"kill the driver: controller exit {controller.returncode}, {len(lines)} line: "
            f"{lines[-1] if lines else ''}\n  safe command {safe * 1e-3 - killed * 1e3:.1f} ms "
            f"after the kill, {(safe - last_status) * 1e-3:.1f} ms after the last status "
            f"(bound {pair.driver.watchdog_periods * pair.control_period * 1e3:.0f} ms)"
        )
        log = folder / "kill_controller.lcmlog"
        driver = _Cli("sim-driver", scenario_file, "--duration", 90, realtime=realtime_driver)
        controller = _Cli(
            "hardware", scenario_file, "--log", log, "--no-progress", realtime=realtime_controller
        )
        _WaitForCommands(log, 300, controller)
        controller.kill()
        controller.communicate()
        time.sleep(2.5)
        driver.send_signal(signal.SIGINT)
        out, _ = driver.communicate(timeout=60)
        holds = [line for line in out.splitlines() if line.startswith("hold ")]
        print(f"kill the controller: {holds[-1] if holds else 'NO HOLD: ' + out[-300:]}")
    finally:
        shutil.rmtree(folder, ignore_errors=True)


if __name__ == "__main__":
    main()
