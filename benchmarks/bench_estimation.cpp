// Benchmarks of the reduced model and the estimator: one f_mb evaluation, with its Jacobian,
// the fitmodel fit, one EKF time and measurement step, one whole 5 s estimator run (counter
// `realtime_factor` = simulated time / CPU time of the benchmark thread, i.e. per core) and the
// pieces of an EKF step (BM_EkfPiece*: state propagation, A P A^T + Q, h and H, the Joseph-form
// update, the Cholesky check of P) at a running filter's state; the RTS smoother's backward pass
// over one run (BM_RtsSmootherPass) beside the filter with its checkpoints (BM_FilterWithCheckpoints).
#include <benchmark/benchmark.h>

#include <cmath>
#include <map>

#include "estimation/kalman_update.h"

#include "estimation/filter_run.h"
#include "estimation/smoother.h"
#include "io/config_loader.h"
#include "multibody/sensors.h"
#include "multibody/simulator.h"
#include "reduced_fit/fit.h"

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
  estimation::measure(reduced_model(), s.measurements, kStandardGravity, s.initial_state, &h, nullptr);
  long n = 0;
  for (auto _ : state) {
    ekf.predict();
    if (++n % 4 == 0) benchmark::DoNotOptimize(ekf.update(h).nis);
  }
}
BENCHMARK(BM_EkfStep)->Arg(1)->Arg(2)->ArgName("estimator");

struct ReferenceInputs {
  estimation::EkfSettings settings;
  std::vector<estimation::MeasVec> measurements;  ///< at 1 kHz, row k at t = k ms
};

/// A 5 s reference run (10 cm bump, left) simulated once, its sensor signals as the measured
/// vectors of one estimator (the other rows at their static values).
const ReferenceInputs& reference_inputs(int estimator) {
  static const auto run = [] {
    vehicle::Scenario s;
    s.speed = 10.0;
    s.shape = vehicle::ObstacleShape::kBump;
    s.height = 0.10;
    s.length = 1.0;
    s.side = vehicle::ObstacleSide::kLeft;
    return multibody::simulate_scenario(multibody_model(), s, {});
  }();
  static const auto sensors = multibody::simulate_sensors(run.samples, 1e-3, {}, kStandardGravity, 7);
  static std::map<int, ReferenceInputs> cache;
  auto it = cache.find(estimator);
  if (it != cache.end()) return it->second;
  ReferenceInputs in;
  in.settings = settings_for(estimator);
  const auto& s = in.settings;
  in.measurements.assign(sensors.time.size(), estimation::MeasVec(s.measurements.size()));
  for (std::size_t k = 0; k < in.measurements.size(); ++k) {
    auto& y = in.measurements[k];
    estimation::measure(reduced_model(), s.measurements, kStandardGravity, s.initial_state, &y, nullptr);
    y[0] = sensors.accelerometer(k, 1);
    y[1] = sensors.accelerometer(k, 2);
    y[2] = sensors.gyroscope(k, 0);
    y[3] = sensors.gyroscope(k, 1);
  }
  return cache.emplace(estimator, std::move(in)).first->second;
}

/// The settings of a benchmark with args (estimator, variant): variant 0 = paper, 1 = ridesense.
estimation::EkfSettings variant_settings(const ReferenceInputs& in, const benchmark::State& state) {
  estimation::EkfSettings s = in.settings;
  s.variant = estimation::filter_variant(state.range(1) == 0 ? "paper" : "ridesense");
  return s;
}

