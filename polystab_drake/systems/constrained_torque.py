"""The torque solve with joint position, velocity and torque limits: one quadratic program
per control step, which is the unconstrained law itself whenever no limit is near.

Today's law (systems/feedback_linearization.py) picks the joint accelerations qdd_law that
meet every task row exactly (the surface xi, the tangential eta, the tool axis's two angles)
with the posture in the null space, and applies tau = M qdd + h. The limits, with T the
hold period and m the margin, are linear in qdd (discrete-time barriers one period ahead):

    q_min + m <= q + T v + T^2 / 2 qdd <= q_max - m        (joint_limits)
    -v_max <= v + T qdd <= v_max                            (velocity_limits)
    v + T qdd <= sqrt(2 a d+), -(v + T qdd) <= sqrt(2 a d-)   (with a braking acceleration
        a: d+- the distances to the limits, less the margin, after one period at |v|)
    -tau_max <= M qdd + h <= tau_max                        (torque_limits)

If qdd_law meets them all, it is returned as it is (the torque is today's, bit for bit).
Otherwise a dense quadratic program solves, over qdd,

    min  sum_k w_k |A_k qdd - b_k|^2 + w_p |qdd - qdd_law|^2   subject to the limits,

with the task channels in priority order, the surface first (w = 1e8), then the tangential
task (1e5), the tool axis (1e2), the posture (w_p = 1e-2, a pull towards the law's own
null-space motion): when the tasks cannot all hold, the lower priorities give way first;
the limits (and the torque bounds) are hard constraints. If the position and velocity
barriers cannot hold within the torque bounds, a second QP makes them soft (slacks weighted
`RECOVERY_WEIGHT`) with the torque bounds still hard.

The QPs are small and dense (N unknowns, or 3N with the slacks; 2N to 6N inequality rows) and
are solved exactly by the Goldfarb-Idnani dual active-set method (quadprog, compiled): the
weighted task rows are folded into the Hessian, the position and velocity rows (both on qdd
itself) merged into one box. 10-40 us a solve for the Panda (benchmarks/README.md), where
OSQP on the stacked residual form took 120-190 us and needed thousands of iterations at the
weights' 1e9 spread.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import quadprog

PRIORITY_WEIGHTS = (1e6, 1e3, 1.0)
"""The weights of the surface, tangential and tool-axis channels (in that order)."""
POSTURE_WEIGHT = 1e-3
"""The weight of |qdd - qdd_law|^2 (the posture and the rest of the null space)."""
BARRIER_RATE = 0.1
"""gamma: each period the distance to a position limit (less the margin) may shrink by at
most this fraction (1: the state one period ahead merely inside)."""
RECOVERY_WEIGHT = 1e8
"""The weight of the position and velocity barriers' slacks when they cannot hold."""
ACTIVE_TOLERANCE = 1e-9
"""A limit row counts as active within this of its bound (in its own units)."""
CONSTRAINT_KINDS = ("joint_limits", "velocity_limits", "torque_limits")
"""The kinds of limit, in the order of the ``active_constraints`` signal."""


class ConstraintError(RuntimeError):
    """The limits admit no joint acceleration (the torque bounds cannot keep the joints
    inside their position or velocity limits one period ahead)."""


class JointLimits(NamedTuple):
    """The limits the solve keeps (inf: none), each (N,) in the plant's velocity order."""

    lower: np.ndarray  # q_min + margin (rad or m)
    upper: np.ndarray  # q_max - margin
    velocity: np.ndarray  # v_max (rad/s or m/s), > 0
    torque: np.ndarray  # tau_max (N m or N), > 0


class ConstrainedSolution(NamedTuple):
    accelerations: np.ndarray  # qdd (N,)
    active: np.ndarray  # (3,): active rows of each kind (`CONSTRAINT_KINDS`)
    solved: bool  # whether the QP ran (False: the law met every limit)


