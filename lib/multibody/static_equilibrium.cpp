#include "multibody/static_equilibrium.h"

#include <cmath>

#include <Eigen/LU>

namespace ridesense::multibody {
namespace {

using Vec7 = Eigen::Matrix<double, 7, 1>;
using Mat7 = Eigen::Matrix<double, 7, 7>;

bool ride_forces(const VehicleModel& model, VehicleData& data, const GenVec& z, Vec7* q) {
  if (evaluate(model, data, z, GenVec::Zero(), vehicle::kFlatRoad) != EvaluationStatus::kOk) return false;
  for (int k = 0; k < 7; ++k) (*q)[k] = data.force_total[kRideCoordinates[k]];
  return true;
}

}  // namespace

StaticEquilibrium solve_static_equilibrium(const VehicleModel& model, VehicleData& data,
                                           const StaticEquilibriumOptions& options) {
  const vehicle::VehicleParameters& par = model.parameters();
  StaticEquilibrium result;
  GenVec z = GenVec::Zero();
  // Start: tyres just touching, chassis at its design height above the wheel centres.
  double mean_design_height = 0.0;
  for (int i = 0; i < vehicle::kNumCorners; ++i) {
    z[Coord::wheel_z(i)] = par.axle(i).tyre_unloaded_radius;
    mean_design_height += model.corner(i).design_wheel_height / vehicle::kNumCorners;
  }
  z[Coord::kZ] = par.front.tyre_unloaded_radius - mean_design_height;
  data.reset(model);

  Vec7 q;
  if (!ride_forces(model, data, z, &q)) return result;
  double norm = q.cwiseAbs().maxCoeff();
  for (int it = 0; it < options.max_iterations && norm > options.force_tolerance; ++it) {
    // Central-difference Jacobian dQ/dz over the ride coordinates.
    Mat7 jac;
    const double h = 1e-6;
    bool ok = true;
    for (int k = 0; k < 7 && ok; ++k) {
      GenVec zp = z, zm = z;
      zp[kRideCoordinates[k]] += h;
      zm[kRideCoordinates[k]] -= h;
      Vec7 qp = Vec7::Zero(), qm = Vec7::Zero();
      ok = ride_forces(model, data, zp, &qp) && ride_forces(model, data, zm, &qm);
      jac.col(k) = (qp - qm) / (2.0 * h);
    }
    if (!ok) return result;
    const Vec7 step = jac.fullPivLu().solve(-q);
    double lambda = 1.0;
    bool accepted = false;
    for (int half = 0; half < 30; ++half) {
      GenVec trial = z;
      for (int k = 0; k < 7; ++k) trial[kRideCoordinates[k]] += lambda * step[k];
      Vec7 qt;
      if (ride_forces(model, data, trial, &qt) && qt.cwiseAbs().maxCoeff() < norm) {
        z = trial;
        q = qt;
        norm = qt.cwiseAbs().maxCoeff();
        accepted = true;
        break;
      }
      lambda *= 0.5;
    }
    result.iterations = it + 1;
    if (!accepted) break;
  }
  if (!ride_forces(model, data, z, &q)) return result;
  result.z = z;
  result.force_residual = data.force_total.cwiseAbs().maxCoeff();
  result.converged = norm <= options.force_tolerance;
  result.z_dot.setZero();
  result.z_dot[Coord::kX] = options.forward_speed;
  for (int i = 0; i < vehicle::kNumCorners; ++i) {
    const CornerState& corner = data.corners[i];
    const vehicle::AxleParameters& axle = par.axle(i);
    if (!axle.tyre_horizontal.active()) {
      result.z_dot[Coord::spin(i)] = options.forward_speed / corner.loaded_radius;
      continue;
    }
    // Tangential tyre forces measure the slip at the effective rolling radius r_e, along the
    // chassis heading x (tyre_horizontal.h): v_s,x = v_x - r_e n spin_rate = 0, n = |u x e_z|.
    const double r_e =
        effective_rolling_radius(axle.tyre_horizontal, axle.tyre_unloaded_radius, corner.loaded_radius);
    const double n = std::hypot(corner.x[CornerIndex::kU], corner.x[CornerIndex::kU + 1]);
    result.z_dot[Coord::spin(i)] = options.forward_speed / (r_e * n);
  }
  return result;
}

}  // namespace ridesense::multibody
