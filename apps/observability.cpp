// observability: rank of the observability matrix O (eq. 60) at every sampled state of the
// reference dataset for the eight measurement sets of the paper's Tables 8-9 and the two
// estimators, min-max beside the paper's ranks, with a tolerance sensitivity study.
//   observability --model models/reduced.yaml --data data/reference --out results/observability
#include <algorithm>
#include <cstdio>
#include <iostream>
#include <sstream>
#include <thread>

#include <CLI/CLI.hpp>

#include "cli_common.h"

#include "fileio/config_error.h"
#include "fileio/hdf5_file.h"
#include "io/paper_tables.h"
#include "io/reduced_model_file.h"
#include "pipeline/observability_report.h"

namespace {

using namespace ridesense;

/// "1e-6,1e-8,1e-10" -> numbers; throws std::invalid_argument naming the bad item.
std::vector<double> parse_tolerances(const std::string& text) {
  std::vector<double> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    char* end = nullptr;
    const double v = std::strtod(item.c_str(), &end);
    if (item.empty() || *end != '\0')
      throw std::invalid_argument("--sensitivity: '" + item + "' is not a number");
    out.push_back(v);
  }
  if (out.empty()) throw std::invalid_argument("--sensitivity: no tolerances given");
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "observability: rank of the observability matrix O = [H; H A; ...; H A^29] (eq. 60) of the "
      "linearised estimator at sampled truth states of every reference run, for the measurement "
      "sets of Tables 8-9 (ISA Transactions 172 (2026) 83-104, section 4.2) and the two "
      "estimators; computed by a scaled orthogonal staircase on F = (A - I)/dt with a relative "
      "tolerance (docs/observability.md)."};
  std::string model_path = "models/reduced.yaml";
  std::string paper_path = "configs/paper_tables.yaml";
  std::string sensitivity = "1e-6,1e-8,1e-10";
  std::string scale = "physical";
  double stride_ms = 50.0;
  pipeline::ObservabilityOptions options;
  options.data_dir = "data/reference";
  options.output_dir = "results/observability";
  options.jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  app.add_option("--model", model_path, "reduced model file")->capture_default_str();
  app.add_option("--data", options.data_dir, "folder of reference files")->capture_default_str();
  app.add_option("-o,--out", options.output_dir, "output folder")->capture_default_str();
  app.add_option("--paper", paper_path, "the paper's numbers")->capture_default_str();
  app.add_option("--stride-ms", stride_ms, "time between sampled states [ms]")->capture_default_str();
  app.add_option("--tolerance", options.tolerance, "relative tolerance of the reported rank")->capture_default_str();
  app.add_option("--sensitivity", sensitivity, "comma-separated tolerances of the sensitivity study")->capture_default_str();
  app.add_option("--scale", scale, "state scaling D: physical or dataset (spread of the sampled states)")
      ->check(CLI::IsMember({"physical", "dataset"}))
      ->capture_default_str();
  app.add_option("--gravity", options.gravity, "gravity [m/s^2]")->capture_default_str();
  app.add_flag("--cross-check", options.cross_check,
               "also the stacked-SVD rank and the naive raw-O rank (MATLAB rank threshold); several times slower");
  app.add_option("-j,--jobs", options.jobs, "threads")->capture_default_str()->check(CLI::Range(1, 256));

  if (const int status = apps::parse_command_line(app, "observability", argc, argv); status >= 0)
    return status;
  const auto command = [&]() -> int {
    options.stride = stride_ms * 1e-3;
    options.sensitivity = parse_tolerances(sensitivity);
    options.dataset_scale = scale == "dataset";
    if (const std::string why = options.validate(); !why.empty())
      throw std::invalid_argument(why);
    const io::PaperTables paper = io::PaperTables::load(paper_path);
    const io::ReducedModelFile file = io::read_reduced_model_file(model_path);
    const reduced::ReducedModel model(file.parameters);
    const pipeline::ObservabilityReport report = pipeline::run_observability_analysis(model, options);
    pipeline::write_observability_report(report, paper, options.output_dir);
    std::cout << pipeline::format_observability_report(report, paper);
    std::printf("\nobservability: %ld states x %zu sets x %zu tolerances in %.2f s (%d jobs); wrote "
                "%s/ranks.{md,csv,json} and runs.csv\n",
                report.samples, report.sets.size(), report.tolerances.size(), report.wall_time,
                options.jobs, options.output_dir.c_str());
    return 0;
  };
  return apps::run_main("observability", command);
}
