#include "pipeline/generate.h"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "fileio/hdf5_file.h"
#include "io/reference_file.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;
const std::string kSource = RIDESENSE_SOURCE_DIR;

class GenerateTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("ridesense_generate_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    vehicle_ = io::load_vehicle(kSource + "/configs/vehicle.yaml");
    sensors_ = io::load_sensors(kSource + "/configs/sensors.yaml");
    scenarios_ = io::load_scenarios(kSource + "/scenarios/smoke.yaml");
    options_.output_dir = dir_.string();
    options_.jobs = 2;
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
  io::LoadedVehicle vehicle_;
  io::LoadedSensors sensors_;
  io::LoadedScenarios scenarios_;
  GenerateOptions options_;
};

TEST_F(GenerateTest, WritesOneCompleteFilePerScenarioAndSkipsUpToDateOnes) {
  const GenerateSummary first = generate_reference_dataset(vehicle_, sensors_, scenarios_, options_);
  ASSERT_EQ(first.count(RunStatus::kDone), static_cast<int>(scenarios_.runs.size())) << format_summary(first);
  for (const auto& run : scenarios_.runs) {
    const io::ReferenceFile f = io::read_reference_file(reference_path(dir_.string(), run.id));
    EXPECT_EQ(f.scenario_id, run.id);
    EXPECT_EQ(f.truth_time.rows, static_cast<std::size_t>(std::llround(run.duration / 1e-3)) + 1);
    EXPECT_EQ(f.sensor_time.rows, (f.truth_time.rows - 1) / 4 + 1);
    EXPECT_EQ(f.z.columns[2], "theta");
    double residual = 0;
    for (double v : f.constraint_residual.data) residual = std::max(residual, v);
    EXPECT_LT(residual, 1e-9);
  }
  // No temporary files left behind.
  for (const auto& e : fs::directory_iterator(dir_)) EXPECT_EQ(e.path().extension(), ".h5") << e.path();

  const GenerateSummary second = generate_reference_dataset(vehicle_, sensors_, scenarios_, options_);
  EXPECT_EQ(second.count(RunStatus::kSkipped), static_cast<int>(scenarios_.runs.size()));

  // A changed input (noise scale) makes every file out of date.
  options_.noise.gyroscope = 0.5;
  const GenerateSummary third = generate_reference_dataset(vehicle_, sensors_, scenarios_, options_);
  EXPECT_EQ(third.count(RunStatus::kDone), static_cast<int>(scenarios_.runs.size()));
}

TEST_F(GenerateTest, OutputDoesNotDependOnTheNumberOfJobs) {
  options_.jobs = 1;
  generate_reference_dataset(vehicle_, sensors_, scenarios_, options_);
  const std::string id = scenarios_.runs.front().id;
  const io::ReferenceFile a = io::read_reference_file(reference_path(dir_.string(), id));
  options_.jobs = 3;
  options_.force = true;
  generate_reference_dataset(vehicle_, sensors_, scenarios_, options_);
  const io::ReferenceFile b = io::read_reference_file(reference_path(dir_.string(), id));
  EXPECT_EQ(a.z.data, b.z.data);
  EXPECT_EQ(a.accelerometer.data, b.accelerometer.data);
  EXPECT_EQ(a.deflection.data, b.deflection.data);
}

TEST_F(GenerateTest, AVehicleThatCannotAssembleIsRejectedBeforeAnyFileIsWritten) {
  // A tie-rod inner point on the steering axis (the line through the ball joints) leaves the
  // upright free to steer: the corner is no longer a one-degree-of-freedom mechanism.
  std::string text = vehicle_.text;
  const std::string from = "tierod_inner:      [-1033, -400, -120]";
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << "configs/vehicle.yaml changed: update this test";
  text.replace(at, from.size(), "tierod_inner:      [-1213, -712.5, -107.5]");
  const io::LoadedVehicle broken = io::load_vehicle_from_string(text, "broken_vehicle.yaml");
  try {
    generate_reference_dataset(broken, sensors_, scenarios_, options_);
    FAIL() << "expected a ConfigError";
  } catch (const io::ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("broken_vehicle.yaml"), std::string::npos) << what;
    EXPECT_NE(what.find("front.hardpoints_mm"), std::string::npos) << what;
    EXPECT_NE(what.find("one-degree-of-freedom"), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(dir_));
}

TEST_F(GenerateTest, UnknownScenarioAndBadOptionsAreRejected) {
  options_.only = {"no_such_run"};
  EXPECT_THROW(generate_reference_dataset(vehicle_, sensors_, scenarios_, options_), std::invalid_argument);
  options_.only.clear();
  options_.jobs = 0;
  EXPECT_THROW(generate_reference_dataset(vehicle_, sensors_, scenarios_, options_), std::invalid_argument);
  options_.jobs = 1;
  options_.noise.deflection = -1.0;
  EXPECT_THROW(generate_reference_dataset(vehicle_, sensors_, scenarios_, options_), std::invalid_argument);
  EXPECT_FALSE(fs::exists(dir_));
}

TEST_F(GenerateTest, ASolverFailureIsReportedAndWritesNothingComplete) {
  scenarios_.simulation.max_steps = 2;
  scenarios_.simulation.relative_tolerance = 1e-14;
  scenarios_.simulation.abs_tol_position = 1e-16;
  scenarios_.simulation.abs_tol_velocity = 1e-16;
  const GenerateSummary s = generate_reference_dataset(vehicle_, sensors_, scenarios_, options_);
  EXPECT_GT(s.count(RunStatus::kFailed), 0);
  const std::string text = format_summary(s);
  EXPECT_NE(text.find("FAILED"), std::string::npos);
  EXPECT_NE(text.find("CV_TOO_MUCH_WORK"), std::string::npos) << text;
  for (const auto& r : s.runs) {
    if (r.status == RunStatus::kFailed) {
      EXPECT_FALSE(fs::exists(r.path)) << r.path;
    }
  }
}

}  // namespace
}  // namespace ridesense::pipeline
