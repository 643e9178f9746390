#include "pipeline/evaluate.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include <gtest/gtest.h>
#include <unistd.h>

#include "estimation/measurement.h"
#include "fileio/text_file.h"
#include "io/config_loader.h"
#include "io/paper_tables.h"
#include "pipeline/ekf_run.h"
#include "pipeline/generate.h"
#include "pipeline/report.h"
#include "pipeline/run_scores.h"
#include "pipeline/tuneq.h"
#include "reduced_fit/fit.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;
const std::string kSource = RIDESENSE_SOURCE_DIR;

RideSignals ramp_signals(std::size_t n) {
  RideSignals s;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = 1e-3 * static_cast<double>(k);
    s.time.push_back(t);
    s.z_cg.push_back(0.36 + 0.01 * std::sin(7 * t));
    s.roll.push_back(0.002 * std::sin(3 * t));
    s.pitch.push_back(0.01 * std::cos(5 * t));
    for (int i = 0; i < 4; ++i) {
      s.deflection[i].push_back(0.5 + 0.02 * std::sin((i + 2) * t));
      s.contact_height[i].push_back(0.05 * std::sin((i + 1) * t));
      s.loaded_radius[i].push_back(0.29 + 0.001 * std::cos((i + 3) * t));
    }
  }
  return s;
}

TEST(CompareRuns, ConstantOffsetsGiveExactRmseAndVanishRelatively) {
  const RideSignals truth = ramp_signals(2000);
  RideSignals est = truth;
  for (double& v : est.pitch) v += 1e-3;
  for (double& v : est.roll) v -= 2e-4;
  for (int i = 0; i < 4; ++i) {
    for (double& v : est.deflection[i]) v += 1e-3 * (i + 1);  // 1, 2, 3, 4 mm
    for (double& v : est.contact_height[i]) v -= 0.01;
  }
  const RunComparison c = compare_runs(est, truth);
  EXPECT_NEAR(c.rmse[int(Metric::kPitch)], 1e-3, 1e-15);
  EXPECT_NEAR(c.rmse[int(Metric::kRoll)], 2e-4, 1e-15);
  EXPECT_NEAR(c.rmse[int(Metric::kSuspensionDeflection)], 2.5e-3, 1e-15);  // mean of the corners
  EXPECT_NEAR(c.max_abs[int(Metric::kSuspensionDeflection)], 2.5e-3, 1e-15);
  EXPECT_NEAR(c.rmse[int(Metric::kContactPointHeight)], 0.01, 1e-15);
  // r_l estimate is independent of the contact-height shift here (it is its own signal).
  EXPECT_EQ(c.rmse[int(Metric::kLoadedRadius)], 0.0);
  EXPECT_EQ(c.rmse[int(Metric::kCentreOfGravity)], 0.0);

  const evaluation::SteadyStateWindow w{0, 300};
  const RunComparison r = compare_runs(est, truth, &w);
  for (int m = 0; m < kMetricCount; ++m) EXPECT_NEAR(r.rmse[m], 0.0, 1e-15) << metric_key(Metric(m));
}

TEST(CompareRuns, KnownSinusoidalErrorAndLengthMismatch) {
  const RideSignals truth = ramp_signals(4000);
  RideSignals est = truth;
  // error a sin(2 pi k / 1000) over 4 whole periods: rmse a / sqrt(2) exactly up to rounding
  for (std::size_t k = 0; k < est.pitch.size(); ++k) est.pitch[k] += 3e-3 * std::sin(2 * M_PI * k / 1000.0);
  EXPECT_NEAR(compare_runs(est, truth).rmse[int(Metric::kPitch)], 3e-3 / std::sqrt(2.0), 1e-15);
  RideSignals short_est = est;
  short_est.pitch.pop_back();
  EXPECT_THROW(compare_runs(short_est, truth), std::invalid_argument);
}

EvaluatedRun run_with(const std::string& estimator, double speed, vehicle::ObstacleSide side, double pitch_rmse) {
  EvaluatedRun r;
  r.estimator = estimator;
  r.scenario.speed = speed;
  r.scenario.shape = vehicle::ObstacleShape::kBump;
  r.scenario.height = 0.05;
  r.scenario.length = 1.0;
  r.scenario.side = side;
  r.errors.rmse.fill(NAN);
  r.errors.max_abs.fill(NAN);
  r.errors.rmse[int(Metric::kPitch)] = pitch_rmse;
  r.errors.max_abs[int(Metric::kPitch)] = 2 * pitch_rmse;
  r.relative = r.errors;
  return r;
}

TEST(GroupRuns, GroupsByScenarioFieldsWithExactAggregates) {
  using vehicle::ObstacleSide;
  const std::vector<EvaluatedRun> runs = {
      run_with("imu", 10.0, ObstacleSide::kBoth, 1.0), run_with("imu", 5.0, ObstacleSide::kLeft, 2.0),
      run_with("imu", 7.5, ObstacleSide::kRight, 4.0), run_with("imu", 10.0, ObstacleSide::kLeft, 6.0),
      run_with("imu+deflection", 5.0, ObstacleSide::kBoth, 3.0)};
  const auto by_symmetry = group_runs(runs, "symmetry");
  ASSERT_EQ(by_symmetry.size(), 3u);  // imu sym, imu asym, imu+deflection sym
  EXPECT_EQ(by_symmetry[0].group, "symmetric");
  EXPECT_EQ(by_symmetry[1].group, "asymmetric");
  const auto& asym = by_symmetry[1].rmse[int(Metric::kPitch)];
  EXPECT_EQ(asym.count, 3u);
  EXPECT_DOUBLE_EQ(asym.mean, 4.0);
  EXPECT_DOUBLE_EQ(asym.std, 2.0);  // sample std of 2, 4, 6
  EXPECT_DOUBLE_EQ(asym.max, 6.0);
  EXPECT_DOUBLE_EQ(by_symmetry[1].max_abs[int(Metric::kPitch)].mean, 8.0);
  EXPECT_EQ(by_symmetry[1].rmse[int(Metric::kRoll)].count, 0u);  // NaN values are not aggregated

  const auto by_speed = group_runs(runs, "speed");
  ASSERT_GE(by_speed.size(), 3u);
  EXPECT_EQ(by_speed[0].group, "5.0");  // numeric order, not text order
  EXPECT_EQ(by_speed[1].group, "7.5");
  EXPECT_EQ(by_speed[2].group, "10.0");
  EXPECT_DOUBLE_EQ(by_speed[2].rmse[int(Metric::kPitch)].mean, 3.5);
  EXPECT_EQ(group_label(runs[1], "side"), "left");
  EXPECT_EQ(group_label(runs[1], "shape"), "bump");
  EXPECT_THROW(group_label(runs[0], "colour"), std::invalid_argument);
  EXPECT_THROW(metric_from_key("yaw"), std::invalid_argument);
}

