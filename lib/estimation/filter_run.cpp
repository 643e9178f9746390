#include "estimation/filter_run.h"

#include <algorithm>

#include <Eigen/Cholesky>

namespace ridesense::estimation {

PackedCovariance pack_lower(const StateMat& p) {
  PackedCovariance packed;
  int k = 0;
  for (int c = 0; c < reduced::kStateSize; ++c)
    for (int r = c; r < reduced::kStateSize; ++r) packed[k++] = p(r, c);
  return packed;
}

StateMat unpack_symmetric(const PackedCovariance& packed) {
  StateMat p;
  int k = 0;
  for (int c = 0; c < reduced::kStateSize; ++c)
    for (int r = c; r < reduced::kStateSize; ++r) p(r, c) = p(c, r) = packed[k++];
  return p;
}

FilterOutput run_filter(const reduced::ReducedModel& model, const EkfSettings& settings,
                        const std::vector<MeasVec>& measurements, long steps) {
  FilterOutput out;
  run_filter(model, settings, measurements, steps, &out);
  return out;
}

void run_filter(const reduced::ReducedModel& model, const EkfSettings& settings,
                const std::vector<MeasVec>& measurements, long steps, FilterOutput* output,
                const TruthStates* truth, FilterCheckpoints* checkpoints) {
  FilterOutput& out = *output;
  out.ok = true;
  out.error.clear();
  out.time.clear();
  out.state.clear();
  out.variance.clear();
  out.update_time.clear();
  out.innovation.clear();
  out.innovation_variance.clear();
  out.nis.clear();
  out.sensor_nis.clear();
  out.sensor_rows = 0;
  out.nees.clear();
  out.restart_time.clear();
  out.restart_error.clear();
  Ekf ekf(model, settings);
  out.time.reserve(steps + 1);
  out.state.reserve(steps + 1);
  out.variance.reserve(steps + 1);
  const std::size_t updates = static_cast<std::size_t>(std::max(0L, steps) / std::max(1, settings.update_every)) + 1;
  out.update_time.reserve(updates);
  out.innovation.reserve(updates);
  out.innovation_variance.reserve(updates);
  out.nis.reserve(updates);
  out.sensor_nis.reserve(updates);
  if (truth) out.nees.reserve(updates);
  auto checkpoint = [&](long n) {
    checkpoints->step.push_back(n);
    checkpoints->state.push_back(ekf.state());
    checkpoints->covariance.push_back(pack_lower(ekf.covariance()));
  };
  if (checkpoints) {
    checkpoints->clear();
    checkpoints->step.reserve(updates);
    checkpoints->state.reserve(updates);
    checkpoints->covariance.reserve(updates);
    checkpoint(0);
  }
  Eigen::LLT<StateMat> llt(reduced::kStateSize);
  auto record = [&]() {
    out.time.push_back(ekf.time());
    out.state.push_back(ekf.state());
    out.variance.push_back(ekf.covariance().diagonal());
  };
  // A failure restarts the filter (the variant's restart_on_failure) or stops the run.
  const auto recovered = [&](const std::string& error) {
    if (!settings.variant.restart_on_failure || out.restart_time.size() >= kMaxFilterRestarts ||
        (!out.restart_time.empty() && ekf.time() - out.restart_time.back() < 0.1)) {
      out.ok = false;
      out.error = error;
      if (!out.restart_time.empty())
        out.error += " (after " + std::to_string(out.restart_time.size()) +
                     (out.restart_time.size() == 1 ? " restart" : " restarts") + " of the filter)";
      return false;
    }
    out.restart_time.push_back(ekf.time());
    out.restart_error.push_back(error);
    ekf.restart();
    return true;
  };
  record();
  for (long n = 1; n <= steps; ++n) {
    if (!ekf.predict()) {
      if (!recovered(ekf.error())) return;
      record();
      continue;
    }
    if (n % settings.update_every == 0) {
      const std::size_t k = static_cast<std::size_t>(n / settings.update_every);
      if (k >= measurements.size()) break;
      const UpdateResult r = ekf.update(measurements[k]);
      if (!r.ok) {
        if (!recovered(r.error)) return;
        record();
        continue;
      }
      out.update_time.push_back(ekf.time());
      out.innovation.push_back(r.innovation);
      out.innovation_variance.push_back(r.innovation_variance);
      out.nis.push_back(r.nis);
      out.sensor_nis.push_back(r.sensor_nis);
      out.sensor_rows = std::max(out.sensor_rows, r.sensor_rows);
      if (checkpoints) checkpoint(n);
      if (truth && static_cast<std::size_t>(n) < truth->size()) {
        llt.compute(ekf.covariance());  // positive definite: checked by the update
        const reduced::StateVec e = ekf.state() - (*truth)[static_cast<std::size_t>(n)];
        out.nees.push_back(e.dot(llt.solve(e)));
      }
    }
    record();
  }
}

}  // namespace ridesense::estimation
