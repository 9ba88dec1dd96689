"""Sampled-data control (docs/sampled_data.md): the held torque from the model terms at the
predicted mid-period state makes the sampled loop the designed one; a one-sample computation
delay with its compensation; rest on the surface."""

import dataclasses as dc

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource

import polystab_drake as ps
from polystab_drake.arm import END_EFFECTOR_FRAME, MakeArmPlant
from polystab_drake.scenarios import DampedMotion, ScenarioError, Vertices
from polystab_drake.systems.sampled_data import OnePeriodStatePredictor
from polystab_drake.systems.task_kinematics import CalcTaskKinematics

PERIOD = 0.01
CENTER = np.array([0.15, 0.15, 0.15])
CUBE_PUSHED_ALONG_Y = [0.0, 0.5, 0.0]  # cube_damped's start, pushed along +y


def Load(diagrams_dir, name, **changes):
    return dc.replace(ps.LoadScenario(filename=diagrams_dir / f"{name}.yaml"), **changes)


def HeldLoop(kp, kd, period=PERIOD):
    """x_{k+1} = (Phi - Gamma K) x_k: the double integrator xi'' = -kp xi - kd xi' with the
    command held over each period (eq. (S6))."""
    return np.array([[1.0, period], [0.0, 1.0]]) - np.outer([period**2 / 2, period], [kp, kd])


def HeldLoopRates(kp, kd, period=PERIOD):
    return np.sort(-np.log(np.abs(np.linalg.eigvals(HeldLoop(kp, kd, period)))) / period)


def FittedRates(samples, period=PERIOD):
    """Decay rates (1/s) of the 2 x 2 linear map fitted by least squares to x_{k+1} = A x_k."""
    A = np.linalg.lstsq(samples[:-1], samples[1:], rcond=None)[0].T
    return np.sort(-np.log(np.abs(np.linalg.eigvals(A))) / period)


def TangentialSpeed(log):
    normals = log.polytope.normals[log.facet]
    ydot = log.end_effector_velocity
    return np.linalg.norm(ydot - normals * np.sum(normals * ydot, axis=1, keepdims=True), axis=1)


def LongestStretchDecay(log, start=3.0):
    """The tangential speed's decay rate fitted on the longest single-facet stretch after
    `start` (from 0.5 s after its switch), and the stretch's length."""
    edges = np.concatenate([[0], np.flatnonzero(np.diff(log.facet) != 0) + 1, [len(log.time)]])
    best = None
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        keep = np.arange(a, b)
        keep = keep[log.time[keep] >= max(start, log.time[a] + 0.5)]
        if len(keep) > 1 and (best is None or len(keep) > len(best)):
            best = keep
    speed = TangentialSpeed(log)[best]
    rate = -np.polyfit(log.time[best], np.log(speed), 1)[0]
    return rate, log.time[best[-1]] - log.time[best[0]]


def Prism(sides, axis, radius=0.05, half_length=0.05, phase=0.0):
    angles = phase + 2 * np.pi * np.arange(sides) / sides
    ring = np.column_stack([radius * np.cos(angles), radius * np.sin(angles)])
    return np.array(
        [CENTER + np.insert(p, axis, end) for end in (-half_length, half_length) for p in ring]
    )


