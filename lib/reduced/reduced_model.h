// The reduced-order 7-dof ride model (paper section 3, eqs. 8-47; SPEC section 6).
//
//   M_r(dl) z_ddot = Q_g + Q_s + Q_t                                   (eqs. 12-13)
//   Q_g = R_st^T Qbar_g, constant                                      (eq. 15)
//   Q_t = (0, 0, 0, F_z,FL .. F_z,RR), F_z = max(0, K_t (r_u - z_i + z_r) + B_t (zr_dot - z_i_dot))
//                                                                      (eqs. 6, 16)
//   Q_s = (sum F_i MR_i, sum a_i F_i MR_i, sum b_i F_i MR_i, -F_FL MR_FL .. -F_RR MR_RR)
//         with F_i = -K_s (dl_i - dl0) - B_s dl_dot_i, MR_i = MR_i(dl_i)  (eqs. 29-35)
//   M_r^-1: entries (k, 3+i), (3+i, k), k in {z_CG, phi, theta}, and (3+i, 3+i) are second-order
//         polynomials of dl_i; all others constant at static equilibrium (eqs. 37-42)
//   dl_dot_i = MR_i(dl_i) z_rel_dot_i,  z_rel_dot_i = z_CG_dot + a_i phi_dot + b_i theta_dot - z_i_dot
//                                                                      (eqs. 43-47)
// Lever arms are signed in ISO 8855 (a_i = (d dl_i/d phi)/(d dl_i/d z_CG) > 0 on the left,
// b_i = (d dl_i/d theta)/(d dl_i/d z_CG) < 0 at the front); the paper writes the same terms with
// unsigned distances and explicit signs. Polynomials are in d = dl_i - dl_i,static.
//
// f_mb (accelerations) and f_c (strut-length rates) take the 30-entry state of eq. 53
// (reduced/ride_state.h) and return exact Jacobians with respect to all of it. The road input
// (zr, zr_dot) is part of that state, as in the estimator.
//
// Constraint surrogate f* (eq. 61): dl_i^c = f*_i(z) is a full quadratic in the deviations of
// (z_CG, phi, theta, z_i) from static equilibrium, fitted over an extended domain of the
// multibody position problem; its residual variance feeds the measurement noise of h^c.
#pragma once

#include <array>
#include <string>

#include <Eigen/Core>

#include "math/polynomial.h"
#include "reduced/ride_state.h"

namespace ridesense::reduced {

/// Fitted data of one corner.
struct CornerModel {
  double strut_length_static = 0;  ///< dl_st [m], centre of every polynomial of this corner
  double wheel_height_static = 0;  ///< z_i at static equilibrium [m]
  double roll_lever = 0;           ///< a_i [m] (eq. 27)
  double pitch_lever = 0;          ///< b_i [m] (eq. 28)
  math::Quadratic motion_ratio;    ///< MR_i(d) = d dl_i / d z_CG [-] (Fig. 4)
  std::array<math::Quadratic, 3> inverse_mass_chassis;  ///< M_r^-1(k, 3+i), k = z_CG, phi, theta
  math::Quadratic inverse_mass_wheel;                   ///< M_r^-1(3+i, 3+i)
  double spring_stiffness = 0, spring_damping = 0, spring_natural_length = 0;  ///< [N/m, N s/m, m]
  double tyre_stiffness = 0, tyre_damping = 0, tyre_unloaded_radius = 0;       ///< [N/m, N s/m, m]
  math::MultiQuadratic<4> constraint;  ///< f*_i over (dz_CG, dphi, dtheta, dz_i) [m]
  double constraint_residual_variance = 0;  ///< [m^2], of the f* fit
};

/// All coefficients of the reduced model.
struct ReducedModelParameters {
  Vec7 gravity_force = Vec7::Zero();         ///< Q_g [N, N m] (eq. 15)
  Mat7 inverse_mass_static = Mat7::Zero();   ///< M_r^-1 at static equilibrium
  Vec7 z_static = Vec7::Zero();              ///< ride coordinates at static equilibrium
  std::array<CornerModel, 4> corners;
  /// Half-widths of the box around static equilibrium over which every f*_i was fitted:
  /// (z_CG [m], phi [rad], theta [rad], z_i [m]) (FitOptions constraint_*; the model file's
  /// provenance.constraint_domain). All zero if unknown.
  std::array<double, 4> constraint_domain{};
};

/// Output of f_mb and f_c with their Jacobians with respect to x (eq. 53).
struct ModelDerivatives {
  Vec7 z_ddot = Vec7::Zero();    ///< f_mb(x) [m/s^2, rad/s^2]
  Vec4 dl_dot = Vec4::Zero();    ///< f_c(x) [m/s]
  Eigen::Matrix<double, 7, kStateSize> z_ddot_jacobian = Eigen::Matrix<double, 7, kStateSize>::Zero();
  Eigen::Matrix<double, 4, kStateSize> dl_dot_jacobian = Eigen::Matrix<double, 4, kStateSize>::Zero();
  // Factors of z_ddot_jacobian = inverse_mass * force_jacobian + [inverse_mass_rate in the dl
  // columns]: force_jacobian is very sparse (each corner touches only its own entries), which the
  // estimator's covariance propagation exploits.
  Mat7 inverse_mass = Mat7::Zero();  ///< M_r^-1 at the state
  Eigen::Matrix<double, 7, kStateSize> force_jacobian = Eigen::Matrix<double, 7, kStateSize>::Zero();  ///< dQ/dx
  Eigen::Matrix<double, 7, 4> inverse_mass_rate = Eigen::Matrix<double, 7, 4>::Zero();  ///< (dM^-1/d dl_i) Q
  Vec4 tyre_force = Vec4::Zero();    ///< F_z [N]
  Vec4 strut_force = Vec4::Zero();   ///< F_s [N]
  Vec4 motion_ratio = Vec4::Zero();  ///< MR_i at the state [-]
};

/// f*_i continued linearly beyond a box (ReducedModel::continued_constraint): its value [m] and
/// its gradient with respect to v = (dz_CG, dphi, dtheta, dz_i) [m/m, m/rad], the exact
/// derivative of the value.
struct ConstraintValue {
  double value = 0.0;
  std::array<double, 4> gradient{};
};

/// How f_c relates the strut-length rates to the ride coordinates.
enum class StrutKinematics {
  kMotionRatio,          ///< eqs. 43-47: dl_dot_i = MR_i(dl_i) (z_CG_dot + a_i phi_dot + b_i theta_dot - z_i_dot), constant levers
  kConstraintGradient,   ///< dl_dot_i = grad f*_i(z) . z_dot: the time derivative of eq. 61's position
                         ///< constraint, so the levers follow the instantaneous constraint (paper
                         ///< section 6: "pitch and roll axes that vary based on instantaneous
                         ///< constraint conditions"); d/dz = (Hessian of f*) z_dot, exact
};

class ReducedModel {
 public:
  explicit ReducedModel(ReducedModelParameters parameters) : p_(std::move(parameters)) {}
  const ReducedModelParameters& parameters() const { return p_; }

