#include "estimation/ekf.h"

#include <cmath>

#include <gtest/gtest.h>

#include "estimation/kalman_update.h"
#include "math/random.h"
#include "math/test/jacobian_expect.h"
#include "paper_model.h"

namespace ridesense::estimation {
namespace {

using reduced::StateIndex;
using reduced::StateVec;

constexpr double kFdRelTol = 1e-6;  // math::check_jacobian's error (scale 1) of A and H

TEST(KalmanUpdate, JosephFormEqualsTheTextbookUpdateForTheOptimalGain) {
  math::NormalStream rng(11);
  constexpr int kN = 6;
  Eigen::Matrix<double, kN, kN> b;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) b(i, j) = rng.normal();
  Eigen::Matrix<double, kN, kN> p = b * b.transpose() + Eigen::Matrix<double, kN, kN>::Identity();
  KalmanUpdate<kN>::HMat h(3, kN);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < kN; ++j) h(i, j) = rng.normal();
  KalmanUpdate<kN>::MVec r(3), y(3), hx(3);
  r << 0.5, 0.2, 1.5;
  y << 1.0, -2.0, 0.5;
  hx << 0.1, 0.3, -0.2;
  Eigen::Matrix<double, kN, 1> x = Eigen::Matrix<double, kN, 1>::Zero();
  // Textbook: K = P H^T (H P H^T + R)^-1, x += K nu, P = (I - K H) P.
  const Eigen::MatrixXd s = h * p * h.transpose() + Eigen::MatrixXd(r.asDiagonal());
  const Eigen::MatrixXd k = p * h.transpose() * s.inverse();
  const Eigen::VectorXd x_ref = x + k * (y - hx);
  const Eigen::MatrixXd p_ref = (Eigen::MatrixXd::Identity(kN, kN) - k * h) * p;
  KalmanUpdate<kN> update;
  ASSERT_TRUE(update.apply(&x, &p, y, hx, h, r)) << update.error;
  EXPECT_LT((x - x_ref).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((p - p_ref).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(p, p.transpose());
}

TEST(KalmanUpdate, LinearGaussianFilterIsConsistent) {
  // Constant-velocity target, position measured: the filter's NEES averaged over seeded Monte
  // Carlo runs must lie inside the two-sided 95 % chi-square band (normal approximation).
  constexpr int kN = 2;
  const double dt = 0.1, q = 0.05, r_var = 0.25;
  Eigen::Matrix2d a;
  a << 1, dt, 0, 1;
  Eigen::Matrix2d qm;
  qm << q * dt * dt * dt / 3, q * dt * dt / 2, q * dt * dt / 2, q * dt;
  const Eigen::LLT<Eigen::Matrix2d> q_chol(qm);
  const int runs = 400, steps = 50;
  std::vector<double> nees_sum(steps, 0.0);
  math::NormalStream rng(2026);
  for (int m = 0; m < runs; ++m) {
    Eigen::Vector2d truth(0.0, 1.0);
    Eigen::Vector2d x(rng.normal(), 1.0 + rng.normal());
    Eigen::Matrix2d p = Eigen::Matrix2d::Identity();
    x = truth + Eigen::Vector2d(rng.normal(), rng.normal());  // initial error ~ N(0, P0)
    for (int k = 0; k < steps; ++k) {
      truth = a * truth + q_chol.matrixL() * Eigen::Vector2d(rng.normal(), rng.normal());
      x = a * x;
      p = a * p * a.transpose() + qm;
      KalmanUpdate<kN>::MVec y(1), h(1), r(1);
      y << truth[0] + std::sqrt(r_var) * rng.normal();
      h << x[0];
      r << r_var;
      KalmanUpdate<kN>::HMat hj(1, kN);
      hj << 1, 0;
      KalmanUpdate<kN> update;
      ASSERT_TRUE(update.apply(&x, &p, y, h, hj, r));
      const Eigen::Vector2d e = x - truth;
      nees_sum[k] += e.dot(p.inverse() * e);
    }
  }
  const double band = 1.96 * std::sqrt(2.0 * kN / runs) * 1.5;  // 95 % band, with slack for 50 looks
  int outside = 0;
  for (int k = 0; k < steps; ++k) outside += std::abs(nees_sum[k] / runs - kN) > band;
  EXPECT_LE(outside, 5);  // about 5 % of the looks may fall outside a 95 % band
  double mean = 0;
  for (double s : nees_sum) mean += s / runs / steps;
  EXPECT_NEAR(mean, kN, 0.1);
}

class EkfModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new reduced::ReducedModel(test_support::fit_paper_reduced_model());
  }
  static void TearDownTestSuite() { delete model_; }
  static StateVec moving_state() { return test_support::moving_state_of(*model_); }
  /// math::check_jacobian of propagate() at x against its Jacobian `a`.
  static math::JacobianCheckResult check_time_update(const StateVec& x, const StateMat& a,
                                                     const FilterVariant& variant = FilterVariant{}) {
    return math::check_jacobian(
        [&](const Eigen::VectorXd& xv) -> Eigen::VectorXd {
          return propagate(*model_, xv, 1e-3, nullptr, nullptr, variant);
        },
        x, a, {1.0, kFdRelTol});
  }
  static reduced::ReducedModel* model_;
};
reduced::ReducedModel* EkfModelTest::model_ = nullptr;

