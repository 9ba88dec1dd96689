# Path following around the cube's meridian (thesis section 5.2.2, figures 5.6-5.9).
# The cube [0.1, 0.2]^3 (task frame; docs/thesis_corrections.md fixes the thesis's cube) and its meridian, the
# square loop at z = 0.15 through the four side facets (+y, +x, -y, -x), way-points at the
# ridge crossings (perimeter 0.4 m). The end-effector starts 4 cm outside x = 0.2 at the
# meridian's height (RECOMMENDED_PLACEMENTS["cube"] "off_cube"); the transversal PD (9 / 6)
# brings it onto the surface, the nested TFL (eps PD 9 / 6, Kd 6 on the speed; table 5.3)
# onto the path, and the selector (dwell 0.15 s, epsilon 0.01 m) switches at the ridges.
# Speed 0.05 m/s: one loop in 8 s, slow enough that the ridge overshoot (xi2 jumps to
# the speed at a 90 degree corner) stays a few millimetres, fast enough to show a loop in a
# 20 s run. On a facet without a piece (top, bottom) the controller routes through ridge
# mid-points (section 4.2).
# Measured at 0.01 s (12 s): on the path (< 1 mm) at 2.70 s; away from switches (> 0.5 s after,
# from the 2nd switch) max path distance 0.72 mm; max |xi1| after a corner switch 9.46 mm
# (the selector switches ~epsilon before the ridge), settling (|xi1| < 1 mm) 0.35 s. At
# control period 0.001: 9.93 mm, 0.353 s, path distance < 1.0 mm. See tests/test_cube_path.py.
# At a corner the tool leaves the path by 3.5 mm (max distance to the path within 0.5 s of a
# switch), cutting into the corner: the early switch lets the PD brake the approach to the
# new plane. epsilon 0.01 is about best for these gains and speed (12 s runs, corners after
# 4.5 s): epsilon 0.005 gives 2.8-3.0 mm but 2.9 mm through the new plane and 2.9 mm from the
# path away from switches; 0.003 gives 4.1-4.2 mm.
name: cube_path
description: Cube [0.1, 0.2]^3, meridian at z = 0.15, 0.05 m/s; PD 9/6, nested 9/6/6; start 4 cm off.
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
