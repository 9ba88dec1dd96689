"""The spray: its footprint and flow, from which the paint a run leaves is computed
(`polystab_drake.painting`, docs/painting.md)."""

# No `from __future__ import annotations`: yaml_load_typed reads the dataclass field types
# at run time and does not resolve string annotations.
import dataclasses as dc
import math
from typing import Union


@dc.dataclass
class Gaussian:
    """A Gaussian footprint, f(r) = exp(-r^2 / (2 sigma^2)) / (2 pi sigma^2), cut at 4 sigma
    (and renormalized there)."""

    sigma: float = 0.01
    """Its standard deviation on the reference plane (m, > 0)."""


@dc.dataclass
class Beta:
    """A beta footprint (Conner et al. 2005), f(r) = beta / (pi R^2) (1 - r^2 / R^2)^(beta - 1)
    for r < R: beta 1 a flat disc, beta 2 a parabola."""

    radius: float = 0.02
    """Its radius R on the reference plane (m, > 0)."""
    beta: float = 2.0
    """Its shape (dimensionless, >= 1)."""


FootprintConfig = Union[Gaussian, Beta]  # noqa: UP007 (yaml_load_typed reads typing.Union)


@dc.dataclass
class Spray:
    """A spray gun on the tool axis: the deposit is computed from the log (docs/painting.md).

    The nozzle sits on the tool axis `distance` - `standoff` behind the tool point, so at the
    set standoff it is `distance` from the surface; the footprint is the deposit per unit
    time on a plane normal to the axis at that distance, per unit flow."""

    footprint: FootprintConfig = dc.field(default_factory=Beta)
    """The deposit's shape on the reference plane: ``!Gaussian {sigma}`` or
    ``!Beta {radius, beta}`` (integrates to 1)."""
    flow: float = 1.0e-6
    """Paint volume sprayed per second (m^3/s, > 0): thickness is in metres."""
    distance: float = 0.1
    """The reference distance h0 from the nozzle to the surface at which the footprint is
    given (m, > 0, >= the scenario's standoff)."""
    start_time: float = 0.0
    """The gun opens at this time (s, >= 0)."""
    end_time: float = math.inf
    """The gun closes at this time (s, > start_time); inf: at the end of the run."""
    cell_size: float | None = None
    """The edge of the paint grid's cells on the part (m, > 0); None: a tenth of the
    footprint's radius (a quarter of sigma for a Gaussian)."""
    close_beyond_degrees: float = math.inf
    """The gun is closed while the tool axis is more than this from the selected facet's
    inward normal (degrees, in (0, 90); .inf: never), as while the axis turns to a new side
    after a switch (docs/painting.md, "The trigger")."""
    close_beyond_edge: float = math.inf
    """The gun is closed while its aim (the axis's point on the selected facet's plane of the
    part) is more than this beyond the part (m, >= 0; .inf: never)."""


@dc.dataclass
class AllFacetsFacing:
    """The facets whose outward normal is within `within_degrees` of `direction`."""

    direction: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 1.0])
    """The direction (dimensionless, task frame; non-zero, its length is ignored)."""
    within_degrees: float = 1.0
    """The largest angle between a facet's normal and `direction` (degrees, in [0, 180))."""


@dc.dataclass
class Raster:
    """A boustrophedon: straight passes along `direction`, joined by half circles."""

    direction: list[float] = dc.field(default_factory=lambda: [1.0, 0.0, 0.0])
    """The passes' direction (dimensionless, task frame; projected onto the facet, not along
    its normal)."""


@dc.dataclass
class Spiral:
    """A closed double spiral (docs/painting.md, "The spiral"): out from the region's centre
    and back in between its own rings, `spacing` apart, half circles about two centres one
    spacing apart along `direction`."""

    direction: list[float] = dc.field(default_factory=lambda: [1.0, 0.0, 0.0])
    """The line through the two centres (dimensionless, task frame; projected onto the
    region, not along its normal)."""


CoveragePattern = Union[Raster, Spiral]  # noqa: UP007 (yaml_load_typed reads typing.Union)
FacetsConfig = Union[list[int], AllFacetsFacing]  # noqa: UP007 (yaml_load_typed reads typing.Union)


@dc.dataclass
class Coverage:
    """Paint a region: a coverage course generated over it, followed by the nested
    path-following law at a constant speed (docs/painting.md, "The coverage course").

    The region is one facet, several side by side across the passes (docs/painting.md,
    "Several facets"), or a curved region ("Curved regions"); on a flat region the course
    keeps `clearance` from its border."""

    facets: FacetsConfig = dc.field(default_factory=lambda: [0])
    """The region: facet indices, or ``!AllFacetsFacing {direction, within_degrees}``."""
    spacing: float | None = None
    """The passes' spacing (m, > 0; shrunk to give an even number of passes); None: the
    footprint's (`spray` needed; docs/painting.md, "The pass spacing")."""
    speed: float = 0.05
    """The speed along the course (m/s, > 0)."""
    pattern: CoveragePattern = dc.field(default_factory=Raster)
    """The course's pattern: ``!Raster {direction}`` or ``!Spiral {direction}``."""
    clearance: float = 0.015
    """The course's distance from the facet's edges (m, > selection.epsilon: nearer, the
    selector may take a side facet)."""
    kp: float = 9.0
    """Stiffness on the distance from the course eps1 (1/s^2, > 0)."""
    kd: float = 6.0
    """Damping on its rate eps2 (1/s, > 0)."""
    kd_speed: float = 6.0
    """Gain on the speed error along the course (1/s, > 0)."""
