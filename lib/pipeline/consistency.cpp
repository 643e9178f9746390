#include "pipeline/consistency.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "fileio/hdf5_file.h"
#include "math/demand.h"
#include "pipeline/estimation.h"
#include "math/types.h"

namespace ridesense::pipeline {
namespace {

constexpr double kGammaEps = 1e-16;  // relative size of the last series / fraction term
constexpr double kTiny = 1e-300;     // Lentz's guard against a zero denominator

/// log of the common factor x^a e^-x / Gamma(a) of the series and the continued fraction.
double log_gamma_prefactor(double a, double x) { return a * std::log(x) - x - std::lgamma(a); }

/// Enough terms for the series and the fraction: both need O(sqrt(a)) near x = a.
int max_terms(double a) { return 1000 + static_cast<int>(20 * std::sqrt(a)); }

/// P(a, x) by its series, for x < a + 1.
double gamma_p_series(double a, double x) {
  double term = 1.0 / a, sum = term;
  for (int n = 1; n < max_terms(a); ++n) {
    term *= x / (a + n);
    sum += term;
    if (std::fabs(term) < std::fabs(sum) * kGammaEps) return sum * std::exp(log_gamma_prefactor(a, x));
  }
  RIDESENSE_DEMAND(false, "regularized_gamma_p: the series did not converge (a = " + std::to_string(a) +
                              ", x = " + std::to_string(x) + ")");
}

/// Q(a, x) = 1 - P(a, x) by its continued fraction (modified Lentz), for x >= a + 1.
double gamma_q_fraction(double a, double x) {
  double b = x + 1.0 - a, c = 1.0 / kTiny, d = 1.0 / b, h = d;
  for (int i = 1; i < max_terms(a); ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::fabs(c) < kTiny) c = kTiny;
    d = 1.0 / d;
    const double step = d * c;
    h *= step;
    if (std::fabs(step - 1.0) < kGammaEps) return h * std::exp(log_gamma_prefactor(a, x));
  }
  RIDESENSE_DEMAND(false, "regularized_gamma_p: the continued fraction did not converge (a = " +
                              std::to_string(a) + ", x = " + std::to_string(x) + ")");
}

/// Standard normal quantile, Abramowitz and Stegun 26.2.23 (|error| < 4.5e-4): only the start
/// of the Newton iteration.
double normal_quantile_estimate(double p) {
  const double q = p < 0.5 ? p : 1.0 - p;
  const double t = std::sqrt(-2.0 * std::log(q));
  const double z = t - (2.515517 + 0.802853 * t + 0.010328 * t * t) /
                           (1.0 + 1.432788 * t + 0.189269 * t * t + 0.001308 * t * t * t);
  return p < 0.5 ? -z : z;
}

ConsistencySummary summarise(const std::vector<const NormalisedErrorMean*>& stats) {
  ConsistencySummary s;
  s.runs = stats.size();
  if (stats.empty()) return s;
  std::vector<double> ratios;
  std::size_t within = 0, in_band = 0;
  s.expected = stats.front()->expected;
  s.band_low_min = std::numeric_limits<double>::infinity();
  s.band_high_max = 0;
  for (const NormalisedErrorMean* e : stats) {
    if (e->expected != s.expected) s.expected = kNaN;
    ratios.push_back(e->ratio());
    within += e->within_factor_two();
    in_band += e->in_chi_square_band();
    s.band_low_min = std::min(s.band_low_min, e->band_low() / e->expected);
    s.band_high_max = std::max(s.band_high_max, e->band_high() / e->expected);
  }
  s.fraction_within_factor_two = static_cast<double>(within) / static_cast<double>(stats.size());
  s.fraction_in_chi_square_band = static_cast<double>(in_band) / static_cast<double>(stats.size());
  s.ratio_median = median(ratios);
  s.ratio_max = *std::max_element(ratios.begin(), ratios.end());
  return s;
}

}  // namespace

double regularized_gamma_p(double a, double x) {
  if (!(a > 0) || !std::isfinite(a) || !(x >= 0) || std::isnan(x))
    throw std::invalid_argument("regularized_gamma_p: needs a > 0 and x >= 0 (got a = " + std::to_string(a) +
                                ", x = " + std::to_string(x) + ")");
  if (x == 0) return 0.0;
  if (std::isinf(x)) return 1.0;
  return x < a + 1.0 ? gamma_p_series(a, x) : 1.0 - gamma_q_fraction(a, x);
}

