"""The control laws: the transversal law on (xi1, xi2), the tangential task, how the joints
the task leaves free are held, which facet is stabilized, and the tool axis.

Gains are in SI units of the feedback-linearized loops: a law commands an acceleration
(m/s^2 for the end-effector point, rad/s^2 for joints and axis angles), so a proportional gain
is in 1/s^2, a derivative gain in 1/s and an integral gain in 1/s^3.
"""

# No `from __future__ import annotations`: yaml_load_typed reads the dataclass field types
# at run time and does not resolve string annotations.
import dataclasses as dc
import math
from typing import Union

from polystab_drake.scenarios.painting import Coverage


# --- the transversal law -------------------------------------------------------------------
@dc.dataclass
class PD:
    """Transversal PD, v = -kp xi1 - kd xi2 (table 5.2: 9 / 6)."""

    kp: float = 9.0
    """Stiffness on the distance to the facet's plane xi1 (1/s^2, > 0)."""
    kd: float = 6.0
    """Damping on its rate xi2 (1/s, > 0)."""


@dc.dataclass
class LQR:
    """Transversal LQR for the double integrator (fig. 5.13: Q = 10 I, R = 1)."""

    state_cost: float = 10.0
    """q of the state weight Q = q I on (xi1, xi2) (SI units, relative to `input_cost`; > 0)."""
    input_cost: float = 1.0
    """R, the weight on the commanded acceleration (SI units, relative to `state_cost`; > 0)."""


@dc.dataclass
class PID:
    """Transversal PID, v = -kp xi1 - kd xi2 - ki integral(xi1) (table 5.4: 9 / 12 / 6)."""

    kp: float = 9.0
    """Stiffness on xi1 (1/s^2, > 0)."""
    ki: float = 12.0
    """Integral gain on xi1 (1/s^3, >= 0; < kp kd for a stable loop)."""
    kd: float = 6.0
    """Damping on xi2 (1/s, > 0)."""
    integral_limit: float = math.inf
    """Anti-windup clamp on |integral(xi1)| (m s, > 0); inf: no clamp."""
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
    """Stiffness on xi1 (1/s^2, > 0)."""
    ki: float = 12.0
    """Integral gain on xi1 (1/s^3, >= 0; < kp kd for a stable loop)."""
    kd: float = 6.0
    """Damping on xi2 (1/s, > 0)."""
    bound: float = 1.0
    """rho, the bound on the disturbance acceleration (m/s^2, >= 0)."""
    boundary_layer: float = 0.2
    """mu (m/s^2, > 0): the redesign is linear, of gain rho^2 / mu on w = 2 B'P xi, for
    rho |w| < mu."""
    integral_limit: float = math.inf
    """Anti-windup clamp on |integral(xi1)| (m s, > 0); inf: no clamp."""
    reset_on_facet_switch: bool = False
    """Zero the integral when the selected facet changes (else it is kept)."""


TransversalConfig = Union[PD, LQR, PID, LyapunovRedesign]  # noqa: UP007 (yaml_load_typed reads typing.Union variants)


# --- the tangential task ---------------------------------------------------------------------
@dc.dataclass
class PointTarget:
    """Tangential PD to a target point of the task frame (section 5.3.1: kp 1, kd 2)."""

    target: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """The target point, [x, y, z] (m, task frame); its projection onto the facet is held."""
    kp: float = 1.0
    """Stiffness on the tangential position error (1/s^2, > 0)."""
    kd: float = 2.0
    """Damping on the tangential velocity eta2 (1/s, > 0)."""


@dc.dataclass
class DampedMotion:
    """Damped motion along the surface, v = -b eta2 (section 4.3)."""

    damping: float = 0.1
    """b, the damping on the tangential velocity eta2 (1/s, >= 0)."""


@dc.dataclass
class Circle:
    """A circle on one facet (section 5.2.1)."""

    center: list[float] = dc.field(default_factory=lambda: [0.075, -0.1, -0.15])
    """The centre, [x, y, z] (m, task frame), on the facet."""
    radius: float = 0.05
    """The radius (m, > 0)."""
    level_set: str = "distance"
    """rho = |eta1 - c| - r ("distance", m) or the thesis's |eta1 - c|^2 - r^2 ("squared",
    m^2)."""


