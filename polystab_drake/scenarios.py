"""Typed scenarios: a YAML file in `diagrams/` describes one experiment.

`LoadScenario` checks the file against the `Scenario` dataclass with Drake's
`yaml_load_typed`: a misspelled key is an error that names the key. Scenarios are plain data
(picklable), so a sweep can ship them to workers that each build their own diagram.

Variants (polytope kind, transversal law, tangential task) are YAML tags::

    polytope: !Box {lower: [-1, -0.1, -1], upper: [1, 0.5, 1]}
    transversal: !LQR {state_cost: 10, input_cost: 1}
    tangential: !DampedMotion {damping: 0.1}
"""

import dataclasses as dc
import math
import os
from pathlib import Path
from typing import Union

import numpy as np
from pydrake.common.yaml import yaml_load_typed
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.systems.analysis import SimulatorConfig

from polystab_drake.geometry import Polytope, PolytopeError
from polystab_drake.robustness import PID, JointFriction, LyapunovRedesign  # noqa: F401


class ScenarioError(ValueError):
    """A scenario file or value is malformed; the message names the problem."""


# --- polytopes (task-frame coordinates, metres) ----------------------------------------------
@dc.dataclass
class Box:
    """An axis-aligned box [lower, upper] (a plane is one facet of a large box)."""

    lower: list[float] = dc.field(default_factory=lambda: [0.1, 0.1, 0.1])
    upper: list[float] = dc.field(default_factory=lambda: [0.2, 0.2, 0.2])


@dc.dataclass
class Sphere:
    """A polytope approximation of a sphere with about `num_facets` facets."""

    center: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    radius: float = 0.05
    num_facets: int = 1200


@dc.dataclass
class Vertices:
    """The convex hull of points (K x 3)."""

    points: list[list[float]] = dc.field(default_factory=list)


@dc.dataclass
class Halfspaces:
    """{y : normals[i] . y + offsets[i] <= 0 for all i}."""

    normals: list[list[float]] = dc.field(default_factory=list)
    offsets: list[float] = dc.field(default_factory=list)


@dc.dataclass
class MeshFile:
    """The convex hull of an OBJ or STL file (relative paths: from the scenario file)."""

    filename: str = ""
    scale: float = 1.0


PolytopeConfig = Union[Box, Sphere, Vertices, Halfspaces, MeshFile]  # noqa: UP007 (yaml_load_typed reads typing.Union variants)


# --- controllers ---------------------------------------------------------------------------
@dc.dataclass
class PD:
    """Transversal PD, v = -kp xi1 - kd xi2 (table 5.2: 9 / 6)."""

    kp: float = 9.0
    kd: float = 6.0


@dc.dataclass
class LQR:
    """Transversal LQR for the double integrator (fig. 5.13: Q = 10 I, R = 1)."""

    state_cost: float = 10.0
    input_cost: float = 1.0


TransversalConfig = Union[PD, LQR, PID, LyapunovRedesign]  # noqa: UP007


@dc.dataclass
class PointTarget:
    """Tangential PD to a target point of the task frame (section 5.3.1: kp 1, kd 2)."""

    target: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    kp: float = 1.0
    kd: float = 2.0


@dc.dataclass
class DampedMotion:
    """Damped motion along the surface, v = -b eta2 (section 4.3)."""

    damping: float = 0.1


@dc.dataclass
class Circle:
    """A circle on one facet (section 5.2.1): centre on the facet, radius (m)."""

    center: list[float] = dc.field(default_factory=lambda: [0.075, -0.1, -0.15])
    radius: float = 0.05
    level_set: str = "distance"
    """rho = |eta1 - c| - r ("distance") or the thesis's |eta1 - c|^2 - r^2 ("squared")."""


@dc.dataclass
class Polyline:
    """A closed polyline of way-points on the surface; every ridge crossing is a way-point."""

    way_points: list[list[float]] = dc.field(default_factory=list)


SurfacePathConfig = Union[Circle, Polyline]  # noqa: UP007


