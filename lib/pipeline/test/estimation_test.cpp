#include "pipeline/estimation.h"

#include <filesystem>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "fileio/hdf5_file.h"
#include "io/config_loader.h"
#include "io/tuning_file.h"
#include "estimation/smoother.h"
#include "io/paper_tables.h"
#include "pipeline/ekf_run.h"
#include "pipeline/evaluate.h"
#include "pipeline/generate.h"
#include "pipeline/report.h"
#include "pipeline/tuneq.h"
#include "reduced_fit/fit.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;
const std::string kSource = RIDESENSE_SOURCE_DIR;

/// Three 2.5 s runs: symmetric 5 cm bump, 10 cm pothole on the left, 10 cm bump both sides.
class EstimationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("ridesense_estimation_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    const auto vehicle = io::load_vehicle(kSource + "/configs/vehicle.yaml");
    sensors_ = new io::LoadedSensors(io::load_sensors(kSource + "/configs/sensors.yaml"));
    const auto scenarios = io::load_scenarios_from_string(
        "format: ridesense-scenarios\nversion: 1\ndefaults: {obstacle_time_s: 0.5, duration_s: 2.5}\nruns:\n"
        "  - {shape: bump, speed_mps: 10.0, height_m: 0.05, length_m: 1.0, side: both}\n"
        "  - {shape: pothole, speed_mps: 7.5, height_m: 0.10, length_m: 1.0, side: left}\n"
        "  - {shape: bump, speed_mps: 10.0, height_m: 0.10, length_m: 1.0, side: both}\n",
        "estimation_test.yaml");
    GenerateOptions options;
    options.output_dir = dir_->string();
    options.jobs = 2;
    const auto summary = generate_reference_dataset(vehicle, *sensors_, scenarios, options);
    ASSERT_EQ(summary.count(RunStatus::kDone), 3);
    for (const auto& run : scenarios.runs)
      refs_.push_back(io::read_reference_file(reference_path(dir_->string(), run.id)));
    const multibody::VehicleModel mb(vehicle.parameters);
    model_ = new reduced::ReducedModel(reduced::fit_reduced_model(mb).parameters);
    TuneOptions tune;
    tune.optimise = false;  // sigma^2(zr_dot) of eq. 64
    tuning_ = new estimation::TuningParameters(tune_estimators(*model_, refs_, sensors_->parameters, 9.81, tune));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete model_;
    delete tuning_;
    delete sensors_;
    refs_.clear();
  }
  static fs::path* dir_;
  static io::LoadedSensors* sensors_;
  static std::vector<io::ReferenceFile> refs_;
  static reduced::ReducedModel* model_;
  static estimation::TuningParameters* tuning_;
};
fs::path* EstimationTest::dir_ = nullptr;
io::LoadedSensors* EstimationTest::sensors_ = nullptr;
std::vector<io::ReferenceFile> EstimationTest::refs_;
reduced::ReducedModel* EstimationTest::model_ = nullptr;
estimation::TuningParameters* EstimationTest::tuning_ = nullptr;

TEST_F(EstimationTest, TuningHasASymmetricPositiveSemiDefiniteQAndTheExpectedR) {
  ASSERT_EQ(tuning_->estimators.size(), 2u);
  const auto& e2 = tuning_->estimators[1];
  EXPECT_EQ(e2.name, "imu+deflection");
  ASSERT_EQ(e2.noise_variance.size(), 17u);
  EXPECT_DOUBLE_EQ(e2.noise_variance[0], 0.45 * 0.45);
  EXPECT_DOUBLE_EQ(e2.noise_variance[2], 0.011 * 0.011);
  EXPECT_DOUBLE_EQ(e2.noise_variance[13], 0.01 * 0.01);
  const estimation::StateMat& q = e2.process_noise;
  EXPECT_EQ(q, q.transpose());
  Eigen::SelfAdjointEigenSolver<estimation::StateMat> eig(q);
  EXPECT_GE(eig.eigenvalues().minCoeff(), -1e-12 * q.cwiseAbs().maxCoeff());
  EXPECT_GT(e2.contact_rate_variance_eq64, 0.0);
  EXPECT_EQ(tuning_->process_noise_pairs, 3 * 2500);
}

