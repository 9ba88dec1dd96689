# Cube meridian with a transversal LQR, Q = 10 I, R = 1 (thesis fig. 5.12-5.13). Otherwise
# identical to cube_path.yaml (YAML anchors cannot cross files; this is a copy).
# K = (3.16, 4.04): poles -1.06 and -2.98, softer than cube_path's PD 9 / 6 (-3, -3).
# Measured (12 s, control period 0.01; tests/test_cube_path.py), corners after 4.5 s:
# - the tool's excursion from the path at a corner is smaller than PD's, 2.8-3.3 mm against
#   3.5 mm (the thesis's "far less overshoot", reproduced in the task frame);
# - xi1 passes further through the new facet's plane, 1.7-2.0 mm against 0.15 mm, and settles
#   in ~2.0 s against 0.33 s; the first corner, reached before the slow approach has
#   settled (on the path at 3.60 s against 2.70 s), switches three times and passes 8 mm
#   through the plane. Both follow from the linear transversal loop: predicted from the
#   state after each switch within 0.1 mm + 5 %.
name: cube_path_lqr
description: Cube meridian as cube_path, transversal LQR Q = 10 I, R = 1 (fig. 5.12-5.13).
polytope: !Box
  lower: [0.1, 0.1, 0.1]
  upper: [0.2, 0.2, 0.2]
task_frame:
  translation: [0.2, -0.15, 0.15]
# End-effector at (0.24, 0.13, 0.15): 4 cm outside the +x facet, at the meridian's height.
initial_positions: [-0.045423279, 0.690886759, 1.62768976, 0.0]
duration: 20.0
control_period: 0.01
transversal: !LQR {state_cost: 10.0, input_cost: 1.0}
tangential: !PathFollowing
  path: !Polyline
    way_points:
    - [0.1, 0.2, 0.15]
    - [0.2, 0.2, 0.15]
    - [0.2, 0.1, 0.15]
    - [0.1, 0.1, 0.15]
  speed: 0.05
  kp: 9.0
  kd: 6.0
  kd_speed: 6.0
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
