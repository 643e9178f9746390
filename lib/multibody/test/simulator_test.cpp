#include "multibody/simulator.h"

#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "paper_vehicle.h"

namespace ridesense::multibody {
namespace {

constexpr double kConstraintTol = 1e-9;   // [m] along a run (SPEC section 3)
constexpr double kEnergyDriftTol = 1e-6;  // relative, over 5 s without damping
constexpr double kSymmetryTol = 1e-12;    // round-off level for roll [rad], y [m], yaw [rad]

vehicle::Scenario bump(double speed, double height, vehicle::ObstacleSide side, double duration) {
  return testing::bump_scenario(speed, height, side, 0.3, duration);
}

TEST(Simulator, OutputSamplesAgreeWithAFullEvaluationAtTheirState) {
  // The samples take z_ddot from CVODE's interpolant where its steps allow, and the rest from an
  // EvaluationLevel::kSample evaluation (no R, M, Q). At each sample's (z, z_dot) a full
  // evaluation must give the same strut rates, forces and energy to round-off, and z_ddot to
  // about the local error over a step (measured: <= 6.6e-4 m/s^2 over the 72 paper runs, with
  // |z_ddot| up to 205 m/s^2).
  const VehicleModel model(testing::paper_vehicle());
  const vehicle::Scenario s = bump(10.0, 0.10, vehicle::ObstacleSide::kLeft, 1.5);
  const SimulationResult run = simulate_scenario(model, s, {});
  ASSERT_TRUE(run.ok) << run.error;
  const vehicle::RoadInput road(s, model.parameters().wheelbase());
  VehicleData data(model);
  double z_ddot_diff = 0.0, z_ddot_max = 0.0, energy_diff = 0.0, rate_diff = 0.0, force_diff = 0.0;
  for (const TruthSample& sample : run.samples) {
    std::array<vehicle::ContactInput, vehicle::kNumCorners> in;
    for (int i = 0; i < vehicle::kNumCorners; ++i) in[i] = road.at(i, sample.time);
    ASSERT_EQ(evaluate(model, data, sample.z, sample.z_dot, in), EvaluationStatus::kOk);
    z_ddot_diff = std::max(z_ddot_diff, (data.z_ddot - sample.z_ddot).cwiseAbs().maxCoeff());
    z_ddot_max = std::max(z_ddot_max, data.z_ddot.cwiseAbs().maxCoeff());
    const double energy = data.kinetic_energy + data.potential_energy;
    energy_diff = std::max(energy_diff, std::abs(energy - sample.energy) / std::abs(energy));
    for (int i = 0; i < vehicle::kNumCorners; ++i) {
      rate_diff = std::max(rate_diff, std::abs(data.corners[i].strut_rate - sample.strut_rate[i]));
      force_diff = std::max(force_diff, std::abs(data.corners[i].strut_force - sample.strut_force[i]));
    }
  }
  RecordProperty("max_z_ddot_difference", std::to_string(z_ddot_diff));
  EXPECT_GT(z_ddot_max, 10.0);  // the bump excites the wheel: a meaningful comparison
  EXPECT_LT(z_ddot_diff, 2e-3);
  EXPECT_GT(z_ddot_diff, 0.0);  // the interpolant is in use (a full evaluation would agree exactly)
  EXPECT_LT(energy_diff, 1e-12);
  EXPECT_LT(rate_diff, 1e-12);
  EXPECT_LT(force_diff, 1e-8);
}

TEST(Simulator, EnergyIsConservedWithoutDamping) {
  const VehicleModel model(testing::undamped(testing::paper_vehicle()));
  VehicleData data(model);
  StaticEquilibriumOptions options;
  options.forward_speed = 7.5;
  const StaticEquilibrium eq = solve_static_equilibrium(model, data, options);
  ASSERT_TRUE(eq.converged);
  ASSERT_EQ(evaluate(model, data, eq.z, eq.z_dot, {}), EvaluationStatus::kOk);
  const double e_equilibrium = data.kinetic_energy + data.potential_energy;
  // Perturbed start: heave, roll, pitch, one wheel pushed up and every rate non-zero.
  GenVec z = eq.z, z_dot = eq.z_dot;
  testing::perturb_start(&z, &z_dot);
  vehicle::Scenario flat;
  flat.speed = 7.5;
  flat.duration = 5.0;
  const vehicle::RoadInput road(flat, model.parameters().wheelbase());
  const SimulationResult run = simulate(model, road, z, z_dot, 5.0, testing::energy_test_settings());
  ASSERT_TRUE(run.ok) << run.error;
  const double e0 = run.samples.front().energy;
  const double perturbation = e0 - e_equilibrium;  // energy the motion carries [J]
  ASSERT_GT(perturbation, 1.0);
  double drift = 0.0;
  for (const auto& s : run.samples) drift = std::max(drift, std::abs(s.energy - e0));
  RecordProperty("relative_drift_of_perturbation_energy", std::to_string(drift / perturbation));
  RecordProperty("relative_drift_of_total_energy", std::to_string(drift / e0));
  EXPECT_LT(drift / perturbation, kEnergyDriftTol);
  EXPECT_EQ(run.contact_losses, 0);
}

TEST(Simulator, BumpRunKeepsConstraintsAndSymmetry) {
  const VehicleModel model(testing::paper_vehicle());
  const SimulationResult run =
      simulate_scenario(model, bump(10.0, 0.10, vehicle::ObstacleSide::kBoth, 1.5), {});
  ASSERT_TRUE(run.ok) << run.error;
  ASSERT_EQ(run.samples.size(), 1501u);
  double residual = 0.0, roll = 0.0, lateral = 0.0, yaw = 0.0, heave = 0.0;
  for (const auto& s : run.samples) {
    residual = std::max(residual, s.constraint_residual);
    roll = std::max(roll, std::abs(s.z[Coord::kRoll]));
    lateral = std::max(lateral, std::abs(s.z[Coord::kY]));
    yaw = std::max(yaw, std::abs(s.z[Coord::kYaw]));
    heave = std::max(heave, std::abs(s.z[Coord::kZ] - run.samples.front().z[Coord::kZ]));
  }
  RecordProperty("max_constraint_residual_m", std::to_string(residual));
  EXPECT_LT(residual, kConstraintTol);
  EXPECT_LT(roll, kSymmetryTol);
  EXPECT_LT(lateral, kSymmetryTol);
  EXPECT_LT(yaw, kSymmetryTol);
  EXPECT_GT(heave, 0.01);  // the bump did move the chassis
  double strut_mismatch = 0.0, tyre_mismatch = 0.0;
  for (const auto& s : run.samples) {
    strut_mismatch = std::max(strut_mismatch, std::abs(s.strut_length[0] - s.strut_length[1]));
    tyre_mismatch = std::max(tyre_mismatch, std::abs(s.tyre_force[2] - s.tyre_force[3]));
  }
  EXPECT_LT(strut_mismatch, kSymmetryTol);
  EXPECT_LT(tyre_mismatch, 1e-6);  // [N], of forces of order 1e4 N
}

TEST(Simulator, ContactIsLostAndRegainedOverATenCentimetreBump) {
  const VehicleModel model(testing::paper_vehicle());
  const SimulationResult run =
      simulate_scenario(model, bump(10.0, 0.10, vehicle::ObstacleSide::kLeft, 1.5), {});
  ASSERT_TRUE(run.ok) << run.error;
  EXPECT_GT(run.contact_losses, 0);
  EXPECT_GE(run.statistics.root_returns, 2 * run.contact_losses);  // every loss is followed by a regain
  int airborne = 0;
  for (const auto& s : run.samples) {
    for (int i = 0; i < 4; ++i) {
      ASSERT_GE(s.tyre_force[i], 0.0);
      if (s.tyre_force[i] == 0.0) ++airborne;
    }
  }
  EXPECT_GT(airborne, 0);
  // Back on the ground at the end of the run.
  for (int i = 0; i < 4; ++i) EXPECT_GT(run.samples.back().tyre_force[i], 1000.0);
}

TEST(Simulator, AFlatRoadAtSpeedStaysAtEquilibrium) {
  const VehicleModel model(testing::paper_vehicle());
  vehicle::Scenario flat;
  flat.speed = 10.0;
  flat.duration = 1.0;
  StaticEquilibrium eq;
  const SimulationResult run = simulate_scenario(model, flat, {}, &eq);
  ASSERT_TRUE(run.ok) << run.error;
  const auto& last = run.samples.back();
  EXPECT_NEAR(last.z[Coord::kX], 10.0, 1e-9);
  for (int k : kRideCoordinates) EXPECT_NEAR(last.z[k], eq.z[k], 1e-9);
}

TEST(Simulator, SolverFailureIsReportedWithFlagTimeAndStatistics) {
  const VehicleModel model(testing::paper_vehicle());
  vehicle::SimulationSettings settings;
  settings.max_steps = 3;                 // absurdly small work budget per output interval
  settings.relative_tolerance = 1e-14;    // and an absurdly tight tolerance
  settings.abs_tol_position = 1e-16;
  settings.abs_tol_velocity = 1e-16;
  const SimulationResult run =
      simulate_scenario(model, bump(10.0, 0.10, vehicle::ObstacleSide::kLeft, 1.0), settings);
  EXPECT_FALSE(run.ok);
  EXPECT_NE(run.error.find("CV_TOO_MUCH_WORK"), std::string::npos) << run.error;
  EXPECT_NE(run.error.find("at t = "), std::string::npos) << run.error;
  EXPECT_NE(run.error.find("steps"), std::string::npos) << run.error;
}

TEST(Simulator, RunsAreDeterministic) {
  const VehicleModel model(testing::paper_vehicle());
  const auto scenario = bump(7.5, 0.05, vehicle::ObstacleSide::kRight, 0.8);
  const SimulationResult a = simulate_scenario(model, scenario, {});
  const SimulationResult b = simulate_scenario(model, scenario, {});
  ASSERT_TRUE(a.ok && b.ok);
  ASSERT_EQ(a.samples.size(), b.samples.size());
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    ASSERT_EQ(a.samples[k].z, b.samples[k].z);
    ASSERT_EQ(a.samples[k].z_ddot, b.samples[k].z_ddot);
  }
}

}  // namespace
}  // namespace ridesense::multibody
