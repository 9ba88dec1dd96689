# The plane friction experiment (plane_friction_robust, thesis section 3.4, figures 3.3-3.4)
# on a Franka Panda (7 joints), from the example-robot-data package (pip install -e
# ".[arms]"): onto the plane y = -0.1 and to a point on it, with LuGre friction on every joint
# that the controller does not know, and the transversal PID + Lyapunov redesign of the
# 4-joint scenario. The plane is a 2 m box, too large for task_frame: !Auto to sample (it
# samples the surface the arm must reach); the translation below is what !Auto found for the
# 35 x 30 cm patch of the plane this experiment uses (margin 0.29). The start, 5 cm off the
# plane, is solved by Drake's InverseKinematics. The four redundant joints are held in the null
# space of J. Friction: plane_friction's elbow values / 10 on every joint; at full size (0.5 /
# 0.7 N m on each of the Panda's 7 joints) both laws stick 45-50 mm off the plane.
# Measured (16 s, mean |xi1| over the last 2 s): robust 0.50 mm, nominal PD 9 / 6 28.5 mm
# (57x); no saturation; 6.3x real time (2-core machine, loaded). The tangential PD to the
# target has no integral and sticks 56 mm short of it under both laws, as it does on the
# 4-joint arm: the claim is about the plane. See tests/test_arms.py.
name: panda_plane_friction_robust
description: Panda onto the plane y = -0.1 with LuGre friction; PID + Lyapunov redesign.
arm: !Urdf
  filename: package://example-robot-data/robots/panda_description/urdf/panda.urdf
  end_effector_frame: panda_link8
  end_effector_offset: [0.0, 0.0, 0.10]
  base_frame: panda_link0
  weld_joints: [panda_finger_joint1, panda_finger_joint2]
polytope: !Box
  lower: [-1.0, -1.0, -1.0]
  upper: [1.0, -0.1, 1.0]
selection:
  fixed_facet_normal: [0.0, 1.0, 0.0]
task_frame:
  translation: [0.3668, 0.092, 0.4843]
initial_end_effector_position: [0.035, -0.05, -0.12]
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
redundant: !NullSpace {kp: 16.0, kd: 8.0}
friction:
  implementation: symbolic
  joints:  # a single entry: every joint (plane_friction's elbow values / 10)
  - {stiffness: 70.0, damping: 0.57, viscous: 0.005, coulomb: 0.05, stiction: 0.07,
     stribeck_velocity: 0.05}
torque_limits: true
simulator:
  integration_scheme: runge_kutta3
  accuracy: 1.0e-4
  max_step_size: 0.01
