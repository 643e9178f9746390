// Sensor characteristics (paper Table 5): white-noise standard deviations at 250 Hz.
#pragma once

#include <cstdint>

namespace ridesense::vehicle {

struct SensorParameters {
  double sample_rate = 250.0;          ///< [Hz]; must divide the 1 kHz truth rate
  double accelerometer_noise = 0.45;   ///< sigma [m/s^2], 3 axes, IMU at the chassis CG
  double gyroscope_noise = 0.011;      ///< sigma [rad/s], 3 axes
  double deflection_noise = 0.01;      ///< sigma [m], strut length, 4 corners
  std::uint64_t master_seed = 1;       ///< combined with the scenario id by a stable hash
};

}  // namespace ridesense::vehicle
