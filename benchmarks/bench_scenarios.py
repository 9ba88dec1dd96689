"""Real-time factor of every scenario in diagrams/: simulated seconds per wall-clock second.

Run: ``python benchmarks/bench_scenarios.py [--duration 3] [--repeat 3] [--only NAME ...]``

Each scenario (each top-level key of a multi-scenario file) is built through the same factory
as the command line and simulated for `--duration` seconds (or its own duration if shorter);
the time to build the diagram (including the polytope) is reported apart. On the sphere
scenarios the selector also runs with the thesis's own distance methods beside ours:
``projection`` (Algorithm B.1.1, a Python loop over the facets) and ``qp`` (B.2.1, cvxpy).
With ``--repeat N`` each run is repeated N times and the median reported (on a shared
machine single runs vary by +-30 %).
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import os
import statistics
import time
from pathlib import Path

import polystab_drake as ps
from polystab_drake.scenarios import ScenarioNamesInFile

DIAGRAMS = Path(__file__).resolve().parents[1] / "diagrams"


def Measure(scenario, duration: float) -> tuple[float, float]:
    start = time.perf_counter()
    log = ps.simulate(scenario, duration=duration)
    wall = time.perf_counter() - start
    return log.time[-1] / log.wall_time, wall - log.wall_time


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=3.0)
    parser.add_argument("--only", nargs="*", help="scenario names to run")
    parser.add_argument("--repeat", type=int, default=1, help="runs per scenario (median)")
    parser.add_argument("--thesis-methods", nargs="*", default=["projection"])
    parser.add_argument(
        "--thesis-max-facets",
        type=int,
        default=12000,
        help="skip the thesis's methods above this many facets (B.1.1 takes ~30 s a query "
        "at 100000)",
    )
    args = parser.parse_args()
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    rows = []
    for path in sorted(DIAGRAMS.glob("*.yaml")):
        for name in ScenarioNamesInFile(path):
            scenario = ps.LoadScenario(filename=path, scenario_name=name)
            if args.only and scenario.name not in args.only:
                continue
            duration = min(args.duration, scenario.duration)
            methods = ["exact"]
            sphere = scenario.polytope
            if getattr(sphere, "num_facets", 0) and sphere.num_facets <= args.thesis_max_facets:
                methods += args.thesis_methods
            for method in methods:
                variant = dc.replace(
                    scenario, selection=dc.replace(scenario.selection, distance_method=method)
                )
                try:
                    runs = [Measure(variant, duration) for _ in range(max(1, args.repeat))]
                except ps.SimulationError as error:
                    print(f"  {scenario.name} ({method}): failed: {error}")
                    continue
                rate = statistics.median(run[0] for run in runs)
                setup = statistics.median(run[1] for run in runs)
                period = scenario.control_period
                rows.append((scenario.name, method, period, duration, rate, setup))
                print(f"  {scenario.name:<34} {method:<10} {rate:8.2f}x")
    print(
        f"\n{'scenario':<34} {'selector':<10} {'control':>8} {'sim s':>6} {'x real':>8} "
        f"{'build s':>8}"
    )
    for name, method, period, duration, rate, setup in rows:
        control = f"{period * 1e3:.0f} ms" if period > 0 else "cont."
        print(f"{name:<34} {method:<10} {control:>8} {duration:>6.1f} {rate:>8.2f} {setup:>8.2f}")


if __name__ == "__main__":
    main()