def RandomHull(seed, count=14, radius=0.055):
    rng = np.random.default_rng(seed)
    directions = rng.normal(size=(count, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    return CENTER + radius * rng.uniform(0.8, 1.0, (count, 1)) * directions


def OnShape(scenario, points, velocity=(0.4472, 0.2236, 0.0), **changes):
    return dc.replace(
        scenario,
        polytope=Vertices(points=np.asarray(points).tolist()),
        initial_end_effector_velocity=list(velocity),
        **changes,
    )


# -- structure -----------------------------------------------------------------------------
def test_options_are_validated_and_named(diagrams_dir):
    with pytest.raises(ScenarioError, match="computation_delay"):
        ps.LoadScenario(filename=diagrams_dir / "plane_point.yaml", data="computation_delay: 2")
    with pytest.raises(ScenarioError, match="computation_delay"):
        ps.LoadScenario(
            filename=diagrams_dir / "plane_point.yaml",
            data="{computation_delay: 1, control_period: 0.0}",
        )


def test_delay_adds_a_hold_and_its_compensation_a_predictor(diagrams_dir):
    plain = ps.BuildPolytopeStabilization(Load(diagrams_dir, "plane_point"))
    names = {system.get_name() for system in plain.diagram.GetSystems()}
    assert "computation_delay_hold" not in names and "state_predictor" not in names
    assert plain.subsystem("feedback_linearization").sampling_period == PERIOD
    held = ps.BuildPolytopeStabilization(
        Load(diagrams_dir, "plane_point", sampled_data_linearization=False)
    )
    assert held.subsystem("feedback_linearization").sampling_period == 0.0
    delayed = ps.BuildPolytopeStabilization(Load(diagrams_dir, "plane_point", computation_delay=1))
    predictor = delayed.subsystem("state_predictor")
    assert isinstance(predictor, OnePeriodStatePredictor)
    assert delayed.subsystem("computation_delay_hold").num_input_ports() == 1
    uncompensated = ps.BuildPolytopeStabilization(
        Load(diagrams_dir, "plane_point", computation_delay=1, delay_compensation=False)
    )
    names = {system.get_name() for system in uncompensated.diagram.GetSystems()}
    assert "computation_delay_hold" in names and "state_predictor" not in names


def test_predictor_matches_the_plant_under_the_held_torque():
    plant = MakeArmPlant()
    x0 = np.array([0.1, 0.6, 1.8, 0.2, 0.3, -0.5, 0.8, 0.1])
    torque = np.array([0.05, 1.2, 0.4, 0.02])
    predictor = OnePeriodStatePredictor(plant, PERIOD)
    context = predictor.CreateDefaultContext()
    predictor.get_arm_state_input_port().FixValue(context, x0)
    predictor.get_held_torque_input_port().FixValue(context, torque)
    predicted = predictor.get_predicted_arm_state_output_port().Eval(context)

    builder = DiagramBuilder()
    simulated = builder.AddSystem(MakeArmPlant())
    source = builder.AddSystem(ConstantVectorSource(torque))
    builder.Connect(source.get_output_port(), simulated.get_actuation_input_port())
    simulator = Simulator(builder.Build())
    simulator.get_mutable_integrator().set_target_accuracy(1e-12)
    plant_context = simulated.GetMyMutableContextFromRoot(simulator.get_mutable_context())
    simulated.SetPositionsAndVelocities(plant_context, x0)
    simulator.AdvanceTo(PERIOD)
    # One RK4 step of 10 ms: positions to 1e-8 rad, velocities to 2e-6 rad/s (the light
    # wrist's accelerations vary fastest).
    actual = simulated.GetPositionsAndVelocities(plant_context)
    np.testing.assert_allclose(predicted[:4], actual[:4], rtol=0, atol=1e-8)
    np.testing.assert_allclose(predicted[4:], actual[4:], rtol=0, atol=2e-6)


# -- the sampled loop is the designed one --------------------------------------------------
def test_sampled_loop_decays_at_the_held_double_integrators_rates(diagrams_dir):
    """plane_point at 10 ms with the target 3 cm away along the plane: the fitted rates of
    the transversal and both tangential loops are those of the held double integrators
    (2.69 / 3.45 1/s for PD 9 / 6, 0.94 / 1.08 for PD 1 / 2, eq. (S6)), and the samples follow
    the recursion (Phi - Gamma K)^k x_0 to within 0.1 % of the motion."""
    scenario = Load(diagrams_dir, "plane_point")
    target = np.array(scenario.tangential.target) + [0.02, 0.0, 0.02]
    scenario = dc.replace(scenario, tangential=dc.replace(scenario.tangential, target=target))
    log = ps.simulate(scenario, duration=5.0)
    Q = log.polytope.tangent_bases[log.facet[0]]
    error = log.tangential_state - np.concatenate([Q @ target, np.zeros(2)])
    loops = [
        (log.transversal_state, (9.0, 6.0)),
        (error[:, [0, 2]], (1.0, 2.0)),
        (error[:, [1, 3]], (1.0, 2.0)),
    ]
    for samples, gains in loops:
        # The rates of a near-double pole are sensitive (a perturbation e of the map moves
        # them by ~sqrt(e)): 1e-6 on the transversal loop, 0.4 % on the tangential ones.
        np.testing.assert_allclose(FittedRates(samples), HeldLoopRates(*gains), rtol=1e-2)
        expected = [samples[0]]
        for _ in range(len(samples) - 1):
            expected.append(HeldLoop(*gains) @ expected[-1])
        deviation = np.abs(samples[:, 0] - np.array(expected)[:, 0]).max()
        assert deviation < 1e-3 * np.abs(samples[:, 0]).max()


def test_damped_motion_decays_at_the_commanded_rate_at_10_ms(diagrams_dir):
    """The cube pushed along +y (a direction where gravity's lag destabilizes): the tangential
    speed decays at the commanded 0.1 1/s on the facet, where the torque from the model terms at
    the sample lets it grow (measured: -0.52 x the commanded rate)."""
    base = OnShape(
        Load(diagrams_dir, "cube_damped"),
        Prism(4, 2, 0.05 * np.sqrt(2), phase=np.pi / 4),
        CUBE_PUSHED_ALONG_Y,
    )
    damping = base.tangential.damping
    designed = -np.log(1.0 - damping * PERIOD) / PERIOD  # eq. (S6): 0.10005 1/s
    rate, length = LongestStretchDecay(ps.simulate(base, duration=30.0))
    assert length > 10.0 and rate == pytest.approx(designed, rel=0.02)
    lagging = ps.simulate(dc.replace(base, sampled_data_linearization=False), duration=30.0)
    rate, length = LongestStretchDecay(lagging)
    assert length > 10.0 and rate < 0.0  # it grows


SHAPES = {
    "hex_prism_x": Prism(6, 0),
    "tri_prism_x": Prism(3, 0, phase=np.pi / 2),
    "hull_2": RandomHull(2),
    "cube_pushed_along_y": Prism(4, 2, 0.05 * np.sqrt(2), phase=np.pi / 4),
}


@pytest.mark.parametrize("name", sorted(SHAPES))
def test_10_ms_run_ends_as_slow_as_the_continuous_one(diagrams_dir, name):
    velocity = CUBE_PUSHED_ALONG_Y if name == "cube_pushed_along_y" else (0.4472, 0.2236, 0.0)
    base = OnShape(Load(diagrams_dir, "cube_damped"), SHAPES[name], velocity)
    sampled = ps.simulate(base, duration=30.0)
    continuous = ps.simulate(dc.replace(base, control_period=0.0), duration=30.0)
    final, reference = TangentialSpeed(sampled)[-1], TangentialSpeed(continuous)[-1]
    assert final <= 1.25 * reference + 5e-5, (final, reference)


# -- at rest means on the surface ----------------------------------------------------------
@pytest.mark.parametrize("name", ["sphere_damped_1200", "sphere_damped_12000"])
def test_sphere_damped_rests_on_the_surface_after_30_s(diagrams_dir, name):
    log = ps.simulate(Load(diagrams_dir, name), duration=30.0)  # 0.26 / 0.23 mm before
    assert np.linalg.norm(log.end_effector_velocity[-1]) < 1e-5
    assert log.distance_to_surface()[-1] < 20e-6


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(
            name,
            marks=pytest.mark.xfail(
                strict=True,
                reason="comes to rest 0.14 mm past a 90-degree ridge (cap and side of the "
                "prism): the closest point is on the ridge, held by the current facet too, "
                "the state a tangential target just past the ridge holds it in, where "
                "switching would chatter (tests/test_selector.py parked on a ridge)",
            ),
        )
        if name == "hex_prism_x"
        else name
        for name in sorted(SHAPES)
    ],
)
def test_damped_motion_that_stops_rests_on_the_surface(diagrams_dir, name):
    velocity = CUBE_PUSHED_ALONG_Y if name == "cube_pushed_along_y" else (0.4472, 0.2236, 0.0)
    base = OnShape(
        Load(diagrams_dir, "cube_damped"),
        SHAPES[name],
        velocity,
        tangential=DampedMotion(damping=0.5),
    )
    log = ps.simulate(base, duration=30.0)
    assert np.linalg.norm(log.end_effector_velocity[-1]) < 1e-4
    assert log.distance_to_surface()[-1] < 20e-6


