"""Robust transversal controllers (thesis sections 2.4.3, 3.4.2, 5.3.1; tables 5.4, 5.5).

Both systems have the ports of ``TransversalStateFeedback`` (``transversal_state`` (xi1, xi2)
in, ``transversal_command`` v out), so a scenario swaps them in without touching the feedback
linearization. On a facet, with unmodelled joint friction, the transversal dynamics are
xi1'' = v + delta (delta the friction's acceleration along the facet normal):

- ``TransversalPID``: v = -kp xi1 - kd xi2 - ki I, with I = integral of xi1 dt (table 5.4);
- ``TransversalLyapunovRedesign``: the PID (or PD, ki = 0) plus Khalil's Lyapunov redesign
  (ch. 14, eq. 3.23 as corrected in docs/thesis_corrections.md): with
  A_cl = [[0, 1], [-kp, -kd]] and A_cl' P + P A_cl = -I, w = 2 B' P xi (B = [0, 1]'), and

      v_rob = -rho w / |w|     when rho |w| >= mu,
      v_rob = -rho^2 w / mu    otherwise (a boundary layer: continuous, no chattering).

The integral I is state of the controller. With ``integration_period`` 0 (the default, and
a continuous-time controller, ``control_period: 0``) it is continuous state, integrated
exactly by the simulator. With ``integration_period`` T > 0 (the diagram passes the control
period) it is discrete state, the forward-Euler digital integrator I[k+1] = I[k] + T xi1[k] of
a sampled controller, updated every T: the command at t_k reads I[k] = T (xi1[0] + ... +
xi1[k-1]), the continuous integral to O(T) per unit time. This is what a digital controller
behind the zero-order hold computes anyway, and it keeps the controller out of the
simulator's derivative evaluations: with continuous I, every derivative evaluation of the
(stiff, LuGre) plant evaluated xi1, that is the Python task kinematics (~250 us each).
Anti-windup: conditional integration, so |I| <= integral_limit (to one step, T |xi1|).

Facet switches: with ``reset_on_facet_switch`` the system grows a ``facet`` input (the facet
signal) and a discrete state holding the last facet index; a periodic unrestricted update
sets I to zero when the index changes (the integral of one facet's distance means nothing on
the next facet); with a discrete integral the same check runs in the integrator's update,
every T, in place of the unrestricted event. Without it, I is kept across switches.
"""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, Context, EventStatus, LeafSystem, State
from scipy.linalg import solve_continuous_lyapunov

from polystab_drake.systems._kernels import PIDCommand, RedesignCommand
from polystab_drake.systems.facet_signal import FACET_SIGNAL_SIZE

__all__ = [
    "ConditionalIntegralRate",
    "LyapunovRedesignCommand",
    "NominalLyapunovMatrix",
    "TransversalLyapunovRedesign",
    "TransversalPID",
]

_B = np.array([0.0, 1.0])


def NominalLyapunovMatrix(kp: float, kd: float) -> np.ndarray:
    """P > 0 solving A_cl' P + P A_cl = -I for A_cl = [[0, 1], [-kp, -kd]] (Khalil ch. 14)."""
    closed_loop = np.array([[0.0, 1.0], [-float(kp), -float(kd)]])
    # scipy solves A X + X A^H = Q: pass A = A_cl' to get A_cl' P + P A_cl = -I.
    return solve_continuous_lyapunov(closed_loop.T, -np.eye(2))


def LyapunovRedesignCommand(w: float, bound: float, boundary_layer: float) -> float:
    """v_rob(w): -rho sign(w) when rho |w| >= mu, else -rho^2 w / mu (rho = bound, mu =
    boundary_layer); continuous at rho |w| = mu (the compiled `RedesignCommand`)."""
    return RedesignCommand(float(w), float(bound), float(boundary_layer))


def ConditionalIntegralRate(error: float, integral: float, limit: float) -> float:
    """The rate of an integral kept to |I| <= limit by conditional integration (anti-windup):
    `error`, but 0 while I sits at the clamp and `error` pushes it outward (it may always
    unwind)."""
    winding_up = (integral >= limit and error > 0) or (integral <= -limit and error < 0)
    return 0.0 if winding_up else error


