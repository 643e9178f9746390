// mbsim: the 14-dof natural-coordinate reference vehicle (paper section 2).
//   mbsim generate    reference dataset, one HDF5 file per scenario
//   mbsim static      static equilibrium of the vehicle
//   mbsim kinematics  one corner swept through its travel, chassis held (CSV)
//   mbsim summary     what a dataset folder holds
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "cli_common.h"

#include "io/config_loader.h"
#include "io/hdf5_file.h"
#include "io/reference_file.h"
#include "io/text_file.h"
#include "multibody/static_equilibrium.h"
#include "multibody/suspension_kinematics.h"
#include "pipeline/generate.h"
#include "pipeline/mbsim_reports.h"

namespace {

using namespace ridesense;

constexpr int kExitRunFailed = 1;
constexpr int kExitBadInput = 2;

int corner_index(const std::string& name) {
  for (int i = 0; i < vehicle::kNumCorners; ++i)
    if (name == vehicle::kCornerNames[i]) return i;
  throw std::invalid_argument("--corner: expected one of FL, FR, RL, RR (got " + name + ")");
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
      if (!(travel_min < travel_max)) throw std::invalid_argument("--min must be below --max");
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
