"""Model mismatch (`Scenario.uncertainty`): the simulated arm differs from the controller's.

Structure first (the perturbed plant, the nominal model, the measurement channel), then the
number physics predicts: at rest the feedback linearization of the nominal model meets the
true gravity, so the PD's steady error is the gravity mismatch's acceleration divided by the
gains, at the pose where the two balance (solved here from the two plants).
"""

import dataclasses as dc

import numpy as np
import pytest
from conftest import DIAGRAMS
from scipy.optimize import fsolve

from polystab_drake.arm import END_EFFECTOR_FRAME
from polystab_drake.factory import (
    BuildPolytopeStabilization,
    FixedFacetIndex,
    MakeControllerPlant,
    TaskFrameTransform,
)
from polystab_drake.scenarios import PID, LoadScenario, ScenarioError, Uncertainty
from polystab_drake.simulation import simulate


@pytest.fixture(scope="module")
def plane_point():
    return LoadScenario(filename=DIAGRAMS / "plane_point.yaml")


def _Tilted(scenario):
    """plane_point with the plane tilted 30 degrees about the task frame's x axis, so that
    gravity has a part along its normal, and a tangential PD of 9 / 6 (plane_point's 1 / 2
    lets a 20 % mass error's tangential acceleration run the point off by a metre: the
    shipped run diverges, see test_shipped_plane_point_has_no_normal_mismatch)."""
    return dc.replace(
        scenario,
        task_frame=dc.replace(scenario.task_frame, rpy_degrees=[30.0, 0.0, 0.0]),
        tangential=dc.replace(scenario.tangential, kp=9.0, kd=6.0),
    )


def PredictedEquilibrium(scenario, uncertainty):
    """The rest pose of the PD loop when the plant is perturbed by `uncertainty`: q with
    [a; Q] J qdd = (v_transversal, v_tangential), qdd_wrist = v_redundant at rest, where the
    commanded acceleration qdd = M_n^-1 (g_n - g_t) is what the nominal model's feedback
    leaves over the true gravity (Drake's tau_g: M qdd + C = tau_g + tau). Returns
    (q, xi1, tangential error)."""
    nominal = MakeControllerPlant(scenario)
    perturbed = BuildPolytopeStabilization(dc.replace(scenario, uncertainty=uncertainty)).plant
    n_context, p_context = nominal.CreateDefaultContext(), perturbed.CreateDefaultContext()
    built = BuildPolytopeStabilization(scenario)
    polytope = built.polytope
    facet = FixedFacetIndex(scenario, polytope)
    a, b = polytope.normals[facet], polytope.offsets[facet]
    Q = polytope.tangent_bases[facet]
    X_TW = TaskFrameTransform(scenario).inverse()
    R_TW = X_TW.rotation().matrix()
    frame = nominal.GetFrameByName(END_EFFECTOR_FRAME)
    world = nominal.world_frame()
    target = np.asarray(scenario.tangential.target)
    wrist = scenario.redundant.joints[0]
    setpoint = scenario.initial_positions[wrist]
    from pydrake.multibody.tree import JacobianWrtVariable

    def pieces(q):
        nominal.SetPositions(n_context, q)
        perturbed.SetPositions(p_context, q)
        g_n = nominal.CalcGravityGeneralizedForces(n_context)
        g_t = perturbed.CalcGravityGeneralizedForces(p_context)
        qdd = np.linalg.solve(nominal.CalcMassMatrix(n_context), g_n - g_t)
        J = R_TW @ nominal.CalcJacobianTranslationalVelocity(
            n_context, JacobianWrtVariable.kV, frame, np.zeros(3), world, world
        )
        y = X_TW.multiply(nominal.CalcPointsPositions(n_context, frame, np.zeros(3), world))[:, 0]
        return qdd, J @ qdd, y

    def residual(q):
        qdd, ydd, y = pieces(q)
        transversal = scenario.transversal.kp * (a @ y + b) + a @ ydd
        tangential = scenario.tangential.kp * (Q @ y - Q @ target) + Q @ ydd
        redundant = scenario.redundant.kp * (q[wrist] - setpoint) + qdd[wrist]
        return np.concatenate([[transversal], tangential, [redundant]])

    log = simulate(scenario, duration=10.0)  # the nominal rest pose, a starting guess
    q = fsolve(residual, log.q[-1], xtol=1e-13)
    assert np.max(np.abs(residual(q))) < 1e-9
    _, _, y = pieces(q)
    return q, float(a @ y + b), Q @ (y - target)


def test_perturbed_plant_and_nominal_model(plane_point):
    scenario = dc.replace(plane_point, uncertainty=Uncertainty(mass=[0.2], com=[[0, 0, 0.01]]))
    built = BuildPolytopeStabilization(scenario)
    model = MakeControllerPlant(scenario)
    for name, nominal_mass in (("link2", 2.1), ("link4", 0.2)):
        assert built.plant.GetBodyByName(name).default_mass() == pytest.approx(1.2 * nominal_mass)
        assert model.GetBodyByName(name).default_mass() == pytest.approx(nominal_mass)
        com = built.plant.GetBodyByName(name).default_com()
        assert com[2] == pytest.approx(model.GetBodyByName(name).default_com()[2] + 0.01)
    # The feedback linearization reads the nominal model, not the simulated plant.
    assert built.model is not built.plant
    assert built.model.GetBodyByName("link2").default_mass() == pytest.approx(2.1)
    assert not built.diagram.HasSubsystemNamed("measurement")


