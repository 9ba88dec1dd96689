"""Any fully actuated arm: URDFs in the wild, null-space redundancy, computed placement and
start (docs/arms.md). The Panda and UR5 tests need the [arms] extra (example-robot-data)."""

import dataclasses as dc
import textwrap
from pathlib import Path

import numpy as np
import pytest
from conftest import DIAGRAMS
from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
from pydrake.systems.framework import DiagramBuilder

import polystab_drake as ps
from polystab_drake import metrics
from polystab_drake.arm_model import AddArmFromFile, ArmModelError, ExampleRobotDataRoot
from polystab_drake.systems.task_kinematics import NullSpaceAccelerations

MODELS = Path(__file__).resolve().parents[1] / "models"
needs_arms = pytest.mark.skipif(
    ExampleRobotDataRoot() is None,
    reason="example-robot-data is not installed (pip install -e '.[arms]')",
)

PANDA = """
arm: !Urdf
  filename: package://example-robot-data/robots/panda_description/urdf/panda.urdf
  end_effector_frame: panda_link8
  end_effector_offset: [0.0, 0.0, 0.10]
  base_frame: panda_link0
  weld_joints: [panda_finger_joint1, panda_finger_joint2]
"""
UR5 = """
arm: !Urdf
  filename: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
  end_effector_frame: tool0
  end_effector_offset: [0.0, 0.0, 0.05]
  base_frame: base_link
"""
THREE = """
arm: !Urdf
  filename: package://polystab_drake/models/polystab_arm3.urdf
  end_effector_frame: end_effector
  base_frame: base_link
"""
GANTRY = """
arm: !Urdf
  filename: package://polystab_drake/models/gantry_arm.urdf
  end_effector_frame: end_effector
  base_frame: base_link
"""
ON_ONE_FACET = """
name: {name}
polytope: !Box {{lower: [0.1, 0.1, 0.1], upper: [0.2, 0.2, 0.2]}}
selection: {{fixed_facet_normal: [1.0, 0.0, 0.0]}}
task_frame: !Auto {{}}
initial_end_effector_position: [0.23, 0.15, 0.15]
control_period: 0.0
log_period: 0.01
transversal: !PD {{kp: 9.0, kd: 6.0}}
tangential: !DampedMotion {{damping: 1.0}}
simulator: {{integration_scheme: runge_kutta5, accuracy: 1.0e-10, max_step_size: 0.01}}
"""

ARMS = [
    pytest.param("panda", PANDA, marks=needs_arms),
    pytest.param("ur5", UR5, marks=needs_arms),
    pytest.param("three_joint", THREE),
    pytest.param("gantry", GANTRY),  # three prismatic axes and a wrist: no shoulder
]


def _OnOneFacet(name, arm):
    return ps.LoadScenario(data=ON_ONE_FACET.format(name=name) + arm)


@pytest.mark.parametrize("name, arm", ARMS)
def test_transversal_loop_is_exactly_linear_on_any_arm(name, arm):
    """Continuous control on a fixed facet: xi1 follows the closed form of
    xi'' = -9 xi - 6 xi' (a double pole at -3) to 1e-6 m over 5 s."""
    log = ps.simulate(_OnOneFacet(name, arm), duration=5.0)
    t = log.time
    x0, v0 = log.transversal_state[0]
    expected = (x0 + (v0 + 3.0 * x0) * t) * np.exp(-3.0 * t)
    assert abs(x0) > 0.02  # it starts 3 cm off
    assert np.max(np.abs(log.transversal_state[:, 0] - expected)) < 1e-6


