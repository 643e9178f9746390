// Measurement functions of the estimator (paper section 4.2, eqs. 58-62; SPEC section 7).
//
// Components (each one scalar row of h(x) and H = dh/dx, x the 30-entry state of eq. 53):
//   accelerometer lateral, vertical  f_y, f_z of R_rot(phi, theta)^T (0, 0, z_ddot_CG + g)   (eq. 58)
//                                    [m/s^2]; z_ddot_CG = f_mb(x), so H holds a row of d f_mb / dx
//   gyroscope roll, pitch rate       omega_x = phi_dot, omega_y = theta_dot cos(phi)          (eq. 59)
//   dummy z_CG                       z_CG = its static value                                  [m]
//   constraint h^c_i                 dl_i - f*_i(z) = 0                                       (eq. 61)
//   dummy contact height z_r,i       z_r,i = 0 (flat road)                                    [m]
//   deflection dl_i                  measured strut length                                    [m]
// The longitudinal acceleration is not used (paper section 4.2). A measurement set is data: a
// named list of components. The eight sets of Tables 8-9 and the two estimators are named sets.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "reduced/reduced_model.h"

namespace ridesense::estimation {

enum class Component {
  kAccelerometerLateral,
  kAccelerometerVertical,
  kGyroscopeRoll,
  kGyroscopePitch,
  kCentreOfGravityDummy,
  kConstraint,       ///< + corner
  kContactDummy,     ///< + corner
  kDeflection,       ///< + corner
};

struct MeasurementRow {
  Component component;
  int corner = -1;  ///< for per-corner components
  std::string name() const;
};

struct MeasurementSet {
  std::string name;
  std::vector<MeasurementRow> rows;
  int size() const { return static_cast<int>(rows.size()); }
};

/// The most rows a measurement set may have: the measurement vectors and Jacobians below (and
/// the Kalman update, kalman_update.h) have fixed storage for this many, so that nothing is
/// allocated in the filter's loop. The largest set in use has 17 (estimator 2).
inline constexpr int kMaxMeasurementRows = 20;

/// Builds a set from groups joined by '+': imu (accelerometer y, z and gyroscope x, y), zcg,
/// hc (4 constraints), zr (4 contact dummies), dl (4 deflections). Throws std::invalid_argument
/// naming an unknown group, or for a set of more than kMaxMeasurementRows rows (the spec can
/// come from a tuning file). Examples: "imu", "imu+zcg+hc+dl" (Tables 8-9).
MeasurementSet make_measurement_set(const std::string& spec);

/// Estimator 1 (`imu`): imu+zcg+hc+zr; estimator 2 (`imu+deflection`): imu+zcg+hc+zr+dl (eq. 62).
/// Requires estimator 1 or 2 (InternalError otherwise).
MeasurementSet estimator_measurements(int estimator);

/// The eight measurement sets of Tables 8 and 9, in table order.
std::vector<MeasurementSet> observability_sets();

/// One value per row of a set (at most kMaxMeasurementRows), and H (rows x 30).
using MeasVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxMeasurementRows, 1>;
using MeasJac = Eigen::Matrix<double, Eigen::Dynamic, reduced::kStateSize, Eigen::RowMajor, kMaxMeasurementRows,
                              reduced::kStateSize>;

/// h(x) and H = dh/dx (exact; `jacobian` may be null), set.size() rows, in the body frame B of
/// eqs. 58-59, units as listed at the top. `gravity` [m/s^2]. Requires 1 <= set.size() <=
/// kMaxMeasurementRows and a corner 0-3 in every per-corner row (InternalError otherwise; every
/// set made by make_measurement_set() meets it). `constraint_extent` > 0: h^c uses f* continued
/// linearly beyond that many times its fit box (ReducedModel::continued_constraint,
/// FilterVariant::gradient_extent), the same f* as the time update's f_c; 0: the fitted quadratic.
void measure(const reduced::ReducedModel& model, const MeasurementSet& set, double gravity,
             const reduced::StateVec& x, MeasVec* h, MeasJac* jacobian,
             double constraint_extent = 0.0);

}  // namespace ridesense::estimation
