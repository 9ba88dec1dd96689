"""The compiled passes of the deposition (docs/painting.md): the spray summed over the log's
samples onto the cells near each sample's aim point, and each cell's distance to a border."""

from __future__ import annotations

import math

import numba
import numpy as np

GAUSSIAN = 0
BETA = 1
GAUSSIAN_SUPPORT = 4.0  # sigmas: the Gaussian footprint is cut (and renormalized) there


@numba.njit(cache=True)
def FootprintValue(kind: int, scale: float, shape: float, radius: float) -> float:
    """f(r) per unit flow on the reference plane (1/m^2): a Gaussian of sigma `scale` cut at
    GAUSSIAN_SUPPORT sigmas, or the beta footprint of radius `scale` and exponent `shape`."""
    if kind == GAUSSIAN:
        support = GAUSSIAN_SUPPORT * scale
        if radius >= support:
            return 0.0
        mass = 1.0 - math.exp(-0.5 * GAUSSIAN_SUPPORT * GAUSSIAN_SUPPORT)
        return math.exp(-0.5 * (radius / scale) ** 2) / (2.0 * math.pi * scale * scale * mass)
    if radius >= scale:
        return 0.0
    if shape == 1.0:
        return 1.0 / (math.pi * scale * scale)
    if shape == 2.0:
        return 2.0 / (math.pi * scale * scale) * (1.0 - (radius / scale) ** 2)
    return shape / (math.pi * scale * scale) * (1.0 - (radius / scale) ** 2) ** (shape - 1.0)


@numba.njit(cache=True)
def Deposit(
    centers, normals, starts, origin, voxel, dims,
    apex, axis, aim, reach, weight, reference_distance, kind, scale, shape,
):  # fmt: skip
    """(C,) the thickness on each cell: sum over samples k of weight_k times the rate

        f(rho) (h0 / h)^2 cos(gamma) / cos(alpha),

    d = p - apex_k, h = d . axis_k (> 0), rho = h0 |d - h axis_k| / h, cos(gamma) = -n . d / |d|
    (> 0: the cell faces the nozzle), cos(alpha) = h / |d|; only cells within reach_k of
    aim_k are visited (the cells sorted by voxel, voxel v's from starts[v] to starts[v + 1])."""
    thickness = np.zeros(len(centers))
    ny, nz = dims[1], dims[2]
    h0 = reference_distance
    support = GAUSSIAN_SUPPORT * scale if kind == GAUSSIAN else scale
    support2 = support * support
    for k in range(len(weight)):
        w = weight[k]
        if w == 0.0:
            continue
        ax, ay, az = axis[k, 0], axis[k, 1], axis[k, 2]
        cx, cy, cz = apex[k, 0], apex[k, 1], apex[k, 2]
        r = reach[k]
        low = np.empty(3, np.int64)
        high = np.empty(3, np.int64)
        for d in range(3):
            low[d] = max(0, int(math.floor((aim[k, d] - r - origin[d]) / voxel)))
            high[d] = min(dims[d] - 1, int(math.floor((aim[k, d] + r - origin[d]) / voxel)))
        for ix in range(low[0], high[0] + 1):
            for iy in range(low[1], high[1] + 1):
                for iz in range(low[2], high[2] + 1):
                    cell_voxel = (ix * ny + iy) * nz + iz
                    for j in range(starts[cell_voxel], starts[cell_voxel + 1]):
                        dx = centers[j, 0] - cx
                        dy = centers[j, 1] - cy
                        dz = centers[j, 2] - cz
                        h = dx * ax + dy * ay + dz * az
                        if h <= 0.0:
                            continue
                        facing = -(dx * normals[j, 0] + dy * normals[j, 1] + dz * normals[j, 2])
                        if facing <= 0.0:
                            continue
                        length2 = dx * dx + dy * dy + dz * dz
                        lateral2 = max(length2 - h * h, 0.0)
                        if lateral2 * h0 * h0 >= support2 * h * h:  # outside the cone
                            continue
                        value = FootprintValue(kind, scale, shape, h0 * math.sqrt(lateral2) / h)
                        # cos(gamma) / cos(alpha) = facing / h
                        thickness[j] += w * value * (h0 / h) ** 2 * facing / h
    return thickness


@numba.njit(cache=True)
def DistanceToSegments(points, starts, ends):
    """(P,) the distance from each point to the nearest of the segments starts[e]-ends[e]
    (inf if there is none)."""
    distances = np.full(len(points), np.inf)
    for p in range(len(points)):
        best = np.inf
        for e in range(len(starts)):
            ux = ends[e, 0] - starts[e, 0]
            uy = ends[e, 1] - starts[e, 1]
            uz = ends[e, 2] - starts[e, 2]
            wx = points[p, 0] - starts[e, 0]
            wy = points[p, 1] - starts[e, 1]
            wz = points[p, 2] - starts[e, 2]
            length2 = ux * ux + uy * uy + uz * uz
            t = 0.0
            if length2 > 0.0:
                t = min(1.0, max(0.0, (wx * ux + wy * uy + wz * uz) / length2))
            dx = wx - t * ux
            dy = wy - t * uy
            dz = wz - t * uz
            distance2 = dx * dx + dy * dy + dz * dz
            if distance2 < best:
                best = distance2
        distances[p] = math.sqrt(best)
    return distances
