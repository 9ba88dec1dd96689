"""The thesis's claims, checked on the logs of a run of every shipped scenario.

One `Experiment` per row of docs/design.md's "Experiments" table (and the two scenarios we
added beyond the thesis), each with the thesis section and figures it reproduces and the
claims its figures make. A claim is a function of the logs: it measures (through
`polystab_drake.metrics` and the logged signals) and returns what it measured and a verdict
against a criterion stated with the claim. Nothing measured is typed in here: the report
(`polystab_drake.report`) shows what this module computed in the run.

Verdicts: *reproduced* (the criterion holds), *not reproduced* (it does not), *explained*
(the thesis's wording does not hold as stated, for a reason the claim measures too).
"""

from __future__ import annotations

import dataclasses as dc
from collections.abc import Callable

import numpy as np

from polystab_drake import metrics

REPRODUCED = "reproduced"
NOT_REPRODUCED = "not reproduced"
EXPLAINED = "explained"
NOT_RUN = "not run"


@dc.dataclass
class Claim:
    """One claim of the thesis, as measured in a run."""

    experiment: str
    claim: str
    section: str
    criterion: str
    measured: str
    verdict: str
    note: str = ""


@dc.dataclass(frozen=True)
class Experiment:
    """A thesis experiment: its scenarios and the claims of its figures.

    Attributes:
        key: short name (the first scenario's, or the family's).
        title: what it is.
        section: the thesis section.
        figures: the thesis's figure numbers.
        caption: what those figures show (described, not quoted).
        scenarios: the scenarios it runs (runnable names).
        check: logs by scenario name -> the list of `Claim`s.
    """

    key: str
    title: str
    section: str
    figures: str
    caption: str
    scenarios: tuple[str, ...]
    check: Callable[[dict], list[Claim]]


# Simulated seconds of `polystab report --quick` (others run their scenario's duration).
# Chosen so that each claim still has its steady state or its switches in the run.
QUICK_DURATIONS = {
    "plane_circle": 6.0,
    "circle_friction_uncompensated": 6.0,
    "circle_friction_integral": 6.0,
    "circle_friction_robust": 6.0,
    "cube_path_friction_on_1khz": 6.0,
    "cube_path_friction_on": 12.0,
    "cube_damped": 15.0,
    "cube_path": 12.0,
    "cube_path_aggressive": 12.0,
    "cube_path_lqr": 12.0,
    "cube_path_slow_corners": 12.0,
}


def _Verdict(ok: bool) -> str:
    return REPRODUCED if ok else NOT_REPRODUCED


def _Mm(value: float) -> str:
    return f"{value * 1e3:.3g} mm"


def _When(t: float) -> str:
    return f"{t:.2f} s" if np.isfinite(t) else "never"


def _EffortLimits() -> np.ndarray:
    from polystab_drake.arm import MakeArmPlant
    from polystab_drake.factory import PlantEffortLimits

    return PlantEffortLimits(MakeArmPlant())


def _PeakTorques(log) -> np.ndarray:
    return np.max(np.abs(log.torque), axis=0)


def _Torques(log) -> str:
    return " / ".join(f"{value:.2g}" for value in _PeakTorques(log)) + " N m"


