# The 72 runs of the paper (Table 4): every combination of speed, height, length, side and
# shape. The front axle reaches the obstacle at 1.0 s; each run lasts 5.0 s.
# Schema: docs/configs.md.
format: ridesense-scenarios
version: 1
simulation:
  output_step_s: 0.001
  relative_tolerance: 1.0e-8
  abs_tol_position: 1.0e-9
  abs_tol_velocity: 1.0e-7
  max_steps: 200000
  max_step_s: 0.0
  nonlinear_solver: fixed_point   # or newton_dense (CVODE Newton + dense direct solver); see docs/model.md
defaults: {obstacle_time_s: 1.0, duration_s: 5.0}
matrix:
  shape: [bump, pothole]
  speed_mps: [5.0, 7.5, 10.0]
  height_m: [0.05, 0.10]
  length_m: [1.00, 1.25]
  side: [both, left, right]
