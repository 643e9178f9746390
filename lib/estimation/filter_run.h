// One estimator over one run: time updates at 1 kHz, measurement updates at 250 Hz.
#pragma once

#include <string>
#include <vector>

#include "estimation/ekf.h"

namespace ridesense::estimation {

struct FilterOutput {
  bool ok = true;
  std::string error;                        ///< why the filter stopped (the run is then partial)
  std::vector<double> time;                 ///< [s], every time update (1 kHz), from t = 0
  std::vector<reduced::StateVec> state;     ///< x_hat after the step (and update, if any)
  std::vector<reduced::StateVec> variance;  ///< diag P
  std::vector<double> update_time;          ///< [s] of each measurement update
  std::vector<MeasVec> innovation, innovation_variance;
  std::vector<double> nis;
  /// The NIS of the physical sensors' rows alone after each update (UpdateResult::sensor_nis),
  /// and their number (expected value of each entry for a consistent filter; 4 for estimator 1,
  /// 8 for estimator 2).
  std::vector<double> sensor_nis;
  int sensor_rows = 0;
  /// With a truth run: NEES (x_hat - x)^T P^-1 (x_hat - x) after each measurement update, P the
  /// posterior covariance (30 x 30), x the truth at the update's time (expected value 30 for a
  /// consistent filter). Empty without truth.
  std::vector<double> nees;
  /// Divergence recoveries (FilterVariant::restart_on_failure): the times [s] at which the filter
  /// was restarted from its initial state and covariance, and why (the failure it recovered
  /// from, as `error` would have said). Empty for a run without a failure, or a variant that stops.
  std::vector<double> restart_time;
  std::vector<std::string> restart_error;
};

/// At most this many restarts per run; one more failure stops the run (ok false): a filter that
/// cannot keep going for 0.1 s after a restart is not recovering.
inline constexpr int kMaxFilterRestarts = 20;

/// Runs `steps` time updates; after every settings.update_every-th one, a measurement update with
/// measurements[step / update_every] (measurement 0 belongs to t = 0 and is not used).
FilterOutput run_filter(const reduced::ReducedModel& model, const EkfSettings& settings,
                        const std::vector<MeasVec>& measurements, long steps);

/// The lower triangle of a symmetric 30 x 30 matrix, column by column (465 entries): half the
/// memory of the full matrix.
inline constexpr int kPackedCovarianceSize = reduced::kStateSize * (reduced::kStateSize + 1) / 2;
using PackedCovariance = Eigen::Matrix<double, kPackedCovarianceSize, 1>;
PackedCovariance pack_lower(const StateMat& p);
/// The symmetric matrix of a packed lower triangle (exactly symmetric).
StateMat unpack_symmetric(const PackedCovariance& packed);

/// What the RTS smoother (estimation/smoother.h) needs of a run beyond FilterOutput: the
/// posterior mean and covariance at t = 0 (x0, P0 as the filter uses them) and after every
/// measurement update. Everything between two checkpoints is a deterministic function of the
/// first (the time updates), which the smoother recomputes bit for bit instead of storing:
/// 3.96 kB per measurement update (30 + 465 doubles), 0.99 MB per simulated second at 250 Hz.
struct FilterCheckpoints {
  std::vector<long> step;                        ///< time-update index n (t = n dt), increasing, from 0
  std::vector<reduced::StateVec> state;          ///< x_n|n
  std::vector<PackedCovariance> covariance;      ///< P_n|n, pack_lower()
  void clear() {
    step.clear();
    state.clear();
    covariance.clear();
  }
};

using TruthStates = std::vector<reduced::StateVec>;  ///< the truth at every time update (1 kHz), from t = 0

/// The same into `out`, whose previous contents are replaced but whose vectors keep their
/// capacity: a worker that filters run after run with one FilterOutput writes into memory it
/// has already touched (a fresh 5 s run's 2.7 MB of output otherwise costs ~700 page faults,
/// about 30 % of its time; docs/performance.md). Same results as the function above, bit for bit.
/// With `checkpoints`, also what the RTS smoother needs (replaced, capacity kept); the filter's
/// results are the same with or without it.
void run_filter(const reduced::ReducedModel& model, const EkfSettings& settings,
                const std::vector<MeasVec>& measurements, long steps, FilterOutput* out,
                const TruthStates* truth = nullptr, FilterCheckpoints* checkpoints = nullptr);

}  // namespace ridesense::estimation
