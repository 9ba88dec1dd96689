"""Trajectory tracking on a facet with an exosystem (section 4.3.1, thm. 4.3.1, ex. 4.3.2).

The plant is the facet's tangential double integrator w1 = (eta1, eta2), w1' = A1 w1 + B1 v
(+ A3 w2); the exosystem w2' = A2 w2 generates the reference, and e = D1 w1 + D2 w2 is the
tracking error. With (X, U) solving the regulator equations (thm. 4.3.1 as corrected in
docs/thesis_corrections.md)

    A1 X - X A2 + A3 + B1 U = 0,    D1 X + D2 = 0,

and F1 making A1 + B1 F1 Hurwitz, v = F1 w1 + (U - F1 X) w2 drives w1 - X w2 -> 0 with the
poles of A1 + B1 F1, and so e = D1 (w1 - X w2) -> 0.
"""

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, LeafSystem, ValueProducer

from polystab_drake.systems.facet_signal import FACET_SIGNAL_SIZE, UnpackFacet


class RegulatorEquationsError(ValueError):
    """The regulator equations have no solution (thm. 4.3.1's condition fails)."""


def SolveRegulatorEquations(A1, B1, A2, A3, D1, D2, tolerance: float = 1e-9):
    """(X, U, residual) solving A1 X - X A2 + A3 + B1 U = 0 and D1 X + D2 = 0.

    Vectorized with vec(A X B) = (B' kron A) vec(X) (column-major vec) and solved by least
    squares; `residual` is the largest entry of the equations' left-hand sides at the solution.

    Raises:
        RegulatorEquationsError: the residual exceeds `tolerance` (no exact solution).
    """
    A1, B1, A2, A3, D1, D2 = (
        np.atleast_2d(np.asarray(M, dtype=float)) for M in (A1, B1, A2, A3, D1, D2)
    )
    n1, m = B1.shape
    n2 = A2.shape[0]
    p = D1.shape[0]
    identity1, identity2 = np.eye(n1), np.eye(n2)
    # Unknowns: vec(X) (n1 n2), vec(U) (m n2).
    sylvester = np.hstack(
        [np.kron(identity2, A1) - np.kron(A2.T, identity1), np.kron(identity2, B1)]
    )
    output = np.hstack([np.kron(identity2, D1), np.zeros((p * n2, m * n2))])
    lhs = np.vstack([sylvester, output])
    rhs = -np.concatenate([A3.ravel(order="F"), D2.ravel(order="F")])
    solution, *_ = np.linalg.lstsq(lhs, rhs, rcond=None)
    X = solution[: n1 * n2].reshape((n1, n2), order="F")
    U = solution[n1 * n2 :].reshape((m, n2), order="F")
    residual = max(
        float(np.max(np.abs(A1 @ X - X @ A2 + A3 + B1 @ U))), float(np.max(np.abs(D1 @ X + D2)))
    )
    if residual > tolerance:
        raise RegulatorEquationsError(
            f"the regulator equations have no solution: least-squares residual {residual:.3g}"
        )
    return X, U, residual


def DoubleIntegratorGains(poles, dimension: int = 2) -> np.ndarray:
    """F1 (dimension x 2 dimension) placing the poles of eta1'' = v, state (eta1, eta2).

    Axis k gets poles (poles[2k], poles[2k+1]): kp = p1 p2, kd = -(p1 + p2) (the closed form;
    scipy's place_poles refuses a pole repeated more often than rank B, as ex. 4.3.2's four
    poles at -10 are). Complex poles must come in conjugate pairs on one axis.
    """
    poles = np.asarray(poles, dtype=complex).reshape(dimension, 2)
    kp = np.real(poles[:, 0] * poles[:, 1])
    kd = -np.real(poles[:, 0] + poles[:, 1])
    if np.any(kp <= 0) or np.any(kd <= 0):
        raise ValueError(f"poles must have negative real parts, got {poles.ravel().tolist()}")
    return np.hstack([-np.diag(kp), -np.diag(kd)])


def TangentialDoubleIntegrator() -> tuple[np.ndarray, np.ndarray]:
    """(A1, B1) of the facet's tangential double integrator w1' = A1 w1 + B1 v, w1 = (eta1,
    eta2) (eq. 3.8 on the two tangential axes)."""
    A1 = np.block([[np.zeros((2, 2)), np.eye(2)], [np.zeros((2, 2)), np.zeros((2, 2))]])
    return A1, np.vstack([np.zeros((2, 2)), np.eye(2)])


