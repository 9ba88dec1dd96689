"""Polytopes, point-to-surface distances and the facet graph (thesis section 2.3, app. B)."""

from polystab_drake.geometry.errors import PolytopeError
from polystab_drake.geometry.mesh_part import MeshPart
from polystab_drake.geometry.polytope import Polytope

__all__ = ["MeshPart", "Polytope", "PolytopeError"]
