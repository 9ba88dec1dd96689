"""Every fixed-base arm in example-robot-data, as found (docs/arms.md): loaded, placed by
``task_frame: !Auto`` and run on a fixed facet under continuous control, where the transversal
loop is exactly linear, so xi1 follows the closed form of xi'' = -9 xi - 6 xi' to 1e-6 m.
Needs the [arms] extra (example-robot-data)."""

from dataclasses import dataclass, field

import numpy as np
import pytest
from test_arms import ON_ONE_FACET  # like plane_point.yaml: a facet, 3 cm off, PD 9 / 6

import polystab_drake as ps
from polystab_drake import metrics
from polystab_drake.arm_model import ExampleRobotDataRoot

ROOT = ExampleRobotDataRoot()
pytestmark = pytest.mark.skipif(
    ROOT is None, reason="example-robot-data is not installed (pip install -e '.[arms]')"
)


@dataclass
class Arm:
    """How a scenario names an arm of the package: `arm: !Urdf {...}`'s fields."""

    end_effector_frame: str
    base_frame: str
    weld_joints: list[str] = field(default_factory=list)  # grippers, the other arm, a head
    held_joints: list[int] | None = None  # held by the redundant PD (default: null space)

    def Yaml(self, file: str) -> str:
        text = ARM.format(file=file, arm=self)
        if self.held_joints is not None:
            text += f"redundant: !SelectedJoints {{joints: {self.held_joints}}}\n"
        return text


_PANDA = Arm("panda_hand_tcp", "panda_link0", ["panda_finger_joint1", "panda_finger_joint2"])
_UR = Arm("tool0", "base_link")
_BAXTER_WELDS = ["head_pan"] + [
    f"left_{joint}" for joint in ("s0", "s1", "e0", "e1", "w0", "w1", "w2")
]
_BAXTER_WELDS += [f"{side}_gripper_{finger}_finger_joint" for side in "lr" for finger in "lr"]

# The fixed-base arms, by URDF (under robots/): all 1-DOF joints not welded are actuated,
# by their <transmission> or, without one, by polystab_drake (docs/arms.md).
ARMS = {
    "baxter_description/urdf/baxter.urdf": Arm("right_gripper", "base", _BAXTER_WELDS),
    "finger_edu_description/robots/finger_edu.urdf": Arm("finger_tip_link", "base_link"),
    "kinova_description/robots/kinova.urdf": Arm("j2s6s200_end_effector", "base"),
    "panda_description/urdf/panda.urdf": _PANDA,
    "panda_description/urdf/panda_collision.urdf": _PANDA,
    "so_arm_description/urdf/so100.urdf": Arm("gripper", "base", ["gripper"]),
    "so_arm_description/urdf/so101.urdf": Arm("gripper_frame_link", "base_link", ["gripper"]),
    # Its end-effector frame is the wrist's centre, which the light wrist joints barely move:
    # in the null space they swing to their limits; held, they stay.
    "talos_data/robots/talos_left_arm.urdf": Arm(
        "wrist_left_ft_tool_link", "arm_left_1_link", ["gripper_left_joint"], [3, 4, 5]
    ),
    "ur_description/urdf/ur10_joint_limited_robot.urdf": _UR,
    "ur_description/urdf/ur10_robot.urdf": _UR,
    "ur_description/urdf/ur3_gripper.urdf": _UR,
    "ur_description/urdf/ur3_joint_limited_robot.urdf": _UR,
    "ur_description/urdf/ur3_robot.urdf": _UR,
    "ur_description/urdf/ur5_gripper.urdf": _UR,
    "ur_description/urdf/ur5_joint_limited_robot.urdf": _UR,
    "ur_description/urdf/ur5_robot.urdf": _UR,
    "xarm_description/urdf/xarm7.urdf": Arm("link_eef", "link_base"),
    "z1_description/urdf/z1.urdf": Arm("gripperStator", "link00", ["jointGripper"]),
}

