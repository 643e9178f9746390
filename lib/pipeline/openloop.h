// Open-loop validation of the reduced model against the reference dataset (paper Table 6,
// Fig. 7; SPEC section 6): the reduced model driven by the true road input of every reference
// run, its RMSE and max abs error of z_CG, roll, pitch, dl (mean over corners) and r_l (mean
// over corners), and their mean, sample std and max over the runs.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "evaluation/metrics.h"
#include "reduced/reduced_model.h"

namespace ridesense::pipeline {

/// The five signals of Table 6, in order.
inline constexpr std::array<const char*, 5> kTable6Signals = {
    "centre_of_gravity", "roll", "pitch", "suspension_deflection", "loaded_radius"};

struct OpenLoopRun {
  std::string id;
  std::string path;
  std::array<double, 5> rmse{};     ///< per signal (kTable6Signals order) [m, rad, rad, m, m]
  std::array<double, 5> max_abs{};  ///< per signal
};

struct Table6 {
  std::vector<OpenLoopRun> runs;
  std::array<evaluation::Aggregate, 5> rmse, max_abs;  ///< over the runs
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

/// Loads the paper's tables and looks up every Table 6 entry format_table6 prints: a malformed
/// file or entry is an io::ConfigError now, before the work (G5).
void check_paper_table6(const std::string& paper_tables_path);

/// Table 6 as Markdown, ours beside the paper's (from configs/paper_tables.yaml) with the ratio.
std::string format_table6(const Table6& table, const std::string& paper_tables_path);

/// Writes table6.md, table6.csv, table6.json and runs.csv into the output folder (temp + rename).
void write_table6(const Table6& table, const std::string& paper_tables_path,
                  const std::string& output_dir);

}  // namespace ridesense::pipeline
