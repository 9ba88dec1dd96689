# Certificate study b (issue 21, docs/observer.md): the Franka Panda on the cube's meridian
# (panda_cube_path) over 200 arms: an unknown tool of [0, 1] kg (uniform) with its centre of
# mass within 5 cm of the flange point (uniform in the ball), and each link's mass and
# inertia within +-20 % of the URDF. The same draws under
# - thesis_pd:    panda_cube_path as shipped (transversal PD 9 / 6, nested PD 9 / 6 / 6);
# - pid_redesign: transversal PID 9 / 12 / 6 + Lyapunov redesign, nested PID + redesign;
# - observer:     the thesis's PD with the joint-space disturbance observer (20 rad/s);
# - observer_fast: the same at 60 rad/s.
#
# Measured (200 draws, 2026-12-22, 2 workers, 7.2 min): lost the surface / errors / steady
# median: thesis_pd 149 / 0 / 95.9 mm, pid_redesign 155 / 0 / 54.3 mm, observer 32 / 0 /
# 0.85 mm, observer_fast 71 / 0 / 0.84 mm. Again at 16:39 UTC (8.4 min) after the observer's
# two mends (docs/observer.md): observer 24 / 0, steady distance away from switches median
# 0.32 mm (the perfect model's 0.56 mm); observer_fast 43 / 0, 0.24 mm. Every loss is at the
# approach's first corner, 1.1-1.3 s in, nearer the surface than the perfect model there
# (README, "Study b's losses are its approach").
#
#   polystab sweep diagrams/sweeps/observer_panda_cube_path.yaml --workers 1 \
#       --out observer_panda_cube_path.parquet --plot observer_panda_cube_path.png
scenario: ../panda_cube_path.yaml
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
    tangential: !PathFollowing
      ki: 9.0
      integral_limit: 0.005
      ki_speed: 3.0
      speed_integral_limit: 0.05
      redesign_bound: 0.5
      redesign_boundary_layer: 0.01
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
