"""Command line: polystab run SCENARIO [--duration T] [--html FILE] [--plot FILE];
polystab resolve SCENARIO (the scenario that runs, as YAML: placement, start, redundancy);
polystab sweep FILE [--workers N] [--scheduler ADDRESS] [--out TABLE.parquet] [--plot FILE]
    [--run N [--html FILE]] (one run of it again, its row and its recording);
polystab report [--quick] [--out DIR] [--only NAMES] (every shipped scenario, one page);
polystab hardware SCENARIO [--lcm URL] (the controller against an arm's LCM driver);
polystab sim-driver SCENARIO [--lcm URL] (the simulated arm behind its driver);
polystab replay LOG --html FILE (an LCM log of polystab hardware, drawn in Meshcat).

SCENARIO is a scenario file (diagrams/plane_point.yaml) or the bare name of a scenario
shipped with the package (plane_point). Every mistake in the input is one line on stderr
and exit status 2, before anything is simulated; Ctrl-C stops a run and still writes the
recording and the plot of what was simulated (exit status 130).
"""

from __future__ import annotations

import argparse
import math
import os
import sys
from pathlib import Path

import numpy as np

from polystab_drake.exits import EXIT_USAGE, Fail, Interrupted


class _Parser(argparse.ArgumentParser):
    """argparse, but a usage error is one line (the full usage is under --help)."""

    def error(self, message):
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


class UsageError(ValueError):
    """A command-line argument is unusable; the message names it."""


def _When(t: float) -> str:
    return (
        "never (not within the run)" if not math.isfinite(t) else f"at t = {t:.3f} s (and stayed)"
    )


def _Summary(log) -> str:
    distance = log.distance_to_surface()
    lines = [
        f"scenario        {log.scenario.name}",
        f"simulated       {log.time[-1]:.3f} s in {log.wall_time:.2f} s wall "
        f"({log.realtime_rate:.1f}x real time)" + ("  [interrupted]" if log.interrupted else ""),
        f"final distance  {distance[-1] * 1e3:.4f} mm to the surface",
        f"reached 1 mm    {_When(log.time_to_reach(1e-3))}",
        f"facet switches  {len(log.switch_times)}; final facet {log.facet[-1]}",
        f"peak torque     {np.max(np.abs(log.torque)):.3f} N m",
    ]
    if log.tool_angle_error is not None:
        error = np.degrees(log.tool_angle_error)
        lines.append(
            f"tool axis       {error.max():.4f} deg from its target at most, "
            f"{error[-1]:.4f} at the end"
        )
    active = log.signals.get("active_constraints")
    if active is not None:
        from polystab_drake.systems.constrained_torque import CONSTRAINT_KINDS

        steps = active.sum(axis=1) > 0
        kinds = ", ".join(
            f"{name.replace('_limits', '')} {np.count_nonzero(active[:, k] > 0)}"
            for k, name in enumerate(CONSTRAINT_KINDS)
        )
        lines.append(
            f"constraints     active in {np.count_nonzero(steps)} of {len(steps)} log samples "
            f"({kinds})"
        )
    return "\n".join(lines)


def _Duration(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a number of seconds, got {text!r}") from None
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be finite and positive, got {text}")
    return value


def CheckWritable(path: str, option: str) -> Path:
    """`path` as a Path once a file is known to be writable there (its folder is created if
    missing; a probe file is written and removed)."""
    import tempfile

    target = Path(path)
    if target.is_dir():
        raise UsageError(f"{option} {path} is a folder; give a file name")
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=target.parent, prefix=".polystab-probe-"):
            pass
        if target.exists():
            with open(target, "a"):
                pass
    except OSError as error:
        raise UsageError(f"{option} {path} is not writable: {error.strerror}") from None
    return target


def CheckPlotFormat(path: Path) -> None:
    from matplotlib.backend_bases import FigureCanvasBase

    formats = FigureCanvasBase.get_supported_filetypes()
    suffix = path.suffix.lstrip(".").lower()
    if suffix not in formats:
        raise UsageError(
            f"--plot {path}: unknown figure format {suffix or '(none)'!r}; use one of "
            f"{', '.join(sorted(formats))}"
        )


def _Version() -> str:
    from polystab_drake import __version__

    return __version__


