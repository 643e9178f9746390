#include "pipeline/ekf_run.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include "estimation/smoother.h"
#include "evaluation/metrics.h"
#include "fileio/hdf5_file.h"
#include "fileio/text_file.h"
#include "io/paper_tables.h"
#include "io/reference_file.h"
#include "pipeline/output_error.h"
#include "pipeline/tables.h"
#include "math/types.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;

bool same_provenance(const EstimateProvenance& a, const EstimateProvenance& b) {
  return a.scenario_id == b.scenario_id && a.estimator == b.estimator &&
         a.reference_fingerprint == b.reference_fingerprint && !a.reference_fingerprint.empty() &&
         a.model_hash == b.model_hash && a.tuning_hash == b.tuning_hash &&
         a.tuning_overrides == b.tuning_overrides && a.noise.imu == b.noise.imu &&
         a.noise.deflection == b.noise.deflection;
}

}  // namespace

int EkfRunSummary::failed() const {
  int n = 0;
  for (const auto& r : runs) n += !r.ok;
  return n;
}

int EkfRunSummary::skipped() const {
  int n = 0;
  for (const auto& r : runs) n += r.skipped;
  return n;
}

double EkfRunSummary::real_time_factor() const {
  double wall = 0, simulated = 0;
  for (const auto& r : runs)
    if (r.ok && !r.skipped) {
      wall += r.wall_time;
      simulated += r.duration;
    }
  return wall > 0 ? simulated / wall : 0.0;
}

double EkfRunSummary::smoother_time_ratio() const {
  double filter = 0, smoother = 0;
  for (const auto& r : runs)
    if (r.ok && !r.skipped && r.smoothed) {
      filter += r.wall_time;
      smoother += r.smoother_wall_time;
    }
  return filter > 0 ? smoother / filter : 0.0;
}

io::ReferenceParts estimator_reference_parts() {
  io::ReferenceParts parts;
  parts.all_truth = false;
  parts.ride_truth = true;     // z, strut_length, contact_height (and loaded_radius)
  parts.chassis_rates = true;  // z_dot (and z_ddot)
  parts.corner_rates = true;   // strut_rate, contact_rate
  return parts;
}

std::vector<std::string> expand_inputs(const std::vector<std::string>& paths) {
  std::vector<std::string> files;
  for (const auto& p : paths) {
    if (fs::is_directory(p)) {
      std::vector<std::string> in_dir;
      for (const auto& e : fs::directory_iterator(p))
        if (e.path().extension() == ".h5") in_dir.push_back(e.path().string());
      std::sort(in_dir.begin(), in_dir.end());
      if (in_dir.empty()) throw std::invalid_argument(p + ": no reference files (*.h5)");
      files.insert(files.end(), in_dir.begin(), in_dir.end());
    } else if (fs::exists(p)) {
      files.push_back(p);
    } else {
      throw std::invalid_argument(p + ": no such file or folder");
    }
  }
  if (files.empty()) throw std::invalid_argument("no reference files given");
  return files;
}