class TransversalPID(LeafSystem):
    r"""v = -kp xi1 - kd xi2 - ki I, I' = xi1 (integral action, table 5.4: 9 / 12 / 6).

    .. pydrake_system::

        name: TransversalPID
        input_ports:
        - transversal_state
        - facet (only with reset_on_facet_switch)
        output_ports:
        - transversal_command

    State: I (m s), the integral of the transversal error xi1, zero by default: continuous
    state, or (``integration_period`` > 0) discrete state updated every period.

    Args:
        kp, ki, kd: the gains (1/s^2, 1/s^3, 1/s); kp, kd > 0 and 0 <= ki < kp kd (the
            closed loop s^3 + kd s^2 + kp s + ki is then Hurwitz).
        integral_limit: anti-windup clamp on |I| (m s); ki * integral_limit is the largest
            acceleration the integral may command (m/s^2).
        reset_on_facet_switch: add the ``facet`` input and zero I when its index changes.
        facet_check_period: how often the facet index is compared (s), with a continuous
            integral (a discrete one compares it every integration period).
        integration_period: 0 for a continuous integral; T > 0 for the forward-Euler
            discrete integral updated every T (s), normally the control period.
    """

    def __init__(
        self,
        kp: float = 9.0,
        ki: float = 12.0,
        kd: float = 6.0,
        *,
        integral_limit: float = np.inf,
        reset_on_facet_switch: bool = False,
        facet_check_period: float = 0.01,
        integration_period: float = 0.0,
    ):
        super().__init__()
        if not integration_period >= 0:
            raise ValueError(f"integration_period must be >= 0, got {integration_period}")
        if not (kp > 0 and kd > 0 and 0 <= ki < kp * kd):
            raise ValueError(
                f"transversal PID gains need kp > 0, kd > 0 and 0 <= ki < kp kd for a Hurwitz "
                f"closed loop: kp={kp}, ki={ki}, kd={kd}"
            )
        if not integral_limit > 0:
            raise ValueError(f"integral_limit must be positive, got {integral_limit}")
        self.kp, self.ki, self.kd = float(kp), float(ki), float(kd)
        self.integral_limit = float(integral_limit)
        self.reset_on_facet_switch = bool(reset_on_facet_switch)
        self.integration_period = float(integration_period)
        self._state_port = self.DeclareVectorInputPort("transversal_state", 2)
        if self.is_discrete():
            self._integral_index = self.DeclareDiscreteState(1)
        else:
            self._integral_index = self.DeclareContinuousState(1)
        self._facet_port = None
        if self.reset_on_facet_switch:
            if not facet_check_period > 0:
                raise ValueError(f"facet_check_period must be positive, got {facet_check_period}")
            self._facet_port = self.DeclareVectorInputPort("facet", FACET_SIGNAL_SIZE)
            # The last facet index seen; -1 before the first check.
            self._last_facet_index = self.DeclareDiscreteState(np.array([-1.0]))
            if not self.is_discrete():
                self.DeclarePeriodicUnrestrictedUpdateEvent(
                    facet_check_period, 0.0, self._ResetOnFacetSwitch
                )
        if self.is_discrete():
            self.DeclarePeriodicDiscreteUpdateEvent(
                self.integration_period, 0.0, self._DiscreteIntegralUpdate
            )
        # The command depends on xi and I only: no feedthrough from `facet`, so a selector that
        # reads the controller's state makes no algebraic loop.
        integral_ticket = self.xd_ticket() if self.is_discrete() else self.xc_ticket()
        self._command_port = self.DeclareVectorOutputPort(
            "transversal_command",
            1,
            self._CalcCommand,
            prerequisites_of_calc={integral_ticket, self._state_port.ticket()},
        )

    def get_transversal_state_input_port(self):
        return self._state_port

    def get_transversal_command_output_port(self):
        return self._command_port

    def get_facet_input_port(self):
        """The ``facet`` input (only with ``reset_on_facet_switch``)."""
        if self._facet_port is None:
            raise RuntimeError("this TransversalPID has no facet input (reset_on_facet_switch)")
        return self._facet_port

    def has_facet_input_port(self) -> bool:
        return self._facet_port is not None

    def is_discrete(self) -> bool:
        """True if I is discrete state (``integration_period`` > 0)."""
        return self.integration_period > 0

    def GetIntegral(self, context: Context) -> float:
        if self.is_discrete():
            return float(context.get_discrete_state(self._integral_index).GetAtIndex(0))
        return float(context.get_continuous_state_vector().GetAtIndex(0))

    def SetIntegral(self, context: Context, value: float) -> None:
        if self.is_discrete():
            context.get_mutable_discrete_state(self._integral_index).SetAtIndex(0, float(value))
        else:
            context.get_mutable_continuous_state_vector().SetAtIndex(0, float(value))

    def NominalCommand(self, transversal_state, integral: float) -> float:
        """-kp xi1 - kd xi2 - ki clamp(I) (the compiled `PIDCommand`)."""
        xi = np.asarray(transversal_state, dtype=float)
        return PIDCommand(
            float(xi[0]), float(xi[1]), float(integral), self.kp, self.kd, self.ki,
            self.integral_limit,
        )  # fmt: skip

    def Command(self, transversal_state, integral: float) -> float:
        """The law this system outputs, as a plain function (for tests and plots)."""
        return self.NominalCommand(transversal_state, integral)

    def _CalcCommand(self, context: Context, output: BasicVector) -> None:
        output.SetAtIndex(
            0, self.Command(self._state_port.Eval(context), self.GetIntegral(context))
        )

    def IntegralRate(self, context: Context) -> float:
        """I' = xi1, or 0 at the clamp while xi1 pushes outward (conditional integration)."""
        error = float(self._state_port.Eval(context)[0])
        return ConditionalIntegralRate(error, self.GetIntegral(context), self.integral_limit)

    def DoCalcTimeDerivatives(self, context: Context, derivatives) -> None:
        if not self.is_discrete():
            derivatives.get_mutable_vector().SetAtIndex(0, self.IntegralRate(context))

    def _DiscreteIntegralUpdate(self, context: Context, discrete_state) -> None:
        # I[k+1] = I[k] + T xi1[k] (forward Euler), or 0 after a facet switch.
        integral = self.GetIntegral(context) + self.integration_period * self.IntegralRate(context)
        if self.reset_on_facet_switch:
            index = float(round(self._facet_port.Eval(context)[0]))
            last = discrete_state.get_mutable_vector(self._last_facet_index)
            if index != last.GetAtIndex(0):
                last.SetAtIndex(0, index)
                integral = 0.0
        discrete_state.get_mutable_vector(self._integral_index).SetAtIndex(0, integral)

    def _ResetOnFacetSwitch(self, context: Context, state: State) -> EventStatus:
        index = float(round(self._facet_port.Eval(context)[0]))
        if index == context.get_discrete_state(self._last_facet_index).GetAtIndex(0):
            # Unchanged: the simulator skips applying it (which would invalidate every cache).
            return EventStatus.DidNothing()
        state.get_mutable_discrete_state(self._last_facet_index).SetAtIndex(0, index)
        state.get_mutable_continuous_state().get_mutable_vector().SetAtIndex(0, 0.0)
        return EventStatus.Succeeded()


