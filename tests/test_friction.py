"""LuGre joint friction: structure first, then the numbers the physics predicts."""

import math

import numpy as np
import pytest
from pydrake.common.yaml import yaml_load_typed
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import (
    ConstantVectorSource,
    Demultiplexer,
    Gain,
    Multiplexer,
    Sine,
)

import polystab_drake.systems.friction as friction

# Four joints that exercise every branch: the defaults (thesis exponent 1), the classic
# exponent 2, a stiffer joint with more viscous friction, and Fs = Fc (no Stribeck dip).
JOINTS = [
    friction.LuGreParameters(),
    friction.LuGreParameters(stribeck_exponent=2.0, stribeck_velocity=0.08),
    friction.LuGreParameters(stiffness=5.0e3, damping=2.0, viscous=0.2, coulomb=0.8, stiction=1.1),
    friction.LuGreParameters(coulomb=0.4, stiction=0.4, damping=0.0),
]


def stribeck(p, v):
    """eq. (3.22), written out independently of the module under test."""
    return p.coulomb + (p.stiction - p.coulomb) * math.exp(
        -((abs(v) / p.stribeck_velocity) ** p.stribeck_exponent)
    )


def bristle_rate(p, z, v):
    """eq. (3.20)."""
    return v - p.stiffness * abs(v) * z / stribeck(p, v)


def friction_torque(p, z, v):
    """eq. (3.21) as corrected in docs/thesis_corrections.md: sigma0 z + sigma1 zdot + sigma2 v."""
    return p.stiffness * z + p.damping * bristle_rate(p, z, v) + p.viscous * v


@pytest.fixture
def lugre():
    return friction.LuGreFriction(JOINTS)


def fixed_context(system, deflection, velocity, commanded):
    context = system.CreateDefaultContext()
    context.SetContinuousState(deflection)
    system.get_joint_velocities_input_port().FixValue(context, velocity)
    system.get_commanded_torque_input_port().FixValue(context, commanded)
    return context


# --- structure -------------------------------------------------------------------------------


def test_structure(lugre):
    n = len(JOINTS)
    assert lugre.num_joints == n
    assert lugre.num_continuous_states() == n
    assert lugre.num_discrete_state_groups() == 0
    assert lugre.num_input_ports() == 2 and lugre.num_output_ports() == 2
    velocities = lugre.GetInputPort("joint_velocities")
    commanded = lugre.GetInputPort("commanded_torque")
    friction_out = lugre.GetOutputPort("friction_torque")
    applied = lugre.GetOutputPort("applied_torque")
    assert velocities.get_index() == lugre.get_joint_velocities_input_port().get_index()
    assert commanded.get_index() == lugre.get_commanded_torque_input_port().get_index()
    assert friction_out.get_index() == lugre.get_friction_torque_output_port().get_index()
    assert applied.get_index() == lugre.get_applied_torque_output_port().get_index()
    for port in (velocities, commanded, friction_out, applied):
        assert port.size() == n
    context = lugre.CreateDefaultContext()
    np.testing.assert_array_equal(context.get_continuous_state_vector().CopyToVector(), 0.0)


def test_feedthrough(lugre):
    velocities = lugre.get_joint_velocities_input_port().get_index()
    commanded = lugre.get_commanded_torque_input_port().get_index()
    friction_out = lugre.get_friction_torque_output_port().get_index()
    applied = lugre.get_applied_torque_output_port().get_index()
    assert not lugre.HasDirectFeedthrough(commanded, friction_out)
    assert lugre.HasDirectFeedthrough(velocities, friction_out)
    assert lugre.HasDirectFeedthrough(commanded, applied)
    assert lugre.HasDirectFeedthrough(velocities, applied)


