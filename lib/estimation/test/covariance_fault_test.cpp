// Covariance faults of the EKF: a filter whose covariance stops being a covariance (indefinite,
// not finite) must stop with a diagnostic naming the failing check and the time, leave no
// half-updated state behind, and hand back the output up to the last good step, so that a
// caller (ekf-run, tuneq) reports the run as failed instead of writing garbage. The measurement
// update's checks are tested on their own (KalmanUpdate); the 30-state filter only takes
// settings that validate() accepts (its constructor demands them: a negative R or Q is a
// caller's bug, InternalError), so there a fault is brought in by a non-finite measurement.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "estimation/ekf.h"
#include "estimation/filter_run.h"
#include "estimation/kalman_update.h"
#include "math/demand.h"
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

// ---- the filter's contract: settings it is given are valid, measurements have its rows --------

TEST_F(CovarianceFaultEkf, SettingsThatValidateRefusesAreAnInternalErrorOfTheConstructor) {
  std::vector<std::pair<std::string, EkfSettings>> cases;
  cases.emplace_back("negative R", settings());
  cases.back().second.noise_variance[0] = -1.0;  // accel_y
  cases.emplace_back("negative P0", settings());
  cases.back().second.initial_covariance(StateIndex::kDlDot, StateIndex::kDlDot) = -1e-2;
  cases.emplace_back("indefinite Q", settings());
  cases.back().second.process_noise(StateIndex::kZ, StateIndex::kZ) = -1e-3;
  cases.emplace_back("R of another size", settings());
  cases.back().second.noise_variance = MeasVec::Constant(12, 1e-4);
  cases.emplace_back("time step 0", settings());
  cases.back().second.time_step = 0.0;
  for (const auto& [name, s] : cases) {
    const std::string reason = s.validate();
    ASSERT_NE(reason, "") << name;
    try {
      Ekf ekf(*model_, s);
      ADD_FAILURE() << name << ": the constructor took settings validate() refuses";
    } catch (const InternalError& e) {
      EXPECT_TRUE(contains(e.what(), "EKF settings: " + reason)) << name << ": " << e.what();
      EXPECT_TRUE(contains(e.what(), "lib/estimation/ekf.cpp:")) << e.what();
    }
    EXPECT_THROW(run_filter(*model_, s, still_measurements(settings(), 11), 40), InternalError) << name;
  }
}

TEST_F(CovarianceFaultEkf, MoreRowsThanTheCapAreRefused) {
  EkfSettings s = settings();
  // 4 + 4 x 4 = 20 rows: the cap itself is allowed ...
  s.measurements = make_measurement_set("imu+dl+dl+dl+dl");
  ASSERT_EQ(s.measurements.size(), kMaxMeasurementRows);
  s.noise_variance = MeasVec::Constant(kMaxMeasurementRows, 1e-4);
  EXPECT_EQ(s.validate(), "");
  // ... one more is not: the set says so as bad input (a set can be named in a tuning file),
  // a set made by hand is refused by validate() and by the filter, before any storage overflows.
  EXPECT_THROW(make_measurement_set("imu+dl+dl+dl+dl+zcg"), std::invalid_argument);
  s.measurements.rows.push_back({Component::kCentreOfGravityDummy, -1});
  EXPECT_EQ(s.validate(), "21 measurement rows (at most 20)");
  EXPECT_THROW((void)Ekf(*model_, s), InternalError);
  MeasVec h;
  EXPECT_THROW(measure(*model_, s.measurements, s.gravity, model_->static_state(), &h, nullptr), InternalError);
}

TEST_F(CovarianceFaultEkf, AMeasurementOfAnotherSizeIsAnInternalErrorAndChangesNothing) {
  const EkfSettings s = settings();
  Ekf ekf(*model_, s);
  for (int n = 0; n < s.update_every; ++n) ASSERT_TRUE(ekf.predict()) << ekf.error();
  const StateVec x_before = ekf.state();
  const StateMat p_before = ekf.covariance();
  const MeasVec y = still_measurements(s, 2)[1];
  ASSERT_EQ(y.size(), 13);
  for (const int size : {12, 14}) {
    MeasVec wrong = MeasVec::Zero(size);
    wrong.head(std::min(size, 13)) = y.head(std::min(size, 13));
    try {
      (void)ekf.update(wrong);
      ADD_FAILURE() << "update() took " << size << " values for 13 rows";
    } catch (const InternalError& e) {
      EXPECT_TRUE(contains(e.what(), std::to_string(size) + " measured values for the 13 rows of 'imu'")) << e.what();
    }
  }
  EXPECT_EQ(ekf.state(), x_before);
  EXPECT_EQ(ekf.covariance(), p_before);
  EXPECT_TRUE(ekf.update(y).ok);  // and the filter goes on
}