@dc.dataclass
class PathFollowing:
    """Nested TFL path following (eq. 4.3-4.6; table 5.3: 9 / 6 on eps, Kd 6 on the speed)."""

    path: SurfacePathConfig = dc.field(default_factory=Circle)
    speed: float = 0.01
    """Speed along the path (m/s); positive runs counter-clockwise about the normal."""
    kp: float = 9.0
    kd: float = 6.0
    kd_speed: float = 6.0
    ridge_slowdown: float = 0.0
    """Arc length (m) before a ridge over which the speed falls; 0 keeps it constant."""
    ridge_speed_fraction: float = 0.3
    """The fraction of `speed` kept at the ridge when `ridge_slowdown` > 0."""
    ki: float = 0.0
    """Integral gain on eps1 (table 5.4: 12); 0 keeps the nominal PD law, needs ki < kp kd."""
    integral_limit: float = math.inf
    """Anti-windup clamp on |integral(eps1)| (m s)."""
    redesign_bound: float = 0.0
    """rho (m/s^2) of the Lyapunov redesign on (eps1, eps2); 0 turns the redesign off."""
    redesign_boundary_layer: float = 0.2
    """mu (m/s^2, as rho |w|): the redesign is linear, gain rho^2 / mu, for rho |w| < mu."""
    ki_speed: float = 0.0
    """Integral gain on the arc-rate error (1/s^2; table 5.4: 0, the nominal speed law)."""
    speed_integral_limit: float = math.inf
    """Anti-windup clamp on |integral(arc rate - speed)| (m)."""
    route_kp: float = 1.0
    """On a facet without a path piece: kp of the point law to the next ridge mid-point."""
    route_kd: float = 2.0
    """On a facet without a path piece: kd of the point law to the next ridge mid-point."""


@dc.dataclass
class Tracking:
    """Exosystem tracking (section 4.3.1): of a straight line on the fixed facet (ex. 4.3.2,
    fig. 4.5), or, with `way_points`, of a polyline on the polytope's surface across facets
    (the switching selector picks the facet; systems/tracking.py SurfaceExosystemTracking)."""

    start: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """The reference's position at t = 0 (task frame, on the facet)."""
    velocity: list[float] = dc.field(default_factory=lambda: [0.01, 0.0, 0.0])
    """The reference's constant velocity (task frame, m/s); its normal part is dropped."""
    poles: list[float] = dc.field(default_factory=lambda: [-10.0, -10.0, -10.0, -10.0])
    """Closed-loop poles of the tracking error, two per tangential axis (1/s)."""
    way_points: list[list[float]] | None = None
    """A polyline on the surface (task frame), a way-point at every ridge crossing, run from the
    first way-point at `speed`; None tracks the straight line of `start` and `velocity`."""
    speed: float = 0.02
    """The polyline reference's speed (m/s; the mean speed if `rest_at_way_points`); unused
    without `way_points`."""
    rest_at_way_points: bool = False
    """Run each polyline segment rest to rest (quintic time scaling, same segment durations):
    no velocity jump at the ridges, so the tracking error stays at the hold's."""
    transversal_reference: bool = True
    """With `way_points`: feed the reference's normal part to the transversal controller
    (error xi1 - (a r + b), xi2 - a rdot, plus a rddot), so that switching facets ahead of
    the reference does not pull the end-effector off it; False regulates xi1 -> 0 only."""


TangentialConfig = Union[PointTarget, DampedMotion, PathFollowing, Tracking]  # noqa: UP007


@dc.dataclass
class RedundantJoints:
    """The joints the task leaves free (the wrist), held by a PD (table 5.1: 16 / 8)."""

    joints: list[int] = dc.field(default_factory=lambda: [3])
    setpoints: list[float] | None = None
    """Joint set-points (rad); None holds the initial positions."""
    kp: float = 16.0
    kd: float = 8.0


@dc.dataclass
class FacetSelection:
    """Which facet is stabilized: a fixed one, or the switching selector (Algorithm 3.2.1)."""

    fixed_facet: int | None = None
    """A facet index to hold; None switches with the selector."""
    fixed_facet_normal: list[float] | None = None
    """Alternatively, the facet whose outward normal is closest to this direction."""
    dwell_time: float = 0.15
    """t_d (s): no switch within this time of the last one; at least the update period."""
    epsilon: float = 0.01
    """Near-surface tolerance (m): within it the ridge rule (Algorithm 3.2.3) chooses."""
    period: float | None = None
    """Selector update period (s); None: the control period (the log period if continuous)."""
    hysteresis: float = 0.001
    """Anti-chattering margin h: keep the current facet unless the candidate's ridge score
    (m, m/s) or, far from P, its distance (m) is better by more than h; 0 = the thesis."""
    hysteresis_speed: float = 0.005
    """Lemma 3.2.2's velocity test is decisive only beyond this outward speed (m/s): slower
    motion counts as restricted (unless y is outside the facet's plane by more than
    `hysteresis`), so a point resting on or near a ridge keeps its facet."""
    distance_method: str = "exact"
    """Closest-facet method far from P: "exact", "projection" (B.1.1) or "qp" (B.2.1)."""
    ridge_score: str = "transversal"
    """Algorithm 3.2.3's score: "transversal" ||(a_j ydot, a_j y + b_j)|| (the thesis's text),
    or "printed" ||(Q_j ydot, a_j y + b_j)|| (its formula as printed)."""


