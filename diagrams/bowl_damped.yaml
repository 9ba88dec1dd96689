# Damped motion inside a bowl, an open surface worked from its front side (issue 23,
# docs/nonconvex.md): diagrams/meshes/bowl.obj at half size (a faceted spherical cap of radius
# 7.5 cm, 13 cm across and 3.75 cm deep: a fan of 12 triangles and three rings of 12
# trapezoids, 48 facets), `solid: false`: the front side is the inside, where its triangles'
# normals face, and every ridge is concave from there. Our arm starts 1 cm above the bottom
# moving at 4.5 cm/s across the bowl; the transversal PD (100 / 20) pulls it onto the surface
# and the tangential law only damps (1 1/s), so it slides up the bowl's side, crossing the
# rings' ridges (each rising in front), and comes to rest on the surface.
# Measured: tests/test_nonconvex.py, docs/nonconvex.md.
name: bowl_damped
description: Damped motion inside a faceted bowl (an open surface, every ridge concave).
polytope: !MeshFile
  filename: meshes/bowl.obj
  scale: 0.5
  solid: false
task_frame:
  translation: [0.35, 0.0, 0.25]
initial_end_effector_position: [0.01, 0.0, 0.01]
initial_end_effector_velocity: [0.04, 0.02, 0.0]
duration: 8.0
control_period: 0.01
transversal: !PD {kp: 100.0, kd: 20.0}
tangential: !DampedMotion {damping: 1.0}
redundant:
  joints: [3]
  kp: 16.0
  kd: 8.0
selection:
  dwell_time: 0.15
  epsilon: 0.01
