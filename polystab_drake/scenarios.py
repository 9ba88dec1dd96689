"""The scenario schema: a YAML file in `diagrams/` describes one experiment.

This module is the whole schema and nothing else: the config dataclasses, their validation
and `LoadScenario`. It builds no system; `polystab_drake.factory` is the one place that
turns a `Scenario` into a diagram (docs/design.md).

`LoadScenario` reads a file with Drake's `yaml_load_typed` (a misspelled key is an error
that names it) and then checks every value it can without simulating: signs, finiteness,
index ranges, list lengths, enum strings, the polytope constructible. Every problem is a
`ScenarioError` naming the key path (``transversal.kp``) and the file. Scenarios are plain
data: they pickle and compare equal, so a sweep can ship them to worker processes.

Variants (polytope kind, transversal law, tangential task) are YAML tags::

    polytope: !Box {lower: [-1, -0.1, -1], upper: [1, 0.5, 1]}
    transversal: !LQR {state_cost: 10, input_cost: 1}
    tangential: !DampedMotion {damping: 0.1}

A file may hold several scenarios, one per top-level key, sharing a base through YAML
anchors and merge keys (``<<: *base``); its ``templates:`` list names the keys that are
bases only, not runnable scenarios.
"""

# No `from __future__ import annotations`: yaml_load_typed reads the dataclass field types
# at run time and does not resolve string annotations.
import dataclasses as dc
import math
import os
from pathlib import Path
from typing import Union

import numpy as np
from pydrake.common.yaml import yaml_load_typed

from polystab_drake.geometry import Polytope, PolytopeError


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


@dc.dataclass
class PID:
    """Transversal PID, v = -kp xi1 - kd xi2 - ki integral(xi1) (table 5.4: 9 / 12 / 6)."""

    kp: float = 9.0
    ki: float = 12.0
    kd: float = 6.0
    integral_limit: float = math.inf
    """Anti-windup clamp on |integral(xi1)| (m s)."""
    reset_on_facet_switch: bool = False
    """Zero the integral when the selected facet changes (else it is kept)."""


@dc.dataclass
class LyapunovRedesign:
    """PID (PD if ki = 0) plus Khalil's Lyapunov redesign, eq. (3.23) as corrected in
    docs/thesis_corrections.md.

    Table 5.5 (mu 0.2, K0 20, K1 70, K2 70) is for the hardware's units and its form of the
    law; here: K0, an extra proportional gain, is part of `kp`; K1, the magnitude of the
    saturated term, is `bound` (rho, m/s^2), which must exceed the friction's acceleration
    along the normal; the inner slope K2 becomes rho^2 / mu with mu = `boundary_layer`.
    """

    kp: float = 9.0
    ki: float = 12.0
    kd: float = 6.0
    bound: float = 1.0
    """rho (m/s^2): the bound on the disturbance acceleration."""
    boundary_layer: float = 0.2
    """mu (m/s^2): the redesign is linear, of gain rho^2 / mu on w = 2 B'P xi, for rho |w| < mu."""
    integral_limit: float = math.inf
    """Anti-windup clamp on |integral(xi1)| (m s)."""
    reset_on_facet_switch: bool = False
    """Zero the integral when the selected facet changes (else it is kept)."""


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
class SelectedJoints:
    """The thesis's redundancy: the joints the task leaves free (the wrist), each held by a
    PD (table 5.1: 16 / 8); D = [J; S] must be square, so N - 3 joints are listed."""

    joints: list[int] = dc.field(default_factory=lambda: [3])
    """Velocity indices of the held joints (N - 3 of them; [] for a 3-joint arm)."""
    setpoints: list[float] | None = None
    """Joint set-points (rad); None holds the initial positions."""
    kp: float = 16.0
    kd: float = 8.0


RedundantJoints = SelectedJoints
"""The former name of `SelectedJoints`."""


@dc.dataclass
class NullSpace:
    """Redundancy for any N >= 3: a joint-space posture PD acting only in the null space of
    the task Jacobian, dynamically consistent (it puts no acceleration on y), so the
    feedback linearization of (xi, eta) stays exact (docs/arms.md)."""

    posture: list[float] | None = None
    """The posture (rad, one per joint); None: the initial joint positions."""
    kp: float = 16.0
    """Posture stiffness (1/s^2)."""
    kd: float = 8.0
    """Posture damping (1/s)."""


RedundancyConfig = Union[SelectedJoints, NullSpace]  # noqa: UP007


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
class NormalToFacet:
    """Hold the tool axis along the part's inward normal (or at `tilt_degrees` to it, leaning
    towards `tilt_towards`): two more feedback-linearized outputs with a PD of their own;
    needs >= 5 joints and the null-space redundancy (docs/arms.md, "The tool axis").

    The target is the selected facet's normal; after each switch it turns from where it was
    to the new facet's normal over `blend_time` seconds (a quintic: no jump in rate or
    acceleration). On a finely faceted part (a tessellated sphere), `smoothing` > 0 instead
    makes it the normal smoothed over that length (the soft maximum of the facet planes),
    which follows the end-effector across facets without a staircase."""

    axis: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 1.0])
    """The tool axis in the end-effector frame (normalized)."""
    kp: float = 9.0
    """PD stiffness on the two axis angles (1/s^2)."""
    kd: float = 6.0
    """PD damping on the two axis angles (1/s)."""
    tilt_degrees: float = 0.0
    """The held angle between the tool axis and the inward normal (degrees, |tilt| < 90)."""
    blend_time: float = 0.5
    """Seconds the target takes to turn to the new facet's normal after a switch (peak rate
    1.875 x angle / blend_time); 0: it jumps."""
    smoothing: float = 0.0
    """The normal's smoothing length L (m), instead of the per-facet blend; at s from a
    ridge the target is within about exp(-s / L) rad of the facet's normal. 0: off."""
    tilt_towards: list[float] | None = None
    """A task-frame direction; the tilt leans towards its projection onto the tangent plane,
    and it fixes the frame of the two angles (it must stay more than 15 degrees from the
    normal). None: z, or y if the start's target is within 45 degrees of z (then x)."""


