"""Running a sweep: one run's row (`RunSweepRow`), and every run on Dask or in this process
(`RunSweep`), streaming the table to parquet and restarting where it stopped.
"""

from __future__ import annotations

import logging
import math
import multiprocessing
import os
import tempfile
import time as wall_clock
from pathlib import Path

from .loading import Sweep, SweepRun
from .tables import SWEEP_METRICS, ReadDone, SweepTable, WriteTable

UNGUARDED_SCRIPT = (
    "RunSweep starts worker processes, which import the calling script again: guard the "
    'call with `if __name__ == "__main__":` (docs/sweeps.md)'
)
"""The error when a script calls `RunSweep` on a local cluster at its top level."""

_MARKER_VARIABLE = "POLYSTAB_SWEEP_UNGUARDED_MARKER"


def RunSweepRow(run: SweepRun, logs: list | None = None) -> dict:
    """Simulates one run and returns its row; an error becomes the row's `error` (its type
    and first line) with NaN metrics. Runs in a Dask worker (or anywhere). The distances are
    the true end-effector's (`metrics.TrueDistances`: with measurement noise or delay the
    log's end-effector is what the controller saw). Runs that differ only in fields the
    resolution never reads (gains, model errors, friction) share one resolution in a
    worker (`factory.ResolveShared`): an ``!Auto`` arm is placed once per worker. With
    `logs` (a list), the run's `SimulationLog` is appended to it (up to the failure, for a
    run that stopped with a `SimulationError`): `polystab sweep --run`.

    Raises:
        KeyboardInterrupt: the run was interrupted (Ctrl-C): a partial run is no row.
    """
    from polystab_drake.metrics import RunMetrics
    from polystab_drake.simulation import simulate

    row = _UnfinishedRow(run)
    start = wall_clock.perf_counter()
    try:
        log = simulate(run.scenario, duration=run.duration, share_resolution=True)
        if log.interrupted:
            raise KeyboardInterrupt
        if logs is not None:
            logs.append(log)
        row.update(RunMetrics(log, epsilon=run.scenario.selection.epsilon))
        row["error"] = ""
    except Exception as error:  # every failure is a row: the sweep goes on
        if logs is not None and getattr(error, "log", None) is not None:
            logs.append(error.log)
        text = str(error).strip()
        row["error"] = f"{type(error).__name__}: {text.splitlines()[0] if text else ''}"
    row["wall_time"] = wall_clock.perf_counter() - start
    return row


def _UnfinishedRow(run: SweepRun) -> dict:
    """The row of `run` before it ran: its grid values, sample and draw, NaN metrics."""
    row = {"run": run.index, "run_key": run.key, **run.grid, "sample": run.sample, **run.drawn}
    row.update({name: math.nan for name in SWEEP_METRICS})
    return row


def RunSweep(
    sweep: Sweep,
    workers: int | None = None,
    scheduler: str | None = None,
    output: str | os.PathLike | None = None,
    progress: bool = True,
):
    """Runs every run of `sweep` and returns the table (a pandas DataFrame, one row per run,
    sorted by `run`).

    A script that calls it on a local cluster must guard the call with
    ``if __name__ == "__main__":`` (the workers import the script again); unguarded, the
    call raises a RuntimeError saying so.

    Args:
        sweep: from `LoadSweep`.
        workers: worker processes of the local cluster (default: one per core); 0 runs
            every run here, one after the other, without Dask (tests, debugging); ignored
            with `scheduler`.
        scheduler: the address of an existing Dask scheduler (``tcp://host:8786``); None
            starts a `LocalCluster` of worker processes, one thread each, for this sweep.
        output: a parquet file the rows stream to as they finish (rewritten atomically, at
            most about once a second, and at the end). If it exists, the rows already in it
            (same run key) are kept and not run again: a stopped sweep restarts where it was.
        progress: a tqdm progress bar of runs.
    """
    import pandas as pd

    runs = sweep.runs
    done = ReadDone(output, runs)
    finished = set(done.get("run_key", []))
    todo = [run for run in runs if run.key not in finished]
    rows = done.to_dict("records") if len(done) else []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(runs), initial=len(rows), desc="sweep", unit="run")
    last_write = wall_clock.monotonic()

    def Add(row: dict) -> None:
        nonlocal last_write
        rows.append(row)
        if bar is not None:
            bar.update(1)
        if output is not None and wall_clock.monotonic() - last_write > 1.0:
            WriteTable(SweepTable(rows, sweep), output)
            last_write = wall_clock.monotonic()

    try:
        if not todo:
            pass
        elif workers == 0 and scheduler is None:
            for run in todo:
                Add(RunSweepRow(run))
        else:
            _RunOnDask(todo, workers, scheduler, Add)
    finally:
        if bar is not None:
            bar.close()
        if output is not None and rows:
            WriteTable(SweepTable(rows, sweep), output)
    return SweepTable(rows, sweep) if rows else pd.DataFrame()