# -- computation delay ---------------------------------------------------------------------
def ActualTransversalDistance(log, built):
    """|a y + b| of the fixed facet from the logged arm state (with a delay's compensation
    the linearization's outputs are those of the predicted state)."""
    plant = built.plant
    context = plant.CreateDefaultContext()
    frame = plant.GetFrameByName(END_EFFECTOR_FRAME)
    facet = log.facet[0]
    normal, offset = log.polytope.normals[facet], log.polytope.offsets[facet]
    distances = []
    for q, v in zip(log.q, log.v, strict=True):
        plant.SetPositionsAndVelocities(context, np.concatenate([q, v]))
        kinematics = CalcTaskKinematics(
            plant, context, frame, np.zeros((3, 1)), built.X_WT.inverse()
        )
        distances.append(abs(normal @ kinematics.end_effector + offset))
    return np.array(distances)


def test_one_sample_delay_with_compensation_is_stable_on_the_plane(diagrams_dir):
    scenario = Load(diagrams_dir, "plane_point", computation_delay=1)
    log = ps.simulate(scenario, duration=8.0)
    built = ps.BuildPolytopeStabilization(scenario)
    distance = ActualTransversalDistance(log, built)
    assert distance[log.time >= 5.0].max() < 10e-6
    assert distance[-1] < 1e-6
    assert np.linalg.norm(log.end_effector[-1] - scenario.tangential.target) < 1e-2