double chi_square_quantile(double p, double dof) {
  if (!(p > 0 && p < 1) || !(dof > 0) || !std::isfinite(dof))
    throw std::invalid_argument("chi_square_quantile: needs 0 < p < 1 and dof > 0 (got p = " + std::to_string(p) +
                                ", dof = " + std::to_string(dof) + ")");
  const double a = 0.5 * dof;
  const auto cdf = [&](double x) { return regularized_gamma_p(a, 0.5 * x); };
  const auto density = [&](double x) { return 0.5 * std::exp((a - 1.0) * std::log(0.5 * x) - 0.5 * x - std::lgamma(a)); };
  // Wilson-Hilferty: (X / dof)^(1/3) is nearly normal with mean 1 - 2/(9 dof), variance 2/(9 dof).
  const double v = 2.0 / (9.0 * dof);
  double x = dof * std::pow(std::max(1.0 - v + normal_quantile_estimate(p) * std::sqrt(v), 1e-3), 3.0);
  double lo = 0.0, hi = std::max(2.0 * x, 2.0 * dof + 10.0);
  while (cdf(hi) < p) hi *= 2.0;
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double g = cdf(x) - p;
    if (g == 0) return x;
    (g < 0 ? lo : hi) = x;
    const double f = density(x);
    double next = f > 0 ? x - g / f : kNaN;
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);  // Newton left the bracket: bisect
    if (std::fabs(next - x) <= 1e-13 * next) return next;
    x = next;
  }
  RIDESENSE_DEMAND(false, "chi_square_quantile: no convergence (p = " + std::to_string(p) +
                              ", dof = " + std::to_string(dof) + ")");
}

double NormalisedErrorMean::band_low() const {
  const double k = static_cast<double>(updates);
  return chi_square_quantile(0.025, k * expected) / k;
}
double NormalisedErrorMean::band_high() const {
  const double k = static_cast<double>(updates);
  return chi_square_quantile(0.975, k * expected) / k;
}
bool NormalisedErrorMean::in_chi_square_band() const { return mean >= band_low() && mean <= band_high(); }
bool NormalisedErrorMean::within_factor_two() const { return mean >= 0.5 * expected && mean <= 2.0 * expected; }

std::optional<RunConsistency> read_run_consistency(const std::string& path) {
  const io::Hdf5Reader r(path);
  r.require_format(kEstimateFormat, kEstimateFormatVersion);
  if (!r.has("/innovation/nis")) return std::nullopt;  // a states-only file
  const io::Table nis = r.read_table("/innovation/nis", 1, 0);
  if (nis.rows == 0) return std::nullopt;
  // Only the names of the innovation table: its column count is m, its values are not needed.
  const std::size_t rows = r.string_array_attribute("/innovation/innovation", "columns").size();
  if (rows == 0) throw io::Hdf5Error(path, "/innovation/innovation", "no measurement columns");
  auto mean_of = [](const io::Table& t) {
    double sum = 0;
    for (double v : t.data) sum += v;
    return sum / static_cast<double>(t.rows);
  };
  RunConsistency c;
  c.nis.updates = nis.rows;
  c.nis.expected = static_cast<double>(rows);
  c.nis.mean = mean_of(nis);
  if (r.has("/innovation/nis_sensors")) {
    const io::Table sn = r.read_table("/innovation/nis_sensors", 1, nis.rows);
    const std::int64_t ms = r.int_attribute("/innovation/nis_sensors", "rows");
    if (ms < 1 || static_cast<std::size_t>(ms) > rows)
      throw io::Hdf5Error(path, "/innovation/nis_sensors", "attribute rows = " + std::to_string(ms) +
                                                             ", expected 1 to " + std::to_string(rows));
    c.sensor_nis = NormalisedErrorMean{sn.rows, static_cast<double>(ms), mean_of(sn)};
  }
  if (r.has("/innovation/nees")) {
    const io::Table nees = r.read_table("/innovation/nees", 1, nis.rows);
    c.nees = NormalisedErrorMean{nees.rows, kNeesExpected, mean_of(nees)};
  }
  return c;
}

std::vector<ConsistencyRow> summarise_consistency(const std::vector<ConsistencyRun>& runs) {
  std::vector<std::string> estimators, groups;
  for (const auto& r : runs) {
    if (std::find(estimators.begin(), estimators.end(), r.estimator) == estimators.end()) estimators.push_back(r.estimator);
    if (std::find(groups.begin(), groups.end(), r.group) == groups.end()) groups.push_back(r.group);
  }
  groups.push_back("all");
  std::vector<ConsistencyRow> rows;
  for (const auto& e : estimators)
    for (const auto& g : groups) {
      std::vector<const NormalisedErrorMean*> nis, nees, sensor_nis;
      for (const auto& r : runs)
        if (r.estimator == e && (g == "all" || r.group == g)) {
          nis.push_back(&r.stats.nis);
          if (r.stats.sensor_nis) sensor_nis.push_back(&*r.stats.sensor_nis);
          if (r.stats.nees) nees.push_back(&*r.stats.nees);
        }
      if (nis.empty()) continue;
      ConsistencyRow row;
      row.estimator = e;
      row.group = g;
      row.runs = nis.size();
      row.nis = summarise(nis);
      row.nees = summarise(nees);
      row.sensor_nis = summarise(sensor_nis);
      rows.push_back(row);
    }
  return rows;
}

double median(std::vector<double> values) {
  if (values.empty()) throw std::invalid_argument("median: no values");
  const std::size_t half = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + half, values.end());
  const double upper = values[half];
  if (values.size() % 2) return upper;
  return 0.5 * (*std::max_element(values.begin(), values.begin() + half) + upper);
}

}  // namespace ridesense::pipeline
