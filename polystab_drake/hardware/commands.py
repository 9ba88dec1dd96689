"""The command line of the hardware side: ``polystab hardware``, ``polystab sim-driver`` and
``polystab replay`` (`polystab_drake.cli` adds them). Exit status: 0 done, 2 a usage or
scenario error, 3 a safety stop (one line on stderr saying what was late), 130 Ctrl-C."""

from __future__ import annotations

import dataclasses as dc
import sys
from pathlib import Path

from polystab_drake.exits import EXIT_INTERRUPTED, EXIT_SAFETY_STOP, Fail, Interrupted


def AddHardwareCommands(commands) -> None:
    hardware = commands.add_parser(
        "hardware",
        help="run a scenario's controller in real time against an arm's LCM driver",
        description="Run the controller of a scenario (driver: !PandaLcm or !IiwaLcm, or "
        "--driver) against the arm's LCM driver, clocked by its status messages; print the "
        "summary and the status-to-command latency; write an LCM log of every message seen "
        "and sent. A late status stops it: zero torque, one line, exit status 3. Read "
        "docs/hardware.md before the first run on a real arm.",
    )
    _Common(hardware)
    hardware.add_argument(
        "--duration", type=float, help="driver seconds to run (default: the scenario's)"
    )
    hardware.add_argument(
        "--log", help="the LCM log to write (default: out/<scenario>_hardware.lcmlog)"
    )
    hardware.add_argument("--no-progress", action="store_true", help="no progress bar")
    sim = commands.add_parser(
        "sim-driver",
        help="simulate the arm behind its LCM driver (a second process for polystab hardware)",
        description="Simulate the scenario's arm as its LCM driver would run it: status at "
        "the driver's rate (1 kHz), torque commands applied, the arm held when they stop; "
        "paced at real time. Start it before polystab hardware.",
    )
    _Common(sim)
    sim.add_argument(
        "--duration",
        type=float,
        help="simulated seconds (default: the scenario's plus 2 s, to see the final hold)",
    )
    replay = commands.add_parser(
        "replay",
        help="draw an LCM log of polystab hardware in Meshcat",
        description="Draw the arm of an LCM log written by polystab hardware (the scenario "
        "is in the log) as a self-contained Meshcat recording.",
    )
    replay.add_argument("log", help="the LCM log (polystab hardware --log)")
    replay.add_argument("--html", required=True, help="the recording to write (HTML)")


def _Common(parser) -> None:
    parser.add_argument(
        "scenario", help="a scenario file or a shipped scenario's name (panda_cube_path)"
    )
    parser.add_argument("--scenario-name", help="the scenario to run, in a file holding several")
    parser.add_argument(
        "--lcm", help="the LCM URL (default: the driver's lcm_url, udpm on localhost, ttl=0)"
    )
    parser.add_argument(
        "--driver",
        choices=("panda", "iiwa"),
        help="the driver, for a scenario whose driver is !Simulated (its default settings)",
    )
    parser.add_argument(
        "--realtime-priority",
        type=int,
        metavar="N",
        help="run under SCHED_FIFO at priority N (1-99; root or CAP_SYS_NICE), as a real "
        "arm's control process is run",
    )
    parser.add_argument("--cpu", type=int, metavar="K", help="pin the process to core K")


def _Scenario(args):
    from polystab_drake import scenarios as schema

    scenario = schema.LoadScenario(filename=args.scenario, scenario_name=args.scenario_name)
    if isinstance(scenario.driver, schema.Simulated):
        if args.driver is None:
            raise schema.ScenarioError(
                f"scenario {scenario.name!r}: driver is !Simulated: give --driver panda or "
                "--driver iiwa, or set driver: !PandaLcm {} in the scenario"
            )
        driver = schema.PandaLcm() if args.driver == "panda" else schema.IiwaLcm()
        scenario = dc.replace(scenario, driver=driver)
    if args.lcm is not None:
        scenario = dc.replace(scenario, driver=dc.replace(scenario.driver, lcm_url=args.lcm))
    schema.ValidateScenario(scenario, where=f"scenario {scenario.name!r}")
    return scenario


def _Realtime(args) -> None:
    """``--realtime-priority`` / ``--cpu``, said on stderr when set."""
    from polystab_drake.hardware.realtime import SetRealtime

    done = SetRealtime(args.realtime_priority, args.cpu)
    if done:
        print(f"polystab: {args.command} runs on {done}", file=sys.stderr)


def RunHardwareCommand(args, check_writable, summary) -> int:
    """Runs ``hardware``, ``sim-driver`` or ``replay``; `check_writable` and `summary` are
    the command line's own (`polystab_drake.cli`: one way to check a path, one summary)."""
    if args.command == "hardware":
        return _Hardware(args, check_writable, summary)
    if args.command == "sim-driver":
        return _SimDriver(args)
    return _Replay(args, check_writable)


def _Hardware(args, check_writable, summary) -> int:
    from polystab_drake.hardware.controller import RunController
    from polystab_drake.hardware.safety import SafeStopError

    try:
        scenario = _Scenario(args)
        log_path = check_writable(args.log or f"out/{scenario.name}_hardware.lcmlog", "--log")
        _Realtime(args)
        run = RunController(
            scenario, duration=args.duration, log_path=log_path, progress=not args.no_progress
        )
    except SafeStopError as error:
        return Fail(error, EXIT_SAFETY_STOP)
    except ValueError as error:
        return Fail(error)
    except KeyboardInterrupt:
        return Interrupted()
    print(summary(run.log))
    print(
        f"messages        {run.statuses} statuses received, {len(run.latency)} commands sent, "
        f"{run.missed_ticks} control ticks missed"
    )
    print(f"latency         status to command: {run.LatencySummary()}")
    print(
        f"safety          {run.clipped} commands clipped at the effort limits, "
        f"{run.rate_limited} rate-limited"
    )
    print(f"lcm log         {log_path}")
    if run.stopped is not None:
        return Fail(run.stopped, EXIT_SAFETY_STOP)
    if run.interrupted:
        return Interrupted("(zero torque sent)")
    return 0


def _SimDriver(args) -> int:
    from polystab_drake.hardware.sim_driver import HOLD_WINDOW, RunSimulatedDriver

    try:
        scenario = _Scenario(args)
        _Realtime(args)
        run = RunSimulatedDriver(scenario, duration=args.duration)
    except ValueError as error:
        return Fail(error)
    simulated = run.time[-1] if len(run.time) else 0.0
    print(
        f"sim-driver      {scenario.name}: {simulated:.3f} s simulated in {run.wall_time:.2f} s "
        f"wall ({simulated / max(run.wall_time, 1e-9):.2f}x real time)"
        + ("  [interrupted]" if run.interrupted else "")
    )
    for start, held, motion in run.Holds():
        print(
            f"hold            from t = {start:.3f} s for {held:.3f} s (commands stopped): "
            f"the end-effector moved {motion * 1e3:.4f} mm at most in its first "
            f"{min(held, HOLD_WINDOW):.3f} s"
        )
    sys.stdout.flush()
    return EXIT_INTERRUPTED if run.interrupted else 0


def _Replay(args, check_writable) -> int:
    try:
        from polystab_drake.hardware.replay import ReplayLcmLog

        html = check_writable(args.html, "--html")
        if not Path(args.log).is_file():
            raise ValueError(f"{args.log}: no such file")
        frames = ReplayLcmLog(args.log, html)
    except ValueError as error:
        return Fail(error)
    print(f"replay          {frames} statuses drawn")
    print(f"recording       {html}")
    return 0
