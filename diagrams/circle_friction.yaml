# Circle following on a plane with joint friction (thesis section 5.3.1, figures 5.18-5.23,
# tables 5.4 and 5.5). Three scenarios in one file, read with
# LoadScenario(filename=..., scenario_name=<key>); each `name` equals its key.
#
# Base: plane_circle's experiment (plane y = -0.1, circle of centre (0.075, -0.1, -0.15) and
# radius 0.05 at 0.01 m/s, 1 kHz control, same task frame), but starting ON the circle: 5 cm
# off the plane above its point (0.125, -0.1, -0.15) (initial_positions from
# arm.SolveArmPositions, wrist -0.8), so eps = 0 and the nested coordinates are defined from
# t = 0. LuGre friction on every joint, unknown to the controller: plane_friction's bristle
# parameters and viscous terms, its Coulomb and stiction values scaled by 1 / 100 (shoulder
# 0.01 / 0.014 N m, elbow 0.005 / 0.007).
# Why so small: at rest the nominal speed law pushes with only kd_speed * speed = 0.06 m/s^2
# along the circle; with plane_friction's values (and at 1 / 10, 1 / 20, 1 / 50 of them) the
# uncompensated arm sticks (speed error 100 %). At 1 / 100 it creeps round by stick-slip,
# with a steady radial error of about 2 mm: the thesis's "larger errors, non-smooth path".
# Variants (b) and (c) add integral action on the arc-rate error (ki_speed 9, (s + 3)^2 with
# kd_speed 6, clamp 0.05 m, i.e. 0.45 m/s^2), an extension beyond table 5.4 (speed Ki 0):
# without it, integral action on eps alone "did not affect the tangential dynamics" and the
# arm sticks, which would leave nothing to compare along the circle.
#
# Measured (12 s, last third 8-12 s; radial |eps| mean / max, speed error mean / max of
# 0.01 m/s, distance to the plane mean / max; no torque saturation in any variant, peak
# |torque| 0.16-0.6 / 5.9 / 0.83 / 0.08 N m against limits 40 / 40 / 15 / 5):
#   uncompensated 1.82 / 2.11 mm, 86.6 / 88.2 %, 0.041 / 0.041 mm (1.3 mm/s, stick-slip);
#   integral      1.13 / 2.03 mm,  2.1 /  5.1 %, 0.099 / 0.26 mm;
#   robust        0.035 / 0.058 mm, 1.9 / 4.6 %, 0.11 / 0.17 mm.
# (3 s runs, as in tests: radial 2.28 / 0.48 / 0.061 mm, speed 69 / 7.3 / 10 %; the
# distance to the plane is then still in the transversal integrator's transient, 0.37 / 8.9
# / 3.1 mm.) With friction this small the plane is held to 0.1 mm by every variant: the
# transversal integral does not beat the PD here (the arm moving at full speed sees more
# friction reversal than the near-stuck uncompensated one); the radial error is what the
# integral and, far more, the redesign on eps (rho 5 m/s^2 >> the friction) remove.
# Control period: 1 kHz. Re-measured with the integrals discrete at the control period
# (systems/robust.py; they were continuous state): the same numbers to the digits shown.
templates: [circle_friction_base]  # bases of the scenarios below, not runnable

