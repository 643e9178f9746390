#include "pipeline/report.h"

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <algorithm>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "fileio/text_file.h"
#include "io/paper_tables.h"
#include "estimation/smoother.h"
#include "io/config_loader.h"
#include "io/reduced_model_file.h"
#include "pipeline/comfort_eval.h"
#include "pipeline/consistency.h"
#include "pipeline/ekf_run.h"
#include "pipeline/evaluate.h"
#include "pipeline/parallel_for.h"
#include "pipeline/road_report.h"
#include "pipeline/run_scores.h"
#include "pipeline/tables.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;

using evaluation::format_number;
using evaluation::JsonValue;

/// A present table of the report: its key, title and three renderings.
ReportTable rendered(const evaluation::Table& table, std::string runs_csv = "", std::string note = "") {
  ReportTable t;
  t.key = table.key();
  t.title = table.title();
  t.present = true;
  t.markdown = note + table.markdown();
  t.csv = table.csv();
  t.json = table.json();
  t.runs_csv = std::move(runs_csv);
  return t;
}

ReportTable missing_table(std::string key, std::string title, std::string why) {
  ReportTable t;
  t.key = std::move(key);
  t.title = std::move(title);
  t.missing = std::move(why);
  return t;
}

// ---- Table 6 -------------------------------------------------------------------------------

ReportTable openloop_report_table(const ReportOptions& o, const io::PaperTables& paper,
                                  std::map<std::string, std::size_t>* counts) {
  const std::string key = kTable6Key;
  const std::string title = "Table 6: reduced model against the reference, open loop (all runs)";
  const fs::path dir = fs::path(o.results_dir) / "openloop";
  std::vector<std::string> files;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".h5") files.push_back(e.path().string());
  if (files.empty()) return missing_table(key, title, "not run: no open-loop files in " + dir.string());
  std::sort(files.begin(), files.end());
  EvaluateOptions eo;
  eo.jobs = o.jobs;
  // In chunks, each against a reference set of its own released after it: the truth of a few
  // runs is held at a time (0.6 MB a 5 s run), not that of all 72 (the report's own set serves
  // the other tables, which read only the root attributes where score files stand for the
  // estimates). The same runs in the same order; the error thrown is the first bad file's, as in
  // one call.
  std::vector<EvaluatedRun> runs;
  const std::size_t chunk = 4 * static_cast<std::size_t>(std::max(o.jobs, 1));
  for (std::size_t k = 0; k < files.size(); k += chunk) {
    ReferenceSet chunk_refs(o.reference_dir);
    const std::vector<std::string> part(files.begin() + static_cast<std::ptrdiff_t>(k),
                                        files.begin() + static_cast<std::ptrdiff_t>(std::min(files.size(), k + chunk)));
    for (auto& r : evaluate_openloop(part, chunk_refs, eo)) runs.push_back(std::move(r));
  }
  (*counts)[dir.string()] = runs.size();
  return rendered(table6(group_runs(runs, "all").at(0), paper), runs_csv(runs));
}

// ---- Tables 8-9 ----------------------------------------------------------------------------

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::vector<ReportTable> tables8_9(const ReportOptions& o, const io::PaperTables& paper) {
  const fs::path path = fs::path(o.results_dir) / "observability" / "ranks.csv";
  const char* keys[] = {"table8_observability_rank", "table9_observability_rank"};
  const char* titles[] = {"Table 8: observability rank without constraint measurements (required 30)",
                          "Table 9: observability rank with constraint measurements (required 30)"};
  std::ifstream in(path);
  if (!in)
    return {missing_table(keys[0], titles[0], "not run: no " + path.string()),
            missing_table(keys[1], titles[1], "not run: no " + path.string())};
  std::string line;
  std::getline(in, line);
  const auto header = split_csv_line(line);
  auto column = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw std::invalid_argument(path.string() + ": no column '" + name + "' in its header");
  };
  const std::size_t c_set = column("set"), c_key = column("paper_key"), c_min = column("min"), c_max = column("max");
  std::array<std::vector<RankRow>, 2> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const auto cells = split_csv_line(line);
    if (cells.size() != header.size())
      throw std::invalid_argument(path.string() + ":" + std::to_string(line_no) + ": " +
                                  std::to_string(cells.size()) + " cells, header has " +
                                  std::to_string(header.size()));
    const std::string& pkey = cells[c_key];
    int t = -1;
    if (pkey.rfind(keys[0], 0) == 0) t = 0;
    if (pkey.rfind(keys[1], 0) == 0) t = 1;
    if (t < 0) continue;  // the estimators' own sets: not in the paper's tables
    const std::string ours = cells[c_min] == cells[c_max] ? cells[c_min] : cells[c_min] + "-" + cells[c_max];
    const std::string their = paper.text(pkey).value_or("-");
    rows[t].push_back({cells[c_set], ours, their});
  }
  return {rendered(rank_table(keys[0], titles[0], rows[0])), rendered(rank_table(keys[1], titles[1], rows[1]))};
}

// ---- Tables 10-13 --------------------------------------------------------------------------

/// Tables 10-13 with the per-run errors behind them.
ReportTable rmse_report_table(const GroupTableSpec& spec, const std::vector<EvaluatedRun>& runs,
                              const std::vector<GroupRow>& rows, const std::vector<GroupRow>* nominal,
                              const io::PaperTables& paper, bool relative) {
  return rendered(rmse_table(spec, rows, nominal, paper), runs_csv(runs, relative));
}

/// Tables 10-11 (absolute RMSE of unperturbed runs): rmse_report_table, and in its Markdown, for
/// each smoother whose states the estimate files hold (ekf-run --smoother), ours only: the
/// smoother's rows beside the filters' (smoother_table). The JSON and CSV stay the paper's table.
ReportTable table_10_11(const GroupTableSpec& spec, const std::vector<EvaluatedRun>& runs,
                        const std::vector<GroupRow>& rows, const io::PaperTables& paper) {
  ReportTable t = rmse_report_table(spec, runs, rows, nullptr, paper, false);
  for (const std::string& smoother : estimation::smoother_names()) {
    if (smoother == "none") continue;
    const evaluation::Table s = smoother_table(spec, rows, smoother, paper);
    if (s.rows() > 0) t.markdown += "\n" + titled_markdown(s);
  }
  return t;
}

