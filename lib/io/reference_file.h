// Reference dataset files of `mbsim generate` (SPEC section 5): one HDF5 file per scenario.
//
// Layout (every table float64 [N, k], time-major, row-major, with `columns` and `units`):
//   /                 attributes: format = "ridesense-reference", format_version = 1,
//                     scenario_id, seed (uint64), tool_version, input_fingerprint, noise scales,
//                     the scenario's fields, status = "complete" (written last, by commit);
//                     a run on a road other than the half-sine also: road (events, iso8608,
//                     profile), road_spec (its canonical definition), road_class, road_gd_n0_m3,
//                     road_seed, road_symmetric ("yes"/"no"), road_fade_in_m
//   /config           vehicle_yaml, sensors_yaml, scenarios_yaml (texts as read)
//   /truth   (1 kHz)  time [N,1]; z, z_dot, z_ddot [N,7] (z_CG, phi, theta, z_FL..z_RR);
//                     strut_length, strut_rate, strut_force; contact_height, contact_rate;
//                     loaded_radius; tyre_force [N,4]; planar [N,6] (x, y, psi and rates);
//                     wheel_spin [N,8] (angles, rates); chassis_acceleration [N,3] (world);
//                     constraint_residual [N,1]; energy [N,1]; only for a vehicle with
//                     tangential tyre forces (tyre.horizontal): tyre_force_horizontal [N,8]
//                     (Fx_FL..Fx_RR, Fy_FL..Fy_RR, tyre axes, on the wheel) and
//                     tyre_deflection_horizontal [N,8] (dx_*, dy_*: contact-patch deflections)
//   /sensors (250 Hz) time [M,1]; accelerometer(_clean) [M,3] (body f_x f_y f_z);
//                     gyroscope(_clean) [M,3] (body omega); deflection(_clean) [M,4] (dl)
//   /solver           attributes: CVODE statistics, wall time, contact losses
//   /equilibrium      attributes: the static equilibrium the run started from
#pragma once

#include <optional>
#include <string>

#include "fileio/hdf5_file.h"
#include "io/config_loader.h"
#include "multibody/sensors.h"
#include "multibody/simulator.h"

namespace ridesense::io {

inline constexpr const char* kReferenceFormat = "ridesense-reference";
inline constexpr std::int64_t kReferenceVersion = 1;
inline constexpr const char* kToolVersion = RIDESENSE_VERSION;

/// Everything that determines the content of one reference file.
struct ReferenceInputs {
  const LoadedVehicle* vehicle = nullptr;
  const LoadedSensors* sensors = nullptr;
  const LoadedScenarios* scenarios = nullptr;
  const vehicle::Scenario* scenario = nullptr;
  multibody::NoiseScales noise;
  std::uint64_t seed = 0;  ///< noise seed of this run
};

/// A stable hash (16 hex digits) of the inputs: the vehicle and sensor files, the simulation
/// settings, this scenario's fields, the noise scales, the tool and format versions. Equal
/// fingerprints mean an existing complete file is up to date.
std::string reference_fingerprint(const ReferenceInputs& inputs);

/// Writes the file crash-safely (temporary file, status last, rename).
void write_reference_file(const std::string& path, const ReferenceInputs& inputs,
                          const multibody::SimulationResult& run,
                          const multibody::StaticEquilibrium& equilibrium,
                          const multibody::SensorSignals& sensors, double wall_time);

/// The fingerprint of an existing complete reference file, or nothing if the file is missing,
/// incomplete, foreign or unreadable (never throws).
std::optional<std::string> existing_reference_fingerprint(const std::string& path);

/// A reference file read back, shapes checked.
struct ReferenceFile {
  std::string path, scenario_id;
  std::string input_fingerprint;  ///< root attribute input_fingerprint (existing_reference_fingerprint())
  std::uint64_t seed = 0;
  vehicle::Scenario scenario;  ///< the run's fields, from the root attributes
  double wheelbase = 0;        ///< [m] used for the rear axle's road delay
  double gravity = 0;          ///< [m/s^2] of the vehicle config the run was simulated with
  std::string vehicle_name;    ///< `name` of the stored vehicle config (/config/vehicle_yaml)
  vehicle::SensorParameters sensors;  ///< the stored sensor config (/config/sensors_yaml)
  multibody::NoiseScales noise;       ///< the run's noise scales (noise_scale_* attributes)
  Table truth_time, z, z_dot, z_ddot, strut_length, strut_rate, strut_force, contact_height,
      contact_rate, loaded_radius, tyre_force, planar, wheel_spin, chassis_acceleration,
      constraint_residual, energy;
  Table sensor_time, accelerometer, accelerometer_clean, gyroscope, gyroscope_clean, deflection,
      deflection_clean;
  std::int64_t contact_losses = 0;
  double wall_time = 0;
  /// The root attribute input_fingerprint (reference_fingerprint() of its inputs; "" if absent).
  std::string fingerprint;
};

/// What read_reference_file reads besides the root attributes (scenario, seed, noise scales,
/// fingerprint). The tables left out stay empty (0 rows); evaluate reads only what it scores.
struct ReferenceParts {
  bool config = true;       ///< /config: gravity, vehicle_name, sensors (parses the stored YAML)
  bool all_truth = true;    ///< every /truth table; else only the ride tables below
  bool ride_truth = true;   ///< /truth/{time, z, strut_length, contact_height, loaded_radius}
  bool chassis_rates = true;  ///< /truth/{z_dot, z_ddot} (with all_truth, always)
  bool corner_rates = false;  ///< /truth/{strut_rate, contact_rate} (with all_truth, always)
  bool sensors = true;      ///< /sensors/* and the /solver attributes
};

/// Reads and checks a reference file (format, version, status, every table's shape and
/// columns). Throws Hdf5Error naming the file and what is wrong.
ReferenceFile read_reference_file(const std::string& path);
/// The same for the parts selected (each table read is checked as above; HDF5 decompresses
/// chunked, compressed datasets transparently).
ReferenceFile read_reference_file(const std::string& path, const ReferenceParts& parts);

}  // namespace ridesense::io
