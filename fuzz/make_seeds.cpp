// fuzz_make_seeds <vehicle.yaml> <sensors.yaml> <out folder>: writes the HDF5 seeds of
// fuzz_hdf5_reader and fuzz_reference_file with the real writer, so that no binary seed has to
// be committed (scripts/fuzz.sh runs it before fuzzing):
//   table.h5      a few KB: a format, a 4 x 2 table, a text, a nested group, attributes of
//                 every kind the reader reads (string, int64, uint64, float64, string array)
//   reference.h5  the layout of lib/io/reference_file.h from a 10 ms flat-road run
#include <cstdio>
#include <exception>
#include <string>

#include "fileio/hdf5_file.h"
#include "io/config_loader.h"
#include "io/reference_file.h"
#include "math/random.h"
#include "multibody/sensors.h"
#include "multibody/simulator.h"
#include "multibody/static_equilibrium.h"
#include "multibody/vehicle_model.h"

using namespace ridesense;

namespace {

void write_table_seed(const std::string& path) {
  io::Hdf5WriteOptions options;
  options.sync_to_disk = false;
  io::Hdf5Writer w(path, options);
  w.set_format("ridesense-fuzz-seed", 1);
  const double values[8] = {0.0, 1.5, 0.001, -2.0, 0.002, 3.25, 0.003, -4.5};
  w.write_table("/t", 4, 2, values, {"a", "b"}, {"s", "m"});
  w.write_table("/group/t", 2, 2, values, {"x", "y"}, {"m", "m"});
  w.write_text("/text", "format: ridesense-vehicle\nversion: 1\n");
  w.set_attribute("/", "note", std::string("seed"));
  w.set_attribute("/", "count", std::int64_t{-7});
  w.set_attribute("/", "seed", std::uint64_t{18446744073709551615ull});
  w.set_attribute("/", "speed_mps", 7.5);
  w.set_attribute("/t", "names", std::vector<std::string>{"one", "two", "three"});
  w.commit();
}

void write_reference_seed(const std::string& vehicle_path, const std::string& sensors_path,
                          const std::string& path) {
  const io::LoadedVehicle vehicle = io::load_vehicle(vehicle_path);
  const io::LoadedSensors sensors = io::load_sensors(sensors_path);
  const io::LoadedScenarios scenarios = io::load_scenarios_from_string(
      "format: ridesense-scenarios\nversion: 1\n"
      "runs:\n  - {shape: flat, speed_mps: 5.0, obstacle_time_s: 0, duration_s: 0.01}\n",
      "fuzz-seed.yaml");
  const vehicle::Scenario& scenario = scenarios.runs.front();
  const multibody::VehicleModel model(vehicle.parameters);
  multibody::StaticEquilibrium equilibrium;
  const multibody::SimulationResult run =
      multibody::simulate_scenario(model, scenario, scenarios.simulation, &equilibrium);
  if (!run.ok) throw std::runtime_error("seed run failed: " + run.error);
  io::ReferenceInputs inputs{&vehicle, &sensors, &scenarios, &scenario, {},
                             math::derive_seed(sensors.parameters.master_seed, scenario.id)};
  const multibody::SensorSignals signals =
      multibody::simulate_sensors(run.samples, scenarios.simulation.output_step,
                                  sensors.parameters, vehicle.parameters.gravity, inputs.seed);
  io::write_reference_file(path, inputs, run, equilibrium, signals, 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s <vehicle.yaml> <sensors.yaml> <out folder>\n", argv[0]);
    return 2;
  }
  try {
    const std::string out = argv[3];
    write_table_seed(out + "/table.h5");
    write_reference_seed(argv[1], argv[2], out + "/reference.h5");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_make_seeds: %s\n", e.what());
    return 1;
  }
  return 0;
}