/// Records in report->missing the reference runs of `refs` without an estimate file in
/// <dir>/<estimator> for each of `estimators` (those already evaluated are in `runs`).
void record_missing(const fs::path& dir, const std::vector<std::string>& estimators, const std::vector<EvaluatedRun>& runs,
                    const ReferenceSet& refs, Report* report) {
  const std::vector<std::string> ids = refs.ids();
  for (const auto& estimator : estimators) {
    std::vector<std::string> got;
    for (const auto& r : runs)
      if (r.estimator == estimator) got.push_back(r.id);
    std::sort(got.begin(), got.end());
    std::vector<std::string> missing;
    std::set_difference(ids.begin(), ids.end(), got.begin(), got.end(), std::back_inserter(missing));
    if (!missing.empty()) report->missing[(dir / estimator).string()] = missing;
  }
}

/// The estimate files under <dir>/<estimator>/ evaluated. A folder that does not exist gives no
/// runs and records nothing (its table is "not run"). For a folder that exists, the reference
/// runs without an estimate are recorded (record_missing) for every estimator of `expected`,
/// every <estimator>/ sub-folder present (ekf-run makes them before it filters, so a folder whose
/// every run failed is counted) and every estimator with files.
std::vector<EvaluatedRun> evaluate_folder(const fs::path& dir, ReferenceSet& refs, int jobs, Report* report,
                                          std::ostream* log, const std::vector<std::string>& expected = {}) {
  if (!fs::is_directory(dir)) return {};
  std::vector<std::string> estimators = expected;
  auto add = [&](const std::string& e) {
    if (std::find(estimators.begin(), estimators.end(), e) == estimators.end()) estimators.push_back(e);
  };
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory()) add(e.path().filename().string());
  std::vector<EvaluatedRun> runs;
  bool has_files = false;
  for (const auto& e : estimators) {
    const fs::path sub = dir / e;
    if (!fs::is_directory(sub)) continue;
    for (const auto& f : fs::directory_iterator(sub))
      if (f.path().extension() == ".h5") has_files = true;
    if (scored_file_count(sub.string()) > 0) has_files = true;  // a sweep run with --scores-only
  }
  if (has_files) {
    // From each estimator folder's score file where it is current, else its estimates (the same
    // runs either way: pipeline/run_scores.h).
    runs = evaluate_estimator_folders(dir.string(), refs, jobs);
    report->runs[dir.string()] = runs.size();
    if (log) *log << "evaluate: " << dir.string() << ": " << runs.size() << " estimate files\n";
  }
  for (const auto& r : runs) add(r.estimator);
  record_missing(dir, estimators, runs, refs, report);
  return runs;
}

bool contains_id(const std::vector<std::string>& sorted_ids, const std::string& id) {
  return std::binary_search(sorted_ids.begin(), sorted_ids.end(), id);
}

/// Runs without an estimate recorded for the folders under `dir` (report->missing).
std::size_t missing_under(const Report& report, const fs::path& dir) {
  const std::string prefix = dir.string() + "/";
  std::size_t n = 0;
  for (const auto& [folder, ids] : report.missing)
    if (folder.compare(0, prefix.size(), prefix) == 0) n += ids.size();
  return n;
}

// ---- Tables 14-16 --------------------------------------------------------------------------

// ---- tuning sensitivity --------------------------------------------------------------------

ReportTable tuning_report_table(const ReportOptions& o, ReferenceSet& refs, Report* counts, std::ostream* log) {
  const std::string key = kTuningKey;
  const std::string title = "Tuning sensitivity (paper section 5.3, Figs. 16-18): mean RMSE per setting";
  const fs::path dir = fs::path(o.results_dir) / "tuning";
  if (!fs::is_directory(dir)) return missing_table(key, title, "not run: no " + dir.string());
  std::vector<fs::path> settings;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory()) settings.push_back(e.path());
  // "<entry>-<value>": by entry, then numerically by value.
  auto split = [](const fs::path& p) {
    const std::string name = p.filename().string();
    std::size_t cut = name.find('-');
    while (cut != std::string::npos) {
      char* end = nullptr;
      const double v = std::strtod(name.c_str() + cut + 1, &end);
      if (end && *end == '\0') return std::make_pair(name.substr(0, cut), v);
      cut = name.find('-', cut + 1);
    }
    return std::make_pair(name, 0.0);
  };
  std::sort(settings.begin(), settings.end(), [&](const fs::path& a, const fs::path& b) { return split(a) < split(b); });
  std::vector<std::pair<std::string, std::vector<GroupRow>>> rows;
  for (const auto& s : settings) {
    const auto runs = evaluate_folder(s, refs, o.jobs, counts, log);
    if (!runs.empty()) rows.emplace_back(s.filename().string(), group_runs(runs, "symmetry"));
  }
  if (rows.empty()) return missing_table(key, title, "not run: no estimate files under " + dir.string());
  return rendered(tuning_table(rows, title));
}

std::vector<std::pair<std::string, double>> read_timing(const std::string& path) {
  std::vector<std::pair<std::string, double>> out;
  if (path.empty()) return out;
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read the timing file");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string name;
    double seconds = 0;
    if (!(ss >> name >> seconds) || !std::isfinite(seconds) || seconds < 0)
      throw std::invalid_argument(path + ":" + std::to_string(n) + ": expected '<stage> <seconds>', got '" + line + "'");
    // Stages are the keys of report.json's timing block; "evaluate" is the report's own.
    const bool repeated = std::any_of(out.begin(), out.end(), [&](const auto& stage) { return stage.first == name; });
    if (repeated || name == "evaluate")
      throw std::invalid_argument(path + ":" + std::to_string(n) + ": stage '" + name + "' " +
                                  (repeated ? "given twice" : "is the report's own (its time is added as evaluate)"));
    out.emplace_back(name, seconds);
  }
  return out;
}

// ---- comfort ------------------------------------------------------------------------------

