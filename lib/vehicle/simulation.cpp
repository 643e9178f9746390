#include "vehicle/simulation.h"

#include <cmath>

namespace ridesense::vehicle {

std::string SimulationSettings::validate() const {
  auto positive = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!positive(output_step)) return "output_step must be a finite number > 0 s";
  if (!positive(relative_tolerance) || relative_tolerance >= 1.0)
    return "relative_tolerance must be in (0, 1)";
  if (!positive(abs_tol_position)) return "abs_tol_position must be a finite number > 0";
  if (!positive(abs_tol_velocity)) return "abs_tol_velocity must be a finite number > 0";
  if (max_steps <= 0) return "max_steps must be > 0";
  if (!std::isfinite(max_step) || max_step < 0.0) return "max_step must be >= 0 (0 = unlimited)";
  return {};
}

}  // namespace ridesense::vehicle