def main(argv=None) -> int:
    parser = _Parser(
        prog="polystab",
        description="Hold a robot arm's end-effector on a convex polytope and move it along "
        "the surface (switched transverse feedback linearization, on Drake).",
    )
    parser.add_argument("--version", action="version", version=f"%(prog)s {_Version()}")
    commands = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = commands.add_parser(
        "run",
        help="simulate a scenario",
        description="Simulate a scenario with a progress bar and print a summary; Ctrl-C "
        "stops the run and still writes what was simulated.",
    )
    run.add_argument(
        "scenario",
        help="a scenario file (diagrams/plane_point.yaml) or a shipped scenario's name "
        "(plane_point)",
    )
    run.add_argument("--scenario-name", help="the scenario to run, in a file holding several")
    run.add_argument(
        "--duration", type=_Duration, help="simulated seconds (default: the scenario's)"
    )
    run.add_argument("--html", help="write a self-contained Meshcat recording (HTML) here")
    run.add_argument("--plot", help="write the run's figure here (PNG, PDF, SVG, ...)")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    _AddResolveCommand(commands)
    _AddSweepCommand(commands)
    _AddReportCommand(commands)
    from polystab_drake.hardware.commands import AddHardwareCommands, RunHardwareCommand

    AddHardwareCommands(commands)
    args = parser.parse_args(argv)
    if args.command in ("hardware", "sim-driver", "replay"):
        return RunHardwareCommand(args, CheckWritable, _Summary)
    if args.command == "resolve":
        return _Resolve(args)
    if args.command == "sweep":
        return _Sweep(args)
    if args.command == "report":
        return _Report(args)
    return _Run(args)


def _LoadScenarioArgument(args):
    """The scenario of ``SCENARIO [--scenario-name N]``; `LoadScenario` names a missing,
    unknown or inapplicable --scenario-name itself."""
    from polystab_drake.scenarios import LoadScenario

    return LoadScenario(filename=args.scenario, scenario_name=args.scenario_name)


def _AddResolveCommand(commands) -> None:
    resolve = commands.add_parser(
        "resolve",
        help="print the scenario that runs (placement, start, redundancy) as YAML",
        description="Resolve a scenario as the factory does before building it (the task "
        "frame of !Auto placed, the start solved by IK, the initial velocities, the "
        "redundancy and the tool target's helper chosen) and print it as YAML: a scenario "
        "of plain numbers that runs exactly as the given one.",
    )
    resolve.add_argument(
        "scenario",
        help="a scenario file (diagrams/plane_point.yaml) or a shipped scenario's name "
        "(plane_point)",
    )
    resolve.add_argument(
        "--scenario-name", help="the scenario to resolve, in a file holding several"
    )


def _Resolve(args) -> int:
    from pydrake.common.yaml import yaml_dump_typed

    from polystab_drake.geometry import PolytopeError
    from polystab_drake.scenarios import ScenarioError

    try:
        from polystab_drake.factory import ResolveScenario

        resolved = ResolveScenario(_LoadScenarioArgument(args))
    except (ScenarioError, PolytopeError) as error:
        return Fail(error)
    except KeyboardInterrupt:
        return Interrupted()
    print(yaml_dump_typed(resolved), end="")
    return 0


def _AddReportCommand(commands) -> None:
    report = commands.add_parser(
        "report",
        help="run every shipped scenario and write the reproduction report",
        description="Run every shipped scenario, check the thesis's claims on the logs and "
        "write DIR/index.html (figures, recordings and the claims table beside it; nothing "
        "from the network).",
    )
    report.add_argument(
        "--quick", action="store_true", help="shortened runs (a few minutes in all)"
    )
    report.add_argument("--out", default="out/report", help="the folder to write (out/report)")
    report.add_argument(
        "--only", help="comma-separated scenario names: run only these (the rest: not run)"
    )
    report.add_argument(
        "--workers",
        type=int,
        default=None,
        help="processes to run the scenarios in (default: one per core; 1: this process)",
    )


def _Report(args) -> int:
    from polystab_drake.kernel_cache import AnnounceCompilation
    from polystab_drake.report import WriteReport

    out = Path(args.out)
    try:
        CheckWritable(str(out / "index.html"), "--out")
        only = [name.strip() for name in args.only.split(",")] if args.only else None
        AnnounceCompilation()
        workers = (os.cpu_count() or 1) if args.workers is None else args.workers
        page = WriteReport(out, quick=args.quick, only=only, workers=workers)
    except (UsageError, ValueError) as error:
        return Fail(error)
    except KeyboardInterrupt:
        return Interrupted()
    print(f"report          {page}")
    return 0


def _Run(args) -> int:
    from polystab_drake.geometry import PolytopeError
    from polystab_drake.scenarios import ScenarioError
    from polystab_drake.simulation import SimulationError, simulate

    try:
        html = CheckWritable(args.html, "--html") if args.html else None
        plot = CheckWritable(args.plot, "--plot") if args.plot else None
        if plot is not None:
            CheckPlotFormat(plot)
        scenario = _LoadScenarioArgument(args)
        from polystab_drake.kernel_cache import AnnounceCompilation

        AnnounceCompilation(scenario)  # the first run after an install compiles for 10-15 s
        log = simulate(
            scenario, duration=args.duration, html_path=html, progress=not args.no_progress
        )
    except SimulationError as error:
        status = Fail(error)
        if html is not None and error.log is not None and Path(html).exists():
            print(f"recording       {html} (up to the failure)")
        return status
    except (UsageError, ScenarioError, PolytopeError) as error:
        return Fail(error)
    except KeyboardInterrupt:  # before the simulation started: nothing to write
        return Interrupted()
    print(_Summary(log))
    try:
        if html is not None:
            print(f"recording       {html}")
        if plot is not None:
            from polystab_drake.plotting import PlotRun

            PlotRun(log, plot)
            print(f"plot            {plot}")
    except OSError as error:
        return Fail(error)
    except KeyboardInterrupt:  # while drawing the figure: the recording is written
        Path(plot).unlink(missing_ok=True)  # a half-written figure is no figure
        return Interrupted(f"while writing {plot} (not written)")
    if log.interrupted:
        return Interrupted(f"at t = {log.time[-1]:.3f} s")
    return 0


