"""Parameter sweeps and Monte Carlo studies of a scenario, run on Dask (docs/sweeps.md).

A sweep file names a scenario (relative to the sweep file), a grid of field paths to values
(their cartesian product), a number of Monte Carlo `samples` per grid point, a `seed` and
`uncertainty` ranges from which each sample draws a model mismatch::

    scenario: ../plane_friction.yaml
    duration: 6.0
    grid:
      variant: [nominal, robust]          # names under `variants:`
      selection.epsilon: [0.005, 0.01]    # a field path -> values
    variants:                              # YAML merged onto the scenario
      nominal: {}
      robust: {transversal: !PID {kp: 9.0, ki: 12.0, kd: 6.0}}
    samples: 50
    seed: 1
    uncertainty: {mass: 0.2, friction: 0.5}

`LoadSweep` reads and checks it, and builds every run's `Scenario` (so a bad grid value is
an error before anything is submitted); `RunSweep` runs them on a Dask cluster and returns
one row per run. A run's draw depends on (`seed`, sample) only, so every grid point (and
every controller variant) meets the same perturbed arms, and the table does not depend on
the number of workers.
"""

from __future__ import annotations

import dataclasses as dc
import hashlib
import json
import math
import os
import time as wall_clock
from itertools import product
from pathlib import Path

import numpy as np

from polystab_drake import scenarios as schema
from polystab_drake.scenarios import Scenario, ScenarioError, ValidateScenario

