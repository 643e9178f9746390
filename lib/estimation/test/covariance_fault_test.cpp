// Covariance faults of the EKF: a filter whose covariance stops being a covariance (indefinite,
// not finite) must stop with a diagnostic naming the failing check and the time, leave no
// half-updated state behind, and hand back the output up to the last good step, so that a
// caller (ekf-run, tuneq) reports the run as failed instead of writing garbage. Settings that
// validate() refuses (negative R or Q) are forced past it here on purpose: the filter must
// check every update itself (ekf.h).
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "estimation/ekf.h"
#include "estimation/filter_run.h"
#include "estimation/kalman_update.h"
#include "paper_model.h"

namespace ridesense::estimation {
namespace {

using reduced::StateIndex;
using reduced::StateVec;

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// ---- the measurement update alone (KalmanUpdate), one check at a time ----------------------

struct TwoStates {
  using U = KalmanUpdate<2>;
  Eigen::Vector2d x{0.5, -0.25};
  Eigen::Matrix2d p = Eigen::Matrix2d::Identity();
  U::HMat h = U::HMat(1, 2);
  U::MVec y = U::MVec(1), hx = U::MVec(1), r = U::MVec(1);
  TwoStates() {
    h << 1.0, 0.0;
    y << 1.0;
    hx << 0.5;
    r << 1.0;
  }
};

TEST(CovarianceFault, AnIndefiniteInnovationCovarianceIsRefusedBeforeTouchingTheState) {
  TwoStates t;
  t.r << -2.0;  // S = H P H^T + R = 1 - 2 < 0
  const Eigen::Vector2d x0 = t.x;
  const Eigen::Matrix2d p0 = t.p;
  KalmanUpdate<2> update;
  EXPECT_FALSE(update.apply(&t.x, &t.p, t.y, t.hx, t.h, t.r));
  EXPECT_EQ(update.error, "innovation covariance S not positive definite");
  EXPECT_EQ(t.x, x0);  // nothing was applied
  EXPECT_EQ(t.p, p0);
}

TEST(CovarianceFault, AnUpdateLeavingAnIndefiniteCovarianceIsReported) {
  TwoStates t;
  t.p(1, 1) = -1.0;  // the unmeasured state has a negative variance: S = 2 is fine, P is not
  KalmanUpdate<2> update;
  EXPECT_FALSE(update.apply(&t.x, &t.p, t.y, t.hx, t.h, t.r));
  EXPECT_EQ(update.error, "covariance P lost positive definiteness");
}

TEST(CovarianceFault, ANonFiniteMeasurementIsReported) {
  TwoStates t;
  t.y << std::numeric_limits<double>::quiet_NaN();
  KalmanUpdate<2> update;
  EXPECT_FALSE(update.apply(&t.x, &t.p, t.y, t.hx, t.h, t.r));
  EXPECT_EQ(update.error, "non-finite state or covariance after the update");
}

TEST(CovarianceFault, AHealthyUpdatePasses) {
  TwoStates t;
  KalmanUpdate<2> update;
  ASSERT_TRUE(update.apply(&t.x, &t.p, t.y, t.hx, t.h, t.r)) << update.error;
  EXPECT_TRUE(update.error.empty());
  EXPECT_NEAR(t.p(0, 0), 0.5, 1e-15);
}

// ---- the 30-state EKF on the fitted reduced model ------------------------------------------

class CovarianceFaultEkf : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new reduced::ReducedModel(test_support::fit_paper_reduced_model());
  }
  static void TearDownTestSuite() { delete model_; }

  /// Valid settings of the IMU estimator (validate() passes), at rest.
  static EkfSettings settings() {
    EkfSettings s;
    s.measurements = estimator_measurements(1);
    s.noise_variance = MeasVec::Constant(s.measurements.size(), 1e-4);
    s.initial_state = model_->static_state();
    s.process_noise = StateMat::Identity() * 1e-10;
    s.initial_covariance = StateMat::Identity() * 1e-6;
    return s;
  }
  /// The noise-free measurements of the static state, one per update (index 0 unused).
  static std::vector<MeasVec> still_measurements(const EkfSettings& s, int count) {
    MeasVec h;
    measure(*model_, s.measurements, s.gravity, model_->static_state(), &h, nullptr);
    return std::vector<MeasVec>(count, h);
  }
  static reduced::ReducedModel* model_;
};
reduced::ReducedModel* CovarianceFaultEkf::model_ = nullptr;

TEST_F(CovarianceFaultEkf, TheValidSettingsRunCleanly) {
  const EkfSettings s = settings();
  ASSERT_EQ(s.validate(), "");
  const FilterOutput out = run_filter(*model_, s, still_measurements(s, 11), 40);
  EXPECT_TRUE(out.ok) << out.error;
  EXPECT_EQ(out.time.size(), 41u);
  EXPECT_EQ(out.update_time.size(), 10u);
}

TEST_F(CovarianceFaultEkf, ANegativeMeasurementVarianceStopsTheFirstUpdateWithItsTime) {
  EkfSettings s = settings();
  s.noise_variance[0] = -1.0;  // accel_y: refused by validate(), forced here
  ASSERT_NE(s.validate(), "");
  Ekf ekf(*model_, s);
  for (int n = 0; n < s.update_every; ++n) ASSERT_TRUE(ekf.predict()) << ekf.error();
  const StateVec x_before = ekf.state();
  const UpdateResult r = ekf.update(still_measurements(s, 2)[1]);
  ASSERT_FALSE(r.ok);
  // The check, the time of the update and the size of P, in one line.
  EXPECT_TRUE(contains(r.error, "innovation covariance S not positive definite")) << r.error;
  EXPECT_TRUE(contains(r.error, "at t = 0.0040 s")) << r.error;
  EXPECT_TRUE(contains(r.error, "min diag P = ")) << r.error;
  EXPECT_EQ(ekf.error(), r.error);
  EXPECT_EQ(ekf.state(), x_before);  // the refused update changed nothing
}

