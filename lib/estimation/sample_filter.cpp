#include "estimation/sample_filter.h"

#include <cmath>
#include <cstdio>
#include <utility>

namespace ridesense::estimation {
namespace {

constexpr double kOnGrid = 1e-6;  ///< a sample within this many steps of a grid point is on it
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

SampleFilter::SampleFilter(const reduced::ReducedModel& model, EkfSettings settings, double start_time,
                           SensorRanges ranges, GridCallback on_grid)
    : model_(model),
      ekf_(model, std::move(settings)),
      ranges_(ranges),
      on_grid_(std::move(on_grid)),
      t0_(start_time),
      dt_(ekf_.settings().time_step),
      z_cg_static_(model.parameters().z_static[reduced::StateIndex::kZcg]),
      time_(start_time) {}

void SampleFilter::report(long n) {
  if (on_grid_) on_grid_(n, ekf_);
}

bool SampleFilter::recover(const std::string& error) {
  const double t = ekf_.time();
  if (!ekf_.settings().variant.restart_on_failure || counts_.restarts >= kMaxFilterRestarts ||
      (counts_.restarts > 0 && t - last_restart_time_ < 0.1)) {
    failed_ = true;
    error_ = error;
    if (counts_.restarts > 0)
      error_ += " (after " + std::to_string(counts_.restarts) + (counts_.restarts == 1 ? " restart" : " restarts") +
                " of the filter)";
    return false;
  }
  if (counts_.restarts == 0) {
    counts_.first_restart_time = t;
    counts_.first_restart_error = error;
  }
  ++counts_.restarts;
  last_restart_time_ = t;
  ekf_.restart();
  return true;
}

bool SampleFilter::step_to_grid(long target) {
  while (n_ < target) {
    const double next = t0_ + static_cast<double>(n_ + 1) * dt_;
    const bool ok = off_grid_ ? ekf_.predict(next - time_) : ekf_.predict();
    if (!ok && !recover(ekf_.error())) return false;
    ++n_;
    off_grid_ = false;
    time_ = next;
    if (n_ < target) report(n_);
  }
  return true;
}

SampleOutcome SampleFilter::push(const SensorSample& sample) {
  if (failed_) return SampleOutcome::kFailed;
  const double t = sample.time;
  const double rel = (t - t0_) / dt_;
  if (!std::isfinite(t) || rel < -kOnGrid || !(t > last_sample_time_)) {
    char b[160];
    if (!std::isfinite(t))
      std::snprintf(b, sizeof b, "sample time %g s is not finite", t);
    else if (rel < -kOnGrid)
      std::snprintf(b, sizeof b, "sample time %.9g s is before the filter's start %.9g s", t, t0_);
    else
      std::snprintf(b, sizeof b, "sample time %.9g s is %s the previous sample's %.9g s", t,
                    t == last_sample_time_ ? "a duplicate of" : "before", last_sample_time_);
    error_ = b;
    ++counts_.refused;
    return SampleOutcome::kRefused;
  }
  if (!reported_start_) {
    report(0);
    reported_start_ = true;
  }
  last_sample_time_ = t;
  ++counts_.samples;
  const long target = static_cast<long>(std::floor(rel + kOnGrid));
  const bool on_grid = std::abs(rel - static_cast<double>(target)) < kOnGrid &&
                       (target > n_ || (target == n_ && !off_grid_));
  if (on_grid) {
    if (!step_to_grid(target)) return SampleOutcome::kFailed;  // target itself reported below
  } else {
    if (target > n_) {
      if (!step_to_grid(target)) return SampleOutcome::kFailed;
      report(n_);
    }
    // A shortened step from the grid point (or the previous off-grid sample) onto the sample.
    if (!ekf_.predict(t - time_) && !recover(ekf_.error())) return SampleOutcome::kFailed;
    time_ = t;
    off_grid_ = true;
  }
  // The measured vector: sensor rows from the sample (NaN or clipped: masked), dummies of eq. 62.
  const MeasurementSet& set = ekf_.settings().measurements;
  MeasVec y(set.size());
  int sensor_rows = 0, usable = 0;
  for (int k = 0; k < set.size(); ++k) {
    const MeasurementRow& row = set.rows[k];
    double v = 0.0, range = ranges_.accelerometer;
    switch (row.component) {
      case Component::kAccelerometerLateral: v = sample.accelerometer[1]; break;
      case Component::kAccelerometerVertical: v = sample.accelerometer[2]; break;
      case Component::kGyroscopeRoll: v = sample.gyroscope[0]; range = ranges_.gyroscope; break;
      case Component::kGyroscopePitch: v = sample.gyroscope[1]; range = ranges_.gyroscope; break;
      case Component::kDeflection:
        v = sample.strut_length[static_cast<std::size_t>(row.corner)];
        range = std::numeric_limits<double>::infinity();
        break;
      case Component::kCentreOfGravityDummy: v = z_cg_static_; break;
      case Component::kConstraint:
      case Component::kContactDummy: v = 0.0; break;
    }
    if (is_sensor_row(row.component)) {
      ++sensor_rows;
      if (std::abs(v) >= range) {
        ++counts_.clipped;
        v = kNaN;
      }
      usable += !std::isnan(v);
    }
    y[k] = v;
  }
  SampleOutcome outcome = SampleOutcome::kUpdated;
  if (sensor_rows > 0 && usable == 0) {
    ++counts_.gaps;
    outcome = SampleOutcome::kGap;
  } else {
    last_ = ekf_.update(y);
    if (!last_.ok) {
      if (!recover(last_.error)) return SampleOutcome::kFailed;
      outcome = SampleOutcome::kRestarted;  // no update made with this sample
    } else {
      ++counts_.updates;
      counts_.masked_rows += sensor_rows - usable;
    }
  }
  if (!off_grid_) report(n_);
  return outcome;
}

bool SampleFilter::finish(double end_time) {
  if (failed_) return false;
  if (!reported_start_) {
    report(0);
    reported_start_ = true;
  }
  const long target = static_cast<long>(std::floor((end_time - t0_) / dt_ + kOnGrid));
  if (target <= n_) return true;
  if (!step_to_grid(target)) return false;
  report(n_);
  return true;
}

}  // namespace ridesense::estimation
