#include "pipeline/observability_report.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/ekf.h"
#include "io/config_loader.h"
#include "io/paper_tables.h"
#include "multibody/vehicle_model.h"
#include "pipeline/generate.h"
#include "reduced_fit/fit.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;
using estimation::MeasurementSet;
using reduced::StateIndex;
using reduced::StateVec;
const std::string kSource = RIDESENSE_SOURCE_DIR;
constexpr double kTol = estimation::kObservabilityTolerance;

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class ObservabilityReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const io::LoadedVehicle vehicle = io::load_vehicle(kSource + "/configs/vehicle.yaml");
    const reduced::FitResult fit =
        reduced::fit_reduced_model(multibody::VehicleModel(vehicle.parameters));
    model_ = new reduced::ReducedModel(fit.parameters);
    // The three short smoke runs (a bump, a pothole that lifts a wheel, a flat road).
    data_dir_ = new fs::path(fs::temp_directory_path() /
                             ("ridesense_observability_" + std::to_string(::getpid())));
    fs::remove_all(*data_dir_);
    GenerateOptions options;
    options.output_dir = data_dir_->string();
    options.jobs = 2;
    const GenerateSummary summary = generate_reference_dataset(
        vehicle, io::load_sensors(kSource + "/configs/sensors.yaml"),
        io::load_scenarios(kSource + "/scenarios/smoke.yaml"), options);
    ASSERT_EQ(summary.count(RunStatus::kDone), 3);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*data_dir_);
    delete data_dir_;
    delete model_;
  }

  /// A state away from equilibrium, every rate non-zero, every tyre still in contact.
  static StateVec perturbed_state() {
    StateVec x = model_->static_state();
    for (int k = 0; k < reduced::kStateSize; ++k) x[k] += 0.002 * std::sin(1.1 * k + 0.3);
    for (int k = 0; k < 7; ++k) x[StateIndex::kZDot + k] = 0.1 * std::cos(0.7 * k);
    return x;
  }

  static int rank_at(const std::string& set, const StateVec& x, double tolerance = kTol) {
    estimation::ObservabilitySettings s;
    s.tolerance = tolerance;
    return estimation::analyse_observability_at(*model_, estimation::make_measurement_set(set), x, s)
        .rank;
  }

  static bool in_contact(const StateVec& x) {
    reduced::ModelDerivatives d;
    model_->accelerations(x, &d, false);
    return (d.tyre_force.array() > 0.0).all();
  }

  static reduced::ReducedModel* model_;
  static fs::path* data_dir_;
};
reduced::ReducedModel* ObservabilityReportTest::model_ = nullptr;
fs::path* ObservabilityReportTest::data_dir_ = nullptr;

TEST_F(ObservabilityReportTest, EstimatorsAreFullyObservableAtRestAndInMotion) {
  const StateVec moving = perturbed_state();
  ASSERT_TRUE(in_contact(moving));
  for (const StateVec& x : {model_->static_state(), moving}) {
    estimation::ObservabilitySettings s;
    EXPECT_EQ(estimation::analyse_observability_at(*model_, estimation::estimator_measurements(2), x, s).rank, 30);
    EXPECT_EQ(estimation::analyse_observability_at(*model_, estimation::estimator_measurements(1), x, s).rank, 30);
    EXPECT_EQ(rank_at("imu+zcg+hc+dl", x), 30);  // Table 9, last column
  }
}

