#include "math/spectral.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace ridesense::math {

namespace {

bool is_power_of_two(std::size_t n) { return n != 0 && (n & (n - 1)) == 0; }

[[noreturn]] void fail(const std::string& message) { throw std::invalid_argument(message); }

}  // namespace

namespace {

/// The twiddles of an n-point transform, exp(sign 2 pi i k / n) for k < n/2, each from its own
/// cos/sin, kept per thread for the last size and direction asked (comfort weightings and Welch
/// segments transform many records of one size). Stage `len` takes every (n / len)-th entry:
/// sign 2 pi (k m) / (len m) rounds exactly as sign 2 pi k / len for m a power of two, so the
/// values are those a stage computes for itself, bit for bit.
const std::vector<std::complex<double>>& twiddles(std::size_t n, bool inverse) {
  thread_local std::vector<std::complex<double>> table[2];
  thread_local std::size_t size[2] = {0, 0};
  std::vector<std::complex<double>>& t = table[inverse ? 1 : 0];
  if (size[inverse ? 1 : 0] != n) {
    const double sign = inverse ? 1.0 : -1.0;
    t.resize(n / 2);
    for (std::size_t k = 0; k < n / 2; ++k) {
      const double angle = sign * 2.0 * M_PI * static_cast<double>(k) / static_cast<double>(n);
      t[k] = {std::cos(angle), std::sin(angle)};
    }
    size[inverse ? 1 : 0] = n;
  }
  return t;
}

/// The bit-reversal permutation of a radix-2 transform's input, in place.
void bit_reverse(std::vector<std::complex<double>>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
}

}  // namespace

void fft(std::vector<std::complex<double>>& a, bool inverse) {
  const std::size_t n = a.size();
  if (!is_power_of_two(n)) {
    fail("fft: size " + std::to_string(n) + " is not a power of two");
  }
  bit_reverse(a);
  // The butterflies on the interleaved doubles (re, im): the same products and sums, in the same
  // order, as std::complex's operator* (ar tr - ai ti, ar ti + ai tr) without its NaN branch, so
  // the loop vectorises and the values are bit for bit those of the complex arithmetic
  // (spectral_test: FftEqualsComplexArithmeticBitForBit). Each stage first gathers its twiddles
  // (every stride-th of the table) into a contiguous buffer.
  const std::vector<std::complex<double>>& twiddle = twiddles(n, inverse);
  const double* w = reinterpret_cast<const double*>(twiddle.data());
  double* d = reinterpret_cast<double*>(a.data());
  thread_local std::vector<double> stage;
  stage.resize(n);  // n/2 complex twiddles at most
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t half = len / 2, stride = n / len;
    for (std::size_t k = 0; k < half; ++k) {
      stage[2 * k] = w[2 * k * stride];
      stage[2 * k + 1] = w[2 * k * stride + 1];
    }
    const double* t = stage.data();
    for (std::size_t start = 0; start < n; start += len) {
      double* p = d + 2 * start;
      double* q = p + 2 * half;
      for (std::size_t k = 0; k < half; ++k) {
        const double ar = q[2 * k], ai = q[2 * k + 1], tr = t[2 * k], ti = t[2 * k + 1];
        const double vr = ar * tr - ai * ti, vi = ar * ti + ai * tr;
        const double ur = p[2 * k], ui = p[2 * k + 1];
        p[2 * k] = ur + vr;
        p[2 * k + 1] = ui + vi;
        q[2 * k] = ur - vr;
        q[2 * k + 1] = ui - vi;
      }
    }
  }
}

void fft_complex_arithmetic(std::vector<std::complex<double>>& a, bool inverse) {
  const std::size_t n = a.size();
  if (!is_power_of_two(n)) {
    fail("fft: size " + std::to_string(n) + " is not a power of two");
  }
  bit_reverse(a);
  const std::vector<std::complex<double>>& twiddle = twiddles(n, inverse);
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const std::size_t half = len / 2, stride = n / len;
    for (std::size_t start = 0; start < n; start += len) {
      for (std::size_t k = 0; k < half; ++k) {
        const std::complex<double> u = a[start + k];
        const std::complex<double> v = a[start + k + half] * twiddle[k * stride];
        a[start + k] = u + v;
        a[start + k + half] = u - v;
      }
    }
  }
}

