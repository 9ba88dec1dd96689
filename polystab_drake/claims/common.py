"""What every claim module shares: the verdicts, `Claim` and `Experiment`, and the few
formats and measurements the claims print (millimetres, times, torques)."""

from __future__ import annotations

import dataclasses as dc
from collections.abc import Callable

import numpy as np

REPRODUCED = "reproduced"
NOT_REPRODUCED = "not reproduced"
EXPLAINED = "explained"
NOT_RUN = "not run"


@dc.dataclass
class Claim:
    """One claim of the thesis, as measured in a run."""

    experiment: str
    claim: str
    section: str
    criterion: str
    measured: str
    verdict: str
    note: str = ""


@dc.dataclass(frozen=True)
class Experiment:
    """A thesis experiment: its scenarios and the claims of its figures.

    Attributes:
        key: short name (the first scenario's, or the family's).
        title: what it is.
        section: the thesis section.
        figures: the thesis's figure numbers.
        caption: what those figures show (described, not quoted).
        scenarios: the scenarios it runs (runnable names).
        check: logs by scenario name -> the list of `Claim`s.
    """

    key: str
    title: str
    section: str
    figures: str
    caption: str
    scenarios: tuple[str, ...]
    check: Callable[[dict], list[Claim]]


def _Verdict(ok: bool) -> str:
    return REPRODUCED if ok else NOT_REPRODUCED


def _Mm(value: float) -> str:
    return f"{value * 1e3:.3g} mm"


def _When(t: float) -> str:
    return f"{t:.2f} s" if np.isfinite(t) else "never"


def _EffortLimits() -> np.ndarray:
    from polystab_drake.arm import MakeArmPlant
    from polystab_drake.factory import PlantEffortLimits

    return PlantEffortLimits(MakeArmPlant())


def _PeakTorques(log) -> np.ndarray:
    return np.max(np.abs(log.torque), axis=0)


def _Torques(log) -> str:
    return " / ".join(f"{value:.2g}" for value in _PeakTorques(log)) + " N m"