@dc.dataclass
class FixedDirection:
    """Hold the tool axis along a fixed task-frame direction (a vertical drill, a camera),
    whatever the facet; as `NormalToFacet` otherwise."""

    axis: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 1.0])
    """The tool axis in the end-effector frame (normalized)."""
    direction: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, -1.0])
    """The target direction in the task frame (normalized)."""
    kp: float = 9.0
    kd: float = 6.0


ToolOrientationConfig = Union[NormalToFacet, FixedDirection]  # noqa: UP007


@dc.dataclass
class TaskFrame:
    """The task frame T (the polytope's frame) in the arm's world frame."""

    translation: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """p_WT (m)."""
    rpy_degrees: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """R_WT as roll, pitch, yaw (degrees)."""


@dc.dataclass
class Auto:
    """Place the task frame where the arm works best on the part: the translation that
    maximizes the smallest singular value of the task Jacobian over sampled surface points
    (and the path, when there is one), within joint limits (docs/arms.md)."""

    rpy_degrees: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """R_WT, kept fixed (degrees)."""
    samples: int = 24
    """Surface points sampled for the margin."""
    min_margin: float = 0.02
    """The smallest acceptable margin (m/rad, a singular value of J); below it, an error."""


TaskFrameConfig = Union[TaskFrame, Auto]  # noqa: UP007


@dc.dataclass
class Pose:
    """A pose: translation (m) and roll, pitch, yaw (degrees)."""

    translation: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    rpy_degrees: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])


@dc.dataclass
class Urdf:
    """A fully actuated arm from a URDF file (docs/arms.md); the default is ours, the
    4-joint arm of `models/`."""

    filename: str = "package://polystab_drake/models/polystab_arm.urdf"
    """A path relative to the scenario file, an absolute path, or a package:// URI
    (``package://polystab_drake/...`` for ours, ``package://example-robot-data/...`` with the
    [arms] extra)."""
    end_effector_frame: str = "end_effector"
    """The frame whose origin, plus `end_effector_offset`, is the controlled point y."""
    end_effector_offset: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """The controlled point in `end_effector_frame` (m)."""
    base_frame: str = "base_link"
    """The frame welded to the world."""
    base_pose: Pose = dc.field(default_factory=Pose)
    """The base frame's pose in the world."""
    weld_joints: list[str] = dc.field(default_factory=list)
    """Joints to weld at zero (grippers' fingers, mimic joints): not part of the arm."""


OUR_ARM_JOINTS = 4
"""The joint count of the default arm (`models/polystab_arm.urdf`), known without loading it."""
OUR_ARM_START = [0.0, 0.6, -1.2, -0.9]
"""The default arm's start when a scenario gives none (rad)."""


def IsOurArm(config) -> bool:
    """True for the default arm of `models/` (whose wrist PD is the thesis's redundancy)."""
    return type(config) is Urdf and dc.asdict(config) == dc.asdict(Urdf())


@dc.dataclass
class Sdf(Urdf):
    """A fully actuated arm from an SDFormat file (fields as `Urdf`)."""


ArmConfig = Union[Urdf, Sdf]  # noqa: UP007


@dc.dataclass
class ExternalForce:
    """A force on the end-effector point during [start, end) (fig. 5.28's push)."""

    force: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """The force (N), task frame."""
    start: float = 0.0
    """When it starts (s)."""
    end: float = 0.0
    """When it ends (s)."""


@dc.dataclass
class LuGreJoint:
    """LuGre friction parameters of one joint (section 3.4.1; SI units, torques in N m).

    The defaults describe a small geared lab-arm joint: breakaway torque 0.5 N m, sliding
    torque 0.3 N m, a pre-sliding range Fs / sigma0 = 0.5 mrad.
    """

    stiffness: float = 1.0e3
    """sigma0, bristle stiffness (N m/rad). > 0."""
    damping: float = 1.0
    """sigma1, bristle damping (N m s/rad). >= 0."""
    viscous: float = 0.05
    """sigma2, viscous friction coefficient (N m s/rad). >= 0."""
    coulomb: float = 0.3
    """Fc, Coulomb (sliding) friction torque (N m). 0 <= Fc <= Fs."""
    stiction: float = 0.5
    """Fs, static (breakaway) friction torque (N m). > 0."""
    stribeck_velocity: float = 0.05
    """v_s, Stribeck velocity (rad/s), the thesis's 1 / alpha. > 0."""
    stribeck_exponent: float = 1.0
    """Exponent of |v| / v_s in s(v): 1 is the thesis's eq. (3.22), 2 Canudas de Wit's. > 0."""


@dc.dataclass
class JointFriction:
    """LuGre friction on the arm's joints (section 3.4.1), unknown to the controller."""

    joints: list[LuGreJoint] = dc.field(default_factory=lambda: [LuGreJoint()])
    """One entry per joint in the plant's velocity order, or a single entry for every joint."""
    implementation: str = "symbolic"
    """"symbolic" (a C++-evaluated SymbolicVectorSystem, ~5x cheaper) or "python" (the
    LuGreFriction LeafSystem)."""


