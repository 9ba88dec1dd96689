# Tuning cube_path (docs/sweeps.md): how the selector's epsilon and dwell time and the
# transversal PD's gains trade the corner excursion (max distance to the path within 0.5 s
# of a switch), the overshoot through the new facet's plane and the number of switches.
# A perfect model, one run per grid point (3 x 3 x 2 x 2 = 36 runs); 12 s runs: the first
# corners come after 4.5 s (cube_path.yaml's measurements use 12 s too).
#
#   polystab sweep diagrams/sweeps/cube_path_tuning.yaml --out cube_path_tuning.parquet \
#       --plot cube_path_tuning.png
scenario: ../cube_path.yaml
duration: 12.0
grid:
  selection.epsilon: [0.005, 0.01, 0.015]
  selection.dwell_time: [0.05, 0.15, 0.3]
  transversal.kp: [9.0, 36.0]
  transversal.kd: [6.0, 12.0]
