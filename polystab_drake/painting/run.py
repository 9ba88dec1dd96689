"""The deposit of a logged run: the schema's `Spray` turned into numbers, and the tool's
pose read from the log (the tool point from `end_effector_state`; the axis from the
`tool_axis` signal when the tool axis is held, else the selected facet's inward normal)."""

from __future__ import annotations

import collections
import dataclasses as dc
import math

import numpy as np

from polystab_drake.painting import _kernels
from polystab_drake.painting.coverage import (
    Course,
    CourseError,
    CourseGate,
    RasterCourse,
    SpiralCourse,
)
from polystab_drake.painting.deposition import (
    ComputeThickness,
    Deposit,
    RegionCells,
    SampleWeights,
    SprayModel,
)
from polystab_drake.painting.grid import MakePaintGrid
from polystab_drake.painting.spacing import OptimalSpacing
from polystab_drake.scenarios import (
    AllFacetsFacing,
    Beta,
    Coverage,
    Gaussian,
    Scenario,
    ScenarioError,
    Spiral,
    Spray,
)


def MakeSprayModel(spray: Spray) -> SprayModel:
    """The numbers of a `Spray` config."""
    footprint = spray.footprint
    if isinstance(footprint, Gaussian):
        kind, scale, shape = _kernels.GAUSSIAN, footprint.sigma, 0.0
    elif isinstance(footprint, Beta):
        kind, scale, shape = _kernels.BETA, footprint.radius, footprint.beta
    else:
        raise TypeError(f"unknown footprint {type(footprint).__name__}")
    return SprayModel(kind, float(scale), float(shape), float(spray.flow), float(spray.distance))


def CellSize(spray: Spray) -> float:
    """The paint grid's cell edge (m): `cell_size`, else a tenth of the footprint's radius
    (a quarter of a Gaussian's sigma)."""
    if spray.cell_size is not None:
        return float(spray.cell_size)
    footprint = spray.footprint
    return float(footprint.sigma / 4 if isinstance(footprint, Gaussian) else footprint.radius / 10)


def Standoff(scenario: Scenario) -> float:
    """The scenario's standoff (m)."""
    return float(scenario.standoff)


def Part(log) -> object:
    """The painted part: the log's polytope, or with a standoff the part it was grown from
    (the same facets in the same order: `factory.parts.GrownPolytope`)."""
    scenario = log.resolved_scenario or log.scenario
    if Standoff(scenario) > 0:
        import dataclasses as dc

        from polystab_drake.factory.parts import MakePolytope

        return MakePolytope(dc.replace(scenario, standoff=0.0))
    return log.polytope


def ToolAxes(log) -> np.ndarray:
    """(K, 3) the spray's axis at each sample (task frame, pointing at the part)."""
    if log.tool_axis is not None:
        return np.asarray(log.tool_axis, dtype=float)
    return -log.polytope.normals[np.asarray(log.facet, dtype=int)]


def TriggerGate(spray: Spray, part, tool_points, axes, facets) -> np.ndarray:
    """(K,) 1 while the trigger lets the gun open (docs/painting.md, "The trigger"): the tool
    axis within `close_beyond_degrees` of the selected facet's inward normal, and its aim on
    that facet's plane of the part within `close_beyond_edge` of the part."""
    gate = np.ones(len(facets))
    if spray.close_beyond_degrees == math.inf and spray.close_beyond_edge == math.inf:
        return gate
    axes = np.asarray(axes, dtype=float)
    axes = axes / np.linalg.norm(axes, axis=1, keepdims=True)
    normals, offsets = part.normals[facets], part.offsets[facets]
    incidence = -np.einsum("ij,ij->i", normals, axes)  # cos of the axis to the inward normal
    if spray.close_beyond_degrees != math.inf:
        gate[incidence < math.cos(math.radians(spray.close_beyond_degrees))] = 0.0
    if spray.close_beyond_edge != math.inf:
        points = np.asarray(tool_points, dtype=float)
        height = np.einsum("ij,ij->i", normals, points) + offsets  # above the facet's plane
        aim = points + (height / np.where(incidence > 1e-6, incidence, 1.0))[:, None] * axes
        beyond = np.asarray(part.distance_to_surface(aim), dtype=float)
        gate[(incidence <= 1e-6) | (beyond > spray.close_beyond_edge)] = 0.0
    return gate


