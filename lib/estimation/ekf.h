// The extended Kalman filter of the paper (section 4, eqs. 48-57; SPEC section 7).
//
// Time update every `time_step` (1 ms), forward Euler on the reduced model (eqs. 54-57):
//   z_ddot = f_mb(x);  z_dot- = z_dot + dt z_ddot;  (z, dl, zr)- = (z, dl, zr) + dt (z_dot, dl_dot, zr_dot)
//   dl_dot- = f_c(z_dot-, dl-);  zr_dot- = z_dot-(wheels)   (loaded radius as a random walk)
//   P- = A P A^T + Q,  A = df/dx exact                                  (eqs. 48-49)
// Measurement update every `update_every` time updates (250 Hz) with a MeasurementSet:
//   K = P- H^T S^-1, S = H P- H^T + R;  x = x- + K (y - h(x-))          (eqs. 50-51)
//   P = (I - K H) P- (I - K H)^T + K R K^T  (Joseph form, then symmetrised)  (eq. 52)
// Every update checks that P is finite and positive definite (Cholesky); if not the filter stops
// with a diagnostic (time, which check, smallest diagonal entry) instead of going on silently.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "estimation/measurement.h"
#include "reduced/reduced_model.h"

namespace ridesense::estimation {

using StateMat = Eigen::Matrix<double, reduced::kStateSize, reduced::kStateSize>;

/// The factors of the distinct rows of A (see propagate_covariance): z_dot rows
/// I + dt (M^-1 D + C), D the sparse force Jacobian, C the inverse-mass rates in the dl columns;
/// dl_dot rows J_c applied to the rows of z_dot- and dl-.
struct TimeUpdateFactors {
  double dt = 0;
  reduced::Mat7 inverse_mass = reduced::Mat7::Zero();
  std::vector<std::pair<int, int>> force_nonzeros;  ///< (row, column) of D's non-zeros
  Eigen::Matrix<double, 7, reduced::kStateSize> force_jacobian;
  Eigen::Matrix<double, 7, 4> inverse_mass_rate;
  Eigen::Matrix<double, 4, reduced::kStateSize> strut_rate_jacobian;  ///< J_c at x-
};

/// A P A^T from the factors of A, with the same structure as below but the z_dot rows applied
/// as I + dt (M^-1 (D X) + C X_dl): about half the work again. Equal to the dense product to
/// round-off (ekf_test).
StateMat propagate_covariance(const TimeUpdateFactors& factors, const StateMat& p);

/// A P A^T for the A of propagate(), using its structure: the position rows are [dt I, I], the
/// contact-rate rows copy the wheel rows of z_dot-, so only 11 rows of A are distinct. About a
/// third of the work of the dense product (checked against it in ekf_test).
StateMat propagate_covariance(const StateMat& a, const StateMat& p, double dt);

/// One forward-Euler time update x+ = f(x) (eqs. 54-57) and, if `jacobian`, A = df/dx.
reduced::StateVec propagate(const reduced::ReducedModel& model, const reduced::StateVec& x,
                            double dt, StateMat* jacobian = nullptr,
                            TimeUpdateFactors* factors = nullptr);

struct EkfSettings {
  double time_step = 1e-3;   ///< [s]
  int update_every = 4;      ///< time updates per measurement update
  double gravity = 9.81;     ///< [m/s^2]
  MeasurementSet measurements;
  MeasVec noise_variance;    ///< diagonal of R, one entry per measurement row
  StateMat process_noise = StateMat::Zero();     ///< Q
  reduced::StateVec initial_state = reduced::StateVec::Zero();
  StateMat initial_covariance = StateMat::Identity() * 1e-6;

  std::string validate() const;  ///< empty if valid, else a one-line reason
};

/// Result of one measurement update.
struct UpdateResult {
  bool ok = true;
  std::string error;      ///< why the filter stopped
  MeasVec innovation;     ///< y - h(x-)
  MeasVec innovation_variance;  ///< diag(S)
  double nis = 0;         ///< normalised innovation squared nu^T S^-1 nu
};

class Ekf {
 public:
  Ekf(const reduced::ReducedModel& model, EkfSettings settings);

  /// One time update (1 ms). Returns false (and sets error()) if the state is not finite.
  bool predict();
  /// One measurement update with the measured vector y (same rows as the set).
  UpdateResult update(const MeasVec& y);

  const reduced::StateVec& state() const { return x_; }
  const StateMat& covariance() const { return p_; }
  double time() const { return time_; }
  const std::string& error() const { return error_; }
  const EkfSettings& settings() const { return s_; }

 private:
  const reduced::ReducedModel& model_;
  EkfSettings s_;
  reduced::StateVec x_;
  StateMat p_;
  double time_ = 0;
  std::string error_;
};

}  // namespace ridesense::estimation
