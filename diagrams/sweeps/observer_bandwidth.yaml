# The observer's limits (issue 21, item 4; docs/observer.md, "The observer's limits"):
# panda_cube_top_payload (the Panda on the cube's top facet, a 1 kg tool 5 cm beyond the
# flange that the controller does not know, the joint-space disturbance observer on) over
# the observer's bandwidth, the control period (10 ms and 1 ms) and the measurement noise
# (none, and study a's: 1e-4 rad on positions, 1e-3 rad/s on velocities). The bandwidth stays
# below pi / T at 10 ms (314 rad/s: above it the scenario is refused); 0.5 rad/s stands for
# almost no observer (without one the tool pulls the end-effector 208 mm off the facet).
# The figure: steady distance (the last second's mean) against the bandwidth.
#
#   polystab sweep diagrams/sweeps/observer_bandwidth.yaml --workers 2 \
#       --out observer_bandwidth.parquet --plot observer_bandwidth.png
scenario: ../panda_cube_top_payload.yaml
duration: 10.0
grid:
  disturbance_observer.bandwidth: [0.5, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 300.0]
  control_period: [0.01, 0.001]
  variant: [quiet, noisy]
variants:
  quiet: {}
  noisy:
    uncertainty:
      position_noise: 1.0e-4
      velocity_noise: 1.0e-3
      noise_seed: 7
