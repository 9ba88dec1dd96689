# Damped motion on the 12000-facet sphere (sphere_damped_12000, thesis example 4.3.1) on a
# Universal Robots UR5 (6 joints) with the tool axis held normal to the surface (docs/arms.md,
# "The tool axis"). On a finely faceted part the selected facet's normal is a staircase
# (neighbouring facets differ by ~2 degrees, and the selector, with its dwell, can lag the
# end-effector by several facets at speed), so the target is the normal smoothed over
# 0.5 mm (the soft maximum of the facet planes: a von Mises-Fisher average of the nearby
# facets' normals), a smooth field whose derivatives enter the linearization exactly.
# The part is placed by the factory with the axis held along the normal at every sampled
# point, the start solved with the axis on its target and the initial joint velocities
# turning it with the target (the UR5's 6 joints: 3 for the point, 2 for the axis, 1 for the
# posture). Measured (10 s, 10 ms): placement margin 0.166; 31 switches; the axis within
# 0.034 degrees of the smoothed normal throughout (0.020 after 1 s), which is within
# 0.014 degrees of the sphere's true normal; axis angle rates below 0.0023 rad/s (no
# chattering); ends 9e-9 m off the surface; no saturation. See tests/test_tool_orientation.py.
name: ur5_sphere_normal
description: UR5 on the sphere of 12000 facets, damped motion, the tool normal to the surface.
arm: !Urdf
  filename: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
  end_effector_frame: tool0
  end_effector_offset: [0.0, 0.0, 0.05]
  base_frame: base_link
polytope: !Sphere
  center: [0.15, 0.15, 0.15]
  radius: 0.05
  num_facets: 12000
task_frame: !Auto {}
initial_end_effector_position: [0.2, 0.2, 0.2]
initial_end_effector_velocity: [0.1903, 0.0, -0.0614]
duration: 10.0
control_period: 0.01
transversal: !PD {kp: 9.0, kd: 6.0}
tangential: !DampedMotion {damping: 1.0}
redundant: !NullSpace {kp: 16.0, kd: 8.0}
tool_orientation: !NormalToFacet
  axis: [0.0, 0.0, 1.0]
  kp: 16.0
  kd: 8.0
  smoothing: 0.0005
selection:
  dwell_time: 0.15
  epsilon: 0.01
simulator:
  integration_scheme: runge_kutta3
  accuracy: 1.0e-4
  max_step_size: 0.01
