// Benchmarks of the reference model: one R-matrix evaluation and one whole 5 s run of the
// paper's matrix (counter `realtime_factor` = simulated time / wall time, per core), and the cost
// of the end-stops (configs/vehicle_endstops.yaml against configs/vehicle.yaml), and a 20 s
// random-road run of scenarios/random.yaml (docs/roads.md, target >= 10x real time per core).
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

/// configs/vehicle_endstops.yaml: the paper's vehicle with bump and rebound stops.
const io::LoadedVehicle& endstop_vehicle() {
  static const io::LoadedVehicle v =
      io::load_vehicle(std::string(RIDESENSE_SOURCE_DIR) + "/configs/vehicle_endstops.yaml");
  return v;
}

const vehicle::VehicleParameters& vehicle_of(long end_stops) {
  return (end_stops != 0 ? endstop_vehicle() : paper_vehicle()).parameters;
}

/// Evaluations at `level` of `vehicle` at its equilibrium at 10 m/s with a roll rate and a wheel
/// rate, the FL wheel moved by `wheel_fl` and the RR wheel by `wheel_rr` [m]; z_CG steps by
/// 1e-6 m so that each is a new position problem.
void evaluations(benchmark::State& state, const vehicle::VehicleParameters& vehicle,
                 multibody::EvaluationLevel level, double wheel_fl = 0.0, double wheel_rr = 0.0) {
  const multibody::VehicleModel model(vehicle);
  multibody::VehicleData data(model);
  multibody::StaticEquilibriumOptions options;
  options.forward_speed = 10.0;
  const auto eq = multibody::solve_static_equilibrium(model, data, options);
  multibody::GenVec z = eq.z, z_dot = eq.z_dot;
  z_dot[multibody::Coord::kRoll] = 0.1;
  z_dot[multibody::Coord::wheel_z(0)] = 0.2;
  z[multibody::Coord::wheel_z(0)] += wheel_fl;
  z[multibody::Coord::wheel_z(3)] += wheel_rr;
  const std::array<vehicle::ContactInput, 4> flat{};
  long k = 0;
  for (auto _ : state) {
    z[multibody::Coord::kZ] = eq.z[multibody::Coord::kZ] + 1e-6 * (k++ % 7);  // a new position problem each time
    benchmark::DoNotOptimize(multibody::evaluate(model, data, z, z_dot, flat, level));
  }
}

void BM_Evaluate(benchmark::State& state) {
  evaluations(state, paper_vehicle().parameters, static_cast<multibody::EvaluationLevel>(state.range(0)));
}
// level 0 kPosition, 1 kVelocity, 2 kDynamics (a right-hand side), 3 kSample (an output sample)
BENCHMARK(BM_Evaluate)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->ArgName("level")->Unit(benchmark::kMicrosecond);

/// One dynamics evaluation with (end_stops:1) or without (0) the stops, at the state of
/// BM_Evaluate (stops free: the cost of the check) or with the FL wheel 9 cm up and the RR wheel
/// 12 cm down (engaged:1: both kinds of stop engaged, 1-2 cm deep, with end_stops:1).
void BM_EvaluateEndStops(benchmark::State& state) {
  const bool engaged = state.range(1) != 0;
  evaluations(state, vehicle_of(state.range(0)), multibody::EvaluationLevel::kDynamics,
              engaged ? 0.09 : 0.0, engaged ? -0.12 : 0.0);
}
BENCHMARK(BM_EvaluateEndStops)
    ->ArgsProduct({{0, 1}, {0, 1}})
    ->ArgNames({"end_stops", "engaged"})
    ->Unit(benchmark::kMicrosecond);

/// The run of BM_ReferenceRun (10 cm bump at 10 m/s, left) with `vehicle`; with the stops the
/// front-left strut goes 17 mm into its bump stop.
void reference_run(benchmark::State& state, const vehicle::VehicleParameters& vehicle) {
  const multibody::VehicleModel model(vehicle);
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
    state.counters["steps"] = static_cast<double>(run.statistics.steps);
    state.counters["rhs"] = static_cast<double>(run.statistics.rhs_evaluations);
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}

void BM_ReferenceRun(benchmark::State& state) { reference_run(state, paper_vehicle().parameters); }
BENCHMARK(BM_ReferenceRun)->Unit(benchmark::kMillisecond)->MinTime(2.0);

void BM_ReferenceRunEndStops(benchmark::State& state) {
  reference_run(state, endstop_vehicle().parameters);
}
BENCHMARK(BM_ReferenceRunEndStops)->Unit(benchmark::kMillisecond)->MinTime(2.0);

/// The random-road target of docs/roads.md: the 20 s class-C road at 20 m/s of
/// scenarios/random.yaml (its settings: 10x the paper's tolerances, 0.02 m road samples), with the
/// end-stops on as in the study. Target: realtime_factor >= 10 per core.
void BM_RandomRoadRun(benchmark::State& state) {
  static const io::LoadedScenarios scenarios = io::load_scenarios(
      std::string(RIDESENSE_SOURCE_DIR) + "/scenarios/random.yaml", endstop_vehicle().parameters.wheelbase());
  const vehicle::Scenario* s = nullptr;
  for (const auto& run : scenarios.runs)
    if (run.id == "iso8608_C_v20.0_s1") s = &run;
  if (!s) {
    state.SkipWithError("iso8608_C_v20.0_s1 is not in scenarios/random.yaml");
    return;
  }
  const multibody::VehicleModel model(endstop_vehicle().parameters);
  double simulated = 0;
  for (auto _ : state) {
    const auto run = multibody::simulate_scenario(model, *s, scenarios.simulation);
    if (!run.ok) state.SkipWithError(run.error.c_str());
    const auto sensors = multibody::simulate_sensors(run.samples, scenarios.simulation.output_step, {},
                                                     kStandardGravity, 1);
    benchmark::DoNotOptimize(sensors.time.data());
    simulated += run.time_reached;
    state.counters["steps"] = static_cast<double>(run.statistics.steps);
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RandomRoadRun)->Unit(benchmark::kMillisecond)->MinTime(4.0);

/// One road-input lookup of the four wheels on that road (a cubic-spline evaluation per wheel):
/// what a right-hand side pays for the road.
void BM_RandomRoadInput(benchmark::State& state) {
  static const io::LoadedScenarios scenarios = io::load_scenarios(
      std::string(RIDESENSE_SOURCE_DIR) + "/scenarios/random.yaml", endstop_vehicle().parameters.wheelbase());
  const vehicle::RoadInput road(scenarios.runs.front(), endstop_vehicle().parameters.wheelbase());
  double t = 1.0;
  for (auto _ : state) {
    t = t > 19.0 ? 1.0 : t + 1.37e-4;
    for (int i = 0; i < 4; ++i) benchmark::DoNotOptimize(road.at(i, t));
  }
}
BENCHMARK(BM_RandomRoadInput)->Unit(benchmark::kNanosecond);

}  // namespace

BENCHMARK_MAIN();
