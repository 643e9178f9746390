// The extended Kalman filter of the paper (section 4, eqs. 48-57; SPEC section 7).
//
// Time update every `time_step` (1 ms), forward Euler on the reduced model (eqs. 54-57):
//   z_ddot = f_mb(x);  z_dot- = z_dot + dt z_ddot;  (z, dl, zr)- = (z, dl, zr) + dt (z_dot, dl_dot, zr_dot)
//   dl_dot- = f_c(z_dot-, dl-);  zr_dot- = z_dot-(wheels)   (loaded radius as a random walk)
//   P- = A P A^T + Q,  A = df/dx exact                                  (eqs. 48-49)
// Measurement update every `update_every` time updates (250 Hz) with a MeasurementSet:
//   K = P- H^T S^-1, S = H P- H^T + R;  x = x- + K (y - h(x-))          (eqs. 50-51)
//   P = (I - K H) P- (I - K H)^T + K R K^T  (Joseph form)               (eq. 52)
// P stays exactly symmetric: both covariance updates form its lower triangle and mirror it.
// Every update checks that P is finite and positive definite (Cholesky); if not the filter stops
// with a diagnostic (time, which check, smallest diagonal entry) instead of going on silently.
//
// Two named variants (FilterVariant, docs/estimator.md): "paper", the equations above as
// published, and "ridesense" (the default), which departs from them in three places: f_c is the
// time derivative of the constraint f* (eq. 61) instead of eqs. 43-47 (with f*'s gradient frozen
// far outside the box it was fitted over), the contact-height dummies
// are down-weighted while they disagree with the estimate by more than a flat road allows, and the
// road under an airborne tyre is held instead of following the wheel (eq. 57).
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "estimation/measurement.h"
#include "estimation/sparse_rows.h"
#include "math/types.h"
#include "reduced/reduced_model.h"