TEST_F(EkfModelTest, TimeUpdateJacobianEqualsCentralDifferences) {
  const StateVec x = moving_state();
  StateMat a;
  propagate(*model_, x, 1e-3, &a);
  const math::JacobianCheckResult check = check_time_update(x, a);
  math::record_jacobian_error(check);
  EXPECT_TRUE(math::jacobian_matches(check));
}

// The ridesense variant's time update: the constraint-gradient strut kinematics (its d/dz term is
// the Hessian of f* times z_dot) and, with a tyre off the ground, the held road (zero zr_dot row).
TEST_F(EkfModelTest, RidesenseTimeUpdateJacobianEqualsCentralDifferences) {
  const FilterVariant variant = filter_variant("ridesense");
  for (const bool airborne : {false, true}) {
    StateVec x = moving_state();
    x[StateIndex::kZ + StateIndex::kRoll] = 0.015;
    x[StateIndex::kZ + StateIndex::kWheel + 0] += 0.03;  // FL wheel raised with its road: strut
    x[StateIndex::kZr + 0] += 0.03;                      // compressed, tyre still loaded
    if (airborne) x[StateIndex::kZr + 1] -= 0.05;         // FR road 5 cm below its tyre: F_z = 0
    StateMat a;
    TimeUpdateFactors factors;
    propagate(*model_, x, 1e-3, &a, &factors, variant);
    EXPECT_EQ(factors.road_held[1], airborne);
    EXPECT_FALSE(factors.road_held[0]);
    const math::JacobianCheckResult check = check_time_update(x, a, variant);
    math::record_jacobian_error(check, airborne ? "max_relative_error_airborne" : "max_relative_error_in_contact");
    EXPECT_TRUE(math::jacobian_matches(check)) << (airborne ? "airborne" : "in contact");
    // The constraint-gradient f_c differs from eqs. 43-47 (else the variant would change nothing).
    StateMat a_paper;
    propagate(*model_, x, 1e-3, &a_paper);
    EXPECT_GT((a.row(StateIndex::kDlDot) - a_paper.row(StateIndex::kDlDot)).norm(), 1e-3);
    if (airborne) {
      EXPECT_EQ(a.row(StateIndex::kZrDot + 1).norm(), 0.0);
    }
    // The structured propagation equals the dense product with this A.
    math::NormalStream rng(5);
    StateMat b;
    for (int i = 0; i < reduced::kStateSize; ++i)
      for (int j = 0; j < reduced::kStateSize; ++j) b(i, j) = rng.normal();
    const StateMat p = b * b.transpose();
    const StateMat dense = a * p * a.transpose();
    EXPECT_LT((propagate_covariance(factors, p) - dense).cwiseAbs().maxCoeff(),
              1e-10 * dense.cwiseAbs().maxCoeff());
  }
}