@dc.dataclass
class Uncertainty:
    """How the simulated arm differs from the controller's model (model mismatch).

    The controller keeps the nominal model (the arm's URDF, the scenario's friction is unknown
    to it anyway); the simulated plant is perturbed. For a single run these are the drawn
    numbers; a sweep (docs/sweeps.md) draws them per run from ranges under the same keys.
    Per-link lists hold one entry per moving link (= per joint, in the plant's order) or a
    single entry for every link.
    """

    mass: list[float] = dc.field(default_factory=lambda: [0.0])
    """Relative mass error per link: the simulated link's mass and rotational inertia are the
    nominal ones times (1 + mass). > -1."""
    com: list[list[float]] = dc.field(default_factory=lambda: [[0.0, 0.0, 0.0]])
    """Centre-of-mass offset per link (m, [x, y, z] in the link's frame), added to the
    nominal centre of mass (the rotational inertia about the centre of mass is kept)."""
    friction: list[float] = dc.field(default_factory=lambda: [0.0])
    """Relative LuGre error per joint: stiffness, damping, viscous, Coulomb and stiction
    torques times (1 + friction) (the Stribeck velocity and exponent kept). > -1; non-zero
    needs the scenario's `friction`."""
    position_noise: float = 0.0
    """Standard deviation (rad) of white Gaussian noise on the measured joint positions,
    drawn at the control period (the log period if continuous)."""
    velocity_noise: float = 0.0
    """Standard deviation (rad/s) of the noise on the measured joint velocities."""
    noise_seed: int = 0
    """Seed of the measurement noise: the same seed, the same noise."""
    delay: float = 0.0
    """Measurement delay (s) between the plant's state and the controller, rounded to whole
    control periods (log periods if continuous); a non-zero delay is at least one period."""


@dc.dataclass
class SimulatorSettings:
    """The integrator (the fields of Drake's `SimulatorConfig`, as plain picklable data)."""

    integration_scheme: str = "runge_kutta3"
    """One of `pydrake.systems.analysis.GetIntegrationSchemes()`."""
    max_step_size: float = 0.01
    """The integrator's largest step (s)."""
    accuracy: float = 1.0e-6
    """The error-controlled integrator's target accuracy."""
    use_error_control: bool = True
    """Error control (needs an error-controlled scheme)."""
    target_realtime_rate: float = 0.0
    """0: as fast as possible; 1: paced at real time (for live viewing)."""
    publish_every_time_step: bool = False
    """Publish at every integrator step (off: publish events only)."""


@dc.dataclass
class Scenario:
    """One experiment: the part, where it sits, how the arm starts, and the controller."""

    name: str = ""
    """A short name, used in plots and recordings."""
    description: str = ""
    """One line on what the experiment shows."""
    polytope: PolytopeConfig = dc.field(default_factory=Box)
    """The part (task-frame coordinates)."""
    arm: ArmConfig = dc.field(default_factory=Urdf)
    """The arm (default: ours, `models/polystab_arm.urdf`)."""
    task_frame: TaskFrameConfig = dc.field(default_factory=TaskFrame)
    """Where the part's frame sits in the arm's world frame (``!Auto {}``: computed)."""
    initial_positions: list[float] | None = None
    """Joint positions at t = 0 (rad); or give `initial_end_effector_position`."""
    initial_end_effector_position: list[float] | None = None
    """The end-effector position at t = 0 (task frame, m); the start is solved with Drake's
    InverseKinematics nearest the posture. Replaces `initial_positions`."""
    initial_velocities: list[float] | None = None
    """Joint velocities at t = 0 (rad/s); None: at rest."""
    initial_end_effector_velocity: list[float] | None = None
    """If set, the end-effector velocity at t = 0 in the task frame (m/s), redundant joints at
    rest; it replaces `initial_velocities`."""
    duration: float = 5.0
    """Simulated time (s)."""
    control_period: float = 0.01
    """Zero-order-hold period of the controller (s); 0 runs it in continuous time."""
    log_period: float = 0.01
    """Sampling period of the log when the controller is continuous (s)."""
    sampled_data_linearization: bool = True
    """With control_period > 0: compute the held torque from the model terms at the predicted
    mid-period state, so the sampled loop is the designed one (docs/sampled_data.md)."""
    computation_delay: int = 0
    """Samples (0 or 1) between sampling the state and applying the torque computed from it."""
    delay_compensation: bool = True
    """With computation_delay 1: compute the torque for the state predicted one period ahead."""
    transversal: TransversalConfig = dc.field(default_factory=PD)
    """The transversal law on (xi1, xi2)."""
    tangential: TangentialConfig = dc.field(default_factory=DampedMotion)
    """The tangential task on the selected facet."""
    tool_orientation: ToolOrientationConfig | None = None
    """Hold the tool's axis too (``!NormalToFacet``, ``!FixedDirection``); None: the point
    task only, the thesis's."""
    redundant: RedundancyConfig | None = None
    """How the joints the task leaves free are held: ``!SelectedJoints`` (the thesis's) or
    ``!NullSpace``; None: the wrist PD on our 4-joint arm, the null-space posture on others."""
    selection: FacetSelection = dc.field(default_factory=FacetSelection)
    """Which facet is stabilized."""
    external_force: ExternalForce | None = None
    """An external force on the end-effector (a disturbance the controller does not know)."""
    min_singular_value: float = 1e-3
    """The simulation stops with a named error when the decoupling matrix's smallest singular
    value falls below this."""
    divergence_distance: float = 1.0
    """The simulation stops with a named error when the end-effector is farther than this from
    the polytope's surface (m)."""
    simulator: SimulatorSettings = dc.field(default_factory=SimulatorSettings)
    """The integrator."""
    friction: JointFriction | None = None
    """LuGre joint friction between the controller and the plant (None: frictionless)."""
    torque_limits: bool = True
    """Saturate the joint torques at the plant's actuator effort limits."""
    uncertainty: Uncertainty | None = None
    """Model mismatch: the simulated arm's mass, centre of mass, friction, measurement noise
    and delay differ from the controller's model (None: a perfect model)."""
    source_directory: str = ""
    """Set by LoadScenario: the scenario file's folder, for relative mesh paths."""


# --- loading ----------------------------------------------------------------------------------
SCENARIO_SUFFIXES = (".yaml", ".yml")
PACKAGE_PREFIX = "package://polystab_drake/diagrams/"