circle_friction_base: &base
  name: circle_friction_base
  description: plane_circle with LuGre friction on every joint.
  polytope: !Box
    lower: [-1.0, -1.0, -1.0]
    upper: [1.0, -0.1, 1.0]
  selection:
    fixed_facet_normal: [0.0, 1.0, 0.0]
  task_frame:
    translation: [0.275, 0.1, 0.40]
  initial_positions: [0.124355, 0.802339, 1.91555, -0.8]
  duration: 12.0
  control_period: 0.001
  transversal: !PD {kp: 9.0, kd: 6.0}
  tangential: !PathFollowing
    path: !Circle
      center: [0.075, -0.1, -0.15]
      radius: 0.05
      level_set: distance
    speed: 0.01
    kp: 9.0
    kd: 6.0
    kd_speed: 6.0
  redundant:
    joints: [3]
    kp: 16.0
    kd: 8.0
  friction:
    implementation: symbolic
    joints:
    - {stiffness: 14.0, damping: 1.3, viscous: 0.001, coulomb: 0.0001, stiction: 0.00014,
       stribeck_velocity: 0.05}
    - {stiffness: 1400.0, damping: 16.0, viscous: 0.1, coulomb: 0.01, stiction: 0.014,
       stribeck_velocity: 0.05}
    - {stiffness: 700.0, damping: 5.7, viscous: 0.05, coulomb: 0.005, stiction: 0.007,
       stribeck_velocity: 0.05}
    - {stiffness: 70.0, damping: 0.2, viscous: 0.005, coulomb: 0.0005, stiction: 0.0007,
       stribeck_velocity: 0.05}
  torque_limits: true
  # radau3 (L-stable, 3rd order): LuGre's bristle mode is stiff, so runge_kutta3 was held
  # by stability, not accuracy (same cost at accuracy 1e-3, 1e-4 and 1e-7). Against an RK3
  # 1e-7 reference over 0.5 s (circle_friction_robust): end-effector within 7e-8 m (RK3
  # 1e-4: 1.5e-7 m), friction torque within 4e-3 N m (RK3 1e-4: 0.28 N m); 1.8-4x faster.
  simulator:
    integration_scheme: radau3
    accuracy: 1.0e-4
    max_step_size: 0.01

# (a) Uncompensated: plane_circle's controller.
circle_friction_uncompensated:
  <<: *base
  name: circle_friction_uncompensated
  description: Circle with friction, nominal transversal PD and nested PD.

# (b) Integral action, table 5.4: transversal PID 9 / 12 / 6, nested PID 9 / 12 / 6 on eps.
circle_friction_integral:
  <<: *base
  name: circle_friction_integral
  description: Circle with friction, transversal PID and nested PID (table 5.4).
  transversal: !PID {kp: 9.0, ki: 12.0, kd: 6.0, integral_limit: 0.05}
  tangential: !PathFollowing
    path: !Circle
      center: [0.075, -0.1, -0.15]
      radius: 0.05
      level_set: distance
    speed: 0.01
    kp: 9.0
    ki: 12.0
    kd: 6.0
    kd_speed: 6.0
    integral_limit: 0.3
    ki_speed: 9.0
    speed_integral_limit: 0.05

# (c) Integral action and Lyapunov redesign, table 5.5 (mu 0.2, K0 20, K1 70, K2 70, hardware
# units) mapped as TransversalLyapunovRedesign: K0 is extra proportional gain (kp = 9 + 20);
# K1, the saturated term's size, is rho: 0.2 m/s^2 on xi (plane_friction_robust), 5 m/s^2 on
# eps (chosen above plane_friction's full stiction, 1.5-2.8 m/s^2); K2 is the inner slope rho^2 / mu,
# mu = 0.01 (2500 on w = 2 B'P eps, P of the nominal kp 29 / kd 6 loop).
circle_friction_robust:
  <<: *base
  name: circle_friction_robust
  description: Circle with friction, PID + Lyapunov redesign, transversal and nested.
  transversal: !LyapunovRedesign
    kp: 29.0
    ki: 12.0
    kd: 6.0
    bound: 0.2
    boundary_layer: 1.0e-4
    integral_limit: 0.05
  tangential: !PathFollowing
    path: !Circle
      center: [0.075, -0.1, -0.15]
      radius: 0.05
      level_set: distance
    speed: 0.01
    kp: 29.0
    ki: 12.0
    kd: 6.0
    kd_speed: 6.0
    integral_limit: 0.3
    ki_speed: 9.0
    speed_integral_limit: 0.05
    redesign_bound: 5.0
    redesign_boundary_layer: 0.01
