// ISO 2631-1 section 6 metrics and Annex C comfort categories (comfort_metrics.h).
#include "comfort/comfort_metrics.h"
#include "comfort/detail_format.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "comfort/weighting.h"

namespace ridesense::comfort {
namespace {

using detail::format_double;

void check_signal(const std::vector<double>& a, const char* who) {
  if (a.empty()) throw std::invalid_argument(std::string(who) + ": empty signal");
  for (std::size_t i = 0; i < a.size(); ++i)
    if (!std::isfinite(a[i]))
      throw std::invalid_argument(std::string(who) + ": sample " + std::to_string(i) + " is " + format_double(a[i]));
}

void check_rate(double fs, const char* who) {
  if (!std::isfinite(fs) || fs <= 0.0)
    throw std::invalid_argument(std::string(who) + ": sample rate " + format_double(fs) + " Hz is not finite and > 0");
}

double max_abs(const std::vector<double>& a) {
  double m = 0.0;
  for (double v : a) m = std::max(m, std::abs(v));
  return m;
}

// Sums in long double (a 1 kHz hour is 3.6e6 terms).
double mean_square(const std::vector<double>& a) {
  long double s = 0.0L;
  for (double v : a) s += (long double)v * v;
  return double(s / (long double)a.size());
}

}  // namespace

double weighted_rms(const std::vector<double>& a_w) {
  check_signal(a_w, "weighted_rms");
  return std::sqrt(mean_square(a_w));
}

std::vector<double> running_rms(const std::vector<double>& a_w, double sample_rate, double tau) {
  check_rate(sample_rate, "running_rms");
  if (!std::isfinite(tau) || tau <= 0.0)
    throw std::invalid_argument("running_rms: integration time " + format_double(tau) + " s is not finite and > 0");
  const long long m_ll = std::llround(tau * sample_rate);
  if (m_ll < 1)
    throw std::invalid_argument("running_rms: integration time " + format_double(tau) + " s is less than a sample at " +
                                format_double(sample_rate) + " Hz");
  check_signal(a_w, "running_rms");
  const std::size_t m = std::size_t(m_ll), n = a_w.size();
  if (n < m)
    throw std::invalid_argument("running_rms: signal of " + std::to_string(n) + " samples is shorter than tau = " +
                                format_double(tau) + " s (" + std::to_string(m) + " samples)");
  // Prefix sums of a^2: each window is a difference (no drift of a running add/subtract).
  std::vector<long double> prefix(n + 1, 0.0L);
  for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + (long double)a_w[i] * a_w[i];
  std::vector<double> out(n - m + 1);
  for (std::size_t j = 0; j + m <= n; ++j) {
    const long double s = prefix[j + m] - prefix[j];
    out[j] = std::sqrt(std::max(0.0, double(s / (long double)m)));  // (1/tau) sum a^2 dt, tau = m dt
  }
  return out;
}

double mtvv(const std::vector<double>& a_w, double sample_rate, double tau) {
  const std::vector<double> r = running_rms(a_w, sample_rate, tau);
  return *std::max_element(r.begin(), r.end());
}

double vibration_dose_value(const std::vector<double>& a_w, double sample_rate) {
  check_rate(sample_rate, "vibration_dose_value");
  check_signal(a_w, "vibration_dose_value");
  long double s = 0.0L;
  for (double v : a_w) {
    const long double v2 = (long double)v * v;
    s += v2 * v2;
  }
  return std::pow(double(s / (long double)sample_rate), 0.25);
}

double crest_factor(const std::vector<double>& a_w) {
  const double rms = weighted_rms(a_w);
  if (rms == 0.0) throw std::invalid_argument("crest_factor: the r.m.s. is 0 (an all-zero signal)");
  return max_abs(a_w) / rms;
}

double vibration_total_value(const Vec3& a_w_translational, const Vec3& a_w_rotational, const ComfortFactors& k) {
  const char* axis[3] = {"x", "y", "z"};
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double pairs[2][2] = {{a_w_translational[i], k.translational[i]}, {a_w_rotational[i], k.rotational[i]}};
    for (int r = 0; r < 2; ++r) {
      const std::string name = std::string(r ? "r_" : "") + axis[i];
      if (!std::isfinite(pairs[r][0]) || pairs[r][0] < 0.0)
        throw std::invalid_argument("vibration_total_value: a_w of " + name + " = " + format_double(pairs[r][0]) +
                                    " is not finite and >= 0");
      if (!std::isfinite(pairs[r][1]) || pairs[r][1] < 0.0)
        throw std::invalid_argument("vibration_total_value: factor k of " + name + " = " +
                                    format_double(pairs[r][1]) + " is not finite and >= 0");
      sum += pairs[r][1] * pairs[r][1] * pairs[r][0] * pairs[r][0];
    }
  }
  return std::sqrt(sum);
}