void BM_EstimatorRun(benchmark::State& state) {
  const auto& in = reference_inputs(static_cast<int>(state.range(0)));
  const estimation::EkfSettings settings = variant_settings(in, state);
  double simulated = 0;
  for (auto _ : state) {
    const auto out = estimation::run_filter(reduced_model(), settings, in.measurements, 5000);
    if (!out.ok) state.SkipWithError(out.error.c_str());
    simulated += 5.0;
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EstimatorRun)->ArgsProduct({{1, 2}, {0, 1}})->ArgNames({"estimator", "ridesense"})->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The same with one FilterOutput reused run after run, as ekf-run's workers do: the output's
// memory is touched once, not once per run.
void BM_EstimatorRunReusedOutput(benchmark::State& state) {
  const auto& in = reference_inputs(static_cast<int>(state.range(0)));
  const estimation::EkfSettings settings = variant_settings(in, state);
  estimation::FilterOutput out;
  double simulated = 0;
  for (auto _ : state) {
    estimation::run_filter(reduced_model(), settings, in.measurements, 5000, &out);
    if (!out.ok) state.SkipWithError(out.error.c_str());
    benchmark::DoNotOptimize(out.state.data());
    simulated += 5.0;
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_EstimatorRunReusedOutput)->ArgsProduct({{1, 2}, {0, 1}})->ArgNames({"estimator", "ridesense"})->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The filter recording the smoother's checkpoints (ekf-run --smoother rts), output reused: to
// compare with BM_EstimatorRunReusedOutput (the cost of the recording) and BM_RtsSmootherPass.
void BM_FilterWithCheckpoints(benchmark::State& state) {
  const auto& in = reference_inputs(static_cast<int>(state.range(0)));
  const estimation::EkfSettings settings = variant_settings(in, state);
  estimation::FilterOutput out;
  estimation::FilterCheckpoints checkpoints;
  for (auto _ : state) {
    estimation::run_filter(reduced_model(), settings, in.measurements, 5000, &out, nullptr, &checkpoints);
    if (!out.ok) state.SkipWithError(out.error.c_str());
    benchmark::DoNotOptimize(checkpoints.state.data());
  }
}
BENCHMARK(BM_FilterWithCheckpoints)->ArgsProduct({{1, 2}, {1}})->ArgNames({"estimator", "ridesense"})->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The RTS smoother's backward pass alone over the 5 s run (5000 steps: the time updates
// recomputed between checkpoints and one RTS step each), output reused.
void BM_RtsSmootherPass(benchmark::State& state) {
  const auto& in = reference_inputs(static_cast<int>(state.range(0)));
  const estimation::EkfSettings settings = variant_settings(in, state);
  estimation::FilterOutput out;
  estimation::FilterCheckpoints checkpoints;
  estimation::run_filter(reduced_model(), settings, in.measurements, 5000, &out, nullptr, &checkpoints);
  if (!out.ok) state.SkipWithError(out.error.c_str());
  estimation::SmootherOutput smoothed;
  double simulated = 0;
  for (auto _ : state) {
    estimation::smooth_rts(reduced_model(), settings, out, checkpoints, &smoothed);
    if (!smoothed.ok) state.SkipWithError(smoothed.error.c_str());
    benchmark::DoNotOptimize(smoothed.state.data());
    simulated += 5.0;
  }
  state.counters["realtime_factor"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RtsSmootherPass)->ArgsProduct({{1, 2}, {1}})->ArgNames({"estimator", "ridesense"})->Unit(benchmark::kMillisecond)->MinTime(2.0);

// The pieces of one EKF step, at the filter's state after 2 s of the reference run (a P with
// the correlations of a running filter, not the initial diagonal one).
struct Snapshot {
  estimation::EkfSettings settings;
  reduced::StateVec x;
  estimation::StateMat p;
  estimation::MeasVec y;
};
const Snapshot& snapshot(int estimator) {
  static std::map<int, Snapshot> cache;
  auto it = cache.find(estimator);
  if (it != cache.end()) return it->second;
  const auto& in = reference_inputs(estimator);
  estimation::Ekf ekf(reduced_model(), in.settings);
  for (long n = 1; n <= 2000; ++n) {
    ekf.predict();
    if (n % 4 == 0) ekf.update(in.measurements[n / 4]);
  }
  ekf.predict();
  Snapshot s{in.settings, ekf.state(), ekf.covariance(), in.measurements[501]};
  return cache.emplace(estimator, std::move(s)).first->second;
}

void BM_EkfPieceStatePropagation(benchmark::State& state) {
  const auto& s = snapshot(static_cast<int>(state.range(0)));
  estimation::TimeUpdateFactors f;
  for (auto _ : state) {
    benchmark::DoNotOptimize(estimation::propagate(reduced_model(), s.x, 1e-3, nullptr, &f).data());
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_EkfPieceStatePropagation)->Arg(1)->ArgName("estimator");

void BM_EkfPieceCovariancePropagation(benchmark::State& state) {
  // P- = A P A^T + Q as in Ekf::predict (including one copy of P per iteration, about 0.1 us).
  const auto& s = snapshot(static_cast<int>(state.range(0)));
  estimation::TimeUpdateFactors f;
  estimation::propagate(reduced_model(), s.x, 1e-3, nullptr, &f);
  for (auto _ : state) {
    estimation::StateMat p = s.p;
    estimation::propagate_covariance(f, &p, &s.settings.process_noise);
    benchmark::DoNotOptimize(p.data());
  }
}
BENCHMARK(BM_EkfPieceCovariancePropagation)->Arg(1)->ArgName("estimator");

void BM_EkfPieceMeasure(benchmark::State& state) {
  const auto& s = snapshot(static_cast<int>(state.range(0)));
  estimation::MeasVec h;
  estimation::MeasJac hj;
  for (auto _ : state) {
    estimation::measure(reduced_model(), s.settings.measurements, kStandardGravity, s.x, &h, &hj);
    benchmark::DoNotOptimize(hj.data());
  }
}
BENCHMARK(BM_EkfPieceMeasure)->Arg(1)->Arg(2)->ArgName("estimator");

void BM_EkfPieceKalmanUpdate(benchmark::State& state) {
  const auto& s = snapshot(static_cast<int>(state.range(0)));
  estimation::MeasVec h;
  estimation::MeasJac hj;
  estimation::measure(reduced_model(), s.settings.measurements, kStandardGravity, s.x, &h, &hj);
  for (auto _ : state) {
    reduced::StateVec x = s.x;
    estimation::StateMat p = s.p;
    estimation::KalmanUpdate<reduced::kStateSize> k;
    if (state.range(1) == 1) k.method = estimation::KalmanUpdate<reduced::kStateSize>::Method::kJoint;
    benchmark::DoNotOptimize(k.apply(&x, &p, s.y, h, hj, s.settings.noise_variance));
    benchmark::DoNotOptimize(p.data());
  }
}
// joint:0 the sequential scalar rows (the filter's), joint:1 the Cholesky/Joseph form of S.
BENCHMARK(BM_EkfPieceKalmanUpdate)->ArgsProduct({{1, 2}, {0, 1}})->ArgNames({"estimator", "joint"});

void BM_EkfPieceCholesky30(benchmark::State& state) {
  // The positive-definiteness check after every measurement update.
  const auto& s = snapshot(1);
  for (auto _ : state) {
    estimation::StateMat f = s.p;
    benchmark::DoNotOptimize(estimation::kalman_detail::cholesky_lower_in_place(f, reduced::kStateSize));
    benchmark::DoNotOptimize(f.data());
  }
}
BENCHMARK(BM_EkfPieceCholesky30);

}  // namespace

BENCHMARK_MAIN();