TEST_F(EstimationTest, CovarianceStaysSymmetricPositiveDefiniteOverATenCentimetreRun) {
  for (int e = 0; e < 2; ++e) {
    const io::ReferenceFile& ref = refs_[1];  // 10 cm pothole, one side: contact is lost
    const auto settings = ekf_settings(*model_, *tuning_, tuning_->estimators[e], 9.81);
    const auto ys = measurement_vectors(settings.measurements, ref, *model_);
    estimation::Ekf ekf(*model_, settings);
    for (long n = 1; n < static_cast<long>(ref.truth_time.rows); ++n) {
      ASSERT_TRUE(ekf.predict()) << ekf.error();
      if (n % 4 == 0) {
        const auto r = ekf.update(ys[n / 4]);
        ASSERT_TRUE(r.ok) << r.error;
        ASSERT_EQ(ekf.covariance(), ekf.covariance().transpose());
        ASSERT_EQ(Eigen::LLT<estimation::StateMat>(ekf.covariance()).info(), Eigen::Success) << "t = " << ekf.time();
      }
    }
  }
}

TEST_F(EstimationTest, DeflectionIsEstimatedWellBelowTheSensorNoiseOnASymmetricBump) {
  const io::ReferenceFile& ref = refs_[0];
  const auto truth = truth_states(ref);
  for (int e = 0; e < 2; ++e) {
    const auto settings = ekf_settings(*model_, *tuning_, tuning_->estimators[e], 9.81);
    const auto out = estimation::run_filter(*model_, settings, measurement_vectors(settings.measurements, ref, *model_),
                                            static_cast<long>(truth.size()) - 1);
    ASSERT_TRUE(out.ok) << out.error;
    const RunErrors err = run_errors(out, truth);
    RecordProperty("deflection_rmse_estimator" + std::to_string(e + 1), std::to_string(err.suspension_deflection));
    EXPECT_LT(err.suspension_deflection, 0.01 / 3) << "estimator " << e + 1;  // sensor sigma 0.01 m
    EXPECT_LT(err.pitch, 2e-3);
  }
}

/// Smoothed variance <= filtered, up to the round-off of the filtered one.
constexpr double kVarianceSlack = 1e-9;

TEST_F(EstimationTest, RtsSmootherLowersContactHeightAndPitchErrorsOfBothEstimators) {
  // The symmetric 5 cm bump and the one-sided 10 cm pothole (contact lost), both estimators.
  for (const std::size_t f : {std::size_t{0}, std::size_t{1}})
    for (int e = 0; e < 2; ++e) {
      const io::ReferenceFile& ref = refs_[f];
      const auto truth = truth_states(ref);
      const auto settings = ekf_settings(*model_, *tuning_, tuning_->estimators[e], 9.81);
      estimation::FilterOutput out;
      estimation::FilterCheckpoints checkpoints;
      estimation::run_filter(*model_, settings, measurement_vectors(settings.measurements, ref, *model_),
                             static_cast<long>(truth.size()) - 1, &out, nullptr, &checkpoints);
      ASSERT_TRUE(out.ok) << out.error;
      const estimation::SmootherOutput smoothed = estimation::smooth_rts(*model_, settings, out, checkpoints);
      ASSERT_TRUE(smoothed.ok) << smoothed.error;
      ASSERT_EQ(smoothed.state.size(), out.state.size());
      EXPECT_EQ(smoothed.state.back(), out.state.back());  // (d) the last sample is the filter's
      EXPECT_EQ(smoothed.variance.back(), out.variance.back());
      for (std::size_t n = 0; n < out.state.size(); ++n)  // (b)
        for (int i = 0; i < reduced::kStateSize; ++i)
          ASSERT_LE(smoothed.variance[n][i], out.variance[n][i] * (1 + kVarianceSlack)) << "n " << n << " i " << i;
      const RunErrors filtered = run_errors(out, truth), rts = run_errors(smoothed.state, truth);
      const std::string tag = ref.scenario_id + "_estimator" + std::to_string(e + 1);
      RecordProperty("contact_height_filter_" + tag, std::to_string(filtered.contact_point_height));
      RecordProperty("contact_height_rts_" + tag, std::to_string(rts.contact_point_height));
      RecordProperty("pitch_filter_" + tag, std::to_string(filtered.pitch));
      RecordProperty("pitch_rts_" + tag, std::to_string(rts.pitch));
      EXPECT_LT(rts.contact_point_height, filtered.contact_point_height) << tag;  // (c)
      EXPECT_LT(rts.pitch, filtered.pitch) << tag;
    }
}

