"""The paint a run leaves: the spray's deposit summed over the logged tool poses onto the
part's paint grid, and what it is judged by (coverage, uniformity, overspray).

The model (docs/painting.md; Conner et al., "Paint deposition modeling for trajectory
planning on automotive surfaces", IEEE T-ASE 2(4), 2005): the footprint f is the deposit
rate per unit flow on a plane normal to the tool axis at the reference distance h0 from the
nozzle. A cell at p, of outward normal n, seen from the nozzle c along the axis u at
d = p - c, h = d . u, receives

    thickness rate = flow f(rho) (h0 / h)^2 cos(gamma) / cos(alpha),
    rho = h0 |d - h u| / h,  cos(gamma) = -n . d / |d|,  cos(alpha) = h / |d|,

the paint of the spray cone's solid angle spread over the cell (rho the footprint radius on
the reference plane of the ray through p; cos(gamma) the incidence on the cell; 1 /
cos(alpha) the reference plane's own obliquity, which Conner's planar form drops: within a
footprint of radius R at h0 it is below 1 + R^2 / (2 h0^2)). A cell facing away from the
nozzle gets nothing; on a convex part every cell facing it is in its line of sight.
"""

from __future__ import annotations

import dataclasses as dc
import math

import numpy as np

from polystab_drake.geometry import Polytope
from polystab_drake.painting import _kernels
from polystab_drake.painting.grid import PaintGrid

MAX_VOXELS = 2_000_000
"""The largest cell index the deposition builds (the voxel grows to stay below it)."""


@dc.dataclass(frozen=True)
class SprayModel:
    """A spray's footprint and flow, as numbers (the schema's `Spray`, resolved)."""

    kind: int  # _kernels.GAUSSIAN or _kernels.BETA
    scale: float  # sigma or R (m)
    shape: float  # beta (unused for a Gaussian)
    flow: float  # m^3/s
    reference_distance: float  # h0 (m)

    @property
    def support(self) -> float:
        """The footprint's radius on the reference plane (m): R, or 4 sigma."""
        return self.scale * (_kernels.GAUSSIAN_SUPPORT if self.kind == _kernels.GAUSSIAN else 1)

    def Footprint(self, radius: np.ndarray) -> np.ndarray:
        """f(r) (1/m^2), for an array of radii on the reference plane."""
        return np.array(
            [_kernels.FootprintValue(self.kind, self.scale, self.shape, float(r)) for r in
             np.ravel(radius)]
        ).reshape(np.shape(radius))  # fmt: skip


def _Voxels(centers: np.ndarray, voxel: float):
    """The cells sorted by voxel of edge `voxel`: (order, starts, origin, voxel, dims)."""
    origin = centers.min(axis=0) - 1e-9
    extent = centers.max(axis=0) - origin
    while True:
        dims = np.maximum(1, np.ceil(extent / voxel + 1e-9)).astype(np.int64)
        if np.prod(dims) <= MAX_VOXELS:
            break
        voxel *= 1.5
    index = np.minimum(((centers - origin) / voxel).astype(np.int64), dims - 1)
    linear = (index[:, 0] * dims[1] + index[:, 1]) * dims[2] + index[:, 2]
    order = np.argsort(linear, kind="stable")
    starts = np.searchsorted(linear[order], np.arange(np.prod(dims) + 1))
    return order.astype(np.int64), starts.astype(np.int64), origin, float(voxel), dims


def SampleWeights(time: np.ndarray, start_time: float, end_time: float) -> np.ndarray:
    """(K,) the seconds of spray each log sample stands for: the half-intervals to its
    neighbours (trapezoidal), clipped to the gun's [start_time, end_time]."""
    time = np.asarray(time, dtype=float)
    if len(time) < 2:
        return np.zeros(len(time))
    middle = 0.5 * (time[1:] + time[:-1])
    left = np.concatenate([[time[0]], middle])
    right = np.concatenate([middle, [time[-1]]])
    return np.clip(np.minimum(right, end_time) - np.maximum(left, start_time), 0.0, None)


