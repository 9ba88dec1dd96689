"""The experiments beyond the thesis (ours): tracking across facets, the same controller on
other arms, the tool held normal to the surface (docs/arms.md), painting (docs/painting.md)."""

from __future__ import annotations

import numpy as np

from .common import Claim, _Mm, _Verdict, _When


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


def _Painting(logs) -> list[Claim]:
    """A coverage course painted (ours, beyond the thesis: docs/painting.md)."""
    log = logs["cube_top_paint"]
    coverage, cv = log.coverage(0.9), log.thickness_cv
    claims = [
        Claim(
            "cube_top_paint",
            "A coverage course over the cube's top facet leaves an even coat",
            "(beyond the thesis: its first page's painting)",
            ">= 99 % of the course's interior at >= 90 % of the mean thickness; CV <= 10 %",
            f"{coverage * 100:.1f} % at >= 90 % of {log.paint.MeanThickness() * 1e6:.1f} um; "
            f"CV {cv * 100:.1f} %; overspray {log.overspray_fraction * 100:.2f} %",
            _Verdict(coverage >= 0.99 and cv <= 0.10),
        )
    ]
    by_hand = logs.get("cube_top_paint_by_hand")
    if by_hand is not None:
        claims.append(_ByHandClaim(log, by_hand))
    sides = logs.get("panda_cube_sides_paint")
    if sides is not None:
        from polystab_drake.metrics import AwayFromSwitches

        away = AwayFromSwitches(sides, 0.5)
        standoff = float(np.abs(sides.distance_to_surface())[away].max())
        coverage, cv = sides.coverage(0.9), sides.thickness_cv
        claims.append(
            Claim(
                "panda_cube_sides_paint",
                "One course over three sides of the cube at a 5 cm standoff, the nozzle normal",
                "(beyond the thesis: its first page's painting)",
                ">= 99 % of the interior at >= 90 % of the mean; CV <= 10 %; the standoff "
                "within 0.5 mm 0.5 s from switches",
                f"{coverage * 100:.1f} % at >= 90 % of {sides.paint.MeanThickness() * 1e6:.1f} "
                f"um; CV {cv * 100:.1f} %; {len(sides.switch_times)} switches; standoff within "
                f"{_Mm(standoff)}",
                _Verdict(coverage >= 0.99 and cv <= 0.10 and standoff < 5e-4),
            )
        )
    cap = logs.get("ur5_sphere_cap_paint")
    if cap is not None:
        claims.append(_CapClaim(cap, logs.get("ur5_sphere_cap_spiral")))
    return claims


def _ByHandClaim(log, by_hand) -> Claim:
    """The cube's top facet along the course beside the same region along hand-written
    way-points (docs/painting.md, "Measured: cube_top_paint"), judged on the course's
    interior."""
    import dataclasses as dc

    from polystab_drake.painting import CourseGate, LogDeposit

    course = log.paint.course
    gate = CourseGate(course, log.path_state) > 0
    hand = dc.replace(LogDeposit(by_hand, region_facets=course.facets), region=log.paint.region)
    flow = (by_hand.resolved_scenario or by_hand.scenario).spray.flow
    coverage, hand_coverage = log.paint.Coverage(0.9), hand.Coverage(0.9)
    hand_cv = hand.ThicknessCV()

    def Cv(cv: float) -> str:
        return f"{cv * 100:.1f} %" if np.isfinite(cv) else "- (no paint there)"

    return Claim(
        "cube_top_paint_by_hand",
        "The same facet along hand-written way-points (the course's pass ends), side by side",
        "(beyond the thesis: its conclusions' 'a considerable amount of data ... in the path "
        "definition')",
        "the course covers what the hand-written way-points do not",
        f"course: {coverage * 100:.1f} %, CV {Cv(log.paint.ThicknessCV())}, "
        f"{gate.sum() * float(np.median(np.diff(log.time))):.1f} s to paint; by hand: "
        f"{hand_coverage * 100:.1f} %, CV {Cv(hand_cv)}, {hand.sprayed_volume / flow:.1f} s",
        _Verdict(coverage >= 0.99 and hand_coverage < coverage),
    )