# -- the selector's settling step ---------------------------------------------------------
def SettledFacet(polytope, y, current):
    """The facet after one selector update at rest at y with `current` selected."""
    from polystab_drake.systems.selector import NEVER, FacetSelector

    selector = FacetSelector(polytope, period=PERIOD)
    context = selector.CreateDefaultContext()
    context.SetDiscreteState(0, [current, NEVER, 0.0])
    selector.get_end_effector_state_input_port().FixValue(context, np.concatenate([y, [0, 0, 0]]))
    updated = context.Clone()
    selector.CalcForcedUnrestrictedUpdate(context, updated.get_mutable_state())
    return selector.GetSelectedFacet(updated)


def test_at_rest_past_an_obtuse_ridge_the_selector_moves_to_the_closest_facet():
    """On a hexagonal prism's side (neighbouring sides at 120 degrees) a point at rest on one
    side's plane 0.3 mm past the ridge is off the surface; the facet holding the closest
    point is the neighbour, and the selector moves there (the hysteresis alone kept it)."""
    prism = ps.Polytope.from_vertices(Prism(6, 2))
    side = int(np.argmax(prism.normals @ [np.cos(np.pi / 6), np.sin(np.pi / 6), 0.0]))
    neighbour = int(np.argmax(prism.normals @ [0.0, 1.0, 0.0]))
    assert prism.normals[side] @ prism.normals[neighbour] == pytest.approx(0.5)
    ridge = prism.vertices[prism.ridge(side, neighbour)]
    along = np.cross(prism.normals[side], [0.0, 0.0, 1.0])
    along *= np.sign(along @ (prism.facet_centroids[neighbour] - prism.facet_centroids[side]))
    y = np.mean(ridge, axis=0) + 3e-4 * along  # on the side's plane, past the ridge
    assert abs(prism.normals[side] @ y + prism.offsets[side]) < 1e-12
    assert prism.distance_to_surface(y) > 1e-4
    assert SettledFacet(prism, y, side) == neighbour


def test_at_rest_past_a_right_angle_ridge_the_selector_keeps_its_facet():
    """On the cube the closest point of a point just past the top's +x ridge is on the ridge,
    held by the top too: the selector keeps the top (a target there must not chatter)."""
    cube = ps.Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2])
    top = int(np.argmax(cube.normals @ [0.0, 0.0, 1.0]))
    assert SettledFacet(cube, np.array([0.2005, 0.15, 0.2]), top) == top