def LoadScenario(
    *,
    filename: str | os.PathLike | None = None,
    data: str | None = None,
    scenario_name: str | None = None,
) -> Scenario:
    """Loads and checks a scenario from a YAML file or string.

    Args:
        filename: a YAML file (for example ``diagrams/plane_point.yaml``), the bare name of a
            scenario shipped with the package (``plane_point``), or its package path
            (``package://polystab_drake/diagrams/plane_point.yaml``). A path that does not
            exist is an error, never a silent fallback to a shipped file.
        data: YAML text, instead of (or, with `filename`, overriding) the file.
        scenario_name: the top-level key to read, for files holding several scenarios.

    Raises:
        ScenarioError: the file is missing or malformed, a key is unknown, a value is out of
            range, or `scenario_name` is a template; the message names the file and the key.
    """
    if filename is None and data is None:
        raise ScenarioError("LoadScenario needs a filename or data")
    where = "scenario data"
    scenario = Scenario()
    try:
        if filename is not None:
            path = ResolveScenarioPath(filename)
            where = str(path)
            if scenario_name is not None:
                _CheckRunnable(path, scenario_name)
            scenario = yaml_load_typed(
                schema=Scenario, filename=str(path), child_name=scenario_name, defaults=scenario
            )
            scenario.source_directory = str(path.parent.resolve())
        if data is not None:
            scenario = yaml_load_typed(
                schema=Scenario, data=data, child_name=scenario_name, defaults=scenario
            )
    except ScenarioError:
        raise
    except (RuntimeError, ValueError, TypeError, KeyError) as error:
        key = _YamlKeyPath(error)
        raise ScenarioError(f"{where}: {key}{_FirstLine(error)}") from error
    ValidateScenario(scenario, where=where)
    return scenario


def _YamlKeyPath(error: Exception) -> str:
    """ "a.b.c: " of the field Drake's YAML loader was reading when `error` was raised (from
    its frames' ``name``s, outermost first), or "" if there is none."""
    names = []
    traceback = error.__traceback__
    while traceback is not None:
        frame = traceback.tb_frame
        if frame.f_code.co_name == "_merge_yaml_dict_into_target" and "yaml" in (
            frame.f_code.co_filename
        ):
            name = frame.f_locals.get("name")
            if isinstance(name, str):
                names.append(name)
        traceback = traceback.tb_next
    if not names or names[-1] in str(error):  # none, or the message names it already
        return ""
    return ".".join(names) + ": "


def _FirstLine(error: Exception) -> str:
    text = str(error).strip()
    return text.splitlines()[0] if text else type(error).__name__


def _ReadTopLevel(path: Path) -> dict:
    import yaml

    class _Loader(yaml.SafeLoader):
        pass

    # Scenario files use Drake's variant tags (!Box, !PD, ...): read them as plain data.
    _Loader.add_multi_constructor("!", lambda loader, suffix, node: None)
    try:
        top = yaml.load(path.read_text(), Loader=_Loader)
    except yaml.YAMLError as error:
        raise ScenarioError(f"{path}: not valid YAML: {_FirstLine(error)}") from error
    except OSError as error:
        raise ScenarioError(f"{path}: cannot be read: {error.strerror}") from error
    if not isinstance(top, dict):
        raise ScenarioError(f"{path}: a scenario file holds a mapping, got {type(top).__name__}")
    return top


def _Templates(path: Path, top: dict) -> list[str]:
    templates = top.get("templates", [])
    if not isinstance(templates, list) or not all(isinstance(t, str) for t in templates):
        raise ScenarioError(f"{path}: templates: must be a list of top-level keys")
    return list(templates)


def _Runnable(top: dict, templates: list[str]) -> list[str | None]:
    if "name" in top or not any(isinstance(value, dict) for value in top.values()):
        return [None]
    return [
        key
        for key, value in top.items()
        if isinstance(value, dict) and key not in templates and key != "templates"
    ]


def TemplateNamesInFile(filename: str | os.PathLike) -> list[str]:
    """The keys a multi-scenario file lists under ``templates:`` (bases, not runnable)."""
    path = ResolveScenarioPath(filename)
    return _Templates(path, _ReadTopLevel(path))


def ScenarioNamesInFile(filename: str | os.PathLike) -> list[str | None]:
    """[None] for a one-scenario file; the runnable top-level keys of a multi-scenario file
    (one whose top-level mapping has no `name` but holds mappings), templates left out."""
    path = ResolveScenarioPath(filename)
    top = _ReadTopLevel(path)
    return _Runnable(top, _Templates(path, top))


def _CheckRunnable(path: Path, scenario_name: str) -> None:
    top = _ReadTopLevel(path)  # read once for both lists
    templates = _Templates(path, top)
    names = _Runnable(top, templates)
    if scenario_name in templates:
        raise ScenarioError(
            f"{path}: {scenario_name!r} is a template, not a runnable scenario; runnable: "
            f"{', '.join(str(name) for name in names)}"
        )
    if names != [None] and scenario_name not in names:
        raise ScenarioError(
            f"{path}: no scenario {scenario_name!r}; runnable: "
            f"{', '.join(str(name) for name in names)}"
        )


def ShippedScenarioDirectory() -> Path:
    """The folder of the scenarios shipped with the package (``diagrams/``)."""
    from importlib.resources import files

    return Path(str(files("polystab_drake.diagrams")))


def ResolveScenarioPath(filename: str | os.PathLike) -> Path:
    """The scenario file's path.

    ``filename`` is a path to a file (it must exist), the bare name of a shipped scenario
    (``plane_point`` or ``plane_point.yaml``, no folder), or a package path
    ``package://polystab_drake/diagrams/NAME.yaml``.
    """
    text = os.fspath(filename)
    if text.startswith("package://"):
        if not text.startswith(PACKAGE_PREFIX):
            raise ScenarioError(
                f"scenario {text}: only {PACKAGE_PREFIX}NAME.yaml package paths are known"
            )
        shipped = ShippedScenarioDirectory() / text[len(PACKAGE_PREFIX) :]
        if not shipped.is_file():
            raise ScenarioError(f"scenario {text} is not shipped with the package")
        return shipped
    path = Path(text)
    if path.is_file():
        return path
    if path.is_dir():
        raise ScenarioError(f"scenario {text} is a folder, not a scenario file")
    if path.parent == Path(".") and not path.exists():
        stem = path.name[: -len(path.suffix)] if path.suffix in SCENARIO_SUFFIXES else path.name
        shipped = ShippedScenarioDirectory() / f"{stem}.yaml"
        if shipped.is_file() and path.suffix in ("", *SCENARIO_SUFFIXES):
            return shipped
        shipped_names = sorted(p.stem for p in ShippedScenarioDirectory().glob("*.yaml"))
        raise ScenarioError(
            f"scenario file {text} does not exist (nor is it a shipped scenario: "
            f"{', '.join(shipped_names)})"
        )
    hint = ""
    if (ShippedScenarioDirectory() / path.name).is_file():
        hint = f" (the shipped scenario of that name runs by its bare name: {path.stem})"
    raise ScenarioError(f"scenario file {text} does not exist{hint}")