def test_friction_feedback_is_not_an_algebraic_loop():
    """friction_torque -> (compensator) -> commanded_torque builds; the stacked variant cannot."""
    n = len(JOINTS)
    builder = DiagramBuilder()
    lugre = builder.AddSystem(friction.LuGreFriction(JOINTS))
    velocities = builder.AddSystem(ConstantVectorSource(np.full(n, 0.1)))
    compensator = builder.AddSystem(Gain(1.0, n))
    builder.Connect(velocities.get_output_port(), lugre.get_joint_velocities_input_port())
    builder.Connect(lugre.get_friction_torque_output_port(), compensator.get_input_port())
    builder.Connect(compensator.get_output_port(), lugre.get_commanded_torque_input_port())
    builder.ExportOutput(lugre.get_applied_torque_output_port(), "applied_torque")
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    # A perfect compensator cancels friction: applied torque = 0.
    np.testing.assert_allclose(diagram.GetOutputPort("applied_torque").Eval(context), 0.0)

    builder = DiagramBuilder()
    symbolic = builder.AddSystem(friction.MakeLuGreFrictionSymbolic(JOINTS))
    velocities = builder.AddSystem(ConstantVectorSource(np.full(n, 0.1)))
    split = builder.AddSystem(Demultiplexer([n, n]))
    stack = builder.AddSystem(Multiplexer([n, n]))
    builder.Connect(symbolic.get_output_port(), split.get_input_port())
    builder.Connect(velocities.get_output_port(), stack.get_input_port(0))
    builder.Connect(split.get_output_port(1), stack.get_input_port(1))
    builder.Connect(stack.get_output_port(), symbolic.get_input_port())
    with pytest.raises(RuntimeError, match="lgebraic loop"):
        builder.Build()


def test_symbolic_structure():
    n = len(JOINTS)
    symbolic = friction.MakeLuGreFrictionSymbolic(JOINTS)
    assert symbolic.num_continuous_states() == n
    assert symbolic.num_input_ports() == 1 and symbolic.num_output_ports() == 1
    assert symbolic.get_input_port().size() == 2 * n
    assert symbolic.get_output_port().size() == 2 * n


def test_velocity_selector():
    selector = friction.MakeVelocitySelector(num_positions=5, num_velocities=4)
    context = selector.CreateDefaultContext()
    state = np.arange(9.0)
    selector.get_input_port().FixValue(context, state)
    np.testing.assert_array_equal(selector.get_output_port().Eval(context), state[5:])
    with pytest.raises(ValueError):
        friction.MakeVelocitySelector(num_positions=4, num_velocities=0)


# --- numbers against the formula -------------------------------------------------------------


def test_derivatives_and_outputs_on_grid(lugre):
    n = len(JOINTS)
    commanded = np.array([0.7, -1.2, 2.5, 0.0])
    for z in np.linspace(-1.2e-3, 1.2e-3, 9):
        for v in (-3.0, -0.2, -0.05, -1e-3, 0.0, 1e-4, 0.01, 0.08, 0.5, 4.0):
            context = fixed_context(lugre, np.full(n, z), np.full(n, v), commanded)
            expected_rate = [bristle_rate(p, z, v) for p in JOINTS]
            expected_torque = np.array([friction_torque(p, z, v) for p in JOINTS])
            np.testing.assert_allclose(
                lugre.EvalTimeDerivatives(context).CopyToVector(),
                expected_rate,
                rtol=1e-12,
                atol=1e-12,
            )
            np.testing.assert_allclose(
                lugre.get_friction_torque_output_port().Eval(context),
                expected_torque,
                rtol=1e-12,
                atol=1e-12,
            )
            np.testing.assert_allclose(
                lugre.get_applied_torque_output_port().Eval(context),
                commanded - expected_torque,
                rtol=1e-12,
                atol=1e-12,
            )


