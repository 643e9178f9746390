#include "math/polynomial.h"

#include <cmath>
#include <stdexcept>

#include <Eigen/Dense>

namespace ridesense::math {

QuadraticFit fit_quadratic_through(const std::vector<double>& d, const std::vector<double>& y,
                                   double value_at_zero) {
  if (d.size() != y.size()) throw std::invalid_argument("fit_quadratic_through: size mismatch");
  Eigen::MatrixXd a(d.size(), 2);
  Eigen::VectorXd b(d.size());
  for (std::size_t k = 0; k < d.size(); ++k) {
    a(k, 0) = d[k];
    a(k, 1) = d[k] * d[k];
    b[k] = y[k] - value_at_zero;
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < 2) throw std::invalid_argument("fit_quadratic_through: need 2 distinct non-zero points");
  const Eigen::Vector2d c = qr.solve(b);
  QuadraticFit fit;
  fit.polynomial = {value_at_zero, c[0], c[1]};
  double sum2 = 0.0;
  for (std::size_t k = 0; k < d.size(); ++k) {
    const double r = y[k] - fit.polynomial(d[k]);
    sum2 += r * r;
    fit.max_abs_residual = std::max(fit.max_abs_residual, std::abs(r));
  }
  fit.rms_residual = d.empty() ? 0.0 : std::sqrt(sum2 / d.size());
  return fit;
}

}  // namespace ridesense::math
