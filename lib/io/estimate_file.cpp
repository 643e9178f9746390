// Writer and reader of the estimate file (io/estimate_file.h).
#include "io/estimate_file.h"

#include <stdexcept>

#include "fileio/hdf5_file.h"

namespace ridesense::io {

using estimation::Component;

void write_estimate_file(const std::string& path, const estimation::FilterOutput& out,
                         const estimation::MeasurementSet& set, const EstimateProvenance& provenance,
                         bool states_only, const estimation::SmootherOutput* smoothed,
                         const std::string& smoother, EstimateFileSync sync) {
  if (!out.ok) throw std::runtime_error(path + ": the filter stopped (" + out.error + "); not written as complete");
  if (smoothed && !smoothed->ok)
    throw std::runtime_error(path + ": the smoother stopped (" + smoothed->error + "); not written as complete");
  if (smoothed && (smoother.empty() || smoother == "none"))
    throw std::invalid_argument(path + ": smoothed states without a smoother's name");
  Hdf5WriteOptions file_options;
  file_options.sync_to_disk = sync == EstimateFileSync::kEachFile;
  Hdf5Writer w(path, file_options);
  w.set_format(kEstimateFormat, kEstimateFormatVersion);
  w.set_attribute("/", "scenario_id", provenance.scenario_id);
  w.set_attribute("/", "estimator", provenance.estimator);
  w.set_attribute("/", "reference_file", provenance.reference_file);
  w.set_attribute("/", "reference_fingerprint", provenance.reference_fingerprint);
  w.set_attribute("/", "model_hash", provenance.model_hash);
  w.set_attribute("/", "tuning_hash", provenance.tuning_hash);
  w.set_attribute("/", "tuning_overrides", provenance.tuning_overrides);
  w.set_attribute("/", "imu_noise_scale", provenance.noise.imu);
  w.set_attribute("/", "deflection_noise_scale", provenance.noise.deflection);
  w.set_attribute("/", "contents", states_only ? "states" : "full");
  if (smoothed) w.set_attribute("/", "smoother", smoother);
  if (!out.restart_time.empty()) {  // divergence recoveries (FilterVariant::restart_on_failure)
    w.set_attribute("/", "filter_restarts", static_cast<std::int64_t>(out.restart_time.size()));
    w.set_attribute("/", "filter_first_restart_time", out.restart_time.front());
    w.set_attribute("/", "filter_first_restart_error", out.restart_error.front());
  }
  const std::size_t n = out.time.size();
  std::vector<std::string> names, units;
  for (int k = 0; k < reduced::kStateSize; ++k) {
    names.push_back(reduced::state_names()[k]);
    units.push_back(reduced::state_units()[k]);
  }
  if (out.state.size() != n || (!states_only && out.variance.size() != n))
    throw std::invalid_argument(path + ": " + std::to_string(out.state.size()) + " states and " +
                                std::to_string(out.variance.size()) + " variances for " +
                                std::to_string(n) + " times");
  if (smoothed && (smoothed->state.size() != n || (!states_only && smoothed->variance.size() != n)))
    throw std::invalid_argument(path + ": " + std::to_string(smoothed->state.size()) + " smoothed states and " +
                                std::to_string(smoothed->variance.size()) + " smoothed variances for " +
                                std::to_string(n) + " times");
  std::vector<std::string> var_units;
  for (const auto& u : units) var_units.push_back("(" + u + ")^2");
  // The rows of `rows` (one StateVec per time) as an [n, 30] table at `table`: a vector of
  // fixed-size Eigen vectors is that table, row-major, already (no copy of the run).
  static_assert(sizeof(reduced::StateVec) == reduced::kStateSize * sizeof(double), "StateVec is 30 packed doubles");
  auto write_states = [&](const std::string& table, const std::vector<reduced::StateVec>& rows,
                          const std::vector<std::string>& table_units) {
    w.write_table(table, n, reduced::kStateSize, n ? rows.front().data() : nullptr, names, table_units);
  };
  w.write_table("/estimate/time", n, 1, out.time.data(), {"t"}, {"s"});
  write_states("/estimate/state", out.state, units);
  if (smoothed) write_states("/smoothed/state", smoothed->state, units);
  if (states_only) {
    w.commit();
    return;
  }
  write_states("/estimate/variance", out.variance, var_units);
  if (smoothed) write_states("/smoothed/variance", smoothed->variance, var_units);
  const std::size_t m = out.update_time.size();
  const int rows = set.size();
  std::vector<std::string> meas_names, meas_units;
  for (const auto& r : set.rows) {
    meas_names.push_back(r.name());
    const bool accel = r.component == Component::kAccelerometerLateral || r.component == Component::kAccelerometerVertical;
    const bool gyro = r.component == Component::kGyroscopeRoll || r.component == Component::kGyroscopePitch;
    meas_units.push_back(accel ? "m/s^2" : gyro ? "rad/s" : "m");
  }
  std::vector<double> nu(m * rows), sv(m * rows);
  for (std::size_t k = 0; k < m; ++k)
    for (int j = 0; j < rows; ++j) {
      nu[k * rows + j] = out.innovation[k][j];
      sv[k * rows + j] = out.innovation_variance[k][j];
    }
  std::vector<std::string> sv_units;
  for (const auto& u : meas_units) sv_units.push_back("(" + u + ")^2");
  w.write_table("/innovation/time", m, 1, out.update_time.data(), {"t"}, {"s"});
  w.write_table("/innovation/innovation", m, rows, nu.data(), meas_names, meas_units);
  w.write_table("/innovation/variance", m, rows, sv.data(), meas_names, sv_units);
  w.write_table("/innovation/nis", m, 1, out.nis.data(), {"nis"}, {"-"});
  if (out.sensor_nis.size() == m && out.sensor_rows > 0) {  // the physical sensors' rows alone
    w.write_table("/innovation/nis_sensors", m, 1, out.sensor_nis.data(), {"nis_sensors"}, {"-"});
    w.set_attribute("/innovation/nis_sensors", "rows", out.sensor_rows);
  }
  if (out.nees.size() == m)  // with truth: the NEES of the 30 states after each update
    w.write_table("/innovation/nees", m, 1, out.nees.data(), {"nees"}, {"-"});
  w.commit();
}

namespace {

/// The [rows, 30] table at `table` (columns `names`), one StateVec per row.
std::vector<reduced::StateVec> read_states(const Hdf5Reader& r, const std::string& table, std::size_t rows,
                                           const std::vector<std::string>& names) {
  const Table t = r.read_table(table, reduced::kStateSize, rows, names);
  std::vector<reduced::StateVec> states(t.rows);
  for (std::size_t k = 0; k < t.rows; ++k)
    for (int j = 0; j < reduced::kStateSize; ++j) states[k][j] = t.data[k * reduced::kStateSize + j];
  return states;
}

}  // namespace

EstimateFile read_estimate_file(const std::string& path) {
  const Hdf5Reader r(path);
  r.require_format(kEstimateFormat, kEstimateFormatVersion);
  EstimateFile f;
  f.path = path;
  EstimateProvenance& p = f.provenance;
  p.scenario_id = r.string_attribute("/", "scenario_id");
  p.estimator = r.string_attribute("/", "estimator");
  p.reference_file = r.string_attribute("/", "reference_file");
  p.reference_fingerprint = r.string_attribute("/", "reference_fingerprint");
  p.model_hash = r.string_attribute("/", "model_hash");
  p.tuning_hash = r.string_attribute("/", "tuning_hash");
  p.tuning_overrides = r.string_attribute("/", "tuning_overrides");
  p.noise.imu = r.double_attribute("/", "imu_noise_scale");
  p.noise.deflection = r.double_attribute("/", "deflection_noise_scale");
  std::vector<std::string> names(reduced::state_names().begin(), reduced::state_names().end());
  const Table time = r.read_table("/estimate/time", 1, 0, {"t"});
  f.time = time.data;
  f.state = read_states(r, "/estimate/state", time.rows, names);
  if (r.has_attribute("/", "smoother")) f.smoother = r.string_attribute("/", "smoother");
  if (r.has_attribute("/", "filter_restarts")) {
    f.restarts = r.int_attribute("/", "filter_restarts");
    f.first_restart_time = r.double_attribute("/", "filter_first_restart_time");
    f.first_restart_error = r.string_attribute("/", "filter_first_restart_error");
  }
  if (f.smoother != "none") {
    f.smoothed = read_states(r, "/smoothed/state", time.rows, names);
    f.has_smoothed = true;
  }
  return f;
}

}  // namespace ridesense::io