@dc.dataclass
class Polyline:
    """A closed polyline of way-points on the surface; every ridge crossing is a way-point."""

    way_points: list[list[float]] = dc.field(default_factory=list)
    """The way-points, [x, y, z] each (m, task frame), at least 2, in the order travelled."""


SurfacePathConfig = Union[Circle, Polyline]  # noqa: UP007


@dc.dataclass
class PathFollowing:
    """Nested TFL path following (eq. 4.3-4.6; table 5.3: 9 / 6 on eps, Kd 6 on the speed).

    eps1 is the path-transversal error rho (m with the "distance" level set), eps2 its rate;
    the speed law drives the arc rate to `speed`."""

    path: SurfacePathConfig = dc.field(default_factory=Circle)
    """The path (``!Circle`` or ``!Polyline``)."""
    speed: float = 0.01
    """Speed along the path (m/s, non-zero); positive runs counter-clockwise about the normal."""
    kp: float = 9.0
    """Stiffness on eps1 (1/s^2, > 0)."""
    kd: float = 6.0
    """Damping on eps2 (1/s, > 0)."""
    kd_speed: float = 6.0
    """Gain on the arc-rate error (1/s, > 0)."""
    ridge_slowdown: float = 0.0
    """Arc length before a ridge over which the speed falls (m, >= 0); 0 keeps it constant."""
    ridge_speed_fraction: float = 0.3
    """The fraction of `speed` kept at the ridge when `ridge_slowdown` > 0 (dimensionless,
    in (0, 1])."""
    ki: float = 0.0
    """Integral gain on eps1 (1/s^3; table 5.4: 12); 0 keeps the nominal PD law, needs
    ki < kp kd."""
    integral_limit: float = math.inf
    """Anti-windup clamp on |integral(eps1)| (m s, > 0); inf: no clamp."""
    redesign_bound: float = 0.0
    """rho of the Lyapunov redesign on (eps1, eps2) (m/s^2, >= 0); 0 turns the redesign off."""
    redesign_boundary_layer: float = 0.2
    """mu (m/s^2, > 0, as rho |w|): the redesign is linear, gain rho^2 / mu, for rho |w| < mu."""
    ki_speed: float = 0.0
    """Integral gain on the arc-rate error (1/s^2, >= 0; table 5.4: 0, the nominal speed law)."""
    speed_integral_limit: float = math.inf
    """Anti-windup clamp on |integral(arc rate - speed)| (m, > 0); inf: no clamp."""
    route_kp: float = 1.0
    """On a facet without a path piece: stiffness of the point law to the next ridge
    mid-point (1/s^2, > 0)."""
    route_kd: float = 2.0
    """On a facet without a path piece: damping of the point law to the next ridge
    mid-point (1/s, > 0)."""


@dc.dataclass
class Tracking:
    """Exosystem tracking (section 4.3.1): of a straight line on the fixed facet (ex. 4.3.2,
    fig. 4.5), or, with `way_points`, of a polyline on the polytope's surface across facets
    (the switching selector picks the facet; systems/tracking.py SurfaceExosystemTracking)."""

    start: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """The reference's position at t = 0, [x, y, z] (m, task frame, on the facet)."""
    velocity: list[float] = dc.field(default_factory=lambda: [0.01, 0.0, 0.0])
    """The reference's constant velocity, [x, y, z] (m/s, task frame); its normal part is
    dropped."""
    poles: list[float] = dc.field(default_factory=lambda: [-10.0, -10.0, -10.0, -10.0])
    """Closed-loop poles of the tracking error, two per tangential axis (1/s, all < 0)."""
    way_points: list[list[float]] | None = None
    """A polyline on the surface, [x, y, z] each (m, task frame), a way-point at every ridge
    crossing, run from the first way-point at `speed`; None tracks the straight line of
    `start` and `velocity`."""
    speed: float = 0.02
    """The polyline reference's speed (m/s, > 0; the mean speed if `rest_at_way_points`);
    unused without `way_points`."""
    rest_at_way_points: bool = False
    """Run each polyline segment rest to rest (quintic time scaling, same segment durations):
    no velocity jump at the ridges, so the tracking error stays at the hold's."""
    transversal_reference: bool = True
    """With `way_points`: feed the reference's normal part to the transversal controller
    (error xi1 - (a r + b), xi2 - a rdot, plus a rddot), so that switching facets ahead of
    the reference does not pull the end-effector off it; False regulates xi1 -> 0 only."""


