# Damped motion on a sphere of 1200 facets (thesis example 4.3.1, figure 4.3).
# A polytope approximation (1200 facets) of the sphere of radius 0.05 m centred at
# (0.15, 0.15, 0.15) in the task frame, placed by RECOMMENDED_PLACEMENTS["sphere"] of
# polystab_drake/arm.py (the decoupling matrix's smallest singular value stays above 0.2 m).
# Transversal PD with double poles at -3 (kp 9, kd 6); damped tangential motion, b = 1
# (v = -eta2); selector dwell 0.15 s, epsilon 0.01 m. The end-effector starts 3 cm outside
# the sphere moving at 0.2 m/s tangentially, lands on the surface, slides over many facets
# and comes to rest on it. sphere_damped_12000.yaml is this file with 12000 facets and no
# change to the controller.
name: sphere_damped_1200
description: Sphere (r = 0.05 m, 1200 facets), PD poles -3/-3, damping 1; start 3 cm off at 0.2 m/s.
polytope: !Sphere
  center: [0.15, 0.15, 0.15]
  radius: 0.05
  num_facets: 1200
task_frame:
  translation: [0.2, -0.15, 0.15]
# End-effector at (0.1741, 0.1339, 0.2247): 3 cm outside the sphere.
initial_positions: [-0.043, 0.3556, 1.8684, 0.0]
initial_end_effector_velocity: [0.1903, 0.0, -0.0614]
duration: 10.0
control_period: 0.01
transversal: !PD {kp: 9.0, kd: 6.0}
tangential: !DampedMotion {damping: 1.0}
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
# runge_kutta3 at accuracy 1e-4 instead of the default 1e-6 (as plane_friction): about 20 %
# faster (12000 facets: 15-17x -> 19-20x real time over 3 s), and the run is the same: the
# same 29 switches over 10 s, the final distance to the surface 0.23383 mm against 0.23376
# mm (1200 facets: 19 switches, 0.25307 / 0.25298 mm; 100000: 29, 0.16946 / 0.16941 mm).
simulator:
  integration_scheme: runge_kutta3
  accuracy: 1.0e-4
  max_step_size: 0.01