def LogDeposit(log, region_facets=None, border: float | None = None) -> Deposit | None:
    """The paint of `log`'s run (None if its scenario has no spray).

    `region_facets` (default: the facets selected while the gun was open) and `border` (m;
    default the footprint's radius) set the interior the statistics are over; a `Coverage`
    run's default is its course's interior (`Course.Interior`), its gun open on the raster
    only (`CourseGate`)."""
    scenario = log.resolved_scenario or log.scenario
    spray = scenario.spray
    if spray is None:
        return None
    model = MakeSprayModel(spray)
    part = Part(log)
    grid = MakePaintGrid(part, CellSize(spray))
    seconds = SampleWeights(log.time, spray.start_time, spray.end_time)
    course = None
    if isinstance(scenario.tangential, Coverage) and log.path_state is not None:
        course = MakeCoverageCourse(scenario, log.polytope)
        seconds = seconds * CourseGate(course, log.path_state)  # open on the raster only
    facets = np.asarray(log.facet, dtype=int)
    axes = ToolAxes(log)
    seconds = seconds * TriggerGate(spray, part, log.end_effector, axes, facets)
    thickness = ComputeThickness(
        grid, part, model, log.end_effector, axes, facets, seconds,
        model.reference_distance - Standoff(scenario),
    )  # fmt: skip
    if course is not None and region_facets is None:
        # The course's interior (one spacing inside its passes' rectangle) on the part's
        # facets of the region, less one spacing along the part's own border there.
        region_facets = np.array(course.facets)
        region = course.Interior(grid.centers, grid.facets)  # False off the region's facets
        region &= RegionCells(part, grid, region_facets, course.spacing)
    else:
        if region_facets is None:
            region_facets = np.unique(facets[seconds > 0])
        region_facets = np.asarray(region_facets, dtype=int)
        border = model.support if border is None else border
        region = RegionCells(part, grid, region_facets, border)
    return Deposit(
        grid=grid,
        thickness=thickness,
        sprayed_volume=float(model.flow * np.sum(seconds)),
        region=region,
        region_facets=region_facets,
        course=course,
    )


def CoverageFacets(config: Coverage, polytope) -> np.ndarray:
    """The region's facets of a `Coverage` config.

    Raises:
        ScenarioError: a facet that does not exist, or an empty region."""
    facets = config.facets
    if isinstance(facets, AllFacetsFacing):
        direction = np.asarray(facets.direction, dtype=float)
        cosine = polytope.normals @ (direction / np.linalg.norm(direction))
        chosen = np.flatnonzero(cosine >= math.cos(math.radians(facets.within_degrees)) - 1e-12)
        if len(chosen) == 0:
            raise ScenarioError(
                f"tangential.facets: no facet faces {facets.direction} within "
                f"{facets.within_degrees:g} degrees (an empty region)"
            )
        return chosen
    chosen = np.asarray(facets, dtype=int)
    missing = chosen[(chosen < 0) | (chosen >= polytope.num_facets)]
    if len(missing):
        raise ScenarioError(
            f"tangential.facets: facet {int(missing[0])} does not exist (the part has "
            f"{polytope.num_facets} facets)"
        )
    return np.unique(chosen)


def CoverageSpacing(scenario: Scenario) -> float:
    """The passes' spacing (m): `tangential.spacing`, else the spray footprint's."""
    if scenario.tangential.spacing is not None:
        return float(scenario.tangential.spacing)
    return OptimalSpacing(MakeSprayModel(scenario.spray))


def MakeCoverageCourse(scenario: Scenario, polytope) -> Course:
    """The coverage course of a `Coverage` scenario.

    Raises:
        ScenarioError: the region is empty, names a facet that does not exist, is too
            small for the course, or its facets do not lie side by side across the passes
            (docs/painting.md, "Several facets")."""
    config = scenario.tangential
    spacing, standoff = CoverageSpacing(scenario), Standoff(scenario)
    key = _CourseKey(polytope, config, spacing, standoff)
    if key in _COURSES:  # the build made it; the log's deposit asks again (a curved one: 1 s)
        _COURSES.move_to_end(key)
        return _COURSES[key][1]
    facets = CoverageFacets(config, polytope)
    try:
        if isinstance(config.pattern, Spiral):
            if standoff > 0:
                raise CourseError("a spiral at a standoff is not built yet (use !Raster)")
            course = SpiralCourse(
                polytope, facets, spacing, config.pattern.direction, config.clearance
            )
        else:
            course = RasterCourse(
                polytope, facets, spacing, config.pattern.direction, config.clearance, standoff
            )
    except CourseError as error:
        raise ScenarioError(f"tangential: {error}") from error
    _COURSES[key] = (polytope, course)  # the polytope held: its id is not reused meanwhile
    # The resolved scenario (its spacing the course's, shrunk to an even count) names the
    # same course: the log's deposit reuses the course the run followed.
    resolved = dc.replace(config, spacing=course.spacing)
    _COURSES[_CourseKey(polytope, resolved, float(course.spacing), standoff)] = (polytope, course)
    while len(_COURSES) > 8:
        _COURSES.popitem(last=False)
    return course


_COURSES: collections.OrderedDict = collections.OrderedDict()  # the last 8 courses made


def _CourseKey(polytope, config, spacing: float, standoff: float) -> tuple:
    """The course cache's key: the part (by identity), the course's fields, the spacing and
    the standoff it is laid at."""
    return (id(polytope), repr(config), spacing, standoff)
