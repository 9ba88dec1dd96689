"""A sweep's table: its columns, the parquet file it streams to, and a summary in a few lines.

One row per run, sorted by `run`: `run`, `run_key`, the grid fields, `sample`, the drawn
perturbation, the metrics (`SWEEP_METRICS`), `error` and `wall_time` (docs/sweeps.md).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from polystab_drake.scenarios import ScenarioError

SWEEP_METRICS = (
    "final_distance",
    "steady_distance",
    "steady_distance_away",
    "max_distance_after_settling",
    "path_distance_after_settling",
    "surface_losses",
    "switches",
    "peak_torque",
    "saturated_time",
    "time_to_reach",
    "plane_overshoot",
    "corner_excursion",
)
"""The metric columns of a sweep's table (`metrics.RunMetrics`), besides `error` and
`wall_time`."""


def SweepTable(rows: list[dict], sweep):
    """The rows as a pandas DataFrame in the table's order (by run; grid columns first)."""
    import pandas as pd

    table = pd.DataFrame(rows).sort_values("run", kind="stable").reset_index(drop=True)
    first = ["run", "run_key", *sweep.grid, "sample"]
    rest = [c for c in table.columns if c not in first]
    table = table[[c for c in first if c in table.columns] + rest]
    table["error"] = table["error"].fillna("").astype(str)
    return table


def ReadDone(output, runs):
    """The rows of `output` (a parquet table, if it exists) that belong to `runs` (by run
    key): what a restarted sweep does not run again."""
    import pandas as pd

    if output is None or not Path(output).is_file():
        return pd.DataFrame()
    try:
        table = pd.read_parquet(output)
    except (OSError, ValueError) as error:  # pyarrow's ArrowInvalid is a ValueError
        raise ScenarioError(
            f"--out {output}: exists but is not a readable parquet table ({error})"
        ) from error
    if "run_key" not in table.columns:
        raise ScenarioError(f"--out {output}: not a sweep table (no run_key column)")
    keys = {run.key for run in runs}
    return table[table["run_key"].isin(keys)].reset_index(drop=True)


def WriteTable(table, output) -> None:
    """Writes `table` to the parquet file `output` atomically (a temporary file renamed)."""
    output = Path(output)
    temporary = output.with_name(f".{output.name}.partial")
    table.to_parquet(temporary, index=False)
    os.replace(temporary, output)


def GridColumns(table) -> list[str]:
    """The table's grid columns (between `run_key` and `sample`)."""
    columns = list(table.columns)
    if "run_key" in columns and "sample" in columns:
        return columns[columns.index("run_key") + 1 : columns.index("sample")]
    return []


def SummarizeSweep(table) -> str:
    """A few lines on a sweep's table: runs, failures, and per grid point (and variant) the
    median and 90th percentile of the steady distance, the fraction that lost the surface."""
    lines = [f"runs            {len(table)}"]
    failed = table[table["error"] != ""]
    lines.append(f"failed          {len(failed)}")
    for message, count in failed["error"].value_counts().head(3).items():
        lines.append(f"  {count} x {message[:100]}")
    grid = GridColumns(table)
    ok = table[table["error"] == ""]
    if len(ok):
        groups = ok.groupby(grid, sort=False) if grid else [((), ok)]
        lines.append("grid point: steady distance median / 90 % (mm), lost surface, failed")
        for key, part in groups:
            key = key if isinstance(key, tuple) else (key,)
            point = ", ".join(f"{g}={v}" for g, v in zip(grid, key, strict=True)) or "all"
            total = table
            for g, v in zip(grid, key, strict=True):
                total = total[total[g] == v]
            lost = np.mean(part["surface_losses"] > 0)
            steady = part["steady_distance"] * 1e3
            lines.append(
                f"  {point}: {steady.median():.3f} / {steady.quantile(0.9):.3f}, "
                f"{lost:.0%}, {np.mean(total['error'] != ''):.0%}"
            )
    return "\n".join(lines)