  /// M_r^-1 at the strut lengths dl [m].
  Mat7 inverse_mass(const Vec4& dl) const;

  /// f_mb: z_ddot from the whole state (eqs. 12-13, 54). With `jacobians`, also d z_ddot / d x:
  /// its factors (inverse_mass, force_jacobian, inverse_mass_rate) always, and the dense 7 x 30
  /// z_ddot_jacobian only with `dense_jacobian` (the estimator's time update uses the factors
  /// alone; without it z_ddot_jacobian is left as it was).
  void accelerations(const StateVec& x, ModelDerivatives* out, bool jacobians = false,
                     bool dense_jacobian = true) const;

  /// f_c: dl_dot from z_dot and dl (eqs. 43-47, 55), or from z_dot and z (kConstraintGradient:
  /// dl_dot_i = grad f*_i . z_dot). With `jacobians`, also d dl_dot / d x. extent
  /// (kConstraintGradient only, > 0): the gradient of f*_i is taken with each variable of v
  /// clamped to extent times constraint_domain (frozen at the box's face, that direction's
  /// Hessian terms zero) instead of the fitted quadratic's, which far outside its fit can take
  /// any value; 0 (or an unknown domain) = not clamped. This is grad f*(clamp(v)), not the
  /// gradient of continued_constraint(), which adds H_ab (v_b - c_b) for a free a and a clamped
  /// b: measured on perturbed set p4, estimator 1, the frozen gradient tracks better (symmetric
  /// pitch RMSE 8.6 against 14.2 mrad; docs/estimator.md, "Robustness").
  void strut_rates(const StateVec& x, ModelDerivatives* out, bool jacobians = false,
                   StrutKinematics kinematics = StrutKinematics::kMotionRatio,
                   double extent = 0.0) const;

  /// f*_i at ride coordinates z, continued linearly beyond the box of `extent` times
  /// constraint_domain (extent > 0): each variable of v is clamped to the box, c = clamp(v), and
  /// f(v) = f*(c) + grad f*(c) . (v - c), so far outside its fit f* grows linearly with the
  /// slope it has at the box's face instead of as the fitted quadratic, whose gradient there can
  /// take any value. C1 across the face. extent 0 (or an unknown domain): the fitted quadratic.
  ConstraintValue continued_constraint(int corner, const Vec7& z, double extent = 0.0) const;

  /// f*: the strut length the constraint implies at ride coordinates z [m] (eq. 61), and
  /// optionally its gradient with respect to z (7); continued beyond `extent` as
  /// continued_constraint() says (0: the fitted quadratic everywhere).
  double constraint_strut_length(int corner, const Vec7& z, Vec7* gradient = nullptr,
                                 double extent = 0.0) const;

  /// A state at rest at static equilibrium on a flat road.
  StateVec static_state() const;

 private:
  ReducedModelParameters p_;
};

}  // namespace ridesense::reduced
