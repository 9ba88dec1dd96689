# Damped motion into a concave ridge (issue 23, docs/nonconvex.md): the L-bracket of
# diagrams/meshes/l_bracket.obj at half size (a 10 cm foot 2 cm thick, a 2 cm wall 10 cm
# tall), taken as it is (`!MeshFile`: 8 facets, one concave ridge where the foot's top meets
# the wall's inner face). Our arm starts on the foot's top at (0.07, 0.05, 0.02) moving at
# 8 cm/s towards the wall; the tangential law only damps (0.5 1/s). At the concave ridge
# the wall rises in front: the selector takes it when it comes within epsilon (1 cm) and the
# end-effector approaches it, before the ridge, and the wall's transversal PD stops the
# approach. It stops the approach on the wall's plane only if the approach speed u is at most
# lambda epsilon (the transversal PD's double pole lambda): poles at -10 (PD 100 / 20) give
# 10 cm/s. The thesis's gains (poles at -3: 3 cm/s) let it into the wall by
# (u / lambda - epsilon) exp(-u / (u - lambda epsilon)) (docs/nonconvex.md): the variant
# l_bracket_damped_thesis_gains. Measured: tests/test_nonconvex.py, docs/nonconvex.md.
templates: [base]
base: &base
  name: l_bracket_damped
  description: Damped motion along the L-bracket's foot into its wall (a concave ridge).
  polytope: !MeshFile
    filename: meshes/l_bracket.obj
    scale: 0.5
  task_frame:
    translation: [0.3, -0.05, 0.25]
  initial_end_effector_position: [0.07, 0.05, 0.02]
  initial_end_effector_velocity: [-0.08, 0.01, 0.0]
  duration: 10.0
  control_period: 0.01
  transversal: !PD {kp: 100.0, kd: 20.0}
  tangential: !DampedMotion {damping: 0.5}
  redundant:
    joints: [3]
    kp: 16.0
    kd: 8.0
  selection:
    dwell_time: 0.15
    epsilon: 0.01
l_bracket_damped:
  <<: *base
l_bracket_damped_thesis_gains:
  <<: *base
  name: l_bracket_damped_thesis_gains
  description: The same with the thesis's transversal gains (PD 9 / 6), into the wall.
  transversal: !PD {kp: 9.0, kd: 6.0}
