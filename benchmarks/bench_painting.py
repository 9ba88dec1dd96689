"""What computing the paint of a run costs (docs/painting.md).

    python benchmarks/bench_painting.py

A 60 s run logged at 10 ms (6 000 samples) spraying a cap of the 12 000-facet sphere of
radius 5 cm (the UR5's part) along a spiral at 2 cm/s, the tool axis the inward normal at the
surface point, a beta footprint of radius 1 cm at 5 cm; and the cube's top face (0.1 m) in a
raster at 5 cm/s with the same footprint. Times: the paint grid, the deposit (after its
compilation), and the whole `LogDeposit`-equivalent pass.
"""

from __future__ import annotations

import time

import numpy as np

from polystab_drake.geometry import Polytope
from polystab_drake.painting import (
    ComputeThickness,
    MakePaintGrid,
    RegionCells,
    SprayModel,
    _kernels,
)


def _Time(function, repeats: int = 3):
    """The median CPU seconds of `function` (this process's: the machine is shared, and its
    wall clock counts the other processes) after a first call (compiling, or loading from
    numba's cache), and its result."""
    function()
    samples = []
    for _ in range(repeats):
        start = time.process_time()
        result = function()
        samples.append(time.process_time() - start)
    return float(np.median(samples)), result


def SphereCap() -> None:
    center, radius = np.array([0.15, 0.15, 0.15]), 0.05
    polytope = Polytope.sphere(center, radius, 12000)
    spray = SprayModel(_kernels.BETA, 0.01, 2.0, 1e-6, 0.05)
    time_s = np.arange(6000) * 0.01
    # A spiral over the cap within 60 degrees of +z, at about 2 cm/s along the surface.
    polar = np.deg2rad(60) * np.sqrt(time_s / time_s[-1])
    azimuth = np.sqrt(time_s / time_s[-1]) * 2 * np.pi * 10
    normal = np.stack(
        [np.sin(polar) * np.cos(azimuth), np.sin(polar) * np.sin(azimuth), np.cos(polar)], 1
    )
    points = center + radius * normal
    facets = np.array([polytope.nearest_facet(p)[0] for p in points])
    seconds = np.full(len(time_s), 0.01)

    def Grid():
        return MakePaintGrid(polytope, 0.001)

    grid_time, grid = _Time(Grid)

    def Thickness():
        return ComputeThickness(grid, polytope, spray, points, -normal, facets, seconds, 0.05)

    deposit_time, thickness = _Time(Thickness)
    region = RegionCells(polytope, grid, np.unique(facets), 0.0)
    print(
        f"| sphere cap, 12 000 facets | {grid.num_cells} | {grid_time:.3f} | "
        f"{deposit_time:.3f} | {grid_time + deposit_time:.3f} |"
    )
    landed = float(np.sum(thickness * grid.areas))
    print(f"  (deposited {landed:.4e} m^3 of {spray.flow * 60:.4e}; region cells {region.sum()})")


def CubeTop() -> None:
    polytope = Polytope.box(np.zeros(3), np.full(3, 0.1))
    top = int(np.argmax(polytope.normals[:, 2]))
    spray = SprayModel(_kernels.BETA, 0.01, 2.0, 1e-6, 0.05)
    time_s = np.arange(6000) * 0.01
    # A boustrophedon of 1.4 cm passes at 5 cm/s, repeated until 60 s.
    distance = (0.05 * time_s) % (8 * 0.1)
    row = (distance // 0.1).astype(int)
    along = distance - 0.1 * row
    x = np.where(row % 2 == 0, along, 0.1 - along)
    points = np.stack([x, 0.0 + 0.014 * row, np.full_like(x, 0.1)], 1)
    axes = np.tile([0.0, 0.0, -1.0], (len(time_s), 1))
    seconds = np.full(len(time_s), 0.01)
    grid_time, grid = _Time(lambda: MakePaintGrid(polytope, 0.001))
    deposit_time, _ = _Time(
        lambda: ComputeThickness(
            grid, polytope, spray, points, axes, np.full(len(time_s), top), seconds, 0.05
        )
    )
    print(
        f"| cube, 6 facets | {grid.num_cells} | {grid_time:.3f} | {deposit_time:.3f} | "
        f"{grid_time + deposit_time:.3f} |"
    )


if __name__ == "__main__":
    print("| part | cells | grid (s) | deposit (s) | total (s) |")
    print("|---|---|---|---|---|")
    SphereCap()
    CubeTop()
