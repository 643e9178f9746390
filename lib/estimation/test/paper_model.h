// Shared by the estimation tests: the reduced model fitted to the paper's vehicle
// (configs/vehicle.yaml), and a state near its static equilibrium with every entry moved.
#pragma once

#include <cmath>
#include <string>

#include "io/config_loader.h"
#include "multibody/vehicle_model.h"
#include "reduced/reduced_model.h"
#include "reduced_fit/fit.h"

namespace ridesense::estimation::test_support {

/// fitmodel's fit of configs/vehicle.yaml (SI units, the 30-entry state of eq. 53).
inline reduced::ReducedModel fit_paper_reduced_model() {
  const auto vehicle = io::load_vehicle(std::string(RIDESENSE_SOURCE_DIR) + "/configs/vehicle.yaml");
  const multibody::VehicleModel mb(vehicle.parameters);
  return reduced::ReducedModel(reduced::fit_reduced_model(mb).parameters);
}

/// The static state with entry k moved by 0.002 sin(0.9 k + 0.2) (m, rad, m/s, rad/s): every
/// state, velocity and strut length off its rest value, none by much.
inline reduced::StateVec moving_state_of(const reduced::ReducedModel& model) {
  reduced::StateVec x = model.static_state();
  for (int k = 0; k < reduced::kStateSize; ++k) x[k] += 0.002 * std::sin(0.9 * k + 0.2);
  return x;
}

}  // namespace ridesense::estimation::test_support