/// A three-run dataset, a model and a tuning; estimates laid out as the report expects.
class ReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("ridesense_report_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    const auto vehicle = io::load_vehicle(kSource + "/configs/vehicle.yaml");
    const auto sensors = io::load_sensors(kSource + "/configs/sensors.yaml");
    const auto scenarios = io::load_scenarios_from_string(
        "format: ridesense-scenarios\nversion: 1\ndefaults: {obstacle_time_s: 0.5, duration_s: 2.0}\nruns:\n"
        "  - {shape: bump, speed_mps: 10.0, height_m: 0.05, length_m: 1.0, side: both}\n"
        "  - {shape: pothole, speed_mps: 7.5, height_m: 0.10, length_m: 1.0, side: left}\n"
        "  - {shape: bump, speed_mps: 10.0, height_m: 0.10, length_m: 1.0, side: right}\n",
        "report_test.yaml");
    GenerateOptions g;
    g.output_dir = (*dir_ / "reference").string();
    g.jobs = 2;
    ASSERT_EQ(generate_reference_dataset(vehicle, sensors, scenarios, g).count(RunStatus::kDone), 3);
    std::vector<io::ReferenceFile> refs;
    for (const auto& run : scenarios.runs) refs.push_back(io::read_reference_file(reference_path(g.output_dir, run.id)));
    const multibody::VehicleModel mb(vehicle.parameters);
    const reduced::ReducedModel model(reduced::fit_reduced_model(mb).parameters);
    TuneOptions tune;
    tune.optimise = false;
    const auto tuning = tune_estimators(model, refs, sensors.parameters, 9.81, tune);
    EkfRunOptions o;
    o.inputs = expand_inputs({g.output_dir});
    o.estimators = {"imu", "imu+deflection"};
    o.jobs = 2;
    o.model_hash = "test-model";
    o.tuning_hash = "test-tuning";
    const fs::path results = *dir_ / "results";
    o.output_dir = (results / "baseline").string();
    baseline_ = new EkfRunSummary(run_estimators(model, tuning, o));
    for (const char* s : {"0.5", "0.25"}) {
      EkfRunOptions n = o;
      n.states_only = true;
      n.noise.imu = std::stod(s);
      n.output_dir = (results / "noise" / (std::string("imu-") + s)).string();
      run_estimators(model, tuning, n);
      n.noise.imu = 1.0;
      n.noise.deflection = std::stod(s);
      n.estimators = {"imu+deflection"};
      n.output_dir = (results / "noise" / (std::string("deflection-") + s)).string();
      run_estimators(model, tuning, n);
    }
    EkfRunOptions p = o;  // a "perturbed" set: the nominal model again, to exercise the layout
    p.states_only = true;
    p.output_dir = (results / "perturbation" / "p1").string();
    run_estimators(model, tuning, p);
    EkfRunOptions t = o;
    t.estimators = {"imu"};
    t.states_only = true;
    t.overrides.zr_dummy_variance = 1e-4;
    t.output_dir = (results / "tuning" / "zr_variance-1e-4").string();
    run_estimators(model, tuning, t);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete baseline_;
  }
  static fs::path* dir_;
  static EkfRunSummary* baseline_;
};
fs::path* ReportTest::dir_ = nullptr;
EkfRunSummary* ReportTest::baseline_ = nullptr;

TEST_F(ReportTest, EvaluateAgreesWithTheFilterRunsOwnErrors) {
  ASSERT_EQ(baseline_->failed(), 0);
  ReferenceSet refs((*dir_ / "reference").string());
  const auto runs = evaluate_estimates(estimate_files_in((*dir_ / "results" / "baseline").string()), refs, {});
  ASSERT_EQ(runs.size(), 6u);
  for (const auto& r : runs) {
    const EstimatorRun* own = nullptr;
    for (const auto& b : baseline_->runs)
      if (b.id == r.id && b.estimator == r.estimator) own = &b;
    ASSERT_NE(own, nullptr) << r.id;
    EXPECT_DOUBLE_EQ(r.errors.rmse[int(Metric::kPitch)], own->errors.pitch);
    EXPECT_DOUBLE_EQ(r.errors.rmse[int(Metric::kRoll)], own->errors.roll);
    EXPECT_DOUBLE_EQ(r.errors.rmse[int(Metric::kSuspensionDeflection)], own->errors.suspension_deflection);
    EXPECT_DOUBLE_EQ(r.errors.rmse[int(Metric::kContactPointHeight)], own->errors.contact_point_height);
    EXPECT_DOUBLE_EQ(r.errors.rmse[int(Metric::kLoadedRadius)], own->errors.loaded_radius);
    EXPECT_LE(r.relative.rmse[int(Metric::kPitch)], 10 * r.errors.rmse[int(Metric::kPitch)]);
  }
}