/// ISO 2631-1 comfort and IRI of the baseline (paper matrix, by symmetry) and of the random
/// roads (by class, IRI on B-D), each a table when its estimates, reference and vehicle exist.
ReportSection comfort_section(const ReportOptions& o, std::ostream* log) {
  ReportSection section;
  section.key = "comfort";
  section.title = "Comfort (ISO 2631-1, driver's seat) and road roughness (IRI): the estimates against the truth";
  if (!fs::is_regular_file(o.model_path)) {
    section.missing = "not run: no reduced model " + o.model_path;
    return section;
  }
  const reduced::ReducedModel model(io::read_reduced_model_file(o.model_path).parameters);
  const fs::path results(o.results_dir);
  struct Part {
    std::string key, what;
    fs::path estimates;
    std::string reference, vehicle, group_by, iri_classes;
  };
  const Part parts[] = {
      {"comfort_paper_matrix", "the paper's matrix", results / "baseline", o.reference_dir, o.comfort_vehicle, "symmetry", ""},
      {"comfort_random_roads", "the random roads (IRI on classes B-D)", results / "random", o.random_reference_dir,
       o.comfort_random_vehicle, "class", "BCD"}};
  std::string notes;
  for (const Part& p : parts) {
    if (!fs::is_directory(p.estimates) || !fs::is_directory(p.reference) || !fs::is_regular_file(p.vehicle)) {
      notes += "- " + p.what + ": not run (needs " + p.estimates.string() + ", " + p.reference + " and " + p.vehicle + ")\n";
      continue;
    }
    const io::LoadedVehicle vehicle = io::load_vehicle(p.vehicle);
    ComfortOptions c;
    c.reference_dir = p.reference;
    c.seats = vehicle.parameters.seats;
    c.vehicle_name = vehicle.parameters.name;
    c.gravity = vehicle.parameters.gravity;
    c.jobs = o.jobs;
    if (c.seats.empty()) {
      notes += "- " + p.what + ": not run (" + p.vehicle + " has no seats)\n";
      continue;
    }
    // Each estimator folder's runs from its score file where it holds them for these settings
    // (evaluate score --comfort-vehicle, pipeline/run_scores.h), else from its estimate files: the
    // same numbers in the same order.
    const std::string settings = comfort_settings_fingerprint(o.model_path, p.vehicle, c.iri_spacing);
    const std::vector<EstimateGroup> folders = estimate_groups(p.estimates.string());
    if (folders.empty()) estimate_files_in(p.estimates.string());  // its error: no estimate files
    std::vector<std::vector<ComfortRun>> part_runs(folders.size());
    std::map<std::string, std::size_t> part_of_file;  // the files evaluated here (one call: the truth once)
    {
      ReferenceSet headers(p.reference);
      for (std::size_t k = 0; k < folders.size(); ++k) {
        std::optional<std::vector<ComfortRun>> stored;
        if (!folders[k].folder.empty()) stored = stored_comfort(folders[k].folder, headers, settings);
        if (stored) {
          part_runs[k] = std::move(*stored);
          continue;
        }
        for (const std::string& f : folders[k].files) c.estimate_files.push_back(f), part_of_file[f] = k;
      }
    }
    const std::size_t computed = c.estimate_files.size();
    if (computed)
      for (ComfortRun& r : evaluate_comfort(model, c)) part_runs[part_of_file.at(r.path)].push_back(std::move(r));
    std::vector<ComfortRun> runs;
    for (auto& part : part_runs)
      for (ComfortRun& r : part) runs.push_back(std::move(r));
    if (log) *log << "comfort: " << computed << " estimate files in " << p.estimates.string() << " evaluated\n";
    evaluation::Table groups = comfort_group_table(runs, p.group_by, p.iri_classes);
    ReportTable t = rendered(groups, comfort_run_table(runs).csv());
    t.key = p.key;
    t.title = "Comfort and IRI, " + p.what + ", " + p.estimates.string();
    section.tables.push_back(std::move(t));
  }
  if (section.tables.empty()) section.missing = "not run: " + (notes.empty() ? std::string("no inputs") : notes);
  section.markdown = "Mean and worst |relative error| of the estimate against the truth at the first seat of the "
                     "vehicle file (the driver): vertical a_w, VDV and MTVV (Wk), and the IRI of both tracks "
                     "(docs/comfort.md; targets: a_w 5 %, VDV 10 %, IRI 10 % on classes B-D).\n\n" + notes;
  return section;
}

// ---- consistency ---------------------------------------------------------------------------

/// The consistency table of the full estimate files among `runs`, or of the statistics their
/// score files kept (those written with --states-only have no /innovation and are skipped): mean NIS (and NEES) per run against its
/// chi-square 95 % band and the issue's [d/2, 2 d], per estimator and symmetric / asymmetric / all.
ReportTable consistency_report_table(const std::vector<EvaluatedRun>& runs, const fs::path& dir, int jobs) {
  const std::string title = "Consistency: mean NIS and NEES per run against the chi-square 95 % band";
  std::vector<std::optional<RunConsistency>> read(runs.size());
  parallel_for_each(runs.size(), jobs, [&](std::size_t k) {
    // The innovations are the filter's: not again for its smoothed states. From the score file
    // where it has them (the estimates may be deleted: --remove-estimates), else from the file.
    if (runs[k].consistency_known)
      read[k] = runs[k].consistency;
    else if (runs[k].smoother.empty())
      read[k] = read_run_consistency(runs[k].path);
  });
  std::vector<ConsistencyRun> stats;
  for (std::size_t k = 0; k < runs.size(); ++k)
    if (read[k]) stats.push_back({runs[k].id, runs[k].estimator, group_label(runs[k], "symmetry"), *read[k]});
  if (stats.empty())
    return missing_table(kConsistencyKey, title,
                         "not run: no full estimate files (with /innovation; not --states-only) under " + dir.string());
  const std::string note =
      "Per run: the mean NIS over its K measurement updates (expected value d = m, its measurement rows) and, where "
      "the file has it, the mean NEES of the 30-state error (d = 30); their ratio to d; and the two-sided chi-square "
      "95 % band of the mean, [chi2_0.025(K d) / K, chi2_0.975(K d) / K] (the band columns: the widest among the "
      "runs, as a ratio to d). NIS_s: the same over the physical sensors' rows alone (accelerometer, gyroscope and, for "
      "estimator 2, the strut lengths: m_s rows, their block of S), without the pseudo-measurements (z_CG, constraint "
      "and contact-height dummies), whose R is a weight and not the variance of a noise (docs/estimator.md, "
      "\"Consistency\"). Target (issue 11): the mean within [d/2, 2 d] on at least 90 % of the runs of each "
      "estimator. Files written with --states-only hold no innovations and are not in this table.\n\n";
  return rendered(pipeline::consistency_table(summarise_consistency(stats), title + ", " + dir.string()),
                  consistency_runs_table(stats).csv(), note);
}

// ---- one estimator variant: Tables 10-16, the consistency table, the extra perturbed sets ----

/// The index k of a perturbed set folder "p<k>", or 0 for another name.
int perturbed_set_index(const std::string& name) {
  if (name.size() < 2 || name[0] != 'p' || name[1] == '0') return 0;
  for (std::size_t i = 1; i < name.size(); ++i)
    if (!std::isdigit(static_cast<unsigned char>(name[i]))) return 0;
  return std::atoi(name.c_str() + 1);
}

/// The paper's perturbation tables pool its 5 sets; the others (p6-p25) are pooled apart.
constexpr int kPaperPerturbedSets = 5;
const std::vector<std::string> kBothEstimators = {"imu", "imu+deflection"};

