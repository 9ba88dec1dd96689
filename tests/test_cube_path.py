"""Path following across facets on the cube (thesis sections 4.2 and 5.2.2, fig. 5.6-5.13).

Structure first (the route from a facet without a path piece), then short integration runs
through the factory: the meridian loop of cube_path.yaml and the overshoot / settling
comparison of PD 9 / 6, PD 65 / 16 and LQR at switches. Runs are shortened to 10-12 s (one
loop and a half at 0.05 m/s); the full-duration numbers are in the scenario files.
"""

import numpy as np
import pytest
from scipy.linalg import expm

import polystab_drake as ps
from polystab_drake import metrics
from polystab_drake.arm import SolveArmPositions
from polystab_drake.systems.controllers import LqrGains
from polystab_drake.systems.facet_signal import PackPolytopeFacet
from polystab_drake.systems.path_following import NestedPathFollowing

CUBE = ps.Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2])
MERIDIAN = [[0.1, 0.2, 0.15], [0.2, 0.2, 0.15], [0.2, 0.1, 0.15], [0.1, 0.1, 0.15]]


def FacetWithNormal(normal) -> int:
    return int(np.argmax(CUBE.normals @ np.asarray(normal, dtype=float)))


TOP, BOTTOM = FacetWithNormal([0, 0, 1]), FacetWithNormal([0, 0, -1])
SIDES = [FacetWithNormal(n) for n in ([0, 1, 0], [1, 0, 0], [0, -1, 0], [-1, 0, 0])]


def Load(diagrams_dir, name, data=None):
    # The family is one file, diagrams/cube_path.yaml, one scenario per key (data under it).
    return ps.LoadScenario(
        filename=diagrams_dir / "cube_path.yaml",
        scenario_name=name,
        data=None if data is None else f"{{{name}: {data}}}",
    )


def OnPathStart(log, path) -> float:
    """The first time the end-effector is within 1 mm of the path."""
    return float(log.time[np.argmax(metrics.PathDistances(path, log.end_effector) < 1e-3)])


def test_route_from_a_facet_without_a_piece_goes_to_the_nearest_side():
    from polystab_drake.paths import PolylinePath

    path = PolylinePath(CUBE, MERIDIAN)
    controller = NestedPathFollowing(path, 0.05, polytope=CUBE)
    for facet in (TOP, BOTTOM):
        route, way_point = controller.Route(facet)
        # All four sides are one ridge away, at the same route length: ties go to the
        # lowest index.
        assert route == [facet, min(SIDES)]
        np.testing.assert_allclose(way_point, CUBE.ridge_midpoint(facet, min(SIDES)))
    # The command is the point law to the way-point, at rest on the facet's centre.
    Q = CUBE.tangent_bases[TOP]
    state = np.concatenate([Q @ CUBE.facet_centroids[TOP], np.zeros(2)])
    command = controller.CalcCommand(state, PackPolytopeFacet(CUBE, TOP))
    np.testing.assert_allclose(command, 1.0 * Q @ (way_point - CUBE.facet_centroids[TOP]))


def test_routing_from_the_top_reaches_the_meridian(diagrams_dir):
    scenario = Load(diagrams_dir, "cube_path")
    built = ps.BuildPolytopeStabilization(scenario)
    context = built.plant.CreateDefaultContext()
    start_T = np.array([0.16, 0.14, 0.2])  # on the top facet, which carries no path piece
    q0 = SolveArmPositions(
        built.plant, context, built.X_WT.multiply(start_T), 0.0, scenario.initial_positions
    )
    scenario = Load(diagrams_dir, "cube_path", data=f"{{initial_positions: {q0.tolist()}}}")
    log = ps.simulate(scenario, duration=8.0)
    path = log.path
    assert log.facet[0] == TOP
    first_from_top = log.switches[0]
    assert first_from_top[1] == TOP and first_from_top[2] == min(SIDES)
    # The switch happens at the ridge (within epsilon of the ridge mid-point's line).
    k = np.searchsorted(log.time, first_from_top[0])
    ridge = CUBE.ridge_midpoint(TOP, min(SIDES))
    assert np.linalg.norm((log.end_effector[k] - ridge)[[0, 2]]) < 0.011
    distance = metrics.PathDistances(path, log.end_effector)
    print(f"routing: switch at {first_from_top[0]:.2f} s, path at {OnPathStart(log, path):.2f} s")
    away = metrics.AwayFromSwitches(log, 0.5, start=6.0)
    assert np.max(distance[away]) < 1e-3