TEST_F(ReportTest, ReportHasEveryTableWithItsInputsAndValidatesAgainstThePaperKeys) {
  ReportOptions o;
  o.results_dir = (*dir_ / "results").string();
  o.reference_dir = (*dir_ / "reference").string();
  o.paper_path = kSource + "/configs/paper_tables.yaml";
  const Report report = build_report(o);
  std::map<std::string, bool> present;
  for (const auto& t : report.tables) present[t.key] = t.present;
  EXPECT_FALSE(present["table6_reduced_vs_reference"]);  // no open-loop files here
  EXPECT_FALSE(present["table8_observability_rank"]);
  for (const char* k : {"table10_rmse_symmetric", "table11_rmse_asymmetric", "table12_rmse_perturbed_symmetric",
                        "table13_rmse_perturbed_asymmetric", "table14_estimator1_imu_noise",
                        "table15_estimator2_imu_noise", "table16_estimator2_deflection_noise", "tuning_sensitivity"})
    EXPECT_TRUE(present[k]) << k;
  const std::string json = report.json();
  const auto problems = check_report_keys(json, o.paper_path);
  for (const auto& p : problems) ADD_FAILURE() << p;
  EXPECT_NE(json.find("\"not_run\": {\"table6_reduced_vs_reference\""), std::string::npos);
  EXPECT_NE(json.find("\"timing\": {\"evaluate\": "), std::string::npos);

  // A table with a wrong key is caught.
  std::string broken = json;
  const auto at = broken.find("\"suspension_deflection\"");
  ASSERT_NE(at, std::string::npos);
  broken.replace(at, 23, "\"suspension_deflexion\"");
  EXPECT_FALSE(check_report_keys(broken, o.paper_path).empty());

  write_report(report, (*dir_ / "out").string());
  EXPECT_TRUE(fs::exists(*dir_ / "out" / "report.md"));
  EXPECT_TRUE(fs::exists(*dir_ / "out" / "tables" / "table10_rmse_symmetric.csv"));
  EXPECT_TRUE(fs::exists(*dir_ / "out" / "runs" / "table13_rmse_perturbed_asymmetric.csv"));
}

/// Every file write_report writes under `dir` (relative path -> contents).
std::map<std::string, std::string> report_files(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) {
      std::ifstream in(e.path(), std::ios::binary);
      out[fs::relative(e.path(), dir).string()] = std::string(std::istreambuf_iterator<char>(in), {});
    }
  return out;
}

TEST_F(ReportTest, TheReportIsTheSameForEveryNumberOfJobsButItsOwnTime) {
  ReportOptions o;
  o.results_dir = (*dir_ / "results").string();
  o.reference_dir = (*dir_ / "reference").string();
  o.paper_path = kSource + "/configs/paper_tables.yaml";
  std::vector<std::map<std::string, std::string>> outputs;
  for (int jobs : {1, 2, 5}) {
    o.jobs = jobs;
    Report r = build_report(o);
    ASSERT_EQ(r.timing.size(), 1u);
    EXPECT_EQ(r.timing[0].first, "evaluate");
    r.timing.clear();  // the report's own wall time: the one field that may differ
    const fs::path out = *dir_ / ("out_jobs" + std::to_string(jobs));
    fs::remove_all(out);
    write_report(r, out.string());
    outputs.push_back(report_files(out));
    fs::remove_all(out);
  }
  ASSERT_GT(outputs[0].size(), 10u);  // report.md, report.json, tables/ and runs/ of every table
  EXPECT_EQ(outputs[0].count("report.json"), 1u);
  EXPECT_EQ(outputs[0].count("runs/table10_rmse_symmetric.csv"), 1u);
  for (std::size_t i = 1; i < outputs.size(); ++i) {
    EXPECT_EQ(outputs[i].size(), outputs[0].size());
    for (const auto& [name, text] : outputs[0]) EXPECT_EQ(outputs[i][name], text) << name << ", run " << i;
  }
}

