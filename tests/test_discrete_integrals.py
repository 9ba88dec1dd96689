"""Discrete integral states of the sampled controllers (``integration_period`` > 0): forward
Euler at the control period, the continuous integral to O(T), no continuous state."""

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, Sine

import polystab_drake.systems.robust as robust
from polystab_drake import paths
from polystab_drake.geometry import Polytope
from polystab_drake.systems.facet_signal import PackPolytopeFacet
from polystab_drake.systems.path_following import NestedPathFollowing

PERIOD = 0.001


@pytest.mark.parametrize("make", [robust.TransversalPID, robust.TransversalLyapunovRedesign])
def test_structure_is_discrete(make):
    system = make(integration_period=PERIOD)
    assert system.is_discrete()
    context = system.CreateDefaultContext()
    assert context.num_continuous_states() == 0 and context.num_discrete_state_groups() == 1
    with_reset = make(integration_period=PERIOD, reset_on_facet_switch=True)
    assert with_reset.CreateDefaultContext().num_discrete_state_groups() == 2
    assert not with_reset.HasDirectFeedthrough(1, 0)
    with pytest.raises(ValueError, match="integration_period"):
        make(integration_period=-1.0)


def test_pid_update_is_forward_euler_with_anti_windup():
    limit = 0.05
    system = robust.TransversalPID(9.0, 12.0, 6.0, integral_limit=limit, integration_period=0.01)
    context = system.CreateDefaultContext()
    for xi1, integral, expected in [
        (0.02, 0.01, 0.01 + 0.01 * 0.02),
        (-0.03, 0.0, -0.0003),
        (0.01, limit, limit),  # at the clamp, pushing outward: held
        (-0.01, limit, limit - 1e-4),  # unwinding is allowed
    ]:
        system.get_transversal_state_input_port().FixValue(context, [xi1, 0.0])
        system.SetIntegral(context, integral)
        assert system.GetIntegral(context) == integral
        command = system.get_transversal_command_output_port().Eval(context)[0]
        assert command == pytest.approx(-9.0 * xi1 - 12.0 * integral, abs=1e-12)
        updated = system.EvalUniquePeriodicDiscreteUpdate(context).get_vector(0)
        assert updated.GetAtIndex(0) == pytest.approx(expected, abs=1e-15)


def _IntegrateSine(integration_period: float, duration: float = 1.0) -> float:
    """I(duration) of the PID fed xi1 = sin(2 pi t)."""
    builder = DiagramBuilder()
    pid = builder.AddSystem(robust.TransversalPID(integration_period=integration_period))
    sine = builder.AddSystem(Sine(np.array([0.01, 0.0]), np.full(2, 2 * np.pi), np.zeros(2)))
    builder.Connect(sine.get_output_port(0), pid.get_transversal_state_input_port())
    diagram = builder.Build()
    simulator = Simulator(diagram)
    simulator.get_mutable_integrator().set_target_accuracy(1e-10)
    simulator.AdvanceTo(duration)
    return pid.GetIntegral(pid.GetMyContextFromRoot(simulator.get_context()))


def test_discrete_integral_matches_continuous_to_order_period():
    # integral of 0.01 sin(2 pi t) over [0, 0.3] = 0.01 (1 - cos(0.6 pi)) / (2 pi)
    exact = 0.01 * (1 - np.cos(0.6 * np.pi)) / (2 * np.pi)
    continuous = _IntegrateSine(0.0, 0.3)
    assert continuous == pytest.approx(exact, abs=1e-9)
    errors = [abs(_IntegrateSine(period, 0.3) - exact) for period in [0.01, 0.001]]
    # The update at t_k adds T xi1(t_k): at t = 0.3 the last sample included is t = 0.3 - T
    # (the update at 0.3 itself has not run), a left Riemann sum: error O(T).
    assert errors[0] < 0.01 * 0.01 and errors[1] < 0.01 * 0.001
    assert errors[1] < errors[0] / 5


