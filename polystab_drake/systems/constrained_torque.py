"""The torque solve with joint position, velocity and torque limits: one quadratic program
per control step, which is the unconstrained law itself whenever no limit is near.

Today's law (systems/feedback_linearization.py) picks the joint accelerations qdd_law that
meet every task row exactly (the surface xi, the tangential eta, the tool axis's two angles)
with the posture in the null space, and applies tau = M qdd + h. The limits, with T the
hold period and m the margin, are linear in qdd (discrete-time barriers one period ahead):

    q_min + m <= q + T v + T^2 / 2 qdd <= q_max - m        (joint_limits)
    -v_max <= v + T qdd <= v_max                            (velocity_limits)
    -tau_max <= M qdd + h <= tau_max                        (torque_limits)

If qdd_law meets them all, it is returned as it is (the torque is today's, bit for bit).
Otherwise OSQP solves, over qdd,

    min  sum_k w_k |A_k qdd - b_k|^2 + w_p |qdd - qdd_law|^2   subject to the limits,

with the task channels in priority order, the surface first (w = 1e8), then the tangential
task (1e5), the tool axis (1e2), the posture (w_p = 1e-2, a pull towards the law's own
null-space motion): when the tasks cannot all hold, the lower priorities give way first;
the limits (and the torque bounds) are hard constraints. If the position and velocity
barriers cannot hold within the torque bounds, a second QP makes them soft (slacks weighted
`RECOVERY_WEIGHT`) with the torque bounds still hard. Each QP is set up once (every matrix
entry stored, so the sparsity is fixed), then updated and warm-started.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import osqp
import scipy.sparse as sparse

PRIORITY_WEIGHTS = (1e6, 1e3, 1.0)
"""The weights of the surface, tangential and tool-axis channels (in that order)."""
POSTURE_WEIGHT = 1e-3
"""The weight of |qdd - qdd_law|^2 (the posture and the rest of the null space)."""
BARRIER_RATE = 0.1
"""gamma: each period the distance to a position limit (less the margin) may shrink by at
most this fraction (1: the state one period ahead merely inside)."""
RECOVERY_WEIGHT = 1e8
"""The weight of the position and velocity barriers' slacks when they cannot hold."""
OSQP_SOLVED = (int(osqp.SolverStatus.OSQP_SOLVED), int(osqp.SolverStatus.OSQP_SOLVED_INACCURATE))
"""OSQP's status values of a solution."""
OSQP_MAX_ITERATIONS = int(osqp.SolverStatus.OSQP_MAX_ITER_REACHED)
"""OSQP's status value for "maximum iterations reached"."""
ACTIVE_TOLERANCE = 1e-9
"""A limit row counts as active within this of its bound (in its own units)."""
CONSTRAINT_KINDS = ("joint_limits", "velocity_limits", "torque_limits")
"""The kinds of limit, in the order of the ``active_constraints`` signal."""


class ConstraintError(RuntimeError):
    """The limits admit no joint acceleration (the torque bounds cannot keep the joints
    inside their position or velocity limits one period ahead)."""