@dc.dataclass
class TaskFrame:
    """The task frame T (the polytope's frame) in the arm's world frame."""

    translation: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy_degrees: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])

    def ToRigidTransform(self) -> RigidTransform:
        return RigidTransform(RollPitchYaw(np.radians(self.rpy_degrees)), self.translation)


@dc.dataclass
class ExternalForce:
    """A force on the end-effector point during [start, end) (fig. 5.28's push)."""

    force: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """The force (N), task frame."""
    start: float = 0.0
    """When it starts (s)."""
    end: float = 0.0
    """When it ends (s)."""


def _DefaultSimulatorConfig() -> SimulatorConfig:
    return SimulatorConfig(integration_scheme="runge_kutta3", accuracy=1e-6, max_step_size=0.01)


@dc.dataclass
class Scenario:
    """One experiment: the part, where it sits, how the arm starts, and the controller."""

    name: str = ""
    """A short name, used in plots and recordings."""
    description: str = ""
    polytope: PolytopeConfig = dc.field(default_factory=Box)
    task_frame: TaskFrame = dc.field(default_factory=TaskFrame)
    initial_positions: list[float] = dc.field(default_factory=lambda: [0.0, 0.6, -1.2, -0.9])
    """Joint positions at t = 0 (rad)."""
    initial_velocities: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0])
    """Joint velocities at t = 0 (rad/s)."""
    initial_end_effector_velocity: list[float] | None = None
    """If set, the end-effector velocity at t = 0 in the task frame (m/s), redundant joints at
    rest; it replaces `initial_velocities`."""
    duration: float = 5.0
    """Simulated time (s)."""
    control_period: float = 0.01
    """Zero-order-hold period of the controller (s); 0 runs it in continuous time."""
    log_period: float = 0.01
    """Sampling period of the log when the controller is continuous (s)."""
    # --- sampled-data control (issue 14) ---
    sampled_data_linearization: bool = True
    """With control_period > 0: compute the held torque from the model terms at the predicted
    mid-period state, so the sampled loop is the designed one (docs/sampled_data.md)."""
    computation_delay: int = 0
    """Samples (0 or 1) between sampling the state and applying the torque computed from it."""
    delay_compensation: bool = True
    """With computation_delay 1: compute the torque for the state predicted one period ahead."""
    # --- end sampled-data control ---
    transversal: TransversalConfig = dc.field(default_factory=PD)
    tangential: TangentialConfig = dc.field(default_factory=DampedMotion)
    redundant: RedundantJoints = dc.field(default_factory=RedundantJoints)
    selection: FacetSelection = dc.field(default_factory=FacetSelection)
    external_force: ExternalForce | None = None
    """An external force on the end-effector (a disturbance the controller does not know)."""
    min_singular_value: float = 1e-3
    """The simulation stops with a named error when the decoupling matrix's smallest singular
    value falls below this."""
    divergence_distance: float = 1.0
    """The simulation stops with a named error when the end-effector is farther than this from
    the polytope's surface (m)."""
    simulator: SimulatorConfig = dc.field(default_factory=_DefaultSimulatorConfig)
    friction: JointFriction | None = None
    """LuGre joint friction between the controller and the plant (None: frictionless)."""
    torque_limits: bool = True
    """Saturate the joint torques at the plant's actuator effort limits."""
    source_directory: str = ""
    """Set by LoadScenario: the scenario file's folder, for relative mesh paths."""


