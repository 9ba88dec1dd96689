# Placement and the tool axis on a non-convex part (issue 23, docs/nonconvex.md): the Franka
# Panda, placed by `!Auto` (the placement samples the part's facet centroids and vertices,
# any part), holds the tool normal to the L-bracket of l_bracket_damped (half size) while it
# slides along the foot into the wall: at the concave ridge the tool turns 90 degrees, from
# down onto the foot to horizontal against the wall (blend 0.5 s). The same start and gains
# as l_bracket_damped (PD 100 / 20, damping 0.5). Measured: tests/test_nonconvex.py,
# docs/nonconvex.md.
name: panda_l_bracket_normal
description: Franka Panda into the L-bracket's inner corner, the tool turning normal to the wall.
arm: !Urdf
  filename: package://example-robot-data/robots/panda_description/urdf/panda.urdf
  end_effector_frame: panda_link8
  end_effector_offset: [0.0, 0.0, 0.10]
  base_frame: panda_link0
  weld_joints: [panda_finger_joint1, panda_finger_joint2]
polytope: !MeshFile
  filename: meshes/l_bracket.obj
  scale: 0.5
task_frame: !Auto {}
initial_end_effector_position: [0.07, 0.05, 0.02]
initial_end_effector_velocity: [-0.08, 0.01, 0.0]
duration: 8.0
control_period: 0.01
transversal: !PD {kp: 100.0, kd: 20.0}
tangential: !DampedMotion {damping: 0.5}
redundant: !NullSpace {kp: 16.0, kd: 8.0}
tool_orientation: !NormalToFacet
  axis: [0.0, 0.0, 1.0]
  kp: 16.0
  kd: 8.0
  blend_time: 0.5
selection:
  dwell_time: 0.15
  epsilon: 0.01
