// Natural-coordinate kinematics of one double-wishbone corner (paper section 2.1, Fig. 1;
// SPEC section 3). García de Jalón & Bayo (1994) natural coordinates: every moving body is
// described by basic points and unit vectors, and rigid-body and joint conditions are
// constraints Phi = 0 on them.
//
// Dependent coordinates of one corner, x (18 entries, world frame W, metres unless noted):
//   A   (0..2)   lower ball joint (LCA outer)
//   B   (3..5)   upper ball joint (UCA outer)
//   C   (6..8)   tie-rod outer point
//   S   (9..11)  strut lower mount, rigid on the LCA
//   u   (12..14) wheel axle unit vector [-], rigid on the upright (+y of B at design)
//   W_x, W_y (15, 16) wheel centre; W_z is the corner's independent coordinate z_i
//   dl  (17)     strut length (distance coordinate between strut lower and top mounts)
// The driving ("prescribed") variables p (19 entries) are the world positions of the six
// chassis-fixed points F1 = LCA front, F2 = LCA rear, F3 = UCA front, F4 = UCA rear,
// T = tie-rod inner, U = strut top mount (3 each) and W_z.
//
// Constraints (18; all are quadratic in (x, p), so Phi_x, Phi_p and the acceleration bias are
// exact and cheap):
//   0, 1   |A - F1| = L1, |A - F2| = L2                       (LCA pivots)
//   2..4   S = F1 + s1 (F2 - F1) + s2 (A - F1) + s3 n_L,  n_L = (F2 - F1) x (A - F1)   (S on LCA)
//   5, 6   |B - F3| = L3, |B - F4| = L4                       (UCA pivots)
//   7..9   |B - A|, |C - A|, |C - B| constant                 (upright triangle)
//   10     u.u = 1
//   11, 12 u.(B - A), u.(C - A) constant                      (axle fixed in the upright)
//   13..15 W = A + c1 (B - A) + c2 (C - A) + c3 u             (wheel centre on the upright)
//   16     |C - T| = L_T                                      (tie rod, steering locked)
//   17     |S - U|^2 = dl^2                                   (strut length coordinate)
// The distance constraints are written as (|d|^2 - L^2) / (2 L) so every residual is a length
// [m] and Phi_x is well scaled. 19 coordinates (x and W_z) minus 18 constraints: one degree of
// freedom per corner, taken as z_i = W_z.
#pragma once

#include <Eigen/Core>

#include "math/small_lu.h"
#include "math/types.h"
#include "vehicle/parameters.h"

namespace ridesense::multibody {

inline constexpr int kCornerCoords = 18;  ///< dependent coordinates per corner
inline constexpr int kCornerDriving = 19; ///< six chassis points (3 each) + W_z

using CornerVec = Eigen::Matrix<double, kCornerCoords, 1>;
using CornerJac = Eigen::Matrix<double, kCornerCoords, kCornerCoords>;
using DrivingVec = Eigen::Matrix<double, kCornerDriving, 1>;
using DrivingJac = Eigen::Matrix<double, kCornerCoords, kCornerDriving>;
using CornerLu = math::SmallLu<kCornerCoords>;  ///< factorisation of Phi_x

/// Indices into the dependent-coordinate vector x.
struct CornerIndex {
  static constexpr int kA = 0, kB = 3, kC = 6, kS = 9, kU = 12, kWx = 15, kWy = 16, kDl = 17;
};
/// Indices into the driving vector p.
struct DrivingIndex {
  static constexpr int kF1 = 0, kF2 = 3, kF3 = 6, kF4 = 9, kT = 12, kU = 15, kWz = 18;
};

/// Constant geometry of one corner, derived once from the design hardpoints (frame B).
struct CornerGeometry {
  /// Chassis-fixed points in the chassis frame B [m]: F1, F2, F3, F4, T, U.
  std::array<Vec3, 6> chassis_points;
  double l_a1 = 0, l_a2 = 0, l_b3 = 0, l_b4 = 0, l_ct = 0;  ///< link lengths [m]
  double l_ab = 0, l_ac = 0, l_bc = 0;                      ///< upright triangle sides [m]
  Vec3 strut_on_lca = Vec3::Zero();  ///< (s1, s2, s3) of S in the LCA basis [-, -, 1/m]
  double axle_dot_ab = 0, axle_dot_ac = 0;  ///< u.(B-A), u.(C-A) at design [m]
  Vec3 wheel_on_upright = Vec3::Zero();     ///< (c1, c2, c3 [m]) of W in the upright basis
  CornerVec design_coordinates;             ///< x at the design position (chassis at origin)
  double design_wheel_height = 0;           ///< W_z at design in frame B [m]
  double design_strut_length = 0;           ///< dl at design [m] (also scales constraint 17)
  Mat3 design_upright_basis;                ///< E0 = [B-A, C-A, u] at design

  /// Builds the geometry from the hardpoints of one corner (frame B, metres).
  static CornerGeometry from_hardpoints(const vehicle::Hardpoints& h);
};

/// Phi(x, p) [m]: the 18 constraint residuals.
CornerVec corner_constraints(const CornerGeometry& g, const CornerVec& x, const DrivingVec& p);

/// Phi_x (18x18) and Phi_p (18x19) at (x, p).
void corner_constraint_jacobians(const CornerGeometry& g, const CornerVec& x, const DrivingVec& p,
                                 CornerJac* phi_x, DrivingJac* phi_p);

/// Phi_p v for a Phi_p of corner_constraint_jacobians (18 x 19) and a driving-space vector v
/// (e.g. p_dot [m/s] or the driving accelerations [m/s^2]). Only the entries Phi_p can hold are
/// read: rows 0-6, 16 and 17 on their chassis points, row 15 on W_z, rows 7-14 zero. Each row is
/// summed in ascending column order from zero, as Eigen's dense product sums it, so the result
/// has the same bits as `phi_p * v` (the terms left out are exact zeros).
CornerVec driving_product(const DrivingJac& phi_p, const DrivingVec& v);

/// Acceleration bias: the second time derivative of Phi along (x_dot, p_dot) with zero second
/// derivatives, gamma = d2/dt2 Phi |_{x_ddot = 0, p_ddot = 0} [m/s^2]. The acceleration problem
/// is then Phi_x x_ddot = -(Phi_p p_ddot + gamma).
CornerVec corner_acceleration_bias(const CornerGeometry& g, const CornerVec& x, const DrivingVec& p,
                                   const CornerVec& x_dot, const DrivingVec& p_dot);

/// Result of the position problem.
struct PositionSolve {
  bool converged = false;
  int iterations = 0;
  double residual = 0;  ///< max |Phi_i| at the solution [m]
};

/// Position problem: Newton iteration on Phi(x, p) = 0 for x, starting from *x (warm start),
/// to max |Phi| < residual_tolerance [m]. If `reuse_factorization`, *lu holds a factorisation of
/// Phi_x near the solution (the last one) and the first iterations reuse it (chord method);
/// if they do not contract, full Newton with a halving line search on |Phi| takes over, so cold
/// starts converge too. On success *x holds the solution; *lu, *phi_x and *phi_p are up to date
/// at the solution only if `refresh_at_solution` (needed by the velocity and acceleration
/// problems).
PositionSolve solve_corner_position(const CornerGeometry& g, const DrivingVec& p, CornerVec* x,
                                    CornerLu* lu, CornerJac* phi_x,
                                    DrivingJac* phi_p, bool reuse_factorization = false,
                                    bool refresh_at_solution = true,
                                    double residual_tolerance = 1e-13, int max_iterations = 30);

}  // namespace ridesense::multibody