namespace ridesense::estimation {

using StateMat = Eigen::Matrix<double, reduced::kStateSize, reduced::kStateSize>;

/// The factors of the distinct rows of A (see propagate_covariance), filled by propagate():
/// z_dot rows I + dt (M^-1 D + C), D = dQ/dx the sparse force Jacobian (7 x 30, about 48
/// non-zeros), M^-1 the 7 x 7 inverse mass, C the 7 x 4 inverse-mass rates in the dl columns;
/// dl_dot rows J_c = d f_c / d x- applied to the rows of the intermediate state x- (z_dot-,
/// dl-). Dense factors in `dynamics` and `strut`, the non-zeros of the sparse ones (D, C, J_c)
/// in the lists (M^-1 is dense). Reusing one object across steps allocates and zeroes nothing.
struct TimeUpdateFactors {
  double dt = 0;                        ///< [s]
  /// Per corner: the tyre's force was zero at x, and the variant holds the road under it, so the
  /// zr_dot row of A is zero (instead of a copy of the wheel's row).
  std::array<bool, 4> road_held{};
  reduced::ModelDerivatives dynamics;   ///< f_mb at x: inverse_mass, force_jacobian, inverse_mass_rate
  reduced::ModelDerivatives strut;      ///< f_c at x-: dl_dot_jacobian (J_c, 4 x 30)
  SparseRows<7, reduced::kStateSize> force;     ///< non-zeros of D
  SparseRows<7, 4> inverse_mass_rate;            ///< of C (column i: strut length dl_i)
  SparseRows<4, reduced::kStateSize> strut_rate;  ///< of J_c
};

/// P <- A P A^T (+ Q if given; eq. 49) from the factors of A, P and Q symmetric (30 x 30). The
/// structure of A: its 15 position rows are [dt I, I], its four zr_dot rows repeat the wheel rows
/// of z_dot-, so only the 11 rows B (z_dot, dl_dot) are distinct; B is applied through its
/// sparse factors to the columns of P (P B^T = (B P)^T) and then of (P B^T)^T. The lower
/// triangle is mirrored onto the upper one: the result is exactly symmetric. Equal to the dense
/// product to round-off (ekf_test, covariance_update_test). About 6k multiply-adds (140 per
/// column of P and of (P B^T)^T) instead of 54k for the dense product.
void propagate_covariance(const TimeUpdateFactors& factors, StateMat* p, const StateMat* q = nullptr);
/// The same, A P A^T returned.
StateMat propagate_covariance(const TimeUpdateFactors& factors, const StateMat& p);

/// Departures from the paper's time and measurement updates. The defaults are the paper's filter
/// (eqs. 48-62), bit for bit; filter_variant("ridesense") is the default estimator.
struct FilterVariant {
  /// f_c of the time update (eq. 55): eqs. 43-47 (constant levers a_i, b_i), or d f*_i / dt =
  /// grad f*_i(z) . z_dot (eq. 61 differentiated), so the prediction stays on the constraint the
  /// h^c rows enforce with their small R.
  reduced::StrutKinematics strut_kinematics = reduced::StrutKinematics::kMotionRatio;
  /// Flat-road test of the contact-height dummies z_r,i = 0 (eq. 62) [m]: while the innovation
  /// |nu| = |z_r,i| exceeds zr_gate, the row's R is multiplied by (|nu| / zr_gate)^2, so the
  /// dummy's pull K nu falls as 1 / |nu| over an obstacle instead of growing with it (a
  /// redescending weight); 0 = off.
  double zr_gate = 0.0;
  /// Tyre contact loss: while a tyre's estimated force F_z (eq. 6) is zero, zr_dot_i- = 0 instead
  /// of eq. 57 (the road does not follow an airborne wheel); the zr_dot_i row of A is zero, so its
  /// variance is Q's alone and the road's stays bounded while the tyre cannot see it.
  bool hold_airborne_road = false;
  /// f* is continued linearly beyond gradient_extent times the box it was fitted over
  /// (ReducedModel::continued_constraint: its gradient frozen at the box's face), in f_c
  /// (kConstraintGradient) and in the constraint rows h^c alike, so a state far outside the fit
  /// follows one linear continuation of f*, not the quadratic's; 0 = the fitted quadratic.
  double gradient_extent = 0.0;
  /// Divergence recovery: when a time or measurement update fails (a non-finite state, S or P
  /// not positive definite), run_filter restarts the filter at that time from the initial state
  /// and covariance (EkfSettings, as at t = 0) instead of stopping the run, and records the
  /// restart (FilterOutput::restart_time, restart_error); false = the run stops there.
  bool restart_on_failure = false;

  /// Every field equal (the one list of the fields to compare).
  bool operator==(const FilterVariant& o) const {
    return strut_kinematics == o.strut_kinematics && zr_gate == o.zr_gate &&
           hold_airborne_road == o.hold_airborne_road && gradient_extent == o.gradient_extent &&
           restart_on_failure == o.restart_on_failure;
  }
  bool is_paper() const { return *this == FilterVariant{}; }
};

/// The named variants: "paper" (eqs. 48-62 as published) and "ridesense" (constraint-gradient
/// f_c with its gradient frozen beyond 2.5 x the fit box, zr_gate 0.02 m, airborne road held,
/// restart on failure).
/// Throws std::invalid_argument for another name.
FilterVariant filter_variant(const std::string& name);
/// The names filter_variant() takes, in the order above.
const std::vector<std::string>& filter_variant_names();
/// The variant's name, or "" if it is none of the named ones.
std::string filter_variant_name(const FilterVariant& variant);

/// One forward-Euler time update x+ = f(x) (eqs. 54-57), dt [s]; if `jacobian`, A = df/dx
/// (30 x 30, dense); if `factors`, the factors of A's distinct rows (propagate_covariance).
/// `variant` changes f (its strut kinematics and airborne road; the default is eqs. 54-57).
reduced::StateVec propagate(const reduced::ReducedModel& model, const reduced::StateVec& x,
                            double dt, StateMat* jacobian = nullptr,
                            TimeUpdateFactors* factors = nullptr,
                            const FilterVariant& variant = FilterVariant{});

struct EkfSettings {
  double time_step = 1e-3;   ///< [s]
  int update_every = 4;      ///< time updates per measurement update
  double gravity = kStandardGravity;  ///< [m/s^2] (the vehicle's: ReferenceFile::gravity)
  MeasurementSet measurements;  ///< 1 to kMaxMeasurementRows rows
  MeasVec noise_variance;    ///< diagonal of R, one entry per measurement row
  StateMat process_noise = StateMat::Zero();     ///< Q (the filter uses (Q + Q^T) / 2)
  FilterVariant variant;     ///< the paper's filter unless set
  reduced::StateVec initial_state = reduced::StateVec::Zero();
  StateMat initial_covariance = StateMat::Identity() * 1e-6;  ///< P0 (used as (P0 + P0^T) / 2)
  /// The IMU rows' mounting and biases (measurement.h); the default is the ideal IMU of
  /// eqs. 58-59, measured bit for bit as without it.
  ImuModel imu;

