"""Scenario configs -> the objects systems are built from: the polytope, the task frame, the
surface path or reference, the facet to hold, the LuGre parameters, the integrator settings.

The polytope is built once per configuration and process (`MakePolytope` keeps a small
cache): a sweep's runs share the part, and at 100 000 facets the build costs more than a
short run.
"""

from __future__ import annotations

import dataclasses as dc
import pickle
from collections import OrderedDict

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import SimulatorConfig

from polystab_drake import scenarios as schema
from polystab_drake.geometry import MeshPart, Polytope, PolytopeError
from polystab_drake.geometry.mesh_io import read_mesh_vertices
from polystab_drake.paths import CirclePath, PathError, PolylinePath, SurfacePath
from polystab_drake.scenarios import Scenario, ScenarioError
from polystab_drake.systems.friction import LuGreParameters
from polystab_drake.systems.tool_orientation import (
    BlendedNormalTarget,
    FacetNormalTarget,
    FixedDirectionTarget,
    SmoothedNormalTarget,
    ToolTarget,
    TransportedNormalTarget,
)

_POLYTOPE_CACHE: OrderedDict[bytes, Polytope] = OrderedDict()
_POLYTOPE_CACHE_SIZE = 4


def GrownPolytope(part: Polytope, distance: float) -> Polytope:
    """`part` grown by `distance` (m): every facet's b_i - distance, the facets in the part's
    order (docs/painting.md, "The standoff"). Every facet of a convex part stays one: the
    grown part holds the facet moved out by `distance`, and no more along its normal.

    Raises:
        ScenarioError: a facet is lost all the same (numerically: a facet so small that its
            grown vertices merge)."""
    grown = Polytope.from_halfspaces(part.normals, part.offsets - distance)
    if grown.num_facets == part.num_facets:
        return grown  # from_halfspaces keeps the inequalities' order
    kept = {tuple(np.round(n, 9)) for n in grown.normals}
    lost = next(i for i, n in enumerate(part.normals) if tuple(np.round(n, 9)) not in kept)
    raise ScenarioError(
        f"standoff: facet {lost} of the part is lost when it is grown by {distance:g} m "
        "(its vertices merge: a degenerate facet)"
    )


def MakePolytope(scenario: Scenario) -> Polytope | MeshPart:
    """The scenario's polytope (task-frame coordinates), cached per configuration: the part,
    grown by `standoff` when it is > 0 (the surface the tool point is held on); a non-convex
    mesh's `MeshPart`.

    Raises:
        ScenarioError: the polytope cannot be built (the message names ``polytope``), or the
            scenario asks a non-convex part for what is not built yet.
    """
    config = scenario.polytope
    mesh_path = None
    if isinstance(config, schema.MeshFile):
        mesh_path = schema.MeshPath(scenario).resolve()
    standoff = float(scenario.standoff)
    key = pickle.dumps((config, str(mesh_path)) + ((standoff,) if standoff > 0 else ()))
    if key in _POLYTOPE_CACHE:
        _POLYTOPE_CACHE.move_to_end(key)
        polytope = _POLYTOPE_CACHE[key]
    else:
        polytope = _BuildPolytope(scenario, mesh_path, standoff)
        _POLYTOPE_CACHE[key] = polytope
        while len(_POLYTOPE_CACHE) > _POLYTOPE_CACHE_SIZE:
            _POLYTOPE_CACHE.popitem(last=False)
    if isinstance(polytope, MeshPart):  # what the scenario asks of it, cached or not
        _CheckNonconvexScenario(scenario)
    return polytope