TangentialConfig = Union[PointTarget, DampedMotion, PathFollowing, Tracking, Coverage]  # noqa: UP007


# --- the joints the task leaves free ---------------------------------------------------------
@dc.dataclass
class SelectedJoints:
    """The thesis's redundancy: the joints the task leaves free (the wrist), each held by a
    PD (table 5.1: 16 / 8); D = [J; S] must be square, so N - 3 joints are listed."""

    joints: list[int] = dc.field(default_factory=lambda: [3])
    """Velocity indices of the held joints (N - 3 of them; [] for a 3-joint arm)."""
    setpoints: list[float] | None = None
    """Joint set-points, one per held joint (rad); None holds the initial positions."""
    kp: float = 16.0
    """Stiffness on the held joints (1/s^2, > 0)."""
    kd: float = 8.0
    """Damping on the held joints (1/s, > 0)."""


RedundantJoints = SelectedJoints
"""The former name of `SelectedJoints`."""


@dc.dataclass
class NullSpace:
    """Redundancy for any N >= 3: a joint-space posture PD acting only in the null space of
    the task Jacobian, dynamically consistent (it puts no acceleration on y), so the
    feedback linearization of (xi, eta) stays exact (docs/arms.md)."""

    posture: list[float] | None = None
    """The posture, one per joint (rad); None: the initial joint positions."""
    kp: float = 16.0
    """Posture stiffness (1/s^2, > 0)."""
    kd: float = 8.0
    """Posture damping (1/s, > 0)."""


RedundancyConfig = Union[SelectedJoints, NullSpace]  # noqa: UP007


# --- the facet -------------------------------------------------------------------------------
@dc.dataclass
class FacetSelection:
    """Which facet is stabilized: a fixed one, or the switching selector (Algorithm 3.2.1)."""

    fixed_facet: int | None = None
    """A facet index to hold (>= 0); None switches with the selector (or uses
    `fixed_facet_normal`)."""
    fixed_facet_normal: list[float] | None = None
    """Alternatively, the facet whose outward normal is closest to this direction, [x, y, z]
    (dimensionless, task frame); None: not used."""
    dwell_time: float = 0.15
    """t_d (s, > 0): no switch within this time of the last one; at least the update period."""
    epsilon: float = 0.01
    """Near-surface tolerance (m, > 0): within it the ridge rule (Algorithm 3.2.3) chooses."""
    period: float | None = None
    """Selector update period (s, > 0); None: the control period (the log period if
    continuous)."""
    hysteresis: float = 0.001
    """Anti-chattering margin h (m for a distance, m/s for a rate; >= 0): keep the current
    facet unless the candidate's ridge score or, far from P, its distance is better by more
    than h; 0 = the thesis."""
    hysteresis_speed: float = 0.005
    """Lemma 3.2.2's velocity test is decisive only beyond this outward speed (m/s, >= 0):
    slower motion counts as restricted (unless y is outside the facet's plane by more than
    `hysteresis`), so a point resting on or near a ridge keeps its facet."""
    distance_method: str = "exact"
    """Closest-facet method far from P: "exact", "projection" (B.1.1) or "qp" (B.2.1)."""
    ridge_score: str = "transversal"
    """Algorithm 3.2.3's score: "transversal" ||(a_j ydot, a_j y + b_j)|| (the thesis's text),
    or "printed" ||(Q_j ydot, a_j y + b_j)|| (its formula as printed)."""


