// The filter over samples at their own times (sample_filter.h): the same bits as the batch filter
// on its own grid, shortened steps, gaps, masked and clipped rows, refused times.
#include "estimation/sample_filter.h"

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/filter_run.h"
#include "paper_model.h"

namespace ridesense::estimation {
namespace {

using reduced::StateIndex;
using reduced::StateVec;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class SampleFilterTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = std::make_unique<reduced::ReducedModel>(test_support::fit_paper_reduced_model());
  }
  static std::unique_ptr<reduced::ReducedModel> model_;

  /// Estimator 2's rows with plausible R and Q, the ridesense variant, from the static state.
  static EkfSettings settings() {
    EkfSettings s;
    s.measurements = make_measurement_set("imu+zcg+hc+zr+dl");
    s.noise_variance.resize(s.measurements.size());
    for (int k = 0; k < s.measurements.size(); ++k) {
      switch (s.measurements.rows[k].component) {
        case Component::kAccelerometerLateral:
        case Component::kAccelerometerVertical: s.noise_variance[k] = 0.45 * 0.45; break;
        case Component::kGyroscopeRoll:
        case Component::kGyroscopePitch: s.noise_variance[k] = 0.011 * 0.011; break;
        case Component::kCentreOfGravityDummy: s.noise_variance[k] = 1e-4; break;
        case Component::kConstraint: s.noise_variance[k] = 1e-8; break;
        case Component::kContactDummy: s.noise_variance[k] = 1e-3; break;
        case Component::kDeflection: s.noise_variance[k] = 1e-4; break;
      }
    }
    s.process_noise = StateMat::Zero();
    for (int k = 0; k < reduced::kStateSize; ++k) s.process_noise(k, k) = k < StateIndex::kZ ? 1e-5 : 1e-9;
    s.variant = filter_variant("ridesense");
    s.initial_state = model_->static_state();
    s.initial_covariance = StateMat::Identity() * 1e-6;
    return s;
  }

  /// Samples at `rate` [Hz] from t = 1 / rate on: static readings plus a 2 Hz heave and pitch
  /// excitation and Gaussian noise (seeded).
  static std::vector<SensorSample> samples(double rate, double duration, unsigned seed = 7) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> n(0.0, 1.0);
    std::vector<SensorSample> out;
    const StateVec x0 = model_->static_state();
    for (long k = 1; k / rate <= duration + 1e-12; ++k) {
      SensorSample s;
      s.time = static_cast<double>(k) / rate;
      const double w = 2.0 * M_PI * 2.0 * s.time;
      s.accelerometer = {0.0, 0.45 * n(rng), kStandardGravity + 1.5 * std::sin(w) + 0.45 * n(rng)};
      s.gyroscope = {0.011 * n(rng), 0.02 * std::cos(w) + 0.011 * n(rng), 0.0};
      for (int i = 0; i < 4; ++i)
        s.strut_length[i] = x0[StateIndex::kDl + i] + 0.01 * std::sin(w + i) + 0.01 * n(rng);
      out.push_back(s);
    }
    return out;
  }

  /// The states the filter reports on its grid (index n), from the samples, to the last one.
  static std::vector<StateVec> grid_states(const EkfSettings& s, const std::vector<SensorSample>& in,
                                           SensorRanges ranges = {}, SampleCounts* counts = nullptr) {
    std::vector<StateVec> states;
    SampleFilter f(*model_, s, 0.0, ranges, [&](long n, const Ekf& ekf) {
      if (states.size() <= static_cast<std::size_t>(n)) states.resize(static_cast<std::size_t>(n) + 1);
      states[static_cast<std::size_t>(n)] = ekf.state();
    });
    for (const SensorSample& x : in) EXPECT_NE(f.push(x), SampleOutcome::kFailed) << f.error();
    EXPECT_TRUE(f.finish(in.back().time));
    if (counts) *counts = f.counts();
    return states;
  }
};
std::unique_ptr<reduced::ReducedModel> SampleFilterTest::model_;