def test_symbolic_variant_matches_leaf_system(lugre):
    n = len(JOINTS)
    symbolic = friction.MakeLuGreFrictionSymbolic(JOINTS)
    symbolic_context = symbolic.CreateDefaultContext()
    rng = np.random.default_rng(20240601)
    for _ in range(200):
        deflection = rng.uniform(-1e-3, 1e-3, n)
        velocity = rng.normal(0.0, 0.5, n) * rng.choice([1e-3, 1e-1, 1.0, 5.0])
        commanded = rng.normal(0.0, 2.0, n)
        context = fixed_context(lugre, deflection, velocity, commanded)
        symbolic_context.SetContinuousState(deflection)
        symbolic.get_input_port().FixValue(symbolic_context, np.concatenate([velocity, commanded]))
        np.testing.assert_allclose(
            symbolic.EvalTimeDerivatives(symbolic_context).CopyToVector(),
            lugre.EvalTimeDerivatives(context).CopyToVector(),
            rtol=1e-12,
            atol=1e-12,
        )
        stacked = symbolic.get_output_port().Eval(symbolic_context)
        np.testing.assert_allclose(
            stacked[:n], lugre.get_applied_torque_output_port().Eval(context), atol=1e-12
        )
        np.testing.assert_allclose(
            stacked[n:], lugre.get_friction_torque_output_port().Eval(context), atol=1e-12
        )


def test_steady_state_friction_function():
    p = friction.LuGreParameters()
    assert friction.SteadyStateFriction(p, 0.0) == 0.0
    assert friction.StribeckFunction(p, 0.0) == pytest.approx(p.stiction, abs=1e-15)
    # Far beyond v_s only Coulomb and viscous friction remain.
    assert friction.SteadyStateFriction(p, 10.0) == pytest.approx(p.coulomb + p.viscous * 10.0)
    velocities = np.array([-0.3, -0.05, -0.01, 0.01, 0.05, 0.3])
    curve = friction.SteadyStateFriction(p, velocities)
    np.testing.assert_allclose(curve, -curve[::-1], atol=1e-15)  # odd in v
    # exponent 1: s(v_s) = Fc + (Fs - Fc) / e
    assert friction.StribeckFunction(p, p.stribeck_velocity) == pytest.approx(
        p.coulomb + (p.stiction - p.coulomb) / math.e, rel=1e-14
    )
    # The Stribeck dip: friction falls from Fs towards Fc before viscous friction takes over.
    assert friction.SteadyStateFriction(p, 1e-4) > friction.SteadyStateFriction(p, 0.3)


# --- steady sliding --------------------------------------------------------------------------

VELOCITIES = np.array([0.01, -0.02, 0.2, 0.05])


def test_equilibrium_is_on_stribeck_curve(lugre):
    equilibrium = np.array(
        [
            friction.StribeckFunction(p, v) * np.sign(v) / p.stiffness
            for p, v in zip(JOINTS, VELOCITIES, strict=True)
        ]
    )
    context = fixed_context(lugre, equilibrium, VELOCITIES, np.zeros(len(JOINTS)))
    np.testing.assert_allclose(lugre.EvalTimeDerivatives(context).CopyToVector(), 0.0, atol=1e-15)
    np.testing.assert_allclose(
        lugre.get_friction_torque_output_port().Eval(context),
        [friction.SteadyStateFriction(p, v) for p, v in zip(JOINTS, VELOCITIES, strict=True)],
        rtol=1e-13,
    )


