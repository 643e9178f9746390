// comfort weighting (weighting.h): the analytic H(f) against the standard's tabulated factors, and
// the discrete implementation's measured steady-state sine response against the analytic H(f).
#include "comfort/weighting.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

namespace ridesense::comfort {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct TableRow {
  int n;           // band number: exact centre frequency 10^(n/10) Hz
  double factor;   // |H|, 4 significant figures
  double phase;    // arg H [deg], the tables' branch (NAN: not transcribed)
};

// ISO 8041-1:2017 Annex B, the design-goal weighting factors and phases at the exact one-third-
// octave centres 10^(n/10) Hz (Tables B.8 Wk, B.3 Wd, B.4 We, B.5 Wf), as transcribed, and
// checked against the printed dB column, in jmrplens/phonometry tests/reference_data/vibration.py
// (ISO8041_1_ANNEX_B_FACTORS, ISO8041_1_ANNEX_B_PHASES_DEG), found with the `search` tool. The
// nominal-frequency values of ISO 2631-1 Tables 3 and 4 (e.g. Wk 1.054 at 6.3 Hz, Wd 1.011 at
// 1 Hz) agree with these to their 3 printed figures; the ISO 2631-1 tables themselves were not
// found as text. Rows n = -3 .. 19 (0.5 - 79.4 Hz) for Wk, Wd, We; n = -10 .. -3 (0.1 - 0.5 Hz) for Wf.
const std::vector<TableRow> kWk = {
    {-3, 0.4188, 74.54}, {-2, 0.4588, 59.44}, {-1, 0.4767, 47.96}, {0, 0.4825, 40.06},
    {1, 0.4846, 35.55},  {2, 0.4935, 34.48},  {3, 0.5308, 36.45},  {4, 0.6335, 37.98},
    {5, 0.8071, 32.73},  {6, 0.9648, 20.35},  {7, 1.039, 6.309},   {8, 1.054, -6.841},
    {9, 1.037, -19.73},  {10, 0.9884, -33.3}, {11, 0.8989, -47.62}, {12, 0.7743, -61.84},
    {13, 0.6373, -75.03}, {14, 0.5103, -87.02}, {15, 0.4031, -98.35}, {16, 0.316, -109.9},
    {17, 0.2451, -122.7}, {18, 0.1857, -137.6}, {19, 0.1339, -155.2}};
const std::vector<TableRow> kWd = {
    {-3, 0.854, 62.84},   {-2, 0.9443, 44.21},  {-1, 0.9914, 27.86},  {0, 1.011, 13.09},
    {1, 1.007, -1.131},   {2, 0.9707, -15.55},  {3, 0.8913, -30.06},  {4, 0.7733, -43.71},
    {5, 0.6398, -55.44},  {6, 0.5143, -64.89},  {7, 0.4081, -72.34},  {8, 0.3226, -78.34},
    {9, 0.255, -83.39},   {10, 0.2017, -87.9},  {11, 0.1597, -92.2},  {12, 0.1266, -96.59},
    {13, 0.1004, -101.3}, {14, 0.07958, -106.8}, {15, 0.06299, -113.3}, {16, 0.04965, -121.3},
    {17, 0.03872, -131.4}, {18, 0.02946, -144.4}, {19, 0.0213, -160.6}};
const std::vector<TableRow> kWe = {
    {-3, 0.8635, 51.65},  {-2, 0.9389, 29.04},  {-1, 0.9423, 7.786},  {0, 0.8798, -11.85},
    {1, 0.7683, -29.24},  {2, 0.6372, -43.67},  {3, 0.5127, -55.05},  {4, 0.407, -63.83},
    {5, 0.3218, -70.66},  {6, 0.2543, -76.11},  {7, 0.2012, -80.61},  {8, 0.1594, -84.51},
    {9, 0.1263, -88.06},  {10, 0.1002, -91.49}, {11, 0.07954, -94.99}, {12, 0.06314, -98.77},
    {13, 0.05011, -103.1}, {14, 0.03975, -108.1}, {15, 0.03147, -114.3}, {16, 0.02481, -122.1},
    {17, 0.01935, -132.1}, {18, 0.01473, -145.0}, {19, 0.01065, -161.0}};
const std::vector<TableRow> kWf = {
    {-10, 0.6951, 68.36}, {-9, 0.9, 32.06},     {-8, 1.004, -5.596},  {-7, 0.9928, -44.61},
    {-6, 0.8501, -85.43}, {-5, 0.6149, -125.5}, {-4, 0.3884, -162.1}, {-3, 0.2225, -195.6}};

double centre(int n) { return std::pow(10.0, n / 10.0); }

// The difference of two angles [deg], wrapped to (-180, 180].
double angle_difference(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

const std::vector<std::pair<Weighting, const std::vector<TableRow>*>> kTables = {
    {Weighting::Wk, &kWk}, {Weighting::Wd, &kWd}, {Weighting::We, &kWe}, {Weighting::Wf, &kWf}};

TEST(Weighting, AnalyticMagnitudeMatchesIso8041AnnexB) {
  for (const auto& [w, table] : kTables) {
    for (const TableRow& row : *table) {
      const double f = centre(row.n);
      const double h = weighting_magnitude(w, f);
      // 4 significant figures: the rounding is at most 5e-4 relative (0.1 at the 4th figure of 1.000).
      EXPECT_NEAR(h / row.factor, 1.0, 6e-4) << weighting_name(w) << " at " << f << " Hz (n = " << row.n << ")";
    }
  }
}

TEST(Weighting, AnalyticPhaseMatchesIso8041AnnexB) {
  for (const auto& [w, table] : kTables) {
    for (const TableRow& row : *table) {
      const double f = centre(row.n);
      const double phase = std::arg(weighting_response(w, f)) * 180.0 / kPi;
      EXPECT_NEAR(angle_difference(phase, row.phase), 0.0, 0.06)
          << weighting_name(w) << " at " << f << " Hz (n = " << row.n << ")";
    }
  }
}

TEST(Weighting, KnownShapes) {
  // Wk's peak: near 1.05 between 5 and 8 Hz; the band-limiting zero at 0 Hz; Wf far above 1 Hz small.
  double peak = 0.0, f_peak = 0.0;
  for (double f = 0.5; f <= 80.0; f *= 1.001) {
    const double h = weighting_magnitude(Weighting::Wk, f);
    if (h > peak) peak = h, f_peak = f;
  }
  EXPECT_GT(peak, 1.03);
  EXPECT_LT(peak, 1.06);
  EXPECT_GT(f_peak, 5.0);
  EXPECT_LT(f_peak, 8.0);
  for (Weighting w : {Weighting::Wk, Weighting::Wd, Weighting::We, Weighting::Wf})
    EXPECT_EQ(std::abs(weighting_response(w, 0.0)), 0.0) << weighting_name(w);
  EXPECT_LT(weighting_magnitude(Weighting::Wf, 5.0), 1e-3);
  EXPECT_THROW(weighting_response(Weighting::Wk, -1.0), std::invalid_argument);
  EXPECT_THROW(weighting_response(Weighting::Wk, std::nan("")), std::invalid_argument);
}

// Fits y[i] ~ a sin(w t) + b cos(w t) + c over [i0, i1) and returns the complex gain a + j b
// relative to an input sin(w t): the output of H on sin is |H| sin(w t + arg H).
std::complex<double> fitted_gain(const std::vector<double>& y, double fs, double f, std::size_t i0, std::size_t i1) {
  double m[3][3] = {{0}}, r[3] = {0};
  for (std::size_t i = i0; i < i1; ++i) {
    const double t = double(i) / fs;
    const double b[3] = {std::sin(2 * kPi * f * t), std::cos(2 * kPi * f * t), 1.0};
    for (int p = 0; p < 3; ++p) {
      r[p] += b[p] * y[i];
      for (int q = 0; q < 3; ++q) m[p][q] += b[p] * b[q];
    }
  }
  // Gaussian elimination without pivoting (the normal matrix is diagonally dominant here).
  for (int p = 0; p < 3; ++p)
    for (int q = p + 1; q < 3; ++q) {
      const double k = m[q][p] / m[p][p];
      for (int c = p; c < 3; ++c) m[q][c] -= k * m[p][c];
      r[q] -= k * r[p];
    }
  double x[3];
  for (int p = 2; p >= 0; --p) {
    double s = r[p];
    for (int c = p + 1; c < 3; ++c) s -= m[p][c] * x[c];
    x[p] = s / m[p][p];
  }
  return {x[0], x[1]};
}

// The implementation's steady-state response to a sine at f: the gain fitted over the second half
// of a record of max(min_duration, 20 periods, 10 s), trimmed to whole periods.
std::complex<double> measured_gain(Weighting w, double f, double fs, double amplitude = 1.0) {
  const double duration = std::max({2.0 * min_duration(w), 20.0 / f, 10.0});
  const std::size_t n = std::size_t(std::ceil(duration * fs));
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = amplitude * std::sin(2 * kPi * f * double(i) / fs);
  const std::vector<double> y = apply_weighting(w, x, fs);
  const double window = std::floor(0.5 * duration * f) / f;  // whole periods
  const std::size_t i1 = n, i0 = n - std::size_t(std::llround(window * fs));
  return fitted_gain(y, fs, f, i0, i1) / amplitude;
}

TEST(Weighting, ImplementationMatchesAnalyticAtOneThirdOctaveCentres) {
  // ISO 2631-1's bands 0.5 - 80 Hz (n = -3 .. 19) for Wk, Wd, We at the project's 1 kHz; Wf's
  // 0.1 - 0.5 Hz (n = -10 .. -3), also at 1 kHz. The requirement is 1 %; the measured error is printed.
  const double fs = 1000.0;
  for (Weighting w : {Weighting::Wk, Weighting::Wd, Weighting::We, Weighting::Wf}) {
    const int n_lo = w == Weighting::Wf ? -10 : -3, n_hi = w == Weighting::Wf ? -3 : 19;
    double worst_mag = 0.0, worst_phase = 0.0;
    for (int n = n_lo; n <= n_hi; ++n) {
      const double f = centre(n);
      const std::complex<double> h = weighting_response(w, f);
      const std::complex<double> g = measured_gain(w, f, fs);
      const double mag_err = std::abs(g) / std::abs(h) - 1.0;
      const double phase_err = angle_difference(std::arg(g) * 180.0 / kPi, std::arg(h) * 180.0 / kPi);
      worst_mag = std::max(worst_mag, std::abs(mag_err));
      worst_phase = std::max(worst_phase, std::abs(phase_err));
      EXPECT_LT(std::abs(mag_err), 0.01) << weighting_name(w) << " at " << f << " Hz";
      EXPECT_LT(std::abs(phase_err), 0.5) << weighting_name(w) << " at " << f << " Hz";
    }
    std::printf("[ measured ] %s: max | |H_impl| / |H| - 1 | = %.2e, max phase error %.2e deg (fs = %g Hz)\n",
                weighting_name(w), worst_mag, worst_phase, fs);
  }
}

TEST(Weighting, ImplementationAtTheLowestAcceptedRate) {
  // At fs = min_sample_rate the 80 Hz band is still below Nyquist: the response there is exact too.
  const double fs = min_sample_rate(Weighting::Wk);
  for (double f : {0.5, 6.3, 80.0}) {
    const std::complex<double> g = measured_gain(Weighting::Wk, f, fs);
    EXPECT_NEAR(std::abs(g) / weighting_magnitude(Weighting::Wk, f), 1.0, 0.01) << f << " Hz at fs " << fs;
  }
}

TEST(Weighting, ConstantOffsetIsRemovedAndTheOperationIsLinear) {
  const double fs = 1000.0;
  const std::size_t n = 8000;
  std::vector<double> a(n), b(n), sum(n), offset(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = double(i) / fs;
    a[i] = std::sin(2 * kPi * 3.0 * t);
    b[i] = 0.5 * std::cos(2 * kPi * 11.0 * t + 0.3);
    sum[i] = 2.0 * a[i] - 3.0 * b[i];
    offset[i] = a[i] + 9.81;  // gravity on a z accelerometer
  }
  const auto wa = apply_weighting(Weighting::Wk, a, fs), wb = apply_weighting(Weighting::Wk, b, fs);
  const auto ws = apply_weighting(Weighting::Wk, sum, fs), wo = apply_weighting(Weighting::Wk, offset, fs);
  double lin = 0.0, off = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    lin = std::max(lin, std::abs(ws[i] - (2.0 * wa[i] - 3.0 * wb[i])));
    off = std::max(off, std::abs(wo[i] - wa[i]));
  }
  EXPECT_LT(lin, 1e-12);
  EXPECT_LT(off, 1e-12);
}

// Two signals through one transform pair: each output equals its own weighting's to round-off,
// also for very different amplitudes (an x and a near-zero y), and the lone path of
// apply_weightings is apply_weighting itself.
TEST(Weighting, PairEqualsTwoSingleWeightings) {
  const double fs = 1000.0;
  const std::size_t n = 5001;
  std::vector<double> a(n), b(n), tiny(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = double(i) / fs;
    a[i] = 9.81 + std::sin(2 * kPi * 1.3 * t) + 0.2 * std::sin(2 * kPi * 47.0 * t + 1.0);
    b[i] = 0.5 * std::cos(2 * kPi * 6.3 * t + 0.3) - 0.1 * t;
    tiny[i] = 1e-9 * std::sin(2 * kPi * 2.0 * t);
  }
  for (Weighting w : {Weighting::Wk, Weighting::Wd, Weighting::We}) {
    const auto pair = apply_weighting_pair(w, a, b, fs);
    const auto wa = apply_weighting(w, a, fs), wb = apply_weighting(w, b, fs);
    double da = 0.0, db = 0.0, peak = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      da = std::max(da, std::abs(pair[0][i] - wa[i]));
      db = std::max(db, std::abs(pair[1][i] - wb[i]));
      peak = std::max(peak, std::abs(wa[i]));
    }
    EXPECT_LT(da, 1e-13 * peak) << weighting_name(w);
    EXPECT_LT(db, 1e-13 * peak) << weighting_name(w);
    // A pair with a signal 1e9 times smaller: its output is exact to the larger one's round-off.
    const auto mixed = apply_weighting_pair(w, a, tiny, fs);
    const auto wt = apply_weighting(w, tiny, fs);
    double dt = 0.0, peak_t = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      dt = std::max(dt, std::abs(mixed[1][i] - wt[i]));
      peak_t = std::max(peak_t, std::abs(wt[i]));
    }
    EXPECT_LT(dt, 1e-13 * peak) << weighting_name(w);
    EXPECT_GT(peak_t, 1e3 * dt) << weighting_name(w);  // the small signal is still resolved
  }
  // Wd, Wk, Wd, Wd: the pair (0, 2), the Wk one alone, the last Wd alone.
  const auto all = apply_weightings({Weighting::Wd, Weighting::Wk, Weighting::Wd, Weighting::Wd}, {a, b, b, tiny}, fs);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(all[1], apply_weighting(Weighting::Wk, b, fs));  // alone: bit for bit
  EXPECT_EQ(all[3], apply_weighting(Weighting::Wd, tiny, fs));
  const auto p02 = apply_weighting_pair(Weighting::Wd, a, b, fs);
  EXPECT_EQ(all[0], p02[0]);
  EXPECT_EQ(all[2], p02[1]);
}

