#include "estimation/smoother.h"

#include <cstdio>

#include "math/demand.h"

namespace ridesense::estimation {

void smooth_rts(const reduced::ReducedModel& model, const EkfSettings& settings, const FilterOutput& filtered,
                const FilterCheckpoints& checkpoints, SmootherOutput* output) {
  SmootherOutput& out = *output;
  out.ok = true;
  out.error.clear();
  out.state.clear();
  out.variance.clear();
  if (!filtered.ok) {
    out.ok = false;
    out.error = "the filter stopped (" + filtered.error + "): not smoothed";
    return;
  }
  if (!filtered.restart_time.empty()) {  // the time updates do not chain across a restart
    char b[96];
    std::snprintf(b, sizeof b, "the filter restarted at t = %.4f s: not smoothed", filtered.restart_time.front());
    out.ok = false;
    out.error = b;
    return;
  }
  const long samples = static_cast<long>(filtered.state.size());
  const std::size_t count = checkpoints.step.size();
  RIDESENSE_DEMAND(samples > 0 && filtered.time.size() == filtered.state.size(),
                   "smooth_rts: " + std::to_string(filtered.time.size()) + " times for " +
                       std::to_string(filtered.state.size()) + " filtered states");
  RIDESENSE_DEMAND(count > 0 && checkpoints.state.size() == count && checkpoints.covariance.size() == count &&
                       checkpoints.step.front() == 0 && checkpoints.step.back() < samples,
                   "smooth_rts: checkpoints that do not fit a filter output of " + std::to_string(samples) + " samples");
  out.state.resize(samples);
  out.variance.resize(samples);
  const StateMat q = 0.5 * (settings.process_noise + settings.process_noise.transpose());  // as Ekf's
  // One segment at a time, from the last: the checkpoint at step s, the time updates s+1 .. e
  // recomputed (e the next checkpoint's step, or the last sample), then the RTS steps e-1 .. s.
  // prior[i], jacobian[i]: x_s+i|s+i-1, P_s+i|s+i-1 and A_s+i (i >= 1).
  std::vector<reduced::StateVec> prior_state;
  std::vector<StateMat> prior_covariance, jacobian;
  TimeUpdateFactors factors;
  RtsStep<reduced::kStateSize> rts;
  reduced::StateVec x_s;
  StateMat p_s;
  for (std::size_t c = count; c-- > 0;) {
    const long s = checkpoints.step[c];
    const long e = c + 1 < count ? checkpoints.step[c + 1] : samples - 1;
    RIDESENSE_DEMAND(e > s || c + 1 == count, "smooth_rts: checkpoint steps not increasing");
    RIDESENSE_DEMAND(checkpoints.state[c] == filtered.state[static_cast<std::size_t>(s)],
                     "smooth_rts: checkpoint at step " + std::to_string(s) + " is not the filter's state there");
    const std::size_t len = static_cast<std::size_t>(e - s);
    const StateMat p_c = unpack_symmetric(checkpoints.covariance[c]);
    prior_state.resize(len + 1);
    prior_covariance.resize(len + 1);
    jacobian.resize(len + 1);
    for (std::size_t i = 1; i <= len; ++i) {
      const reduced::StateVec& x = i == 1 ? checkpoints.state[c] : prior_state[i - 1];
      prior_state[i] = propagate(model, x, settings.time_step, &jacobian[i], &factors, settings.variant);
      prior_covariance[i] = i == 1 ? p_c : prior_covariance[i - 1];
      propagate_covariance(factors, &prior_covariance[i], &q);  // the filter's own P- (eq. 49)
      // Between updates the filter's estimate is its prior; at e (an update) it is not.
      const bool no_update_at = i < len || c + 1 == count;
      RIDESENSE_DEMAND(!no_update_at || prior_state[i] == filtered.state[static_cast<std::size_t>(s) + i],
                       "smooth_rts: the recomputed time update differs from the filter's at step " +
                           std::to_string(s + static_cast<long>(i)) + " (other model or settings than the filter's)");
    }
    if (c + 1 == count) {  // the last sample: smoothed = filtered
      x_s = len == 0 ? checkpoints.state[c] : prior_state[len];
      p_s = len == 0 ? p_c : prior_covariance[len];
      out.state[static_cast<std::size_t>(e)] = x_s;
      out.variance[static_cast<std::size_t>(e)] = p_s.diagonal();
    }
    for (std::size_t i = len; i-- > 0;) {
      const std::size_t n = static_cast<std::size_t>(s) + i;
      const reduced::StateVec& x_f = i == 0 ? checkpoints.state[c] : prior_state[i];
      const StateMat& p_f = i == 0 ? p_c : prior_covariance[i];
      if (!rts.apply(x_f, p_f, jacobian[i + 1], prior_state[i + 1], prior_covariance[i + 1], &x_s, &p_s)) {
        char b[160];
        std::snprintf(b, sizeof b, "RTS smoother: prior covariance not positive definite at t = %.4f s",
                      filtered.time[n + 1]);
        out.ok = false;
        out.error = b;
        return;
      }
      out.state[n] = x_s;
      out.variance[n] = p_s.diagonal();
    }
  }
}

SmootherOutput smooth_rts(const reduced::ReducedModel& model, const EkfSettings& settings,
                          const FilterOutput& filtered, const FilterCheckpoints& checkpoints) {
  SmootherOutput out;
  smooth_rts(model, settings, filtered, checkpoints, &out);
  return out;
}

const std::vector<std::string>& smoother_names() {
  static const std::vector<std::string> names = {"none", "rts"};
  return names;
}

}  // namespace ridesense::estimation
