"""Nested transverse feedback linearization: follow a path on the surface (section 4.2).

On a facet, eta1'' = v_tangential (eq. 4.2). With the path's transversal error rho(eta1) and arc
coordinate varpi(eta1) as outputs, eps1 = rho, eps2 = drho eta2, and varpi_dot = dvarpi eta2,

    v_tangential = [drho; dvarpi]^-1 ([w_eps; w_speed] - [eta2' H_rho eta2; eta2' H_varpi eta2])

gives eps'' = w_eps and varpi'' = w_speed exactly (eq. 4.5-4.6). The thesis's eq. (4.5) adds
the Hessian terms; subtracting them is what makes eq. (4.6) hold. The outer laws are
w_eps = -kp eps1 - kd eps2 and w_speed = -kd_speed (varpi_dot - speed) (table 5.3: 9 / 6, 6).

Robust variants of w_eps (section 5.3.1, tables 5.4-5.5), for friction the feedback
linearization does not know (eps'' = w_eps + delta):

- integral action (``ki`` > 0): w_eps -= ki I with I' = eps1, a continuous state of the
  system, clamped at ``integral_limit`` by conditional integration (as ``TransversalPID``);
- Lyapunov redesign (``redesign_bound`` rho > 0): w_eps += v_rob(w), w = 2 B' P (eps1, eps2),
  P from the nominal closed loop [[0, 1], [-kp, -kd]] (``NominalLyapunovMatrix``) and v_rob
  Khalil's boundary-layer law (``LyapunovRedesignCommand``, docs/thesis_corrections.md's eq. 3.23).

The speed law is w_speed = -kd_speed (varpi_dot - speed) (table 5.4: Kd 6 on the speed, no
integral). Optionally (``ki_speed`` > 0) it gets integral action too, w_speed -= ki_speed J with
J' = varpi_dot - speed (the arc-length lag behind the reference), a continuous state clamped at
``speed_integral_limit`` by conditional integration: at rest the proportional speed law pushes
with only kd_speed * speed (0.06 m/s^2 for table 5.3), which joint stiction easily holds.
With the defaults (ki = 0, rho = 0, ki_speed = 0) the system has no state and is exactly the
nominal law.

Integral states are continuous by default; with ``integration_period`` T > 0 (the diagram
passes the control period) they are discrete, forward-Euler I[k+1] = I[k] + T eps1[k] (and J
alike), as ``TransversalPID``'s: the sampled controller behind the zero-order hold, and no
Python in the simulator's derivative evaluations.
"""

import math

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, Context, LeafSystem, ValueProducer

from polystab_drake.geometry.locator import TIE_TOLERANCE
from polystab_drake.paths import SurfacePath
from polystab_drake.systems._kernels import NestedPathCommand, PIDCommand, RedesignCommand
from polystab_drake.systems.facet_signal import FACET_SIGNAL_SIZE, UnpackFacet
from polystab_drake.systems.robust import ConditionalIntegralRate, NominalLyapunovMatrix

_B = np.array([0.0, 1.0])

PATH_STATE_SIZE = 4
"""The `path_state` output: (eps1, eps2, varpi, varpi_dot) = (rho, rho_dot, arc, arc rate)."""


