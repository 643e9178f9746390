// evaluate: per-run errors of estimate (or open-loop) files against their reference runs, and
// their aggregation over groups of runs (paper section 5, Tables 6 and 10-16; SPEC section 9).
//
// Signals compared (units m and rad, 1 kHz grid of the reference truth; corner order FL FR RL RR):
//   centre_of_gravity      z_CG                                  (Table 6 only)
//   roll, pitch            phi, theta of the chassis (ISO 8855)
//   suspension_deflection  strut length dl_i, mean of the four corners' error
//   contact_point_height   z_r,i, mean of the four corners' error   (not in open-loop files)
//   loaded_radius          r_l,i = z_w,i - z_r,i, mean of the four corners' error
// Estimate and truth must have the same number of samples (the filter writes one state per
// reference sample); anything else is an error, never a silent truncation.
//
// Relative errors (Tables 12-13): each signal minus its own steady-state value, estimate and
// truth separately, before the error is taken. The steady state is the mean over the flat-road
// lead-in, the samples with t < scenario.obstacle_time (evaluation::samples_before).
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "evaluation/metrics.h"
#include "pipeline/consistency.h"
#include "pipeline/estimation.h"
#include "vehicle/scenario.h"

namespace ridesense::pipeline {

/// The evaluated quantities, in the order of the paper's tables.
enum class Metric : int {
  kCentreOfGravity = 0,
  kRoll,
  kPitch,
  kSuspensionDeflection,
  kContactPointHeight,
  kLoadedRadius,
};
inline constexpr int kMetricCount = 6;

/// The key of a metric in paper/tables.yaml ("pitch", "suspension_deflection", ...).
const char* metric_key(Metric m);
/// A table row label with its unit, e.g. "Pitch angle [rad]".
const char* metric_label(Metric m);
/// The metric of a key; throws std::invalid_argument listing the keys.
Metric metric_from_key(const std::string& key);

/// The compared signals of one run.
struct RideSignals {
  std::vector<double> time;  ///< [s]
  std::vector<double> z_cg, roll, pitch;  ///< [m], [rad], [rad]
  evaluation::CornerSignals deflection, contact_height, loaded_radius;  ///< [m]
  bool has_contact_height = true;
};

/// From the 30-entry states of eq. 53 (an estimate, or a truth built by truth_states(), or an
/// open-loop trajectory, whose contact heights are the road input and not compared). Requires
/// one time per state (InternalError otherwise).
RideSignals ride_signals(const std::vector<double>& time, const std::vector<reduced::StateVec>& states);
/// From a reference file's truth tables.
RideSignals reference_signals(const io::ReferenceFile& ref);

/// One value per metric; NaN where the metric does not apply (contact height of an open-loop run).
using MetricValues = std::array<double, kMetricCount>;

struct RunComparison {
  MetricValues rmse{};
  MetricValues max_abs{};
};

/// Errors of `estimate` against `truth` (same lengths, else std::invalid_argument naming both).
/// With `relative_window`, relative RMSE over it (max_abs then also of the relative signals).
RunComparison compare_runs(const RideSignals& estimate, const RideSignals& truth,
                           const evaluation::SteadyStateWindow* relative_window = nullptr);

/// One evaluated run.
struct EvaluatedRun {
  std::string id;         ///< scenario id
  std::string estimator;  ///< "imu", "imu+deflection", or "openloop"
  std::string path;       ///< the estimate (or open-loop) file
  /// "" for the filter's states; else the smoother whose states of `path` were evaluated (the
  /// estimator is then smoothed_estimator(filter's estimator, smoother)).
  std::string smoother;
  vehicle::Scenario scenario;
  RunComparison errors;    ///< of the signals as they are (Tables 6, 10-11, 14-16)
  RunComparison relative;  ///< relative to the steady state (Tables 12-13)
  const RunComparison& get(bool relative_errors) const { return relative_errors ? relative : errors; }
  /// The filter's consistency statistics of `path` (pipeline/consistency.h), when they are known
  /// without reading the file: `consistency_known` is set by score_folder and by a score file of
  /// version 2 (pipeline/run_scores.h), and then `consistency` is what read_run_consistency(path)
  /// returns (nullopt for a smoothed run and for a file without /innovation). Otherwise (runs of
  /// evaluate_estimates, or a version-1 score file) read it from the file.
  bool consistency_known = false;
  std::optional<RunConsistency> consistency;
};

/// The reference runs of a folder, each read once on first use (only the root attributes and the
/// truth tables scored: /truth/{time, z, strut_length, contact_height, loaded_radius}) and kept
/// (about 0.6 MB per 5 s run). get() may be called from several threads.
class ReferenceSet {
 public:
  /// Files are <folder>/<scenario id>.h5 (mbsim generate's layout).
  explicit ReferenceSet(std::string folder);
  struct Run {
    std::string path, fingerprint;
    vehicle::Scenario scenario;
    RideSignals truth;
  };
  /// The reference run `id`, read on first use. Throws io::Hdf5Error (unreadable or missing file).
  const Run& get(const std::string& id);
  /// The root attributes of run `id` only (no table), read on first use: what a score file's
  /// lines need (pipeline/run_scores.h). The same path, fingerprint and scenario as get(id).
  struct Header {
    std::string path, fingerprint;
    vehicle::Scenario scenario;
  };
  const Header& header(const std::string& id);
  const std::string& folder() const { return folder_; }
  /// The scenario ids of the folder's reference files (*.h5 stems), sorted.
  std::vector<std::string> ids() const;

