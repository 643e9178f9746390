#include "comfort/seat_motion.h"

#include <cmath>
#include <cstdio>

#include "multibody/chassis_kinematics.h"
#include "multibody/imu_mounting.h"

namespace ridesense::comfort {

PointMotion point_motion(const ChassisMotion& c, const Vec3& r, double gravity) {
  std::vector<PointMotion> out;
  point_motions(c, {r}, gravity, out);
  return out.front();
}

void point_motions(const ChassisMotion& c, const std::vector<Vec3>& r, double gravity, std::vector<PointMotion>& out) {
  const Vec3 euler(c.roll, c.pitch, 0.0);
  const multibody::BodyAngularMotion w = multibody::body_angular_motion(
      euler, Vec3(c.roll_rate, c.pitch_rate, 0.0), Vec3(c.roll_acceleration, c.pitch_acceleration, 0.0));
  const Mat3 r_wb = multibody::chassis_rotation(c.roll, c.pitch, 0.0);
  const Vec3 f_cg = r_wb.transpose() * Vec3(0.0, 0.0, c.z_ddot + gravity);  // R_WB^T (a_G - g_W)
  out.resize(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    out[i].specific_force = multibody::specific_force_at(f_cg, w.omega, w.omega_dot, r[i]);
    out[i].angular_acceleration = w.omega_dot;
  }
}

}  // namespace ridesense::comfort
