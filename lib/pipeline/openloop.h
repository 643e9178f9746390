// Open-loop validation of the reduced model against the reference dataset (paper Table 6,
// Fig. 7; SPEC section 6): the reduced model driven by the true road input of every reference
// run, its RMSE and max abs error of z_CG, roll, pitch, dl (mean over corners) and r_l (mean
// over corners) by compare_runs (pipeline/evaluate.h, the same as `evaluate report`'s Table 6),
// and their mean, sample std and max over the runs.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "pipeline/evaluate.h"
#include "reduced/reduced_model.h"

namespace ridesense::pipeline {

/// Table 6 before rendering (pipeline/tables.h, table6()): the errors of every run and their
/// aggregate over all runs.
struct Table6 {
  std::vector<EvaluatedRun> runs;  ///< in file order; estimator "openloop", path the trajectory file
  GroupRow all;                    ///< group_runs(runs, "all"): mean / std / max over the runs
};

struct OpenLoopOptions {
  std::string data_dir;         ///< folder of reference files
  std::string output_dir;       ///< table6.{md,csv,json}, runs.csv, and trajectories
  bool write_trajectories = true;  ///< <output_dir>/<id>.h5 with /openloop/ tables (for plots)
  int jobs = 1;
};

/// Runs every reference file of the folder. Before any run: every file is checked to be a
/// complete reference file (io::Hdf5Error naming the file) and the output folder is created and
/// probed (std::runtime_error), so that a bad input leaves no output behind (docs/bad_inputs.md,
/// G4). A run that fails later rethrows its own exception (io::Hdf5Error for a damaged table).
/// std::invalid_argument for a missing or empty folder.
Table6 run_open_loop_validation(const reduced::ReducedModel& model, const OpenLoopOptions& options);

/// Loads the paper's tables and looks up every Table 6 entry table6() prints: a malformed file
/// or entry is an io::ConfigError now, before the work (G5).
void check_paper_table6(const std::string& paper_tables_path);

/// Table 6 as Markdown with its title, ours beside the paper's (configs/paper_tables.yaml) with
/// the ratio: the table of `evaluate report`'s report.md.
std::string format_table6(const Table6& table, const std::string& paper_tables_path);

/// Writes table6.md, table6.csv (as tables/table6_reduced_vs_reference.csv of evaluate report),
/// table6.json ({"table6_reduced_vs_reference": <as in report.json>, "runs": N}) and runs.csv
/// (the columns of runs/table6_reduced_vs_reference.csv, with all 17 digits) into the output
/// folder (temp + rename).
void write_table6(const Table6& table, const std::string& paper_tables_path,
                  const std::string& output_dir);

}  // namespace ridesense::pipeline