def simulate_constant_velocity(system, velocities, times, config):
    builder = DiagramBuilder()
    builder.AddSystem(system)
    source = builder.AddSystem(ConstantVectorSource(velocities))
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(len(velocities))))
    builder.Connect(source.get_output_port(), system.get_joint_velocities_input_port())
    builder.Connect(zero.get_output_port(), system.get_commanded_torque_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ApplySimulatorConfig(config, simulator)
    root = simulator.get_mutable_context()
    context = system.GetMyContextFromRoot(root)
    deflections, torques = [], []
    for t in times:
        simulator.AdvanceTo(t)
        deflections.append(context.get_continuous_state_vector().CopyToVector())
        torques.append(system.get_friction_torque_output_port().Eval(context).copy())
    return np.array(deflections), np.array(torques)


def test_constant_velocity_relaxes_to_stribeck_curve(lugre):
    """From z = 0 at constant v, z(t) = z* (1 - exp(-lambda t)), lambda = sigma0 |v| / s(v)."""
    times = np.array([0.002, 0.01, 0.05, 0.2, 1.5])
    config = SimulatorConfig(integration_scheme="runge_kutta5", accuracy=1e-12)
    deflections, torques = simulate_constant_velocity(lugre, VELOCITIES, times, config)
    for j, (p, v) in enumerate(zip(JOINTS, VELOCITIES, strict=True)):
        rate = p.stiffness * abs(v) / stribeck(p, v)
        settled = stribeck(p, v) * math.copysign(1.0, v) / p.stiffness
        exact = settled * (1.0 - np.exp(-rate * times))
        np.testing.assert_allclose(deflections[:, j], exact, rtol=1e-7, atol=1e-12)
        # After 1.5 s (> 30 time constants for the slowest joint) friction is on the curve.
        assert torques[-1, j] == pytest.approx(friction.SteadyStateFriction(p, v), abs=1e-6)


def test_stiff_bristles_settle_with_implicit_integrator():
    """sigma0 = 1e5 at 0.5 rad/s: lambda ~ 1.7e5 1/s, the regime where RK3 crawls."""
    stiff = friction.LuGreParameters(stiffness=1.0e5, damping=10.0)
    system = friction.LuGreFriction([stiff])
    config = SimulatorConfig(integration_scheme="implicit_euler", accuracy=1e-6)
    _, torques = simulate_constant_velocity(system, np.array([0.5]), [0.5], config)
    assert torques[-1, 0] == pytest.approx(friction.SteadyStateFriction(stiff, 0.5), abs=1e-6)


# --- pre-sliding -----------------------------------------------------------------------------

FREQUENCY = 2.0 * math.pi * 20.0  # rad/s, so that the damping term is visible


def simulate_sinusoidal_displacement(amplitude, times):
    """Impose q(t) = A sin(w t) on one default joint; returns (q, qdot, z, tau_F) at times."""
    builder = DiagramBuilder()
    lugre = builder.AddSystem(friction.LuGreFriction([friction.LuGreParameters()]))
    motion = builder.AddSystem(Sine(amplitude, FREQUENCY, 0.0, 1))
    zero = builder.AddSystem(ConstantVectorSource([0.0]))
    builder.Connect(motion.get_output_port(1), lugre.get_joint_velocities_input_port())
    builder.Connect(zero.get_output_port(), lugre.get_commanded_torque_input_port())
    simulator = Simulator(builder.Build())
    ApplySimulatorConfig(
        SimulatorConfig(integration_scheme="runge_kutta5", accuracy=1e-10), simulator
    )
    context = lugre.GetMyContextFromRoot(simulator.get_mutable_context())
    deflection, torque = [], []
    for t in times:
        simulator.AdvanceTo(t)
        deflection.append(context.get_continuous_state_vector()[0])
        torque.append(lugre.get_friction_torque_output_port().Eval(context)[0])
    return (
        amplitude * np.sin(FREQUENCY * times),
        amplitude * FREQUENCY * np.cos(FREQUENCY * times),
        np.array(deflection),
        np.array(torque),
    )


def test_presliding_is_a_spring_and_damper():
    """Below the breakaway deflection Fs / sigma0 = 5e-4 rad the bristle follows the joint.

    With k = sigma0 / s, dz/dq = 1 - k sign(qdot) z, so z = q + O(k A^2): the torque is
    sigma0 q + (sigma1 + sigma2) qdot to O(sigma0 A / Fs) = 2 %. The O(k A^2) part is a
    rate-independent hysteresis loop of area (4/3) sigma0^2 A^3 / s per cycle, which a linear
    fit sees as extra damping 4 sigma0^2 A / (3 pi w s).
    """
    p = friction.LuGreParameters()
    amplitude = 1e-5  # rad, 2 % of the breakaway deflection
    period = 2.0 * math.pi / FREQUENCY
    times = np.linspace(0.0, 2.0 * period, 201)[1:]
    position, velocity, deflection, torque = simulate_sinusoidal_displacement(amplitude, times)

    spring_damper = p.stiffness * position + (p.damping + p.viscous) * velocity
    peak = p.stiffness * amplitude
    assert np.max(np.abs(torque - spring_damper)) < 0.03 * peak
    # Least squares tau = k q + c qdot over the second period (on the hysteresis loop).
    second = slice(100, 200)
    (stiffness, damping), *_ = np.linalg.lstsq(
        np.column_stack([position[second], velocity[second]]), torque[second], rcond=None
    )
    hysteresis_damping = (
        4.0 * p.stiffness**2 * amplitude / (3.0 * math.pi * FREQUENCY * p.stiction)
    )
    assert stiffness == pytest.approx(p.stiffness, rel=0.01)
    assert damping == pytest.approx(p.damping + p.viscous + hysteresis_damping, rel=0.01)
    # After whole periods the joint is back at q = 0 and so is the bristle: no sliding.
    assert abs(p.stiffness * deflection[99]) < 0.01 * peak
    assert abs(p.stiffness * deflection[-1]) < 0.01 * peak


def test_large_displacement_slides():
    """Contrast: at 20x the breakaway deflection the bristle saturates at s(v) / sigma0."""
    p = friction.LuGreParameters()
    amplitude = 1e-2
    period = 2.0 * math.pi / FREQUENCY
    times = np.array([period])
    _, velocity, deflection, torque = simulate_sinusoidal_displacement(amplitude, times)
    settled = stribeck(p, velocity[0]) / p.stiffness
    assert deflection[0] == pytest.approx(settled, rel=1e-3)  # back at q = 0, z far from 0
    assert torque[0] == pytest.approx(friction.SteadyStateFriction(p, velocity[0]), rel=1e-2)


# --- parameters ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "field, value",
    [
        ("stiffness", 0.0),
        ("stiffness", -1.0),
        ("damping", -0.1),
        ("viscous", -0.1),
        ("coulomb", -0.1),
        ("stiction", 0.2),  # below the default coulomb of 0.3
        ("stiction", 0.0),
        ("stribeck_velocity", 0.0),
        ("stribeck_exponent", 0.0),
        ("stiffness", float("nan")),
    ],
)
def test_validation_names_the_field(field, value):
    with pytest.raises(ValueError, match=f"LuGreParameters.{field} "):
        friction.LuGreParameters(**{field: value})
    # Values assigned after construction (as yaml_load_typed does) are caught by the system.
    parameters = friction.LuGreParameters()
    setattr(parameters, field, value)
    with pytest.raises(ValueError, match=f"LuGreParameters.{field} "):
        friction.LuGreFriction([parameters])
    with pytest.raises(ValueError, match=f"LuGreParameters.{field} "):
        friction.MakeLuGreFrictionSymbolic([parameters])