# --- polystab sweep -------------------------------------------------------------------------
def _WholeNumber(text: str) -> int:
    """A whole number >= 0 (--workers, --run), or argparse's one-line error."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be >= 0, got {value}")
    return value


def _AddSweepCommand(commands) -> None:
    sweep = commands.add_parser(
        "sweep",
        help="run a parameter sweep or Monte Carlo study on Dask",
        description="Run every grid point and Monte Carlo draw of a sweep file (docs/sweeps.md) "
        "on a Dask cluster, one row per run; with --out, rows stream to a parquet file and a "
        "restarted sweep skips the rows already there.",
    )
    sweep.add_argument("sweep", help="a sweep file (diagrams/sweeps/cube_path_tuning.yaml)")
    sweep.add_argument(
        "--workers",
        type=_WholeNumber,
        help="local worker processes (default: one per core; 0: in this process, no Dask)",
    )
    sweep.add_argument(
        "--scheduler", help="an existing Dask scheduler's address (tcp://host:8786)"
    )
    sweep.add_argument("--out", help="the results table (parquet), streamed as runs finish")
    sweep.add_argument("--plot", help="write the sweep's figure here (PNG, PDF, SVG, ...)")
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    sweep.add_argument(
        "--run",
        type=_WholeNumber,
        metavar="N",
        help="only run N (the table's `run` column), in this process, as the sweep ran it; "
        "prints its row",
    )
    sweep.add_argument(
        "--html",
        help="with --run: a recording of that run (up to its failure, if it stopped), "
        "replayed from its log",
    )


def _Sweep(args) -> int:
    from polystab_drake.geometry import PolytopeError
    from polystab_drake.scenarios import ScenarioError

    try:
        from polystab_drake.sweeps import LoadSweep, PlotSweep, RunSweep, SummarizeSweep

        out = CheckWritable(args.out, "--out") if args.out else None
        if out is not None and out.suffix.lower() != ".parquet":
            raise UsageError(f"--out {args.out}: the table is written as parquet (.parquet)")
        plot = CheckWritable(args.plot, "--plot") if args.plot else None
        if plot is not None:
            CheckPlotFormat(plot)
        if args.scheduler is not None and args.workers is not None:
            raise UsageError("--workers applies to the local cluster, not to --scheduler")
        if args.html is not None and args.run is None:
            raise UsageError("--html needs --run N (the recording of one run)")
        sweep = LoadSweep(filename=args.sweep)
        if args.run is not None:
            return _SweepRun(sweep, args.run, args.html)
        table = RunSweep(
            sweep,
            workers=args.workers,
            scheduler=args.scheduler,
            output=out,
            progress=not args.no_progress,
        )
    except (UsageError, ScenarioError, PolytopeError, OSError) as error:
        return Fail(error)
    except KeyboardInterrupt:
        return Interrupted("(rows finished so far are in --out)")
    print(SummarizeSweep(table))
    try:
        if out is not None:
            print(f"table           {out}")
        if plot is not None:
            PlotSweep(table, path=plot)
            print(f"plot            {plot}")
    except OSError as error:
        return Fail(error)
    return 0


def _SweepRun(sweep, index: int, html) -> int:
    """`polystab sweep FILE --run N [--html F]`: run N of the sweep as `RunSweep` runs it
    (its own duration and draw: the same row), its row printed, and its recording replayed
    from its log (the simulation itself draws nothing, so the numbers are the table's)."""
    from polystab_drake.sweeps import SweepRuns
    from polystab_drake.sweeps.running import RunSweepRow

    runs = SweepRuns(sweep)
    if not 0 <= index < len(runs):
        raise UsageError(f"--run {index}: the sweep has runs 0 to {len(runs) - 1}")
    html = CheckWritable(html, "--html") if html else None
    run = runs[index]
    logs = []
    row = RunSweepRow(run, logs)
    width = max(len(str(key)) for key in row)
    for key, value in row.items():
        print(f"{key:{width}s}  {value}")
    if html is not None and logs:
        from polystab_drake.replay import RecordPositions

        log = logs[0]
        RecordPositions(log.resolved_scenario or log.scenario, log.time, log.q, html, log)
        print(f"{'recording':{width}s}  {html}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
