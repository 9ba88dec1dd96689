"""Robust nested path following (section 5.3.1, figures 5.18-5.23, tables 5.4-5.5): the
integral and Lyapunov-redesign laws on eps, and the circle with friction's three variants."""

import numpy as np
import pytest
from conftest import DIAGRAMS

import polystab_drake.systems.path_following as path_following
from polystab_drake import paths
from polystab_drake.factory import MakeTangentialController
from polystab_drake.geometry import Polytope
from polystab_drake.scenarios import LoadScenario
from polystab_drake.simulation import simulate
from polystab_drake.systems.facet_signal import PackPolytopeFacet
from polystab_drake.systems.robust import LyapunovRedesignCommand, NominalLyapunovMatrix

PLANE = Polytope.box([-1.0, -1.0, -1.0], [1.0, -0.1, 1.0])
CENTER = [0.075, -0.1, -0.15]
SCENARIO_FILE = DIAGRAMS / "circle_friction.yaml"
VARIANTS = ["uncompensated", "integral", "robust"]
DURATION = 3.0  # shortened from the file's 12 s to keep this file under 90 s


def _Controller(**kwargs):
    circle = paths.CirclePath(PLANE, CENTER, 0.05)
    controller = path_following.NestedPathFollowing(circle, speed=0.01, **kwargs)
    facet = PackPolytopeFacet(PLANE, circle.facets[0])
    return circle, controller, facet, PLANE.tangent_bases[circle.facets[0]]


def _EpsAcceleration(piece, Q, state, v):
    c = piece.Evaluate(state[:2], Q)
    eta2 = state[2:]
    eps = (c.transversal_error, c.transversal_error_gradient @ eta2)
    # d/dt (grad . eta2) = eta2' H eta2 + grad . v, with eta1'' = v on the facet.
    acceleration = eta2 @ c.transversal_error_hessian @ eta2 + c.transversal_error_gradient @ v
    return eps, acceleration


def _States(count=20):
    generator = np.random.default_rng(1)
    Q = PLANE.tangent_bases[0]
    for _ in range(count):
        eta1 = Q @ np.asarray(CENTER) + generator.uniform(-0.08, 0.08, 2)
        yield np.r_[eta1, generator.uniform(-0.05, 0.05, 2)]


def test_structure_and_default_is_stateless():
    _, nominal, _, _ = _Controller()
    assert nominal.CreateDefaultContext().num_continuous_states() == 0
    _, integral, _, _ = _Controller(ki=12.0, integral_limit=0.3)
    assert integral.CreateDefaultContext().num_continuous_states() == 1
    with pytest.raises(ValueError, match="ki"):
        _Controller(kp=9.0, kd=6.0, ki=54.0)  # s^3 + 6 s^2 + 9 s + 54 is not Hurwitz
    with pytest.raises(ValueError, match="redesign"):
        _Controller(redesign_bound=-1.0)


def test_integral_law_matches_formula():
    kp, ki, kd, kd_speed, limit = 9.0, 12.0, 6.0, 6.0, 0.3
    circle, controller, facet, Q = _Controller(
        kp=kp, ki=ki, kd=kd, kd_speed=kd_speed, integral_limit=limit
    )
    context = controller.CreateDefaultContext()
    controller.get_facet_input_port().FixValue(context, facet)
    for state in _States():
        for integral in [-0.5, -0.1, 0.0, 0.2, 0.5]:
            controller.get_tangential_state_input_port().FixValue(context, state)
            controller.SetIntegral(context, integral)
            v = controller.get_tangential_command_output_port().Eval(context)
            (eps1, eps2), acceleration = _EpsAcceleration(circle.pieces[0], Q, state, v)
            clamped = np.clip(integral, -limit, limit)
            assert acceleration == pytest.approx(-kp * eps1 - kd * eps2 - ki * clamped, abs=1e-12)
            c = circle.pieces[0].Evaluate(state[:2], Q)
            arc_acceleration = (
                state[2:] @ c.arc_length_hessian @ state[2:] + c.arc_length_gradient @ v
            )
            arc_rate = c.arc_length_gradient @ state[2:]
            assert arc_acceleration == pytest.approx(-kd_speed * (arc_rate - 0.01), abs=1e-12)
            # I' = eps1, except at the clamp while eps1 pushes outward (anti-windup).
            derivative = controller.EvalTimeDerivatives(context).CopyToVector()[0]
            winding_up = (integral >= limit and eps1 > 0) or (integral <= -limit and eps1 < 0)
            assert derivative == pytest.approx(0.0 if winding_up else eps1, abs=1e-15)