def test_perfect_model_is_bit_identical(plane_point):
    plain = simulate(plane_point, duration=0.5)
    perfect = simulate(dc.replace(plane_point, uncertainty=Uncertainty()), duration=0.5)
    np.testing.assert_array_equal(plain.q, perfect.q)
    np.testing.assert_array_equal(plain.torque, perfect.torque)


def test_shipped_plane_point_has_no_normal_mismatch(plane_point):
    """plane_point's plane (y = 0 in the world) holds the base's yaw axis: at rest the arm's
    plane is vertical and normal to the facet, so gravity (and its mismatch) has no part
    along the normal; a mass error leaves no steady distance, only a tangential error."""
    _, xi1, tangential = PredictedEquilibrium(plane_point, Uncertainty(mass=[0.01]))
    assert abs(xi1) < 1e-9
    log = simulate(dc.replace(plane_point, uncertainty=Uncertainty(mass=[0.01])), duration=10.0)
    assert abs(log.transversal_state[-1, 0]) < 1e-6
    assert np.linalg.norm(tangential) > 1e-3  # the mismatch goes into the tangential error


def test_gravity_mismatch_steady_error_and_integral_action(plane_point):
    scenario = _Tilted(plane_point)
    uncertainty = Uncertainty(mass=[0.2])
    _, predicted, _ = PredictedEquilibrium(scenario, uncertainty)
    log = simulate(dc.replace(scenario, uncertainty=uncertainty), duration=15.0)
    measured = log.transversal_state[-1, 0]
    print(
        f"gravity mismatch: predicted xi1 {predicted * 1e3:.3f} mm, measured "
        f"{measured * 1e3:.3f} mm"
    )
    assert abs(predicted) > 0.01  # a steady error worth the name (centimetres)
    assert measured == pytest.approx(predicted, rel=0.05)
    pid = dc.replace(scenario, transversal=PID(kp=9.0, ki=12.0, kd=6.0), uncertainty=uncertainty)
    log = simulate(pid, duration=15.0)
    assert abs(log.transversal_state[-1, 0]) < 1e-3 * abs(predicted)


def test_noise_is_seeded_and_delay_shifts_the_measurement(plane_point):
    noisy = Uncertainty(position_noise=1e-3, velocity_noise=1e-2, noise_seed=7)
    first = simulate(dc.replace(plane_point, uncertainty=noisy), duration=0.3)
    again = simulate(dc.replace(plane_point, uncertainty=noisy), duration=0.3)
    other = simulate(
        dc.replace(plane_point, uncertainty=dc.replace(noisy, noise_seed=8)), duration=0.3
    )
    np.testing.assert_array_equal(first.q, again.q)
    assert np.max(np.abs(first.q - other.q)) > 0
    noise = first.signals["measured_state"] - first.signals["arm_state"]
    assert np.std(noise[:, :4]) == pytest.approx(1e-3, rel=0.3)

    delayed = simulate(dc.replace(plane_point, uncertainty=Uncertainty(delay=0.03)), duration=0.5)
    measured, true = delayed.signals["measured_state"], delayed.signals["arm_state"]
    # The loggers, like the torque's zero-order hold, sample at t_k before the updates at
    # t_k: they see the state of t_(k-3), three control periods late; the delay line starts
    # full of the initial state.
    np.testing.assert_array_equal(measured[3:], true[:-3])
    np.testing.assert_array_equal(measured[:3], np.tile(true[0], (3, 1)))


@pytest.mark.parametrize(
    "uncertainty, key",
    [
        (Uncertainty(mass=[-1.5]), "uncertainty.mass"),
        (Uncertainty(mass=[0.1, 0.2]), "uncertainty.mass"),
        (Uncertainty(friction=[0.3]), "uncertainty.friction"),
        (Uncertainty(com=[[0.0, 0.0]]), "uncertainty.com"),
        (Uncertainty(delay=-0.1), "uncertainty.delay"),
        (Uncertainty(position_noise=float("nan")), "uncertainty.position_noise"),
    ],
)
def test_bad_uncertainty_is_named(plane_point, uncertainty, key):
    with pytest.raises(ScenarioError, match=key.replace(".", r"\.")):
        BuildPolytopeStabilization(dc.replace(plane_point, uncertainty=uncertainty))


def test_uncertainty_loads_from_yaml():
    scenario = LoadScenario(
        filename=DIAGRAMS / "plane_friction.yaml",
        data="uncertainty: {mass: [0.1], friction: [0.5, 0.0, 0.0, 0.0], delay: 0.01}",
    )
    assert scenario.uncertainty.friction == [0.5, 0.0, 0.0, 0.0]
    built = BuildPolytopeStabilization(scenario)
    assert built.diagram.HasSubsystemNamed("measurement")
    with pytest.raises(ScenarioError, match="uncertainty.mass"):
        LoadScenario(filename=DIAGRAMS / "plane_point.yaml", data="uncertainty: {mass: [-2]}")
