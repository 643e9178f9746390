#include "pipeline/generate.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <set>
#include <stdexcept>
#include <exception>
#include <thread>

#include "io/reference_file.h"
#include "fileio/text_file.h"
#include "pipeline/output_error.h"
#include "math/random.h"
#include <Eigen/SVD>

#include "multibody/static_equilibrium.h"

namespace ridesense::pipeline {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kMaxConditionNumber = 1e4;  ///< of a corner's Phi_q at design

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

RunOutcome run_one(const multibody::VehicleModel& model, const io::LoadedVehicle& vehicle,
                   const io::LoadedSensors& sensors, const io::LoadedScenarios& scenarios,
                   const vehicle::Scenario& scenario, const GenerateOptions& options) {
  RunOutcome out;
  out.id = scenario.id;
  out.path = reference_path(options.output_dir, scenario.id);
  io::ReferenceInputs inputs{&vehicle, &sensors, &scenarios, &scenario, options.noise,
                             math::derive_seed(sensors.parameters.master_seed, scenario.id)};
  const std::string fingerprint = io::reference_fingerprint(inputs);
  if (!options.force) {
    const auto existing = io::existing_reference_fingerprint(out.path);
    if (existing && *existing == fingerprint) {
      out.status = RunStatus::kSkipped;
      out.reason = "complete and up to date";
      return out;
    }
  }
  const auto t0 = Clock::now();
  multibody::StaticEquilibrium eq;
  const multibody::SimulationResult run =
      multibody::simulate_scenario(model, scenario, scenarios.simulation, &eq);
  out.steps = run.statistics.steps;
  out.simulated_time = run.time_reached;
  if (!run.ok) {
    out.status = RunStatus::kFailed;
    out.reason = run.error;
    out.wall_time = seconds_since(t0);
    return out;
  }
  out.contact_losses = run.contact_losses;
  for (const auto& s : run.samples) {
    out.max_constraint_residual = std::max(out.max_constraint_residual, s.constraint_residual);
    out.max_energy_drop = std::max(out.max_energy_drop, run.samples.front().energy - s.energy);
  }
  multibody::SensorSignals signals;
  try {
    signals = multibody::simulate_sensors(run.samples, scenarios.simulation.output_step,
                                          sensors.parameters, vehicle.parameters.gravity,
                                          inputs.seed, options.noise);
  } catch (const std::exception& e) {
    out.status = RunStatus::kFailed;
    out.reason = e.what();
    out.wall_time = seconds_since(t0);
    return out;
  }
  out.wall_time = seconds_since(t0);
  // A failed write is not a failed run: it stops the command (OutputWriteError, exit 1).
  write_output([&] { io::write_reference_file(out.path, inputs, run, eq, signals, out.wall_time); });
  out.status = RunStatus::kDone;
  out.wall_time = seconds_since(t0);
  return out;
}

}  // namespace

std::string GenerateOptions::validate() const {
  if (output_dir.empty()) return "--out: an output folder is required";
  if (jobs < 1) return "--jobs: must be >= 1 (got " + std::to_string(jobs) + ")";
  auto check_scale = [](const char* flag, double s) -> std::string {
    if (std::isfinite(s) && s >= 0.0) return {};
    char b[160];
    std::snprintf(b, sizeof b, "%s: must be a finite number >= 0 (got %g)", flag, s);
    return b;
  };
  for (const std::string& r : {check_scale("--accelerometer-noise-scale", noise.accelerometer),
                               check_scale("--gyroscope-noise-scale", noise.gyroscope),
                               check_scale("--deflection-noise-scale", noise.deflection)})
    if (!r.empty()) return r;
  return {};
}

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::kDone: return "done";
    case RunStatus::kSkipped: return "skipped";
    case RunStatus::kFailed: return "failed";
  }
  return "?";
}

int GenerateSummary::count(RunStatus status) const {
  int n = 0;
  for (const auto& r : runs) n += r.status == status;
  return n;
}

std::string reference_path(const std::string& dir, const std::string& id) {
  return (std::filesystem::path(dir) / (id + ".h5")).string();
}

