// Chassis attitude kinematics (SPEC section 2): Euler angles roll phi (about x), pitch theta
// (about y), yaw psi (about z), R_WB = Rz(psi) Ry(theta) Rx(phi); positive pitch is nose down.
#pragma once

#include "math/types.h"

namespace ridesense::multibody {

/// R_WB(phi, theta, psi) = Rz(psi) Ry(theta) Rx(phi): maps chassis-frame vectors to world.
Mat3 chassis_rotation(double roll, double pitch, double yaw);

/// T(phi, theta, psi): world-frame angular velocity omega_W = T * (phi_dot, theta_dot, psi_dot).
/// Columns: Rz Ry e_x, Rz e_y, e_z.
Mat3 angular_velocity_map(double roll, double pitch, double yaw);

/// dT/dt * (phi_dot, theta_dot, psi_dot): the part of the world angular acceleration that does
/// not depend on the Euler-angle second derivatives [rad/s^2].
Vec3 angular_acceleration_bias(double roll, double pitch, double yaw, double roll_rate,
                               double pitch_rate, double yaw_rate);

}  // namespace ridesense::multibody
