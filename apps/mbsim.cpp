// mbsim: the 14-dof natural-coordinate reference vehicle (paper section 2).
//   mbsim generate    reference dataset, one HDF5 file per scenario
//   mbsim static      static equilibrium of the vehicle
//   mbsim kinematics  one corner swept through its travel, chassis held (CSV)
//   mbsim summary     what a dataset folder holds
//   mbsim perturb     seeded perturbed copies of a vehicle config (paper section 5.2)
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_common.h"

#include "fileio/hdf5_file.h"
#include "fileio/text_file.h"
#include "io/config_loader.h"
#include "io/reference_file.h"
#include "io/vehicle_writer.h"
#include "multibody/static_equilibrium.h"
#include "multibody/suspension_kinematics.h"
#include "pipeline/generate.h"
#include "pipeline/mbsim_reports.h"
#include "vehicle/perturbation.h"

namespace {

using namespace ridesense;

using apps::kExitBadInput;
using apps::kExitRunFailed;

int corner_index(const std::string& name) {
  for (int i = 0; i < vehicle::kNumCorners; ++i)
    if (name == vehicle::kCornerNames[i]) return i;
  throw std::invalid_argument("--corner: expected one of FL, FR, RL, RR (got " + name + ")");
}

/// A flag's value as the user would write it: "0.1", "nan", "inf".
std::string number_text(double value) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", value);
  return b;
}

int run_summary(const std::string& folder) {
  std::vector<std::filesystem::path> files;
  if (!std::filesystem::is_directory(folder))
    throw std::invalid_argument(folder + ": not a folder");
  for (const auto& e : std::filesystem::directory_iterator(folder))
    if (e.path().extension() == ".h5") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  std::printf("%-36s %8s %10s %12s %12s %12s %8s\n", "scenario", "samples", "losses",
              "max|phi| [m]", "max dl [m]", "min dl [m]", "wall [s]");
  int bad = 0;
  for (const auto& p : files) {
    try {
      const io::ReferenceFile f = io::read_reference_file(p.string());
      double residual = 0, dl_max = -1e9, dl_min = 1e9;
      for (double v : f.constraint_residual.data) residual = std::max(residual, v);
      for (double v : f.strut_length.data) {
        dl_max = std::max(dl_max, v);
        dl_min = std::min(dl_min, v);
      }
      std::printf("%-36s %8zu %10lld %12.2e %12.4f %12.4f %8.3f\n", f.scenario_id.c_str(),
                  f.truth_time.rows, static_cast<long long>(f.contact_losses), residual, dl_max,
                  dl_min, f.wall_time);
    } catch (const std::exception& e) {
      ++bad;
      std::printf("%-36s unreadable: %s\n", p.filename().string().c_str(), e.what());
    }
  }
  std::printf("%zu file(s), %d unreadable or incomplete\n", files.size(), bad);
  return bad == 0 ? 0 : kExitRunFailed;
}

/// What `mbsim perturb` was asked for (flags checked by check_perturb_request).
struct PerturbRequest {
  std::string vehicle_path;
  std::string seed_text;  ///< as given: CLI11 would wrap "-1" to 2^64 - 1
  std::uint64_t seed = 0; ///< parsed by check_perturb_request
  std::string out;      ///< one file: the vehicle perturbed with `seed` itself
  std::string out_dir;  ///< or `sets` files <out_dir>/vehicle_p<k>.yaml, seeds derived from `seed`
  int sets = 5;
  bool sets_given = false;
  vehicle::PerturbationRanges ranges;
};

/// One line per problem, std::invalid_argument (exit 2), before any work. Sets r.seed.
void check_perturb_request(PerturbRequest& r) {
  const char* first = r.seed_text.data();
  const char* last = first + r.seed_text.size();
  const auto [end, error] = std::from_chars(first, last, r.seed);
  if (r.seed_text.empty() || !std::isdigit(static_cast<unsigned char>(r.seed_text[0])) ||
      error != std::errc() || end != last) {
    throw std::invalid_argument("perturb: --seed: expected an unsigned 64-bit decimal integer (got " +
                                r.seed_text + ")");
  }
  if (r.out.empty() == r.out_dir.empty())
    throw std::invalid_argument("perturb: give either --out FILE (one vehicle) or --out-dir DIR (--sets N vehicles)");
  if (!r.out.empty() && r.sets_given)
    throw std::invalid_argument("perturb: --sets needs --out-dir DIR, not --out FILE");
  if (r.sets < 1) throw std::invalid_argument("perturb: --sets must be >= 1 (got " + std::to_string(r.sets) + ")");
  if (const std::string why = r.ranges.validate(); !why.empty()) {
    // The reason starts with the field name; the flag is the same name with dashes.
    std::string flag = why.substr(0, why.find(' '));
    std::replace(flag.begin(), flag.end(), '_', '-');
    throw std::invalid_argument("perturb: --" + flag + why.substr(why.find(' ')));
  }
}

