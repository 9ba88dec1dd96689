"""Small compiled control kernels for the per-step hot paths (numba, cached on disk).

Each kernel does what a few numpy calls did, without their per-call overhead (a 4 x 4
``np.linalg.solve`` costs about 20 us, almost all of it dispatch). Geometry (distances,
nearest facets) is not here: it is the polytope's facet index's (`geometry.locator`).
"""

from __future__ import annotations

import numba
import numpy as np

from polystab_drake.geometry._locator_kernels import TIE_TOLERANCE
from polystab_drake.geometry._locator_kernels import near_facets as _near_facets


@numba.njit(cache=True)
def SolveWithDeterminant(matrix: np.ndarray, rhs: np.ndarray):
    """(x, det(matrix)) with matrix x = rhs, by Gaussian elimination with partial pivoting
    (LAPACK's getrf/getrs for a small dense matrix). x is NaN when a pivot is exactly 0."""
    n = matrix.shape[0]
    a = matrix.copy()
    x = rhs.copy()
    det = 1.0
    for k in range(n):
        pivot = k
        for i in range(k + 1, n):
            if abs(a[i, k]) > abs(a[pivot, k]):
                pivot = i
        if pivot != k:
            det = -det
            for j in range(n):
                a[k, j], a[pivot, j] = a[pivot, j], a[k, j]
            x[k], x[pivot] = x[pivot], x[k]
        det *= a[k, k]
        if a[k, k] == 0.0:
            x[:] = np.nan
            return x, 0.0
        for i in range(k + 1, n):
            factor = a[i, k] / a[k, k]
            for j in range(k + 1, n):
                a[i, j] -= factor * a[k, j]
            x[i] -= factor * x[k]
    for i in range(n - 1, -1, -1):
        total = x[i]
        for j in range(i + 1, n):
            total -= a[i, j] * x[j]
        x[i] = total / a[i, i]
    return x, det


@numba.njit(cache=True)
def CommandedAccelerations(
    jacobian,
    selector,
    facet_signal,
    transversal_command,
    tangential_command,
    jacobian_dot_times_v,
    redundant_command,
):
    """qdd = D^-1 ([a; Q]^T v_task - Jdot v; v_redundant), D = [J; S] and v_task =
    (v_transversal, v_tangential): the accelerations of eq. (3.15); returns (qdd, D, det D,
    ||D||_F). [a; Q] (rows 1:4 and 5:11 of the facet signal) is orthonormal, so its inverse
    is its transpose."""
    num_v = jacobian.shape[1]
    num_r = selector.shape[0]
    decoupling = np.empty((num_v, num_v))
    decoupling[:3, :] = jacobian
    decoupling[3:, :] = selector
    rhs = np.empty(num_v)
    for d in range(3):
        # [a; Q]^T v_task: row 0 is a (signal[1:4]), rows 1, 2 are Q (signal[5:11]).
        rhs[d] = (
            facet_signal[1 + d] * transversal_command[0]
            + facet_signal[5 + d] * tangential_command[0]
            + facet_signal[8 + d] * tangential_command[1]
            - jacobian_dot_times_v[d]
        )
    for r in range(num_r):
        rhs[3 + r] = redundant_command[r]
    accelerations, det = SolveWithDeterminant(decoupling, rhs)
    return accelerations, decoupling, det, np.sqrt(np.sum(decoupling * decoupling))


@numba.njit(cache=True)
def FeedbackTorque(
    jacobian,
    selector,
    facet_signal,
    transversal_command,
    tangential_command,
    jacobian_dot_times_v,
    redundant_command,
    mass_matrix,
    bias,
    gravity,
):
    """Eq. (3.15): tau = M qdd + C v - tau_g with qdd of `CommandedAccelerations`; returns
    (tau, qdd, D, det D, ||D||_F)."""
    accelerations, decoupling, det, frobenius = CommandedAccelerations(
        jacobian,
        selector,
        facet_signal,
        transversal_command,
        tangential_command,
        jacobian_dot_times_v,
        redundant_command,
    )
    torque = mass_matrix @ accelerations + bias - gravity
    return torque, accelerations, decoupling, det, frobenius