TEST_F(ReportTest, ScoreFilesGiveTheSameReportAsTheEstimatesAndAreNotUsedWhenStale) {
  // A copy of the results whose sweep folders keep their score files only.
  const fs::path copy = *dir_ / "scored";
  fs::remove_all(copy);
  fs::create_directories(copy);
  fs::copy(*dir_ / "results", copy / "results", fs::copy_options::recursive);
  ReferenceSet refs((*dir_ / "reference").string());
  std::size_t scored = 0;
  for (const char* sweep : {"perturbation", "noise", "tuning"})
    for (const auto& set : fs::directory_iterator(copy / "results" / sweep))
      for (const auto& folder : fs::directory_iterator(set.path())) {
        const FolderScores s = score_folder(folder.path().string(), refs, {});
        io::write_file_atomically(scores_path(folder.path().string()), scores_text(s, refs));
        // the text reads back to the same runs, bit for bit
        const auto back = read_scores(scores_path(folder.path().string()), folder.path().string(), refs);
        ASSERT_TRUE(back.has_value());
        ASSERT_EQ(back->runs.size(), s.runs.size());
        EXPECT_TRUE(back->files == s.files);
        for (std::size_t k = 0; k < s.runs.size(); ++k) {
          EXPECT_EQ(back->runs[k].path, s.runs[k].path);
          EXPECT_EQ(back->runs[k].estimator, s.runs[k].estimator);
          for (int m = 0; m < kMetricCount; ++m) {
            EXPECT_EQ(std::memcmp(&back->runs[k].errors.rmse[m], &s.runs[k].errors.rmse[m], sizeof(double)), 0);
            EXPECT_EQ(std::memcmp(&back->runs[k].relative.max_abs[m], &s.runs[k].relative.max_abs[m], sizeof(double)), 0);
          }
        }
        for (const auto& f : s.files) fs::remove(folder.path() / f.name);
        scored += s.files.size();
      }
  EXPECT_EQ(scored, 3u * (2 + 2 + 1 + 1 + 2 + 1));  // 3 runs in each estimator folder: noise 2+2+1+1, p1 2, tuning 1
  auto files_of = [&](const fs::path& results, const std::string& name) {
    ReportOptions o;
    o.results_dir = results.string();
    o.reference_dir = (*dir_ / "reference").string();
    o.paper_path = kSource + "/configs/paper_tables.yaml";
    o.jobs = 2;
    Report r = build_report(o);
    r.timing.clear();
    const fs::path out = *dir_ / name;
    fs::remove_all(out);
    write_report(r, out.string());
    auto files = report_files(out);
    fs::remove_all(out);
    return files;
  };
  // The same folder names, so that the paths in the runs CSVs are the same.
  const fs::path cwd = fs::current_path();
  fs::current_path(*dir_);
  const auto from_estimates = files_of("results", "out_estimates");
  fs::current_path(copy);
  const auto from_scores = files_of("results", "out_scores");
  fs::current_path(cwd);
  ASSERT_GT(from_estimates.size(), 10u);
  EXPECT_EQ(from_scores.size(), from_estimates.size());
  for (const auto& [name, text] : from_estimates) EXPECT_EQ(from_scores.at(name), text) << name;

  // A score file of another dataset is refused, naming it.
  const fs::path p1 = copy / "results" / "perturbation" / "p1" / "imu";
  std::ifstream in(scores_path(p1.string()));
  std::string text(std::istreambuf_iterator<char>(in), {});
  const std::string fingerprint = refs.get(refs.ids().front()).fingerprint;
  std::string other = text;
  for (std::size_t at = other.find(fingerprint); at != std::string::npos; at = other.find(fingerprint))
    other.replace(at, fingerprint.size(), "0000000000000000");
  io::write_file_atomically(scores_path(p1.string()), other);
  try {
    evaluate_estimator_folders((copy / "results" / "perturbation" / "p1").string(), refs, 1);
    ADD_FAILURE() << "a score file of another dataset was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(scores_path(p1.string())), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'0000000000000000'"), std::string::npos) << e.what();
  }
  // With the estimates there, a score file that does not list them as they are is not used.
  io::write_file_atomically(scores_path(p1.string()), text);
  const fs::path orig = *dir_ / "results" / "perturbation" / "p1" / "imu";
  const auto estimates = evaluate_estimator_folders((*dir_ / "results" / "perturbation" / "p1").string(), refs, 1);
  for (const auto& e : fs::directory_iterator(orig)) fs::copy_file(e.path(), p1 / e.path().filename());
  // scored again with the estimates there (their times are the copies'), then every run's numbers
  // changed: used, they would show
  std::string wrong = scores_text(score_folder(p1.string(), refs, {}), refs);
  for (std::size_t at = wrong.find("\t0."); at != std::string::npos; at = wrong.find("\t0.", at + 1)) wrong[at + 1] = '7';
  io::write_file_atomically(scores_path(p1.string()), wrong);
  auto runs = evaluate_estimator_folder(p1.string(), refs, {}).runs;
  ASSERT_EQ(runs.size(), 3u);
  EXPECT_NE(runs[0].errors.rmse[int(Metric::kPitch)], estimates[0].errors.rmse[int(Metric::kPitch)]);  // current: read
  fs::last_write_time(p1 / fs::path(runs[0].path).filename(), fs::file_time_type::clock::now() - std::chrono::hours(1));
  runs = evaluate_estimator_folder(p1.string(), refs, {}).runs;
  ASSERT_EQ(runs.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k)
    EXPECT_EQ(runs[k].errors.rmse[int(Metric::kPitch)], estimates[k].errors.rmse[int(Metric::kPitch)]);  // stale: estimates
  fs::remove_all(copy);
}

TEST_F(ReportTest, TuneqScalesQUntilTheCalibrationRunsMedianNeesIsOne) {
  // tuneq's consistency scale of Q (TuneOptions::scale_process_noise) on the fixture's 3 runs.
  const auto vehicle = io::load_vehicle(kSource + "/configs/vehicle.yaml");
  const auto sensors = io::load_sensors(kSource + "/configs/sensors.yaml");
  ReferenceSet set((*dir_ / "reference").string());
  std::vector<io::ReferenceFile> refs;
  for (const auto& id : set.ids()) refs.push_back(io::read_reference_file(reference_path((*dir_ / "reference").string(), id)));
  const multibody::VehicleModel mb(vehicle.parameters);
  const reduced::ReducedModel model(reduced::fit_reduced_model(mb).parameters);
  TuneOptions tune;
  tune.optimise = false;
  tune.jobs = 2;
  EXPECT_FALSE(tune.scale_process_noise) << "off by default (tuneq --q-scale)";
  tune.scale_process_noise = true;
  const auto scaled = tune_estimators(model, refs, sensors.parameters, 9.81, tune);
  tune.scale_process_noise = false;
  const auto plain = tune_estimators(model, refs, sensors.parameters, 9.81, tune);
  ASSERT_EQ(scaled.estimators.size(), 2u);
  for (std::size_t e = 0; e < 2; ++e) {
    const auto& s = scaled.estimators[e];
    SCOPED_TRACE(s.name);
    EXPECT_EQ(plain.estimators[e].process_noise_scale, 1.0);
    EXPECT_TRUE(plain.estimators[e].scale_search.empty());
    ASSERT_GE(s.scale_search.size(), 1u);
    EXPECT_EQ(s.scale_search.front().first, 1.0);  // the unscaled filter first
    EXPECT_GE(s.process_noise_scale, 1.0);
    EXPECT_LE(s.process_noise_scale, 1000.0);
    // Q is alpha times the unscaled Q, entry for entry.
    const estimation::StateMat expected = s.process_noise_scale * plain.estimators[e].process_noise;
    EXPECT_EQ(s.process_noise, expected);
    // At alpha the median NEES / 30 is at most 1, recomputed here; just below the bracket it is above 1.
    const MeanErrors at = mean_errors(model, scaled, s, refs, 9.81, 2, true);
    EXPECT_EQ(at.failed, 0);
    EXPECT_LE(at.nees_ratio_median, 1.0);
    if (s.process_noise_scale > 1.0) {
      double below = 0.0;  // the largest alpha tried under the chosen one
      for (const auto& [alpha, ratio] : s.scale_search)
        if (alpha < s.process_noise_scale && alpha > below) {
          below = alpha;
          EXPECT_GT(ratio, 1.0) << "alpha " << alpha;
        }
      EXPECT_LT(s.process_noise_scale / below, std::pow(10.0, 3.0 / 256.0) * (1.0 + 1e-12))
          << "8 bisection steps of log10 alpha in [0, 3]";
      EXPECT_GT(s.scale_search.front().second, 1.0) << "the unscaled filter is overconfident";
    }
  }
  // The paper's filter is never scaled.
  tune.variant = "paper";
  tune.scale_process_noise = true;
  const auto paper = tune_estimators(model, refs, sensors.parameters, 9.81, tune);
  for (const auto& e : paper.estimators) {
    EXPECT_EQ(e.process_noise_scale, 1.0);
    EXPECT_TRUE(e.scale_search.empty());
  }
}