TEST_F(EstimationTest, EkfRunWithTheSmootherWritesSmoothedStatesAndEvaluateShowsThemAsAnEstimator) {
  const fs::path results = *dir_ / "results_rts";
  const fs::path out_dir = results / "baseline";
  EkfRunOptions options;
  for (const auto& ref : refs_) options.inputs.push_back(ref.path);
  options.output_dir = out_dir.string();
  options.estimators = {"imu", "imu+deflection"};
  options.model_hash = "mh";
  options.tuning_hash = "th";
  options.jobs = 1;
  // Without the smoother first: these files must not be reused by the run with it.
  const EkfRunSummary plain = run_estimators(*model_, *tuning_, options);
  ASSERT_EQ(plain.failed(), 0);
  EXPECT_FALSE(plain.runs[0].smoothed);
  EXPECT_FALSE(read_estimate_file(plain.runs[0].path).has_smoothed);
  options.smoother = "rts";
  const EkfRunSummary rts = run_estimators(*model_, *tuning_, options);
  ASSERT_EQ(rts.failed(), 0);
  EXPECT_EQ(rts.skipped(), 0);
  ASSERT_TRUE(rts.runs[0].smoothed);
  EXPECT_EQ(rts.runs[0].errors.pitch, plain.runs[0].errors.pitch);  // the filter is unchanged
  EXPECT_LT(rts.runs[0].smoothed_errors.contact_point_height, rts.runs[0].errors.contact_point_height);
  EXPECT_GT(rts.smoother_time_ratio(), 0.0);
  const EstimateFile file = read_estimate_file(rts.runs[0].path);
  EXPECT_EQ(file.smoother, "rts");
  ASSERT_TRUE(file.has_smoothed);
  // Reused now, with the smoother's errors read back.
  const EkfRunSummary again = run_estimators(*model_, *tuning_, options);
  EXPECT_EQ(again.skipped(), static_cast<int>(2 * refs_.size()));
  EXPECT_EQ(again.runs[0].smoothed_errors.pitch, rts.runs[0].smoothed_errors.pitch);
  // Both groups of both the filter and the smoother; the printed tables show the smoother.
  const std::vector<GroupRow> rows = group_summary(rts);
  ASSERT_NE(find_group_row(rows, "imu+rts", "symmetric"), nullptr);
  ASSERT_NE(find_group_row(rows, "imu+rts", "asymmetric"), nullptr);
  EXPECT_EQ(find_group_row(rows, "imu+rts", "symmetric")->runs, 2u);
  const io::PaperTables paper = io::PaperTables::load(kSource + "/configs/paper_tables.yaml");
  const std::string tables = format_tables_10_11(rts, paper);
  EXPECT_NE(tables.find("imu+rts"), std::string::npos);
  EXPECT_EQ(format_tables_10_11(plain, paper).find("+rts"), std::string::npos);
  const evaluation::Table t10 = smoother_table(kTable10, rows, "rts", paper);
  EXPECT_GT(t10.rows(), 0u);
  ASSERT_NE(find_group_row(rows, "imu+deflection+rts", "asymmetric"), nullptr);
  // evaluate: one run per file for the filter, one for the smoother, the same errors as ekf-run's.
  ReferenceSet references(dir_->string());
  const auto evaluated = evaluate_estimates(estimate_files_in(out_dir.string()), references, {});
  ASSERT_EQ(evaluated.size(), 4 * refs_.size());
  const EvaluatedRun* smoothed_run = nullptr;
  for (const auto& r : evaluated)
    if (r.estimator == "imu+rts" && r.id == rts.runs[0].id) smoothed_run = &r;
  ASSERT_NE(smoothed_run, nullptr);
  EXPECT_EQ(smoothed_run->smoother, "rts");
  EXPECT_NEAR(smoothed_run->errors.rmse[static_cast<int>(Metric::kPitch)], rts.runs[0].smoothed_errors.pitch, 1e-12);
  // The report's Tables 10-11: the smoother's rows in the Markdown only; the JSON stays keyed like
  // the paper's tables; no smoother folder counted as missing.
  ReportOptions report_options;
  report_options.results_dir = results.string();
  report_options.reference_dir = dir_->string();
  report_options.paper_path = kSource + "/configs/paper_tables.yaml";
  const Report report = build_report(report_options);
  const ReportTable* table10 = nullptr;
  for (const auto& t : report.tables)
    if (t.key == kTable10.key) table10 = &t;
  ASSERT_NE(table10, nullptr);
  ASSERT_TRUE(table10->present) << table10->missing;
  EXPECT_NE(table10->markdown.find("| imu+rts | Pitch angle"), std::string::npos) << table10->markdown;
  EXPECT_EQ(table10->json.find("rts"), std::string::npos);
  EXPECT_EQ(report.missing.count((out_dir / "imu+rts").string()), 0u);
  bool consistency_seen = false;
  for (const auto& t : report.tables)  // the smoother has no innovations of its own
    if (t.key == kConsistencyKey) {
      consistency_seen = true;
      EXPECT_NE(t.runs_csv.find("imu+deflection"), std::string::npos) << t.runs_csv;
      EXPECT_EQ(t.runs_csv.find("+rts"), std::string::npos) << t.runs_csv;
    }
  EXPECT_TRUE(consistency_seen);
  for (const std::string& problem : check_report_keys(report.json(), report_options.paper_path))
    ADD_FAILURE() << problem;
}

