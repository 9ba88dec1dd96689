"""The tool as a payload and the joint-space disturbance observer (docs/observer.md): structure,
exactness with a perfect model, a tool the controller does not know, facet switches, and the
schema's checks."""

import dataclasses as dc

import numpy as np
import pytest
from test_arms import needs_arms
from test_feedback_linearization import CriticallyDampedSolution

import polystab_drake as ps
from polystab_drake.factory import BuildPolytopeStabilization
from polystab_drake.scenarios import (
    DisturbanceObserver,
    Payload,
    ScenarioError,
    SimulatorSettings,
    Uncertainty,
)
from polystab_drake.scenarios.validation import ValidateScenario
from polystab_drake.scenarios.validation_beyond import ObserverBandwidthLimit
from polystab_drake.systems.disturbance_observer import (
    JointDisturbanceObserver,
    SampledChannelLoop,
)

OBSERVER = DisturbanceObserver(bandwidth=20.0)
PAYLOAD_FILE = "panda_cube_top_payload.yaml"


@pytest.fixture(scope="module")
def plane_point(diagrams_dir):
    return ps.LoadScenario(filename=diagrams_dir / "plane_point.yaml")


def SteadyDistance(log, window=1.0):
    """max |xi1| over the last `window` seconds (the fixed facet's distance)."""
    late = log.time >= log.time[-1] - window
    return float(np.max(np.abs(log.transversal_state[late, 0])))


def test_observer_ports_and_state(plane_point):
    built = BuildPolytopeStabilization(dc.replace(plane_point, disturbance_observer=OBSERVER))
    observer = built.subsystem("disturbance_observer")
    assert isinstance(observer, JointDisturbanceObserver)
    inputs = [observer.get_input_port(i).get_name() for i in range(observer.num_input_ports())]
    outputs = [observer.get_output_port(i).get_name() for i in range(observer.num_output_ports())]
    assert inputs == ["arm_state", "commanded_torque", "applied_torque"]
    assert outputs == ["torque", "disturbance_estimate", "sample_estimate"]
    context = observer.CreateDefaultContext()
    # sampled: [previous arm state (8), estimate (4), started]
    assert context.get_discrete_state_vector().size() == 13
    assert context.num_continuous_states() == 0
    assert "disturbance_estimate" in built.signals
    assert not observer.HasDirectFeedthrough(
        observer.get_applied_torque_input_port().get_index(),
        observer.get_disturbance_estimate_output_port().get_index(),
    )
    continuous = BuildPolytopeStabilization(
        dc.replace(plane_point, control_period=0.0, disturbance_observer=OBSERVER)
    ).subsystem("disturbance_observer")
    assert continuous.CreateDefaultContext().num_continuous_states() == 8  # (z, estimate)


def test_without_observer_or_payload_the_diagram_is_unchanged(plane_point):
    names = {
        built.diagram.GetSystems()[k].get_name()
        for built in [BuildPolytopeStabilization(plane_point)]
        for k in range(len(built.diagram.GetSystems()))
    }
    assert "disturbance_observer" not in names


def test_continuous_control_with_observer_keeps_the_closed_form(plane_point):
    """Perfect model: the estimate stays zero and xi1 follows xi'' = -9 xi - 6 xi' to 1e-6 m."""
    scenario = dc.replace(
        plane_point,
        control_period=0.0,
        log_period=0.01,
        disturbance_observer=OBSERVER,
        simulator=SimulatorSettings(
            integration_scheme="runge_kutta5", accuracy=1e-12, max_step_size=0.01
        ),
    )
    log = ps.simulate(scenario, duration=5.0)
    xi1 = log.transversal_state[:, 0]
    expected = CriticallyDampedSolution(xi1[0], log.transversal_state[0, 1], 3.0, log.time)
    assert np.max(np.abs(xi1 - expected)) < 1e-6
    assert np.max(np.abs(log.signals["disturbance_estimate"])) < 1e-6


def test_sampled_observer_moves_plane_point_by_less_than_a_micrometre(plane_point):
    plain = ps.simulate(plane_point, duration=5.0)
    observed = ps.simulate(dc.replace(plane_point, disturbance_observer=OBSERVER), duration=5.0)
    moved = np.max(np.linalg.norm(observed.end_effector - plain.end_effector, axis=1))
    assert moved < 1e-6


