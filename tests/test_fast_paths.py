"""The per-step fast paths compute the same numbers as the plain functions they replace."""

import numpy as np
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant

from polystab_drake.arm import END_EFFECTOR_FRAME, AddArm
from polystab_drake.systems import feedback_linearization as fl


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