TEST_F(EkfModelTest, ConstraintGradientKinematicsKeepsTheStrutOnTheConstraint) {
  // d/dt (dl - f*(z)) = 0 for dl_dot = grad f*(z) . z_dot. A motion of the chassis and wheels
  // (positions advanced by constant rates, 0.2 s: 4 cm, 30 mrad, up to 8 cm) integrated by
  // forward Euler leaves dl - f*(z) at the integrator's error only: first order, halving with dt.
  // Eqs. 43-47 (constant levers) drift off f* by the same amount whatever the step.
  auto drift = [&](reduced::StrutKinematics kin, double dt) {
    reduced::RideState s{model_->static_state()};
    s.z_dot() << 0.2, 0.15, -0.1, 0.4, -0.3, 0.1, 0.0;  // [m/s, rad/s]
    double worst = 0;
    const long steps = std::lround(0.2 / dt);
    // dl_static - f*(z_static) is the fit residual at design (a few um): the drift is from there.
    std::array<double, 4> offset;
    for (int i = 0; i < 4; ++i) offset[i] = s.dl()[i] - model_->constraint_strut_length(i, s.z());
    for (long k = 0; k < steps; ++k) {
      reduced::ModelDerivatives d;
      model_->strut_rates(s.x, &d, false, kin);
      s.dl() += dt * d.dl_dot;
      s.z() += dt * s.z_dot();
      for (int i = 0; i < 4; ++i)
        worst = std::max(worst, std::abs(s.dl()[i] - model_->constraint_strut_length(i, s.z()) - offset[i]));
    }
    return worst;
  };
  const double g1 = drift(reduced::StrutKinematics::kConstraintGradient, 2e-5);
  const double g2 = drift(reduced::StrutKinematics::kConstraintGradient, 1e-5);
  EXPECT_LT(g2, 2e-5);
  EXPECT_NEAR(g1 / g2, 2.0, 0.1);  // first order in dt: the kinematics itself is exact
  const double m1 = drift(reduced::StrutKinematics::kMotionRatio, 2e-5);
  const double m2 = drift(reduced::StrutKinematics::kMotionRatio, 1e-5);
  EXPECT_GT(m2, 10 * g2);           // what the paper's f_c leaves for the h^c rows to correct
  EXPECT_NEAR(m1 / m2, 1.0, 0.05);  // and it does not go away with a smaller step
}

TEST_F(EkfModelTest, FlatRoadTestDownWeightsTheContactDummiesOverAnObstacle) {
  // A 6 cm contact-height estimate: with the gate (0.02 m) its dummy's R is 9 x larger, so the
  // update pulls z_r back to 0 less; inside the gate (1 cm) nothing changes.
  EkfSettings s;
  s.measurements = make_measurement_set("zr");
  s.noise_variance = MeasVec::Constant(4, 1e-3);
  s.process_noise = StateMat::Identity() * 1e-8;
  for (const double height : {0.06, 0.01}) {
    StateVec x0 = model_->static_state();
    x0[StateIndex::kZr] = height;
    s.initial_state = x0;
    s.initial_covariance = StateMat::Identity() * 1e-3;
    EkfSettings gated = s;
    gated.variant.zr_gate = 0.02;
    Ekf plain(*model_, s), with_gate(*model_, gated);
    const MeasVec y = MeasVec::Zero(4);
    ASSERT_TRUE(plain.update(y).ok);
    ASSERT_TRUE(with_gate.update(y).ok);
    const double pull_plain = height - plain.state()[StateIndex::kZr];
    const double pull_gated = height - with_gate.state()[StateIndex::kZr];
    if (height > 0.02) {
      // K = P / (P + R): 1e-3 / 2e-3 without, 1e-3 / (1e-3 + 9e-3) with the gate.
      EXPECT_NEAR(pull_plain, 0.5 * height, 1e-12);
      EXPECT_NEAR(pull_gated, 0.1 * height, 1e-12);
    } else {
      EXPECT_EQ(pull_plain, pull_gated);
    }
  }
}