TEST_F(SampleFilterTest, OnTheBatchFiltersGridItGivesTheBatchFiltersBits) {
  // 250 Hz samples at t = 0.004 k are measured on grid points 4 k: the batch filter's sequence
  // (run_filter: four time updates, then a measurement update), so every state is equal exactly.
  const EkfSettings s = settings();
  const std::vector<SensorSample> in = samples(250.0, 2.0);
  std::vector<MeasVec> ys(in.size() + 1, MeasVec::Zero(s.measurements.size()));  // ys[0] unused
  for (std::size_t k = 0; k < in.size(); ++k) {
    MeasVec& y = ys[k + 1];
    y.resize(s.measurements.size());
    for (int r = 0; r < s.measurements.size(); ++r) {
      const MeasurementRow& row = s.measurements.rows[r];
      switch (row.component) {
        case Component::kAccelerometerLateral: y[r] = in[k].accelerometer[1]; break;
        case Component::kAccelerometerVertical: y[r] = in[k].accelerometer[2]; break;
        case Component::kGyroscopeRoll: y[r] = in[k].gyroscope[0]; break;
        case Component::kGyroscopePitch: y[r] = in[k].gyroscope[1]; break;
        case Component::kDeflection: y[r] = in[k].strut_length[row.corner]; break;
        case Component::kCentreOfGravityDummy: y[r] = model_->parameters().z_static[StateIndex::kZcg]; break;
        default: y[r] = 0.0;
      }
    }
  }
  const FilterOutput batch = run_filter(*model_, s, ys, 2000);
  ASSERT_TRUE(batch.ok) << batch.error;
  SampleCounts counts;
  const std::vector<StateVec> sampled = grid_states(s, in, {}, &counts);
  ASSERT_EQ(sampled.size(), batch.state.size());
  for (std::size_t n = 0; n < sampled.size(); ++n)
    ASSERT_TRUE(sampled[n] == batch.state[n]) << "grid point " << n;
  EXPECT_EQ(counts.updates, 500);
  EXPECT_EQ(counts.gaps, 0);
  EXPECT_EQ(counts.masked_rows, 0);
}

TEST_F(SampleFilterTest, TwoShortenedStepsAddUpToOneStep) {
  // A gap between grid points: the filter steps onto it and off it again. Forward Euler over
  // dt1 + dt2 = dt differs from one step of dt at O(dt1 dt2) in one step of twenty: measured
  // 1e-4 of the state's motion over the 20 ms (the wheels' fast modes), asserted < 1e-3. A step
  // lost or taken twice would be 1/20 = 5e-2; Q added in full on both short steps shows in P.
  const EkfSettings s = settings();
  SensorSample gap;
  for (double& v : gap.accelerometer) v = kNaN;
  for (double& v : gap.gyroscope) v = kNaN;
  gap.time = 0.0103;  // between grid points 10 and 11
  StateVec x0 = model_->static_state();
  x0[StateIndex::kZDot + StateIndex::kZcg] = 0.1;
  x0[StateIndex::kZDot + StateIndex::kPitch] = 0.05;
  EkfSettings moving = s;
  moving.initial_state = x0;
  SampleFilter f(*model_, moving, 0.0);
  EXPECT_EQ(f.push(gap), SampleOutcome::kGap);
  EXPECT_NEAR(f.time(), 0.0103, 1e-15);
  ASSERT_TRUE(f.finish(0.020));
  EXPECT_EQ(f.grid_index(), 20);
  Ekf plain(*model_, moving);
  for (int n = 0; n < 20; ++n) ASSERT_TRUE(plain.predict());
  const StateVec d = f.ekf().state() - plain.state();
  const StateVec moved = plain.state() - x0;
  EXPECT_LT(d.cwiseAbs().maxCoeff(), 1e-3 * moved.cwiseAbs().maxCoeff()) << d.transpose();
  EXPECT_GT(d.cwiseAbs().maxCoeff(), 0.0);  // the steps really were split
  const StateMat dp = f.ekf().covariance() - plain.covariance();
  const StateMat grown = plain.covariance() - moving.initial_covariance;
  EXPECT_LT(dp.cwiseAbs().maxCoeff(), 1e-3 * grown.cwiseAbs().maxCoeff());
  // The share of Q: the same split without process noise leaves the split's own difference of
  // A P A^T; what Q adds to the difference must be far below one Q (1e-5 on the rates), which
  // Q taken in full on both short steps would add.
  EkfSettings quiet = moving;
  quiet.process_noise.setZero();
  SampleFilter fq(*model_, quiet, 0.0);
  EXPECT_EQ(fq.push(gap), SampleOutcome::kGap);
  ASSERT_TRUE(fq.finish(0.020));
  Ekf plain_quiet(*model_, quiet);
  for (int n = 0; n < 20; ++n) ASSERT_TRUE(plain_quiet.predict());
  const StateMat dq = fq.ekf().covariance() - plain_quiet.covariance();
  EXPECT_LT((dp - dq).cwiseAbs().maxCoeff(), 0.1 * 1e-5);
  EXPECT_EQ(f.counts().gaps, 1);
  EXPECT_EQ(f.counts().updates, 0);
}

