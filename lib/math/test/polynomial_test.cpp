#include "math/polynomial.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "math/random.h"
#include "math/test/jacobian_expect.h"

namespace ridesense::math {
namespace {

TEST(Quadratic, ValueAndDerivativeOfKnownCoefficients) {
  const Quadratic p{0.5, -2.0, 3.0};  // 0.5 - 2 d + 3 d^2
  EXPECT_DOUBLE_EQ(p(0.0), 0.5);
  EXPECT_DOUBLE_EQ(p(0.1), 0.5 - 0.2 + 0.03);
  EXPECT_DOUBLE_EQ(p(-0.2), 0.5 + 0.4 + 0.12);
  EXPECT_DOUBLE_EQ(p.derivative(0.0), -2.0);
  EXPECT_DOUBLE_EQ(p.derivative(0.25), -2.0 + 1.5);
}

TEST(FitQuadraticThrough, RecoversExactCoefficientsAndIsExactAtZero) {
  const Quadratic truth{0.52, 0.013, -0.8};
  std::vector<double> d, y;
  for (int k = -8; k <= 8; ++k) {
    d.push_back(0.01 * k);
    y.push_back(truth(0.01 * k));
  }
  const QuadraticFit fit = fit_quadratic_through(d, y, truth.c0);
  EXPECT_EQ(fit.polynomial.c0, truth.c0);  // fixed, not fitted
  EXPECT_NEAR(fit.polynomial.c1, truth.c1, 1e-12);
  EXPECT_NEAR(fit.polynomial.c2, truth.c2, 1e-10);
  EXPECT_LT(fit.max_abs_residual, 1e-14);
  EXPECT_LE(fit.rms_residual, fit.max_abs_residual);
}

TEST(FitQuadraticThrough, ResidualsOfNoisySamplesAreTheNoise) {
  // y = truth + N(0, sigma^2): the rms residual of 2 fitted coefficients over 401 samples is
  // sigma sqrt((n - 2) / n) in expectation; the coefficients are within a few standard errors.
  const Quadratic truth{1.0, 0.3, 2.0};
  const double sigma = 1e-3;
  NormalStream rng(42);
  std::vector<double> d, y;
  for (int k = -200; k <= 200; ++k) {
    d.push_back(0.0005 * k);
    y.push_back(truth(d.back()) + sigma * rng.normal());
  }
  const QuadraticFit fit = fit_quadratic_through(d, y, truth.c0);
  EXPECT_NEAR(fit.rms_residual, sigma, 0.1 * sigma);
  EXPECT_GT(fit.max_abs_residual, 2 * sigma);  // 401 normal draws: the largest is ~3 sigma
  EXPECT_NEAR(fit.polynomial.c1, truth.c1, 0.02);
  EXPECT_NEAR(fit.polynomial.c2, truth.c2, 0.5);
}

TEST(FitQuadraticThrough, RefusesTooFewPointsAndMismatchedSizes) {
  EXPECT_THROW(fit_quadratic_through({0.0, 0.0, 0.0}, {1.0, 1.0, 1.0}, 1.0), std::invalid_argument);
  EXPECT_THROW(fit_quadratic_through({0.1}, {1.0}, 1.0), std::invalid_argument);
  EXPECT_THROW(fit_quadratic_through({0.1, 0.2}, {1.0}, 1.0), std::invalid_argument);
  EXPECT_NO_THROW(fit_quadratic_through({0.1, -0.2}, {1.0, 2.0}, 1.0));
}

TEST(MultiQuadratic, BasisOrderAndValue) {
  MultiQuadratic<2> p;  // terms 1, v0, v1, v0v0, v0v1, v1v1
  ASSERT_EQ(MultiQuadratic<2>::kTerms, 6);
  p.c = {1.0, 2.0, -3.0, 4.0, 0.5, -1.5};
  const std::array<double, 2> v = {0.3, -0.7};
  const auto b = MultiQuadratic<2>::basis(v);
  const std::array<double, 6> expected = {1.0, 0.3, -0.7, 0.09, -0.21, 0.49};
  for (int k = 0; k < 6; ++k) EXPECT_DOUBLE_EQ(b[k], expected[k]);
  EXPECT_DOUBLE_EQ(p(v), 1.0 + 0.6 + 2.1 + 0.36 - 0.105 - 0.735);
  EXPECT_EQ(MultiQuadratic<4>::kTerms, 15);  // f* of the reduced model (eq. 61)
}

TEST(MultiQuadratic, GradientAndHessianEqualCentralDifferences) {
  MultiQuadratic<4> p;
  NormalStream rng(7);
  for (double& c : p.c) c = rng.normal();
  const std::array<double, 4> v = {0.02, -0.01, 0.015, 0.05};
  const auto g = p.gradient(v);
  const auto h = p.hessian();
  using Vector4 = Eigen::Matrix<double, 4, 1>;
  auto as_array = [](const Eigen::VectorXd& x) { return std::array<double, 4>{x[0], x[1], x[2], x[3]}; };
  // A quadratic's central difference is exact up to rounding.
  const JacobianCheckOptions exact{1.0, 1e-9};
  const JacobianCheckResult gradient = check_jacobian(
      [&](const Eigen::VectorXd& x) { return Eigen::VectorXd::Constant(1, p(as_array(x))); },
      Eigen::Map<const Vector4>(v.data()), Eigen::Map<const Vector4>(g.data()).transpose(), exact);
  record_jacobian_error(gradient, "gradient_max_error");
  EXPECT_TRUE(jacobian_matches(gradient));
  // The Hessian is the Jacobian of the gradient: H(j, i) = d g_j / d v_i.
  const JacobianCheckResult hessian = check_jacobian(
      [&](const Eigen::VectorXd& x) {
        const std::array<double, 4> gx = p.gradient(as_array(x));
        return Eigen::VectorXd(Eigen::Map<const Vector4>(gx.data()));
      },
      Eigen::Map<const Vector4>(v.data()), Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(h.data()),
      exact);
  record_jacobian_error(hessian, "hessian_max_error");
  EXPECT_TRUE(jacobian_matches(hessian));
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_EQ(h[i * 4 + j], h[j * 4 + i]) << i << "," << j;
  // The square terms count twice on the diagonal: d^2 (c v0^2) / d v0^2 = 2 c.
  MultiQuadratic<4> square;
  square.c[1 + 4] = 3.0;  // v0 v0
  EXPECT_EQ(square.hessian()[0], 6.0);
}

}  // namespace
}  // namespace ridesense::math
