# Exosystem tracking across the facets of a cube (thesis section 4.3.1 extended from one plane,
# thm. 4.3.1 / ex. 4.3.2, to a polytope; systems/tracking.py SurfaceExosystemTracking).
# The cube [0.1, 0.2]^3 (task frame; docs/thesis_corrections.md's cube, RECOMMENDED_PLACEMENTS["cube"]). The
# reference r(t) is a polyline on the surface: along the top facet in +x, over the ridge
# x = z = 0.2, diagonally down the +x facet, over the vertical ridge x = y = 0.2 and on
# diagonally down the +y facet (no corner inside a facet: every turn is at a ridge).
#
# Three choices make the tracking error independent of the switching (each measured against
# the previous version of this file, tests/test_tracking.py):
# 1. transversal_reference (the default): the transversal PD regulates the error to the
#    reference's normal part, xi1 - (a r + b), plus a rddot as feedforward. The selector
#    switches ~epsilon (1 cm, 0.5 s) before the reference reaches a ridge; regulating
#    xi1 -> 0 instead pulled the end-effector onto the new plane ahead of the reference:
#    3.3 mm of error at each crossing, 0.02-0.03 mm with the feedforward.
# 2. rest_at_way_points: the surface has a kink at each ridge, so at constant speed the
#    reference's velocity jumps there (by 0.02 m/s x 1.08) and the error peaks at ~1-2.5 mm
#    whatever the law; run rest to rest (quintic, same mean speed 0.02 m/s, peak 0.0375 m/s)
#    the reference is C2 and the feedforward is exact.
# 3. The transversal PD at the tracking poles (100 / 20, poles -10 like the tangential
#    ones): the error then obeys e'' = -100 e - 20 e' on all three task axes on every facet,
#    so a switch changes nothing (continuous control: the closed form holds to 1e-10 m
#    through three switches). The thesis's PD 9 / 6 (poles -3) is 11x softer against the
#    10 ms hold's disturbance: 0.35 mm of normal error instead of 0.035 mm.
# hysteresis_speed 0: the reference slows to rest in the epsilon band before each ridge, and
# with v_h = 5 mm/s the slow approach counted as restricted and the selector switched back
# and forth (5 -> 1 -> 5 -> 1) at each ridge (harmless to tracking, but three switches);
# with 0 it switches once per ridge.
#
# Measured (9.6 s, 10 ms control, tests/test_tracking.py): switches 5 -> 1 at 2.94 s and
# 1 -> 3 at 6.40 s; |y - r| <= 0.035 mm from 3 s on, including the 0.5 s after each switch;
# the normal error decays from 2 cm with the poles at -10 (fit 10.0 1/s); peak torque
# 5.24 N m (shoulder, gravity), no saturation; ~9x real time (1 kHz: ~1x).
name: cube_tracking
description: Cube [0.1, 0.2]^3, polyline reference over two ridges (mean 0.02 m/s, rest to rest); poles -10 on all axes.
polytope: !Box
  lower: [0.1, 0.1, 0.1]
  upper: [0.2, 0.2, 0.2]
task_frame:
  translation: [0.2, -0.15, 0.15]
# End-effector at (0.12, 0.15, 0.22): 2 cm above the reference's start on the top facet.
initial_positions: [0.0, 0.21334506, 2.07357562, 0.0]
duration: 9.6
control_period: 0.01
transversal: !PD {kp: 100.0, kd: 20.0}
tangential: !Tracking
  way_points:
  - [0.12, 0.15, 0.2]
  - [0.2, 0.15, 0.2]
  - [0.2, 0.2, 0.15]
  - [0.17, 0.2, 0.12]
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
  hysteresis: 0.001
  hysteresis_speed: 0.0
  distance_method: exact