TEST(Weighting, SeveralSignalsAreCheckedInTheListsOrder) {
  const double fs = 1000.0;
  std::vector<double> ok(5000, 0.0), bad1 = ok, bad2 = ok;
  bad1[17] = std::numeric_limits<double>::quiet_NaN();
  bad2[4321] = std::numeric_limits<double>::infinity();
  for (const auto& [list, expected] : std::vector<std::pair<std::vector<std::vector<double>>, std::string>>{
           {{ok, bad1, bad2}, "apply_weighting(Wd): sample 17 is nan"},
           {{ok, ok, bad2}, "apply_weighting(Wk): sample 4321 is inf"}}) {
    try {
      apply_weightings({Weighting::Wd, Weighting::Wd, Weighting::Wk}, list, fs);
      ADD_FAILURE() << "accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), expected);
    }
  }
  EXPECT_THROW(apply_weightings({Weighting::Wd}, {ok, ok}, fs), std::invalid_argument);
  EXPECT_THROW(apply_weighting_pair(Weighting::Wd, ok, std::vector<double>(6000, 0.0), fs), std::invalid_argument);
}

TEST(Weighting, BadInputs) {
  const double fs = 1000.0;
  const std::vector<double> ok(5000, 0.0);  // exactly 5 s = 2 / 0.4 Hz: accepted
  EXPECT_NO_THROW(apply_weighting(Weighting::Wk, ok, fs));
  EXPECT_THROW(apply_weighting(Weighting::Wk, std::vector<double>(4999, 0.0), fs), std::invalid_argument);
  EXPECT_THROW(apply_weighting(Weighting::Wk, {}, fs), std::invalid_argument);
  EXPECT_THROW(apply_weighting(Weighting::Wf, ok, fs), std::invalid_argument);  // Wf needs 25 s
  EXPECT_THROW(apply_weighting(Weighting::Wk, std::vector<double>(1000, 0.0), 150.0), std::invalid_argument);
  EXPECT_THROW(apply_weighting(Weighting::Wk, ok, std::nan("")), std::invalid_argument);
  EXPECT_THROW(apply_weighting(Weighting::Wk, ok, -1000.0), std::invalid_argument);
  EXPECT_NEAR(min_sample_rate(Weighting::Wk), 179.59, 0.01);
  EXPECT_NEAR(min_duration(Weighting::Wk), 5.0, 1e-12);
  EXPECT_NEAR(min_duration(Weighting::Wf), 25.0, 1e-12);
  std::vector<double> bad = ok;
  bad[1234] = std::numeric_limits<double>::quiet_NaN();
  try {
    apply_weighting(Weighting::Wd, bad, fs);
    ADD_FAILURE() << "NaN accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("sample 1234"), std::string::npos) << e.what();
  }
  bad[1234] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(apply_weighting(Weighting::We, bad, fs), std::invalid_argument);
  try {
    apply_weighting(Weighting::Wk, std::vector<double>(4000, 0.0), fs);
    ADD_FAILURE() << "4 s accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("4 s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ridesense::comfort
