#include "reduced/ride_state.h"

namespace ridesense::reduced {

const std::array<const char*, kStateSize>& state_names() {
  static const std::array<const char*, kStateSize> names = {
      "z_CG_dot", "phi_dot", "theta_dot", "z_FL_dot", "z_FR_dot", "z_RL_dot", "z_RR_dot",
      "dl_dot_FL", "dl_dot_FR", "dl_dot_RL", "dl_dot_RR",
      "zr_dot_FL", "zr_dot_FR", "zr_dot_RL", "zr_dot_RR",
      "z_CG", "phi", "theta", "z_FL", "z_FR", "z_RL", "z_RR",
      "dl_FL", "dl_FR", "dl_RL", "dl_RR",
      "zr_FL", "zr_FR", "zr_RL", "zr_RR"};
  return names;
}

const std::array<const char*, kStateSize>& state_units() {
  static const std::array<const char*, kStateSize> units = {
      "m/s", "rad/s", "rad/s", "m/s", "m/s", "m/s", "m/s",
      "m/s", "m/s", "m/s", "m/s",
      "m/s", "m/s", "m/s", "m/s",
      "m", "rad", "rad", "m", "m", "m", "m",
      "m", "m", "m", "m",
      "m", "m", "m", "m"};
  return units;
}

}  // namespace ridesense::reduced
