"""LuGre joint friction (thesis section 3.4.1, eqs. 3.19-3.22), one bristle state per joint.

The thesis's eq. (3.21) drops the bristle state from the friction torque; this module uses the
standard LuGre torque tau_F = sigma0 z + sigma1 zdot + sigma2 qdot (docs/thesis_corrections.md).

Per joint, with v = qdot the joint velocity and z the mean bristle deflection (rad):

    zdot  = v - sigma0 |v| z / s(v)                              # eq. (3.20)
    tau_F = sigma0 z + sigma1 zdot + sigma2 v                    # eq. (3.21), corrected
    s(v)  = Fc + (Fs - Fc) exp(-(|v| / v_s)^exponent)            # eq. (3.22)

The thesis's alpha is 1 / v_s with exponent 1; exponent 2 is Canudas de Wit's classic curve.

The model is stiff: the bristle relaxes at the rate sigma0 |v| / s(v) (about 3e3 1/s at 1 rad/s
with the defaults below, 3e5 1/s with sigma0 = 1e5). Simulate it with an implicit integrator
(``SimulatorConfig(integration_scheme="implicit_euler")``) or keep sigma0 small.

Two implementations with the same equations:

- ``LuGreFriction``, a Python ``LeafSystem`` with named ports and declared prerequisites;
- ``MakeLuGreFrictionSymbolic``, a ``SymbolicVectorSystem`` evaluated in C++ (several times
  cheaper per evaluation, which matters when an implicit integrator differentiates it by finite
  differences), with one stacked input and one stacked output port.

Both take one ``LuGreParameters`` (``polystab_drake.parameters``) per joint.
"""

import dataclasses
from collections.abc import Sequence

import numpy as np
import pydrake.symbolic as sym
from pydrake.systems.framework import BasicVector, Context, ContinuousState, LeafSystem
from pydrake.systems.primitives import MatrixGain, SymbolicVectorSystem

# The parameter type lives below both the systems and the schema, which describes the same
# parameters in a scenario file (`scenarios.LuGreJoint` is this type).
from polystab_drake.parameters import LuGreParameters

__all__ = [
    "LuGreFriction",
    "LuGreParameters",
    "MakeLuGreFrictionSymbolic",
    "MakeVelocitySelector",
    "SteadyStateFriction",
    "StribeckFunction",
]


def StribeckFunction(parameters: LuGreParameters, velocity):
    """s(v) = Fc + (Fs - Fc) exp(-(|v| / v_s)^exponent), eq. (3.22), in N m (array-friendly)."""
    p = parameters
    speed_ratio = np.abs(np.asarray(velocity, dtype=float)) / p.stribeck_velocity
    return p.coulomb + (p.stiction - p.coulomb) * np.exp(-(speed_ratio**p.stribeck_exponent))


def SteadyStateFriction(parameters: LuGreParameters, velocity):
    """Friction torque at constant velocity v: s(v) sign(v) + sigma2 v (the Stribeck curve).

    This is the limit of tau_F when v is held long enough for the bristle to settle at
    z* = s(v) sign(v) / sigma0. At v = 0 it returns 0 (the static torque is then set by z).
    """
    velocity = np.asarray(velocity, dtype=float)
    return StribeckFunction(parameters, velocity) * np.sign(velocity) + (
        parameters.viscous * velocity
    )


def _ValidatedArrays(parameters: Sequence[LuGreParameters]) -> dict[str, np.ndarray]:
    """One array per field, with one entry per joint, after validating every joint."""
    parameters = list(parameters)
    if len(parameters) == 0:
        raise ValueError("parameters: need one LuGreParameters per joint, got none")
    for joint, p in enumerate(parameters):
        if not isinstance(p, LuGreParameters):
            raise TypeError(f"parameters[{joint}] is a {type(p).__name__}, not LuGreParameters")
        p.Validate()
    return {
        field.name: np.array([getattr(p, field.name) for p in parameters], dtype=float)
        for field in dataclasses.fields(LuGreParameters)
    }


