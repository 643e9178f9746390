#include "multibody/chassis_kinematics.h"

#include <cmath>

namespace ridesense::multibody {
namespace {

Mat3 rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 r;
  r << 1, 0, 0, 0, c, -s, 0, s, c;
  return r;
}
Mat3 rot_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 r;
  r << c, 0, s, 0, 1, 0, -s, 0, c;
  return r;
}
Mat3 rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 r;
  r << c, -s, 0, s, c, 0, 0, 0, 1;
  return r;
}

}  // namespace

Mat3 chassis_rotation(double roll, double pitch, double yaw) {
  return rot_z(yaw) * rot_y(pitch) * rot_x(roll);
}

Mat3 angular_velocity_map(double /*roll*/, double pitch, double yaw) {
  const Mat3 rz = rot_z(yaw);
  Mat3 t;
  t.col(0) = rz * rot_y(pitch) * Vec3::UnitX();
  t.col(1) = rz * Vec3::UnitY();
  t.col(2) = Vec3::UnitZ();
  return t;
}

Vec3 angular_acceleration_bias(double /*roll*/, double pitch, double yaw, double roll_rate,
                               double pitch_rate, double yaw_rate) {
  const Mat3 rz = rot_z(yaw);
  const Vec3 col0 = rz * rot_y(pitch) * Vec3::UnitX();
  const Vec3 col1 = rz * Vec3::UnitY();
  // Frame Rz Ry turns at yaw_rate e_z + pitch_rate Rz e_y, frame Rz at yaw_rate e_z.
  const Vec3 omega_zy = yaw_rate * Vec3::UnitZ() + pitch_rate * col1;
  return roll_rate * omega_zy.cross(col0) + pitch_rate * yaw_rate * Vec3::UnitZ().cross(col1);
}

}  // namespace ridesense::multibody