const char* comfort_category_label(ComfortCategory c) {
  switch (c) {
    case ComfortCategory::NotUncomfortable: return "not uncomfortable";
    case ComfortCategory::ALittleUncomfortable: return "a little uncomfortable";
    case ComfortCategory::FairlyUncomfortable: return "fairly uncomfortable";
    case ComfortCategory::Uncomfortable: return "uncomfortable";
    case ComfortCategory::VeryUncomfortable: return "very uncomfortable";
    case ComfortCategory::ExtremelyUncomfortable: return "extremely uncomfortable";
  }
  return "?";
}

std::vector<ComfortCategory> comfort_categories(double a_v) {
  if (!std::isfinite(a_v) || a_v < 0.0)
    throw std::invalid_argument("comfort_categories: a_v = " + format_double(a_v) + " m/s^2 is not finite and >= 0");
  struct Band {
    ComfortCategory c;
    double lo, hi;  // [lo, hi)
  };
  constexpr double kInf = std::numeric_limits<double>::infinity();
  static const Band kBands[] = {
      {ComfortCategory::NotUncomfortable, 0.0, 0.315},  {ComfortCategory::ALittleUncomfortable, 0.315, 0.63},
      {ComfortCategory::FairlyUncomfortable, 0.5, 1.0}, {ComfortCategory::Uncomfortable, 0.8, 1.6},
      {ComfortCategory::VeryUncomfortable, 1.25, 2.5},
  };
  std::vector<ComfortCategory> out;
  for (const Band& b : kBands)
    if (a_v >= b.lo && a_v < b.hi) out.push_back(b.c);
  if (a_v > 2.0 && a_v < kInf) out.push_back(ComfortCategory::ExtremelyUncomfortable);  // "greater than 2"
  return out;
}

namespace {

AxisMetrics axis_metrics(const std::vector<double>& a_w, double fs, double tau) {
  AxisMetrics m;
  m.rms = weighted_rms(a_w);
  m.mtvv = mtvv(a_w, fs, tau);
  m.vdv = vibration_dose_value(a_w, fs);
  m.crest_factor = m.rms > 0.0 ? max_abs(a_w) / m.rms : 0.0;
  return m;
}

}  // namespace

SeatComfort evaluate_seat_comfort(const std::vector<Vec3>& specific_force, const std::vector<Vec3>& angular_acceleration,
                                  double sample_rate, const ComfortFactors& k, double tau) {
  if (!angular_acceleration.empty() && angular_acceleration.size() != specific_force.size())
    throw std::invalid_argument("evaluate_seat_comfort: " + std::to_string(angular_acceleration.size()) +
                                " angular-acceleration samples for " + std::to_string(specific_force.size()) +
                                " specific-force samples");
  // The channels in the order x, r_x, y, r_y, z, r_z (a bad one is refused in this order),
  // weighted two at a time where they share a weighting (apply_weightings).
  const Weighting translational_w[3] = {Weighting::Wd, Weighting::Wd, Weighting::Wk};
  const bool rotational = !angular_acceleration.empty();
  std::vector<Weighting> weightings;
  std::vector<std::vector<double>> channels;
  for (int i = 0; i < 3; ++i) {
    std::vector<double> channel(specific_force.size());
    for (std::size_t j = 0; j < specific_force.size(); ++j) channel[j] = specific_force[j][i];
    weightings.push_back(translational_w[i]);
    channels.push_back(std::move(channel));
    if (!rotational) continue;
    std::vector<double> r(angular_acceleration.size());
    for (std::size_t j = 0; j < angular_acceleration.size(); ++j) r[j] = angular_acceleration[j][i];
    weightings.push_back(Weighting::We);
    channels.push_back(std::move(r));
  }
  const std::vector<std::vector<double>> weighted = apply_weightings(weightings, channels, sample_rate);
  SeatComfort out;
  Vec3 rms_t = Vec3::Zero(), rms_r = Vec3::Zero();
  const std::size_t per_axis = rotational ? 2 : 1;
  for (int i = 0; i < 3; ++i) {
    out.translational[i] = axis_metrics(weighted[per_axis * std::size_t(i)], sample_rate, tau);
    rms_t[i] = out.translational[i].rms;
    if (!rotational) continue;
    out.rotational[i] = axis_metrics(weighted[per_axis * std::size_t(i) + 1], sample_rate, tau);
    rms_r[i] = out.rotational[i].rms;
  }
  out.vibration_total_value = vibration_total_value(rms_t, rms_r, k);
  out.categories = comfort_categories(out.vibration_total_value);
  return out;
}

}  // namespace ridesense::comfort
