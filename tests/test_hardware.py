"""Driving an arm through its LCM driver, in one process over memq (docs/hardware.md): the
schema's `driver:`, the command guard, the LCM log, the controller against the simulated
driver (the same facets as a simulated run), and every watchdog path. The two-process udpm
pair is in test_hardware_udpm.py."""

import dataclasses as dc
import math
import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import DIAGRAMS
from pydrake.lcm import DrakeLcm
from pydrake.systems.analysis import Simulator

import polystab_drake as ps
from polystab_drake import cli
from polystab_drake import scenarios as schema
from polystab_drake.factory import MakeControllerPlant
from polystab_drake.factory.drivers import BuildController
from polystab_drake.hardware import lcm_log
from polystab_drake.hardware.controller import SCENARIO_CHANNEL, RunController
from polystab_drake.hardware.loopback import RunLoopback
from polystab_drake.hardware.messages import IiwaMessages, PandaMessages
from polystab_drake.hardware.safety import CommandGuard, SafeStopError

DURATION = 1.2  # the cube_path's first switch (+x to -y... facet 1 -> 2) is at 0.97 s


def _CubePath(driver="!PandaLcm {}", **changes):
    data = f"duration: {DURATION}\ndriver: {driver}"
    scenario = schema.LoadScenario(filename=DIAGRAMS / "cube_path.yaml", data=data)
    return dc.replace(scenario, **changes) if changes else scenario


@pytest.fixture(scope="module")
def loopback(tmp_path_factory):
    path = tmp_path_factory.mktemp("lcm") / "run.lcmlog"
    return RunLoopback(_CubePath(), log_path=path), path


# --- the schema ---------------------------------------------------------------------------
def test_the_default_driver_is_the_simulated_arm():
    assert isinstance(schema.Scenario().driver, schema.Simulated)
    assert schema.LOCAL_LCM_URL.endswith("?ttl=0")  # never off the host by default


@pytest.mark.parametrize(
    "data, message",
    [
        ('driver: !PandaLcm {lcm_url: "tcp://host"}', "driver.lcm_url: must be a udpm://"),
        ("driver: !PandaLcm {watchdog_periods: 0}", "driver.watchdog_periods: must be > 0"),
        ("driver: !IiwaLcm {status_channel: ''}", "driver.status_channel: must be a non-empty"),
        ("driver: !PandaLcm {}\ncontrol_period: 0", "control_period: driver !PandaLcm needs"),
        (
            "driver: !PandaLcm {}\nexternal_force: {force: [0, 0, 1]}",
            "external_force: describes a simulated arm",
        ),
    ],
)
def test_a_bad_driver_is_named(data, message):
    with pytest.raises(schema.ScenarioError, match=message.replace("(", r"\(")):
        schema.LoadScenario(filename=DIAGRAMS / "cube_path.yaml", data=data)


def test_the_controller_part_has_no_plant_and_reads_the_status():
    built = BuildController(_CubePath())
    names = {system.get_name() for system in built.diagram.GetSystems()}
    assert "plant" not in names and "feedback_linearization" in names
    assert built.diagram.GetInputPort("arm_state").size() == 8
    assert built.diagram.GetOutputPort("torque").size() == 4
    with pytest.raises(schema.ScenarioError, match="is not an LCM driver"):
        BuildController(schema.LoadScenario(filename=DIAGRAMS / "cube_path.yaml"))


# --- messages, the guard, the log ---------------------------------------------------------
@pytest.mark.parametrize("messages", [PandaMessages, IiwaMessages])
def test_messages_carry_the_numbers(messages):
    status = messages.status_type.decode(
        messages.MakeStatus(7, [1.0, 2.0], [3.0, 4.0], [5.0, 6.0]).encode()
    )
    read = messages.ReadStatus(status)
    assert read.utime == 7 and list(read.state) == [1.0, 2.0, 3.0, 4.0]
    command = messages.command_type.decode(messages.MakeCommand(7, [1, 2], [-1.5, 2.5]).encode())
    assert list(messages.ReadCommandTorque(command)) == [-1.5, 2.5]


def test_the_guard_clips_removes_gravity_and_limits_the_rate():
    model = MakeControllerPlant(_CubePath())
    q = model.GetDefaultPositions()
    guard = CommandGuard(model, rate_limit=100.0, period=0.01, gravity_compensation=True)
    gravity = guard.GravityTorque(q)
    assert np.max(np.abs(gravity)) > 0.1  # the arm has weight
    # Gravity alone: the command is zero (the driver adds gravity).
    assert np.allclose(guard(gravity, q, 0.0), 0.0)
    # A step of 2 N m is cut to 100 N m/s x 10 ms = 1 N m per command.
    step = gravity + 2.0
    assert np.allclose(guard(step, q, 0.01), 1.0) and guard.rate_limited == 1
    assert np.allclose(guard(step, q, 0.02), 2.0) and guard.rate_limited == 1  # reached
    # Beyond the effort limits: clipped before anything is sent.
    big = np.full(4, 1e6)
    plain = CommandGuard(model, math.inf, 0.01, gravity_compensation=False)
    assert np.allclose(plain(big, q, 0.0), plain.effort_limits) and plain.clipped == 1
    with pytest.raises(SafeStopError, match="not finite at t = 0.020 s"):
        plain(np.full(4, np.nan), q, 0.02)


