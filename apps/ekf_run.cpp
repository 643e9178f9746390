// ekf-run: the 30-state EKF (paper section 4) in one or both sensor configurations over a
// reference file or folder; estimate files and the RMSE tables beside the paper's Tables 10-11.
#include <unistd.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <thread>

#include <CLI/CLI.hpp>

#include "cli_common.h"
#include "fileio/hdf5_file.h"
#include "io/config_loader.h"
#include "io/reduced_model_file.h"
#include "estimation/smoother.h"
#include "io/tuning_file.h"
#include "pipeline/ekf_run.h"
#include "pipeline/log_run.h"

int main(int argc, char** argv) {
  using namespace ridesense;
#ifdef __GLIBC__
  // The large buffers of a run (tables of 0.1-20 MB: the reference, the truth, the filter's and
  // smoother's output, the encoded chunks) are freed and allocated again estimator after
  // estimator: kept in the heap instead of mmap'ed afresh, their pages are not faulted in and
  // zeroed by the kernel each time (a 20 s run with the smoother: sys time 0.26 -> 0.14 s, peak
  // RSS +0.5 MB; docs/performance.md, "ekf-run as a whole process").
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
  CLI::App app{
      "ekf-run: the extended Kalman filter of ISA Transactions 172 (2026) 83-104, section 4: "
      "30 states (eq. 53), 1 ms forward-Euler time update on the reduced model, measurement update "
      "at 250 Hz. Estimator 'imu' (1): accelerometer y/z, gyroscope x/y, z_CG dummy, constraint "
      "and contact-height dummies; 'imu+deflection' (2) adds the four strut lengths. Writes "
      "<out>/<estimator>/<scenario>.h5 and prints the RMSE beside Tables 10-11."};
  std::string model_path = "models/reduced.yaml", tuning_path = "models/tuning.yaml";
  std::string paper = "configs/paper_tables.yaml";
  std::vector<std::string> inputs = {"data/reference"};
  pipeline::EkfRunOptions options;
  options.output_dir = "results";
  options.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string estimator = "both";
  bool allow_mismatch = false, quiet = false, no_files = false, force = false;
  double contact_rate_variance = 0, zr_variance = 0, zcg_variance = 0;
  double noise_scale = 1.0;
  app.add_option("inputs", inputs, "reference files or folders")->capture_default_str();
  app.add_option("--model", model_path, "reduced model")->capture_default_str();
  app.add_option("--tuning", tuning_path, "tuning file (tuneq)")->capture_default_str();
  app.add_option("--estimator", estimator, "imu, imu+deflection or both")->capture_default_str()
      ->check(CLI::IsMember({"imu", "imu+deflection", "both"}));
  app.add_option("-o,--out", options.output_dir, "output folder")->capture_default_str();
  app.add_option("--noise-scale", noise_scale, "scale of all sensor noise (measured signals regenerated from the clean ones, R scaled to match)")->capture_default_str();
  app.add_option("--imu-noise-scale", options.noise.imu, "scale of the IMU noise only")->capture_default_str();
  app.add_option("--deflection-noise-scale", options.noise.deflection, "scale of the deflection noise only")->capture_default_str();
  app.add_option("--paper", paper, "the paper's numbers")->capture_default_str();
  app.add_option("-j,--jobs", options.jobs, "files in parallel")->capture_default_str()->check(apps::at_least(1));
  app.add_flag("--allow-model-mismatch", allow_mismatch, "use a tuning made for another model file");
  auto* crv = app.add_option("--contact-rate-variance", contact_rate_variance,
                             "override sigma^2(zr_dot) of the tuning, the Q entries of the contact-point "
                             "rates [m^2/s^2] (tuning sweep, Figs. 16-17)");
  auto* zrv = app.add_option("--zr-variance", zr_variance,
                             "override the R entries of the contact-height dummies [m^2] (Fig. 18)");
  auto* zcv = app.add_option("--zcg-variance", zcg_variance, "override the R entry of the z_CG dummy [m^2]");
  app.add_option("--smoother", options.smoother,
                 "none, or rts: also an offline extended Rauch-Tung-Striebel smoother over each run "
                 "(backward pass over the filter's 1 ms steps with its own Jacobians; ours, the paper "
                 "has none). Its errors print as estimators imu+rts and imu+deflection+rts beside "
                 "Tables 10-11; estimate files gain /smoothed/state (and /smoothed/variance) and "
                 "the attribute smoother = rts; a file without them is not reused")
      ->capture_default_str()
      ->check(CLI::IsMember(estimation::smoother_names()));
  app.add_flag("--no-files", no_files, "do not write estimate files (errors only)");
  app.add_flag("--states-only", options.states_only,
               "estimate files with the states only, without diag P and innovations (half the size; sweeps)");
  app.add_flag("--force", force,
               "filter every run again (default: an existing complete estimate file with the same "
               "reference, model, tuning, overrides and noise scales is reused)");
  app.add_flag("-q,--quiet", quiet, "no progress line");
  // A car's sensor logs (issue 14, docs/logs.md).
  bool log_mode = false, stream = false;
  pipeline::LogRunOptions log_options;
  std::vector<double> imu_position, imu_rotation_deg;
  std::string vehicle_path;
  double accel_range = 0, gyro_range = 0;
  auto* log_flag = app.add_flag("--log", log_mode,
               "the inputs are sensor logs of a car (.csv, .h5, .mat; docs/logs.md), without truth: "
               "estimate files <out>/<estimator>/<log stem>.h5, no error tables");
  auto* stream_flag = app.add_flag("--stream", stream,
               "read one log as CSV lines on stdin (metadata, header, rows), write one estimate line "
               "(time and the 30 states) per measurement update to stdout, flushed; problems go to "
               "stderr and the stream goes on");
  app.add_option("--imu-position", imu_position,
                 "X Y Z: the IMU from the CG, body frame (x forward, y left, z up) [m]; default the "
                 "log's metadata, else the vehicle file's imu block, else the CG")->expected(3);
  app.add_option("--imu-rotation-deg", imu_rotation_deg,
                 "ROLL PITCH YAW: the IMU axes against the body's (IMU -> body, Rz Ry Rx) [deg]; "
                 "default the log's metadata, else the vehicle file's imu block, else aligned")->expected(3);
  app.add_option("--lead-in", log_options.lead_in,
                 "seconds at the log's start on a flat road at rest or constant speed: calibrate the "
                 "gyroscope bias, the accelerometer bias along gravity and the mounting's tilt from "
                 "them (0 = no calibration)")->capture_default_str();
  auto* accel_range_opt = app.add_option("--accel-range", accel_range,
                 "accelerometer range [m/s^2]: readings with |f| >= it are clipped, flagged and not used "
                 "(default the vehicle file's imu.accelerometer_range_mps2, else none)");
  auto* gyro_range_opt = app.add_option("--gyro-range", gyro_range,
                 "gyroscope range [rad/s]: readings with |omega| >= it are clipped, flagged and not used "
                 "(default the vehicle file's imu.gyroscope_range_radps, else none)");
  app.add_option("--vehicle", vehicle_path,
                 "vehicle file of the logs (its gravity); default the log's metadata 'vehicle', else "
                 "configs/vehicle.yaml");
  app.add_option("--export", log_options.export_format,
                 "csv or mat: also write each estimate as <stem>.csv or <stem>.mat beside its .h5 "
                 "(docs/estimate_export.md)")->check(CLI::IsMember({"csv", "mat"}));
  stream_flag->excludes(log_flag);
  if (const int status = apps::parse_command_line(app, "ekf-run", argc, argv); status >= 0) return status;
  const auto command = [&]() -> int {
    const std::pair<const char*, double> scales[] = {{"--noise-scale", noise_scale},
                                                     {"--imu-noise-scale", options.noise.imu},
                                                     {"--deflection-noise-scale", options.noise.deflection}};
    for (const auto& [flag, s] : scales)
      if (!(s >= 0.0) || !std::isfinite(s)) {
        char got[32];
        std::snprintf(got, sizeof got, "%g", s);
        throw std::invalid_argument(std::string(flag) + ": must be a finite number >= 0 (got " + got + ")");
      }
    // The paper's tables are printed at the end: a malformed file is an error now (G5).
    const io::PaperTables paper_tables = io::PaperTables::load(paper);
    pipeline::check_paper_tables_10_11(paper_tables);
    options.noise.imu *= noise_scale;
    options.noise.deflection *= noise_scale;
    const io::ReducedModelFile model_file = io::read_reduced_model_file(model_path);
    const io::TuningFile tuning = io::read_tuning_file(tuning_path);
    io::check_tuning_matches_model(tuning, model_file.hash, allow_mismatch);
    const reduced::ReducedModel model(model_file.parameters);
    if (!log_mode && !stream) options.inputs = pipeline::expand_inputs(inputs);
    options.estimators = estimator == "both" ? std::vector<std::string>{"imu", "imu+deflection"}
                                             : std::vector<std::string>{estimator};
    // An estimator the tuning file lacks, named with the file and its line (G15).
    for (const std::string& name : options.estimators) (void)io::find_estimator(tuning, name);
    options.model_hash = model_file.hash;
    options.tuning_hash = tuning.hash;
    options.write_files = !no_files;
    options.skip_existing = !force;
    if (*crv) options.overrides.contact_rate_variance = contact_rate_variance;
    if (*zrv) options.overrides.zr_dummy_variance = zr_variance;
    if (*zcv) options.overrides.zcg_dummy_variance = zcg_variance;
    if (const std::string reason = options.overrides.validate(); !reason.empty())
      throw std::invalid_argument("tuning override: " + reason + " (--contact-rate-variance, --zr-variance, --zcg-variance)");
    options.show_progress = !quiet && isatty(STDERR_FILENO);
    if (log_mode || stream) {
      if (options.smoother != "none")
        throw std::invalid_argument("--smoother with --log/--stream: not supported (the smoother "
                                    "needs the uniform 250 Hz updates of a reference run)");
      log_options.estimators = options.estimators;
      if (stream && estimator == "both") log_options.estimators = {"imu"};
      if (!imu_position.empty()) log_options.imu_position = std::array<double, 3>{imu_position[0], imu_position[1], imu_position[2]};
      if (!imu_rotation_deg.empty()) {
        constexpr double kDeg = 3.14159265358979323846 / 180.0;
        log_options.imu_rotation = std::array<double, 3>{imu_rotation_deg[0] * kDeg, imu_rotation_deg[1] * kDeg,
                                                         imu_rotation_deg[2] * kDeg};
      }
      // The vehicle file's `imu:` block: ranges unless the flags give them, the mounting unless
      // the flags or the log do (docs/logs.md). The vehicle: --vehicle, else as below.
      auto use_vehicle_imu = [&](const io::LoadedVehicle& v) {
        log_options.vehicle_imu = v.parameters.imu;
        if (v.parameters.imu) {
          log_options.ranges.accelerometer = v.parameters.imu->accelerometer_range;
          log_options.ranges.gyroscope = v.parameters.imu->gyroscope_range;
        }
        if (*accel_range_opt) log_options.ranges.accelerometer = accel_range;
        if (*gyro_range_opt) log_options.ranges.gyroscope = gyro_range;
      };
      if (*accel_range_opt) log_options.ranges.accelerometer = accel_range;
      if (*gyro_range_opt) log_options.ranges.gyroscope = gyro_range;
      log_options.output_dir = options.output_dir;
      log_options.states_only = options.states_only;
      log_options.write_files = options.write_files;
      log_options.model_hash = model_file.hash;
      log_options.tuning_hash = tuning.hash;
      log_options.jobs = options.jobs;
      log_options.show_progress = options.show_progress;
      if (stream) {
        const io::LoadedVehicle v = io::load_vehicle(vehicle_path.empty() ? "configs/vehicle.yaml" : vehicle_path);
        log_options.gravity = v.parameters.gravity;
        use_vehicle_imu(v);
        std::ios::sync_with_stdio(false);
        const long problems = pipeline::stream_estimates(model, tuning.parameters, log_options, std::cin,
                                                         std::cout, std::cerr);
        return problems == 0 ? 0 : apps::kExitRunFailed;
      }
      // Logs are files (a folder: its .csv, .h5, .mat files, sorted).
      log_options.logs.clear();
      for (const std::string& in : inputs) {
        if (std::filesystem::is_directory(in)) {
          std::vector<std::string> found;
          for (const auto& f : std::filesystem::directory_iterator(in)) {
            const std::string ext = f.path().extension().string();
            if (ext == ".csv" || ext == ".h5" || ext == ".hdf5" || ext == ".mat") found.push_back(f.path().string());
          }
          std::sort(found.begin(), found.end());
          if (found.empty()) throw std::invalid_argument(in + ": no .csv, .h5 or .mat log in this folder");
          log_options.logs.insert(log_options.logs.end(), found.begin(), found.end());
        } else {
          log_options.logs.push_back(in);
        }
      }
      // The vehicle's gravity: --vehicle, else the file the first log's metadata names, else
      // configs/vehicle.yaml, which must then be the vehicle the metadata names (if it names one).
      std::string log_vehicle;
      if (vehicle_path.empty()) {
        const io::SensorLog first = io::read_sensor_log(log_options.logs.front());
        log_vehicle = first.vehicle;
        vehicle_path = !log_vehicle.empty() && std::filesystem::is_regular_file(log_vehicle) ? log_vehicle
                                                                                          : "configs/vehicle.yaml";
      }
      const io::LoadedVehicle vehicle = io::load_vehicle(vehicle_path);
      log_options.vehicle_file = vehicle_path;
      log_options.vehicle_name = vehicle.parameters.name;
      use_vehicle_imu(vehicle);
      log_options.gravity = vehicle.parameters.gravity;
      const auto t0 = std::chrono::steady_clock::now();
      const std::vector<pipeline::LogRun> runs =
          pipeline::run_logs(model, tuning.parameters, log_options, &std::cerr);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("| log | estimator | samples | updates | gaps | masked rows | clipped | lead-in tilt [mrad] | gyro bias [mrad/s] | file |\n");
      std::printf("|---|---|---:|---:|---:|---:|---:|---:|---|---|\n");
      int failed = 0;
      double filtered = 0, filter_wall = 0;
      for (const pipeline::LogRun& r : runs) {
        failed += !r.ok;
        filtered += r.duration;
        filter_wall += r.wall_time;
        char tilt[32] = "-", bias[64] = "-";
        if (r.calibrated) {
          std::snprintf(tilt, sizeof tilt, "%.2f", 1e3 * r.calibration.tilt);
          std::snprintf(bias, sizeof bias, "%.2f, %.2f, %.2f", 1e3 * r.calibration.gyroscope_bias[0],
                        1e3 * r.calibration.gyroscope_bias[1], 1e3 * r.calibration.gyroscope_bias[2]);
        }
        std::printf("| %s | %s | %ld | %ld | %ld | %ld | %ld | %s | %s | %s |\n", r.log.c_str(), r.estimator.c_str(),
                    r.counts.samples, r.counts.updates, r.counts.gaps, r.counts.masked_rows, r.counts.clipped, tilt,
                    bias, r.ok ? (options.write_files ? r.path.c_str() : "(not written)") : "FAILED");
      }
      std::printf("ekf-run --log: %zu estimator runs (%d failed) in %.2f s wall; filter %.1fx faster than real time per core\n",
                  runs.size(), failed, wall, filter_wall > 0 ? filtered / filter_wall : 0.0);
      std::fflush(stdout);
      for (const pipeline::LogRun& r : runs)
        if (!r.ok) {
          std::cerr << "ekf-run: FAILED " << r.estimator << " " << r.log << ": " << r.error << "\n";
        } else if (r.counts.restarts > 0) {  // estimated, with divergence recoveries
          std::printf("RESTARTED %s %s: %ld restart%s of the filter, the first at t = %.4f s (%s)\n", r.estimator.c_str(),
                      r.log.c_str(), r.counts.restarts, r.counts.restarts == 1 ? "" : "s", r.counts.first_restart_time,
                      r.counts.first_restart_error.c_str());
        }
      return failed == 0 ? 0 : apps::kExitRunFailed;
    }
    const pipeline::EkfRunSummary summary =
        pipeline::run_estimators(model, tuning.parameters, options, &std::cerr);
    std::cout << pipeline::format_tables_10_11(summary, paper_tables);
    std::printf("ekf-run: %zu estimator runs (%d failed, %d reused from existing files) in %.2f s wall; "
                "filter %.1fx faster than real time per core\n",
                summary.runs.size(), summary.failed(), summary.skipped(), summary.wall_time,
                summary.real_time_factor());
    if (options.smoother != "none")
      std::printf("ekf-run: %s smoother pass %.2fx the filter's wall time (runs filtered and smoothed here)\n",
                  options.smoother.c_str(), summary.smoother_time_ratio());
    // Each failed run on stdout (after the summary) and on stderr (where errors are looked for).
    std::fflush(stdout);
    for (const auto& r : summary.runs)
      if (!r.ok) {
        std::printf("FAILED %s %s: %s\n", r.estimator.c_str(), r.id.c_str(), r.error.c_str());
        std::cerr << "ekf-run: FAILED " << r.estimator << " " << r.id << ": " << r.error << "\n";
      } else if (r.restarts > 0) {  // estimated, with divergence recoveries (docs/estimator.md)
        std::printf("RESTARTED %s %s: %zu restart%s of the filter, the first at t = %.4f s (%s)\n", r.estimator.c_str(),
                    r.id.c_str(), r.restarts, r.restarts == 1 ? "" : "s", r.first_restart_time,
                    r.first_restart_error.c_str());
      }
    return summary.failed() == 0 ? 0 : apps::kExitRunFailed;
  };
  return apps::run_main("ekf-run", command);
}
