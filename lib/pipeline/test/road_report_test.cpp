// The random-road study end to end on a small set (pipeline/road_report.h, docs/roads.md): two
// ISO 8608 runs and one half-sine run are generated, both estimators and the smoother run on
// them, and the report section scores the random roads only: every filter and smoother, the
// road attributes read back from the reference files, coherence bands inside the road's band,
// classes fitted, no run missing, and a removed estimate listed as missing.
#include "pipeline/road_report.h"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include <gtest/gtest.h>

#include "io/config_loader.h"
#include "io/reference_file.h"
#include "pipeline/ekf_run.h"
#include "fileio/text_file.h"
#include "io/reduced_model_file.h"
#include "pipeline/fit_model.h"
#include "pipeline/generate.h"
#include "pipeline/run_scores.h"
#include "pipeline/tuneq.h"
#include "reduced_fit/fit.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;
const std::string kSource = RIDESENSE_SOURCE_DIR;

class RoadReportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("ridesense_road_report_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    const auto vehicle = io::load_vehicle(kSource + "/configs/vehicle_endstops.yaml");
    const auto sensors = io::load_sensors(kSource + "/configs/sensors.yaml");
    const auto scenarios = io::load_scenarios_from_string(
        "format: ridesense-scenarios\nversion: 1\n"
        "simulation: {relative_tolerance: 1.0e-7, abs_tol_position: 1.0e-8, abs_tol_velocity: 1.0e-6}\n"
        "defaults: {obstacle_time_s: 0.5, duration_s: 9.0}\n"
        "iso8608_matrix: {class: [B, C], speed_mps: [15.0], seed: [3],\n"
        "                 road: {coherence: ammon, fade_in_m: 5.0, sample_spacing_m: 0.02}}\n"
        "runs:\n  - {shape: bump, speed_mps: 10.0, height_m: 0.05, length_m: 1.0, side: both}\n",
        "road_report_test.yaml");
    GenerateOptions options;
    options.output_dir = (*dir_ / "ref").string();
    options.jobs = 2;
    ASSERT_EQ(generate_reference_dataset(vehicle, sensors, scenarios, options).count(RunStatus::kDone), 3);
    std::vector<io::ReferenceFile> refs;
    for (const auto& run : scenarios.runs) refs.push_back(io::read_reference_file(reference_path(options.output_dir, run.id)));
    // The model as fitmodel writes it: the report's comfort section reads the file.
    FitModelRequest fit;
    fit.vehicle_path = kSource + "/configs/vehicle.yaml";
    fit.model_path = (*dir_ / "models" / "reduced.yaml").string();
    fit_model_files(fit);
    const reduced::ReducedModel model(io::read_reduced_model_file(fit.model_path).parameters);
    TuneOptions tune;
    tune.optimise = false;
    const estimation::TuningParameters tuning = tune_estimators(model, refs, sensors.parameters, 9.81, tune);
    EkfRunOptions run;
    for (const auto& r : refs) run.inputs.push_back(r.path);
    run.output_dir = (*dir_ / "results" / "random").string();
    run.estimators = {"imu", "imu+deflection"};
    run.smoother = "rts";
    run.model_hash = "mh";
    run.tuning_hash = "th";
    run.jobs = 2;
    ASSERT_EQ(run_estimators(model, tuning, run).failed(), 0);
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* RoadReportTest::dir_ = nullptr;

TEST_F(RoadReportTest, ReferenceFilesKeepTheRoad) {
  const io::ReferenceFile c = io::read_reference_file((*dir_ / "ref" / "iso8608_C_v15.0_s3.h5").string());
  EXPECT_EQ(c.scenario.road, vehicle::RoadKind::kIso8608);
  EXPECT_EQ(c.scenario.road_class, "C");
  EXPECT_EQ(c.scenario.road_seed, 3u);
  EXPECT_EQ(c.scenario.road_fade_in, 5.0);
  EXPECT_FALSE(c.scenario.symmetric());
  EXPECT_NE(c.scenario.road_spec.find("coherence=ammon"), std::string::npos) << c.scenario.road_spec;
  const io::ReferenceFile bump =
      io::read_reference_file((*dir_ / "ref" / "bump_v10.0_h0.05_l1.00_both.h5").string());
  EXPECT_EQ(bump.scenario.road, vehicle::RoadKind::kHalfSine);
  EXPECT_EQ(bump.scenario.road_spec, "");
}

TEST_F(RoadReportTest, ScoresEveryFilterAndSmootherOnTheRandomRoadsOnly) {
  ReferenceSet refs((*dir_ / "ref").string());
  const auto scores = score_road_runs(estimate_files_in((*dir_ / "results" / "random").string()), refs, {});
  ASSERT_EQ(scores.size(), 2u * 4u);  // 2 random runs x (2 filters + 2 smoothers); not the bump
  for (const RoadRunScore& s : scores) {
    SCOPED_TRACE(s.id + " " + s.estimator);
    EXPECT_EQ(s.scenario.road, vehicle::RoadKind::kIso8608);
    EXPECT_GT(s.contact_rmse, 0.0);
    EXPECT_GT(s.contact_nrmse, 0.0);
    // The band, if any, lies inside the road's band at 15 m/s.
    if (s.band_hi > 0.0) {
      EXPECT_GE(s.band_lo, 0.011 * 15.0);
      EXPECT_LE(s.band_hi, 2.83 * 15.0);
      EXPECT_LT(s.band_lo, s.band_hi);
    }
    EXPECT_GE(s.target_share, 0.0);
    EXPECT_LE(s.target_share, 1.0);
    // The truth's own fit finds the class the road was generated with.
    EXPECT_EQ(std::string(1, s.true_class), s.scenario.road_class);
    EXPECT_FALSE(s.frequency.empty());
  }
  // The smoother of each filter is scored on the same file, with a lower contact-height RMSE.
  for (const RoadRunScore& s : scores) {
    if (s.estimator != "imu+deflection") continue;
    const RoadRunScore* smoothed = nullptr;
    for (const RoadRunScore& t : scores)
      if (t.id == s.id && t.estimator == "imu+deflection+rts") smoothed = &t;
    ASSERT_NE(smoothed, nullptr);
    EXPECT_EQ(smoothed->path, s.path);
    EXPECT_LT(smoothed->contact_rmse, s.contact_rmse) << s.id;
  }
}

TEST_F(RoadReportTest, EvaluateGroupsByRoadAndClass) {
  ReferenceSet refs((*dir_ / "ref").string());
  const auto runs = evaluate_estimates(estimate_files_in((*dir_ / "results" / "random").string()), refs, {});
  ASSERT_EQ(runs.size(), 3u * 4u);
  std::vector<std::string> classes, roads;
  for (const GroupRow& row : group_runs(runs, "class"))
    if (row.estimator == "imu") classes.push_back(row.group);
  for (const GroupRow& row : group_runs(runs, "road"))
    if (row.estimator == "imu") roads.push_back(row.group);
  std::sort(classes.begin(), classes.end());
  std::sort(roads.begin(), roads.end());
  EXPECT_EQ(classes, (std::vector<std::string>{"-", "B", "C"}));
  EXPECT_EQ(roads, (std::vector<std::string>{"half_sine", "iso8608"}));
}

TEST_F(RoadReportTest, SectionTablesAndMissingRuns) {
  Report report;
  const ReportSection section =
      random_road_section(*dir_ / "results" / "random", (*dir_ / "ref").string(), &report, nullptr);
  ASSERT_TRUE(section.present()) << section.missing;
  std::vector<std::string> keys;
  for (const ReportTable& t : section.tables) keys.push_back(t.key);
  for (const char* key : {"random_roads_by_class", "random_roads_by_speed", "random_roads_spectra",
                          "random_roads_confusion_imu", "random_roads_confusion_imu+deflection+rts"}) {
    EXPECT_NE(std::find(keys.begin(), keys.end(), key), keys.end()) << key;
  }
  // The bump run has no random road: it is not expected in this section, so nothing is missing.
  EXPECT_NE(section.markdown.find("0 filter runs without an estimate"), std::string::npos) << section.markdown;
  EXPECT_TRUE(report.missing.empty());
  // The JSON keys hold no '.': the speed group 15.0 is "15_0".
  for (const ReportTable& t : section.tables) EXPECT_EQ(t.json.find("\"15.0\""), std::string::npos) << t.key;
  // A removed estimate is listed.
  const fs::path removed = *dir_ / "results" / "random" / "imu" / "iso8608_B_v15.0_s3.h5";
  const fs::path kept = *dir_ / "removed.h5";
  fs::rename(removed, kept);
  Report after;
  const ReportSection again =
      random_road_section(*dir_ / "results" / "random", (*dir_ / "ref").string(), &after, nullptr);
  fs::rename(kept, removed);
  ASSERT_EQ(after.missing.count((*dir_ / "results" / "random" / "imu").string()), 1u);
  EXPECT_EQ(after.missing.at((*dir_ / "results" / "random" / "imu").string()),
            std::vector<std::string>{"iso8608_B_v15.0_s3"});
  // A missing results folder or reference folder: the section is "not run", never an error.
  EXPECT_FALSE(random_road_section(*dir_ / "nothing", (*dir_ / "ref").string(), nullptr, nullptr).present());
  EXPECT_FALSE(random_road_section(*dir_ / "results" / "random", (*dir_ / "noref").string(), nullptr, nullptr).present());
}

/// Every file under `dir` (relative path -> bytes).
std::map<std::string, std::string> files_under(const fs::path& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.is_regular_file()) {
      std::ifstream in(e.path(), std::ios::binary);
      out[fs::relative(e.path(), dir).string()] = std::string(std::istreambuf_iterator<char>(in), {});
    }
  return out;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

TEST_F(RoadReportTest, ScoreFilesKeepTheRoadAndComfortMetricsSoTheEstimatesCanGo) {
  const fs::path random = *dir_ / "results" / "random";
  const std::string ref_dir = (*dir_ / "ref").string();
  const std::string model_path = (*dir_ / "models" / "reduced.yaml").string();
  const std::string seats_vehicle = kSource + "/configs/vehicle_endstops.yaml";
  ReportOptions o;
  o.results_dir = (*dir_ / "results").string();
  o.reference_dir = ref_dir;
  o.random_reference_dir = ref_dir;
  o.tangential_reference_dir = (*dir_ / "none").string();
  o.paper_path = kSource + "/configs/paper_tables.yaml";
  o.model_path = model_path;
  o.comfort_vehicle = kSource + "/configs/vehicle.yaml";
  o.comfort_random_vehicle = seats_vehicle;
  o.jobs = 2;
  std::ostringstream log;
  auto report_files = [&](const std::string& name) {
    log.str("");
    Report r = build_report(o, &log);
    r.timing.clear();
    const fs::path out = *dir_ / name;
    write_report(r, out.string());
    auto files = files_under(out);
    fs::remove_all(out);
    return files;
  };
  const auto from_estimates = report_files("out_estimates");
  ASSERT_NE(from_estimates.at("report.md").find("Comfort and IRI, the random roads"), std::string::npos)
      << "the comfort section did not run: " << from_estimates.at("report.md");

  // What the report computes from the estimate files, for the bit-for-bit comparison below.
  const reduced::ReducedModel model(io::read_reduced_model_file(model_path).parameters);
  const io::LoadedVehicle vehicle = io::load_vehicle(seats_vehicle);
  ComfortScoring comfort;
  comfort.model = &model;
  comfort.options.seats = vehicle.parameters.seats;
  comfort.options.vehicle_name = vehicle.parameters.name;
  comfort.options.gravity = vehicle.parameters.gravity;
  comfort.fingerprint = comfort_settings_fingerprint(model_path, seats_vehicle, comfort.options.iri_spacing);
  ReferenceSet refs(ref_dir);
  EvaluateOptions eo;
  eo.jobs = 2;
  const fs::path backup = *dir_ / "random_backup";
  fs::copy(random, backup, fs::copy_options::recursive);
  const std::string kept = "iso8608_C_v15.0_s3.h5";
  std::map<std::string, std::vector<RoadRunScore>> roads;
  std::map<std::string, std::vector<ComfortRun>> comforts;
  for (const char* estimator : {"imu", "imu+deflection"}) {
    const std::string folder = (random / estimator).string();
    std::vector<std::string> paths;
    for (const auto& f : estimate_files_of(folder)) paths.push_back(folder + "/" + f.name);
    roads[folder] = score_road_runs(paths, refs, eo);
    ComfortOptions c = comfort.options;
    c.estimate_files = paths;
    c.reference_dir = ref_dir;
    comforts[folder] = evaluate_comfort(model, c);
    ASSERT_EQ(roads[folder].size(), 4u) << "two random roads, filter and smoother; the bump run has none";
    ASSERT_EQ(comforts[folder].size(), 6u) << "three runs, filter and smoother";
    // Scored, then every estimate file but one removed.
    const FolderScores s = score_folder(folder, refs, eo, &comfort);
    io::write_file_atomically(scores_path(folder), scores_text(s, refs));
    for (const auto& f : s.files)
      if (f.name != kept) fs::remove(fs::path(folder) / f.name);
  }
  // Read back without the estimates: the same numbers, bit for bit, in the same order.
  for (const auto& [folder, expected] : roads) {
    const auto stored = stored_road_scores(folder, refs);
    ASSERT_TRUE(stored) << folder;
    ASSERT_EQ(stored->size(), expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) {
      const RoadRunScore& a = (*stored)[k];
      const RoadRunScore& b = expected[k];
      EXPECT_EQ(a.id, b.id);
      EXPECT_EQ(a.estimator, b.estimator);
      EXPECT_EQ(a.path, b.path);
      EXPECT_EQ(a.scenario.road_class, b.scenario.road_class);
      EXPECT_EQ(a.true_class, b.true_class);
      EXPECT_EQ(a.estimated_class, b.estimated_class);
      for (auto [x, y] : {std::pair{a.contact_rmse, b.contact_rmse}, {a.contact_nrmse, b.contact_nrmse},
                          {a.band_lo, b.band_lo}, {a.band_hi, b.band_hi}, {a.band_nrmse, b.band_nrmse},
                          {a.target_share, b.target_share}, {a.target_nrmse, b.target_nrmse},
                          {a.true_gd_n0, b.true_gd_n0}, {a.estimated_gd_n0, b.estimated_gd_n0}})
        EXPECT_TRUE(same_bits(x, y)) << a.id << " " << a.estimator << ": " << x << " vs " << y;
      for (int m = 0; m < kMetricCount; ++m) {
        EXPECT_TRUE(same_bits(a.errors.rmse[m], b.errors.rmse[m]));
        EXPECT_TRUE(same_bits(a.errors.max_abs[m], b.errors.max_abs[m]));
      }
      ASSERT_EQ(a.frequency.size(), b.frequency.size());
      EXPECT_GT(a.frequency.size(), 10u);
      for (std::size_t j = 0; j < a.frequency.size(); ++j) {
        EXPECT_TRUE(same_bits(a.frequency[j], b.frequency[j]));
        EXPECT_TRUE(same_bits(a.psd_true[j], b.psd_true[j]));
        EXPECT_TRUE(same_bits(a.psd_estimate[j], b.psd_estimate[j]));
        EXPECT_TRUE(same_bits(a.coherence[j], b.coherence[j]));
      }
    }
  }
  for (const auto& [folder, expected] : comforts) {
    const auto stored = stored_comfort(folder, refs, comfort.fingerprint);
    ASSERT_TRUE(stored) << folder;
    ASSERT_EQ(stored->size(), expected.size());
    for (std::size_t k = 0; k < expected.size(); ++k) {
      const ComfortRun& a = (*stored)[k];
      const ComfortRun& b = expected[k];
      EXPECT_EQ(a.id, b.id);
      EXPECT_EQ(a.estimator, b.estimator);
      EXPECT_EQ(a.path, b.path);
      EXPECT_EQ(a.seats, b.seats);
      EXPECT_EQ(a.scenario.id, b.scenario.id);
      ASSERT_TRUE(a.has_truth && b.has_truth);
      ASSERT_EQ(a.truth.size(), b.truth.size());
      for (std::size_t j = 0; j < a.seats.size(); ++j)
        for (auto [x, y] : {std::pair{a.truth[j].a_wz, b.truth[j].a_wz}, {a.truth[j].vdv_z, b.truth[j].vdv_z},
                            {a.truth[j].mtvv_z, b.truth[j].mtvv_z}, {a.truth[j].a_v, b.truth[j].a_v},
                            {a.estimate[j].a_wz, b.estimate[j].a_wz}, {a.estimate[j].vdv_z, b.estimate[j].vdv_z},
                            {a.estimate[j].mtvv_z, b.estimate[j].mtvv_z}, {a.estimate[j].a_v, b.estimate[j].a_v}})
          EXPECT_TRUE(same_bits(x, y)) << a.id << " " << a.estimator << " seat " << a.seats[j];
      for (int side = 0; side < 2; ++side) {
        EXPECT_TRUE(same_bits(a.iri_truth[side], b.iri_truth[side]));
        EXPECT_TRUE(same_bits(a.iri_estimate[side], b.iri_estimate[side]));
      }
    }
  }
  // The whole report (random-road and comfort sections, every CSV) is the same without the estimates.
  const auto from_scores = report_files("out_scores");
  // ... and it read no estimate file (the kept ones are in the score files too).
  EXPECT_NE(log.str().find("random roads: 0 estimate files in " + random.string() + " scored, 2 folders"),
            std::string::npos) << log.str();
  EXPECT_NE(log.str().find("comfort: 0 estimate files in " + random.string() + " evaluated"), std::string::npos)
      << log.str();
  EXPECT_EQ(from_scores.size(), from_estimates.size());
  for (const auto& [name, text] : from_estimates) EXPECT_EQ(from_scores.at(name), text) << name;

  const std::string folder = (random / "imu").string();
  // Other comfort settings (another seats' vehicle file): not in the score file, and not computable
  // with the estimates gone: an error naming the score file and what to do.
  const std::string other = comfort_settings_fingerprint(model_path, kSource + "/configs/vehicle.yaml", 0.025);
  EXPECT_NE(other, comfort.fingerprint);
  try {
    stored_comfort(folder, refs, other);
    ADD_FAILURE() << "comfort of other settings taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(scores_path(folder) + ": 2 of the 3 estimate files it lists are gone"),
              std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("evaluate score --comfort-vehicle"), std::string::npos) << e.what();
  }
  // A malformed road line (a bin cut off) is refused, naming the file and line.
  std::ifstream in(scores_path(folder));
  const std::string text(std::istreambuf_iterator<char>(in), {});
  std::string cut = text;
  const std::size_t road = cut.find("\nroad\t") + 1;
  cut.erase(cut.rfind('\t', cut.find('\n', road)), cut.find('\n', road) - cut.rfind('\t', cut.find('\n', road)));
  io::write_file_atomically(scores_path(folder), cut);
  try {
    stored_road_scores(folder, refs);
    ADD_FAILURE() << "a road line without its last bin accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(scores_path(folder) + ":"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bins has"), std::string::npos) << e.what();
  }
  // A version-2 file (no road or comfort lines): with its estimates partly gone, an error; with
  // them all there, the estimates are scored (nullopt).
  std::string v2;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line == "version\t3") line = "version\t2";
    if (line.rfind("road\t", 0) == 0 || line.rfind("comfort", 0) == 0) continue;
    v2 += line + "\n";
  }
  io::write_file_atomically(scores_path(folder), v2);
  EXPECT_THROW(stored_road_scores(folder, refs), std::invalid_argument);
  fs::remove_all(random);
  fs::rename(backup, random);
  io::write_file_atomically(scores_path(folder), v2);
  EXPECT_FALSE(stored_road_scores(folder, refs)) << "the copies have other times: the score file is stale";
  fs::remove(scores_path(folder));
  // The reference's header is get()'s.
  const std::string id = refs.ids().front();
  ReferenceSet fresh(ref_dir);
  EXPECT_EQ(fresh.header(id).fingerprint, refs.get(id).fingerprint);
  EXPECT_EQ(fresh.header(id).scenario.id, refs.get(id).scenario.id);
  EXPECT_EQ(fresh.header(id).path, refs.get(id).path);
}

}  // namespace
}  // namespace ridesense::pipeline
