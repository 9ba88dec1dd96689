"""Tests for the polystab arm model and its kinematics helpers (polystab_drake.arm)."""

import numpy as np
import pytest
from pydrake.math import RigidTransform, RollPitchYaw
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph, MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.systems.framework import DiagramBuilder

import polystab_drake.arm as arm
from polystab_drake.systems.task_kinematics import TaskKinematicsCalculator

# Per-link masses as documented in models/README.md (kg).
DOCUMENTED_MASSES = {"link1": 2.0, "link2": 2.1, "link3": 0.8, "link4": 0.2}
DOCUMENTED_LENGTHS = {"shoulder_height": 0.30, "upper_arm": 0.30, "forearm": 0.25, "wrist": 0.09}


@pytest.fixture(scope="module")
def plant():
    return arm.MakeArmPlant()


@pytest.fixture
def context(plant):
    return plant.CreateDefaultContext()


def test_structure(plant):
    assert plant.num_positions() == 4
    assert plant.num_velocities() == 4
    assert plant.num_actuators() == 4
    np.testing.assert_array_equal(plant.MakeActuationMatrix(), np.eye(4))
    assert plant.HasFrameNamed(arm.END_EFFECTOR_FRAME)
    assert plant.GetFrameByName(arm.END_EFFECTOR_FRAME).name() == "end_effector"


def test_no_joint_damping(plant):
    for index in plant.GetJointIndices():
        joint = plant.get_joint(index)
        if joint.num_velocities() > 0:
            np.testing.assert_array_equal(joint.default_damping_vector(), 0.0)


def test_limits(plant):
    effort = [plant.get_joint_actuator(i).effort_limit() for i in plant.GetJointActuatorIndices()]
    np.testing.assert_allclose(effort, [40.0, 40.0, 15.0, 5.0])
    assert np.all(plant.GetPositionLowerLimits() < 0)
    assert np.all(plant.GetPositionUpperLimits() > 0)
    assert np.all(np.isfinite(plant.GetVelocityUpperLimits()))


def test_masses(plant, context):
    for name, mass in DOCUMENTED_MASSES.items():
        assert plant.GetBodyByName(name).default_mass() == pytest.approx(mass)
    assert sum(DOCUMENTED_MASSES.values()) == pytest.approx(5.1)  # moving mass
    assert plant.GetBodyByName("base_link").default_mass() == pytest.approx(5.0)
    assert plant.CalcTotalMass(context) == pytest.approx(5.1 + 5.0)  # with the pedestal


def _SolidCylinder(mass, radius, length, axis):
    """Rotational inertia (about its centre) of a solid cylinder along `axis` (0, 1, 2)."""
    inertia = np.full(3, mass * (3 * radius**2 + length**2) / 12)
    inertia[axis] = mass * radius**2 / 2
    return np.diag(inertia)


def _Combine(parts):
    """Mass, centre of mass and inertia about it of (mass, centre, inertia) parts."""
    mass = sum(m for m, _, _ in parts)
    centre = sum(m * np.asarray(c) for m, c, _ in parts) / mass
    inertia = np.zeros((3, 3))
    for part_mass, part_centre, part_inertia in parts:
        offset = np.asarray(part_centre) - centre
        inertia += part_inertia + part_mass * (
            offset @ offset * np.eye(3) - np.outer(offset, offset)
        )
    return mass, centre, inertia


# The documented geometry of models/README.md: link tubes along z, motors along y.
DOCUMENTED_PARTS = {
    "link1": [(2.0, (0, 0, 0.05), _SolidCylinder(2.0, 0.06, 0.10, 2))],
    "link2": [
        (1.5, (0, 0, 0.15), _SolidCylinder(1.5, 0.03, 0.30, 2)),
        (0.6, (0, 0, 0.30), _SolidCylinder(0.6, 0.04, 0.06, 1)),
    ],
    "link3": [
        (0.5, (0, 0, 0.125), _SolidCylinder(0.5, 0.02, 0.25, 2)),
        (0.3, (0, 0, 0.25), _SolidCylinder(0.3, 0.03, 0.05, 1)),
    ],
    "link4": [(0.2, (0, 0, 0.045), _SolidCylinder(0.2, 0.015, 0.09, 2))],
}