def test_no_joints_is_an_error():
    with pytest.raises(ValueError, match="parameters"):
        friction.LuGreFriction([])


def test_yaml_load_typed():
    loaded = yaml_load_typed(
        schema=friction.LuGreParameters,
        data="{stiffness: 2000, damping: 1.5, stribeck_exponent: 2}",
    )
    assert loaded == friction.LuGreParameters(stiffness=2e3, damping=1.5, stribeck_exponent=2.0)
    with pytest.raises(RuntimeError, match="stifness"):
        yaml_load_typed(schema=friction.LuGreParameters, data="{stifness: 2000}")
    bad = yaml_load_typed(schema=friction.LuGreParameters, data="{coulomb: 0.9}")
    with pytest.raises(ValueError, match="LuGreParameters.stiction "):
        bad.Validate()


def test_one_parameter_type_for_the_system_and_the_scenario():
    """`scenarios.LuGreJoint` is the systems' `LuGreParameters`, checked by one rule: a
    scenario's bad entry names its key path with the requirement the system would raise."""
    import dataclasses as dc

    import polystab_drake as ps
    from polystab_drake import factory, parameters, scenarios

    assert scenarios.LuGreJoint is friction.LuGreParameters is parameters.LuGreParameters
    with pytest.raises(ValueError, match=r"LuGreParameters.stiction = 0.001: must be >= coulomb"):
        friction.LuGreParameters(coulomb=0.01, stiction=0.001)
    with pytest.raises(
        ps.ScenarioError, match=r"friction.joints\[1\].stiction: must be >= coulomb \(0.01\)"
    ):
        ps.LoadScenario(
            filename="plane_friction",
            data="friction: {joints: [{}, {coulomb: 0.01, stiction: 0.001}, {}, {}]}",
        )
    with pytest.raises(
        ps.ScenarioError, match=r"friction.joints\[0\].damping: must be finite and >= 0, got nan"
    ):
        ps.LoadScenario(filename="plane_friction", data="friction: {joints: [{damping: .nan}]}")
    # The factory passes the scenario's entries on (copies) and scales the torques for the
    # simulated arm's friction error.
    scenario = ps.LoadScenario(filename="plane_friction")
    built = factory.LuGreJointParameters(scenario.friction, 4)
    assert built == scenario.friction.joints and built[0] is not scenario.friction.joints[0]
    error = scenarios.Uncertainty(friction=[0.5])
    perturbed = factory.PerturbedFriction(scenario.friction, error, 4).joints
    for nominal, joint in zip(scenario.friction.joints, perturbed, strict=True):
        assert joint == dc.replace(
            nominal,
            stiffness=1.5 * nominal.stiffness,
            damping=1.5 * nominal.damping,
            viscous=1.5 * nominal.viscous,
            coulomb=1.5 * nominal.coulomb,
            stiction=1.5 * nominal.stiction,
        )


