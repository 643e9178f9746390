// Open-loop simulation of the reduced model driven by a known road input (paper section 3,
// Fig. 7, Table 6): the reduced model's own validation against the multibody reference.
//
// State (z, z_dot, dl); at each evaluation dl_dot = f_c(x) (eq. 43) and z_ddot = f_mb(x)
// (eq. 12) with the road's zr, zr_dot in x. Classical fourth-order Runge-Kutta with a fixed step
// (default 1 ms, the output rate of the reference), starting from the reduced model's static
// equilibrium, which is the reference's (the surrogates are exact there).
#pragma once

#include <vector>

#include "reduced/reduced_model.h"
#include "vehicle/scenario.h"

namespace ridesense::reduced {

struct OpenLoopOptions {
  double step = 1e-3;  ///< output step [s]
  int substeps = 1;    ///< RK4 steps per output step
};

struct OpenLoopTrajectory {
  std::vector<double> time;  ///< [s], k * step
  std::vector<StateVec> state;  ///< the 30-entry state of eq. 53 at each output time
};

OpenLoopTrajectory simulate_open_loop(const ReducedModel& model, const vehicle::RoadInput& road,
                                      double duration, const OpenLoopOptions& options = {});

}  // namespace ridesense::reduced
