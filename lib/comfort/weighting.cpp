// ISO 2631-1 frequency weightings: analytic H(s) and the frequency-domain application
// (weighting.h has the equations, the constants and why the FFT route).
#include "comfort/weighting.h"
#include "comfort/detail_format.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "math/spectral.h"

namespace ridesense::comfort {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
const double kButterworthQ = 1.0 / std::sqrt(2.0);

using cd = std::complex<double>;

// 1 + s/(omega Q) + s^2/omega^2, the normalised 2nd-order polynomial; 1 for an absent stage.
cd normalised_quadratic(cd s, double f, double q) {
  if (std::isinf(f)) return cd(1.0, 0.0);
  const double w = 2.0 * kPi * f;
  return 1.0 + s / (w * q) + s * s / (w * w);
}

using detail::format_double;

}  // namespace

const char* weighting_name(Weighting w) {
  switch (w) {
    case Weighting::Wk: return "Wk";
    case Weighting::Wd: return "Wd";
    case Weighting::We: return "We";
    case Weighting::Wf: return "Wf";
  }
  return "?";
}

WeightingParameters weighting_parameters(Weighting w) {
  const double q = kButterworthQ;
  switch (w) {
    case Weighting::Wk: return {0.4, q, 100.0, q, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91};
    case Weighting::Wd: return {0.4, q, 100.0, q, 2.0, 2.0, 0.63, kInf, 1.0, kInf, 1.0};
    case Weighting::We: return {0.4, q, 100.0, q, 1.0, 1.0, 0.63, kInf, 1.0, kInf, 1.0};
    case Weighting::Wf: return {0.08, q, 0.63, q, kInf, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80};
  }
  throw std::invalid_argument("weighting_parameters: unknown weighting");
}

std::complex<double> weighting_response(Weighting w, double frequency_hz) {
  if (!std::isfinite(frequency_hz) || frequency_hz < 0.0)
    throw std::invalid_argument("weighting_response: frequency " + format_double(frequency_hz) +
                                " Hz is not finite and >= 0");
  const WeightingParameters p = weighting_parameters(w);
  const cd s(0.0, 2.0 * kPi * frequency_hz);
  const double w1 = 2.0 * kPi * p.f1, w2 = 2.0 * kPi * p.f2;
  const cd high_pass = s * s / (s * s + w1 * s / p.q1 + w1 * w1);
  const cd low_pass = (w2 * w2) / (s * s + w2 * s / p.q2 + w2 * w2);
  const cd transition_num = std::isinf(p.f3) ? cd(1.0, 0.0) : 1.0 + s / (2.0 * kPi * p.f3);
  const cd transition = transition_num / normalised_quadratic(s, p.f4, p.q4);
  cd step(1.0, 0.0);
  if (!std::isinf(p.f5))
    step = normalised_quadratic(s, p.f5, p.q5) / normalised_quadratic(s, p.f6, p.q6) *
           ((p.f5 / p.f6) * (p.f5 / p.f6));
  return high_pass * low_pass * transition * step;
}

double weighting_magnitude(Weighting w, double frequency_hz) {
  return std::abs(weighting_response(w, frequency_hz));
}

double evaluation_upper_frequency(Weighting w) { return w == Weighting::Wf ? 0.5 : 80.0; }

double min_duration(Weighting w) { return 2.0 / weighting_parameters(w).f1; }

double min_sample_rate(Weighting w) {
  return 2.0 * evaluation_upper_frequency(w) * std::pow(2.0, 1.0 / 6.0);
}

namespace {

/// The checks of apply_weighting (its messages); returns the signal's mean.
double checked_mean(Weighting w, const std::vector<double>& signal, double sample_rate) {
  const std::string who = std::string("apply_weighting(") + weighting_name(w) + "): ";
  if (!std::isfinite(sample_rate) || sample_rate < min_sample_rate(w))
    throw std::invalid_argument(who + "sample rate " + format_double(sample_rate) + " Hz is below " +
                                format_double(min_sample_rate(w)) + " Hz (2 x the upper edge of the " +
                                format_double(evaluation_upper_frequency(w)) + " Hz band)");
  const std::size_t n = signal.size();
  const double duration = double(n) / sample_rate;
  // A relative slack of 1e-9 so that n = round(min_duration * fs) samples pass.
  if (duration < min_duration(w) * (1.0 - 1e-9))
    throw std::invalid_argument(who + "record of " + format_double(duration) + " s (" + std::to_string(n) +
                                " samples) is shorter than " + format_double(min_duration(w)) +
                                " s (2 periods of f1)");
  double mean = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(signal[i]))
      throw std::invalid_argument(who + "sample " + std::to_string(i) + " is " + format_double(signal[i]));
    mean += signal[i];
  }
  return mean / double(n);
}

/// The padded transform size: the power of two N >= 2 n.
std::size_t padded_size(std::size_t n) {
  std::size_t big_n = 1;
  while (big_n < 2 * n) big_n <<= 1;
  return big_n;
}

