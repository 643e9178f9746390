#include "reduced/open_loop.h"

#include <cmath>

namespace ridesense::reduced {
namespace {

using S = StateIndex;
/// The integrated part of the state: z (7), z_dot (7), dl (4).
using Core = Eigen::Matrix<double, 18, 1>;

StateVec assemble(const ReducedModel& model, const vehicle::RoadInput& road, double t,
                  const Core& y, ModelDerivatives* work) {
  StateVec x = StateVec::Zero();
  x.segment<7>(S::kZ) = y.segment<7>(0);
  x.segment<7>(S::kZDot) = y.segment<7>(7);
  x.segment<4>(S::kDl) = y.segment<4>(14);
  for (int i = 0; i < 4; ++i) {
    const vehicle::ContactInput in = road.at(i, t);
    x[S::kZr + i] = in.height;
    x[S::kZrDot + i] = in.rate;
  }
  model.strut_rates(x, work);
  x.segment<4>(S::kDlDot) = work->dl_dot;
  return x;
}

Core derivative(const ReducedModel& model, const vehicle::RoadInput& road, double t, const Core& y) {
  ModelDerivatives work;
  const StateVec x = assemble(model, road, t, y, &work);
  model.accelerations(x, &work);
  Core dy;
  dy.segment<7>(0) = y.segment<7>(7);
  dy.segment<7>(7) = work.z_ddot;
  dy.segment<4>(14) = x.segment<4>(S::kDlDot);
  return dy;
}

}  // namespace

OpenLoopTrajectory simulate_open_loop(const ReducedModel& model, const vehicle::RoadInput& road,
                                      double duration, const OpenLoopOptions& options) {
  OpenLoopTrajectory out;
  const StateVec x0 = model.static_state();
  Core y;
  y.segment<7>(0) = x0.segment<7>(S::kZ);
  y.segment<7>(7) = x0.segment<7>(S::kZDot);
  y.segment<4>(14) = x0.segment<4>(S::kDl);
  const long n = static_cast<long>(std::floor(duration / options.step + 1e-9));
  const double h = options.step / options.substeps;
  out.time.reserve(n + 1);
  out.state.reserve(n + 1);
  ModelDerivatives work;
  for (long k = 0; k <= n; ++k) {
    const double t = k * options.step;
    out.time.push_back(t);
    out.state.push_back(assemble(model, road, t, y, &work));
    if (k == n) break;
    for (int s = 0; s < options.substeps; ++s) {
      const double ts = t + s * h;
      const Core k1 = derivative(model, road, ts, y);
      const Core k2 = derivative(model, road, ts + 0.5 * h, y + 0.5 * h * k1);
      const Core k3 = derivative(model, road, ts + 0.5 * h, y + 0.5 * h * k2);
      const Core k4 = derivative(model, road, ts + h, y + h * k3);
      y += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
  }
  return out;
}

}  // namespace ridesense::reduced