def _RunOnDask(todo: list[SweepRun], workers, scheduler, add) -> None:
    """Submits `todo` to Dask and passes each row to `add` as it finishes; a run whose
    worker died is a row with the error."""
    with _DaskClient(workers, scheduler) as client:
        from distributed import as_completed

        futures = client.map(RunSweepRow, todo, pure=False)
        by_future = dict(zip(futures, todo, strict=True))
        for future in as_completed(futures):
            try:
                row = future.result()
            except Exception as error:  # the worker died (KilledWorker, ...)
                row = _UnfinishedRow(by_future[future])
                row["error"] = f"{type(error).__name__}: {str(error).splitlines()[0]}"
                row["wall_time"] = math.nan
            add(row)


def _Bootstrapping() -> bool:
    """Whether this process is a spawned worker still importing its parent's main script:
    the test multiprocessing makes before it refuses to start a process from there."""
    return bool(getattr(multiprocessing.current_process(), "_inheriting", False))


def _StopUnguardedWorker() -> None:
    """In a worker that is importing the user's script, which calls `RunSweep` at its top
    level: leave quietly if the parent `RunSweep` will say why (it left a marker file's
    name in the environment), else with the message."""
    marker = os.environ.get(_MARKER_VARIABLE)
    if marker:
        Path(marker).touch()
        raise SystemExit(1)
    raise SystemExit(f"error: {UNGUARDED_SCRIPT}")


class _DaskClient:
    """A `distributed.Client` on `scheduler`, or on a LocalCluster it starts and stops."""

    def __init__(self, workers, scheduler):
        self.workers, self.scheduler = workers, scheduler
        self.cluster = self.client = None

    def __enter__(self):
        from distributed import Client

        if self.scheduler is not None:
            self.client = Client(self.scheduler)
            return self.client
        if _Bootstrapping():
            _StopUnguardedWorker()
        self.cluster = _StartLocalCluster(int(self.workers or os.cpu_count() or 1))
        self.client = Client(self.cluster)
        return self.client

    def __exit__(self, *exc):
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        return False


def _StartLocalCluster(workers: int):
    """A LocalCluster of `workers` processes, one thread each. Its workers start by
    importing the caller's main script (multiprocessing's spawn): one that calls `RunSweep`
    unguarded leaves a marker (`_StopUnguardedWorker`) and this raises `UNGUARDED_SCRIPT`
    instead of Dask's "Nanny failed to start"."""
    from distributed import LocalCluster

    previous = os.environ.get(_MARKER_VARIABLE)
    with tempfile.TemporaryDirectory(prefix="polystab-sweep-") as folder:
        marker = Path(folder) / "unguarded"
        os.environ[_MARKER_VARIABLE] = str(marker)
        try:
            return LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",  # any free port: several sweeps may run at once
                # CRITICAL: a worker's heartbeat that races the cluster's close logs a
                # CommClosedError traceback at ERROR; a run's failure is its row anyway.
                silence_logs=logging.CRITICAL,
            )
        except Exception:
            if marker.exists():
                raise RuntimeError(UNGUARDED_SCRIPT) from None
            raise
        finally:
            if previous is None:
                os.environ.pop(_MARKER_VARIABLE, None)
            else:
                os.environ[_MARKER_VARIABLE] = previous