@pytest.fixture(scope="module")
def runs(diagrams_dir):
    """12 s of each transversal law on the meridian (control period 0.01)."""
    return {
        name: ps.simulate(Load(diagrams_dir, name), duration=12.0)
        for name in ("cube_path", "cube_path_aggressive", "cube_path_lqr")
    }


def test_cube_path_acceptance(runs):
    log = runs["cube_path"]
    path = log.path
    visited = log.facet[np.r_[0, metrics.SwitchIndices(log)]]
    # From the +x facet, at least a full loop in the path's order.
    order = path.facets
    start = order.index(int(visited[0]))
    expected = [order[(start + k) % 4] for k in range(5)]
    assert list(visited[:5]) == expected
    # Away from switches, once on the path (after the first corner), within 1 mm of it.
    on_path = log.switch_times[1]
    away = metrics.AwayFromSwitches(log, 0.5, start=on_path)
    distance = metrics.PathDistances(path, log.end_effector)
    overshoot = metrics.SwitchOvershoots(log)[1:]
    print(
        f"cube_path: on path at {OnPathStart(log, path):.2f} s, max path distance away from "
        f"switches {np.max(distance[away]) * 1e3:.3f} mm, max |xi1| after switches "
        f"{np.max(overshoot) * 1e3:.2f} mm, {log.realtime_rate:.1f}x real time"
    )
    assert np.max(distance[away]) < 0.9e-3
    assert np.max(overshoot) < 0.012


def SwitchNumbers(runs):
    numbers = {}
    for name, log in runs.items():
        late = log.switch_times > 2.5  # corner switches once on the path
        numbers[name] = (
            np.max(metrics.SwitchOvershoots(log)[late]),
            np.max(metrics.SwitchPlaneOvershoots(log)[late]),
            np.max(metrics.SwitchSettlingTimes(log)[late]),
            OnPathStart(log, log.path),
            np.max(np.abs(log.torque)),
        )
        print(
            f"{name}: max |xi1| {numbers[name][0] * 1e3:.2f} mm, through the plane "
            f"{numbers[name][1] * 1e3:.2f} mm, settling {numbers[name][2]:.2f} s, on path at "
            f"{numbers[name][3]:.2f} s, peak torque {numbers[name][4]:.2f} N m"
        )
    return [numbers[k] for k in runs]


def test_aggressive_settles_faster_with_bounded_effort(runs):
    pd, aggressive, _ = SwitchNumbers(runs)
    assert aggressive[3] < 0.5 * pd[3]  # onto the path much faster from off P
    assert aggressive[1] <= pd[1] + 1e-4  # no more overshoot through the plane
    assert aggressive[4] < 2.0 * pd[4]  # effort still bounded


def PredictedPlaneOvershoot(kp, kd, transversal_state, control_period, window):
    """How far xi1 passes through the plane from `transversal_state`, as the transversal loop
    predicts: xi'' = -kp xi - kd xi' held at `control_period` (exact ZOH discretization)."""
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 0.0]])
    transition = expm(A * control_period)
    Phi, Gamma = transition[:2, :2], transition[:2, 2]
    gains = np.array([kp, kd])
    x = np.array(transversal_state, dtype=float)
    side = np.sign(x[0]) if x[0] != 0 else -1.0
    worst = 0.0
    for _ in range(int(round(window / control_period))):
        x = Phi @ x - Gamma * (gains @ x)
        worst = max(worst, -side * x[0])
    return worst


