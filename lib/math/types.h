// Small fixed-size linear-algebra aliases used across ridesense.
#pragma once

#include <limits>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ridesense {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;

/// A quiet NaN: the value of what does not apply or was not computed.
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Standard gravitational acceleration used by default [m/s^2].
inline constexpr double kStandardGravity = 9.81;

/// Cross-product (skew-symmetric) matrix: skew(a) * b == a.cross(b).
inline Mat3 skew(const Vec3& a) {
  Mat3 s;
  s << 0.0, -a.z(), a.y(), a.z(), 0.0, -a.x(), -a.y(), a.x(), 0.0;
  return s;
}

}  // namespace ridesense
