"""Validation: every value of a `Scenario` checked without simulating.

Signs, finiteness, index ranges, list lengths, enum strings, the polytope constructible; each
problem is a `ScenarioError` naming the key path (``transversal.kp``) and the file.
`ValidateScenario` runs at load and again in the factory (a scenario built or changed in code
is checked the same way); `ValidateForArm` adds the checks that need the arm's joint count.
"""

from pathlib import Path

import numpy as np

from polystab_drake.geometry import MeshPart, Polytope, PolytopeError
from polystab_drake.geometry.polytope import METHODS as DISTANCE_METHODS
from polystab_drake.parameters import RIDGE_SCORES, LuGreParameters
from polystab_drake.paths import LEVEL_SETS
from polystab_drake.scenarios.arms import (
    OUR_ARM_JOINTS,
    IsOurArm,
    JointFriction,
    Urdf,
)
from polystab_drake.scenarios.checker import Checker
from polystab_drake.scenarios.laws import (
    LQR,
    PD,
    PID,
    Circle,
    DampedMotion,
    FixedDirection,
    LyapunovRedesign,
    NormalToFacet,
    NullSpace,
    PathFollowing,
    PointTarget,
    Polyline,
    SelectedJoints,
    Tracking,
)
from polystab_drake.scenarios.painting import (
    Coverage,
)
from polystab_drake.scenarios.parts import (
    Auto,
    Box,
    Halfspaces,
    MeshFile,
    Sphere,
    TaskFrame,
    Vertices,
)
from polystab_drake.scenarios.scenario import Scenario, ScenarioError, SimulatorSettings
from polystab_drake.scenarios.validation_beyond import (
    ValidateConstraints,
    ValidateCoverage,
    ValidateCoverageNeeds,
    ValidateDisturbanceObserver,
    ValidateDriver,
    ValidatePayload,
    ValidateSpray,
    ValidateUncertainty,
    ValidateUncertaintyForArm,
)

# The option strings are each defined once, beside the code that takes them (the distance
# methods in geometry/, the ridge scores in parameters.py, the level sets in paths.py); the
# friction implementations are the factory's choice, named here.
FRICTION_IMPLEMENTATIONS = ("symbolic", "python")
"""`friction.implementation`: the factory's choice of system (`MakeLuGreFrictionSymbolic` or
the `LuGreFriction` LeafSystem)."""