void check_vehicle_assembles(const io::LoadedVehicle& vehicle) {
  const multibody::VehicleModel model(vehicle.parameters);
  multibody::VehicleData data(model);
  // Link lengths come from the design hardpoints, so the design position always closes; what
  // can go wrong is a mechanism whose constraints are dependent or nearly so (e.g. a tie-rod
  // inner point on the steering axis leaves the upright free to steer, held only by z_i): Phi_x
  // is then singular or ill-conditioned. The paper's corners have a condition number near 30.
  multibody::GenVec z = multibody::GenVec::Zero();
  for (int i = 0; i < vehicle::kNumCorners; ++i) {
    const multibody::CornerGeometry& g = model.corner(i);
    z[multibody::Coord::wheel_z(i)] = g.design_wheel_height;
    multibody::CornerJac phi_x;
    multibody::DrivingJac phi_p;
    multibody::corner_constraint_jacobians(g, g.design_coordinates,
                                           multibody::driving_vector(model, i, z), &phi_x, &phi_p);
    const Eigen::MatrixXd phi_q = phi_x;  // dynamic size: avoids a GCC false warning in Eigen
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(phi_q);
    const double condition = svd.singularValues().maxCoeff() / svd.singularValues().minCoeff();
    if (!(condition < kMaxConditionNumber)) {
      char got[96];
      std::snprintf(got, sizeof got, "condition number of Phi_q %.2g", condition);
      throw io::ConfigError(vehicle.path, 0,
                            std::string(vehicle::is_front(i) ? "front" : "rear") + ".hardpoints_mm",
                            std::string("the suspension of corner ") + vehicle::kCornerNames[i] +
                                " is not a one-degree-of-freedom mechanism (dependent links)",
                            got, "below 1e4 (docs/model.md)");
    }
  }
  const std::array<vehicle::ContactInput, 4> flat{};
  if (multibody::evaluate(model, data, z, multibody::GenVec::Zero(), flat,
                          multibody::EvaluationLevel::kVelocity) != multibody::EvaluationStatus::kOk)
    throw io::ConfigError(vehicle.path, 0, "front.hardpoints_mm / rear.hardpoints_mm",
                          "the suspension mechanism does not assemble at the design position",
                          "the given hardpoints", "hardpoints whose links close (docs/model.md)");
  const multibody::StaticEquilibrium eq = multibody::solve_static_equilibrium(model, data);
  if (!eq.converged) {
    // %.3g, not std::to_string: a residual of 5e-8 N must not read "0.000000 N".
    char got[120];
    std::snprintf(got, sizeof got, "force residual %.3g N after %d Newton iterations",
                  eq.force_residual, eq.iterations);
    throw io::ConfigError(vehicle.path, 0, "(vehicle)",
                          "no static equilibrium on a flat road within the suspension's travel",
                          got, "springs and tyres that carry the vehicle's weight");
  }
}

