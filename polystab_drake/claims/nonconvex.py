"""Non-convex parts (ours, beyond the thesis: docs/nonconvex.md): concave corners turned as
the cube's convex ones, the approach stopped on the next facet's plane, and damped motion
and pushes at rest on the true surface."""

from __future__ import annotations

import numpy as np

from polystab_drake import metrics

from .common import Claim, _Mm, _Verdict

NONCONVEX_SCENARIOS = (
    "tray_path",
    "tray_path_stiff",
    "tray_tracking",
    "l_bracket_damped",
    "l_bracket_damped_thesis_gains",
    "u_channel_push",
    "stepped_push",
    "bowl_damped",
    "panda_link_damped",  # the mesh is example-robot-data's
    "panda_l_bracket_normal",
)
# Damped motion and pushes that come to rest.
RESTING = (
    "l_bracket_damped",
    "u_channel_push",
    "stepped_push",
    "bowl_damped",
    "panda_link_damped",
    "panda_l_bracket_normal",
)


def CornerExcursion(log) -> tuple[float, float]:
    """(the largest distance from the path within 0.5 s of a switch, the largest distance
    from the surface away from them), from the second switch on (m)."""
    distance = metrics.PathDistances(log.path, log.end_effector)
    start = log.switch_times[1] if len(log.switches) > 1 else log.time[-1]
    away = metrics.AwayFromSwitches(log, 0.5, start=start)
    near = (log.time >= start) & ~away
    surface = log.distance_to_surface()[away]
    return float(distance[near].max(initial=0.0)), float(surface.max(initial=0.0))


def _Into(log, start: float = 0.0) -> float:
    """How far the end-effector went into the part from `start` on (m, >= 0)."""
    signed = log.polytope.SignedDistance(log.end_effector[log.time >= start])
    return float(max(0.0, -np.min(signed)))


def _Nonconvex(logs) -> list[Claim]:
    tray = logs["tray_path"]
    corner, surface = CornerExcursion(tray)
    measured = f"tray: corner {_Mm(corner)}, surface {_Mm(surface)} away from switches"
    ok = surface < 1e-3
    cube = logs.get("cube_path")
    if cube is not None:
        cube_corner, _ = CornerExcursion(cube)
        measured += f"; the cube's corner {_Mm(cube_corner)}"
        ok = ok and corner <= cube_corner
    claims = [
        Claim(
            "tray_path",
            "Path following turns concave corners as the cube's convex ones",
            "(beyond the thesis: non-convex parts)",
            "at cube_path's gains, corner excursion (0.5 s after each switch, from the 2nd) "
            "no larger than the cube's; the surface within 1 mm away from switches",
            measured,
            _Verdict(ok),
        )
    ]
    stiff, bracket = logs.get("tray_path_stiff"), logs.get("l_bracket_damped")
    thesis = logs.get("l_bracket_damped_thesis_gains")
    if stiff is not None and bracket is not None and thesis is not None:
        start = tray.switch_times[1] if len(tray.switches) > 1 else 0.0
        into = {
            "tray (poles -3)": _Into(tray, start),
            "tray (poles -6)": _Into(stiff, 2.0),
            "bracket (poles -10)": _Into(bracket),
            "bracket (poles -3)": _Into(thesis),
        }
        claims.append(
            Claim(
                "l_bracket_damped",
                "The next facet's PD stops the approach on its plane when u <= lambda epsilon",
                "(beyond the thesis: non-convex parts)",
                "into the part <= 10 um when the approach is slower than lambda epsilon, and "
                "by the PD's overshoot when faster (docs/nonconvex.md)",
                "; ".join(f"{name} {_Mm(value)}" for name, value in into.items()),
                _Verdict(
                    into["tray (poles -6)"] <= 1e-5
                    and into["bracket (poles -10)"] <= 1e-5
                    and into["bracket (poles -3)"] > 1e-3
                ),
            )
        )
    tracking = logs.get("tray_tracking")
    if tracking is not None:
        from polystab_drake.plotting import CalcTrackingError

        error = float(CalcTrackingError(tracking).max())
        per_ridge = max(metrics.SwitchesPerRidge(tracking).values(), default=0)
        into = _Into(tracking)
        claims.append(
            Claim(
                "tray_tracking",
                "Exosystem tracking across concave ridges, one switch each",
                "(beyond the thesis: non-convex parts)",
                "tracking error <= 0.1 mm; at most one switch a ridge; <= 10 um into the part",
                f"error {_Mm(error)}; {len(tracking.switches)} switches, at most {per_ridge} "
                f"a ridge; into the part {_Mm(into)}",
                _Verdict(error <= 1e-4 and per_ridge <= 1 and into <= 1e-5),
            )
        )
    resting = [name for name in RESTING if name in logs]
    finals = {
        name: abs(float(logs[name].polytope.SignedDistance(logs[name].end_effector[-1])))
        for name in resting
    }
    per_ridge = max(
        max(metrics.SwitchesPerRidge(logs[name]).values(), default=0) for name in resting
    )
    claims.append(
        Claim(
            "u_channel_push",
            "Damped motion and pushes on non-convex parts come to rest on the true surface",
            "(beyond the thesis: non-convex parts)",
            "at rest within 20 um of the surface; at most 3 switches across any ridge",
            f"{len(resting)} runs: at most {max(finals.values()) * 1e6:.3g} um from the "
            f"surface at the end; at most {per_ridge} switches across one ridge",
            _Verdict(max(finals.values()) < 2e-5 and per_ridge <= 3),
        )
    )
    return claims