def ValidateScenario(scenario: Scenario, *, where: str = "scenario") -> None:
    """Checks every value of `scenario` that can be checked without building the arm.

    `LoadScenario` calls it on what it read; the factory calls it again on the `Scenario` it
    is given, so a scenario built or changed in code is checked the same way.

    Raises:
        ScenarioError: naming the key path (``transversal.kp``) and `where`.
    """
    if not isinstance(scenario, Scenario):
        raise ScenarioError(f"{where}: expected a Scenario, got {type(scenario).__name__}")
    check = Checker(where)
    _ValidateArm(check, scenario.arm)
    if scenario.initial_positions is not None:
        check.Vector("initial_positions", scenario.initial_positions)
        if scenario.initial_end_effector_position is not None:
            check.Fail(
                "initial_end_effector_position",
                "give initial_positions or initial_end_effector_position, not both",
            )
    if scenario.initial_end_effector_position is not None:
        check.Vector("initial_end_effector_position", scenario.initial_end_effector_position, 3)
    if scenario.initial_velocities is not None:
        check.Vector("initial_velocities", scenario.initial_velocities)
    if scenario.initial_end_effector_velocity is not None:
        check.Vector("initial_end_effector_velocity", scenario.initial_end_effector_velocity, 3)
    frame = scenario.task_frame
    check.Vector("task_frame.rpy_degrees", frame.rpy_degrees, 3)
    if isinstance(frame, Auto):
        if isinstance(frame.samples, bool) or not isinstance(frame.samples, int):
            check.Fail("task_frame.samples", f"must be an integer, got {frame.samples!r}")
        if frame.samples < 4:
            check.Fail("task_frame.samples", f"must be >= 4, got {frame.samples}")
        check.Positive("task_frame.min_margin", frame.min_margin)
    elif isinstance(frame, TaskFrame):
        check.Vector("task_frame.translation", frame.translation, 3)
    else:
        check.Fail("task_frame", f"unknown kind {type(frame).__name__}")
    check.Positive("duration", scenario.duration)
    check.Nonnegative("control_period", scenario.control_period)
    check.Positive("log_period", scenario.log_period)
    check.Positive("min_singular_value", scenario.min_singular_value)
    check.Positive("divergence_distance", scenario.divergence_distance)
    check.Bool("torque_limits", scenario.torque_limits)
    _ValidatePolytope(check, scenario)
    _ValidateTransversal(check, scenario.transversal)
    _ValidateTangential(check, scenario.tangential)
    _ValidateSelection(check, scenario)
    _ValidateFriction(check, scenario.friction)
    ValidateUncertainty(check, scenario)
    _ValidateSimulator(check, scenario.simulator)
    _ValidateRedundant(check, scenario.redundant)
    _ValidateToolOrientation(check, scenario)
    ValidateConstraints(check, scenario)
    _ValidateSampledData(check, scenario)
    ValidateDriver(check, scenario)
    ValidatePayload(check, "payload", scenario.payload)
    ValidateDisturbanceObserver(check, scenario)
    ValidateSpray(check, scenario)
    ValidateCoverageNeeds(check, scenario)
    if IsOurArm(scenario.arm):
        ValidateForArm(scenario, OUR_ARM_JOINTS, where=where)
    elif scenario.initial_positions is not None:
        ValidateForArm(scenario, len(scenario.initial_positions), where=where)
    force = scenario.external_force
    if force is not None:
        check.Vector("external_force.force", force.force, 3)
        start = check.Nonnegative("external_force.start", force.start)
        end = check.Number("external_force.end", force.end)
        if not end >= start:
            check.Fail("external_force", f"needs start <= end, got start {start}, end {end}")


def _ValidatePolytope(check: Checker, scenario: Scenario) -> None:
    config = scenario.polytope
    if isinstance(config, Box):
        lower = check.Vector("polytope.lower", config.lower, 3)
        upper = check.Vector("polytope.upper", config.upper, 3)
        if not np.all(lower < upper):
            check.Fail(
                "polytope", f"a box needs lower < upper, got {config.lower}, {config.upper}"
            )
    elif isinstance(config, Sphere):
        check.Vector("polytope.center", config.center, 3)
        check.Positive("polytope.radius", config.radius)
        if isinstance(config.num_facets, bool) or not isinstance(config.num_facets, int):
            check.Fail("polytope.num_facets", f"must be an integer, got {config.num_facets!r}")
        if config.num_facets < 4:
            check.Fail("polytope.num_facets", f"must be >= 4, got {config.num_facets}")
    elif isinstance(config, Vertices):
        points = check.Points("polytope.points", config.points, minimum=4)
        _Constructible(check, "polytope.points", lambda: Polytope.from_vertices(points))
    elif isinstance(config, Halfspaces):
        normals = check.Points("polytope.normals", config.normals, minimum=4)
        offsets = check.Vector("polytope.offsets", config.offsets, len(normals))
        _Constructible(check, "polytope", lambda: Polytope.from_halfspaces(normals, offsets))
    elif isinstance(config, MeshFile):
        check.Positive("polytope.scale", config.scale)
        try:
            path = MeshPath(scenario)
        except ScenarioError as error:
            check.Fail("polytope.filename", str(error).removeprefix("polytope.filename: "))
        check.Bool("polytope.convex_hull", config.convex_hull)
        check.Bool("polytope.solid", config.solid)
        if config.convex_hull and not config.solid:
            check.Fail("polytope.solid", "an open surface has no convex hull to hold")
        if not path.is_file():
            check.Fail("polytope.filename", f"mesh file {path} does not exist")
        elif isinstance(config.convex_hull, bool):
            # Any valid mesh: a convex one is a `Polytope`, another a `MeshPart` (the mesh
            # as it is, docs/nonconvex.md); the hull of its vertices on request.
            _Constructible(
                check,
                "polytope.filename",
                lambda: (
                    Polytope.from_mesh(path, convex_hull=True)
                    if config.convex_hull
                    else MeshPart.FromFile(path, solid=config.solid)
                ),
            )
    else:
        check.Fail("polytope", f"unknown polytope kind {type(config).__name__}")