def ComputeThickness(
    grid: PaintGrid,
    polytope: Polytope,
    spray: SprayModel,
    tool_points: np.ndarray,
    axes: np.ndarray,
    facets: np.ndarray,
    seconds: np.ndarray,
    nozzle_behind: float,
) -> np.ndarray:
    """(C,) the thickness (m) on each cell of `grid`.

    Sample k sprays for seconds[k] from the nozzle `nozzle_behind` (m) behind tool_points[k]
    along axes[k] (unit, pointing at the part), aimed at the plane of facets[k] (the
    selected facet: where the cells to visit are looked for).
    """
    axes = np.asarray(axes, dtype=float)
    axes = axes / np.linalg.norm(axes, axis=1, keepdims=True)
    apex = np.asarray(tool_points, dtype=float) - nozzle_behind * axes
    h0 = spray.reference_distance
    normals = polytope.normals[facets]
    offsets = polytope.offsets[facets]
    incidence = -np.einsum("ij,ij->i", normals, axes)  # cos of the axis to the facet normal
    # The nozzle's distance along the axis to the facet's plane: a u + b = 0 at apex + t u.
    along = (np.einsum("ij,ij->i", normals, apex) + offsets) / np.where(
        incidence > 0.05, incidence, 1.0
    )
    hits = (incidence > 0.05) & (along > 0)
    along = np.where(hits, along, h0)
    aim = apex + along[:, None] * axes
    # The footprint on the reference plane, carried to the aim's distance and stretched by
    # the incidence; 1.5 covers the rays that land farther than the aim (a curved part).
    reach = 1.5 * spray.support * (along / h0) / np.maximum(incidence, 0.25)
    # Voxels of a third of the largest reach: each sample visits about 7^3 of them.
    voxel = max(float(np.max(reach, initial=1e-3)) / 3, 2 * grid.cell_size)
    order, starts, origin, voxel, dims = _Voxels(grid.centers, voxel)
    # The kernel reads the cells in voxel order (contiguous memory: a visit costs a few
    # nanoseconds, not a cache miss); the result is put back in the grid's order.
    thickness = np.empty(grid.num_cells)
    thickness[order] = _kernels.Deposit(
        np.ascontiguousarray(grid.centers[order]),
        np.ascontiguousarray(polytope.normals[grid.facets[order]]),
        starts, origin, voxel, dims,
        apex, axes, aim, reach, spray.flow * np.asarray(seconds, dtype=float), h0,
        spray.kind, spray.scale, spray.shape,
    )  # fmt: skip
    return thickness


def RegionCells(polytope: Polytope, grid: PaintGrid, facets, border: float) -> np.ndarray:
    """(C,) bool: the cells on `facets` at least `border` (m) from the region's border (its
    facets' edges shared with no other facet of the region; a closed part has none)."""
    chosen = np.zeros(polytope.num_facets, dtype=bool)
    chosen[np.asarray(facets, dtype=int)] = True
    inside = chosen[grid.facets]
    pairs = polytope.ridge_facets
    crossing = chosen[pairs[:, 0]] != chosen[pairs[:, 1]]
    ridges = polytope.ridges[crossing]
    # Facets with an edge on no ridge (an open mesh) have no such edge here: a polytope's
    # every edge is a ridge.
    if border > 0 and len(ridges):
        vertices = polytope.vertices
        distance = _kernels.DistanceToSegments(
            grid.centers[inside], vertices[ridges[:, 0]], vertices[ridges[:, 1]]
        )
        cells = np.flatnonzero(inside)
        inside[cells[distance < border]] = False
    return inside


@dc.dataclass(frozen=True)
class Deposit:
    """The paint of one run on the part's grid, and the region it is judged on."""

    grid: PaintGrid
    thickness: np.ndarray  # (C,) m
    sprayed_volume: float  # m^3: the flow times the time the gun was open
    region: np.ndarray  # (C,) bool: the interior the statistics are over
    region_facets: np.ndarray  # the facets of the painted region (its border excluded)
    course: object = None  # the `Course` a `!Coverage` run followed (its region unrolls)

    def _Region(self, region) -> np.ndarray:
        return self.region if region is None else np.asarray(region, dtype=bool)

    def MeanThickness(self, region=None) -> float:
        """The area-weighted mean thickness over the region (m)."""
        region = self._Region(region)
        areas = self.grid.areas[region]
        return float(np.sum(self.thickness[region] * areas) / np.sum(areas))

    def Coverage(self, min_fraction: float = 0.9, region=None) -> float:
        """The area fraction of the region with at least `min_fraction` of its mean (0 if
        no paint reached it)."""
        region = self._Region(region)
        areas = self.grid.areas[region]
        mean = self.MeanThickness(region)
        if not mean > 0:
            return 0.0
        enough = self.thickness[region] >= min_fraction * mean
        return float(np.sum(areas[enough]) / np.sum(areas))

    def ThicknessCV(self, region=None) -> float:
        """The area-weighted coefficient of variation (std / mean) of the thickness over the
        region."""
        region = self._Region(region)
        areas = self.grid.areas[region]
        mean = self.MeanThickness(region)
        variance = np.sum(areas * (self.thickness[region] - mean) ** 2) / np.sum(areas)
        return float(math.sqrt(variance) / mean) if mean > 0 else float("inf")

    @property
    def deposited_volume(self) -> float:
        """The paint on the whole part (m^3)."""
        return float(np.sum(self.thickness * self.grid.areas))

    @property
    def overspray_fraction(self) -> float:
        """The fraction of the sprayed paint that landed off the region's facets (beside the
        part, or on facets outside the region)."""
        if self.sprayed_volume <= 0:
            return 0.0
        on = np.isin(self.grid.facets, self.region_facets)
        landed = float(np.sum(self.thickness[on] * self.grid.areas[on]))
        return max(0.0, 1.0 - landed / self.sprayed_volume)
