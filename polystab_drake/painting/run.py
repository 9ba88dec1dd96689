"""The deposit of a logged run: the schema's `Spray` turned into numbers, and the tool's
pose read from the log (the tool point from `end_effector_state`; the axis from the
`tool_axis` signal when the tool axis is held, else the selected facet's inward normal)."""

from __future__ import annotations

import numpy as np

from polystab_drake.painting import _kernels
from polystab_drake.painting.deposition import (
    ComputeThickness,
    Deposit,
    RegionCells,
    SampleWeights,
    SprayModel,
)
from polystab_drake.painting.grid import MakePaintGrid
from polystab_drake.scenarios import Beta, Gaussian, Scenario, Spray


def MakeSprayModel(spray: Spray) -> SprayModel:
    """The numbers of a `Spray` config."""
    footprint = spray.footprint
    if isinstance(footprint, Gaussian):
        kind, scale, shape = _kernels.GAUSSIAN, footprint.sigma, 0.0
    elif isinstance(footprint, Beta):
        kind, scale, shape = _kernels.BETA, footprint.radius, footprint.beta
    else:
        raise TypeError(f"unknown footprint {type(footprint).__name__}")
    return SprayModel(kind, float(scale), float(shape), float(spray.flow), float(spray.distance))


def CellSize(spray: Spray) -> float:
    """The paint grid's cell edge (m): `cell_size`, else a tenth of the footprint's radius
    (a quarter of a Gaussian's sigma)."""
    if spray.cell_size is not None:
        return float(spray.cell_size)
    footprint = spray.footprint
    return float(footprint.sigma / 4 if isinstance(footprint, Gaussian) else footprint.radius / 10)


def Standoff(scenario: Scenario) -> float:
    """The scenario's standoff (m; 0 when it has none)."""
    return float(getattr(scenario, "standoff", 0.0) or 0.0)


def ToolAxes(log) -> np.ndarray:
    """(K, 3) the spray's axis at each sample (task frame, pointing at the part)."""
    if log.tool_axis is not None:
        return np.asarray(log.tool_axis, dtype=float)
    return -log.polytope.normals[np.asarray(log.facet, dtype=int)]


def LogDeposit(log, region_facets=None, border: float | None = None) -> Deposit | None:
    """The paint of `log`'s run (None if its scenario has no spray).

    `region_facets` (default: the facets selected while the gun was open) and `border` (m;
    default the footprint's radius) set the interior the statistics are over."""
    scenario = log.resolved_scenario or log.scenario
    spray = scenario.spray
    if spray is None:
        return None
    model = MakeSprayModel(spray)
    grid = MakePaintGrid(log.polytope, CellSize(spray))
    seconds = SampleWeights(log.time, spray.start_time, spray.end_time)
    facets = np.asarray(log.facet, dtype=int)
    thickness = ComputeThickness(
        grid, log.polytope, model, log.end_effector, ToolAxes(log), facets, seconds,
        model.reference_distance - Standoff(scenario),
    )  # fmt: skip
    if region_facets is None:
        region_facets = np.unique(facets[seconds > 0])
    region_facets = np.asarray(region_facets, dtype=int)
    if border is None:
        border = model.support
    return Deposit(
        grid=grid,
        thickness=thickness,
        sprayed_volume=float(model.flow * np.sum(seconds)),
        region=RegionCells(log.polytope, grid, region_facets, border),
        region_facets=region_facets,
    )
