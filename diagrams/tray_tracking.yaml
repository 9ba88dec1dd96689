# Exosystem tracking across concave ridges (issue 23, docs/nonconvex.md): in the tray's
# pocket (tray_path's part) a reference runs rest to rest along the first wall (y = 0.02) to
# the inner corner, along the next wall (x = 0.08), then down it to the pocket's floor and
# across the floor: two concave ridges, the reference at rest on each (a way-point at every
# ridge crossing). cube_tracking's law (poles at -10 on every axis, the reference's normal
# part fed to the transversal PD 100 / 20), at 2 cm/s mean. The hysteresis speed 5 mm/s
# (cube_tracking uses 0): parked on a concave ridge with the reference at rest there, a
# threshold of 0 counts any creep towards the other facet as an approach and switches at
# every dwell (5 switches a ridge, measured). Measured: tests/test_nonconvex.py,
# docs/nonconvex.md.
name: tray_tracking
description: A rest-to-rest reference round the tray pocket's corner and down onto its floor.
polytope: !MeshFile
  filename: meshes/tray.obj
task_frame:
  translation: [0.3, -0.05, 0.25]
initial_end_effector_position: [0.05, 0.02, 0.025]
duration: 9.0
control_period: 0.01
transversal: !PD {kp: 100.0, kd: 20.0}
tangential: !Tracking
  way_points:
  - [0.05, 0.02, 0.025]
  - [0.08, 0.02, 0.025]
  - [0.08, 0.05, 0.025]
  - [0.08, 0.05, 0.01]
  - [0.05, 0.05, 0.01]
  speed: 0.02
  rest_at_way_points: true
  transversal_reference: true
  poles: [-10.0, -10.0, -10.0, -10.0]
redundant:
  joints: [3]
  kp: 16.0
  kd: 8.0
selection:
  dwell_time: 0.15
  epsilon: 0.01
