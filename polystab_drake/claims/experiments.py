"""The experiments of the report: the table from each experiment to its scenarios, thesis
section, figures and check (`EXPERIMENTS`), and the shortened durations of
``polystab report --quick``."""

from __future__ import annotations

from .beyond import (
    ARM_SCENARIOS,
    LIMITS_SCENARIOS,
    PAINTING_SCENARIOS,
    PAYLOAD_SCENARIOS,
    TOOL_SCENARIOS,
    _CubeTracking,
    _Limits,
    _OtherArms,
    _Painting,
    _Payload,
    _ToolNormal,
)
from .common import NOT_RUN, Claim, Experiment
from .nonconvex import NONCONVEX_SCENARIOS, _Nonconvex
from .thesis import (
    _CircleFriction,
    _CubeDamped,
    _CubeDampedPush,
    _CubePath,
    _CubePathAggressive,
    _CubePathFriction,
    _CubePathLqr,
    _PlaneCircle,
    _PlaneFriction,
    _PlanePoint,
    _PlaneTracking,
    _SlowCorners,
    _Spheres,
)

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
    Experiment(
        "painting", "Painting along a coverage course (ours)", "ch. 1",
        "(beyond the thesis)",
        "a boustrophedon at the spray footprint's spacing over the cube's top facet (our "
        "arm; beside it the same facet along hand-written way-points), round three of its "
        "sides at a 5 cm standoff (a Panda) and over a cap of the 12000-facet sphere (a UR5; "
        "and a double spiral there), and the paint computed from the log",
        PAINTING_SCENARIOS, _Painting,
    ),
    Experiment(
        "nonconvex", "Non-convex parts (ours)", "ch. 6", "(beyond the thesis)",
        "CAD meshes taken as they are: path following round a tray's pocket through four "
        "concave corners (against the cube's convex ones), damped motion into an L-bracket's "
        "inner corner (with the thesis's gains and poles at -10), a U-channel and a step "
        "with pushes, the inside of a bowl (an open surface)",
        NONCONVEX_SCENARIOS, _Nonconvex,
    ),
    Experiment(
        "payload", "An unknown tool and the disturbance observer (ours)", "ch. 6",
        "(beyond the thesis)",
        "the Panda on the cube's top facet with a 1 kg tool the controller does not know, "
        "with and without the joint-space disturbance observer",
        PAYLOAD_SCENARIOS, _Payload,
    ),
    Experiment(
        "limits", "Inside the joint limits (ours)", "ch. 6", "(beyond the thesis)",
        "damped sliding over the whole cube with the tool normal and the constrained torque "
        "solve keeping the joint, velocity and torque limits",
        LIMITS_SCENARIOS, _Limits,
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