# ------------------------------------------------------------------------ the experiments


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

    def both(n):
        return f"{n}: |eps| {_Mm(radial[n])}, speed error {speed[n]:.1%}"

    return [
        Claim(
            "circle_friction",
            "Friction: uncompensated, larger errors and a non-smooth (stick-slip) path",
            "5.3.1, fig. 5.18-5.19",
            "last third: speed error > 20 % (the arm sticks)",
            both("uncompensated"),
            _Verdict(speed["uncompensated"] > 0.2),
        ),
        Claim(
            "circle_friction",
            "Integral action (table 5.4) reduces the errors",
            "5.3.1, fig. 5.20-5.21, table 5.4",
            "last third: radial and speed error below the uncompensated's",
            both("integral"),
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
            both("robust"),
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


def _CubeTracking(logs) -> list[Claim]:
    from polystab_drake.plotting import CalcTrackingError

    log = logs["cube_tracking"]
    error = CalcTrackingError(log)
    late = log.time >= 3.0
    return [
        Claim(
            "cube_tracking",
            "Tracking across facets: the switches do not disturb the error (ours, beyond 4.3.1)",
            "4.3.1 extended to a polytope",
            ">= 2 switches; |y - r| < 0.1 mm from 3 s on, switches included",
            f"{len(log.switches)} switches; |y - r| max from 3 s {_Mm(error[late].max())}",
            _Verdict(len(log.switches) >= 2 and error[late].max() < 1e-4),
        )
    ]


def _OtherArms(logs) -> list[Claim]:
    """The thesis's controller on other arms (ours, beyond the thesis: docs/arms.md)."""
    claims = []
    for name in ARM_SCENARIOS:
        log = logs.get(name)
        if log is None:
            continue
        distance = log.distance_to_surface()
        reach = log.time_to_reach(1e-3)
        claims.append(
            Claim(
                name,
                f"The same controller on another arm ({log.q.shape[1]} joints) holds the "
                "end-effector on the part",
                "ch. 3 (any fully actuated arm)",
                "within 1 mm of the surface and staying; final distance < 1 mm",
                f"within 1 mm from {_When(reach)}; final {_Mm(distance[-1])}; "
                f"{len(log.switches)} switches",
                _Verdict(np.isfinite(reach) and distance[-1] < 1e-3),
            )
        )
    return claims


def _ToolNormal(logs) -> list[Claim]:
    """The tool axis held normal to the surface (ours, beyond the thesis: docs/arms.md)."""
    claims = []
    log = logs.get("panda_cube_path_normal")
    if log is not None:
        angle = np.degrees(log.tool_angle_to_facet_normal)
        settled = log.time > (log.switch_times[0] + 1.0 if len(log.switch_times) else 1.0)
        for switch in log.switch_times:
            settled &= ~((log.time >= switch) & (log.time < switch + 1.0))
        worst = float(angle[settled].max()) if settled.any() else np.inf
        claims.append(
            Claim(
                "panda_cube_path_normal",
                "The tool axis normal to each side of the cube, turning after each switch",
                "(beyond the thesis)",
                ">= 2 switches; within 0.5 deg of the side's normal from 1 s after each "
                "switch; no torque saturation",
                f"{len(log.switch_times)} switches; at most {worst:.3f} deg off; saturated "
                f"{log.saturated_time:g} s",
                _Verdict(len(log.switch_times) >= 2 and worst < 0.5 and log.saturated_time == 0),
            )
        )
    log = logs.get("ur5_sphere_normal")
    if log is not None:
        error = np.degrees(log.tool_angle_error)
        claims.append(
            Claim(
                "ur5_sphere_normal",
                "The tool axis along the smoothed normal of the 12000-facet sphere",
                "(beyond the thesis)",
                "within 0.5 deg of the smoothed normal throughout, across the switches",
                f"{len(log.switch_times)} switches; at most {error.max():.3f} deg off",
                _Verdict(error.max() < 0.5),
            )
        )
    return claims


TOOL_SCENARIOS = ("panda_cube_path_normal", "ur5_sphere_normal")

# Other arms (docs/arms.md): Panda and UR5 need the [arms] extra.
ARM_SCENARIOS = (
    "three_joint_plane_point",
    "panda_cube_path",
    "panda_plane_friction_robust",
    "ur5_sphere_damped_12000",
)

EXPERIMENTS = (
    Experiment(
        "plane_point", "Point stabilization on a plane", "5.3.1", "fig. 5.15-5.17",
        "the end-effector brought onto the plane y = -0.1 from 5 cm off and to a point on "
        "it: distance to the plane, transversal and tangential states",
        ("plane_point",), _PlanePoint,
    ),
    Experiment(
        "plane_circle", "Circle following on a plane", "5.2.1", "fig. 5.2-5.5",
        "nested transverse feedback linearization onto a circle of radius 5 cm at 0.01 m/s: "
        "the path's transversal error eps and the speed along the circle",
        ("plane_circle",), _PlaneCircle,
    ),
    Experiment(
        "cube_path", "Path following round the cube", "5.2.2", "fig. 5.6-5.9",
        "the cube's meridian with facet switching: distance to the selected facet, nested "
        "coordinates and control effort, overshoot at each switch",
        ("cube_path",), _CubePath,
    ),
    Experiment(
        "cube_path_aggressive", "The meridian with an aggressive PD", "5.2.2",
        "fig. 5.10-5.11",
        "the transversal PD at 65 / 16: faster settling after each switch, bounded effort",
        ("cube_path_aggressive", "cube_path"), _CubePathAggressive,
    ),
    Experiment(
        "cube_path_lqr", "The meridian with a transversal LQR", "5.2.2", "fig. 5.12-5.13",
        "the transversal law as an LQR (Q = 10 I, R = 1): less overshoot at the switches",
        ("cube_path_lqr", "cube_path"), _CubePathLqr,
    ),
    Experiment(
        "cube_damped", "Damped motion on the cube", "5.2.2", "fig. 5.14",
        "damped (haptic-like) motion from 0.5 m/s: sliding over several facets, coming to "
        "rest on the surface",
        ("cube_damped",), _CubeDamped,
    ),
    Experiment(
        "sphere_damped", "Damped motion on a sphere of 1 200 to 100 000 facets",
        "4.3.1", "ex. 4.3.1, fig. 4.3-4.4",
        "damped motion on a faceted sphere: landing, sliding over many facets, coming to "
        "rest (the thesis's example; the 12 000 and 100 000 facet parts are ours)",
        ("sphere_damped_1200", "sphere_damped_12000", "sphere_damped_100000"), _Spheres,
    ),
    Experiment(
        "plane_tracking", "Exosystem tracking on a plane", "4.3.1", "ex. 4.3.2, fig. 4.5",
        "a straight-line exosystem on the plane z = 0, regulator poles at -10: the tracking "
        "error",
        ("plane_tracking",), _PlaneTracking,
    ),
    Experiment(
        "plane_friction", "Friction on a plane: drift, and its removal", "3.4",
        "fig. 3.3-3.4",
        "LuGre joint friction unknown to the controller: the nominal law's steady error, "
        "removed by integral action and Lyapunov redesign",
        ("plane_friction", "plane_friction_robust"), _PlaneFriction,
    ),
    Experiment(
        "circle_friction", "The circle with friction", "5.3.1",
        "fig. 5.18-5.23, tables 5.4-5.5",
        "the circle with friction: uncompensated, with integral action, with integral "
        "action and Lyapunov redesign",
        (
            "circle_friction_uncompensated",
            "circle_friction_integral",
            "circle_friction_robust",
        ),
        _CircleFriction,
    ),
    Experiment(
        "cube_path_friction", "The meridian with friction", "5.3.2", "fig. 5.24-5.27",
        "the meridian with friction and the robust laws, epsilon and dwell +50 %, half "
        "speed; from off the cube and from on it",
        ("cube_path_friction_off", "cube_path_friction_on", "cube_path_friction_on_1khz"),
        _CubePathFriction,
    ),
    Experiment(
        "cube_damped_push", "A push across a ridge", "5.3.2", "fig. 5.28",
        "during damped motion a vertical push lifts the end-effector from the side facet "
        "over the ridge onto the top",
        ("cube_damped_push",), _CubeDampedPush,
    ),
    Experiment(
        "cube_path_slow_corners", "Slow corners (the thesis's suggested cure)", "5.2.2",
        "(suggested in the text)",
        "the meridian slowing before each ridge, with a smaller switching band",
        ("cube_path_slow_corners", "cube_path"), _SlowCorners,
    ),
    Experiment(
        "cube_tracking", "Tracking across the cube's facets (ours)", "4.3.1",
        "(beyond the thesis)",
        "exosystem tracking of a reference over two ridges",
        ("cube_tracking",), _CubeTracking,
    ),
    Experiment(
        "other_arms", "The same controller on other arms (ours)", "ch. 3",
        "(beyond the thesis)",
        "the thesis's experiments on a 3-joint arm, a Franka Panda and a UR5",
        ARM_SCENARIOS, _OtherArms,
    ),
    Experiment(
        "tool_normal", "The tool held normal to the surface (ours)", "ch. 3",
        "(beyond the thesis)",
        "the tool axis along each side's normal on the cube (a Panda) and along the "
        "smoothed normal of the 12000-facet sphere (a UR5)",
        TOOL_SCENARIOS, _ToolNormal,
    ),
)  # fmt: skip


def CheckExperiment(experiment: Experiment, logs: dict) -> list[Claim]:
    """The experiment's claims on `logs`; a claim whose runs are missing is `NOT_RUN`."""
    if any(name not in logs for name in experiment.scenarios[:1]):
        return [
            Claim(
                experiment.key,
                experiment.title,
                f"{experiment.section}, {experiment.figures}",
                "",
                "not run",
                NOT_RUN,
            )
        ]
    return experiment.check(logs)
