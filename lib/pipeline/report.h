// The whole report of a results folder: every table of the paper that has its inputs, ours
// beside the paper's with the ratio (paper section 5; SPEC section 9). Written by `evaluate`.
//
// Results layout read (what scripts/reproduce.sh and the sweep scripts write; docs/evaluate.md):
//   <results>/openloop/<id>.h5                         Table 6   (fitmodel openloop)
//   <results>/observability/ranks.csv                  Tables 8-9 (observability)
//   <results>/baseline/<estimator>/<id>.h5             Tables 10-11, and the baseline column of 14-16
//   <results>/perturbation/<set>/<estimator>/<id>.h5   Tables 12-13 (relative RMSE, runs of all sets pooled)
//   <results>/noise/imu-<s>/<estimator>/<id>.h5        Tables 14-15 (s = 0.5, 0.25)
//   <results>/noise/deflection-<s>/imu+deflection/     Table 16
//   <results>/tuning/<label>/<estimator>/<id>.h5       tuning sensitivity (Figs. 16-18)
// A table whose inputs are missing is listed as "not run" (with the folder it looked for), never
// filled with anything else.
//
// Outputs (write_report): report.md, report.json (tables keyed like paper/tables.yaml, e.g.
// "table10_rmse_symmetric": {"estimator1": {"pitch": [mean, std, max]}}, plus "timing" and
// "runs"), tables/<table key>.csv, and runs/<table key>.csv (per-run errors).
#pragma once

#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

namespace ridesense::pipeline {

struct ReportOptions {
  std::string results_dir = "results";
  std::string reference_dir = "data/reference";
  std::string paper_path = "configs/paper_tables.yaml";
  /// Optional file of "<stage> <seconds>" lines (scripts/reproduce.sh writes it); copied into
  /// the report's timing block, which also gets the report's own time as "evaluate".
  std::string timing_path;
};

/// One table of the report.
struct ReportTable {
  std::string key;         ///< the paper/tables.yaml key, e.g. "table10_rmse_symmetric"
  std::string title;       ///< e.g. "Table 10: RMSE, symmetric runs"
  bool present = false;    ///< inputs found and evaluated
  std::string missing;     ///< why not, when !present
  std::string markdown;    ///< ours beside the paper's
  std::string json;        ///< the value of `key` in report.json (a JSON object)
  std::string csv;         ///< the table as CSV
  std::string runs_csv;    ///< per-run errors behind the table ("" if none)
};

struct Report {
  std::vector<ReportTable> tables;
  std::vector<std::pair<std::string, double>> timing;  ///< stage, wall seconds
  std::map<std::string, std::size_t> runs;             ///< evaluated runs per input folder
  /// Per estimator folder (<folder>/<estimator>): the reference runs without an estimate file
  /// there (the filter failed on them, or they were not run). They are not in any mean.
  std::map<std::string, std::vector<std::string>> missing;
  std::string markdown() const;
  std::string json() const;
};

/// Builds every table from the layout above. Throws std::invalid_argument / io::Hdf5Error for
/// inputs that exist but are wrong (e.g. an estimate of another dataset), naming the file.
Report build_report(const ReportOptions& options, std::ostream* log = nullptr);

/// Checks that every table of `report_json` (the text of report.json) is keyed like the paper's
/// tables: every map key of a table exists in the paper under the same path and vice versa
/// (except the paper's "note" entries), and each value has the paper's shape (the same count of
/// numbers, or a text). Returns one line per problem; empty means valid.
std::vector<std::string> check_report_keys(const std::string& report_json, const std::string& paper_path);

/// Writes report.md, report.json, tables/*.csv and runs/*.csv into `output_dir` (each file
/// temp + rename).
void write_report(const Report& report, const std::string& output_dir);

}  // namespace ridesense::pipeline