@pytest.mark.parametrize("name, arm", ARMS[:2])
def test_null_space_posture_puts_no_acceleration_on_the_end_effector(name, arm):
    """Through the real diagram: two postures give different joint accelerations but the
    same end-effector acceleration, to 1e-9 m/s^2, at random states."""
    scenario = _OnOneFacet(name, arm)
    built = ps.BuildPolytopeStabilization(scenario)
    q0 = np.asarray(built.resolved_scenario.initial_positions)
    moved = dc.replace(
        built.resolved_scenario, redundant=ps.scenarios.NullSpace(posture=list(q0 + 0.4), kp=30.0)
    )
    other = ps.BuildPolytopeStabilization(moved)
    rng = np.random.default_rng(3)
    largest_joint_difference = 0.0
    for _ in range(5):
        x = np.concatenate([q0 + rng.uniform(-0.1, 0.1, len(q0)), rng.uniform(-0.3, 0.3, len(q0))])
        accelerations = []
        for b in (built, other):
            context = b.diagram.CreateDefaultContext()
            b.plant.SetPositionsAndVelocities(b.plant.GetMyMutableContextFromRoot(context), x)
            qdd = b.diagram.EvalTimeDerivatives(context).get_vector().CopyToVector()[-len(q0) :]
            linearization = b.subsystem("feedback_linearization")
            kinematics = linearization.EvalTaskKinematics(
                linearization.GetMyContextFromRoot(context)
            )
            accelerations.append(
                (qdd, kinematics.jacobian @ qdd + kinematics.jacobian_dot_times_v)
            )
        (qdd_a, ydd_a), (qdd_b, ydd_b) = accelerations
        largest_joint_difference = max(largest_joint_difference, np.max(np.abs(qdd_a - qdd_b)))
        assert np.max(np.abs(ydd_a - ydd_b)) < 1e-9
    assert largest_joint_difference > 0.1  # the posture does move the joints


def test_null_space_projector_is_exact():
    rng = np.random.default_rng(0)
    for n in (3, 6, 7):
        J = rng.normal(size=(3, n))
        A = rng.normal(size=(n, n))
        M = A @ A.T + n * np.eye(n)
        task = rng.normal(size=3)
        qdd = NullSpaceAccelerations(J, M, task, rng.normal(size=n))
        np.testing.assert_allclose(J @ qdd, task, atol=1e-12)


@needs_arms
def test_panda_cube_path_runs_the_meridian():
    log = ps.simulate(ps.LoadScenario(filename=DIAGRAMS / "panda_cube_path.yaml"))
    facets = [to for _, _, to in log.switches]
    assert set(facets) >= {0, 1, 2, 3} and len(facets) >= 5  # a full loop of the sides
    distance = metrics.PathDistances(log.path, log.end_effector)
    away = metrics.AwayFromSwitches(log, 0.5, start=log.switch_times[1])
    print(f"panda: path max {np.max(distance[away]) * 1e3:.3f} mm away from switches")
    assert np.max(distance[away]) < 1e-3
    assert log.saturated_time == 0.0


@needs_arms
def test_ur5_sphere_ends_on_the_surface_at_rest():
    log = ps.simulate(ps.LoadScenario(filename=DIAGRAMS / "ur5_sphere_damped_12000.yaml"))
    assert len(log.switch_times) > 5  # it slides over facets
    assert log.distance_to_surface()[-1] < 1e-4
    assert np.linalg.norm(log.end_effector_velocity[-1]) < 1e-4


def test_a_gantry_is_placed_in_its_box_of_travel():
    """`!Auto` on an arm without a shoulder: no shell around one reaches the part, the
    workspace's candidates do, at the gantry's margin of 1 (its axes' unit columns)."""
    built = ps.BuildPolytopeStabilization(_OnOneFacet("gantry", GANTRY))
    assert built.placement_margin == pytest.approx(1.0, abs=1e-6)
    q0 = np.asarray(built.resolved_scenario.initial_positions)
    lower, upper = built.plant.GetPositionLowerLimits(), built.plant.GetPositionUpperLimits()
    assert np.all(q0[:3] > lower[:3] + 0.05) and np.all(q0[:3] < upper[:3] - 0.05)