TEST_F(ObservabilityReportTest, RanksDoNotDecreaseWhenMeasurementsAreAdded) {
  // Chains of sets, each adding a group to the one before.
  const std::vector<std::vector<std::string>> chains = {
      {"imu", "imu+zcg", "imu+zcg+hc", "imu+zcg+hc+zr", "imu+zcg+hc+zr+dl"},
      {"imu", "imu+dl", "imu+zcg+dl", "imu+zcg+hc+dl", "imu+zcg+hc+zr+dl"},
      {"imu", "imu+hc", "imu+hc+dl", "imu+zcg+hc+dl"},
      {"imu+zcg", "imu+zcg+dl", "imu+zcg+hc+dl"},
      {"imu+hc", "imu+zcg+hc", "imu+zcg+hc+dl"},
  };
  for (const StateVec& x : {model_->static_state(), perturbed_state()}) {
    for (const auto& chain : chains) {
      for (std::size_t k = 1; k < chain.size(); ++k)
        EXPECT_LE(rank_at(chain[k - 1], x), rank_at(chain[k], x)) << chain[k - 1] << " -> " << chain[k];
    }
    EXPECT_LT(rank_at("imu", x), 30);  // Table 8: the sensors alone never suffice
  }
}

TEST_F(ObservabilityReportTest, StaticRanksSitOnAPlateauAroundTheDefaultTolerance) {
  // docs/observability.md: at the exact static equilibrium every set has the same rank for
  // tolerances 1e-8 .. 1e-6, which is why the default is 1e-7.
  const StateVec x = model_->static_state();
  for (const MeasurementSet& set : observability_report_sets()) {
    const int reference = rank_at(set.name, x, 1e-7);
    EXPECT_EQ(rank_at(set.name, x, 1e-6), reference) << set.name;
    EXPECT_EQ(rank_at(set.name, x, 1e-8), reference) << set.name;
  }
  EXPECT_EQ(rank_at("imu+dl", x), 23);        // Table 8: 23
  EXPECT_EQ(rank_at("imu+zcg+dl", x), 25);    // Table 8: 25-26
  EXPECT_EQ(rank_at("imu+zcg+hc", x), 28);    // the paper: 29 at rest (docs/observability.md)
}

TEST_F(ObservabilityReportTest, AnAirborneWheelHidesItsContactPoint) {
  // Front-left wheel off the ground: its contact height and rate act on nothing any more, so
  // without the zr dummies exactly those two directions are lost.
  StateVec x = perturbed_state();
  x[StateIndex::kZr + 0] -= 0.2;
  reduced::ModelDerivatives d;
  model_->accelerations(x, &d, false);
  ASSERT_EQ(d.tyre_force[0], 0.0);
  ASSERT_GT(d.tyre_force.tail<3>().minCoeff(), 0.0);
  EXPECT_EQ(rank_at("imu+zcg+hc+dl", x), 28);
  EXPECT_EQ(rank_at("imu+zcg+hc+zr", x), 30);
  EXPECT_EQ(rank_at("imu+zcg+hc+zr+dl", x), 30);
}

TEST_F(ObservabilityReportTest, StateRanksHaveOneEntryPerSetAndTolerance) {
  const std::vector<MeasurementSet> sets = observability_report_sets();
  const std::vector<double> tolerances = {1e-6, 1e-7, 1e-8};
  const StateRanks r = state_observability_ranks(*model_, sets, perturbed_state(), 1e-3, 9.81,
                                                 estimation::physical_state_scale(), tolerances,
                                                 1e-7, true);
  ASSERT_EQ(r.rank.size(), sets.size());
  for (const auto& per_tol : r.rank) EXPECT_EQ(per_tol.size(), tolerances.size());
  EXPECT_EQ(r.stacked.size(), sets.size());
  EXPECT_EQ(r.naive.size(), sets.size());
  for (std::size_t s = 0; s < sets.size(); ++s) {
    EXPECT_GT(r.smallest_pivot[s], 1e-7);
    EXPECT_LE(r.largest_rejected[s], 1e-7);
  }
  StateVec bad = perturbed_state();
  bad[3] = std::nan("");
  EXPECT_THROW(state_observability_ranks(*model_, sets, bad, 1e-3, 9.81,
                                         estimation::physical_state_scale(), tolerances, 1e-7, false),
               std::invalid_argument);
}

