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