/// "p6-p25" for the consecutive sets p6, p7, ..., p25, else the names joined by ", ".
std::string set_range(const std::vector<fs::path>& sets) {
  if (sets.empty()) return "";
  const int first = perturbed_set_index(sets.front().filename().string());
  bool consecutive = first > 0 && sets.size() > 1;
  for (std::size_t i = 0; i < sets.size() && consecutive; ++i)
    consecutive = perturbed_set_index(sets[i].filename().string()) == first + static_cast<int>(i);
  if (consecutive) return sets.front().filename().string() + "-" + sets.back().filename().string();
  std::string out;
  for (const auto& s : sets) out += (out.empty() ? "" : ", ") + s.filename().string();
  return out;
}

/// Tables 12-13 over the runs of `sets` (relative RMSE, pooled), beside the unperturbed model's.
std::vector<ReportTable> perturbation_tables(const std::vector<EvaluatedRun>& perturbed, const std::vector<GroupRow>& nominal_rows,
                                             const std::string& pooled, const std::string& why_missing,
                                             const io::PaperTables& paper) {
  const GroupTableSpec t12{"table12_rmse_perturbed_symmetric",
                           "Table 12: RMSE relative to the steady state, perturbed models, symmetric runs (" + pooled + ")", "symmetric"};
  const GroupTableSpec t13{"table13_rmse_perturbed_asymmetric",
                           "Table 13: RMSE relative to the steady state, perturbed models, asymmetric runs (" + pooled + ")", "asymmetric"};
  const auto rows = group_runs(perturbed, "symmetry", true);
  std::vector<ReportTable> out;
  for (const auto& spec : {t12, t13})
    out.push_back(perturbed.empty() ? missing_table(spec.key, spec.title, why_missing)
                                    : rmse_report_table(spec, perturbed, rows, &nominal_rows, paper, true));
  return out;
}

struct VariantTables {
  std::vector<ReportTable> tables;  ///< 10, 11, 12, 13, 14, 15, 16, consistency
  ReportSection extra_sets;         ///< Tables 12-13 over the sets beyond the paper's 5
};

VariantTables variant_tables(const fs::path& root, ReferenceSet& refs, const io::PaperTables& paper, int jobs,
                             Report* report, std::ostream* log) {
  VariantTables v;
  // Tables 10-11: baseline, absolute RMSE.
  const fs::path bdir = root / "baseline";
  const auto baseline = evaluate_folder(bdir, refs, jobs, report, log, kBothEstimators);
  const std::vector<GroupRow> baseline_rows = group_runs(baseline, "symmetry");
  for (const auto& spec : {kTable10, kTable11})
    v.tables.push_back(baseline.empty() ? missing_table(spec.key, spec.title, "not run: no estimate files under " + bdir.string())
                                        : table_10_11(spec, baseline, baseline_rows, paper));

  // Tables 12-13: perturbed models, relative RMSE, the paper's 5 sets pooled; beside it the
  // unperturbed model's relative RMSE. The further sets are pooled apart (v.extra_sets).
  std::vector<EvaluatedRun> paper_sets_runs, extra_runs;
  std::vector<fs::path> extra_sets;
  const fs::path pdir = root / "perturbation";
  if (fs::is_directory(pdir)) {
    std::vector<fs::path> sets;
    for (const auto& e : fs::directory_iterator(pdir))
      if (e.is_directory()) sets.push_back(e.path());
    // p<k> in the order of k, other names after them (a fixed order: the pooled means are sums).
    auto order = [](const fs::path& p) {
      const int k = perturbed_set_index(p.filename().string());
      return std::make_pair(k > 0 ? k : std::numeric_limits<int>::max(), p.filename().string());
    };
    auto by_order = [&](const fs::path& a, const fs::path& b) { return order(a) < order(b); };
    std::sort(sets.begin(), sets.end(), by_order);
    int highest = 0;
    for (const auto& s : sets) highest = std::max(highest, perturbed_set_index(s.filename().string()));
    // A set p<k> below the highest one (or below p5) without a folder (its fit failed, its job did
    // not run): every run of it is without an estimate.
    if (highest > 0)
      for (int k = 1; k <= std::max(highest, kPaperPerturbedSets); ++k) {
        const fs::path s = pdir / ("p" + std::to_string(k));
        if (fs::is_directory(s)) continue;
        record_missing(s, kBothEstimators, {}, refs, report);
        if (k > kPaperPerturbedSets) extra_sets.push_back(s);
      }
    for (const auto& s : sets) {
      auto runs = evaluate_folder(s, refs, jobs, report, log, kBothEstimators);
      const int k = perturbed_set_index(s.filename().string());
      const bool paper_set = k >= 1 && k <= kPaperPerturbedSets;
      if (!paper_set) extra_sets.push_back(s);
      auto& pool = paper_set ? paper_sets_runs : extra_runs;
      pool.insert(pool.end(), runs.begin(), runs.end());
    }
    std::sort(extra_sets.begin(), extra_sets.end(), by_order);
  }
  const auto nominal_rows = group_runs(baseline, "symmetry", true);
  for (auto& t : perturbation_tables(paper_sets_runs, nominal_rows, "sets p1-p5 pooled, as the paper",
                                     "not run: no estimate files under " + pdir.string() +
                                         (fs::is_directory(pdir) ? " in p1-p5" : ""),
                                     paper))
    v.tables.push_back(std::move(t));

  ReportSection& x = v.extra_sets;
  x.key = "perturbation_extra_sets";
  const std::string range = set_range(extra_sets);
  x.title = "Tables 12-13 over the perturbed sets beyond the paper's 5" +
            (extra_sets.empty() ? std::string() : " (" + std::to_string(extra_sets.size()) + " sets, " + range + ")") +
            ", pooled; not in the paper";
  if (extra_sets.empty()) {
    x.missing = "not run: no perturbed sets beyond p5 under " + pdir.string();
  } else {
    x.markdown = "Each set is a seeded draw of `mbsim perturb` (the same seed as p1-p5); the relative RMSE of all their "
                 "runs pooled, beside the paper's 5-set numbers.\n\n| set | estimate files | runs without an estimate |\n|---|---|---|\n";
    std::vector<evaluation::JsonValue> set_list;
    std::size_t total_missing = 0;
    for (std::size_t i = 0; i < extra_sets.size(); ++i) {
      const fs::path& s = extra_sets[i];
      const auto it = report->runs.find(s.string());
      const std::size_t files = it == report->runs.end() ? 0 : it->second;
      const std::size_t missing = missing_under(*report, s);
      total_missing += missing;
      x.markdown += "| " + s.filename().string() + " | " + std::to_string(files) + " | " + std::to_string(missing) + " |\n";
      evaluation::JsonObject set;
      set.set({"set"}, JsonValue::text(s.filename().string()));
      set.set({"estimates"}, JsonValue::count(files));
      set.set({"runs_without_estimate"}, JsonValue::count(missing));
      set_list.push_back(JsonValue::object(set));
    }
    x.markdown += "| all | | " + std::to_string(total_missing) + " |\n";
    x.members = {{"sets", JsonValue::array(set_list)}, {"runs_without_estimate", JsonValue::count(total_missing)}};
    x.tables = perturbation_tables(extra_runs, nominal_rows, range + " pooled", "not run: no estimate files in " + range, paper);
  }

  // Tables 14-16: noise sweeps, means of [baseline, 0.5, 0.25].
  const NoiseTableSpec noise_specs[] = {
      {"table14_estimator1_imu_noise", "Table 14: estimator 1, IMU noise scaled (mean RMSE)", "imu", "imu"},
      {"table15_estimator2_imu_noise", "Table 15: estimator 2, IMU noise scaled (mean RMSE)", "imu+deflection", "imu"},
      {"table16_estimator2_deflection_noise", "Table 16: estimator 2, deflection noise scaled (mean RMSE)", "imu+deflection", "deflection"}};
  std::map<std::string, std::vector<GroupRow>> noise_rows;
  for (const auto& spec : noise_specs) {
    std::vector<std::vector<GroupRow>> columns = {baseline_rows};
    std::vector<std::string> missing;
    for (const char* s : {"0.5", "0.25"}) {
      const fs::path dir = root / "noise" / (spec.kind + "-" + s);
      if (!noise_rows.count(dir.string())) {
        const std::vector<std::string> expected =
            spec.kind == "imu" ? kBothEstimators : std::vector<std::string>{"imu+deflection"};
        noise_rows[dir.string()] = group_runs(evaluate_folder(dir, refs, jobs, report, log, expected), "symmetry");
      }
      if (!find_group_row(noise_rows[dir.string()], spec.estimator, "symmetric")) missing.push_back(dir.string());
      columns.push_back(noise_rows[dir.string()]);
    }
    if (baseline.empty()) missing.push_back(bdir.string());
    if (!missing.empty()) {
      std::string why = "not run: no " + spec.estimator + " estimates under";
      for (const auto& m : missing) why += " " + m;
      v.tables.push_back(missing_table(spec.key, spec.title, why));
    } else {
      v.tables.push_back(rendered(noise_table(spec, columns, {"baseline", "0.5", "0.25"}, paper)));
    }
  }
  v.tables.push_back(consistency_report_table(baseline, bdir, jobs));
  return v;
}

