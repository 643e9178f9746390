#include "pipeline/tuneq.h"

#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>

#include "pipeline/consistency.h"
#include "pipeline/ekf_run.h"
#include "pipeline/estimation.h"
#include "pipeline/generate.h"

namespace ridesense::pipeline {
namespace {

using estimation::Component;

template <typename Work>
void parallel_for(std::size_t n, int jobs, Work work) {
  std::atomic<std::size_t> next{0};
  auto worker = [&]() {
    for (std::size_t k = next++; k < n; k = next++) work(k);
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < std::min<int>(jobs, static_cast<int>(n)); ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
}

}  // namespace

std::string TuneOptions::validate() const {
  auto problem = [](const char* flag, const char* rule, double value) {
    char b[160];
    std::snprintf(b, sizeof b, "%s: must be %s (got %g)", flag, rule, value);
    return std::string(b);
  };
  const std::pair<const char*, double> variances[] = {{"--zcg-variance", zcg_dummy_variance},
                                                      {"--zr-variance", zr_dummy_variance},
                                                      {"--p0-position", initial_variance_position},
                                                      {"--p0-rate", initial_variance_rate}};
  for (const auto& [flag, v] : variances)
    if (!(v > 0.0) || !std::isfinite(v)) return problem(flag, "a finite number > 0", v);
  if (search_iterations < 1) return problem("--iterations", ">= 1", search_iterations);
  if (scale_iterations < 1) return problem("--scale-iterations", ">= 1", scale_iterations);
  if (!(search_decades > 0.0) || !std::isfinite(search_decades))
    return problem("--decades", "a finite number > 0", search_decades);
  if (jobs < 1) return problem("--jobs", ">= 1", jobs);
  try {
    estimation::filter_variant(variant);
  } catch (const std::invalid_argument& e) {
    return std::string("--variant: ") + e.what();
  }
  return {};
}

MeanErrors mean_errors(const reduced::ReducedModel& model, const estimation::TuningParameters& tuning,
                       const estimation::EstimatorTuning& estimator,
                       const std::vector<io::ReferenceFile>& runs, double gravity, int jobs, bool with_nees) {
  std::vector<RunErrors> errors(runs.size());
  std::vector<double> nees(runs.size(), 0.0);
  std::vector<char> ok(runs.size(), 0);
  const estimation::EkfSettings settings = ekf_settings(model, tuning, estimator, gravity);
  parallel_for(runs.size(), jobs, [&](std::size_t k) {
    const auto ys = measurement_vectors(settings.measurements, runs[k], model);
    const estimation::TruthStates truth = truth_states(runs[k]);
    estimation::FilterOutput out;
    // The NEES (a 30 x 30 Cholesky per update) only where it is asked for: the Q scale's search.
    estimation::run_filter(model, settings, ys, static_cast<long>(runs[k].truth_time.rows) - 1, &out,
                           with_nees ? &truth : nullptr);
    // A run the filter only got through by restarting (the ridesense variant's divergence
    // recovery) is a failed run for the search, as before the recovery existed.
    if (!out.ok || !out.restart_time.empty()) return;
    errors[k] = run_errors(out, truth);
    double sum = 0.0;
    for (double v : out.nees) sum += v;
    nees[k] = out.nees.empty() ? 0.0 : sum / static_cast<double>(out.nees.size()) / kNeesExpected;
    ok[k] = 1;
  });
  MeanErrors m;
  int n = 0;
  std::vector<double> ratios;
  for (std::size_t k = 0; k < runs.size(); ++k) {
    if (!ok[k]) {
      ++m.failed;
      continue;
    }
    ++n;
    ratios.push_back(nees[k]);
    m.pitch += errors[k].pitch;
    m.roll += errors[k].roll;
    m.suspension_deflection += errors[k].suspension_deflection;
    m.contact_point_height += errors[k].contact_point_height;
    m.loaded_radius += errors[k].loaded_radius;
  }
  if (n > 0) {
    m.pitch /= n;
    m.roll /= n;
    m.suspension_deflection /= n;
    m.contact_point_height /= n;
    m.loaded_radius /= n;
    if (with_nees) m.nees_ratio_median = median(ratios);
  }
  return m;
}

std::vector<io::ReferenceFile> read_calibration_runs(const CalibrationSelection& selection) {
  // The folder is listed (and checked: a folder with reference files) even when ids name the runs.
  const std::vector<std::string> files = expand_inputs({selection.data});
  std::vector<io::ReferenceFile> runs;
  if (selection.ids.empty()) {
    for (std::size_t k = selection.offset; k < files.size(); k += selection.every)
      runs.push_back(io::read_reference_file(files[k]));
  } else {
    for (const auto& id : selection.ids) runs.push_back(io::read_reference_file(reference_path(selection.data, id)));
  }
  if (runs.empty()) throw std::invalid_argument("--calibration-every/--calibration-offset select no run");
  const double gravity = runs.front().gravity;  // of the vehicle config stored with the runs
  for (const auto& r : runs)
    if (r.gravity != gravity)
      throw std::invalid_argument(r.path + ": simulated with g = " + std::to_string(r.gravity) +
                                  " m/s^2, the other calibration runs with " + std::to_string(gravity));
  return runs;
}

estimation::TuningParameters tune_estimators(const reduced::ReducedModel& model,
                                             const std::vector<io::ReferenceFile>& calibration,
                                             const vehicle::SensorParameters& sensors,
                                             double gravity, const TuneOptions& options,
                                             std::ostream* log) {
  if (const std::string r = options.validate(); !r.empty()) throw std::invalid_argument(r);
  if (calibration.empty()) throw std::invalid_argument("no calibration runs");
  estimation::TuningParameters t;
  t.variant = options.variant;
  const estimation::FilterVariant variant = estimation::filter_variant(options.variant);
  t.zcg_dummy_variance = options.zcg_dummy_variance;
  t.zr_dummy_variance = options.zr_dummy_variance;
  t.initial_variance_position = options.initial_variance_position;
  t.initial_variance_rate = options.initial_variance_rate;
  std::vector<estimation::TruthRun> truth;
  for (const auto& ref : calibration) {
    t.calibration_runs.push_back(ref.scenario_id);
    truth.push_back(truth_states(ref));
  }
  const estimation::StateMat q = estimation::estimate_process_noise(model, truth, 1e-3, &t.process_noise_pairs, variant);
  const double eq64 = estimation::contact_rate_variance(truth);
  char buffer[256];
  for (int e = 1; e <= 2; ++e) {
    const estimation::MeasurementSet set = estimation::estimator_measurements(e);
    estimation::EstimatorTuning est;
    est.name = set.name;
    for (const auto& row : set.rows) {
      est.measurement_rows.push_back(row.name());
      switch (row.component) {
        case Component::kAccelerometerLateral:
        case Component::kAccelerometerVertical:
          est.noise_variance.push_back(sensors.accelerometer_noise * sensors.accelerometer_noise);
          std::snprintf(buffer, sizeof buffer, "sensor: accelerometer sigma %g m/s^2 (Table 5)", sensors.accelerometer_noise);
          break;
        case Component::kGyroscopeRoll:
        case Component::kGyroscopePitch:
          est.noise_variance.push_back(sensors.gyroscope_noise * sensors.gyroscope_noise);
          std::snprintf(buffer, sizeof buffer, "sensor: gyroscope sigma %g rad/s (Table 5)", sensors.gyroscope_noise);
          break;
        case Component::kDeflection:
          est.noise_variance.push_back(sensors.deflection_noise * sensors.deflection_noise);
          std::snprintf(buffer, sizeof buffer, "sensor: deflection sigma %g m (Table 5)", sensors.deflection_noise);
          break;
        case Component::kConstraint:
          est.noise_variance.push_back(model.parameters().corners[row.corner].constraint_residual_variance);
          std::snprintf(buffer, sizeof buffer, "f* fit residual variance of corner %d (fitmodel)", row.corner);
          break;
        case Component::kCentreOfGravityDummy:
          est.noise_variance.push_back(options.zcg_dummy_variance);
          std::snprintf(buffer, sizeof buffer, "dummy: configured z_CG variance");
          break;
        case Component::kContactDummy:
          est.noise_variance.push_back(options.zr_dummy_variance);
          std::snprintf(buffer, sizeof buffer, "dummy: configured contact-height variance");
          break;
      }
      est.noise_source.push_back(buffer);
    }
    est.contact_rate_variance_eq64 = eq64;
    est.process_noise = q;
    estimation::set_contact_rate_variance(&est.process_noise, eq64);
    est.contact_rate_variance = eq64;
    if (options.optimise) {
      auto objective = [&](double variance) {
        estimation::EstimatorTuning trial = est;
        estimation::set_contact_rate_variance(&trial.process_noise, variance);
        const MeanErrors m = mean_errors(model, t, trial, calibration, gravity, options.jobs);
        // The paper's objective (section 4.3): loaded radius + contact height. The ridesense
        // variant adds the suspension deflection, the third tyre-road quantity of Tables 10-11:
        // without it the search trades estimator 2's deflection for a slightly smoother road
        // (docs/estimator.md).
        const double value = m.failed > 0 ? 1e9
                             : m.loaded_radius + m.contact_point_height +
                                   (options.variant == "paper" ? 0.0 : m.suspension_deflection);
        if (log) {
          std::snprintf(buffer, sizeof buffer, "tuneq: %-15s sigma^2(zr_dot) = %.4e -> r_l %.3e, z_r %.3e, dl %.3e: objective %.4e m%s\n",
                        est.name.c_str(), variance, m.loaded_radius, m.contact_point_height, m.suspension_deflection, value,
                        m.failed ? " (filter failed)" : "");
          *log << buffer << std::flush;
        }
        return value;
      };
      const double factor = std::pow(10.0, options.search_decades);
      est.contact_rate_variance = estimation::minimise_log_scale(
          objective, eq64 / factor, eq64 * factor, options.search_iterations, &est.search);
      estimation::set_contact_rate_variance(&est.process_noise, est.contact_rate_variance);
    }
    if (options.scale_process_noise && options.variant != "paper") {
      const estimation::StateMat unscaled = est.process_noise;
      auto nees_at = [&](double alpha) {
        estimation::EstimatorTuning trial = est;
        trial.process_noise = alpha * unscaled;
        const MeanErrors m = mean_errors(model, t, trial, calibration, gravity, options.jobs, true);
        // A failed run counts as overconfident: the bisection then looks at larger alpha (the
        // tuning file, which takes no infinity, records 1e9 for it).
        const double ratio = m.failed > 0 ? std::numeric_limits<double>::infinity() : m.nees_ratio_median;
        est.scale_search.emplace_back(alpha, m.failed > 0 ? 1e9 : ratio);
        if (log) {
          std::snprintf(buffer, sizeof buffer, "tuneq: %-15s Q x %.4g -> median NEES / 30 = %.4g%s\n", est.name.c_str(),
                        alpha, m.nees_ratio_median, m.failed ? " (filter failed)" : "");
          *log << buffer << std::flush;
        }
        return ratio;
      };
      // Bisection on log10 alpha in [0, 3] for median NEES / 30 = 1 (it falls as Q grows); the
      // bound 1000 if the filter is still overconfident there.
      double alpha = 1.0;
      if (nees_at(1.0) > 1.0) {
        alpha = 1000.0;
        if (nees_at(alpha) <= 1.0) {
          double lo = 0.0, hi = 3.0;
          for (int k = 0; k < options.scale_iterations; ++k) {
            const double mid = 0.5 * (lo + hi);
            (nees_at(std::pow(10.0, mid)) > 1.0 ? lo : hi) = mid;
          }
          alpha = std::pow(10.0, hi);
        }
      }
      est.process_noise_scale = alpha;
      est.process_noise = alpha * unscaled;
    }
    t.estimators.push_back(est);
  }
  return t;
}

}  // namespace ridesense::pipeline
