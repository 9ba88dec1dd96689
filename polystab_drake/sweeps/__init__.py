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
an error before anything is submitted); `RunSweep` runs them on a Dask cluster (or, with
``workers=0``, here) and returns one row per run. A run's draw depends on (`seed`, sample)
only, so every grid point (and every controller variant) meets the same perturbed arms, and
the table does not depend on the number of workers.

The modules, in the order a sweep goes through them: `fields` (grid paths and values
checked against the schema), `uncertainty` (the ranges and the draws), `loading` (the file
and its runs), `running` (one run's row, the runs on Dask), `tables` (the table, its
parquet file, the summary) and `figures` (`PlotSweep`).
"""

from polystab_drake.metrics import TrueDistances

from .figures import DEFAULT_PLOT_METRICS, PlotSweep
from .loading import LoadSweep, Shortened, Sweep, SweepRun, SweepRuns
from .running import UNGUARDED_SCRIPT, RunSweep, RunSweepRow
from .tables import SWEEP_METRICS, SummarizeSweep, SweepTable
from .uncertainty import UNCERTAINTY_KEYS, ArmLinkCount, DrawUncertainty

__all__ = [
    "DEFAULT_PLOT_METRICS",
    "SWEEP_METRICS",
    "UNCERTAINTY_KEYS",
    "UNGUARDED_SCRIPT",
    "ArmLinkCount",
    "DrawUncertainty",
    "LoadSweep",
    "PlotSweep",
    "RunSweep",
    "RunSweepRow",
    "Shortened",
    "SummarizeSweep",
    "Sweep",
    "SweepRun",
    "SweepRuns",
    "SweepTable",
    "TrueDistances",
]