def _LoadUrdf(tmp_path, text):
    """(plant, arm) of a URDF text, parsed with a scene graph (so its visuals' materials are
    read) and finalized."""
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    plant, _ = AddMultibodyPlantSceneGraph(DiagramBuilder(), 0.0)
    arm = AddArmFromFile(
        plant, str(path), end_effector_frame="end_effector", base_frame="base_link"
    )
    plant.Finalize()
    return plant, arm


GREY = '<material name="pedestal_grey"><color rgba="0.35 0.35 0.38 1"/></material>'
RED = '<material name="pedestal_grey"><color rgba="0.8 0.1 0.1 1"/></material>'


def test_a_material_defined_twice_is_merged_and_a_conflict_named(tmp_path):
    arm3 = (MODELS / "polystab_arm3.urdf").read_text()
    twice = arm3.replace(GREY, GREY + "\n  " + GREY.replace("0.35 1", "0.350 1.0"))
    assert twice.count('material name="pedestal_grey"><color') == 2
    plant, _ = _LoadUrdf(tmp_path, twice)  # Drake alone: "was previously defined"
    assert plant.num_actuators() == 3
    # A visual's own colour under a used name: that visual's (renamed), as ROS draws it.
    inline = arm3.replace('<material name="wrist_red"/>', RED)
    assert _LoadUrdf(tmp_path, inline)[0].num_actuators() == 3
    undefined = arm3.replace('<material name="wrist_red"/>', '<material name="nowhere"/>')
    assert _LoadUrdf(tmp_path, undefined)[0].num_actuators() == 3  # the default colour
    with pytest.raises(
        ArmModelError, match="arm.urdf: material 'pedestal_grey' is defined twice with"
    ):
        _LoadUrdf(tmp_path, arm3.replace(GREY, GREY + RED))


def test_actuators_follow_the_joints_whatever_the_transmissions_order(tmp_path):
    """Transmissions listed tip first (as so101.urdf does), one of a joint the file does not
    have, a mimic on a fixed joint: the actuators are in velocity order (B = I)."""
    text = (MODELS / "polystab_arm.urdf").read_text()
    head, _, rest = text.partition("  <transmission")
    blocks = ["  <transmission" + block for block in rest.split("  <transmission")]
    tail = blocks[-1][blocks[-1].index("</transmission>") + len("</transmission>") :]
    blocks[-1] = blocks[-1][: len(blocks[-1]) - len(tail)]
    cut = blocks[0].replace("joint1", "joint0")  # a transmission of a joint not in the file
    reordered = (head + cut + "".join(reversed(blocks)) + tail).replace(
        '<child link="end_effector"/>', '<child link="end_effector"/><mimic joint="joint3"/>'
    )
    assert reordered.index('"joint4_transmission"') < reordered.index('"joint1_transmission"')
    plant, arm = _LoadUrdf(tmp_path, reordered)
    np.testing.assert_array_equal(plant.MakeActuationMatrix(), np.eye(4))
    names = [plant.get_joint_actuator(i).name() for i in plant.GetJointActuatorIndices()]
    assert names == ["joint1_motor", "joint2_motor", "joint3_motor", "joint4_motor"]
    assert arm.added_actuators == [] and arm.joint_names == [
        "joint1",
        "joint2",
        "joint3",
        "joint4",
    ]


