// fitmodel: the reduced-order 7-dof ride model fitted from the multibody model (paper section 3).
//   fitmodel fit       coefficients -> models/reduced.yaml (+ samples CSV for scripts/plot_fit.py)
//   fitmodel openloop  the reduced model against every reference run: the paper's Table 6
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <thread>

#include <CLI/CLI.hpp>

#include "cli_common.h"

#include "io/config_loader.h"
#include "io/reduced_model_file.h"
#include "pipeline/fit_model.h"
#include "pipeline/openloop.h"
#include "reduced_fit/fit.h"

using namespace ridesense;

int main(int argc, char** argv) {
  CLI::App app{
      "fitmodel: polynomial surrogates of the 14-dof multibody model for the reduced 7-dof ride "
      "model (ISA Transactions 172 (2026) 83-104, section 3), and its open-loop validation "
      "(Table 6)."};
  app.require_subcommand(1);
  std::string vehicle_path = "configs/vehicle.yaml";
  std::string model_path = "models/reduced.yaml";

  auto* fit = app.add_subcommand(
      "fit",
      "Fit every coefficient from the multibody model (static equilibrium, Q_g, lever arms, "
      "motion-ratio and inverse-mass polynomials from isolated deflection changes with the "
      "chassis held, the constraint surrogate f* over an extended domain) and write the model.");
  reduced::FitOptions options;
  std::string samples_path = "results/fit/samples.csv";
  fit->add_option("--vehicle", vehicle_path, "vehicle config")->capture_default_str();
  fit->add_option("-o,--out", model_path, "model file to write")->capture_default_str();
  fit->add_option("--samples", samples_path, "CSV of multibody samples vs polynomials (for scripts/plot_fit.py); empty = none")->capture_default_str();
  fit->add_option("--travel-min", options.travel_min, "lowest isolated wheel travel [m]")->capture_default_str();
  fit->add_option("--travel-max", options.travel_max, "highest isolated wheel travel [m]")->capture_default_str();
  fit->add_option("--travel-points", options.travel_points, "points of each corner sweep")->capture_default_str();
  fit->add_option("--constraint-samples", options.constraint_samples, "samples of the f* domain")->capture_default_str();
  fit->add_option("--constraint-heave", options.constraint_heave, "f* domain half-width of z_CG [m]")->capture_default_str();
  fit->add_option("--constraint-roll", options.constraint_roll, "f* domain half-width of roll [rad]")->capture_default_str();
  fit->add_option("--constraint-pitch", options.constraint_pitch, "f* domain half-width of pitch [rad]")->capture_default_str();
  fit->add_option("--constraint-wheel", options.constraint_wheel, "f* domain half-width of z_i [m]")->capture_default_str();
  fit->add_option("--seed", options.seed, "seed of the f* samples")
      ->capture_default_str()
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            // CLI11 would wrap "-1" to 2^64 - 1: only decimal digits (G13).
            const bool digits = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
              return c >= '0' && c <= '9';
            });
            return digits ? "" : "expected an unsigned 64-bit decimal integer (got " + text + ")";
          },
          "UINT64"));

  auto* ol = app.add_subcommand(
      "openloop",
      "Drive the reduced model with the true road input of every reference run and compare with "
      "the reference: RMSE and max abs error of z_CG, roll, pitch, strut length and loaded radius "
      "(mean over corners); mean, std, max over runs beside the paper's Table 6.");
  pipeline::OpenLoopOptions ol_options;
  ol_options.data_dir = "data/reference";
  ol_options.output_dir = "results/openloop";
  ol_options.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  std::string paper_path = "configs/paper_tables.yaml";
  bool allow_mismatch = false, no_trajectories = false;
  ol->add_option("--model", model_path, "reduced model file")->capture_default_str();
  ol->add_option("--vehicle", vehicle_path, "vehicle config the model must come from")->capture_default_str();
  ol->add_option("--data", ol_options.data_dir, "folder of reference files")->capture_default_str();
  ol->add_option("-o,--out", ol_options.output_dir, "output folder")->capture_default_str();
  ol->add_option("--paper", paper_path, "the paper's numbers")->capture_default_str();
  ol->add_option("-j,--jobs", ol_options.jobs, "runs in parallel")->capture_default_str()->check(apps::at_least(1));
  ol->add_flag("--allow-vehicle-mismatch", allow_mismatch, "use a model fitted from another vehicle config");
  ol->add_flag("--no-trajectories", no_trajectories, "do not write per-run open-loop files");

  if (const int status = apps::parse_command_line(app, "fitmodel", argc, argv); status >= 0) return status;
  const auto command = [&]() -> int {
    if (*fit) {
      pipeline::FitModelRequest request;
      request.vehicle_path = vehicle_path;
      request.model_path = model_path;
      request.samples_path = samples_path;
      request.options = options;
      std::cout << pipeline::fit_model_files(request);
      return 0;
    }
    if (*ol) {
      const io::ReducedModelFile file = io::read_reduced_model_file(model_path);
      const io::LoadedVehicle vehicle = io::load_vehicle(vehicle_path);
      if (!io::check_model_matches_vehicle(file, vehicle, allow_mismatch))
        std::cerr << "fitmodel: warning: " << model_path << " was fitted to another vehicle config than "
                  << vehicle_path << " (--allow-vehicle-mismatch)\n";
      ol_options.write_trajectories = !no_trajectories;
      // The paper's Table 6 is printed at the end: a malformed file is an error now (G5).
      pipeline::check_paper_table6(paper_path);
      const reduced::ReducedModel model(file.parameters);
      const auto t0 = std::chrono::steady_clock::now();
      const pipeline::Table6 table = pipeline::run_open_loop_validation(model, ol_options);
      pipeline::write_table6(table, paper_path, ol_options.output_dir);
      std::cout << pipeline::format_table6(table, paper_path);
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("\nfitmodel openloop: %zu runs in %.2f s; wrote %s/table6.{md,csv,json} and runs.csv\n",
                  table.runs.size(), wall, ol_options.output_dir.c_str());
      return 0;
    }
    return 0;
  };
  return apps::run_main("fitmodel", command);
}
