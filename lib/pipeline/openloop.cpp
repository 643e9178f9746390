#include "pipeline/openloop.h"

#include <algorithm>
#include <exception>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "io/hdf5_file.h"
#include "io/paper_tables.h"
#include "io/reference_file.h"
#include "io/text_file.h"
#include "pipeline/output_error.h"
#include "reduced/open_loop.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;
using reduced::StateIndex;

std::vector<double> column(const io::Table& t, std::size_t c) {
  std::vector<double> v(t.rows);
  for (std::size_t r = 0; r < t.rows; ++r) v[r] = t.at(r, c);
  return v;
}


void write_trajectory(const std::string& path, const std::string& id,
                      const reduced::OpenLoopTrajectory& traj) {
  io::Hdf5Writer w(path);
  w.set_format("ridesense-openloop", 1);
  w.set_attribute("/", "scenario_id", id);
  const std::size_t n = traj.time.size();
  std::vector<double> time(traj.time), z(n * 7), dl(n * 4), rl(n * 4);
  for (std::size_t k = 0; k < n; ++k) {
    const auto& x = traj.state[k];
    for (int j = 0; j < 7; ++j) z[k * 7 + j] = x[StateIndex::kZ + j];
    for (int i = 0; i < 4; ++i) {
      dl[k * 4 + i] = x[StateIndex::kDl + i];
      rl[k * 4 + i] = x[StateIndex::kZ + StateIndex::kWheel + i] - x[StateIndex::kZr + i];
    }
  }
  w.write_table("/openloop/time", n, 1, time.data(), {"t"}, {"s"});
  w.write_table("/openloop/z", n, 7, z.data(), {"z_CG", "phi", "theta", "z_FL", "z_FR", "z_RL", "z_RR"},
                {"m", "rad", "rad", "m", "m", "m", "m"});
  w.write_table("/openloop/strut_length", n, 4, dl.data(), {"dl_FL", "dl_FR", "dl_RL", "dl_RR"},
                {"m", "m", "m", "m"});
  w.write_table("/openloop/loaded_radius", n, 4, rl.data(), {"rl_FL", "rl_FR", "rl_RL", "rl_RR"},
                {"m", "m", "m", "m"});
  w.commit();
}

OpenLoopRun validate_one(const reduced::ReducedModel& model, const std::string& path,
                         const OpenLoopOptions& options) {
  const io::ReferenceFile ref = io::read_reference_file(path);
  const vehicle::RoadInput road(ref.scenario, ref.wheelbase);
  const double step = ref.truth_time.rows > 1 ? ref.truth_time.at(1, 0) - ref.truth_time.at(0, 0) : 1e-3;
  reduced::OpenLoopOptions ol;
  ol.step = step;
  const reduced::OpenLoopTrajectory traj =
      reduced::simulate_open_loop(model, road, ref.truth_time.at(ref.truth_time.rows - 1, 0), ol);
  if (traj.time.size() != ref.truth_time.rows)
    throw std::runtime_error(path + ": open-loop samples " + std::to_string(traj.time.size()) +
                             " do not match the reference's " + std::to_string(ref.truth_time.rows));
  const std::size_t n = traj.time.size();
  OpenLoopRun run;
  run.id = ref.scenario_id;
  run.path = path;
  for (int j = 0; j < 3; ++j) {
    std::vector<double> est(n);
    for (std::size_t k = 0; k < n; ++k) est[k] = traj.state[k][StateIndex::kZ + j];
    const std::vector<double> truth = column(ref.z, j);
    run.rmse[j] = evaluation::rmse(est, truth);
    run.max_abs[j] = evaluation::max_abs_error(est, truth);
  }
  evaluation::CornerSignals dl_est, dl_ref, rl_est, rl_ref;
  for (int i = 0; i < 4; ++i) {
    dl_est[i].resize(n);
    rl_est[i].resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const auto& x = traj.state[k];
      dl_est[i][k] = x[StateIndex::kDl + i];
      rl_est[i][k] = x[StateIndex::kZ + StateIndex::kWheel + i] - x[StateIndex::kZr + i];
    }
    dl_ref[i] = column(ref.strut_length, i);
    rl_ref[i] = column(ref.loaded_radius, i);
  }
  run.rmse[3] = evaluation::mean_corner_rmse(dl_est, dl_ref);
  run.max_abs[3] = evaluation::mean_corner_max_abs(dl_est, dl_ref);
  run.rmse[4] = evaluation::mean_corner_rmse(rl_est, rl_ref);
  run.max_abs[4] = evaluation::mean_corner_max_abs(rl_est, rl_ref);
  if (options.write_trajectories)
    write_output([&] {
      write_trajectory((fs::path(options.output_dir) / (ref.scenario_id + ".h5")).string(),
                       ref.scenario_id, traj);
    });
  return run;
}

