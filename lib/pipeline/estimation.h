// The estimator over reference files: measurement vectors from the sensor tables, the truth
// state of eq. 53 from the reference truth, EKF settings from a tuning, per-run RMSE (paper
// section 5), estimate files (SPEC section 5).
#pragma once

#include <array>
#include <optional>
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

/// Where an estimate came from: recorded in its file, checked by `evaluate`.
struct EstimateProvenance {
  std::string scenario_id;            ///< the reference run's id
  std::string estimator;              ///< "imu" or "imu+deflection"
  std::string reference_file;         ///< path of the reference file as given to ekf-run
  std::string reference_fingerprint;  ///< its fingerprint (io::reference_fingerprint)
  std::string model_hash, tuning_hash;
  std::string tuning_overrides;       ///< TuningOverrides::describe(), "" for none
  MeasurementNoiseScale noise;
};

/// Format name and version of estimate files (SPEC section 5).
inline constexpr const char* kEstimateFormat = "ridesense-estimate";
inline constexpr int kEstimateFormatVersion = 2;

/// Writes an estimate file (temp + rename, status last): /estimate/{time,state,variance},
/// /innovation/{time,innovation,variance,nis}, root attributes from `provenance`. With
/// `states_only` only /estimate/{time,state} (half the size; for sweeps, where only the errors
/// are evaluated); root attribute "contents" says which ("full" or "states").
void write_estimate_file(const std::string& path, const estimation::FilterOutput& out,
                         const estimation::MeasurementSet& set, const EstimateProvenance& provenance,
                         bool states_only = false);

/// An estimate file read back: the provenance and the estimated states (eq. 53) at 1 kHz.
struct EstimateFile {
  std::string path;
  EstimateProvenance provenance;
  std::vector<double> time;                 ///< [s]
  std::vector<reduced::StateVec> state;     ///< x_hat at each time
};

/// Reads and checks an estimate file (format, version, status complete, 30 state columns in the
/// order of reduced::state_names(), time rows equal to state rows). Throws io::Hdf5Error.
EstimateFile read_estimate_file(const std::string& path);

}  // namespace ridesense::pipeline
