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

/// Builds a set from groups joined by '+': imu (accelerometer y, z and gyroscope x, y), zcg,
/// hc (4 constraints), zr (4 contact dummies), dl (4 deflections). Throws std::invalid_argument
/// naming an unknown group. Examples: "imu", "imu+zcg+hc+dl" (Tables 8-9).
MeasurementSet make_measurement_set(const std::string& spec);

/// Estimator 1 (`imu`): imu+zcg+hc+zr; estimator 2 (`imu+deflection`): imu+zcg+hc+zr+dl (eq. 62).
MeasurementSet estimator_measurements(int estimator);

/// The eight measurement sets of Tables 8 and 9, in table order.
std::vector<MeasurementSet> observability_sets();

using MeasVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 20, 1>;
using MeasJac = Eigen::Matrix<double, Eigen::Dynamic, reduced::kStateSize, Eigen::RowMajor, 20, reduced::kStateSize>;

/// h(x) and H = dh/dx (exact). `gravity` [m/s^2]. `constraint_extent` > 0: h^c uses f*
/// continued linearly beyond that many times its fit box (ReducedModel::continued_constraint,
/// FilterVariant::gradient_extent), the same f* as the time update's f_c; 0: the fitted quadratic.
void measure(const reduced::ReducedModel& model, const MeasurementSet& set, double gravity,
             const reduced::StateVec& x, MeasVec* h, MeasJac* jacobian,
             double constraint_extent = 0.0);

}  // namespace ridesense::estimation
