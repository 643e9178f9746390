#include "math/polynomial.h"

#include <cmath>
#include <stdexcept>
#include <vector>

#include <gtest/gtest.h>

#include "math/random.h"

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
  const double step = 1e-4;
  for (int i = 0; i < 4; ++i) {
    std::array<double, 4> vp = v, vm = v;
    vp[i] += step;
    vm[i] -= step;
    // A quadratic's central difference is exact up to rounding.
    EXPECT_NEAR(g[i], (p(vp) - p(vm)) / (2 * step), 1e-9) << i;
    const auto gp = p.gradient(vp), gm = p.gradient(vm);
    for (int j = 0; j < 4; ++j) {
      EXPECT_NEAR(h[j * 4 + i], (gp[j] - gm[j]) / (2 * step), 1e-9) << i << "," << j;
      EXPECT_EQ(h[i * 4 + j], h[j * 4 + i]);
    }
  }
  // The square terms count twice on the diagonal: d^2 (c v0^2) / d v0^2 = 2 c.
  MultiQuadratic<4> square;
  square.c[1 + 4] = 3.0;  // v0 v0
  EXPECT_EQ(square.hessian()[0], 6.0);
}

}  // namespace
}  // namespace ridesense::math
