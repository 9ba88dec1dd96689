"""A sweep of an ``!Auto`` arm on one worker against its floor: 2 gains x `--samples` mass
draws of ``panda_cube_path`` (the Panda placed by ``!Auto``, the start by IK), `--duration` s
each, run in this process (``RunSweep(workers=0)``: what one Dask worker does).

Prints the sweep's wall time, the floor (one resolution and build, plus every run's
simulation on a diagram already built: the sum of the runs' simulation times), their ratio,
and the same sweep with every run resolved on its own (``share_resolution=False``, as before
`factory.ResolveShared`).

    python benchmarks/bench_sweep_auto.py [--samples 24] [--duration 2] [--before]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from pydrake.systems.analysis import ApplySimulatorConfig, Simulator

from polystab_drake.factory import BuildPolytopeStabilization, SetInitialState
from polystab_drake.simulation import simulate
from polystab_drake.sweeps import LoadSweep, RunSweep

DIAGRAMS = Path(__file__).resolve().parents[1] / "diagrams"


def MakeSweep(samples: int, duration: float):
    return LoadSweep(
        data=f"""
scenario: {DIAGRAMS / "panda_cube_path.yaml"}
duration: {duration}
samples: {samples}
seed: 3
grid: {{transversal.kp: [9.0, 16.0]}}
uncertainty: {{mass: 0.2}}
"""
    )


def SimulationTime(run) -> float:
    """Wall seconds of `run`'s simulation alone (its diagram built first, not timed)."""
    built = BuildPolytopeStabilization(run.scenario, share_resolution=True)
    simulator = Simulator(built.diagram)
    ApplySimulatorConfig(built.simulator_config, simulator)
    context = simulator.get_mutable_context()
    SetInitialState(built, context)
    start = time.perf_counter()
    simulator.Initialize()
    simulator.AdvanceTo(run.duration)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=24)
    parser.add_argument("--duration", type=float, default=2.0)
    parser.add_argument("--before", action="store_true", help="also time unshared runs")
    arguments = parser.parse_args()
    sweep = MakeSweep(arguments.samples, arguments.duration)
    simulate(sweep.runs[0].scenario, duration=0.05)  # imports, numba kernels: not timed
    import pandas  # noqa: F401  (the table's import: not timed)

    load = os.getloadavg()[0]
    start = time.perf_counter()
    table = RunSweep(sweep, workers=0, progress=False)
    elapsed = time.perf_counter() - start
    assert (table["error"] == "").all(), table["error"].tolist()
    from polystab_drake.factory import resolve

    resolve._shared.clear()
    start = time.perf_counter()
    BuildPolytopeStabilization(sweep.runs[0].scenario, share_resolution=True)
    build = time.perf_counter() - start
    floor = build + sum(SimulationTime(run) for run in sweep.runs)
    print(
        f"{len(sweep.runs)} runs of {arguments.duration:g} s: sweep {elapsed:.1f} s; floor "
        f"{floor:.1f} s (one build {build:.2f} s + the runs' simulations); "
        f"{elapsed / floor:.2f}x the floor; load average {load:.1f} -> {os.getloadavg()[0]:.1f}"
    )
    if arguments.before:
        start = time.perf_counter()
        for run in sweep.runs:
            simulate(run.scenario, duration=run.duration)
        unshared = time.perf_counter() - start
        print(
            f"every run resolved on its own: {unshared:.1f} s, {unshared / floor:.2f}x the "
            f"floor ({unshared / elapsed:.2f}x the shared sweep)"
        )


if __name__ == "__main__":
    main()
