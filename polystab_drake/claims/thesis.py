"""The thesis's experiments, one function per row of docs/design.md's "Experiments" table:
logs by scenario name -> the `Claim`s of its figures, each measured and judged against the
criterion stated with it."""

from __future__ import annotations

import numpy as np

from polystab_drake import metrics

from .common import (
    EXPLAINED,
    NOT_REPRODUCED,
    REPRODUCED,
    Claim,
    _EffortLimits,
    _Mm,
    _PeakTorques,
    _Torques,
    _Verdict,
    _When,
)


def _PlanePoint(logs) -> list[Claim]:
    log = logs["plane_point"]
    config = log.scenario.transversal
    distance = log.distance_to_surface()
    reach = log.time_to_reach(1e-3)
    start = abs(log.transversal_state[0, 0])
    deviation = metrics.ClosedLoopDeviation(log, config.kp, config.kd)
    target = np.asarray(log.scenario.tangential.target, dtype=float)
    to_target = float(np.linalg.norm(log.end_effector[-1] - target))
    return [
        Claim(
            "plane_point",
            "The transversal PD (9 / 6) brings the end-effector from 5 cm off onto the plane",
            "5.3.1, fig. 5.15-5.16",
            "within 1 mm and staying; final distance < 0.1 mm",
            f"start {_Mm(start)}; within 1 mm from {_When(reach)}; final {_Mm(distance[-1])}",
            _Verdict(np.isfinite(reach) and distance[-1] < 1e-4),
        ),
        Claim(
            "plane_point",
            "On the facet the closed loop is linear: xi1 is the PD double integrator's",
            "3.1 (eq. 3.15), fig. 5.16",
            "max |xi1 - closed form| < 2 % of the initial offset (10 ms hold)",
            f"max deviation {_Mm(deviation)} = {deviation / start:.2%} of {_Mm(start)}",
            _Verdict(deviation < 0.02 * start),
        ),
        Claim(
            "plane_point",
            "The tangential PD (1 / 2) brings it to the target point on the plane",
            "5.3.1, fig. 5.17",
            "final distance to the target < 1 mm",
            f"final distance to the target {_Mm(to_target)}",
            _Verdict(to_target < 1e-3),
        ),
    ]


def _PathSteady(log, fraction=1.0 / 3.0):
    steady = metrics.LastFraction(log, fraction)
    states = log.path_state[steady]
    speed = log.scenario.tangential.speed
    radial = np.abs(states[:, 0])
    speed_error = np.abs(states[:, 3] - speed) / speed
    plane = log.distance_to_surface()[steady]
    return radial, speed_error, plane


def _PlaneCircle(logs) -> list[Claim]:
    log = logs["plane_circle"]
    radial, speed_error, plane = _PathSteady(log)
    return [
        Claim(
            "plane_circle",
            "Nested TFL: onto the plane, onto the circle, and round it at 0.01 m/s",
            "5.2.1, fig. 5.2-5.5",
            "last third of the run: max |eps| < 1 mm, mean speed error < 5 %, plane < 1 mm",
            f"last third: |eps| max {_Mm(radial.max())}, speed error mean "
            f"{speed_error.mean():.2%}, distance to the plane max {_Mm(plane.max())}",
            _Verdict(radial.max() < 1e-3 and speed_error.mean() < 0.05 and plane.max() < 1e-3),
        )
    ]


def _CornerStats(log, after: float = 4.5):
    """Settling, |xi1|, plane and path overshoot after the corner switches (after `after`
    s: the first switches come while the approach from off the cube is still settling)."""
    keep = log.switch_times >= after
    settling = metrics.SwitchSettlingTimes(log)[keep]
    overshoot = metrics.SwitchOvershoots(log)[keep]
    through = metrics.SwitchPlaneOvershoots(log)[keep]
    path = metrics.SwitchPathDeviations(log, log.path)[keep] if log.path is not None else None
    return settling, overshoot, through, path


