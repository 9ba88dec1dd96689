"""The `facet` signal: which facet is stabilized, with its plane and tangent basis.

A selector (or a constant source, for a fixed facet) writes it; the feedback linearization and
the tangential controllers read it. Packing the plane into the signal keeps the feedback
linearization independent of how facets are chosen.

Layout (11 numbers): ``[index, a_0, a_1, a_2, b, Q_00, Q_01, Q_02, Q_10, Q_11, Q_12]`` where the
facet's plane is ``a y + b = 0`` (a unit, outward) and ``Q`` (2 x 3, orthonormal rows) is the
natural projection onto the plane (docs/design.md, "Math").
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

FACET_SIGNAL_SIZE = 11


class FacetFrame(NamedTuple):
    """One facet's plane and tangent basis, unpacked from the `facet` signal."""

    index: int
    normal: np.ndarray  # a_i, (3,)
    offset: float  # b_i
    tangent_basis: np.ndarray  # Q_i, (2, 3)


def PackFacet(index: int, normal, offset: float, tangent_basis) -> np.ndarray:
    """Packs one facet into the 11-number `facet` signal."""
    signal = np.empty(FACET_SIGNAL_SIZE)
    signal[0] = index
    signal[1:4] = normal
    signal[4] = offset
    signal[5:11] = np.asarray(tangent_basis).reshape(6)
    return signal


def PackPolytopeFacet(polytope, index: int) -> np.ndarray:
    """Packs facet `index` of a `Polytope` into the `facet` signal."""
    if not 0 <= index < polytope.num_facets:
        raise IndexError(f"facet {index} does not exist: the polytope has {polytope.num_facets}")
    return PackFacet(
        index, polytope.normals[index], polytope.offsets[index], polytope.tangent_bases[index]
    )


def PackPolytopeFacets(polytope) -> np.ndarray:
    """(M, 11): row i is `PackPolytopeFacet(polytope, i)`, for every facet at once."""
    return np.column_stack(
        [
            np.arange(polytope.num_facets, dtype=float),
            polytope.normals,
            polytope.offsets,
            np.asarray(polytope.tangent_bases).reshape(-1, 6),
        ]
    )


def UnpackFacet(signal) -> FacetFrame:
    """Unpacks the `facet` signal."""
    signal = np.asarray(signal)
    return FacetFrame(
        index=int(signal[0] + 0.5),  # indices are non-negative
        normal=signal[1:4],
        offset=float(signal[4]),
        tangent_basis=signal[5:11].reshape(2, 3),
    )