TEST_F(ReportTest, ScoreFilesKeepTheFiltersConsistencyStatisticsBitForBit) {
  // The baseline's full files: the score file keeps what the consistency table reads from them.
  const fs::path folder = *dir_ / "scored_consistency" / "imu+deflection";
  fs::remove_all(folder.parent_path());
  fs::create_directories(folder);
  for (const auto& e : fs::directory_iterator(*dir_ / "results" / "baseline" / "imu+deflection"))
    fs::copy_file(e.path(), folder / e.path().filename());
  ReferenceSet refs((*dir_ / "reference").string());
  EvaluateOptions eo;
  eo.jobs = 2;
  const FolderScores s = score_folder(folder.string(), refs, eo);
  ASSERT_EQ(s.runs.size(), 3u);
  auto same = [](const NormalisedErrorMean& a, const NormalisedErrorMean& b) {
    return a.updates == b.updates && a.expected == b.expected && std::memcmp(&a.mean, &b.mean, sizeof(double)) == 0;
  };
  for (const auto& r : s.runs) {
    ASSERT_TRUE(r.consistency_known);
    const auto direct = read_run_consistency(r.path);
    ASSERT_TRUE(direct && r.consistency) << r.path;
    EXPECT_TRUE(same(r.consistency->nis, direct->nis));
    ASSERT_TRUE(r.consistency->sensor_nis && r.consistency->nees);  // estimator 2 with truth: both
    EXPECT_TRUE(same(*r.consistency->sensor_nis, *direct->sensor_nis));
    EXPECT_TRUE(same(*r.consistency->nees, *direct->nees));
    EXPECT_GT(r.consistency->nis.updates, 100u);
    EXPECT_EQ(r.consistency->nis.expected, 17.0) << "estimator 1's 13 rows and the 4 strut lengths";
  }
  const std::string text = scores_text(s, refs);
  io::write_file_atomically(scores_path(folder.string()), text);
  for (const auto& f : s.files) fs::remove(folder / f.name);  // read back without the estimates
  const auto back = read_scores(scores_path(folder.string()), folder.string(), refs);
  ASSERT_TRUE(back);
  ASSERT_EQ(back->runs.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    ASSERT_TRUE(back->runs[k].consistency_known && back->runs[k].consistency);
    EXPECT_TRUE(same(back->runs[k].consistency->nis, s.runs[k].consistency->nis));
    EXPECT_TRUE(same(*back->runs[k].consistency->sensor_nis, *s.runs[k].consistency->sensor_nis));
    EXPECT_TRUE(same(*back->runs[k].consistency->nees, *s.runs[k].consistency->nees));
  }
  // A version-1 file (the errors only: the six consistency fields cut) still reads, without them.
  std::string v1;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line == "version\t" + std::to_string(kScoresFormatVersion)) line = "version\t1";
    if (line.rfind("run\t", 0) == 0)
      for (int j = 0; j < 6; ++j) line.erase(line.rfind('\t'));
    v1 += line + "\n";
  }
  io::write_file_atomically(scores_path(folder.string()), v1);
  const auto old = read_scores(scores_path(folder.string()), folder.string(), refs);
  ASSERT_TRUE(old);
  ASSERT_EQ(old->runs.size(), 3u);
  EXPECT_FALSE(old->runs[0].consistency_known);
  EXPECT_EQ(std::memcmp(&old->runs[0].errors.rmse[0], &s.runs[0].errors.rmse[0], sizeof(double)), 0);
  // A malformed consistency field is refused, naming the file and line and the field.
  std::string bad = text;
  const std::size_t run_at = bad.find("\nrun\t") + 1;
  const std::size_t line_end = bad.find('\n', run_at);
  std::string line = bad.substr(run_at, line_end - run_at);
  std::size_t at = line.size();
  for (int j = 0; j < 6; ++j) at = line.rfind('\t', at - 1);
  line.replace(at + 1, line.find('\t', at + 1) - at - 1, "many");  // K
  bad.replace(run_at, line_end - run_at, line);
  io::write_file_atomically(scores_path(folder.string()), bad);
  try {
    read_scores(scores_path(folder.string()), folder.string(), refs);
    ADD_FAILURE() << "a malformed K accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(scores_path(folder.string()) + ":"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("updates K 'many' is not a positive integer"), std::string::npos) << e.what();
  }
  fs::remove_all(folder.parent_path());
}

