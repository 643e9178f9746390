// Noise covariance tuning (paper section 4.3, eqs. 63-64; SPEC section 8).
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "estimation/ekf.h"

namespace ridesense::estimation {

using TruthRun = std::vector<reduced::StateVec>;  ///< reference states at the filter's time step

/// Q by maximum joint likelihood (eq. 63): (1/N) sum (x_k - f(x_{k-1})) (x_k - f(x_{k-1}))^T over
/// every consecutive pair of every run, f the filter's 1 ms time update (of `variant`). `pairs`
/// gets N.
StateMat estimate_process_noise(const reduced::ReducedModel& model, const std::vector<TruthRun>& runs,
                                double dt, long* pairs = nullptr,
                                const FilterVariant& variant = FilterVariant{});

/// sigma^2(zr_dot) of eq. 64: the mean over the four wheels and all samples of
/// (z_i_dot - zr_i_dot)^2 [m^2/s^2].
double contact_rate_variance(const std::vector<TruthRun>& runs);

/// Sets the contact-rate block of Q: zr_dot_i variances to `variance`, their covariances with
/// every other entry to zero (the loaded radius as an independent random walk per wheel).
void set_contact_rate_variance(StateMat* q, double variance);

/// Minimises f over [lo, hi] on a log10 scale by golden-section search (f assumed unimodal
/// there); `evaluations` receives every (x, f(x)) tried. Returns the best x found. Requires
/// 0 < lo < hi (InternalError otherwise).
double minimise_log_scale(const std::function<double(double)>& f, double lo, double hi,
                          int iterations, std::vector<std::pair<double, double>>* evaluations);

}  // namespace ridesense::estimation

namespace ridesense::estimation {

/// The tuned noise of one estimator (what tuneq writes, what ekf-run reads).
struct EstimatorTuning {
  std::string name;                        ///< "imu" (estimator 1) or "imu+deflection" (estimator 2)
  std::vector<std::string> measurement_rows;  ///< names of the R entries (MeasurementRow::name)
  std::vector<double> noise_variance;      ///< R diagonal, one per row [unit^2]
  std::vector<std::string> noise_source;   ///< how each R entry was obtained (sensor, f* fit, dummy)
  StateMat process_noise = StateMat::Zero();  ///< Q (eq. 63), contact-rate block set to the tuned value
  double contact_rate_variance_eq64 = 0;   ///< sigma^2(zr_dot) from eq. 64 [m^2/s^2]
  double contact_rate_variance = 0;        ///< after the 1-D search [m^2/s^2]
  std::vector<std::pair<double, double>> search;  ///< (sigma^2, objective [m]) tried
  /// The factor alpha that process_noise already includes: Q = alpha (eq. 63 with the tuned
  /// sigma^2), chosen (ridesense variant, pipeline::tune_estimators) so that the median over the
  /// calibration runs of each run's mean NEES / 30 is 1; 1 = unscaled (the paper's filter).
  double process_noise_scale = 1.0;
  std::vector<std::pair<double, double>> scale_search;  ///< (alpha, median NEES / 30) tried
};

/// Everything tuneq decided, with provenance.
struct TuningParameters {
  /// The estimator variant the tuning is for (filter_variant(); "paper" for files written before
  /// variants existed, which were all tuned on the paper's filter).
  std::string variant = "paper";
  std::string vehicle_hash;      ///< of the vehicle config the model came from
  std::string model_hash;        ///< of models/reduced.yaml (io::config_hash of its text)
  std::vector<std::string> calibration_runs;  ///< scenario ids used for Q and the search
  long process_noise_pairs = 0;  ///< N of eq. 63
  double zcg_dummy_variance = 0; ///< [m^2]
  double zr_dummy_variance = 0;  ///< [m^2]
  double initial_variance_position = 0;  ///< diag of P0 for z, dl, zr [m^2, rad^2]
  double initial_variance_rate = 0;      ///< diag of P0 for the rates [(m/s)^2, (rad/s)^2]
  std::vector<EstimatorTuning> estimators;  ///< estimator 1, estimator 2
};

}  // namespace ridesense::estimation