def _CapClaim(cap, spiral) -> Claim:
    """The cap of the sphere painted (docs/painting.md, "Curved regions"), beside the same
    cap along the spiral when it ran."""
    from polystab_drake.painting import CourseGate

    sphere = (cap.resolved_scenario or cap.scenario).polytope
    centre, radius = np.asarray(sphere.center, dtype=float), float(sphere.radius)
    gate = CourseGate(cap.paint.course, cap.path_state) > 0
    outward = cap.end_effector[gate] - centre
    off = float(np.abs(np.linalg.norm(outward, axis=1) - radius).max())
    outward /= np.linalg.norm(outward, axis=1, keepdims=True)
    cosine = np.clip(-np.einsum("ij,ij->i", cap.tool_axis[gate], outward), -1.0, 1.0)
    nozzle = float(np.degrees(np.arccos(cosine)).max())
    coverage, cv = cap.coverage(0.9), cap.thickness_cv
    measured = (
        f"{coverage * 100:.1f} % at >= 90 % of {cap.paint.MeanThickness() * 1e6:.1f} um; CV "
        f"{cv * 100:.1f} %; within {_Mm(off)} of the sphere and {nozzle:.3f} degrees of its "
        "normal while painting"
    )
    if spiral is not None:
        measured += (
            f"; along the spiral: {spiral.coverage(0.9) * 100:.1f} %, CV "
            f"{spiral.thickness_cv * 100:.1f} %"
        )
    return Claim(
        "ur5_sphere_cap_paint",
        "A course over a 25-degree cap of the 12000-facet sphere, the nozzle normal",
        "(beyond the thesis: its first page's painting, on a curved part)",
        ">= 99 % of the interior at >= 90 % of the mean; CV <= 10 %; on the surface within "
        "0.5 mm and the nozzle within 1 degree of the normal while painting",
        measured,
        _Verdict(coverage >= 0.99 and cv <= 0.10 and off < 5e-4 and nozzle < 1.0),
    )


def _SteadyDistance(log) -> float:
    """The mean distance to the surface over the run's last second (m)."""
    return float(np.mean(log.distance_to_surface()[log.time >= log.time[-1] - 1.0]))


def _Payload(logs) -> list[Claim]:
    """An unknown tool held by the disturbance observer (ours, beyond the thesis:
    docs/observer.md)."""
    with_observer = logs["panda_cube_top_payload"]
    without = logs.get("panda_cube_top_payload_no_observer")
    steady = _SteadyDistance(with_observer)
    measured = f"with the observer {_Mm(steady)}"
    ok = steady <= 5e-5
    if without is not None:
        measured += f"; without it {_Mm(_SteadyDistance(without))}"
        ok = ok and _SteadyDistance(without) > 1e-2
    return [
        Claim(
            "panda_cube_top_payload",
            "A 1 kg tool the controller does not know: the observer holds the surface",
            "(beyond the thesis: its future work on model error)",
            "steady distance (last 1 s) <= 0.05 mm with the observer, > 10 mm without",
            measured,
            _Verdict(ok),
        )
    ]


def _Limits(logs) -> list[Claim]:
    """The joint limits kept by the constrained torque solve (ours, beyond the thesis)."""
    from polystab_drake.metrics import AwayFromSwitches

    log = logs["panda_cube_damped_normal"]
    distance = log.distance_to_surface()
    away = AwayFromSwitches(log, window=1.5, start=2.0)
    return [
        Claim(
            "panda_cube_damped_normal",
            "Sliding over the whole cube with the tool normal, inside the joint limits",
            "(beyond the thesis: limits)",
            "runs to its end (the joint-limit monitor stops a run that passes a limit, with "
            "its name); the surface within 1 mm from 2 s on, 1.5 s after each switch left out",
            f"ran to {log.time[-1]:.1f} s; max distance away from switches "
            f"{_Mm(distance[away].max())} (with them {_Mm(distance[log.time >= 2.0].max())}); "
            f"{len(log.switches)} switches",
            _Verdict(distance[away].max() < 1e-3),
        )
    ]


TOOL_SCENARIOS = ("panda_cube_path_normal", "ur5_sphere_normal")
PAYLOAD_SCENARIOS = ("panda_cube_top_payload", "panda_cube_top_payload_no_observer")
LIMITS_SCENARIOS = ("panda_cube_damped_normal",)
PAINTING_SCENARIOS = (
    "cube_top_paint",
    "cube_top_paint_by_hand",
    "panda_cube_sides_paint",
    "ur5_sphere_cap_paint",
    "ur5_sphere_cap_spiral",
)

# Other arms (docs/arms.md): Panda and UR5 need the [arms] extra.
ARM_SCENARIOS = (
    "three_joint_plane_point",
    "panda_cube_path",
    "panda_plane_friction_robust",
    "ur5_sphere_damped_12000",
)
