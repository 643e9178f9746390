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

#include "fileio/text_file.h"
#include "io/openloop_file.h"
#include "io/paper_tables.h"
#include "io/reference_file.h"
#include "pipeline/output_error.h"
#include "pipeline/tables.h"
#include "reduced/open_loop.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;
using reduced::StateIndex;


EvaluatedRun validate_one(const reduced::ReducedModel& model, const std::string& path,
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
  const std::string out_path = (fs::path(options.output_dir) / (ref.scenario_id + ".h5")).string();
  RideSignals estimate = ride_signals(traj.time, traj.state);
  estimate.has_contact_height = false;  // the open-loop contact heights are the road input itself
  EvaluatedRun run = evaluate_run(options.write_trajectories ? out_path : path, ref.scenario_id, "openloop", estimate,
                                  ref.scenario, reference_signals(ref));
  if (options.write_trajectories)
    write_output([&] {
      io::write_openloop_file(out_path, ref.scenario_id, traj);
    });
  return run;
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
  table.all = group_runs(table.runs, "all").at(0);
  return table;
}

void check_paper_table6(const std::string& paper_tables_path) {
  check_paper_table6(io::PaperTables::load(paper_tables_path));
}

std::string format_table6(const Table6& table, const std::string& paper_tables_path) {
  return titled_markdown(table6(table.all, io::PaperTables::load(paper_tables_path)));
}

void write_table6(const Table6& table, const std::string& paper_tables_path,
                  const std::string& output_dir) {
  fs::create_directories(output_dir);
  const fs::path dir(output_dir);
  const evaluation::Table t = table6(table.all, io::PaperTables::load(paper_tables_path));
  io::write_file_atomically((dir / "table6.md").string(), titled_markdown(t));
  io::write_file_atomically((dir / "table6.csv").string(), t.csv());
  evaluation::JsonObject json;
  json.set({t.key()}, evaluation::JsonValue::rendered(t.json()));
  json.set({"runs"}, evaluation::JsonValue::count(table.runs.size()));
  json.expand();
  io::write_file_atomically((dir / "table6.json").string(), json.render() + "\n");
  // All digits, as before the layout became the report's per-run file's (which has kRunDigits).
  io::write_file_atomically((dir / "runs.csv").string(), runs_table(table.runs, false).csv(evaluation::kExactDigits));
}

}  // namespace ridesense::pipeline
