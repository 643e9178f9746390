// The estimator over sensor samples at their own times (issue 14, docs/logs.md): a real car's log
// or a stream, 100 Hz to 1 kHz, with jitter, gaps and clipped samples.
//
// Time base: the filter's grid t_n = t0 + n dt (dt = EkfSettings::time_step, 1 ms), its states
// reported at every grid point as the batch filter (filter_run.h) reports them. A sample at time
// t_k between two grid points is reached by a shortened time update (Ekf::predict(dt'), Q scaled
// by dt' / dt), measured there, and the next time update is shortened to land on the grid again;
// a sample within 1e-6 dt of a grid point is measured on it. The time update always stays at its
// own step: only its last step before and its first step after an off-grid sample are shorter.
//
// Measurements: the rows of EkfSettings::measurements from the sample (measurement.h; the IMU
// rows are I-frame components, the mounting in EkfSettings::imu):
//   accel_y, accel_z = accelerometer[1], [2];  gyro_x, gyro_y = gyroscope[0], [1];
//   dl_i = strut_length[i];  dummies as in eq. 62 (z_CG static, h^c = 0, z_r = 0).
// A NaN value, or one at or beyond its sensor's range (clipped: |v| >= range), is not used: its
// row is masked (Ekf::update); a sample none of whose sensor rows is usable is a gap: no
// measurement update at all (the time updates go on). Both are counted.
#pragma once

#include <array>
#include <functional>
#include <limits>
#include <string>

#include "estimation/ekf.h"
#include "estimation/filter_run.h"

namespace ridesense::estimation {

/// One sample in SI units, IMU axes (sensor_log.h). NaN = not measured.
struct SensorSample {
  double time = 0.0;                     ///< [s]
  std::array<double, 3> accelerometer{};  ///< f_x f_y f_z [m/s^2]
  std::array<double, 3> gyroscope{};      ///< omega_x omega_y omega_z [rad/s]
  std::array<double, 4> strut_length{
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN(),
      std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::quiet_NaN()};  ///< [m]
};

/// The sensors' ranges: a value with |v| >= range is clipped (infinity: no range).
struct SensorRanges {
  double accelerometer = std::numeric_limits<double>::infinity();  ///< [m/s^2]
  double gyroscope = std::numeric_limits<double>::infinity();      ///< [rad/s]
};

struct SampleCounts {
  long samples = 0;        ///< pushed and accepted
  long updates = 0;        ///< measurement updates made
  long gaps = 0;           ///< samples without any usable sensor row (no update)
  long masked_rows = 0;    ///< sensor rows not used in updates that were made (NaN or clipped)
  long clipped = 0;        ///< sensor values at their range (in the rows the set uses)
  long refused = 0;        ///< samples refused (time not after the previous one, or not finite)
  /// Restarts of the filter (FilterVariant::restart_on_failure, as run_filter: from the initial
  /// state and covariance, at most kMaxFilterRestarts, none within 0.1 s of the previous one), the
  /// first one's filter time [s] and the failure it recovered from.
  long restarts = 0;
  double first_restart_time = 0.0;
  std::string first_restart_error;
};

/// Outcome of SampleFilter::push.
enum class SampleOutcome {
  kUpdated,   ///< time updates to the sample, then its measurement update
  kGap,       ///< time updates to the sample, no usable sensor row
  kRefused,   ///< not used: its time is not finite or not after the previous sample's (error())
  kFailed,    ///< the filter stopped (error()): not finite, or P not positive definite
  /// Its measurement update failed and the filter restarted (SampleCounts::restarts): no update
  /// with this sample, the filter goes on from its initial state.
  kRestarted,
};

class SampleFilter {
 public:
  /// Called at every grid point reached, with its index n (t_n = t0 + n dt) and the filter
  /// (its state and covariance at t_n; after the measurement update of a sample on t_n).
  using GridCallback = std::function<void(long n, const Ekf& ekf)>;

  /// The filter starts at `start_time` (t0) from settings.initial_state (settings valid, as Ekf
  /// requires). The grid point n = 0 is reported on the first push or finish.
  SampleFilter(const reduced::ReducedModel& model, EkfSettings settings, double start_time,
               SensorRanges ranges = {}, GridCallback on_grid = {});

  /// One sample: time updates up to its time, then its measurement update (see the top).
  /// The sample's time must be finite, >= t0 and after the previous sample's (kRefused
  /// otherwise; the filter is unchanged and can take the next sample). After kFailed no
  /// further sample is taken (kFailed again).
  SampleOutcome push(const SensorSample& sample);
  /// Time updates to the last grid point at or before `end_time` (the end of a log). False if
  /// the filter stopped (error()).
  bool finish(double end_time);

  const Ekf& ekf() const { return ekf_; }
  /// The filter's time [s]: t0 + the time updates made (off the grid right after an off-grid sample).
  double time() const { return time_; }
  double start_time() const { return t0_; }
  long grid_index() const { return n_; }  ///< the last grid point reached
  const SampleCounts& counts() const { return counts_; }
  const UpdateResult& last_update() const { return last_; }
  const std::string& error() const { return error_; }

 private:
  bool step_to_grid(long target);  ///< time updates until grid point `target` is reached
  /// After a failure (`error`): restarts the filter and returns true (the variant restarts, and
  /// the limits allow it), else sets failed_ and error_ and returns false.
  bool recover(const std::string& error);
  void report(long n);

  const reduced::ReducedModel& model_;
  Ekf ekf_;
  SensorRanges ranges_;
  GridCallback on_grid_;
  double t0_, dt_;
  double z_cg_static_;
  long n_ = 0;              ///< last grid point reached
  bool off_grid_ = false;   ///< the filter's time is t_k in (t_n, t_n+1), after an off-grid sample
  bool reported_start_ = false;
  double time_;
  double last_sample_time_ = -std::numeric_limits<double>::infinity();
  bool failed_ = false;
  double last_restart_time_ = 0.0;
  SampleCounts counts_;
  UpdateResult last_;
  std::string error_;
};

}  // namespace ridesense::estimation
