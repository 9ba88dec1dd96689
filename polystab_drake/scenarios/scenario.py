"""The experiment: `Scenario`, its integrator settings, and `ScenarioError`."""

# No `from __future__ import annotations`: yaml_load_typed reads the dataclass field types
# at run time and does not resolve string annotations.
import dataclasses as dc

from polystab_drake.scenarios.arms import (
    ArmConfig,
    ExternalForce,
    JointFriction,
    Payload,
    Uncertainty,
    Urdf,
)
from polystab_drake.scenarios.drivers import DriverConfig, Simulated
from polystab_drake.scenarios.laws import (
    PD,
    Constraints,
    DampedMotion,
    DisturbanceObserver,
    FacetSelection,
    RedundancyConfig,
    TangentialConfig,
    ToolOrientationConfig,
    TransversalConfig,
)
from polystab_drake.scenarios.painting import Spray
from polystab_drake.scenarios.parts import Box, PolytopeConfig, TaskFrame, TaskFrameConfig


class ScenarioError(ValueError):
    """A scenario file or value is malformed; the message names the problem."""


@dc.dataclass
class SimulatorSettings:
    """The integrator (the fields of Drake's `SimulatorConfig`, as plain picklable data)."""

    integration_scheme: str = "runge_kutta3"
    """One of `pydrake.systems.analysis.GetIntegrationSchemes()`."""
    max_step_size: float = 0.01
    """The integrator's largest step (s, > 0)."""
    accuracy: float = 1.0e-6
    """The error-controlled integrator's target accuracy (dimensionless, relative; > 0)."""
    use_error_control: bool = True
    """Error control (needs an error-controlled scheme)."""
    target_realtime_rate: float = 0.0
    """Simulated seconds per wall second (dimensionless, >= 0): 0 as fast as possible; 1 paced
    at real time (for live viewing)."""
    publish_every_time_step: bool = False
    """Publish at every integrator step (off: publish events only)."""


@dc.dataclass
class Scenario:
    """One experiment: the part, where it sits, how the arm starts, and the controller."""

    name: str = ""
    """A short name, used in plots and recordings; in a shipped file, its key or file stem."""
    description: str = ""
    """One line on what the experiment shows."""
    polytope: PolytopeConfig = dc.field(default_factory=Box)
    """The part (task-frame coordinates): ``!Box``, ``!Sphere``, ``!Vertices``,
    ``!Halfspaces`` or ``!MeshFile``."""
    arm: ArmConfig = dc.field(default_factory=Urdf)
    """The arm, ``!Urdf`` or ``!Sdf`` (default: ours, `models/polystab_arm.urdf`)."""
    task_frame: TaskFrameConfig = dc.field(default_factory=TaskFrame)
    """Where the part's frame sits in the arm's world frame (``!Auto {}``: computed)."""
    initial_positions: list[float] | None = None
    """Joint positions at t = 0 (rad); None: solved from `initial_end_effector_position`, else
    (our arm only) `OUR_ARM_START`; another arm needs one of the two."""
    initial_end_effector_position: list[float] | None = None
    """The end-effector position at t = 0, [x, y, z] (m, task frame); the start is solved
    with Drake's InverseKinematics nearest the posture. Replaces `initial_positions`; None:
    not used."""
    initial_velocities: list[float] | None = None
    """Joint velocities at t = 0 (rad/s); None: at rest."""
    initial_end_effector_velocity: list[float] | None = None
    """If set, the end-effector velocity at t = 0, [x, y, z] (m/s, task frame), redundant
    joints at rest; it replaces `initial_velocities`. None: not used."""
    duration: float = 5.0
    """Simulated time (s, > 0)."""
    control_period: float = 0.01
    """Zero-order-hold period of the controller (s, >= 0); 0 runs it in continuous time."""
    log_period: float = 0.01
    """Sampling period of the log when the controller is continuous (s, > 0)."""
    sampled_data_linearization: bool = True
    """With control_period > 0: compute the held torque from the model terms at the predicted
    mid-period state, so the sampled loop is the designed one (docs/sampled_data.md)."""
    computation_delay: int = 0
    """Samples (0 or 1) between sampling the state and applying the torque computed from it."""
    delay_compensation: bool = True
    """With computation_delay 1: compute the torque for the state predicted one period ahead."""
    transversal: TransversalConfig = dc.field(default_factory=PD)
    """The transversal law on (xi1, xi2): ``!PD``, ``!LQR``, ``!PID`` or
    ``!LyapunovRedesign``."""
    tangential: TangentialConfig = dc.field(default_factory=DampedMotion)
    """The tangential task on the selected facet: ``!PointTarget``, ``!DampedMotion``,
    ``!PathFollowing`` or ``!Tracking``."""
    tool_orientation: ToolOrientationConfig | None = None
    """Hold the tool's axis too (``!NormalToFacet``, ``!FixedDirection``); None: the point
    task only, the thesis's."""
    redundant: RedundancyConfig | None = None
    """How the joints the task leaves free are held: ``!SelectedJoints`` (the thesis's) or
    ``!NullSpace``; None: the wrist PD on our 4-joint arm, the null-space posture on others."""
    selection: FacetSelection = dc.field(default_factory=FacetSelection)
    """Which facet is stabilized."""
    external_force: ExternalForce | None = None
    """An external force on the end-effector (a disturbance the controller does not know);
    None: none."""
    min_singular_value: float = 1e-3
    """The simulation stops with a named error when the decoupling matrix's smallest singular
    value falls below this (SI units of D, > 0)."""
    divergence_distance: float = 1.0
    """The simulation stops with a named error when the end-effector is farther than this from
    the polytope's surface (m, > 0)."""
    simulator: SimulatorSettings = dc.field(default_factory=SimulatorSettings)
    """The integrator."""
    friction: JointFriction | None = None
    """LuGre joint friction between the controller and the plant; None: frictionless."""
    torque_limits: bool = True
    """Saturate the joint torques at the plant's actuator effort limits."""
    constraints: Constraints | None = None
    """Keep the joint position, velocity and torque limits in the torque solve (a QP per
    step); None: today's law, which does not know the limits."""
    uncertainty: Uncertainty | None = None
    """Model mismatch: the simulated arm's mass, centre of mass, friction, measurement noise
    and delay differ from the controller's model; None: a perfect model."""
    driver: DriverConfig = dc.field(default_factory=Simulated)
    """Who moves the arm: ``!Simulated {}`` (the plant in the same diagram), or a real arm's
    LCM driver, ``!PandaLcm {...}`` or ``!IiwaLcm {...}`` (``polystab hardware``,
    docs/hardware.md)."""
    payload: Payload | None = None
    """A tool the user knows of on the end-effector's body, in the controller's model and the
    simulated arm; None: none (`uncertainty.payload_mass` adds one the controller does not
    know)."""
    disturbance_observer: DisturbanceObserver | None = None
    """Estimate the lumped disturbance of every linearized channel in joint space and
    subtract it from the torque (docs/observer.md); None: the laws as designed."""
    standoff: float = 0.0
    """The tool point held this far off the part along its normal (m, >= 0; any part):
    the controller stabilizes the part grown by it (every facet's b_i - standoff); 0: on the
    part, the thesis's (docs/painting.md)."""
    spray: Spray | None = None
    """A spray gun on the tool: the paint the run leaves is computed from its log
    (`SimulationLog.thickness`, docs/painting.md); None: no paint."""
    source_directory: str = ""
    """Set by LoadScenario: the scenario file's folder, for relative mesh paths ("" for
    data: the working directory)."""
