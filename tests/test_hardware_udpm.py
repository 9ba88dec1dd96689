"""The pair as it runs on a real setup: `polystab sim-driver` and `polystab hardware` as two
processes over udpm on this host (ttl=0: no packet leaves it), on a port of their own. Each
test is bounded in time; the machine may be loaded, so the assertions are on facets, exit
codes and bounds, not on latencies."""

import dataclasses as dc
import os
import random
import signal
import subprocess
import sys
import time

import pytest
from conftest import DIAGRAMS
from pydrake.common.yaml import yaml_dump_typed

from polystab_drake import scenarios as schema
from polystab_drake.hardware import lcm_log

TIMEOUT = 120  # s: any process still running then is killed and the test fails


def _Url() -> str:
    return f"udpm://239.255.76.68:{random.randint(20000, 40000)}?ttl=0"


@pytest.fixture(autouse=True, scope="module")
def _udpm_works():
    """Skips the module where this host cannot loop udpm back to itself (no multicast
    route): one message sent and received within 2 s."""
    from pydrake.lcm import DrakeLcm

    try:
        lcm = DrakeLcm(_Url())
    except RuntimeError as error:
        pytest.skip(f"udpm unavailable: {error}")
    received = []
    lcm.Subscribe("PROBE", received.append)
    lcm.Publish("PROBE", b"x")
    deadline = time.monotonic() + 2.0
    while not received and time.monotonic() < deadline:
        lcm.HandleSubscriptions(100)
    if not received:
        pytest.skip("udpm on this host does not loop back (no multicast route)")


def _ScenarioFile(tmp_path, url, duration, **driver):
    scenario = schema.LoadScenario(filename=DIAGRAMS / "cube_path.yaml")
    driver = schema.PandaLcm(lcm_url=url, startup_timeout=60.0, **driver)
    scenario = dc.replace(scenario, duration=duration, driver=driver)
    path = tmp_path / "pair.yaml"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml_dump_typed(scenario))
    assert "ttl=0" in path.read_text()
    return path


def _Start(*arguments) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-u", "-m", "polystab_drake.cli", *map(str, arguments)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONUNBUFFERED": "1"},
    )


def _WaitForCommands(log_path, count: int, process) -> None:
    """Until the controller's LCM log holds `count` commands (or the time is up)."""
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline and process.poll() is None:
        if log_path.exists():
            events = lcm_log.ReadLcmLog(log_path)
            if sum(e.channel == "PANDA_COMMAND" for e in events) >= count:
                return
        time.sleep(0.2)
    pytest.fail(f"the controller sent fewer than {count} commands")


def _Finish(process, signal_number=None) -> tuple[int, str, str]:
    if signal_number is not None and process.poll() is None:
        process.send_signal(signal_number)
    try:
        out, err = process.communicate(timeout=TIMEOUT)
    except subprocess.TimeoutExpired:
        process.kill()
        out, err = process.communicate()
        pytest.fail(f"still running after {TIMEOUT} s: {err[-500:]}")
    return process.returncode, out, err


def test_two_processes_run_the_facets_of_the_simulated_run(tmp_path):
    # A loaded machine may starve either process for a while: a lenient watchdog here
    # (the watchdog's own paths are the kill tests below and test_hardware.py).
    scenario = _ScenarioFile(tmp_path, _Url(), 1.2, watchdog_periods=100.0)
    driver = _Start("sim-driver", scenario, "--duration", 30)
    log = tmp_path / "run.lcmlog"
    try:
        status, out, err = _Finish(_Start("hardware", scenario, "--log", log, "--no-progress"))
    finally:
        _Finish(driver, signal.SIGTERM)
    assert status == 0, err
    assert "facet switches  1; final facet 2" in out
    assert "latency         status to command: median" in out
    events = lcm_log.ReadLcmLog(log)
    # One command per control tick, but for the ticks a starved controller skipped.
    missed = int(out.split(" control ticks missed")[0].rsplit(" ", 1)[1])
    assert sum(e.channel == "PANDA_COMMAND" for e in events) + missed == 121


def _KillOneSideAfter(tmp_path, driver_scenario, controller_scenario, commands: int, kill: str):
    """Starts `polystab sim-driver` and `polystab hardware` (its LCM log in tmp_path), waits
    for `commands` commands in the log and kills the `kill` side ("driver" or "controller");
    returns (the other side's process, the log's path)."""
    driver = _Start("sim-driver", driver_scenario, "--duration", 60)
    log = tmp_path / "run.lcmlog"
    controller = _Start("hardware", controller_scenario, "--log", log, "--no-progress")
    killed, other = (driver, controller) if kill == "driver" else (controller, driver)
    try:
        _WaitForCommands(log, commands, controller)
    finally:
        killed.kill()
        killed.communicate()
    return other, log


def test_killing_the_sim_driver_stops_the_controller_with_one_line(tmp_path):
    # 20 periods, not the default 3: on a loaded machine a starved pair trips 3 before the
    # kill (the 3-period bound itself: test_hardware.py, on the driver's clock).
    scenario = _ScenarioFile(tmp_path, _Url(), 30.0, watchdog_periods=20.0)
    controller, log = _KillOneSideAfter(tmp_path, scenario, scenario, 20, kill="driver")
    status, out, err = _Finish(controller)
    assert status == 3
    assert len(err.strip().splitlines()) == 1
    assert err.startswith("polystab: stopped: status on PANDA_STATUS late: ")
    assert "bound 200.0 ms, 20 control periods" in err
    last = lcm_log.ReadLcmLog(log)[-1]
    assert last.channel == "PANDA_COMMAND"  # the safe command: zero torque
    assert not any(schema_torque for schema_torque in _Torque(last))


def _Torque(event):
    from polystab_drake.hardware.messages import PandaMessages

    return PandaMessages.ReadCommandTorque(PandaMessages.command_type.decode(event.data))


def test_killing_the_controller_leaves_the_arm_held(tmp_path):
    # The controller's watchdog at 100 periods (a loaded machine starves the pair before the
    # kill); the driver's command timeout at its default 3 periods, as a real driver's: with
    # 100 it would apply the dead controller's last torque for 1 s before holding, and the
    # arm would enter the hold at whatever speed that torque gave it (1.07 mm in a loaded CI
    # run). Killed after 150 commands, on the path, not in the approach's transient.
    url = _Url()
    scenario = _ScenarioFile(tmp_path, url, 30.0, watchdog_periods=100.0)
    driver_scenario = _ScenarioFile(tmp_path / "driver", url, 30.0)
    driver, _ = _KillOneSideAfter(tmp_path, driver_scenario, scenario, 150, kill="controller")
    # 1.5 s of the driver's time or more (it runs at most at real time; a loaded machine
    # slows it), then SIGTERM: it reports its holds.
    time.sleep(8.0)
    status, out, err = _Finish(driver, signal.SIGTERM)
    holds = [line for line in out.splitlines() if line.startswith("hold ")]
    assert holds, out + err
    held = float(holds[-1].split(" for ")[1].split(" s")[0])
    moved = float(holds[-1].split("moved ")[1].split(" mm")[0])
    # < 1 mm in the second after the hold engaged (measured 0.32-0.36 mm, loaded or not)
    assert held >= 1.0 and moved < 1.0, holds[-1]
