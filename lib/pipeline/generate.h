// `mbsim generate`: the reference dataset, one HDF5 file per scenario (SPEC sections 3-5).
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "io/config_loader.h"
#include "multibody/sensors.h"

namespace ridesense::pipeline {

struct GenerateOptions {
  std::string output_dir;             ///< created if missing
  int jobs = 1;                       ///< runs simulated in parallel (threads), >= 1
  bool force = false;                 ///< regenerate files that are complete and up to date
  multibody::NoiseScales noise;       ///< multipliers of the Table 5 noise
  std::vector<std::string> only;      ///< scenario ids to run; empty = all
  bool show_progress = false;         ///< one updating progress line (for terminals)

  /// Empty if valid, else a one-line reason naming the option.
  std::string validate() const;
};

enum class RunStatus { kDone, kSkipped, kFailed };
const char* to_string(RunStatus status);

struct RunOutcome {
  std::string id;
  std::string path;
  RunStatus status = RunStatus::kFailed;
  std::string reason;                 ///< why skipped or failed
  double wall_time = 0;               ///< [s]
  double simulated_time = 0;          ///< [s]
  int contact_losses = 0;
  double max_constraint_residual = 0; ///< [m]
  double max_energy_drop = 0;         ///< [J], energy dissipated by the dampers
  long steps = 0;
};

struct GenerateSummary {
  std::vector<RunOutcome> runs;       ///< in scenario-file order
  double wall_time = 0;               ///< [s]
  int count(RunStatus status) const;
};

/// Path of the reference file of a scenario: <dir>/<id>.h5.
std::string reference_path(const std::string& dir, const std::string& id);

/// Checks that the vehicle assembles and reaches static equilibrium; throws io::ConfigError
/// naming the vehicle file if not. Called by generate_reference_dataset before any work.
void check_vehicle_assembles(const io::LoadedVehicle& vehicle);

/// Simulates every selected scenario and writes its file; skips complete files whose input
/// fingerprint matches. Throws io::ConfigError (bad inputs) or std::invalid_argument (bad options)
/// before any file is written, std::runtime_error if the output folder cannot be written;
/// per-run failures (the solver) are reported in the summary. A failed write of a reference
/// file (a full disk) stops the command: OutputWriteError (pipeline/output_error.h), the files
/// completed before it stay complete, the failed one leaves nothing.
GenerateSummary generate_reference_dataset(const io::LoadedVehicle& vehicle,
                                           const io::LoadedSensors& sensors,
                                           const io::LoadedScenarios& scenarios,
                                           const GenerateOptions& options,
                                           std::ostream* progress = nullptr);

/// The end-of-run report: counts, per-run line for failures, wall time.
std::string format_summary(const GenerateSummary& summary);

}  // namespace ridesense::pipeline
