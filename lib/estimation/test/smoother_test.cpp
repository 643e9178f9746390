#include "estimation/smoother.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "estimation/kalman_update.h"
#include "math/random.h"
#include "paper_model.h"

namespace ridesense::estimation {
namespace {

using reduced::StateVec;

constexpr double kRoundOff = 1e-9;  // relative, RTS against the batch solution (both ~1e-13)
/// Smoothed variance <= filtered, up to round-off of the filtered one.
constexpr double kVarianceSlack = 1e-9;

/// A linear-Gaussian constant-velocity system with a time-varying damping, stepped like the EKF:
/// time updates every step, position measured every `kEvery`-th one. The RTS smoother over the
/// steps must equal the batch information-form (least-squares) solution over all states.
TEST(RtsStep, LinearGaussianSmootherEqualsTheBatchLeastSquaresSolution) {
  constexpr int kN = 2, kSteps = 60, kEvery = 4;
  using Vec = Eigen::Vector2d;
  using Mat = Eigen::Matrix2d;
  const double dt = 0.05, r_var = 0.04;
  Mat q;
  q << 1e-4 * dt * dt * dt / 3, 1e-4 * dt * dt / 2, 1e-4 * dt * dt / 2, 1e-4 * dt;
  q *= 50.0;
  const Vec m0(0.2, 0.9);
  Mat p0;
  p0 << 0.5, 0.1, 0.1, 0.3;
  std::vector<Mat> a(kSteps + 1);
  for (int k = 1; k <= kSteps; ++k) a[k] << 1, dt, 0, 1 - 0.02 * std::sin(0.3 * k);
  // Truth and measurements (seeded).
  math::NormalStream rng(7);
  const Eigen::LLT<Mat> q_chol(q);
  Vec truth(0.0, 1.0);
  std::vector<double> y(kSteps + 1, 0.0);
  for (int k = 1; k <= kSteps; ++k) {
    truth = a[k] * truth + q_chol.matrixL() * Vec(rng.normal(), rng.normal());
    y[k] = truth[0] + std::sqrt(r_var) * rng.normal();
  }
  // Forward: the filter, keeping what the smoother reads.
  std::vector<Vec> x_f(kSteps + 1), x_p(kSteps + 1);
  std::vector<Mat> p_f(kSteps + 1), p_p(kSteps + 1);
  x_f[0] = m0;
  p_f[0] = p0;
  for (int k = 1; k <= kSteps; ++k) {
    x_p[k] = a[k] * x_f[k - 1];
    p_p[k] = a[k] * p_f[k - 1] * a[k].transpose() + q;
    x_f[k] = x_p[k];
    p_f[k] = p_p[k];
    if (k % kEvery == 0) {
      KalmanUpdate<kN>::MVec yy(1), h(1), r(1);
      yy << y[k];
      h << x_f[k][0];
      r << r_var;
      KalmanUpdate<kN>::HMat hj(1, kN);
      hj << 1, 0;
      KalmanUpdate<kN> update;
      ASSERT_TRUE(update.apply(&x_f[k], &p_f[k], yy, h, hj, r)) << update.error;
    }
  }
  // Backward: RTS.
  std::vector<Vec> x_s(kSteps + 1);
  std::vector<Mat> p_s(kSteps + 1);
  Vec xs = x_f[kSteps];
  Mat ps = p_f[kSteps];
  x_s[kSteps] = xs;
  p_s[kSteps] = ps;
  RtsStep<kN> rts;
  for (int k = kSteps - 1; k >= 0; --k) {
    ASSERT_TRUE(rts.apply(x_f[k], p_f[k], a[k + 1], x_p[k + 1], p_p[k + 1], &xs, &ps));
    x_s[k] = xs;
    p_s[k] = ps;
    EXPECT_EQ(ps, ps.transpose());
  }
  // Batch: minimise |x0 - m0|^2_P0^-1 + sum |x_k - A_k x_k-1|^2_Q^-1 + sum |y_k - x_k,0|^2 / r
  // over all 2 (kSteps + 1) entries at once; the mean solves J x = b, the marginal covariances
  // are the diagonal blocks of J^-1.
  const int dim = kN * (kSteps + 1);
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(dim, dim);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(dim);
  const Mat p0_inv = p0.inverse(), q_inv = q.inverse();
  j.block<kN, kN>(0, 0) += p0_inv;
  b.segment<kN>(0) += p0_inv * m0;
  for (int k = 1; k <= kSteps; ++k) {
    const int c = kN * k, pc = kN * (k - 1);
    j.block<kN, kN>(pc, pc) += a[k].transpose() * q_inv * a[k];
    j.block<kN, kN>(pc, c) -= a[k].transpose() * q_inv;
    j.block<kN, kN>(c, pc) -= q_inv * a[k];
    j.block<kN, kN>(c, c) += q_inv;
    if (k % kEvery == 0) {
      j(c, c) += 1.0 / r_var;
      b[c] += y[k] / r_var;
    }
  }
  const Eigen::VectorXd x_batch = j.ldlt().solve(b);
  const Eigen::MatrixXd cov_batch = j.inverse();
  double worst_mean = 0, worst_cov = 0;
  for (int k = 0; k <= kSteps; ++k) {
    const Vec xb = x_batch.segment<kN>(kN * k);
    const Mat pb = cov_batch.block<kN, kN>(kN * k, kN * k);
    worst_mean = std::max(worst_mean, (x_s[k] - xb).cwiseAbs().maxCoeff() / xb.cwiseAbs().maxCoeff());
    worst_cov = std::max(worst_cov, (p_s[k] - pb).cwiseAbs().maxCoeff() / pb.cwiseAbs().maxCoeff());
    for (int i = 0; i < kN; ++i)  // (b) smoothed variance <= filtered
      EXPECT_LE(p_s[k](i, i), p_f[k](i, i) * (1 + kVarianceSlack)) << "step " << k;
  }
  char worst[64];
  std::snprintf(worst, sizeof worst, "%.3g / %.3g", worst_mean, worst_cov);
  RecordProperty("worst_relative_error_mean_covariance", worst);
  EXPECT_LT(worst_mean, kRoundOff);
  EXPECT_LT(worst_cov, kRoundOff);
  // Away from the last measurement the smoother must have learnt something the filter had not.
  EXPECT_LT(p_s[kSteps / 2](0, 0), 0.9 * p_f[kSteps / 2](0, 0));
  // (d) the last sample is the filter's.
  EXPECT_EQ(x_s[kSteps], x_f[kSteps]);
  EXPECT_EQ(p_s[kSteps], p_f[kSteps]);
}

TEST(RtsStep, AnIndefinitePriorIsRefusedAndLeavesTheSmoothedStateAlone) {
  RtsStep<2> rts;
  const Eigen::Matrix2d p = Eigen::Matrix2d::Identity();
  Eigen::Matrix2d indefinite;
  indefinite << 1, 2, 2, 1;
  Eigen::Vector2d x_s(1, 2);
  Eigen::Matrix2d p_s = 3 * p;
  EXPECT_FALSE(rts.apply(Eigen::Vector2d::Zero(), p, p, Eigen::Vector2d::Zero(), indefinite, &x_s, &p_s));
  EXPECT_EQ(x_s, Eigen::Vector2d(1, 2));
  EXPECT_EQ(p_s, 3 * p);
}

TEST(PackedCovariance, RoundTripIsExactAndSymmetric) {
  StateMat p;
  for (int r = 0; r < reduced::kStateSize; ++r)
    for (int c = 0; c < reduced::kStateSize; ++c) p(r, c) = p(c, r) = std::sin(1.0 + r * 31 + c) * (r + 1) + (r == c) * 40;
  const StateMat back = unpack_symmetric(pack_lower(p));
  EXPECT_EQ(back, p);
}

/// The 30-state EKF over a run of the reduced model itself (truth: forward Euler from a moving
/// state, measurements of estimator 1 with seeded noise).
class SmootherModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = new reduced::ReducedModel(test_support::fit_paper_reduced_model()); }
  static void TearDownTestSuite() { delete model_; }
  static reduced::ReducedModel* model_;
};
reduced::ReducedModel* SmootherModelTest::model_ = nullptr;

