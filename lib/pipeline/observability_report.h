// Observability rank over the reference dataset (paper section 4.2, eq. 60, Tables 8-9; SPEC
// section 7): at every sampled truth state of every reference file, the rank of O for each of
// the eight measurement sets of Tables 8-9 (and the two estimators of eq. 62), by the scaled
// orthogonal staircase of estimation/observability.h, at a default tolerance and at the
// tolerances of a sensitivity study. Min-max rank per set over all states and by phase: at rest
// before the obstacle (t < obstacle time; every state of a flat run), after it with every tyre
// in contact, and with a wheel airborne; plus the rank at the reduced model's exact static
// equilibrium; beside the paper's ranges. Method and results: docs/observability.md.
#pragma once

#include <string>
#include <vector>

#include "estimation/measurement.h"
#include "estimation/observability.h"
#include "io/paper_tables.h"
#include "math/types.h"
#include "reduced/reduced_model.h"

namespace ridesense::pipeline {

struct ObservabilityOptions {
  std::string data_dir;    ///< folder of reference files (*.h5)
  std::string output_dir;  ///< ranks.{md,csv,json}, runs.csv
  double stride = 0.05;    ///< time between sampled states [s] (rounded to whole samples, >= 1)
  double tolerance = estimation::kObservabilityTolerance;  ///< the reported rank's tolerance
  std::vector<double> sensitivity = {1e-6, 1e-8, 1e-10};   ///< tolerances of the sensitivity study
  double gravity = kStandardGravity;  ///< [m/s^2]
  double time_step = 1e-3; ///< dt of the estimator's time update whose A is analysed [s]
  /// Scale D by the dataset's spread (std of each state over the sampled states, floored at 1e-3
  /// of the physical scale) instead of estimation::physical_state_scale().
  bool dataset_scale = false;
  /// Also the stacked-SVD rank and the naive raw-O rank at `tolerance` (several times the run time).
  bool cross_check = false;
  int jobs = 1;
  /// Empty if valid, else a one-line reason naming the observability flag and the value:
  /// "--stride-ms: must be a finite number > 0 (got 0)" (the stride in ms, as the flag gives it).
  std::string validate() const;
};

/// Min and max of a set of ranks; empty (count 0) prints as "-".
struct RankRange {
  int min = 0, max = 0;
  long count = 0;
  void add(int rank);
  void merge(const RankRange& other);
  /// "19-21", or "23" when min == max (the paper's notation), "-" when empty.
  std::string text() const;
};

/// The measurement sets analysed: the eight of Tables 8-9 in table order, then the two estimators
/// (imu+zcg+hc+zr, imu+zcg+hc+zr+dl).
std::vector<estimation::MeasurementSet> observability_report_sets();

/// "table8_observability_rank.<set>" or "table9_observability_rank.<set>" (sets with hc) for
/// the eight sets of Tables 8-9; "" for any other set.
std::string paper_rank_key(const std::string& set_name);

/// Factor around the tolerance within which a staircase decision counts as a close call.
inline constexpr double kMarginFactor = 10.0;

/// Ranks of one state for each set at each tolerance.
struct StateRanks {
  std::vector<std::vector<int>> rank;  ///< [set][tolerance]
  std::vector<double> smallest_pivot;  ///< [set], of the staircase at `reference_tolerance`
  std::vector<double> largest_rejected;  ///< [set], idem
  /// [set]: a counted pivot below kMarginFactor x the reference tolerance or a rejected one
  /// above it / kMarginFactor, i.e. the rank hangs on a decision close to the threshold.
  std::vector<bool> close_call;
  std::vector<int> stacked, naive;     ///< [set] (empty unless cross_check)
};

/// A at x (the estimator's time update with `time_step`), H per set, and the staircase per
/// tolerance. `reference_tolerance` selects which staircase's pivots are kept (it must be one of
/// `tolerances`). Throws std::invalid_argument for a non-finite state.
StateRanks state_observability_ranks(const reduced::ReducedModel& model,
                                     const std::vector<estimation::MeasurementSet>& sets,
                                     const reduced::StateVec& x, double time_step, double gravity,
                                     const reduced::StateVec& scale,
                                     const std::vector<double>& tolerances,
                                     double reference_tolerance, bool cross_check);

/// Which part of a run a sampled state belongs to.
enum class RunPhase {
  kRest,      ///< before the obstacle (t < obstacle time), or any time of a flat run
  kContact,   ///< after it, every tyre in contact
  kAirborne,  ///< after it, at least one tyre force of the reference zero (lift-off)
};

struct SetObservability {
  std::string set;        ///< e.g. "imu+zcg"
  std::string paper_key;  ///< paper_rank_key(set), "" for the estimator sets
  RankRange all;          ///< every sampled state, at the default tolerance
  RankRange rest, contact, airborne;    ///< by RunPhase, at the default tolerance
  int static_rank = 0;    ///< at the reduced model's exact static equilibrium (static_state())
  std::vector<RankRange> by_tolerance;       ///< all states, ObservabilityReport::tolerances order
  std::vector<RankRange> rest_by_tolerance;  ///< states at rest, idem
  std::vector<int> static_by_tolerance;      ///< static equilibrium, idem
  RankRange stacked, naive;             ///< cross-checks at the default tolerance (or empty)
  double smallest_pivot = 1;            ///< smallest counted staircase pivot over all states
  double largest_rejected = 0;          ///< largest rejected one over all states
  long close_calls = 0;                 ///< states whose rank hangs on a close call (StateRanks)
};

struct RunObservability {
  std::string id, path;
  long samples = 0, rest_samples = 0, airborne_samples = 0;
  std::vector<RankRange> sets;  ///< per set, all states of the run, default tolerance
};

struct ObservabilityReport {
  ObservabilityOptions options;
  std::vector<double> tolerances;  ///< sensitivity + default, unique, descending
  reduced::StateVec scale = reduced::StateVec::Ones();  ///< D used
  long samples = 0, rest_samples = 0, airborne_samples = 0;
  double wall_time = 0;  ///< [s]
  std::vector<SetObservability> sets;  ///< observability_report_sets() order
  std::vector<RunObservability> runs;  ///< sorted by file name
};

/// Runs every reference file of options.data_dir (threads: options.jobs). Throws
/// std::invalid_argument for bad options, a missing or empty folder, io::Hdf5Error for an
/// unreadable file, std::runtime_error naming the file and time if a rank cannot be computed.
ObservabilityReport run_observability_analysis(const reduced::ReducedModel& model,
                                               const ObservabilityOptions& options);

/// The report as Markdown: one row per set, ours beside the paper's, then the sensitivity.
std::string format_observability_report(const ObservabilityReport& report,
                                        const io::PaperTables& paper);

/// Writes ranks.md, ranks.csv, ranks.json (keyed like configs/paper_tables.yaml:
/// table8_observability_rank.imu -> "19-21") and runs.csv into `output_dir`, each by
/// io::write_file_atomically (a failed write leaves no part of that file and no temporary).
void write_observability_report(const ObservabilityReport& report, const io::PaperTables& paper,
                                const std::string& output_dir);

}  // namespace ridesense::pipeline
