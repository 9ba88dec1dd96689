# Path following through concave corners (issue 23, docs/nonconvex.md): the tray of
# diagrams/meshes/tray.obj (a 10 x 10 x 4 cm block with a 6 x 6 cm pocket 3 cm deep), taken
# as it is (11 facets; the pocket's four vertical inner corners and its floor's edges are
# concave ridges). The path is the loop round the pocket's walls at mid-depth (z = 0.025),
# way-points at the four inner corners: the cube meridian's loop (cube_path) turned inside
# out, every ridge it crosses concave. Our arm starts 1.5 cm in front of the first wall; the
# gains are cube_path's (transversal PD 9 / 6, the nested law 9 / 6 and Kd 6 on the speed,
# 5 cm/s, dwell 0.15 s, epsilon 1 cm), so the corners compare with the cube's: at each the
# next wall rises in front and the selector takes it when within epsilon and approached.
# Measured: tests/test_nonconvex.py, docs/nonconvex.md.
templates: [base]
base: &base
  name: tray_path
  description: Round the tray's pocket at mid-depth, through its four concave corners.
  polytope: !MeshFile
    filename: meshes/tray.obj
  task_frame:
    translation: [0.3, -0.05, 0.25]
  initial_end_effector_position: [0.05, 0.035, 0.025]
  duration: 20.0
  control_period: 0.01
  transversal: !PD {kp: 9.0, kd: 6.0}
  tangential: !PathFollowing
    path: !Polyline
      way_points:
      - [0.02, 0.02, 0.025]
      - [0.08, 0.02, 0.025]
      - [0.08, 0.08, 0.025]
      - [0.02, 0.08, 0.025]
    speed: 0.05
    kp: 9.0
    kd: 6.0
    kd_speed: 6.0
  redundant:
    joints: [3]
    kp: 16.0
    kd: 8.0
  selection:
    dwell_time: 0.15
    epsilon: 0.01
tray_path:
  <<: *base
# Poles at -6 (PD 36 / 12): lambda epsilon = 6 cm/s beyond the 5 cm/s approach, so the next
# wall's PD stops the approach on its plane (docs/nonconvex.md).
tray_path_stiff:
  <<: *base
  name: tray_path_stiff
  description: The same with the transversal poles at -6, never into the walls.
  transversal: !PD {kp: 36.0, kd: 12.0}
