#include "pipeline/estimation.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "evaluation/metrics.h"
#include "evaluation/table.h"
#include "io/hdf5_file.h"
#include "pipeline/evaluate.h"

namespace ridesense::pipeline {
namespace {

using estimation::Component;
using reduced::StateIndex;

std::string format_double(double v) { return evaluation::format_number(v, evaluation::kExactDigits); }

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
  s.variant = estimation::filter_variant(tuning.variant);
  s.initial_state = model.static_state();
  s.initial_covariance = estimation::StateMat::Zero();
  for (int k = 0; k < reduced::kStateSize; ++k)
    s.initial_covariance(k, k) = k < StateIndex::kZ ? tuning.initial_variance_rate : tuning.initial_variance_position;
  if (const std::string reason = s.validate(); !reason.empty())
    throw std::invalid_argument("tuning of '" + estimator.name + "': " + reason);
  return s;
}

RunErrors run_errors(const estimation::FilterOutput& out, const estimation::TruthRun& truth) {
  return run_errors(out.state, truth);
}

RunErrors run_errors(const std::vector<reduced::StateVec>& estimate, const estimation::TruthRun& truth) {
  const std::size_t n = std::min(estimate.size(), truth.size());
  if (n == 0) throw std::invalid_argument("run_errors: no samples");
  // The errors `evaluate` computes (compare_runs), of the states' signals over the common samples.
  auto signals = [n](const std::vector<reduced::StateVec>& states) {
    const std::vector<double> time(n, 0.0);  // absolute errors do not use the times
    return states.size() == n ? ride_signals(time, states)
                              : ride_signals(time, std::vector<reduced::StateVec>(states.begin(), states.begin() + n));
  };
  const RunComparison c = compare_runs(signals(estimate), signals(truth));
  auto rmse = [&c](Metric m) { return c.rmse[static_cast<int>(m)]; };
  RunErrors e;
  e.pitch = rmse(Metric::kPitch);
  e.roll = rmse(Metric::kRoll);
  e.suspension_deflection = rmse(Metric::kSuspensionDeflection);
  e.contact_point_height = rmse(Metric::kContactPointHeight);
  e.loaded_radius = rmse(Metric::kLoadedRadius);
  return e;
}

bool TuningOverrides::empty() const {
  return !contact_rate_variance && !zr_dummy_variance && !zcg_dummy_variance;
}

std::string TuningOverrides::validate() const {
  const std::pair<const char*, const std::optional<double>*> entries[] = {
      {"contact_rate_variance", &contact_rate_variance},
      {"zr_dummy_variance", &zr_dummy_variance},
      {"zcg_dummy_variance", &zcg_dummy_variance}};
  for (const auto& [name, value] : entries)
    if (*value && !(std::isfinite(**value) && **value > 0.0))
      return std::string(name) + " must be finite and > 0, got " + format_double(**value);
  return "";
}

std::string TuningOverrides::describe() const {
  std::string out;
  auto add = [&](const char* name, const std::optional<double>& v) {
    if (!v) return;
    if (!out.empty()) out += ' ';
    out += std::string(name) + "=" + format_double(*v);
  };
  add("contact_rate_variance", contact_rate_variance);
  add("zr_dummy_variance", zr_dummy_variance);
  add("zcg_dummy_variance", zcg_dummy_variance);
  return out;
}

estimation::TuningParameters apply_tuning_overrides(estimation::TuningParameters tuning,
                                                    const TuningOverrides& overrides) {
  if (const std::string reason = overrides.validate(); !reason.empty())
    throw std::invalid_argument("tuning overrides: " + reason);
  for (auto& e : tuning.estimators) {
    if (overrides.contact_rate_variance) {
      estimation::set_contact_rate_variance(&e.process_noise, *overrides.contact_rate_variance);
      e.contact_rate_variance = *overrides.contact_rate_variance;
    }
    for (std::size_t k = 0; k < e.measurement_rows.size() && k < e.noise_variance.size(); ++k) {
      const std::string& row = e.measurement_rows[k];
      if (overrides.zr_dummy_variance && row.rfind("zr_dummy_", 0) == 0) {
        e.noise_variance[k] = *overrides.zr_dummy_variance;
        e.noise_source[k] = "override";
      }
      if (overrides.zcg_dummy_variance && row == "z_CG_dummy") {
        e.noise_variance[k] = *overrides.zcg_dummy_variance;
        e.noise_source[k] = "override";
      }
    }
  }
  if (overrides.zr_dummy_variance) tuning.zr_dummy_variance = *overrides.zr_dummy_variance;
  if (overrides.zcg_dummy_variance) tuning.zcg_dummy_variance = *overrides.zcg_dummy_variance;
  return tuning;
}

void write_estimate_file(const std::string& path, const estimation::FilterOutput& out,
                         const estimation::MeasurementSet& set, const EstimateProvenance& provenance,
                         bool states_only) {
  if (!out.ok) throw std::runtime_error(path + ": the filter stopped (" + out.error + "); not written as complete");
  io::Hdf5Writer w(path);
  w.set_format(kEstimateFormat, kEstimateFormatVersion);
  w.set_attribute("/", "scenario_id", provenance.scenario_id);
  w.set_attribute("/", "estimator", provenance.estimator);
  w.set_attribute("/", "reference_file", provenance.reference_file);
  w.set_attribute("/", "reference_fingerprint", provenance.reference_fingerprint);
  w.set_attribute("/", "model_hash", provenance.model_hash);
  w.set_attribute("/", "tuning_hash", provenance.tuning_hash);
  w.set_attribute("/", "tuning_overrides", provenance.tuning_overrides);
  w.set_attribute("/", "imu_noise_scale", provenance.noise.imu);
  w.set_attribute("/", "deflection_noise_scale", provenance.noise.deflection);
  w.set_attribute("/", "contents", states_only ? "states" : "full");
  const std::size_t n = out.time.size();
  std::vector<std::string> names, units;
  for (int k = 0; k < reduced::kStateSize; ++k) {
    names.push_back(reduced::state_names()[k]);
    units.push_back(reduced::state_units()[k]);
  }
  if (out.state.size() != n || (!states_only && out.variance.size() != n))
    throw std::invalid_argument(path + ": " + std::to_string(out.state.size()) + " states and " +
                                std::to_string(out.variance.size()) + " variances for " +
                                std::to_string(n) + " times");
  std::vector<double> xs(n * reduced::kStateSize), ps(states_only ? 0 : n * reduced::kStateSize);
  std::vector<std::string> var_units;
  for (const auto& u : units) var_units.push_back("(" + u + ")^2");
  for (std::size_t k = 0; k < n; ++k)
    for (int j = 0; j < reduced::kStateSize; ++j) {
      xs[k * reduced::kStateSize + j] = out.state[k][j];
      if (!states_only) ps[k * reduced::kStateSize + j] = out.variance[k][j];
    }
  w.write_table("/estimate/time", n, 1, out.time.data(), {"t"}, {"s"});
  w.write_table("/estimate/state", n, reduced::kStateSize, xs.data(), names, units);
  if (states_only) {
    w.commit();
    return;
  }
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
  if (out.nees.size() == m)  // with truth: the NEES of the 30 states after each update
    w.write_table("/innovation/nees", m, 1, out.nees.data(), {"nees"}, {"-"});
  w.commit();
}

EstimateFile read_estimate_file(const std::string& path) {
  const io::Hdf5Reader r(path);
  r.require_format(kEstimateFormat, kEstimateFormatVersion);
  EstimateFile f;
  f.path = path;
  EstimateProvenance& p = f.provenance;
  p.scenario_id = r.string_attribute("/", "scenario_id");
  p.estimator = r.string_attribute("/", "estimator");
  p.reference_file = r.string_attribute("/", "reference_file");
  p.reference_fingerprint = r.string_attribute("/", "reference_fingerprint");
  p.model_hash = r.string_attribute("/", "model_hash");
  p.tuning_hash = r.string_attribute("/", "tuning_hash");
  p.tuning_overrides = r.string_attribute("/", "tuning_overrides");
  p.noise.imu = r.double_attribute("/", "imu_noise_scale");
  p.noise.deflection = r.double_attribute("/", "deflection_noise_scale");
  std::vector<std::string> names(reduced::state_names().begin(), reduced::state_names().end());
  const io::Table time = r.read_table("/estimate/time", 1, 0, {"t"});
  const io::Table state = r.read_table("/estimate/state", reduced::kStateSize, time.rows, names);
  f.time = time.data;
  f.state.resize(state.rows);
  for (std::size_t k = 0; k < state.rows; ++k)
    for (int j = 0; j < reduced::kStateSize; ++j) f.state[k][j] = state.data[k * reduced::kStateSize + j];
  return f;
}

}  // namespace ridesense::pipeline