TEST_F(SampleFilterTest, ANanRowMovesNothingLikeARowOfInfiniteNoise) {
  // accel_y NaN: masked. The same update with that row's R at 1e30 moves x and P by < 1e-12.
  const EkfSettings s = settings();
  std::vector<SensorSample> in = samples(250.0, 0.2);
  for (SensorSample& x : in) x.accelerometer[1] = kNaN;
  SampleCounts counts;
  const std::vector<StateVec> masked = grid_states(s, in, {}, &counts);
  EXPECT_EQ(counts.masked_rows, static_cast<long>(in.size()));
  EXPECT_EQ(counts.gaps, 0);
  EkfSettings deaf = s;
  for (SensorSample& x : in) x.accelerometer[1] = 123.0;  // whatever it reads, it is not heard
  deaf.noise_variance[0] = 1e30;
  ASSERT_EQ(deaf.measurements.rows[0].component, Component::kAccelerometerLateral);
  const std::vector<StateVec> ignored = grid_states(deaf, in);
  ASSERT_EQ(masked.size(), ignored.size());
  for (std::size_t n = 0; n < masked.size(); ++n)
    ASSERT_LT((masked[n] - ignored[n]).cwiseAbs().maxCoeff(), 1e-12) << n;
}

TEST_F(SampleFilterTest, ClippedValuesAreCountedAndNotUsed) {
  // An accelerometer range of 11 m/s^2: the vertical readings beyond it are clipped (masked),
  // and the estimate equals the one from a log with NaN in their place, bit for bit.
  const EkfSettings s = settings();
  std::vector<SensorSample> in = samples(250.0, 1.0);
  SensorRanges ranges;
  ranges.accelerometer = 11.0;
  long expected = 0;
  std::vector<SensorSample> nan_in = in;
  for (std::size_t k = 0; k < in.size(); ++k) {
    for (int a : {1, 2}) {
      if (std::abs(in[k].accelerometer[a]) >= 11.0) {
        ++expected;
        nan_in[k].accelerometer[a] = kNaN;
      }
    }
  }
  ASSERT_GT(expected, 20);  // the 1.5 m/s^2 heave takes many readings beyond 11 m/s^2
  SampleCounts counts;
  const std::vector<StateVec> clipped = grid_states(s, in, ranges, &counts);
  EXPECT_EQ(counts.clipped, expected);
  EXPECT_EQ(counts.masked_rows, expected);
  const std::vector<StateVec> with_nan = grid_states(s, nan_in);
  ASSERT_EQ(clipped.size(), with_nan.size());
  for (std::size_t n = 0; n < clipped.size(); ++n) ASSERT_TRUE(clipped[n] == with_nan[n]) << n;
}