SWEEP_METRICS = (
    "final_distance",
    "steady_distance",
    "max_distance_after_settling",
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

UNCERTAINTY_KEYS = ("mass", "com", "friction", "position_noise", "velocity_noise", "delay")
"""The keys of a sweep's `uncertainty` ranges (the fields of `scenarios.Uncertainty`)."""

_SWEEP_KEYS = {
    "scenario",
    "scenario_name",
    "duration",
    "grid",
    "variants",
    "samples",
    "seed",
    "uncertainty",
    "description",
}


@dc.dataclass
class SweepRun:
    """One run of a sweep: its row index, grid values, sample, and the scenario to run."""

    index: int
    grid: dict
    sample: int
    scenario: Scenario
    drawn: dict
    duration: float

    @property
    def key(self) -> str:
        """Identifies the run across restarts (the grid values, the sample, the draw)."""
        text = json.dumps([self.grid, self.sample, self.drawn], sort_keys=True, default=str)
        return hashlib.sha1(text.encode()).hexdigest()[:16]


@dc.dataclass
class Sweep:
    """A loaded, checked sweep (see the module docstring and docs/sweeps.md).

    Attributes:
        scenario: the base scenario.
        grid: field path (or ``variant``) -> values, in file order.
        samples: Monte Carlo draws per grid point.
        seed: the seed every draw derives from.
        uncertainty: key -> (low, high) ranges (``position_noise``, ``velocity_noise``: a
            fixed standard deviation, low = high).
        variants: name -> YAML text merged onto the scenario for grid key ``variant``.
        duration: simulated seconds per run (the scenario's if None).
        where: the sweep file (or "sweep data"), for messages.
        runs: every run, validated.
    """

    scenario: Scenario
    grid: dict = dc.field(default_factory=dict)
    samples: int = 1
    seed: int = 0
    uncertainty: dict = dc.field(default_factory=dict)
    variants: dict = dc.field(default_factory=dict)
    duration: float | None = None
    where: str = "sweep data"
    description: str = ""
    runs: list = dc.field(default_factory=list)


class _Tagged:
    """A YAML value with a tag (``!PID {...}``), kept to be written back for Drake's loader."""

    def __init__(self, tag, value):
        self.tag, self.value = tag, value


def _ReadYaml(text: str, where: str) -> dict:
    import yaml

    class _Loader(yaml.SafeLoader):
        pass

    def construct(loader, suffix, node):
        if isinstance(node, yaml.MappingNode):
            value = loader.construct_mapping(node, deep=True)
        elif isinstance(node, yaml.SequenceNode):
            value = loader.construct_sequence(node, deep=True)
        else:
            value = loader.construct_scalar(node)
        return _Tagged("!" + suffix, value)

    _Loader.add_multi_constructor("!", construct)
    try:
        data = yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as error:
        raise ScenarioError(f"{where}: not valid YAML: {str(error).splitlines()[0]}") from error
    if not isinstance(data, dict):
        raise ScenarioError(f"{where}: a sweep file holds a mapping")
    return data


def _DumpYaml(data) -> str:
    import yaml

    class _Dumper(yaml.SafeDumper):
        pass

    _Dumper.add_representer(
        _Tagged,
        lambda dumper, tagged: (
            dumper.represent_mapping(tagged.tag, tagged.value)
            if isinstance(tagged.value, dict)
            else dumper.represent_scalar(tagged.tag, str(tagged.value))
        ),
    )
    return yaml.dump(data, Dumper=_Dumper, default_flow_style=False)


def LoadSweep(*, filename: str | os.PathLike | None = None, data: str | None = None) -> Sweep:
    """Loads a sweep file (or YAML text), checks it and builds every run's scenario.

    The sweep's `scenario` is relative to the sweep file (to the current folder for `data`);
    every grid point's scenario is built with `dataclasses.replace` along its field path and
    checked with `ValidateScenario`, so a bad value is named before anything runs.

    Raises:
        ScenarioError: naming the sweep file and the key (``grid.transversal.kp``).
    """
    if (filename is None) == (data is None):
        raise ScenarioError("LoadSweep needs a filename or data (one of them)")
    folder = Path(".")
    where = "sweep data"
    if filename is not None:
        path = Path(filename)
        if not path.is_file():
            raise ScenarioError(f"sweep file {filename} does not exist")
        where = str(path)
        folder = path.resolve().parent
        data = path.read_text()
    top = _ReadYaml(data, where)
    unknown = sorted(set(top) - _SWEEP_KEYS)
    if unknown:
        raise ScenarioError(
            f"{where}: unknown key {unknown[0]!r} (a sweep has {', '.join(sorted(_SWEEP_KEYS))})"
        )
    if "scenario" not in top:
        raise ScenarioError(f"{where}: scenario: missing (the scenario file to sweep)")
    scenario_path = Path(str(top["scenario"]))
    if not scenario_path.is_absolute():
        scenario_path = folder / scenario_path
    if not scenario_path.is_file():
        raise ScenarioError(f"{where}: scenario: {scenario_path} does not exist")
    base = schema.LoadScenario(filename=scenario_path, scenario_name=top.get("scenario_name"))
    duration = top.get("duration")
    if duration is not None:
        duration = _Number(where, "duration", duration, positive=True)
    sweep = Sweep(
        scenario=base,
        samples=_Count(where, "samples", top.get("samples", 1)),
        seed=_Count(where, "seed", top.get("seed", 0), minimum=0),
        duration=duration,
        where=where,
        description=str(top.get("description", "")),
    )
    variants = top.get("variants") or {}
    if not isinstance(variants, dict):
        raise ScenarioError(f"{where}: variants: must map names to scenario overrides")
    sweep.variants = {
        str(name): (_DumpYaml(value) if value else "") for name, value in variants.items()
    }
    grid = top.get("grid") or {}
    if not isinstance(grid, dict):
        raise ScenarioError(f"{where}: grid: must map field paths to lists of values")
    for key, values in grid.items():
        if not isinstance(values, list) or not values:
            raise ScenarioError(f"{where}: grid.{key}: must be a non-empty list of values")
        if key == "variant":
            missing = [v for v in values if str(v) not in sweep.variants]
            if missing:
                raise ScenarioError(
                    f"{where}: grid.variant: {missing[0]!r} is not under variants: "
                    f"({', '.join(sweep.variants) or 'none'})"
                )
        else:
            _CheckFieldPath(where, base, key)
        sweep.grid[str(key)] = values
    if "variant" not in sweep.grid and sweep.variants:
        raise ScenarioError(f"{where}: variants: listed but grid has no 'variant' key")
    sweep.uncertainty = _Ranges(where, top.get("uncertainty") or {}, base)
    sweep.runs = SweepRuns(sweep)
    return sweep


def Shortened(sweep: Sweep, duration: float | None = None, samples: int | None = None) -> Sweep:
    """`sweep` with shorter runs and fewer draws (notebooks under test, quick looks); the
    first `samples` draws are the full sweep's."""
    shorter = dc.replace(
        sweep,
        duration=sweep.duration if duration is None else float(duration),
        samples=sweep.samples if samples is None else min(int(samples), sweep.samples),
    )
    shorter.runs = SweepRuns(shorter)
    return shorter


def _Number(where, key, value, *, positive=False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ScenarioError(f"{where}: {key}: must be a number, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or (positive and not value > 0):
        raise ScenarioError(f"{where}: {key}: must be finite and positive, got {value}")
    return value


def _Count(where, key, value, minimum=1) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise ScenarioError(f"{where}: {key}: must be an integer >= {minimum}, got {value!r}")
    return value


def _CheckFieldPath(where: str, scenario: Scenario, path: str) -> None:
    target = scenario
    for part in path.split("."):
        if not dc.is_dataclass(target) or part not in {f.name for f in dc.fields(target)}:
            fields = (
                ", ".join(f.name for f in dc.fields(target)) if dc.is_dataclass(target) else ""
            )
            raise ScenarioError(
                f"{where}: grid.{path}: {type(target).__name__} has no field {part!r}"
                + (f" ({fields})" if fields else "")
            )
        target = getattr(target, part)


def _Replace(obj, parts: list[str], value):
    """`obj` with the field at the path `parts` set to `value` (dataclasses.replace down
    the path)."""
    if not parts:
        return value
    return dc.replace(obj, **{parts[0]: _Replace(getattr(obj, parts[0]), parts[1:], value)})


def _Ranges(where: str, ranges: dict, scenario: Scenario) -> dict:
    if not isinstance(ranges, dict):
        raise ScenarioError(f"{where}: uncertainty: must map keys to ranges")
    result = {}
    for key, value in ranges.items():
        if key not in UNCERTAINTY_KEYS:
            raise ScenarioError(
                f"{where}: uncertainty.{key}: unknown (use {', '.join(UNCERTAINTY_KEYS)})"
            )
        name = f"uncertainty.{key}"
        if key in ("position_noise", "velocity_noise"):
            std = _Number(where, name, value)
            if std < 0:
                raise ScenarioError(f"{where}: {name}: must be >= 0, got {std}")
            result[key] = (std, std)
            continue
        if isinstance(value, list):
            if len(value) != 2:
                raise ScenarioError(f"{where}: {name}: a range is [low, high], got {value}")
            low, high = (_Number(where, name, v) for v in value)
        else:
            half = _Number(where, name, value)
            if half < 0:
                raise ScenarioError(f"{where}: {name}: must be >= 0, got {half}")
            low, high = (0.0, half) if key == "delay" else (-half, half)
        if not low <= high:
            raise ScenarioError(f"{where}: {name}: needs low <= high, got [{low}, {high}]")
        if key in ("mass", "friction") and not low > -1:
            raise ScenarioError(f"{where}: {name}: relative errors must be > -1, got {low}")
        if key == "delay" and low < 0:
            raise ScenarioError(f"{where}: {name}: must be >= 0, got {low}")
        if key == "friction" and scenario.friction is None and (low, high) != (0.0, 0.0):
            raise ScenarioError(f"{where}: {name}: the scenario has no friction")
        result[key] = (low, high)
    return result


def DrawUncertainty(sweep: Sweep, sample: int, num_links: int):
    """(Uncertainty, drawn columns) of one Monte Carlo sample: uniform draws from the sweep's
    ranges, from a generator seeded by (seed, sample) only."""
    ranges = sweep.uncertainty
    if not ranges:
        return sweep.scenario.uncertainty, {}
    rng = np.random.default_rng([sweep.seed, sample])
    # Always draw every key in the same order, so adding a range keeps the others' draws.
    mass = rng.uniform(*ranges.get("mass", (0.0, 0.0)), size=num_links)
    com = rng.uniform(*ranges.get("com", (0.0, 0.0)), size=(num_links, 3))
    friction = rng.uniform(*ranges.get("friction", (0.0, 0.0)), size=num_links)
    delay = float(rng.uniform(*ranges.get("delay", (0.0, 0.0))))
    noise_seed = int(rng.integers(2**31))
    uncertainty = schema.Uncertainty(
        mass=mass.tolist(),
        com=com.tolist(),
        friction=friction.tolist(),
        position_noise=ranges.get("position_noise", (0.0, 0.0))[0],
        velocity_noise=ranges.get("velocity_noise", (0.0, 0.0))[0],
        noise_seed=noise_seed,
        delay=delay,
    )
    drawn = {}
    if "mass" in ranges:
        drawn.update({f"mass[{k}]": float(m) for k, m in enumerate(mass)})
    if "com" in ranges:
        for k, offset in enumerate(com):
            for axis, c in zip("xyz", offset, strict=True):
                drawn[f"com[{k}].{axis}"] = float(c)
    if "friction" in ranges:
        drawn.update({f"friction[{k}]": float(f) for k, f in enumerate(friction)})
    if "delay" in ranges:
        drawn["delay"] = delay
    if uncertainty.position_noise > 0 or uncertainty.velocity_noise > 0:
        drawn["noise_seed"] = noise_seed
    return uncertainty, drawn


def SweepRuns(sweep: Sweep) -> list[SweepRun]:
    """Every run of `sweep`, grid point major, sample minor; each scenario validated."""
    from pydrake.common.yaml import yaml_load_typed

    keys = list(sweep.grid)
    num_links = len(sweep.scenario.initial_positions)
    draws = [DrawUncertainty(sweep, sample, num_links) for sample in range(sweep.samples)]
    runs = []
    for values in product(*(sweep.grid[key] for key in keys)):
        point = dict(zip(keys, values, strict=True))
        scenario = sweep.scenario
        if "variant" in point:
            override = sweep.variants[str(point["variant"])]
            if override:
                try:
                    scenario = yaml_load_typed(schema=Scenario, data=override, defaults=scenario)
                except (RuntimeError, ValueError, TypeError) as error:
                    raise ScenarioError(
                        f"{sweep.where}: variants.{point['variant']}: {str(error).splitlines()[0]}"
                    ) from error
        for key, value in point.items():
            if key != "variant":
                scenario = _Replace(scenario, key.split("."), value)
        where = f"{sweep.where}: grid point {point}"
        ValidateScenario(scenario, where=where)
        for sample, (uncertainty, drawn) in enumerate(draws):
            run_scenario = dc.replace(scenario, uncertainty=uncertainty)
            if sample == 0 and uncertainty is not scenario.uncertainty:
                ValidateScenario(run_scenario, where=where)
            duration = sweep.duration if sweep.duration is not None else scenario.duration
            runs.append(SweepRun(len(runs), point, sample, run_scenario, drawn, duration))
    return runs


# --- one run (on a worker) ----------------------------------------------------------------------
def RunSweepRow(run: SweepRun) -> dict:
    """Simulates one run and returns its row; an error becomes the row's `error` (its type
    and first line) with NaN metrics. Runs in a Dask worker (or anywhere)."""
    from polystab_drake.metrics import RunMetrics
    from polystab_drake.simulation import simulate

    row = {"run": run.index, "run_key": run.key, **run.grid, "sample": run.sample, **run.drawn}
    row.update({name: math.nan for name in SWEEP_METRICS})
    start = wall_clock.perf_counter()
    try:
        log = simulate(run.scenario, duration=run.duration)
        distance = None
        if "measured_state" in log.signals:
            distance = TrueDistances(log)
        row.update(RunMetrics(log, distance, epsilon=run.scenario.selection.epsilon))
        row["error"] = ""
    except Exception as error:  # every failure is a row: the sweep goes on
        text = str(error).strip()
        row["error"] = f"{type(error).__name__}: {text.splitlines()[0] if text else ''}"
    row["wall_time"] = wall_clock.perf_counter() - start
    return row


_ARM_KINEMATICS: list = []


def TrueDistances(log) -> np.ndarray:
    """The true end-effector's distance to the surface per sample, from the logged plant
    state (with measurement noise or delay, the log's end-effector is what the controller
    saw). The links' masses do not change the kinematics: the nominal arm serves."""
    from polystab_drake.arm import END_EFFECTOR_FRAME, MakeArmPlant
    from polystab_drake.factory import TaskFrameTransform

    if not _ARM_KINEMATICS:
        plant = MakeArmPlant()
        _ARM_KINEMATICS.append((plant, plant.CreateDefaultContext()))
    plant, context = _ARM_KINEMATICS[0]
    frame = plant.GetFrameByName(END_EFFECTOR_FRAME)
    X_TW = TaskFrameTransform(log.scenario).inverse()
    points = np.empty((len(log.time), 3))
    for k, q in enumerate(log.q):
        plant.SetPositions(context, q)
        points[k] = plant.CalcPointsPositions(context, frame, np.zeros(3), plant.world_frame())[
            :, 0
        ]
    points = (X_TW.rotation().matrix() @ points.T).T + X_TW.translation()
    return np.asarray(log.polytope.distance_to_surface(points))


# --- the sweep on Dask ----------------------------------------------------------------------
def RunSweep(
    sweep: Sweep,
    workers: int | None = None,
    scheduler: str | None = None,
    output: str | os.PathLike | None = None,
    progress: bool = True,
):
    """Runs every run of `sweep` on Dask and returns the table (a pandas DataFrame, one row
    per run, sorted by `run`).

    Args:
        sweep: from `LoadSweep`.
        workers: worker processes of the local cluster (default: one per core); ignored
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
    done = _ReadDone(output, runs)
    todo = [run for run in runs if run.key not in set(done.get("run_key", []))]
    rows = done.to_dict("records") if len(done) else []
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=len(runs), initial=len(rows), desc="sweep", unit="run")
    last_write = wall_clock.monotonic()
    try:
        if todo:
            with _DaskClient(workers, scheduler) as client:
                from distributed import as_completed

                futures = client.map(RunSweepRow, todo, pure=False)
                by_future = dict(zip(futures, todo, strict=True))
                for future in as_completed(futures):
                    try:
                        row = future.result()
                    except Exception as error:  # the worker died (KilledWorker, ...)
                        run = by_future[future]
                        row = {"run": run.index, "run_key": run.key, **run.grid}
                        row.update(sample=run.sample, **run.drawn, wall_time=math.nan)
                        row.update({name: math.nan for name in SWEEP_METRICS})
                        row["error"] = f"{type(error).__name__}: {str(error).splitlines()[0]}"
                    rows.append(row)
                    if bar is not None:
                        bar.update(1)
                    if output is not None and wall_clock.monotonic() - last_write > 1.0:
                        _Write(_Table(rows, sweep), output)
                        last_write = wall_clock.monotonic()
    finally:
        if bar is not None:
            bar.close()
        if output is not None and rows:
            _Write(_Table(rows, sweep), output)
    return _Table(rows, sweep) if rows else pd.DataFrame()


class _DaskClient:
    """A `distributed.Client` on `scheduler`, or on a LocalCluster it starts and stops."""

    def __init__(self, workers, scheduler):
        self.workers, self.scheduler = workers, scheduler
        self.cluster = self.client = None

    def __enter__(self):
        import logging

        from distributed import Client, LocalCluster

        if self.scheduler is not None:
            self.client = Client(self.scheduler)
            return self.client
        workers = self.workers or os.cpu_count() or 1
        self.cluster = LocalCluster(
            n_workers=int(workers),
            threads_per_worker=1,
            processes=True,
            dashboard_address=":0",  # any free port: several sweeps may run at once
            silence_logs=logging.ERROR,
        )
        self.client = Client(self.cluster)
        return self.client

    def __exit__(self, *exc):
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()
        return False


def _Table(rows: list[dict], sweep: Sweep):
    import pandas as pd

    table = pd.DataFrame(rows).sort_values("run", kind="stable").reset_index(drop=True)
    first = ["run", "run_key", *sweep.grid, "sample"]
    rest = [c for c in table.columns if c not in first]
    table = table[[c for c in first if c in table.columns] + rest]
    table["error"] = table["error"].fillna("").astype(str)
    return table


def _ReadDone(output, runs):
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


def _Write(table, output) -> None:
    output = Path(output)
    temporary = output.with_name(f".{output.name}.partial")
    table.to_parquet(temporary, index=False)
    os.replace(temporary, output)


# --- figures -------------------------------------------------------------------------------------
DEFAULT_PLOT_METRICS = (
    "steady_distance",
    "max_distance_after_settling",
    "corner_excursion",
    "plane_overshoot",
    "peak_torque",
)


def PlotSweep(table, x=None, y=None, path=None, compare=None):
    """The sweep's figure: each metric `y` against each grid field `x` (the median over the
    other grid fields and the samples, with the 10-90 % band under Monte Carlo; one line per
    value of `compare`), and, under Monte Carlo, each
    metric's distribution (CDF), one curve per value of `compare` side by side.

    Args:
        table: `RunSweep`'s table.
        x: a grid column or a list of them (default: every grid column that varies).
        y: a metric column or a list of them (default: those of `DEFAULT_PLOT_METRICS` that
            are defined, plus surface_losses and switches when they vary).
        path: write the figure here too (PNG, PDF, ...).
        compare: the column whose values are compared (default: ``variant`` if present).

    Returns:
        The matplotlib figure.
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ok = table[table["error"] == ""] if "error" in table.columns else table
    grid = _GridColumns(table)
    if compare is None and "variant" in table.columns:
        compare = "variant"
    xs = [x] if isinstance(x, str) else list(x) if x is not None else None
    if xs is None:
        xs = [c for c in grid if c != compare and table[c].nunique() > 1]
    ys = [y] if isinstance(y, str) else list(y) if y is not None else None
    if ys is None:
        ys = [m for m in DEFAULT_PLOT_METRICS if m in ok and ok[m].notna().any()]
        ys += [m for m in ("surface_losses", "switches") if m in ok and ok[m].nunique() > 1]
    monte_carlo = "sample" in table.columns and table["sample"].nunique() > 1
    columns = len(xs) + (1 if monte_carlo else 0)
    columns = max(columns, 1)
    fig, axes = plt.subplots(
        len(ys), columns, figsize=(4.2 * columns, 3.0 * len(ys)), squeeze=False
    )
    groups = [(None, ok)] if compare is None else list(ok.groupby(compare, sort=False))
    for row, metric in enumerate(ys):
        for col, field in enumerate(xs):
            ax = axes[row][col]
            for label, part in groups:
                stats = part.groupby(field)[metric].quantile([0.1, 0.5, 0.9]).unstack()
                keys = list(stats.index)
                positions = keys if _Numeric(keys) else list(range(len(keys)))
                ax.plot(positions, stats[0.5], "o-", label=str(label) if label else None)
                if monte_carlo:
                    ax.fill_between(positions, stats[0.1], stats[0.9], alpha=0.2)
                if not _Numeric(keys):
                    ax.set_xticks(positions, [str(k) for k in keys])
            ax.set_xlabel(field)
            ax.set_ylabel(metric)
            if compare is not None:
                ax.legend(fontsize="small")
        if monte_carlo:
            ax = axes[row][columns - 1]
            for label, part in groups:
                values = np.sort(part[metric].dropna().to_numpy())
                if len(values):
                    fraction = np.arange(1, len(values) + 1) / len(values)
                    ax.step(values, fraction, where="post", label=str(label) if label else None)
            ax.set_xlabel(metric)
            ax.set_ylabel("fraction of runs <=")
            ax.set_title(f"CDF over {table['sample'].nunique()} draws", fontsize="small")
            if compare is not None:
                ax.legend(fontsize="small")
    fig.tight_layout()
    if path is not None:
        fig.savefig(path)
    return fig


def _GridColumns(table) -> list[str]:
    columns = list(table.columns)
    if "run_key" in columns and "sample" in columns:
        return columns[columns.index("run_key") + 1 : columns.index("sample")]
    return []


def _Numeric(values) -> bool:
    return all(isinstance(v, (int, float, np.integer, np.floating)) for v in values)


def SummarizeSweep(table) -> str:
    """A few lines on a sweep's table: runs, failures, and per grid point (and variant) the
    median and 90th percentile of the steady distance, the fraction that lost the surface."""
    lines = [f"runs            {len(table)}"]
    failed = table[table["error"] != ""]
    lines.append(f"failed          {len(failed)}")
    for message, count in failed["error"].value_counts().head(3).items():
        lines.append(f"  {count} x {message[:100]}")
    grid = _GridColumns(table)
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
