# Path following around the cube's meridian with joint friction (thesis section 5.3.2,
# figures 5.24-5.27). Three scenarios in one file, read with
# LoadScenario(filename=..., scenario_name=<key>); each `name` equals its key.
#
# Base: cube_path (cube [0.1, 0.2]^3, meridian at z = 0.15, task frame, redundant wrist), with
# the thesis's changes: selector epsilon and dwell +50 % (0.015 m, 0.225 s); path speed halved
# to 0.025 m/s (cube_path chose 0.05 to keep the ridge overshoot a few mm and show a loop in
# 20 s; the thesis slowed down "to decrease the overshoot when switching"); robust laws.
# - cube_path_friction_off: 4 cm off the +x facet (arm.RECOMMENDED_PLACEMENTS "off_cube");
# - cube_path_friction_on: at rest on the meridian on the +x facet ("on_cube");
# - cube_path_friction_on_1khz: cube_path_friction_on with the controller sampled at 1 kHz
#   (docs/design.md: the controller runs at 100 Hz, as on the hardware, and at 1 kHz).
#
# Friction: LuGre on every joint, unknown to the controller, at circle_friction's magnitudes
# (plane_friction's Coulomb / stiction / 100: shoulder 0.01 / 0.014 N m, elbow 0.005 / 0.007),
# but with the bristle stiffness also / 100 and its damping / 10 (same presliding deflection
# Fc / sigma0 = 0.7 mrad and bristle damping ratio as plane_friction; the steady-state
# Stribeck curve does not depend on sigma0). With circle_friction's stiffness the bristle
# time constant Fc / (sigma0 |qdot|) is ~7e-5 s and the run crawls at 0.13x real time
# (measured, 6 s on the cube); scaled, 1.5-1.8x.
# HONEST CAVEAT: at this level friction does not matter for these gains: the same scenario
# without the robust terms (transversal PD 108 / 18, nested PD 27 / 9, kd_speed 6, no
# integrals, no redesign) does as well or better (numbers below). Tried (8 s on the cube):
# friction / 30 (stiffness / 30, damping / sqrt 30): robust 4.34 mm from the surface away from
# switches, nominal 1.49 mm; / 10 (with bound 0.5, mu 2.5e-4, redesign 1.0 / 0.04): robust
# 6.47 mm, nominal 4.26 mm, both chattering between +x and -y at the first corner. There
# friction matters but the robust terms as tuned make it worse (integrators wind up while
# stuck at corners): left to retune.
#
# Gains. Table 5.4's transversal PID 9 / 12 / 6 (and 29 / 12 / 6 with K0) has a real pole at
# -0.45: after each corner switch (|xi1| ~ 13 mm, the selector switches ~epsilon before the
# ridge) xi1 stays > 2 mm for over a second (measured 2.2 mm at 1.3 s after). So the
# transversal PID is placed at (s + 6)^3 (kp 108, ki 216, kd 18) with Lyapunov redesign
# rho 0.2 m/s^2, mu 1e-4 (plane_friction_robust's; inner gain 400 on w, +3.7 on xi1, +22 on
# xi2: fine at 100 Hz), integral clamped at 5e-4 m s (ki * 5e-4 = 0.11 m/s^2; at 0.05 the
# integral wound up during the corner transient and overshot 2.4 mm through the new plane).
# Nested law at (s + 3)^3 (kp 27, ki 27, kd 9), integral clamp 0.005 m s (0.135 m/s^2),
# redesign rho 0.5 m/s^2, mu 0.01 (circle_friction's rho 5, mu 0.01 has inner gain 2500 on w,
# unstable at 100 Hz), speed integral ki_speed 9, clamp 0.05 (circle_friction's).
# Control period 0.01 (hardware): works.
#
# Measured at full duration (away from switches = outside 0.5 s after each switch, from t = 0
# on the cube, from the first switch off it; peak |torque| per joint against limits
# 40 / 40 / 15 / 5 N m; no saturation in any run). The integrals are discrete, forward Euler
# at the control period (systems/robust.py); with the continuous integrals of the first
# version every number below was the same to the digits shown except the switch times
# (0.01-0.04 s later: 1.45, 5.12, 8.23, 11.97, 15.05, 18.75 on; 0.69, 4.22, 7.48, 11.28 off)
# and the surface / path means (0.24 / 0.36 mm on, 0.26 / 0.31 mm off), and the runs took
# 1.77x / 1.50x real time.
#   on,  robust  (20 s): facets +x, -y, -x, +y, +x, -y, -x (switches 1.44, 5.11, 8.22, 11.95,
#        15.02, 18.71 s: full loop at 15.02 s); surface max 1.17 / mean 0.26 mm; path max
#        1.17 / mean 0.37 mm; max |xi1| after switches 14.5-14.7 mm, 0 mm through the new
#        plane, settling (< 1 mm) 0.40-0.54 s; peak torque 0.33 / 5.25 / 1.40 / 0.06 N m;
#        7.2x real time.
#   on,  nominal (20 s): same switches (+-0.02 s); surface max 0.56 mm; path max 0.82 mm;
#        through the plane <= 0.07 mm, settling 0.31-0.39 s; peak 0.38 / 5.25 / 1.42 / 0.07.
#   off, robust  (12 s): within 2 mm of P at 0.47 s; facets +x, -y, -x, +y, +x (switches
#        0.69, 4.21, 7.46, 11.25 s); surface max 1.27 / mean 0.28 mm; path max 1.27 mm;
#        max |xi1| 14.4-14.7 mm, settling 0.41-0.56 s; peak 0.26 / 7.49 / 1.40 / 0.06 N m;
#        6.0x real time.
#   off, nominal (12 s): at P 0.41 s, same facets; surface max 0.73 mm; path max 0.77 mm.
#   on_1khz, robust (20 s, 1 kHz control): same facets (switches 1.432, 5.099, 8.209, 11.938,
#        15.012, 18.703 s); surface max 1.23 / mean 0.24 mm; path max 1.23 / mean 0.33 mm;
#        max |xi1| after switches 15.0 mm, 0 mm through the plane, settling 0.41-0.55 s;
#        peak torque 0.33 / 5.25 / 1.40 / 0.06 N m; 1.2-2.2x real time (benchmarks/README.md).
# (Real-time factors on the project's 2-core machine under a load average of 1.4-2.)
# See tests/test_cube_path_friction.py (shortened runs).
templates: [cube_path_friction_base]  # bases of the scenarios below, not runnable

