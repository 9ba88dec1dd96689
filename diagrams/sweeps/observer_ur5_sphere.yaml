# Certificate study c (issue 21, docs/observer.md): the UR5 on the sphere of 12 000 facets
# with damped motion (ur5_sphere_damped_12000) over 200 arms, the draws of study b: an
# unknown tool of [0, 1] kg within 5 cm of the flange point, link masses and inertias +-20 %.
# The same draws under
# - thesis_pd:    as shipped (transversal PD 9 / 6, damping 1);
# - pid_redesign: transversal PID 9 / 12 / 6 + Lyapunov redesign;
# - observer:     the thesis's PD with the joint-space disturbance observer (20 rad/s);
# - observer_fast: the same at 60 rad/s.
#
# Measured (200 draws, 2026-12-22, 2 workers, 5.1 min): thesis_pd never reaches the surface
# (44 stop at the shoulder pan limit), pid_redesign neither (34); observer: 0 errors, 0 lost,
# steady distance median 0.0007 mm, 95 % 0.0087 mm; observer_fast: 0 / 0, 0.0003 / 0.0081 mm.
# Again with the estimate started from the first residual (6.5 min): observer 0 / 0,
# 0.0009 / 0.0079 mm; observer_fast 0 / 0, 0.0005 / 0.0083 mm.
#
#   polystab sweep diagrams/sweeps/observer_ur5_sphere.yaml --workers 1 \
#       --out observer_ur5_sphere.parquet --plot observer_ur5_sphere.png
scenario: ../ur5_sphere_damped_12000.yaml
duration: 10.0
grid:
  variant: [thesis_pd, pid_redesign, observer, observer_fast]
variants:
  thesis_pd: {}
  pid_redesign:
    transversal: !LyapunovRedesign
      kp: 9.0
      ki: 12.0
      kd: 6.0
      bound: 0.2
      boundary_layer: 1.0e-4
      integral_limit: 0.005
      reset_on_facet_switch: true
  observer:
    disturbance_observer: {bandwidth: 20.0}
  observer_fast:
    disturbance_observer: {bandwidth: 60.0}
samples: 200
seed: 21
uncertainty:
  mass: 0.2
  payload_mass: 1.0
  payload_center_of_mass: 0.05
