# Monte Carlo of panda_cube_damped_normal (docs/sweeps.md, docs/arms.md "Limits kept in the
# torque solve"): the Franka Panda sliding over the cube with the tool normal, over arms
# whose links' masses and inertias are within +-20 % of the controller's model (uniform,
# seeded per draw: both variants meet the same arms), under
# - free:        constraints: null (today's law, which does not know the limits);
# - constrained: panda_cube_damped_normal as shipped (joint, velocity and torque limits
#                kept by the QP, margin 0.05 rad).
# 10 s runs (the first four switches). The acceptance: no constrained run stops at a joint
# limit.
#
# Measured (200 draws, 2026-12-22, 2 workers, 3.7 min): free: 199 of 200 stop at a joint
# limit (joint 2, 0.22-0.39 s); constrained: 1 of 200 stops at a joint limit (joint 3 at
# 9.70 s, 1.2 mrad past it, moving too fast to stop within the torque limits), 17 at a
# singular task Jacobian (joints pressed against their limits), 182 run the 10 s but end a
# median 96 mm (95th percentile 231 mm) off the surface, 26 of them after losing it: with the
# mass error the limits, kept hard, push the surface task aside (it gives way last, but it
# gives way). Not yet a usable controller under a 20 % mass error.
#
#   polystab sweep diagrams/sweeps/panda_cube_damped_normal_montecarlo.yaml --workers 1 \
#       --out panda_cube_damped_normal_montecarlo.parquet
scenario: ../panda_cube_damped_normal.yaml
duration: 10.0
grid:
  variant: [free, constrained]
variants:
  free:
    constraints: null
  constrained: {}
samples: 200
seed: 22
uncertainty: {mass: 0.2}