TEST_F(CovarianceFaultEkf, ANegativeInitialVarianceIsCaughtAtTheFirstUpdate) {
  EkfSettings s = settings();
  s.initial_covariance(StateIndex::kDlDot, StateIndex::kDlDot) = -1e-2;  // not a covariance
  ASSERT_NE(s.validate(), "");
  const FilterOutput out = run_filter(*model_, s, still_measurements(s, 11), 40);
  ASSERT_FALSE(out.ok);
  EXPECT_TRUE(contains(out.error, "positive definite")) << out.error;
  EXPECT_TRUE(contains(out.error, "at t = 0.0040 s")) << out.error;
  // (Its diagonal may well be positive by then: the time update spreads the negative variance
  // into correlations, so "min diag P" need not show the fault; the check is on P as a whole.)
  EXPECT_TRUE(contains(out.error, "min diag P = ")) << out.error;
  // The output stops at the last good step: t = 0, 1, 2, 3 ms (the 4th step's update failed).
  ASSERT_EQ(out.time.size(), 4u);
  EXPECT_NEAR(out.time.back(), 0.003, 1e-12);
  EXPECT_TRUE(out.update_time.empty());
  EXPECT_EQ(out.state.size(), out.time.size());
  EXPECT_EQ(out.variance.size(), out.time.size());
}

TEST_F(CovarianceFaultEkf, AnIndefiniteProcessNoiseIsCaughtWhereItBitesWithTheStepRecoverable) {
  // A negative variance of z_CG in Q: P loses definiteness a little more with every time update;
  // the filter must stop at the first update that sees it, at a time consistent with its output.
  EkfSettings s = settings();
  s.process_noise(StateIndex::kZ, StateIndex::kZ) = -1e-3;
  ASSERT_NE(s.validate(), "");
  const long steps = 400;
  const FilterOutput out = run_filter(*model_, s, still_measurements(s, steps / 4 + 1), steps);
  ASSERT_FALSE(out.ok);
  EXPECT_TRUE(contains(out.error, "positive definite")) << out.error;
  // The failing step n is the one after the last recorded sample: t = n dt.
  const long n = static_cast<long>(out.time.size());
  ASSERT_GE(n, 4);
  ASSERT_LT(n, steps);
  char at[40];
  std::snprintf(at, sizeof at, "at t = %.4f s", n * s.time_step);
  EXPECT_TRUE(contains(out.error, at)) << out.error << " (expected " << at << ")";
  EXPECT_EQ(n % s.update_every, 0) << "a definiteness failure belongs to a measurement update";
  EXPECT_EQ(out.update_time.size(), static_cast<std::size_t>(n / s.update_every - 1));
}

TEST_F(CovarianceFaultEkf, ANonFiniteStateStopsTheTimeUpdateWithItsTime) {
  EkfSettings s = settings();
  s.initial_state[StateIndex::kZDot] = std::numeric_limits<double>::infinity();
  Ekf ekf(*model_, s);
  EXPECT_FALSE(ekf.predict());
  EXPECT_TRUE(contains(ekf.error(), "non-finite")) << ekf.error();
  EXPECT_TRUE(contains(ekf.error(), "after the time update at t = 0.0010 s")) << ekf.error();
  const FilterOutput out = run_filter(*model_, s, still_measurements(s, 11), 40);
  ASSERT_FALSE(out.ok);
  EXPECT_EQ(out.error, ekf.error());
  EXPECT_EQ(out.time.size(), 1u);  // only the initial sample
}

TEST_F(CovarianceFaultEkf, AReusedOutputAfterAFailedAndALongerRunEqualsFreshOnes) {
  // ekf-run's workers reuse one FilterOutput: nothing of an earlier run may leak into the next.
  const EkfSettings good = settings();
  EkfSettings bad = settings();
  bad.initial_covariance(StateIndex::kDlDot, StateIndex::kDlDot) = -1e-2;
  FilterOutput reused;
  run_filter(*model_, good, still_measurements(good, 101), 400, &reused);  // a longer run first
  ASSERT_TRUE(reused.ok);
  run_filter(*model_, bad, still_measurements(bad, 11), 40, &reused);
  const FilterOutput fresh_bad = run_filter(*model_, bad, still_measurements(bad, 11), 40);
  EXPECT_FALSE(reused.ok);
  EXPECT_EQ(reused.error, fresh_bad.error);
  EXPECT_EQ(reused.time, fresh_bad.time);
  EXPECT_EQ(reused.state, fresh_bad.state);
  run_filter(*model_, good, still_measurements(good, 11), 40, &reused);
  const FilterOutput fresh = run_filter(*model_, good, still_measurements(good, 11), 40);
  EXPECT_TRUE(reused.ok);
  EXPECT_EQ(reused.error, "");
  EXPECT_EQ(reused.time, fresh.time);
  EXPECT_EQ(reused.state, fresh.state);  // bit for bit
  EXPECT_EQ(reused.variance, fresh.variance);
  EXPECT_EQ(reused.update_time, fresh.update_time);
  EXPECT_EQ(reused.innovation, fresh.innovation);
  EXPECT_EQ(reused.innovation_variance, fresh.innovation_variance);
  EXPECT_EQ(reused.nis, fresh.nis);
}

}  // namespace
}  // namespace ridesense::estimation