class LuGreFriction(LeafSystem):
    r"""LuGre friction on N joints, between a controller's torque and the plant's actuation.

    Continuous state: z (N), the bristle deflection of each joint (rad), zero by default.
    The friction torque depends on z and the joint velocities only, not on the commanded
    torque, so friction can be fed back (to a compensator, say) without an algebraic loop.

    .. pydrake_system::

        name: LuGreFriction
        input_ports:
        - joint_velocities
        - commanded_torque
        output_ports:
        - friction_torque
        - applied_torque

    - ``joint_velocities`` (N, rad/s): qdot, for example the plant's state through
      ``MakeVelocitySelector``.
    - ``commanded_torque`` (N, N m): the controller's torque tau.
    - ``friction_torque`` (N, N m): tau_F = sigma0 z + sigma1 zdot + sigma2 qdot.
    - ``applied_torque`` (N, N m): tau - tau_F, for the plant's actuation (eq. 3.19).

    Args:
        parameters: one ``LuGreParameters`` per joint, in the plant's velocity order.
    """

    def __init__(self, parameters: Sequence[LuGreParameters]):
        super().__init__()
        arrays = _ValidatedArrays(parameters)
        self._parameters = [dataclasses.replace(p) for p in parameters]
        self._num_joints = num_joints = len(self._parameters)
        # Constant configuration (never mutated): the per-joint coefficients as arrays.
        self._stiffness = arrays["stiffness"]
        self._damping = arrays["damping"]
        self._viscous = arrays["viscous"]
        self._coulomb = arrays["coulomb"]
        self._stiction_excess = arrays["stiction"] - arrays["coulomb"]
        self._stribeck_velocity = arrays["stribeck_velocity"]
        self._stribeck_exponent = arrays["stribeck_exponent"]
        self._unit_exponents = bool(np.all(self._stribeck_exponent == 1.0))

        self.DeclareContinuousState(num_joints)
        self._joint_velocities_port = self.DeclareVectorInputPort("joint_velocities", num_joints)
        self._commanded_torque_port = self.DeclareVectorInputPort("commanded_torque", num_joints)
        self._friction_torque_port = self.DeclareVectorOutputPort(
            "friction_torque",
            num_joints,
            self._CalcFrictionTorque,
            prerequisites_of_calc={self.xc_ticket(), self._joint_velocities_port.ticket()},
        )
        self._applied_torque_port = self.DeclareVectorOutputPort(
            "applied_torque",
            num_joints,
            self._CalcAppliedTorque,
            prerequisites_of_calc={
                self.xc_ticket(),
                self._joint_velocities_port.ticket(),
                self._commanded_torque_port.ticket(),
            },
        )

    @property
    def parameters(self) -> list[LuGreParameters]:
        """A copy of the per-joint parameters this system was built with."""
        return [dataclasses.replace(p) for p in self._parameters]

    @property
    def num_joints(self) -> int:
        return self._num_joints

    def get_joint_velocities_input_port(self):
        return self._joint_velocities_port

    def get_commanded_torque_input_port(self):
        return self._commanded_torque_port

    def get_friction_torque_output_port(self):
        return self._friction_torque_port

    def get_applied_torque_output_port(self):
        return self._applied_torque_port

    def _BristleRate(self, deflection: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """zdot of eq. (3.20) with s(v) of eq. (3.22)."""
        speed = np.abs(velocity)
        speed_ratio = speed / self._stribeck_velocity
        if not self._unit_exponents:  # skipping the power saves ~1 us of a ~17 us evaluation
            speed_ratio = speed_ratio**self._stribeck_exponent
        stribeck = self._coulomb + self._stiction_excess * np.exp(-speed_ratio)
        return velocity - self._stiffness * speed * deflection / stribeck

    def _FrictionTorque(self, context: Context) -> np.ndarray:
        deflection = context.get_continuous_state_vector().CopyToVector()
        velocity = self._joint_velocities_port.Eval(context)
        rate = self._BristleRate(deflection, velocity)
        # eq. (3.21) as corrected in docs/thesis_corrections.md.
        return self._stiffness * deflection + self._damping * rate + self._viscous * velocity

    def DoCalcTimeDerivatives(self, context: Context, derivatives: ContinuousState) -> None:
        deflection = context.get_continuous_state_vector().CopyToVector()
        velocity = self._joint_velocities_port.Eval(context)
        derivatives.get_mutable_vector().SetFromVector(self._BristleRate(deflection, velocity))

    def _CalcFrictionTorque(self, context: Context, output: BasicVector) -> None:
        output.SetFromVector(self._FrictionTorque(context))

    def _CalcAppliedTorque(self, context: Context, output: BasicVector) -> None:
        commanded = self._commanded_torque_port.Eval(context)
        output.SetFromVector(commanded - self._friction_torque_port.Eval(context))


def MakeLuGreFrictionSymbolic(
    parameters: Sequence[LuGreParameters], num_positions: int = 0
) -> SymbolicVectorSystem:
    """The equations of ``LuGreFriction`` as a C++-evaluated ``SymbolicVectorSystem``.

    Same state z (N, continuous, rad). A ``SymbolicVectorSystem`` has one input and one output
    port, so the signals are stacked:

    - input port 0 (2N): [joint_velocities; commanded_torque];
    - output port 0 (2N): [applied_torque; friction_torque] (the plant's actuation first:
      a ``Demultiplexer([N, N])`` splits it).

    Unlike ``LuGreFriction``, the single output port reports direct feedthrough from the whole
    input (commanded torque included), so feeding ``friction_torque`` back into the commanded
    torque makes an algebraic loop; wiring plant state -> velocities and applied torque ->
    plant actuation does not (the plant has no feedthrough from actuation to state).

    Args:
        parameters: one ``LuGreParameters`` per joint, in the plant's velocity order.
        num_positions: with nq > 0 the input is [q; qdot; commanded_torque] (nq + 2N): the
            plant's whole state, q unused, so no system has to select qdot from it.
    """
    if num_positions < 0:
        raise ValueError(f"num_positions must be >= 0, got {num_positions}")
    arrays = _ValidatedArrays(parameters)
    num_joints = len(arrays["stiffness"])
    deflection = sym.MakeVectorVariable(num_joints, "z")
    velocity = sym.MakeVectorVariable(num_joints, "v")
    commanded = sym.MakeVectorVariable(num_joints, "tau")
    rates, friction = [], []
    for j in range(num_joints):
        speed = sym.abs(velocity[j])
        speed_ratio = speed / arrays["stribeck_velocity"][j]
        exponent = arrays["stribeck_exponent"][j]
        if exponent != 1.0:
            speed_ratio = sym.pow(speed_ratio, exponent)
        coulomb = arrays["coulomb"][j]
        stribeck = coulomb + (arrays["stiction"][j] - coulomb) * sym.exp(-speed_ratio)
        rate = velocity[j] - arrays["stiffness"][j] * speed * deflection[j] / stribeck
        rates.append(rate)
        friction.append(
            arrays["stiffness"][j] * deflection[j]
            + arrays["damping"][j] * rate
            + arrays["viscous"][j] * velocity[j]
        )
    applied = [commanded[j] - friction[j] for j in range(num_joints)]
    return SymbolicVectorSystem(
        state=deflection,
        input=np.concatenate([sym.MakeVectorVariable(num_positions, "q"), velocity, commanded])
        if num_positions > 0
        else np.concatenate([velocity, commanded]),
        dynamics=np.array(rates, dtype=sym.Expression),
        output=np.array(applied + friction, dtype=sym.Expression),
    )


def MakeVelocitySelector(num_positions: int, num_velocities: int) -> MatrixGain:
    """A ``MatrixGain`` whose output is v from an input state [q; v] (size nq + nv)."""
    if num_positions < 0 or num_velocities <= 0:
        raise ValueError(
            f"num_positions = {num_positions} must be >= 0 and "
            f"num_velocities = {num_velocities} > 0"
        )
    selector = np.hstack([np.zeros((num_velocities, num_positions)), np.eye(num_velocities)])
    return MatrixGain(selector)