GenerateSummary generate_reference_dataset(const io::LoadedVehicle& vehicle,
                                           const io::LoadedSensors& sensors,
                                           const io::LoadedScenarios& scenarios,
                                           const GenerateOptions& options,
                                           std::ostream* progress) {
  const auto t0 = Clock::now();
  if (const std::string reason = options.validate(); !reason.empty())
    throw std::invalid_argument(reason);
  if (multibody::sensor_decimation(scenarios.simulation.output_step,
                                   sensors.parameters.sample_rate) == 0)
    throw io::ConfigError(sensors.path, 0, "sample_rate_hz",
                          "sensor rate does not divide the truth rate of " + scenarios.path,
                          std::to_string(sensors.parameters.sample_rate) + " Hz",
                          "an integer divisor of 1/output_step_s");
  std::vector<const vehicle::Scenario*> selected;
  const std::set<std::string> only(options.only.begin(), options.only.end());
  std::set<std::string> found;
  for (const auto& s : scenarios.runs) {
    if (only.empty() || only.count(s.id)) {
      selected.push_back(&s);
      found.insert(s.id);
    }
  }
  for (const auto& id : only)
    if (!found.count(id))
      throw std::invalid_argument("--only: scenario '" + id + "' is not in " + scenarios.path);
  check_vehicle_assembles(vehicle);
  // An unwritable folder is one error now, not a simulation per run for nothing (G10).
  io::ensure_writable_folder(options.output_dir, "--out");

  const multibody::VehicleModel model(vehicle.parameters);
  GenerateSummary summary;
  summary.runs.resize(selected.size());
  std::atomic<std::size_t> next{0};
  std::mutex report_mutex;
  int finished = 0, failed = 0, skipped = 0;
  auto report = [&](const RunOutcome& o) {
    std::lock_guard<std::mutex> lock(report_mutex);
    ++finished;
    failed += o.status == RunStatus::kFailed;
    skipped += o.status == RunStatus::kSkipped;
    if (progress && options.show_progress) {
      char line[200];
      std::snprintf(line, sizeof line, "\r[%3d/%3zu] done %d  skipped %d  failed %d  %.1f s  %-40s",
                    finished, selected.size(), finished - failed - skipped, skipped, failed,
                    seconds_since(t0), o.id.c_str());
      *progress << line << std::flush;
    }
  };
  std::exception_ptr write_error;  // the first failed write: rethrown after the workers stop
  std::atomic<bool> stop{false};
  auto worker = [&]() {
    for (std::size_t k = next++; k < selected.size() && !stop; k = next++) {
      try {
        summary.runs[k] = run_one(model, vehicle, sensors, scenarios, *selected[k], options);
      } catch (const OutputWriteError&) {
        std::lock_guard<std::mutex> lock(report_mutex);
        if (!write_error) write_error = std::current_exception();
        stop = true;
        return;
      } catch (const std::exception& e) {
        // Whatever goes wrong in one run (bad_alloc, an error of a lower layer) fails that run
        // only: an exception escaping a worker thread would terminate the process.
        RunOutcome& out = summary.runs[k];
        out.id = selected[k]->id;
        out.path = reference_path(options.output_dir, out.id);
        out.status = RunStatus::kFailed;
        out.reason = std::string("unexpected error: ") + e.what();
      }
      report(summary.runs[k]);
    }
  };
  const int threads = std::min<int>(options.jobs, std::max<std::size_t>(1, selected.size()));
  std::vector<std::thread> pool;
  for (int j = 1; j < threads; ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (progress && options.show_progress) *progress << "\n";
  if (write_error) std::rethrow_exception(write_error);
  summary.wall_time = seconds_since(t0);
  return summary;
}

std::string format_summary(const GenerateSummary& s) {
  std::string out;
  char line[400];
  double sim = 0, wall = 0, residual = 0;
  int losing = 0;
  for (const auto& r : s.runs) {
    if (r.status != RunStatus::kDone) continue;
    sim += r.simulated_time;
    wall += r.wall_time;
    residual = std::max(residual, r.max_constraint_residual);
    losing += r.contact_losses > 0;
  }
  std::snprintf(line, sizeof line, "runs: %zu  done: %d  skipped: %d  failed: %d  wall time: %.2f s\n",
                s.runs.size(), s.count(RunStatus::kDone), s.count(RunStatus::kSkipped),
                s.count(RunStatus::kFailed), s.wall_time);
  out += line;
  if (s.count(RunStatus::kDone) > 0) {
    std::snprintf(line, sizeof line,
                  "simulated %.1f s in %.2f s of run time (%.1fx real time per core); max "
                  "constraint residual %.2e m; %d run(s) lose tyre contact\n",
                  sim, wall, wall > 0 ? sim / wall : 0.0, residual, losing);
    out += line;
  }
  // One line per failed run, in scenario-file order, whatever the length of its reason.
  for (const auto& r : s.runs)
    if (r.status == RunStatus::kFailed) out += "FAILED " + r.id + ": " + r.reason + "\n";
  return out;
}

}  // namespace ridesense::pipeline
