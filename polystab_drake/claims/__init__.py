"""The thesis's claims, checked on the logs of a run of every shipped scenario.

One `Experiment` per row of docs/design.md's "Experiments" table (and the two scenarios we
added beyond the thesis), each with the thesis section and figures it reproduces and the
claims its figures make. A claim is a function of the logs: it measures (through
`polystab_drake.metrics` and the logged signals) and returns what it measured and a verdict
against a criterion stated with the claim. Nothing measured is typed in here: the report
(`polystab_drake.report`) shows what this package computed in the run.

Verdicts: *reproduced* (the criterion holds), *not reproduced* (it does not), *explained*
(the thesis's wording does not hold as stated, for a reason the claim measures too).

The modules: `common` (verdicts, `Claim`, `Experiment`, formats), `thesis` (the thesis's
experiments), `beyond` (ours), `experiments` (the table of them, `CheckExperiment`).
"""

from .common import EXPLAINED, NOT_REPRODUCED, NOT_RUN, REPRODUCED, Claim, Experiment
from .experiments import (
    ARM_SCENARIOS,
    EXPERIMENTS,
    QUICK_DURATIONS,
    TOOL_SCENARIOS,
    CheckExperiment,
)

__all__ = [
    "ARM_SCENARIOS",
    "EXPERIMENTS",
    "EXPLAINED",
    "NOT_REPRODUCED",
    "NOT_RUN",
    "QUICK_DURATIONS",
    "REPRODUCED",
    "TOOL_SCENARIOS",
    "CheckExperiment",
    "Claim",
    "Experiment",
]