def _Constructible(check: Checker, key: str, build) -> None:
    try:
        build()
    except PolytopeError as error:
        check.Fail(key, str(error))


def MeshPath(scenario: Scenario) -> Path:
    """The `MeshFile` polytope's path: absolute, relative to the scenario's folder, or a
    ``package://`` URI (``package://example-robot-data/...``, ``package://polystab_drake/``)
    resolved as a model file's.

    Raises:
        ScenarioError: a package URI whose package is not installed or whose file does not
            exist."""
    filename = scenario.polytope.filename
    if filename.startswith("package://"):
        from polystab_drake.packages import PackageError, ResolvePackageUri

        try:
            return ResolvePackageUri(filename)
        except PackageError as error:
            raise ScenarioError(f"polytope.filename: {error}") from error
    path = Path(filename)
    if not path.is_absolute():
        path = Path(scenario.source_directory or ".") / path
    return path


def _ValidateTransversal(check: Checker, config) -> None:
    if isinstance(config, PD):
        check.Gains("transversal", config, ("kp", "kd"))
    elif isinstance(config, LQR):
        check.Gains("transversal", config, ("state_cost", "input_cost"))
    elif isinstance(config, (PID, LyapunovRedesign)):
        check.Gains("transversal", config, ("kp", "kd"))
        _ValidateIntegralAction(check, "transversal", config)
        if isinstance(config, LyapunovRedesign):
            check.Nonnegative("transversal.bound", config.bound)
            check.Positive("transversal.boundary_layer", config.boundary_layer)
    else:
        check.Fail("transversal", f"unknown transversal controller {type(config).__name__}")


def _ValidateIntegralAction(check: Checker, key: str, config) -> None:
    """`ki` >= 0 below kp kd, and the anti-windup clamp, of a PID law on a double integrator:
    s^3 + kd s^2 + kp s + ki is Hurwitz iff ki < kp kd (Routh)."""
    ki = check.Nonnegative(f"{key}.ki", config.ki)
    if not ki < config.kp * config.kd:
        check.Fail(
            f"{key}.ki",
            f"must be < kp * kd = {config.kp * config.kd:g} for a stable loop, got {ki:g}",
        )
    check.Positive(f"{key}.integral_limit", config.integral_limit, allow_inf=True)


