// The noise tuning file `models/tuning.yaml` (SPEC sections 5 and 8, paper section 4.3): for each
// estimator the process noise Q (30x30, eq. 63), the measurement noise R (one variance per
// measurement row, with how it was obtained), sigma^2(zr_dot) from eq. 64 and after the 1-D
// search, plus the dummy and initial variances and the hashes of the vehicle config and reduced
// model it was tuned for. Format, units and checks: docs/tuning_file.md.
//
// Written by `tuneq`, read by `ekf-run` and `evaluate`. Numbers are written as the shortest
// decimal text that reads back as the same double, so a tuning read back is bit for bit the
// tuning that was written. Reading checks everything (config_error.h format).
#pragma once

#include <string>

#include "estimation/tuning.h"
#include "fileio/config_error.h"

namespace ridesense::io {

/// `format:` and `version:` of the file.
inline constexpr const char* kTuningFormat = "ridesense-tuning";
inline constexpr int kTuningVersion = 1;

/// A tuning file read back and checked.
struct TuningFile {
  estimation::TuningParameters parameters;
  std::string path;  ///< file path, or display name for read_tuning_from_string
  std::string text;  ///< the YAML text as read
  std::string hash;  ///< 16 hex digits of the text (io::config_hash), for files made from it
};

/// Writes `path` crash-safely: the text goes to `<path>.tmp` in the same folder (created with its
/// parents if missing), is flushed to disk and renamed over `path`, so an existing file is never
/// left half-written. The file starts with a comment header saying what it is and that `tuneq`
/// (this RIDESENSE_VERSION) wrote it. Before anything touches the disk the text is read back with
/// every check of read_tuning_file and compared bit for bit with `parameters`.
/// Throws std::invalid_argument if the tuning would not pass those checks (a non-finite or
/// non-positive variance, a Q that is not symmetric positive semi-definite, rows/variances/sources
/// of different lengths, ...; the message holds the ConfigError), std::runtime_error naming the
/// path if the file cannot be written (no .tmp is left behind).
void write_tuning_file(const std::string& path, const estimation::TuningParameters& parameters);

/// The file text write_tuning_file writes (comment header, then the YAML document), unchecked
/// except that each estimator's measurement_rows, noise_variance and noise_source must have the
/// same length (std::invalid_argument otherwise).
std::string tuning_text(const estimation::TuningParameters& parameters);

/// Reads and checks a tuning file (docs/tuning_file.md lists the checks): format and version,
/// unknown, duplicate and missing keys, types, finite numbers, 16-hex-digit hashes, variances
/// > 0, unique calibration runs, estimator names and measurement rows, the state names of Q
/// equal to reduced::state_names() in order, Q 30x30, symmetric (relative 1e-9) and positive
/// semi-definite (eigenvalues >= -1e-12 max|Q_ij|). Throws ConfigError naming the file, line, key
/// path, value and expectation, also for a missing, unreadable, truncated or corrupt file.
TuningFile read_tuning_file(const std::string& path);
/// Same from text; `display_name` stands for the file in messages and in `path`.
TuningFile read_tuning_from_string(const std::string& text, const std::string& display_name);

/// Checks that `tuning` was made for the reduced model whose file hash is `model_hash`
/// (ReducedModelFile::hash). If not, and unless allow_mismatch, throws ConfigError naming the
/// tuning file, the line of the key `model_hash`, both hashes, and telling the user to re-run
/// tuneq or pass --allow-model-mismatch. With allow_mismatch a mismatch is accepted silently
/// (the caller compares tuning.parameters.model_hash itself if it wants to warn).
void check_tuning_matches_model(const TuningFile& tuning, const std::string& model_hash,
                                bool allow_mismatch);

/// The tuning of the estimator named `name` ("imu" = estimator 1, "imu+deflection" = estimator 2;
/// EstimatorTuning::name). Throws ConfigError naming the file, the line of `estimators`, the name
/// asked for and the names available. The reference points into `tuning`.
const estimation::EstimatorTuning& find_estimator(const TuningFile& tuning,
                                                  const std::string& name);

}  // namespace ridesense::io
