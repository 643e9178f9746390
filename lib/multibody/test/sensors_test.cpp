#include "multibody/sensors.h"

#include <cmath>

#include <gtest/gtest.h>

#include "multibody/chassis_kinematics.h"

namespace ridesense::multibody {
namespace {

std::vector<TruthSample> still_vehicle(int n, double roll, double pitch) {
  std::vector<TruthSample> truth(n);
  for (int k = 0; k < n; ++k) {
    truth[k].time = 1e-3 * k;
    truth[k].z[Coord::kRoll] = roll;
    truth[k].z[Coord::kPitch] = pitch;
    truth[k].strut_length = {0.48, 0.48, 0.51, 0.51};
  }
  return truth;
}

TEST(Sensors, AccelerometerAtRestReadsGravityInBodyAxes) {
  // At rest the specific force is +g along world z, seen in the tilted body frame.
  const double roll = 0.02, pitch = 0.016, g = 9.81;
  const auto truth = still_vehicle(41, roll, pitch);
  vehicle::SensorParameters sensors;
  const SensorSignals s = simulate_sensors(truth, 1e-3, sensors, g, 1);
  ASSERT_EQ(s.time.size(), 11u);  // 250 Hz from 1 kHz: every 4th sample
  EXPECT_DOUBLE_EQ(s.time[1], 4e-3);
  const Vec3 expected = chassis_rotation(roll, pitch, 0).transpose() * Vec3(0, 0, g);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(s.accelerometer_clean(0, k), expected[k], 1e-12);
  // Nose-down pitch tips the body x axis towards the ground: f_x = -g sin(theta) < 0.
  EXPECT_NEAR(s.accelerometer_clean(0, 0), -g * std::sin(pitch), 1e-12);
  EXPECT_NEAR(s.deflection_clean(3, 2), 0.51, 0);
}

TEST(Sensors, GyroscopeReadsBodyRates) {
  auto truth = still_vehicle(5, 0.0, 0.1);
  for (auto& t : truth) t.chassis_angular_velocity = Vec3(0.0, 0.0, 0.5);  // yaw rate in world
  const SensorSignals s = simulate_sensors(truth, 1e-3, {}, 9.81, 1);
  // Body z is tilted by the pitch: omega_B = Ry(theta)^T (0, 0, r) = (-r sin, 0, r cos).
  EXPECT_NEAR(s.gyroscope_clean(0, 0), -0.5 * std::sin(0.1), 1e-12);
  EXPECT_NEAR(s.gyroscope_clean(0, 2), 0.5 * std::cos(0.1), 1e-12);
}

TEST(Sensors, NoiseHasTheConfiguredSigmaAndIsReproducible) {
  const auto truth = still_vehicle(4 * 20000 + 1, 0.0, 0.0);
  vehicle::SensorParameters sensors;
  const SensorSignals a = simulate_sensors(truth, 1e-3, sensors, 9.81, 77);
  const SensorSignals b = simulate_sensors(truth, 1e-3, sensors, 9.81, 77);
  const SensorSignals c = simulate_sensors(truth, 1e-3, sensors, 9.81, 78);
  EXPECT_EQ(a.accelerometer, b.accelerometer);
  EXPECT_NE(a.accelerometer, c.accelerometer);
  const auto sigma = [](const auto& noisy, const auto& clean, int col) {
    const auto e = (noisy.col(col) - clean.col(col)).eval();
    const double mean = e.mean();
    return std::sqrt((e.array() - mean).square().sum() / (e.size() - 1));
  };
  const int n = static_cast<int>(a.time.size());
  const double tol = 4.0 / std::sqrt(2.0 * n);  // 4 sigma of a sample standard deviation
  EXPECT_NEAR(sigma(a.accelerometer, a.accelerometer_clean, 2) / 0.45, 1.0, tol);
  EXPECT_NEAR(sigma(a.gyroscope, a.gyroscope_clean, 0) / 0.011, 1.0, tol);
  EXPECT_NEAR(sigma(a.deflection, a.deflection_clean, 3) / 0.01, 1.0, tol);
}

TEST(Sensors, ScaledNoiseIsTheSameRealisationScaled) {
  const auto truth = still_vehicle(401, 0.0, 0.0);
  NoiseScales half;
  half.accelerometer = 0.5;
  half.deflection = 0.25;
  const SensorSignals full = simulate_sensors(truth, 1e-3, {}, 9.81, 5);
  const SensorSignals scaled = simulate_sensors(truth, 1e-3, {}, 9.81, 5, half);
  for (int j = 0; j < 100; ++j) {
    EXPECT_NEAR(scaled.accelerometer(j, 1) - scaled.accelerometer_clean(j, 1),
                0.5 * (full.accelerometer(j, 1) - full.accelerometer_clean(j, 1)), 1e-15);
    EXPECT_NEAR(scaled.deflection(j, 0) - scaled.deflection_clean(j, 0),
                0.25 * (full.deflection(j, 0) - full.deflection_clean(j, 0)), 1e-15);
    EXPECT_EQ(scaled.gyroscope(j, 2), full.gyroscope(j, 2));
  }
}

TEST(Sensors, RateThatDoesNotDivideTheTruthRateIsRejected) {
  vehicle::SensorParameters sensors;
  sensors.sample_rate = 300.0;
  EXPECT_EQ(sensor_decimation(1e-3, 300.0), 0);
  EXPECT_EQ(sensor_decimation(1e-3, 250.0), 4);
  EXPECT_THROW(simulate_sensors(still_vehicle(10, 0, 0), 1e-3, sensors, 9.81, 1), std::invalid_argument);
}

}  // namespace
}  // namespace ridesense::multibody
