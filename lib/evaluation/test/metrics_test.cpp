// Tests of the run metrics and their aggregation: exact values on signals with known errors
// (constant offsets, whole-period sines), steady-state removal, mean/std/max on hand-computed
// lists, grouping, and the input checks.
#include "evaluation/metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace ridesense::evaluation {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSineTol = 1e-12;      // relative, whole-period sine averages
constexpr double kOffsetTol = 1e-15;    // [m] residual of an exactly removed offset
constexpr double kRoundingTol = 1e-15;  // relative, a few roundings

/// A ride-like truth signal: static value plus two sinusoids [m] on n samples at 1 kHz.
std::vector<double> ride_signal(std::size_t n, double static_value) {
  std::vector<double> signal(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double t = 1e-3 * static_cast<double>(k);
    signal[k] =
        static_value + 0.01 * std::sin(2 * kPi * 1.3 * t) + 0.003 * std::cos(2 * kPi * 7 * t);
  }
  return signal;
}

std::vector<double> plus(const std::vector<double>& signal, double offset) {
  std::vector<double> out = signal;
  for (double& value : out) value += offset;
  return out;
}

/// The std::invalid_argument message of `call` ("" and a failure if nothing is thrown).
template <typename Call>
std::string invalid_argument_of(const Call& call) {
  try {
    call();
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  ADD_FAILURE() << "no std::invalid_argument thrown";
  return "";
}

TEST(Rmse, ConstantDyadicOffsetIsExact) {
  // Signals and offset that are short binary fractions: every difference, square, sum and the
  // division are exact, so the result is |c| to the last bit, whatever the sign pattern.
  const double c = 0.375;
  std::vector<double> truth(1000), estimate(1000);
  for (std::size_t k = 0; k < truth.size(); ++k) {
    truth[k] = std::ldexp(static_cast<double>(k % 37), -10);
    estimate[k] = truth[k] + (k % 3 ? c : -c);
  }
  EXPECT_EQ(rmse(estimate, truth), c);
  EXPECT_EQ(max_abs_error(estimate, truth), c);
}

TEST(Rmse, ConstantOffsetOnARideSignal) {
  const double c = 2.5e-3;  // [m]
  const std::vector<double> truth = ride_signal(5001, 0.31);
  const std::vector<double> estimate = plus(truth, c);
  // fl(truth + c) - truth differs from c by at most half an ulp of 0.32.
  const double tol = 0.5 * std::ldexp(1.0, -52) * 0.33 / c;
  EXPECT_NEAR(rmse(estimate, truth) / c, 1.0, tol);
  EXPECT_NEAR(max_abs_error(estimate, truth) / c, 1.0, tol);
  EXPECT_NEAR(rmse(truth, estimate) / c, 1.0, tol);  // symmetric in its arguments
}

TEST(Rmse, SineErrorOverWholePeriodsIsAmplitudeOverRootTwo) {
  const double amplitude = 4e-3;  // [rad]
  const std::size_t periods = 7, per_period = 250;
  const std::size_t n = periods * per_period;
  const std::vector<double> truth = ride_signal(n, 0.02);
  std::vector<double> estimate(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double phase = 2 * kPi * static_cast<double>(k) / per_period;
    estimate[k] = truth[k] + amplitude * std::sin(phase + 0.4);
  }
  EXPECT_NEAR(rmse(estimate, truth) / (amplitude / std::sqrt(2.0)), 1.0, kSineTol);
  // The largest sample error is the amplitude to within the phase grid: |sin| >= cos(pi/250).
  EXPECT_LE(max_abs_error(estimate, truth), amplitude * (1 + kSineTol));
  EXPECT_GE(max_abs_error(estimate, truth), amplitude * std::cos(kPi / per_period));
}

TEST(Rmse, SingleSample) {
  EXPECT_EQ(rmse({-3.0}, {1.0}), 4.0);
  EXPECT_EQ(max_abs_error({-3.0}, {1.0}), 4.0);
}

TEST(Rmse, KnownMixedErrors) {
  // errors 3, -4, 0, 12: mean square (9 + 16 + 0 + 144) / 4 = 169/4 -> rmse 6.5.
  EXPECT_EQ(rmse({4, -3, 2, 12}, {1, 1, 2, 0}), 6.5);
  EXPECT_EQ(max_abs_error({4, -3, 2, 12}, {1, 1, 2, 0}), 12.0);
}

TEST(Rmse, LongRunLosesNoDigits) {
  // 10^6 errors of 0.1: naive summation drifts by ~1e-11 relative; the compensated sum does not.
  const std::vector<double> truth(1000000, 0.0);
  const std::vector<double> estimate(truth.size(), 0.1);
  EXPECT_NEAR(rmse(estimate, truth), 0.1, kRoundingTol * 0.1);
}

TEST(Rmse, BadInputsThrowNamingTheSizes) {
  EXPECT_NE(invalid_argument_of([] { rmse({1, 2, 3}, {1, 2}); }).find("3 samples, truth has 2"),
            std::string::npos);
  EXPECT_NE(invalid_argument_of([] { max_abs_error({1}, {1, 2}); }).find("1 samples, truth has 2"),
            std::string::npos);
  EXPECT_NE(invalid_argument_of([] { rmse({}, {}); }).find("0 samples"), std::string::npos);
  EXPECT_NE(invalid_argument_of([] { max_abs_error({}, {}); }).find("0 samples"),
            std::string::npos);
  EXPECT_NE(invalid_argument_of([] { rmse({1, NAN, 3}, {1, 2, 3}); }).find("estimate sample 1"),
            std::string::npos);
  EXPECT_NE(invalid_argument_of([] { rmse({1, 2}, {INFINITY, 2}); }).find("truth sample 0"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------

TEST(RelativeRmse, RemovesAConstantOffsetExactly) {
  const std::vector<double> truth = ride_signal(4000, 0.52);
  const std::vector<double> estimate = plus(truth, -7.5e-3);  // a model with another equilibrium
  EXPECT_GT(rmse(estimate, truth), 7e-3);
  EXPECT_NEAR(relative_rmse(estimate, truth, 500), 0.0, kOffsetTol);
  EXPECT_NEAR(relative_rmse(estimate, truth, SteadyStateWindow{1000, 200}), 0.0, kOffsetTol);
}

TEST(RelativeRmse, EachSignalUsesItsOwnSteadyValue) {
  // truth: 0 for 100 samples, then a step to 1. estimate: 2, then 3.5 (offset 2, step 1.5).
  // relative: truth 0 -> 1, estimate 0 -> 1.5; error 0.5 on the 300 samples after the step.
  std::vector<double> truth(400, 0.0), estimate(400, 2.0);
  for (std::size_t k = 100; k < 400; ++k) {
    truth[k] = 1.0;
    estimate[k] = 3.5;
  }
  EXPECT_EQ(relative_rmse(estimate, truth, 100), 0.5 * std::sqrt(0.75));
  // A window reaching into the step shifts the steady values: all 400 samples -> means 0.75 and
  // 3.125, relative errors -0.375 (100 samples) and 0.125 (300): mean square 0.046875.
  EXPECT_NEAR(relative_rmse(estimate, truth, 400), std::sqrt(0.046875), kRoundingTol);
}

TEST(RelativeRmse, SteadyStateValueIsTheWindowMean) {
  const std::vector<double> signal = {1, 2, 3, 4, 5, 6};
  EXPECT_EQ(steady_state_value(signal, SteadyStateWindow{0, 2}), 1.5);
  EXPECT_EQ(steady_state_value(signal, SteadyStateWindow{2, 4}), 4.5);
}

TEST(RelativeRmse, WindowFromTimes) {
  std::vector<double> time(11);
  for (std::size_t k = 0; k < time.size(); ++k) time[k] = 0.1 * static_cast<double>(k) + 2.0;
  const SteadyStateWindow lead_in = samples_before(time, 2.45);  // 2.0, 2.1, ..., 2.4
  EXPECT_EQ(lead_in.begin, 0u);
  EXPECT_EQ(lead_in.count, 5u);
  // 2.2, 2.3, 2.4; time[5] = 0.5 + 2 is exactly 2.5, which the half-open window leaves out.
  const SteadyStateWindow middle = samples_between(time, 2.15, 2.5);
  EXPECT_EQ(middle.begin, 2u);
  EXPECT_EQ(middle.count, 3u);
  EXPECT_NE(invalid_argument_of([&] { samples_before(time, 1.0); }).find("no sample"),
            std::string::npos);
  EXPECT_NE(invalid_argument_of([] { samples_before({0.0, 0.2, 0.1}, 1.0); })
                .find("time decreases at sample 2"),
            std::string::npos);
}

TEST(RelativeRmse, BadWindowsThrow) {
  const std::vector<double> signal(10, 1.0);
  EXPECT_NE(invalid_argument_of([&] { relative_rmse(signal, signal, 0); }).find("0 samples"),
            std::string::npos);
  EXPECT_NE(invalid_argument_of([&] { relative_rmse(signal, signal, 11); })
                .find("[0, 11) exceeds the signal of 10 samples"),
            std::string::npos);
  EXPECT_NE(invalid_argument_of([&] { relative_rmse(signal, signal, SteadyStateWindow{8, 3}); })
                .find("[8, 11)"),
            std::string::npos);
  EXPECT_NE(invalid_argument_of([&] { relative_rmse(signal, {1.0}, 1); }).find("10 samples"),
            std::string::npos);
  EXPECT_TRUE((SteadyStateWindow{9, 1}.validate(10).empty()));
}

// ---------------------------------------------------------------------------------------------

TEST(Aggregate, MeanSampleStdMax) {
  // mean 5; squared deviations 9 1 1 1 0 0 4 16 = 32; sample variance 32/7.
  const Aggregate a = aggregate({2, 4, 4, 4, 5, 5, 7, 9});
  EXPECT_EQ(a.count, 8u);
  EXPECT_EQ(a.mean, 5.0);
  EXPECT_EQ(a.std, std::sqrt(32.0 / 7.0));
  EXPECT_EQ(a.max, 9.0);
}

TEST(Aggregate, SmallList) {
  const Aggregate a = aggregate({1, 2, 3, 4});  // mean 2.5, variance (2.25+0.25+0.25+2.25)/3
  EXPECT_EQ(a.mean, 2.5);
  EXPECT_EQ(a.std, std::sqrt(5.0 / 3.0));
  EXPECT_EQ(a.max, 4.0);
}

TEST(Aggregate, NegativeValuesAndMaxIsSigned) {
  const Aggregate a = aggregate({-1, -3});
  EXPECT_EQ(a.mean, -2.0);
  EXPECT_EQ(a.std, std::sqrt(2.0));
  EXPECT_EQ(a.max, -1.0);
}

TEST(Aggregate, OneValueHasZeroStd) {
  const Aggregate a = aggregate({3.84e-4});
  EXPECT_EQ(a.count, 1u);
  EXPECT_EQ(a.mean, 3.84e-4);
  EXPECT_EQ(a.std, 0.0);
  EXPECT_EQ(a.max, 3.84e-4);
}

TEST(Aggregate, EqualValuesHaveZeroStd) {
  const Aggregate a = aggregate(std::vector<double>(24, 7.04e-4));
  EXPECT_NEAR(a.mean, 7.04e-4, kRoundingTol * 7.04e-4);
  EXPECT_NEAR(a.std, 0.0, kRoundingTol * a.mean);  // the mean itself is rounded
}

TEST(Aggregate, BadInputsThrow) {
  EXPECT_NE(invalid_argument_of([] { aggregate({}); }).find("0 values"), std::string::npos);
  EXPECT_NE(invalid_argument_of([] { aggregate({1, NAN}); }).find("value sample 1"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------

TEST(GroupedValues, KeepsInsertionOrderAndAggregatesPerGroup) {
  GroupedValues values;
  EXPECT_TRUE(values.empty());
  values.add("symmetric", 1.0);
  values.add("asymmetric", 10.0);
  values.add("symmetric", 3.0);
  values.add("asymmetric", 20.0);
  values.add("asymmetric", 60.0);
  EXPECT_FALSE(values.empty());
  EXPECT_EQ(values.groups(), (std::vector<std::string>{"symmetric", "asymmetric"}));
  EXPECT_TRUE(values.has("asymmetric"));
  EXPECT_FALSE(values.has("left"));
  EXPECT_EQ(values.values("asymmetric"), (std::vector<double>{10, 20, 60}));

  const Aggregate symmetric = values.aggregate("symmetric");
  EXPECT_EQ(symmetric.count, 2u);
  EXPECT_EQ(symmetric.mean, 2.0);
  EXPECT_EQ(symmetric.std, std::sqrt(2.0));
  EXPECT_EQ(symmetric.max, 3.0);

  const Aggregate asymmetric = values.aggregate("asymmetric");  // mean 30; 400+100+900 over 2
  EXPECT_EQ(asymmetric.count, 3u);
  EXPECT_EQ(asymmetric.mean, 30.0);
  EXPECT_EQ(asymmetric.std, std::sqrt(700.0));
  EXPECT_EQ(asymmetric.max, 60.0);

  const Aggregate all = values.aggregate_all();  // 1 3 10 20 60: mean 18.8
  EXPECT_EQ(all.count, 5u);
  EXPECT_NEAR(all.mean, 18.8, kRoundingTol * 18.8);
  EXPECT_EQ(all.max, 60.0);
}

TEST(GroupedValues, BadUseThrows) {
  GroupedValues values;
  values.add("symmetric", 1.0);
  EXPECT_NE(invalid_argument_of([&] { values.aggregate("left"); })
                .find("no group \"left\" (groups: \"symmetric\")"),
            std::string::npos);
  EXPECT_NE(invalid_argument_of([&] { values.add("", 1.0); }).find("empty group label"),
            std::string::npos);
  EXPECT_NE(invalid_argument_of([&] { values.add("symmetric", NAN); }).find("finite"),
            std::string::npos);
  EXPECT_NE(invalid_argument_of([] { GroupedValues().aggregate_all(); }).find("0 values"),
            std::string::npos);
}

// ---------------------------------------------------------------------------------------------

TEST(CornerMetrics, MeanOfTheFourCorners) {
  CornerSignals truth, estimate;
  const std::array<double, 4> offsets = {1e-3, -2e-3, 0.5e-3, 4e-3};  // [m]
  for (std::size_t i = 0; i < 4; ++i) {
    truth[i] = std::vector<double>(100, 0.0);
    estimate[i] = std::vector<double>(100, offsets[i]);
  }
  const double expected = (1e-3 + 2e-3 + 0.5e-3 + 4e-3) / 4;
  EXPECT_NEAR(mean_corner_rmse(estimate, truth), expected, kRoundingTol * expected);
  EXPECT_NEAR(mean_corner_max_abs(estimate, truth), expected, kRoundingTol * expected);
  EXPECT_EQ(mean_corner_relative_rmse(estimate, truth, SteadyStateWindow{0, 10}), 0.0);
}

TEST(CornerMetrics, CornersMayDifferInLengthButNotFromTheirTruth) {
  CornerSignals truth, estimate;
  for (std::size_t i = 0; i < 4; ++i) {
    truth[i] = std::vector<double>(10 + i, 0.0);
    estimate[i] = std::vector<double>(10 + i, 2.0);
  }
  EXPECT_EQ(mean_corner_rmse(estimate, truth), 2.0);
  estimate[2].pop_back();
  const std::string message = invalid_argument_of([&] { mean_corner_rmse(estimate, truth); });
  EXPECT_NE(message.find("corner RL"), std::string::npos) << message;
  EXPECT_NE(message.find("11 samples, truth has 12"), std::string::npos) << message;
}

}  // namespace
}  // namespace ridesense::evaluation
