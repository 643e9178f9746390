// Scenarios: the road input under each tyre (paper section 2.2, Fig. 3) and the run settings.
//
// Road input: per wheel the height z_r of an equivalent contact point [m] (world frame, z up),
//   z_r(s) = sign * h * sin(pi (s - s0) / l)   for s0 <= s <= s0 + l, else 0,
// with sign = +1 for a bump and -1 for a pothole, s the distance travelled by that axle. In time,
// the front axle reaches the obstacle at t = obstacle_time and the rear axle one design wheelbase
// later: t_rear = obstacle_time + wheelbase / speed. dz_r/dt is analytic.
//
// Other roads (docs/roads.md): an `events` list, an ISO 8608 random road or a measured profile,
// each a two-track RoadSurface (vehicle/road.h) of the distance x = v (t - arrival_time(corner));
// z_r = h_track(x), dz_r/dt = v dh/dx.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vehicle/road.h"

namespace ridesense::vehicle {

enum class ObstacleShape { kFlat, kBump, kPothole };
/// Which wheels see the obstacle: both (symmetric run), left or right (asymmetric runs).
enum class ObstacleSide { kBoth, kLeft, kRight };

const char* to_string(ObstacleShape shape);
const char* to_string(ObstacleSide side);

/// Which road a scenario runs on.
enum class RoadKind { kHalfSine, kEvents, kIso8608, kProfile };
const char* to_string(RoadKind kind);

/// One run of the reference simulation.
struct Scenario {
  std::string id;                         ///< readable and stable, e.g. bump_v7.5_h0.10_l1.25_left
  double speed = 0.0;                     ///< forward speed v_x [m/s]
  ObstacleShape shape = ObstacleShape::kFlat;
  double height = 0.0;                    ///< h [m], > 0 (sign from the shape)
  double length = 0.0;                    ///< l [m], > 0
  ObstacleSide side = ObstacleSide::kBoth;
  double obstacle_time = 1.0;             ///< time the front axle reaches the obstacle [s]
  double duration = 5.0;                  ///< run length [s]

  // Roads other than the half-sine (road != kHalfSine; shape, height, length and side unused):
  RoadKind road = RoadKind::kHalfSine;
  std::shared_ptr<const RoadSurface> surface;  ///< built by the scenario loader; null when read back
  std::string road_spec;     ///< canonical text of the road's definition (fingerprint, file attribute)
  std::string road_class;    ///< ISO 8608 class letter ("A".."H") of a road given by class, else ""
  double road_gd_n0 = 0.0;   ///< ISO 8608 Gd(n0) [m^3] of an iso8608 road, else 0
  std::uint64_t road_seed = 0;  ///< seed of an iso8608 road
  bool road_symmetric = true;   ///< both tracks identical (an events road on both sides only, ...)
  double road_fade_in = 0.0;    ///< [m] of the road's fade-in from flat (random roads, profiles)

  bool symmetric() const {
    if (road != RoadKind::kHalfSine) return road_symmetric;
    return side == ObstacleSide::kBoth || shape == ObstacleShape::kFlat;
  }
};

/// The paper's readable id: <shape>_v<speed>_h<height>_l<length>_<side>, e.g.
/// "bump_v7.5_h0.10_l1.25_left", "pothole_v10.0_h0.05_l1.00_both". Flat runs: "flat_v<speed>".
/// An ISO 8608 road given by class: iso8608_<class>_v<speed>_s<seed>, e.g. "iso8608_C_v20.0_s1".
std::string make_scenario_id(const Scenario& s);

/// Height and rate of the contact point under one wheel.
struct ContactInput {
  double height = 0.0;  ///< z_r [m]
  double rate = 0.0;    ///< dz_r/dt [m/s]
};

/// Every corner's contact at height 0 and at rest (a flat road): the input of the static
/// equilibrium and of the kinematic sweeps. Indexed by corner (FL FR RL RR).
inline constexpr std::array<ContactInput, 4> kFlatRoad{};

/// Road input of one scenario for a vehicle of the given design wheelbase [m].
class RoadInput {
 public:
  RoadInput(const Scenario& scenario, double wheelbase);

  /// z_r and dz_r/dt under the wheel of `corner` (0..3, FL FR RL RR) at time t [s].
  ContactInput at(int corner, double t) const;

  /// Times [s] in (0, duration) where dz_r/dt is discontinuous (obstacle entry and exit at each
  /// axle; a surface's breakpoints at each axle), sorted: an integrator must stop there rather
  /// than step across.
  std::vector<double> breakpoints() const;

  /// Time the axle of `corner` reaches the obstacle start [s].
  double arrival_time(int corner) const;

 private:
  bool wheel_sees_obstacle(int corner) const;
  Scenario scenario_;
  double wheelbase_;
};

}  // namespace ridesense::vehicle