def _ValidateTangential(check: Checker, config) -> None:
    if isinstance(config, PointTarget):
        check.Vector("tangential.target", config.target, 3)
        check.Gains("tangential", config, ("kp", "kd"))
    elif isinstance(config, DampedMotion):
        check.Nonnegative("tangential.damping", config.damping)
    elif isinstance(config, PathFollowing):
        path = config.path
        if isinstance(path, Circle):
            check.Vector("tangential.path.center", path.center, 3)
            check.Positive("tangential.path.radius", path.radius)
            check.Choice("tangential.path.level_set", path.level_set, LEVEL_SETS)
        elif isinstance(path, Polyline):
            check.Points("tangential.path.way_points", path.way_points, minimum=2)
        else:
            check.Fail("tangential.path", f"unknown path kind {type(path).__name__}")
        speed = check.Number("tangential.speed", config.speed)
        if speed == 0:
            check.Fail("tangential.speed", "must be non-zero (its sign sets the direction)")
        check.Gains("tangential", config, ("kp", "kd", "kd_speed", "route_kp", "route_kd"))
        check.Nonnegative("tangential.ridge_slowdown", config.ridge_slowdown)
        fraction = check.Positive("tangential.ridge_speed_fraction", config.ridge_speed_fraction)
        if fraction > 1:
            check.Fail("tangential.ridge_speed_fraction", f"must be <= 1, got {fraction:g}")
        _ValidateIntegralAction(check, "tangential", config)
        check.Nonnegative("tangential.redesign_bound", config.redesign_bound)
        check.Positive("tangential.redesign_boundary_layer", config.redesign_boundary_layer)
        check.Nonnegative("tangential.ki_speed", config.ki_speed)
        check.Positive(
            "tangential.speed_integral_limit", config.speed_integral_limit, allow_inf=True
        )
    elif isinstance(config, Tracking):
        check.Vector("tangential.start", config.start, 3)
        check.Vector("tangential.velocity", config.velocity, 3)
        poles = check.Vector("tangential.poles", config.poles, 4)
        if not np.all(poles < 0):
            check.Fail("tangential.poles", f"must all be negative (stable), got {config.poles}")
        if config.way_points is not None:
            check.Points("tangential.way_points", config.way_points, minimum=2)
            check.Positive("tangential.speed", config.speed)
        elif config.rest_at_way_points:
            check.Fail(
                "tangential.rest_at_way_points",
                "needs tangential.way_points (the straight-line exosystem has no way-points "
                "to rest at)",
            )
    elif isinstance(config, Coverage):
        ValidateCoverage(check, config)
    else:
        check.Fail("tangential", f"unknown tangential controller {type(config).__name__}")


def _ValidateArm(check: Checker, config) -> None:
    if not isinstance(config, Urdf):
        check.Fail("arm", f"unknown arm kind {type(config).__name__}")
    if not isinstance(config.filename, str) or not config.filename:
        check.Fail("arm.filename", f"must name a model file, got {config.filename!r}")
    for key in ("end_effector_frame", "base_frame"):
        if not isinstance(getattr(config, key), str) or not getattr(config, key):
            check.Fail(f"arm.{key}", f"must name a frame, got {getattr(config, key)!r}")
    check.Vector("arm.end_effector_offset", config.end_effector_offset, 3)
    check.Vector("arm.base_pose.translation", config.base_pose.translation, 3)
    check.Vector("arm.base_pose.rpy_degrees", config.base_pose.rpy_degrees, 3)
    if not all(isinstance(name, str) for name in config.weld_joints):
        check.Fail("arm.weld_joints", f"must be joint names, got {config.weld_joints}")


def _ValidateRedundant(check: Checker, config) -> None:
    if config is None:
        return
    if isinstance(config, SelectedJoints):
        joints = config.joints
        if not all(isinstance(j, int) and not isinstance(j, bool) for j in joints):
            check.Fail("redundant.joints", f"must be joint indices (integers), got {joints}")
        if len(set(joints)) != len(joints):
            check.Fail("redundant.joints", f"lists a joint twice: {joints}")
        if config.setpoints is not None:
            check.Vector("redundant.setpoints", config.setpoints, len(joints))
    elif isinstance(config, NullSpace):
        if config.posture is not None:
            check.Vector("redundant.posture", config.posture)
    else:
        check.Fail("redundant", f"unknown redundancy {type(config).__name__}")
    check.Gains("redundant", config, ("kp", "kd"))


ANGLES_FRAMES = ("auto", "helper", "transported")
"""`NormalToFacet.angles_frame`'s values."""


