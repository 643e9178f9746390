// The motion of a point of the chassis where a person sits (issue 15, ISO 2631-1 section 4): what
// a seat-pad accelerometer there would read, from the chassis states of the reduced model (heave,
// roll, pitch with their rates and accelerations; no yaw, no horizontal CG motion, as eq. 8).
//
// Frames: W the world (ISO 8855, z up), B the chassis (x forward, y left, z up), R_WB = Rz(psi)
// Ry(theta) Rx(phi) (multibody/chassis_kinematics.h) with psi = 0. At a point r of the chassis
// (frame B, from the CG) [m]:
//   translational: f_P = R_WB^T (a_G - g_W) + omega_dot x r + omega x (omega x r)   [m/s^2], B
//     a_G = (0, 0, z_ddot_CG), g_W = (0, 0, -g): the specific force, what an accelerometer fixed to
//     the chassis there reads; ISO 2631-1's x, y, z seat axes are taken as B's. Its constant part
//     (gravity at the static attitude) is removed by the weightings' band-limiting (f1 = 0.4 Hz).
//   rotational: omega_dot_B [rad/s^2], B (ISO 2631-1's r_x, r_y, r_z at the seat; the same at every
//     point of a rigid body).
// omega_B and omega_dot_B from the Euler angles and their derivatives (multibody::body_angular_motion).
#pragma once

#include <string>
#include <vector>

#include "math/types.h"
#include "vehicle/parameters.h"

namespace ridesense::comfort {

/// A seat point: a name and its position from the CG, frame B [m] (vehicle/parameters.h, the
/// vehicle file's `seats`).
using vehicle::SeatPoint;
using vehicle::check_seat_point;

/// The chassis' ride motion at one instant (the reduced model's z, z_dot, z_ddot entries 0-2).
struct ChassisMotion {
  double z_ddot = 0.0;                 ///< CG vertical acceleration [m/s^2]
  double roll = 0.0, pitch = 0.0;      ///< phi, theta [rad]
  double roll_rate = 0.0, pitch_rate = 0.0;            ///< [rad/s]
  double roll_acceleration = 0.0, pitch_acceleration = 0.0;  ///< [rad/s^2]
};

/// At one point: the specific force and the angular acceleration, frame B.
struct PointMotion {
  Vec3 specific_force = Vec3::Zero();        ///< f_P [m/s^2]
  Vec3 angular_acceleration = Vec3::Zero();  ///< omega_dot_B [rad/s^2]
};

/// f_P and omega_dot_B at `r` (frame B, from the CG [m]); `gravity` > 0 [m/s^2].
PointMotion point_motion(const ChassisMotion& chassis, const Vec3& r, double gravity);

/// point_motion at each of the points `r` (frame B, from the CG [m]), the chassis' angular motion
/// and rotation computed once for all of them: out[i] equals point_motion(chassis, r[i], gravity)
/// bit for bit. `out` is resized to r.size().
void point_motions(const ChassisMotion& chassis, const std::vector<Vec3>& r, double gravity, std::vector<PointMotion>& out);


}  // namespace ridesense::comfort
