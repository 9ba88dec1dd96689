"""`polystab report`: run every shipped scenario and write one self-contained page.

``WriteReport(out)`` simulates each runnable scenario of ``diagrams/`` through `simulate`
(with a Meshcat recording written into ``out/recordings/``), draws its figure
(`plotting.PlotRun`, ``out/figures/``), checks the thesis's claims on the logs
(`polystab_drake.claims`) and writes ``out/index.html``: the claims table (claim, thesis
section, criterion, what was measured, verdict), each thesis experiment with our figures
beside the thesis's figure numbers, the real-time factor of every scenario and a link to
its recording. The page loads nothing from the network: its figures and recordings sit
beside it. ``quick`` shortens the slow scenarios (`claims.QUICK_DURATIONS`).
"""

from __future__ import annotations

import dataclasses as dc
import datetime
import html
import sys
import time as wall_clock
from pathlib import Path

from polystab_drake import claims as thesis


@dc.dataclass
class ScenarioRun:
    """One scenario of the report: where it comes from and what its run produced."""

    name: str
    file: Path
    scenario_name: str | None
    scenario: object = None
    log: object = None
    duration: float = 0.0
    build_and_run_time: float = 0.0
    recording: Path | None = None
    figure: Path | None = None
    error: str = ""


def ShippedScenarios() -> list[ScenarioRun]:
    """Every runnable scenario shipped with the package, file by file."""
    from polystab_drake.scenarios import ScenarioNamesInFile, ShippedScenarioDirectory

    runs = []
    for path in sorted(ShippedScenarioDirectory().glob("*.yaml")):
        for name in ScenarioNamesInFile(path):
            runs.append(ScenarioRun(name or path.stem, path, name))
    return runs


def _Say(message: str) -> None:
    print(message, file=sys.stderr, flush=True)


def RunScenarios(
    out: Path, quick: bool, only=None, say=_Say, workers: int = 1
) -> list[ScenarioRun]:
    """Simulates the shipped scenarios (those named in `only`, if given) into `out`, in this
    process (`workers` 1) or in `workers` processes (the logs come back pickled; the
    slowest scenarios first, so no worker is left with one at the end)."""
    from polystab_drake.scenarios import LoadScenario

    runs = ShippedScenarios()
    if only:
        unknown = set(only) - {run.name for run in runs}
        if unknown:
            raise ValueError(
                f"no shipped scenario named {', '.join(sorted(unknown))} (known: "
                f"{', '.join(run.name for run in runs)})"
            )
        runs = [run for run in runs if run.name in only]
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"--workers: must be an integer >= 1, got {workers!r}")
    (out / "recordings").mkdir(parents=True, exist_ok=True)
    (out / "figures").mkdir(parents=True, exist_ok=True)
    for run in runs:
        run.scenario = LoadScenario(filename=run.file, scenario_name=run.scenario_name)
        full = run.scenario.duration
        run.duration = thesis.QUICK_DURATIONS.get(run.name, full) if quick else full
        run.recording = out / "recordings" / f"{run.name}.html"
        run.figure = out / "figures" / f"{run.name}.png"

    def Said(k, run):
        rate = f"{run.log.realtime_rate:.1f}x real time" if run.log is not None else run.error
        say(f"[{k}/{len(runs)}] {run.name}: {run.duration:g} s simulated, {rate}")

    if workers == 1 or len(runs) <= 1:
        for k, run in enumerate(runs, 1):
            runs[k - 1] = RunOne(run)
            Said(k, runs[k - 1])
        return runs
    import concurrent.futures
    import multiprocessing

    order = sorted(range(len(runs)), key=lambda i: -_ExpectedCost(runs[i]))
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(min(workers, len(runs)), context) as pool:
        futures = {pool.submit(RunOne, runs[i]): i for i in order}
        try:
            for k, future in enumerate(concurrent.futures.as_completed(futures), 1):
                runs[futures[future]] = future.result()
                Said(k, runs[futures[future]])
        except KeyboardInterrupt:  # Ctrl-C: no scenario not yet started is started
            pool.shutdown(wait=True, cancel_futures=True)
            raise
    return runs


def RunOne(run: ScenarioRun) -> ScenarioRun:
    """Simulates one scenario of the report (its recording and figure written), in this
    process or a worker's; a run that fails is reported (``error``), not fatal."""
    from polystab_drake.plotting import PlotRun
    from polystab_drake.simulation import simulate

    start = wall_clock.perf_counter()
    try:
        run.log = simulate(run.scenario, duration=run.duration, html_path=run.recording)
        PlotRun(run.log, run.figure)
    except ValueError as error:
        run.error = str(error).strip().splitlines()[0]
        run.recording = run.recording if run.recording.exists() else None
        run.figure = None
    run.build_and_run_time = wall_clock.perf_counter() - start
    return run


