// comfort::point_motion (seat_motion.h): analytic cases of rigid-body kinematics at a seat point.
#include "comfort/seat_motion.h"

#include <cmath>

#include <vector>

#include <gtest/gtest.h>

namespace ridesense::comfort {
namespace {

constexpr double kG = 9.81;
const Vec3 kDriver(0.4, 0.37, 0.25);

void expect_near(const Vec3& a, const Vec3& b, double tol, const char* what) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[k], b[k], tol) << what << " component " << k;
}

TEST(SeatMotion, AtRestEveryPointReadsGravity) {
  const PointMotion m = point_motion(ChassisMotion{}, kDriver, kG);
  expect_near(m.specific_force, Vec3(0, 0, kG), 1e-15, "f_P");
  expect_near(m.angular_acceleration, Vec3::Zero(), 0.0, "omega_dot");
}

TEST(SeatMotion, HeaveAddsToTheVerticalEverywhere) {
  ChassisMotion c;
  c.z_ddot = 2.5;
  expect_near(point_motion(c, kDriver, kG).specific_force, Vec3(0, 0, kG + 2.5), 1e-14, "f_P");
  expect_near(point_motion(c, -kDriver, kG).specific_force, Vec3(0, 0, kG + 2.5), 1e-14, "f_P mirrored");
}

TEST(SeatMotion, RollAccelerationIsTangentialRollRateCentripetal) {
  // Level, roll acceleration a: omega_dot x r = (a, 0, 0) x r = (0, -a r_z, a r_y).
  ChassisMotion c;
  c.roll_acceleration = 3.0;
  const PointMotion m = point_motion(c, kDriver, kG);
  expect_near(m.specific_force, Vec3(0, -3.0 * kDriver.z(), kG + 3.0 * kDriver.y()), 1e-14, "tangential");
  expect_near(m.angular_acceleration, Vec3(3.0, 0, 0), 1e-15, "omega_dot");
  // Roll rate p: omega x (omega x r) = (0, -p^2 r_y, -p^2 r_z).
  ChassisMotion s;
  s.roll_rate = 0.7;
  expect_near(point_motion(s, kDriver, kG).specific_force,
              Vec3(0, -0.49 * kDriver.y(), kG - 0.49 * kDriver.z()), 1e-14, "centripetal");
}

TEST(SeatMotion, PitchAccelerationMovesTheFrontSeatVertically) {
  // Level, pitch acceleration b: (0, b, 0) x r = (b r_z, 0, -b r_x): a point ahead of the CG
  // goes down for a nose-down (positive) pitch acceleration.
  ChassisMotion c;
  c.pitch_acceleration = 2.0;
  expect_near(point_motion(c, kDriver, kG).specific_force,
              Vec3(2.0 * kDriver.z(), 0, kG - 2.0 * kDriver.x()), 1e-14, "f_P");
}

TEST(SeatMotion, AStaticPitchTiltsGravityIntoTheSeatsXAxis) {
  // R_WB = Ry(theta): R^T (0, 0, g) = (-g sin theta, 0, g cos theta).
  ChassisMotion c;
  c.pitch = 0.05;
  expect_near(point_motion(c, kDriver, kG).specific_force,
              Vec3(-kG * std::sin(0.05), 0, kG * std::cos(0.05)), 1e-14, "f_P");
  ChassisMotion r;
  r.roll = -0.03;  // R = Rx(phi): R^T (0, 0, g) = (0, g sin phi, g cos phi)
  expect_near(point_motion(r, kDriver, kG).specific_force,
              Vec3(0, kG * std::sin(-0.03), kG * std::cos(-0.03)), 1e-14, "f_P");
}

TEST(SeatMotion, ASeatOutsideAnyPlausibleBodyIsNamed) {
  EXPECT_EQ(check_seat_point({"driver", kDriver}), "");
  const std::string e = check_seat_point({"rear", Vec3(-0.8, 0.4, 4.5)});
  EXPECT_NE(e.find("'rear'"), std::string::npos) << e;
  EXPECT_NE(e.find("z = 4.5 m"), std::string::npos) << e;
  EXPECT_NE(check_seat_point({"nan", Vec3(std::nan(""), 0, 0)}).find("x = nan"), std::string::npos);
}

TEST(SeatMotion, SeveralPointsAtOnceEqualOneAtATime) {
  ChassisMotion c;
  c.z_ddot = 1.7;
  c.roll = 0.031;
  c.pitch = -0.022;
  c.roll_rate = 0.4;
  c.pitch_rate = -0.25;
  c.roll_acceleration = 3.1;
  c.pitch_acceleration = -1.9;
  const std::vector<Vec3> r = {Vec3(0.10, 0.37, 0.20), Vec3(-0.75, -0.37, 0.22), Vec3(1.2, 0.0, -0.1)};
  std::vector<PointMotion> all;
  point_motions(c, r, 9.81, all);
  ASSERT_EQ(all.size(), r.size());
  for (std::size_t i = 0; i < r.size(); ++i) {
    const PointMotion one = point_motion(c, r[i], 9.81);
    EXPECT_EQ(all[i].specific_force, one.specific_force) << i;
    EXPECT_EQ(all[i].angular_acceleration, one.angular_acceleration) << i;
  }
  EXPECT_NE(all[0].specific_force, all[1].specific_force);  // the points do differ
  point_motions(c, {}, 9.81, all);
  EXPECT_TRUE(all.empty());
}

}  // namespace
}  // namespace ridesense::comfort
