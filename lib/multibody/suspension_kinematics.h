// Suspension kinematics of the 14-dof reference vehicle with the chassis held at its static
// equilibrium pose (paper section 3.1, "isolated suspension deflection changes"; SPEC section 6).
// These are the evaluations fitmodel fits its polynomials of the strut length to: motion ratios
// MR_i = d dl_i / d z_CG (eqs. 26, 29-35), lever arms a_i, b_i (eqs. 27-28) and the mass matrix
// M and its inverse (eqs. 37-42).
//
// A "corner travel" moves one wheel centre vertically, z_i = z_i,static + travel (+ = bump,
// wheel towards the chassis); the chassis coordinates (x, y, z_CG, phi, theta, psi), the other
// three wheel heights and the spins keep their static-equilibrium values, and z_dot = 0. Each
// point is one evaluate(..., EvaluationLevel::kDynamics) of the multibody model: the position
// problem (Newton, 1e-12 m), the velocity problem (the R matrix) and M = R^T Mbar R (eq. 3).
//
// Frames: world W (ISO 8855: x forward, y left, z up). The chassis pose is the equilibrium one,
// so world and chassis axes differ only by the small static pitch.
#pragma once

#include <vector>

#include "multibody/static_equilibrium.h"
#include "multibody/vehicle_model.h"

namespace ridesense::multibody {

/// One point of a corner's travel with the chassis held fixed (chassis coordinates and the
/// other wheels at static equilibrium; corner `corner`'s wheel centre moved by `travel` [m],
/// + = bump). All derivatives are entries of the R matrix at this point (d x / d z_ref, eq. 2).
struct CornerTravelPoint {
  double travel = 0;        ///< z_i - z_i,static [m], + = bump
  double strut_length = 0;  ///< dl [m]
  /// MR = d dl / d z_CG with the wheel held (R row dl, column z_CG) [-]; > 0 for this
  /// vehicle: raising the chassis over a held wheel extends the strut (eq. 26).
  double motion_ratio = 0;
  /// d dl / d z_i (R row dl, column z_i) [-]. Eq. 26 says = -MR: dl depends only on the
  /// wheel-to-chassis relative height when the attitude is fixed.
  double wheel_rate_ratio = 0;
  /// a_i = (d dl / d phi) / (d dl / d z_CG) [m] (eq. 27), signed in the ISO frame. Because dl
  /// is a function of the wheel centre's chassis-frame height only, with roll = 0 it equals
  /// cos(theta) (W_y - y_CG) exactly: positive for a left corner, negative for a right one.
  /// The paper's eq. 30 uses the magnitude with the sign written per corner.
  double roll_lever = 0;
  /// b_i = (d dl / d theta) / (d dl / d z_CG) [m] (eq. 28), signed: positive pitch is nose
  /// down, and with roll = 0 it equals -(W_x - x_CG) exactly (negative front, positive rear).
  double pitch_lever = 0;
  /// W_y - W_y,static [m], world y (for right corners also world y, so mirrored motion gives
  /// opposite signs on the two sides).
  double wheel_centre_lateral_shift = 0;
  /// W_x - W_x,static [m], world x.
  double wheel_centre_longitudinal_shift = 0;
  /// Change of the axle direction's angle about the world x axis, atan2(u_z, u_y) minus its
  /// static value [rad]. The axle u points to +y on both sides, so for the same physical
  /// camber change the left and right corners have opposite signs (left: + = top of the wheel
  /// inwards = more negative camber; right: + = top of the wheel outwards).
  double camber_change = 0;
  GenMat mass_matrix = GenMat::Zero();          ///< M (14x14, eq. 3) [kg, kg m, kg m^2]
  GenMat mass_matrix_inverse = GenMat::Zero();  ///< M^-1 (eqs. 37-42 fit its entries)
};

/// Evaluates `points` evenly spaced travels of corner `corner` (0..3: FL, FR, RL, RR) from
/// travel_min to travel_max [m] inclusive (returned in that order), chassis held at `eq`.
/// The position problem is continued from the static pose outwards in steps of at most 1 cm,
/// so every point is on the design assembly branch and the result does not depend on the
/// spacing.
/// Requires corner 0..3 (InternalError otherwise). Throws std::invalid_argument for points < 2,
/// travel_min >= travel_max, non-finite travels (flags of mbsim kinematics) or an unconverged
/// `eq`; std::runtime_error naming the corner and the
/// travel when an evaluation fails (e.g. the travel is beyond what the mechanism allows and
/// the position problem has no solution).
std::vector<CornerTravelPoint> sweep_corner_travel(const VehicleModel& model,
                                                   const StaticEquilibrium& eq, int corner,
                                                   double travel_min, double travel_max,
                                                   int points);

}  // namespace ridesense::multibody