/// The header comment of a perturbed file: source, its hash, the seed, the ranges. No output
/// path and no time, so that the same request writes the same bytes anywhere.
std::string perturb_header(const io::LoadedVehicle& source, std::uint64_t seed, int set_index, const PerturbRequest& r) {
  const vehicle::PerturbationRanges& g = r.ranges;
  const auto factor_range = [](double half_width) {
    return "U(" + io::yaml_number(1.0 - half_width) + ", " + io::yaml_number(1.0 + half_width) + ")";
  };
  std::string seed_line = "seed: " + std::to_string(seed);
  if (set_index > 0) {
    // Not the number of sets: set k is the same vehicle whatever --sets is, and so is its file.
    seed_line += " (set " + std::to_string(set_index) + " of master seed " +
                 std::to_string(r.seed) + ": vehicle::perturbation_set_seed(" + std::to_string(r.seed) + ", " +
                 std::to_string(set_index) + "))";
  }
  return "Perturbed vehicle for the parameter-perturbation sweep (paper section 5.2, Tables 12-13),\n"
         "written by mbsim perturb (ridesense " + std::string(io::kToolVersion) + "); docs/configs.md, "
         "\"Perturbed vehicles\".\n"
         "source: " + source.path + " (stable_hash " + source.hash + ")\n" + seed_line + "\n" +
         "mass_inertia_range: " + io::yaml_number(g.mass_inertia_range) + " (every mass and moment of inertia x " +
         factor_range(g.mass_inertia_range) + "; wheel Ixx = Izz one factor)\n"
         "stiffness_damping_range: " + io::yaml_number(g.stiffness_damping_range) +
         " (spring and tyre stiffness and damping x " + factor_range(g.stiffness_damping_range) + ")\n"
         "hardpoint_sigma: " + io::yaml_number(g.hardpoint_sigma) + " m (every left-corner hardpoint coordinate + N(0, " +
         io::yaml_number(g.hardpoint_sigma) + " m), whole micrometres)\n"
         "not perturbed: gravity, spring natural lengths, tyre unloaded radii; right corners mirror the left";
}

