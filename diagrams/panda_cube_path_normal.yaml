# The cube's meridian (cube_path, thesis section 5.2.2) on a Franka Panda with the tool held
# normal to each side it paints (issue: the tool normal to the surface; docs/arms.md, "The
# tool axis"). The tool axis (z of panda_link8, the flange normal) is held along the
# selected facet's inward normal: two more feedback-linearized outputs stacked under the
# point task in the null-space solve, so the point loop stays the thesis's and the axis
# angles follow their own PD (double pole at -4). After each switch the target turns to the
# new side's normal over blend_time (a quintic: 90 degrees in 0.5 s, peak 5.9 rad/s).
#
# Three sides, not the closed loop: holding the axis normal to all four sides turns the
# flange 360 degrees about the vertical, more than the Panda's joint ranges allow in one
# go (sequential IK along the whole loop touches a limit for every placement tried). The
# cube sits centred over the base's axis (joint 1 carries the turn), yawed 150 degrees so
# the three sides run joint 1 through the middle of its range; from 4 cm outside the +x side
# the tip goes +x -> -y -> -x -> +y in 6.5 s, crossing three ridges.
#
# Measured (10 ms, sampled-data torque): switches at 0.97, 3.04, 5.01 s; the axis within
# 0.010 degrees of the side's normal from 1 s after each switch to the next, within 0.027
# degrees of its (turning) target throughout; peak axis rate 5.88 rad/s and acceleration
# 36.9 rad/s^2 at the ridges (the blend's 1.875 and 5.77 x 90 degrees / 0.5 s); no torque
# saturation (largest 21 N m, joint 3); the distance from the path no worse than the same
# run without the axis held (4.14 against 4.23 mm). See tests/test_tool_orientation.py.
name: panda_cube_path_normal
description: Franka Panda on three sides of the cube's meridian, the tool normal to each side.
arm: !Urdf
  filename: package://example-robot-data/robots/panda_description/urdf/panda.urdf
  end_effector_frame: panda_link8
  end_effector_offset: [0.0, 0.0, 0.10]
  base_frame: panda_link0
  weld_joints: [panda_finger_joint1, panda_finger_joint2]
polytope: !Box
  lower: [0.1, 0.1, 0.1]
  upper: [0.2, 0.2, 0.2]
task_frame:
  translation: [0.2049, 0.0549, 0.30]
  rpy_degrees: [0.0, 0.0, 150.0]
initial_end_effector_position: [0.24, 0.13, 0.15]
duration: 6.5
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
tool_orientation: !NormalToFacet
  axis: [0.0, 0.0, 1.0]
  kp: 16.0
  kd: 8.0
  blend_time: 0.5
selection:
  dwell_time: 0.15
  epsilon: 0.01
