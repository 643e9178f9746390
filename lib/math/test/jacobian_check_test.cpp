#include "math/jacobian_check.h"

#include <cmath>
#include <limits>
#include <sstream>

#include <gtest/gtest.h>

#include "math/test/jacobian_expect.h"

namespace ridesense::math {
namespace {

constexpr double kStepTol = 1e-15;  // relative: the step taken vs the rule, up to x_j's rounding

/// f: R^3 -> R^5 with entries of very different sizes, a coordinate far from 1 (x2 = 40, so
/// its step is 40 times the others) and a row that does not depend on x.
Eigen::VectorXd curved(const Eigen::VectorXd& x) {
  Eigen::VectorXd f(5);
  f << x[0] * x[0] * x[1], std::sin(x[1]) + 1e-3 * x[2] * x[2] * x[2], std::exp(x[0]) * x[2], 1e3 * x[0], 7.0;
  return f;
}

Eigen::MatrixXd curved_jacobian(const Eigen::VectorXd& x) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(5, 3);
  j(0, 0) = 2 * x[0] * x[1];
  j(0, 1) = x[0] * x[0];
  j(1, 1) = std::cos(x[1]);
  j(1, 2) = 3e-3 * x[2] * x[2];
  j(2, 0) = std::exp(x[0]) * x[2];
  j(2, 2) = std::exp(x[0]);
  j(3, 0) = 1e3;
  return j;
}

Eigen::VectorXd point() {
  Eigen::VectorXd x(3);
  x << 0.3, -0.7, 40.0;
  return x;
}

TEST(JacobianCheck, TheStepRuleIsTheCubeRootOfEpsilonTimesTheCoordinatesSize) {
  const double root = std::cbrt(std::numeric_limits<double>::epsilon());
  EXPECT_NEAR(root, 6.0554544523933395e-06, 1e-20);
  EXPECT_EQ(central_difference_step(0.0), root);
  EXPECT_EQ(central_difference_step(0.5), root);
  EXPECT_EQ(central_difference_step(-1.0), root);
  EXPECT_EQ(central_difference_step(40.0), 40.0 * root);
  EXPECT_EQ(central_difference_step(-250.0), 250.0 * root);
}

TEST(JacobianCheck, AnExactJacobianPassesWithTheStepsOfTheRule) {
  const Eigen::VectorXd x = point();
  const JacobianCheckResult check = check_jacobian(curved, x, curved_jacobian(x), {1.0, 1e-8});
  EXPECT_TRUE(check.ok()) << check;
  EXPECT_TRUE(jacobian_matches(check));
  EXPECT_TRUE(check.problem.empty());
  EXPECT_EQ(check.entries_over_tolerance, 0);
  EXPECT_LE(check.worst.error, 1e-8);
  ASSERT_EQ(check.numeric.rows(), 5);
  ASSERT_EQ(check.numeric.cols(), 3);
  ASSERT_EQ(check.step.size(), 3);
  for (int j = 0; j < 3; ++j)
    EXPECT_NEAR(check.step[j], central_difference_step(x[j]), kStepTol * std::max(1.0, std::abs(x[j]))) << j;
  // The constant row and the absent dependencies difference to zero exactly.
  EXPECT_EQ(check.numeric.row(4).norm(), 0.0);
  EXPECT_EQ(check.numeric(3, 1), 0.0);
  EXPECT_EQ(check.numeric(3, 2), 0.0);
  EXPECT_EQ(central_difference_jacobian(curved, x), check.numeric);
  EXPECT_NE(check.describe().find("Jacobian check passed (5 x 3)"), std::string::npos) << check;
}

TEST(JacobianCheck, AWrongEntryFailsAndIsNamed) {
  const Eigen::VectorXd x = point();
  Eigen::MatrixXd wrong = curved_jacobian(x);
  const double right = wrong(2, 2);
  wrong(2, 2) *= 1.0 + 1e-4;  // a 0.01 % error in d f_2 / d x_2
  const JacobianCheckResult check = check_jacobian(curved, x, wrong, {1.0, 1e-6});
  EXPECT_FALSE(check.ok());
  EXPECT_FALSE(jacobian_matches(check));
  EXPECT_EQ(check.entries_over_tolerance, 1);
  EXPECT_EQ(check.worst.row, 2);
  EXPECT_EQ(check.worst.column, 2);
  EXPECT_EQ(check.worst.analytic, wrong(2, 2));
  EXPECT_NEAR(check.worst.numeric, right, 1e-8 * right);
  EXPECT_NEAR(check.worst.error, 1e-4 / (1.0 + 1e-4), 1e-8);
  const std::string text = check.describe();
  EXPECT_NE(text.find("Jacobian check failed (5 x 3): worst entry (2, 2)"), std::string::npos) << text;
  EXPECT_NE(text.find("1 of 15 entries over the tolerance"), std::string::npos) << text;
  std::ostringstream analytic;
  analytic.precision(17);
  analytic << "analytic " << wrong(2, 2) << ", numeric ";
  EXPECT_NE(text.find(analytic.str()), std::string::npos) << text;
  // The gtest message is the description.
  EXPECT_EQ(std::string(jacobian_matches(check).message()), text);
}

TEST(JacobianCheck, AMissingTermAndASignErrorFail) {
  const Eigen::VectorXd x = point();
  Eigen::MatrixXd missing = curved_jacobian(x);
  missing(1, 2) = 0.0;  // forgot the x2^3 term
  const JacobianCheckResult a = check_jacobian(curved, x, missing);
  EXPECT_FALSE(a.ok());
  EXPECT_EQ(a.worst.row, 1);
  EXPECT_EQ(a.worst.column, 2);
  EXPECT_NEAR(a.worst.error, 1.0, 1e-9);  // |0 - f| / |f|
  Eigen::MatrixXd sign = curved_jacobian(x);
  sign(0, 1) = -sign(0, 1);
  const JacobianCheckResult b = check_jacobian(curved, x, sign);
  EXPECT_FALSE(b.ok());
  EXPECT_EQ(b.worst.row, 0);
  EXPECT_EQ(b.worst.column, 1);
}

TEST(JacobianCheck, EntriesBelowTheScaleAreComparedAbsolutely) {
  // f = 1e-9 x0: an analytic derivative of 2e-9 is wrong by 100 %, but only 1e-9 in absolute
  // terms, which passes with scale 1 and fails once the scale is below the entry.
  const VectorFunction tiny = [](const Eigen::VectorXd& x) { return Eigen::VectorXd::Constant(1, 1e-9 * x[0]); };
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 0.2);
  const Eigen::MatrixXd wrong = Eigen::MatrixXd::Constant(1, 1, 2e-9);
  const JacobianCheckResult absolute = check_jacobian(tiny, x, wrong, {1.0, 1e-6});
  EXPECT_TRUE(absolute.ok()) << absolute;
  EXPECT_NEAR(absolute.worst.error, 1e-9, 1e-15);
  const JacobianCheckResult relative = check_jacobian(tiny, x, wrong, {1e-12, 1e-6});
  EXPECT_FALSE(relative.ok());
  EXPECT_NEAR(relative.worst.error, 0.5, 1e-6);  // |2e-9 - 1e-9| / 2e-9
}