def _ValidateToolOrientation(check: Checker, scenario: Scenario) -> None:
    config = scenario.tool_orientation
    if config is None:
        return
    if not isinstance(config, (NormalToFacet, FixedDirection)):
        check.Fail("tool_orientation", f"unknown kind {type(config).__name__}")
    if not np.linalg.norm(check.Vector("tool_orientation.axis", config.axis, 3)) > 0:
        check.Fail("tool_orientation.axis", "must be a non-zero direction")
    check.Gains("tool_orientation", config, ("kp", "kd"))
    if isinstance(config, NormalToFacet):
        tilt = check.Number("tool_orientation.tilt_degrees", config.tilt_degrees)
        if not abs(tilt) < 90:
            check.Fail("tool_orientation.tilt_degrees", f"must be within (-90, 90), got {tilt:g}")
        check.Nonnegative("tool_orientation.smoothing", config.smoothing)
        check.Nonnegative("tool_orientation.blend_time", config.blend_time)
        if config.tilt_towards is not None:
            towards = check.Vector("tool_orientation.tilt_towards", config.tilt_towards, 3)
            if not np.linalg.norm(towards) > 0:
                check.Fail("tool_orientation.tilt_towards", "must be a non-zero direction")
        frame = config.angles_frame
        if frame not in ANGLES_FRAMES:
            check.Fail(
                "tool_orientation.angles_frame",
                f"must be one of {', '.join(ANGLES_FRAMES)}, got {frame!r}",
            )
        if frame == "transported":
            if config.smoothing > 0:
                check.Fail(
                    "tool_orientation.angles_frame",
                    "transported needs the per-facet target (smoothing: 0)",
                )
            if config.tilt_towards is not None or tilt != 0:
                check.Fail(
                    "tool_orientation.angles_frame",
                    "transported holds the normal itself (no tilt_degrees, no tilt_towards)",
                )
    else:
        direction = check.Vector("tool_orientation.direction", config.direction, 3)
        if not np.linalg.norm(direction) > 0:
            check.Fail("tool_orientation.direction", "must be a non-zero direction")
    if isinstance(scenario.redundant, SelectedJoints):
        check.Fail(
            "tool_orientation",
            "needs the null-space redundancy (redundant: !NullSpace {...} or none): the "
            "selected joints' PD would fight the tool axis",
        )


def ValidateForArm(scenario: Scenario, num_joints: int, *, where: str = "scenario") -> None:
    """The checks that need the arm's joint count N: list lengths and joint indices.

    `ValidateScenario` runs them when `initial_positions` gives N; the factory runs them
    once the arm is loaded.

    Raises:
        ScenarioError: naming the key path and `where`.
    """
    check = Checker(where)
    if num_joints < 3:
        check.Fail("arm", f"needs at least 3 actuated joints for the 3D task, got {num_joints}")
    if scenario.tool_orientation is not None and num_joints < 5:
        check.Fail(
            "tool_orientation",
            f"holding the tool axis needs an arm of at least 5 joints (3 for the point, 2 for "
            f"the axis); this one has {num_joints}",
        )
    if scenario.initial_positions is not None:
        check.Vector("initial_positions", scenario.initial_positions, num_joints)
    if scenario.initial_velocities is not None:
        check.Vector("initial_velocities", scenario.initial_velocities, num_joints)
    config = scenario.redundant
    if isinstance(config, SelectedJoints):
        for j in config.joints:
            if not 0 <= j < num_joints:
                check.Fail(
                    "redundant.joints",
                    f"joint {j} does not exist: the arm has joints 0 to {num_joints - 1}",
                )
        if len(config.joints) != num_joints - 3:
            check.Fail(
                "redundant.joints",
                f"a {num_joints}-joint arm leaves {num_joints - 3} joint(s) to the redundant "
                f"PD (the task takes 3), got {len(config.joints)}: {config.joints}",
            )
    if isinstance(config, NullSpace) and config.posture is not None:
        check.Vector("redundant.posture", config.posture, num_joints)
    ValidateUncertaintyForArm(check, scenario.uncertainty, num_joints)
    friction = scenario.friction
    if friction is not None and len(friction.joints) not in (1, num_joints):
        check.Fail(
            "friction.joints",
            f"has {len(friction.joints)} entries: give one per joint ({num_joints}) or a single "
            "entry for every joint",
        )