TEST_F(ReportTest, ReferencePartsReadOnlyTheTablesAskedForWithTheSameValues) {
  const std::string path = reference_path((*dir_ / "reference").string(), ReferenceSet((*dir_ / "reference").string()).ids()[0]);
  const io::ReferenceFile whole = io::read_reference_file(path);
  EXPECT_EQ(whole.fingerprint, io::existing_reference_fingerprint(path).value_or("?"));
  io::ReferenceParts ride;  // what ReferenceSet reads
  ride.config = ride.all_truth = ride.chassis_rates = ride.sensors = false;
  const io::ReferenceFile r = io::read_reference_file(path, ride);
  EXPECT_EQ(r.fingerprint, whole.fingerprint);
  EXPECT_EQ(r.scenario.id, whole.scenario.id);
  EXPECT_EQ(r.scenario.obstacle_time, whole.scenario.obstacle_time);
  EXPECT_EQ(r.z.data, whole.z.data);
  EXPECT_EQ(r.loaded_radius.data, whole.loaded_radius.data);
  EXPECT_EQ(r.contact_height.data, whole.contact_height.data);
  EXPECT_EQ(r.z_ddot.rows, 0u);
  EXPECT_EQ(r.tyre_force.rows, 0u);
  EXPECT_EQ(r.accelerometer.rows, 0u);
  EXPECT_TRUE(r.vehicle_name.empty());
  io::ReferenceParts rates;  // what the comfort section reads
  rates.all_truth = rates.ride_truth = rates.sensors = false;
  const io::ReferenceFile c = io::read_reference_file(path, rates);
  EXPECT_EQ(c.vehicle_name, whole.vehicle_name);
  EXPECT_EQ(c.z_ddot.data, whole.z_ddot.data);
  EXPECT_EQ(c.z_dot.data, whole.z_dot.data);
  EXPECT_EQ(c.strut_length.rows, 0u);
  // The signals ReferenceSet keeps are those of the whole file.
  ReferenceSet refs((*dir_ / "reference").string());
  const RideSignals full = reference_signals(whole);
  const ReferenceSet::Run& run = refs.get(whole.scenario_id);
  EXPECT_EQ(run.fingerprint, whole.fingerprint);
  EXPECT_EQ(run.truth.pitch, full.pitch);
  EXPECT_EQ(run.truth.deflection, full.deflection);
  EXPECT_EQ(run.truth.loaded_radius, full.loaded_radius);
  EXPECT_EQ(run.truth.time, full.time);
}

TEST_F(ReportTest, WithSeveralJobsTheErrorIsThatOfTheFirstBadFile) {
  ReferenceSet refs((*dir_ / "reference").string());
  auto files = estimate_files_in((*dir_ / "results" / "baseline").string());
  ASSERT_GE(files.size(), 4u);
  // Two unreadable files among good ones: the first in the list is the one named, every time.
  const fs::path bad = *dir_ / "bad_estimates";
  fs::create_directories(bad);
  for (const char* name : {"first.h5", "second.h5"}) io::write_file_atomically((bad / name).string(), "not HDF5\n");
  files.insert(files.begin() + 1, (bad / "first.h5").string());
  files.insert(files.begin() + 3, (bad / "second.h5").string());
  for (int jobs : {1, 2, 4}) {
    EvaluateOptions eo;
    eo.jobs = jobs;
    try {
      evaluate_estimates(files, refs, eo);
      ADD_FAILURE() << "bad files accepted with " << jobs << " jobs";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find("first.h5"), std::string::npos) << jobs << ": " << e.what();
    }
  }
  fs::remove_all(bad);
}

/// The numbers at `path` of a report.json.
std::vector<double> numbers_at(const io::PaperTables& json, const std::string& path) {
  const auto v = json.numbers(path);
  EXPECT_TRUE(v.has_value()) << path;
  return v.value_or(std::vector<double>{});
}

TEST_F(ReportTest, ATimingFileStageIsAKeyOfReportJsonOnce) {
  ReportOptions o;
  o.results_dir = (*dir_ / "results").string();
  o.reference_dir = (*dir_ / "reference").string();
  o.paper_path = kSource + "/configs/paper_tables.yaml";
  o.timing_path = (*dir_ / "timing.txt").string();
  io::write_file_atomically(o.timing_path, "generate 1.5\nekf-run 2\n");
  const std::string json = build_report(o).json();
  EXPECT_NE(json.find("\"timing\": {\"generate\": 1.5, \"ekf-run\": 2, \"evaluate\": "), std::string::npos) << json;
  for (const char* bad : {"generate 1.5\nekf-run 2\ngenerate 3\n", "evaluate 4\n"}) {
    io::write_file_atomically(o.timing_path, bad);
    try {
      (void)build_report(o);
      ADD_FAILURE() << "no error for " << bad;
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind(o.timing_path + ":", 0), 0u) << what;
      EXPECT_NE(what.find(std::string(bad).size() > 12 ? ":3: stage 'generate' given twice" : ":1: stage 'evaluate'"),
                std::string::npos)
          << what;
    }
  }
}

