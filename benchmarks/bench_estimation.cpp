// Benchmarks of the reduced model and the estimator: one f_mb evaluation, with its Jacobian,
// the fitmodel fit, one EKF time and measurement step, and one whole 5 s estimator run
// (counter `realtime_factor` = simulated time / wall time, per core).
#include <benchmark/benchmark.h>

#include "estimation/filter_run.h"
#include "io/config_loader.h"
#include "multibody/sensors.h"
#include "multibody/simulator.h"
#include "reduced/fit.h"

namespace {

using namespace ridesense;

const multibody::VehicleModel& multibody_model() {
  static const multibody::VehicleModel m(
      io::load_vehicle(std::string(RIDESENSE_SOURCE_DIR) + "/configs/vehicle.yaml").parameters);
  return m;
}
const reduced::ReducedModel& reduced_model() {
  static const reduced::ReducedModel m(reduced::fit_reduced_model(multibody_model()).parameters);
  return m;
}
reduced::StateVec moving_state() {
  reduced::StateVec x = reduced_model().static_state();
  for (int k = 0; k < reduced::kStateSize; ++k) x[k] += 0.002 * std::sin(0.9 * k + 0.2);
  return x;
}

void BM_ReducedAccelerations(benchmark::State& state) {
  const bool jacobian = state.range(0) != 0;
  const reduced::StateVec x = moving_state();
  reduced::ModelDerivatives d;
  for (auto _ : state) {
    reduced_model().accelerations(x, &d, jacobian);
    benchmark::DoNotOptimize(d.z_ddot.data());
  }
}
BENCHMARK(BM_ReducedAccelerations)->Arg(0)->Arg(1)->ArgName("jacobian");

void BM_Fitmodel(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(reduced::fit_reduced_model(multibody_model()).parameters.gravity_force.data());
}
BENCHMARK(BM_Fitmodel)->Unit(benchmark::kMillisecond);

estimation::EkfSettings settings_for(int estimator) {
  estimation::EkfSettings s;
  s.measurements = estimation::estimator_measurements(estimator);
  s.noise_variance = estimation::MeasVec::Constant(s.measurements.size(), 1e-4);
  s.initial_state = reduced_model().static_state();
  s.process_noise = estimation::StateMat::Identity() * 1e-8;
  return s;
}

void BM_EkfStep(benchmark::State& state) {
  const auto s = settings_for(static_cast<int>(state.range(0)));
  estimation::Ekf ekf(reduced_model(), s);
  estimation::MeasVec h;
  estimation::measure(reduced_model(), s.measurements, 9.81, s.initial_state, &h, nullptr);
  long n = 0;
  for (auto _ : state) {
    ekf.predict();
    if (++n % 4 == 0) benchmark::DoNotOptimize(ekf.update(h).nis);
  }
}
BENCHMARK(BM_EkfStep)->Arg(1)->Arg(2)->ArgName("estimator");

void BM_EstimatorRun(benchmark::State& state) {
  // A 5 s reference run (10 cm bump, left) simulated once, then the filter over it.
  static const auto run = [] {
    vehicle::Scenario s;
    s.speed = 10.0;
    s.shape = vehicle::ObstacleShape::kBump;
    s.height = 0.10;
    s.length = 1.0;
    s.side = vehicle::ObstacleSide::kLeft;
    return multibody::simulate_scenario(multibody_model(), s, {});
  }();
  static const auto sensors = multibody::simulate_sensors(run.samples, 1e-3, {}, 9.81, 7);
  const auto s = settings_for(static_cast<int>(state.range(0)));
  std::vector<estimation::MeasVec> ys(sensors.time.size(), estimation::MeasVec(s.measurements.size()));
  for (std::size_t k = 0; k < ys.size(); ++k) {
    estimation::measure(reduced_model(), s.measurements, 9.81, s.initial_state, &ys[k], nullptr);
    ys[k][0] = sensors.accelerometer(k, 1);
    ys[k][1] = sensors.accelerometer(k, 2);
    ys[k][2] = sensors.gyroscope(k, 0);
    ys[k][3] = sensors.gyroscope(k, 1);
  }
  double simulated = 0;
  for (auto _ : state) {
    const auto out = estimation::run_filter(reduced_model(), s, ys, 5000);
    if (!out.ok) state.SkipWithError(out.error.c_str());
    simulated += 5.0;
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EstimatorRun)->Arg(1)->Arg(2)->ArgName("estimator")->Unit(benchmark::kMillisecond)->MinTime(2.0);

}  // namespace

BENCHMARK_MAIN();
