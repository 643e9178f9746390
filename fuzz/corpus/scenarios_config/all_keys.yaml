format: ridesense-scenarios
version: 1
simulation: {output_step_s: 0.001, relative_tolerance: 1.0e-8, abs_tol_position: 1.0e-9, abs_tol_velocity: 1.0e-7, max_steps: 200000, max_step_s: 0, nonlinear_solver: newton_dense}
defaults: {obstacle_time_s: 0.5, duration_s: 3.0}
matrix:
  shape: [bump, pothole]
  speed_mps: [5.0, 7.5]
  height_m: [0.05]
  length_m: [1.00, 1.25]
  side: [both, left, right]
runs:
  - {id: my-run_1.0, shape: bump, speed_mps: 3.33, height_m: 0.123, length_m: 0.5, side: right, obstacle_time_s: 0.2, duration_s: 2}
  - shape: flat
    speed_mps: +5
    duration_s: 1.0
