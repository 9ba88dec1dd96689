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
# Measured (20 draws, 2026-12-22): free: 19 of 20 stop at joint 2's limit (0.22-0.39 s);
# constrained: 0 of 20 stop at a joint limit, 1 stops at a singular task Jacobian (3.72 s,
# joints 2 and 4 near their limits), 19 run the 10 s, but they end a median 63 mm (max
# 240 mm) off the surface: with the mass error the limits, kept hard, push the surface task
# aside (it gives way last, but it does give way). Not yet a usable controller under a
# 20 % mass error; 200 draws not run.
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
samples: 20
seed: 22
uncertainty: {mass: 0.2}