Spectra welch(const std::vector<double>& x, const std::vector<double>& y, double sample_rate,
              std::size_t segment) {
  if (!(sample_rate > 0.0) || !std::isfinite(sample_rate)) {
    std::ostringstream message;
    message << "welch: sample_rate " << sample_rate << " must be positive and finite";
    fail(message.str());
  }
  if (segment < 2 || !is_power_of_two(segment)) {
    fail("welch: segment " + std::to_string(segment) + " must be a power of two >= 2");
  }
  if (x.size() != y.size()) {
    fail("welch: x has " + std::to_string(x.size()) + " samples but y has " +
         std::to_string(y.size()));
  }
  if (x.size() < segment) {
    fail("welch: " + std::to_string(x.size()) + " samples are fewer than the segment of " +
         std::to_string(segment));
  }

  std::vector<double> window(segment);
  double window_power = 0.0;
  for (std::size_t j = 0; j < segment; ++j) {
    window[j] = 0.5 * (1.0 - std::cos(2.0 * M_PI * static_cast<double>(j) /
                                      static_cast<double>(segment)));
    window_power += window[j] * window[j];
  }

  const std::size_t bins = segment / 2 + 1;
  Spectra s;
  s.frequency.resize(bins);
  for (std::size_t k = 0; k < bins; ++k) {
    s.frequency[k] = static_cast<double>(k) * sample_rate / static_cast<double>(segment);
  }
  s.pxx.assign(bins, 0.0);
  s.pyy.assign(bins, 0.0);
  s.pxy.assign(bins, {0.0, 0.0});

  // x and y in one complex transform: z = x + i y, X_k = (Z_k + conj Z_{N-k}) / 2,
  // Y_k = (Z_k - conj Z_{N-k}) / (2i).
  const std::size_t hop = segment / 2;
  std::vector<std::complex<double>> z(segment);
  for (std::size_t start = 0; start + segment <= x.size(); start += hop) {
    double mean_x = 0.0, mean_y = 0.0;
    for (std::size_t j = 0; j < segment; ++j) {
      mean_x += x[start + j];
      mean_y += y[start + j];
    }
    mean_x /= static_cast<double>(segment);
    mean_y /= static_cast<double>(segment);
    for (std::size_t j = 0; j < segment; ++j) {
      z[j] = {window[j] * (x[start + j] - mean_x), window[j] * (y[start + j] - mean_y)};
    }
    fft(z, false);
    for (std::size_t k = 0; k < bins; ++k) {
      const std::complex<double> zk = z[k];
      const std::complex<double> zc = std::conj(z[(segment - k) % segment]);
      const std::complex<double> xk = 0.5 * (zk + zc);
      const std::complex<double> yk = std::complex<double>(0.0, -0.5) * (zk - zc);
      s.pxx[k] += std::norm(xk);
      s.pyy[k] += std::norm(yk);
      s.pxy[k] += std::conj(xk) * yk;
    }
    ++s.segments;
  }

  const double scale = 1.0 / (sample_rate * window_power * static_cast<double>(s.segments));
  for (std::size_t k = 0; k < bins; ++k) {
    const double one_sided = (k == 0 || k == bins - 1) ? 1.0 : 2.0;
    s.pxx[k] *= one_sided * scale;
    s.pyy[k] *= one_sided * scale;
    s.pxy[k] *= one_sided * scale;
  }
  return s;
}

std::vector<double> welch_psd(const std::vector<double>& x, double sample_rate,
                              std::size_t segment, std::vector<double>* frequency) {
  Spectra s = welch(x, x, sample_rate, segment);
  if (frequency != nullptr) *frequency = s.frequency;
  return std::move(s.pxx);
}

std::vector<double> coherence(const Spectra& s) {
  std::vector<double> gamma2(s.pxx.size(), 0.0);
  for (std::size_t k = 0; k < gamma2.size(); ++k) {
    const double denominator = s.pxx[k] * s.pyy[k];
    if (s.pxx[k] > 0.0 && s.pyy[k] > 0.0 && denominator > 0.0) {
      // Rounding can put |Pxy|^2 a few ulp above Pxx Pyy for y = x: clamp to the bound.
      gamma2[k] = std::min(1.0, std::norm(s.pxy[k]) / denominator);
    }
  }
  return gamma2;
}

double band_integral(const std::vector<double>& frequency, const std::vector<double>& density,
                     double f_lo, double f_hi) {
  if (frequency.size() != density.size() || frequency.size() < 2) {
    fail("band_integral: " + std::to_string(frequency.size()) + " frequencies and " +
         std::to_string(density.size()) + " densities (need equal sizes >= 2)");
  }
  const double df = frequency[1] - frequency[0];
  double sum = 0.0;
  for (std::size_t k = 0; k < frequency.size(); ++k) {
    if (frequency[k] >= f_lo && frequency[k] <= f_hi) sum += density[k] * df;
  }
  return sum;
}

}  // namespace ridesense::math