TEST_F(ReportTest, PaperEstimatorTangentialReferenceAndFurtherSetsAreBlocksCheckedAgainstThePaper) {
  const fs::path root = *dir_ / "results_variants", tangential_ref = *dir_ / "reference_tangential";
  const auto recursive = fs::copy_options::recursive;
  fs::remove_all(root);
  fs::remove_all(tangential_ref);
  fs::copy(*dir_ / "results", root, recursive);
  // The paper-faithful variant and the tangential reference hold copies of the baseline (and
  // of the reference): their tables must equal the default's.
  fs::create_directories(root / "paper_estimator");
  fs::copy(root / "baseline", root / "paper_estimator" / "baseline", recursive);
  fs::copy(*dir_ / "reference", tangential_ref, recursive);
  fs::create_directories(root / "tangential");
  fs::copy(root / "baseline", root / "tangential" / "baseline", recursive);
  // Further perturbed sets: p7 complete, p6 without a folder (its fit failed), p8 with an empty
  // imu/ (every run of estimator 1 stopped); and so p2-p5, below the highest, are missing too.
  fs::copy(root / "perturbation" / "p1", root / "perturbation" / "p7", recursive);
  fs::create_directories(root / "perturbation" / "p8" / "imu");
  fs::copy(root / "perturbation" / "p1" / "imu+deflection", root / "perturbation" / "p8" / "imu+deflection", recursive);

  // The logs the perturbation sweep leaves (job n of jobs.txt logs to logs/<n>.log): job 1 made
  // p8 and its filter stopped on one run of estimator 1; job 2 (p6) made no folder.
  const std::vector<std::string> ids = ReferenceSet((*dir_ / "reference").string()).ids();
  const fs::path sweep = root / "sweeps" / "perturbation";
  fs::create_directories(sweep / "logs");
  io::write_file_atomically((sweep / "jobs.txt").string(),
                            "fitmodel fit --vehicle v8.yaml --out m8.yaml && ekf-run ref --model m8.yaml --out "
                            "results/perturbation/p8 --states-only\n"
                            "fitmodel fit --vehicle v6.yaml --out m6.yaml && ekf-run ref --model m6.yaml --out "
                            "results/perturbation/p6 --states-only\n");
  io::write_file_atomically((sweep / "logs" / "1.log").string(),
                            "FAILED imu " + ids[1] + ": the filter stopped at t = 1.2 s: max |P| not finite\n"
                            "ekf-run: FAILED imu " + ids[1] + ": the filter stopped at t = 1.2 s: max |P| not finite\n"
                            "FAILED imu+deflection " + ids[1] + ": it has its estimate, so this is not a reason\n"
                            "RESTARTED imu+deflection " + ids[0] + ": 1 restart of the filter, the first at t = "
                            "1.6680 s (covariance P lost positive definiteness)\n");
  io::write_file_atomically((sweep / "logs" / "2.log").string(), "fitmodel: v6.yaml: cannot read the file\n");

  ReportOptions o;
  o.results_dir = root.string();
  o.reference_dir = (*dir_ / "reference").string();
  o.tangential_reference_dir = tangential_ref.string();
  o.paper_path = kSource + "/configs/paper_tables.yaml";
  const Report report = build_report(o);
  const std::string json = report.json();
  for (const auto& p : check_report_keys(json, o.paper_path)) ADD_FAILURE() << p;
  const io::PaperTables j = io::PaperTables::load_from_string(json, "report.json");

  // Consistency of the full baseline files: 3 runs per estimator, m rows of its measurement set,
  // and the NEES ekf-run writes when it has the truth (30 states).
  EXPECT_EQ(j.number("consistency.estimator1.all.runs"), 3.0);
  EXPECT_EQ(j.number("consistency.estimator1.all.nis.expected"), double(estimation::estimator_measurements(1).size()));
  EXPECT_EQ(j.number("consistency.estimator2.symmetric.nis.runs"), 1.0);
  EXPECT_GT(*j.number("consistency.estimator2.asymmetric.nis.ratio_median"), 0.0);
  EXPECT_EQ(j.number("consistency.estimator1.all.nees.runs"), 3.0);
  EXPECT_EQ(j.number("consistency.estimator1.all.nees.expected"), 30.0);

  // The same files give the same numbers in every block.
  for (const char* t : {"table10_rmse_symmetric.estimator1.pitch", "table11_rmse_asymmetric.estimator2.roll"}) {
    EXPECT_EQ(numbers_at(j, std::string("paper_estimator.") + t), numbers_at(j, t)) << t;
    EXPECT_EQ(numbers_at(j, std::string("tangential_reference.") + t), numbers_at(j, t)) << t;
  }
  EXPECT_EQ(j.number("paper_estimator.consistency.estimator1.all.nis.ratio_max"),
            j.number("consistency.estimator1.all.nis.ratio_max"));
  EXPECT_TRUE(j.text("paper_estimator.not_run.table12_rmse_perturbed_symmetric").has_value());
  EXPECT_TRUE(j.text("paper_estimator.not_run.tangential_reference").has_value());

  // The paper's Tables 12-13 stay p1-p5: the same numbers as without p7 and p8.
  ReportOptions plain = o;
  plain.results_dir = (*dir_ / "results").string();
  const io::PaperTables before = io::PaperTables::load_from_string(build_report(plain).json(), "plain.json");
  EXPECT_EQ(numbers_at(j, "table13_rmse_perturbed_asymmetric.estimator1.roll"),
            numbers_at(before, "table13_rmse_perturbed_asymmetric.estimator1.roll"));
  EXPECT_TRUE(j.has("perturbation_extra_sets.table12_rmse_perturbed_symmetric.estimator2.pitch"));
  EXPECT_TRUE(j.has("perturbation_extra_sets.table13_rmse_perturbed_asymmetric.estimator1.roll"));
  // Runs without an estimate: p6 3 x 2 + p8/imu 3 among the further sets; p2-p5 4 x 3 x 2 more.
  EXPECT_EQ(j.number("perturbation_extra_sets.runs_without_estimate"), 9.0);
  EXPECT_EQ(j.number("perturbation_extra_sets.sets[0].runs_without_estimate"), 6.0);  // p6
  EXPECT_EQ(j.text("perturbation_extra_sets.sets[2].set"), "p8");
  EXPECT_EQ(j.number("perturbation_extra_sets.sets[2].estimates"), 3.0);
  EXPECT_EQ(report.missing_total(), 33u);
  EXPECT_EQ(j.number("missing_total"), 33.0);
  EXPECT_EQ(report.missing.at((root / "perturbation" / "p8" / "imu").string()).size(), 3u);
  // Why, from the logs: ekf-run's FAILED line; the last line of a job that made no folder.
  const std::string p8_imu = (root / "perturbation" / "p8" / "imu").string();
  const std::string p6_both = (root / "perturbation" / "p6" / "imu+deflection").string();
  ASSERT_EQ(report.missing_reason.count(p8_imu), 1u);
  EXPECT_EQ(report.missing_reason.at(p8_imu).at(ids[1]), "the filter stopped at t = 1.2 s: max |P| not finite");
  EXPECT_EQ(report.missing_reason.at(p8_imu).count(ids[0]), 0u);  // no line for it
  EXPECT_EQ(report.missing_reason.count((root / "perturbation" / "p8" / "imu+deflection").string()), 0u);
  ASSERT_EQ(report.missing_reason.count(p6_both), 1u);
  EXPECT_EQ(report.missing_reason.at(p6_both).size(), ids.size());
  EXPECT_NE(report.missing_reason.at(p6_both).at(ids[2]).find("made no folder: fitmodel: v6.yaml: cannot read the file"),
            std::string::npos);
  EXPECT_EQ(report.missing_reason.count((root / "perturbation" / "p2" / "imu").string()), 0u);  // no job, no log
  EXPECT_NE(json.find("\"why\": [null, \"the filter stopped at t = 1.2 s: max |P| not finite\", null]"), std::string::npos);
  const std::string md = report.markdown();
  EXPECT_NE(md.find(ids[1] + " (the filter stopped at t = 1.2 s: max \\|P\\| not finite)"), std::string::npos);  // a cell
  EXPECT_NE(md.find("beyond the paper's 5 (3 sets, p6-p8), pooled"), std::string::npos);
  EXPECT_NE(md.find("33 in all"), std::string::npos);
  // A run estimated with a restart of the filter is listed, with what the log says (and not missing).
  const std::string p8_both = (root / "perturbation" / "p8" / "imu+deflection").string();
  ASSERT_EQ(report.restarted.count(p8_both), 1u);
  EXPECT_EQ(report.restarted.at(p8_both).at(ids[0]),
            "1 restart of the filter, the first at t = 1.6680 s (covariance P lost positive definiteness)");
  EXPECT_EQ(report.restarted.size(), 1u);
  EXPECT_NE(md.find("## Runs on which the filter restarted (divergence recovery; estimated, in the means)\n\n1 in all."),
            std::string::npos) << md;
  EXPECT_NE(md.find("## The paper-faithful estimator"), std::string::npos);
  EXPECT_NE(md.find("### Table 10: RMSE, symmetric runs"), std::string::npos);  // inside a section

  // The checker catches a wrong key inside a block, in the consistency block and an unknown key.
  auto broken = [&](const std::string& after, const std::string& what, const std::string& with) {
    std::string text = json;
    const auto at = text.find(what, text.find(after));
    EXPECT_NE(at, std::string::npos) << what;
    if (at != std::string::npos) text.replace(at, what.size(), with);
    return check_report_keys(text, o.paper_path);
  };
  auto mentions = [](const std::vector<std::string>& problems, const std::string& s) {
    for (const auto& p : problems)
      if (p.find(s) != std::string::npos) return true;
    return false;
  };
  EXPECT_TRUE(mentions(broken("\"paper_estimator\"", "\"suspension_deflection\"", "\"suspension_deflexion\""),
                       "paper_estimator.table10_rmse_symmetric.estimator1.suspension_deflexion"));
  EXPECT_TRUE(mentions(broken("\"tangential_reference\"", "\"roll\": [", "\"roll\": [1, "),
                       "tangential_reference.table11_rmse_asymmetric.estimator1.roll: 4 numbers"));
  EXPECT_TRUE(mentions(broken("\"consistency\"", "\"ratio_median\"", "\"ratio_mean\""), "consistency.estimator1"));
  EXPECT_TRUE(mentions(broken("\"consistency\"", "\"estimator2\"", "\"estimator3\""), "consistency.estimator3"));
  EXPECT_TRUE(mentions(broken("", "\"tangential_reference\": {", "\"tangential_reference\": {\"bogus\": 1, "),
                       "tangential_reference.bogus: unknown key"));

  write_report(report, (root / "out").string());
  for (const char* f : {"tables/consistency.csv", "runs/consistency.csv", "tables/paper_estimator/table10_rmse_symmetric.csv",
                        "tables/paper_estimator/consistency.csv", "tables/tangential_reference/table11_rmse_asymmetric.csv",
                        "tables/perturbation_extra_sets/table12_rmse_perturbed_symmetric.csv"})
    EXPECT_TRUE(fs::exists(root / "out" / f)) << f;

  // A tangential reference asked for by name must exist.
  o.tangential_reference_dir = (*dir_ / "no_such_reference").string();
  EXPECT_NO_THROW(build_report(o));  // the default: not run
  o.tangential_reference_required = true;
  try {
    build_report(o);
    ADD_FAILURE() << "a missing --tangential-reference was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("--tangential-reference"), std::string::npos) << e.what();
  }
  fs::remove_all(root);
  fs::remove_all(tangential_ref);
}