@numba.njit(cache=True)
def FacetCoordinates(end_effector, end_effector_velocity, facet_signal):
    """Eq. (3.6) on the facet of `facet_signal` (index, a, b, Q):
    (xi1, xi2, eta1, eta2) = (a y + b, a ydot, Q y, Q ydot), as one (6,) array."""
    result = np.empty(6)
    y, ydot = end_effector, end_effector_velocity
    result[0] = facet_signal[4]
    result[1] = 0.0
    for d in range(3):
        result[0] += facet_signal[1 + d] * y[d]
        result[1] += facet_signal[1 + d] * ydot[d]
    for row in range(2):
        position, velocity = 0.0, 0.0
        for d in range(3):
            position += facet_signal[5 + 3 * row + d] * y[d]
            velocity += facet_signal[5 + 3 * row + d] * ydot[d]
        result[2 + row] = position
        result[4 + row] = velocity
    return result


@numba.njit(cache=True)
def MidPeriodTorque(
    rotation,
    world_jacobian,
    world_jacobian_dot_times_v,
    selector,
    facet_signal,
    transversal_command,
    tangential_command,
    redundant_command,
    mass_matrix,
    bias,
    gravity,
):
    """tau of `FeedbackTorque` from the model terms at the mid-period state
    (`MidPeriodState`), as the plant gives them: the Jacobian and Jdot v in world, rotated
    here into the task frame by `rotation` = R_TW."""
    jacobian = rotation @ world_jacobian
    jacobian_dot_times_v = rotation @ world_jacobian_dot_times_v
    return FeedbackTorque(
        jacobian,
        selector,
        facet_signal,
        transversal_command,
        tangential_command,
        jacobian_dot_times_v,
        redundant_command,
        mass_matrix,
        bias,
        gravity,
    )[0]


@numba.njit(cache=True)
def MidPeriodState(state, accelerations, period):
    """(q + v T/2 + qdd T^2/8, v + qdd T/2) for state (q, v): docs/sampled_data.md (S3)."""
    n = accelerations.shape[0]
    middle = np.empty(2 * n)
    for i in range(n):
        v = state[n + i]
        a = accelerations[i]
        middle[i] = state[i] + 0.5 * period * v + 0.125 * period * period * a
        middle[n + i] = v + 0.5 * period * a
    return middle


@numba.njit(cache=True)
def PIDCommand(error, rate, integral, kp, kd, ki, integral_limit):
    """-kp e - kd e' - ki clamp(I), |clamp(I)| <= `integral_limit`: the transversal PID
    (`robust.TransversalPID`, table 5.4) and the path's w_eps and w_speed (eq. 4.5)."""
    limited = min(max(integral, -integral_limit), integral_limit)
    return -kp * error - kd * rate - ki * limited


@numba.njit(cache=True)
def RedesignCommand(w, bound, boundary_layer):
    """Khalil's Lyapunov redesign v_rob(w) with a boundary layer (eq. 3.23 as corrected in
    docs/thesis_corrections.md): -rho sign(w) when rho |w| >= mu, else -rho^2 w / mu (rho =
    `bound`, mu = `boundary_layer`); continuous at rho |w| = mu."""
    if bound * abs(w) >= boundary_layer:
        return -bound * np.sign(w)
    return -(bound * bound) * w / boundary_layer


@numba.njit(cache=True)
def NestedPathCommand(
    eta2,
    transversal_error,
    transversal_error_gradient,
    transversal_error_hessian,
    arc_length_gradient,
    arc_length_hessian,
    gains,
    integral,
    speed_error_offset,
    speed_integral,
):
    """`NestedPathFollowing`'s command on a path piece (eq. 4.5), in one compiled call:
    w = (w_eps, w_speed) with

        w_eps   = -kp eps1 - kd eps2 - ki clamp(I) [+ v_rob(2 B'P (eps1, eps2))],
        w_speed = -kd_speed (varpi_dot - speed) - ki_speed clamp(J),

    eps1 = rho, eps2 = grad rho . eta2, varpi_dot = grad varpi . eta2, and the tangential
    command x solving [grad rho; grad varpi] x = w - (eta2' H_rho eta2, eta2' H_varpi eta2)
    (Cramer). `gains` = (kp, kd, ki, integral_limit, kd_speed, ki_speed,
    speed_integral_limit, redesign_bound, redesign_boundary_layer, 2 B'P (2)); the speed
    error is varpi_dot - `speed_error_offset` (the set-point). Returns (x, determinant)."""
    kp, kd, ki, integral_limit = gains[0], gains[1], gains[2], gains[3]
    kd_speed, ki_speed, speed_limit = gains[4], gains[5], gains[6]
    bound, boundary_layer = gains[7], gains[8]
    g0, g1 = transversal_error_gradient[0], transversal_error_gradient[1]
    a0, a1 = arc_length_gradient[0], arc_length_gradient[1]
    e0, e1 = eta2[0], eta2[1]
    eps2 = g0 * e0 + g1 * e1
    arc_rate = a0 * e0 + a1 * e1
    w0 = PIDCommand(transversal_error, eps2, integral, kp, kd, ki, integral_limit)
    if bound > 0:
        w = gains[9] * transversal_error + gains[10] * eps2
        w0 += RedesignCommand(w, bound, boundary_layer)
    # The speed loop: the PID law on the arc length without its position term.
    speed_error = arc_rate - speed_error_offset
    w1 = PIDCommand(0.0, speed_error, speed_integral, 0.0, kd_speed, ki_speed, speed_limit)
    h = transversal_error_hessian
    k = arc_length_hessian
    r0 = w0 - (e0 * (h[0, 0] * e0 + h[0, 1] * e1) + e1 * (h[1, 0] * e0 + h[1, 1] * e1))
    r1 = w1 - (e0 * (k[0, 0] * e0 + k[0, 1] * e1) + e1 * (k[1, 0] * e0 + k[1, 1] * e1))
    determinant = g0 * a1 - g1 * a0
    command = np.empty(2)
    if determinant == 0.0:
        command[:] = np.nan
        return command, determinant
    command[0] = (r0 * a1 - g1 * r1) / determinant
    command[1] = (g0 * r1 - a0 * r0) / determinant
    return command, determinant


