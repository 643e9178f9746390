// Small fixed-size linear-algebra aliases used across ridesense.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ridesense {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

/// Standard gravitational acceleration used by default [m/s^2].
inline constexpr double kStandardGravity = 9.81;

/// Cross-product (skew-symmetric) matrix: skew(a) * b == a.cross(b).
inline Mat3 skew(const Vec3& a) {
  Mat3 s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

/// Inverse of skew() on the skew-symmetric part of m: vee(skew(a)) == a.
inline Vec3 vee(const Mat3& m) {
  return Vec3(0.5 * (m(2, 1) - m(1, 2)), 0.5 * (m(0, 2) - m(2, 0)), 0.5 * (m(1, 0) - m(0, 1)));
}

}  // namespace ridesense
