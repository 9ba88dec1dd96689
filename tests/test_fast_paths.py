"""The per-step fast paths compute the same numbers as the plain functions they replace."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant

import polystab_drake.systems.selector as selector_module
from polystab_drake.arm import END_EFFECTOR_FRAME, AddArm
from polystab_drake.geometry import Polytope
from polystab_drake.systems import feedback_linearization as fl
from polystab_drake.systems.selector import FacetSelector


def test_task_kinematics_calculator_matches_calc_task_kinematics():
    plant = MultibodyPlant(0.0)
    AddArm(plant)
    plant.Finalize()
    frame = plant.GetFrameByName(END_EFFECTOR_FRAME)
    X_TW = RigidTransform(RollPitchYaw(0.3, -0.2, 0.7), [0.2, -0.15, 0.15]).inverse()
    p_FE = np.array([0.01, -0.02, 0.03])
    calculator = fl._TaskKinematicsCalculator(plant, frame, p_FE, X_TW)
    fast_context, context = plant.CreateDefaultContext(), plant.CreateDefaultContext()
    generator = np.random.default_rng(3)
    for _ in range(5):
        state = generator.uniform(-1.0, 1.0, plant.num_multibody_states())
        plant.SetPositionsAndVelocities(context, state)
        expected = fl.CalcTaskKinematics(plant, context, frame, p_FE.reshape(3, 1), X_TW)
        fast = calculator.Calc(fast_context, state)
        for field in expected.__dataclass_fields__:
            np.testing.assert_allclose(
                getattr(fast, field), getattr(expected, field), rtol=1e-14, atol=1e-14
            )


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
def test_compiled_near_choice_matches_the_python_rule(polytope, ridge_score, monkeypatch):
    if polytope.num_facets == 1200:
        # Candidates from the centroid grid (as above the scan threshold), not the full scan.
        monkeypatch.setattr(selector_module, "SCAN_ALL_FACETS", 0)
    selector = FacetSelector(
        polytope, period=0.01, dwell_time=0.15, epsilon=0.01, ridge_score=ridge_score
    )
    assert (selector._centroid_grid is None) == (polytope.num_facets <= 6)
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


def test_centroid_grid_candidates_hold_every_centroid_within_the_radius():
    generator = np.random.default_rng(11)
    centroids = generator.uniform(-0.05, 0.05, (5000, 3))
    grid = selector_module.CentroidGrid(centroids, 0.012)
    for y in generator.uniform(-0.08, 0.08, (200, 3)):
        candidates = grid.Candidates(y)
        assert len(np.unique(candidates)) == len(candidates)
        within = np.flatnonzero(np.linalg.norm(centroids - y, axis=1) <= 0.012)
        assert set(within) <= set(candidates.tolist())
    assert len(grid.Candidates(np.array([1.0, 0.0, 0.0]))) == 0  # far outside: none
