// The fitted reduced-order model file `models/reduced.yaml` (SPEC sections 5 and 6): every
// coefficient of reduced::ReducedModelParameters, the fit domain, the fit residuals and the hash
// of the vehicle config it was fitted to. Format, units and checks: docs/reduced_model_file.md.
//
// Written by `fitmodel`, read by every later stage (tuneq, ekf-run, evaluate). Numbers are
// written as the shortest decimal text that reads back as the same double, so a model read back
// is bit for bit the model that was written. Reading checks everything (config_error.h format).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "fileio/config_error.h"
#include "io/config_loader.h"
#include "reduced/reduced_model.h"

namespace ridesense::io {

/// `format:` and `version:` of the file.
inline constexpr const char* kReducedModelFormat = "ridesense-reduced-model";
inline constexpr int kReducedModelVersion = 1;

/// What the fit records besides the coefficients (written to the file, shown by tools).
struct FitProvenance {
  std::string vehicle_path;  ///< the vehicle config as given to fitmodel (non-empty)
  std::string vehicle_hash;  ///< 16 lower-case hex digits: io::config_hash of the vehicle YAML text
  std::string tool_version;  ///< RIDESENSE_VERSION of fitmodel (non-empty)

  /// Domain of the isolated corner sweeps (multibody::sweep_corner_travel): wheel-centre travel
  /// z_i - z_i,static [m] from travel_min to travel_max (travel_min < travel_max), travel_points
  /// (>= 2) evenly spaced points, chassis held at static equilibrium.
  double travel_min = 0, travel_max = 0;
  int travel_points = 0;

  /// f* domain: half-widths (>= 0) of the extended sampling around static equilibrium of
  /// z_CG [m], phi [rad], theta [rad] and the wheel heights z_i [m]; constraint_samples (at least
  /// the 15 coefficients of f*) samples drawn with constraint_seed.
  double constraint_heave = 0, constraint_roll = 0, constraint_pitch = 0, constraint_wheel = 0;
  int constraint_samples = 0;
  std::uint64_t constraint_seed = 0;

  /// Per-corner fit residuals (fitted minus multibody), rms and max abs, each >= 0, in the unit
  /// of the fitted quantity.
  struct CornerResiduals {
    double motion_ratio_rms = 0, motion_ratio_max = 0;  ///< MR_i [-]
    /// M_r^-1 entries (z_CG, 3+i), (phi, 3+i), (theta, 3+i), (3+i, 3+i)
    /// [1/kg, 1/(kg m), 1/(kg m), 1/kg]
    std::array<double, 4> inverse_mass_rms{}, inverse_mass_max{};
    double constraint_rms = 0, constraint_max = 0;  ///< f*_i [m]
  };
  std::array<CornerResiduals, 4> residuals;  ///< FL, FR, RL, RR
};

/// A model file read back and checked.
struct ReducedModelFile {
  reduced::ReducedModelParameters parameters;
  FitProvenance provenance;
  std::string path;  ///< file path, or display name for read_reduced_model_from_string
  std::string text;  ///< the YAML text as read
  std::string hash;  ///< 16 hex digits of the text (io::config_hash), for files made from it
};

/// Writes `path` crash-safely: the text goes to `<path>.tmp` in the same folder (created with its
/// parents if missing), is flushed to disk and renamed over `path`, so an existing file is never
/// left half-written. Before anything touches the disk the text is read back with every check
/// of read_reduced_model_file and compared bit for bit with `parameters`/`provenance`.
/// Throws std::invalid_argument if the model would not pass those checks (e.g. a non-finite
/// coefficient, a mass matrix that is not positive definite; the message holds the ConfigError),
/// std::runtime_error naming the path if the file cannot be written (no .tmp is left behind),
/// std::logic_error if the text does not read back bit for bit (an internal error).
void write_reduced_model_file(const std::string& path,
                              const reduced::ReducedModelParameters& parameters,
                              const FitProvenance& provenance);

/// The file text write_reduced_model_file writes (comment header, then the YAML document),
/// unchecked.
std::string reduced_model_text(const reduced::ReducedModelParameters& parameters,
                               const FitProvenance& provenance);

/// Reads and checks a model file (docs/reduced_model_file.md lists the checks). Throws
/// ConfigError naming the file, line, key path, value and expectation, also for a missing,
/// unreadable, truncated or corrupt file.
ReducedModelFile read_reduced_model_file(const std::string& path);
/// Same from text; `display_name` stands for the file in messages and in `path`.
ReducedModelFile read_reduced_model_from_string(const std::string& text,
                                                const std::string& display_name);

/// Checks that `model` was fitted to `vehicle` (provenance.vehicle_hash == vehicle.hash).
/// Returns true if it was. If not: throws ConfigError naming the model file, the line of the key
/// `provenance.vehicle_hash`, both hashes and both paths, and telling the user to re-run fitmodel
/// or pass --allow-vehicle-mismatch; with allow_mismatch it returns false instead (the caller
/// should warn).
bool check_model_matches_vehicle(const ReducedModelFile& model, const LoadedVehicle& vehicle,
                                 bool allow_mismatch);

}  // namespace ridesense::io