/// H at the bins k = 0 .. N/2 of an N-point transform at `sample_rate`, kept per thread for the
/// last eight (weighting, rate, size) asked: a seat's axes and every run of a dataset share them,
/// and a reference's sample rate may differ from its estimate's in the last bit ((n - 1) / (t_n -
/// t_0) of each file's times), so one entry per weighting would be recomputed at each switch. The
/// values are those computed afresh.
const std::vector<cd>& response_bins(Weighting w, double sample_rate, std::size_t big_n) {
  struct Response {
    Weighting w;
    double sample_rate = 0.0;
    std::vector<cd> h;  // bins 0 .. big_n / 2
  };
  constexpr std::size_t kEntries = 8;
  thread_local std::vector<Response> cache;  // the most recently used last
  for (std::size_t i = cache.size(); i-- > 0;) {
    if (cache[i].w == w && cache[i].sample_rate == sample_rate && cache[i].h.size() == big_n / 2 + 1) {
      if (i + 1 != cache.size()) std::rotate(cache.begin() + long(i), cache.begin() + long(i) + 1, cache.end());
      return cache.back().h;
    }
  }
  std::vector<cd> h(big_n / 2 + 1);
  h[0] = weighting_response(w, 0.0);
  for (std::size_t k = 1; k <= big_n / 2; ++k) h[k] = weighting_response(w, double(k) * sample_rate / double(big_n));
  if (cache.size() == kEntries) cache.erase(cache.begin());
  cache.push_back({w, sample_rate, std::move(h)});
  return cache.back().h;
}

}  // namespace

void check_weighting_input(Weighting w, const std::vector<double>& signal, double sample_rate) {
  (void)checked_mean(w, signal, sample_rate);
}

std::vector<double> apply_weighting(Weighting w, const std::vector<double>& signal, double sample_rate) {
  const double mean = checked_mean(w, signal, sample_rate);
  const std::size_t n = signal.size(), big_n = padded_size(n);
  std::vector<cd> x(big_n, cd(0.0, 0.0));
  for (std::size_t i = 0; i < n; ++i) x[i] = cd(signal[i] - mean, 0.0);
  math::fft(x, false);
  const std::vector<cd>& h = response_bins(w, sample_rate, big_n);
  x[0] *= h[0];
  for (std::size_t k = 1; k <= big_n / 2; ++k) {
    x[k] *= h[k];
    if (k != big_n - k) x[big_n - k] *= std::conj(h[k]);
  }
  math::fft(x, true);
  std::vector<double> out(n);
  const double scale = 1.0 / double(big_n);
  for (std::size_t i = 0; i < n; ++i) out[i] = x[i].real() * scale;
  return out;
}

std::array<std::vector<double>, 2> apply_weighting_pair(Weighting w, const std::vector<double>& a,
                                                        const std::vector<double>& b, double sample_rate) {
  const double mean_a = checked_mean(w, a, sample_rate);
  const double mean_b = checked_mean(w, b, sample_rate);
  if (a.size() != b.size())
    throw std::invalid_argument(std::string("apply_weighting_pair(") + weighting_name(w) + "): " +
                                std::to_string(a.size()) + " and " + std::to_string(b.size()) +
                                " samples, expected equal lengths");
  const std::size_t n = a.size(), big_n = padded_size(n);
  std::vector<cd> x(big_n, cd(0.0, 0.0));
  for (std::size_t i = 0; i < n; ++i) x[i] = cd(a[i] - mean_a, b[i] - mean_b);
  math::fft(x, false);
  const std::vector<cd>& h = response_bins(w, sample_rate, big_n);
  // The bins 0 and N/2 are their own mirror: a real signal's weighted output takes only the real
  // part of H there (apply_weighting keeps the real part of the product), so the pair does too,
  // which keeps the two signals apart.
  x[0] *= h[0].real();
  x[big_n / 2] *= h[big_n / 2].real();
  for (std::size_t k = 1; k < big_n / 2; ++k) {
    x[k] *= h[k];
    x[big_n - k] *= std::conj(h[k]);
  }
  math::fft(x, true);
  std::array<std::vector<double>, 2> out{std::vector<double>(n), std::vector<double>(n)};
  const double scale = 1.0 / double(big_n);
  for (std::size_t i = 0; i < n; ++i) {
    out[0][i] = x[i].real() * scale;
    out[1][i] = x[i].imag() * scale;
  }
  return out;
}

std::vector<std::vector<double>> apply_weightings(const std::vector<Weighting>& weightings,
                                                 const std::vector<std::vector<double>>& signals, double sample_rate) {
  if (weightings.size() != signals.size())
    throw std::invalid_argument("apply_weightings: " + std::to_string(weightings.size()) + " weightings for " +
                                std::to_string(signals.size()) + " signals");
  // A signal equal to its mean everywhere (a zero roll acceleration on a symmetric run) weights to
  // zeros: it is given them directly, unpaired, so that it stays exactly zero (in a pair it would
  // take a few ulp of its partner's round-off).
  std::vector<std::vector<double>> out(signals.size());
  std::vector<bool> done(signals.size(), false);
  for (std::size_t i = 0; i < signals.size(); ++i) {
    const double mean = checked_mean(weightings[i], signals[i], sample_rate);
    if (std::all_of(signals[i].begin(), signals[i].end(), [mean](double v) { return v - mean == 0.0; })) {
      out[i].assign(signals[i].size(), 0.0);
      done[i] = true;
    }
  }
  for (std::size_t i = 0; i < signals.size(); ++i) {
    if (done[i]) continue;
    std::size_t j = i + 1;
    while (j < signals.size() && (done[j] || weightings[j] != weightings[i] || signals[j].size() != signals[i].size())) ++j;
    if (j < signals.size()) {
      std::array<std::vector<double>, 2> pair = apply_weighting_pair(weightings[i], signals[i], signals[j], sample_rate);
      out[i] = std::move(pair[0]);
      out[j] = std::move(pair[1]);
      done[j] = true;
    } else {
      out[i] = apply_weighting(weightings[i], signals[i], sample_rate);
    }
    done[i] = true;
  }
  return out;
}

}  // namespace ridesense::comfort