/// Tables 10-11 (and the consistency table) of `dir` on the tangential-force reference.
ReportSection tangential_section(const fs::path& dir, ReferenceSet* refs, const std::string& reference_dir,
                                 const io::PaperTables& paper, int jobs, Report* report, std::ostream* log) {
  ReportSection s;
  s.key = "tangential_reference";
  s.title = "Tables 10-11 on the reference with tangential tyre forces (" + reference_dir + "), " + dir.string();
  if (!refs) {
    s.missing = "not run: no reference folder " + reference_dir +
                " (mbsim generate --vehicle configs/vehicle_tangential.yaml ... --out " + reference_dir + ")";
    return s;
  }
  const auto runs = evaluate_folder(dir, *refs, jobs, report, log, kBothEstimators);
  if (runs.empty()) {
    s.missing = "not run: no estimate files under " + dir.string();
    return s;
  }
  const auto rows = group_runs(runs, "symmetry");
  for (const auto& spec : {kTable10, kTable11}) s.tables.push_back(table_10_11(spec, runs, rows, paper));
  s.tables.push_back(consistency_report_table(runs, dir, jobs));
  return s;
}

// ---- why runs have no estimate ---------------------------------------------------------------

/// Reads ekf-run's "FAILED <estimator> <id>: <reason>" lines (stdout, or stderr with the prefix
/// "ekf-run: ") of `log` into report->missing_reason[<folder>/<estimator>][<id>], for the runs
/// that are missing there, and its "RESTARTED <estimator> <id>: <what>" lines into
/// report->restarted. Returns the last non-empty line of the log.
std::string read_failures(const fs::path& log, const fs::path& folder, Report* report) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    last = line;
    std::string_view v(line);
    if (v.rfind("ekf-run: ", 0) == 0) v.remove_prefix(9);
    const bool restart = v.rfind("RESTARTED ", 0) == 0;
    if (v.rfind("FAILED ", 0) != 0 && !restart) continue;
    v.remove_prefix(restart ? 10 : 7);
    const std::size_t space = v.find(' '), colon = v.find(": ");
    if (space == std::string_view::npos || colon == std::string_view::npos || colon < space) continue;
    const std::string key = (folder / std::string(v.substr(0, space))).string();
    const std::string id(v.substr(space + 1, colon - space - 1));
    if (restart) {
      report->restarted[key][id] = std::string(v.substr(colon + 2));
      continue;
    }
    const auto missing = report->missing.find(key);
    if (missing != report->missing.end() && contains_id(missing->second, id))
      report->missing_reason[key][id] = std::string(v.substr(colon + 2));
  }
  return last;
}

/// The value of the last `--out` in a job line of a sweep (the ekf-run of "fitmodel fit --out
/// ... && ekf-run ... --out ..."; printf %q quoting undone), or "".
std::string job_out(const std::string& job) {
  const std::size_t at = job.rfind(" --out ");
  if (at == std::string::npos) return "";
  std::string out;
  for (std::size_t i = at + 7; i < job.size() && job[i] != ' '; ++i) {
    if (job[i] == '\\' && i + 1 < job.size()) ++i;
    out += job[i];
  }
  return out;
}

/// The reasons of every log under `root` (see Report::missing_reason). A sweep job's --out names
/// a folder as the sweep was given it ("results/perturbation/p4"); its part from "<name>/" on is
/// taken under `root`, so that a copied results folder is read as well.
void read_failure_logs(const fs::path& root, Report* report) {
  read_failures(root / "ekf_run_stdout.txt", root / "baseline", report);
  read_failures(root / "tangential" / "ekf_run_stdout.txt", root / "tangential" / "baseline", report);
  const fs::path sweeps = root / "sweeps";
  if (!fs::is_directory(sweeps)) return;
  for (const auto& s : fs::directory_iterator(sweeps)) {
    const std::string name = s.path().filename().string();
    std::ifstream jobs(s.path() / "jobs.txt");
    std::string job;
    for (int n = 1; std::getline(jobs, job); ++n) {
      const std::string out = job_out(job);
      const std::size_t at = ("/" + out).rfind("/" + name + "/");
      if (out.empty() || at == std::string::npos) continue;
      const fs::path folder = root / out.substr(at);
      const fs::path log = s.path() / "logs" / (std::to_string(n) + ".log");
      const std::string last = read_failures(log, folder, report);
      // A job that left no folder (its fit failed): its last line says why, for every run.
      if (fs::is_directory(folder) || last.empty()) continue;
      for (auto& [key, ids] : report->missing)
        if (fs::path(key).parent_path() == folder)
          for (const auto& id : ids) report->missing_reason[key].emplace(id, "job " + std::to_string(n) + " of " +
                                                                                 (s.path() / "jobs.txt").string() +
                                                                                 " made no folder: " + last);
    }
  }
}

}  // namespace