/// `mbsim perturb`: every vehicle is perturbed, written to text, read back (bit for bit the
/// perturbed parameters) and checked to assemble before any file is written.
int run_perturb(PerturbRequest& r) {
  check_perturb_request(r);
  const io::LoadedVehicle nominal = io::load_vehicle(r.vehicle_path);
  struct Output {
    std::string path;
    std::uint64_t seed;
    std::string text;
    std::string hash;
  };
  std::vector<Output> outputs;
  const int count = r.out.empty() ? r.sets : 1;
  for (int k = 1; k <= count; ++k) {
    const int set_index = r.out.empty() ? k : 0;
    Output o;
    o.path = r.out.empty() ? (std::filesystem::path(r.out_dir) / ("vehicle_p" + std::to_string(k) + ".yaml")).string()
                           : r.out;
    o.seed = r.out.empty() ? vehicle::perturbation_set_seed(r.seed, k) : r.seed;
    const std::string what = r.out.empty() ? "set " + std::to_string(k) + " (seed " + std::to_string(o.seed) + ")"
                                           : "seed " + std::to_string(o.seed);
    vehicle::VehicleParameters perturbed = vehicle::perturb_vehicle(nominal.parameters, r.ranges, o.seed);
    perturbed.name = nominal.parameters.name + "_perturbed_" + std::to_string(o.seed);
    o.text = io::vehicle_yaml(perturbed, perturb_header(nominal, o.seed, set_index, r));
    try {
      const io::LoadedVehicle back = io::load_vehicle_from_string(o.text, o.path);
      if (const std::string diff = io::first_vehicle_difference(perturbed, back.parameters); !diff.empty())
        throw std::logic_error("the written text does not read back exactly: " + diff);
      pipeline::check_vehicle_assembles(back);
      o.hash = back.hash;
    } catch (const std::exception& e) {
      // Not a bad flag: this draw gives an unusable vehicle (exit 1); nothing is written.
      throw std::runtime_error("perturb: " + what + ": the perturbed vehicle is unusable, no file written: " + e.what());
    }
    outputs.push_back(std::move(o));
  }
  for (const Output& o : outputs) {
    io::write_file_atomically(o.path, o.text, "vehicle file");
    std::printf("mbsim perturb: wrote %s (seed %llu, hash %s)\n", o.path.c_str(),
                static_cast<unsigned long long>(o.seed), o.hash.c_str());
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "mbsim: the 14-dof multibody reference vehicle in natural coordinates (double wishbones, "
      "R-matrix formulation, SUNDIALS CVODE), ISA Transactions 172 (2026) 83-104, section 2."};
  app.require_subcommand(1);
  std::string vehicle_path = "configs/vehicle.yaml";

  auto* gen = app.add_subcommand(
      "generate",
      "Simulate every scenario of a scenario file from static equilibrium and write one HDF5 "
      "reference file per scenario (truth at 1 kHz, IMU and deflection sensors at 250 Hz, clean "
      "and noisy). Complete files whose inputs are unchanged are skipped.");
  std::string sensors_path = "configs/sensors.yaml", scenarios_path = "scenarios/paper.yaml";
  pipeline::GenerateOptions options;
  options.output_dir = "data/reference";
  options.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  gen->add_option("--vehicle", vehicle_path, "vehicle config (paper Tables 1-3)")->capture_default_str();
  gen->add_option("--sensors", sensors_path, "sensor config (paper Table 5, master seed)")->capture_default_str();
  gen->add_option("--scenarios", scenarios_path, "scenario file (paper Table 4 matrix or single runs)")->capture_default_str();
  gen->add_option("-o,--out", options.output_dir, "output folder")->capture_default_str();
  gen->add_option("-j,--jobs", options.jobs, "runs simulated in parallel")->capture_default_str();
  gen->add_flag("--force", options.force, "regenerate files that are complete and up to date");
  gen->add_option("--only", options.only, "scenario ids to run (default: all)");
  gen->add_option("--accelerometer-noise-scale", options.noise.accelerometer,
                  "multiplier of the accelerometer noise sigma")->capture_default_str();
  gen->add_option("--gyroscope-noise-scale", options.noise.gyroscope,
                  "multiplier of the gyroscope noise sigma")->capture_default_str();
  gen->add_option("--deflection-noise-scale", options.noise.deflection,
                  "multiplier of the deflection-sensor noise sigma")->capture_default_str();
  bool quiet = false;
  gen->add_flag("-q,--quiet", quiet, "no progress line");

  auto* stat = app.add_subcommand("static", "Print the static equilibrium on a flat road (solved by Newton, not settled).");
  stat->add_option("--vehicle", vehicle_path, "vehicle config")->capture_default_str();
  double speed = 0.0;
  stat->add_option("--speed", speed, "forward speed [m/s] (sets the wheel spin)")->capture_default_str();

  auto* kin = app.add_subcommand(
      "kinematics",
      "Sweep one corner through its travel with the chassis held at static equilibrium; print "
      "CSV: strut length, motion ratio, lever arms, wheel-centre shifts, camber change.");
  kin->add_option("--vehicle", vehicle_path, "vehicle config")->capture_default_str();
  std::string corner = "FL";
  double travel_min = -0.08, travel_max = 0.08;
  int points = 33;
  std::string csv_path;
  kin->add_option("--corner", corner, "FL, FR, RL or RR")->capture_default_str();
  kin->add_option("--min", travel_min, "lowest travel [m] (rebound < 0)")->capture_default_str();
  kin->add_option("--max", travel_max, "highest travel [m] (bump > 0)")->capture_default_str();
  kin->add_option("--points", points, "number of points")->capture_default_str()->check(CLI::Range(2, 100000));
  kin->add_option("-o,--output", csv_path, "CSV file (default: standard output)");

  auto* sum = app.add_subcommand("summary", "Check and summarise the reference files of a folder.");
  std::string folder = "data/reference";
  sum->add_option("folder", folder, "dataset folder")->capture_default_str();

  auto* per = app.add_subcommand(
      "perturb",
      "Write seeded perturbed copies of a vehicle config for the parameter-perturbation sweep "
      "(paper section 5.2, Tables 12-13): every mass and inertia x U(1-a, 1+a), spring and tyre "
      "stiffness and damping x U(1-b, 1+b), every hardpoint coordinate + N(0, sigma^2), each "
      "independently (docs/configs.md, \"Perturbed vehicles\"). Each vehicle is checked to "
      "read back exactly and to assemble before any file is written.");
  PerturbRequest perturb;
  per->add_option("--vehicle", vehicle_path, "nominal vehicle config")->capture_default_str();
  per->add_option("--seed", perturb.seed_text, "seed (unsigned 64-bit); with --out-dir the master seed of the sets")->required()->type_name("UINT64");
  per->add_option("-o,--out", perturb.out, "write one perturbed vehicle (seed --seed) to this file");
  per->add_option("--out-dir", perturb.out_dir, "write --sets vehicles DIR/vehicle_p1.yaml ... (seeds derived from --seed and the set index)");
  auto* sets_option = per->add_option("--sets", perturb.sets, "number of perturbed vehicles with --out-dir")->capture_default_str();
  per->add_option("--mass-inertia-range", perturb.ranges.mass_inertia_range, "a: masses and inertias x U(1-a, 1+a)")->capture_default_str();
  per->add_option("--stiffness-damping-range", perturb.ranges.stiffness_damping_range, "b: spring and tyre stiffness and damping x U(1-b, 1+b)")->capture_default_str();
  per->add_option("--hardpoint-sigma", perturb.ranges.hardpoint_sigma, "sigma [m] of the normal offset of every hardpoint coordinate")->capture_default_str();

  if (const int status = apps::parse_command_line(app, "mbsim", argc, argv); status >= 0) return status;
  try {
    if (*gen) {
      const io::LoadedVehicle vehicle = io::load_vehicle(vehicle_path);
      const io::LoadedSensors sensors = io::load_sensors(sensors_path);
      const io::LoadedScenarios scenarios =
          io::load_scenarios(scenarios_path, vehicle.parameters.wheelbase());
      options.show_progress = !quiet && isatty(STDERR_FILENO);
      const pipeline::GenerateSummary summary =
          pipeline::generate_reference_dataset(vehicle, sensors, scenarios, options, &std::cerr);
      std::cout << pipeline::format_summary(summary);
      return summary.count(pipeline::RunStatus::kFailed) == 0 ? 0 : kExitRunFailed;
    }
    if (*stat) {
      if (!std::isfinite(speed))
        throw std::invalid_argument("--speed: must be a finite number (got " + number_text(speed) + ")");
      const io::LoadedVehicle vehicle = io::load_vehicle(vehicle_path);
      pipeline::check_vehicle_assembles(vehicle);
      const multibody::VehicleModel model(vehicle.parameters);
      multibody::VehicleData data(model);
      multibody::StaticEquilibriumOptions eq_options;
      eq_options.forward_speed = speed;
      const multibody::StaticEquilibrium eq = multibody::solve_static_equilibrium(model, data, eq_options);
      std::cout << pipeline::format_static_equilibrium(model, eq, data);
      return eq.converged ? 0 : kExitRunFailed;
    }
    if (*kin) {
      const int index = corner_index(corner);
      if (!(travel_min < travel_max))
        throw std::invalid_argument("--min: must be below --max (got --min " + number_text(travel_min) +
                                    ", --max " + number_text(travel_max) + ")");
      const io::LoadedVehicle vehicle = io::load_vehicle(vehicle_path);
      pipeline::check_vehicle_assembles(vehicle);
      const multibody::VehicleModel model(vehicle.parameters);
      multibody::VehicleData data(model);
      const multibody::StaticEquilibrium eq = multibody::solve_static_equilibrium(model, data);
      const auto sweep = multibody::sweep_corner_travel(model, eq, index, travel_min, travel_max, points);
      if (csv_path.empty()) {
        pipeline::write_kinematics_csv(std::cout, sweep);
      } else {
        std::ostringstream csv;
        pipeline::write_kinematics_csv(csv, sweep);
        io::write_file_atomically(csv_path, csv.str(), "kinematics CSV");
      }
      return 0;
    }
    if (*sum) return run_summary(folder);
    if (*per) {
      perturb.vehicle_path = vehicle_path;
      perturb.sets_given = sets_option->count() > 0;
      return run_perturb(perturb);
    }
  } catch (const io::ConfigError& e) {
    std::cerr << "mbsim: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "mbsim: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "mbsim: " << e.what() << "\n";
    return kExitRunFailed;
  }
  return 0;
}