# --- validation -------------------------------------------------------------------------------
DISTANCE_METHODS = ("exact", "projection", "qp")
"""`selection.distance_method`: exact geometry, thesis Algorithm B.1.1, or B.2.1 (cvxpy)."""
RIDGE_SCORES = ("transversal", "printed")
"""`selection.ridge_score` (docs/thesis_corrections.md)."""
LEVEL_SETS = ("distance", "squared")
"""`Circle.level_set`."""
FRICTION_IMPLEMENTATIONS = ("symbolic", "python")
"""`friction.implementation`."""


class _Checker:
    """Collects the checks of one scenario; each failure names the key path and the file."""

    def __init__(self, where: str):
        self.where = where

    def fail(self, key: str, message: str):
        raise ScenarioError(f"{self.where}: {key}: {message}")

    def number(self, key, value, *, low=None, low_open=False, allow_inf=False) -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)):
            self.fail(key, f"must be a number, got {value!r}")
        value = float(value)
        if math.isnan(value) or (math.isinf(value) and not (allow_inf and value > 0)):
            self.fail(key, f"must be finite, got {value}")
        if low is not None:
            if low_open and not value > low:
                self.fail(key, f"must be > {low:g}, got {value:g}")
            if not low_open and not value >= low:
                self.fail(key, f"must be >= {low:g}, got {value:g}")
        return value

    def positive(self, key, value, *, allow_inf=False) -> float:
        return self.number(key, value, low=0.0, low_open=True, allow_inf=allow_inf)

    def nonnegative(self, key, value) -> float:
        return self.number(key, value, low=0.0)

    def vector(self, key, values, size=None) -> np.ndarray:
        try:
            array = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            self.fail(key, f"must be a list of numbers, got {values!r}")
        if array.ndim != 1:
            self.fail(key, f"must be a flat list of numbers, got shape {array.shape}")
        if size is not None and array.size != size:
            self.fail(key, f"needs {size} numbers, got {array.size}")
        if not np.all(np.isfinite(array)):
            self.fail(key, f"must be finite, got {list(values)}")
        return array

    def points(self, key, values, *, minimum) -> np.ndarray:
        try:
            array = np.asarray(values, dtype=float)
        except (TypeError, ValueError):
            self.fail(key, "must be a list of [x, y, z] points")
        if array.ndim != 2 or array.shape[1] != 3:
            self.fail(key, f"must be a list of [x, y, z] points, got shape {array.shape}")
        if len(array) < minimum:
            self.fail(key, f"needs at least {minimum} points, got {len(array)}")
        bad = np.flatnonzero(~np.all(np.isfinite(array), axis=1))
        if len(bad):
            self.fail(f"{key}[{bad[0]}]", f"must be finite, got {list(values[bad[0]])}")
        return array

    def choice(self, key, value, choices):
        if value not in choices:
            self.fail(key, f"must be one of {', '.join(choices)}, got {value!r}")

    def gains(self, key, config, names):
        for name in names:
            self.positive(f"{key}.{name}", getattr(config, name))


def ValidateScenario(scenario: Scenario, *, where: str = "scenario") -> None:
    """Checks every value of `scenario` that can be checked without building the arm.

    `LoadScenario` calls it on what it read; the factory calls it again on the `Scenario` it
    is given, so a scenario built or changed in code is checked the same way.

    Raises:
        ScenarioError: naming the key path (``transversal.kp``) and `where`.
    """
    if not isinstance(scenario, Scenario):
        raise ScenarioError(f"{where}: expected a Scenario, got {type(scenario).__name__}")
    check = _Checker(where)
    _ValidateArm(check, scenario.arm)
    if scenario.initial_positions is not None:
        check.vector("initial_positions", scenario.initial_positions)
        if scenario.initial_end_effector_position is not None:
            check.fail(
                "initial_end_effector_position",
                "give initial_positions or initial_end_effector_position, not both",
            )
    if scenario.initial_end_effector_position is not None:
        check.vector("initial_end_effector_position", scenario.initial_end_effector_position, 3)
    if scenario.initial_velocities is not None:
        check.vector("initial_velocities", scenario.initial_velocities)
    if scenario.initial_end_effector_velocity is not None:
        check.vector("initial_end_effector_velocity", scenario.initial_end_effector_velocity, 3)
    frame = scenario.task_frame
    check.vector("task_frame.rpy_degrees", frame.rpy_degrees, 3)
    if isinstance(frame, Auto):
        if isinstance(frame.samples, bool) or not isinstance(frame.samples, int):
            check.fail("task_frame.samples", f"must be an integer, got {frame.samples!r}")
        if frame.samples < 4:
            check.fail("task_frame.samples", f"must be >= 4, got {frame.samples}")
        check.positive("task_frame.min_margin", frame.min_margin)
    elif isinstance(frame, TaskFrame):
        check.vector("task_frame.translation", frame.translation, 3)
    else:
        check.fail("task_frame", f"unknown kind {type(frame).__name__}")
    check.positive("duration", scenario.duration)
    check.nonnegative("control_period", scenario.control_period)
    check.positive("log_period", scenario.log_period)
    check.positive("min_singular_value", scenario.min_singular_value)
    check.positive("divergence_distance", scenario.divergence_distance)
    if not isinstance(scenario.torque_limits, bool):
        check.fail("torque_limits", f"must be true or false, got {scenario.torque_limits!r}")
    _ValidatePolytope(check, scenario)
    _ValidateTransversal(check, scenario.transversal)
    _ValidateTangential(check, scenario.tangential)
    _ValidateSelection(check, scenario)
    _ValidateFriction(check, scenario.friction)
    _ValidateUncertainty(check, scenario)
    _ValidateSimulator(check, scenario.simulator)
    _ValidateRedundant(check, scenario.redundant)
    _ValidateToolOrientation(check, scenario)
    _ValidateSampledData(check, scenario)
    if IsOurArm(scenario.arm):
        ValidateForArm(scenario, OUR_ARM_JOINTS, where=where)
    elif scenario.initial_positions is not None:
        ValidateForArm(scenario, len(scenario.initial_positions), where=where)
    force = scenario.external_force
    if force is not None:
        check.vector("external_force.force", force.force, 3)
        start = check.nonnegative("external_force.start", force.start)
        end = check.number("external_force.end", force.end)
        if not end >= start:
            check.fail("external_force", f"needs start <= end, got start {start}, end {end}")


