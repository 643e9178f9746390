// Filter consistency of estimate files: the normalised innovation squared (NIS) and, where the
// file has it, the normalised estimation error squared (NEES) against their chi-square
// distributions (Bar-Shalom, Li, Kirubarajan, "Estimation with Applications to Tracking and
// Navigation", 2001, section 5.4). Used by `evaluate report` for its consistency table
// (docs/evaluate.md, "Consistency").
//
// Per run, over its K measurement updates k (the rows of /innovation/nis of a full estimate file,
// pipeline::write_estimate_file):
//   NIS_k  = nu_k^T S_k^-1 nu_k, m measurement rows (the column count of /innovation/innovation),
//            E[NIS_k] = m for a consistent filter;
//   NIS_s,k = the same over the physical sensors' rows alone (accelerometer, gyroscope, strut
//            lengths: /innovation/nis_sensors, its attribute rows = m_s), nu_s^T S_ss^-1 nu_s with
//            S_ss their block of S, E = m_s. The pseudo-measurements (z_CG, constraint and
//            contact-height dummies, eqs. 58-62) have an R that is a weight, not a noise
//            variance: on the paper's runs their rows' nu^2 / S is 0.02-0.2 (estimator 1), so
//            the NIS over all m rows sits far below m even where the sensors' rows are
//            consistent (docs/estimator.md, "Consistency");
//   NEES_k = e_k^T P_k^-1 e_k of the 30-state error after the update (/innovation/nees, written
//            only when the truth is known), E[NEES_k] = 30.
// If the filter is consistent and the K terms are independent, K * mean is chi-square with K d
// degrees of freedom (d = m or 30), so the two-sided 95 % band of a run's mean is
//   [chi2_{0.025}(K d) / K, chi2_{0.975}(K d) / K].
// The band narrows as 1/sqrt(K d); for a run of 2000 updates it is within about +-1 % of d, so it
// tests far more than the coarser target of the issue (mean within [0.5 d, 2 d]), which is
// reported beside it.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace ridesense::pipeline {

/// The regularised lower incomplete gamma function P(a, x) = gamma(a, x) / Gamma(a), a > 0,
/// x >= 0 (series for x < a + 1, Lentz continued fraction of Q = 1 - P otherwise; relative
/// accuracy about 1e-14 for a up to 1e6). Throws std::invalid_argument outside the domain;
/// InternalError if the series or the fraction did not converge (max_terms is too small).
double regularized_gamma_p(double a, double x);

/// The p-quantile of the chi-square distribution with `dof` degrees of freedom (dof > 0, any
/// real; 0 < p < 1): the x with P(dof / 2, x / 2) = p, by Newton's method from the
/// Wilson-Hilferty approximation, kept inside a bisection bracket. Relative accuracy 1e-12.
/// Throws std::invalid_argument outside the domain; InternalError if Newton's method with its
/// bisection bracket did not converge in 200 steps.
double chi_square_quantile(double p, double dof);

/// The mean of one normalised squared error (NIS or NEES) over a run, against its expectation.
struct NormalisedErrorMean {
  std::size_t updates = 0;  ///< K
  double expected = 0;      ///< d = E[one term]: m for NIS, 30 for NEES
  double mean = 0;          ///< (1/K) sum_k term_k
  double ratio() const { return mean / expected; }
  /// The chi-square 95 % band of the mean, [chi2_{0.025}(K d) / K, chi2_{0.975}(K d) / K].
  double band_low() const;
  double band_high() const;
  bool in_chi_square_band() const;
  /// The target: d / 2 <= mean <= 2 d.
  bool within_factor_two() const;
};

/// The consistency statistics of one full estimate file.
struct RunConsistency {
  NormalisedErrorMean nis;
  std::optional<NormalisedErrorMean> sensor_nis;  ///< only if the file has /innovation/nis_sensors
  std::optional<NormalisedErrorMean> nees;  ///< only if the file has /innovation/nees
};

/// NEES of the 30-state error: its expected value.
inline constexpr double kNeesExpected = 30.0;

/// Reads /innovation/nis [K, 1], the column count of /innovation/innovation (m) and, if present,
/// /innovation/nis_sensors [K, 1] (attribute rows) and /innovation/nees [K, 1] of an estimate file; nothing else (the states are not read).
/// std::nullopt for a file without /innovation (written with --states-only) or with K = 0.
/// Throws io::Hdf5Error for an unreadable file or a wrong shape, naming the file.
std::optional<RunConsistency> read_run_consistency(const std::string& estimate_path);

/// One run of a consistency table: its estimator, its group and its statistics.
struct ConsistencyRun {
  std::string id, estimator, group;
  RunConsistency stats;
};

/// The runs of one (estimator, group) for one statistic.
struct ConsistencySummary {
  std::size_t runs = 0;                ///< runs with this statistic (0: none, "n/a")
  double expected = 0;                 ///< d if every run has the same, else NaN
  double fraction_within_factor_two = 0;  ///< of runs with d/2 <= mean <= 2 d
  double fraction_in_chi_square_band = 0; ///< of runs inside their chi-square 95 % band
  double ratio_median = 0, ratio_max = 0;  ///< of mean / d over the runs
  double band_low_min = 0, band_high_max = 0;  ///< the widest band of mean / d among the runs
};

struct ConsistencyRow {
  std::string estimator, group;
  std::size_t runs = 0;
  ConsistencySummary nis, nees;  ///< nees.runs == 0 where no file of the group has NEES
  ConsistencySummary sensor_nis; ///< sensor_nis.runs == 0 where no file has /innovation/nis_sensors
};

/// Rows per (estimator, group), estimators and groups in order of first appearance, then one
/// row per estimator with group "all".
std::vector<ConsistencyRow> summarise_consistency(const std::vector<ConsistencyRun>& runs);

/// The median of `values` (non-empty; the mean of the two middle values for an even count).
double median(std::vector<double> values);

}  // namespace ridesense::pipeline
