"""Sweep throughput on Dask: runs per second with 1 and 2 (or more) local worker processes.

Run: ``python benchmarks/bench_sweep.py [--workers 1 2] [--samples 12] [--duration 2]
[--repeat 2]``

The sweep is plane_friction (LuGre, the symbolic friction) under a +-20 % mass and +-50 %
friction Monte Carlo, `--samples` draws of `--duration` s. For each worker count one
LocalCluster is started, every worker warmed up (imports, numba compilation, the polytope
cache) by a short run of its own, and then the same sweep timed `--repeat` times through
``RunSweep(scheduler=...)``; the best is reported. The load average is printed before and
after each measurement: on a shared machine the ratio is only meaningful next to it (another
user's process on one of the two cores halves the second worker's share).
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

from polystab_drake.sweeps import LoadSweep, RunSweep

DIAGRAMS = Path(__file__).resolve().parents[1] / "diagrams"


def _Sweep(samples: int, duration: float):
    return LoadSweep(
        data=f"""
scenario: {DIAGRAMS / "plane_friction.yaml"}
duration: {duration}
samples: {samples}
seed: 2
uncertainty: {{mass: 0.2, friction: 0.5}}
"""
    )


def _WarmUp(dask_worker=None):
    from polystab_drake.sweeps import RunSweepRow

    row = RunSweepRow(_Sweep(1, 0.05).runs[0])
    return row["error"]


def _Load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def Measure(workers: int, samples: int, duration: float, repeat: int) -> float:
    import logging

    from distributed import Client, LocalCluster

    sweep = _Sweep(samples, duration)
    with (
        LocalCluster(
            n_workers=workers,
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",
            silence_logs=logging.ERROR,
        ) as cluster,
        Client(cluster) as client,
    ):
        errors = client.run(_WarmUp)
        assert all(error == "" for error in errors.values()), errors
        best = float("inf")
        for _ in range(repeat):
            before = _Load()
            start = time.perf_counter()
            table = RunSweep(sweep, scheduler=cluster.scheduler_address, progress=False)
            elapsed = time.perf_counter() - start
            assert (table["error"] == "").all()
            print(
                f"  {workers} worker(s): {len(table)} runs in {elapsed:.1f} s "
                f"({len(table) / elapsed:.3f} runs/s); load average {before} -> {_Load()}",
                flush=True,
            )
            best = min(best, elapsed)
    return len(sweep.runs) / best


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    parser.add_argument("--samples", type=int, default=12)
    parser.add_argument("--duration", type=float, default=2.0)
    parser.add_argument("--repeat", type=int, default=2)
    args = parser.parse_args()
    print(f"{os.cpu_count()} cores; load average {_Load()}")
    rates = {w: Measure(w, args.samples, args.duration, args.repeat) for w in args.workers}
    base = rates[args.workers[0]]
    for workers, rate in rates.items():
        print(f"{workers} worker(s): {rate:.3f} runs/s, {rate / base:.2f}x {args.workers[0]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
