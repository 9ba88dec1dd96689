# Monte Carlo of panda_cube_damped_normal (docs/sweeps.md, docs/arms.md "Limits kept in the
# torque solve"): the Franka Panda sliding over the cube with the tool normal, over arms
# whose links' masses and inertias are within +-20 % of the controller's model (uniform,
# seeded per draw: every variant meets the same arms), under
# - free:                         constraints: null (today's law, which does not know the
#                                 limits);
# - constrained:                  panda_cube_damped_normal as shipped (joint, velocity and
#                                 torque limits kept by the QP, margin 0.05 rad);
# - constrained_observer:         the same with the disturbance observer (20 rad/s), whose
#                                 estimate the QP subtracts within the limits;
# - constrained_observer_braking: and each joint's speed towards a limit bounded by
#                                 sqrt(2 a d), a = 5 rad/s^2.
# 10 s runs (the first four switches). The acceptance: no constrained run stops at a joint
# limit.
#
# Measured (200 draws each, 2026-12-22, 2 workers, 3.7 min a pair of variants):
# - free: 199 of 200 stop at a joint limit (joint 2, 0.22-0.39 s);
# - constrained: 1 stops at a joint limit (joint 3, 1.2 mrad past it, too fast to stop
#   within the torque limits), 17 at a singular task Jacobian; the 182 that run end a median
#   96 mm (95th percentile 231 mm) off the surface: the limits hold, the surface does not;
# - constrained_observer: 2 stop at a joint limit, 2 at a singular Jacobian; the 196 that
#   run end 0.69 mm (95 %: 6.8 mm) off the surface;
# - constrained_observer_braking: none stops (0 of 200); final distance 0.56 mm median,
#   5.4 mm at the 95th percentile, 21.2 mm at worst; no torque saturated.
# (Again 16:25-16:38 UTC, 12.8 min, the observer started from its first residual; started
# from zero: 4 + 2 stops, 0.74 / 5.6 mm; braking 0 stops, 0.59 / 6.7 / 12.4 mm.)
#
#   polystab sweep diagrams/sweeps/panda_cube_damped_normal_montecarlo.yaml --workers 1 \
#       --out panda_cube_damped_normal_montecarlo.parquet
scenario: ../panda_cube_damped_normal.yaml
duration: 10.0
grid:
  variant: [free, constrained, constrained_observer, constrained_observer_braking]
variants:
  free:
    constraints: null
  constrained: {}
  constrained_observer:
    disturbance_observer: {bandwidth: 20.0}
  constrained_observer_braking:
    disturbance_observer: {bandwidth: 20.0}
    constraints:
      joint_limits: true
      velocity_limits: true
      torque_limits: true
      margin: 0.05
      braking_acceleration: 5.0
samples: 200
seed: 22
uncertainty: {mass: 0.2}
