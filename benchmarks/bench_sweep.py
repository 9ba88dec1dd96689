"""Sweep throughput on Dask: runs per second with 1 and 2 (or more) local worker processes.

Run: ``python benchmarks/bench_sweep.py [--workers 1 2] [--samples 24] [--duration 4]
[--repeat 3] [--auto]``

``--auto``: the sweep of benchmarks/bench_sweep_auto.py instead (an ``!Auto`` Panda, 2 gains x
`--samples` mass draws; each worker's warm-up resolves it once, as its first run would).

The sweep is plane_friction (LuGre, the symbolic friction) under a +-20 % mass and +-50 %
friction Monte Carlo, `--samples` draws of `--duration` s. For each worker count one
LocalCluster is started and every worker warmed up (imports, numba compilation, the polytope
cache) by a short run of its own; then the same sweep is timed `--repeat` times on each
through ``RunSweep(scheduler=...)``, the worker counts interleaved; the median is reported.
The load average is printed before and after each measurement: on a shared machine the
ratio is only meaningful next to it (another user's process on one of the two cores halves
the second worker's share).
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

from polystab_drake.sweeps import LoadSweep, RunSweep

DIAGRAMS = Path(__file__).resolve().parents[1] / "diagrams"


def _Sweep(samples: int, duration: float, auto: bool = False):
    if auto:
        from bench_sweep_auto import MakeSweep

        return MakeSweep(samples, duration)
    return LoadSweep(
        data=f"""
scenario: {DIAGRAMS / "plane_friction.yaml"}
duration: {duration}
samples: {samples}
seed: 2
uncertainty: {{mass: 0.2, friction: 0.5}}
"""
    )


def _WarmUp(auto=False, dask_worker=None):
    import sys

    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from polystab_drake.sweeps import RunSweepRow

    row = RunSweepRow(_Sweep(1, 0.05, auto).runs[0])
    return row["error"]


def _Load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def _Time(cluster, sweep, workers: int) -> float:
    before = _Load()
    start = time.perf_counter()
    table = RunSweep(sweep, scheduler=cluster.scheduler_address, progress=False)
    elapsed = time.perf_counter() - start
    assert (table["error"] == "").all(), table["error"].tolist()
    print(
        f"  {workers} worker(s): {len(table)} runs in {elapsed:.1f} s "
        f"({len(table) / elapsed:.3f} runs/s); load average {before} -> {_Load()}",
        flush=True,
    )
    return elapsed


def Measure(
    worker_counts, samples: int, duration: float, repeat: int, auto: bool = False
) -> dict[int, float]:
    """Runs per second for each worker count: the median of `repeat` timings, the counts
    interleaved (1, 2, 1, 2, ...) so that a change of the machine's load hits all alike."""
    import contextlib
    import logging

    from distributed import Client, LocalCluster

    sweep = _Sweep(samples, duration, auto)
    with contextlib.ExitStack() as stack:
        clusters = {}
        for workers in worker_counts:
            cluster = stack.enter_context(
                LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=":0",
                    silence_logs=logging.ERROR,
                )
            )
            client = stack.enter_context(Client(cluster))
            errors = client.run(_WarmUp, auto)
            assert all(error == "" for error in errors.values()), errors
            clusters[workers] = cluster
        times = {workers: [] for workers in worker_counts}
        for _ in range(repeat):
            for workers, cluster in clusters.items():
                times[workers].append(_Time(cluster, sweep, workers))
    return {workers: len(sweep.runs) / statistics.median(t) for workers, t in times.items()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--samples", type=int, default=24)
    parser.add_argument("--duration", type=float, default=4.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--auto", action="store_true")
    args = parser.parse_args()
    print(f"{os.cpu_count()} cores; load average {_Load()}")
    rates = Measure(args.workers, args.samples, args.duration, args.repeat, args.auto)
    base = rates[args.workers[0]]
    for workers, rate in rates.items():
        print(f"{workers} worker(s): {rate:.3f} runs/s, {rate / base:.2f}x {args.workers[0]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
