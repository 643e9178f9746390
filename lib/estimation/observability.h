// Observability rank of the linearised estimator (paper section 4.2, eq. 60, Tables 8-9;
// SPEC section 7). Method, proofs and tolerance study: docs/observability.md.
//
// The paper's matrix is O = [H; H A; ...; H A^(n-1)] (eq. 60, n = 30) with A the exact Jacobian
// of the 1 ms forward-Euler time update and H that of the measurement function. Raw powers of
// A = I + dt F make the block rows of O nearly identical (in the 22 integrated states they
// differ by O(dt); only the 8 replaced rates, dl_dot and zr_dot of eqs. 55 and 57, give F entries
// of order 1/dt), so a plain SVD of the stacked O with a default threshold does not measure
// observability. What is computed instead, with the same rank in exact arithmetic:
//
//   1. State scaling: D = diag(scale) of typical magnitudes of the states (physical_state_scale),
//      F_s = D^-1 F D, H_s = H D; every row of H_s is then normalised to unit length
//      (a change of measurement units). Ranks are invariant under both.
//   2. The per-unit-time generator F = (A - I) / dt in place of A: for every k the row spaces
//      satisfy span{H, H A, ..., H A^k} = span{H, H F, ..., H F^k}, since
//      H A^k = sum_j C(k, j) dt^j H F^j (binomial, A and I commute): a block lower-triangular
//      change of basis with unit diagonal blocks.
//   3. An orthogonal staircase (Kalman decomposition, Van Dooren 1981 / Paige 1981): with V an
//      orthonormal basis of the directions found so far and N the block found last,
//        C = (F_s / ||F_s||_2)^T N,  C <- (I - V V^T) C  (twice, for orthogonality),
//      the left singular vectors of C with singular value > tolerance are the new block
//      (re-orthogonalised against V). Step 0 uses H_s^T with the singular values relative to
//      the largest. It stops when a step finds nothing new or V spans R^n; V then spans the
//      row space of O. The rank is the number of columns of V. A direction is counted when its
//      coupling is more than `tolerance` relative to ||F_s||_2 (or to ||H_s||_2 at step 0):
//      zeroing a smaller coupling is a perturbation of F_s (H_s) of at most that relative size,
//      so the rank is that of the nearest system the staircase can see (Paige 1981).
//
// The tolerance floor is set by the rounding of A itself: F = (A - I)/dt loses about
// eps / (dt ||F||) relative, ~1e-15 here, so tolerances below ~1e-13 count noise.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "estimation/ekf.h"
#include "estimation/measurement.h"
#include "math/types.h"
#include "reduced/reduced_model.h"

namespace ridesense::estimation {

/// Default relative tolerance of the staircase. At the reduced model's exact static equilibrium
/// every one of the ten measurement sets has the same rank for all tolerances from 1e-8 to 1e-6
/// (outside that band ranks change); 1e-7 is the middle of that plateau. It is also above the
/// couplings of ~1e-8 that the reference simulator's slow drift (rates ~1e-9 m/s) creates before
/// the obstacle, which at 1e-8 would make the rank at rest wander (docs/observability.md).
inline constexpr double kObservabilityTolerance = 1e-7;

/// Typical magnitudes of the 30 states (eq. 53) used as the scaling D: 0.1 m/s or rad/s for the
/// rates (z_dot, dl_dot, zr_dot), 0.01 m or rad for the coordinates (z, dl, zr).
reduced::StateVec physical_state_scale();

/// Outcome of one staircase.
struct ObservabilityAnalysis {
  int rank = 0;
  /// Relative magnitude of every counted direction, in the order found (step 0: singular values
  /// of H_s over the largest; later steps: singular values of the projected C, see above).
  std::vector<double> pivots;
  /// Directions added by H, H F, H F^2, ... (the staircase widths; they sum to rank).
  std::vector<int> step_sizes;
  /// Largest relative magnitude that fell below the tolerance (0 if none): the distance of the
  /// decision from the threshold on the rejected side.
  double largest_rejected = 0;
  /// Orthonormal basis (n x rank) of the observable subspace in scaled coordinates
  /// x_s = D^-1 x; its orthogonal complement holds the unobservable directions.
  Eigen::MatrixXd basis;
};

/// The scaled, normalised generator F_s / ||F_s||_2 of one linearisation, prepared once and
/// analysed with many measurement Jacobians and tolerances (the dataset run: 8 sets x 4
/// tolerances per state). Sizes are any n (the estimator: 30).
class ScaledGenerator {
 public:
  /// From a discrete A (n x n) with time step dt [s] > 0: F = (A - I) / dt.
  static ScaledGenerator from_discrete(const Eigen::MatrixXd& a, double dt,
                                       const Eigen::VectorXd& scale);
  /// From a continuous generator F (n x n) [1/s].
  static ScaledGenerator from_generator(const Eigen::MatrixXd& f, const Eigen::VectorXd& scale);

