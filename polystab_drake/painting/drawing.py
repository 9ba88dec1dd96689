"""The paint a run left, drawn in Meshcat and its recordings (docs/painting.md)."""

import numpy as np
from pydrake.geometry import Meshcat
from pydrake.math import RigidTransform

from polystab_drake.visualization import TASK

MAX_PAINT_CELLS = 200_000
"""The most paint cells `DrawThickness` draws (the recording's size grows with them)."""


def DrawThickness(meshcat: Meshcat, log, X_WT: RigidTransform, lift: float = 2e-4) -> int:
    """The paint a spray run left (docs/painting.md), on the part: every painted cell a
    triangle coloured by its thickness (viridis, 0 to the largest), `lift` (m) off its facet
    so it shows over the translucent part. Returns the cells drawn (0 without a spray)."""
    deposit = log.paint
    if deposit is None:
        return 0
    from matplotlib import colormaps

    painted = np.flatnonzero(deposit.thickness > 0)
    if len(painted) > MAX_PAINT_CELLS:  # the thickest: what a reader looks for
        painted = painted[np.argsort(deposit.thickness[painted])[-MAX_PAINT_CELLS:]]
    if len(painted) == 0:
        return 0
    grid = deposit.grid
    corners = grid.triangles[painted] + lift * log.polytope.normals[grid.facets[painted]][:, None]
    values = deposit.thickness[painted] / deposit.thickness[painted].max()
    colors = np.repeat(colormaps["viridis"](values)[:, :3], 3, axis=0)
    meshcat.SetTransform(TASK, X_WT)
    meshcat.SetTriangleColorMesh(
        f"{TASK}/paint",
        np.asfortranarray(corners.reshape(-1, 3).T),
        np.asfortranarray(np.arange(3 * len(painted), dtype=np.int32).reshape(-1, 3).T),
        np.asfortranarray(colors.T),
    )
    return len(painted)
