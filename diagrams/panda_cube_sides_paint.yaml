# Painting three sides of the cube (docs/painting.md, "Several facets"): the Franka Panda
# follows one coverage course over the +x, -y and -x sides (`tangential: !Coverage` with
# three facets), 5 cm off the part (`standoff`), the nozzle held normal to each side
# (`tool_orientation`). Each pass runs round the three sides, crossing two ridges; 8 passes
# 18.2 mm apart (the footprint's spacing: a parabola of radius 15 mm at 5 cm), from 1.4 cm
# below the sides to 1.4 cm above them, at 10 cm/s, joined by half circles on the +x and -x
# sides and closed by a return leg on the +x side, where the arm starts at rest. The cube
# sits centred over the base's axis, yawed 150 degrees as in panda_cube_path_normal.
#
# The trigger: the gun closes while the nozzle turns to a new side after a switch (more
# than 1 degree off the selected side's normal) and while it aims more than 15 mm beyond the
# part. At 10 cm/s the turn (blend_time 0.5 s) takes 5 cm of travel: the standoff, so the
# nozzle is aimed back on the part when the turn ends and nothing is lost at the ridges.
# The transversal gains are stiffer than the thesis's (poles at -10): at 10 cm/s the
# thesis's -3 leaves the grown part's corners by 19 mm at each switch, these by 4 mm.
#
# Measured (10 ms; tests/test_painting.py): 16 switches; coverage 100 % of the interior at
# >= 90 % of the mean (56.6 um; flow / (v s) = 54.8 um); CV 3.5 %; the standoff within
# 0.11 mm and the nozzle within 0.027 degrees of the normal 0.5 s from switches; the speed
# on the passes 0.5 s from switches and 1.5 cm from the turns within 0.08 % at the 95th
# percentile, 2.7 % at worst.
name: panda_cube_sides_paint
description: Franka Panda paints three sides of the cube at a 5 cm standoff, the nozzle normal.
arm: !Urdf
  filename: package://example-robot-data/robots/panda_description/urdf/panda.urdf
  end_effector_frame: panda_link8
  end_effector_offset: [0.0, 0.0, 0.10]
  base_frame: panda_link0
  weld_joints: [panda_finger_joint1, panda_finger_joint2]
polytope: !Box
  lower: [0.1, 0.1, 0.1]
  upper: [0.2, 0.2, 0.2]
standoff: 0.05
task_frame:
  translation: [0.2049, 0.0549, 0.30]
  rpy_degrees: [0.0, 0.0, 150.0]
initial_end_effector_position: [0.25, 0.19851695, 0.08615466]
duration: 47.0
control_period: 0.01
transversal: !PD {kp: 100.0, kd: 20.0}
tangential: !Coverage
  facets: [1, 2, 0]
  spacing: null
  speed: 0.1
  pattern: !Raster {direction: [-1.0, 0.0, 0.0]}
  clearance: 0.015
  kp: 9.0
  kd: 6.0
  kd_speed: 15.0
redundant: !NullSpace {kp: 16.0, kd: 8.0}
tool_orientation: !NormalToFacet
  axis: [0.0, 0.0, 1.0]
  kp: 16.0
  kd: 8.0
  blend_time: 0.5
selection:
  dwell_time: 0.15
  epsilon: 0.01
spray:
  footprint: !Beta {radius: 0.015, beta: 2.0}
  flow: 1.0e-7
  distance: 0.05
  close_beyond_degrees: 1.0
  close_beyond_edge: 0.015
