# Painting a cap of the 12000-facet sphere (docs/painting.md, "Curved regions"): the UR5
# follows one coverage course over the facets within 25 degrees of the top, the nozzle held
# normal to the surface (the facet normals smoothed over 0.5 mm, as in ur5_sphere_normal).
# The cap (561 facets) is flattened into one chart (its largest stretch 2.7 %); the passes,
# their turns and the return leg are laid out in it and laid on the part facet by facet,
# straight on each facet and continuous across its ridges. 6 passes 7.3 mm apart (the
# footprint's spacing: a parabola of radius 6 mm at 5 cm) at 3 cm/s; the turns and the
# return leg run on the sphere around the cap, where the run starts at rest.
#
# The facets are 2.3 mm across: at 3 cm/s the tool crosses one every 77 ms, so the selector
# dwells 50 ms and its epsilon is 0.2 mm (the thesis's 0.15 s and 1 cm keep a facet 7 mm
# behind the tool, 0.55 mm off the sphere). The transversal poles are at -20: following the
# sphere at 3 cm/s needs v^2 / R = 18 mm/s^2 along the normal, which kp 9 leaves as a 2 mm
# offset.
#
# Measured (10 ms; tests/test_painting_curved.py): 248 switches; coverage 100 % of the
# interior at >= 90 % of the mean (45.5 um; flow / (v s) = 45.7 um); CV 2.5 %; while
# painting, within 0.12 mm of the sphere and 0.20 mm of the course, the nozzle within 0.02
# degrees of its true normal, the speed on the passes 1 cm from the turns within 0.52 %
# (95th percentile).
name: ur5_sphere_cap_paint
description: UR5 paints a cap of the 12000-facet sphere, the nozzle normal to the surface.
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
initial_end_effector_position: [0.12801701, 0.16762168, 0.19128583]
duration: 13.0
control_period: 0.01
transversal: !PD {kp: 400.0, kd: 40.0}
tangential: !Coverage
  facets: !AllFacetsFacing {direction: [0.0, 0.0, 1.0], within_degrees: 25.0}
  spacing: null
  speed: 0.03
  pattern: !Raster {direction: [1.0, 0.0, 0.0]}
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