def LoadScenario(
    *,
    filename: str | os.PathLike | None = None,
    data: str | None = None,
    scenario_name: str | None = None,
) -> "Scenario":
    """Loads and checks a scenario from a YAML file or string.

    Args:
        filename: a YAML file (for example ``diagrams/plane_point.yaml``). Names that are not
            found as given are also looked up among the scenarios shipped with the package.
        data: YAML text, instead of (or, with `filename`, overriding) the file.
        scenario_name: the top-level key to read, for files holding several scenarios.

    Raises:
        ScenarioError: the file is missing or malformed, a key is unknown, or a value is out
            of range; the message names the file and the problem.
    """
    if filename is None and data is None:
        raise ScenarioError("LoadScenario needs a filename or data")
    where = "scenario data"
    scenario = Scenario()
    try:
        if filename is not None:
            path = ResolveScenarioPath(filename)
            where = str(path)
            scenario = yaml_load_typed(
                schema=Scenario, filename=str(path), child_name=scenario_name, defaults=scenario
            )
            scenario.source_directory = str(path.parent)
        if data is not None:
            scenario = yaml_load_typed(
                schema=Scenario, data=data, child_name=scenario_name, defaults=scenario
            )
    except (RuntimeError, ValueError, TypeError, KeyError) as error:
        raise ScenarioError(f"{where}: {error}") from error
    ValidateScenario(scenario, where=where)
    return scenario


def ScenarioNamesInFile(filename: str | os.PathLike) -> list[str | None]:
    """[None] for a one-scenario file; the top-level keys of a multi-scenario file (one whose
    top-level mapping has no `name` but holds mappings), for `LoadScenario(scenario_name=)`.
    """
    import yaml

    class _Loader(yaml.SafeLoader):
        pass

    # Scenario files use Drake's variant tags (!Box, !PD, ...): read them as plain data.
    _Loader.add_multi_constructor("!", lambda loader, suffix, node: None)
    path = ResolveScenarioPath(filename)
    try:
        top = yaml.load(path.read_text(), Loader=_Loader)
    except yaml.YAMLError as error:
        raise ScenarioError(f"{path}: not valid YAML: {error}") from error
    if not isinstance(top, dict):
        raise ScenarioError(f"{path}: a scenario file holds a mapping, got {type(top).__name__}")
    if "name" in top or not any(isinstance(value, dict) for value in top.values()):
        return [None]
    return [key for key, value in top.items() if isinstance(value, dict)]


def ResolveScenarioPath(filename: str | os.PathLike) -> Path:
    """The scenario file's path: as given, else among the package's shipped `diagrams/`."""
    path = Path(filename)
    if path.is_file():
        return path
    from importlib.resources import files

    shipped = Path(str(files("polystab_drake.diagrams"))) / path.name
    if shipped.is_file():
        return shipped
    raise ScenarioError(f"scenario file {filename} does not exist")


def _Check(condition: bool, where: str, message: str):
    if not condition:
        raise ScenarioError(f"{where}: {message}")


def ValidateScenario(scenario: Scenario, *, where: str = "scenario") -> None:
    """Checks values the schema cannot: sizes, signs, finite numbers."""

    def finite(values, name, size=None):
        array = np.asarray(values, dtype=float)
        _Check(np.all(np.isfinite(array)), where, f"{name} must be finite, got {values}")
        if size is not None:
            _Check(array.size == size, where, f"{name} needs {size} numbers, got {array.size}")

    finite(scenario.initial_positions, "initial_positions")
    finite(scenario.initial_velocities, "initial_velocities", len(scenario.initial_positions))
    if scenario.initial_end_effector_velocity is not None:
        finite(scenario.initial_end_effector_velocity, "initial_end_effector_velocity", 3)
    finite(scenario.task_frame.translation, "task_frame.translation", 3)
    finite(scenario.task_frame.rpy_degrees, "task_frame.rpy_degrees", 3)
    _Check(scenario.duration > 0, where, f"duration must be positive, got {scenario.duration}")
    _Check(
        scenario.control_period >= 0,
        where,
        f"control_period must be >= 0 (0 = continuous), got {scenario.control_period}",
    )
    _Check(
        scenario.log_period > 0, where, f"log_period must be positive, got {scenario.log_period}"
    )
    if isinstance(scenario.tangential, PointTarget):
        finite(scenario.tangential.target, "tangential.target", 3)
    if isinstance(scenario.tangential, Tracking) and scenario.tangential.way_points is not None:
        way_points = scenario.tangential.way_points
        _Check(len(way_points) >= 2, where, "tangential.way_points needs at least two points")
        for k, point in enumerate(way_points):
            finite(point, f"tangential.way_points[{k}]", 3)
        speed = scenario.tangential.speed
        _Check(
            np.isfinite(speed) and speed > 0, where, f"tangential.speed must be > 0, got {speed}"
        )
    if isinstance(scenario.tangential, Tracking) and scenario.tangential.way_points is None:
        _Check(
            not scenario.tangential.rest_at_way_points,
            where,
            "tangential.rest_at_way_points needs tangential.way_points (the straight-line "
            "exosystem has no way-points to rest at)",
        )
    if scenario.redundant.setpoints is not None:
        finite(scenario.redundant.setpoints, "redundant.setpoints", len(scenario.redundant.joints))
    _ValidateSelection(scenario, where)
    _ValidateSampledData(scenario, where)
    force = scenario.external_force
    if force is not None:
        finite(force.force, "external_force.force", 3)
        _Check(
            0 <= force.start <= force.end,
            where,
            f"external_force needs 0 <= start <= end, got start {force.start}, end {force.end}",
        )


