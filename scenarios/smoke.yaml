# Three short runs for fast tests: a symmetric bump, an asymmetric pothole and a flat road.
# Schema: docs/configs.md.
format: ridesense-scenarios
version: 1
defaults: {obstacle_time_s: 0.3, duration_s: 1.5}
runs:
  - {shape: bump, speed_mps: 10.0, height_m: 0.05, length_m: 1.00, side: both}
  - {shape: pothole, speed_mps: 7.5, height_m: 0.10, length_m: 1.00, side: left}
  - {shape: flat, speed_mps: 5.0, duration_s: 1.0}
