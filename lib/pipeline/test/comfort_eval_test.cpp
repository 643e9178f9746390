// evaluate comfort (pipeline/comfort_eval.h): an "estimate" that is the truth itself gives the
// truth's IRI exactly and its comfort to the reduced model's accuracy; estimates alone need the
// speed for the IRI; the errors name the file.
#include "pipeline/comfort_eval.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "io/config_loader.h"
#include "io/estimate_file.h"
#include "multibody/vehicle_model.h"
#include "pipeline/estimation.h"
#include "pipeline/generate.h"
#include "reduced_fit/fit.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;
const std::string kSource = RIDESENSE_SOURCE_DIR;

/// One 6 s run over a 10 cm bump under the left wheels at 10 m/s, and the paper's reduced model.
class ComfortEvalTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("ridesense_comfort_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    vehicle_ = new io::LoadedVehicle(io::load_vehicle(kSource + "/configs/vehicle.yaml"));
    const auto sensors = io::load_sensors(kSource + "/configs/sensors.yaml");
    const auto scenarios = io::load_scenarios_from_string(
        "format: ridesense-scenarios\nversion: 1\ndefaults: {obstacle_time_s: 1.0, duration_s: 6.0}\nruns:\n"
        "  - {shape: bump, speed_mps: 10.0, height_m: 0.10, length_m: 1.0, side: left}\n",
        "comfort_eval_test.yaml");
    GenerateOptions options;
    options.output_dir = (*dir_ / "reference").string();
    const auto summary = generate_reference_dataset(*vehicle_, sensors, scenarios, options);
    ASSERT_EQ(summary.count(RunStatus::kDone), 1) << format_summary(summary);
    id_ = new std::string(scenarios.runs[0].id);
    const io::ReferenceFile ref = io::read_reference_file(reference_path(options.output_dir, *id_));
    const multibody::VehicleModel mb(vehicle_->parameters);
    model_ = new reduced::ReducedModel(reduced::fit_reduced_model(mb).parameters);
    // The truth's own states (eq. 53) written as an estimate file.
    estimation::FilterOutput out;
    for (std::size_t k = 0; k < ref.truth_time.rows; ++k) out.time.push_back(ref.truth_time.at(k, 0));
    out.state = truth_states(ref);
    io::EstimateProvenance p;
    p.scenario_id = *id_;
    p.estimator = "imu";
    estimate_ = new std::string((*dir_ / "truth_as_estimate.h5").string());
    io::write_estimate_file(*estimate_, out, estimation::estimator_measurements(1), p, /*states_only=*/true);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete vehicle_;
    delete model_;
    delete id_;
    delete estimate_;
  }
  static ComfortOptions options() {
    ComfortOptions o;
    o.estimate_files = {*estimate_};
    o.reference_dir = (*dir_ / "reference").string();
    o.seats = vehicle_->parameters.seats;
    o.vehicle_name = vehicle_->parameters.name;
    o.gravity = vehicle_->parameters.gravity;
    return o;
  }
  static fs::path* dir_;
  static io::LoadedVehicle* vehicle_;
  static reduced::ReducedModel* model_;
  static std::string* id_;
  static std::string* estimate_;
};
fs::path* ComfortEvalTest::dir_ = nullptr;
io::LoadedVehicle* ComfortEvalTest::vehicle_ = nullptr;
reduced::ReducedModel* ComfortEvalTest::model_ = nullptr;
std::string* ComfortEvalTest::id_ = nullptr;
std::string* ComfortEvalTest::estimate_ = nullptr;

