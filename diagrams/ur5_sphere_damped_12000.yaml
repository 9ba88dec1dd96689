# Damped motion on the 12000-facet sphere (sphere_damped_12000, thesis example 4.3.1) on a
# Universal Robots UR5 (6 joints), from the example-robot-data package (pip install -e
# ".[arms]"). Placed by the factory (task_frame: !Auto), started from the end-effector
# position 3 cm off the sphere moving at 0.2 m/s (the 4-joint scenario's start and velocity,
# solved by Drake's InverseKinematics); the three redundant joints held in the null space of J.
# See tests/test_arms.py.
name: ur5_sphere_damped_12000
description: UR5 on the sphere of 12000 facets, damped motion; placed automatically.
arm: !Urdf
  filename: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
  end_effector_frame: tool0
  end_effector_offset: [0.0, 0.0, 0.05]
  base_frame: base_link
polytope: !Sphere
  center: [0.15, 0.15, 0.15]
  radius: 0.05
  num_facets: 12000
task_frame: !Auto {}
initial_end_effector_position: [0.2, 0.2, 0.2]
initial_end_effector_velocity: [0.1903, 0.0, -0.0614]
duration: 10.0
control_period: 0.01
transversal: !PD {kp: 9.0, kd: 6.0}
tangential: !DampedMotion {damping: 1.0}
redundant: !NullSpace {kp: 16.0, kd: 8.0}
selection:
  dwell_time: 0.15
  epsilon: 0.01
simulator:
  integration_scheme: runge_kutta3
  accuracy: 1.0e-4
  max_step_size: 0.01
