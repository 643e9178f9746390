// The 14-dof reference vehicle (paper section 2.1, eqs. 1-7; SPEC section 3).
//
// Independent coordinates (eq. 2), world frame W (ISO 8855, z up, flat road at z = 0):
//   z_ref = [x, y, z_CG, phi, theta, psi, z_FL, z_FR, z_RL, z_RR, spin_FL, spin_FR, spin_RL, spin_RR]
// [m, m, m, rad, rad, rad, m x4, rad x4]: chassis CG position and Euler angles, wheel-centre
// heights, wheel spin angles. Each evaluation runs the R-matrix workflow of the paper's Fig. 2:
//   1. position problem: Newton on Phi(q) = 0 for the 4 x 18 dependent natural coordinates,
//      warm-started from the last solution (multibody/corner_kinematics.h);
//   2. velocity problem: q_dot = R z_dot, the columns of R from Phi_q R = -Phi_p P_z;
//   3. acceleration problem with z_ddot = 0: R_dot z_dot;
//   4. M = R^T Mbar R and Q = R^T (Qbar - Mbar R_dot z_dot), z_ddot = M^-1 Q (eqs. 1, 3, 4).
// The products R^T Mbar R and R^T Mbar R_dot z_dot are formed body by body: for each rigid body
// b (chassis, 4 uprights, 4 wheels) with mass m_b and world inertia I_b, R_b = d(v_b, omega_b)/d
// z_dot stacks the velocity of its mass centre and its angular velocity, both linear in the
// natural-coordinate velocities. This is the same quadratic form, written so that the chassis
// Euler angles and the wheel spin (which are not linear natural coordinates) are exact too:
// the wheel's rotational energy is 1/2 omega_w^T I_w omega_w with omega_w = omega_upright +
// spin_rate u, which contains the coupling term 1/2 I_spin (omega_upright . u + spin_rate)^2.
// Body reading of paper Table 2 (docs/model.md): upright ("suspension") mass centre at the
// wheel centre, inertia axes parallel to the vehicle axes at design; wheel mass centre at the
// wheel centre, spin axis = axle u; control arms, tie rod and strut massless.
//
// Forces: gravity on every body; strut F_s = -K_s (dl - dl0) - B_s dl_dot along the strut,
// positive pushing the mounts apart, applied to the dl coordinate (eq. 7), plus the
// end-stop force of vehicle::EndStops when an axle enables it (beyond the paper; its elastic
// potential is in potential_energy); tyre
// F_z = max(0, K_t (r_u - r_l) + B_t (z_r_dot - z_i_dot)), r_l = z_i - z_r, vertical at the wheel
// centre, applied to z_i (eq. 6). No horizontal tyre forces unless an axle's
// vehicle::TyreHorizontal is active (beyond the paper, multibody/tyre_horizontal.h): then the
// tangential force F_x e_x + F_y e_y (e_x the chassis heading in the road plane) acts at the
// contact point C = W - r_l e_z, as the generalized force Q_t,h = J_C^T F with v_C = J_C z_dot
// the tread velocity at C (so its moment about W is in it: on the upright, and -r_l F_x on the
// wheel spin), and the contact-patch deflections are extra states whose rates the evaluation
// returns.
#pragma once

#include <array>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "multibody/corner_kinematics.h"
#include "multibody/tyre_horizontal.h"
#include "vehicle/parameters.h"
#include "vehicle/scenario.h"

namespace ridesense::multibody {

inline constexpr int kDof = 14;
using GenVec = Eigen::Matrix<double, kDof, 1>;
using GenMat = Eigen::Matrix<double, kDof, kDof>;
using CornerR = Eigen::Matrix<double, kCornerCoords, kDof>;  ///< rows of R for one corner

/// Indices into z_ref (eq. 2).
struct Coord {
  static constexpr int kX = 0, kY = 1, kZ = 2, kRoll = 3, kPitch = 4, kYaw = 5;
  static constexpr int kWheelZ = 6;  ///< + corner (0..3): wheel-centre height z_i
  static constexpr int kSpin = 10;   ///< + corner (0..3): wheel spin angle
  static int wheel_z(int corner) { return kWheelZ + corner; }
  static int spin(int corner) { return kSpin + corner; }
};

/// Immutable model: parameters and the constant geometry derived from them. Safe to share
/// between threads; every mutable quantity lives in VehicleData.
class VehicleModel {
 public:
  explicit VehicleModel(vehicle::VehicleParameters parameters);

  const vehicle::VehicleParameters& parameters() const { return parameters_; }
  const CornerGeometry& corner(int i) const { return corners_[i]; }
  /// Chassis-frame position of the wheel centre of corner i at design [m].
  const Vec3& design_wheel_centre(int i) const { return design_wheel_centres_[i]; }

