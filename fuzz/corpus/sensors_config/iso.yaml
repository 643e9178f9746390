format: ridesense-sensors
version: 1
master_seed: 18446744073709551615
sample_rate_hz: 125
accelerometer: {noise_std_mps2: 0}
gyroscope: {noise_std_radps: 1.0e-3}
deflection: {noise_std_m: +0.5}
