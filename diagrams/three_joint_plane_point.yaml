# The plane point experiment (plane_point, thesis section 5.3.1) on our 3-joint arm
# (models/polystab_arm3.urdf: no transmissions, a continuous base joint, a fixed tool), where
# the 3D point task takes every joint: no redundancy to configure. The plane y = -0.1 is the
# front face of a 35 x 10 x 30 cm slab, placed by the factory (task_frame: !Auto) where the
# arm is best conditioned over it; the start (4.9 cm off the plane) is solved by Drake's
# InverseKinematics. See tests/test_arms.py.
name: three_joint_plane_point
description: 3-joint arm onto the plane y = -0.1 and to a point on it; placed automatically.
arm: !Urdf
  filename: package://polystab_drake/models/polystab_arm3.urdf
  end_effector_frame: end_effector
  base_frame: base_link
polytope: !Box
  lower: [-0.1, -0.2, -0.3]
  upper: [0.25, -0.1, 0.0]
selection:
  fixed_facet_normal: [0.0, 1.0, 0.0]
task_frame: !Auto {}
initial_end_effector_position: [0.035, -0.051, -0.12]
duration: 10.0
control_period: 0.01
transversal: !PD {kp: 9.0, kd: 6.0}
tangential: !PointTarget
  target: [0.075, -0.1, -0.15]
  kp: 1.0
  kd: 2.0