std::size_t Report::missing_total() const {
  std::size_t n = 0;
  for (const auto& [folder, ids] : missing) n += ids.size();
  return n;
}

Report build_report(const ReportOptions& o, std::ostream* log) {
  const auto t0 = std::chrono::steady_clock::now();
  // A folder without results is a report of "not run" tables; no folder at all is a typo (G20).
  if (!fs::is_directory(o.results_dir))
    throw std::invalid_argument("--results: " + o.results_dir + ": not a folder");
  if (o.tangential_reference_required && !fs::is_directory(o.tangential_reference_dir))
    throw std::invalid_argument("--tangential-reference: " + o.tangential_reference_dir + ": not a folder of reference files");
  const io::PaperTables paper = io::PaperTables::load(o.paper_path);
  std::optional<ReferenceSet> refs_holder(std::in_place, o.reference_dir);
  Report report;
  report.timing = read_timing(o.timing_path);
  const fs::path results(o.results_dir);
  const fs::path vroot = results / "paper_estimator";
  // Each part's wall time on the log (not in the report: its timing block has the whole).
  auto timed = [&](const std::string& what, auto part) {
    const auto start = std::chrono::steady_clock::now();
    auto out = part();
    if (log)
      *log << "evaluate: " << what << ": "
           << format_number(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 2,
                            evaluation::Notation::kFixed)
           << " s\n";
    return out;
  };
  // Computed one reference set at a time, so that only one set's truth is held (about 0.6 MB per
  // 5 s run); put together in the report's order below.
  std::vector<ReportTable> standard_tables;
  ReportSection standard_extra_sets, variant_extra_sets, standard_tangential, variant_tangential;
  ReportSection variant;
  variant.key = "paper_estimator";
  variant.title = "The paper-faithful estimator (tuneq --variant paper), " + vroot.string();
  {
    ReferenceSet& refs = *refs_holder;
    standard_tables.push_back(timed("Table 6", [&] { return openloop_report_table(o, paper, &report.runs); }));
    for (auto& t : tables8_9(o, paper)) standard_tables.push_back(std::move(t));
    VariantTables standard = timed("Tables 10-16, " + results.string(),
                                   [&] { return variant_tables(results, refs, paper, o.jobs, &report, log); });
    for (auto& t : standard.tables) standard_tables.push_back(std::move(t));
    standard_extra_sets = std::move(standard.extra_sets);
    standard_tables.push_back(timed("tuning sensitivity", [&] { return tuning_report_table(o, refs, &report, log); }));
    if (!fs::is_directory(vroot)) {
      variant.missing = "not run: no " + vroot.string();
    } else {
      VariantTables v = timed("Tables 10-16, " + vroot.string(),
                              [&] { return variant_tables(vroot, refs, paper, o.jobs, &report, log); });
      variant.tables = std::move(v.tables);
      variant_extra_sets = std::move(v.extra_sets);
    }
    refs_holder.reset();
  }
  {
    std::optional<ReferenceSet> tangential_refs;
    if (fs::is_directory(o.tangential_reference_dir)) tangential_refs.emplace(o.tangential_reference_dir);
    ReferenceSet* t_refs = tangential_refs ? &*tangential_refs : nullptr;
    standard_tangential = timed("tangential reference", [&] {
      return tangential_section(results / "tangential" / "baseline", t_refs, o.tangential_reference_dir, paper, o.jobs,
                                &report, log);
    });
    if (variant.present())
      variant_tangential = timed("tangential reference, paper estimator", [&] {
        return tangential_section(vroot / "tangential" / "baseline", t_refs, o.tangential_reference_dir, paper, o.jobs,
                                  &report, log);
      });
  }
  ReportSection roads = timed("random roads", [&] {
    return random_road_section(results / "random", o.random_reference_dir, &report, log, o.jobs);
  });
  ReportSection comfort = timed("comfort", [&] { return comfort_section(o, log); });

  report.tables = std::move(standard_tables);
  report.sections.push_back(std::move(standard_extra_sets));
  report.sections.push_back(std::move(standard_tangential));
  report.sections.push_back(std::move(roads));
  report.sections.push_back(std::move(comfort));
  if (variant.present()) {
    variant.sections.push_back(std::move(variant_extra_sets));
    variant.sections.push_back(std::move(variant_tangential));
  }
  report.sections.push_back(std::move(variant));
  read_failure_logs(results, &report);
  read_failure_logs(vroot, &report);
  report.timing.emplace_back("evaluate", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return report;
}

namespace {

/// Why run `id` of folder `dir` has no estimate ("" if no log tells).
std::string reason_of(const Report& report, const std::string& dir, const std::string& id) {
  const auto folder = report.missing_reason.find(dir);
  if (folder == report.missing_reason.end()) return "";
  const auto it = folder->second.find(id);
  return it == folder->second.end() ? "" : it->second;
}

void table_markdown(const ReportTable& t, const std::string& heading, std::string* out) {
  *out += heading + " " + t.title + "\n\n";
  *out += t.present ? t.markdown : "(" + t.missing + ")\n";
  *out += "\n";
}

void section_markdown(const ReportSection& s, const std::string& heading, std::string* out) {
  *out += heading + " " + s.title + "\n\n";
  if (!s.present()) {
    *out += "(" + s.missing + ")\n\n";
    return;
  }
  if (!s.markdown.empty()) *out += s.markdown + "\n";
  for (const auto& t : s.tables) table_markdown(t, heading + "#", out);
  for (const auto& sub : s.sections) section_markdown(sub, heading + "#", out);
}

/// The object of a block holding `tables`, `sections` and its own `members`: each present table,
/// the members, each present section (an object, one member per line), and "not_run" (the
/// others, with why).
evaluation::JsonObject block_json(const std::vector<ReportTable>& tables, const std::vector<ReportSection>& sections,
                                  const std::vector<std::pair<std::string, JsonValue>>& members) {
  evaluation::JsonObject block, not_run;
  for (const auto& t : tables) {
    if (t.present)
      block.set({t.key}, JsonValue::rendered(t.json), "report.json");
    else
      not_run.set({t.key}, JsonValue::text(t.missing), "report.json");
  }
  for (const auto& [key, value] : members) block.set({key}, value, "report.json");
  for (const auto& s : sections) {
    if (!s.present()) {
      not_run.set({s.key}, JsonValue::text(s.missing), "report.json");
      continue;
    }
    block.set({s.key}, JsonValue::object(block_json(s.tables, s.sections, s.members)), "report.json");
  }
  block.set({"not_run"}, JsonValue::object(not_run), "report.json");
  block.expand();
  return block;
}

void section_files(const std::vector<ReportTable>& tables, const std::vector<ReportSection>& sections, const fs::path& out,
                   const fs::path& sub) {
  for (const auto& t : tables) {
    if (!t.present) continue;
    fs::create_directories(out / "tables" / sub);
    io::write_file_atomically((out / "tables" / sub / (t.key + ".csv")).string(), t.csv);
    if (t.runs_csv.empty()) continue;
    fs::create_directories(out / "runs" / sub);
    io::write_file_atomically((out / "runs" / sub / (t.key + ".csv")).string(), t.runs_csv);
  }
  for (const auto& s : sections)
    if (s.present()) section_files(s.tables, s.sections, out, sub / s.key);
}

}  // namespace

std::string Report::markdown() const {
  std::string out = "# ridesense: the paper's tables, ours beside theirs\n\n"
                    "Ours: this repository's pipeline on the shipped defaults; paper: ISA Transactions 172 (2026) 83-104. "
                    "RMSE in m and rad; deflection, contact height and loaded radius are the mean of the four corners' RMSE; "
                    "ratio = ours / paper.\n\n";
  for (const auto& t : tables) table_markdown(t, "##", &out);
  for (const auto& s : sections) section_markdown(s, "##", &out);
  out += "## Runs without an estimate (the filter stopped on them, or they were not run; not in any mean)\n\n";
  if (missing.empty()) {
    out += "None: every folder read holds an estimate of every reference run.\n\n";
  } else {
    // The table escapes the '|' an error message may hold ("max |P|").
    evaluation::Table t("missing", "Runs without an estimate",
                        {{"folder", ""}, {"runs", ""}, {"scenario ids (why, where the logs tell)", ""}});
    for (const auto& [dir, ids] : missing) {
      std::string list;
      for (std::size_t i = 0; i < ids.size(); ++i) {
        list += (i ? ", " : "") + ids[i];
        if (const std::string why = reason_of(*this, dir, ids[i]); !why.empty()) list += " (" + why + ")";
      }
      t.add_row({evaluation::Cell::text(dir), evaluation::Cell::count(ids.size()), evaluation::Cell::text(list)});
    }
    out += std::to_string(missing_total()) + " in all.\n\n" + t.markdown() + "\n";
  }
  if (!restarted.empty()) {
    out += "## Runs on which the filter restarted (divergence recovery; estimated, in the means)\n\n";
    evaluation::Table t("restarted", "Runs on which the filter restarted",
                        {{"folder", ""}, {"runs", ""}, {"scenario ids (restarts)", ""}});
    std::size_t total = 0;
    for (const auto& [dir, ids] : restarted) {
      std::string list;
      for (const auto& [id, what] : ids) list += (list.empty() ? "" : ", ") + id + " (" + what + ")";
      t.add_row({evaluation::Cell::text(dir), evaluation::Cell::count(ids.size()), evaluation::Cell::text(list)});
      total += ids.size();
    }
    out += std::to_string(total) + " in all.\n\n" + t.markdown() + "\n";
  }
  if (!timing.empty()) {
    evaluation::Table t("timing", "Wall time of each stage", {{"stage", ""}, {"seconds", ""}});
    auto seconds = [](double s) { return evaluation::Cell::text(format_number(s, 1, evaluation::Notation::kFixed)); };
    double total = 0;
    for (const auto& [name, s] : timing) {
      t.add_row({evaluation::Cell::text(name), seconds(s)});
      total += s;
    }
    t.add_row({evaluation::Cell::text("total"), seconds(total)});
    out += "## Wall time of each stage\n\n" + t.markdown();
  }
  return out;
}

std::string Report::json() const {
  evaluation::JsonObject doc = block_json(tables, sections, {});
  std::vector<JsonValue> runs_list;
  for (const auto& [dir, n] : runs) {
    evaluation::JsonObject folder;
    folder.set({"folder"}, JsonValue::text(dir));
    folder.set({"estimates"}, JsonValue::count(n));
    runs_list.push_back(JsonValue::object(folder));
  }
  doc.set({"runs"}, JsonValue::array(runs_list));
  // A list, not a map keyed by folder: a folder name may hold a '.' (noise/imu-0.5), which a key
  // path of the checker cannot.
  std::vector<JsonValue> missing_list;
  for (const auto& [dir, ids] : missing) {
    std::vector<JsonValue> id_list, why;
    for (const auto& id : ids) {
      id_list.push_back(JsonValue::text(id));
      const std::string r = reason_of(*this, dir, id);
      why.push_back(r.empty() ? JsonValue::null() : JsonValue::text(r));
    }
    evaluation::JsonObject folder;
    folder.set({"folder"}, JsonValue::text(dir));
    folder.set({"count"}, JsonValue::count(ids.size()));
    folder.set({"runs"}, JsonValue::array(id_list));
    folder.set({"why"}, JsonValue::array(why));
    missing_list.push_back(JsonValue::object(folder));
  }
  doc.set({"missing"}, JsonValue::array(missing_list));
  doc.set({"missing_total"}, JsonValue::count(missing_total()));
  evaluation::JsonObject timing_block;
  for (const auto& [name, s] : timing) timing_block.set({name}, JsonValue::number(s), "report.json timing");
  doc.set({"timing"}, JsonValue::object(timing_block));
  return doc.render() + "\n";
}

namespace {

/// What a key path of a loaded document holds.
enum class Node { kAbsent, kMap, kSequence, kNumber, kText, kNull };

Node node_kind(const io::PaperTables& t, const std::string& path) {
  if (!t.has(path)) return Node::kAbsent;
  try {
    (void)t.keys(path);
    return Node::kMap;
  } catch (const std::exception&) {
  }
  try {
    (void)t.text(path);
    try {
      return t.number(path) ? Node::kNumber : Node::kText;
    } catch (const std::exception&) {
      return Node::kText;
    }
  } catch (const std::exception&) {
  }
  try {
    (void)t.numbers(path);
    return Node::kSequence;
  } catch (const std::exception&) {
  }
  return Node::kNull;  // or a sequence of something else than numbers
}

std::vector<std::string> keys_of(const io::PaperTables& t, const std::string& path) {
  return node_kind(t, path) == Node::kMap ? t.keys(path).value_or(std::vector<std::string>{}) : std::vector<std::string>{};
}

bool contains(const std::vector<std::string>& v, const std::string& s) { return std::find(v.begin(), v.end(), s) != v.end(); }

/// Our table at `ours` (a key path of the report) against the paper's at `theirs`.
void check_keys(const io::PaperTables& report, const io::PaperTables& paper, const std::string& ours,
                const std::string& theirs, std::vector<std::string>* problems) {
  const bool rmap = node_kind(report, ours) == Node::kMap, pmap = node_kind(paper, theirs) == Node::kMap;
  if (rmap || pmap) {
    if (!rmap || !pmap) {
      problems->push_back(ours + ": a map in " + (rmap ? std::string("ours") : std::string("the paper's")) + " only");
      return;
    }
    const auto rk = keys_of(report, ours), pk = keys_of(paper, theirs);
    for (const auto& k : rk) {
      if (!contains(pk, k))
        problems->push_back(ours + "." + k + ": not in the paper's tables");
      else
        check_keys(report, paper, ours + "." + k, theirs + "." + k, problems);
    }
    for (const auto& k : pk)
      if (k != "note" && k != "frame_note" && !contains(rk, k)) problems->push_back(ours + "." + k + ": missing in ours");
    return;
  }
  if (node_kind(paper, theirs) == Node::kText) {
    const Node r = node_kind(report, ours);
    if (r != Node::kText && r != Node::kNumber) problems->push_back(ours + ": the paper has a text, ours has not");
    return;
  }
  std::optional<std::vector<double>> their_numbers, our_numbers;
  try {
    their_numbers = paper.numbers(theirs);
    our_numbers = report.numbers(ours);
  } catch (const std::exception& e) {
    problems->push_back(ours + ": " + e.what());
    return;
  }
  if (!their_numbers || !our_numbers || their_numbers->size() != our_numbers->size())
    problems->push_back(ours + ": " + std::to_string(our_numbers ? our_numbers->size() : 0) + " numbers, the paper has " +
                        std::to_string(their_numbers ? their_numbers->size() : 0));
}

/// A "consistency" block as consistency_table writes it.
void check_consistency(const io::PaperTables& report, const std::string& path, std::vector<std::string>* problems) {
  static const std::vector<std::string> kSummary = {"runs",         "expected",  "fraction_within_factor_two",
                                                    "fraction_in_chi2_band", "ratio_median", "ratio_max",
                                                    "band_low_min", "band_high_max"};
  if (node_kind(report, path) != Node::kMap) {
    problems->push_back(path + ": not a map");
    return;
  }
  for (const auto& e : keys_of(report, path)) {
    const std::string ep = path + "." + e;
    if (e != "estimator1" && e != "estimator2") {
      problems->push_back(ep + ": not an estimator (estimator1, estimator2)");
      continue;
    }
    for (const auto& g : keys_of(report, ep)) {
      const std::string gp = ep + "." + g;
      if (g != "symmetric" && g != "asymmetric" && g != "all") {
        problems->push_back(gp + ": not a group (symmetric, asymmetric, all)");
        continue;
      }
      if (node_kind(report, gp + ".runs") != Node::kNumber) problems->push_back(gp + ".runs: not a number");
      for (const auto& k : keys_of(report, gp))
        if (k != "runs" && k != "nis" && k != "nees" && k != "nis_sensors")
          problems->push_back(gp + "." + k + ": unknown key");
      for (const char* stat : {"nis", "nees", "nis_sensors"}) {
        const std::string sp = gp + "." + stat;
        const Node n = node_kind(report, sp);
        // No NEES without truth; no sensor NIS in files written before it existed.
        if ((n == Node::kNull || n == Node::kAbsent) && std::string(stat) == "nis_sensors") continue;
        if (n == Node::kNull && std::string(stat) == "nees") continue;  // no NEES in these files
        if (n != Node::kMap) {
          problems->push_back(sp + ": not a map of the statistics");
          continue;
        }
        const auto have = keys_of(report, sp);
        for (const auto& k : have)
          if (!contains(kSummary, k)) problems->push_back(sp + "." + k + ": unknown key");
        for (const auto& k : kSummary) {
          const Node v = node_kind(report, sp + "." + k);
          if (v != Node::kNumber && !(k == "expected" && v == Node::kNull))
            problems->push_back(sp + "." + k + (v == Node::kAbsent ? ": missing" : ": not a number"));
        }
      }
    }
  }
}

const std::vector<std::string> kBlocks = {"paper_estimator", "tangential_reference", "perturbation_extra_sets"};

/// The tables and blocks of the map at `path` ("" for the root). Inside a block every key must
/// be a table, a block, "consistency", or one of its own members.
void check_members(const io::PaperTables& report, const io::PaperTables& paper, const std::string& path,
                   std::vector<std::string>* problems) {
  const std::string prefix = path.empty() ? "" : path + ".";
  for (const auto& key : keys_of(report, path)) {
    if (key.rfind("table", 0) == 0) {
      if (!paper.has(key))
        problems->push_back(prefix + key + ": not a table of the paper");
      else
        check_keys(report, paper, prefix + key, key, problems);
    } else if (key == kConsistencyKey) {
      check_consistency(report, prefix + key, problems);
    } else if (contains(kBlocks, key)) {
      if (node_kind(report, prefix + key) != Node::kMap)
        problems->push_back(prefix + key + ": not a map");
      else
        check_members(report, paper, prefix + key, problems);
    } else if (!path.empty() && key != "not_run" && key != "sets" && key != "runs_without_estimate") {
      problems->push_back(prefix + key + ": unknown key in the block " + path);
    }
  }
}

}  // namespace

std::vector<std::string> check_report_keys(const std::string& report_json, const std::string& paper_path) {
  const io::PaperTables paper = io::PaperTables::load(paper_path);
  const io::PaperTables report = io::PaperTables::load_from_string(report_json, "report.json");
  std::vector<std::string> problems;
  check_members(report, paper, "", &problems);
  return problems;
}

void write_report(const Report& report, const std::string& output_dir) {
  const fs::path out(output_dir);
  fs::create_directories(out / "tables");
  fs::create_directories(out / "runs");
  section_files(report.tables, report.sections, out, fs::path());
  io::write_file_atomically((out / "report.json").string(), report.json());
  io::write_file_atomically((out / "report.md").string(), report.markdown());
}

}  // namespace ridesense::pipeline