def StraightLineExosystem(dimension: int = 2):
    """(A2, D1, D2) of ex. 4.3.2 in our ordering w = (position, velocity): a reference moving
    at constant velocity, and e = w2 - w1 (D1 = -I, D2 = I)."""
    A2 = np.zeros((2 * dimension, 2 * dimension))
    A2[:dimension, dimension:] = np.eye(dimension)
    return A2, -np.eye(2 * dimension), np.eye(2 * dimension)


class ExosystemTracking(LeafSystem):
    """Tangential tracking controller with the exosystem as its continuous state (thm. 4.3.1).

    State w2 (continuous, w2' = A2 w2, initial value `exosystem_initial_state`); output
    v = F1 w1 + (U - F1 X) w2 with w1 = `tangential_state` = (eta1, eta2). The exosystem is
    written in the tangent coordinates of one facet (the thesis's single plane), so the
    system has no `facet` input.

    .. pydrake_system::

        name: ExosystemTracking
        input_ports:
        - tangential_state
        output_ports:
        - tangential_command
        - reference
        - tracking_error
    """

    def __init__(self, exosystem_matrix, exosystem_initial_state, D1, D2, poles):
        super().__init__()
        self.A1, self.B1 = TangentialDoubleIntegrator()
        self.A2 = np.asarray(exosystem_matrix, dtype=float)
        self.D1, self.D2 = np.asarray(D1, dtype=float), np.asarray(D2, dtype=float)
        n2 = self.A2.shape[0]
        self.X, self.U, self.regulator_residual = SolveRegulatorEquations(
            self.A1, self.B1, self.A2, np.zeros((4, n2)), self.D1, self.D2
        )
        self.F1 = DoubleIntegratorGains(poles)
        self.F2 = self.U - self.F1 @ self.X
        self.closed_loop_poles = np.linalg.eigvals(self.A1 + self.B1 @ self.F1)
        self._state_port = self.DeclareVectorInputPort("tangential_state", 4)
        # The model vector is the default state: the exosystem's initial condition.
        self._initial_state = np.asarray(exosystem_initial_state, dtype=float).reshape(n2)
        self.DeclareContinuousState(BasicVector(self._initial_state))
        state_ticket = {self.xc_ticket()}
        self._command_port = self.DeclareVectorOutputPort(
            "tangential_command", 2, self._CalcCommand
        )
        self._reference_port = self.DeclareVectorOutputPort(
            "reference", n2, self._CalcReference, prerequisites_of_calc=state_ticket
        )
        self._error_port = self.DeclareVectorOutputPort(
            "tracking_error", self.D1.shape[0], self._CalcError
        )

    def DoCalcTimeDerivatives(self, context, derivatives):
        w2 = context.get_continuous_state_vector().CopyToVector()
        derivatives.get_mutable_vector().SetFromVector(self.A2 @ w2)

    def _CalcCommand(self, context, output):
        w1 = self._state_port.Eval(context)
        w2 = context.get_continuous_state_vector().CopyToVector()
        output.SetFromVector(self.F1 @ w1 + self.F2 @ w2)

    def _CalcReference(self, context, output):
        output.SetFromVector(context.get_continuous_state_vector().CopyToVector())

    def _CalcError(self, context, output):
        w1 = self._state_port.Eval(context)
        w2 = context.get_continuous_state_vector().CopyToVector()
        output.SetFromVector(self.D1 @ w1 + self.D2 @ w2)

    def get_tangential_state_input_port(self):
        return self._state_port

    def get_tangential_command_output_port(self):
        return self._command_port

    def get_reference_output_port(self):
        return self._reference_port

    def get_tracking_error_output_port(self):
        return self._error_port


