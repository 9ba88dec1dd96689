# Friction drift on a plane (thesis section 3.4, figure 3.3; section 5.3.1, figure 5.16).
# plane_point's experiment with LuGre friction on every joint (eqs. 3.19-3.22, docs/thesis_corrections.md's
# corrected eq. 3.21), unknown to the controller. The nominal transversal PD (9 / 6) brings
# the end-effector most of the way, then the joints stick: a steady distance to the plane of
# about 4.7 mm that does not decay (the tangential point error sticks too, like fig. 5.17).
#
# Friction magnitudes (a small geared lab arm): the shoulder and elbow pitch joints carry
# gravity through their gears, Coulomb 1.0 and 0.5 N m; the base yaw joint, on a bearing with
# a low-ratio drive, 0.01 N m; the wrist 0.05 N m. Breakaway (stiction) is 1.4x Coulomb,
# Stribeck velocity 0.05 rad/s. Bristle stiffness sigma0 = Fs / 1 mrad (1 mrad of pre-sliding),
# damping sigma1 ~ sqrt(sigma0 J) (pre-sliding damping ratio ~0.5), viscous 0.1 Fc s/rad.
# The plane's normal is moved almost only by the base joint (0.33 N m per m/s^2 at this pose),
# so its 0.014 N m of breakaway sets the steady distance: about Fs / (0.33 kp) = 4.7 mm.
#
# Integration: with sigma0 = Fs / 1 mrad the bristle rate is only sigma0 |v| / s(v) ~ |v| / 1 mrad,
# mildly stiff; error-controlled runge_kutta3 (1e-4) is as fast as implicit_euler and ~500x
# closer to a radau3 1e-8 reference (2e-7 m against 1e-4 m): benchmarks/bench_friction_scenarios.py.
name: plane_friction
description: Plane y = -0.1, PD 9/6, LuGre friction on every joint; steady distance ~4.7 mm.
polytope: !Box
  lower: [-1.0, -1.0, -1.0]
  upper: [1.0, -0.1, 1.0]
selection:
  fixed_facet_normal: [0.0, 1.0, 0.0]
task_frame:
  translation: [0.275, 0.1, 0.40]
initial_positions: [0.1419, 0.7101, 2.1175, -0.8]
duration: 10.0
control_period: 0.01
transversal: !PD {kp: 9.0, kd: 6.0}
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