TEST(KalmanUpdateContract, SizesThatDoNotMatchAreAnInternalError) {
  TwoStates t;
  KalmanUpdate<2> update;
  const KalmanUpdate<2>::MVec two = KalmanUpdate<2>::MVec::Ones(2);
  EXPECT_THROW(update.apply(&t.x, &t.p, two, t.hx, t.h, t.r), InternalError);  // y of 2 for 1 row
  EXPECT_THROW(update.apply(&t.x, &t.p, t.y, two, t.h, t.r), InternalError);   // h
  EXPECT_THROW(update.apply(&t.x, &t.p, t.y, t.hx, t.h, two), InternalError);  // R
  EXPECT_THROW(update.apply(&t.x, &t.p, t.y, t.hx, KalmanUpdate<2>::HMat(0, 2), t.r), InternalError);
  EXPECT_EQ(t.x, TwoStates().x);
}

// ---- numerical faults of the 30-state filter -------------------------------------------------

TEST_F(CovarianceFaultEkf, ANonFiniteMeasurementStopsTheUpdateWithItsTimeAndTheSizeOfP) {
  const EkfSettings s = settings();
  Ekf ekf(*model_, s);
  for (int n = 0; n < s.update_every; ++n) ASSERT_TRUE(ekf.predict()) << ekf.error();
  MeasVec y = still_measurements(s, 2)[1];
  // A NaN is a row not measured (masked, Ekf::update): the update goes on without it.
  Ekf masked(*model_, s);
  for (int n = 0; n < s.update_every; ++n) ASSERT_TRUE(masked.predict()) << masked.error();
  MeasVec y_nan = y;
  y_nan[0] = std::numeric_limits<double>::quiet_NaN();  // accel_y
  const UpdateResult m = masked.update(y_nan);
  ASSERT_TRUE(m.ok) << m.error;
  EXPECT_EQ(m.innovation[0], 0.0);
  // An infinity is not a gap: it stops the filter.
  y[0] = std::numeric_limits<double>::infinity();  // accel_y
  const UpdateResult r = ekf.update(y);
  ASSERT_FALSE(r.ok);
  // The check, the time of the update and the size of P, in one line.
  EXPECT_TRUE(contains(r.error, "non-finite state or covariance after the update")) << r.error;
  EXPECT_TRUE(contains(r.error, "at t = 0.0040 s")) << r.error;
  EXPECT_TRUE(contains(r.error, "min diag P = ")) << r.error;
  EXPECT_EQ(ekf.error(), r.error);
}

/// Measurements at rest, with update `bad` (1 = the first, at t = 4 ms) not finite.
std::vector<MeasVec> with_a_non_finite_update(std::vector<MeasVec> ys, std::size_t bad) {
  ys[bad][1] = std::numeric_limits<double>::infinity();  // accel_z
  return ys;
}

TEST_F(CovarianceFaultEkf, AFailedFirstUpdateEndsTheOutputAtTheLastGoodStep) {
  const EkfSettings s = settings();
  const FilterOutput out = run_filter(*model_, s, with_a_non_finite_update(still_measurements(s, 11), 1), 40);
  ASSERT_FALSE(out.ok);
  EXPECT_TRUE(contains(out.error, "non-finite")) << out.error;
  EXPECT_TRUE(contains(out.error, "at t = 0.0040 s")) << out.error;
  // The output stops at the last good step: t = 0, 1, 2, 3 ms (the 4th step's update failed).
  ASSERT_EQ(out.time.size(), 4u);
  EXPECT_NEAR(out.time.back(), 0.003, 1e-12);
  EXPECT_TRUE(out.update_time.empty());
  EXPECT_EQ(out.state.size(), out.time.size());
  EXPECT_EQ(out.variance.size(), out.time.size());
}

