# Monte Carlo of plane_friction (docs/sweeps.md): is the thesis's robust law robust to the
# model errors it claims to absorb? 200 arms, each link's mass and inertia within +-20 % of
# the controller's model and each joint's LuGre torques within +-50 % of plane_friction's
# (uniform, seeded per draw: both controllers meet the same 200 arms), under
# - nominal: plane_friction's transversal PD 9 / 6 (the thesis's nominal law);
# - robust:  plane_friction_robust's PID + Lyapunov redesign (kp 29, ki 12, kd 6, rho 0.2,
#            mu 1e-4, integral clamp 0.05 m s).
# The tangential point law (PD 1 / 2) and the redundant wrist PD are the same in both.
# 12 s runs: the robust law's distance still creeps down after 10 s (plane_friction_robust
# runs 16 s), so steady_distance (the mean over the last second) is an upper bound for it.
#
#   polystab sweep diagrams/sweeps/plane_friction_montecarlo.yaml \
#       --out plane_friction_montecarlo.parquet --plot plane_friction_montecarlo.png
scenario: ../plane_friction.yaml
duration: 12.0
grid:
  variant: [nominal, robust]
variants:
  nominal: {}
  robust:
    transversal: !LyapunovRedesign {kp: 29.0, ki: 12.0, kd: 6.0, bound: 0.2,
                                    boundary_layer: 1.0e-4, integral_limit: 0.05,
                                    reset_on_facet_switch: true}
samples: 200
seed: 15
uncertainty: {mass: 0.2, friction: 0.5}