TEST_F(ReportTest, AnEstimateOfAnotherDatasetOrAMissingReferenceIsRefused) {
  ReferenceSet refs((*dir_ / "reference").string());
  const auto files = estimate_files_in((*dir_ / "results" / "baseline").string());
  const EstimateFile est = read_estimate_file(files[0]);
  EXPECT_FALSE(est.provenance.reference_fingerprint.empty());
  EXPECT_EQ(est.provenance.model_hash, "test-model");

  // The same states, recorded as made from another version of the reference file.
  estimation::FilterOutput out;
  out.time = est.time;
  out.state = est.state;
  EstimateProvenance foreign = est.provenance;
  foreign.reference_fingerprint = "another-dataset";
  const std::string path = (*dir_ / "foreign" / "imu" / (est.provenance.scenario_id + ".h5")).string();
  write_estimate_file(path, out, estimation::estimator_measurements(1), foreign, /*states_only=*/true);
  try {
    evaluate_estimates({path}, refs, {});
    ADD_FAILURE() << "expected a fingerprint error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("another-dataset"), std::string::npos) << e.what();
  }
  EvaluateOptions lax;
  lax.check_fingerprint = false;
  EXPECT_EQ(evaluate_estimates({path}, refs, lax).size(), 1u);

  const fs::path other = *dir_ / "other_reference";
  fs::create_directories(other);
  ReferenceSet empty(other.string());
  try {
    evaluate_estimates({files[0]}, empty, {});
    ADD_FAILURE() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find(est.provenance.scenario_id), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ridesense::pipeline