def test_an_lcm_log_reads_back_and_survives_a_cut(tmp_path):
    path = tmp_path / "a.lcmlog"
    writer = lcm_log.LcmLogWriter(path)
    writer.Write("A", b"12345", utime=10)
    writer.Write("BB", b"", utime=11)
    writer.Close()
    events = lcm_log.ReadLcmLog(path)
    assert [(e.number, e.utime, e.channel, e.data) for e in events] == [
        (0, 10, "A", b"12345"),
        (1, 11, "BB", b""),
    ]
    path.write_bytes(path.read_bytes()[:-3])  # a killed writer's half event is dropped
    assert len(lcm_log.ReadLcmLog(path)) == 1
    (tmp_path / "b").write_bytes(b"not a log at all, no sync word")
    with pytest.raises(ValueError, match="not an LCM log"):
        lcm_log.ReadLcmLog(tmp_path / "b")


# --- the controller against the simulated driver, one process ------------------------------
def test_the_loopback_runs_the_facets_of_the_simulated_run(loopback):
    run = loopback[0].run
    assert run.stopped is None and not run.interrupted
    assert run.statuses == round(DURATION / 0.001) + 1  # every status, 1 kHz
    assert len(run.latency) == round(DURATION / 0.01) + 1 and run.missed_ticks == 0
    simulated = ps.simulate(_CubePath(driver="!Simulated {}"))
    assert [s[1:] for s in run.log.switches] == [s[1:] for s in simulated.switches] == [(1, 2)]
    assert run.log.switches[0][0] == pytest.approx(simulated.switches[0][0], abs=0.05)
    # The same path to within the 1 kHz driver's hold of gravity (mm-level).
    gap = np.linalg.norm(run.log.end_effector - simulated.end_effector, axis=1)
    assert np.max(gap) < 2e-3
    assert abs(run.log.distance_to_surface()[-1] - simulated.distance_to_surface()[-1]) < 2e-3


def test_the_lcm_log_holds_the_scenario_every_status_and_every_command(loopback):
    run, path = loopback[0].run, loopback[1]
    events = lcm_log.ReadLcmLog(path)
    assert events[0].channel == SCENARIO_CHANNEL
    channels = [e.channel for e in events[1:]]
    assert channels.count("PANDA_STATUS") == run.statuses
    assert channels.count("PANDA_COMMAND") == len(run.latency)
    command = PandaMessages.command_type.decode(events[-1].data)
    assert command.control_mode_expected == PandaMessages.TORQUE_MODE


def test_a_driver_that_stops_stops_the_controller_within_three_periods(tmp_path):
    path = tmp_path / "stop.lcmlog"
    run = RunLoopback(_CubePath(), driver_stops_at=0.5, log_path=path).run
    assert run.stopped.startswith("status on PANDA_STATUS late: ")
    assert "bound 30.0 ms, 3 control periods" in run.stopped
    last_status = float(run.stopped.split("of t = ", 1)[1].split(" ")[0])
    age = float(run.stopped.split("late: ", 1)[1].split(" ")[0])
    assert last_status == pytest.approx(0.5, abs=1.5e-3)  # the driver's last status
    assert 30.0 < age <= 30.0 + 2.0  # stopped at the bound (+ one poll of 1 ms)
    # The last command sent is the safe one: zero torque (the driver's own hold).
    last = lcm_log.ReadLcmLog(path)[-1]
    assert last.channel == "PANDA_COMMAND"
    assert np.all(
        PandaMessages.ReadCommandTorque(PandaMessages.command_type.decode(last.data)) == 0
    )


def test_the_simulated_driver_holds_the_arm_when_commands_stop():
    loop = RunLoopback(_CubePath(duration=0.6))
    driver, context = loop.driver, loop.driver_context
    simulator = Simulator(driver.diagram, context)
    stop = context.get_time()
    simulator.AdvanceTo(stop + 1.2)
    ee = driver.subsystem("true_end_effector_position_log").FindLog(context)
    holding = driver.subsystem("holding_log").FindLog(context).data()[0]
    times = ee.sample_times()
    assert holding[0] == 1 and holding[-1] == 1  # held before the first command and after
    assert holding[(times > 0.02) & (times < 0.55)].max() == 0  # commanded in between
    start = np.flatnonzero((times > 0.02) & (holding == 1))[0]  # 3 periods after the last
    assert stop + 0.02 <= times[start] <= stop + 0.05
    held = ee.data().T[(times >= times[start]) & (times <= times[start] + 1.0)]
    assert np.max(np.linalg.norm(held - held[0], axis=1)) < 1e-3  # < 1 mm in the next second


