// Discrete Fourier transform and Welch spectral estimates (docs/roads_math.md, part 1).
//
// Conventions, used by every spectrum of the project (ISO 8608 road spectra, road-reconstruction
// metrics):
// - Forward transform X_k = sum_j x_j exp(-2 pi i j k / N); the inverse is UNNORMALISED,
//   x_j = sum_k X_k exp(+2 pi i j k / N) (no 1/N), so inverse(forward(x)) = N x.
// - Densities are ONE-SIDED and CYCLIC: bins f_k = k fs / N for k = 0..N/2 in cycles per unit of
//   the sample rate fs, density in unit^2 per (cycle per unit), so that
//   sum_k p_k df = variance of the signal (Parseval), df = fs / N.
//   A time signal sampled at fs [Hz] gives unit^2/Hz; a road profile [m] sampled at 1/dx samples
//   per metre gives m^2/(cycles/m) = m^3, the unit of ISO 8608's Gd(n).
//   White noise of variance s^2 has the flat density 2 s^2 / fs.
// - Welch's method (Welch 1967, IEEE Trans. Audio Electroacoust. 15(2) 70-73): Hann window
//   w_j = 0.5 (1 - cos(2 pi j / N)) (periodic form, j = 0..N-1), segments of N samples (a power of
//   two) at 50 % overlap, each segment's mean removed before windowing; per segment
//   P_k = c |X_k|^2 / (fs sum_j w_j^2), c = 2 for 0 < k < N/2 and c = 1 at k = 0 and k = N/2;
//   the segment estimates are averaged. Samples after the last whole segment are not used.
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

namespace ridesense::math {

/// In-place iterative radix-2 FFT of `a` (size a power of two >= 1, else std::invalid_argument
/// naming the size). `inverse` = false: the forward transform above; true: the unnormalised
/// inverse. Twiddle factors are computed directly with std::cos/std::sin per index (no
/// recurrence), so results are deterministic and accurate to a few ulp times log2 N.
void fft(std::vector<std::complex<double>>& a, bool inverse);

/// The same transform with its butterflies on std::complex (operator*, with its NaN branch), as
/// fft was written before it worked on the interleaved doubles: the reference that fft equals bit
/// for bit (spectral_test) and the "before" of bench_comfort. About 3 times slower; use fft.
void fft_complex_arithmetic(std::vector<std::complex<double>>& a, bool inverse);

/// Welch auto- and cross-spectra of two signals on a common grid.
struct Spectra {
  std::vector<double> frequency;          ///< f_k = k fs / segment, k = 0..segment/2 [cycles/unit]
  std::vector<double> pxx, pyy;           ///< one-sided densities of x and y [unit^2/(cycle/unit)]
  std::vector<std::complex<double>> pxy;  ///< one-sided cross density conj(X_k) Y_k (same scale)
  std::size_t segments = 0;               ///< number of averaged segments
};

/// Welch estimates of x and y (equal lengths >= `segment`; `segment` a power of two >= 2;
/// `sample_rate` > 0 and finite; std::invalid_argument naming the numbers otherwise). Segments
/// start at multiples of segment/2.
Spectra welch(const std::vector<double>& x, const std::vector<double>& y, double sample_rate,
              std::size_t segment);

/// Welch one-sided density of x alone (welch(x, x, ...).pxx); the bin frequencies are written to
/// `*frequency` when it is not null.
std::vector<double> welch_psd(const std::vector<double>& x, double sample_rate,
                              std::size_t segment, std::vector<double>* frequency);

/// Magnitude-squared coherence |Pxy|^2 / (Pxx Pyy) per bin, in [0, 1]; 0 where Pxx or Pyy is 0.
/// (With K averaged segments of independent signals its expectation is about 1/K, not 0.)
std::vector<double> coherence(const Spectra& s);

/// sum of density_k * df over the bins with f_lo <= frequency_k <= f_hi, df = frequency[1] -
/// frequency[0] (uniform bins; sizes must match and be >= 2, else std::invalid_argument). With the
/// one-sided convention this is the variance in that band; over all bins, the whole variance.
double band_integral(const std::vector<double>& frequency, const std::vector<double>& density,
                     double f_lo, double f_hi);

}  // namespace ridesense::math
