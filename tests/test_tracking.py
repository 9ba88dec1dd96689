"""Exosystem tracking across the facets of a polytope (section 4.3.1 extended; cube_tracking).

The cross-facet law against its formula, its equivalence on one facet with thm. 4.3.1's
regulator solution (ExosystemTracking), and the cube_tracking acceptance numbers.
"""

import dataclasses as dc

import numpy as np
import pytest
from scipy.optimize import curve_fit

import polystab_drake as ps
from polystab_drake.geometry import Polytope
from polystab_drake.scenarios import SimulatorSettings
from polystab_drake.systems.facet_signal import PackPolytopeFacet
from polystab_drake.systems.tracking import (
    ExosystemTracking,
    StraightLineExosystem,
    SurfaceExosystemTracking,
    SurfaceReference,
    SurfaceReferenceError,
)

CUBE = Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2])
WAY_POINTS = [[0.12, 0.15, 0.2], [0.2, 0.15, 0.2], [0.2, 0.2, 0.15]]


def Command(system, facet, tau, eta):
    context = system.CreateDefaultContext()
    context.SetTime(tau)
    system.get_facet_input_port().FixValue(context, PackPolytopeFacet(CUBE, facet))
    system.get_tangential_state_input_port().FixValue(context, eta)
    return (
        system.get_tangential_command_output_port().Eval(context),
        system.get_tracking_error_output_port().Eval(context),
    )


def test_reference_follows_the_polyline():
    reference = SurfaceReference(WAY_POINTS, 0.02, CUBE)
    assert [len(f) for f in reference.segment_facets] == [1, 1]
    np.testing.assert_allclose(reference.switch_times[1], 4.0)
    r, rdot, rddot = reference.Evaluate(5.0)
    np.testing.assert_allclose(r, [0.2, 0.15 + 0.02 / np.sqrt(2), 0.2 - 0.02 / np.sqrt(2)])
    np.testing.assert_allclose(rdot, 0.02 / np.sqrt(2) * np.array([0.0, 1.0, -1.0]))
    np.testing.assert_allclose(rddot, 0.0)
    np.testing.assert_allclose(reference.Evaluate(100.0)[1], 0.0)
    with pytest.raises(SurfaceReferenceError, match="no facet"):
        SurfaceReference([[0.12, 0.15, 0.2], [0.2, 0.2, 0.15]], 0.02, CUBE)
    with pytest.raises(SurfaceReferenceError, match="outside"):
        SurfaceReference([[0.12, 0.15, 0.3], [0.2, 0.15, 0.2]], 0.02, CUBE)


@pytest.mark.parametrize("facet", range(6))
def test_cross_facet_law_matches_formula(facet):
    system = SurfaceExosystemTracking(SurfaceReference(WAY_POINTS, 0.02, CUBE), [-10.0] * 4)
    np.testing.assert_allclose(system.closed_loop_poles, -10.0, atol=1e-6)
    eta = np.array([0.13, 0.16, 0.004, -0.003])
    for tau in (1.0, 5.0):
        r, rdot, _ = system.reference.Evaluate(tau)
        Q = CUBE.tangent_bases[facet]
        expected = -100.0 * (eta[:2] - Q @ r) - 20.0 * (eta[2:] - Q @ rdot)
        command, error = Command(system, facet, tau, eta)
        np.testing.assert_allclose(command, expected, atol=1e-12)
        np.testing.assert_allclose(error, np.concatenate([Q @ r, Q @ rdot]) - eta, atol=1e-15)