TEST(JacobianCheck, ANonFiniteValueIsAnInfiniteError) {
  const Eigen::VectorXd x = point();
  const VectorFunction broken = [](const Eigen::VectorXd& v) {
    Eigen::VectorXd f = curved(v);
    if (v[1] > -0.7) f[3] = std::numeric_limits<double>::quiet_NaN();  // only at x + h e_1
    return f;
  };
  const JacobianCheckResult check = check_jacobian(broken, x, curved_jacobian(x));
  EXPECT_FALSE(check.ok());
  EXPECT_EQ(check.worst.row, 3);
  EXPECT_EQ(check.worst.column, 1);
  EXPECT_TRUE(std::isinf(check.worst.error));
  Eigen::MatrixXd nan_analytic = curved_jacobian(x);
  nan_analytic(4, 0) = std::numeric_limits<double>::quiet_NaN();
  const JacobianCheckResult analytic = check_jacobian(curved, x, nan_analytic);
  EXPECT_FALSE(analytic.ok());
  EXPECT_EQ(analytic.worst.row, 4);
  EXPECT_EQ(analytic.worst.column, 0);
}

TEST(JacobianCheck, MismatchedSizesAndBadOptionsAreReportedNotPassed) {
  const Eigen::VectorXd x = point();
  const JacobianCheckResult rows = check_jacobian(curved, x, Eigen::MatrixXd::Zero(4, 3));
  EXPECT_FALSE(rows.ok());
  EXPECT_EQ(rows.problem, "f returned 5 values at x + h e_0, expected 4");
  EXPECT_EQ(rows.describe(), "Jacobian check not made: f returned 5 values at x + h e_0, expected 4");
  EXPECT_FALSE(jacobian_matches(rows));
  const JacobianCheckResult columns = check_jacobian(curved, x, Eigen::MatrixXd::Zero(5, 2));
  EXPECT_FALSE(columns.ok());
  EXPECT_EQ(columns.problem, "analytic Jacobian is 5 x 2 but x has 3 entries");
  const JacobianCheckResult empty = check_jacobian(curved, Eigen::VectorXd(), Eigen::MatrixXd());
  EXPECT_FALSE(empty.ok());
  EXPECT_EQ(empty.problem, "empty Jacobian (0 x 0)");
  const VectorFunction ragged = [](const Eigen::VectorXd& v) { return Eigen::VectorXd::Zero(v[0] > 0.3 ? 5 : 4); };
  EXPECT_EQ(check_jacobian(ragged, x, curved_jacobian(x)).problem, "f returned 4 values at x - h e_0, expected 5");
  EXPECT_THROW(central_difference_jacobian(ragged, x), std::invalid_argument);
  EXPECT_EQ(check_jacobian(curved, x, curved_jacobian(x), {0.0, 1e-6}).problem, "scale must be finite and > 0");
  EXPECT_EQ(check_jacobian(curved, x, curved_jacobian(x), {1.0, -1.0}).problem, "tolerance must be finite and > 0");
  JacobianCheckOptions nan_tolerance;
  nan_tolerance.tolerance = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(check_jacobian(curved, x, curved_jacobian(x), nan_tolerance).ok());
}

TEST(JacobianCheck, CentralDifferencesOfAQuadraticAreExactUpToRounding) {
  // No truncation error for a quadratic, whatever the step: what is left is round-off,
  // ~eps |f| / (2 h) = 2.2e-16 * 1e4 / (2 * 6e-4) ~ 2e-9, i.e. 1e-11 relative to f' = 200.
  const VectorFunction square = [](const Eigen::VectorXd& v) { return Eigen::VectorXd::Constant(1, v[0] * v[0]); };
  const Eigen::VectorXd x = Eigen::VectorXd::Constant(1, 100.0);
  const JacobianCheckResult check = check_jacobian(square, x, Eigen::MatrixXd::Constant(1, 1, 200.0), {1.0, 1e-10});
  EXPECT_TRUE(check.ok()) << check;
}

}  // namespace
}  // namespace ridesense::math
