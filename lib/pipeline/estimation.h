// The estimator over reference files: measurement vectors from the sensor tables, the truth
// state of eq. 53 from the reference truth, EKF settings from a tuning, per-run RMSE (paper
// section 5), estimate files (SPEC section 5).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "estimation/filter_run.h"
#include "estimation/tuning.h"
#include "io/reference_file.h"
#include "reduced/reduced_model.h"

namespace ridesense::pipeline {

/// The 30-entry truth state of eq. 53 at every 1 kHz reference sample.
estimation::TruthRun truth_states(const io::ReferenceFile& ref);

/// Multipliers of the sensor noise relative to the reference file's (1 = as recorded).
struct MeasurementNoiseScale {
  double imu = 1.0;         ///< accelerometer and gyroscope
  double deflection = 1.0;  ///< deflection sensors
};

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
/// the four corners' RMSE). Units m, rad.
struct RunErrors {
  double pitch = 0, roll = 0, suspension_deflection = 0, contact_point_height = 0, loaded_radius = 0;
};
RunErrors run_errors(const estimation::FilterOutput& out, const estimation::TruthRun& truth);

/// Writes an estimate file (temp + rename, status last).
void write_estimate_file(const std::string& path, const estimation::FilterOutput& out,
                         const estimation::MeasurementSet& set, const std::string& estimator,
                         const std::string& reference_path, const std::string& reference_fingerprint,
                         const std::string& model_hash, const std::string& tuning_hash,
                         const MeasurementNoiseScale& scale);

}  // namespace ridesense::pipeline