def _DenseCsc(matrix, upper: bool = False):
    """`matrix` as a CSC matrix holding every entry (the upper triangle with `upper`), zeros
    included, so OSQP's sparsity pattern is the same at every step."""
    rows, cols = matrix.shape
    indices, data, indptr = [], [], [0]
    for j in range(cols):
        stop = j + 1 if upper else rows
        indices.extend(range(stop))
        data.extend(matrix[:stop, j])
        indptr.append(len(indices))
    return sparse.csc_matrix(
        (np.asarray(data, float), np.asarray(indices), np.asarray(indptr)), shape=(rows, cols)
    )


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

    def __init__(self, limits: JointLimits, period: float):
        if not (np.isfinite(period) and period > 0):
            raise ValueError(f"the constrained solve needs a control period > 0 s, got {period}")
        self.limits = JointLimits(*(np.asarray(x, dtype=float) for x in limits))
        self.period = float(period)
        self._solver = self._recovery = None
        self._last = None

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
        velocity = (-lim.velocity - v) / T, (lim.velocity - v) / T
        torque = -lim.torque - bias, lim.torque - bias
        C = np.vstack([np.eye(n), np.eye(n), mass_matrix])
        lower = np.concatenate([position[0], velocity[0], torque[0]])
        upper = np.concatenate([position[1], velocity[1], torque[1]])
        return C, lower, upper

    def _Qp(self, name, matrix, diagonal, linear, lower, upper):
        """OSQP on min x' diag(`diagonal`) x / 2 + `linear` x, `lower` <= `matrix` x <= `upper`,
        the solver kept as attribute `name` (set up once, then updated and warm-started)."""
        solver = getattr(self, name)
        if solver is None:
            solver = osqp.OSQP()
            solver.setup(
                sparse.diags(diagonal).tocsc(),
                linear,
                _DenseCsc(matrix),
                lower,
                upper,
                verbose=False,
                eps_abs=1e-5,
                eps_rel=1e-5,
                polishing=True,
                max_iter=20000,
                warm_starting=True,
            )
            setattr(self, name, solver)
        else:
            # every entry stored, column by column: the CSC data is the column-major ravel
            solver.update(q=linear, l=lower, u=upper, Ax=matrix.ravel(order="F"))
        result = solver.solve(raise_error=False)
        self._last = result
        return result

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
        m = rows.shape[0]
        # x = (qdd, s): s = rows qdd - targets the task residuals, weighted in the cost
        matrix = np.block([[rows, -np.eye(m)], [C, np.zeros((3 * n, m))]])
        lower_all = np.concatenate([targets, np.where(np.isfinite(lower), lower, -np.inf)])
        upper_all = np.concatenate([targets, np.where(np.isfinite(upper), upper, np.inf)])
        linear = np.concatenate([-POSTURE_WEIGHT * np.asarray(law, dtype=float), np.zeros(m)])
        diagonal = np.concatenate([np.full(n, POSTURE_WEIGHT), weights])
        result = self._Qp("_solver", matrix, diagonal, linear, lower_all, upper_all)
        qdd = np.asarray(result.x[:n], dtype=float)
        if result.info.status_val not in OSQP_SOLVED or not np.all(np.isfinite(qdd)):
            # The position and velocity barriers cannot hold within the torque bounds (the
            # arm's true dynamics took it past one, or it moves too fast to stop in time):
            # they turn soft (slacks r weighted above every task, `RECOVERY_WEIGHT`), the
            # torque bounds stay hard, so the arm is pushed back as hard as it can be.
            k = 2 * n
            soft = np.block(
                [
                    [rows, -np.eye(m), np.zeros((m, k))],
                    [C[:k], np.zeros((k, m)), np.eye(k)],
                    [C[k:], np.zeros((n, m + k))],
                ]
            )
            diagonal = np.concatenate([diagonal, np.full(k, RECOVERY_WEIGHT)])
            linear = np.concatenate([linear, np.zeros(k)])
            result = self._Qp("_recovery", soft, diagonal, linear, lower_all, upper_all)
            qdd = np.asarray(result.x[:n], dtype=float)
            if result.info.status_val == OSQP_MAX_ITERATIONS and np.all(np.isfinite(qdd)):
                # an unconverged iterate: its torque projected onto the bounds, which hold
                torque = np.clip(mass_matrix @ qdd + bias, -self.limits.torque, self.limits.torque)
                qdd = np.linalg.solve(mass_matrix, torque - bias)
            elif result.info.status_val not in OSQP_SOLVED or not np.all(np.isfinite(qdd)):
                raise ConstraintError(
                    f"the torque solve failed at q = {np.round(q, 4).tolist()}, v = "
                    f"{np.round(v, 4).tolist()} (OSQP: {result.info.status})"
                )
        values = C @ qdd
        finite = np.isfinite(lower) | np.isfinite(upper)
        near = finite & (
            (np.abs(values - lower) < 1e-6 * (1 + np.abs(lower)))
            | (np.abs(values - upper) < 1e-6 * (1 + np.abs(upper)))
        )
        active = near.reshape(3, n).sum(axis=1).astype(float)
        return ConstrainedSolution(qdd, active, True)
