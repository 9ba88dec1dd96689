# The cap of ur5_sphere_cap_paint painted along a double spiral (docs/painting.md, "The
# spiral"): half circles about two centres 7.3 mm apart, out from the cap's centre and back
# in between its own rings, the rings one spacing apart and the travel direction never
# jumping; the whole loop painted, from two half circles before its end (the start).
name: ur5_sphere_cap_spiral
description: UR5 paints the cap of ur5_sphere_cap_paint along a double spiral.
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
initial_end_effector_position: [0.13545286, 0.14993744, 0.19781748]
duration: 17.5
control_period: 0.01
transversal: !PD {kp: 400.0, kd: 40.0}
tangential: !Coverage
  facets: !AllFacetsFacing {direction: [0.0, 0.0, 1.0], within_degrees: 25.0}
  spacing: null
  speed: 0.03
  pattern: !Spiral {direction: [1.0, 0.0, 0.0]}
  clearance: 0.015
  kp: 100.0
  kd: 20.0
  kd_speed: 6.0
redundant: !NullSpace {kp: 16.0, kd: 8.0}
tool_orientation: !NormalToFacet
  axis: [0.0, 0.0, 1.0]
  kp: 16.0
  kd: 8.0
  smoothing: 0.0005
selection:
  dwell_time: 0.05
  epsilon: 0.0002
spray:
  footprint: !Beta {radius: 0.006, beta: 2.0}
  flow: 1.0e-8
  distance: 0.05
simulator:
  integration_scheme: runge_kutta3
  accuracy: 1.0e-4
  max_step_size: 0.01
