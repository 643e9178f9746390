#include "pipeline/estimation.h"

#include <cmath>
#include <stdexcept>

#include "evaluation/metrics.h"
#include "io/hdf5_file.h"

namespace ridesense::pipeline {
namespace {

using estimation::Component;
using reduced::StateIndex;

}  // namespace

estimation::TruthRun truth_states(const io::ReferenceFile& ref) {
  const std::size_t n = ref.truth_time.rows;
  estimation::TruthRun run(n);
  for (std::size_t k = 0; k < n; ++k) {
    reduced::StateVec& x = run[k];
    for (int j = 0; j < 7; ++j) {
      x[StateIndex::kZDot + j] = ref.z_dot.at(k, j);
      x[StateIndex::kZ + j] = ref.z.at(k, j);
    }
    for (int i = 0; i < 4; ++i) {
      x[StateIndex::kDlDot + i] = ref.strut_rate.at(k, i);
      x[StateIndex::kZrDot + i] = ref.contact_rate.at(k, i);
      x[StateIndex::kDl + i] = ref.strut_length.at(k, i);
      x[StateIndex::kZr + i] = ref.contact_height.at(k, i);
    }
  }
  return run;
}

std::vector<estimation::MeasVec> measurement_vectors(const estimation::MeasurementSet& set,
                                                     const io::ReferenceFile& ref,
                                                     const reduced::ReducedModel& model,
                                                     const MeasurementNoiseScale& scale) {
  const std::size_t m = ref.sensor_time.rows;
  std::vector<estimation::MeasVec> ys(m, estimation::MeasVec(set.size()));
  auto scaled = [](const io::Table& noisy, const io::Table& clean, std::size_t r, std::size_t c, double s) {
    const double cl = clean.at(r, c);
    return cl + s * (noisy.at(r, c) - cl);
  };
  for (std::size_t r = 0; r < m; ++r) {
    for (int k = 0; k < set.size(); ++k) {
      const auto& row = set.rows[k];
      double v = 0.0;
      switch (row.component) {
        case Component::kAccelerometerLateral: v = scaled(ref.accelerometer, ref.accelerometer_clean, r, 1, scale.imu); break;
        case Component::kAccelerometerVertical: v = scaled(ref.accelerometer, ref.accelerometer_clean, r, 2, scale.imu); break;
        case Component::kGyroscopeRoll: v = scaled(ref.gyroscope, ref.gyroscope_clean, r, 0, scale.imu); break;
        case Component::kGyroscopePitch: v = scaled(ref.gyroscope, ref.gyroscope_clean, r, 1, scale.imu); break;
        case Component::kCentreOfGravityDummy: v = model.parameters().z_static[StateIndex::kZcg]; break;
        case Component::kConstraint: v = 0.0; break;
        case Component::kContactDummy: v = 0.0; break;
        case Component::kDeflection:
          v = scaled(ref.deflection, ref.deflection_clean, r, row.corner, scale.deflection);
          break;
      }
      ys[r][k] = v;
    }
  }
  return ys;
}

estimation::EkfSettings ekf_settings(const reduced::ReducedModel& model,
                                     const estimation::TuningParameters& tuning,
                                     const estimation::EstimatorTuning& estimator, double gravity,
                                     const MeasurementNoiseScale& scale) {
  estimation::EkfSettings s;
  s.gravity = gravity;
  s.measurements = estimator.name == "imu" ? estimation::estimator_measurements(1)
                   : estimator.name == "imu+deflection" ? estimation::estimator_measurements(2)
                                                        : estimation::make_measurement_set(estimator.name);
  s.measurements.name = estimator.name;
  if (static_cast<int>(estimator.noise_variance.size()) != s.measurements.size())
    throw std::invalid_argument("tuning of '" + estimator.name + "' has " +
                                std::to_string(estimator.noise_variance.size()) + " R entries for " +
                                std::to_string(s.measurements.size()) + " measurement rows");
  s.noise_variance.resize(s.measurements.size());
  for (int k = 0; k < s.measurements.size(); ++k) {
    const auto c = s.measurements.rows[k].component;
    if (s.measurements.rows[k].name() != estimator.measurement_rows[k])
      throw std::invalid_argument("tuning of '" + estimator.name + "': row " + std::to_string(k) +
                                  " is " + estimator.measurement_rows[k] + ", expected " +
                                  s.measurements.rows[k].name());
    double factor = 1.0;
    if (c == Component::kAccelerometerLateral || c == Component::kAccelerometerVertical ||
        c == Component::kGyroscopeRoll || c == Component::kGyroscopePitch)
      factor = scale.imu * scale.imu;
    if (c == Component::kDeflection) factor = scale.deflection * scale.deflection;
    s.noise_variance[k] = estimator.noise_variance[k] * factor;
  }
  s.process_noise = estimator.process_noise;
  s.initial_state = model.static_state();
  s.initial_covariance = estimation::StateMat::Zero();
  for (int k = 0; k < reduced::kStateSize; ++k)
    s.initial_covariance(k, k) = k < StateIndex::kZ ? tuning.initial_variance_rate : tuning.initial_variance_position;
  if (const std::string reason = s.validate(); !reason.empty())
    throw std::invalid_argument("tuning of '" + estimator.name + "': " + reason);
  return s;
}

RunErrors run_errors(const estimation::FilterOutput& out, const estimation::TruthRun& truth) {
  const std::size_t n = std::min(out.state.size(), truth.size());
  if (n == 0) throw std::invalid_argument("run_errors: no samples");
  auto series = [&](const std::vector<reduced::StateVec>& xs, int index) {
    std::vector<double> v(n);
    for (std::size_t k = 0; k < n; ++k) v[k] = xs[k][index];
    return v;
  };
  auto radius = [&](const std::vector<reduced::StateVec>& xs, int i) {
    std::vector<double> v(n);
    for (std::size_t k = 0; k < n; ++k)
      v[k] = xs[k][StateIndex::kZ + StateIndex::kWheel + i] - xs[k][StateIndex::kZr + i];
    return v;
  };
  RunErrors e;
  e.pitch = evaluation::rmse(series(out.state, StateIndex::kZ + StateIndex::kPitch),
                             series(truth, StateIndex::kZ + StateIndex::kPitch));
  e.roll = evaluation::rmse(series(out.state, StateIndex::kZ + StateIndex::kRoll),
                            series(truth, StateIndex::kZ + StateIndex::kRoll));
  evaluation::CornerSignals dl_e, dl_t, zr_e, zr_t, rl_e, rl_t;
  for (int i = 0; i < 4; ++i) {
    dl_e[i] = series(out.state, StateIndex::kDl + i);
    dl_t[i] = series(truth, StateIndex::kDl + i);
    zr_e[i] = series(out.state, StateIndex::kZr + i);
    zr_t[i] = series(truth, StateIndex::kZr + i);
    rl_e[i] = radius(out.state, i);
    rl_t[i] = radius(truth, i);
  }
  e.suspension_deflection = evaluation::mean_corner_rmse(dl_e, dl_t);
  e.contact_point_height = evaluation::mean_corner_rmse(zr_e, zr_t);
  e.loaded_radius = evaluation::mean_corner_rmse(rl_e, rl_t);
  return e;
}

void write_estimate_file(const std::string& path, const estimation::FilterOutput& out,
                         const estimation::MeasurementSet& set, const std::string& estimator,
                         const std::string& reference_path, const std::string& reference_fingerprint,
                         const std::string& model_hash, const std::string& tuning_hash,
                         const MeasurementNoiseScale& scale) {
  if (!out.ok) throw std::runtime_error(path + ": the filter stopped (" + out.error + "); not written as complete");
  io::Hdf5Writer w(path);
  w.set_format("ridesense-estimate", 1);
  w.set_attribute("/", "estimator", estimator);
  w.set_attribute("/", "reference_file", reference_path);
  w.set_attribute("/", "reference_fingerprint", reference_fingerprint);
  w.set_attribute("/", "model_hash", model_hash);
  w.set_attribute("/", "tuning_hash", tuning_hash);
  w.set_attribute("/", "imu_noise_scale", scale.imu);
  w.set_attribute("/", "deflection_noise_scale", scale.deflection);
  const std::size_t n = out.time.size();
  std::vector<std::string> names, units;
  for (int k = 0; k < reduced::kStateSize; ++k) {
    names.push_back(reduced::state_names()[k]);
    units.push_back(reduced::state_units()[k]);
  }
  std::vector<double> xs(n * reduced::kStateSize), ps(n * reduced::kStateSize);
  std::vector<std::string> var_units;
  for (const auto& u : units) var_units.push_back("(" + u + ")^2");
  for (std::size_t k = 0; k < n; ++k)
    for (int j = 0; j < reduced::kStateSize; ++j) {
      xs[k * reduced::kStateSize + j] = out.state[k][j];
      ps[k * reduced::kStateSize + j] = out.variance[k][j];
    }
  w.write_table("/estimate/time", n, 1, out.time.data(), {"t"}, {"s"});
  w.write_table("/estimate/state", n, reduced::kStateSize, xs.data(), names, units);
  w.write_table("/estimate/variance", n, reduced::kStateSize, ps.data(), names, var_units);
  const std::size_t m = out.update_time.size();
  const int rows = set.size();
  std::vector<std::string> meas_names, meas_units;
  for (const auto& r : set.rows) {
    meas_names.push_back(r.name());
    const bool accel = r.component == Component::kAccelerometerLateral || r.component == Component::kAccelerometerVertical;
    const bool gyro = r.component == Component::kGyroscopeRoll || r.component == Component::kGyroscopePitch;
    meas_units.push_back(accel ? "m/s^2" : gyro ? "rad/s" : "m");
  }
  std::vector<double> nu(m * rows), sv(m * rows);
  for (std::size_t k = 0; k < m; ++k)
    for (int j = 0; j < rows; ++j) {
      nu[k * rows + j] = out.innovation[k][j];
      sv[k * rows + j] = out.innovation_variance[k][j];
    }
  std::vector<std::string> sv_units;
  for (const auto& u : meas_units) sv_units.push_back("(" + u + ")^2");
  w.write_table("/innovation/time", m, 1, out.update_time.data(), {"t"}, {"s"});
  w.write_table("/innovation/innovation", m, rows, nu.data(), meas_names, meas_units);
  w.write_table("/innovation/variance", m, rows, sv.data(), meas_names, sv_units);
  w.write_table("/innovation/nis", m, 1, out.nis.data(), {"nis"}, {"-"});
  w.commit();
}

}  // namespace ridesense::pipeline
