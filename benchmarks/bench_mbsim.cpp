// Benchmarks of the reference model: one R-matrix evaluation and one whole 5 s run of the
// paper's matrix (counter `realtime_factor` = simulated time / wall time, per core).
// Run: build/benchmarks/bench_mbsim  (scripts/bench_mbsim.sh adds the 72-run dataset).
#include <benchmark/benchmark.h>

#include "io/config_loader.h"
#include "multibody/sensors.h"
#include "multibody/simulator.h"
#include "multibody/static_equilibrium.h"

namespace {

using namespace ridesense;

const io::LoadedVehicle& paper_vehicle() {
  static const io::LoadedVehicle v = io::load_vehicle(std::string(RIDESENSE_SOURCE_DIR) + "/configs/vehicle.yaml");
  return v;
}

void BM_Evaluate(benchmark::State& state) {
  const multibody::VehicleModel model(paper_vehicle().parameters);
  multibody::VehicleData data(model);
  multibody::StaticEquilibriumOptions options;
  options.forward_speed = 10.0;
  const auto eq = multibody::solve_static_equilibrium(model, data, options);
  multibody::GenVec z = eq.z, z_dot = eq.z_dot;
  z_dot[multibody::Coord::kRoll] = 0.1;
  z_dot[multibody::Coord::wheel_z(0)] = 0.2;
  const std::array<vehicle::ContactInput, 4> flat{};
  const auto level = static_cast<multibody::EvaluationLevel>(state.range(0));
  long k = 0;
  for (auto _ : state) {
    z[multibody::Coord::kZ] = eq.z[multibody::Coord::kZ] + 1e-6 * (k++ % 7);  // a new position problem each time
    benchmark::DoNotOptimize(multibody::evaluate(model, data, z, z_dot, flat, level));
  }
}
BENCHMARK(BM_Evaluate)->Arg(0)->Arg(1)->Arg(2)->ArgName("level")->Unit(benchmark::kMicrosecond);

void BM_ReferenceRun(benchmark::State& state) {
  const multibody::VehicleModel model(paper_vehicle().parameters);
  vehicle::Scenario s;
  s.speed = 10.0;
  s.shape = vehicle::ObstacleShape::kBump;
  s.height = 0.10;
  s.length = 1.0;
  s.side = vehicle::ObstacleSide::kLeft;
  s.id = vehicle::make_scenario_id(s);
  const vehicle::SimulationSettings settings;
  double simulated = 0;
  for (auto _ : state) {
    const auto run = multibody::simulate_scenario(model, s, settings);
    if (!run.ok) state.SkipWithError(run.error.c_str());
    const auto sensors = multibody::simulate_sensors(run.samples, settings.output_step, {}, kStandardGravity, 1);
    benchmark::DoNotOptimize(sensors.time.data());
    simulated += run.time_reached;
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ReferenceRun)->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
