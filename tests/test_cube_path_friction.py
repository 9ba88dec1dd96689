"""Path following around the cube's meridian with joint friction (thesis section 5.3.2,
figures 5.24-5.27): cube_path_friction.yaml's two scenarios, from off the cube (onto the
surface, across facets) and from rest on the meridian (a full loop), with the robust
transversal and nested laws; and the same loop without the robust terms. Runs are shortened
(8 s off, 14.5 s on, 6 s nominal); the full-duration numbers are in the scenario file."""

import numpy as np
import pytest
from conftest import DIAGRAMS

from polystab_drake import metrics
from polystab_drake.scenarios import LoadScenario
from polystab_drake.simulation import simulate

SCENARIO_FILE = DIAGRAMS / "cube_path_friction.yaml"
MERIDIAN = "[[0.1, 0.2, 0.15], [0.2, 0.2, 0.15], [0.2, 0.1, 0.15], [0.1, 0.1, 0.15]]"
# The same scenario without the robust terms: transversal PD, nested PD, no speed integral.
NOMINAL = (
    "{{{name}: {{transversal: !PD {{kp: 108.0, kd: 18.0}}, tangential: !PathFollowing "
    "{{path: !Polyline {{way_points: " + MERIDIAN + "}}, speed: 0.025, kp: 27.0, kd: 9.0, "
    "kd_speed: 6.0}}}}}}"
)


def _Run(key, duration, nominal=False):
    name = f"cube_path_friction_{key}"
    data = NOMINAL.format(name=name) if nominal else None
    scenario = LoadScenario(filename=SCENARIO_FILE, scenario_name=name, data=data)
    return simulate(scenario, duration=duration)


def _Numbers(log, start):
    """Distances to the surface and to the path away from switches (outside 0.5 s after each
    switch, from `start`), overshoots at switches, peak torques, saturation."""
    path = log.path
    away = metrics.AwayFromSwitches(log, 0.5, start=start)
    surface = log.distance_to_surface()[away]
    path_distance = metrics.PathDistances(path, log.end_effector)[away]
    numbers = dict(
        visited=[int(f) for f in log.facet[np.r_[0, metrics.SwitchIndices(log)]]],
        order=list(path.facets),
        surface=float(np.max(surface)),
        path=float(np.max(path_distance)),
        overshoot=float(np.max(metrics.SwitchOvershoots(log))),
        through=float(np.max(metrics.SwitchPlaneOvershoots(log))),
        torque=np.max(np.abs(log.torque), axis=0),
        saturated=log.saturated_time,
    )
    print(
        f"{log.scenario.name}: visited {numbers['visited']}, away from switches surface "
        f"{numbers['surface'] * 1e3:.3f} mm, path {numbers['path'] * 1e3:.3f} mm; max |xi1| "
        f"after switches {numbers['overshoot'] * 1e3:.2f} mm (through the plane "
        f"{numbers['through'] * 1e3:.2f} mm); peak |torque| {np.round(numbers['torque'], 2)} "
        f"N m, saturated {numbers['saturated']:.2f} s; {log.realtime_rate:.2f}x real time"
    )
    return numbers


def _InPathOrder(visited, order, count):
    start = order.index(visited[0])
    return visited[:count] == [order[(start + k) % len(order)] for k in range(count)]


@pytest.fixture(scope="module")
def on_cube():
    return _Run("on", 14.5)


def test_from_on_the_cube_a_full_meridian_loop(on_cube):
    numbers = _Numbers(on_cube, start=0.0)
    # Four side facets in the path's order and back to the first: a full loop.
    assert len(numbers["visited"]) >= 5
    assert _InPathOrder(numbers["visited"], numbers["order"], 5)
    # Measured (14.5 s; 20 s in the file): 1.17 mm from the surface, 1.17 mm from the path.
    assert numbers["surface"] < 1.6e-3
    assert numbers["path"] < 2.0e-3
    assert numbers["saturated"] == 0.0
    limits = np.array([40.0, 40.0, 15.0, 5.0])
    assert np.all(numbers["torque"] < 0.25 * limits)


def test_from_off_the_cube_reaches_the_surface_and_crosses_two_facets():
    log = _Run("off", 8.0)
    distance = log.distance_to_surface()
    reached = float(log.time[np.argmax(distance < 2e-3)])
    first_switch = float(log.switch_times[0])
    print(f"off: within 2 mm of the surface at {reached:.2f} s, first switch {first_switch:.2f} s")
    numbers = _Numbers(log, start=first_switch)
    assert reached < 1.0
    # From the +x facet across (at least) the -y and -x facets, in the path's order.
    assert len(numbers["visited"]) >= 3
    assert _InPathOrder(numbers["visited"], numbers["order"], 3)
    assert numbers["surface"] < 1.6e-3
    assert numbers["saturated"] == 0.0
