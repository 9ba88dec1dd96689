# A 1 kg tool the controller does not know (issue 21): the Franka Panda holds a point on the
# cube's top facet (gravity along the facet's normal) at 10 ms, the tool's centre of mass
# 5 cm beyond the flange (panda_link8). The controller's model is the URDF without the tool:
# gravity pulls the end-effector off the facet by the tool's weight over the transversal
# PD's stiffness. `disturbance_observer` estimates the lumped disturbance torque in joint
# space and subtracts it (docs/observer.md); the variant without it is
# panda_cube_top_payload_no_observer. Measured (tests/test_observer.py): see docs/observer.md.
templates: [base]
base: &base
  name: panda_cube_top_payload
  description: Panda on the cube's top facet with a 1 kg tool it does not know; observer on.
  arm: !Urdf
    filename: package://example-robot-data/robots/panda_description/urdf/panda.urdf
    end_effector_frame: panda_link8
    end_effector_offset: [0.0, 0.0, 0.10]
    base_frame: panda_link0
    weld_joints: [panda_finger_joint1, panda_finger_joint2]
  polytope: !Box
    lower: [0.1, 0.1, 0.1]
    upper: [0.2, 0.2, 0.2]
  task_frame: !Auto {}
  initial_end_effector_position: [0.15, 0.15, 0.22]
  duration: 10.0
  control_period: 0.01
  transversal: !PD {kp: 9.0, kd: 6.0}
  tangential: !PointTarget
    target: [0.15, 0.15, 0.2]
    kp: 4.0
    kd: 4.0
  redundant: !NullSpace {kp: 16.0, kd: 8.0}
  selection:
    fixed_facet_normal: [0.0, 0.0, 1.0]
  uncertainty:
    payload_mass: 1.0
    payload_center_of_mass: [0.0, 0.0, 0.05]
  disturbance_observer:
    bandwidth: 20.0
panda_cube_top_payload:
  <<: *base
panda_cube_top_payload_no_observer:
  <<: *base
  name: panda_cube_top_payload_no_observer
  description: Panda on the cube's top facet with a 1 kg tool it does not know; no observer.
  disturbance_observer: null
