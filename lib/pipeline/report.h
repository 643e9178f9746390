// The whole report of a results folder: every table of the paper that has its inputs, ours
// beside the paper's with the ratio (paper section 5; SPEC section 9). Written by `evaluate`.
//
// Results layout read (what scripts/reproduce.sh and the sweep scripts write; docs/evaluate.md):
//   <results>/openloop/<id>.h5                         Table 6   (fitmodel openloop)
//   <results>/observability/ranks.csv                  Tables 8-9 (observability)
//   <results>/baseline/<estimator>/<id>.h5             Tables 10-11, the baseline column of 14-16,
//                                                      and the consistency table (full files: NIS, NEES)
//   <results>/perturbation/p<k>/<estimator>/<id>.h5    Tables 12-13 (relative RMSE, runs of p1-p5
//                                                      pooled); the other sets (p6-p25) pooled apart
//   <results>/noise/imu-<s>/<estimator>/<id>.h5        Tables 14-15 (s = 0.5, 0.25)
//   <results>/noise/deflection-<s>/imu+deflection/     Table 16
//   <results>/tuning/<label>/<estimator>/<id>.h5       tuning sensitivity (Figs. 16-18)
//   <results>/tangential/baseline/<estimator>/         Tables 10-11 on the tangential-force reference
//   <results>/random/<estimator>/<id>.h5              the random-road section (pipeline/road_report.h)
//   <results>/paper_estimator/{baseline,perturbation,noise,tangential/baseline}/
//                                                      the same for the paper-faithful estimator
// A table whose inputs are missing is listed as "not run" (with the folder it looked for), never
// filled with anything else.
//
// Outputs (write_report): report.md, report.json (tables keyed like paper/tables.yaml, e.g.
// "table10_rmse_symmetric": {"estimator1": {"pitch": [mean, std, max]}}, the blocks
// "consistency", "perturbation_extra_sets", "tangential_reference" and "paper_estimator" (which
// holds the same table keys again), plus "not_run", "runs", "missing", "missing_total" and
// "timing"; docs/evaluate.md), tables/[<block>/]<table key>.csv, and runs/[<block>/]<table
// key>.csv (per-run errors).
#pragma once

#include <map>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "evaluation/table.h"

namespace ridesense::pipeline {

struct ReportOptions {
  std::string results_dir = "results";
  std::string reference_dir = "data/reference";
  std::string paper_path = "configs/paper_tables.yaml";
  /// The tangential-force reference (scenarios/paper.yaml with configs/vehicle_tangential.yaml),
  /// for Tables 10-11 of <results>/tangential/baseline and
  /// <results>/paper_estimator/tangential/baseline. A missing folder makes them "not run"...
  std::string tangential_reference_dir = "data/reference_tangential";
  /// ... unless it was asked for by name (evaluate --tangential-reference): then it is an error.
  bool tangential_reference_required = false;
  /// The random-road reference (scenarios/random.yaml), for the section "random_roads" of
  /// <results>/random (pipeline/road_report.h); either missing: the section is "not run".
  std::string random_reference_dir = "data/random";
  /// The section "comfort" (pipeline/comfort_eval.h): ISO 2631-1 comfort at the seats and the
  /// IRI of <results>/baseline (seats of comfort_vehicle) and <results>/random (seats of
  /// comfort_random_vehicle), the estimates' accelerations from model_path; a missing model or
  /// vehicle file makes it "not run".
  std::string model_path = "models/reduced.yaml";
  std::string comfort_vehicle = "configs/vehicle.yaml";
  std::string comfort_random_vehicle = "configs/vehicle_endstops.yaml";
  /// Optional file of "<stage> <seconds>" lines (scripts/reproduce.sh writes it); copied into
  /// the report's timing block, which also gets the report's own time as "evaluate".
  std::string timing_path;
  /// Files read and scored in parallel (threads; >= 1). Every output but the timing block is the
  /// same for every value (the errors too: the first bad file in the report's order).
  int jobs = 1;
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

/// A block of report.json holding tables of its own ("paper_estimator", "tangential_reference",
/// "perturbation_extra_sets"); in report.md a section of its own.
struct ReportSection {
  std::string key;       ///< its key in report.json
  std::string title;     ///< its heading in report.md
  std::string missing;   ///< why not, when the whole block was not run ("" when present)
  std::string markdown;  ///< text under the heading, before the tables
  /// members of its report.json object besides the tables, e.g. "sets" (none: empty)
  std::vector<std::pair<std::string, evaluation::JsonValue>> members;
  std::vector<ReportTable> tables;
  std::vector<ReportSection> sections;  ///< blocks inside this one
  bool present() const { return missing.empty(); }
};

struct Report {
  std::vector<ReportTable> tables;      ///< the default estimator's (report.json's top-level keys)
  std::vector<ReportSection> sections;  ///< after the tables: perturbation_extra_sets,
                                        ///< tangential_reference, paper_estimator
  std::vector<std::pair<std::string, double>> timing;  ///< stage, wall seconds
  std::map<std::string, std::size_t> runs;             ///< evaluated runs per input folder
  /// Per estimator folder (<folder>/<estimator>): the reference runs without an estimate file
  /// there (the filter failed on them, or they were not run). They are not in any mean.
  /// Includes every estimator a folder should hold (both in baseline, perturbation and IMU-noise
  /// folders, estimator 2 in deflection-noise folders) and the perturbed sets p<k> missing below
  /// the highest one present.
  std::map<std::string, std::vector<std::string>> missing;
  /// Why, per folder of `missing` and scenario id, where the logs tell (ekf-run's "FAILED
  /// <estimator> <id>: <reason>" lines, or the last line of a sweep job that wrote no folder):
  /// <root>/ekf_run_stdout.txt (baseline), <root>/tangential/ekf_run_stdout.txt and
  /// <root>/sweeps/<name>/logs/<n>.log (job n of jobs.txt, whose --out names the folder), for
  /// root = <results> and <results>/paper_estimator.
  std::map<std::string, std::map<std::string, std::string>> missing_reason;
  /// Runs that have an estimate, in the means, on which the filter restarted (divergence
  /// recovery, FilterVariant::restart_on_failure): per <folder>/<estimator>, scenario id -> what
  /// ekf-run's "RESTARTED <estimator> <id>: <what>" line says, from the same logs.
  std::map<std::string, std::map<std::string, std::string>> restarted;
  std::size_t missing_total() const;
  std::string markdown() const;
  std::string json() const;
};

/// Builds every table from the layout above. Throws std::invalid_argument / io::Hdf5Error for
/// inputs that exist but are wrong (e.g. an estimate of another dataset), naming the file.
Report build_report(const ReportOptions& options, std::ostream* log = nullptr);

/// Checks that every table of `report_json` (the text of report.json) is keyed like the paper's
/// tables: every map key of a table exists in the paper under the same path and vice versa
/// (except the paper's "note" entries), and each value has the paper's shape (the same count of
/// numbers, or a text). The tables inside the blocks "paper_estimator", "tangential_reference"
/// and "perturbation_extra_sets" (at any depth) are checked against the paper's table of the
/// same key; a "consistency" block must have the keys and numbers written by build_report; an
/// unknown key inside a block is a problem. Returns one line per problem; empty means valid.
std::vector<std::string> check_report_keys(const std::string& report_json, const std::string& paper_path);

/// Writes report.md, report.json, tables/*.csv and runs/*.csv into `output_dir` (each file
/// temp + rename).
void write_report(const Report& report, const std::string& output_dir);

}  // namespace ridesense::pipeline
