// The estimate file (SPEC section 5): what ekf-run writes for one run and one estimator, and
// what evaluate and the consistency report read back. HDF5, format "ridesense-estimate" 2,
// written crash-safely through fileio/hdf5_file.h (temporary file, status last, rename):
//   /estimate/time [N, 1] s, /estimate/state [N, 30] (reduced::state_names(), eq. 53),
//   /estimate/variance [N, 30] (diag P), /innovation/{time, innovation, variance, nis, nees}
//   at the measurement updates; root attributes: the provenance below and "contents". With the
//   RTS smoother (estimation/smoother.h) also /smoothed/state [N, 30] and /smoothed/variance
//   [N, 30] (the same columns, at the same times) and the root attribute "smoother" = "rts";
//   without it no "smoother" attribute (read as "none"). Files without it stay readable.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "estimation/filter_run.h"
#include "estimation/measurement.h"
#include "estimation/smoother.h"
#include "reduced/ride_state.h"

namespace ridesense::io {

/// Multipliers of the sensor noise relative to the reference file's (1 = as recorded).
struct MeasurementNoiseScale {
  double imu = 1.0;         ///< accelerometer and gyroscope
  double deflection = 1.0;  ///< deflection sensors
};

/// Where an estimate came from: recorded in its file, checked by `evaluate`.
struct EstimateProvenance {
  std::string scenario_id;            ///< the reference run's id
  std::string estimator;              ///< "imu" or "imu+deflection"
  std::string reference_file;         ///< path of the reference file as given to ekf-run
  std::string reference_fingerprint;  ///< its fingerprint (reference_fingerprint(), io/reference_file.h)
  std::string model_hash, tuning_hash;
  std::string tuning_overrides;       ///< pipeline::TuningOverrides::describe(), "" for none
  MeasurementNoiseScale noise;
};

/// Format name and version of estimate files (SPEC section 5).
inline constexpr const char* kEstimateFormat = "ridesense-estimate";
inline constexpr int kEstimateFormatVersion = 2;

/// Who makes an estimate file durable (docs/hdf5.md, "Durability"): write_estimate_file itself
/// (an fsync of the file and its folder before it returns), or the caller, once for a whole batch
/// (io::sync_committed_files, fileio/hdf5_writer.h, after the last file: ekf-run does so). Either
/// way the file is written to a temporary name and renamed when complete.
enum class EstimateFileSync {
  kEachFile,    ///< fsync in write_estimate_file (a lone file)
  kCallerSyncs  ///< no fsync here; the caller syncs the batch before it reports success
};

/// Writes an estimate file (temp + rename, status last): /estimate/{time,state,variance},
/// /innovation/{time,innovation,variance,nis}, root attributes from `provenance`. With
/// `states_only` only /estimate/{time,state} (half the size; for sweeps, where only the errors
/// are evaluated); root attribute "contents" says which ("full" or "states"). Requires out.ok
/// (else std::runtime_error: a stopped filter's partial run is never written as complete) and
/// one state (and, unless states_only, one variance) per time (else std::invalid_argument);
/// io::Hdf5Error if writing fails. With `smoothed` (the run of smoother `smoother`, "rts"), also
/// /smoothed/state and, unless states_only, /smoothed/variance; it requires smoothed->ok and one
/// smoothed state (and variance) per time (std::invalid_argument otherwise). Tables are stored
/// with shuffle + deflate (fileio/hdf5_writer.h defaults); the same content gives the same bytes.
void write_estimate_file(const std::string& path, const estimation::FilterOutput& out,
                         const estimation::MeasurementSet& set, const EstimateProvenance& provenance,
                         bool states_only = false, const estimation::SmootherOutput* smoothed = nullptr,
                         const std::string& smoother = "rts",
                         EstimateFileSync sync = EstimateFileSync::kEachFile);

/// An estimate file read back: the provenance and the estimated states (eq. 53) at 1 kHz.
struct EstimateFile {
  std::string path;
  EstimateProvenance provenance;
  std::vector<double> time;                 ///< [s]
  std::vector<reduced::StateVec> state;     ///< x_hat at each time
  std::string smoother = "none";            ///< root attribute "smoother" ("none" if absent)
  bool has_smoothed = false;                ///< /smoothed/state present
  std::vector<reduced::StateVec> smoothed;  ///< x_n|N at each time (empty without)
  /// Root attributes filter_restarts, filter_first_restart_time [s], filter_first_restart_error,
  /// written only for a run on which the filter restarted (FilterOutput::restart_time): 0 if absent.
  std::int64_t restarts = 0;
  double first_restart_time = 0;
  std::string first_restart_error;
};

/// Reads and checks an estimate file (format, version, status complete, 30 state columns in the
/// order of reduced::state_names(), time rows equal to state rows; the same of /smoothed/state
/// when the attribute "smoother" names one). Throws io::Hdf5Error.
EstimateFile read_estimate_file(const std::string& path);

}  // namespace ridesense::io
