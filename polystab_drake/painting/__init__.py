"""Painting on top of the controller (docs/painting.md): the paint grid over a part, the
spray's deposit computed from a run's log, and what it is judged by."""

from polystab_drake.painting.coverage import Course, CourseGate, RasterCourse
from polystab_drake.painting.deposition import (
    ComputeThickness,
    Deposit,
    RegionCells,
    SampleWeights,
    SprayModel,
)
from polystab_drake.painting.grid import MakePaintGrid, PaintGrid
from polystab_drake.painting.run import (
    CellSize,
    CoverageFacets,
    LogDeposit,
    MakeCoverageCourse,
    MakeSprayModel,
    ToolAxes,
)
from polystab_drake.painting.spacing import OptimalSpacing, PassProfile, PredictedCV

__all__ = [
    "CellSize",
    "ComputeThickness",
    "Course",
    "CourseGate",
    "CoverageFacets",
    "Deposit",
    "LogDeposit",
    "MakeCoverageCourse",
    "MakePaintGrid",
    "MakeSprayModel",
    "OptimalSpacing",
    "PaintGrid",
    "PassProfile",
    "PredictedCV",
    "RasterCourse",
    "RegionCells",
    "SampleWeights",
    "SprayModel",
    "ToolAxes",
]