def _CubePath(logs) -> list[Claim]:
    log = logs["cube_path"]
    epsilon = log.scenario.selection.epsilon
    distances = metrics.PathDistances(log.path, log.end_effector)
    away = metrics.AwayFromSwitches(log, 0.5, start=log.switch_times[1])
    facets = [switch[2] for switch in log.switches]
    settling, overshoot, _, _ = _CornerStats(log)
    normals = log.polytope.normals[np.unique(facets)]
    sides = int(np.sum(np.abs(normals[:, 2]) < 0.5))
    return [
        Claim(
            "cube_path",
            "It follows the meridian round the cube, switching at each ridge of the side facets",
            "5.2.2, fig. 5.6-5.7",
            ">= 3 side facets visited; path distance < 1 mm away from switches (0.5 s)",
            f"{len(facets)} switches (facets {' -> '.join(map(str, facets))}); {sides} side "
            f"facets; path distance away from switches max {_Mm(distances[away].max())}",
            _Verdict(sides >= 3 and distances[away].max() < 1e-3),
        ),
        Claim(
            "cube_path",
            "At a switch xi1 overshoots, then the transversal PD settles it",
            "5.2.2, fig. 5.7-5.9",
            "corner switches: max |xi1| <= 1.5 epsilon; settling (|xi1| < 1 mm) < 1 s",
            f"{len(settling)} corners: max |xi1| {_Mm(overshoot.max())} (epsilon "
            f"{_Mm(epsilon)}); settling {settling.min():.2f}-{settling.max():.2f} s",
            _Verdict(
                len(settling) > 0 and overshoot.max() <= 1.5 * epsilon and settling.max() < 1.0
            ),
        ),
    ]


def _CubePathAggressive(logs) -> list[Claim]:
    log, nominal = logs["cube_path_aggressive"], logs.get("cube_path")
    if nominal is None:
        return []
    limits = _EffortLimits()
    peaks = _PeakTorques(log)
    on_path, nominal_on_path = metrics.OnPathTime(log), metrics.OnPathTime(nominal)
    settling, nominal_settling = _CornerStats(log)[0], _CornerStats(nominal)[0]
    # After a corner switch |xi1| ~ epsilon is the distance to the new facet's plane while
    # the tool is still on the old facet, closing at the path speed: the corner's geometry,
    # epsilon / speed, not the transversal gains, sets the time to 1 mm.
    config = log.scenario
    geometric = config.selection.epsilon / config.tangential.speed
    faster = np.median(settling) < np.median(nominal_settling)
    geometry_bound = bool(
        np.all(np.r_[settling, nominal_settling] >= geometric)
        and np.all(np.r_[settling, nominal_settling] <= 2.0 * geometric)
    )
    return [
        Claim(
            "cube_path_aggressive",
            "PD 65 / 16 settles faster than 9 / 6 (onto the path from off the cube), with "
            "bounded effort",
            "5.2.2, fig. 5.10-5.11",
            "on the path (< 1 mm) in under half PD 9 / 6's time; peak torques inside the "
            "effort limits",
            f"on the path at {_When(on_path)} against {_When(nominal_on_path)}; peak torques "
            f"{_Torques(log)} (limits {' / '.join(f'{x:g}' for x in limits)})",
            _Verdict(on_path < 0.5 * nominal_on_path and np.all(peaks < limits)),
        ),
        Claim(
            "cube_path_aggressive",
            "... and after each switch",
            "5.2.2, fig. 5.10-5.11",
            "median corner settling (|xi1| < 1 mm) below 9 / 6's; if not, explained when "
            "both lie within 1-2 epsilon / speed (the corner's geometry)",
            f"settling median {np.median(settling):.2f} s against "
            f"{np.median(nominal_settling):.2f} s; epsilon / speed {geometric:.2f} s",
            REPRODUCED if faster else (EXPLAINED if geometry_bound else NOT_REPRODUCED),
            ""
            if faster
            else "after a switch xi1 is measured from the new facet's plane while the tool "
            "is still on the old facet: it closes at the path speed whatever the gains",
        ),
    ]


