// ekf-run: one or both estimators over a reference file or a folder of them, in parallel,
// writing estimate files and the per-run errors; the group means beside the paper's Tables
// 10-11 (symmetric: side = both; asymmetric: left, right).
#pragma once

#include <string>
#include <vector>

#include "io/paper_tables.h"
#include "pipeline/estimation.h"
#include "pipeline/evaluate.h"
#include "pipeline/tables.h"

namespace ridesense::pipeline {

struct EkfRunOptions {
  std::vector<std::string> inputs;     ///< reference files
  std::string output_dir;              ///< results/<estimator>/<scenario>.h5
  std::vector<std::string> estimators; ///< "imu", "imu+deflection"
  MeasurementNoiseScale noise;
  TuningOverrides overrides;           ///< tuning-sensitivity sweep (applied to every estimator)
  int jobs = 1;
  bool write_files = true;
  bool states_only = false;            ///< estimate files without variance and innovations
  /// Reuse an existing complete estimate file whose provenance (reference fingerprint, model and
  /// tuning hashes, overrides, noise scales) equals this run's: its errors are read back instead
  /// of re-running the filter. A rerun after a crash only does what is missing.
  bool skip_existing = true;
  bool show_progress = false;
  std::string model_hash, tuning_hash;
  /// "none" or "rts" (estimation::smoother_names()): with "rts", every run is also smoothed
  /// (estimation/smoother.h); its errors are those of estimator smoothed_estimator(estimator,
  /// "rts") and its estimate file holds /smoothed/state (and /smoothed/variance). An existing
  /// file without smoothed states is then not reused.
  std::string smoother = "none";
};

struct EstimatorRun {
  std::string id, estimator, path;
  bool symmetric = true;
  bool ok = false;
  bool skipped = false;  ///< an existing estimate file was reused (skip_existing)
  std::string error;
  RunErrors errors;
  double wall_time = 0;  ///< [s] of the filter alone (0 when skipped)
  double duration = 0;   ///< [s] of simulated time filtered (0 when skipped)
  bool smoothed = false;        ///< smoothed_errors hold the smoother's (options.smoother != "none")
  RunErrors smoothed_errors;
  double smoother_wall_time = 0;  ///< [s] of the smoother's pass alone (0 when skipped)
  /// Restarts of the filter on this run (FilterOutput::restart_time; read back from a reused
  /// file), the first one's time [s] and the failure it recovered from.
  std::size_t restarts = 0;
  double first_restart_time = 0;
  std::string first_restart_error;
};

struct EkfRunSummary {
  std::vector<EstimatorRun> runs;
  std::string smoother = "none";  ///< options.smoother
  double wall_time = 0;
  int failed() const;
  int skipped() const;
  /// Simulated seconds filtered / filter wall seconds over the runs actually filtered (0 if none).
  double real_time_factor() const;
  /// Smoother wall seconds / filter wall seconds over the runs actually filtered and smoothed (0
  /// if none).
  double smoother_time_ratio() const;
};

/// Reference files given as files or folders (folders: every *.h5, sorted).
std::vector<std::string> expand_inputs(const std::vector<std::string>& paths);

/// What run_estimators reads of a reference file: the root attributes, the configs (gravity, the
/// sensor rate), the truth tables of the 30 states of eq. 53 (/truth/{time, z, z_dot,
/// strut_length, strut_rate, contact_height, contact_rate}, and z_ddot, loaded_radius that come
/// with them) and the sensors; not the forces, wheel, planar and energy tables.
io::ReferenceParts estimator_reference_parts();

/// The gravity of each run is read from the vehicle config stored in its reference file. The
/// overrides of options are applied to `tuning` first. Before any filtering, every input is
/// checked to be a complete reference file (io::Hdf5Error naming the file and the reason) and,
/// with write_files, every <output_dir>/<estimator>/ is created and probed (std::runtime_error):
/// a bad input or an unwritable output is one error up front, not a failed run per file
/// (docs/bad_inputs.md, G3). Runs that fail later (the filter stopping, a damaged table) are
/// failed runs in the summary.
EkfRunSummary run_estimators(const reduced::ReducedModel& model,
                             const estimation::TuningParameters& tuning,
                             const EkfRunOptions& options, std::ostream* progress = nullptr);

/// The errors of the runs that finished, per estimator and group ("symmetric", "asymmetric"), as
/// group_runs(..., "symmetry") gives them for estimate files (RMSE only; no z_CG, no max abs);
/// the smoothed runs as estimator smoothed_estimator(estimator, options.smoother).
std::vector<GroupRow> group_summary(const EkfRunSummary& summary);

/// Looks up every entry of Tables 10-11 that format_tables_10_11 prints: a malformed one is an
/// io::ConfigError now, before the work (docs/bad_inputs.md, G5); an absent one prints as "-".
void check_paper_tables_10_11(const io::PaperTables& paper);

/// Tables 10-11 (pipeline/tables.h, rmse_table(), as in report.md) of group_summary(summary),
/// each with its title, and after each, where `rows` hold smoothed runs, smoother_table().
std::string format_tables_10_11(const EkfRunSummary& summary, const io::PaperTables& paper);

/// Ours only, beside Table 10 or 11 (the paper has no smoother): for each estimator (imu,
/// imu+deflection) with a row of smoothed_estimator(estimator, smoother) and spec.group in
/// `rows`, the RMSE of the paper table's variables, the filter's mean beside the smoother's mean
/// / std / max and their ratio. No rows if `rows` hold no smoothed run. Key spec.key + "_" +
/// smoother.
evaluation::Table smoother_table(const GroupTableSpec& spec, const std::vector<GroupRow>& rows,
                                 const std::string& smoother, const io::PaperTables& paper);

}  // namespace ridesense::pipeline