def _ValidatePolytope(check: _Checker, scenario: Scenario) -> None:
    config = scenario.polytope
    if isinstance(config, Box):
        lower = check.vector("polytope.lower", config.lower, 3)
        upper = check.vector("polytope.upper", config.upper, 3)
        if not np.all(lower < upper):
            check.fail(
                "polytope", f"a box needs lower < upper, got {config.lower}, {config.upper}"
            )
    elif isinstance(config, Sphere):
        check.vector("polytope.center", config.center, 3)
        check.positive("polytope.radius", config.radius)
        if isinstance(config.num_facets, bool) or not isinstance(config.num_facets, int):
            check.fail("polytope.num_facets", f"must be an integer, got {config.num_facets!r}")
        if config.num_facets < 4:
            check.fail("polytope.num_facets", f"must be >= 4, got {config.num_facets}")
    elif isinstance(config, Vertices):
        points = check.points("polytope.points", config.points, minimum=4)
        _Constructible(check, "polytope.points", lambda: Polytope.from_vertices(points))
    elif isinstance(config, Halfspaces):
        normals = check.points("polytope.normals", config.normals, minimum=4)
        offsets = check.vector("polytope.offsets", config.offsets, len(normals))
        _Constructible(check, "polytope", lambda: Polytope.from_halfspaces(normals, offsets))
    elif isinstance(config, MeshFile):
        check.positive("polytope.scale", config.scale)
        path = MeshPath(scenario)
        if not path.is_file():
            check.fail("polytope.filename", f"mesh file {path} does not exist")
    else:
        check.fail("polytope", f"unknown polytope kind {type(config).__name__}")


def _Constructible(check: _Checker, key: str, build) -> None:
    try:
        build()
    except PolytopeError as error:
        check.fail(key, str(error))


def MeshPath(scenario: Scenario) -> Path:
    """The `MeshFile` polytope's path: absolute, or relative to the scenario's folder."""
    path = Path(scenario.polytope.filename)
    if not path.is_absolute():
        path = Path(scenario.source_directory or ".") / path
    return path


def _ValidateTransversal(check: _Checker, config) -> None:
    if isinstance(config, PD):
        check.gains("transversal", config, ("kp", "kd"))
    elif isinstance(config, LQR):
        check.gains("transversal", config, ("state_cost", "input_cost"))
    elif isinstance(config, (PID, LyapunovRedesign)):
        check.gains("transversal", config, ("kp", "kd"))
        ki = check.nonnegative("transversal.ki", config.ki)
        # s^3 + kd s^2 + kp s + ki is Hurwitz iff ki < kp kd (Routh).
        if not ki < config.kp * config.kd:
            check.fail(
                "transversal.ki",
                f"must be < kp * kd = {config.kp * config.kd:g} for a stable loop, got {ki:g}",
            )
        check.positive("transversal.integral_limit", config.integral_limit, allow_inf=True)
        if isinstance(config, LyapunovRedesign):
            check.nonnegative("transversal.bound", config.bound)
            check.positive("transversal.boundary_layer", config.boundary_layer)
    else:
        check.fail("transversal", f"unknown transversal controller {type(config).__name__}")


def _ValidateTangential(check: _Checker, config) -> None:
    if isinstance(config, PointTarget):
        check.vector("tangential.target", config.target, 3)
        check.gains("tangential", config, ("kp", "kd"))
    elif isinstance(config, DampedMotion):
        check.nonnegative("tangential.damping", config.damping)
    elif isinstance(config, PathFollowing):
        path = config.path
        if isinstance(path, Circle):
            check.vector("tangential.path.center", path.center, 3)
            check.positive("tangential.path.radius", path.radius)
            check.choice("tangential.path.level_set", path.level_set, LEVEL_SETS)
        elif isinstance(path, Polyline):
            check.points("tangential.path.way_points", path.way_points, minimum=2)
        else:
            check.fail("tangential.path", f"unknown path kind {type(path).__name__}")
        speed = check.number("tangential.speed", config.speed)
        if speed == 0:
            check.fail("tangential.speed", "must be non-zero (its sign sets the direction)")
        check.gains("tangential", config, ("kp", "kd", "kd_speed", "route_kp", "route_kd"))
        check.nonnegative("tangential.ridge_slowdown", config.ridge_slowdown)
        fraction = check.positive("tangential.ridge_speed_fraction", config.ridge_speed_fraction)
        if fraction > 1:
            check.fail("tangential.ridge_speed_fraction", f"must be <= 1, got {fraction:g}")
        ki = check.nonnegative("tangential.ki", config.ki)
        if not ki < config.kp * config.kd:
            check.fail(
                "tangential.ki",
                f"must be < kp * kd = {config.kp * config.kd:g} for a stable loop, got {ki:g}",
            )
        check.positive("tangential.integral_limit", config.integral_limit, allow_inf=True)
        check.nonnegative("tangential.redesign_bound", config.redesign_bound)
        check.positive("tangential.redesign_boundary_layer", config.redesign_boundary_layer)
        check.nonnegative("tangential.ki_speed", config.ki_speed)
        check.positive(
            "tangential.speed_integral_limit", config.speed_integral_limit, allow_inf=True
        )
    elif isinstance(config, Tracking):
        check.vector("tangential.start", config.start, 3)
        check.vector("tangential.velocity", config.velocity, 3)
        poles = check.vector("tangential.poles", config.poles, 4)
        if not np.all(poles < 0):
            check.fail("tangential.poles", f"must all be negative (stable), got {config.poles}")
        if config.way_points is not None:
            check.points("tangential.way_points", config.way_points, minimum=2)
            check.positive("tangential.speed", config.speed)
        elif config.rest_at_way_points:
            check.fail(
                "tangential.rest_at_way_points",
                "needs tangential.way_points (the straight-line exosystem has no way-points "
                "to rest at)",
            )
    else:
        check.fail("tangential", f"unknown tangential controller {type(config).__name__}")