def _CubePathLqr(logs) -> list[Claim]:
    log, nominal = logs["cube_path_lqr"], logs.get("cube_path")
    if nominal is None:
        return []
    _, _, through, path = _CornerStats(log)
    _, _, nominal_through, nominal_path = _CornerStats(nominal)
    return [
        Claim(
            "cube_path_lqr",
            "LQR (Q = 10 I, R = 1) shows far less overshoot at the switches than PD 9 / 6: "
            "the tool's excursion from the path at the corners",
            "5.2.2, fig. 5.12-5.13",
            "median max distance to the path within 0.5 s of a corner switch below PD's",
            f"{_Mm(np.median(path))} against PD's {_Mm(np.median(nominal_path))}",
            _Verdict(np.median(path) < np.median(nominal_path)),
        ),
        _LqrPlaneClaim(log, through, nominal_through),
    ]


def _LqrPlaneClaim(log, through, nominal_through) -> Claim:
    """xi1 through the new facet's plane: the LQR's gains are softer than PD 9 / 6 (its
    closed-loop poles, from the gains the controller uses, are slower), so xi1
    overshoots the new plane more: the thesis's "less overshoot" holds in the task frame
    (the claim above), not for xi1."""
    from polystab_drake.systems.controllers import LqrGains

    config = log.scenario.transversal
    K = LqrGains(config.state_cost, config.input_cost)
    poles = np.sort(np.roots([1.0, K[1], K[0]]).real)
    softer = poles.max() > -3.0
    more = np.median(through) > np.median(nominal_through)
    verdict = REPRODUCED if not more else (EXPLAINED if softer else NOT_REPRODUCED)
    return Claim(
        "cube_path_lqr",
        "... and less overshoot of xi1 through the new facet's plane",
        "5.2.2, fig. 5.12-5.13",
        "median xi1 through the new plane below PD's; if not, explained when the LQR's "
        "poles are slower than PD's (-3, -3)",
        f"{_Mm(np.median(through))} against PD's {_Mm(np.median(nominal_through))}; LQR "
        f"gains ({K[0]:.2f}, {K[1]:.2f}), poles {poles[0]:.2f}, {poles[1]:.2f}",
        verdict,
        "the LQR is softer than PD 9 / 6, so xi1 passes further through the new plane and "
        "settles later; the excursion that the thesis's figure shows is the task-frame one"
        if verdict == EXPLAINED
        else "",
    )


def _CubeDamped(logs) -> list[Claim]:
    log = logs["cube_damped"]
    facets = {int(f) for f in log.facet}
    speed = metrics.EndEffectorSpeeds(log)[-1]
    distance = log.distance_to_surface()[-1]
    return [
        Claim(
            "cube_damped",
            "Damped motion (b = 0.1) from 0.5 m/s: slides over several facets and comes to "
            "rest on the surface",
            "5.2.2, fig. 5.14",
            ">= 3 facets; final speed < 1 mm/s; final distance < 1 mm",
            f"{len(log.switches)} switches over {len(facets)} facets; final speed "
            f"{speed * 1e3:.3g} mm/s; final distance {_Mm(distance)}",
            _Verdict(len(facets) >= 3 and speed < 1e-3 and distance < 1e-3),
        )
    ]


def _Spheres(logs) -> list[Claim]:
    claims = []
    for name in ("sphere_damped_1200", "sphere_damped_12000", "sphere_damped_100000"):
        log = logs.get(name)
        if log is None:
            continue
        speed = metrics.EndEffectorSpeeds(log)[-1]
        distance = log.distance_to_surface()[-1]
        claims.append(
            Claim(
                name,
                f"The same controller on {log.polytope.num_facets} facets: lands, slides "
                "over many facets, comes to rest on the surface",
                "4.3.1 (ex. 4.3.1), fig. 4.3-4.4",
                ">= 5 switches; final speed < 1 mm/s; final distance < 1 mm",
                f"{len(log.switches)} switches; final speed {speed * 1e3:.3g} mm/s; final "
                f"distance {_Mm(distance)}; {log.realtime_rate:.1f}x real time",
                _Verdict(len(log.switches) >= 5 and speed < 1e-3 and distance < 1e-3),
            )
        )
    return claims


