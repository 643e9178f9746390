// ISO 2631-1:1997 frequency weightings (issue 15 item 1): the analytic transfer functions of
// Annex A (the same as ISO 8041-1 Table 3 and its Formulae) and their application to a sampled
// acceleration. No I/O.
//
// Units: the input is an acceleration [m/s^2] (translational, Wk, Wd, Wf) or an angular
// acceleration [rad/s^2] (rotational, We); the weighted output has the input's unit. Frames are the
// caller's: ISO 2631-1's basicentric seat axes are taken as the chassis frame B of seat_motion.h
// (x forward, y left, z up), so Wd goes on x and y, Wk on z and We on r_x, r_y, r_z.
//
// Transfer function, s = j 2 pi f, omega_i = 2 pi f_i (ISO 2631-1 Annex A; ISO 8041-1):
//   band-limiting high-pass  H_h(s) = s^2 / (s^2 + omega1 s / Q1 + omega1^2)
//   band-limiting low-pass   H_l(s) = omega2^2 / (s^2 + omega2 s / Q2 + omega2^2)
//   a-v transition           H_t(s) = (1 + s/omega3) / (1 + s/(omega4 Q4) + s^2/omega4^2)
//   upward step              H_s(s) = (1 + s/(omega5 Q5) + s^2/omega5^2)
//                                     / (1 + s/(omega6 Q6) + s^2/omega6^2) * (f5/f6)^2
//   H(s) = H_h H_l H_t H_s  (gain K = 1 for all four weightings here)
// with Q1 = Q2 = 1/sqrt(2) (2nd-order Butterworth) and, from ISO 8041-1 Table 3 (quoted in the
// Larson Davis HVM200 manual, Table 3.1, "source: ISO 8041") [Hz]:
//   Wk  f1 0.4   f2 100   f3 12.5  f4 12.5  Q4 0.63  f5 2.37    Q5 0.91  f6 3.35  Q6 0.91
//   Wd  f1 0.4   f2 100   f3 2.0   f4 2.0   Q4 0.63  (no upward step)
//   We  f1 0.4   f2 100   f3 1.0   f4 1.0   Q4 0.63  (no upward step)
//   Wf  f1 0.08  f2 0.63  f3 inf   f4 0.25  Q4 0.86  f5 0.0625  Q5 0.80  f6 0.10  Q6 0.80
// An absent stage (f = infinity) is a factor 1. The upward step's (f5/f6)^2 makes its gain
// (f5/f6)^2 at 0 Hz and 1 at high frequency: Wk is about 0.48 at 1 Hz and 1.05 at 6.3 Hz.
//
// Discretisation (apply_weighting; apply_weighting_pair for two signals at once): in the frequency domain. The signal, its mean removed, is
// zero-padded to a power of two N >= 2 n, transformed (math/spectral.h's radix-2 FFT), each bin k (f_k = k fs/N,
// 0 <= f_k <= fs/2) is multiplied by the analytic H(j 2 pi f_k) (its conjugate on the mirrored
// bin), and transformed back; the first n samples are the weighted signal. Why this and not a
// bilinear IIR: the magnitude and phase equal the analytic ones at every bin up to fs/2 by
// construction (no frequency warping, whose correction by pre-warping holds at one frequency per
// section only, and no coefficient sensitivity of the 0.08-0.4 Hz poles at fs = 1 kHz); the price
// is that the whole record is needed at once (offline metrics, which is what section 6 asks for)
// and O(N log N) time and 16 N bytes of memory. The zero padding of at least n samples makes
// the circular convolution linear up to the part of the (infinite) impulse response beyond n
// samples, below 2e-4 of its peak for n >= min_duration (the slowest pole decays with rate
// omega1 / (2 Q1) = 1.78 1/s for f1 = 0.4 Hz, e^-8.9 after 5 s). Removing the mean changes no
// frequency above 0 Hz, where H = 0 anyway, and avoids the start transient a step from the zero
// padding to a gravity offset would cause. Measured accuracy (weighting_test, fs = 1 kHz):
// steady-state sine amplitude ratio against |H| within 1e-5 relative, phase within 1e-3 deg, at
// the 1/3-octave centres 0.5-80 Hz (Wf: 0.1-0.5 Hz); see docs/comfort.md.
#pragma once

#include <array>
#include <complex>
#include <vector>

