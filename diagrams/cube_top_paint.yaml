# Painting the cube's top facet (docs/painting.md): our 4-joint arm follows a coverage course
# generated over the facet (`tangential: !Coverage`), a boustrophedon of 12 passes along +x,
# 6.08 mm apart (the spacing of the spray's footprint: a parabola of radius 5 mm, 39 %
# overlap), joined by half circles of radius 3.04 mm and closed by a return leg, at 3 cm/s,
# 15 mm from the edges (beyond the selector's epsilon, 10 mm: nearer, it may take a side
# facet). The spray gun on the tool (5 cm behind the tool point, along the facet's inward
# normal, 1e-8 m^3/s) is open on the raster's first lap only; the arm starts at rest at the
# return leg's start, (0.12716, 0.18344, 0.2), so it is at speed when the raster begins.
# The measured numbers are in docs/painting.md and tests/test_painting.py.
# cube_top_paint_by_hand is the same region painted the way a user did before `!Coverage`:
# `!PathFollowing` along a `!Polyline` of the course's 24 pass ends and the return leg's two
# corners (straight corners where the course turns on half circles), the gun open from when
# the course run enters its raster (2.62 s) for as long as that run paints (25.42 s); the
# claims row of `polystab report` sets the two side by side.
templates: [base]
base: &base
  name: cube_top_paint
  description: Our arm paints the cube's top facet along a generated coverage course.
  polytope: !Box
    lower: [0.1, 0.1, 0.1]
    upper: [0.2, 0.2, 0.2]
  task_frame:
    translation: [0.2, -0.15, 0.15]
  initial_end_effector_position: [0.12716102, 0.1834428, 0.2]
  duration: 31.0
  control_period: 0.01
  transversal: !PD {kp: 9.0, kd: 6.0}
  tangential: !Coverage
    facets: !AllFacetsFacing {direction: [0.0, 0.0, 1.0], within_degrees: 1.0}
    spacing: null
    speed: 0.03
    pattern: !Raster {direction: [1.0, 0.0, 0.0]}
    clearance: 0.015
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
  spray:
    footprint: !Beta {radius: 0.005, beta: 2.0}
    flow: 1.0e-8
    distance: 0.05
cube_top_paint:
  <<: *base
cube_top_paint_by_hand:
  <<: *base
  name: cube_top_paint_by_hand
  description: The same facet painted along hand-written way-points (the course's pass ends).
  tangential: !PathFollowing
    path: !Polyline
      way_points:
        - [0.1271610175, 0.1165572019, 0.2]
        - [0.1819597456, 0.1165572019, 0.2]
        - [0.1819597456, 0.1226377106, 0.2]
        - [0.1271610175, 0.1226377106, 0.2]
        - [0.1271610175, 0.1287182194, 0.2]
        - [0.1819597456, 0.1287182194, 0.2]
        - [0.1819597456, 0.1347987281, 0.2]
        - [0.1271610175, 0.1347987281, 0.2]
        - [0.1271610175, 0.1408792369, 0.2]
        - [0.1819597456, 0.1408792369, 0.2]
        - [0.1819597456, 0.1469597456, 0.2]
        - [0.1271610175, 0.1469597456, 0.2]
        - [0.1271610175, 0.1530402544, 0.2]
        - [0.1819597456, 0.1530402544, 0.2]
        - [0.1819597456, 0.1591207631, 0.2]
        - [0.1271610175, 0.1591207631, 0.2]
        - [0.1271610175, 0.1652012719, 0.2]
        - [0.1819597456, 0.1652012719, 0.2]
        - [0.1819597456, 0.1712817806, 0.2]
        - [0.1271610175, 0.1712817806, 0.2]
        - [0.1271610175, 0.1773622894, 0.2]
        - [0.1819597456, 0.1773622894, 0.2]
        - [0.1819597456, 0.1834427981, 0.2]
        - [0.1271610175, 0.1834427981, 0.2]
        - [0.1210805088, 0.1834427981, 0.2]
        - [0.1210805088, 0.1165572019, 0.2]
    speed: 0.03
  spray:
    footprint: !Beta {radius: 0.005, beta: 2.0}
    flow: 1.0e-8
    distance: 0.05
    start_time: 2.62
    end_time: 28.04161287934044
