"""The part and where it sits: the polytope configs (task-frame coordinates, metres) and the
task frame T in the arm's world frame."""

# No `from __future__ import annotations`: yaml_load_typed reads the dataclass field types
# at run time and does not resolve string annotations.
import dataclasses as dc
from typing import Union


@dc.dataclass
class Box:
    """An axis-aligned box [lower, upper] (a plane is one facet of a large box)."""

    lower: list[float] = dc.field(default_factory=lambda: [0.1, 0.1, 0.1])
    """The corner of smallest coordinates, [x, y, z] (m, task frame)."""
    upper: list[float] = dc.field(default_factory=lambda: [0.2, 0.2, 0.2])
    """The corner of largest coordinates, [x, y, z] (m, task frame); each above `lower`'s."""


@dc.dataclass
class Sphere:
    """A polytope inscribed in a sphere, of `num_facets` triangles (`Polytope.sphere`: the
    hull of a Fibonacci lattice of points on the sphere)."""

    center: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """The centre, [x, y, z] (m, task frame)."""
    radius: float = 0.05
    """The radius (m); the vertices lie on the sphere, the facets inside it."""
    num_facets: int = 1200
    """How many triangular facets (a count, >= 4; one more if odd): 1200 to 100 000 in the
    shipped scenarios."""


@dc.dataclass
class Vertices:
    """The convex hull of points (K x 3)."""

    points: list[list[float]] = dc.field(default_factory=list)
    """The points, [x, y, z] each (m, task frame), at least 4 not on a plane."""


@dc.dataclass
class Halfspaces:
    """{y : normals[i] . y + offsets[i] <= 0 for all i}, a bounded intersection."""

    normals: list[list[float]] = dc.field(default_factory=list)
    """The outward normals a_i, [x, y, z] each (dimensionless, task frame; need not be unit),
    at least 4."""
    offsets: list[float] = dc.field(default_factory=list)
    """The offsets b_i, one per normal (m times the normal's length; m for unit normals)."""


@dc.dataclass
class MeshFile:
    """A CAD part from an OBJ or STL file, taken as it is (docs/nonconvex.md): a closed
    triangle mesh is a solid, an open one (``solid: false``) a surface worked from its front
    side (the side its triangles' normals face); checked: manifold, consistently oriented, no
    degenerate triangles, no holes in a solid. A convex solid is the same polytope as its
    hull; any other part is held as it is (concave ridges included), never silently as its
    hull."""

    filename: str = ""
    """The mesh file: an absolute path, or relative to the scenario file's folder."""
    scale: float = 1.0
    """The factor (dimensionless, > 0) from the file's units to metres: 0.001 for a file in
    millimetres."""
    convex_hull: bool = False
    """Hold the convex hull of the file's vertices instead (faces ignored, unchecked)."""
    solid: bool = True
    """True: the mesh bounds a solid (closed); False: an open surface, its front side the
    side its triangles' normals face (a panel, a bowl worked from inside)."""


PolytopeConfig = Union[Box, Sphere, Vertices, Halfspaces, MeshFile]  # noqa: UP007 (yaml_load_typed reads typing.Union variants)


@dc.dataclass
class TaskFrame:
    """The task frame T (the polytope's frame) in the arm's world frame, given."""

    translation: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """p_WT, the task frame's origin in the world frame (m)."""
    rpy_degrees: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """R_WT as roll, pitch, yaw (degrees)."""


@dc.dataclass
class Auto:
    """Place the task frame where the arm works best on the part: the translation that
    maximizes the smallest singular value of the task Jacobian over sampled surface points
    (and the path, when there is one), within joint limits (docs/arms.md)."""

    rpy_degrees: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """R_WT as roll, pitch, yaw, kept fixed (degrees)."""
    samples: int = 24
    """How many surface points are sampled for the margin (a count, >= 4)."""
    min_margin: float = 0.02
    """The smallest acceptable margin (m/rad, a singular value of the translational Jacobian
    J); below it, the placement is an error."""


TaskFrameConfig = Union[TaskFrame, Auto]  # noqa: UP007
