#include "math/spectral.h"

#include <cmath>
#include <complex>
#include <stdexcept>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "math/random.h"

namespace ridesense::math {
namespace {

std::vector<double> white_noise(std::uint64_t seed, std::size_t n, double sigma) {
  NormalStream stream(seed);
  std::vector<double> x(n);
  for (double& v : x) v = sigma * stream.normal();
  return x;
}

std::vector<std::complex<double>> direct_dft(const std::vector<std::complex<double>>& a,
                                             bool inverse) {
  const std::size_t n = a.size();
  const double sign = inverse ? 1.0 : -1.0;
  std::vector<std::complex<double>> out(n);
  for (std::size_t k = 0; k < n; ++k) {
    std::complex<double> sum = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      // (j k) mod n keeps the angle small, so the reference itself is accurate.
      const double angle = sign * 2.0 * M_PI * static_cast<double>((j * k) % n) /
                           static_cast<double>(n);
      sum += a[j] * std::complex<double>(std::cos(angle), std::sin(angle));
    }
    out[k] = sum;
  }
  return out;
}

TEST(Fft, MatchesDirectDft) {
  constexpr double kTol = 1e-12;  // relative to the largest coefficient
  NormalStream stream(11);
  for (std::size_t n : {1u, 2u, 8u, 64u, 512u}) {
    std::vector<std::complex<double>> a(n);
    for (auto& v : a) v = {stream.normal(), stream.normal()};
    for (bool inverse : {false, true}) {
      const auto reference = direct_dft(a, inverse);
      auto fast = a;
      fft(fast, inverse);
      double scale = 0.0;
      for (const auto& v : reference) scale = std::max(scale, std::abs(v));
      for (std::size_t k = 0; k < n; ++k) {
        EXPECT_LT(std::abs(fast[k] - reference[k]), kTol * scale) << "n " << n << " k " << k;
      }
    }
  }
}

TEST(Fft, EqualsComplexArithmeticBitForBit) {
  NormalStream stream(13);
  for (std::size_t n : {1u, 2u, 4u, 64u, 1024u, 16384u}) {
    std::vector<std::complex<double>> a(n);
    for (auto& v : a) v = {stream.normal(), 1e-3 * stream.normal()};
    for (bool inverse : {false, true}) {
      auto fast = a, reference = a;
      fft(fast, inverse);
      fft_complex_arithmetic(reference, inverse);
      std::size_t differing = 0;
      for (std::size_t k = 0; k < n; ++k)
        differing += (fast[k].real() != reference[k].real() || fast[k].imag() != reference[k].imag()) ? 1 : 0;
      EXPECT_EQ(differing, 0u) << "n " << n << " inverse " << inverse;
    }
  }
}

TEST(Fft, InverseIsUnnormalised) {
  NormalStream stream(12);
  const std::size_t n = 4096;
  std::vector<std::complex<double>> a(n);
  for (auto& v : a) v = {stream.normal(), stream.normal()};
  auto b = a;
  fft(b, false);
  fft(b, true);
  for (std::size_t k = 0; k < n; ++k) {
    EXPECT_NEAR(b[k].real() / static_cast<double>(n), a[k].real(), 1e-12);
    EXPECT_NEAR(b[k].imag() / static_cast<double>(n), a[k].imag(), 1e-12);
  }
}

TEST(Fft, RejectsSizesThatAreNotPowersOfTwo) {
  std::vector<std::complex<double>> a(12);
  EXPECT_THROW(fft(a, false), std::invalid_argument);
  std::vector<std::complex<double>> empty;
  EXPECT_THROW(fft(empty, true), std::invalid_argument);
}

// White noise of variance s^2: one-sided density 2 s^2 / fs, flat; its integral is s^2.
TEST(Welch, WhiteNoiseLevelAndParseval) {
  const double sigma = 0.3, fs = 200.0;
  const std::size_t segment = 1024;
  const auto x = white_noise(21, 1u << 18, sigma);  // 511 segments
  std::vector<double> f;
  const auto p = welch_psd(x, fs, segment, &f);
  ASSERT_EQ(p.size(), segment / 2 + 1);
  EXPECT_DOUBLE_EQ(f[1] - f[0], fs / segment);
  EXPECT_DOUBLE_EQ(f.back(), fs / 2);

  const double level = 2.0 * sigma * sigma / fs;
  double mean_ratio = 0.0;
  int count = 0;
  // Bins 0 and 1 are lowered by the removal of each segment's mean (the window's transform is
  // non-zero there); the Nyquist bin has half the degrees of freedom.
  for (std::size_t k = 2; k + 1 < p.size(); ++k) {
    // One bin averages ~480 effective segments: relative sd ~4.6 %, so 25 % is > 5 sd.
    EXPECT_NEAR(p[k] / level, 1.0, 0.25) << "bin " << k;
    mean_ratio += p[k] / level;
    ++count;
  }
  mean_ratio /= count;
  EXPECT_NEAR(mean_ratio, 1.0, 0.01);  // mean of 509 bins: sd ~0.2 %
  // Sample variance of 2^18 normals: sd sqrt(2/N) ~0.28 %; 2 % also covers the window weighting.
  EXPECT_NEAR(band_integral(f, p, 0.0, fs / 2) / (sigma * sigma), 1.0, 0.02);
  // Half the band holds half the variance.
  EXPECT_NEAR(band_integral(f, p, 0.0, fs / 4) / (sigma * sigma), 0.5, 0.02);
}

TEST(Welch, SineIntegratesToHalfItsSquaredAmplitude) {
  const double fs = 100.0, amplitude = 0.02, f0 = 7.3;  // f0 between bins (df = 0.1953 Hz)
  const std::size_t segment = 512;
  std::vector<double> x(1u << 15);
  for (std::size_t j = 0; j < x.size(); ++j) {
    x[j] = amplitude * std::sin(2.0 * M_PI * f0 * static_cast<double>(j) / fs + 0.4);
  }
  std::vector<double> f;
  const auto p = welch_psd(x, fs, segment, &f);
  const double df = fs / segment;
  const double expected = 0.5 * amplitude * amplitude;
  // Hann's main lobe spans +-2 bins; beyond +-4 bins its side lobes hold < 1e-3 of the power.
  EXPECT_NEAR(band_integral(f, p, f0 - 4 * df, f0 + 4 * df) / expected, 1.0, 0.01);
  EXPECT_LT(band_integral(f, p, 0.0, f0 - 10 * df) / expected, 1e-3);
  EXPECT_LT(band_integral(f, p, f0 + 10 * df, fs / 2) / expected, 1e-3);
}

TEST(Welch, CrossSpectrumOfIdenticalSignalsIsTheAutoSpectrum) {
  const auto x = white_noise(31, 8192, 1.0);
  const Spectra s = welch(x, x, 50.0, 256);
  EXPECT_EQ(s.segments, 63u);  // (8192 - 256) / 128 + 1
  for (std::size_t k = 0; k < s.pxx.size(); ++k) {
    EXPECT_NEAR(s.pxy[k].real(), s.pxx[k], 1e-12 * s.pxx[k] + 1e-300);
    EXPECT_NEAR(s.pxy[k].imag(), 0.0, 1e-12 * s.pxx[k] + 1e-300);
    EXPECT_NEAR(s.pyy[k], s.pxx[k], 1e-12 * s.pxx[k] + 1e-300);
  }
  const auto gamma2 = coherence(s);
  for (std::size_t k = 0; k < gamma2.size(); ++k) {
    if (s.pxx[k] > 0.0) {
      EXPECT_NEAR(gamma2[k], 1.0, 1e-12) << "bin " << k;
    }
  }
}

TEST(Welch, CoherenceOfIndependentNoisesIsSmall) {
  const auto x = white_noise(41, 1u << 16, 1.0);
  const auto y = white_noise(42, 1u << 16, 1.0);
  const Spectra s = welch(x, y, 100.0, 256);  // 511 segments: E[gamma^2] ~ 1/K_eff ~ 0.002
  const auto gamma2 = coherence(s);
  double mean = 0.0;
  for (double g : gamma2) mean += g;
  mean /= gamma2.size();
  EXPECT_LT(mean, 0.1);
  EXPECT_GT(mean, 0.0);
}

// y = h * x + n with h = [1, 0.5] and n independent: gamma^2(f) = |H|^2 sx^2 / (|H|^2 sx^2 +
// sn^2), |H(f)|^2 = 1.25 + cos(2 pi f / fs).
TEST(Welch, CoherenceOfFilteredNoiseMatchesTheAnalyticValue) {
  const double fs = 100.0, sigma_x = 1.0, sigma_n = 0.5;
  const std::size_t n = 1u << 18, segment = 1024;
  const auto x = white_noise(51, n, sigma_x);
  const auto noise = white_noise(52, n, sigma_n);
  std::vector<double> y(n);
  for (std::size_t j = 0; j < n; ++j) y[j] = x[j] + (j > 0 ? 0.5 * x[j - 1] : 0.0) + noise[j];
  const Spectra s = welch(x, y, fs, segment);
  const auto gamma2 = coherence(s);
  double mean_abs_error = 0.0, max_abs_error = 0.0;
  int count = 0;
  for (std::size_t k = 2; k + 1 < gamma2.size(); ++k) {
    const double h2 = 1.25 + std::cos(2.0 * M_PI * s.frequency[k] / fs);
    const double expected = h2 * sigma_x * sigma_x / (h2 * sigma_x * sigma_x + sigma_n * sigma_n);
    const double error = std::abs(gamma2[k] - expected);
    mean_abs_error += error;
    max_abs_error = std::max(max_abs_error, error);
    ++count;
  }
  mean_abs_error /= count;
  // 511 segments: per-bin sd of the estimate up to ~0.016 (gamma^2 in [0.5, 0.9]), bias ~1/K.
  // Measured: mean 0.0095, max 0.053 over 509 bins. A slip such as |Pxy| / sqrt(Pxx Pyy) (not
  // squared) would be off by ~0.1 in every bin.
  EXPECT_LT(mean_abs_error, 0.02);
  EXPECT_LT(max_abs_error, 0.07);
}

TEST(Welch, RejectsBadInput) {
  const std::vector<double> x(100, 1.0), y(99, 1.0);
  EXPECT_THROW(welch(x, y, 10.0, 64), std::invalid_argument);
  EXPECT_THROW(welch(x, x, 10.0, 128), std::invalid_argument);  // fewer samples than a segment
  EXPECT_THROW(welch(x, x, 10.0, 48), std::invalid_argument);   // not a power of two
  EXPECT_THROW(welch(x, x, 0.0, 64), std::invalid_argument);
  try {
    welch(x, x, 10.0, 128);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("100"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("128"), std::string::npos) << e.what();
  }
}

TEST(BandIntegral, SumsDensityTimesBinWidthInsideTheClosedBand) {
  const std::vector<double> f = {0.0, 0.5, 1.0, 1.5, 2.0};
  const std::vector<double> p = {1.0, 2.0, 3.0, 4.0, 5.0};
  EXPECT_DOUBLE_EQ(band_integral(f, p, 0.5, 1.5), 0.5 * (2.0 + 3.0 + 4.0));
  EXPECT_DOUBLE_EQ(band_integral(f, p, 0.6, 1.4), 0.5 * 3.0);
  EXPECT_DOUBLE_EQ(band_integral(f, p, 3.0, 4.0), 0.0);
  EXPECT_THROW(band_integral(f, std::vector<double>(4, 1.0), 0.0, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace ridesense::math