cube_path_friction_base: &base
  name: cube_path_friction_base
  description: cube_path with LuGre friction, robust transversal and nested laws.
  polytope: !Box
    lower: [0.1, 0.1, 0.1]
    upper: [0.2, 0.2, 0.2]
  task_frame:
    translation: [0.2, -0.15, 0.15]
  initial_positions: [0.0, 0.5943858, 1.796230337, 0.0]
  duration: 20.0
  control_period: 0.01
  transversal: !LyapunovRedesign
    kp: 108.0
    ki: 216.0
    kd: 18.0
    bound: 0.2
    boundary_layer: 1.0e-4
    integral_limit: 0.0005
    reset_on_facet_switch: true
  tangential: !PathFollowing
    path: !Polyline
      way_points:
      - [0.1, 0.2, 0.15]
      - [0.2, 0.2, 0.15]
      - [0.2, 0.1, 0.15]
      - [0.1, 0.1, 0.15]
    speed: 0.025
    kp: 27.0
    ki: 27.0
    kd: 9.0
    kd_speed: 6.0
    integral_limit: 0.005
    ki_speed: 9.0
    speed_integral_limit: 0.05
    redesign_bound: 0.5
    redesign_boundary_layer: 0.01
  redundant:
    joints: [3]
    kp: 16.0
    kd: 8.0
  selection:
    dwell_time: 0.225
    epsilon: 0.015
    hysteresis: 0.001
    hysteresis_speed: 0.005
    distance_method: exact
  friction:
    implementation: symbolic
    joints:
    - {stiffness: 0.14, damping: 0.13, viscous: 0.001, coulomb: 0.0001, stiction: 0.00014,
       stribeck_velocity: 0.05}
    - {stiffness: 14.0, damping: 1.6, viscous: 0.1, coulomb: 0.01, stiction: 0.014,
       stribeck_velocity: 0.05}
    - {stiffness: 7.0, damping: 0.57, viscous: 0.05, coulomb: 0.005, stiction: 0.007,
       stribeck_velocity: 0.05}
    - {stiffness: 0.7, damping: 0.02, viscous: 0.005, coulomb: 0.0005, stiction: 0.0007,
       stribeck_velocity: 0.05}
  torque_limits: true
  simulator:
    integration_scheme: runge_kutta3
    accuracy: 1.0e-4
    max_step_size: 0.01

cube_path_friction_off:
  <<: *base
  name: cube_path_friction_off
  description: Cube meridian with friction from 4 cm off the +x facet; reaches P, crosses facets.
  initial_positions: [-0.045423279, 0.690886759, 1.62768976, 0.0]
  duration: 12.0

cube_path_friction_on:
  <<: *base
  name: cube_path_friction_on
  description: Cube meridian with friction from rest on the +x facet; a full meridian loop.
  initial_positions: [0.0, 0.5943858, 1.796230337, 0.0]
  duration: 20.0

cube_path_friction_on_1khz:
  <<: *base
  name: cube_path_friction_on_1khz
  description: cube_path_friction_on with the controller (and its integrals) sampled at 1 kHz.
  initial_positions: [0.0, 0.5943858, 1.796230337, 0.0]
  duration: 20.0
  control_period: 0.001