class ConstrainedAccelerations:
    """The constrained solve for an arm of N joints held every `period` seconds (the module
    docstring). `limits` is a `JointLimits`; a kind left out has infinite bounds."""

    def __init__(self, limits: JointLimits, period: float, braking: float | None = None):
        if not (np.isfinite(period) and period > 0):
            raise ValueError(f"the constrained solve needs a control period > 0 s, got {period}")
        if braking is not None and not (np.isfinite(braking) and braking > 0):
            raise ValueError(f"the braking acceleration must be > 0, got {braking}")
        self.braking = None if braking is None else float(braking)
        self.limits = JointLimits(*(np.asarray(x, dtype=float) for x in limits))
        self.period = float(period)

    def Bounds(self, q, v, mass_matrix, bias):
        """(C, lower, upper) with lower <= C qdd <= upper the three kinds stacked (3N rows)."""
        T, lim = self.period, self.limits
        n = len(q)
        scale = 2.0 / T**2
        # the discrete-time barrier h_{k+1} >= (1 - gamma) h_k on h = q - (q_min + m) (and
        # on (q_max - m) - q): the joint may approach its limit only geometrically
        keep = 1.0 - BARRIER_RATE
        position = (
            (lim.lower + keep * (q - lim.lower) - q - T * v) * scale,
            (lim.upper - keep * (lim.upper - q) - q - T * v) * scale,
        )
        speed_up, speed_down = lim.velocity, lim.velocity
        if self.braking is not None:  # within the speed that can still stop at the limit
            room_up = np.maximum(lim.upper - q - T * np.maximum(v, 0.0), 0.0)
            room_down = np.maximum(q - lim.lower - T * np.maximum(-v, 0.0), 0.0)
            speed_up = np.minimum(speed_up, np.sqrt(2.0 * self.braking * room_up))
            speed_down = np.minimum(speed_down, np.sqrt(2.0 * self.braking * room_down))
        velocity = (-speed_down - v) / T, (speed_up - v) / T
        torque = -lim.torque - bias, lim.torque - bias
        C = np.vstack([np.eye(n), np.eye(n), mass_matrix])
        lower = np.concatenate([position[0], velocity[0], torque[0]])
        upper = np.concatenate([position[1], velocity[1], torque[1]])
        return C, lower, upper

    @staticmethod
    def _Qp(hessian, linear, rows, lower, upper):
        """argmin x' `hessian` x / 2 - `linear` x subject to `lower` <= `rows` x <= `upper`
        (infinite bounds dropped), exactly; None when the rows admit no x."""
        keep_low, keep_high = np.isfinite(lower), np.isfinite(upper)
        constraints = np.vstack([rows[keep_low], -rows[keep_high]])
        bounds = np.concatenate([lower[keep_low], -upper[keep_high]])
        try:
            return quadprog.solve_qp(hessian, linear, constraints.T, bounds)[0]
        except ValueError as error:
            if "inconsistent" in str(error):  # "constraints are inconsistent, no solution"
                return None
            raise ConstraintError(f"the torque solve's QP: {error}") from error

    def Solve(self, q, v, mass_matrix, bias, channels, law) -> ConstrainedSolution:
        """qdd for the state (q, v), tau = `mass_matrix` qdd + `bias`; `channels` the task
        rows [(A_k, b_k)] in priority order (surface, tangential, tool axis: absent ones
        left out or given as empty), `law` today's qdd_law."""
        n = len(q)
        C, lower, upper = self.Bounds(q, v, mass_matrix, bias)
        values = C @ law
        if np.all(values >= lower - ACTIVE_TOLERANCE) and np.all(
            values <= upper + ACTIVE_TOLERANCE
        ):
            return ConstrainedSolution(np.asarray(law, dtype=float), np.zeros(3), False)
        rows, targets, weights = [], [], []
        for (matrix, target), weight in zip(channels, PRIORITY_WEIGHTS, strict=False):
            matrix = np.atleast_2d(np.asarray(matrix, dtype=float))
            if matrix.size == 0:
                continue
            rows.append(matrix)
            targets.append(np.asarray(target, dtype=float).reshape(-1))
            weights.append(np.full(matrix.shape[0], weight))
        rows, targets, weights = np.vstack(rows), np.concatenate(targets), np.concatenate(weights)
        law = np.asarray(law, dtype=float)
        # sum_k w_k |A_k qdd - b_k|^2 + w_p |qdd - law|^2 = qdd' G qdd - 2 a' qdd + const
        weighted = rows.T * weights
        hessian = weighted @ rows + POSTURE_WEIGHT * np.eye(n)
        linear = weighted @ targets + POSTURE_WEIGHT * law
        # the position and velocity rows are both on qdd itself: one box
        box_lower = np.maximum(lower[:n], lower[n : 2 * n])
        box_upper = np.minimum(upper[:n], upper[n : 2 * n])
        hard = np.vstack([np.eye(n), mass_matrix])
        hard_lower = np.concatenate([box_lower, lower[2 * n :]])
        hard_upper = np.concatenate([box_upper, upper[2 * n :]])
        qdd = None
        if np.all(box_lower <= box_upper):
            qdd = self._Qp(hessian, linear, hard, hard_lower, hard_upper)
        if qdd is None:
            # The position and velocity barriers cannot hold within the torque bounds (the
            # arm's true dynamics took it past one, or it moves too fast to stop in time):
            # they turn soft (slacks r weighted above every task, `RECOVERY_WEIGHT`), the
            # torque bounds stay hard, so the arm is pushed back as hard as it can be.
            # The slacks scaled by sqrt(RECOVERY_WEIGHT): an identity block in the Hessian
            # (the weight in the rows instead), which keeps the dual method well conditioned.
            k = 2 * n
            soft_hessian = np.zeros((n + k, n + k))
            soft_hessian[:n, :n] = hessian
            soft_hessian[n:, n:] = np.eye(k)
            scale = 1.0 / np.sqrt(RECOVERY_WEIGHT)
            soft_rows = np.block([[C[:k], scale * np.eye(k)], [mass_matrix, np.zeros((n, k))]])
            solution = self._Qp(
                soft_hessian, np.concatenate([linear, np.zeros(k)]), soft_rows, lower, upper
            )
            if solution is not None and np.all(np.isfinite(solution)):
                qdd = solution[:n]
            else:
                # The torque bounds alone always admit a qdd (M is invertible): a solve the
                # dual method could not finish (its tolerance at the weights' spread) falls
                # back to the tasks' own optimum with its torque clipped onto the bounds.
                free = np.linalg.solve(hessian, linear)
                torque = np.clip(
                    mass_matrix @ free + bias, -self.limits.torque, self.limits.torque
                )
                qdd = np.linalg.solve(mass_matrix, torque - bias)
        values = C @ qdd
        finite = np.isfinite(lower) | np.isfinite(upper)
        near = finite & (
            (np.abs(values - lower) < 1e-6 * (1 + np.abs(lower)))
            | (np.abs(values - upper) < 1e-6 * (1 + np.abs(upper)))
        )
        active = near.reshape(3, n).sum(axis=1).astype(float)
        return ConstrainedSolution(qdd, active, True)
