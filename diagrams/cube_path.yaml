# Path following around the cube's meridian (thesis section 5.2.2, figures 5.6-5.13): four
# scenarios in one file, one base and three variants of it. Run one by its bare name
# (`polystab run cube_path_lqr`, LoadScenario(filename="cube_path_lqr")) or with
# scenario_name=<key>; each `name` equals its key, and the file's own name, cube_path, is the
# scenario it runs when no name is given (the sweep diagrams/sweeps/cube_path_tuning.yaml).
#
# The base: the cube [0.1, 0.2]^3 (task frame; docs/thesis_corrections.md fixes the thesis's
# cube) and its meridian, the square loop at z = 0.15 through the four side facets (+y, +x,
# -y, -x), way-points at the ridge crossings (perimeter 0.4 m). The end-effector starts 4 cm
# outside x = 0.2 at the meridian's height (RECOMMENDED_PLACEMENTS["cube"] "off_cube"); the
# transversal PD (9 / 6) brings it onto the surface, the nested TFL (eps PD 9 / 6, Kd 6 on the
# speed; table 5.3) onto the path, and the selector (dwell 0.15 s, epsilon 0.01 m) switches at
# the ridges. Speed 0.05 m/s: one loop in 8 s, slow enough that the ridge overshoot (xi2 jumps
# to the speed at a 90 degree corner) stays a few millimetres, fast enough to show a loop in a
# 20 s run. On a facet without a piece (top, bottom) the controller routes through ridge
# mid-points (section 4.2).
templates: [cube_path_base]  # the base of the scenarios below, not runnable

cube_path_base: &base
  name: cube_path_base
  description: The cube's meridian, the base of the cube_path scenarios.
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
  tangential: &meridian !PathFollowing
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
  selection: &selection
    dwell_time: 0.15
    epsilon: 0.01
    hysteresis: 0.001
    hysteresis_speed: 0.005
    distance_method: exact

# Figures 5.6-5.9: the base as it is.
# Measured at 0.01 s (12 s): on the path (< 1 mm) at 2.70 s; away from switches (> 0.5 s after,
# from the 2nd switch) max path distance 0.72 mm; max |xi1| after a corner switch 9.46 mm
# (the selector switches ~epsilon before the ridge), settling (|xi1| < 1 mm) 0.35 s. At
# control period 0.001: 9.93 mm, 0.353 s, path distance < 1.0 mm. See tests/test_cube_path.py.
# At a corner the tool leaves the path by 3.5 mm (max distance to the path within 0.5 s of a
# switch), cutting into the corner: the early switch lets the PD brake the approach to the
# new plane. epsilon 0.01 is about best for these gains and speed (12 s runs, corners after
# 4.5 s): epsilon 0.005 gives 2.8-3.0 mm but 2.9 mm through the new plane and 2.9 mm from the
# path away from switches; 0.003 gives 4.1-4.2 mm.
cube_path:
  <<: *base
  name: cube_path
  description: Cube [0.1, 0.2]^3, meridian at z = 0.15, 0.05 m/s; PD 9/6, nested 9/6/6; start 4 cm off.

# Figures 5.10-5.11: an aggressive transversal PD, 65 / 16: faster settling after each
# switch, control effort still bounded.
# Measured (full 20 s, control period 0.01): see tests/test_cube_path.py and the report.
cube_path_aggressive:
  <<: *base
  name: cube_path_aggressive
  description: Cube meridian as cube_path, aggressive transversal PD 65/16 (fig. 5.10-5.11).
  transversal: !PD {kp: 65.0, kd: 16.0}

# Figures 5.12-5.13: a transversal LQR, Q = 10 I, R = 1.
# K = (3.16, 4.04): poles -1.06 and -2.98, softer than cube_path's PD 9 / 6 (-3, -3).
# Measured (12 s, control period 0.01; tests/test_cube_path.py), corners after 4.5 s:
# - the tool's excursion from the path at a corner is smaller than PD's, 2.8-3.3 mm against
#   3.5 mm (the thesis's "far less overshoot", reproduced in the task frame);
# - xi1 passes further through the new facet's plane, 1.7-2.0 mm against 0.15 mm, and settles
#   in ~2.0 s against 0.33 s; the first corner, reached before the slow approach has
#   settled (on the path at 3.60 s against 2.70 s), switches three times and passes 8 mm
#   through the plane. Both follow from the linear transversal loop: predicted from the
#   state after each switch within 0.1 mm + 5 %.
cube_path_lqr:
  <<: *base
  name: cube_path_lqr
  description: Cube meridian as cube_path, transversal LQR Q = 10 I, R = 1 (fig. 5.12-5.13).
  transversal: !LQR {state_cost: 10.0, input_cost: 1.0}

# Slow corners: the thesis's suggested cure for the overshoot at switches ("a speed profile
# slowing the system as it approaches the ridges", section 5.2.2), made to work. The speed
# falls to 15 % (7.5 mm/s) over the last 3 cm before each ridge, and the selector's band
# epsilon shrinks from 1 cm to 3 mm.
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
cube_path_slow_corners:
  <<: *base
  name: cube_path_slow_corners
  description: Cube meridian as cube_path, speed 15 % at the ridges over 3 cm, epsilon 3 mm.
  tangential: !PathFollowing
    <<: *meridian
    ridge_slowdown: 0.03
    ridge_speed_fraction: 0.15
  selection:
    <<: *selection
    epsilon: 0.003
