// One estimator over one run: time updates at 1 kHz, measurement updates at 250 Hz.
#pragma once

#include <string>
#include <vector>

#include "estimation/ekf.h"

namespace ridesense::estimation {

struct FilterOutput {
  bool ok = true;
  std::string error;                        ///< why the filter stopped (the run is then partial)
  std::vector<double> time;                 ///< [s], every time update (1 kHz), from t = 0
  std::vector<reduced::StateVec> state;     ///< x_hat after the step (and update, if any)
  std::vector<reduced::StateVec> variance;  ///< diag P
  std::vector<double> update_time;          ///< [s] of each measurement update
  std::vector<MeasVec> innovation, innovation_variance;
  std::vector<double> nis;
};

/// Runs `steps` time updates; after every settings.update_every-th one, a measurement update with
/// measurements[step / update_every] (measurement 0 belongs to t = 0 and is not used).
FilterOutput run_filter(const reduced::ReducedModel& model, const EkfSettings& settings,
                        const std::vector<MeasVec>& measurements, long steps);

}  // namespace ridesense::estimation