# --- Tracking across the facets of a polytope -------------------------------------------------
#
# The thesis solves the regulator problem on one plane and leaves the polytope open (section
# 4.3.1). Here the exosystem lives in the task frame: a reference r(t) on the polytope's
# surface, a polyline of way-points run at constant speed (on segment k the straight-line
# exosystem of ex. 4.3.2 in 3D, w' = A2 w with w = (r, rdot); at a way-point its velocity is
# reset to the next segment's). On the selected facet i (the `facet` signal) the facet's
# exosystem is w2 = (Q_i r, Q_i rdot), so that, with the same straight-line (A2, D1, D2),
# the regulator equations give X = I, U = 0 (test_regulator_equations_straight_line) and
# thm. 4.3.1's law v = F1 w1 + (U - F1 X) w2 is F1 (w1 - w2):
#
#     v = Q_i rddot - kp (eta1 - Q_i r) - kd (eta2 - Q_i rdot),
#
# with F1 = [-diag(kp), -diag(kd)] placing the poles (-10 in ex. 4.3.2); Q_i rddot is the
# feedforward U w2 of an exosystem with acceleration (zero on a segment). Switching facets
# only switches Q_i: the law needs no facet-specific state, and the reference's clock is the
# context's time.
#
# The transversal half. The selector switches up to epsilon before a ridge (Lemma 3.2.2's
# velocity test), while the reference is still on the old facet: a transversal law that
# regulates xi1 -> 0 then pulls the end-effector onto the new plane ahead of the reference
# (3.3 mm of error at each crossing of cube_tracking). So the reference's normal part goes
# into the transversal law too: the transversal controller (any of PD, LQR, PID, redesign)
# is fed the error (xi1 - (a_i r + b_i), xi2 - a_i rdot) and a_i rddot is added to its
# output. Then on every facet the task-frame error y - r obeys the facet's linear error
# dynamics on all three axes, and a switch rotates only the axes: if the transversal and
# tangential poles are the same, e'' = -kp e - kd e' holds in 3D straight through switches.


class SurfaceReferenceError(ValueError):
    """The reference polyline is not on the polytope's surface."""


