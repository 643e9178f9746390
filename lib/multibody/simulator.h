// Time integration of the 14-dof reference vehicle with SUNDIALS CVODE (SPEC section 3,
// "Integration"). This file and simulator.cpp are the only places that touch N_Vector.
//
// State y = [z_ref (14), z_ref_dot (14)], and with tangential tyre forces on either axle
// (vehicle::VehicleParameters::has_horizontal_tyres, multibody/tyre_horizontal.h) the contact-patch
// deflections [d_x, d_y] of FL, FR, RL, RR (8, m; zero at the start; a corner without them keeps
// zero). Output every settings.output_step exactly (t = k dt): z, z_dot from CVODE's interpolant;
// z_ddot from its derivative after a step of order >= 2 no shorter than output_step (else, and at
// breakpoints and contact transitions, from a full model evaluation); docs/model.md.
// The integrator stops at every breakpoint of the road input (dz_r/dt jumps there) and locates
// each tyre's contact transitions by root finding on K_t (r_u - r_l) + B_t (z_r_dot - z_i_dot);
// it restarts (CVodeReInit) at each of them, so no step straddles a kink of the force law.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "multibody/static_equilibrium.h"
#include "multibody/vehicle_model.h"
#include "vehicle/scenario.h"
#include "vehicle/simulation.h"

namespace ridesense::multibody {

/// One 1 kHz truth sample. Frames: world W unless noted; units SI.
struct TruthSample {
  double time = 0;                 ///< [s]
  GenVec z = GenVec::Zero();       ///< z_ref (eq. 2)
  GenVec z_dot = GenVec::Zero();
  GenVec z_ddot = GenVec::Zero();
  std::array<double, 4> strut_length{}, strut_rate{}, strut_force{};  ///< [m, m/s, N]
  std::array<double, 4> contact_height{}, contact_rate{};             ///< z_r, z_r_dot [m, m/s]
  std::array<double, 4> loaded_radius{}, tyre_force{};                ///< r_l [m], F_z [N]
  /// Tangential tyre forces F_x, F_y [N] on the wheel and contact-patch deflections d_x, d_y [m],
  /// tyre axes (tyre_horizontal.h); zero for an axle without them.
  std::array<double, 4> tyre_force_longitudinal{}, tyre_force_lateral{};
  std::array<double, 4> tyre_deflection_longitudinal{}, tyre_deflection_lateral{};
  Vec3 chassis_acceleration = Vec3::Zero();      ///< a_G [m/s^2], world
  Vec3 chassis_angular_velocity = Vec3::Zero();  ///< omega [rad/s], world
  double constraint_residual = 0;  ///< max |Phi| [m]
  double energy = 0;               ///< kinetic + potential [J] (gravity zero at z = 0; tread E_t included)
};

/// CVODE statistics of one run.
struct SolverStatistics {
  long steps = 0, rhs_evaluations = 0, linear_setups = 0, error_test_failures = 0;
  long nonlinear_failures = 0, root_returns = 0, restarts = 0;
  double last_step = 0;  ///< [s]
};

struct SimulationResult {
  bool ok = false;
  std::string error;        ///< on failure: flag name, time reached and statistics
  double time_reached = 0;  ///< [s]
  std::vector<TruthSample> samples;
  SolverStatistics statistics;
  int contact_losses = 0;   ///< number of times any tyre force reached zero from above
};

/// Called after each output sample; return false to cancel the run (error "cancelled").
using ProgressCallback = std::function<bool(double time, double duration)>;

/// Integrates from (z0, z0_dot) at t = 0 to `duration` over `road` (contact-patch deflections,
/// if the vehicle has them, from zero).
SimulationResult simulate(const VehicleModel& model, const vehicle::RoadInput& road,
                          const GenVec& z0, const GenVec& z0_dot, double duration,
                          const vehicle::SimulationSettings& settings,
                          const ProgressCallback& progress = {});

/// The paper's run: static equilibrium at the scenario's speed, then simulate() over its road.
/// `equilibrium` (optional) receives the starting point.
SimulationResult simulate_scenario(const VehicleModel& model, const vehicle::Scenario& scenario,
                                   const vehicle::SimulationSettings& settings,
                                   StaticEquilibrium* equilibrium = nullptr,
                                   const ProgressCallback& progress = {});

}  // namespace ridesense::multibody