def test_redesign_law_matches_formula_and_is_continuous():
    kp, ki, kd, rho, mu = 29.0, 12.0, 6.0, 5.0, 0.01
    circle, controller, facet, Q = _Controller(
        kp=kp, ki=ki, kd=kd, redesign_bound=rho, redesign_boundary_layer=mu
    )
    P = NominalLyapunovMatrix(kp, kd)
    context = controller.CreateDefaultContext()
    controller.get_facet_input_port().FixValue(context, facet)
    controller.SetIntegral(context, 0.01)
    for state in _States():
        controller.get_tangential_state_input_port().FixValue(context, state)
        v = controller.get_tangential_command_output_port().Eval(context)
        (eps1, eps2), acceleration = _EpsAcceleration(circle.pieces[0], Q, state, v)
        w = 2.0 * np.array([0.0, 1.0]) @ P @ np.array([eps1, eps2])
        robust = -rho * np.sign(w) if rho * abs(w) >= mu else -(rho**2) * w / mu
        assert acceleration == pytest.approx(
            -kp * eps1 - kd * eps2 - ki * 0.01 + robust, abs=1e-12
        )
        assert LyapunovRedesignCommand(w, rho, mu) == pytest.approx(robust, abs=1e-15)
    # Continuous across the boundary layer rho |w| = mu, and at w = 0.
    gain = 2.0 * np.array([0.0, 1.0]) @ P
    edge = mu / rho / gain[0]  # eps1 with rho |w| = mu at eps2 = 0
    for sign in [-1.0, 1.0]:
        inside = controller.PathTransversalCommand(sign * edge * (1 - 1e-9), 0.0)
        outside = controller.PathTransversalCommand(sign * edge * (1 + 1e-9), 0.0)
        assert abs(inside - outside) < 1e-6
    assert controller.PathTransversalCommand(0.0, 0.0) == 0.0
    assert abs(controller.PathTransversalCommand(1e-12, 0.0)) < 1e-6


@pytest.mark.parametrize("variant", ["integral", "robust"])
def test_robust_nested_law_is_exact_without_friction(variant):
    """Continuous control, no friction: eta1'' = v exactly, so eps follows eps'' = w_eps(eps,
    I), I' = eps1 (the robust law's own ODE) to 1e-6, and converges to zero. (With ki = 12
    the slowest poles are slow, -0.7 +- 1.45j for kp 9 and -0.45 for kp 29: eps does not
    reach 1e-6 in 6 s, so the test checks the exact dynamics instead.)"""
    from scipy.integrate import solve_ivp

    name = f"circle_friction_{variant}"
    scenario = LoadScenario(
        filename=SCENARIO_FILE,
        scenario_name=name,
        data=(
            f"{{{name}: {{friction: null, control_period: 0.0, log_period: 0.01, simulator: "
            "{integration_scheme: runge_kutta3, accuracy: 1.0e-6, max_step_size: 0.01}}}"
        ),
    )
    assert scenario.friction is None
    log = simulate(scenario, duration=6.0)
    state = log.path_state
    controller = MakeTangentialController(scenario.tangential, PLANE, 0, 0.0)

    def dynamics(t, x):
        return [x[1], controller.PathTransversalCommand(x[0], x[1], x[2]), x[0]]

    expected = solve_ivp(
        dynamics,
        (0.0, log.time[-1]),
        [state[0, 0], state[0, 1], 0.0],
        t_eval=log.time,
        rtol=1e-10,
        atol=1e-12,
        method="LSODA",
    ).y
    assert np.max(np.abs(expected[2])) < controller.integral_limit  # the clamp is not hit
    assert np.max(np.abs(state[:, 0] - expected[0])) < 1e-6
    late = log.time >= 5.0
    # Measured |eps(5 s)| / |eps(0)|: 0.02 (integral, oscillating through 0), 0.13
    # (robust: kp 29 puts a real pole at about -0.45).
    assert np.max(np.abs(state[late, 0])) < 0.2 * abs(state[0, 0])


def _Measure(variant):
    scenario = LoadScenario(filename=SCENARIO_FILE, scenario_name=f"circle_friction_{variant}")
    log = simulate(scenario, duration=DURATION)
    state = log.path_state
    settled = log.time >= 2.0 * DURATION / 3.0  # the last third
    radial = float(np.nanmean(np.abs(state[settled, 0])))
    speed = float(np.nanmean(np.abs(state[settled, 3] - 0.01)) / 0.01)
    distance = float(np.mean(log.distance_to_surface()[settled]))
    print(
        f"{variant}: radial {radial * 1e3:.3f} mm, speed error {speed:.1%}, "
        f"distance to plane {distance * 1e3:.4f} mm, wall {log.wall_time:.1f} s"
    )
    return radial, speed, distance


@pytest.fixture(scope="module")
def measured():
    return {variant: _Measure(variant) for variant in VARIANTS}


def test_variants_shrink_the_radial_error(measured):
    radial = {variant: measured[variant][0] for variant in VARIANTS}
    # Measured (3 s runs, last third): 2.28, 0.48, 0.061 mm (12 s: see circle_friction.yaml).
    assert radial["integral"] < 0.5 * radial["uncompensated"]
    assert radial["robust"] < 0.5 * radial["integral"]


def test_speed_integral_lets_the_arm_travel(measured):
    speed = {variant: measured[variant][1] for variant in VARIANTS}
    # Measured (3 s): 69 %, 7.3 %, 10 % (the uncompensated arm sticks and slips along the
    # circle; ki_speed breaks the stiction away).
    assert speed["uncompensated"] > 0.3
    assert speed["integral"] < speed["uncompensated"] / 3.0
    assert speed["robust"] < speed["uncompensated"] / 3.0