def test_pid_resets_on_facet_switch():
    system = robust.TransversalPID(integration_period=PERIOD, reset_on_facet_switch=True)
    context = system.CreateDefaultContext()
    system.get_transversal_state_input_port().FixValue(context, [0.02, 0.0])
    plane = Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2])
    system.get_facet_input_port().FixValue(context, PackPolytopeFacet(plane, 1))
    context.get_mutable_discrete_state(1).SetAtIndex(0, 1.0)  # last facet seen: 1
    system.SetIntegral(context, 0.004)
    values = system.EvalUniquePeriodicDiscreteUpdate(context)
    assert values.get_vector(0).GetAtIndex(0) == pytest.approx(0.004 + PERIOD * 0.02)
    system.get_facet_input_port().FixValue(context, PackPolytopeFacet(plane, 2))
    values = system.EvalUniquePeriodicDiscreteUpdate(context)
    assert values.get_vector(0).GetAtIndex(0) == 0.0
    assert values.get_vector(1).GetAtIndex(0) == 2.0


def test_path_integrals_update_is_forward_euler_of_the_continuous_rates():
    plane = Polytope.box([-1.0, -1.0, -1.0], [1.0, -0.1, 1.0])
    circle = paths.CirclePath(plane, [0.075, -0.1, -0.15], 0.05)
    kwargs = dict(ki=12.0, integral_limit=0.3, ki_speed=9.0, speed_integral_limit=0.05)
    continuous = NestedPathFollowing(circle, 0.01, **kwargs)
    discrete = NestedPathFollowing(circle, 0.01, integration_period=PERIOD, **kwargs)
    facet = PackPolytopeFacet(plane, circle.facets[0])
    Q = plane.tangent_bases[circle.facets[0]]
    state = np.r_[Q @ np.array([0.13, -0.1, -0.15]), 0.004, -0.002]
    contexts = []
    for system in [continuous, discrete]:
        context = system.CreateDefaultContext()
        system.get_tangential_state_input_port().FixValue(context, state)
        system.get_facet_input_port().FixValue(context, facet)
        system.SetIntegral(context, 0.01)
        system.SetSpeedIntegral(context, -0.02)
        contexts.append(context)
    assert contexts[1].num_continuous_states() == 0
    np.testing.assert_array_equal(
        continuous.get_tangential_command_output_port().Eval(contexts[0]),
        discrete.get_tangential_command_output_port().Eval(contexts[1]),
    )
    rates = continuous.EvalTimeDerivatives(contexts[0]).CopyToVector()
    assert np.all(rates != 0)
    updated = discrete.EvalUniquePeriodicDiscreteUpdate(contexts[1]).get_vector(0)
    np.testing.assert_allclose(
        updated.CopyToVector(), np.array([0.01, -0.02]) + PERIOD * rates, atol=1e-15
    )


def test_path_integral_steady_state_matches():
    """A constant off-path state integrates to the same value, discrete or continuous."""
    plane = Polytope.box([-1.0, -1.0, -1.0], [1.0, -0.1, 1.0])
    circle = paths.CirclePath(plane, [0.075, -0.1, -0.15], 0.05)
    facet = PackPolytopeFacet(plane, circle.facets[0])
    Q = plane.tangent_bases[circle.facets[0]]
    state = np.r_[Q @ np.array([0.13, -0.1, -0.15]), 0.0, 0.0]
    finals = []
    for period in [0.0, 0.01]:
        builder = DiagramBuilder()
        system = builder.AddSystem(
            NestedPathFollowing(
                circle, 0.01, ki=12.0, integral_limit=0.3, integration_period=period
            )
        )
        source = builder.AddSystem(ConstantVectorSource(state))
        facet_source = builder.AddSystem(ConstantVectorSource(facet))
        builder.Connect(source.get_output_port(), system.get_tangential_state_input_port())
        builder.Connect(facet_source.get_output_port(), system.get_facet_input_port())
        simulator = Simulator(builder.Build())
        simulator.AdvanceTo(0.5 + 1e-9)
        finals.append(system.GetIntegral(system.GetMyContextFromRoot(simulator.get_context())))
    eps1 = 0.13 - 0.075 - 0.05
    # continuous: eps1 * 0.5; discrete: 51 updates at t = 0, 0.01, ..., 0.5.
    assert finals[0] == pytest.approx(eps1 * (0.5 + 1e-9), rel=1e-12)
    assert finals[1] == pytest.approx(eps1 * 0.51, rel=1e-9)