TEST_F(SampleFilterTest, JitteredSamplesAtTheirOwnTimes) {
  // 100 Hz with +-0.3 ms jitter and 2 % gaps: every sample is measured at its own time (off the
  // grid), the grid is reported without a hole, and the estimate stays near the 100 Hz one on
  // the exact grid (the excitation is slow: 2 Hz).
  const EkfSettings s = settings();
  const std::vector<SensorSample> exact = samples(100.0, 2.0);
  std::vector<SensorSample> jittered = exact;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> jitter(-3e-4, 3e-4);
  std::bernoulli_distribution drop(0.02);
  long dropped = 0;
  for (SensorSample& x : jittered) {
    x.time += jitter(rng);
    if (drop(rng)) {
      ++dropped;
      for (double& v : x.accelerometer) v = kNaN;
      for (double& v : x.gyroscope) v = kNaN;
      for (double& v : x.strut_length) v = kNaN;
    }
  }
  ASSERT_GT(dropped, 0);
  SampleCounts counts;
  const std::vector<StateVec> a = grid_states(s, jittered, {}, &counts);
  const std::vector<StateVec> b = grid_states(s, exact);
  EXPECT_EQ(counts.gaps, dropped);
  EXPECT_EQ(counts.updates, static_cast<long>(jittered.size()) - dropped);
  ASSERT_GE(a.size(), 1990u);
  double worst_pitch = 0.0;
  for (std::size_t n = 0; n < std::min(a.size(), b.size()); ++n) {
    ASSERT_TRUE(std::isfinite(a[n].sum())) << n;
    worst_pitch = std::max(worst_pitch, std::abs(a[n][StateIndex::kZ + StateIndex::kPitch] -
                                                 b[n][StateIndex::kZ + StateIndex::kPitch]));
  }
  EXPECT_LT(worst_pitch, 2e-3);  // rad: jitter and gaps move the estimate little
}

TEST_F(SampleFilterTest, ADuplicateOrEarlierTimeIsRefusedAndTheFilterGoesOn) {
  const EkfSettings s = settings();
  std::vector<SensorSample> in = samples(250.0, 0.1);
  SampleFilter f(*model_, s, 0.0);
  ASSERT_EQ(f.push(in[0]), SampleOutcome::kUpdated);
  ASSERT_EQ(f.push(in[1]), SampleOutcome::kUpdated);
  const StateVec before = f.ekf().state();
  EXPECT_EQ(f.push(in[1]), SampleOutcome::kRefused);
  EXPECT_NE(f.error().find("duplicate"), std::string::npos) << f.error();
  EXPECT_EQ(f.push(in[0]), SampleOutcome::kRefused);
  EXPECT_NE(f.error().find("before the previous"), std::string::npos) << f.error();
  SensorSample nan_time = in[2];
  nan_time.time = kNaN;
  EXPECT_EQ(f.push(nan_time), SampleOutcome::kRefused);
  EXPECT_TRUE(f.ekf().state() == before);
  EXPECT_EQ(f.push(in[2]), SampleOutcome::kUpdated);
  EXPECT_EQ(f.counts().refused, 3);
  EXPECT_EQ(f.counts().updates, 3);
}

TEST_F(SampleFilterTest, AFailureRestartsTheRidesenseFilterAndTheLogGoesOn) {
  // A reading of 1e200 m/s^2 (finite, within an unlimited range) throws the state so far that the
  // filter fails at that sample or the next: the ridesense variant restarts from the initial state
  // (SampleCounts::restarts) and takes every later sample, the paper's stops there.
  std::vector<SensorSample> in = samples(250.0, 0.6);
  in[50].accelerometer[2] = 1e200;
  SampleFilter f(*model_, settings(), 0.0);
  for (const SensorSample& x : in) EXPECT_NE(f.push(x), SampleOutcome::kFailed) << f.error();
  EXPECT_EQ(f.counts().restarts, 1);
  EXPECT_GE(f.counts().first_restart_time, in[50].time - 1e-9);
  EXPECT_LE(f.counts().first_restart_time, in[51].time + 1e-9);
  EXPECT_FALSE(f.counts().first_restart_error.empty());
  EXPECT_GE(f.counts().updates, static_cast<long>(in.size()) - 2);
  EXPECT_TRUE(f.finish(in.back().time));
  EXPECT_TRUE(f.ekf().state().allFinite());

  EkfSettings paper = settings();
  paper.variant.restart_on_failure = false;
  SampleFilter g(*model_, paper, 0.0);
  std::size_t failed_at = in.size();
  for (std::size_t k = 0; k < in.size() && failed_at == in.size(); ++k)
    if (g.push(in[k]) == SampleOutcome::kFailed) failed_at = k;
  EXPECT_TRUE(failed_at == 50 || failed_at == 51) << failed_at;
  EXPECT_EQ(g.counts().restarts, 0);
}

}  // namespace
}  // namespace ridesense::estimation
