# The cube's meridian (cube_path, thesis section 5.2.2) on a Franka Panda (7 joints), from the
# example-robot-data package (pip install -e ".[arms]"). The part is placed by the factory
# (task_frame: !Auto: the translation that maximizes the smallest singular value of J over
# the cube and the path, within joint limits) and the start solved by Drake's
# InverseKinematics from the end-effector position: 4 cm outside the +x facet at the
# meridian's height, as in cube_path. The four redundant joints are resolved in the null space
# of J (a posture PD, dynamically consistent: no acceleration on y), so the thesis's TFL of
# (xi, eta) stays exact. The gripper's fingers (one a mimic joint) are welded.
# The controlled point is 10 cm beyond the flange (panda_link8), the tool's tip.
# See tests/test_arms.py.
name: panda_cube_path
description: Franka Panda on the cube's meridian, placed automatically; null-space posture.
arm: !Urdf
  filename: package://example-robot-data/robots/panda_description/urdf/panda.urdf
  end_effector_frame: panda_link8
  end_effector_offset: [0.0, 0.0, 0.10]
  base_frame: panda_link0
  weld_joints: [panda_finger_joint1, panda_finger_joint2]
polytope: !Box
  lower: [0.1, 0.1, 0.1]
  upper: [0.2, 0.2, 0.2]
task_frame: !Auto {}
initial_end_effector_position: [0.24, 0.13, 0.15]
duration: 20.0
control_period: 0.01
transversal: !PD {kp: 9.0, kd: 6.0}
tangential: !PathFollowing
  path: !Polyline
    way_points:
    - [0.1, 0.2, 0.15]
    - [0.2, 0.2, 0.15]
    - [0.2, 0.1, 0.15]
    - [0.1, 0.1, 0.15]
  speed: 0.05
  kp: 9.0
  kd: 6.0
  kd_speed: 6.0
redundant: !NullSpace {kp: 16.0, kd: 8.0}
selection:
  dwell_time: 0.15
  epsilon: 0.01
