# Damped motion along a U-channel's floor and a push up its wall (issue 23,
# docs/nonconvex.md): diagrams/meshes/u_channel.obj at a third of its size (10 cm wide, 5 cm
# tall, a floor 1.33 cm thick between two walls 1.33 cm thick, 6.67 cm along y), taken as it
# is (10 facets, two concave ridges where the floor meets the walls). Our arm starts on the
# floor at (0.04, 0.01, 0.0133) moving at 6 cm/s across it and along the channel; damping
# 1 1/s. At the right wall's foot the wall rises in front and the selector takes it before
# the ridge (within epsilon, approached); the end-effector slides on along the ridge and
# stops. At 2 s a 0.03 N push upwards for 0.12 s sends it 2 cm up the wall, where the damping
# stops it 1.6 cm below the wall's top (beyond epsilon of that convex ridge). Transversal PD
# 100 / 20 (poles at -10: the approach stopped on the wall's plane up to 10 cm/s,
# docs/nonconvex.md). Measured: tests/test_nonconvex.py, docs/nonconvex.md.
name: u_channel_push
description: Along a U-channel's floor into its wall (a concave ridge), then pushed up the wall.
polytope: !MeshFile
  filename: meshes/u_channel.obj
  scale: 0.3333333333333333
task_frame:
  translation: [0.3, -0.05, 0.25]
initial_end_effector_position: [0.04, 0.01, 0.013333333333333334]
initial_end_effector_velocity: [0.06, 0.02, 0.0]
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
  force: [0.0, 0.0, 0.03]
  start: 2.0
  end: 2.12