TEST_F(EstimationTest, TheEstimatorsPartOfAReferenceGivesTheSameTruthAndMeasurements) {
  // ekf-run reads only estimator_reference_parts(): the truth run, the measurements and the
  // settings made from it must be those of the whole file.
  const io::ReferenceFile& whole = refs_[1];
  const io::ReferenceFile part = io::read_reference_file(whole.path, estimator_reference_parts());
  EXPECT_EQ(part.tyre_force.rows, 0u);  // not read
  EXPECT_EQ(part.energy.rows, 0u);
  EXPECT_EQ(part.gravity, whole.gravity);
  EXPECT_EQ(part.sensors.sample_rate, whole.sensors.sample_rate);
  EXPECT_EQ(part.input_fingerprint, whole.input_fingerprint);
  const estimation::TruthRun a = truth_states(whole), b = truth_states(part);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_EQ(a[k], b[k]) << "truth state at sample " << k;
  for (const int estimator : {1, 2}) {
    const estimation::MeasurementSet set = estimation::estimator_measurements(estimator);
    const auto ya = measurement_vectors(set, whole, *model_), yb = measurement_vectors(set, part, *model_);
    ASSERT_EQ(ya.size(), yb.size());
    for (std::size_t k = 0; k < ya.size(); ++k) ASSERT_EQ(ya[k], yb[k]) << "estimator " << estimator << ", y " << k;
  }
}