class TransversalLyapunovRedesign(TransversalPID):
    r"""The PID (or PD with ki = 0) plus the Lyapunov redesign term v_rob (module docstring).

    .. pydrake_system::

        name: TransversalLyapunovRedesign
        input_ports:
        - transversal_state
        - facet (only with reset_on_facet_switch)
        output_ports:
        - transversal_command

    P is computed from the nominal PD part (kp, kd) only: the integral is treated as part of
    the disturbance it cancels.

    Args:
        kp, ki, kd, integral_limit, reset_on_facet_switch, facet_check_period,
            integration_period: as for ``TransversalPID``.
        bound: rho (m/s^2), the bound on the disturbance acceleration to dominate; the
            saturated term's magnitude.
        boundary_layer: mu (m/s^2, as rho |w|), the width of the linear region: inside it
            the redesign acts as extra feedback of gain rho^2 / mu on w = 2 B' P xi.
    """

    def __init__(
        self,
        kp: float = 9.0,
        ki: float = 12.0,
        kd: float = 6.0,
        *,
        bound: float = 1.0,
        boundary_layer: float = 0.2,
        integral_limit: float = np.inf,
        reset_on_facet_switch: bool = False,
        facet_check_period: float = 0.01,
        integration_period: float = 0.0,
    ):
        super().__init__(
            kp,
            ki,
            kd,
            integral_limit=integral_limit,
            reset_on_facet_switch=reset_on_facet_switch,
            facet_check_period=facet_check_period,
            integration_period=integration_period,
        )
        if not (bound >= 0 and boundary_layer > 0):
            raise ValueError(
                f"Lyapunov redesign needs bound >= 0 and boundary_layer > 0: bound={bound}, "
                f"boundary_layer={boundary_layer}"
            )
        self.bound, self.boundary_layer = float(bound), float(boundary_layer)
        self.lyapunov_matrix = NominalLyapunovMatrix(self.kp, self.kd)
        # w = 2 B' P xi = gain . xi
        self._w_gain = 2.0 * _B @ self.lyapunov_matrix

    def RedesignSignal(self, transversal_state) -> float:
        """w = 2 B' P xi."""
        return float(self._w_gain @ np.asarray(transversal_state, dtype=float))

    def Command(self, transversal_state, integral: float) -> float:
        robust = LyapunovRedesignCommand(
            self.RedesignSignal(transversal_state), self.bound, self.boundary_layer
        )
        return self.NominalCommand(transversal_state, integral) + robust