def _BuildPolytope(scenario: Scenario, mesh_path, standoff: float) -> Polytope | MeshPart:
    """`MakePolytope`'s part, built (a `MeshPart` is never grown: a standoff from it is
    `_CheckNonconvexScenario`'s error).

    Raises:
        ScenarioError: the polytope cannot be built (the message names ``polytope``)."""
    config = scenario.polytope
    try:
        if isinstance(config, schema.Box) and standoff > 0:
            # The part grown by the standoff: every facet's b_i - standoff (docs/painting.md).
            polytope = Polytope.box(
                np.asarray(config.lower, dtype=float) - standoff,
                np.asarray(config.upper, dtype=float) + standoff,
            )
        elif isinstance(config, schema.Box):
            polytope = Polytope.box(config.lower, config.upper)
        elif isinstance(config, schema.Sphere):
            polytope = Polytope.sphere(config.center, config.radius, config.num_facets)
        elif isinstance(config, schema.Vertices):
            polytope = Polytope.from_vertices(np.asarray(config.points, dtype=float))
        elif isinstance(config, schema.Halfspaces):
            polytope = Polytope.from_halfspaces(
                np.asarray(config.normals, dtype=float), np.asarray(config.offsets, dtype=float)
            )
        elif isinstance(config, schema.MeshFile):
            polytope = MeshFilePart(mesh_path, config)
        else:
            raise ScenarioError(f"polytope: unknown kind {type(config).__name__}")
        if standoff > 0 and isinstance(polytope, Polytope) and not isinstance(config, schema.Box):
            polytope = GrownPolytope(polytope, standoff)
    except PolytopeError as error:
        raise ScenarioError(f"scenario {scenario.name!r}: polytope: {error}") from error
    return polytope


def _CheckNonconvexScenario(scenario: Scenario) -> None:
    """What is not built yet on a non-convex part (docs/nonconvex.md, "Not built yet").

    Raises:
        ScenarioError: a standoff, a coverage course or a spray on it."""
    for key, what, used in (
        ("standoff", "a standoff", scenario.standoff > 0),
        ("tangential", "a coverage course", isinstance(scenario.tangential, schema.Coverage)),
        ("spray", "paint", scenario.spray is not None),
    ):
        if used:
            raise ScenarioError(
                f"scenario {scenario.name!r}: {key}: {what} on a non-convex part is not built "
                "yet (docs/nonconvex.md)"
            )


MESH_MERGE_TOLERANCE = 1e-6  # `Polytope.from_mesh`'s and `MeshPart.FromFile`'s default


def MeshFilePart(path, config: schema.MeshFile) -> Polytope | MeshPart:
    """The part of a `!MeshFile`: the `Polytope` of a convex mesh (the facets its hull has,
    as before non-convex parts ran), the `MeshPart` of any other, its hull with
    ``convex_hull: true`` (docs/nonconvex.md)."""
    if config.convex_hull:
        polytope = Polytope.from_mesh(path, convex_hull=True)
    else:
        part = MeshPart.FromFile(path, solid=config.solid, scale=config.scale)
        if not part.is_convex:
            return part
        # The hull of the vertices, as `Polytope.from_mesh` takes it once the mesh is checked.
        polytope = Polytope.from_vertices(read_mesh_vertices(path), MESH_MERGE_TOLERANCE)
    if config.scale != 1.0:
        polytope = Polytope.from_vertices(polytope.vertices * config.scale)
    return polytope


def TaskFrameTransform(scenario: Scenario) -> RigidTransform:
    """X_WT: the task frame (the polytope's frame) in the arm's world frame."""
    frame = scenario.task_frame
    return RigidTransform(RollPitchYaw(np.radians(frame.rpy_degrees)), frame.translation)


def MakeSimulatorConfig(settings: schema.SimulatorSettings) -> SimulatorConfig:
    """Drake's `SimulatorConfig` of the scenario's `simulator` settings."""
    return SimulatorConfig(
        integration_scheme=settings.integration_scheme,
        max_step_size=settings.max_step_size,
        accuracy=settings.accuracy,
        use_error_control=settings.use_error_control,
        target_realtime_rate=settings.target_realtime_rate,
        publish_every_time_step=settings.publish_every_time_step,
    )


def FixedFacetIndex(scenario: Scenario, polytope: Polytope) -> int | None:
    """The facet a `selection.fixed_facet` / `fixed_facet_normal` holds, or None (switching)."""
    selection = scenario.selection
    if selection.fixed_facet is not None:
        if not 0 <= selection.fixed_facet < polytope.num_facets:
            raise ScenarioError(
                f"scenario {scenario.name!r}: selection.fixed_facet {selection.fixed_facet} "
                f"does not exist: the polytope has {polytope.num_facets} facets"
            )
        return selection.fixed_facet
    if selection.fixed_facet_normal is not None:
        direction = np.asarray(selection.fixed_facet_normal, dtype=float)
        return int(np.argmax(polytope.normals @ (direction / np.linalg.norm(direction))))
    return None


