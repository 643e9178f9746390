// Vehicle parameters of the 14-dof reference model (paper Tables 1-3), in SI units and in the
// internal ISO 8855 body frame B (x forward, y left, z up, origin at the chassis centre of gravity
// at the design position). Loaders convert from the paper's frame (x rearward, y right) once.
#pragma once

#include <array>
#include <string>

#include "math/types.h"

namespace ridesense::vehicle {

/// Corner order everywhere: FL, FR, RL, RR.
enum class Corner : int { kFrontLeft = 0, kFrontRight = 1, kRearLeft = 2, kRearRight = 3 };
inline constexpr int kNumCorners = 4;
inline constexpr std::array<const char*, kNumCorners> kCornerNames = {"FL", "FR", "RL", "RR"};

inline bool is_front(int corner) { return corner < 2; }
inline bool is_left(int corner) { return corner % 2 == 0; }

/// Suspension hardpoints of one corner [m], frame B. Names follow paper Table 1.
struct Hardpoints {
  Vec3 wheel_centre = Vec3::Zero();
  Vec3 lca_front = Vec3::Zero();   ///< lower control arm, front inner pivot (chassis)
  Vec3 lca_outer = Vec3::Zero();   ///< lower ball joint (upright)
  Vec3 lca_rear = Vec3::Zero();    ///< lower control arm, rear inner pivot (chassis)
  Vec3 uca_front = Vec3::Zero();   ///< upper control arm, front inner pivot (chassis)
  Vec3 uca_outer = Vec3::Zero();   ///< upper ball joint (upright)
  Vec3 uca_rear = Vec3::Zero();    ///< upper control arm, rear inner pivot (chassis)
  Vec3 tierod_inner = Vec3::Zero();  ///< chassis side (steering locked)
  Vec3 tierod_outer = Vec3::Zero();  ///< upright side
  Vec3 strut_lower_mount = Vec3::Zero();  ///< on the lower control arm
  Vec3 strut_top_mount = Vec3::Zero();    ///< on the chassis

  /// The mirror image through the x-z plane (y -> -y): left corner -> right corner.
  Hardpoints mirrored() const;
};

/// Mass [kg] and principal moments of inertia [kg m^2] about the body's mass centre, in axes
/// parallel to the vehicle axes B at the design position (paper Table 2).
struct BodyInertia {
  double mass = 0.0;
  Vec3 moments = Vec3::Zero();  ///< (Ixx, Iyy, Izz)
};

/// Parameters shared by the two corners of an axle (paper Tables 1-3).
struct AxleParameters {
  Hardpoints left_hardpoints;   ///< left corner, frame B; the right corner is the mirror image
  BodyInertia suspension;       ///< upright ("suspension" body): mass centre at the wheel centre
  BodyInertia wheel;            ///< wheel: mass centre at the wheel centre, spin axis local y
  double spring_stiffness = 0.0;      ///< K_s [N/m]
  double spring_damping = 0.0;        ///< B_s [N s/m]
  double spring_natural_length = 0.0; ///< dl0 [m], strut length at zero spring force
  double tyre_stiffness = 0.0;        ///< K_t [N/m]
  double tyre_damping = 0.0;          ///< B_t [N s/m]
  double tyre_unloaded_radius = 0.0;  ///< r_u [m]
};

/// The whole vehicle.
struct VehicleParameters {
  std::string name;
  double gravity = kStandardGravity;  ///< [m/s^2], acts along -z of the world frame
  BodyInertia chassis;
  AxleParameters front;
  AxleParameters rear;

  const AxleParameters& axle(int corner) const { return is_front(corner) ? front : rear; }
  /// Hardpoints of a corner in frame B (right corners mirrored from the left).
  Hardpoints hardpoints(int corner) const;
  /// Design wheelbase: x(front wheel centre) - x(rear wheel centre) [m].
  double wheelbase() const;
  /// Total mass of all bodies [kg].
  double total_mass() const;
};

}  // namespace ridesense::vehicle
