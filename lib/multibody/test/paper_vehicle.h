// Test helper: the paper's vehicle as shipped in configs/vehicle.yaml.
#pragma once

#include <string>

#include "io/config_loader.h"
#include "vehicle/parameters.h"

namespace ridesense::testing {

inline vehicle::VehicleParameters paper_vehicle() {
  return io::load_vehicle(std::string(RIDESENSE_SOURCE_DIR) + "/configs/vehicle.yaml").parameters;
}

inline vehicle::VehicleParameters undamped(vehicle::VehicleParameters p) {
  p.front.spring_damping = p.rear.spring_damping = 0.0;
  p.front.tyre_damping = p.rear.tyre_damping = 0.0;
  return p;
}

}  // namespace ridesense::testing
