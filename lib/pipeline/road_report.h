// The random-road study (docs/roads.md, "The random-road study"): how well each estimator (and
// the RTS smoother) reconstructs an ISO 8608 road, and which class it finds.
//
// Per run and estimate, from the contact heights z_r,i of the four corners (estimate against the
// reference truth, 1 kHz, after the lead-in and the road's fade-in):
//   contact-height RMSE [m], and RMSE / RMS of the true contact height [-];
//   the coherence of estimate and truth against frequency, and the band where it is >= 0.8 at all
//   four corners (evaluation::assess_road per corner; the band's ends are the largest lower and
//   smallest upper end of the corners' bands);
//   the NRMSE inside each corner's band, sqrt(∫ P_err / ∫ P_true) (mean of the corners);
//   the share of the target band's (1-15 Hz) frequency bins where the coherence is >= 0.8, and
//   the NRMSE over that fixed band;
//   the ISO 8608 class of the estimated profile: Gd(n0) fitted with w = 2 on each corner's spatial
//   PSD over the valid band mapped to n = f / v and limited to 0.011-2.83 cycles/m, geometric
//   mean of the corners, class by the standard's bounds (math/iso8608.h); the same for the truth.
// and, as for the paper's matrix, the RMSE of deflection, loaded radius, pitch and roll.
//
// Results layout: <results>/random/<estimator>/<id>.h5 (ekf-run over <reference>/, the reference
// folder of scenarios/random.yaml, by default data/random).
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/evaluate.h"
#include "pipeline/report.h"

namespace ridesense::pipeline {

/// One estimate of one random-road run, scored.
struct RoadRunScore {
  std::string id, estimator, path;
  vehicle::Scenario scenario;
  double contact_rmse = 0.0;        ///< [m], mean of the corners
  double contact_nrmse = 0.0;       ///< [-], RMSE / RMS of the true contact height, mean of the corners
  double band_lo = 0.0, band_hi = 0.0;  ///< [Hz], coherence >= 0.8 at every corner (0, 0: none)
  double band_nrmse = 0.0;          ///< [-], inside each corner's band, mean of the corners
  double target_share = 0.0;        ///< [-], share of the 1-15 Hz bins with coherence >= 0.8, mean of the corners
  double target_nrmse = 0.0;        ///< [-], sqrt(∫ P_err / ∫ P_true) over 1-15 Hz, mean of the corners
  double true_gd_n0 = 0.0, estimated_gd_n0 = 0.0;  ///< [m^3], fitted, geometric mean of the corners
  char true_class = '?', estimated_class = '?';    ///< of the fits ('?' if no band to fit in)
  RunComparison errors;             ///< deflection, loaded radius, pitch, roll (evaluate_run)
  /// Mean over the corners of the PSDs [m^2/Hz] and coherence, at `frequency` [Hz] (figures).
  std::vector<double> frequency, psd_true, psd_estimate, coherence;
};

/// Scores the estimate files (and, for files with smoothed states, the smoother as estimator
/// "<estimator>+rts") against `references`, options.jobs files at a time (the result does not
/// depend on it). Throws like evaluate_estimates.
std::vector<RoadRunScore> score_road_runs(const std::vector<std::string>& estimate_files,
                                          ReferenceSet& references, const EvaluateOptions& options);

/// The report section "random_roads": per-group tables (by class and by speed, every estimator),
/// the coherence and PSD ratio against frequency per estimator and class (CSV: every bin), the
/// class confusion tables and the per-run CSV. "not run" if `results_dir` has no estimates
/// or `reference_dir` is missing.
/// `jobs`: files scored in parallel (as score_road_runs).
ReportSection random_road_section(const std::filesystem::path& results_dir,
                                  const std::string& reference_dir, Report* report,
                                  std::ostream* log, int jobs = 1);

}  // namespace ridesense::pipeline
