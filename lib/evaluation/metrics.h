// Error metrics of one run and their aggregation over groups of runs (paper section 5, Tables 6
// and 10-16; SPEC section 9).
//
// Signals are plain sample vectors on a common time grid (estimate and truth resampled onto the
// same instants by the caller); every metric keeps the unit of its signal ([m] for deflection,
// contact height and loaded radius, [rad] for roll and pitch). Corners are in the project's order
// FL, FR, RL, RR.
//
// Input checks (std::invalid_argument, the message names the sizes, index or group): equal,
// non-zero lengths; finite samples (a non-finite estimate means a failed run, which must be
// reported as such and never folded into an average).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

namespace ridesense::evaluation {

/// Root-mean-square error sqrt(1/N sum_k (estimate_k - truth_k)^2) over all N samples, in the
/// unit of the signal. Sums are compensated (Neumaier), so long runs (N ~ 10^5) lose no digits.
double rmse(const std::vector<double>& estimate, const std::vector<double>& truth);

/// max_k |estimate_k - truth_k| over all samples, in the unit of the signal.
double max_abs_error(const std::vector<double>& estimate, const std::vector<double>& truth);

/// Samples [begin, begin + count) over which a signal's steady-state value is its mean.
///
/// The paper (section 5.2, Tables 12-13) subtracts "the corresponding steady-state conditions"
/// without saying how they are found. Every scenario starts at static equilibrium on a flat road
/// and reaches the obstacle later, so the steady state is taken here as the mean over a window of
/// that flat-road lead-in, by default its first `count` samples. `begin` > 0 skips an initial
/// transient (e.g. the filter converging from its initial state) when the window should start
/// later. Use samples_before() to turn times into a window.
struct SteadyStateWindow {
  std::size_t begin = 0;  ///< first sample of the window
  std::size_t count = 0;  ///< number of samples, >= 1

  /// Empty if the window is non-empty and lies within a signal of `signal_length` samples, else a
  /// one-line reason naming the window and the length.
  std::string validate(std::size_t signal_length) const;
};

/// The window of samples with t_begin <= time_k < t_end, `time` [s] non-decreasing. Throws
/// std::invalid_argument if no sample lies in [t_begin, t_end) or the times are not
/// non-decreasing.
SteadyStateWindow samples_between(const std::vector<double>& time, double t_begin, double t_end);

/// samples_between(time, time.front(), t_end): the lead-in before t_end [s].
SteadyStateWindow samples_before(const std::vector<double>& time, double t_end);

/// Mean of `signal` over `window` (the signal's steady-state value, in its unit).
double steady_state_value(const std::vector<double>& signal, const SteadyStateWindow& window);

/// Relative RMSE (paper Tables 12-13): rmse(estimate - s_e, truth - s_t), where s_e and s_t are
/// the steady-state values of estimate and truth, each over `window` of its own signal. A constant
/// offset between estimate and truth is removed exactly. Whole run; unit of the signal.
double relative_rmse(const std::vector<double>& estimate, const std::vector<double>& truth,
                     const SteadyStateWindow& window);

/// relative_rmse over the first `steady_samples` samples (SteadyStateWindow{0, steady_samples}).
double relative_rmse(const std::vector<double>& estimate, const std::vector<double>& truth,
                     std::size_t steady_samples);

/// Mean, sample standard deviation and maximum of a group of per-run values (the paper's
/// "mean / std / max" columns).
struct Aggregate {
  double mean = 0;
  double std = 0;  ///< sample standard deviation (divisor n - 1); 0 for a single value
  double max = 0;
  std::size_t count = 0;
};

/// Aggregate of `values` (non-empty, finite; std by the two-pass formula).
Aggregate aggregate(const std::vector<double>& values);

/// Per-run values in groups keyed by a label ("symmetric"/"asymmetric", an estimator, any
/// scenario field), groups kept in the order they were first added.
class GroupedValues {
 public:
  /// Appends `value` (finite) to `group` (non-empty label), creating the group if new.
  void add(const std::string& group, double value);

  /// The labels in order of first add().
  std::vector<std::string> groups() const;
  bool has(const std::string& group) const;
  /// The values of `group` in order of add(); throws std::invalid_argument for an unknown group.
  const std::vector<double>& values(const std::string& group) const;
  /// aggregate(values(group)).
  Aggregate aggregate(const std::string& group) const;
  /// Aggregate over every value of every group.
  Aggregate aggregate_all() const;
  bool empty() const { return groups_.empty(); }

 private:
  struct Group {
    std::string label;
    std::vector<double> values;
  };
  const Group* find(const std::string& group) const;

  std::vector<Group> groups_;  // few groups: a linear search keeps insertion order simply
};

/// Four signals, one per corner in the order FL, FR, RL, RR.
using CornerSignals = std::array<std::vector<double>, 4>;

/// (1/4) sum_i rmse(estimate[i], truth[i]): the paper's value for deflection, contact height and
/// loaded radius ("the mean of the four corners' RMSE"). Errors name the corner.
double mean_corner_rmse(const CornerSignals& estimate, const CornerSignals& truth);

/// (1/4) sum_i max_abs_error(estimate[i], truth[i]) (Table 6, averaged over corners like the
/// RMSE).
double mean_corner_max_abs(const CornerSignals& estimate, const CornerSignals& truth);

/// (1/4) sum_i relative_rmse(estimate[i], truth[i], window) (Tables 12-13).
double mean_corner_relative_rmse(const CornerSignals& estimate, const CornerSignals& truth,
                                 const SteadyStateWindow& window);

}  // namespace ridesense::evaluation
