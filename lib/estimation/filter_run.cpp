#include "estimation/filter_run.h"

namespace ridesense::estimation {

FilterOutput run_filter(const reduced::ReducedModel& model, const EkfSettings& settings,
                        const std::vector<MeasVec>& measurements, long steps) {
  FilterOutput out;
  Ekf ekf(model, settings);
  out.time.reserve(steps + 1);
  out.state.reserve(steps + 1);
  out.variance.reserve(steps + 1);
  auto record = [&]() {
    out.time.push_back(ekf.time());
    out.state.push_back(ekf.state());
    out.variance.push_back(ekf.covariance().diagonal());
  };
  record();
  for (long n = 1; n <= steps; ++n) {
    if (!ekf.predict()) {
      out.ok = false;
      out.error = ekf.error();
      return out;
    }
    if (n % settings.update_every == 0) {
      const std::size_t k = static_cast<std::size_t>(n / settings.update_every);
      if (k >= measurements.size()) break;
      const UpdateResult r = ekf.update(measurements[k]);
      if (!r.ok) {
        out.ok = false;
        out.error = r.error;
        return out;
      }
      out.update_time.push_back(ekf.time());
      out.innovation.push_back(r.innovation);
      out.innovation_variance.push_back(r.innovation_variance);
      out.nis.push_back(r.nis);
    }
    record();
  }
  return out;
}

}  // namespace ridesense::estimation