def MakeSurfacePath(config, polytope: Polytope) -> SurfacePath:
    """The `SurfacePath` of a `Circle` or `Polyline` path config.

    Raises:
        ScenarioError: the path is not on the surface, re-enters a facet or runs along a
            ridge (the message names the `PathError`).
    """
    try:
        if isinstance(config, schema.Circle):
            return CirclePath(polytope, config.center, config.radius, level_set=config.level_set)
        if isinstance(config, schema.Polyline):
            return PolylinePath(polytope, config.way_points)
    except PathError as error:
        raise ScenarioError(f"tangential.path: {type(error).__name__}: {error}") from error
    raise ScenarioError(f"tangential.path: unknown path kind {type(config).__name__}")


def LuGreJointParameters(friction: schema.JointFriction, num_joints: int) -> list[LuGreParameters]:
    """One `LuGreParameters` per joint (a single entry of the config serves every joint): the
    config's own entries (`scenarios.LuGreJoint` is `LuGreParameters`), copied."""
    joints = list(friction.joints)
    if len(joints) == 1:
        joints = joints * num_joints
    if len(joints) != num_joints:
        raise ScenarioError(
            f"friction.joints has {len(joints)} entries: give one per joint ({num_joints}) or "
            "a single entry for every joint"
        )
    return [dc.replace(joint) for joint in joints]


def PerturbedFriction(
    friction: schema.JointFriction, uncertainty: schema.Uncertainty | None, num_joints: int
) -> schema.JointFriction:
    """The simulated arm's friction: `friction` with each joint's torques times
    (1 + ``uncertainty.friction``) (`LuGreParameters.Scaled`: stiffness, damping, viscous,
    Coulomb and stiction; Stribeck velocity and exponent kept); `friction` itself when there
    is no friction error."""
    if uncertainty is None or not np.any(np.asarray(uncertainty.friction) != 0):
        return friction
    joints = list(friction.joints)
    if len(joints) == 1:
        joints = joints * num_joints
    errors = list(uncertainty.friction)
    if len(errors) == 1:
        errors = errors * num_joints
    scaled = [
        joint.Scaled(1.0 + float(error)) for joint, error in zip(joints, errors, strict=True)
    ]
    return dc.replace(friction, joints=scaled)


def MakeToolTarget(config, polytope: Polytope) -> ToolTarget:
    """The target of a `tool_orientation` config (``!NormalToFacet``: the smoothed normal
    with ``smoothing``, else the selected facet's, blended after a switch with
    ``blend_time``, else jumping; ``!FixedDirection``). Its helper direction is
    ``tilt_towards`` (None until `ToolTarget.StartDirection` picks it)."""
    if isinstance(config, schema.FixedDirection):
        return FixedDirectionTarget(config.direction)
    tilt = float(np.radians(config.tilt_degrees))
    if config.smoothing > 0:
        return SmoothedNormalTarget(
            polytope.normals, polytope.offsets, config.smoothing, tilt, config.tilt_towards
        )
    if config.angles_frame == "transported":
        return TransportedNormalTarget()
    if config.blend_time > 0:
        return BlendedNormalTarget(tilt, config.tilt_towards)
    return FacetNormalTarget(tilt, config.tilt_towards)


def RestFacetSignal(polytope: Polytope, y, facet=None) -> np.ndarray:
    """(index, a): the head of the facet signal of `facet`, or of the facet nearest y, all a
    tool target at rest there reads."""
    if facet is None:
        facet = polytope.nearest_facet(np.asarray(y, dtype=float))[0]
    return np.concatenate([[float(facet)], polytope.normals[facet]])


def StartToolDirection(target: ToolTarget, polytope: Polytope, y, facet=None) -> np.ndarray:
    """The target direction at y at rest (task frame); a per-facet target's is that of
    `facet`, or of the facet nearest y."""
    return target.StartDirection(y, RestFacetSignal(polytope, y, facet))