@numba.njit(cache=True)
def RidgeRule(
    y, ydot, near, restricted_speed, plane_margin, printed_score, normals, offsets, tangent_bases
):
    """Algorithm 3.2.3 on the facets J = `near` (any order) without hysteresis (the
    selector's module docstring): the score of facet j is ||(a_j ydot, a_j y + b_j)||
    (`printed_score`: ||(Q_j ydot, a_j y + b_j)||); ydot leaves through j if a_j ydot >
    `restricted_speed` or a_j y + b_j > `plane_margin` (inf: no margin); ydot is restricted
    to P (Lemma 3.2.2) if it leaves through no facet of J. Restricted, the smallest score
    wins, else the largest among the facets it leaves through (`printed_score`: among all of
    J); scores within `TIE_TOLERANCE` tie, to the lowest index.

    Returns (slot in `near` of the chosen facet, -1 if J is empty; restricted; the scores in
    J's order)."""
    count = len(near)
    scores = np.empty(count)
    leaving = np.empty(count, dtype=np.bool_)
    any_leaving = False
    for s in range(count):
        m = near[s]
        plane = normals[m, 0] * y[0] + normals[m, 1] * y[1] + normals[m, 2] * y[2] + offsets[m]
        rate = normals[m, 0] * ydot[0] + normals[m, 1] * ydot[1] + normals[m, 2] * ydot[2]
        if printed_score:
            t0 = tangent_bases[m, 0, 0] * ydot[0] + tangent_bases[m, 0, 1] * ydot[1]
            t0 += tangent_bases[m, 0, 2] * ydot[2]
            t1 = tangent_bases[m, 1, 0] * ydot[0] + tangent_bases[m, 1, 1] * ydot[1]
            t1 += tangent_bases[m, 1, 2] * ydot[2]
            scores[s] = np.sqrt(plane * plane + (t0 * t0 + t1 * t1))
        else:
            scores[s] = np.hypot(plane, rate)
        leaving[s] = rate > restricted_speed or plane > plane_margin
        any_leaving = any_leaving or leaving[s]
    restricted = not any_leaving
    if count <= 1:
        return count - 1, restricted, scores
    best = 0.0
    found = False
    for s in range(count):
        eligible = restricted or printed_score or leaving[s]
        if eligible and (not found or (scores[s] < best if restricted else scores[s] > best)):
            best = scores[s]
            found = True
    choice_slot = -1
    for s in range(count):  # ties to the lowest index
        eligible = restricted or printed_score or leaving[s]
        if (
            eligible
            and abs(scores[s] - best) <= TIE_TOLERANCE
            and (choice_slot < 0 or near[s] < near[choice_slot])
        ):
            choice_slot = s
    return choice_slot, restricted, scores