def _ExpectedCost(run: ScenarioRun) -> float:
    """A rough order of a run's cost, for the workers' order: an ``!Auto`` URDF arm's
    placement (seconds), LuGre friction (slow simulation), the duration."""
    from polystab_drake.scenarios import Auto, IsOurArm

    scenario = run.scenario
    placed = isinstance(scenario.task_frame, Auto) and not IsOurArm(scenario.arm)
    return run.duration + (100.0 if placed else 0.0) + (20.0 if scenario.friction else 0.0)


def WriteComparisons(runs: list[ScenarioRun], out: Path) -> dict[str, Path]:
    """One figure per experiment of several scenarios (its runs side by side); returns
    {experiment key: figure path}."""
    from polystab_drake.plotting import PlotComparison

    logs = {run.name: run.log for run in runs if run.log is not None}
    figures = {}
    for experiment in thesis.EXPERIMENTS:
        present = {name: logs[name] for name in experiment.scenarios if name in logs}
        if len(present) < 2:
            continue
        figure = out / "figures" / f"{experiment.key}_comparison.png"
        PlotComparison(present, figure, f"{experiment.title} (thesis {experiment.figures})")
        figures[experiment.key] = figure
    return figures


def CheckClaims(runs: list[ScenarioRun]) -> list[tuple[thesis.Experiment, list[thesis.Claim]]]:
    """Every experiment's claims on the logs of `runs`."""
    logs = {run.name: run.log for run in runs if run.log is not None}
    return [
        (experiment, thesis.CheckExperiment(experiment, logs)) for experiment in thesis.EXPERIMENTS
    ]


# ---------------------------------------------------------------------------------- page

STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.5em; vertical-align: top; text-align: left; }
th { background: #eee; }
.reproduced { background: #d8f0d8; } .not-reproduced { background: #f6d0d0; }
.explained { background: #fbeec8; } .not-run { background: #e4e4e4; }
.experiment { border-top: 2px solid #888; margin-top: 2em; padding-top: 0.5em; }
.pair { display: flex; gap: 1.5em; align-items: flex-start; }
.thesis { flex: 0 0 260px; background: #f4f4f4; padding: 0.8em; font-size: 0.9em; }
.ours { flex: 1; } .ours img { max-width: 100%; border: 1px solid #ddd; }
.numbers { font-size: 0.9em; } .note { color: #555; font-size: 0.85em; }
"""


def _E(text) -> str:
    return html.escape(str(text))


def _Link(path: Path | None, out: Path, text: str) -> str:
    if path is None:
        return ""
    return f'<a href="{_E(path.relative_to(out).as_posix())}">{_E(text)}</a>'


def _ClaimRows(checked) -> str:
    rows = []
    for _, claims in checked:
        for claim in claims:
            css = claim.verdict.replace(" ", "-")
            note = f'<div class="note">{_E(claim.note)}</div>' if claim.note else ""
            rows.append(
                f"<tr><td>{_E(claim.experiment)}</td><td>{_E(claim.claim)}</td>"
                f"<td>{_E(claim.section)}</td><td>{_E(claim.criterion)}</td>"
                f'<td>{_E(claim.measured)}</td><td class="{css}">{_E(claim.verdict)}{note}</td>'
                "</tr>"
            )
    return "\n".join(rows)


def _SpeedRows(runs, out: Path) -> str:
    rows = []
    for run in runs:
        if run.log is not None:
            rate = f"{run.log.realtime_rate:.1f}x"
            wall = f"{run.log.wall_time:.1f} s"
        else:
            rate, wall = _E(run.error or "not run"), ""
        rows.append(
            f"<tr><td>{_E(run.name)}</td><td>{run.duration:g} s</td><td>{wall}</td>"
            f"<td>{rate}</td><td>{run.build_and_run_time:.1f} s</td>"
            f"<td>{_Link(run.recording, out, 'recording')}</td>"
            f"<td>{_Link(run.figure, out, 'figure')}</td></tr>"
        )
    return "\n".join(rows)


def _ExperimentSections(checked, runs, out: Path, comparisons=None) -> str:
    by_name = {run.name: run for run in runs}
    sections = []
    for experiment, claims in checked:
        own = [name for name in experiment.scenarios if name in by_name]
        # A baseline of a comparison (cube_path beside cube_path_lqr) has its own section.
        firsts = {other.scenarios[0] for other, _ in checked}
        shown = [name for k, name in enumerate(own) if k == 0 or name not in firsts]
        comparison = (comparisons or {}).get(experiment.key)
        figures = (
            f'<figure><img src="{_E(comparison.relative_to(out).as_posix())}" '
            f'alt="{_E(experiment.key)}"><figcaption>the runs side by side</figcaption></figure>'
            if comparison is not None
            else ""
        ) + "".join(
            f'<figure><img src="{_E(by_name[name].figure.relative_to(out).as_posix())}" '
            f'alt="{_E(name)}"><figcaption>{_E(name)}: '
            f"{_Link(by_name[name].recording, out, 'recording')}</figcaption></figure>"
            for name in shown
            if by_name[name].figure is not None
        )
        numbers = "".join(
            f"<li><b>{_E(c.verdict)}</b>: {_E(c.claim)} &mdash; {_E(c.measured)}</li>"
            for c in claims
        )
        sections.append(
            f'<section class="experiment" id="{_E(experiment.key)}">'
            f'<h2>{_E(experiment.title)}</h2><div class="pair">'
            f'<div class="thesis"><b>Thesis {_E(experiment.figures)}</b> (section '
            f"{_E(experiment.section)})<br>{_E(experiment.caption)}"
            '<div class="note">the thesis\'s figures, described in words, not copied</div>'
            f"</div>"
            f'<div class="ours">{figures or "<p>not run</p>"}'
            f'<ul class="numbers">{numbers}</ul></div></div></section>'
        )
    return "\n".join(sections)


def RenderPage(runs, checked, out: Path, quick: bool, total_time: float, comparisons=None) -> str:
    """The report page (HTML) of `runs` and their `checked` claims."""
    from polystab_drake import __version__

    counts = {}
    for _, claims in checked:
        for claim in claims:
            counts[claim.verdict] = counts.get(claim.verdict, 0) + 1
    summary = ", ".join(f"{n} {verdict}" for verdict, n in sorted(counts.items()))
    stamp = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M UTC")
    mode = "quick (shortened runs)" if quick else "full durations"
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>polystab_drake: reproduction report</title><style>{STYLE}</style></head>
<body>
<h1>polystab_drake: the thesis's experiments, reproduced</h1>
<p>Li, <i>Stabilization of Polytopes for Fully Actuated Euler-Lagrange Systems</i>, on Drake.
polystab_drake {_E(__version__)}; {_E(stamp)}; {_E(mode)}; {len(runs)} scenarios in
{total_time:.0f} s. Every number below was computed in this run from the logged signals
(<code>polystab_drake.claims</code>); the criteria are stated with each claim.</p>
<h2 id="claims">The thesis's claims</h2>
<p>{_E(summary)}.</p>
<table><tr><th>experiment</th><th>claim</th><th>thesis</th><th>criterion</th>
<th>measured</th><th>verdict</th></tr>
{_ClaimRows(checked)}
</table>
<h2 id="speed">Real-time factor and recordings</h2>
<p>Simulated seconds per wall-clock second of each run, as it ran here (recording included;
the build of the diagram is apart, in the last column with it). A recording opens offline in a
browser.</p>
<table><tr><th>scenario</th><th>simulated</th><th>wall (simulation)</th>
<th>real-time factor</th><th>wall (build, run, figure)</th><th>recording</th><th>figure</th></tr>
{_SpeedRows(runs, out)}
</table>
<h2>The experiments</h2>
{_ExperimentSections(checked, runs, out, comparisons)}
</body></html>
"""


def WriteReport(out, quick: bool = False, only=None, say=_Say, workers: int = 1) -> Path:
    """Runs the scenarios, checks the claims and writes ``out/index.html``; returns its path.

    Args:
        out: the folder to write into (created).
        quick: shortened runs (`claims.QUICK_DURATIONS`).
        only: run only these scenarios (names); the other claims are "not run".
        say: where progress lines go (stderr by default).
        workers: processes to run the scenarios in (1: this one).
    """
    out = Path(out)
    start = wall_clock.perf_counter()
    runs = RunScenarios(out, quick, only, say, workers)
    checked = CheckClaims(runs)
    say(ClaimTable(checked))
    comparisons = WriteComparisons(runs, out)
    page = out / "index.html"
    elapsed = wall_clock.perf_counter() - start
    page.write_text(RenderPage(runs, checked, out, quick, elapsed, comparisons))
    return page


def ClaimTable(checked) -> str:
    """The claims as plain text (one line each), for a terminal."""
    lines = []
    for _, claims in checked:
        for claim in claims:
            lines.append(f"{claim.verdict:15} {claim.experiment:28} {claim.measured}")
    return "\n".join(lines)