def test_simulates_twice_with_the_same_result(lugre):
    """Nothing mutable on self: two simulators of one diagram agree bit for bit."""
    builder = DiagramBuilder()
    builder.AddSystem(lugre)
    source = builder.AddSystem(Sine(0.1, 3.0, 0.0, len(JOINTS)))
    zero = builder.AddSystem(ConstantVectorSource(np.zeros(len(JOINTS))))
    builder.Connect(source.get_output_port(0), lugre.get_joint_velocities_input_port())
    builder.Connect(zero.get_output_port(), lugre.get_commanded_torque_input_port())
    diagram = builder.Build()
    finals = []
    for _ in range(2):
        simulator = Simulator(diagram)
        simulator.AdvanceTo(0.3)
        finals.append(simulator.get_context().get_continuous_state_vector().CopyToVector())
    assert np.any(finals[0] != 0.0)
    np.testing.assert_array_equal(finals[0], finals[1])


def test_symbolic_friction_reading_the_whole_plant_state_ignores_the_positions():
    """With num_positions, the input is [q; qdot; tau] (no velocity selector in the diagram);
    q changes nothing."""
    stacked = friction.MakeLuGreFrictionSymbolic(JOINTS)
    whole = friction.MakeLuGreFrictionSymbolic(JOINTS, num_positions=len(JOINTS))
    n = len(JOINTS)
    assert whole.get_input_port().size() == 3 * n
    rng = np.random.default_rng(5)
    for _ in range(5):
        q, v, tau, z = (rng.normal(size=n) for _ in range(4))
        outputs = []
        for system, u in (
            (stacked, np.concatenate([v, tau])),
            (whole, np.concatenate([q, v, tau])),
        ):
            context = system.CreateDefaultContext()
            context.SetContinuousState(z)
            system.get_input_port().FixValue(context, u)
            outputs.append(
                (
                    system.get_output_port().Eval(context),
                    system.EvalTimeDerivatives(context).CopyToVector(),
                )
            )
        np.testing.assert_array_equal(outputs[0][0], outputs[1][0])
        np.testing.assert_array_equal(outputs[0][1], outputs[1][1])