def _PlaneTracking(logs) -> list[Claim]:
    from polystab_drake.plotting import CalcTrackingError

    log = logs["plane_tracking"]
    error = CalcTrackingError(log)
    rate = metrics.DecayRate(log.time, error, 0.1 * error[0], 1e-3 * error[0])
    return [
        Claim(
            "plane_tracking",
            "Exosystem tracking: the error decays with the regulator's poles at -10",
            "4.3.1 (ex. 4.3.2), fig. 4.5",
            "final error < 0.01 mm; fitted decay rate within 5-15 1/s (a double pole at -10 "
            "decays slower than e^-10t at first)",
            f"error {_Mm(error[0])} -> {_Mm(error[-1])}; decay rate {rate:.1f} 1/s",
            _Verdict(error[-1] < 1e-5 and 5.0 <= rate <= 15.0),
        )
    ]


def _SteadyDistance(log) -> tuple[float, float]:
    """(mean distance over the last fifth, its change over the last third)."""
    distance = log.distance_to_surface()
    last = metrics.LastFraction(log, 0.2)
    third = metrics.LastFraction(log, 1.0 / 3.0)
    window = distance[third]
    return float(distance[last].mean()), float(abs(window[-1] - window[0]))


def _PlaneFriction(logs) -> list[Claim]:
    claims = []
    nominal = logs.get("plane_friction")
    if nominal is not None:
        steady, change = _SteadyDistance(nominal)
        claims.append(
            Claim(
                "plane_friction",
                "With LuGre friction the nominal PD leaves a steady error that does not decay",
                "3.4, fig. 3.3",
                "steady distance (last fifth) > 1 mm, changing < 10 % over the last third",
                f"steady {_Mm(steady)}; change over the last third {_Mm(change)}",
                _Verdict(steady > 1e-3 and change < 0.1 * steady),
            )
        )
    robust = logs.get("plane_friction_robust")
    if robust is not None and nominal is not None:
        steady_robust, _ = _SteadyDistance(robust)
        steady, _ = _SteadyDistance(nominal)
        claims.append(
            Claim(
                "plane_friction_robust",
                "Integral action and Lyapunov redesign remove it, inside the effort limits",
                "3.4.2, fig. 3.4; tables 5.4-5.5",
                "steady distance < 10 % of the nominal's; no torque saturation",
                f"steady {_Mm(steady_robust)} against {_Mm(steady)} "
                f"({steady_robust / steady:.1%}); saturated {robust.saturated_time:.2f} s",
                _Verdict(steady_robust < 0.1 * steady and robust.saturated_time == 0.0),
            )
        )
    return claims


def _CircleFriction(logs) -> list[Claim]:
    names = ["uncompensated", "integral", "robust"]
    runs = {n: logs.get(f"circle_friction_{n}") for n in names}
    if any(log is None for log in runs.values()):
        return []
    stats = {n: _PathSteady(log) for n, log in runs.items()}
    radial = {n: s[0].mean() for n, s in stats.items()}
    speed = {n: s[1].mean() for n, s in stats.items()}

    def Both(n):
        return f"{n}: |eps| {_Mm(radial[n])}, speed error {speed[n]:.1%}"

    return [
        Claim(
            "circle_friction",
            "Friction: uncompensated, larger errors and a non-smooth (stick-slip) path",
            "5.3.1, fig. 5.18-5.19",
            "last third: speed error > 20 % (the arm sticks)",
            Both("uncompensated"),
            _Verdict(speed["uncompensated"] > 0.2),
        ),
        Claim(
            "circle_friction",
            "Integral action (table 5.4) reduces the errors",
            "5.3.1, fig. 5.20-5.21, table 5.4",
            "last third: radial and speed error below the uncompensated's",
            Both("integral"),
            _Verdict(
                radial["integral"] < radial["uncompensated"]
                and speed["integral"] < speed["uncompensated"]
            ),
            "integral action on the arc rate is ours (table 5.4 has none): without it the "
            "arm sticks, docs/design.md",
        ),
        Claim(
            "circle_friction",
            "Integral action and Lyapunov redesign (table 5.5) reduce them further",
            "5.3.1, fig. 5.22-5.23, table 5.5",
            "last third: radial error below the integral's",
            Both("robust"),
            _Verdict(radial["robust"] < radial["integral"]),
        ),
    ]