def _ValidateSampledData(check: Checker, scenario: Scenario) -> None:
    for name in ("sampled_data_linearization", "delay_compensation"):
        check.Bool(name, getattr(scenario, name))
    delay = scenario.computation_delay
    if isinstance(delay, bool) or delay not in (0, 1):
        check.Fail("computation_delay", f"must be 0 or 1 (samples), got {delay!r}")
    if delay and not scenario.control_period > 0:
        check.Fail("computation_delay", "needs a sampled controller (control_period > 0)")


def SelectorPeriod(scenario: Scenario) -> float:
    """The facet selector's update period (s): `selection.period`, else the control period,
    else (continuous control) the log period."""
    if scenario.selection.period is not None:
        return float(scenario.selection.period)
    if scenario.control_period > 0:
        return float(scenario.control_period)
    return float(scenario.log_period)


def _ValidateSelection(check: Checker, scenario: Scenario) -> None:
    selection = scenario.selection
    if selection.fixed_facet is not None:
        if isinstance(selection.fixed_facet, bool) or not isinstance(selection.fixed_facet, int):
            check.Fail(
                "selection.fixed_facet", f"must be a facet index, got {selection.fixed_facet!r}"
            )
        if selection.fixed_facet < 0:
            check.Fail("selection.fixed_facet", f"must be >= 0, got {selection.fixed_facet}")
    if selection.fixed_facet_normal is not None:
        normal = check.Vector("selection.fixed_facet_normal", selection.fixed_facet_normal, 3)
        if not np.linalg.norm(normal) > 0:
            check.Fail("selection.fixed_facet_normal", "must be a non-zero direction")
    check.Positive("selection.dwell_time", selection.dwell_time)
    check.Positive("selection.epsilon", selection.epsilon)
    if selection.period is not None:
        check.Positive("selection.period", selection.period)
    check.Nonnegative("selection.hysteresis", selection.hysteresis)
    check.Nonnegative("selection.hysteresis_speed", selection.hysteresis_speed)
    period = SelectorPeriod(scenario)
    if not selection.dwell_time >= period - 1e-12:
        check.Fail(
            "selection.dwell_time",
            f"{selection.dwell_time} s is shorter than the selector period {period} s",
        )
    check.Choice("selection.distance_method", selection.distance_method, DISTANCE_METHODS)
    check.Choice("selection.ridge_score", selection.ridge_score, RIDGE_SCORES)


def _ValidateFriction(check: Checker, friction: JointFriction | None) -> None:
    if friction is None:
        return
    check.Choice("friction.implementation", friction.implementation, FRICTION_IMPLEMENTATIONS)
    for k, joint in enumerate(friction.joints):
        if not isinstance(joint, LuGreParameters):
            check.Fail(f"friction.joints[{k}]", f"must be LuGre parameters, got {joint!r}")
        for field, requirement in joint.Problems()[:1]:  # the systems' own checks
            check.Fail(
                f"friction.joints[{k}].{field}", f"{requirement}, got {getattr(joint, field)!r}"
            )


def _ValidateSimulator(check: Checker, settings: SimulatorSettings) -> None:
    from pydrake.systems.analysis import GetIntegrationSchemes

    if not isinstance(settings, SimulatorSettings):
        check.Fail(
            "simulator",
            f"must be a SimulatorSettings, got {type(settings).__name__} (Drake's "
            "SimulatorConfig does not pickle: give its fields to SimulatorSettings)",
        )
    check.Choice(
        "simulator.integration_scheme", settings.integration_scheme, GetIntegrationSchemes()
    )
    check.Positive("simulator.max_step_size", settings.max_step_size)
    check.Positive("simulator.accuracy", settings.accuracy)
    check.Nonnegative("simulator.target_realtime_rate", settings.target_realtime_rate)