def test_single_plane_equivalence_with_the_regulator_solution():
    """On one facet the cross-facet law is thm. 4.3.1's v = F1 w1 + (U - F1 X) w2 with the
    facet's straight-line exosystem w2 = (Q r, Q rdot), (X, U) = (I, 0)."""
    top = int(np.argmax(CUBE.normals[:, 2]))
    Q = CUBE.tangent_bases[top]
    start, velocity = np.array([0.12, 0.15, 0.2]), np.array([0.012, -0.016, 0.0])
    line = SurfaceReference([start, start + 2.0 * velocity], np.linalg.norm(velocity), CUBE)
    surface = SurfaceExosystemTracking(line, [-10.0, -8.0, -10.0, -8.0])
    A2, D1, D2 = StraightLineExosystem()
    w2_0 = np.concatenate([Q @ start, Q @ velocity])
    plane = ExosystemTracking(A2, w2_0, D1, D2, [-10.0, -8.0, -10.0, -8.0])
    np.testing.assert_allclose(plane.X, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(plane.U, 0.0, atol=1e-12)
    np.testing.assert_allclose(surface.F1, plane.F1)
    rng = np.random.default_rng(0)
    for tau in (0.0, 0.8, 1.6):
        eta = np.concatenate([Q @ start, np.zeros(2)]) + 0.01 * rng.standard_normal(4)
        w2 = w2_0 + tau * A2 @ w2_0  # exp(A2 tau) w2_0 (A2 nilpotent)
        command, _ = Command(surface, top, tau, eta)
        np.testing.assert_allclose(command, plane.F1 @ eta + plane.F2 @ w2, atol=1e-12)


@pytest.fixture(scope="module")
def cube_tracking_run(diagrams_dir):
    scenario = ps.LoadScenario(filename=diagrams_dir / "cube_tracking.yaml")
    built = ps.BuildPolytopeStabilization(scenario)
    reference = built.subsystem("tangential_controller").reference
    log = ps.simulate(scenario)
    return scenario, reference, log


def test_cube_tracking_acceptance(cube_tracking_run):
    scenario, reference, log = cube_tracking_run
    error = np.linalg.norm(log.end_effector - reference.Positions(log.time), axis=1)
    # The facets, in the reference's order, one switch per ridge.
    visited = [int(log.facet[0])] + [to for _, _, to in log.switches]
    expected = [facets[0] for facets in reference.segment_facets]
    assert visited == expected
    after_switches = [
        np.max(error[(log.time >= t) & (log.time < t + 0.5)]) for t in log.switch_times
    ]
    print(f"cube_tracking: switches at {np.round(log.switch_times, 3).tolist()} s")
    print(f"cube_tracking: max |y - r| from 3 s {np.max(error[log.time >= 3.0]) * 1e3:.4f} mm")
    print(f"cube_tracking: within 0.5 s after each switch {np.round(after_switches, 7)} m")
    # Below 0.1 mm once the 2 cm approach has decayed, at the 10 ms hold, and straight
    # through the switches (measured 0.035 mm).
    assert np.max(error[log.time >= 3.0]) < 1e-4
    assert max(after_switches) < 1e-4
    assert log.saturated_time == 0.0

    # Decay rate from the 2 cm start: e = e0 (1 + rate t) exp(-rate t) along the normal.
    normal = log.polytope.normals[log.facet[0]]
    normal_error = (log.end_effector - reference.Positions(log.time)) @ normal
    fit = log.time < 1.5

    def Model(t, rate, a):
        return a * (1.0 + rate * t) * np.exp(-rate * t)

    (rate, _), _ = curve_fit(Model, log.time[fit], normal_error[fit], p0=[8.0, 0.02])
    print(f"cube_tracking: fitted decay rate {rate:.3f} 1/s")
    assert rate == pytest.approx(10.0, rel=0.1)


def test_tracking_error_is_linear_through_switches(diagrams_dir):
    """Continuous control, poles -10 on all three axes, reference rest to rest: the task-frame
    error y - r obeys e'' = -100 e - 20 e' on every facet, so its closed form from the start
    holds through the switches, to integrator accuracy."""
    scenario = ps.LoadScenario(filename=diagrams_dir / "cube_tracking.yaml")
    scenario = dc.replace(
        scenario,
        control_period=0.0,
        log_period=0.01,
        simulator=SimulatorSettings(
            integration_scheme="runge_kutta5", accuracy=1e-10, max_step_size=0.01
        ),
    )
    log = ps.simulate(scenario, duration=5.0)
    assert len(log.switches) >= 1 and log.switch_times[0] < 4.0
    reference = SurfaceReference(
        scenario.tangential.way_points, scenario.tangential.speed, rest_at_way_points=True
    )
    error = log.end_effector - reference.Positions(log.time)
    t = log.time[:, None]
    closed_form = error[0] * (1.0 + 10.0 * t) * np.exp(-10.0 * t)  # e'(0) = 0: both at rest
    deviation = np.max(np.abs(error - closed_form))
    print(
        f"tracking through {len(log.switches)} switches: max |e - closed form| {deviation:.2e} m"
    )
    assert deviation < 1e-8  # measured 7.8e-11


@pytest.mark.parametrize("transversal_reference", [False, True])
def test_transversal_reference_removes_the_pull_at_switches(diagrams_dir, transversal_reference):
    """At constant speed the selector switches ~epsilon / speed = 0.5 s before the reference
    reaches the ridge. Regulating xi1 -> 0 pulls the end-effector onto the new plane ahead of
    the reference; regulating to the reference's normal part does not. (After the ridge,
    the velocity jump of a constant-speed reference costs both about the same.)"""
    scenario = ps.LoadScenario(filename=diagrams_dir / "cube_tracking.yaml")
    scenario.tangential.rest_at_way_points = False
    scenario.tangential.transversal_reference = transversal_reference
    log = ps.simulate(scenario, duration=4.0)
    reference = SurfaceReference(scenario.tangential.way_points, scenario.tangential.speed)
    error = np.linalg.norm(log.end_effector - reference.Positions(log.time), axis=1)
    switch = log.switch_times[0]
    before_ridge = (log.time >= switch) & (log.time <= reference.switch_times[1])
    peak = np.max(error[before_ridge])
    print(f"transversal_reference {transversal_reference}: switch at {switch:.2f} s, max |y - r|")
    print(f"  between the switch and the ridge {peak * 1e3:.3f} mm")
    if transversal_reference:
        assert peak < 1e-4
    else:
        assert peak > 1e-3  # measured 2.68 mm, against 0.027 mm


def test_rest_to_rest_reference_is_smooth():
    reference = SurfaceReference(WAY_POINTS, 0.02, CUBE, rest_at_way_points=True)
    constant = SurfaceReference(WAY_POINTS, 0.02, CUBE)
    np.testing.assert_allclose(reference.switch_times, constant.switch_times)
    for k, t in enumerate(reference.switch_times):
        r, rdot, rddot = reference.Evaluate(t)
        np.testing.assert_allclose(r, reference.way_points[k], atol=1e-15)
        np.testing.assert_allclose(rdot, 0.0, atol=1e-15)
        np.testing.assert_allclose(rddot, 0.0, atol=1e-15)
    # rdot and rddot are the derivatives of r (central differences), peak speed 1.875 v.
    h = 1e-5
    times = np.linspace(0.01, reference.duration - 0.01, 97)
    for t in times:
        r_minus, rdot_minus, _ = reference.Evaluate(t - h)
        r_plus, rdot_plus, _ = reference.Evaluate(t + h)
        _, rdot, rddot = reference.Evaluate(t)
        np.testing.assert_allclose((r_plus - r_minus) / (2 * h), rdot, atol=1e-9)
        np.testing.assert_allclose((rdot_plus - rdot_minus) / (2 * h), rddot, atol=1e-8)
    speeds = [np.linalg.norm(reference.Evaluate(t)[1]) for t in np.linspace(0, 4, 4001)]
    assert max(speeds) == pytest.approx(1.875 * 0.02, rel=1e-6)


@pytest.mark.parametrize("facet", range(6))
def test_transversal_reference_ports(facet):
    reference = SurfaceReference(WAY_POINTS, 0.02, CUBE, rest_at_way_points=True)
    system = SurfaceExosystemTracking(reference, [-10.0] * 4)
    context = system.CreateDefaultContext()
    context.SetTime(1.3)
    system.get_facet_input_port().FixValue(context, PackPolytopeFacet(CUBE, facet))
    xi = np.array([0.004, -0.002])
    system.get_transversal_state_input_port().FixValue(context, xi)
    r, rdot, rddot = reference.Evaluate(1.3)
    a, b = CUBE.normals[facet], CUBE.offsets[facet]
    np.testing.assert_allclose(
        system.get_transversal_error_output_port().Eval(context),
        [xi[0] - (a @ r + b), xi[1] - a @ rdot],
        atol=1e-15,
    )
    np.testing.assert_allclose(
        system.get_transversal_feedforward_output_port().Eval(context), [a @ rddot], atol=1e-15
    )


def test_plot_shows_the_tracking_error(cube_tracking_run, diagrams_dir, tmp_path):
    from polystab_drake.plotting import CalcTrackingError, PlotRun

    _, reference, log = cube_tracking_run
    np.testing.assert_allclose(
        CalcTrackingError(log),
        np.linalg.norm(log.end_effector - reference.Positions(log.time), axis=1),
        atol=1e-15,
    )
    # On one plane: the tangential error, from the logged eta1 = Q y against Q r(t).
    plane = ps.simulate(
        ps.LoadScenario(filename=diagrams_dir / "plane_tracking.yaml"), duration=1.0
    )
    config = plane.scenario.tangential
    Q = plane.polytope.tangent_bases[plane.facet[0]]
    r = np.asarray(config.start) + np.outer(plane.time, config.velocity)
    expected = np.linalg.norm(plane.tangential_state[:, :2] - r @ Q.T, axis=1)
    np.testing.assert_allclose(CalcTrackingError(plane), expected, atol=1e-12)
    assert expected[0] > 1e-3 and expected[-1] < 1e-4  # decays (poles -10)
    figure = PlotRun(log, tmp_path / "cube_tracking.png")
    assert (tmp_path / "cube_tracking.png").stat().st_size > 10_000
    assert figure.axes[3].get_ylabel() == r"$|y - r|$ [mm]"
    # Every panel has one dashed line per facet switch, at its time (one collection each).
    for ax in figure.axes[:4]:
        (lines,) = [c for c in ax.collections if c.get_linestyle()[0][1] is not None]
        times = [segment[0, 0] for segment in lines.get_segments()]
        assert times == [t for t, _, _ in log.switches] and len(times) == 2
