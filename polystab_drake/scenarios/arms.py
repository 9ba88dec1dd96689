"""The arm and what acts on it: the robot model, its joint friction, how the simulated arm
differs from the controller's model, and an external push."""

# No `from __future__ import annotations`: yaml_load_typed reads the dataclass field types
# at run time and does not resolve string annotations.
import dataclasses as dc
from typing import Union

from polystab_drake.parameters import LuGreParameters


@dc.dataclass
class Pose:
    """A pose: translation and roll, pitch, yaw."""

    translation: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """The frame's origin, [x, y, z] (m)."""
    rpy_degrees: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """The frame's orientation as roll, pitch, yaw (degrees)."""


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
    """The controlled point in `end_effector_frame`, [x, y, z] (m)."""
    base_frame: str = "base_link"
    """The frame welded to the world."""
    base_pose: Pose = dc.field(default_factory=Pose)
    """The base frame's pose in the world (default: the world's origin)."""
    weld_joints: list[str] = dc.field(default_factory=list)
    """Joints to weld at zero (grippers' fingers, mimic joints), by name: not part of the arm.
    Default: none."""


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


ArmConfig = Union[Urdf, Sdf]  # noqa: UP007 (yaml_load_typed reads typing.Union variants)


@dc.dataclass
class Payload:
    """A tool the user knows of (spray gun, spindle, camera), rigidly on the end-effector's
    body: in the controller's model and in the simulated arm (docs/observer.md)."""

    mass: float = 0.0
    """The tool's mass (kg, >= 0)."""
    center_of_mass: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """Its centre of mass, [x, y, z] in the end-effector frame (m)."""
    inertia: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    """Its rotational inertia about the centre of mass, end-effector frame axes, as
    [Ixx, Iyy, Izz, Ixy, Ixz, Iyz] (kg m^2); all zero: a point mass, else positive definite
    with the triangle inequality (Ixx + Iyy >= Izz, ...)."""


@dc.dataclass
class ExternalForce:
    """A force on the end-effector point during [start, end) (fig. 5.28's push), unknown to
    the controller."""

    force: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """The force, [x, y, z] (N, task frame)."""
    start: float = 0.0
    """When it starts (s, >= 0)."""
    end: float = 0.0
    """When it ends (s, >= start); the default window [0, 0) applies no force."""


LuGreJoint = LuGreParameters
"""One joint's LuGre parameters in a scenario (``friction.joints`` entries): the systems' own
`polystab_drake.parameters.LuGreParameters`, one type on both sides of the seam."""


@dc.dataclass
class JointFriction:
    """LuGre friction on the arm's joints (section 3.4.1), unknown to the controller."""

    joints: list[LuGreJoint] = dc.field(default_factory=lambda: [LuGreJoint()])
    """One entry per joint in the plant's velocity order, or a single entry for every joint
    (default: one entry of `LuGreParameters`' defaults)."""
    implementation: str = "symbolic"
    """"symbolic" (a C++-evaluated SymbolicVectorSystem, ~5x cheaper) or "python" (the
    LuGreFriction LeafSystem); the same equations."""


@dc.dataclass
class Uncertainty:
    """How the simulated arm differs from the controller's model (model mismatch).

    The controller keeps the nominal model (the arm's URDF, the scenario's friction is unknown
    to it anyway); the simulated plant is perturbed. For a single run these are the drawn
    numbers; a sweep (docs/sweeps.md) draws them per run from ranges under the same keys.
    Per-link lists hold one entry per moving link (= per joint, in the plant's order) or a
    single entry for every link. The defaults perturb nothing.
    """

    mass: list[float] = dc.field(default_factory=lambda: [0.0])
    """Relative mass error per link (dimensionless, > -1): the simulated link's mass and
    rotational inertia are the nominal ones times (1 + mass)."""
    com: list[list[float]] = dc.field(default_factory=lambda: [[0.0, 0.0, 0.0]])
    """Centre-of-mass offset per link, [x, y, z] in the link's frame (m), added to the
    nominal centre of mass (the rotational inertia about the centre of mass is kept)."""
    friction: list[float] = dc.field(default_factory=lambda: [0.0])
    """Relative LuGre error per joint (dimensionless, > -1): stiffness, damping, viscous,
    Coulomb and stiction torques times (1 + friction) (the Stribeck velocity and exponent
    kept); non-zero needs the scenario's `friction`."""
    position_noise: float = 0.0
    """Standard deviation of white Gaussian noise on the measured joint positions (rad),
    drawn at the control period (the log period if continuous); 0: none."""
    velocity_noise: float = 0.0
    """Standard deviation of the noise on the measured joint velocities (rad/s); 0: none."""
    noise_seed: int = 0
    """Seed of the measurement noise (an integer >= 0): the same seed, the same noise."""
    delay: float = 0.0
    """Measurement delay between the plant's state and the controller (s), rounded to whole
    control periods (log periods if continuous); a non-zero delay is at least one period.
    0: none."""
    payload_mass: float = 0.0
    """A tool the controller does not know, in the simulated arm only (kg, >= 0): a point
    mass on the end-effector's body (in a sweep, drawn uniformly in [0, value]); 0: none."""
    payload_center_of_mass: list[float] = dc.field(default_factory=lambda: [0.0, 0.0, 0.0])
    """That tool's centre of mass, [x, y, z] in the end-effector frame (m) (in a sweep, a
    radius: drawn uniformly within the ball of that radius about the frame's origin)."""
