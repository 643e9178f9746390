// ISO 2631-1 frequency weightings: analytic H(s) and the frequency-domain application
// (weighting.h has the equations, the constants and why the FFT route).
#include "comfort/weighting.h"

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

std::string format_double(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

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

std::vector<double> apply_weighting(Weighting w, const std::vector<double>& signal, double sample_rate) {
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
  mean /= double(n);

  std::size_t big_n = 1;
  while (big_n < 2 * n) big_n <<= 1;
  std::vector<cd> x(big_n, cd(0.0, 0.0));
  for (std::size_t i = 0; i < n; ++i) x[i] = cd(signal[i] - mean, 0.0);
  math::fft(x, false);
  // H at the bins, kept per thread for the last weighting, rate and size (a seat's axes and
  // every run of a dataset share them): the same values as computed afresh.
  struct Response {
    Weighting w;
    double sample_rate = 0.0;
    std::vector<cd> h;  // bins 0 .. big_n / 2
  };
  thread_local Response cache[4];
  Response& r = cache[static_cast<int>(w) & 3];
  if (r.w != w || r.sample_rate != sample_rate || r.h.size() != big_n / 2 + 1) {
    std::vector<cd> h(big_n / 2 + 1);
    h[0] = weighting_response(w, 0.0);
    for (std::size_t k = 1; k <= big_n / 2; ++k) h[k] = weighting_response(w, double(k) * sample_rate / double(big_n));
    r = {w, sample_rate, std::move(h)};
  }
  x[0] *= r.h[0];
  for (std::size_t k = 1; k <= big_n / 2; ++k) {
    const cd h = r.h[k];
    x[k] *= h;
    if (k != big_n - k) x[big_n - k] *= std::conj(h);
  }
  math::fft(x, true);
  std::vector<double> out(n);
  const double scale = 1.0 / double(big_n);
  for (std::size_t i = 0; i < n; ++i) out[i] = x[i].real() * scale;
  return out;
}

}  // namespace ridesense::comfort
