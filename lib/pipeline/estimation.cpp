#include "pipeline/estimation.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "evaluation/metrics.h"
#include "evaluation/table.h"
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

}  // namespace ridesense::pipeline