EkfRunSummary run_estimators(const reduced::ReducedModel& model,
                             const estimation::TuningParameters& tuning,
                             const EkfRunOptions& options, std::ostream* progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const estimation::TuningParameters tuned = apply_tuning_overrides(tuning, options.overrides);
  const std::string overrides = options.overrides.describe();
  const auto& smoothers = estimation::smoother_names();
  if (std::find(smoothers.begin(), smoothers.end(), options.smoother) == smoothers.end())
    throw std::invalid_argument("--smoother: '" + options.smoother + "' (expected none or rts)");
  const bool smooth = options.smoother != "none";
  std::vector<const estimation::EstimatorTuning*> estimators;
  for (const auto& name : options.estimators) {
    const estimation::EstimatorTuning* found = nullptr;
    for (const auto& e : tuned.estimators)
      if (e.name == name) found = &e;
    if (!found) throw std::invalid_argument("--estimator: '" + name + "' is not in the tuning file");
    estimators.push_back(found);
  }
  // Bad inputs and an unwritable output folder are found before any filtering (G3). A file
  // whose fingerprint cannot be read is read in full, which throws the precise reason. A single
  // input is read in full here and filtered from memory, so that it is opened once; of several,
  // only the root attributes are read here (holding them all would cost 3 MB each), the tables
  // by the worker. Each run records the fingerprint of the file it read.
  std::optional<io::ReferenceFile> single_input;
  if (options.inputs.size() == 1) {
    single_input = io::read_reference_file(options.inputs.front(), estimator_reference_parts());
  } else {
    for (const std::string& path : options.inputs)
      if (!io::existing_reference_fingerprint(path)) (void)io::read_reference_file(path, estimator_reference_parts());
  }
  if (options.write_files)
    for (const auto* e : estimators)
      io::ensure_writable_folder((fs::path(options.output_dir) / e->name).string(), "--out");
  EkfRunSummary summary;
  summary.smoother = options.smoother;
  summary.runs.resize(options.inputs.size() * estimators.size());
  std::atomic<std::size_t> next{0};
  std::mutex mutex;
  int finished = 0;
  // A failed write (a full disk) stops the whole command with that one error: the next runs
  // would fail the same way (docs/bad_inputs.md, W33).
  std::exception_ptr write_error;
  std::atomic<bool> stop{false};
  // The estimate files written, made durable together at the end (io::sync_committed_files): one
  // syncfs for the batch instead of an fsync per file (docs/hdf5.md, "Durability").
  std::vector<std::string> written;
  auto worker = [&]() {
    estimation::FilterOutput out;  // reused run after run: its memory is touched once
    estimation::FilterCheckpoints checkpoints;  // the same, with the smoother
    estimation::SmootherOutput smoothed;
    for (std::size_t f = next++; f < options.inputs.size() && !stop; f = next++) {
      const std::string& path = options.inputs[f];
      try {
        io::ReferenceFile ref = single_input ? std::move(*single_input) : io::read_reference_file(path, estimator_reference_parts());
        const estimation::TruthRun truth = truth_states(ref);
        // The truth tables are in `truth` now; the estimators read the sensors only.
        for (io::Table* t : {&ref.z, &ref.z_dot, &ref.z_ddot, &ref.strut_length, &ref.strut_rate,
                             &ref.contact_height, &ref.contact_rate, &ref.loaded_radius})
          *t = io::Table{};
        const std::string& fingerprint = ref.input_fingerprint;
        for (std::size_t e = 0; e < estimators.size(); ++e) {
          EstimatorRun& run = summary.runs[f * estimators.size() + e];
          run.id = ref.scenario_id;
          run.estimator = estimators[e]->name;
          run.symmetric = ref.scenario.symmetric();
          EstimateProvenance provenance;
          provenance.scenario_id = ref.scenario_id;
          provenance.estimator = run.estimator;
          provenance.reference_file = path;
          provenance.reference_fingerprint = fingerprint;
          provenance.model_hash = options.model_hash;
          provenance.tuning_hash = options.tuning_hash;
          provenance.tuning_overrides = overrides;
          provenance.noise = options.noise;
          if (options.write_files)
            run.path = (fs::path(options.output_dir) / run.estimator / (ref.scenario_id + ".h5")).string();
          if (options.write_files && options.skip_existing && fs::exists(run.path)) {
            std::optional<EstimateFile> existing;
            try {
              existing = read_estimate_file(run.path);
            } catch (const io::Hdf5Error&) {
              // incomplete or foreign: run again and replace it
            }
            // With a smoother, only a file holding that smoother's states is complete.
            if (existing && same_provenance(existing->provenance, provenance) &&
                (!smooth || (existing->has_smoothed && existing->smoother == options.smoother))) {
              run.errors = run_errors(existing->state, truth);
              run.restarts = static_cast<std::size_t>(existing->restarts);
              run.first_restart_time = existing->first_restart_time;
              run.first_restart_error = existing->first_restart_error;
              if (smooth) {
                run.smoothed = true;
                run.smoothed_errors = run_errors(existing->smoothed, truth);
              }
              run.ok = run.skipped = true;
              continue;
            }
          }
          // The measurement model's g is the one the run was simulated with.
          estimation::EkfSettings settings = ekf_settings(model, tuned, *estimators[e], ref.gravity, options.noise);
          // A measurement update per sensor sample: the file's rate (250 Hz in the paper), not a
          // fixed 4 steps; a rate that is not a whole fraction of the filter's is refused.
          const double steps_per_sample = 1.0 / (ref.sensors.sample_rate * settings.time_step);
          const long every = std::lround(steps_per_sample);
          if (every < 1 || std::abs(steps_per_sample - static_cast<double>(every)) > 1e-9 * steps_per_sample) {
            char b[200];
            std::snprintf(b, sizeof b, "sensor rate %g Hz is not a whole fraction of the filter's %g Hz",
                          ref.sensors.sample_rate, 1.0 / settings.time_step);
            run.error = b;
            continue;
          }
          settings.update_every = static_cast<int>(every);
          const auto ys = measurement_vectors(settings.measurements, ref, model, options.noise);
          const std::size_t needed = (truth.size() - 1) / static_cast<std::size_t>(every) + 1;
          if (ys.size() < needed) {
            run.error = std::to_string(ys.size()) + " sensor samples for " + std::to_string(needed) +
                        " measurement updates over the truth's " + std::to_string(truth.size()) + " samples";
            continue;
          }
          const auto t1 = std::chrono::steady_clock::now();
          estimation::run_filter(model, settings, ys, static_cast<long>(truth.size()) - 1, &out,
                                 options.states_only ? nullptr : &truth, smooth ? &checkpoints : nullptr);
          const auto t2 = std::chrono::steady_clock::now();
          run.wall_time = std::chrono::duration<double>(t2 - t1).count();
          run.duration = out.time.empty() ? 0.0 : out.time.back() - out.time.front();
          if (!out.ok) {
            run.error = out.error;
            continue;
          }
          run.restarts = out.restart_time.size();
          if (run.restarts > 0) {
            run.first_restart_time = out.restart_time.front();
            run.first_restart_error = out.restart_error.front();
          }
          run.errors = run_errors(out, truth);
          if (smooth) {
            estimation::smooth_rts(model, settings, out, checkpoints, &smoothed);
            run.smoother_wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
            if (!smoothed.ok) {
              run.error = smoothed.error;
              continue;
            }
            run.smoothed = true;
            run.smoothed_errors = run_errors(smoothed.state, truth);
          }
          if (options.write_files) {
            try {
              write_output([&] {
                write_estimate_file(run.path, out, settings.measurements, provenance, options.states_only,
                                    smooth ? &smoothed : nullptr, options.smoother,
                                    io::EstimateFileSync::kCallerSyncs);
              });
              std::lock_guard<std::mutex> lock(mutex);
              written.push_back(run.path);
            } catch (const OutputWriteError&) {
              std::lock_guard<std::mutex> lock(mutex);
              if (!write_error) write_error = std::current_exception();
              stop = true;
              break;
            }
          }
          run.ok = true;
        }
      } catch (const std::exception& ex) {
        for (std::size_t e = 0; e < estimators.size(); ++e) {
          EstimatorRun& run = summary.runs[f * estimators.size() + e];
          if (run.id.empty()) run.id = fs::path(path).stem().string();
          if (!run.ok) run.error = ex.what();
          run.estimator = estimators[e]->name;
        }
      }
      std::lock_guard<std::mutex> lock(mutex);
      ++finished;
      if (progress && options.show_progress) {
        char line[160];
        std::snprintf(line, sizeof line, "\r[%3d/%3zu] %.1f s", finished, options.inputs.size(),
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        *progress << line << std::flush;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < std::min<int>(options.jobs, static_cast<int>(options.inputs.size())); ++j)
    pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (progress && options.show_progress) *progress << "\n";
  // Before any result is reported (and before a write error is): the files written so far are
  // complete, and a sweep's job counts as done only once they are on the disk.
  try {
    write_output([&] { io::sync_committed_files(written); });
  } catch (const OutputWriteError&) {
    if (!write_error) write_error = std::current_exception();
  }
  if (write_error) std::rethrow_exception(write_error);
  summary.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return summary;
}

std::vector<GroupRow> group_summary(const EkfRunSummary& summary) {
  struct Entry {
    Metric metric;
    double RunErrors::*member;
  };
  static constexpr Entry kEntries[] = {{Metric::kPitch, &RunErrors::pitch},
                                       {Metric::kRoll, &RunErrors::roll},
                                       {Metric::kSuspensionDeflection, &RunErrors::suspension_deflection},
                                       {Metric::kContactPointHeight, &RunErrors::contact_point_height},
                                       {Metric::kLoadedRadius, &RunErrors::loaded_radius}};
  // The filter's rows, then (smoothed) the smoother's of the same estimator.
  std::vector<std::pair<std::string, bool>> estimators;
  for (const auto& r : summary.runs)
    for (const bool smoothed : {false, true}) {
      if (smoothed && !r.smoothed) continue;
      const std::pair<std::string, bool> e{r.estimator, smoothed};
      if (std::find(estimators.begin(), estimators.end(), e) == estimators.end()) estimators.push_back(e);
    }
  std::vector<GroupRow> rows;
  for (const auto& [estimator, smoothed] : estimators)
    for (const bool symmetric : {true, false}) {
      GroupRow row;
      row.estimator = smoothed ? smoothed_estimator(estimator, summary.smoother) : estimator;
      row.group = symmetric ? "symmetric" : "asymmetric";
      for (const Entry& e : kEntries) {
        std::vector<double> values;
        for (const auto& r : summary.runs)
          if (r.ok && r.estimator == estimator && r.symmetric == symmetric && (!smoothed || r.smoothed))
            values.push_back((smoothed ? r.smoothed_errors : r.errors).*(e.member));
        if (values.empty()) continue;
        row.rmse[static_cast<int>(e.metric)] = evaluation::aggregate(values);
        row.runs = values.size();
      }
      if (row.runs > 0) rows.push_back(row);
    }
  return rows;
}

void check_paper_tables_10_11(const io::PaperTables& paper) {
  for (const GroupTableSpec* spec : {&kTable10, &kTable11}) check_paper_rmse_table(*spec, paper);
}

std::string format_tables_10_11(const EkfRunSummary& summary, const io::PaperTables& paper) {
  const std::vector<GroupRow> rows = group_summary(summary);
  std::string out;
  for (const GroupTableSpec* spec : {&kTable10, &kTable11}) {
    out += titled_markdown(rmse_table(*spec, rows, nullptr, paper)) + "\n";
    const evaluation::Table smoothed = smoother_table(*spec, rows, summary.smoother, paper);
    if (smoothed.rows() > 0) out += titled_markdown(smoothed) + "\n";
  }
  return out;
}

evaluation::Table smoother_table(const GroupTableSpec& spec, const std::vector<GroupRow>& rows,
                                 const std::string& smoother, const io::PaperTables& paper) {
  const std::string name = smoother == "rts" ? "RTS smoother" : smoother + " smoother";
  evaluation::Table t(spec.key + "_" + smoother,
                      spec.title.substr(0, spec.title.find(':')) + " (ours only; the paper has no smoother): " + name +
                          " beside the filter, " + spec.group + " runs (RMSE, mean / std / max over runs)",
                      {{"estimator", "estimator"},
                       {"variable", "variable"},
                       {"", "runs"},
                       {"filter mean", "filter_mean"},
                       {"smoother mean", "mean"},
                       {"smoother std", "std"},
                       {"smoother max", "max"},
                       {"smoother / filter", ""}});
  for (const std::string filter : {"imu", "imu+deflection"}) {
    const std::string label = smoothed_estimator(filter, smoother);
    const GroupRow* row = find_group_row(rows, label, spec.group);
    if (!row) continue;
    const GroupRow* filtered = find_group_row(rows, filter, spec.group);
    const std::string block = spec.key + "." + estimator_key(filter);
    for (const auto& var : table_variables(paper, block, spec.group == "asymmetric")) {
      const int m = static_cast<int>(metric_from_key(var));
      const evaluation::Aggregate& a = row->rmse[m];
      const double filter_mean = filtered && filtered->rmse[m].count ? filtered->rmse[m].mean : kNaN;
      t.add_row({evaluation::Cell::text(label), evaluation::Cell::text(metric_label(static_cast<Metric>(m)), var),
                 evaluation::Cell::count(a.count), evaluation::Cell::number(filter_mean),
                 evaluation::Cell::number(a.mean), evaluation::Cell::number(a.std), evaluation::Cell::number(a.max),
                 evaluation::Cell::number(filter_mean > 0 ? a.mean / filter_mean : kNaN)},
                {{{label, var}, evaluation::JsonValue::statistics(a)}});
    }
  }
  return t;
}

}  // namespace ridesense::pipeline
