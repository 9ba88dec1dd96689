# Friction removed on a plane (thesis section 3.4.2, figure 3.4; section 5.3.1, tables 5.4-5.5).
# plane_friction (same arm, same LuGre friction, unknown to the controller) with the robust
# transversal law: PID (table 5.4: kp 9 + K0 20, ki 12, kd 6) plus the Lyapunov redesign of
# Khalil ch. 14 (docs/thesis_corrections.md's corrected eq. 3.23). The steady distance to the plane drops from
# about 4.6 mm (plane_friction) to about 0.1 mm, with smooth torques inside the effort limits.
#
# Redesign gains, mapped from table 5.5 (mu 0.2, K0 20, K1 70, K2 70, hardware units):
# - K0 = 20 is an extra proportional gain: kp = 9 + 20 = 29;
# - K1, the saturated term's magnitude, is rho = bound = 0.2 m/s^2, several times the
#   friction's worst acceleration along the normal (0.014 N m / 0.33 N m s^2/m = 0.04 m/s^2,
#   plus the shoulder's and elbow's coupling), so breakaway is always commanded outside
#   the boundary layer;
# - mu = boundary_layer = 1e-4 m/s^2 puts the layer at rho |w| < mu, |xi1| < ~0.4 mm at rest;
#   inside it the redesign is linear with gain rho^2 / mu = 400 on w = 2 B'P xi, i.e. about
#   +14 on xi1 and +45 on xi2 for P of kp 29, kd 6: well inside the 100 Hz hold's stability
#   (kd T ~ 0.5), so the torques are smooth (no chattering);
# - the integral is clamped at 0.05 m s (ki * 0.05 = 0.6 m/s^2, ~0.2 N m at the base).
name: plane_friction_robust
description: Plane y = -0.1, PID + Lyapunov redesign, LuGre friction on every joint; steady distance ~0.1 mm.
polytope: !Box
  lower: [-1.0, -1.0, -1.0]
  upper: [1.0, -0.1, 1.0]
selection:
  fixed_facet_normal: [0.0, 1.0, 0.0]
task_frame:
  translation: [0.275, 0.1, 0.40]
initial_positions: [0.1419, 0.7101, 2.1175, -0.8]
duration: 16.0
control_period: 0.01
transversal: !LyapunovRedesign
  kp: 29.0
  ki: 12.0
  kd: 6.0
  bound: 0.2
  boundary_layer: 1.0e-4
  integral_limit: 0.05
  reset_on_facet_switch: true
tangential: !PointTarget
  target: [0.075, -0.1, -0.15]
  kp: 1.0
  kd: 2.0
redundant:
  joints: [3]
  kp: 16.0
  kd: 8.0
friction:
  implementation: symbolic
  joints:  # one entry per joint (a single entry would apply to every joint)
  - &base_yaw {stiffness: 14.0, damping: 1.3, viscous: 0.001, coulomb: 0.01, stiction: 0.014,
               stribeck_velocity: 0.05}
  - &shoulder {stiffness: 1400.0, damping: 16.0, viscous: 0.1, coulomb: 1.0, stiction: 1.4,
               stribeck_velocity: 0.05}
  - &elbow {stiffness: 700.0, damping: 5.7, viscous: 0.05, coulomb: 0.5, stiction: 0.7,
            stribeck_velocity: 0.05}
  - &wrist {stiffness: 70.0, damping: 0.2, viscous: 0.005, coulomb: 0.05, stiction: 0.07,
            stribeck_velocity: 0.05}
torque_limits: true
simulator:
  integration_scheme: runge_kutta3
  accuracy: 1.0e-4
  max_step_size: 0.01
