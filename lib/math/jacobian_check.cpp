#include "math/jacobian_check.h"

#include <cmath>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>

namespace ridesense::math {
namespace {

const double kCubeRootEpsilon = std::cbrt(std::numeric_limits<double>::epsilon());

std::string size_text(Eigen::Index rows, Eigen::Index columns) {
  return std::to_string(rows) + " x " + std::to_string(columns);
}

/// Central differences of f at x into *numeric and *step; the empty string, or why not.
std::string difference(const VectorFunction& f, const Eigen::VectorXd& x, Eigen::Index rows,
                       Eigen::MatrixXd* numeric, Eigen::VectorXd* step) {
  numeric->resize(rows, x.size());
  step->resize(x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    Eigen::VectorXd plus = x, minus = x;
    plus[j] += central_difference_step(x[j]);
    minus[j] -= central_difference_step(x[j]);
    const Eigen::VectorXd f_plus = f(plus), f_minus = f(minus);
    for (const Eigen::VectorXd* value : {&f_plus, &f_minus})
      if (value->size() != rows)
        return "f returned " + std::to_string(value->size()) + " values at x " +
               (value == &f_plus ? "+" : "-") + " h e_" + std::to_string(j) + ", expected " +
               std::to_string(rows);
    (*step)[j] = 0.5 * (plus[j] - minus[j]);  // the step taken, free of x_j's rounding
    numeric->col(j) = (f_plus - f_minus) / (plus[j] - minus[j]);
  }
  return "";
}

double entry_error(double analytic, double numeric, double scale) {
  if (!std::isfinite(analytic) || !std::isfinite(numeric)) return std::numeric_limits<double>::infinity();
  return std::abs(analytic - numeric) / std::max({scale, std::abs(analytic), std::abs(numeric)});
}

}  // namespace

double central_difference_step(double x_j) { return kCubeRootEpsilon * std::max(1.0, std::abs(x_j)); }

Eigen::MatrixXd central_difference_jacobian(const VectorFunction& f, const Eigen::VectorXd& x) {
  Eigen::MatrixXd numeric;
  Eigen::VectorXd step;
  const Eigen::Index rows = x.size() > 0 ? f(x).size() : 0;
  const std::string problem = difference(f, x, rows, &numeric, &step);
  if (!problem.empty()) throw std::invalid_argument("central_difference_jacobian: " + problem);
  return numeric;
}

std::string JacobianCheckOptions::invalid_reason() const {
  if (!(std::isfinite(scale) && scale > 0.0)) return "scale must be finite and > 0";
  if (!(std::isfinite(tolerance) && tolerance > 0.0)) return "tolerance must be finite and > 0";
  return "";
}

JacobianCheckResult check_jacobian(const VectorFunction& f, const Eigen::VectorXd& x,
                                   const Eigen::MatrixXd& analytic, const JacobianCheckOptions& options) {
  JacobianCheckResult result;
  result.options = options;
  result.analytic = analytic;
  result.worst.error = std::numeric_limits<double>::infinity();
  result.problem = options.invalid_reason();
  if (!result.problem.empty()) return result;
  if (analytic.size() == 0) {
    result.problem = "empty Jacobian (" + size_text(analytic.rows(), analytic.cols()) + ")";
    return result;
  }
  if (analytic.cols() != x.size()) {
    result.problem = "analytic Jacobian is " + size_text(analytic.rows(), analytic.cols()) + " but x has " +
                     std::to_string(x.size()) + " entries";
    return result;
  }
  result.problem = difference(f, x, analytic.rows(), &result.numeric, &result.step);
  if (!result.problem.empty()) {
    result.numeric.resize(0, 0);
    return result;
  }
  result.worst.error = -1.0;
  for (Eigen::Index j = 0; j < analytic.cols(); ++j)
    for (Eigen::Index i = 0; i < analytic.rows(); ++i) {
      const double error = entry_error(analytic(i, j), result.numeric(i, j), options.scale);
      result.entries_over_tolerance += error > options.tolerance;
      if (error > result.worst.error)
        result.worst = {static_cast<int>(i), static_cast<int>(j), analytic(i, j), result.numeric(i, j), error};
    }
  return result;
}

std::string JacobianCheckResult::describe() const {
  std::ostringstream out;
  if (!problem.empty()) {
    out << "Jacobian check not made: " << problem;
    return out.str();
  }
  out << "Jacobian check " << (ok() ? "passed" : "failed") << " (" << size_text(analytic.rows(), analytic.cols())
      << "): worst entry (" << worst.row << ", " << worst.column << "): analytic ";
  out.precision(17);
  out << worst.analytic << ", numeric " << worst.numeric;
  out.precision(3);
  out << ", relative error " << worst.error << (ok() ? " <= " : " > ") << "tolerance " << options.tolerance
      << " (scale " << options.scale << ", step " << step[worst.column] << "); " << entries_over_tolerance
      << " of " << analytic.size() << " entries over the tolerance";
  return out.str();
}

std::ostream& operator<<(std::ostream& out, const JacobianCheckResult& result) { return out << result.describe(); }

}  // namespace ridesense::math
