# Monte Carlo of cube_path_friction_on (docs/sweeps.md): the meridian of the cube with LuGre
# friction, from rest on the +x facet, over 200 arms: each link's mass and inertia within
# +-20 % of the controller's model, each joint's LuGre torques within +-50 % (uniform, seeded
# per draw: both controllers meet the same 200 arms), under
# - nominal: the same gains without the robust terms (transversal PD 108 / 18, nested PD
#            27 / 9, kd_speed 6; no integrals, no redesign: cube_path_friction.yaml's
#            comparison);
# - robust:  cube_path_friction_on as shipped (transversal PID 108 / 216 / 18 + Lyapunov
#            redesign, nested PID + redesign, speed integral).
# 10 s runs: three corners (switches near 1.4, 5.1 and 8.2 s).
#
#   polystab sweep diagrams/sweeps/cube_path_friction_montecarlo.yaml \
#       --out cube_path_friction_montecarlo.parquet --plot cube_path_friction_montecarlo.png
scenario: ../cube_path_friction.yaml
scenario_name: cube_path_friction_on
duration: 10.0
grid:
  variant: [nominal, robust]
variants:
  nominal:
    transversal: !PD {kp: 108.0, kd: 18.0}
    tangential: !PathFollowing {ki: 0.0, ki_speed: 0.0, redesign_bound: 0.0}
  robust: {}
samples: 200
seed: 15
uncertainty: {mass: 0.2, friction: 0.5}