def test_lqr_corner_excursion_and_plane_overshoot(runs, diagrams_dir):
    """Thesis fig. 5.12-5.13: "the LQR approach produces a system with far less overshoot".

    Q = 10 I, R = 1 gives K = (3.16, 4.04), poles -1.06 and -2.98: softer than PD 9 / 6
    (-3, -3). Measured after the corner switches once both are on the path (t > 4.5 s, full
    0.5 s windows, no second switch inside):
    - the tool's excursion from the path at a corner is smaller with the LQR (2.8-3.3 mm
      against 3.5 mm): the soft law lets the point glide on to the new plane, where PD
      brakes it early (the selector switches ~epsilon before the ridge) and cuts deeper
      into the corner. This is the thesis's claim, reproduced;
    - but xi1 passes further through the new plane (1.7-2.0 mm against 0.15 mm) and
      settles in ~2 s against 0.33 s.
    Both are the linear transversal loop: from the state one sample after each switch (the
    hold samples the old facet's torque at the switch), xi'' = -kp xi - kd xi' predicts the
    plane overshoot within 0.1 mm + 5 %.
    """
    pd_log, lqr_log = runs["cube_path"], runs["cube_path_lqr"]
    path = pd_log.path
    excursions, overshoots = {}, {}
    for name, log, gains in (
        ("pd", pd_log, (9.0, 6.0)),
        ("lqr", lqr_log, LqrGains(10.0, 1.0)),
    ):
        h = log.scenario.control_period
        times = log.switch_times
        indices = metrics.SwitchIndices(log)
        complete = (times > 4.5) & (times + 0.5 <= log.time[-1])
        complete &= np.append(np.diff(times) > 0.5, True)  # no second switch in the window
        deviations = metrics.SwitchPathDeviations(log, path)[complete]
        measured = metrics.SwitchPlaneOvershoots(log)[complete]
        predicted = np.array(
            [
                PredictedPlaneOvershoot(*gains, log.transversal_state[k + 1], h, 0.5 - h)
                for k in indices[complete]
            ]
        )
        print(
            f"{name}: corner excursion from the path {np.round(deviations * 1e3, 2)} mm; "
            f"through the plane {np.round(measured * 1e3, 3)} mm, linear loop predicts "
            f"{np.round(predicted * 1e3, 3)} mm"
        )
        assert len(deviations) >= 2
        np.testing.assert_allclose(measured, predicted, rtol=0.05, atol=1e-4)
        excursions[name], overshoots[name] = deviations, measured
    assert np.max(excursions["lqr"]) < np.min(excursions["pd"])
    assert np.min(overshoots["lqr"]) > 5.0 * np.max(overshoots["pd"])


def test_ridge_slowdown_reduces_the_jump_at_switches(runs, diagrams_dir):
    """The speed profile slows to 30 % over the last 3 cm before each ridge: the jump of xi2
    at a switch and the overshoot through the new plane drop; |xi1| at the switch (set by
    epsilon) does not."""
    off = runs["cube_path"]
    scenario = Load(diagrams_dir, "cube_path")
    scenario.tangential.ridge_slowdown = 0.03
    scenario.tangential.ridge_speed_fraction = 0.3
    on = ps.simulate(scenario, duration=12.0)
    jumps, through, peaks = {}, {}, {}
    for name, log in (("off", off), ("on", on)):
        late = log.switch_times > 2.5
        jumps[name] = np.max(np.abs(log.transversal_state[metrics.SwitchIndices(log)[late], 1]))
        through[name] = np.max(metrics.SwitchPlaneOvershoots(log)[late])
        peaks[name] = np.max(metrics.SwitchOvershoots(log)[late])
        path = log.path
        excursion = np.max(metrics.SwitchPathDeviations(log, path)[late])
        print(f"ridge slowdown {name}: corner excursion from the path {excursion * 1e3:.2f} mm")
        print(
            f"ridge slowdown {name}: xi2 jump {jumps[name] * 1e3:.1f} mm/s, through the plane "
            f"{through[name] * 1e3:.2f} mm, max |xi1| {peaks[name] * 1e3:.2f} mm"
        )
    assert jumps["on"] < 0.7 * jumps["off"]  # measured 25.1 vs 48.2 mm/s
    assert through["on"] <= through["off"]


def test_slow_corners_halve_the_corner_excursion(runs, diagrams_dir):
    """cube_path_slow_corners: speed 15 % over the last 3 cm before each ridge and epsilon
    3 mm. The tool's excursion from the path at the corners falls from 3.5 mm to 1.9 mm,
    with no more overshoot through the new plane, and it stays on the path between corners."""
    numbers = {}
    for name, log in (
        ("cube_path", runs["cube_path"]),
        (
            "cube_path_slow_corners",
            ps.simulate(Load(diagrams_dir, "cube_path_slow_corners"), duration=14.0),
        ),
    ):
        path = log.path
        times = log.switch_times
        complete = (times > 4.5) & (times + 0.5 <= log.time[-1])
        excursion = metrics.SwitchPathDeviations(log, path)[complete]
        through = metrics.SwitchPlaneOvershoots(log)[complete]
        away = metrics.AwayFromSwitches(log, 0.5, start=times[1])
        between = np.max(metrics.PathDistances(path, log.end_effector)[away])
        print(
            f"{name}: corner excursion {np.round(excursion * 1e3, 2)} mm, through the plane "
            f"{np.round(through * 1e3, 3)} mm, path distance away from switches "
            f"{between * 1e3:.3f} mm"
        )
        assert len(excursion) >= 3
        numbers[name] = excursion, through, between
    (pd_excursion, pd_through, _), (slow_excursion, slow_through, slow_between) = numbers.values()
    assert np.max(slow_excursion) < 0.6 * np.min(pd_excursion)
    assert np.max(slow_through) <= np.max(pd_through)
    assert slow_between < 1e-3
