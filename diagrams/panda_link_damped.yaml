# Damped motion over a real CAD part (issue 23, docs/nonconvex.md): the collision mesh of the
# Franka Panda's fourth link from example-robot-data (`package://example-robot-data/...`,
# the [arms] extra: 300 triangles, no two coplanar, so 300 facets, 15 of its ridges concave),
# taken as it is. Our arm starts 2 cm above the link's top at 5.8 cm/s; the transversal PD
# (100 / 20) pulls it onto the surface and the tangential law only damps (0.5 1/s), so it
# slides over a few dozen small facets, convex and concave ridges, and comes to rest on the
# surface. Measured: tests/test_nonconvex.py, docs/nonconvex.md.
name: panda_link_damped
description: Damped motion over the Panda's link 4 collision mesh (300 facets, 15 concave ridges).
polytope: !MeshFile
  filename: package://example-robot-data/robots/panda_description/meshes/collision/link4.stl
task_frame:
  translation: [0.35, 0.0, 0.2]
initial_end_effector_position: [0.0, 0.0, 0.13]
initial_end_effector_velocity: [0.05, 0.03, 0.0]
duration: 10.0
control_period: 0.01
transversal: !PD {kp: 100.0, kd: 20.0}
tangential: !DampedMotion {damping: 0.5}
redundant:
  joints: [3]
  kp: 16.0
  kd: 8.0
selection:
  dwell_time: 0.15
  epsilon: 0.01
