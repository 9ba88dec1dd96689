"""Painting on top of the controller (docs/painting.md): the paint grid over a part, the
spray's deposit computed from a run's log, and what it is judged by."""

from polystab_drake.painting.deposition import (
    ComputeThickness,
    Deposit,
    RegionCells,
    SampleWeights,
    SprayModel,
)
from polystab_drake.painting.grid import MakePaintGrid, PaintGrid
from polystab_drake.painting.run import CellSize, LogDeposit, MakeSprayModel, ToolAxes
from polystab_drake.painting.spacing import OptimalSpacing, PassProfile, PredictedCV

__all__ = [
    "CellSize",
    "ComputeThickness",
    "Deposit",
    "LogDeposit",
    "MakePaintGrid",
    "MakeSprayModel",
    "OptimalSpacing",
    "PaintGrid",
    "PassProfile",
    "PredictedCV",
    "RegionCells",
    "SampleWeights",
    "SprayModel",
    "ToolAxes",
]