class NestedPathFollowing(LeafSystem):
    """Tangential controller that follows a `SurfacePath` at a constant speed (eq. 4.3-4.6).

    On a facet the path does not cross, given the `polytope`, it routes (section 4.2): the
    facet sequence ``polytope.route(current, target)`` to the path facet nearest by route
    length (ties to the lowest index), and the point law v = -route_kp (eta1 - Q m) -
    route_kd eta2 to the way-point m = ``polytope.ridge_midpoint(current, next)``, so the
    selector switches at that ridge; on the next facet the next way-point, until a facet with
    a piece is selected and the nested law takes over. The route depends only on the current
    facet, so the controller stays stateless. The default route gains 1 / 2 are the point
    law of section 5.3.1 (double pole at -1: no overshoot of the ridge, about 2-3 s to it).
    Without a polytope it falls back to the path's nearest sampled point.

    With ``ridge_slowdown`` > 0 (m), the speed set-point falls linearly to
    ``ridge_speed_fraction`` of ``speed`` over the last ``ridge_slowdown`` of arc length
    before the piece ends at a ridge, which limits the transversal overshoot at the switch.

    Robust w_eps (module docstring): ``ki`` > 0 adds the integral I of eps1 as state
    (continuous, or discrete with ``integration_period`` > 0; held constant on a facet the
    path does not cross); ``redesign_bound`` > 0 adds the
    Lyapunov redesign term. ki must satisfy 0 <= ki < kp kd (s^3 + kd s^2 + kp s + ki Hurwitz).

    .. pydrake_system::

        name: NestedPathFollowing
        input_ports:
        - tangential_state
        - facet
        output_ports:
        - tangential_command
        - path_state
    """

    def __init__(
        self,
        path: SurfacePath,
        speed: float,
        kp: float = 9.0,
        kd: float = 6.0,
        kd_speed: float = 6.0,
        ridge_slowdown: float = 0.0,
        ridge_speed_fraction: float = 0.3,
        *,
        ki: float = 0.0,
        integral_limit: float = np.inf,
        redesign_bound: float = 0.0,
        redesign_boundary_layer: float = 0.2,
        ki_speed: float = 0.0,
        speed_integral_limit: float = np.inf,
        polytope=None,
        route_kp: float = 1.0,
        route_kd: float = 2.0,
        integration_period: float = 0.0,
    ):
        super().__init__()
        if not integration_period >= 0:
            raise ValueError(f"integration_period must be >= 0, got {integration_period}")
        if not (route_kp > 0 and route_kd > 0):
            raise ValueError(f"route gains must be positive: {route_kp}, {route_kd}")
        if not (kp > 0 and kd > 0 and kd_speed > 0):
            raise ValueError(
                f"path-following gains must be positive: kp={kp}, kd={kd}, kd_speed={kd_speed}"
            )
        if not (ridge_slowdown >= 0 and 0 < ridge_speed_fraction <= 1):
            raise ValueError(
                f"ridge_slowdown must be >= 0 and ridge_speed_fraction in (0, 1], got "
                f"{ridge_slowdown}, {ridge_speed_fraction}"
            )
        if not (0 <= ki < kp * kd and integral_limit > 0):
            raise ValueError(
                f"path integral action needs 0 <= ki < kp kd (Hurwitz) and integral_limit > 0: "
                f"ki={ki}, kp={kp}, kd={kd}, integral_limit={integral_limit}"
            )
        if not (ki_speed >= 0 and speed_integral_limit > 0):
            raise ValueError(
                f"speed integral action needs ki_speed >= 0 and speed_integral_limit > 0: "
                f"ki_speed={ki_speed}, speed_integral_limit={speed_integral_limit}"
            )
        if not (redesign_bound >= 0 and redesign_boundary_layer > 0):
            raise ValueError(
                f"path Lyapunov redesign needs redesign_bound >= 0 and redesign_boundary_layer "
                f"> 0: {redesign_bound}, {redesign_boundary_layer}"
            )
        self.path = path
        self.speed = float(speed)
        self.kp, self.kd, self.kd_speed = float(kp), float(kd), float(kd_speed)
        self.ki, self.integral_limit = float(ki), float(integral_limit)
        self.ki_speed, self.speed_integral_limit = float(ki_speed), float(speed_integral_limit)
        self.redesign_bound = float(redesign_bound)
        self.redesign_boundary_layer = float(redesign_boundary_layer)
        # w = 2 B' P e = gain . (eps1, eps2), P of the nominal PD closed loop (Khalil ch. 14).
        self.lyapunov_matrix = NominalLyapunovMatrix(self.kp, self.kd)
        self._redesign_gain = 2.0 * _B @ self.lyapunov_matrix
        # The gains of the compiled command (`NestedPathCommand`), in its order.
        self._command_gains = np.concatenate(
            [
                [self.kp, self.kd, self.ki, self.integral_limit, self.kd_speed],
                [self.ki_speed, self.speed_integral_limit, self.redesign_bound],
                [self.redesign_boundary_layer],
                np.ravel(self._redesign_gain),
            ]
        ).astype(float)
        # Load the compiled command now (diagram construction), not in the run's first step.
        two, two_by_two = np.zeros(2), np.eye(2)
        NestedPathCommand(
            two, 0.0, two, two_by_two, two, two_by_two, self._command_gains, 0.0, 0.0, 0.0
        )
        self.ridge_slowdown = float(ridge_slowdown)
        self.ridge_speed_fraction = float(ridge_speed_fraction)
        self._samples = path.Sample()
        self.polytope = polytope
        self.route_kp, self.route_kd = float(route_kp), float(route_kd)
        # facet -> (route, next way-point): a memo of the pure function `Route`, not state.
        self._routes: dict[int, tuple[list[int], np.ndarray]] = {}
        self._state_port = self.DeclareVectorInputPort("tangential_state", 4)
        self._facet_port = self.DeclareVectorInputPort("facet", FACET_SIGNAL_SIZE)
        # The path coordinates at the inputs, shared by the command, the path state and the
        # integrators' update (the piece's evaluation was done three times a step).
        self._coordinates_cache = self.DeclareCacheEntry(
            description="path coordinates",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make((None, None, None)),
                calc=self._CalcCoordinatesCache,
            ),
            prerequisites_of_calc={self._state_port.ticket(), self._facet_port.ticket()},
        )
        self._command_port = self.DeclareVectorOutputPort(
            "tangential_command", 2, self._CalcCommand
        )
        self._path_state_port = self.DeclareVectorOutputPort(
            "path_state", BasicVector(PATH_STATE_SIZE), self._CalcPathState
        )
        # State: [I] if ki > 0 (integral of eps1, m s), then [J] if ki_speed > 0 (integral of
        # the arc-rate error, m); continuous, or one discrete group updated every
        # integration_period.
        self.integration_period = float(integration_period)
        self._speed_index = 1 if self.ki > 0 else 0
        num_states = int(self.ki > 0) + int(self.ki_speed > 0)
        if num_states and self.is_discrete():
            self._integral_group = self.DeclareDiscreteState(num_states)
            self.DeclarePeriodicDiscreteUpdateEvent(
                self.integration_period, 0.0, self._DiscreteIntegralUpdate
            )
        elif num_states:
            self.DeclareContinuousState(num_states)

    def is_discrete(self) -> bool:
        """True if the integral states are discrete (``integration_period`` > 0)."""
        return self.integration_period > 0

    def _IntegralVector(self, context: Context):
        if self.is_discrete():
            return context.get_discrete_state(self._integral_group)
        return context.get_continuous_state_vector()

    def _MutableIntegralVector(self, context: Context):
        if self.is_discrete():
            return context.get_mutable_discrete_state(self._integral_group)
        return context.get_mutable_continuous_state_vector()

    def has_integral(self) -> bool:
        return self.ki > 0

    def GetIntegral(self, context: Context) -> float:
        """I (m s); 0 without integral action."""
        if not self.has_integral():
            return 0.0
        return float(self._IntegralVector(context).GetAtIndex(0))

    def has_speed_integral(self) -> bool:
        return self.ki_speed > 0

    def GetSpeedIntegral(self, context: Context) -> float:
        """J (m), the integral of the arc-rate error; 0 without speed integral action."""
        if not self.has_speed_integral():
            return 0.0
        return float(self._IntegralVector(context).GetAtIndex(self._speed_index))

    def SetSpeedIntegral(self, context: Context, value: float) -> None:
        if not self.has_speed_integral():
            raise RuntimeError("this NestedPathFollowing has no speed integral (ki_speed = 0)")
        self._MutableIntegralVector(context).SetAtIndex(self._speed_index, float(value))

    def SpeedCommand(self, speed_error: float, speed_integral: float = 0.0) -> float:
        """w_speed = -kd_speed (varpi_dot - speed) - ki_speed clamp(J) (varpi'' = w_speed):
        the PID law (`PIDCommand`) on the arc length without its position term."""
        return PIDCommand(
            0.0, float(speed_error), float(speed_integral), 0.0, self.kd_speed, self.ki_speed,
            self.speed_integral_limit,
        )  # fmt: skip

    def SetIntegral(self, context: Context, value: float) -> None:
        if not self.has_integral():
            raise RuntimeError("this NestedPathFollowing has no integral state (ki = 0)")
        self._MutableIntegralVector(context).SetAtIndex(0, float(value))

    def RedesignSignal(self, eps1: float, eps2: float) -> float:
        """w = 2 B' P (eps1, eps2)."""
        return float(self._redesign_gain @ np.array([eps1, eps2], dtype=float))

    def PathTransversalCommand(self, eps1: float, eps2: float, integral: float = 0.0) -> float:
        """w_eps = -kp eps1 - kd eps2 - ki clamp(I) [+ v_rob(2 B' P eps)] (eps'' = w_eps):
        the compiled laws `NestedPathCommand` applies (`PIDCommand`, `RedesignCommand`)."""
        eps1, eps2 = float(eps1), float(eps2)
        command = PIDCommand(
            eps1, eps2, float(integral), self.kp, self.kd, self.ki, self.integral_limit
        )
        if self.redesign_bound > 0:
            command += RedesignCommand(
                self.RedesignSignal(eps1, eps2), self.redesign_bound, self.redesign_boundary_layer
            )
        return command

    def SpeedSetpoint(self, piece, arc_length: float) -> float:
        """The speed set-point at `arc_length` on `piece` (slowed near its end at a ridge)."""
        if self.ridge_slowdown <= 0 or len(self.path.pieces) < 2:
            return self.speed
        remaining = piece.start_arc_length + piece.length - arc_length
        fraction = np.clip(remaining / self.ridge_slowdown, self.ridge_speed_fraction, 1.0)
        return self.speed * float(fraction)

    def Route(self, facet: int) -> tuple[list[int], np.ndarray]:
        """(route, way-point) from `facet` (no piece on it): the facet sequence to the path
        facet nearest by route length (centroid -> ridge mid-point -> centroid, the graph's
        weights; ties to the lowest index) and the mid-point of its first ridge."""
        facet = int(facet)
        if facet not in self._routes:
            if self.polytope is None:
                raise RuntimeError("routing needs the polytope (NestedPathFollowing(polytope=))")
            centroids = self.polytope.facet_centroids
            best = None
            for target in sorted(self.path.facets):
                route = self.polytope.route(facet, target)
                length = 0.0
                for i, j in zip(route[:-1], route[1:], strict=True):
                    middle = self.polytope.ridge_midpoint(i, j)
                    length += np.linalg.norm(centroids[i] - middle)
                    length += np.linalg.norm(middle - centroids[j])
                if best is None or length < best[0] - TIE_TOLERANCE:
                    best = (length, route)
            route = best[1]
            self._routes[facet] = (route, self.polytope.ridge_midpoint(route[0], route[1]))
        return self._routes[facet]

    def CalcCommand(
        self, tangential_state, facet_signal, integral: float = 0.0, speed_integral: float = 0.0
    ) -> np.ndarray:
        """v_tangential (2,) at (eta1, eta2) on the facet of `facet_signal` (eq. 4.5), with the
        integral states `integral` (ignored unless ki > 0) and `speed_integral` (ignored unless
        ki_speed > 0)."""
        facet, piece, c = self._Coordinates(tangential_state, facet_signal)
        return self._Command(tangential_state, facet, piece, c, integral, speed_integral)

    def _Coordinates(self, tangential_state, facet_signal):
        """(facet frame, piece on it or None, its PathCoordinates at eta1 or None)."""
        facet = UnpackFacet(facet_signal)
        piece = self.path.PieceOnFacet(facet.index)
        if piece is None:
            return facet, None, None
        return facet, piece, piece.Evaluate(tangential_state[:2], facet.tangent_basis)

    def _CalcCoordinatesCache(self, context, abstract_value):
        tangential_state = np.array(self._state_port.Eval(context))
        facet_signal = self._facet_port.Eval(context)
        abstract_value.set_value(
            (tangential_state, *self._Coordinates(tangential_state, facet_signal))
        )

    def _Command(self, tangential_state, facet, piece, c, integral, speed_integral):
        eta1, eta2 = tangential_state[:2], tangential_state[2:]
        if piece is None and self.polytope is not None:
            _, way_point = self.Route(facet.index)
            Q = facet.tangent_basis
            return -self.route_kp * (eta1 - Q @ way_point) - self.route_kd * eta2
        if piece is None:
            Q = facet.tangent_basis
            nearest = self._samples[np.argmin(np.linalg.norm(self._samples @ Q.T - eta1, axis=1))]
            return -self.kp * (eta1 - Q @ nearest) - self.kd * eta2
        # eq. (4.5) in one compiled call (the readable form: PathTransversalCommand,
        # SpeedCommand and the Cramer solve of [drho; dvarpi] x = w - curvature).
        command, determinant = NestedPathCommand(
            np.ascontiguousarray(eta2, dtype=float),
            float(c.transversal_error),
            np.ascontiguousarray(c.transversal_error_gradient, dtype=float),
            np.ascontiguousarray(c.transversal_error_hessian, dtype=float),
            np.ascontiguousarray(c.arc_length_gradient, dtype=float),
            np.ascontiguousarray(c.arc_length_hessian, dtype=float),
            self._command_gains,
            float(integral),
            self.SpeedSetpoint(piece, c.arc_length),
            float(speed_integral) if self.ki_speed > 0 else 0.0,
        )
        if determinant == 0.0:
            raise np.linalg.LinAlgError("Singular matrix")
        return command

    def CalcPathState(self, tangential_state, facet_signal) -> np.ndarray:
        """(eps1, eps2, varpi, varpi_dot); NaN on a facet the path does not cross."""
        _, _, c = self._Coordinates(tangential_state, facet_signal)
        return self._PathState(tangential_state, c)

    @staticmethod
    def _PathState(tangential_state, c) -> np.ndarray:
        if c is None:
            return np.full(PATH_STATE_SIZE, np.nan)
        eta2 = tangential_state[2:]
        return np.array(
            [
                c.transversal_error,
                c.transversal_error_gradient @ eta2,
                c.arc_length,
                c.arc_length_gradient @ eta2,
            ]
        )

    def _CalcCommand(self, context, output):
        output.SetFromVector(
            self._Command(
                *self._coordinates_cache.Eval(context),
                self.GetIntegral(context),
                self.GetSpeedIntegral(context),
            )
        )

    @staticmethod
    def _ConditionalRate(error: float, integral: float, limit: float) -> float:
        """The integrator's rate: 0 off the path (NaN), else `ConditionalIntegralRate`."""
        return 0.0 if math.isnan(error) else ConditionalIntegralRate(float(error), integral, limit)

    def IntegralRates(self, context: Context) -> np.ndarray:
        """(I', J') as stored (only the states that exist): I' = eps1 and J' = varpi_dot -
        speed on the path's facets, 0 elsewhere and at a clamp pushed outward."""
        return self._Rates(context, self._IntegralVector(context).CopyToVector())

    def _Rates(self, context: Context, integrals: np.ndarray) -> np.ndarray:
        tangential_state, _, piece, c = self._coordinates_cache.Eval(context)
        rates = np.zeros(len(integrals))
        if c is None:  # off the path's facets: hold
            return rates
        if self.ki > 0:  # has_integral()
            rates[0] = self._ConditionalRate(
                float(c.transversal_error), integrals[0], self.integral_limit
            )
        if self.ki_speed > 0:  # has_speed_integral()
            gradient = c.arc_length_gradient
            arc_rate = float(gradient[0] * tangential_state[2] + gradient[1] * tangential_state[3])
            rates[self._speed_index] = self._ConditionalRate(
                arc_rate - self.SpeedSetpoint(piece, c.arc_length),
                integrals[self._speed_index],
                self.speed_integral_limit,
            )
        return rates

    def DoCalcTimeDerivatives(self, context: Context, derivatives) -> None:
        if self.is_discrete() or not (self.has_integral() or self.has_speed_integral()):
            return
        derivatives.get_mutable_vector().SetFromVector(self.IntegralRates(context))

    def _DiscreteIntegralUpdate(self, context: Context, discrete_state) -> None:
        # x[k+1] = x[k] + T x'[k] (forward Euler) for x = (I, J).
        integrals = self._IntegralVector(context).CopyToVector()
        discrete_state.get_mutable_vector(self._integral_group).SetFromVector(
            integrals + self.integration_period * self._Rates(context, integrals)
        )

    def _CalcPathState(self, context, output):
        tangential_state, _, _, c = self._coordinates_cache.Eval(context)
        output.SetFromVector(self._PathState(tangential_state, c))

    def get_tangential_state_input_port(self):
        return self._state_port

    def get_facet_input_port(self):
        return self._facet_port

    def get_tangential_command_output_port(self):
        return self._command_port

    def get_path_state_output_port(self):
        return self._path_state_port
