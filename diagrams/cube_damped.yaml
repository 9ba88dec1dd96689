# Damped motion on a cube (thesis section 5.2.2 "Damped Motion", figure 5.14).
# The cube [0.1, 0.2]^3 (task frame, side 0.1 m; docs/thesis_corrections.md fixes the thesis's cube). The
# end-effector starts 3 cm above the top facet moving at 0.5 m/s along the surface; the
# transversal PD (9 / 6) pulls it onto the surface while the tangential controller only
# damps (v = -0.1 eta2 on every facet), so it slides over several facets, switching at the
# ridges (dwell 0.15 s, epsilon 0.01 m), and comes to rest on the surface.
# Placement: RECOMMENDED_PLACEMENTS["cube"] of polystab_drake/arm.py (the decoupling
# matrix's smallest singular value stays above 0.19 m over the whole surface, wrist at 0).
name: cube_damped
description: Cube [0.1, 0.2]^3, damping 0.1, initial speed 0.5 m/s along the surface, start 3 cm off.
polytope: !Box
  lower: [0.1, 0.1, 0.1]
  upper: [0.2, 0.2, 0.2]
task_frame:
  translation: [0.2, -0.15, 0.15]
# End-effector at (0.13, 0.15, 0.23): 3 cm above the top facet (z = 0.2).
initial_positions: [0.0, 0.2181, 2.0293, 0.0]
# 0.5 m/s along the top facet, towards the +x side and a little towards +y.
initial_end_effector_velocity: [0.4472, 0.2236, 0.0]
duration: 30.0
control_period: 0.01
transversal: !PD {kp: 9.0, kd: 6.0}
tangential: !DampedMotion {damping: 0.1}
redundant:
  joints: [3]
  kp: 16.0
  kd: 8.0
selection:
  dwell_time: 0.15
  epsilon: 0.01
  hysteresis: 0.001
  hysteresis_speed: 0.005
  distance_method: exact
