# 16 short runs for the ekf-run crash-safety test (tests/cli/ekf_interrupt.sh): enough files
# that a kill lands part-way, short enough to generate in a few seconds. Schema: docs/configs.md.
# 2 x 2 x 2 x 1 x 2 = 16 runs of 1.5 s
format: ridesense-scenarios
version: 1
defaults: {obstacle_time_s: 0.3, duration_s: 1.5}
matrix:
  shape: [bump, pothole]
  speed_mps: [7.5, 10.0]
  height_m: [0.05, 0.08]
  length_m: [1.00]
  side: [both, left]
