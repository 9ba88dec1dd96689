"""Numbers of a path-following run: distance to the path, overshoot and settling at switches.

The thesis's "overshoot at switches" (section 5.2.2, fig. 5.7-5.13): right after the selector
switches facet, xi2 jumps to the tangential velocity's component along the new normal, and
|xi1| (the distance to the newly selected facet's plane) overshoots before the transversal
law pulls it back. Here it is measured as max |xi1| within `window` seconds after each
switch, and settling as the time after a switch until |xi1| < `tolerance` for good (until
the next switch).
"""

from __future__ import annotations

import numpy as np

from polystab_drake.paths import CirclePiece, CoursePiece, PolylinePiece, SurfacePath


def _SegmentDistances(points: np.ndarray, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    direction = end - start
    along = np.clip((points - start) @ direction / (direction @ direction), 0.0, 1.0)
    return np.linalg.norm(points - (start + along[:, None] * direction), axis=1)


def _ArcDistances(points: np.ndarray, center, radius, start, sweep, normal) -> np.ndarray:
    """Distance from points to a circular arc (`CoursePiece`'s, about `normal`)."""
    offset = points - center
    height = offset @ normal
    flat = offset - height[:, None] * normal
    u = (start - center) / np.linalg.norm(start - center)
    v = np.cross(normal, u)
    angle = np.arctan2(flat @ v, flat @ u) * np.sign(sweep)  # along the travel
    angle = np.where(angle < abs(sweep) / 2 - np.pi, angle + 2 * np.pi, angle)
    within = (angle >= 0) & (angle <= abs(sweep))
    on = np.hypot(np.linalg.norm(flat, axis=1) - radius, height)
    end = center + radius * (np.cos(sweep) * u + np.sin(sweep) * v)
    ends = np.minimum(np.linalg.norm(points - start, axis=1), np.linalg.norm(points - end, axis=1))
    return np.where(within, on, ends)


def PathDistances(path: SurfacePath, points) -> np.ndarray:
    """(K,) Euclidean distance (m) from each point (K x 3, task frame) to the path."""
    points = np.atleast_2d(np.asarray(points, dtype=float))
    best = np.full(len(points), np.inf)
    if path.samples is not None:  # a course on a curved region: its points on the part
        loop = np.vstack([path.samples, path.samples[:1]])
        for start, end in zip(loop[:-1], loop[1:], strict=True):
            best = np.minimum(best, _SegmentDistances(points, start, end))
        return best
    for piece in path.pieces:
        if isinstance(piece, PolylinePiece):
            for start, end in zip(piece.points[:-1], piece.points[1:], strict=True):
                best = np.minimum(best, _SegmentDistances(points, start, end))
        elif isinstance(piece, CirclePiece):
            offset = points - piece.center
            normal = offset @ piece.normal
            radial = np.linalg.norm(offset - normal[:, None] * piece.normal, axis=1)
            best = np.minimum(best, np.hypot(radial - piece.radius, normal))
        elif isinstance(piece, CoursePiece):
            for element in piece.elements:
                if element[0] == "line":
                    best = np.minimum(best, _SegmentDistances(points, *element[1:3]))
                else:
                    _, center, radius, start, sweep, _ = element
                    arc = _ArcDistances(points, center, radius, start, sweep, piece.normal)
                    best = np.minimum(best, arc)
        else:
            raise TypeError(f"unknown path piece {type(piece).__name__}")
    return best


def SwitchIndices(log) -> np.ndarray:
    """The log samples at which the selected facet changed."""
    return np.flatnonzero(np.diff(log.facet) != 0) + 1


def SwitchesPerRidge(log) -> dict[tuple[int, int], int]:
    """{(i, j): the number of switches between facets i < j, either way}."""
    pairs: dict[tuple[int, int], int] = {}
    for _, a, b in log.switches:
        key = (min(int(a), int(b)), max(int(a), int(b)))
        pairs[key] = pairs.get(key, 0) + 1
    return pairs


def AwayFromSwitches(log, window: float = 0.5, start: float = 0.0) -> np.ndarray:
    """(K,) mask: t >= start and not within `window` seconds after a switch."""
    mask = log.time >= start
    for t in log.switch_times:
        mask &= ~((log.time >= t) & (log.time < t + window))
    return mask


def _MaxAfterSwitches(log, values: np.ndarray, window: float) -> np.ndarray:
    """max of `values` (one per log sample) within `window` s after each switch."""
    return np.array(
        [np.max(values[(log.time >= t) & (log.time < t + window)]) for t in log.switch_times]
    )


def SwitchOvershoots(log, window: float = 0.5) -> np.ndarray:
    """max |xi1| (m) within `window` s after each switch (one number per switch)."""
    return _MaxAfterSwitches(log, np.abs(log.transversal_state[:, 0]), window)


def SwitchPlaneOvershoots(log, window: float = 0.5) -> np.ndarray:
    """How far (m) xi1 passes through the new facet's plane within `window` s after each
    switch: max(0, max(-sign(xi1_switch) xi1)). The selector switches up to epsilon before a
    ridge, so |xi1| right after a switch is about epsilon whatever the transversal law; this
    is the part of the overshoot the transversal law decides (the thesis's fig. 5.12-5.13)."""
    xi1 = log.transversal_state[:, 0]
    result = []
    for k in SwitchIndices(log):
        inside = (log.time >= log.time[k]) & (log.time < log.time[k] + window)
        side = np.sign(xi1[k]) if xi1[k] != 0 else -1.0
        result.append(max(0.0, float(np.max(-side * xi1[inside]))))
    return np.array(result)


def SwitchPathDeviations(log, path: SurfacePath, window: float = 0.5) -> np.ndarray:
    """max distance (m) from the end-effector to the path within `window` s after each
    switch: the tool's excursion at a corner, in the task frame (unlike |xi1|, which is
    measured from the newly selected plane while the point is still on the old facet)."""
    return _MaxAfterSwitches(log, PathDistances(path, log.end_effector), window)


def SwitchSettlingTimes(log, tolerance: float = 1e-3) -> np.ndarray:
    """Time (s) after each switch until |xi1| < `tolerance` stays so up to the next switch
    (or the end of the log); measured to the sample after the last one outside."""
    xi1 = np.abs(log.transversal_state[:, 0])
    indices = list(SwitchIndices(log)) + [len(log.time)]
    times = []
    for k, following in zip(indices[:-1], indices[1:], strict=True):
        outside = np.flatnonzero(xi1[k:following] >= tolerance)
        last = k + outside[-1] + 1 if len(outside) else k
        end = log.time[min(last, len(log.time) - 1)]
        times.append(end - log.time[k])
    return np.array(times)


# ------------------------------------------------------------ helpers of the report's claims


def LastFraction(log, fraction: float = 1.0 / 3.0) -> np.ndarray:
    """(K,) mask of the last `fraction` of the run (the thesis's "steady state")."""
    return log.time >= log.time[-1] * (1.0 - fraction)


def EndEffectorSpeeds(log) -> np.ndarray:
    """(K,) end-effector speed (m/s), task frame."""
    return np.linalg.norm(log.end_effector_velocity, axis=1)


def ClosedLoopDeviation(log, kp: float, kd: float) -> float:
    """max |xi1(t) - xi1_linear(t)| (m): how far the logged transversal state is from the
    closed form of xi1'' = -kp xi1 - kd xi1' (eq. 3.10's PD on the double integrator of
    eq. 3.15) started at the logged xi(0). Zero for an exact linearization in continuous
    time; the 10 ms hold adds a little."""
    from scipy.linalg import expm

    A = np.array([[0.0, 1.0], [-kp, -kd]])
    start = log.transversal_state[0]
    predicted = np.array([(expm(A * (t - log.time[0])) @ start)[0] for t in log.time])
    return float(np.max(np.abs(log.transversal_state[:, 0] - predicted)))


def DecayRate(time: np.ndarray, values: np.ndarray, high: float, low: float) -> float:
    """The exponential rate (1/s) fitted to ln |values| from the first sample below `high`
    to the first one below `low` after it (nan if it never gets there)."""
    values = np.abs(np.asarray(values, dtype=float))
    below_high = np.flatnonzero(values < high)
    if len(below_high) == 0:
        return float("nan")
    first = below_high[0]
    below_low = np.flatnonzero(values[first:] < low)
    if len(below_low) == 0:
        return float("nan")
    last = first + below_low[0]
    if last - first < 3:
        return float("nan")
    slope = np.polyfit(time[first : last + 1], np.log(values[first : last + 1]), 1)[0]
    return float(-slope)


def SwitchesAfter(log, start: float) -> list[tuple[float, int, int]]:
    """The switches (time, from facet, to facet) at or after `start`."""
    return [switch for switch in log.switches if switch[0] >= start]


def OnPathTime(log, tolerance: float = 1e-3) -> float:
    """The first time (s) the end-effector is within `tolerance` of the path (inf if never)."""
    near = PathDistances(log.path, log.end_effector) < tolerance
    return float(log.time[np.argmax(near)]) if near.any() else float("inf")


def SurfaceLosses(distance: np.ndarray, epsilon: float) -> int:
    """How many times `distance` (one per log sample) rose above `epsilon` after first
    being below it: the times the point left the surface after reaching it."""
    below = np.asarray(distance) <= epsilon
    reached = np.flatnonzero(below)
    if len(reached) == 0:
        return 0
    after = below[reached[0] :]
    return int(np.count_nonzero(after[:-1] & ~after[1:]))


def TimeToStayBelow(time: np.ndarray, distance: np.ndarray, tolerance: float) -> float:
    """The first time after which `distance` stays below `tolerance` (inf if it never does)."""
    outside = np.flatnonzero(np.asarray(distance) >= tolerance)
    if len(outside) == 0:
        return float(time[0])
    if outside[-1] == len(time) - 1:
        return float("inf")
    return float(time[outside[-1] + 1])


def TrueEndEffector(log) -> np.ndarray:
    """(K, 3) where the plant's end-effector was (task frame): the factory's
    ``true_end_effector_position`` signal when the controller's state was not the plant's
    (measurement noise or delay, a state predictor), else the log's end-effector (then the
    same point)."""
    signal = log.signals.get("true_end_effector_position")
    return log.end_effector if signal is None else signal


def TrueDistances(log) -> np.ndarray:
    """(K,) the true end-effector's distance to the surface (`TrueEndEffector`): with
    measurement noise or delay the log's end-effector is what the controller saw."""
    return np.asarray(log.polytope.distance_to_surface(TrueEndEffector(log)))


def _MaxAfterSettling(log, distances: np.ndarray, epsilon: float, window: float) -> float:
    """max of `distances` (one per log sample) from `window` s after they first fell below
    `epsilon`, leaving out `window` s after each switch; NaN if there is no such sample."""
    reached = np.flatnonzero(distances <= epsilon)
    if not len(reached):
        return np.nan
    mask = AwayFromSwitches(log, window, start=log.time[reached[0]] + window)
    return float(np.max(distances[mask])) if np.any(mask) else np.nan


def RunMetrics(
    log,
    distance: np.ndarray | None = None,
    *,
    epsilon: float = 0.01,
    window: float = 0.5,
    reach_tolerance: float = 1e-3,
    steady_time: float = 1.0,
) -> dict[str, float]:
    """The numbers a sweep keeps of one run (docs/sweeps.md), from its log.

    Args:
        log: a `SimulationLog`.
        distance: the end-effector's distance to the surface per sample (default: the
            true end-effector's, `TrueDistances`).
        epsilon: the surface tolerance (m) of `surface_losses`, and the distance below which
            the point counts as having reached the surface.
        window: seconds after a switch (and after first reaching the surface) left out of
            `max_distance_after_settling`; also the corner window of the switch metrics.
        reach_tolerance: `time_to_reach`'s tolerance (m).
        steady_time: `steady_distance` is the mean distance over the last this many seconds;
            `steady_distance_away` the mean over those of them not within `window` after a
            switch (a path's corner in the last second left out; NaN if none is left).

    Returns:
        final_distance, steady_distance, steady_distance_away, max_distance_after_settling,
        (path following) path_distance_after_settling (the same for the true end-effector's
        distance to the path, from 0.5 s after it first came within epsilon of it), surface_losses,
        switches, peak_torque, saturated_time, time_to_reach, plane_overshoot and (path
        following) corner_excursion, the last two over the switches after the point first
        came within epsilon of the surface (of the path); NaN where undefined.
    """
    time = log.time
    if distance is None:
        distance = TrueDistances(log)
    distance = np.asarray(distance, dtype=float)
    reached = np.flatnonzero(distance <= epsilon)
    # The switch metrics count corners, not the approach: switches after the point first
    # reached the surface (path following: the path) within epsilon.
    switch_times = log.switch_times
    on_surface = time[reached[0]] if len(reached) else np.inf
    overshoots = SwitchPlaneOvershoots(log, window) if len(switch_times) else np.array([])
    overshoots = overshoots[switch_times >= on_surface]
    steady = time >= time[-1] - steady_time
    away = steady & AwayFromSwitches(log, window)
    to_path = None  # the true end-effector's distance to the path
    if log.path is not None:
        to_path = PathDistances(log.path, TrueEndEffector(log))
    metrics = dict(
        final_distance=float(distance[-1]),
        steady_distance=float(np.mean(distance[steady])),
        steady_distance_away=float(np.mean(distance[away])) if np.any(away) else np.nan,
        max_distance_after_settling=_MaxAfterSettling(log, distance, epsilon, window),
        path_distance_after_settling=(
            np.nan if to_path is None else _MaxAfterSettling(log, to_path, epsilon, window)
        ),
        surface_losses=float(SurfaceLosses(distance, epsilon)),
        switches=float(len(log.switch_times)),
        peak_torque=float(np.max(np.abs(log.torque))),
        saturated_time=float(log.saturated_time),
        time_to_reach=TimeToStayBelow(time, distance, reach_tolerance),
        plane_overshoot=float(np.max(overshoots)) if len(overshoots) else np.nan,
        corner_excursion=np.nan,
    )
    if log.path is not None and len(switch_times):
        seen = to_path  # the controller's end-effector: the true one unless measured
        if TrueEndEffector(log) is not log.end_effector:
            seen = PathDistances(log.path, log.end_effector)
        on_path = np.flatnonzero(seen <= epsilon)
        if len(on_path):
            deviations = SwitchPathDeviations(log, log.path, window)
            deviations = deviations[switch_times >= time[on_path[0]]]
            if len(deviations):
                metrics["corner_excursion"] = float(np.max(deviations))
    return metrics