class SurfaceReference:
    """r(t): a polyline of way-points on the surface of a polytope, run at constant speed.

    r(0) is the first way-point; after the last the reference holds it (velocity 0). Each
    segment must lie on one facet (both its ends on the facet's polygon), so that every
    ridge crossing is a way-point; `segment_facets` lists, per segment, the facets holding it
    (several if it runs along a ridge).

    The surface has a kink at every ridge, so a reference that stays on it and crosses a
    ridge at constant speed has a velocity jump there, which no controller with bounded
    acceleration tracks exactly (the error peaks at about |jump| / (e omega) for poles at
    -omega). With `rest_at_way_points`, each segment is run rest to rest with the quintic
    time scaling s(u) = 10 u^3 - 15 u^4 + 6 u^5 (u = time / segment duration, the same
    durations as at constant `speed`, so the same mean speed; peak 1.875 `speed`): r, rdot
    and rddot are continuous, rdot = rddot = 0 at every way-point, and the feedforward rddot
    makes tracking exact through the corners.
    """

    def __init__(
        self,
        way_points,
        speed: float,
        polytope=None,
        tolerance: float = 1e-9,
        rest_at_way_points: bool = False,
    ):
        self.rest_at_way_points = bool(rest_at_way_points)
        self.way_points = np.asarray(way_points, dtype=float)
        if self.way_points.ndim != 2 or self.way_points.shape[1] != 3:
            raise SurfaceReferenceError("way_points must be a list of 3D points")
        if len(self.way_points) < 2:
            raise SurfaceReferenceError("way_points needs at least two points")
        if not (np.isfinite(speed) and speed > 0):
            raise SurfaceReferenceError(f"speed must be positive, got {speed}")
        self.speed = float(speed)
        steps = np.diff(self.way_points, axis=0)
        lengths = np.linalg.norm(steps, axis=1)
        if np.any(lengths <= tolerance):
            raise SurfaceReferenceError("way_points repeats a point")
        self.directions = steps / lengths[:, None]
        self.arc_lengths = np.concatenate([[0.0], np.cumsum(lengths)])
        self.switch_times = self.arc_lengths / self.speed  # arrival at each way-point
        self.duration = float(self.switch_times[-1])
        self.segment_facets = None
        if polytope is not None:
            self.segment_facets = [
                self._FacetsHolding(polytope, start, end, tolerance)
                for start, end in zip(self.way_points[:-1], self.way_points[1:], strict=True)
            ]

    @staticmethod
    def _FacetsHolding(polytope, start, end, tolerance) -> list[int]:
        """The facets holding the segment start -> end: both ends within `tolerance` of the
        facet's polygon (a convex polygon then holds the whole segment), from the facet index."""
        for point in (start, end):
            if not polytope.contains(point, tolerance):
                raise SurfaceReferenceError(f"way-point {point.tolist()} is outside the polytope")
        on_both = np.intersect1d(
            polytope.facets_within(start, tolerance), polytope.facets_within(end, tolerance)
        )
        facets = on_both.tolist()
        if not facets:
            raise SurfaceReferenceError(
                f"segment {start.tolist()} -> {end.tolist()} is on no facet: put a way-point "
                "at every ridge crossing"
            )
        return facets

    def Evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(r, rdot, rddot) at time t. At constant speed rddot is 0 (the corners are velocity
        jumps); rest to rest it is the quintic's."""
        if t >= self.duration:
            return self.way_points[-1].copy(), np.zeros(3), np.zeros(3)
        if self.rest_at_way_points:
            if t <= 0.0:
                return self.way_points[0].copy(), np.zeros(3), np.zeros(3)
            k = self.SegmentAt(t)
            segment_time = self.switch_times[k + 1] - self.switch_times[k]
            length = self.arc_lengths[k + 1] - self.arc_lengths[k]
            u = (t - self.switch_times[k]) / segment_time
            s = u**3 * (10.0 - 15.0 * u + 6.0 * u * u)
            s_dot = 30.0 * u * u * (1.0 - u) ** 2 / segment_time
            s_ddot = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / segment_time**2
            direction = self.directions[k]
            return (
                self.way_points[k] + length * s * direction,
                length * s_dot * direction,
                length * s_ddot * direction,
            )
        if t <= 0.0:
            return self.way_points[0].copy(), self.speed * self.directions[0], np.zeros(3)
        k = self.SegmentAt(t)
        velocity = self.speed * self.directions[k]
        return self.way_points[k] + (t - self.switch_times[k]) * velocity, velocity, np.zeros(3)

    def Positions(self, times) -> np.ndarray:
        """(K, 3) r at each time."""
        return np.array([self.Evaluate(float(t))[0] for t in np.atleast_1d(times)])

    def SegmentAt(self, t: float) -> int:
        """The segment index the reference is on at time t (clamped to the last)."""
        k = int(np.searchsorted(self.switch_times, t, side="right")) - 1
        return int(np.clip(k, 0, len(self.directions) - 1))


def CrossFacetTrackingCommand(tangent_basis, tangential_state, r, rdot, rddot, F1) -> np.ndarray:
    """v = Q rddot + F1 ((eta1, eta2) - (Q r, Q rdot)): thm. 4.3.1's law (X = I, U = 0 plus
    the exosystem's acceleration as feedforward) on the facet with tangent basis Q."""
    Q = np.asarray(tangent_basis, dtype=float)
    reference = np.concatenate([Q @ r, Q @ rdot])
    return Q @ rddot + np.asarray(F1) @ (np.asarray(tangential_state) - reference)