@numba.njit(cache=True)
def NearFacetChoice(
    y,
    ydot,
    current,
    near,
    hysteresis,
    hysteresis_speed,
    printed_score,
    normals,
    offsets,
    tangent_bases,
):
    """The selector's decision on J = `near` (the facets within epsilon of y), in one compiled
    call: `RidgeRule` with the speed threshold `hysteresis_speed` and the plane margin
    `hysteresis` (none if 0), then the hysteresis rule around `current`
    (`FacetSelector.SelectFacet`): the current facet stays unless the choice's score beats
    its own by more than `hysteresis`.

    Returns (the chosen facet, whether `current` is in J); the facet is -1 when J is empty,
    and the rule's choice without hysteresis when `current` (-1: none) is not in J."""
    margin = hysteresis if hysteresis > 0 else np.inf
    choice_slot, restricted, scores = RidgeRule(
        y, ydot, near, hysteresis_speed, margin, printed_score, normals, offsets, tangent_bases
    )
    if choice_slot < 0:
        return -1, False
    current_slot = -1
    for s in range(len(near)):
        if near[s] == current:
            current_slot = s
    if current_slot < 0:
        return near[choice_slot], False
    if near[choice_slot] == current:
        return current, True
    if restricted:
        better = scores[choice_slot] < scores[current_slot] - hysteresis
    else:
        better = scores[choice_slot] > scores[current_slot] + hysteresis
    return (near[choice_slot] if better else current), True


@numba.njit(cache=True)
def NearFacetChoiceOnIndex(
    y,
    ydot,
    current,
    index_data,
    epsilon,
    hysteresis,
    hysteresis_speed,
    printed_score,
    normals,
    offsets,
    tangent_bases,
):
    """`NearFacetChoice` with J asked of the facet index in the same compiled call: the
    facets within epsilon of y (`FacetLocator.facets_within`, unsorted; `index_data` is the
    locator's `compiled_data`). The chosen facet, or -1 when J misses the current facet
    (farther than epsilon: the caller then takes the general path) or y is not finite."""
    count, near = _near_facets(y, -1, 0.0, epsilon, False, index_data)
    if count < 0:
        return -1
    chosen, current_in_near = NearFacetChoice(
        y, ydot, current, near, hysteresis, hysteresis_speed, printed_score, normals, offsets,
        tangent_bases,
    )  # fmt: skip
    return chosen if current_in_near else -1


@numba.njit(cache=True)
def _Cross3(a, b):
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@numba.njit(cache=True)
def ToolFrame(d0, d0_dot, d0_ddot, helper, tilt):
    """The tool target's frame and its derivatives (systems/tool_orientation.py,
    `ToolTarget.Frame`): from d_0, d_0' and the columns of d_0'' (3, K), with
    b_1 = (h x d_0)/|h x d_0|, e = d_0 x b_1, d = cos(tilt) d_0 + sin(tilt) e, b_2 = d x b_1;
    returns (d, c, c', c'') with c = (b_2, -b_1) (2, 3) and c'' (2, 3, K)."""
    count = d0_ddot.shape[1]
    m = _Cross3(helper, d0)
    m_dot = _Cross3(helper, d0_dot)
    r = np.sqrt(m @ m)
    b1 = m / r
    b_m = b1 @ m_dot
    b1_dot = (m_dot - b1 * b_m) / r
    b1_rate2 = b1_dot @ b1_dot
    b1_ddot = np.empty((3, count))
    e_ddot = np.empty((3, count))
    e_term = 2.0 * _Cross3(d0_dot, b1_dot)
    for k in range(count):
        m_ddot = _Cross3(helper, d0_ddot[:, k])
        b1_ddot[:, k] = (m_ddot - b1 * (b1 @ m_ddot) - 2.0 * b_m * b1_dot - r * b1 * b1_rate2) / r
        e_ddot[:, k] = _Cross3(d0_ddot[:, k], b1) + e_term + _Cross3(d0, b1_ddot[:, k])
    e = _Cross3(d0, b1)
    e_dot = _Cross3(d0_dot, b1) + _Cross3(d0, b1_dot)
    cos, sin = np.cos(tilt), np.sin(tilt)
    d = cos * d0 + sin * e
    d_dot = cos * d0_dot + sin * e_dot
    b2 = _Cross3(d, b1)
    b2_dot = _Cross3(d_dot, b1) + _Cross3(d, b1_dot)
    b2_term = 2.0 * _Cross3(d_dot, b1_dot)
    c = np.empty((2, 3))
    c_dot = np.empty((2, 3))
    c_ddot = np.empty((2, 3, count))
    c[0], c[1] = b2, -b1
    c_dot[0], c_dot[1] = b2_dot, -b1_dot
    for k in range(count):
        d_ddot = cos * d0_ddot[:, k] + sin * e_ddot[:, k]
        c_ddot[0, :, k] = _Cross3(d_ddot, b1) + b2_term + _Cross3(d, b1_ddot[:, k])
        c_ddot[1, :, k] = -b1_ddot[:, k]
    return d, c, c_dot, c_ddot