@pytest.mark.parametrize("name", sorted(DOCUMENTED_PARTS))
def test_inertias_match_documented_geometry(plant, context, name):
    mass, centre, inertia = _Combine(DOCUMENTED_PARTS[name])
    body = plant.GetBodyByName(name)
    spatial_inertia = body.CalcSpatialInertiaInBodyFrame(context)
    assert spatial_inertia.get_mass() == pytest.approx(mass)
    np.testing.assert_allclose(spatial_inertia.get_com(), centre, atol=1e-6)
    about_com = spatial_inertia.Shift(spatial_inertia.get_com()).CalcRotationalInertia()
    np.testing.assert_allclose(about_com.CopyToFullMatrix3(), inertia, rtol=1e-4, atol=1e-9)


def test_zero_configuration_geometry(plant, context):
    # At q = 0 every link points straight up: the tip is at the sum of the lengths.
    p = plant.CalcPointsPositions(
        context, plant.GetFrameByName(arm.END_EFFECTOR_FRAME), np.zeros(3), plant.world_frame()
    )
    np.testing.assert_allclose(p[:, 0], [0, 0, sum(DOCUMENTED_LENGTHS.values())], atol=1e-12)


def test_mass_matrix_positive_definite(plant, context):
    rng = np.random.default_rng(0)
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    for _ in range(20):
        plant.SetPositions(context, rng.uniform(lower, upper))
        mass_matrix = plant.CalcMassMatrix(context)
        np.testing.assert_allclose(mass_matrix, mass_matrix.T, atol=1e-14)
        assert np.linalg.eigvalsh(mass_matrix).min() > 0


def test_add_arm_with_scene_graph_and_pose():
    builder = DiagramBuilder()
    plant, _ = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    X_WB = RigidTransform([1.0, 2.0, 0.5])
    instance = arm.AddArm(plant, X_WB)
    plant.Finalize()
    assert plant.num_actuators(instance) == 4
    context = plant.CreateDefaultContext()
    p = plant.CalcPointsPositions(
        context, plant.GetFrameByName(arm.END_EFFECTOR_FRAME), np.zeros(3), plant.world_frame()
    )
    np.testing.assert_allclose(p[:, 0], [1.0, 2.0, 0.5 + 0.94], atol=1e-12)


def test_configure_parser_resolves_url():
    parser = Parser(MultibodyPlant(time_step=0.0))
    arm.ConfigureParser(parser)
    arm.ConfigureParser(parser)  # twice is harmless
    assert parser.package_map().Contains("polystab_arm")
    assert arm.ARM_URL == "package://polystab_arm/polystab_arm.urdf"


def test_inverse_kinematics(plant, context):
    target = np.array([0.35, -0.1, 0.25])
    q = arm.SolveArmPositions(plant, context, target, 0.7, [0.0, 0.3, 1.8, 0.0])
    assert q[arm.WRIST_POSITION_INDEX] == 0.7
    assert np.all(q >= plant.GetPositionLowerLimits())
    assert np.all(q <= plant.GetPositionUpperLimits())
    plant.SetPositions(context, q)
    p = plant.CalcPointsPositions(
        context, plant.GetFrameByName(arm.END_EFFECTOR_FRAME), np.zeros(3), plant.world_frame()
    )
    assert np.linalg.norm(p[:, 0] - target) < 1e-9


def test_inverse_kinematics_restores_context(plant, context):
    q_before = np.array([0.1, 0.2, 0.3, 0.4])
    plant.SetPositions(context, q_before)
    arm.SolveArmPositions(plant, context, [0.3, 0.1, 0.3], 0.0, q_before)
    np.testing.assert_array_equal(plant.GetPositions(context), q_before)


def test_unreachable_target_raises(plant, context):
    with pytest.raises(
        ValueError, match=r"\[5\.0, 0\.0, 0\.3\].* \d+\.\d+ m from it.*q\[3\] held"
    ):
        arm.SolveArmPositions(plant, context, [5.0, 0.0, 0.3], 0.0, [0.0, 0.3, 1.8, 0.0])


def test_wrist_angle_outside_limits_raises(plant, context):
    with pytest.raises(ValueError, match="wrist"):
        arm.SolveArmPositions(plant, context, [0.3, 0.0, 0.3], 3.0, [0.0, 0.3, 1.8, 0.0])


