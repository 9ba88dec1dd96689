# Certificate study a (issue 21, docs/observer.md): cube_path_friction_on on our arm over 200
# arms: each link's mass and inertia within +-20 % of the controller's model, its centre of
# mass within +-1 cm per axis, each joint's LuGre torques within +-50 %; position noise
# 1e-4 rad and velocity noise 1e-3 rad/s (standard deviations), 10 ms, a one-period
# computation delay compensated by the state predictor. The same draws under
# - thesis_pd:    the thesis's PD (transversal 108 / 18, nested PD 27 / 9, kd_speed 6; no
#                 integrals, no redesign);
# - pid_redesign: cube_path_friction_on as shipped (PID 108 / 216 / 18 + Lyapunov redesign,
#                 nested PID + redesign, speed integral);
# - observer:     the thesis's PD with the joint-space disturbance observer (20 rad/s);
# - observer_fast: the same at 60 rad/s.
#
# Measured (200 draws, 2026-12-22, 2 workers, 8.2 min): lost the surface / errors / steady
# median: thesis_pd 100 / 33 / 13.5 mm, pid_redesign 105 / 33 / 15.8 mm, observer 12 / 0 /
# 1.51 mm, observer_fast 17 / 0 / 1.41 mm. Again at 16:48 UTC (9.8 min) after the observer's
# two mends (docs/observer.md): observer 0 / 0, steady distance away from switches median
# 0.025 mm (95 % 0.042 mm), corners 95 % 4.0 mm (1.45x the perfect model's); observer_fast
# 0 / 0, 0.021 / 0.032 mm, 2.87 mm (1.06x).
#
#   polystab sweep diagrams/sweeps/observer_cube_path_friction.yaml --workers 1 \
#       --out observer_cube_path_friction.parquet --plot observer_cube_path_friction.png
scenario: ../cube_path_friction.yaml
scenario_name: cube_path_friction_on
duration: 10.0
grid:
  variant: [thesis_pd, pid_redesign, observer, observer_fast]
variants:
  thesis_pd:
    computation_delay: 1
    transversal: !PD {kp: 108.0, kd: 18.0}
    tangential: !PathFollowing {ki: 0.0, ki_speed: 0.0, redesign_bound: 0.0}
  pid_redesign:
    computation_delay: 1
  observer:
    computation_delay: 1
    transversal: !PD {kp: 108.0, kd: 18.0}
    tangential: !PathFollowing {ki: 0.0, ki_speed: 0.0, redesign_bound: 0.0}
    disturbance_observer: {bandwidth: 20.0}
  observer_fast:
    computation_delay: 1
    transversal: !PD {kp: 108.0, kd: 18.0}
    tangential: !PathFollowing {ki: 0.0, ki_speed: 0.0, redesign_bound: 0.0}
    disturbance_observer: {bandwidth: 60.0}
samples: 200
seed: 21
uncertainty:
  mass: 0.2
  com: 0.01
  friction: 0.5
  position_noise: 1.0e-4
  velocity_noise: 1.0e-3