TEST_F(ComfortEvalTest, TheTruthAsAnEstimateGivesTheTruthsIriExactlyAndItsComfortClosely) {
  const std::vector<ComfortRun> runs = evaluate_comfort(*model_, options());
  ASSERT_EQ(runs.size(), 1u);
  const ComfortRun& r = runs[0];
  ASSERT_TRUE(r.has_truth);
  ASSERT_EQ(r.seats.size(), 2u);
  // The contact heights are the truth's: the same profile, the same IRI, bit for bit.
  EXPECT_EQ(r.iri_estimate[0], r.iri_truth[0]);
  EXPECT_EQ(r.iri_estimate[1], r.iri_truth[1]);
  EXPECT_GT(r.iri_truth[0], 1.0);              // m/km: a 10 cm bump under the left track
  EXPECT_LT(r.iri_truth[1], 1e-6);             // the right track is flat
  // Comfort: the estimate's accelerations are the reduced model's f_mb at the true state, the
  // truth's the multibody model's; they agree to the reduced model's accuracy (Table 6), here
  // measured 0.02-1.6 % (a_wz, VDV), asserted within 5 %; a wrong sign or lever arm would be tens of percent.
  for (std::size_t s = 0; s < r.seats.size(); ++s) {
    std::printf("%s: a_wz truth %.4f, f_mb(truth) %.4f; VDV %.4f / %.4f\n", r.seats[s].c_str(), r.truth[s].a_wz,
                r.estimate[s].a_wz, r.truth[s].vdv_z, r.estimate[s].vdv_z);
    EXPECT_GT(r.truth[s].a_wz, 0.2) << r.seats[s];  // m/s^2: the bump is felt
    EXPECT_NEAR(r.estimate[s].a_wz / r.truth[s].a_wz, 1.0, 0.05) << r.seats[s];
    EXPECT_NEAR(r.estimate[s].vdv_z / r.truth[s].vdv_z, 1.0, 0.05) << r.seats[s];
    EXPECT_NEAR(r.estimate[s].a_v / r.truth[s].a_v, 1.0, 0.05) << r.seats[s];
  }
  // The rear passenger sits behind the CG over the bump's second hit: a different seat, a
  // different a_w (the seat position is used).
  EXPECT_GT(std::abs(r.truth[0].a_wz - r.truth[1].a_wz), 0.01);
  const evaluation::Table groups = comfort_group_table(runs, "symmetry");
  ASSERT_EQ(groups.rows(), 1u);
  EXPECT_EQ(groups.cell(0, 1).markdown(), "asymmetric");
  EXPECT_EQ(comfort_run_table(runs).rows(), 2u);
}

TEST_F(ComfortEvalTest, SeveralJobsGiveTheSameRunsInTheSameOrderAndTheTruthOnce) {
  // Five files of one reference run (its truth computed once).
  ComfortOptions o = options();
  o.keep_series = true;
  o.estimate_files.assign(5, *estimate_);
  const std::vector<ComfortRun> one = evaluate_comfort(*model_, o);
  ASSERT_EQ(one.size(), 5u);
  for (int jobs : {2, 4}) {
    o.jobs = jobs;
    const std::vector<ComfortRun> many = evaluate_comfort(*model_, o);
    EXPECT_EQ(comfort_run_table(many).csv(), comfort_run_table(one).csv()) << jobs;
    EXPECT_EQ(comfort_group_table(many, "symmetry").csv(), comfort_group_table(one, "symmetry").csv()) << jobs;
    ASSERT_EQ(many.size(), one.size());
    for (std::size_t i = 0; i < many.size(); ++i) {
      EXPECT_EQ(many[i].f_z_truth, one[i].f_z_truth) << i;
      EXPECT_EQ(many[i].f_z_estimate, one[i].f_z_estimate) << i;
    }
  }
  // Their reference missing: the error names it, for any jobs (and is not cached as a truth).
  const fs::path other = *dir_ / "empty_reference";
  fs::create_directories(other);
  o.reference_dir = other.string();
  for (int jobs : {1, 3}) {
    o.jobs = jobs;
    try {
      evaluate_comfort(*model_, o);
      ADD_FAILURE() << "a missing reference was accepted";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(*id_), std::string::npos) << e.what();
    }
  }
}

TEST_F(ComfortEvalTest, EstimatesAloneNeedTheSpeedForTheIri) {
  ComfortOptions o = options();
  o.reference_dir.clear();
  const std::vector<ComfortRun> none = evaluate_comfort(*model_, o);
  ASSERT_EQ(none.size(), 1u);
  EXPECT_FALSE(none[0].has_truth);
  EXPECT_TRUE(std::isnan(none[0].iri_estimate[0]));
  o.speed = 10.0;
  const std::vector<ComfortRun> with = evaluate_comfort(*model_, o);
  const std::vector<ComfortRun> truth = evaluate_comfort(*model_, options());
  EXPECT_EQ(with[0].iri_estimate[0], truth[0].iri_truth[0]);
  EXPECT_EQ(with[0].estimate[0].a_wz, truth[0].estimate[0].a_wz);
}

TEST_F(ComfortEvalTest, ARunOfAnotherVehicleOrNoSeatsIsRefused) {
  ComfortOptions o = options();
  o.vehicle_name = "another_car";
  try {
    evaluate_comfort(*model_, o);
    FAIL() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'another_car'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(*id_ + ".h5"), std::string::npos) << e.what();
  }
  o = options();
  o.seats.clear();
  EXPECT_THROW(evaluate_comfort(*model_, o), std::invalid_argument);
}

}  // namespace
}  // namespace ridesense::pipeline