def _CubePathFriction(logs) -> list[Claim]:
    claims = []
    for name, where in (("cube_path_friction_off", "off"), ("cube_path_friction_on", "on")):
        log = logs.get(name)
        if log is None or len(log.switch_times) == 0:
            continue
        start = 0.0 if where == "on" else float(log.switch_times[0])
        away = metrics.AwayFromSwitches(log, 0.5, start=start)
        path = metrics.PathDistances(log.path, log.end_effector)[away].max()
        surface = log.distance_to_surface()[away].max()
        claims.append(
            Claim(
                name,
                f"With friction, from {where} the cube: the robust laws follow the meridian "
                "across facets",
                "5.3.2, fig. 5.24-5.27",
                ">= 2 switches; away from switches (0.5 s) path and surface distance < 2 mm",
                f"{len(log.switches)} switches; away from switches path max {_Mm(path)}, "
                f"surface max {_Mm(surface)}",
                _Verdict(len(log.switches) >= 2 and path < 2e-3 and surface < 2e-3),
            )
        )
    fast, slow = logs.get("cube_path_friction_on_1khz"), logs.get("cube_path_friction_on")
    if fast is not None and slow is not None:
        k = min(len(fast.switch_times), len(slow.switch_times))
        gap = np.max(np.abs(fast.switch_times[:k] - slow.switch_times[:k])) if k else np.inf
        claims.append(
            Claim(
                "cube_path_friction_on_1khz",
                "The 10 ms hardware period is not what limits it: at 1 kHz the run is the same",
                "5.1 (10 ms), 5.3.2",
                "the same switches, each within 0.05 s of the 10 ms run's",
                f"{k} common switches, largest time difference {gap:.3f} s",
                _Verdict(k > 0 and gap < 0.05),
            )
        )
    return claims


def _CubeDampedPush(logs) -> list[Claim]:
    log = logs["cube_damped_push"]
    force = log.scenario.external_force
    epsilon = log.scenario.selection.epsilon
    after = metrics.SwitchesAfter(log, force.start)
    top = [s for s in after if log.polytope.normals[s[2]][2] > 0.9]
    late = log.time >= force.start
    distance = log.distance_to_surface()
    listed = ", ".join(f"{s[1]}->{s[2]} at {s[0]:.2f} s" for s in after) or "none"
    return [
        Claim(
            "cube_damped_push",
            "Pushed across a ridge, it switches facet without losing the surface",
            "5.3.2, fig. 5.28",
            "a switch to the top facet after the push; distance after the push below the "
            "selector's band epsilon (the surface kept); final < 1 mm",
            f"{len(after)} switches after the push ({listed}); distance after the push max "
            f"{_Mm(distance[late].max())} (epsilon {_Mm(epsilon)}), final {_Mm(distance[-1])}",
            _Verdict(len(top) > 0 and distance[late].max() < epsilon and distance[-1] < 1e-3),
            f"it then switches back and forth between the top and the side {len(after) - 1} "
            "times on the way to rest"
            if len(after) > 3
            else "",
        )
    ]


def _SlowCorners(logs) -> list[Claim]:
    log, nominal = logs["cube_path_slow_corners"], logs.get("cube_path")
    if nominal is None:
        return []
    path = _CornerStats(log)[3]
    nominal_path = _CornerStats(nominal)[3]
    return [
        Claim(
            "cube_path_slow_corners",
            "The suggested cure: slowing before each ridge reduces the corner overshoot",
            "5.2.2 (suggested, not run in the thesis)",
            "median corner excursion from the path below cube_path's",
            f"{_Mm(np.median(path))} against {_Mm(np.median(nominal_path))}",
            _Verdict(np.median(path) < np.median(nominal_path)),
        )
    ]