  /// The staircase with H (m x n, in the original state units). 0 < tolerance < 1.
  ObservabilityAnalysis analyse(const Eigen::MatrixXd& h, double tolerance) const;
  /// The same for several tolerances (results in their order), sharing every step on which
  /// they decide alike: about the cost of one staircase when the ranks agree.
  std::vector<ObservabilityAnalysis> analyse(const Eigen::MatrixXd& h,
                                             const std::vector<double>& tolerances) const;

  int size() const { return static_cast<int>(normalised_.rows()); }
  double norm() const { return norm_; }  ///< ||F_s||_2 [1/s]

 private:
  ScaledGenerator(Eigen::MatrixXd normalised, Eigen::VectorXd scale, double norm)
      : normalised_(std::move(normalised)), scale_(std::move(scale)), norm_(norm) {}
  Eigen::MatrixXd normalised_;  ///< F_s / ||F_s||_2 (zero if F = 0)
  Eigen::VectorXd scale_;
  double norm_ = 0;
};

/// The staircase for a continuous-time pair (F, H) of any size n: F n x n [1/s], H m x n,
/// scale n (> 0, finite), 0 < tolerance < 1. Sizes that do not match are a caller's bug
/// (InternalError); a scale or tolerance out of range, or a non-finite entry (they come from
/// data and flags), is std::invalid_argument.
ObservabilityAnalysis analyse_observability_generator(const Eigen::MatrixXd& f,
                                                      const Eigen::MatrixXd& h,
                                                      const Eigen::VectorXd& scale,
                                                      double tolerance);

/// The same for a discrete pair (A, H) of any size with time step dt [s] > 0 (InternalError
/// otherwise): F = (A - I) / dt.
ObservabilityAnalysis analyse_observability(const Eigen::MatrixXd& a, const Eigen::MatrixXd& h,
                                            double dt, const Eigen::VectorXd& scale,
                                            double tolerance);

/// Rank of O (eq. 60) of the estimator's (A, H): A the 30 x 30 Jacobian of propagate() with time
/// step dt [s], H the m x 30 Jacobian of measure(), scale the 30 typical state magnitudes. If
/// `singular_values`, it receives ObservabilityAnalysis::pivots (one per counted direction).
int observability_rank(const StateMat& a, const MeasJac& h, double dt,
                       const Eigen::Matrix<double, reduced::kStateSize, 1>& scale,
                       double tolerance, std::vector<double>* singular_values = nullptr);

/// Cross-check (not the default): SVD of the stacked, scaled O_s = [B_0; ...; B_(n-1)],
/// B_0 = H_s (unit rows), B_k = B_(k-1) F_s / ||B_(k-1) F_s||_F; rank = number of singular
/// values > tolerance times the largest. Agrees with the staircase when no mode dominates the
/// powers; the fast modes do dominate F_s^k for large k, which is why the staircase is the default.
int stacked_observability_rank(const Eigen::MatrixXd& a, const Eigen::MatrixXd& h, double dt,
                               const Eigen::VectorXd& scale, double tolerance,
                               std::vector<double>* singular_values = nullptr);

/// What not to do, kept to show it: the rank of the raw, unscaled [H; H A; ...; H A^(n-1)] by
/// SVD with MATLAB's default threshold max(size(O)) eps sigma_max (presumably how eq. 60 was
/// evaluated in the paper).
int naive_observability_rank(const Eigen::MatrixXd& a, const Eigen::MatrixXd& h);

/// Settings of a rank evaluation at a state of the estimator.
struct ObservabilitySettings {
  double time_step = 1e-3;  ///< dt of the time update [s]
  double gravity = kStandardGravity;  ///< [m/s^2]
  reduced::StateVec scale = physical_state_scale();
  double tolerance = kObservabilityTolerance;
  std::string validate() const;  ///< empty if valid, else a one-line reason
};

/// A = d propagate / dx and H = d measure / dx at x, then the staircase.
ObservabilityAnalysis analyse_observability_at(const reduced::ReducedModel& model,
                                               const MeasurementSet& set,
                                               const reduced::StateVec& x,
                                               const ObservabilitySettings& settings);

}  // namespace ridesense::estimation
