"""Small vector arithmetic for the per-step and per-piece code, where numpy's general
functions cost more in their call than in their arithmetic."""

from __future__ import annotations

import numpy as np


def Cross(a, b) -> np.ndarray:
    """a x b of two 3-vectors (np.cross costs ~30 us a call; this ~2 us), the same
    products and differences as np.cross, so the same bits."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )
