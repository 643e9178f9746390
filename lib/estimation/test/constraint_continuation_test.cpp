// f* continued linearly beyond its fit box (ReducedModel::continued_constraint) and the
// constraint rows h^c that use it (measure(..., constraint_extent), FilterVariant::gradient_extent).
#include <array>
#include <cmath>

#include <gtest/gtest.h>

#include "estimation/ekf.h"
#include "estimation/measurement.h"
#include "math/test/jacobian_expect.h"
#include "paper_model.h"

namespace ridesense::estimation {
namespace {

using reduced::StateIndex;
using reduced::StateVec;
using reduced::Vec7;

class ConstraintContinuationTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { model_ = new reduced::ReducedModel(test_support::fit_paper_reduced_model()); }
  static void TearDownTestSuite() { delete model_; }
  /// Ride coordinates with the FL wheel `wheel` [m] and the roll `roll` [rad] off static.
  static Vec7 coordinates(double wheel, double roll) {
    Vec7 z = model_->parameters().z_static;
    z[StateIndex::kZcg] += 0.004;
    z[StateIndex::kPitch] -= 0.003;
    z[StateIndex::kRoll] += roll;
    z[StateIndex::kWheel] += wheel;
    return z;
  }
  static reduced::ReducedModel* model_;
};
reduced::ReducedModel* ConstraintContinuationTest::model_ = nullptr;

constexpr double kExtent = 2.5;

TEST_F(ConstraintContinuationTest, InsideTheBoxItIsTheFittedQuadraticBitForBit) {
  const Vec7 z = coordinates(0.03, 0.01);  // inside 2.5 x (0.06 m, 0.03 rad)
  for (int corner = 0; corner < 4; ++corner) {
    Vec7 g_fit, g_cont;
    const double fit = model_->constraint_strut_length(corner, z, &g_fit, 0.0);
    const double cont = model_->constraint_strut_length(corner, z, &g_cont, kExtent);
    EXPECT_EQ(fit, cont) << corner;
    EXPECT_EQ(g_fit, g_cont) << corner;
  }
}

TEST_F(ConstraintContinuationTest, BeyondTheBoxItGrowsLinearlyWithTheFaceSlope) {
  const auto& domain = model_->parameters().constraint_domain;
  ASSERT_GT(domain[3], 0.0);
  const double face = kExtent * domain[3];  // the FL wheel's face of the box [m]
  const double roll = kExtent * domain[1] + 0.05;  // roll beyond its face too
  const auto& q = model_->parameters().corners[0].constraint;
  const Vec7 zs = model_->parameters().z_static;
  const Vec7 z = coordinates(face + 0.25, roll);
  const std::array<double, 4> v = {z[0] - zs[0], z[1] - zs[1], z[2] - zs[2], z[3] - zs[3]};
  const std::array<double, 4> c = {v[0], kExtent * domain[1], v[2], face};
  const auto g = q.gradient(c);
  double expected = q(c);
  for (int a = 0; a < 4; ++a) expected += g[a] * (v[a] - c[a]);
  const double value = model_->constraint_strut_length(0, z, nullptr, kExtent);
  EXPECT_NEAR(value, expected, 1e-14);
  // The quadratic itself would be elsewhere (else this test could not tell them apart).
  EXPECT_GT(std::abs(model_->constraint_strut_length(0, z, nullptr, 0.0) - value), 1e-4);
  // Linear in the wheel beyond the face: equal steps give equal increments.
  const double step = 0.05;
  const double f1 = model_->constraint_strut_length(0, coordinates(face + 0.25 + step, roll), nullptr, kExtent);
  const double f2 = model_->constraint_strut_length(0, coordinates(face + 0.25 + 2 * step, roll), nullptr, kExtent);
  EXPECT_NEAR(f2 - f1, f1 - value, 1e-14);
  // Continuous across the face (C0 and C1): just inside and just outside agree to O(h^2).
  const double h = 1e-6;
  Vec7 g_in, g_out;
  const double in = model_->constraint_strut_length(0, coordinates(face - h, 0.0), &g_in, kExtent);
  const double out = model_->constraint_strut_length(0, coordinates(face + h, 0.0), &g_out, kExtent);
  EXPECT_NEAR(out - in, 2 * h * g_in[StateIndex::kWheel], 1e-11);
  EXPECT_NEAR(g_in[StateIndex::kWheel], g_out[StateIndex::kWheel], 1e-5);
}

TEST_F(ConstraintContinuationTest, ItsGradientEqualsCentralDifferencesBeyondTheBox) {
  const auto& domain = model_->parameters().constraint_domain;
  // The wheel and roll outside their faces, heave and pitch inside: all four cases of the
  // Hessian's (free, clamped) pairs.
  const Vec7 z = coordinates(kExtent * domain[3] + 0.2, kExtent * domain[1] + 0.04);
  Vec7 g;
  model_->constraint_strut_length(0, z, &g, kExtent);
  const math::JacobianCheckResult check = math::check_jacobian(
      [&](const Eigen::VectorXd& zv) -> Eigen::VectorXd {
        return Eigen::VectorXd::Constant(1, model_->constraint_strut_length(0, zv, nullptr, kExtent));
      },
      z, g.transpose(), {1.0, 1e-7});
  math::record_jacobian_error(check);
  EXPECT_TRUE(math::jacobian_matches(check));
}

TEST_F(ConstraintContinuationTest, TheConstraintRowsUseTheVariantsContinuation) {
  // h^c = dl - f*(z): with the extent, the rows equal dl minus the continued f*, and H stays the
  // exact derivative; the other rows do not depend on it.
  const MeasurementSet set = estimator_measurements(1);
  const auto& domain = model_->parameters().constraint_domain;
  StateVec x = test_support::moving_state_of(*model_);
  x.segment<7>(StateIndex::kZ) = coordinates(kExtent * domain[3] + 0.2, 0.0);
  MeasVec h_fit, h_cont;
  MeasJac hj;
  measure(*model_, set, 9.81, x, &h_fit, nullptr, 0.0);
  measure(*model_, set, 9.81, x, &h_cont, &hj, kExtent);
  const Vec7 z = x.segment<7>(StateIndex::kZ);
  int constraint_rows = 0;
  for (int k = 0; k < set.size(); ++k) {
    const MeasurementRow& r = set.rows[k];
    if (r.component != Component::kConstraint) {
      EXPECT_EQ(h_fit[k], h_cont[k]) << r.name();
      continue;
    }
    ++constraint_rows;
    EXPECT_EQ(h_cont[k], x[StateIndex::kDl + r.corner] -
                             model_->constraint_strut_length(r.corner, z, nullptr, kExtent)) << r.name();
    if (r.corner == 0) {
      EXPECT_GT(std::abs(h_cont[k] - h_fit[k]), 1e-4);
    }
  }
  EXPECT_EQ(constraint_rows, 4);
  const math::JacobianCheckResult check = math::check_jacobian(
      [&](const Eigen::VectorXd& xv) -> Eigen::VectorXd {
        MeasVec hv;
        measure(*model_, set, 9.81, xv, &hv, nullptr, kExtent);
        return hv;
      },
      x, hj, {1.0, 1e-6});
  math::record_jacobian_error(check);
  EXPECT_TRUE(math::jacobian_matches(check));
  // The ridesense variant continues f* in its constraint rows; the paper's does not.
  EXPECT_EQ(filter_variant("ridesense").gradient_extent, kExtent);
  EXPECT_EQ(FilterVariant{}.gradient_extent, 0.0);
}

}  // namespace
}  // namespace ridesense::estimation
