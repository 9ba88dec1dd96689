# Up a step: a concave ridge, then a convex one (issue 23, docs/nonconvex.md): the stepped
# part of diagrams/meshes/stepped.obj at half size (three steps 2.5 cm high and 5 cm deep,
# 10 cm along y), taken as it is (10 facets; concave ridges at the foot of each riser,
# convex ones at its top). Our arm starts on the lowest step at (0.13, 0.05, 0.025) moving
# at 6 cm/s towards the first riser; damping 1 1/s. The riser rises in front: the selector
# takes it before the ridge and its PD (100 / 20, poles at -10) stops the approach on its
# plane. At 2 s a 0.1 N push upwards for 0.12 s sends the end-effector up the riser and over
# its convex top ridge onto the middle step, where the damping stops it 8 mm past the ridge
# (a weaker push leaves it at rest on the ridge: the selector settles a point at rest past a
# convex ridge onto the other facet's plane, docs/nonconvex.md). Measured: tests/test_nonconvex.py, docs/nonconvex.md.
name: stepped_push
description: Along a step into its riser (a concave ridge), then pushed up over its top.
polytope: !MeshFile
  filename: meshes/stepped.obj
  scale: 0.5
task_frame:
  translation: [0.25, -0.05, 0.25]
initial_end_effector_position: [0.13, 0.05, 0.025]
initial_end_effector_velocity: [-0.06, 0.0, 0.0]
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
external_force:
  force: [0.0, 0.0, 0.1]
  start: 2.0
  end: 2.12
