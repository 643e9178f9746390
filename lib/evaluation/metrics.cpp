#include "evaluation/metrics.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ridesense::evaluation {

namespace {

constexpr std::array<const char*, 4> kCornerNames = {"FL", "FR", "RL", "RR"};

/// Neumaier's compensated sum: the rounding error of each addition is carried separately, so a
/// sum of 10^5 squared errors is exact to about one rounding instead of N.
class CompensatedSum {
 public:
  void add(double value) {
    const double t = sum_ + value;
    if (std::abs(sum_) >= std::abs(value)) {
      compensation_ += (sum_ - t) + value;
    } else {
      compensation_ += (value - t) + sum_;
    }
    sum_ = t;
  }
  double value() const { return sum_ + compensation_; }

 private:
  double sum_ = 0.0;
  double compensation_ = 0.0;
};

[[noreturn]] void fail(const std::string& what, const std::string& message) {
  throw std::invalid_argument(what + ": " + message);
}

void check_finite(const std::string& what, const char* name, const std::vector<double>& signal) {
  for (std::size_t k = 0; k < signal.size(); ++k) {
    if (!std::isfinite(signal[k])) {
      std::ostringstream message;
      message << name << " sample " << k << " is " << signal[k] << " (expected a finite number)";
      fail(what, message.str());
    }
  }
}

/// Equal, non-zero lengths and finite samples.
void check_pair(const std::string& what, const std::vector<double>& estimate,
                const std::vector<double>& truth) {
  if (estimate.size() != truth.size()) {
    fail(what, "estimate has " + std::to_string(estimate.size()) + " samples, truth has " +
                   std::to_string(truth.size()) + " (expected equal lengths)");
  }
  if (estimate.empty()) fail(what, "estimate and truth have 0 samples (expected at least 1)");
  check_finite(what, "estimate", estimate);
  check_finite(what, "truth", truth);
}

/// sqrt(mean((estimate_k - offset_e) - (truth_k - offset_t))^2), inputs already checked.
double rmse_unchecked(const std::vector<double>& estimate, const std::vector<double>& truth,
                      double estimate_offset, double truth_offset) {
  CompensatedSum squares;
  for (std::size_t k = 0; k < estimate.size(); ++k) {
    const double error = (estimate[k] - estimate_offset) - (truth[k] - truth_offset);
    squares.add(error * error);
  }
  return std::sqrt(squares.value() / static_cast<double>(estimate.size()));
}

double mean_unchecked(const std::vector<double>& signal, std::size_t begin, std::size_t count) {
  CompensatedSum sum;
  for (std::size_t k = begin; k < begin + count; ++k) sum.add(signal[k]);
  return sum.value() / static_cast<double>(count);
}

void check_window(const std::string& what, const SteadyStateWindow& window, std::size_t length) {
  const std::string problem = window.validate(length);
  if (!problem.empty()) fail(what, problem);
}

template <typename Metric>
double mean_over_corners(const std::string& what, const CornerSignals& estimate,
                         const CornerSignals& truth, const Metric& metric) {
  double sum = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    try {
      sum += metric(estimate[i], truth[i]);
    } catch (const std::invalid_argument& error) {
      fail(what, std::string("corner ") + kCornerNames[i] + ": " + error.what());
    }
  }
  return sum / 4.0;
}

}  // namespace

double rmse(const std::vector<double>& estimate, const std::vector<double>& truth) {
  check_pair("rmse", estimate, truth);
  return rmse_unchecked(estimate, truth, 0.0, 0.0);
}

double max_abs_error(const std::vector<double>& estimate, const std::vector<double>& truth) {
  check_pair("max_abs_error", estimate, truth);
  double largest = 0.0;
  for (std::size_t k = 0; k < estimate.size(); ++k) {
    largest = std::max(largest, std::abs(estimate[k] - truth[k]));
  }
  return largest;
}

std::string SteadyStateWindow::validate(std::size_t signal_length) const {
  std::ostringstream reason;
  if (count == 0) {
    reason << "steady-state window has 0 samples (expected at least 1)";
  } else if (begin >= signal_length || count > signal_length - begin) {
    reason << "steady-state window [" << begin << ", " << begin + count
           << ") exceeds the signal of " << signal_length << " samples";
  }
  return reason.str();
}

SteadyStateWindow samples_between(const std::vector<double>& time, double t_begin, double t_end) {
  const std::string what = "samples_between";
  if (time.empty()) fail(what, "time has 0 samples");
  check_finite(what, "time", time);
  for (std::size_t k = 1; k < time.size(); ++k) {
    if (time[k] < time[k - 1]) {
      std::ostringstream message;
      message << "time decreases at sample " << k << " (" << time[k - 1] << " s -> " << time[k]
              << " s; expected non-decreasing)";
      fail(what, message.str());
    }
  }
  const auto first = std::lower_bound(time.begin(), time.end(), t_begin);
  const auto last = std::lower_bound(first, time.end(), t_end);
  if (first == last) {
    std::ostringstream message;
    message << "no sample in [" << t_begin << " s, " << t_end << " s) (time spans " << time.front()
            << " s to " << time.back() << " s)";
    fail(what, message.str());
  }
  SteadyStateWindow window;
  window.begin = static_cast<std::size_t>(first - time.begin());
  window.count = static_cast<std::size_t>(last - first);
  return window;
}

SteadyStateWindow samples_before(const std::vector<double>& time, double t_end) {
  if (time.empty()) fail("samples_before", "time has 0 samples");
  return samples_between(time, time.front(), t_end);
}

double steady_state_value(const std::vector<double>& signal, const SteadyStateWindow& window) {
  const std::string what = "steady_state_value";
  check_window(what, window, signal.size());
  check_finite(what, "signal", signal);
  return mean_unchecked(signal, window.begin, window.count);
}

double relative_rmse(const std::vector<double>& estimate, const std::vector<double>& truth,
                     const SteadyStateWindow& window) {
  const std::string what = "relative_rmse";
  check_pair(what, estimate, truth);
  check_window(what, window, estimate.size());
  return rmse_unchecked(estimate, truth, mean_unchecked(estimate, window.begin, window.count),
                        mean_unchecked(truth, window.begin, window.count));
}

double relative_rmse(const std::vector<double>& estimate, const std::vector<double>& truth,
                     std::size_t steady_samples) {
  return relative_rmse(estimate, truth, SteadyStateWindow{0, steady_samples});
}

Aggregate aggregate(const std::vector<double>& values) {
  const std::string what = "aggregate";
  if (values.empty()) fail(what, "0 values (expected at least 1)");
  check_finite(what, "value", values);
  Aggregate out;
  out.count = values.size();
  out.mean = mean_unchecked(values, 0, values.size());
  out.max = *std::max_element(values.begin(), values.end());
  if (values.size() > 1) {
    CompensatedSum squares;
    for (const double value : values) squares.add((value - out.mean) * (value - out.mean));
    out.std = std::sqrt(squares.value() / static_cast<double>(values.size() - 1));
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

void GroupedValues::add(const std::string& group, double value) {
  if (group.empty()) fail("GroupedValues::add", "empty group label");
  if (!std::isfinite(value)) {
    std::ostringstream message;
    message << "group \"" << group << "\": value " << value << " (expected a finite number)";
    fail("GroupedValues::add", message.str());
  }
  for (Group& existing : groups_) {
    if (existing.label == group) {
      existing.values.push_back(value);
      return;
    }
  }
  groups_.push_back(Group{group, {value}});
}

std::vector<std::string> GroupedValues::groups() const {
  std::vector<std::string> labels;
  labels.reserve(groups_.size());
  for (const Group& group : groups_) labels.push_back(group.label);
  return labels;
}

bool GroupedValues::has(const std::string& group) const { return find(group) != nullptr; }

const std::vector<double>& GroupedValues::values(const std::string& group) const {
  const Group* found = find(group);
  if (found == nullptr) {
    std::string known;
    for (const Group& existing : groups_) {
      known += (known.empty() ? "\"" : ", \"") + existing.label + "\"";
    }
    fail("GroupedValues", "no group \"" + group + "\" (groups: " +
                              (known.empty() ? std::string("none") : known) + ")");
  }
  return found->values;
}

Aggregate GroupedValues::aggregate(const std::string& group) const {
  return evaluation::aggregate(values(group));
}

Aggregate GroupedValues::aggregate_all() const {
  std::vector<double> all;
  for (const Group& group : groups_) {
    all.insert(all.end(), group.values.begin(), group.values.end());
  }
  return evaluation::aggregate(all);
}

const GroupedValues::Group* GroupedValues::find(const std::string& group) const {
  for (const Group& existing : groups_) {
    if (existing.label == group) return &existing;
  }
  return nullptr;
}

// ---------------------------------------------------------------------------------------------

double mean_corner_rmse(const CornerSignals& estimate, const CornerSignals& truth) {
  return mean_over_corners("mean_corner_rmse", estimate, truth,
                           [](const std::vector<double>& e, const std::vector<double>& t) {
                             return rmse(e, t);
                           });
}

double mean_corner_max_abs(const CornerSignals& estimate, const CornerSignals& truth) {
  return mean_over_corners("mean_corner_max_abs", estimate, truth,
                           [](const std::vector<double>& e, const std::vector<double>& t) {
                             return max_abs_error(e, t);
                           });
}

double mean_corner_relative_rmse(const CornerSignals& estimate, const CornerSignals& truth,
                                 const SteadyStateWindow& window) {
  return mean_over_corners("mean_corner_relative_rmse", estimate, truth,
                           [&window](const std::vector<double>& e, const std::vector<double>& t) {
                             return relative_rmse(e, t, window);
                           });
}

}  // namespace ridesense::evaluation