TEST_F(EkfModelTest, ConstraintGradientIsFrozenBeyondItsExtentAndItsJacobianStaysExact) {
  // FL wheel 0.20 m above static (2.5 x the 0.06 m of the fit box is 0.15 m): the gradient of
  // f*_FL is that at 0.15 m, so dl_dot_FL = g(v clamped) . v_dot, and the Jacobian of the time
  // update still equals central differences (away from the box's face). Inside the extent the
  // variant is the unclamped constraint-gradient f_c, bit for bit.
  const FilterVariant ridesense = filter_variant("ridesense");
  ASSERT_EQ(ridesense.gradient_extent, 2.5);
  const auto& domain = model_->parameters().constraint_domain;
  ASSERT_GT(domain[3], 0.0);
  FilterVariant unclamped = ridesense;
  unclamped.gradient_extent = 0.0;
  StateVec x = moving_state();
  const int fl = StateIndex::kZ + StateIndex::kWheel;
  x[fl] = model_->parameters().z_static[StateIndex::kWheel] + 0.20;
  x[StateIndex::kZr] = x[fl] - 0.29;  // its road with it: tyre loaded
  reduced::ModelDerivatives d, free;
  model_->strut_rates(x, &d, true, reduced::StrutKinematics::kConstraintGradient, 2.5);
  model_->strut_rates(x, &free, true, reduced::StrutKinematics::kConstraintGradient, 0.0);
  const reduced::Vec7 z = x.segment<7>(StateIndex::kZ);
  const reduced::Vec7 zs = model_->parameters().z_static;
  std::array<double, 4> v = {z[0] - zs[0], z[1] - zs[1], z[2] - zs[2], 2.5 * domain[3]};
  const auto g = model_->parameters().corners[0].constraint.gradient(v);
  const int idx[4] = {StateIndex::kZcg, StateIndex::kRoll, StateIndex::kPitch, StateIndex::kWheel};
  double rate = 0.0;
  for (int a = 0; a < 4; ++a) rate += g[a] * x[StateIndex::kZDot + idx[a]];
  EXPECT_NEAR(d.dl_dot[0], rate, 1e-15);
  EXPECT_GT(std::abs(d.dl_dot[0] - free.dl_dot[0]), 1e-6);  // the quadratic's gradient differs
  EXPECT_EQ(d.dl_dot_jacobian(0, StateIndex::kZ + StateIndex::kWheel), 0.0);  // frozen direction
  for (int i = 1; i < 4; ++i) EXPECT_EQ(d.dl_dot[i], free.dl_dot[i]);  // other corners inside
  StateMat a;
  propagate(*model_, x, 1e-3, &a, nullptr, ridesense);
  const math::JacobianCheckResult check = check_time_update(x, a, ridesense);
  math::record_jacobian_error(check);
  EXPECT_TRUE(math::jacobian_matches(check));
  // Inside the extent: the same bits as without it.
  const StateVec inside = moving_state();
  StateMat a1, a2;
  EXPECT_EQ(propagate(*model_, inside, 1e-3, &a1, nullptr, ridesense),
            propagate(*model_, inside, 1e-3, &a2, nullptr, unclamped));
  EXPECT_EQ(a1, a2);
}