TEST_F(EstimationTest, EstimateFileRoundTrip) {
  const auto settings = ekf_settings(*model_, *tuning_, tuning_->estimators[0], 9.81);
  const auto out = estimation::run_filter(*model_, settings, measurement_vectors(settings.measurements, refs_[0], *model_),
                                          static_cast<long>(refs_[0].truth_time.rows) - 1);
  const std::string path = (*dir_ / "estimate" / "imu.h5").string();
  EstimateProvenance provenance;
  provenance.scenario_id = refs_[0].scenario_id;
  provenance.estimator = "imu";
  provenance.reference_file = refs_[0].path;
  provenance.reference_fingerprint = "fp";
  provenance.model_hash = "mh";
  provenance.tuning_hash = "th";
  provenance.tuning_overrides = "zr_dummy_variance=0.01";
  provenance.noise.imu = 0.5;
  write_estimate_file(path, out, settings.measurements, provenance);
  const EstimateFile back = read_estimate_file(path);
  EXPECT_EQ(back.provenance.scenario_id, refs_[0].scenario_id);
  EXPECT_EQ(back.provenance.tuning_overrides, "zr_dummy_variance=0.01");
  EXPECT_EQ(back.provenance.noise.imu, 0.5);
  EXPECT_EQ(back.provenance.noise.deflection, 1.0);
  ASSERT_EQ(back.state.size(), out.state.size());
  EXPECT_EQ(back.state[123], out.state[123]);
  EXPECT_EQ(back.time, out.time);
  io::Hdf5Reader r(path);
  r.require_format("ridesense-estimate", 2);
  const io::Table x = r.read_table("/estimate/state", reduced::kStateSize, out.time.size());
  EXPECT_EQ(x.columns[reduced::StateIndex::kZr], "zr_FL");
  EXPECT_EQ(x.at(10, 3), out.state[10][3]);
  const io::Table nu = r.read_table("/innovation/innovation", settings.measurements.size(), out.update_time.size());
  EXPECT_EQ(nu.columns[0], "accel_y");
  EXPECT_EQ(r.string_attribute("/", "estimator"), "imu");
}

TEST_F(EstimationTest, TuningOverridesReplaceOnlyTheirEntries) {
  TuningOverrides o;
  EXPECT_TRUE(o.empty());
  EXPECT_EQ(o.describe(), "");
  o.contact_rate_variance = 0.25;
  o.zr_dummy_variance = 1e-4;
  EXPECT_EQ(o.describe(), "contact_rate_variance=0.25 zr_dummy_variance=0.0001");
  const estimation::TuningParameters t = apply_tuning_overrides(*tuning_, o);
  for (std::size_t e = 0; e < t.estimators.size(); ++e) {
    const auto& before = tuning_->estimators[e];
    const auto& after = t.estimators[e];
    for (int i = 0; i < 4; ++i) {
      const int k = reduced::StateIndex::kZrDot + i;
      EXPECT_EQ(after.process_noise(k, k), 0.25);
    }
    EXPECT_EQ(after.process_noise(0, 0), before.process_noise(0, 0));
    for (std::size_t k = 0; k < after.noise_variance.size(); ++k) {
      if (after.measurement_rows[k].rfind("zr_dummy_", 0) == 0)
        EXPECT_EQ(after.noise_variance[k], 1e-4);
      else
        EXPECT_EQ(after.noise_variance[k], before.noise_variance[k]) << after.measurement_rows[k];
    }
  }
  o.zcg_dummy_variance = -1.0;
  EXPECT_THROW(apply_tuning_overrides(*tuning_, o), std::invalid_argument);
}

TEST_F(EstimationTest, MismatchedTuningRowsAndHashesAreRejected) {
  estimation::EstimatorTuning broken = tuning_->estimators[1];
  broken.measurement_rows[0] = "gyro_x";
  EXPECT_THROW(ekf_settings(*model_, *tuning_, broken, 9.81), std::invalid_argument);
  broken = tuning_->estimators[1];
  broken.noise_variance.pop_back();
  EXPECT_THROW(ekf_settings(*model_, *tuning_, broken, 9.81), std::invalid_argument);
  estimation::TuningParameters t = *tuning_;
  t.vehicle_hash = "0123456789abcdef";
  t.model_hash = "0123456789abcdef";
  const std::string path = (*dir_ / "tuning.yaml").string();
  io::write_tuning_file(path, t);
  const io::TuningFile file = io::read_tuning_file(path);
  EXPECT_THROW(io::check_tuning_matches_model(file, "fedcba9876543210", false), io::ConfigError);
  EXPECT_NO_THROW(io::check_tuning_matches_model(file, "fedcba9876543210", true));
}

}  // namespace
}  // namespace ridesense::pipeline
