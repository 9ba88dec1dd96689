"""The pass spacing from the footprint: the spacing whose straight parallel passes leave the
most even coat (docs/painting.md, "The pass spacing").

One straight pass at speed v leaves, across it, flow / v times the footprint's line integral
g(y) = integral f(sqrt(x^2 + y^2)) dx (normal incidence at the reference distance). Passes at
spacing s leave T(y) = sum_k g(y - k s), periodic in s; its coefficient of variation over a
period is the predicted thickness variation. It falls to 0 as s -> 0 (infinitely many
passes), with ripples: local minima where the passes' edges fill each other's gaps. The
spacing chosen is the widest of those local minima (fewest passes for a locally best coat);
a footprint without one (the Gaussian's CV falls monotonically) gets the widest spacing
predicted within `GAUSSIAN_TOLERANCE`.
"""

from __future__ import annotations

import numpy as np

from polystab_drake.painting import _kernels
from polystab_drake.painting.deposition import SprayModel

GAUSSIAN_TOLERANCE = 0.01
"""The predicted CV the spacing of a footprint without a local minimum keeps (1 %)."""

_SAMPLES = 400  # across a period, and along a pass's line integral


def PassProfile(spray: SprayModel, offsets: np.ndarray) -> np.ndarray:
    """g(y) (1/m, per unit flow over speed): the thickness across one straight pass at
    normal incidence, at the offsets y (m) from its line."""
    support = spray.support
    x = (np.arange(_SAMPLES) + 0.5) / _SAMPLES * 2 * support - support
    dx = 2 * support / _SAMPLES
    offsets = np.abs(np.asarray(offsets, dtype=float))
    radii = np.hypot(x[None, :], offsets.reshape(-1, 1))
    values = np.vectorize(
        lambda r: _kernels.FootprintValue(spray.kind, spray.scale, spray.shape, r)
    )(radii)
    return values.sum(axis=1).reshape(np.shape(offsets)) * dx


def PredictedCV(spray: SprayModel, spacing: float) -> float:
    """The coefficient of variation of the coat of parallel straight passes at `spacing` (m)."""
    offsets, values = _ProfileTable(spray)
    return _CV(offsets, values, float(spacing), spray.support)


def _ProfileTable(spray: SprayModel) -> tuple[np.ndarray, np.ndarray]:
    offsets = np.linspace(0.0, spray.support, 801)
    return offsets, PassProfile(spray, offsets)


def OptimalSpacing(spray: SprayModel) -> float:
    """The pass spacing (m) for `spray`'s footprint: the widest local minimum of the
    predicted CV over spacings from a quarter of the footprint's diameter to the diameter;
    without one, the widest spacing predicted within GAUSSIAN_TOLERANCE."""
    diameter = 2 * spray.support
    spacings = np.linspace(0.25 * diameter, diameter, 301)
    offsets, values = _ProfileTable(spray)
    cvs = np.array([_CV(offsets, values, s, spray.support) for s in spacings])
    local = np.flatnonzero((cvs[1:-1] < cvs[:-2]) & (cvs[1:-1] <= cvs[2:])) + 1
    if len(local) and spray.kind == _kernels.BETA:
        best = int(local[-1])
        # Refine between the neighbours (golden-section on the smooth CV).
        low, high = spacings[best - 1], spacings[best + 1]
        for _ in range(40):
            a = high - 0.618 * (high - low)
            b = low + 0.618 * (high - low)
            if _CV(offsets, values, a, spray.support) < _CV(offsets, values, b, spray.support):
                high = b
            else:
                low = a
        return float(0.5 * (low + high))
    within = np.flatnonzero(cvs <= GAUSSIAN_TOLERANCE)
    return float(spacings[within[-1]] if len(within) else spacings[0])


def _CV(offsets, values, spacing, support) -> float:
    y = (np.arange(_SAMPLES) + 0.5) / _SAMPLES * spacing
    count = int(np.ceil(support / spacing)) + 1
    passes = np.arange(-count, count + 1)
    thickness = np.interp(
        np.abs(y[:, None] - passes[None, :] * spacing), offsets, values, right=0.0
    ).sum(axis=1)
    return float(thickness.std() / thickness.mean())