namespace ridesense::comfort {

/// The ISO 2631-1 weightings implemented.
enum class Weighting {
  Wk,  ///< vertical (z) on the seat surface, comfort and health
  Wd,  ///< horizontal (x, y) on the seat surface
  We,  ///< rotational (r_x, r_y, r_z) on the seat surface [input rad/s^2]
  Wf,  ///< motion sickness, vertical, 0.1-0.5 Hz
};

/// "Wk", "Wd", "We" or "Wf".
const char* weighting_name(Weighting w);

/// The constants of a weighting [Hz, -]; an absent stage has f = +infinity (and Q = 1).
struct WeightingParameters {
  double f1, q1;  ///< band-limiting high-pass
  double f2, q2;  ///< band-limiting low-pass
  double f3, f4, q4;  ///< acceleration-velocity transition
  double f5, q5, f6, q6;  ///< upward step
};

/// The table above (ISO 8041-1 Table 3, the values of ISO 2631-1 Annex A).
WeightingParameters weighting_parameters(Weighting w);

/// H(j 2 pi f), the analytic complex response at f >= 0 [Hz] (dimensionless).
std::complex<double> weighting_response(Weighting w, double frequency_hz);

/// |H(j 2 pi f)|.
double weighting_magnitude(Weighting w, double frequency_hz);

/// The upper end of the weighting's evaluation range [Hz]: 80 Hz (the 1/3-octave bands 0.5-80 Hz
/// of ISO 2631-1 Table 3/4) for Wk, Wd, We; 0.5 Hz (0.1-0.5 Hz, section 9) for Wf.
double evaluation_upper_frequency(Weighting w);

/// The shortest record apply_weighting accepts [s]: two periods of f1, 2 / f1 (5 s for Wk, Wd,
/// We; 25 s for Wf). Below it the band-limiting high-pass has not settled (its transient decays
/// as exp(-1.78 t) for f1 = 0.4 Hz) and the lowest band's component is not resolved; it also
/// bounds the FFT's wrap-around error (see above).
double min_duration(Weighting w);

/// The lowest sample rate apply_weighting accepts [Hz]: twice the upper edge of the highest
/// 1/3-octave band evaluated, 2 * f_max * 2^(1/6) (179.6 Hz for Wk, Wd, We; 1.12 Hz for Wf), so that
/// the whole 80 Hz band (edges 71.3-89.8 Hz) lies below the Nyquist frequency. A signal sampled
/// slower has lost, or aliased, content that the weighting must see.
double min_sample_rate(Weighting w);

/// The weighted signal a_w(t), same length and unit as `signal`, sampled at `sample_rate` [Hz].
/// Throws std::invalid_argument (one line naming the value) if sample_rate is not finite or below
/// min_sample_rate, if the record is shorter than min_duration, or if a sample is not finite.
std::vector<double> apply_weighting(Weighting w, const std::vector<double>& signal, double sample_rate);

/// apply_weighting's checks of one signal alone, with its messages (no transform): lets a caller
/// that weights several signals together refuse a bad one in its own order.
void check_weighting_input(Weighting w, const std::vector<double>& signal, double sample_rate);

/// Two signals of equal length weighted by one transform pair: the FFT of a + i b, each bin times
/// H (its conjugate on the mirrored bin, the real part of H on bins 0 and N/2), back; the real
/// part is a's weighted signal, the imaginary part b's. H is Hermitian, so the filter is real and
/// the two do not mix: each output equals apply_weighting's to round-off (a few ulp of the larger
/// signal's amplitude, weighting_test: PairEqualsTwoSingleWeightings), for half the transforms.
/// Throws as apply_weighting for a (first) or b, and for unequal lengths.
std::array<std::vector<double>, 2> apply_weighting_pair(Weighting w, const std::vector<double>& a,
                                                        const std::vector<double>& b, double sample_rate);

/// signals[i] weighted by weightings[i] (equal counts), all at `sample_rate`: each signal checked
/// first, in the list's order (apply_weighting's message for the first bad one), then the signals
/// of one weighting and length weighted two at a time (apply_weighting_pair, in the list's order;
/// a last one alone by apply_weighting; a signal equal to its mean everywhere gets zeros, exactly
/// apply_weighting's). Returns the weighted signals in the list's order.
std::vector<std::vector<double>> apply_weightings(const std::vector<Weighting>& weightings,
                                                 const std::vector<std::vector<double>>& signals, double sample_rate);

}  // namespace ridesense::comfort