TEST_F(SmootherModelTest, SmoothsTheFiltersStepsWithoutChangingTheFilter) {
  const reduced::ReducedModel& model = *model_;
  EkfSettings settings;
  settings.measurements = estimator_measurements(1);
  const int m = settings.measurements.size();
  settings.noise_variance = MeasVec::Constant(m, 1e-4);
  settings.process_noise = StateMat::Identity() * 1e-8;
  settings.initial_state = model.static_state();
  settings.initial_covariance = StateMat::Identity() * 1e-6;
  const long steps = 301;  // the last sample is two steps after a measurement update
  std::vector<StateVec> truth(steps + 1);
  truth[0] = test_support::moving_state_of(model);
  for (long n = 1; n <= steps; ++n) truth[n] = propagate(model, truth[n - 1], settings.time_step);
  math::NormalStream rng(3);
  std::vector<MeasVec> ys(steps / settings.update_every + 1, MeasVec::Zero(m));
  for (std::size_t k = 1; k < ys.size(); ++k) {
    MeasVec h;
    MeasJac hj;
    measure(model, settings.measurements, settings.gravity, truth[k * settings.update_every], &h, &hj);
    for (int i = 0; i < m; ++i) ys[k][i] = h[i] + 1e-2 * rng.normal();
  }
  const FilterOutput plain = run_filter(model, settings, ys, steps);
  FilterOutput filtered;
  FilterCheckpoints checkpoints;
  run_filter(model, settings, ys, steps, &filtered, nullptr, &checkpoints);
  ASSERT_TRUE(filtered.ok) << filtered.error;
  EXPECT_EQ(filtered.state, plain.state);  // recording checkpoints changes nothing
  EXPECT_EQ(filtered.variance, plain.variance);
  ASSERT_EQ(checkpoints.step.size(), ys.size());
  EXPECT_EQ(checkpoints.step[1], settings.update_every);
  const SmootherOutput smoothed = smooth_rts(model, settings, filtered, checkpoints);
  ASSERT_TRUE(smoothed.ok) << smoothed.error;
  ASSERT_EQ(smoothed.state.size(), filtered.state.size());
  EXPECT_EQ(smoothed.state.back(), filtered.state.back());
  EXPECT_EQ(smoothed.variance.back(), filtered.variance.back());
  int strictly_lower = 0;
  for (std::size_t n = 0; n < filtered.state.size(); ++n)
    for (int i = 0; i < reduced::kStateSize; ++i) {
      ASSERT_LE(smoothed.variance[n][i], filtered.variance[n][i] * (1 + kVarianceSlack)) << "n " << n << " i " << i;
      strictly_lower += smoothed.variance[n][i] < 0.99 * filtered.variance[n][i];
    }
  EXPECT_GT(strictly_lower, 1000);  // the smoother is not the filter
  // Closer to the truth over the run, in the sum of squares scaled by the filter's variance.
  double filter_error = 0, smoother_error = 0;
  for (std::size_t n = 0; n < filtered.state.size(); ++n) {
    const StateVec scale = filtered.variance[n].cwiseSqrt().cwiseInverse();
    filter_error += (filtered.state[n] - truth[n]).cwiseProduct(scale).squaredNorm();
    smoother_error += (smoothed.state[n] - truth[n]).cwiseProduct(scale).squaredNorm();
  }
  EXPECT_LT(smoother_error, filter_error);
  // Settings other than the filter's are a caller's bug.
  EkfSettings other = settings;
  other.time_step = 2e-3;
  EXPECT_THROW(smooth_rts(model, other, filtered, checkpoints), InternalError);
}

TEST_F(SmootherModelTest, AStoppedFilterIsNotSmoothed) {
  FilterOutput filtered;
  filtered.ok = false;
  filtered.error = "S not positive definite at t = 0.1 s";
  const SmootherOutput s = smooth_rts(*model_, EkfSettings{}, filtered, FilterCheckpoints{});
  EXPECT_FALSE(s.ok);
  EXPECT_NE(s.error.find("S not positive definite"), std::string::npos);
}

TEST_F(SmootherModelTest, ARestartedFilterIsNotSmoothed) {
  // The time updates do not chain across a restart (FilterVariant::restart_on_failure).
  FilterOutput filtered;
  filtered.restart_time = {1.668};
  filtered.restart_error = {"covariance P lost positive definiteness"};
  const SmootherOutput s = smooth_rts(*model_, EkfSettings{}, filtered, FilterCheckpoints{});
  EXPECT_FALSE(s.ok);
  EXPECT_EQ(s.error, "the filter restarted at t = 1.6680 s: not smoothed");
}

}  // namespace
}  // namespace ridesense::estimation
