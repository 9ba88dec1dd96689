# The cube's meridian as cube_path.yaml, with slow corners: the thesis's suggested cure for
# the overshoot at switches ("a speed profile slowing the system as it approaches the
# ridges", section 5.2.2), made to work. The speed falls to 15 % (7.5 mm/s) over the last
# 3 cm before each ridge, and the selector's band epsilon shrinks from 1 cm to 3 mm.
# Why both: the selector switches up to epsilon before a ridge, and from then on the new
# facet's nested law drives the point along the new piece while the transversal law is
# still pulling it onto the new plane, which cuts the corner. At 0.05 m/s, epsilon 1 cm is
# about the best trade (3.5 mm from the path at a corner, 0.15 mm through the new plane);
# slowing down alone makes the cut worse (5.4 mm: the point spends longer in the band), a
# smaller epsilon alone makes the plane overshoot worse (epsilon 3 mm: 4.1 mm); together
# the slow approach needs only a small band.
# Measured (14 s, control period 0.01; tests/test_cube_path.py), corners after 4.5 s, against
# cube_path: max distance to the path within 0.5 s of a switch 1.9 mm against 3.5 mm; xi1
# through the new plane 0.00 mm against 0.15 mm; max path distance away from switches
# 0.64 mm against 0.72 mm. Swept (epsilon, slowdown, fraction): (3 mm, 3 cm, 0.3) 1.5 mm
# and 0.16 mm through the plane; (2 mm, 4 cm, 0.1) 1.5 mm and 0.00 mm but 3.1 s per side
# against 2.5 s here and 2.0 s in cube_path.
name: cube_path_slow_corners
description: Cube meridian as cube_path, speed 15 % at the ridges over 3 cm, epsilon 3 mm.
polytope: !Box
  lower: [0.1, 0.1, 0.1]
  upper: [0.2, 0.2, 0.2]
task_frame:
  translation: [0.2, -0.15, 0.15]
# End-effector at (0.24, 0.13, 0.15): 4 cm outside the +x facet, at the meridian's height.
initial_positions: [-0.045423279, 0.690886759, 1.62768976, 0.0]
duration: 20.0
control_period: 0.01
transversal: !PD {kp: 9.0, kd: 6.0}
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
  ridge_slowdown: 0.03
  ridge_speed_fraction: 0.15
redundant:
  joints: [3]
  kp: 16.0
  kd: 8.0
selection:
  dwell_time: 0.15
  epsilon: 0.003
  hysteresis: 0.001
  hysteresis_speed: 0.005
  distance_method: exact
