// tuneq: the noise covariances of both estimators (paper section 4.3; SPEC section 8).
//   R: sensor rows from Table 5 (the sensors config), constraint rows from the f* residual
//      variance of the model, dummy rows from the options;
//   Q: maximum joint likelihood, eq. 63, over the calibration runs' truth;
//   sigma^2(zr_dot): eq. 64, then a golden-section search on a log scale for the lowest mean
//      (loaded-radius + contact-height) RMSE over the calibration runs, per estimator.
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
};
MeanErrors mean_errors(const reduced::ReducedModel& model, const estimation::TuningParameters& tuning,
                       const estimation::EstimatorTuning& estimator,
                       const std::vector<io::ReferenceFile>& runs, double gravity, int jobs);

}  // namespace ridesense::pipeline
