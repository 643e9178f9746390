// Checks an analytic Jacobian against central differences, in the style of Ceres'
// GradientChecker: every entry is compared with a relative error and the worst entry is
// reported. The one step rule and the one error measure of the repository's derivative tests.
//
// Step rule (central_difference_step): column j is differenced with
//     h_j = eps^(1/3) * max(1, |x_j|),   eps = 2^-52 (so eps^(1/3) = 6.06e-6),
// the step that balances the truncation error of a central difference (~h^2 |f'''| / 6) against
// its round-off (~eps |f| / h) when f and its derivatives are of order one in units of
// max(1, |x_j|). The difference is divided by the step actually taken, (x_j + h_j) - (x_j - h_j),
// so the representation error of x_j +- h_j does not enter.
//
// Error measure, entry by entry (row i, column j; a = analytic, f = central difference):
//     e_ij = |a_ij - f_ij| / max(scale, |a_ij|, |f_ij|),
// relative for entries larger than `scale`, absolute (in units of scale) for smaller ones, so
// that entries which should be zero do not divide by zero. A non-finite a_ij or f_ij is an
// infinite error. The check passes when the largest e_ij is at most the tolerance.
#pragma once

#include <functional>
#include <iosfwd>
#include <string>

#include <Eigen/Dense>

namespace ridesense::math {

/// A function R^n -> R^m to be differenced. It must return the same number m of values at
/// every point it is given.
using VectorFunction = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

/// The step h_j [units of x_j] the checker uses for a coordinate of value x_j (the rule above).
double central_difference_step(double x_j);

/// The m x n central-difference Jacobian of f at x with the steps of central_difference_step().
/// Throws std::invalid_argument when f returns different numbers of values at different points.
Eigen::MatrixXd central_difference_jacobian(const VectorFunction& f, const Eigen::VectorXd& x);

struct JacobianCheckOptions {
  /// Floor of the error's denominator [units of the Jacobian's entries]: entries smaller than it
  /// are compared absolutely. Finite and > 0.
  double scale = 1.0;
  /// Largest error e_ij that passes [dimensionless]. Finite and > 0.
  double tolerance = 1e-6;
  /// Empty when valid, else what is wrong (Ceres' Solver::Options::IsValid).
  std::string invalid_reason() const;
};

/// One compared entry of the Jacobian.
struct JacobianEntry {
  int row = -1, column = -1;
  double analytic = 0.0, numeric = 0.0;
  double error = 0.0;  ///< e_ij of the header comment (infinite if either value is not finite)
};

struct JacobianCheckResult {
  JacobianCheckOptions options;
  Eigen::MatrixXd analytic;  ///< m x n, as given
  Eigen::MatrixXd numeric;   ///< m x n central differences (empty if the check could not run)
  Eigen::VectorXd step;      ///< n steps h_j actually taken [units of x_j]
  /// The entry with the largest error (the first in column-major order among equals).
  JacobianEntry worst;
  int entries_over_tolerance = 0;
  /// Non-empty when the check could not be made: invalid options, an empty Jacobian, or sizes
  /// of x, f(x) and the analytic Jacobian that do not agree. Then ok() is false.
  std::string problem;

  bool ok() const { return problem.empty() && worst.error <= options.tolerance; }
  /// One line: passed or failed, the worst entry (row, column, analytic, numeric, error), the
  /// tolerance, scale and step, and how many entries exceed the tolerance.
  std::string describe() const;
};

std::ostream& operator<<(std::ostream& out, const JacobianCheckResult& result);

/// Compares `analytic` (m x n, d f_i / d x_j) with the central differences of f at x (n values),
/// evaluating f 2n times (at x +- h_j e_j, never at x itself). Never throws for a failed
/// comparison or for mismatched sizes: the result says what is wrong. An exception thrown by f
/// propagates; a function that can fail should return NaN instead (an infinite error).
JacobianCheckResult check_jacobian(const VectorFunction& f, const Eigen::VectorXd& x,
                                   const Eigen::MatrixXd& analytic,
                                   const JacobianCheckOptions& options = {});

}  // namespace ridesense::math