std::string fmt(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}
std::string full(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

Table6 run_open_loop_validation(const reduced::ReducedModel& model, const OpenLoopOptions& options) {
  std::vector<std::string> files;
  if (!fs::is_directory(options.data_dir))
    throw std::invalid_argument(options.data_dir + ": not a folder");
  for (const auto& e : fs::directory_iterator(options.data_dir))
    if (e.path().extension() == ".h5") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::invalid_argument(options.data_dir + ": no reference files (*.h5)");
  // Inputs, then the output folder, before any run (G4). A file whose fingerprint cannot be
  // read is read in full, which throws the precise reason.
  for (const std::string& path : files)
    if (!io::existing_reference_fingerprint(path)) (void)io::read_reference_file(path);
  io::ensure_writable_folder(options.output_dir, "--out");
  Table6 table;
  table.runs.resize(files.size());
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr first_error;  // rethrown as it is: its type decides the exit status
  std::size_t first_error_run = files.size();
  auto worker = [&]() {
    for (std::size_t k = next++; k < files.size(); k = next++) {
      try {
        table.runs[k] = validate_one(model, files[k], options);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (k < first_error_run) {  // the first in file order, whatever the job count
          first_error = std::current_exception();
          first_error_run = k;
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < std::max(1, options.jobs); ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (first_error) std::rethrow_exception(first_error);
  for (int s = 0; s < 5; ++s) {
    std::vector<double> r, m;
    for (const auto& run : table.runs) {
      r.push_back(run.rmse[s]);
      m.push_back(run.max_abs[s]);
    }
    table.rmse[s] = evaluation::aggregate(r);
    table.max_abs[s] = evaluation::aggregate(m);
  }
  return table;
}

void check_paper_table6(const std::string& paper_tables_path) {
  const io::PaperTables paper = io::PaperTables::load(paper_tables_path);
  for (const char* signal : kTable6Signals)
    for (const char* metric : {".rmse", ".max_abs"})
      (void)paper.triple(std::string("table6_reduced_vs_reference.") + signal + metric);
}

std::string format_table6(const Table6& table, const std::string& paper_tables_path) {
  const io::PaperTables paper = io::PaperTables::load(paper_tables_path);
  static const std::array<const char*, 5> labels = {"Centre of gravity [m]", "Roll angle [rad]",
                                                    "Pitch angle [rad]", "Suspension deflection [m]",
                                                    "Loaded radius [m]"};
  std::string out = "Table 6: reduced vs reference model, open loop, " +
                    std::to_string(table.runs.size()) +
                    " runs (mean / std / max over runs; ours | paper | ours/paper)\n\n";
  out += "| variable | metric | ours mean | ours std | ours max | paper mean | paper std | paper max | ratio of means |\n";
  out += "|---|---|---|---|---|---|---|---|---|\n";
  for (int s = 0; s < 5; ++s) {
    for (int metric = 0; metric < 2; ++metric) {
      const evaluation::Aggregate& a = metric == 0 ? table.rmse[s] : table.max_abs[s];
      const std::string key = std::string("table6_reduced_vs_reference.") + kTable6Signals[s] +
                              (metric == 0 ? ".rmse" : ".max_abs");
      const auto p = paper.triple(key);
      out += "| " + std::string(labels[s]) + " | " + (metric == 0 ? "RMSE" : "max abs") + " | " +
             fmt(a.mean) + " | " + fmt(a.std) + " | " + fmt(a.max) + " | ";
      if (p) {
        out += fmt((*p)[0]) + " | " + fmt((*p)[1]) + " | " + fmt((*p)[2]) + " | " +
               fmt(a.mean / (*p)[0]) + " |\n";
      } else {
        out += "- | - | - | - |\n";
      }
    }
  }
  return out;
}

void write_table6(const Table6& table, const std::string& paper_tables_path,
                  const std::string& output_dir) {
  fs::create_directories(output_dir);
  const fs::path dir(output_dir);
  io::write_file_atomically((dir / "table6.md").string(), format_table6(table, paper_tables_path));
  std::string csv = "signal,metric,mean,std,max,runs\n";
  std::string json = "{\n  \"table6_reduced_vs_reference\": {\n";
  for (int s = 0; s < 5; ++s) {
    json += std::string("    \"") + kTable6Signals[s] + "\": {";
    for (int metric = 0; metric < 2; ++metric) {
      const evaluation::Aggregate& a = metric == 0 ? table.rmse[s] : table.max_abs[s];
      const char* name = metric == 0 ? "rmse" : "max_abs";
      csv += std::string(kTable6Signals[s]) + "," + name + "," + full(a.mean) + "," + full(a.std) +
             "," + full(a.max) + "," + std::to_string(a.count) + "\n";
      json += std::string(metric ? ", " : "") + "\"" + name + "\": [" + full(a.mean) + ", " +
              full(a.std) + ", " + full(a.max) + "]";
    }
    json += s < 4 ? "},\n" : "}\n";
  }
  json += "  },\n  \"runs\": " + std::to_string(table.runs.size()) + "\n}\n";
  io::write_file_atomically((dir / "table6.csv").string(), csv);
  io::write_file_atomically((dir / "table6.json").string(), json);
  std::string runs = "scenario";
  for (const char* s : kTable6Signals) runs += std::string(",rmse_") + s;
  for (const char* s : kTable6Signals) runs += std::string(",max_abs_") + s;
  runs += "\n";
  for (const auto& r : table.runs) {
    runs += r.id;
    for (double v : r.rmse) runs += "," + full(v);
    for (double v : r.max_abs) runs += "," + full(v);
    runs += "\n";
  }
  io::write_file_atomically((dir / "runs.csv").string(), runs);
}

}  // namespace ridesense::pipeline
