"""Model error and its remedies in a scenario: LuGre joint friction, torque limits, and the
robust transversal controllers (thesis sections 3.4 and 5.3.1).

The scenario schema (``Scenario.friction``, ``Scenario.torque_limits`` and the transversal
variants ``!PID`` and ``!LyapunovRedesign``) and the diagram pieces that
``BuildPolytopeStabilization`` calls::

    controller torque -> zero-order hold -> [Saturation at the effort limits]
        -> [LuGre: applied = tau - tau_F(qdot, z)] -> plant actuation

The controller does not know the friction: it feedback-linearizes the nominal plant.
"""

# No `from __future__ import annotations`: yaml_load_typed reads the dataclass field types
# at run time and does not resolve string annotations.
import dataclasses as dc
import math

import numpy as np
from pydrake.systems.framework import DiagramBuilder, OutputPort
from pydrake.systems.primitives import (
    Demultiplexer,
    LogVectorOutput,
    Multiplexer,
    Saturation,
)

from polystab_drake.systems.friction import (
    LuGreFriction,
    LuGreParameters,
    MakeLuGreFrictionSymbolic,
    MakeVelocitySelector,
)
from polystab_drake.systems.robust import TransversalLyapunovRedesign, TransversalPID

__all__ = [
    "PID",
    "AddJointFriction",
    "AddTorqueLimits",
    "JointFriction",
    "LyapunovRedesign",
    "MakeRobustTransversalController",
    "PlantEffortLimits",
]


# --- scenario schema ---------------------------------------------------------------------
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
    """PID (PD if ki = 0) plus Khalil's Lyapunov redesign, eq. (3.23) as corrected in SPEC.md.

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


@dc.dataclass
class JointFriction:
    """LuGre friction on the arm's joints (section 3.4.1), unknown to the controller."""

    joints: list[LuGreParameters] = dc.field(default_factory=lambda: [LuGreParameters()])
    """One entry per joint in the plant's velocity order, or a single entry for every joint."""
    implementation: str = "symbolic"
    """"symbolic" (a C++-evaluated SymbolicVectorSystem, ~5x cheaper) or "python" (the
    LuGreFriction LeafSystem)."""


# --- diagram pieces --------------------------------------------------------------------------
def MakeRobustTransversalController(config, integration_period: float = 0.0):
    """The controller of a ``!PID`` or ``!LyapunovRedesign`` config, or None for other kinds.

    `integration_period` > 0 (the control period) makes the integral discrete state.
    """
    if isinstance(config, PID):
        return TransversalPID(
            config.kp,
            config.ki,
            config.kd,
            reset_on_facet_switch=config.reset_on_facet_switch,
            integral_limit=config.integral_limit,
            integration_period=integration_period,
        )
    if isinstance(config, LyapunovRedesign):
        return TransversalLyapunovRedesign(
            config.kp,
            config.ki,
            config.kd,
            bound=config.bound,
            boundary_layer=config.boundary_layer,
            reset_on_facet_switch=config.reset_on_facet_switch,
            integral_limit=config.integral_limit,
            integration_period=integration_period,
        )
    return None


def PlantEffortLimits(plant) -> np.ndarray:
    """Each actuator's effort limit (N m), in actuation-input order (inf if unlimited)."""
    limits = np.full(plant.num_actuators(), np.inf)
    for index in plant.GetJointActuatorIndices():
        actuator = plant.get_joint_actuator(index)
        limits[actuator.input_start()] = actuator.effort_limit()
    return limits


def _ExpandFriction(friction: JointFriction, num_joints: int) -> list[LuGreParameters]:
    joints = list(friction.joints)
    if len(joints) == 1:
        joints = joints * num_joints
    if len(joints) != num_joints:
        raise ValueError(
            f"friction.joints has {len(joints)} entries: give one per joint ({num_joints}) or "
            "a single entry for all joints"
        )
    return joints


def AddTorqueLimits(
    builder: DiagramBuilder, plant, scenario, torque_output: OutputPort, log_period: float
) -> OutputPort:
    """With ``scenario.torque_limits``, saturates the torque at the plant's effort limits.

    Logs the commanded torque (``commanded_torque_log``) so the log can tell when the limits
    were active; returns the limited torque (or `torque_output` unchanged).
    """
    if not getattr(scenario, "torque_limits", False):
        return torque_output
    limits = PlantEffortLimits(plant)
    saturation = builder.AddNamedSystem("torque_limits", Saturation(-limits, limits))
    builder.Connect(torque_output, saturation.get_input_port())
    LogVectorOutput(torque_output, builder, publish_period=log_period).set_name(
        "commanded_torque_log"
    )
    return saturation.get_output_port()


def AddJointFriction(
    builder: DiagramBuilder, plant, scenario, torque_output: OutputPort, log_period: float
) -> OutputPort:
    """With ``scenario.friction``, puts LuGre friction between `torque_output` and the plant.

    Adds ``joint_friction`` (and, for the symbolic implementation, ``friction_inputs`` and
    ``friction_outputs``), logs the friction torque (``friction_log``) and returns the port
    to connect to the plant's actuation: the applied torque tau - tau_F.
    """
    friction = getattr(scenario, "friction", None)
    if friction is None:
        return torque_output
    num_joints = plant.num_velocities()
    if plant.num_actuators() != num_joints:
        raise ValueError("joint friction needs one actuator per joint")
    parameters = _ExpandFriction(friction, num_joints)
    if friction.implementation == "python":
        velocities = builder.AddNamedSystem(
            "joint_velocity_selector", MakeVelocitySelector(plant.num_positions(), num_joints)
        )
        builder.Connect(plant.get_state_output_port(), velocities.get_input_port())
        lugre = builder.AddNamedSystem("joint_friction", LuGreFriction(parameters))
        builder.Connect(velocities.get_output_port(), lugre.get_joint_velocities_input_port())
        builder.Connect(torque_output, lugre.get_commanded_torque_input_port())
        applied, friction_torque = (
            lugre.get_applied_torque_output_port(),
            lugre.get_friction_torque_output_port(),
        )
    elif friction.implementation == "symbolic":
        # The symbolic system reads the plant's whole state (q unused): no velocity selector.
        num_states = plant.num_positions() + num_joints
        lugre = builder.AddNamedSystem(
            "joint_friction", MakeLuGreFrictionSymbolic(parameters, plant.num_positions())
        )
        inputs = builder.AddNamedSystem("friction_inputs", Multiplexer([num_states, num_joints]))
        outputs = builder.AddNamedSystem(
            "friction_outputs", Demultiplexer([num_joints, num_joints])
        )
        builder.Connect(plant.get_state_output_port(), inputs.get_input_port(0))
        builder.Connect(torque_output, inputs.get_input_port(1))
        builder.Connect(inputs.get_output_port(), lugre.get_input_port())
        builder.Connect(lugre.get_output_port(), outputs.get_input_port())
        applied, friction_torque = outputs.get_output_port(0), outputs.get_output_port(1)
    else:
        raise ValueError(
            f"friction.implementation {friction.implementation!r}: use 'symbolic' or 'python'"
        )
    LogVectorOutput(friction_torque, builder, publish_period=log_period).set_name("friction_log")
    return applied
