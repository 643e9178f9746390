// Solver faults of the reference simulation: every way CVODE can give up must come back as a
// failed SimulationResult whose error says what failed, when and why (the CVODE flag name, the
// time reached, the setting or model condition behind it, CVODE's own message), quickly, and
// without CVODE printing to stderr (parallel runs would interleave unattributed lines there).
#include <string>

#include <gtest/gtest.h>

#include "multibody/simulator.h"
#include "paper_vehicle.h"

namespace ridesense::multibody {
namespace {

vehicle::Scenario obstacle(vehicle::ObstacleShape shape, double speed, double height, double length,
                           vehicle::ObstacleSide side, double duration) {
  vehicle::Scenario s;
  s.speed = speed;
  s.shape = shape;
  s.height = height;
  s.length = length;
  s.side = side;
  s.obstacle_time = 0.3;
  s.duration = duration;
  s.id = vehicle::make_scenario_id(s);
  return s;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(SolverFault, TooMuchWorkNamesTheFlagTheTimeTheSettingAndCvodesMessage) {
  const VehicleModel model(testing::paper_vehicle());
  vehicle::SimulationSettings settings;
  settings.max_steps = 3;  // far too few steps per 1 ms output interval
  ::testing::internal::CaptureStderr();
  const SimulationResult run = simulate_scenario(
      model, obstacle(vehicle::ObstacleShape::kBump, 10.0, 0.05, 1.0, vehicle::ObstacleSide::kBoth, 1.0),
      settings);
  const std::string stderr_text = ::testing::internal::GetCapturedStderr();
  RecordProperty("error", run.error);
  ASSERT_FALSE(run.ok);
  EXPECT_TRUE(contains(run.error, "CVode failed with CV_TOO_MUCH_WORK at t = ")) << run.error;
  EXPECT_TRUE(contains(run.error, "simulation.max_steps = 3")) << run.error;
  EXPECT_TRUE(contains(run.error, "CVODE: ")) << run.error;  // CVODE's own words, kept
  EXPECT_TRUE(contains(run.error, "mxstep")) << run.error;
  EXPECT_TRUE(contains(run.error, "steps ")) << run.error;
  EXPECT_GE(run.statistics.steps, 3);
  EXPECT_LT(run.time_reached, 1e-3);  // the first output interval already needs more
  EXPECT_EQ(stderr_text.find("CVODE"), std::string::npos) << "CVODE printed:\n" << stderr_text;
}

TEST(SolverFault, UnreachableTolerancesAreReportedWithTheSettings) {
  const VehicleModel model(testing::paper_vehicle());
  vehicle::SimulationSettings settings;
  settings.relative_tolerance = 1e-30;  // below double precision: CVODE refuses (CV_TOO_MUCH_ACC)
  settings.abs_tol_position = 1e-300;
  settings.abs_tol_velocity = 1e-300;
  ::testing::internal::CaptureStderr();
  const SimulationResult run = simulate_scenario(
      model, obstacle(vehicle::ObstacleShape::kBump, 10.0, 0.05, 1.0, vehicle::ObstacleSide::kBoth, 1.0),
      settings);
  const std::string stderr_text = ::testing::internal::GetCapturedStderr();
  RecordProperty("error", run.error);
  ASSERT_FALSE(run.ok);
  EXPECT_TRUE(contains(run.error, "CV_TOO_MUCH_ACC")) << run.error;
  EXPECT_TRUE(contains(run.error, "relative_tolerance 1e-30")) << run.error;
  EXPECT_TRUE(contains(run.error, "at t = ")) << run.error;
  EXPECT_EQ(stderr_text.find("CVODE"), std::string::npos) << "CVODE printed:\n" << stderr_text;
}

TEST(SolverFault, AWheelDrivenBeyondItsTravelStopsPromptlyWithTheModelCondition) {
  // A 30 cm bump at 10 m/s pushes the front-left wheel past the end of its travel: the position
  // problem stops closing, CVODE shrinks the step below the round-off of t and would take
  // max_steps (200000) futile steps, tens of seconds, before CV_TOO_MUCH_WORK. The simulator
  // stops it as soon as CVODE stops warning "t + h = t", and says what the model reported.
  const VehicleModel model(testing::paper_vehicle());
  ::testing::internal::CaptureStderr();
  const SimulationResult run = simulate_scenario(
      model, obstacle(vehicle::ObstacleShape::kBump, 10.0, 0.30, 1.0, vehicle::ObstacleSide::kLeft, 0.6),
      {});
  const std::string stderr_text = ::testing::internal::GetCapturedStderr();
  RecordProperty("error", run.error);
  ASSERT_FALSE(run.ok);
  EXPECT_TRUE(contains(run.error, "CVode failed with CV_")) << run.error;
  EXPECT_TRUE(contains(run.error, "step size fell below the round-off of t")) << run.error;
  EXPECT_TRUE(contains(run.error, "failed model evaluations, the last at t = ")) << run.error;
  EXPECT_TRUE(contains(run.error, "position problem") || contains(run.error, "mass matrix"))
      << run.error;
  // On the bump (front axle over it from 0.3 s to 0.4 s), long before max_steps.
  EXPECT_GT(run.time_reached, 0.3);
  EXPECT_LT(run.time_reached, 0.45);
  EXPECT_LT(run.statistics.steps, 20000) << run.error;
  EXPECT_FALSE(run.samples.empty());
  EXPECT_LE(run.samples.back().time, run.time_reached);
  EXPECT_EQ(stderr_text.find("CVODE"), std::string::npos) << "CVODE printed:\n" << stderr_text;
}

TEST(SolverFault, AnExtremelyStiffTyreExhaustsAStepBudgetThePaperVehicleNeedsLessThan) {
  // Tyres 1000 times stiffer than the paper's (210 MN/m): on the bump the integrator needs far
  // more steps per 1 ms output interval. A budget of 20 is enough for the paper's vehicle over
  // the same bump (it needs more than 10) and not for the stiff one (it needs more than 30).
  vehicle::SimulationSettings settings;
  settings.max_steps = 20;
  const auto scenario =
      obstacle(vehicle::ObstacleShape::kBump, 10.0, 0.05, 1.0, vehicle::ObstacleSide::kBoth, 1.0);
  const SimulationResult nominal = simulate_scenario(VehicleModel(testing::paper_vehicle()), scenario, settings);
  ASSERT_TRUE(nominal.ok) << nominal.error;
  vehicle::VehicleParameters p = testing::paper_vehicle();
  p.front.tyre_stiffness *= 1e3;
  p.rear.tyre_stiffness *= 1e3;
  const SimulationResult run = simulate_scenario(VehicleModel(p), scenario, settings);
  RecordProperty("error", run.error);
  ASSERT_FALSE(run.ok);
  EXPECT_TRUE(contains(run.error, "CVode failed with CV_TOO_MUCH_WORK at t = ")) << run.error;
  EXPECT_TRUE(contains(run.error, "simulation.max_steps = 20")) << run.error;
  // Where the front tyres meet the bump (0.3 s), not at the start of the run.
  EXPECT_GE(run.time_reached, 0.3) << run.error;
  EXPECT_LT(run.time_reached, 0.31) << run.error;
  EXPECT_EQ(run.samples.size(), 301u);  // the samples up to t = 0.3 s were taken
}

TEST(SolverFault, AContactLossAtTheStartOfAnObstacleDoesNotStopTheRun) {
  // An 80 cm pothole: the right tyres lose contact exactly where the road input has its
  // breakpoint (the pothole's start). The root return then lands on the stop time; restarting
  // towards that same stop time used to fail with CV_ILL_INPUT ("tstop ... is behind current t").
  const VehicleModel model(testing::paper_vehicle());
  const SimulationResult run = simulate_scenario(
      model,
      obstacle(vehicle::ObstacleShape::kPothole, 10.0, 0.80, 1.0, vehicle::ObstacleSide::kRight, 1.5),
      {});
  ASSERT_TRUE(run.ok) << run.error;
  EXPECT_GT(run.contact_losses, 0);
  EXPECT_EQ(run.samples.size(), 1501u);
  EXPECT_NEAR(run.samples.back().time, 1.5, 1e-12);
}

TEST(SolverFault, StatisticsCountTheWholeRunNotTheSegmentAfterTheLastRestart) {
  // CVodeReInit (at every breakpoint and contact transition) resets CVODE's counters. The run's
  // statistics must add up the segments: a longer run over the same road counts more steps.
  const VehicleModel model(testing::paper_vehicle());
  const auto scenario = [](double duration) {
    return obstacle(vehicle::ObstacleShape::kBump, 10.0, 0.10, 1.0, vehicle::ObstacleSide::kLeft, duration);
  };
  const SimulationResult a = simulate_scenario(model, scenario(0.6), {});
  const SimulationResult b = simulate_scenario(model, scenario(1.5), {});
  ASSERT_TRUE(a.ok && b.ok) << a.error << b.error;
  ASSERT_GT(a.statistics.restarts, 0);
  EXPECT_GE(b.statistics.restarts, a.statistics.restarts);
  EXPECT_GT(b.statistics.steps, a.statistics.steps);
  EXPECT_GT(b.statistics.rhs_evaluations, a.statistics.rhs_evaluations);
  EXPECT_GE(b.statistics.error_test_failures, a.statistics.error_test_failures);
  EXPECT_GE(a.statistics.rhs_evaluations, a.statistics.steps);
}

}  // namespace
}  // namespace ridesense::multibody
