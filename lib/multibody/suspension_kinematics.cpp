#include "multibody/suspension_kinematics.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "math/demand.h"

namespace ridesense::multibody {
namespace {

using I = CornerIndex;

/// Largest step of the position-problem continuation between two evaluated travels [m]: small
/// enough that the warm start is always in Newton's basin of the design assembly branch.
constexpr double kMaxContinuationStep = 0.01;


std::string travel_context(int corner, double travel) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "corner %s, travel %+.6g m",
                vehicle::kCornerNames[corner], travel);
  return buffer;
}

/// Axle angle about the world x axis [rad].
double axle_angle_about_x(const CornerState& cs) {
  return std::atan2(cs.x[I::kU + 2], cs.x[I::kU + 1]);
}

/// The static reference of one corner: what the shifts and camber change are measured from.
struct StaticReference {
  double wheel_x = 0, wheel_y = 0, axle_angle = 0;
};

class CornerTraveller {
 public:
  CornerTraveller(const VehicleModel& model, const StaticEquilibrium& eq, int corner,
                  const VehicleData& data_at_eq, const StaticReference& reference)
      : model_(model), eq_(eq), corner_(corner), data_(data_at_eq), reference_(reference) {}

  /// Evaluates the point at `travel`, continuing the position problem from the last travel.
  CornerTravelPoint evaluate_at(double travel) {
    const int steps = static_cast<int>(std::ceil(std::abs(travel - last_travel_) /
                                                 kMaxContinuationStep));
    for (int k = 1; k < steps; ++k) {
      const double t = last_travel_ + (travel - last_travel_) * k / steps;
      run(t, travel, EvaluationLevel::kPosition);
    }
    run(travel, travel, EvaluationLevel::kDynamics);
    last_travel_ = travel;
    return point(travel);
  }

 private:
  /// One evaluation at `travel` on the way to the requested point `target`.
  void run(double travel, double target, EvaluationLevel level) {
    GenVec z = eq_.z;
    z[Coord::wheel_z(corner_)] += travel;
    const EvaluationStatus status = evaluate(model_, data_, z, GenVec::Zero(), vehicle::kFlatRoad, level);
    if (status != EvaluationStatus::kOk) {
      std::string message = "sweep_corner_travel: " + travel_context(corner_, travel);
      if (travel != target) {
        char buffer[64];
        std::snprintf(buffer, sizeof buffer, " (continuing towards %+.6g m)", target);
        message += buffer;
      }
      message += std::string(": ") + to_string(status);
      if (status == EvaluationStatus::kPositionProblemFailed)
        message += " (travel beyond what the suspension mechanism allows?)";
      throw std::runtime_error(message);
    }
  }

  CornerTravelPoint point(double travel) const {
    const CornerState& cs = data_.corners[corner_];
    const auto dl_row = cs.r.row(I::kDl);
    CornerTravelPoint p;
    p.travel = travel;
    p.strut_length = cs.strut_length;
    p.motion_ratio = dl_row[Coord::kZ];
    p.wheel_rate_ratio = dl_row[Coord::wheel_z(corner_)];
    p.roll_lever = dl_row[Coord::kRoll] / p.motion_ratio;
    p.pitch_lever = dl_row[Coord::kPitch] / p.motion_ratio;
    p.wheel_centre_lateral_shift = cs.x[I::kWy] - reference_.wheel_y;
    p.wheel_centre_longitudinal_shift = cs.x[I::kWx] - reference_.wheel_x;
    p.camber_change = axle_angle_about_x(cs) - reference_.axle_angle;
    p.mass_matrix = data_.mass_matrix;
    p.mass_matrix_inverse = data_.mass_factor.solve(GenMat::Identity());
    return p;
  }

  const VehicleModel& model_;
  const StaticEquilibrium& eq_;
  const int corner_;
  VehicleData data_;
  const StaticReference reference_;
  double last_travel_ = 0.0;
};

}  // namespace

std::vector<CornerTravelPoint> sweep_corner_travel(const VehicleModel& model,
                                                   const StaticEquilibrium& eq, int corner,
                                                   double travel_min, double travel_max,
                                                   int points) {
  RIDESENSE_DEMAND(corner >= 0 && corner < vehicle::kNumCorners,
                   "sweep_corner_travel: corner " + std::to_string(corner) + " is not in 0..3 (FL, FR, RL, RR)");
  if (points < 2)
    throw std::invalid_argument("sweep_corner_travel: points = " + std::to_string(points) +
                                ", expected at least 2");
  if (!std::isfinite(travel_min) || !std::isfinite(travel_max) || !(travel_min < travel_max))
    throw std::invalid_argument("sweep_corner_travel: travel range [" +
                                std::to_string(travel_min) + ", " + std::to_string(travel_max) +
                                "] m is not a finite interval with min < max");
  if (!eq.converged)
    throw std::invalid_argument(
        "sweep_corner_travel: the static equilibrium passed in did not converge");

  // The static pose itself: the warm start for both directions and the reference of the shifts.
  VehicleData data_at_eq(model);
  const EvaluationStatus status =
      evaluate(model, data_at_eq, eq.z, GenVec::Zero(), vehicle::kFlatRoad, EvaluationLevel::kPosition);
  if (status != EvaluationStatus::kOk)
    throw std::runtime_error("sweep_corner_travel: " + travel_context(corner, 0.0) + ": " +
                             to_string(status) + " at the static equilibrium");
  const CornerState& cs_static = data_at_eq.corners[corner];
  StaticReference reference;
  reference.wheel_x = cs_static.x[I::kWx];
  reference.wheel_y = cs_static.x[I::kWy];
  reference.axle_angle = axle_angle_about_x(cs_static);

  std::vector<CornerTravelPoint> result(points);
  const double spacing = (travel_max - travel_min) / (points - 1);
  auto travel_of = [&](int k) { return k == points - 1 ? travel_max : travel_min + k * spacing; };
  // Bump side outwards from the static pose, then rebound side, each from the static pose.
  CornerTraveller bump(model, eq, corner, data_at_eq, reference);
  for (int k = 0; k < points; ++k)
    if (travel_of(k) >= 0.0) result[k] = bump.evaluate_at(travel_of(k));
  CornerTraveller rebound(model, eq, corner, data_at_eq, reference);
  for (int k = points - 1; k >= 0; --k)
    if (travel_of(k) < 0.0) result[k] = rebound.evaluate_at(travel_of(k));
  return result;
}

}  // namespace ridesense::multibody
