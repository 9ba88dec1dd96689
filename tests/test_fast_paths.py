"""The per-step fast paths compute the same numbers as the plain functions they replace."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, MultibodyForces

from polystab_drake.arm import END_EFFECTOR_FRAME, AddArm
from polystab_drake.geometry import Polytope
from polystab_drake.systems import task_kinematics
from polystab_drake.systems.selector import FacetSelector


def test_task_kinematics_agree_with_drakes_other_routes():
    """y and J from the spatial Jacobian and a relative transform, Jdot v and ydot by central
    differences along the motion, M, C v and tau_g from inverse dynamics."""
    plant = MultibodyPlant(0.0)
    AddArm(plant)
    plant.Finalize()
    frame = plant.GetFrameByName(END_EFFECTOR_FRAME)
    world = plant.world_frame()
    X_TW = RigidTransform(RollPitchYaw(0.3, -0.2, 0.7), [0.2, -0.15, 0.15]).inverse()
    R_TW = X_TW.rotation().matrix()
    p_FE = np.array([0.01, -0.02, 0.03])
    calculator = task_kinematics.TaskKinematicsCalculator(plant, frame, p_FE, X_TW)
    context = plant.CreateDefaultContext()
    generator = np.random.default_rng(3)
    n = plant.num_positions()
    forces = MultibodyForces(plant)

    def At(q, v):
        return calculator.Calc(plant.CreateDefaultContext(), np.concatenate([q, v]))

    for _ in range(5):
        q, v = generator.uniform(-1.0, 1.0, n), generator.uniform(-1.0, 1.0, n)
        plant.SetPositionsAndVelocities(context, np.concatenate([q, v]))
        kinematics = calculator.Calc(plant.CreateDefaultContext(), np.concatenate([q, v]))
        y = X_TW.multiply(plant.CalcRelativeTransform(context, world, frame).multiply(p_FE))
        np.testing.assert_allclose(kinematics.end_effector, y, atol=1e-14)
        spatial = plant.CalcJacobianSpatialVelocity(
            context, JacobianWrtVariable.kV, frame, p_FE, world, world
        )
        np.testing.assert_allclose(kinematics.jacobian, R_TW @ spatial[3:], atol=1e-14)
        h = 1e-6
        ahead, behind = At(q + h * v, v), At(q - h * v, v)
        np.testing.assert_allclose(
            kinematics.end_effector_velocity,
            (ahead.end_effector - behind.end_effector) / (2 * h),
            atol=1e-8,
        )
        np.testing.assert_allclose(
            kinematics.jacobian_dot_times_v,
            (ahead.jacobian - behind.jacobian) @ v / (2 * h),
            atol=1e-7,
        )
        np.testing.assert_allclose(
            kinematics.mass_matrix, plant.CalcMassMatrixViaInverseDynamics(context), atol=1e-12
        )
        # Inverse dynamics is M vdot + C v - (applied forces): at vdot = 0 and no applied
        # force it is C v; with the force elements (gravity) applied at v = 0 it is -tau_g.
        forces.SetZero()
        np.testing.assert_allclose(
            kinematics.bias, plant.CalcInverseDynamics(context, np.zeros(n), forces), atol=1e-12
        )
        plant.SetVelocities(context, np.zeros(n))
        forces.SetZero()
        plant.CalcForceElementsContribution(context, forces)
        np.testing.assert_allclose(
            -kinematics.gravity,
            plant.CalcInverseDynamics(context, np.zeros(n), forces),
            atol=1e-12,
        )
        # The public function goes through the same calculator from a context.
        plant.SetVelocities(context, v)
        public = task_kinematics.CalcTaskKinematics(
            plant, context, frame, p_FE.reshape(3, 1), X_TW
        )
        np.testing.assert_allclose(public.jacobian_dot_times_v, kinematics.jacobian_dot_times_v)


def _SlowSelect(selector, y, ydot, current):
    """`SelectFacet` with the compiled near case switched off (the Python rule alone)."""
    fast = selector._NearChoice
    selector._NearChoice = lambda *args: -1
    try:
        return selector.SelectFacet(y, ydot, current)
    finally:
        selector._NearChoice = fast


@pytest.mark.parametrize(
    "polytope, ridge_score",
    [
        (Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2]), "transversal"),
        (Polytope.box([0.1, 0.1, 0.1], [0.2, 0.2, 0.2]), "printed"),
        (Polytope.sphere([0.15, 0.15, 0.15], 0.05, 1200), "transversal"),
        (Polytope.sphere([0.15, 0.15, 0.15], 0.05, 12000), "transversal"),
    ],
)
def test_compiled_near_choice_matches_the_python_rule(polytope, ridge_score):
    selector = FacetSelector(
        polytope, period=0.01, dwell_time=0.15, epsilon=0.01, ridge_score=ridge_score
    )
    generator = np.random.default_rng(7)
    center = polytope.vertices.mean(axis=0)
    compared = near = 0
    for _ in range(300):
        # Points within a few mm of the surface, many near ridges and vertices.
        if generator.random() < 0.5:
            base = polytope.vertices[generator.integers(len(polytope.vertices))]
        else:
            base = polytope.facet_centroids[generator.integers(polytope.num_facets)]
        y = base + generator.normal(scale=0.004, size=3)
        y = center + (y - center) * (1 + generator.normal(scale=0.02))
        ydot = generator.normal(scale=0.02, size=3) * generator.choice([0.0, 0.1, 1.0])
        current = int(np.argmin(selector.FacetDistances(y, np.arange(polytope.num_facets))))
        if generator.random() < 0.3:  # sometimes a current facet that is not the nearest
            neighbours = np.flatnonzero(
                selector.FacetDistances(y, np.arange(polytope.num_facets)) <= 0.01
            )
            current = int(generator.choice(neighbours)) if len(neighbours) else current
        for hysteresis in [0.0, 0.001]:
            selector.hysteresis = hysteresis
            selector.hysteresis_speed = 0.005 if hysteresis else 0.0
            near += selector._NearChoice(y, ydot, current) >= 0
            assert selector.SelectFacet(y, ydot, current) == _SlowSelect(
                selector, y, ydot, current
            )
            compared += 1
    assert near > compared // 2  # the compiled case was exercised


@pytest.mark.parametrize("redesign_bound", [0.0, 0.5])
def test_compiled_path_command_matches_the_readable_law(redesign_bound):
    """NestedPathFollowing's compiled command (`NestedPathCommand`) against its readable
    parts: PathTransversalCommand, SpeedCommand and a solve of [drho; dvarpi] x = w - curv."""
    from polystab_drake import paths
    from polystab_drake.systems.facet_signal import PackPolytopeFacet
    from polystab_drake.systems.path_following import NestedPathFollowing

    plane = Polytope.box([-1.0, -1.0, -1.0], [1.0, -0.1, 1.0])
    circle = paths.CirclePath(plane, [0.075, -0.1, -0.15], 0.05)
    controller = NestedPathFollowing(
        circle, 0.01, ki=12.0, ki_speed=9.0, integral_limit=1e-3, redesign_bound=redesign_bound
    )
    facet = PackPolytopeFacet(plane, circle.facets[0])
    Q = plane.tangent_bases[circle.facets[0]]
    rng = np.random.default_rng(3)
    for _ in range(20):
        state = np.concatenate(
            [Q @ np.array([0.075, -0.1, -0.15]) + rng.uniform(-0.06, 0.06, 2), rng.normal(size=2)]
        )
        integral, speed_integral = rng.uniform(-2e-3, 2e-3), rng.uniform(-0.1, 0.1)
        c = circle.pieces[0].Evaluate(state[:2], Q)
        eta2 = state[2:]
        w = np.array(
            [
                controller.PathTransversalCommand(
                    c.transversal_error, c.transversal_error_gradient @ eta2, integral
                ),
                controller.SpeedCommand(
                    c.arc_length_gradient @ eta2 - controller.speed, speed_integral
                ),
            ]
        )
        curvature = [eta2 @ c.transversal_error_hessian @ eta2, eta2 @ c.arc_length_hessian @ eta2]
        expected = np.linalg.solve(
            np.vstack([c.transversal_error_gradient, c.arc_length_gradient]), w - curvature
        )
        np.testing.assert_allclose(
            controller.CalcCommand(state, facet, integral, speed_integral),
            expected,
            rtol=1e-12,
            atol=1e-12,
        )