# --- the tool axis ---------------------------------------------------------------------------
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
    """The tool axis in the end-effector frame, [x, y, z] (dimensionless, normalized)."""
    kp: float = 9.0
    """PD stiffness on the two axis angles (1/s^2, > 0)."""
    kd: float = 6.0
    """PD damping on the two axis angles (1/s, > 0)."""
    tilt_degrees: float = 0.0
    """The held angle between the tool axis and the inward normal (degrees, |tilt| < 90)."""
    blend_time: float = 0.5
    """How long the target takes to turn to the new facet's normal after a switch (s, >= 0;
    peak rate 1.875 x angle / blend_time); 0: it jumps."""
    smoothing: float = 0.0
    """The normal's smoothing length L (m, >= 0), instead of the per-facet blend; at s from a
    ridge the target is within about exp(-s / L) rad of the facet's normal. 0: off."""
    tilt_towards: list[float] | None = None
    """A task-frame direction, [x, y, z] (dimensionless); the tilt leans towards its projection
    onto the tangent plane, and it fixes the frame of the two angles (it must stay more than
    15 degrees from the normal). None: z, or y if the start's target is within 45 degrees of
    z (then x); or no fixed direction at all (`angles_frame`)."""
    angles_frame: str = "auto"
    """How the frame of the two angles is fixed: "helper" (by `tilt_towards` or the one
    picked at the start), "transported" (carried with the target by parallel transport: no
    fixed direction, so any facet of any part; per-facet targets, no tilt), or "auto" (the
    helper, unless none picked at the start holds over the part: then transported)."""


@dc.dataclass
class FixedDirection:
    """Hold the tool axis along a fixed task-frame direction (a vertical drill, a camera),
    whatever the facet; as `NormalToFacet` otherwise."""

    axis: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 1.0])
    """The tool axis in the end-effector frame, [x, y, z] (dimensionless, normalized)."""
    direction: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, -1.0])
    """The target direction in the task frame, [x, y, z] (dimensionless, normalized)."""
    kp: float = 9.0
    """PD stiffness on the two axis angles (1/s^2, > 0)."""
    kd: float = 6.0
    """PD damping on the two axis angles (1/s, > 0)."""


ToolOrientationConfig = Union[NormalToFacet, FixedDirection]  # noqa: UP007


@dc.dataclass
class DisturbanceObserver:
    """A joint-space disturbance observer (docs/observer.md): after the linearization every
    channel is y'' = v + d, d lumping the model's errors (link masses, a tool, friction, the
    hold); it estimates the generalized disturbance torque from the measured velocities and
    the applied (limited) torque, and subtracts the estimate from the torque, so every channel
    the law linearizes (transversal, tangential, redundant, tool axis) is corrected at once."""

    bandwidth: float = 20.0
    """The estimate's bandwidth (rad/s, > 0): its error decays as exp(-bandwidth t); with
    sampled control below the Nyquist rate pi / control_period."""


# --- the limits ------------------------------------------------------------------------------
@dc.dataclass
class Constraints:
    """Keep the joints inside their limits: one quadratic program per control step whose
    tasks are the channels in priority order (the surface, the tangential task, the tool
    axis, the posture), with the limits as hard constraints one hold period ahead; it is the
    unconstrained law whenever that law keeps every limit (systems/constrained_torque.py).
    Needs the null-space redundancy and control_period > 0."""

    joint_limits: bool = True
    """Keep q + T v + T^2 / 2 qdd inside the joint position limits less `margin`."""
    velocity_limits: bool = True
    """Keep v + T qdd inside the joint velocity limits."""
    torque_limits: bool = True
    """Keep the torque inside the actuators' effort limits."""
    margin: float = 0.05
    """How far inside its position limits each joint is kept (rad or m, >= 0, less than half
    each joint's range); also the start's and placement's distance from the limits."""
    braking_acceleration: float | None = None
    """With a value a (rad/s^2 or m/s^2, > 0), each joint's velocity towards a position limit
    is also kept within sqrt(2 a d), d its distance to the limit (less `margin`) after one
    period at its present speed: the joint can always stop before the limit decelerating at
    a, so a fast joint slows before the position barrier has to stop it at once (choose a
    below what the torque limits give against gravity). None: off (only the barrier)."""