  /// Empty if valid, else a one-line reason: time_step > 0, update_every >= 1, 1 to
  /// kMaxMeasurementRows measurement rows, one noise variance > 0 per row, Q finite, symmetric
  /// and positive semi-definite, P0 positive definite.
  std::string validate() const;
};

/// Result of one measurement update.
struct UpdateResult {
  bool ok = true;
  std::string error;      ///< why the filter stopped
  MeasVec innovation;     ///< y - h(x-)
  MeasVec innovation_variance;  ///< diag(S)
  double nis = 0;         ///< normalised innovation squared nu^T S^-1 nu
  /// The NIS of the physical sensors' rows alone (accelerometer, gyroscope, strut lengths; not
  /// the z_CG, constraint and contact-height pseudo-measurements, whose R is a weight, not the
  /// variance of a noise): nu_s^T S_ss^-1 nu_s over S's block of those rows, expected value
  /// sensor_rows (KalmanUpdate::subset_nis).
  double sensor_nis = 0;
  int sensor_rows = 0;
};

/// True for the rows of physical sensors (accelerometer, gyroscope, strut length), false for
/// the pseudo-measurements (z_CG dummy, constraints h^c, contact-height dummies; eqs. 58-62).
bool is_sensor_row(Component component);

class Ekf {
 public:
  /// Requires settings.validate() to be empty (InternalError otherwise: settings from a user's
  /// file are checked, with the file's name, before a filter is made). `model` must outlive the
  /// filter.
  Ekf(const reduced::ReducedModel& model, EkfSettings settings);

  /// One time update (1 ms). Returns false (and sets error()) if the state is not finite.
  bool predict();
  /// One time update over dt [s], 0 < dt <= settings().time_step (InternalError otherwise): a
  /// shortened step that lands on a measurement between two steps of the grid (sampled logs,
  /// issue 14). Q is scaled by dt / time_step (white process noise: its variance grows with the
  /// time covered, so two steps of dt1 + dt2 = time_step add Q like one step); dt equal to
  /// time_step is predict() exactly.
  bool predict(double dt);
  /// One measurement update with the measured vector y, one entry per row of
  /// settings().measurements in its order, units as in measurement.h (InternalError if y has
  /// another size). A NaN entry of y is a row not measured this time (a gap, a clipped sample):
  /// its row of H and its innovation are set to zero, so it moves neither x nor P (S keeps R on
  /// that row, its innovation and NIS term are 0). A numerical failure (S or P not positive
  /// definite, not finite) is returned, not thrown: ok false, error with the time.
  UpdateResult update(const MeasVec& y);

  /// Starts again from the settings' initial state and covariance at the current time (the
  /// error is cleared; the time and the settings are kept).
  void restart();

  const reduced::StateVec& state() const { return x_; }
  const StateMat& covariance() const { return p_; }
  double time() const { return time_; }
  const std::string& error() const { return error_; }
  const EkfSettings& settings() const { return s_; }

 private:
  const reduced::ReducedModel& model_;
  EkfSettings s_;
  StateMat q_;  ///< (Q + Q^T) / 2: P stays exactly symmetric
  reduced::StateVec x_;
  StateMat p_;  ///< exactly symmetric
  TimeUpdateFactors factors_;  ///< workspace of predict()
  MeasVec gated_variance_;     ///< R of an update whose dummies the flat-road test down-weighted
  double time_ = 0;
  std::string error_;
};

}  // namespace ridesense::estimation