def _ValidateArm(check: _Checker, config) -> None:
    if not isinstance(config, Urdf):
        check.fail("arm", f"unknown arm kind {type(config).__name__}")
    if not isinstance(config.filename, str) or not config.filename:
        check.fail("arm.filename", f"must name a model file, got {config.filename!r}")
    for key in ("end_effector_frame", "base_frame"):
        if not isinstance(getattr(config, key), str) or not getattr(config, key):
            check.fail(f"arm.{key}", f"must name a frame, got {getattr(config, key)!r}")
    check.vector("arm.end_effector_offset", config.end_effector_offset, 3)
    check.vector("arm.base_pose.translation", config.base_pose.translation, 3)
    check.vector("arm.base_pose.rpy_degrees", config.base_pose.rpy_degrees, 3)
    if not all(isinstance(name, str) for name in config.weld_joints):
        check.fail("arm.weld_joints", f"must be joint names, got {config.weld_joints}")


def _ValidateRedundant(check: _Checker, config) -> None:
    if config is None:
        return
    if isinstance(config, SelectedJoints):
        joints = config.joints
        if not all(isinstance(j, int) and not isinstance(j, bool) for j in joints):
            check.fail("redundant.joints", f"must be joint indices (integers), got {joints}")
        if len(set(joints)) != len(joints):
            check.fail("redundant.joints", f"lists a joint twice: {joints}")
        if config.setpoints is not None:
            check.vector("redundant.setpoints", config.setpoints, len(joints))
    elif isinstance(config, NullSpace):
        if config.posture is not None:
            check.vector("redundant.posture", config.posture)
    else:
        check.fail("redundant", f"unknown redundancy {type(config).__name__}")
    check.gains("redundant", config, ("kp", "kd"))


