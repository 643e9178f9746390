// The estimator over reference files: measurement vectors from the sensor tables, the truth
// state of eq. 53 from the reference truth, EKF settings from a tuning, per-run RMSE (paper
// section 5); the estimate files themselves are io/estimate_file.h.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "estimation/filter_run.h"
#include "estimation/tuning.h"
#include "io/estimate_file.h"
#include "io/reference_file.h"
#include "reduced/reduced_model.h"

namespace ridesense::pipeline {

// The estimate file is a format of lib/io (io/estimate_file.h); its names stay usable here.
using io::EstimateFile;
using io::EstimateProvenance;
using io::kEstimateFormat;
using io::kEstimateFormatVersion;
using io::MeasurementNoiseScale;
using io::read_estimate_file;
using io::write_estimate_file;

/// The 30-entry truth state of eq. 53 at every 1 kHz reference sample.
estimation::TruthRun truth_states(const io::ReferenceFile& ref);

/// y at every sensor sample (250 Hz) for the rows of `set`: sensors from the file, the measured
/// signals regenerated as clean + scale (measured - clean); dummies: z_CG static, h^c = 0, zr = 0.
std::vector<estimation::MeasVec> measurement_vectors(const estimation::MeasurementSet& set,
                                                     const io::ReferenceFile& ref,
                                                     const reduced::ReducedModel& model,
                                                     const MeasurementNoiseScale& scale = {});

/// EKF settings for an estimator tuning (R scaled by the noise scales squared for sensor rows).
estimation::EkfSettings ekf_settings(const reduced::ReducedModel& model,
                                     const estimation::TuningParameters& tuning,
                                     const estimation::EstimatorTuning& estimator, double gravity,
                                     const MeasurementNoiseScale& scale = {});

/// Per-run RMSE of the paper's Tables 10-11 (deflection, contact height, loaded radius: mean of
/// the four corners' RMSE). Units m, rad. Computed by compare_runs (pipeline/evaluate.h), the
/// errors `evaluate` gives, over the samples estimate and truth have in common.
struct RunErrors {
  double pitch = 0, roll = 0, suspension_deflection = 0, contact_point_height = 0, loaded_radius = 0;
};
RunErrors run_errors(const estimation::FilterOutput& out, const estimation::TruthRun& truth);
/// The same from the estimated states alone (e.g. read back from an estimate file).
RunErrors run_errors(const std::vector<reduced::StateVec>& estimate, const estimation::TruthRun& truth);

/// Changes to a tuning for the tuning-sensitivity sweep (paper section 5.3, Figs. 16-18): each
/// set entry replaces the tuned value in every estimator.
struct TuningOverrides {
  std::optional<double> contact_rate_variance;  ///< sigma^2(zr_dot), the Q entries of zr_dot [m^2/s^2]
  std::optional<double> zr_dummy_variance;      ///< R of the four contact-height dummies [m^2]
  std::optional<double> zcg_dummy_variance;     ///< R of the z_CG dummy [m^2]

  bool empty() const;
  /// Empty if every set value is finite and > 0, else a one-line reason naming the option.
  std::string validate() const;
  /// "" when empty, else e.g. "contact_rate_variance=0.01 zr_dummy_variance=0.0001" (%.17g).
  std::string describe() const;
};

/// `tuning` with the overrides applied (Q via estimation::set_contact_rate_variance, R entries
/// by row name). Throws std::invalid_argument if validate() fails.
estimation::TuningParameters apply_tuning_overrides(estimation::TuningParameters tuning,
                                                    const TuningOverrides& overrides);

}  // namespace ridesense::pipeline