TEST(RankRangeTest, PrintsLikeThePaper) {
  RankRange r;
  EXPECT_EQ(r.text(), "-");
  r.add(23);
  EXPECT_EQ(r.text(), "23");
  r.add(19);
  r.add(21);
  EXPECT_EQ(r.text(), "19-23");
  EXPECT_EQ(r.count, 3);
  RankRange other;
  other.add(30);
  r.merge(other);
  r.merge(RankRange{});
  EXPECT_EQ(r.text(), "19-30");
  EXPECT_EQ(r.count, 4);
}

TEST(PaperRankKeyTest, EverySetOfTables8And9HasItsPaperValue) {
  const io::PaperTables paper = io::PaperTables::load(kSource + "/configs/paper_tables.yaml");
  EXPECT_EQ(paper_rank_key("imu"), "table8_observability_rank.imu");
  EXPECT_EQ(paper_rank_key("imu+zcg+dl"), "table8_observability_rank.imu+zcg+dl");
  EXPECT_EQ(paper_rank_key("imu+hc"), "table9_observability_rank.imu+hc");
  EXPECT_EQ(paper_rank_key("imu+zcg+hc+dl"), "table9_observability_rank.imu+zcg+hc+dl");
  EXPECT_EQ(paper_rank_key("imu+zcg+hc+zr"), "");
  for (const MeasurementSet& set : estimation::observability_sets())
    EXPECT_TRUE(paper.text(paper_rank_key(set.name)).has_value()) << set.name;
  EXPECT_EQ(*paper.text(paper_rank_key("imu")), "19-21");
  EXPECT_EQ(observability_report_sets().size(), 10u);
}

TEST_F(ObservabilityReportTest, DatasetRunAggregatesByPhaseAndWritesTheTables) {
  ObservabilityOptions options;
  options.data_dir = data_dir_->string();
  options.output_dir = (*data_dir_ / "out").string();
  options.stride = 0.1;
  options.jobs = 1;
  const ObservabilityReport one = run_observability_analysis(*model_, options);
  options.jobs = 2;
  const ObservabilityReport two = run_observability_analysis(*model_, options);

  ASSERT_EQ(one.runs.size(), 3u);
  // 1.5 s, 1.5 s and 1.0 s at 1 kHz, every 100th sample (t = 0 included).
  EXPECT_EQ(one.samples, 16 + 16 + 11);
  // Before t = 0.3 s on the two obstacle runs (t = 0, 0.1, 0.2), all of the flat run.
  EXPECT_EQ(one.rest_samples, 3 + 3 + 11);
  EXPECT_EQ(one.tolerances, (std::vector<double>{1e-6, 1e-7, 1e-8, 1e-10}));
  ASSERT_EQ(one.sets.size(), 10u);
  for (std::size_t s = 0; s < one.sets.size(); ++s) {
    const SetObservability& a = one.sets[s];
    const SetObservability& b = two.sets[s];
    EXPECT_EQ(a.all.text(), b.all.text()) << a.set;
    EXPECT_EQ(a.rest.text(), b.rest.text()) << a.set;
    EXPECT_EQ(a.all.count, one.samples);
    EXPECT_EQ(a.rest.count + a.contact.count + a.airborne.count, one.samples);
    ASSERT_EQ(a.by_tolerance.size(), 4u);
    EXPECT_EQ(a.by_tolerance[1].text(), a.all.text());  // the default is the second tolerance
  }
  // Estimators: full rank on every state; the sensors alone: never.
  EXPECT_EQ(one.sets[8].all.text(), "30");
  EXPECT_EQ(one.sets[9].all.text(), "30");
  EXPECT_LT(one.sets[0].all.max, 30);
  // The states at rest are the static equilibrium up to the simulator's drift.
  for (const SetObservability& s : one.sets) EXPECT_EQ(s.rest.text(), std::to_string(s.static_rank)) << s.set;

  const io::PaperTables paper = io::PaperTables::load(kSource + "/configs/paper_tables.yaml");
  write_observability_report(one, paper, options.output_dir);
  const fs::path out(options.output_dir);
  const std::string json = read_text(out / "ranks.json");
  EXPECT_NE(json.find("\"table8_observability_rank\": {"), std::string::npos);
  EXPECT_NE(json.find("\"imu\": \"" + one.sets[0].all.text() + "\""), std::string::npos);
  EXPECT_NE(json.find("\"table9_observability_rank\": {"), std::string::npos);
  EXPECT_NE(json.find("\"imu+zcg+hc+dl\": \"" + one.sets[7].all.text() + "\""), std::string::npos);
  const std::string csv = read_text(out / "ranks.csv");
  EXPECT_EQ(csv.rfind("set,paper_key,paper,min,max,rest_min,rest_max,", 0), 0u);
  EXPECT_NE(csv.find("imu,table8_observability_rank.imu,19-21,"), std::string::npos);
  const std::string runs = read_text(out / "runs.csv");
  EXPECT_EQ(std::count(runs.begin(), runs.end(), '\n'), 4);
  const std::string md = read_text(out / "ranks.md");
  EXPECT_NE(md.find("| imu | 19-21 | " + one.sets[0].all.text() + " |"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "ranks.json.tmp"));
}