class SurfaceExosystemTracking(LeafSystem):
    """Tracking of a surface reference r(t) across the facets of a polytope.

    Stateless: the exosystem's state is a function of the context's time (its clock starts at
    t = 0), so no Python runs between control samples. On the facet of the `facet` input
    (tangent basis Q_i) the command is `CrossFacetTrackingCommand` with the gains F1 of
    `poles` (two per tangential axis). Outputs: the reference (r, rdot) in the task frame,
    and the tangential tracking error e = (Q_i r - eta1, Q_i rdot - eta2) (ExosystemTracking's
    e = w2 - w1).

    The transversal half (used when the diagram wires it, `Tracking.transversal_reference`):
    `transversal_error` = (xi1 - (a_i r + b_i), xi2 - a_i rdot), the state to feed the
    transversal controller, and `transversal_feedforward` = a_i rddot, to add to its command.

    .. pydrake_system::

        name: SurfaceExosystemTracking
        input_ports:
        - tangential_state
        - facet
        - transversal_state
        output_ports:
        - tangential_command
        - reference
        - tracking_error
        - transversal_error
        - transversal_feedforward
    """

    def __init__(self, reference: SurfaceReference, poles):
        super().__init__()
        self.reference = reference
        self.F1 = DoubleIntegratorGains(poles)
        self.kp, self.kd = -np.diag(self.F1[:, :2]), -np.diag(self.F1[:, 2:])
        A1, B1 = TangentialDoubleIntegrator()
        self.closed_loop_poles = np.linalg.eigvals(A1 + B1 @ self.F1)
        self._state_port = self.DeclareVectorInputPort("tangential_state", 4)
        self._facet_port = self.DeclareVectorInputPort("facet", FACET_SIGNAL_SIZE)
        time_ticket = {self.time_ticket()}
        # (r, rdot, rddot) once per time: the command, the transversal error and the
        # feedforward of a control step all read it.
        self._reference_cache = self.DeclareCacheEntry(
            description="reference at the context's time",
            value_producer=ValueProducer(
                allocate=lambda: AbstractValue.Make((None, None, None)),
                calc=self._CalcReferenceCache,
            ),
            prerequisites_of_calc=time_ticket,
        )
        self._command_port = self.DeclareVectorOutputPort(
            "tangential_command", 2, self._CalcCommand
        )
        self._reference_port = self.DeclareVectorOutputPort(
            "reference", 6, self._CalcReference, prerequisites_of_calc=time_ticket
        )
        self._error_port = self.DeclareVectorOutputPort("tracking_error", 4, self._CalcError)
        self._transversal_state_port = self.DeclareVectorInputPort("transversal_state", 2)
        self._transversal_error_port = self.DeclareVectorOutputPort(
            "transversal_error", 2, self._CalcTransversalError
        )
        self._transversal_feedforward_port = self.DeclareVectorOutputPort(
            "transversal_feedforward",
            1,
            self._CalcTransversalFeedforward,
            prerequisites_of_calc={self.time_ticket(), self._facet_port.ticket()},
        )

    def ReferenceTime(self, context) -> float:
        """The exosystem's clock: the context's time (the reference starts at t = 0)."""
        return context.get_time()

    def _CalcReferenceCache(self, context, value):
        value.set_value(self.reference.Evaluate(self.ReferenceTime(context)))

    def _EvalReference(self, context):
        """(r, rdot, rddot) at the context's time (cached)."""
        return self._reference_cache.Eval(context)

    def _TangentBasis(self, context):
        return UnpackFacet(self._facet_port.Eval(context)).tangent_basis

    def _CalcCommand(self, context, output):
        r, rdot, rddot = self._EvalReference(context)
        output.SetFromVector(
            CrossFacetTrackingCommand(
                self._TangentBasis(context),
                self._state_port.Eval(context),
                r,
                rdot,
                rddot,
                self.F1,
            )
        )

    def _CalcReference(self, context, output):
        r, rdot, _ = self._EvalReference(context)
        output.SetFromVector(np.concatenate([r, rdot]))

    def _CalcError(self, context, output):
        Q = self._TangentBasis(context)
        r, rdot, _ = self._EvalReference(context)
        output.SetFromVector(np.concatenate([Q @ r, Q @ rdot]) - self._state_port.Eval(context))

    def _CalcTransversalError(self, context, output):
        facet = UnpackFacet(self._facet_port.Eval(context))
        r, rdot, _ = self._EvalReference(context)
        xi = self._transversal_state_port.Eval(context)
        output.SetFromVector(
            [xi[0] - (facet.normal @ r + facet.offset), xi[1] - facet.normal @ rdot]
        )

    def _CalcTransversalFeedforward(self, context, output):
        normal = UnpackFacet(self._facet_port.Eval(context)).normal
        _, _, rddot = self._EvalReference(context)
        output.SetAtIndex(0, float(normal @ rddot))

    def get_tangential_state_input_port(self):
        return self._state_port

    def get_facet_input_port(self):
        return self._facet_port

    def get_transversal_state_input_port(self):
        return self._transversal_state_port

    def get_transversal_error_output_port(self):
        return self._transversal_error_port

    def get_transversal_feedforward_output_port(self):
        return self._transversal_feedforward_port

    def get_tangential_command_output_port(self):
        return self._command_port

    def get_reference_output_port(self):
        return self._reference_port

    def get_tracking_error_output_port(self):
        return self._error_port
