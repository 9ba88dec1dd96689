# Damped sliding over the whole cube (cube_damped, thesis section 5.2.2) on a Franka Panda
# with the tool held normal to each facet it slides over (docs/arms.md, "The tool axis").
# A fixed helper direction for the axis angles would be parallel to some facet's normal on
# a cube, so the angles' frame is carried with the target by parallel transport
# (angles_frame: transported): no tilt_towards is needed on any facet. Without `constraints`
# joint 2 passes its limit at 0.29 s; with them (systems/constrained_torque.py: one QP per
# control step, the unconstrained law whenever it keeps every limit) the run completes.
# Measured (20 s, 10 ms): 26 switches; every joint at least 0.05 rad inside its limits
# (joint 2 at the margin); the surface within 0.36 mm and the axis within 0.23 degrees of
# the facet's normal from 1.5 s after each switch and after each active limit (t > 2 s);
# torques within the effort limits (joint 1 at its 87 N m); limits active in 24 % of the
# samples. See tests/test_constraints.py.
name: panda_cube_damped_normal
description: Franka Panda sliding over the cube with damping, the tool normal to each facet.
arm: !Urdf
  filename: package://example-robot-data/robots/panda_description/urdf/panda.urdf
  end_effector_frame: panda_link8
  end_effector_offset: [0.0, 0.0, 0.10]
  base_frame: panda_link0
  weld_joints: [panda_finger_joint1, panda_finger_joint2]
polytope: !Box
  lower: [0.1, 0.1, 0.1]
  upper: [0.2, 0.2, 0.2]
task_frame:
  translation: [0.2049, 0.0549, 0.30]
  rpy_degrees: [0.0, 0.0, 150.0]
# 3 cm above the top facet (z = 0.2), moving at 0.5 m/s along it (cube_damped's start).
initial_end_effector_position: [0.13, 0.15, 0.23]
initial_end_effector_velocity: [0.4472, 0.2236, 0.0]
duration: 20.0
control_period: 0.01
transversal: !PD {kp: 9.0, kd: 6.0}
tangential: !DampedMotion {damping: 0.1}
redundant: !NullSpace {kp: 16.0, kd: 8.0}
tool_orientation: !NormalToFacet
  axis: [0.0, 0.0, 1.0]
  kp: 16.0
  kd: 8.0
  blend_time: 0.5
  angles_frame: transported
selection:
  dwell_time: 0.15
  epsilon: 0.01
  hysteresis: 0.001
  hysteresis_speed: 0.005
constraints: {joint_limits: true, velocity_limits: true, torque_limits: true, margin: 0.05}