def _ValidateToolOrientation(check: _Checker, scenario: Scenario) -> None:
    config = scenario.tool_orientation
    if config is None:
        return
    if not isinstance(config, (NormalToFacet, FixedDirection)):
        check.fail("tool_orientation", f"unknown kind {type(config).__name__}")
    if not np.linalg.norm(check.vector("tool_orientation.axis", config.axis, 3)) > 0:
        check.fail("tool_orientation.axis", "must be a non-zero direction")
    check.gains("tool_orientation", config, ("kp", "kd"))
    if isinstance(config, NormalToFacet):
        tilt = check.number("tool_orientation.tilt_degrees", config.tilt_degrees)
        if not abs(tilt) < 90:
            check.fail("tool_orientation.tilt_degrees", f"must be within (-90, 90), got {tilt:g}")
        check.nonnegative("tool_orientation.smoothing", config.smoothing)
        check.nonnegative("tool_orientation.blend_time", config.blend_time)
        if config.tilt_towards is not None:
            towards = check.vector("tool_orientation.tilt_towards", config.tilt_towards, 3)
            if not np.linalg.norm(towards) > 0:
                check.fail("tool_orientation.tilt_towards", "must be a non-zero direction")
    else:
        direction = check.vector("tool_orientation.direction", config.direction, 3)
        if not np.linalg.norm(direction) > 0:
            check.fail("tool_orientation.direction", "must be a non-zero direction")
    if isinstance(scenario.redundant, SelectedJoints):
        check.fail(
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
    check = _Checker(where)
    if num_joints < 3:
        check.fail("arm", f"needs at least 3 actuated joints for the 3D task, got {num_joints}")
    if scenario.tool_orientation is not None and num_joints < 5:
        check.fail(
            "tool_orientation",
            f"holding the tool axis needs an arm of at least 5 joints (3 for the point, 2 for "
            f"the axis); this one has {num_joints}",
        )
    if scenario.initial_positions is not None:
        check.vector("initial_positions", scenario.initial_positions, num_joints)
    if scenario.initial_velocities is not None:
        check.vector("initial_velocities", scenario.initial_velocities, num_joints)
    config = scenario.redundant
    if isinstance(config, SelectedJoints):
        for j in config.joints:
            if not 0 <= j < num_joints:
                check.fail(
                    "redundant.joints",
                    f"joint {j} does not exist: the arm has joints 0 to {num_joints - 1}",
                )
        if len(config.joints) != num_joints - 3:
            check.fail(
                "redundant.joints",
                f"a {num_joints}-joint arm leaves {num_joints - 3} joint(s) to the redundant "
                f"PD (the task takes 3), got {len(config.joints)}: {config.joints}",
            )
    if isinstance(config, NullSpace) and config.posture is not None:
        check.vector("redundant.posture", config.posture, num_joints)
    _ValidateUncertaintyForArm(check, scenario.uncertainty, num_joints)
    friction = scenario.friction
    if friction is not None and len(friction.joints) not in (1, num_joints):
        check.fail(
            "friction.joints",
            f"has {len(friction.joints)} entries: give one per joint ({num_joints}) or a single "
            "entry for every joint",
        )


def _ValidateSampledData(check: _Checker, scenario: Scenario) -> None:
    for name in ("sampled_data_linearization", "delay_compensation"):
        value = getattr(scenario, name)
        if not isinstance(value, bool):
            check.fail(name, f"must be true or false, got {value!r}")
    delay = scenario.computation_delay
    if isinstance(delay, bool) or delay not in (0, 1):
        check.fail("computation_delay", f"must be 0 or 1 (samples), got {delay!r}")
    if delay and not scenario.control_period > 0:
        check.fail("computation_delay", "needs a sampled controller (control_period > 0)")


def SelectorPeriod(scenario: Scenario) -> float:
    """The facet selector's update period (s): `selection.period`, else the control period,
    else (continuous control) the log period."""
    if scenario.selection.period is not None:
        return float(scenario.selection.period)
    if scenario.control_period > 0:
        return float(scenario.control_period)
    return float(scenario.log_period)


def _ValidateSelection(check: _Checker, scenario: Scenario) -> None:
    selection = scenario.selection
    if selection.fixed_facet is not None:
        if isinstance(selection.fixed_facet, bool) or not isinstance(selection.fixed_facet, int):
            check.fail(
                "selection.fixed_facet", f"must be a facet index, got {selection.fixed_facet!r}"
            )
        if selection.fixed_facet < 0:
            check.fail("selection.fixed_facet", f"must be >= 0, got {selection.fixed_facet}")
    if selection.fixed_facet_normal is not None:
        normal = check.vector("selection.fixed_facet_normal", selection.fixed_facet_normal, 3)
        if not np.linalg.norm(normal) > 0:
            check.fail("selection.fixed_facet_normal", "must be a non-zero direction")
    check.positive("selection.dwell_time", selection.dwell_time)
    check.positive("selection.epsilon", selection.epsilon)
    if selection.period is not None:
        check.positive("selection.period", selection.period)
    check.nonnegative("selection.hysteresis", selection.hysteresis)
    check.nonnegative("selection.hysteresis_speed", selection.hysteresis_speed)
    period = SelectorPeriod(scenario)
    if not selection.dwell_time >= period - 1e-12:
        check.fail(
            "selection.dwell_time",
            f"{selection.dwell_time} s is shorter than the selector period {period} s",
        )
    check.choice("selection.distance_method", selection.distance_method, DISTANCE_METHODS)
    check.choice("selection.ridge_score", selection.ridge_score, RIDGE_SCORES)


def _ValidateFriction(check: _Checker, friction: JointFriction | None) -> None:
    if friction is None:
        return
    check.choice("friction.implementation", friction.implementation, FRICTION_IMPLEMENTATIONS)
    for k, joint in enumerate(friction.joints):
        key = f"friction.joints[{k}]"
        check.positive(f"{key}.stiffness", joint.stiffness)
        check.nonnegative(f"{key}.damping", joint.damping)
        check.nonnegative(f"{key}.viscous", joint.viscous)
        coulomb = check.nonnegative(f"{key}.coulomb", joint.coulomb)
        stiction = check.positive(f"{key}.stiction", joint.stiction)
        if stiction < coulomb:
            check.fail(f"{key}.stiction", f"must be >= coulomb ({coulomb:g}), got {stiction:g}")
        check.positive(f"{key}.stribeck_velocity", joint.stribeck_velocity)
        check.positive(f"{key}.stribeck_exponent", joint.stribeck_exponent)


def _ValidateUncertainty(check: _Checker, scenario: Scenario) -> None:
    uncertainty = scenario.uncertainty
    if uncertainty is None:
        return
    if not isinstance(uncertainty, Uncertainty):
        check.fail("uncertainty", f"must be an Uncertainty, got {type(uncertainty).__name__}")
    for key in ("mass", "friction"):
        values = getattr(uncertainty, key)
        array = check.vector(f"uncertainty.{key}", values)
        if not np.all(array > -1):
            check.fail(f"uncertainty.{key}", f"relative errors must be > -1, got {list(values)}")
        if key == "friction" and scenario.friction is None and np.any(array != 0):
            check.fail("uncertainty.friction", "needs the scenario's friction (it has none)")
    check.points("uncertainty.com", uncertainty.com, minimum=1)
    check.nonnegative("uncertainty.position_noise", uncertainty.position_noise)
    check.nonnegative("uncertainty.velocity_noise", uncertainty.velocity_noise)
    seed = uncertainty.noise_seed
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        check.fail("uncertainty.noise_seed", f"must be an integer >= 0, got {seed!r}")
    check.nonnegative("uncertainty.delay", uncertainty.delay)


def _ValidateUncertaintyForArm(check: _Checker, uncertainty, num_joints: int) -> None:
    if uncertainty is None:
        return
    for key in ("mass", "com", "friction"):
        count = len(getattr(uncertainty, key))
        if count not in (1, num_joints):
            check.fail(
                f"uncertainty.{key}",
                f"has {count} entries: give one per link ({num_joints}) or a single entry "
                "for every link",
            )


def _ValidateSimulator(check: _Checker, settings: SimulatorSettings) -> None:
    from pydrake.systems.analysis import GetIntegrationSchemes

    if not isinstance(settings, SimulatorSettings):
        check.fail(
            "simulator",
            f"must be a SimulatorSettings, got {type(settings).__name__} (Drake's "
            "SimulatorConfig does not pickle: give its fields to SimulatorSettings)",
        )
    check.choice(
        "simulator.integration_scheme", settings.integration_scheme, GetIntegrationSchemes()
    )
    check.positive("simulator.max_step_size", settings.max_step_size)
    check.positive("simulator.accuracy", settings.accuracy)
    check.nonnegative("simulator.target_realtime_rate", settings.target_realtime_rate)
