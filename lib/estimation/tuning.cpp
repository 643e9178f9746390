#include "estimation/tuning.h"

#include <cmath>
#include <stdexcept>

#include "math/demand.h"

namespace ridesense::estimation {

using reduced::StateIndex;

StateMat estimate_process_noise(const reduced::ReducedModel& model, const std::vector<TruthRun>& runs,
                                double dt, long* pairs, const FilterVariant& variant) {
  StateMat q = StateMat::Zero();
  long n = 0;
  for (const TruthRun& run : runs) {
    for (std::size_t k = 1; k < run.size(); ++k) {
      const reduced::StateVec e = run[k] - propagate(model, run[k - 1], dt, nullptr, nullptr, variant);
      q.noalias() += e * e.transpose();
      ++n;
    }
  }
  if (n == 0) throw std::invalid_argument("estimate_process_noise: no state pairs");
  if (pairs) *pairs = n;
  q /= static_cast<double>(n);
  return 0.5 * (q + q.transpose());
}

double contact_rate_variance(const std::vector<TruthRun>& runs) {
  double sum = 0.0;
  long n = 0;
  for (const TruthRun& run : runs)
    for (const auto& x : run)
      for (int i = 0; i < 4; ++i) {
        const double d = x[StateIndex::kZDot + StateIndex::kWheel + i] - x[StateIndex::kZrDot + i];
        sum += d * d;
        ++n;
      }
  if (n == 0) throw std::invalid_argument("contact_rate_variance: no samples");
  return sum / static_cast<double>(n);
}

void set_contact_rate_variance(StateMat* q, double variance) {
  for (int i = 0; i < 4; ++i) {
    const int k = StateIndex::kZrDot + i;
    q->row(k).setZero();
    q->col(k).setZero();
    (*q)(k, k) = variance;
  }
}

double minimise_log_scale(const std::function<double(double)>& f, double lo, double hi,
                          int iterations, std::vector<std::pair<double, double>>* evaluations) {
  RIDESENSE_DEMAND(lo > 0.0 && hi > lo, "minimise_log_scale: need 0 < lo < hi (got lo = " + std::to_string(lo) +
                                            ", hi = " + std::to_string(hi) + ")");
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = std::log10(lo), b = std::log10(hi);
  auto eval = [&](double u) {
    const double v = f(std::pow(10.0, u));
    if (evaluations) evaluations->push_back({std::pow(10.0, u), v});
    return v;
  };
  double c = b - ratio * (b - a), d = a + ratio * (b - a);
  double fc = eval(c), fd = eval(d);
  for (int it = 0; it < iterations; ++it) {
    if (fc < fd) {
      b = d;
      d = c;
      fd = fc;
      c = b - ratio * (b - a);
      fc = eval(c);
    } else {
      a = c;
      c = d;
      fc = fd;
      d = a + ratio * (b - a);
      fd = eval(d);
    }
  }
  return std::pow(10.0, fc < fd ? c : d);
}

}  // namespace ridesense::estimation
