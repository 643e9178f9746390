# Solver faults (tests/cli/solver_fault.sh): runs that must succeed beside one that cannot.
# Schema: docs/configs.md. Default simulation settings.
format: ridesense-scenarios
version: 1
defaults: {obstacle_time_s: 0.3, duration_s: 0.8}
runs:
  # fine
  - {shape: flat, speed_mps: 5.0, duration_s: 0.5}
  - {shape: bump, speed_mps: 10.0, height_m: 0.05, length_m: 1.00, side: both}
  # a 30 cm bump drives the front-left wheel past the end of its travel: the mechanism stops
  # closing and CVODE's step collapses (the run must fail, quickly, saying why)
  - {shape: bump, speed_mps: 10.0, height_m: 0.30, length_m: 1.00, side: left}
  # an 80 cm pothole: the right tyres lose contact right at the pothole's start (a root on a
  # breakpoint of the road input), which must not stop the run
  - {shape: pothole, speed_mps: 10.0, height_m: 0.80, length_m: 1.00, side: right}