TEST(FilterVariant, NamesAndThePaperDefaults) {
  EXPECT_TRUE(FilterVariant{}.is_paper());
  EXPECT_TRUE(filter_variant("paper").is_paper());
  EXPECT_FALSE(filter_variant("ridesense").is_paper());
  EXPECT_EQ(filter_variant_name(filter_variant("ridesense")), "ridesense");
  EXPECT_EQ(filter_variant_name(FilterVariant{}), "paper");
  FilterVariant other;
  other.zr_gate = 0.5;
  EXPECT_EQ(filter_variant_name(other), "");
  FilterVariant looser = filter_variant("ridesense");
  looser.gradient_extent = 3.0;
  EXPECT_FALSE(looser.is_paper());
  EXPECT_EQ(filter_variant_name(looser), "");
  EXPECT_THROW(filter_variant("kalman"), std::invalid_argument);
}

TEST_F(EkfModelTest, MeasurementJacobianEqualsCentralDifferences) {
  StateVec x = moving_state();
  x[StateIndex::kZ + StateIndex::kRoll] = 0.02;
  x[StateIndex::kZDot + StateIndex::kPitch] = 0.3;
  const MeasurementSet set = estimator_measurements(2);
  MeasVec h;
  MeasJac hj;
  measure(*model_, set, 9.81, x, &h, &hj);
  ASSERT_EQ(h.size(), 17);
  const math::JacobianCheckResult check = math::check_jacobian(
      [&](const Eigen::VectorXd& xv) -> Eigen::VectorXd {
        MeasVec hv;
        measure(*model_, set, 9.81, xv, &hv, nullptr);
        return hv;
      },
      x, hj, {1.0, kFdRelTol});
  math::record_jacobian_error(check);
  EXPECT_TRUE(math::jacobian_matches(check));
  // At rest the accelerometer reads g along the body z axis of the tilted chassis.
  MeasVec h0;
  measure(*model_, set, 9.81, model_->static_state(), &h0, nullptr);
  EXPECT_NEAR(h0[1], 9.81 * std::cos(model_->parameters().z_static[StateIndex::kPitch]), 1e-8);
}

TEST_F(EkfModelTest, StructuredCovariancePropagationEqualsTheDenseProduct) {
  StateMat a;
  propagate(*model_, moving_state(), 1e-3, &a);
  math::NormalStream rng(3);
  StateMat b;
  for (int i = 0; i < reduced::kStateSize; ++i)
    for (int j = 0; j < reduced::kStateSize; ++j) b(i, j) = rng.normal();
  const StateMat p = b * b.transpose();
  const StateMat dense = a * p * a.transpose();
  TimeUpdateFactors factors;
  const StateVec next = propagate(*model_, moving_state(), 1e-3, nullptr, &factors);
  EXPECT_EQ(next, propagate(*model_, moving_state(), 1e-3));
  EXPECT_GT(factors.force.nonzeros(), 20);
  EXPECT_LT(factors.force.nonzeros(), 60);  // the sparsity the fast path relies on
  EXPECT_LT((propagate_covariance(factors, p) - dense).cwiseAbs().maxCoeff(), 1e-10 * dense.cwiseAbs().maxCoeff());
}

}  // namespace
}  // namespace ridesense::estimation

namespace ridesense::estimation {
namespace {

TEST(EkfSettings, AnIndefiniteBlockOfTinyVariancesIsRefused) {
  // Two tiny variances with a correlation above 1 (indefinite), beside a large one: invisible
  // to a tolerance relative to max|Q|, caught on the correlation-scaled matrix.
  EkfSettings s;
  s.measurements = make_measurement_set("imu");
  s.noise_variance = MeasVec::Constant(s.measurements.size(), 1.0);
  s.process_noise = StateMat::Zero();
  s.process_noise(0, 0) = 0.1;
  s.process_noise(15, 15) = 1e-14;
  s.process_noise(16, 16) = 1e-14;
  s.process_noise(15, 16) = s.process_noise(16, 15) = 2e-14;
  EXPECT_NE(s.validate().find("positive semi-definite"), std::string::npos) << s.validate();
  s.process_noise(15, 16) = s.process_noise(16, 15) = 0.5e-14;  // correlation 0.5: fine
  EXPECT_EQ(s.validate(), "");
}

}  // namespace
}  // namespace ridesense::estimation