def test_with_a_computation_delay_the_prediction_holds_the_estimate(plane_point):
    """plane_point at 10 ms with link masses +-20 % off and a one-period computation delay
    compensated: the state predictor's model includes the observer's estimate, so the point
    comes to its target as without the delay (8 um off at 10 s, 46 um without the delay;
    with the estimate left out of the prediction, which then read the observer's correction
    as a deceleration, it ended 47 mm off)."""
    scenario = dc.replace(
        plane_point,
        uncertainty=Uncertainty(mass=[0.2, -0.2, 0.2, -0.2]),
        disturbance_observer=OBSERVER,
    )
    delayed = BuildPolytopeStabilization(dc.replace(scenario, computation_delay=1))
    predictor = delayed.subsystem("state_predictor")
    assert predictor.get_disturbance_estimate_input_port() is not None
    for delay in (0, 1):
        log = ps.simulate(dc.replace(scenario, computation_delay=delay))
        Q = log.polytope.tangent_bases[int(log.facet[-1])]
        target = Q @ np.asarray(plane_point.tangential.target, dtype=float)
        assert np.linalg.norm(log.tangential_state[-1, :2] - target) < 1e-4
        assert SteadyDistance(log) < 1e-9


def test_facet_switches_do_not_kick_the_estimate(diagrams_dir):
    """cube_path at 10 ms, perfect model: across the switches the joint-space estimate
    changes no more than anywhere else (the residual does not see the facet)."""
    scenario = ps.LoadScenario(filename=diagrams_dir / "cube_path.yaml")
    log = ps.simulate(dc.replace(scenario, disturbance_observer=OBSERVER))
    switches = np.flatnonzero(np.diff(log.facet) != 0) + 1
    assert len(switches) >= 4
    estimate = log.signals["disturbance_estimate"]
    steps = np.max(np.abs(np.diff(estimate, axis=0)), axis=1)
    near = np.zeros(len(steps), dtype=bool)
    for k in switches:
        near[max(0, k - 3) : k + 2] = True
    assert np.max(np.abs(estimate)) < 1e-4  # N m: the model is exact
    assert steps[near].max() <= 1.5 * steps[~near].max()


def test_known_payload_is_in_both_models(plane_point):
    scenario = dc.replace(plane_point, payload=Payload(mass=0.5, center_of_mass=[0, 0, 0.02]))
    built = BuildPolytopeStabilization(scenario)
    bare = BuildPolytopeStabilization(plane_point)
    for plant, bare_plant in ((built.plant, bare.plant), (built.model, bare.model)):
        mass = plant.CalcTotalMass(plant.CreateDefaultContext())
        bare_mass = bare_plant.CalcTotalMass(bare_plant.CreateDefaultContext())
        assert mass - bare_mass == pytest.approx(0.5, abs=1e-12)
    assert built.model is built.plant  # a known tool: the controller's model is exact
    unknown = BuildPolytopeStabilization(
        dc.replace(scenario, uncertainty=Uncertainty(payload_mass=1.0))
    )
    plant, model = unknown.plant, unknown.model
    difference = plant.CalcTotalMass(plant.CreateDefaultContext()) - model.CalcTotalMass(
        model.CreateDefaultContext()
    )
    assert difference == pytest.approx(1.0, abs=1e-12)


@needs_arms
def test_unknown_tool_on_the_panda_top_facet(diagrams_dir):
    """A 1 kg tool 5 cm beyond the flange that the controller does not know, 10 ms: the
    observer rests <= 0.05 mm from the facet; without it the tool's weight pulls it > 10 mm
    off; a known tool (`payload`) needs no observer."""
    path = diagrams_dir / PAYLOAD_FILE
    observed = ps.simulate(ps.LoadScenario(filename=path, scenario_name="panda_cube_top_payload"))
    blind_scenario = ps.LoadScenario(
        filename=path, scenario_name="panda_cube_top_payload_no_observer"
    )
    blind = ps.simulate(blind_scenario)
    assert SteadyDistance(observed) <= 5e-5
    assert SteadyDistance(blind) > 1e-2
    known = dc.replace(
        blind_scenario,
        payload=Payload(mass=1.0, center_of_mass=[0.0, 0.0, 0.05]),
        uncertainty=None,
    )
    assert SteadyDistance(ps.simulate(known)) <= 5e-5