_QUADRUPED = "a quadruped: a floating base (the controller needs a base welded to the world)"
_HUMANOID = "a humanoid: a floating base"
_MOBILE = "a mobile manipulator: its arms ride a wheeled, floating base"
_FLYING = "an aerial robot: a floating base"
# Everything else in the package, and why it is not a fixed-base arm of >= 3 joints.
NOT_ARMS = {
    "a1_description/urdf/a1.urdf": _QUADRUPED,
    "alex_description/urdf/alex_nub_hands.urdf": _HUMANOID,
    "alex_description/urdf/alex_psyonic_hands.urdf": _HUMANOID,
    "alex_description/urdf/alex_sake_hands.urdf": _HUMANOID,
    "alexander_description/urdf/alexander_v1.lowerBodyOnly.urdf": _HUMANOID,
    "allegro_hand_description/urdf/allegro_left_hand.urdf": "a hand: 4-joint fingers on a palm",
    "allegro_hand_description/urdf/allegro_right_hand.urdf": "a hand: 4-joint fingers on a palm",
    "anymal_b_simple_description/robots/anymal-kinova.urdf": _QUADRUPED + ", carrying an arm",
    "anymal_b_simple_description/robots/anymal.urdf": _QUADRUPED,
    "anymal_c_simple_description/urdf/anymal.urdf": _QUADRUPED,
    "asr_twodof_description/urdf/TwoDofs.urdf": "two joints (a point task needs three)",
    "b1_description/urdf/b1-z1.urdf": _QUADRUPED + ", carrying an arm",
    "b1_description/urdf/b1.urdf": _QUADRUPED,
    "bolt_description/robots/bolt.urdf": "a biped: a floating base",
    "borinot_description/urdf/borinot_flying_arm_2.urdf": _FLYING + " (a drone with an arm)",
    "centauro_description/urdf/centauro.urdf": _HUMANOID + " on four legs",
    "double_pendulum_description/urdf/double_pendulum.urdf": "two joints",
    "double_pendulum_description/urdf/double_pendulum_continuous.urdf": "two joints",
    "double_pendulum_description/urdf/double_pendulum_simple.urdf": "two joints",
    "g1_description/urdf/g1_29dof_rev_1_0.urdf": _HUMANOID,
    "g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf": _HUMANOID,
    "go1_description/urdf/go1.urdf": _QUADRUPED,
    "go2_description/urdf/go2.urdf": _QUADRUPED,
    "hector_description/robots/quadrotor_base.urdf": _FLYING + " without joints",
    "hextilt_description/urdf/hextilt_flying_arm_5.urdf": _FLYING + " (a drone with an arm)",
    "human_description/robots/human.urdf": _HUMANOID,
    "hyq_description/robots/hyq_no_sensors.urdf": _QUADRUPED,
    "icub_description/robots/icub.urdf": _HUMANOID,
    "icub_description/robots/icub_reduced.urdf": _HUMANOID,
    "iris_description/robots/iris.urdf": _FLYING + " (its joints are the rotors)",
    "iris_description/robots/iris_simple.urdf": _FLYING + " without joints",
    "laikago_description/urdf/laikago.urdf": _QUADRUPED,
    "pr2_description/urdf/pr2.urdf": _MOBILE,
    "quadruped_description/urdf/quadruped.urdf": _QUADRUPED,
    "romeo_description/urdf/romeo.urdf": _HUMANOID,
    "romeo_description/urdf/romeo_laas_small.urdf": _HUMANOID,
    "romeo_description/urdf/romeo_small.urdf": _HUMANOID,
    "simple_humanoid_description/urdf/simple_humanoid.urdf": _HUMANOID,
    "simple_humanoid_description/urdf/simple_humanoid_classical.urdf": _HUMANOID,
    "solo_description/robots/solo.urdf": _QUADRUPED,
    "solo_description/robots/solo12.urdf": _QUADRUPED,
    "talos_data/robots/talos_full_v2.urdf": _HUMANOID,
    "talos_data/robots/talos_full_v2_box.urdf": _HUMANOID,
    "talos_data/robots/talos_reduced.urdf": _HUMANOID,
    "talos_data/robots/talos_reduced_box.urdf": _HUMANOID,
    "talos_data/robots/talos_reduced_corrected.urdf": _HUMANOID,
    "tiago_description/robots/tiago.urdf": _MOBILE,
    "tiago_description/robots/tiago_dual.urdf": _MOBILE,
    "tiago_description/robots/tiago_no_hand.urdf": _MOBILE,
    "tiago_pro_description/robots/tiago_pro.urdf": _MOBILE,
    "ur_description/urdf/ur3.urdf": "an empty <robot> (a xacro stub without links)",
}

ARM = """
arm: !Urdf
  filename: package://example-robot-data/robots/{file}
  end_effector_frame: {arm.end_effector_frame}
  base_frame: {arm.base_frame}
  weld_joints: {arm.weld_joints}
"""


def test_every_urdf_of_the_package_is_an_arm_here_or_says_why_not():
    found = {str(path.relative_to(ROOT / "robots")) for path in (ROOT / "robots").rglob("*.urdf")}
    assert not ARMS.keys() & NOT_ARMS.keys()
    assert found == ARMS.keys() | NOT_ARMS.keys(), (
        f"new: {sorted(found - ARMS.keys() - NOT_ARMS.keys())}, "
        f"gone: {sorted((ARMS.keys() | NOT_ARMS.keys()) - found)}"
    )


@pytest.mark.parametrize("file", sorted(ARMS), ids=lambda file: file.rsplit("/", 1)[-1][:-5])
def test_every_fixed_base_arm_runs_the_transversal_loop_exactly(file):
    name = file.rsplit("/", 1)[-1][:-5]
    scenario = ps.LoadScenario(data=ON_ONE_FACET.format(name=name) + ARMS[file].Yaml(file))
    built = ps.BuildPolytopeStabilization(scenario)  # placed, its start solved
    plant = built.plant
    assert plant.num_actuators() == plant.num_velocities() >= 3
    assert np.array_equal(plant.MakeActuationMatrix(), np.eye(plant.num_actuators()))
    log = ps.simulate(built.scenario, duration=1.0)  # the resolved scenario: placed once
    assert abs(log.transversal_state[0, 0]) > 0.02  # it starts 3 cm off the facet
    assert metrics.ClosedLoopDeviation(log, 9.0, 6.0) < 1e-6
