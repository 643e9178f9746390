# Sensors of the paper (Table 5): additive white Gaussian noise, sampled at 250 Hz from the
# 1 kHz truth. IMU at the chassis CG, axes along the chassis axes. Schema: docs/configs.md.
format: ridesense-sensors
version: 1
master_seed: 20260183          # with each scenario id, through a stable hash, seeds its noise
sample_rate_hz: 250            # must divide the 1000 Hz truth rate
accelerometer: {noise_std_mps2: 0.45}    # 3 axes, specific force
gyroscope: {noise_std_radps: 0.011}      # 3 axes, body angular velocity
deflection: {noise_std_m: 0.01}          # strut length, 4 corners