def test_a_urdf_in_a_temporary_folder(tmp_path):
    """No transmissions, a continuous joint, relative path, !Auto and an IK start."""
    (tmp_path / "arm.urdf").write_text((MODELS / "polystab_arm3.urdf").read_text())
    scenario_file = tmp_path / "scenario.yaml"
    scenario_file.write_text(
        textwrap.dedent(
            """
            name: temporary_arm
            arm: !Urdf {filename: arm.urdf, end_effector_frame: end_effector,
                        base_frame: base_link}
            polytope: !Box {lower: [0.1, 0.1, 0.1], upper: [0.2, 0.2, 0.2]}
            task_frame: !Auto {}
            initial_end_effector_position: [0.22, 0.15, 0.15]
            tangential: !DampedMotion {damping: 1.0}
            """
        )
    )
    scenario = ps.LoadScenario(filename=scenario_file)
    built = ps.BuildPolytopeStabilization(scenario)
    assert built.arm.added_actuators == ["joint1", "joint2", "joint3"]
    assert built.placement_margin > 0.05
    assert np.isinf(built.plant.GetPositionUpperLimits()[0])  # the continuous joint
    log = ps.simulate(scenario, duration=4.0)
    np.testing.assert_allclose(log.end_effector[0], [0.22, 0.15, 0.15], atol=1e-5)
    assert log.distance_to_surface()[-1] < 1e-3


def _Bad(tmp_path, arm, extra="initial_end_effector_position: [0.22, 0.15, 0.15]\n"):
    text = (
        "polytope: !Box {lower: [0.1, 0.1, 0.1], upper: [0.2, 0.2, 0.2]}\n"
        "task_frame: {translation: [0.2, -0.15, 0.15]}\n" + extra + arm
    )
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    return ps.LoadScenario(filename=path)


@pytest.mark.parametrize(
    "arm, extra, message",
    [
        (
            THREE.replace("end_effector_frame: end_effector", "end_effector_frame: tool"),
            None,
            r"no frame 'tool' in polystab_arm3.urdf; its frames: .*end_effector",
        ),
        (
            "arm: !Urdf {filename: broken.urdf, end_effector_frame: a, base_frame: b}",
            None,
            "broken.urdf is not a URDF file",
        ),
        (
            THREE.replace(
                "base_frame: base_link", "base_frame: base_link\n  weld_joints: [joint3]"
            ),
            None,
            "needs at least 3 actuated joints",
        ),
        (
            THREE,
            "task_frame: !Auto {}\npolytope: !Box {lower: [-2, -2, -2], upper: [2, 2, 2]}\n"
            "initial_end_effector_position: [0, 0, 2]\n",
            "no placement of the part",
        ),
        (
            THREE,
            "initial_end_effector_position: [3.0, 3.0, 3.0]\n",
            r"initial_end_effector_position: inverse kinematics cannot reach .* m from it",
        ),
        ("arm: !Urdf {filename: package://nobody/arm.urdf}", None, "package 'nobody'"),
    ],
    ids=["frame", "parse", "joints", "reach", "ik", "package"],
)
def test_bad_arms_are_named(tmp_path, arm, extra, message):
    (tmp_path / "broken.urdf").write_text("<robot name='x'><link name='a'>")
    if extra is None:
        scenario = _Bad(tmp_path, arm)
    else:
        scenario = _Bad(tmp_path, arm, extra)
    with pytest.raises(ps.ScenarioError, match=message):
        ps.BuildPolytopeStabilization(scenario)


@needs_arms
def test_mimic_joint_is_named():
    scenario = ps.LoadScenario(
        data=PANDA.replace("  weld_joints: [panda_finger_joint1, panda_finger_joint2]\n", "")
        + "initial_end_effector_position: [0.22, 0.15, 0.15]\n"
    )
    with pytest.raises(
        ps.ScenarioError, match="panda_finger_joint2 mimics joint panda_finger_joint1"
    ):
        ps.BuildPolytopeStabilization(scenario)


def test_a_joint_past_its_limit_stops_the_run_with_its_name():
    scenario = ps.LoadScenario(filename=DIAGRAMS / "plane_point.yaml")
    scenario = dc.replace(
        scenario,
        initial_velocities=[0.0, 0.0, 0.0, 12.0],
        redundant=dc.replace(scenario.redundant, kp=0.01, kd=0.01),
    )
    with pytest.raises(ps.SimulationError, match=r"joint joint4 reached 2.00\d+ rad .* limits"):
        ps.simulate(scenario, duration=2.0)