@numba.njit(cache=True)
def SoftMaxPlaneMoments(normals, offsets, y, y_dot, length, cutoff):
    """The soft maximum of the planes a_i . y + b_i over `length` L (systems/tool_orientation.py,
    `SmoothedNormalTarget`): with w_i = exp((a_i . y + b_i) / L) / sum (planes more than
    `cutoff` L below the top one left out), returns (g, S, T, count): g = sum w_i a_i,
    S = sum w_i a_i a_i^T, T = sum w_i a_i (a_i . ydot)^2, and the planes counted."""
    count = normals.shape[0]
    top = -np.inf
    for i in range(count):
        value = normals[i, 0] * y[0] + normals[i, 1] * y[1] + normals[i, 2] * y[2] + offsets[i]
        if value > top:
            top = value
    total = 0.0
    g = np.zeros(3)
    S = np.zeros((3, 3))
    T = np.zeros(3)
    kept = 0
    for i in range(count):
        a0, a1, a2 = normals[i, 0], normals[i, 1], normals[i, 2]
        z = (a0 * y[0] + a1 * y[1] + a2 * y[2] + offsets[i] - top) / length
        if z <= -cutoff:
            continue
        kept += 1
        w = np.exp(z)
        total += w
        rate = a0 * y_dot[0] + a1 * y_dot[1] + a2 * y_dot[2]
        g[0] += w * a0
        g[1] += w * a1
        g[2] += w * a2
        S[0, 0] += w * a0 * a0
        S[0, 1] += w * a0 * a1
        S[0, 2] += w * a0 * a2
        S[1, 1] += w * a1 * a1
        S[1, 2] += w * a1 * a2
        S[2, 2] += w * a2 * a2
        T[0] += w * a0 * rate * rate
        T[1] += w * a1 * rate * rate
        T[2] += w * a2 * rate * rate
    S[1, 0], S[2, 0], S[2, 1] = S[0, 1], S[0, 2], S[1, 2]
    return g / total, S / total, T / total, kept


@numba.njit(cache=True)
def RisingChoice(
    y,
    ydot,
    current,
    near,
    normals,
    offsets,
    centroids,
    ridge_start,
    ridge_facet,
    ridge_concave,
    approach_speed,
    into_tolerance,
    rise_tolerance,
):
    """The concave-ridge rule on a non-convex part (docs/nonconvex.md, `FacetSelector`) in
    one call: of the facets `near` (J), those rising in front of `current` (a neighbour
    across a concave ridge: facet c's neighbours are ``ridge_facet[ridge_start[c]:
    ridge_start[c + 1]]`` with ``ridge_concave``; a facet sharing no ridge with c: its
    centroid more than `rise_tolerance` in front of c's plane), and among them those y
    enters (a_k ydot < -`approach_speed`, or a_k y + b_k < -`into_tolerance`). Returns (the
    entered facet whose plane the straight motion crosses first, -1 if none; a mask of J,
    1 where the facet does not rise; whether J holds `current`). Ties as
    `np.lexsort((k, height, impact))`."""
    keep = np.ones(len(near), dtype=np.uint8)
    best, best_impact, best_height = -1, np.inf, np.inf
    holds_current = False
    for s in range(len(near)):
        k = near[s]
        if k == current:
            holds_current = True
            continue
        rising, found = False, False
        for r in range(ridge_start[current], ridge_start[current + 1]):
            if ridge_facet[r] == k:
                rising, found = ridge_concave[r], True
                break
        if not found:
            lift = offsets[current]
            for axis in range(3):
                lift += normals[current, axis] * centroids[k, axis]
            rising = lift > rise_tolerance
        if not rising:
            continue
        keep[s] = 0
        height, approach = offsets[k], 0.0
        for axis in range(3):
            height += normals[k, axis] * y[axis]
            approach += normals[k, axis] * ydot[axis]
        if not (approach < -approach_speed or height < -into_tolerance):
            continue
        impact = -np.inf if height < 0.0 else height / max(-approach, 1e-300)
        if (
            best < 0
            or impact < best_impact
            or (impact == best_impact and height < best_height)
            or (impact == best_impact and height == best_height and k < best)
        ):
            best, best_impact, best_height = k, impact, height
    return best, keep, holds_current