def _FakeDriver(scenario, statuses):
    """An LCM on memq that answers each poll with the next of `statuses` (ArmStatus), or
    nothing once they run out; a clock that advances by what the controller waits."""
    lcm = DrakeLcm("memq://")
    clock = [0.0]
    queue = list(statuses)
    messages = PandaMessages

    def poll(seconds):
        clock[0] += max(seconds, 1e-3)
        if queue:
            status = queue.pop(0)
            lcm.Publish("PANDA_STATUS", messages.MakeStatus(*status).encode())
        lcm.HandleSubscriptions(0)

    return dict(lcm=lcm, clock=lambda: clock[0], poll=poll)


def test_no_status_is_named_with_the_channel():
    scenario = _CubePath()
    with pytest.raises(SafeStopError, match=r"no status on PANDA_STATUS within 5 s \(memq://\)"):
        RunController(scenario, lcm_url="memq://", **_FakeDriver(scenario, []))


def test_an_arm_away_from_the_start_is_refused():
    scenario = _CubePath()
    q = np.asarray(BuildController(scenario).resolved_scenario.initial_positions)
    q[2] += 0.1
    fake = _FakeDriver(scenario, [(0, q, np.zeros(4), np.zeros(4))])
    with pytest.raises(SafeStopError, match="0.100 rad from the scenario's start at joint 3"):
        RunController(scenario, **fake)


def test_a_status_of_the_wrong_arm_is_refused():
    scenario = _CubePath()
    fake = _FakeDriver(scenario, [(0, np.zeros(7), np.zeros(7), np.zeros(7))])
    with pytest.raises(SafeStopError, match="reports 7 joints; the arm has 4"):
        RunController(scenario, **fake)


def test_the_iiwa_driver_runs_the_same_loop():
    run = RunLoopback(_CubePath(driver="!IiwaLcm {}", duration=0.3)).run
    assert run.stopped is None and run.statuses == 301 and len(run.latency) == 31


def test_the_command_line_names_a_missing_driver(capsys):
    assert cli.main(["hardware", str(DIAGRAMS / "cube_path.yaml")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "give --driver panda" in err


def test_replay_draws_the_log_in_meshcat(loopback, tmp_path, capsys):
    html = tmp_path / "replay.html"
    assert cli.main(["replay", str(loopback[1]), "--html", str(html)]) == 0
    out = capsys.readouterr().out
    assert f"replay          {round(DURATION / 0.01) + 1} statuses drawn" in out
    assert html.stat().st_size > 10_000 and "<html" in html.read_text()[:2000].lower()
    assert cli.main(["replay", str(tmp_path / "missing.lcmlog"), "--html", str(html)]) == 2


def test_the_computation_delay_and_its_compensation_run_on_hardware():
    """With computation_delay 1 the controller's diagram holds each command one period more
    (``computation_delay_hold``) and predicts the state (``state_predictor``), as in a
    simulated run: the same facets as the simulated run with the delay."""
    scenario = _CubePath(computation_delay=1)
    names = {system.get_name() for system in BuildController(scenario).diagram.GetSystems()}
    assert {"computation_delay_hold", "state_predictor"} <= names
    run = RunLoopback(scenario).run
    simulated = ps.simulate(_CubePath(driver="!Simulated {}", computation_delay=1))
    assert run.stopped is None
    assert [s[1:] for s in run.log.switches] == [s[1:] for s in simulated.switches] == [(1, 2)]
    gap = np.linalg.norm(run.log.end_effector - simulated.end_effector, axis=1)
    assert np.max(gap) < 2e-3


@pytest.mark.parametrize(
    "flags, message",
    [
        (["--realtime-priority", "0"], "--realtime-priority 0: must be in 1-99"),
        (["--realtime-priority", "100"], "--realtime-priority 100: must be in 1-99"),
        (["--cpu", "4096"], "--cpu 4096: this machine's cores are [0"),
    ],
)
def test_a_bad_realtime_setting_is_one_line_before_anything_runs(flags, message, capsys):
    arguments = ["sim-driver", str(DIAGRAMS / "cube_path.yaml"), "--driver", "panda", *flags]
    assert cli.main(arguments) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"polystab: error: {message}")


def test_realtime_scheduling_is_set_in_the_process_that_asks():
    # In a child process: the scheduler of the test's own worker is not changed.
    code = (
        "import os; from polystab_drake.hardware.realtime import SetRealtime; "
        "print(SetRealtime(None, 0)); print(sorted(os.sched_getaffinity(0)))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.split("\n")[:2] == ["core 0", "[0]"]
    code = (
        "import os; from polystab_drake.hardware.realtime import SetRealtime; "
        "print(SetRealtime(10)); print(os.sched_getscheduler(0) == os.SCHED_FIFO)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    if os.geteuid() != 0:  # unprivileged: the one line that says what to do
        assert out.returncode == 1 and "not permitted (run as root" in out.stderr
    else:
        assert out.returncode == 0, out.stderr
        assert out.stdout.split("\n")[:2] == ["SCHED_FIFO priority 10", "True"]
