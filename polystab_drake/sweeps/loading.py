"""A sweep file read and checked, and every run's scenario built (`LoadSweep`, `SweepRuns`).

Everything a run needs is built and validated here, so a bad grid value is an error that
names its key before anything is submitted.
"""

from __future__ import annotations

import dataclasses as dc
import hashlib
import json
import os
from itertools import product
from pathlib import Path

from polystab_drake import scenarios as schema
from polystab_drake.scenarios import Scenario, ScenarioError, ValidateScenario

from .fields import CheckCount, CheckNumber, FieldType, GridValue, ReplaceField
from .uncertainty import ArmKey, ArmLinkCount, CheckRanges, DrawUncertainty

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
    """A loaded, checked sweep (docs/sweeps.md).

    Attributes:
        scenario: the base scenario.
        grid: field path (or ``variant``) -> values, in file order, each read by its
            field's type.
        samples: Monte Carlo draws per grid point.
        seed: the seed every draw derives from.
        uncertainty: key -> (low, high) ranges (``position_noise``, ``velocity_noise``: a
            fixed standard deviation, low = high).
        variants: name -> YAML text merged onto the scenario for grid key ``variant``.
        duration: simulated seconds per run (the scenario's if None).
        where: the sweep file (or "sweep data"), for messages.
        runs: every run, validated.
        link_counts: `ArmLinkCount` by `ArmKey`, each arm of the sweep counted once.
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
    link_counts: dict = dc.field(default_factory=dict, repr=False, compare=False)


class _Tagged:
    """A YAML value with a tag (``!PID {...}``), kept to be written back for Drake's loader."""

    def __init__(self, tag, value):
        self.tag, self.value = tag, value


def _ReadYaml(text: str, where: str) -> dict:
    import yaml

    class _Loader(yaml.SafeLoader):
        pass

    def Construct(loader, suffix, node):
        if isinstance(node, yaml.MappingNode):
            value = loader.construct_mapping(node, deep=True)
        elif isinstance(node, yaml.SequenceNode):
            value = loader.construct_sequence(node, deep=True)
        else:
            value = loader.construct_scalar(node)
        return _Tagged("!" + suffix, value)

    _Loader.add_multi_constructor("!", Construct)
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
    each grid value is read by the type of the field its path names (``1.0e6``, a string to
    YAML 1.1, is a float for a float field); every grid point's scenario is built with
    `dataclasses.replace` along its field path and checked with `ValidateScenario`, so a bad
    value is named before anything runs.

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
        duration = CheckNumber(where, "duration", duration, positive=True)
    sweep = Sweep(
        scenario=base,
        samples=CheckCount(where, "samples", top.get("samples", 1)),
        seed=CheckCount(where, "seed", top.get("seed", 0), minimum=0),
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
            hint = FieldType(where, base, key)
            values = [GridValue(where, key, value, hint) for value in values]
        sweep.grid[str(key)] = values
    if "variant" not in sweep.grid and sweep.variants:
        raise ScenarioError(f"{where}: variants: listed but grid has no 'variant' key")
    sweep.uncertainty = CheckRanges(where, top.get("uncertainty") or {}, base)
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


def _LinkCount(sweep: Sweep, scenario: Scenario) -> int:
    """`ArmLinkCount` of `scenario`'s arm, counted once per arm (``sweep.link_counts``)."""
    key = ArmKey(scenario)
    if key not in sweep.link_counts:
        sweep.link_counts[key] = ArmLinkCount(scenario)
    return sweep.link_counts[key]


def SweepRuns(sweep: Sweep) -> list[SweepRun]:
    """Every run of `sweep`, grid point major, sample minor; each scenario validated."""
    from pydrake.common.yaml import yaml_load_typed

    keys = list(sweep.grid)
    draws = {}  # the draws by the arm's number of links (a variant may change the arm)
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
                scenario = ReplaceField(scenario, key.split("."), value)
        where = f"{sweep.where}: grid point {point}"
        ValidateScenario(scenario, where=where)
        num_links = _LinkCount(sweep, scenario) if sweep.uncertainty else 0
        if num_links not in draws:
            draws[num_links] = [
                DrawUncertainty(sweep, sample, num_links) for sample in range(sweep.samples)
            ]
        for sample, (uncertainty, drawn) in enumerate(draws[num_links]):
            run_scenario = scenario
            if sweep.uncertainty:  # else the grid point's own (a variant's) uncertainty
                run_scenario = dc.replace(scenario, uncertainty=uncertainty)
                if sample == 0:
                    ValidateScenario(run_scenario, where=where)
            duration = sweep.duration if sweep.duration is not None else scenario.duration
            runs.append(SweepRun(len(runs), point, sample, run_scenario, drawn, duration))
    return runs