def _ValidateSampledData(scenario: Scenario, where: str) -> None:
    # Sampled-data control (issue 14).
    for name in ("sampled_data_linearization", "delay_compensation"):
        value = getattr(scenario, name)
        _Check(isinstance(value, bool), where, f"{name} must be true or false, got {value!r}")
    delay = scenario.computation_delay
    _Check(delay in (0, 1), where, f"computation_delay must be 0 or 1 (samples), got {delay}")
    _Check(
        delay == 0 or scenario.control_period > 0,
        where,
        "computation_delay needs a sampled controller (control_period > 0)",
    )


def SelectorPeriod(scenario: Scenario) -> float:
    """The facet selector's update period (s): `selection.period`, else the control period,
    else (continuous control) the log period."""
    if scenario.selection.period is not None:
        return float(scenario.selection.period)
    if scenario.control_period > 0:
        return float(scenario.control_period)
    return float(scenario.log_period)


def _ValidateSelection(scenario: Scenario, where: str) -> None:
    from polystab_drake.systems.selector import DISTANCE_METHODS, RIDGE_SCORES

    selection = scenario.selection
    for name in ("dwell_time", "epsilon"):
        value = getattr(selection, name)
        _Check(
            np.isfinite(value) and value > 0,
            where,
            f"selection.{name} must be positive, got {value}",
        )
    if selection.period is not None:
        _Check(
            np.isfinite(selection.period) and selection.period > 0,
            where,
            f"selection.period must be positive (or null), got {selection.period}",
        )
    for name in ("hysteresis", "hysteresis_speed"):
        value = getattr(selection, name)
        _Check(
            np.isfinite(value) and value >= 0,
            where,
            f"selection.{name} must be >= 0, got {value}",
        )
    period = SelectorPeriod(scenario)
    _Check(
        selection.dwell_time >= period - 1e-12,
        where,
        f"selection.dwell_time {selection.dwell_time} s is shorter than the selector period "
        f"{period} s",
    )
    _Check(
        selection.distance_method in DISTANCE_METHODS,
        where,
        f"selection.distance_method must be one of {DISTANCE_METHODS}, got "
        f"{selection.distance_method!r}",
    )
    _Check(
        selection.ridge_score in RIDGE_SCORES,
        where,
        f"selection.ridge_score must be one of {RIDGE_SCORES}, got {selection.ridge_score!r}",
    )


def MakePolytope(scenario: Scenario) -> Polytope:
    """Builds the scenario's polytope (task-frame coordinates)."""
    config = scenario.polytope
    try:
        if isinstance(config, Box):
            return Polytope.box(config.lower, config.upper)
        if isinstance(config, Sphere):
            return Polytope.sphere(config.center, config.radius, config.num_facets)
        if isinstance(config, Vertices):
            return Polytope.from_vertices(np.asarray(config.points, dtype=float))
        if isinstance(config, Halfspaces):
            return Polytope.from_halfspaces(
                np.asarray(config.normals, dtype=float), np.asarray(config.offsets, dtype=float)
            )
        if isinstance(config, MeshFile):
            path = Path(config.filename)
            if not path.is_absolute():
                path = Path(scenario.source_directory or ".") / path
            polytope = Polytope.from_mesh(path)
            if config.scale != 1.0:
                polytope = Polytope.from_vertices(polytope.vertices * config.scale)
            return polytope
    except PolytopeError as error:
        raise ScenarioError(f"scenario {scenario.name!r}: polytope: {error}") from error
    raise ScenarioError(f"unknown polytope kind {type(config).__name__}")
