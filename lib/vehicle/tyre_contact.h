// The vertical tyre's contact function (paper eq. 6), the one definition of the multibody model
// (its forces) and of its simulator (the contact-loss roots CVODE finds).
#pragma once

#include "vehicle/parameters.h"

namespace ridesense::vehicle {

/// K_t (r_u - r_l) + B_t (zr_dot - z_i_dot) [N] (eq. 6), with the loaded radius r_l = z_i - z_r
/// [m], the road's rate zr_dot and the wheel centre's vertical rate z_i_dot [m/s], all in ISO
/// 8855. The tyre force is max(0, it): the tyre leaves the road where it falls to zero.
inline double tyre_contact_function(const AxleParameters& axle, double loaded_radius,
                                    double road_rate, double wheel_rate) {
  return axle.tyre_stiffness * (axle.tyre_unloaded_radius - loaded_radius) +
         axle.tyre_damping * (road_rate - wheel_rate);
}

}  // namespace ridesense::vehicle
