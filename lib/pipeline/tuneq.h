// tuneq: the noise covariances of both estimators (paper section 4.3; SPEC section 8).
//   R: sensor rows from Table 5 (the sensors config), constraint rows from the f* residual
//      variance of the model, dummy rows from the options;
//   Q: maximum joint likelihood, eq. 63, over the calibration runs' truth;
//   sigma^2(zr_dot): eq. 64, then a golden-section search on a log scale for the lowest mean
//      (loaded-radius + contact-height) RMSE over the calibration runs, per estimator;
//   optionally (ridesense variant, tuneq --q-scale): then Q scaled by the alpha that makes the
//      filter consistent on the calibration runs (median of the runs' mean NEES / 30 = 1;
//      TuneOptions::scale_process_noise).
#pragma once

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

#include "estimation/tuning.h"
#include "io/reference_file.h"
#include "reduced/reduced_model.h"
#include "vehicle/sensors.h"

namespace ridesense::pipeline {

struct TuneOptions {
  double zcg_dummy_variance = 1e-4;   ///< [m^2] (sigma 1 cm)
  double zr_dummy_variance = 1e-3;    ///< [m^2] (sigma 3.2 cm)
  double initial_variance_position = 1e-6;  ///< P0 diagonal for z, dl, zr
  double initial_variance_rate = 1e-4;      ///< P0 diagonal for the rates
  int search_iterations = 10;         ///< golden-section iterations
  double search_decades = 3.0;        ///< search sigma^2 in eq64 * 10^[-d, +d]
  bool optimise = true;               ///< false: keep the eq. 64 value
  /// Ridesense variant only (the paper's filter is never scaled; tuneq --q-scale): after the
  /// sigma^2 search, multiply Q by the alpha in [1, 1000] at which the median over the
  /// calibration runs of the run's mean NEES / 30 is 1 (bisection on log10 alpha,
  /// scale_iterations steps; alpha = 1 if the filter is not overconfident at 1). Q of eq. 63 is
  /// the covariance of one step's model error; the errors are correlated from step to step, so
  /// as white noise it is too small, and the filter overconfident. Off by default: measured on a
  /// full reproduction it makes both estimators consistent and Tables 10-11 better, but
  /// estimator 2 worse on the perturbed models (docs/estimator.md, "Consistent Q").
  bool scale_process_noise = false;
  int scale_iterations = 8;
  std::string variant = "ridesense";  ///< estimator variant (estimation::filter_variant)
  int jobs = 1;
  /// Empty if valid, else a one-line reason naming the tuneq flag and the value:
  /// "--zcg-variance: must be a finite number > 0 (got 0)".
  std::string validate() const;
};

/// Which reference runs tuneq calibrates on: `ids` (scenario ids, each the file
/// pipeline::reference_path(data, id)) if not empty, else every `every`-th file (>= 1) of the
/// sorted folder `data` from index `offset`.
struct CalibrationSelection {
  std::string data;
  std::vector<std::string> ids;
  std::size_t every = 4;
  std::size_t offset = 0;
};

/// The selected runs, read and checked (io::Hdf5Error for a file that cannot be read). Throws
/// std::invalid_argument if `data` is not a folder of reference files (expand_inputs), if no
/// run is selected ("--calibration-every/--calibration-offset select
/// no run") or if a run was simulated with another gravity than the first one.
std::vector<io::ReferenceFile> read_calibration_runs(const CalibrationSelection& selection);

/// Tunes both estimators on the calibration files (reference files already read); `gravity`
/// [m/s^2] is the one the runs were simulated with (ReferenceFile::gravity).
estimation::TuningParameters tune_estimators(const reduced::ReducedModel& model,
                                             const std::vector<io::ReferenceFile>& calibration,
                                             const vehicle::SensorParameters& sensors,
                                             double gravity, const TuneOptions& options,
                                             std::ostream* log = nullptr);

/// Mean over runs of the per-run errors of one estimator (runs in parallel with `jobs`).
struct MeanErrors {
  double pitch = 0, roll = 0, suspension_deflection = 0, contact_point_height = 0, loaded_radius = 0;
  int failed = 0;  ///< runs where the filter stopped
  /// With `with_nees`: the median over the runs (that did not fail) of the run's mean NEES / 30
  /// (FilterOutput::nees); 0 otherwise.
  double nees_ratio_median = 0;
};
MeanErrors mean_errors(const reduced::ReducedModel& model, const estimation::TuningParameters& tuning,
                       const estimation::EstimatorTuning& estimator,
                       const std::vector<io::ReferenceFile>& runs, double gravity, int jobs, bool with_nees = false);

}  // namespace ridesense::pipeline