TEST_F(CovarianceFaultEkf, AFailureLaterInTheRunIsReportedWithTheStepRecoverable) {
  // The filter must stop at the update that fails, at a time consistent with its output.
  const EkfSettings s = settings();
  const long steps = 400;
  const FilterOutput out =
      run_filter(*model_, s, with_a_non_finite_update(still_measurements(s, steps / 4 + 1), 7), steps);
  ASSERT_FALSE(out.ok);
  // The failing step n is the one after the last recorded sample: t = n dt.
  const long n = static_cast<long>(out.time.size());
  EXPECT_EQ(n, 7 * s.update_every);
  char at[40];
  std::snprintf(at, sizeof at, "at t = %.4f s", n * s.time_step);
  EXPECT_TRUE(contains(out.error, at)) << out.error << " (expected " << at << ")";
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
  const std::vector<MeasVec> bad = with_a_non_finite_update(still_measurements(good, 11), 1);
  FilterOutput reused;
  run_filter(*model_, good, still_measurements(good, 101), 400, &reused);  // a longer run first
  ASSERT_TRUE(reused.ok);
  run_filter(*model_, good, bad, 40, &reused);
  const FilterOutput fresh_bad = run_filter(*model_, good, bad, 40);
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


// ---- divergence recovery (FilterVariant::restart_on_failure, the ridesense variant) ----------

TEST_F(CovarianceFaultEkf, WithRestartsAFailedUpdateRestartsTheFilterAndTheRunGoesOn) {
  EkfSettings s = settings();
  s.variant.restart_on_failure = true;
  const long steps = 400;
  const FilterOutput out =
      run_filter(*model_, s, with_a_non_finite_update(still_measurements(s, steps / 4 + 1), 7), steps);
  ASSERT_TRUE(out.ok) << out.error;
  ASSERT_EQ(out.restart_time.size(), 1u);
  ASSERT_EQ(out.restart_error.size(), 1u);
  const long n = 7 * s.update_every;  // the failing update's step
  EXPECT_NEAR(out.restart_time[0], n * s.time_step, 1e-12);
  EXPECT_TRUE(contains(out.restart_error[0], "non-finite state or covariance after the update")) << out.restart_error[0];
  // Every step has its sample; the one of the failed update is the initial state again.
  ASSERT_EQ(out.time.size(), static_cast<std::size_t>(steps + 1));
  EXPECT_EQ(out.state[static_cast<std::size_t>(n)], s.initial_state);
  EXPECT_EQ(out.variance[static_cast<std::size_t>(n)], s.initial_covariance.diagonal());
  for (const auto& x : out.state) EXPECT_TRUE(x.allFinite());
  // All updates but the failed one.
  EXPECT_EQ(out.update_time.size(), static_cast<std::size_t>(steps / s.update_every - 1));
  // Without the option the same run stops there (the paper variant).
  const FilterOutput stopped =
      run_filter(*model_, settings(), with_a_non_finite_update(still_measurements(s, steps / 4 + 1), 7), steps);
  EXPECT_FALSE(stopped.ok);
  EXPECT_TRUE(stopped.restart_time.empty());
}

TEST_F(CovarianceFaultEkf, ASecondFailureWithinATenthOfASecondOfARestartStopsTheRun) {
  EkfSettings s = settings();
  s.variant.restart_on_failure = true;
  const long steps = 400;
  std::vector<MeasVec> ys = with_a_non_finite_update(still_measurements(s, steps / 4 + 1), 7);
  ys = with_a_non_finite_update(std::move(ys), 30);  // 92 ms after the first
  const FilterOutput out = run_filter(*model_, s, ys, steps);
  ASSERT_FALSE(out.ok);
  EXPECT_TRUE(contains(out.error, "(after 1 restart of the filter)")) << out.error;
  EXPECT_EQ(out.restart_time.size(), 1u);
  // 0.1 s or more later it restarts again and goes on.
  std::vector<MeasVec> later = with_a_non_finite_update(still_measurements(s, steps / 4 + 1), 7);
  later = with_a_non_finite_update(std::move(later), 33);  // 104 ms after the first
  const FilterOutput twice = run_filter(*model_, s, later, steps);
  ASSERT_TRUE(twice.ok) << twice.error;
  EXPECT_EQ(twice.restart_time.size(), 2u);
}

}  // namespace
}  // namespace ridesense::estimation
