// tuneq: process noise Q by maximum joint likelihood (eq. 63), sigma^2(zr_dot) from eq. 64 then
// optimised by a 1-D search, R from the sensors, the f* fit and the dummies (paper section 4.3).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include <CLI/CLI.hpp>

#include "cli_common.h"
#include "fileio/hdf5_file.h"
#include "io/config_loader.h"
#include "io/reduced_model_file.h"
#include "io/tuning_file.h"
#include "pipeline/tuneq.h"

int main(int argc, char** argv) {
  using namespace ridesense;
  CLI::App app{
      "tuneq: noise covariances of both estimators (ISA Transactions 172 (2026) 83-104, section "
      "4.3). Q is the sample covariance of x_k - f(x_{k-1}) over the calibration runs' truth "
      "(eq. 63); sigma^2(zr_dot) starts from eq. 64 and is then chosen by a golden-section search "
      "on a log scale for the lowest mean loaded-radius + contact-height RMSE on the calibration "
      "runs; R comes from the sensor config, the f* residual variance and the dummy variances."};
  std::string model_path = "models/reduced.yaml", sensors_path = "configs/sensors.yaml";
  std::string data = "data/reference", out_path = "models/tuning.yaml";
  std::vector<std::string> calibration;
  int every = 4, offset = 0;
  pipeline::TuneOptions options;
  options.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool no_optimise = false;
  app.add_option("--model", model_path, "reduced model (fitmodel fit)")->capture_default_str();
  app.add_option("--sensors", sensors_path, "sensor config (Table 5 noise)")->capture_default_str();
  app.add_option("--data", data, "folder of reference files")->capture_default_str();
  app.add_option("-o,--out", out_path, "tuning file to write")->capture_default_str();
  app.add_option("--calibration-runs", calibration, "scenario ids to calibrate on (default: every --calibration-every-th run)");
  app.add_option("--calibration-every", every, "calibrate on every N-th run of the sorted folder")->capture_default_str()->check(apps::at_least(1));
  app.add_option("--calibration-offset", offset, "first run of the every-N-th selection")->capture_default_str()->check(apps::at_least(0));
  app.add_option("--zcg-variance", options.zcg_dummy_variance, "variance of the z_CG dummy measurement [m^2]")->capture_default_str();
  app.add_option("--zr-variance", options.zr_dummy_variance, "variance of the contact-height dummies [m^2]")->capture_default_str();
  app.add_option("--p0-position", options.initial_variance_position, "initial variance of positions")->capture_default_str();
  app.add_option("--p0-rate", options.initial_variance_rate, "initial variance of rates")->capture_default_str();
  app.add_option("--iterations", options.search_iterations, "golden-section iterations")->capture_default_str();
  app.add_option("--decades", options.search_decades, "search eq64 * 10^[-d, d]")->capture_default_str();
  app.add_flag("--no-optimise", no_optimise, "no searches: keep sigma^2(zr_dot) of eq. 64 (and Q unscaled even with --q-scale)");
  bool q_scale = false;
  app.add_flag("--q-scale", q_scale,
               "ridesense variant: after the sigma^2 search, scale Q by the alpha in [1, 1000] at which the median "
               "over the calibration runs of the run's mean NEES / 30 is 1; the tuning file records alpha and every "
               "value tried as process_noise_scale. Not the default: it makes the filter consistent and Tables "
               "10-11 better, but estimator 2 worse on the perturbed models (docs/estimator.md, \"Consistent Q\")");
  app.add_option("--scale-iterations", options.scale_iterations, "with --q-scale: bisection steps of log10 alpha in [0, 3]")
      ->capture_default_str();
  app.add_option("--variant", options.variant,
                 "estimator variant: ridesense (the default: constraint-gradient strut kinematics, "
                 "flat-road test of the contact dummies, road held under an airborne tyre) or paper "
                 "(eqs. 48-62 exactly as published; docs/estimator.md)")
      ->capture_default_str()
      ->check(CLI::IsMember({"ridesense", "paper"}));
  app.add_option("-j,--jobs", options.jobs, "runs in parallel")->capture_default_str()->check(apps::at_least(1));
  if (const int status = apps::parse_command_line(app, "tuneq", argc, argv); status >= 0) return status;
  options.optimise = !no_optimise;
  options.scale_process_noise = q_scale && !no_optimise;
  // Bad flags before any file is read.
  std::string bad_flag = options.validate();
  for (std::size_t k = 0; k < calibration.size() && bad_flag.empty(); ++k)
    if (std::find(calibration.begin(), calibration.begin() + k, calibration[k]) != calibration.begin() + k)
      bad_flag = "--calibration-runs: " + calibration[k] + " given twice";
  if (!bad_flag.empty()) {
    std::cerr << "tuneq: " << bad_flag << "\n";
    return apps::kExitBadInput;
  }
  const auto command = [&]() -> int {
    const auto t0 = std::chrono::steady_clock::now();
    const io::ReducedModelFile model_file = io::read_reduced_model_file(model_path);
    const io::LoadedSensors sensors = io::load_sensors(sensors_path);
    const reduced::ReducedModel model(model_file.parameters);
    pipeline::CalibrationSelection selection;
    selection.data = data;
    selection.ids = calibration;
    selection.every = static_cast<std::size_t>(every);
    selection.offset = static_cast<std::size_t>(offset);
    const std::vector<io::ReferenceFile> runs = pipeline::read_calibration_runs(selection);
    const double gravity = runs.front().gravity;  // read_calibration_runs checked that all agree
    estimation::TuningParameters tuning =
        pipeline::tune_estimators(model, runs, sensors.parameters, gravity, options, &std::cerr);
    tuning.vehicle_hash = model_file.provenance.vehicle_hash;
    tuning.model_hash = model_file.hash;
    io::write_tuning_file(out_path, tuning);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("tuneq: wrote %s from %zu calibration runs (%ld state pairs) in %.1f s\n", out_path.c_str(),
                runs.size(), tuning.process_noise_pairs, wall);
    for (const auto& e : tuning.estimators) {
      std::printf("  %-15s sigma^2(zr_dot): eq. 64 %.4e -> tuned %.4e m^2/s^2", e.name.c_str(),
                  e.contact_rate_variance_eq64, e.contact_rate_variance);
      if (!e.scale_search.empty()) std::printf("; Q x %.4g (median NEES / 30 = 1)", e.process_noise_scale);
      std::printf("\n");
    }
    return 0;
  };
  return apps::run_main("tuneq", command);
}