TEST_F(ObservabilityReportTest, AFailedWriteNamesTheFileAndLeavesNoTemporary) {
  const fs::path out = *data_dir_ / "out_in_the_way";
  fs::create_directories(out / "ranks.md");  // a folder where the table goes
  const io::PaperTables paper = io::PaperTables::load(kSource + "/configs/paper_tables.yaml");
  try {
    write_observability_report(ObservabilityReport{}, paper, out.string());
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot write the observability report " + (out / "ranks.md").string() + ": it is a folder");
  }
  EXPECT_FALSE(fs::exists(out / "ranks.md.tmp"));
  EXPECT_FALSE(fs::exists(out / "ranks.csv"));
}

TEST_F(ObservabilityReportTest, BadOptionsAndFoldersAreRejectedBeforeAnyWork) {
  ObservabilityOptions options;
  options.data_dir = data_dir_->string();
  EXPECT_EQ(options.validate(), "");
  options.stride = 0.0;
  EXPECT_EQ(options.validate(), "--stride-ms: must be a finite number > 0 (got 0)");
  EXPECT_THROW(run_observability_analysis(*model_, options), std::invalid_argument);
  options.stride = 0.05;
  options.tolerance = 1.5;
  EXPECT_EQ(options.validate(), "--tolerance: must be a number in (0, 1) (got 1.5)");
  EXPECT_THROW(run_observability_analysis(*model_, options), std::invalid_argument);
  options.tolerance = 1e-7;
  options.sensitivity = {1e-6, 2.0};
  EXPECT_EQ(options.validate(), "--sensitivity: every tolerance must be in (0, 1) (got 2)");
  // Equal values are one tolerance; values that print alike would be one key of ranks.json twice.
  options.sensitivity = {1e-6, 1e-6, 1e-8};
  EXPECT_EQ(options.validate(), "");
  options.sensitivity = {1e-6, 1.0000001e-6};
  EXPECT_EQ(options.validate(), "--sensitivity: two tolerances print as the same 1e-06 (6 significant digits; "
                                "with --tolerance): give tolerances that differ in them");
  options.sensitivity = {1.0000001e-7};  // against --tolerance 1e-7
  EXPECT_NE(options.validate(), "");
  options.sensitivity = {1e-6};
  options.gravity = -9.81;
  EXPECT_EQ(options.validate(), "--gravity: must be a finite number > 0 (got -9.81)");
  options.gravity = 9.81;
  options.jobs = 0;
  EXPECT_EQ(options.validate(), "--jobs: must be >= 1 (got 0)");
  options.jobs = 1;
  options.data_dir = (*data_dir_ / "missing").string();
  EXPECT_THROW(run_observability_analysis(*model_, options), std::invalid_argument);
  fs::create_directories(*data_dir_ / "empty");
  options.data_dir = (*data_dir_ / "empty").string();
  EXPECT_THROW(run_observability_analysis(*model_, options), std::invalid_argument);
}

}  // namespace
}  // namespace ridesense::pipeline
