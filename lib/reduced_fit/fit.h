// fitmodel: every coefficient of the reduced model from the multibody model itself (paper
// sections 3.1-3.3; SPEC section 6), by library calls, not from the dynamic runs:
//   - static equilibrium; Q_g = R_st^T Qbar_g (eq. 15); M_r^-1 at static equilibrium;
//   - lever arms a_i, b_i from the R matrix at static equilibrium (eqs. 27-28);
//   - MR_i and the selected M_r^-1 entries as second-order polynomials of dl_i from isolated
//     suspension deflection changes with the chassis held (Figs. 4-5, eqs. 37-42), each forced
//     through its static-equilibrium value so that the reduced model is exact there;
//   - f*: dl_i as a full quadratic of (z_CG, phi, theta, z_i) over an extended domain of the
//     position problem (chassis position and attitude varied too), with its residual variance.
// M_r is the 7x7 block of the 14-dof mass matrix on the ride coordinates: the 14-dof model with
// x, y, psi and the spins held (paper eqs. 8-11).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "multibody/vehicle_model.h"
#include "reduced/reduced_model.h"

namespace ridesense::reduced {

struct FitOptions {
  double travel_min = -0.08;   ///< [m] isolated wheel travel from static equilibrium (rebound < 0)
  double travel_max = 0.08;    ///< [m]
  int travel_points = 33;
  // f* sampling box: half-widths around static equilibrium.
  double constraint_heave = 0.04;  ///< z_CG [m]
  double constraint_roll = 0.03;   ///< phi [rad]
  double constraint_pitch = 0.03;  ///< theta [rad]
  double constraint_wheel = 0.06;  ///< z_i [m]
  int constraint_samples = 1500;
  std::uint64_t seed = 20260183;

  /// Empty if valid, else a one-line reason naming the fitmodel flag and the value:
  /// "--travel-points: must be >= 5 (got 1)".
  std::string validate() const;
};

/// One multibody sample against its fitted polynomial (for plots, scripts/plot_fit.py).
struct FitSample {
  int corner = 0;
  double travel = 0, strut_length = 0;
  std::string quantity;  ///< motion_ratio, minv_zcg, minv_phi, minv_theta, minv_wheel
  double multibody = 0, polynomial = 0;
};

struct CornerFitResiduals {
  double motion_ratio_rms = 0, motion_ratio_max = 0;
  std::array<double, 4> inverse_mass_rms{}, inverse_mass_max{};  ///< z_CG, phi, theta, wheel
  double constraint_rms = 0, constraint_max = 0;
  int constraint_failed_samples = 0;  ///< box points where the position problem did not converge
};

struct FitResult {
  ReducedModelParameters parameters;
  std::array<CornerFitResiduals, 4> residuals;
  std::vector<FitSample> samples;
};

/// Fits the reduced model; throws std::runtime_error if the multibody model cannot be evaluated
/// where the options ask (e.g. travel beyond the mechanism) and std::invalid_argument for bad
/// options.
FitResult fit_reduced_model(const multibody::VehicleModel& model, const FitOptions& options = {});

/// The 7x7 ride block of a 14-dof matrix (rows and columns z_CG, phi, theta, z_FL..z_RR).
Mat7 ride_block(const multibody::GenMat& m);

}  // namespace ridesense::reduced
