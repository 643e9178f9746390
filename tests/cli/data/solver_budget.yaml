# Absurd simulation settings (tests/cli/solver_fault.sh): 3 CVODE steps per 1 ms output
# interval are too few for any run. Schema: docs/configs.md.
format: ridesense-scenarios
version: 1
simulation: {max_steps: 3}
defaults: {obstacle_time_s: 0.3, duration_s: 0.8}
runs:
  - {shape: flat, speed_mps: 5.0, duration_s: 0.5}
  - {shape: bump, speed_mps: 10.0, height_m: 0.05, length_m: 1.00, side: both}
