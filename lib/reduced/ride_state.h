// The 30-entry state of the estimator (paper eq. 53), shared by the reduced model and the EKF:
//   x = [z_dot (7), dl_dot (4), zr_dot (4), z (7), dl (4), zr (4)]
// with z = [z_CG, phi, theta, z_FL, z_FR, z_RL, z_RR] (eq. 8) [m, rad, rad, m x4], dl the strut
// lengths [m] and zr the contact-point heights [m], corners FL FR RL RR; rates in /s.
#pragma once

#include <array>

#include <Eigen/Core>

namespace ridesense::reduced {

inline constexpr int kRideDof = 7;
inline constexpr int kStateSize = 30;

using Vec4 = Eigen::Matrix<double, 4, 1>;
using Vec7 = Eigen::Matrix<double, kRideDof, 1>;
using Mat7 = Eigen::Matrix<double, kRideDof, kRideDof>;
using StateVec = Eigen::Matrix<double, kStateSize, 1>;

/// Offsets of the blocks of x (eq. 53).
struct StateIndex {
  static constexpr int kZDot = 0;    ///< z_dot, 7
  static constexpr int kDlDot = 7;   ///< dl_dot, 4
  static constexpr int kZrDot = 11;  ///< zr_dot, 4
  static constexpr int kZ = 15;      ///< z, 7
  static constexpr int kDl = 22;     ///< dl, 4
  static constexpr int kZr = 26;     ///< zr, 4
  /// Offsets inside z (eq. 8).
  static constexpr int kZcg = 0, kRoll = 1, kPitch = 2, kWheel = 3;
};
static_assert(StateIndex::kZr + 4 == kStateSize, "state layout of eq. 53");

/// Names of the 30 entries, in order (for files and tables).
const std::array<const char*, kStateSize>& state_names();
/// Units of the 30 entries.
const std::array<const char*, kStateSize>& state_units();

/// Named views of a state vector.
struct RideState {
  StateVec x = StateVec::Zero();
  auto z_dot() { return x.segment<7>(StateIndex::kZDot); }
  auto dl_dot() { return x.segment<4>(StateIndex::kDlDot); }
  auto zr_dot() { return x.segment<4>(StateIndex::kZrDot); }
  auto z() { return x.segment<7>(StateIndex::kZ); }
  auto dl() { return x.segment<4>(StateIndex::kDl); }
  auto zr() { return x.segment<4>(StateIndex::kZr); }
  auto z_dot() const { return x.segment<7>(StateIndex::kZDot); }
  auto dl_dot() const { return x.segment<4>(StateIndex::kDlDot); }
  auto zr_dot() const { return x.segment<4>(StateIndex::kZrDot); }
  auto z() const { return x.segment<7>(StateIndex::kZ); }
  auto dl() const { return x.segment<4>(StateIndex::kDl); }
  auto zr() const { return x.segment<4>(StateIndex::kZr); }
};

}  // namespace ridesense::reduced