def test_decoupling_matrix(plant, context):
    q = np.array([0.2, 0.3, 1.8, 0.5])
    decoupling = arm.DecouplingMatrixAt(plant, context, q)
    assert decoupling.shape == (4, 4)
    np.testing.assert_array_equal(decoupling[3], [0, 0, 0, 1])
    singular_values = arm.DecouplingMatrixSingularValues(plant, context, q)
    np.testing.assert_allclose(singular_values, np.linalg.svd(decoupling, compute_uv=False))
    # Straight up (q = 0) the yaw joint does not move the point: D is singular.
    assert arm.DecouplingMatrixSingularValues(plant, context, np.zeros(4))[-1] < 1e-12


def test_task_kinematics_in_world_are_the_plants_own_numbers(plant, context):
    """In world (placement, IK) the calculator returns the plant's arrays bit for bit; in a
    task frame, y = X_TW p_WE and J = R_TW J_W."""
    frame, world = plant.GetFrameByName(arm.END_EFFECTOR_FRAME), plant.world_frame()
    kV = JacobianWrtVariable.kV
    p_FE = np.array([0.01, 0.0, 0.02])
    q = np.array([0.2, 0.3, 1.8, 0.5])
    plant.SetPositions(context, q)
    p_WE = plant.CalcPointsPositions(context, frame, p_FE, world)[:, 0]
    J_W = plant.CalcJacobianTranslationalVelocity(context, kV, frame, p_FE, world, world)
    in_world = TaskKinematicsCalculator(plant, frame, p_FE)
    np.testing.assert_array_equal(in_world.Position(context), p_WE)
    np.testing.assert_array_equal(in_world.Jacobian(context), J_W)
    np.testing.assert_array_equal(
        in_world.AngularJacobian(context),
        plant.CalcJacobianAngularVelocity(context, kV, frame, world, world),
    )
    R_WF = frame.CalcRotationMatrixInWorld(context).matrix()
    np.testing.assert_array_equal(in_world.Axis(context, [0.0, 0.0, 1.0]), R_WF[:, 2])
    X_TW = RigidTransform(RollPitchYaw(0.1, 0.2, 0.3), [0.2, -0.1, 0.3]).inverse()
    in_task = TaskKinematicsCalculator(plant, frame, p_FE, X_TW)
    np.testing.assert_allclose(in_task.Position(context), X_TW.multiply(p_WE), atol=1e-15)
    R_TW = X_TW.rotation().matrix()
    np.testing.assert_allclose(in_task.Jacobian(context), R_TW @ J_W, atol=1e-15)
    np.testing.assert_allclose(in_task.Axis(context, [0.0, 0.0, 1.0]), R_TW @ R_WF[:, 2])
    path = in_task.PositionsAt(context, [np.zeros(4), q])
    np.testing.assert_array_equal(path[1], in_task.Position(context))  # left at the last q
    plant.SetPositions(context, np.zeros(4))
    np.testing.assert_array_equal(path[0], in_task.Position(context))


@pytest.mark.parametrize("name", sorted(arm.RECOMMENDED_PLACEMENTS))
def test_recommended_placements(plant, context, name):
    placement = arm.RECOMMENDED_PLACEMENTS[name]
    translation = np.asarray(placement["task_frame_translation"])
    wrist = placement["wrist_angle"]
    lower, upper = plant.GetPositionLowerLimits(), plant.GetPositionUpperLimits()
    assert (
        placement["initial_positions"].keys() == placement["initial_end_effector_positions"].keys()
    )
    for start, q in placement["initial_positions"].items():
        q = np.asarray(q)
        assert q[arm.WRIST_POSITION_INDEX] == pytest.approx(wrist)
        assert np.all(q > lower + 0.3) and np.all(q < upper - 0.3), start
        # The documented joint positions put the end effector at the documented start.
        plant.SetPositions(context, q)
        p_W = plant.CalcPointsPositions(
            context,
            plant.GetFrameByName(arm.END_EFFECTOR_FRAME),
            np.zeros(3),
            plant.world_frame(),
        )[:, 0]
        p_T = np.asarray(placement["initial_end_effector_positions"][start])
        np.testing.assert_allclose(p_W - translation, p_T, atol=1e-6)
        sigma = arm.DecouplingMatrixSingularValues(plant, context, q)[-1]
        assert sigma >= arm.MIN_SINGULAR_VALUE_BOUND, (start, sigma)
    sigma = arm.DecouplingMatrixSingularValues(plant, context, placement["nominal_positions"])
    assert sigma[-1] >= arm.MIN_SINGULAR_VALUE_BOUND
    assert placement["min_singular_value"] >= arm.MIN_SINGULAR_VALUE_BOUND