 private:
  vehicle::VehicleParameters parameters_;
  std::array<CornerGeometry, vehicle::kNumCorners> corners_;
  std::array<Vec3, vehicle::kNumCorners> design_wheel_centres_;
};

/// Per-corner results of one evaluation.
struct CornerState {
  CornerVec x = CornerVec::Zero();      ///< dependent natural coordinates (see corner_kinematics.h)
  CornerVec x_dot = CornerVec::Zero();  ///< their velocities
  CornerR r = CornerR::Zero();          ///< d x_dot / d z_dot: the corner's rows of the R matrix
  CornerVec x_ddot_bias = CornerVec::Zero();  ///< R_dot z_dot for this corner (acceleration problem, z_ddot = 0)
  double strut_length = 0;  ///< dl [m]
  double strut_rate = 0;    ///< dl_dot [m/s]
  double strut_force = 0;   ///< F_s [N], positive pushes the mounts apart (eq. 7; + end-stops)
  double loaded_radius = 0; ///< r_l = z_i - z_r [m]
  double tyre_force = 0;    ///< F_z [N] >= 0 (eq. 6)
  double contact_function = 0;  ///< K_t (r_u - r_l) + B_t (z_r_dot - z_i_dot) [N]: root of contact
  /// Tangential tyre force (kDynamics, only for an axle with active TyreHorizontal; else zero).
  TyreHorizontalForce horizontal;
  double residual = 0;      ///< max |Phi| of the corner [m]
  int newton_iterations = 0;
};

/// Mutable workspace of one simulation: the warm start of the position problem, and the
/// results of the last evaluation.
struct VehicleData {
  explicit VehicleData(const VehicleModel& model);
  /// Resets the warm start to the design configuration.
  void reset(const VehicleModel& model);

  std::array<CornerVec, vehicle::kNumCorners> warm_start;
  std::array<CornerState, vehicle::kNumCorners> corners;
  GenMat mass_matrix;        ///< M = R^T Mbar R [kg, kg m, kg m^2]
  GenVec force_gravity;      ///< R^T Qbar_g
  GenVec force_strut;        ///< R^T Qbar_s
  GenVec force_tyre;         ///< R^T Qbar_t (vertical, eq. 6)
  GenVec force_tyre_horizontal;  ///< J_C^T F of the tangential tyre forces (zero if none)
  GenVec force_velocity;     ///< -R^T Mbar R_dot z_dot (with the gyroscopic terms)
  GenVec force_total;        ///< Q (eq. 4)
  GenVec z_ddot;             ///< M^-1 Q
  Vec3 chassis_acceleration = Vec3::Zero();      ///< a_G in W [m/s^2]
  Vec3 chassis_angular_velocity = Vec3::Zero();  ///< omega in W [rad/s]
  double kinetic_energy = 0;    ///< [J]
  double potential_energy = 0;  ///< gravity + springs + tyres (+ tread E_t, + end-stops) [J], gravity zero at z = 0
  double constraint_residual = 0;  ///< max |Phi| over the corners [m]
  Eigen::LDLT<GenMat> mass_factor;  ///< of mass_matrix after a dynamics evaluation (of I before)
  // Per-corner factorisation of Phi_x, reused by the chord iterations of the next position
  // problem, and scratch Jacobians.
  std::array<CornerLu, vehicle::kNumCorners> lu;
  std::array<bool, vehicle::kNumCorners> lu_valid{};
  CornerJac phi_x;
  DrivingJac phi_p;
};

/// What an evaluation computes.
enum class EvaluationLevel {
  kPosition,  ///< position problem only (CornerState::x, strut_length, residual)
  kVelocity,  ///< + velocity problem (R, x_dot, strut_rate)
  kDynamics,  ///< + acceleration problem, M, Q, z_ddot, forces and energies
  /// What an output sample needs, without R, M, Q or z_ddot: position problem, x_dot by one
  /// velocity solve (Phi_x x_dot = -Phi_p p_dot), strut and tyre forces, the tangential tyre
  /// forces, chassis angular velocity and the energies (kinetic from the body velocities, the
  /// same quadratic form as 1/2 z_dot^T M z_dot). CornerState::r, x_ddot_bias and the
  /// VehicleData matrices, forces and z_ddot keep their previous values.
  kSample,
};

enum class EvaluationStatus { kOk, kPositionProblemFailed, kMassMatrixSingular, kNonFinite };
const char* to_string(EvaluationStatus status);

/// Runs the R-matrix workflow at (z, z_dot) with road input `road` (one entry per corner).
/// `deflections`: contact-patch deflections of the tangential tyre forces [m] (tyre axes; used
/// only by axles with an active TyreHorizontal; nullptr = all zero). Results land in `data`
/// (the deflection rates in corners[i].horizontal.deflection_rate). Returns kOk or the reason it
/// failed (the caller reports it).
EvaluationStatus evaluate(const VehicleModel& model, VehicleData& data, const GenVec& z,
                          const GenVec& z_dot,
                          const std::array<vehicle::ContactInput, vehicle::kNumCorners>& road,
                          EvaluationLevel level = EvaluationLevel::kDynamics,
                          const TyreDeflections* deflections = nullptr);

/// World positions of the six chassis-fixed points of a corner plus W_z (the driving vector p).
DrivingVec driving_vector(const VehicleModel& model, int corner, const GenVec& z);

}  // namespace ridesense::multibody