@pytest.mark.parametrize(
    ("changes", "key"),
    [
        ({"disturbance_observer": DisturbanceObserver(bandwidth=-1.0)}, "bandwidth"),
        ({"disturbance_observer": DisturbanceObserver(bandwidth=0.0)}, "bandwidth"),
        ({"disturbance_observer": DisturbanceObserver(bandwidth=400.0)}, "Nyquist"),
        ({"payload": Payload(mass=-0.1)}, "payload.mass"),
        ({"payload": Payload(mass=1.0, inertia=[1e-3, 1e-3, -1e-3, 0, 0, 0])}, "positive"),
        ({"payload": Payload(mass=1.0, inertia=[1e-3, 1e-3, 3e-3, 0, 0, 0])}, "triangle"),
        ({"payload": Payload(mass=1.0, center_of_mass=[0.0, 0.0])}, "center_of_mass"),
        ({"uncertainty": Uncertainty(payload_mass=-1.0)}, "uncertainty.payload_mass"),
    ],
)
def test_bad_values_are_scenario_errors(plane_point, changes, key):
    with pytest.raises(ScenarioError, match=key):
        ValidateScenario(dc.replace(plane_point, **changes))


def test_bandwidth_limit_is_the_nyquist_rate():
    assert ObserverBandwidthLimit(0.01) == pytest.approx(np.pi / 0.01)
    assert ObserverBandwidthLimit(0.001) == pytest.approx(np.pi / 0.001)
    assert ObserverBandwidthLimit(0.0) == np.inf


def test_payload_file_loads_with_its_variants(diagrams_dir):
    path = diagrams_dir / PAYLOAD_FILE
    with_observer = ps.LoadScenario(filename=path, scenario_name="panda_cube_top_payload")
    without = ps.LoadScenario(filename=path, scenario_name="panda_cube_top_payload_no_observer")
    assert with_observer.disturbance_observer == OBSERVER
    assert without.disturbance_observer is None
    assert with_observer.uncertainty.payload_mass == without.uncertainty.payload_mass == 1.0


def SpectralRadius(bandwidth, period, plant_gain=1.0, delay=0):
    A, _ = SampledChannelLoop(bandwidth, period, 9.0, 6.0, plant_gain, delay)
    return np.max(np.abs(np.linalg.eigvals(A)))


@pytest.mark.parametrize("period", [0.01, 0.001])
def test_sampled_channel_loop_is_stable_below_the_limit(period):
    """docs/observer.md (O4): exact or +-20 % model, with or without the delay, stable for
    every bandwidth below pi / T; a model 2x the arm loses stability below 2 pi / T."""
    limit = ObserverBandwidthLimit(period)
    for bandwidth in np.linspace(1.0, 0.999 * limit, 40):
        for gain in (1 / 1.2, 1.0, 1 / 0.8):
            for delay in (0, 1):
                assert SpectralRadius(bandwidth, period, gain, delay) < 1.0
    assert SpectralRadius(2.0 * limit, period, plant_gain=2.0) > 1.0
    # the observer's pole is exp(-w T), separate from the PD's held poles
    eigenvalues = np.linalg.eigvals(SampledChannelLoop(20.0, period, 9.0, 6.0)[0])
    assert np.min(np.abs(eigenvalues - np.exp(-20.0 * period))) < 1e-9


def test_plot_run_has_the_estimate_panel(plane_point):
    from polystab_drake.plotting import PlotRun

    log = ps.simulate(dc.replace(plane_point, disturbance_observer=OBSERVER), duration=0.2)
    figure = PlotRun(log)
    labels = [axis.get_ylabel() for axis in figure.axes]
    assert "disturbance\nestimate [N m]" in labels


def test_sweep_draws_the_tool_in_its_ranges(diagrams_dir):
    """Study b's draws: the tool's mass uniform in [0, 1] kg, its centre of mass in the 5 cm
    ball; the link masses drawn as without a tool (the tool is drawn after them)."""
    sweep = ps.LoadSweep(filename=diagrams_dir / "sweeps" / "observer_panda_cube_path.yaml")
    runs = [run for run in sweep.runs if run.grid["variant"] == "observer"]
    masses = np.array([run.scenario.uncertainty.payload_mass for run in runs])
    radii = [np.linalg.norm(run.scenario.uncertainty.payload_center_of_mass) for run in runs]
    assert len(runs) == 200 and 0.0 <= masses.min() and masses.max() <= 1.0
    assert masses.std() == pytest.approx(1 / np.sqrt(12), rel=0.15)
    assert max(radii) <= 0.05 and np.median(radii) == pytest.approx(0.05 * 0.5 ** (1 / 3), rel=0.1)
    pd_runs = [run for run in sweep.runs if run.grid["variant"] == "thesis_pd"]
    assert pd_runs[3].scenario.uncertainty == runs[3].scenario.uncertainty  # paired draws
