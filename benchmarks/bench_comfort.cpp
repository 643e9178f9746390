// Benchmarks of the comfort evaluation's kernels (evaluate comfort and the report's comfort
// section, docs/comfort.md): the radix-2 FFT at the size a 5 s record pads to (16384), beside the
// same transform on std::complex arithmetic (math::fft_complex_arithmetic, the formulation before
// issue 16's change: the "before"); one ISO 2631-1 weighting of a 5 s record at 1 kHz, two at once through one
// transform pair (apply_weighting_pair); and one seat's six-axis metrics (evaluate_seat_comfort).
#include <benchmark/benchmark.h>

#include <cmath>
#include <complex>
#include <utility>
#include <vector>

#include "comfort/comfort_metrics.h"
#include "comfort/weighting.h"
#include "math/spectral.h"

namespace {

using namespace ridesense;

constexpr double kFs = 1000.0;
constexpr std::size_t kSamples = 5001;  // a 5 s run at 1 kHz

std::vector<double> signal(double phase) {
  std::vector<double> x(kSamples);
  for (std::size_t i = 0; i < kSamples; ++i) {
    const double t = double(i) / kFs;
    x[i] = 9.81 + std::sin(2 * M_PI * 1.3 * t + phase) + 0.2 * std::sin(2 * M_PI * 11.0 * t);
  }
  return x;
}

std::vector<std::complex<double>> fft_input(std::size_t n) {
  std::vector<std::complex<double>> a(n);
  for (std::size_t i = 0; i < n; ++i) a[i] = {std::sin(0.01 * double(i * i % 9973)), 0.0};
  return a;
}

void BM_Fft(benchmark::State& state) {
  const std::vector<std::complex<double>> input = fft_input(std::size_t(state.range(0)));
  std::vector<std::complex<double>> a;
  for (auto _ : state) {
    a = input;
    math::fft(a, false);
    benchmark::DoNotOptimize(a.data());
  }
}
BENCHMARK(BM_Fft)->Arg(16384)->Arg(65536);

void BM_FftComplexArithmetic(benchmark::State& state) {
  const std::vector<std::complex<double>> input = fft_input(std::size_t(state.range(0)));
  std::vector<std::complex<double>> a;
  for (auto _ : state) {
    a = input;
    math::fft_complex_arithmetic(a, false);
    benchmark::DoNotOptimize(a.data());
  }
}
BENCHMARK(BM_FftComplexArithmetic)->Arg(16384)->Arg(65536);

void BM_ApplyWeighting(benchmark::State& state) {
  const std::vector<double> x = signal(0.0);
  for (auto _ : state) benchmark::DoNotOptimize(comfort::apply_weighting(comfort::Weighting::Wk, x, kFs).data());
  state.counters["signals"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ApplyWeighting)->Unit(benchmark::kMicrosecond);

void BM_ApplyWeightingPair(benchmark::State& state) {
  const std::vector<double> x = signal(0.0), y = signal(1.0);
  for (auto _ : state)
    benchmark::DoNotOptimize(comfort::apply_weighting_pair(comfort::Weighting::Wk, x, y, kFs)[1].data());
  state.counters["signals"] = benchmark::Counter(2.0 * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ApplyWeightingPair)->Unit(benchmark::kMicrosecond);

void BM_SeatComfort(benchmark::State& state) {
  const std::vector<double> x = signal(0.0), y = signal(0.7), z = signal(1.4);
  std::vector<Vec3> force(kSamples), angular(kSamples);
  for (std::size_t i = 0; i < kSamples; ++i) {
    force[i] = Vec3(x[i] - 9.81, y[i] - 9.81, z[i]);
    angular[i] = Vec3(0.1 * (x[i] - 9.81), 0.2 * (y[i] - 9.81), 0.0);
  }
  for (auto _ : state) benchmark::DoNotOptimize(comfort::evaluate_seat_comfort(force, angular, kFs).vibration_total_value);
}
BENCHMARK(BM_SeatComfort)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
