#include "reduced_fit/fit.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include <Eigen/Dense>

#include "math/random.h"
#include "multibody/static_equilibrium.h"
#include "multibody/suspension_kinematics.h"

namespace ridesense::reduced {
namespace {

using multibody::Coord;
constexpr std::array<int, 7> kRide = {Coord::kZ, Coord::kRoll, Coord::kPitch, 6, 7, 8, 9};
const std::array<vehicle::ContactInput, 4> kFlat{};

struct Residual {
  double rms = 0, max = 0;
};

void fit_constraints(const multibody::VehicleModel& model, const FitOptions& options,
                     const multibody::StaticEquilibrium& eq, FitResult* result) {
  using Quad = math::MultiQuadratic<4>;
  multibody::VehicleData data(model);
  math::NormalStream random(options.seed);
  const std::array<double, 4> half = result->parameters.constraint_domain;  // set by the caller
  std::array<std::vector<std::array<double, 4>>, 4> inputs;
  std::array<std::vector<double>, 4> outputs;
  std::array<int, 4> failed{};
  for (int n = 0; n < options.constraint_samples; ++n) {
    multibody::GenVec z = eq.z;
    const double dz = half[0] * (2 * random.uniform() - 1);
    const double droll = half[1] * (2 * random.uniform() - 1);
    const double dpitch = half[2] * (2 * random.uniform() - 1);
    std::array<double, 4> dwheel;
    for (double& w : dwheel) w = half[3] * (2 * random.uniform() - 1);
    z[Coord::kZ] += dz;
    z[Coord::kRoll] += droll;
    z[Coord::kPitch] += dpitch;
    for (int i = 0; i < 4; ++i) z[Coord::wheel_z(i)] += dwheel[i];
    data.reset(model);
    const auto status = multibody::evaluate(model, data, z, multibody::GenVec::Zero(), kFlat,
                                            multibody::EvaluationLevel::kPosition);
    for (int i = 0; i < 4; ++i) {
      if (status != multibody::EvaluationStatus::kOk) {
        ++failed[i];
        continue;
      }
      inputs[i].push_back({dz, droll, dpitch, dwheel[i]});
      outputs[i].push_back(data.corners[i].strut_length);
    }
  }
  for (int i = 0; i < 4; ++i) {
    const std::size_t n = outputs[i].size();
    if (n < 4 * static_cast<std::size_t>(Quad::kTerms))
      throw std::runtime_error("too few converged samples for f* of corner " +
                               std::string(vehicle::kCornerNames[i]));
    Eigen::MatrixXd a(n, Quad::kTerms);
    Eigen::VectorXd b(n);
    for (std::size_t k = 0; k < n; ++k) {
      const auto basis = Quad::basis(inputs[i][k]);
      for (int t = 0; t < Quad::kTerms; ++t) a(k, t) = basis[t];
      b[k] = outputs[i][k];
    }
    const Eigen::VectorXd c = a.colPivHouseholderQr().solve(b);
    CornerModel& corner = result->parameters.corners[i];
    for (int t = 0; t < Quad::kTerms; ++t) corner.constraint.c[t] = c[t];
    const Eigen::VectorXd r = b - a * c;
    corner.constraint_residual_variance = r.squaredNorm() / static_cast<double>(n - Quad::kTerms);
    result->residuals[i].constraint_rms = std::sqrt(r.squaredNorm() / n);
    result->residuals[i].constraint_max = r.cwiseAbs().maxCoeff();
    result->residuals[i].constraint_failed_samples = failed[i];
  }
}

}  // namespace

std::string FitOptions::validate() const {
  auto problem = [](const char* flag, const char* rule, double value) {
    char b[160];
    std::snprintf(b, sizeof b, "%s: must be %s (got %g)", flag, rule, value);
    return std::string(b);
  };
  if (!(travel_min < 0.0) || !std::isfinite(travel_min))
    return problem("--travel-min", "a finite number < 0", travel_min);
  if (!(travel_max > 0.0) || !std::isfinite(travel_max))
    return problem("--travel-max", "a finite number > 0", travel_max);
  if (travel_points < 5) return problem("--travel-points", ">= 5", travel_points);
  const std::pair<const char*, double> half_widths[] = {{"--constraint-heave", constraint_heave},
                                                        {"--constraint-roll", constraint_roll},
                                                        {"--constraint-pitch", constraint_pitch},
                                                        {"--constraint-wheel", constraint_wheel}};
  for (const auto& [flag, h] : half_widths)
    if (!(h > 0.0) || !std::isfinite(h)) return problem(flag, "a finite number > 0", h);
  if (constraint_samples < 100) return problem("--constraint-samples", ">= 100", constraint_samples);
  return {};
}

Mat7 ride_block(const multibody::GenMat& m) {
  Mat7 r;
  for (int a = 0; a < 7; ++a)
    for (int b = 0; b < 7; ++b) r(a, b) = m(kRide[a], kRide[b]);
  return r;
}

FitResult fit_reduced_model(const multibody::VehicleModel& model, const FitOptions& options) {
  if (const std::string reason = options.validate(); !reason.empty())
    throw std::invalid_argument(reason);
  FitResult result;
  ReducedModelParameters& p = result.parameters;
  p.constraint_domain = {options.constraint_heave, options.constraint_roll, options.constraint_pitch,
                         options.constraint_wheel};
  multibody::VehicleData data(model);
  const multibody::StaticEquilibrium eq = multibody::solve_static_equilibrium(model, data);
  if (!eq.converged) throw std::runtime_error("no static equilibrium of the vehicle");
  if (multibody::evaluate(model, data, eq.z, multibody::GenVec::Zero(), kFlat) !=
      multibody::EvaluationStatus::kOk)
    throw std::runtime_error("evaluation at static equilibrium failed");
  for (int a = 0; a < 7; ++a) {
    p.gravity_force[a] = data.force_gravity[kRide[a]];  // eq. 15
    p.z_static[a] = eq.z[kRide[a]];
  }
  p.inverse_mass_static = ride_block(data.mass_matrix).inverse();
  p.inverse_mass_static = 0.5 * (p.inverse_mass_static + p.inverse_mass_static.transpose());

  const vehicle::VehicleParameters& par = model.parameters();
  for (int i = 0; i < 4; ++i) {
    CornerModel& c = p.corners[i];
    const multibody::CornerState& cs = data.corners[i];
    const double mr = cs.r(multibody::CornerIndex::kDl, Coord::kZ);
    c.strut_length_static = cs.strut_length;
    c.wheel_height_static = eq.z[Coord::wheel_z(i)];
    c.roll_lever = cs.r(multibody::CornerIndex::kDl, Coord::kRoll) / mr;    // eq. 27
    c.pitch_lever = cs.r(multibody::CornerIndex::kDl, Coord::kPitch) / mr;  // eq. 28
    const vehicle::AxleParameters& axle = par.axle(i);
    c.spring_stiffness = axle.spring_stiffness;
    c.spring_damping = axle.spring_damping;
    c.spring_natural_length = axle.spring_natural_length;
    c.tyre_stiffness = axle.tyre_stiffness;
    c.tyre_damping = axle.tyre_damping;
    c.tyre_unloaded_radius = axle.tyre_unloaded_radius;

    // Isolated deflection changes, chassis held (Figs. 4-5).
    const auto sweep = multibody::sweep_corner_travel(model, eq, i, options.travel_min,
                                                      options.travel_max, options.travel_points);
    const int w = 3 + i;
    std::vector<double> d, mr_values;
    std::array<std::vector<double>, 4> minv_values;  // z_CG, phi, theta, wheel
    for (const auto& point : sweep) {
      const Mat7 minv = ride_block(point.mass_matrix).inverse();
      d.push_back(point.strut_length - c.strut_length_static);
      mr_values.push_back(point.motion_ratio);
      for (int k = 0; k < 3; ++k) minv_values[k].push_back(minv(k, w));
      minv_values[3].push_back(minv(w, w));
    }
    const math::QuadraticFit mr_fit = math::fit_quadratic_through(d, mr_values, mr);
    c.motion_ratio = mr_fit.polynomial;
    result.residuals[i].motion_ratio_rms = mr_fit.rms_residual;
    result.residuals[i].motion_ratio_max = mr_fit.max_abs_residual;
    static const std::array<const char*, 4> names = {"minv_zcg", "minv_phi", "minv_theta", "minv_wheel"};
    for (int k = 0; k < 4; ++k) {
      const double at_static = k < 3 ? p.inverse_mass_static(k, w) : p.inverse_mass_static(w, w);
      const math::QuadraticFit f = math::fit_quadratic_through(d, minv_values[k], at_static);
      (k < 3 ? c.inverse_mass_chassis[k] : c.inverse_mass_wheel) = f.polynomial;
      result.residuals[i].inverse_mass_rms[k] = f.rms_residual;
      result.residuals[i].inverse_mass_max[k] = f.max_abs_residual;
    }
    for (std::size_t n = 0; n < sweep.size(); ++n) {
      result.samples.push_back({i, sweep[n].travel, sweep[n].strut_length, "motion_ratio",
                                mr_values[n], c.motion_ratio(d[n])});
      for (int k = 0; k < 4; ++k) {
        const math::Quadratic& poly = k < 3 ? c.inverse_mass_chassis[k] : c.inverse_mass_wheel;
        result.samples.push_back({i, sweep[n].travel, sweep[n].strut_length, names[k],
                                  minv_values[k][n], poly(d[n])});
      }
    }
  }
  fit_constraints(model, options, eq, &result);
  return result;
}

}  // namespace ridesense::reduced