 private:
  std::string folder_;
  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<Run>> runs_;
  std::map<std::string, std::unique_ptr<Header>> headers_;
};

struct EvaluateOptions {
  /// Require the estimate's recorded reference fingerprint to equal the reference file's (an
  /// estimate of another dataset must not be scored against this one).
  bool check_fingerprint = true;
  /// Files read and scored in parallel (threads; the HDF5 reads themselves are serialised,
  /// fileio/hdf5_file.h). The results (their order too) and the error thrown for a bad file (the
  /// first in the list's order) do not depend on it.
  int jobs = 1;
};

/// One run evaluated: `estimate` against `truth` (the reference run of `scenario`), absolute
/// errors and errors relative to the steady state over the lead-in before the obstacle. Throws
/// std::invalid_argument naming `path` if the sample counts differ.
EvaluatedRun evaluate_run(const std::string& path, const std::string& id, const std::string& estimator,
                          const RideSignals& estimate, const vehicle::Scenario& scenario, const RideSignals& truth);

/// The estimator label of the smoothed states of `estimator`'s files: "<estimator>+<smoother>"
/// ("imu+rts", "imu+deflection+rts"). Every table and grouping by estimator shows it beside the
/// filter's.
std::string smoothed_estimator(const std::string& estimator, const std::string& smoother);

/// Evaluates estimate files (pipeline::write_estimate_file): one run per file, and a second one
/// (estimator smoothed_estimator(estimator, smoother), the same path) for a file holding
/// smoothed states (ekf-run --smoother rts). Throws io::Hdf5Error for an
/// unreadable file and std::invalid_argument for a mismatch (fingerprint, sample count), each
/// naming the file.
std::vector<EvaluatedRun> evaluate_estimates(const std::vector<std::string>& estimate_files,
                                             ReferenceSet& references, const EvaluateOptions& options);

/// Evaluates open-loop trajectory files (fitmodel openloop, io/openloop_file.h) for
/// Table 6: z_CG, roll, pitch, deflection, loaded radius.
std::vector<EvaluatedRun> evaluate_openloop(const std::vector<std::string>& openloop_files,
                                            ReferenceSet& references, const EvaluateOptions& options);

/// Estimate files in `folder` (every *.h5, sorted; folders are expanded one level: a folder
/// holding <estimator>/ sub-folders gives all of them). Throws std::invalid_argument if none.
std::vector<std::string> estimate_files_in(const std::string& folder);

/// The fields runs can be grouped by: "symmetry" (symmetric / asymmetric, as the paper),
/// "side", "shape", "speed", "height", "length", "estimator", "all".
const std::vector<std::string>& group_fields();
/// The group label of a run for `field`; throws std::invalid_argument for an unknown field
/// (listing group_fields()).
std::string group_label(const EvaluatedRun& run, const std::string& field);

/// Aggregate over the runs of one estimator and one group.
struct GroupRow {
  std::string estimator, group;
  std::size_t runs = 0;
  std::array<evaluation::Aggregate, kMetricCount> rmse{}, max_abs{};  ///< count 0 if NaN
};

/// Rows per (estimator, group) of the absolute (or, with `relative`, the relative) errors;
/// estimators and groups in order of first appearance, groups of numeric fields sorted
/// numerically.
std::vector<GroupRow> group_runs(const std::vector<EvaluatedRun>& runs, const std::string& field,
                                 bool relative = false);

/// The row of `estimator` and `group` among `rows`, or nullptr.
const GroupRow* find_group_row(const std::vector<GroupRow>& rows, const std::string& estimator,
                               const std::string& group);

}  // namespace ridesense::pipeline
