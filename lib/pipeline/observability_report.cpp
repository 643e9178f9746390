#include "pipeline/observability_report.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "io/reference_file.h"
#include "evaluation/table.h"
#include "fileio/text_file.h"
#include "pipeline/estimation.h"
#include "pipeline/tables.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;
using estimation::MeasurementSet;
using reduced::StateVec;

constexpr double kDatasetScaleFloor = 1e-3;  ///< of the physical scale, for states that never move

/// The sampled truth states of one reference file.
struct SampledRun {
  std::string id, path;
  std::vector<StateVec> states;
  std::vector<double> time;  ///< [s]
  std::vector<RunPhase> phase;
};

SampledRun sample_run(const std::string& path, double stride) {
  const io::ReferenceFile ref = io::read_reference_file(path);
  const estimation::TruthRun truth = truth_states(ref);
  SampledRun run;
  run.id = ref.scenario_id;
  run.path = path;
  const std::size_t n = ref.truth_time.rows;
  const double step = n > 1 ? ref.truth_time.at(1, 0) - ref.truth_time.at(0, 0) : stride;
  const std::size_t every = std::max<std::size_t>(1, static_cast<std::size_t>(std::llround(stride / step)));
  const bool flat = ref.scenario.shape == vehicle::ObstacleShape::kFlat;
  for (std::size_t k = 0; k < n; k += every) {
    const double t = ref.truth_time.at(k, 0);
    bool airborne = false;
    for (std::size_t i = 0; i < 4; ++i) airborne |= !(ref.tyre_force.at(k, i) > 0.0);
    run.states.push_back(truth[k]);
    run.time.push_back(t);
    // A sample at the obstacle time itself counts as moving (half a step of margin, so that
    // the rounding of t cannot decide).
    run.phase.push_back(flat || t < ref.scenario.obstacle_time - 0.5 * step ? RunPhase::kRest
                        : airborne                            ? RunPhase::kAirborne
                                                              : RunPhase::kContact);
  }
  return run;
}

/// Runs `work(k)` for k in [0, count) on `jobs` threads; rethrows the first error as thrown.
template <class Work>
void parallel_for(std::size_t count, int jobs, Work work) {
  std::atomic<std::size_t> next{0};
  std::mutex error_mutex;
  std::exception_ptr first_error;
  auto worker = [&]() {
    for (std::size_t k = next++; k < count; k = next++) {
      try {
        work(k);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!first_error) first_error = std::current_exception();
        next = count;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 1; j < std::max(1, jobs); ++j) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  if (first_error) std::rethrow_exception(first_error);
}

/// Standard deviation of each state over all samples, floored.
StateVec dataset_spread(const std::vector<SampledRun>& runs) {
  StateVec sum = StateVec::Zero(), sum_sq = StateVec::Zero();
  double count = 0;
  for (const auto& r : runs)
    for (const StateVec& x : r.states) {
      sum += x;
      count += 1;
    }
  const StateVec mean = sum / std::max(1.0, count);
  for (const auto& r : runs)
    for (const StateVec& x : r.states) sum_sq += (x - mean).cwiseAbs2();
  const StateVec spread = (sum_sq / std::max(1.0, count - 1)).cwiseSqrt();
  return spread.cwiseMax(kDatasetScaleFloor * estimation::physical_state_scale());
}

using evaluation::format_number;
using evaluation::Notation;

/// A tolerance or a stride as the flags take it ("1e-08", "50").
std::string tol_text(double t) { return format_number(t, 6); }
std::string sci(double v) { return format_number(v, 1, Notation::kExponent); }

std::string paper_text(const io::PaperTables& paper, const SetObservability& s) {
  if (s.paper_key.empty()) return "30 (text)";  // section 4.2: the estimators are always observable
  const auto text = paper.text(s.paper_key);
  return text ? *text : "-";
}

}  // namespace

std::string ObservabilityOptions::validate() const {
  if (data_dir.empty()) return "--data: empty folder name";
  auto problem = [](const std::string& flag, const std::string& what, double value) {
    return flag + ": " + what + " (got " + tol_text(value) + ")";
  };
  const std::string positive = "must be a finite number > 0";
  if (!(stride > 0.0) || !std::isfinite(stride)) return problem("--stride-ms", positive, stride * 1e3);
  if (!(tolerance > 0.0 && tolerance < 1.0))
    return problem("--tolerance", "must be a number in (0, 1)", tolerance);
  for (double t : sensitivity)
    if (!(t > 0.0 && t < 1.0)) return problem("--sensitivity", "every tolerance must be in (0, 1)", t);
  // The report keys its ranks by the printed tolerance: two that differ only beyond its digits
  // would be one key given twice.
  std::vector<double> all = sensitivity;
  all.push_back(tolerance);
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  for (std::size_t k = 1; k < all.size(); ++k)
    if (tol_text(all[k - 1]) == tol_text(all[k]))
      return "--sensitivity: two tolerances print as the same " + tol_text(all[k]) +
             " (6 significant digits; with --tolerance): give tolerances that differ in them";
  if (!(gravity > 0.0) || !std::isfinite(gravity)) return problem("--gravity", positive, gravity);
  if (!(time_step > 0.0) || !std::isfinite(time_step)) return problem("time step", positive, time_step);
  if (jobs < 1) return problem("--jobs", "must be >= 1", jobs);
  return {};
}

void RankRange::add(int rank) {
  if (count == 0) {
    min = max = rank;
  } else {
    min = std::min(min, rank);
    max = std::max(max, rank);
  }
  ++count;
}

void RankRange::merge(const RankRange& other) {
  if (other.count == 0) return;
  if (count == 0) {
    *this = other;
    return;
  }
  min = std::min(min, other.min);
  max = std::max(max, other.max);
  count += other.count;
}

std::string RankRange::text() const {
  if (count == 0) return "-";
  if (min == max) return std::to_string(min);
  return std::to_string(min) + "-" + std::to_string(max);
}

std::vector<MeasurementSet> observability_report_sets() {
  std::vector<MeasurementSet> sets = estimation::observability_sets();
  sets.push_back(estimation::make_measurement_set("imu+zcg+hc+zr"));     // estimator 1 (eq. 62)
  sets.push_back(estimation::make_measurement_set("imu+zcg+hc+zr+dl"));  // estimator 2
  return sets;
}

std::string paper_rank_key(const std::string& set_name) {
  for (const MeasurementSet& s : estimation::observability_sets()) {
    if (s.name != set_name) continue;
    const bool constraint = ("+" + set_name + "+").find("+hc+") != std::string::npos;
    return std::string(constraint ? "table9" : "table8") + "_observability_rank." + set_name;
  }
  return "";
}

StateRanks state_observability_ranks(const reduced::ReducedModel& model,
                                     const std::vector<MeasurementSet>& sets, const StateVec& x,
                                     double time_step, double gravity, const StateVec& scale,
                                     const std::vector<double>& tolerances,
                                     double reference_tolerance, bool cross_check) {
  if (!x.allFinite()) throw std::invalid_argument("non-finite state");
  estimation::StateMat a;
  estimation::propagate(model, x, time_step, &a);
  const auto generator = estimation::ScaledGenerator::from_discrete(a, time_step, scale);
  StateRanks out;
  out.rank.resize(sets.size());
  out.smallest_pivot.assign(sets.size(), 1.0);
  out.largest_rejected.assign(sets.size(), 0.0);
  out.close_call.assign(sets.size(), false);
  for (std::size_t s = 0; s < sets.size(); ++s) {
    estimation::MeasVec h;
    estimation::MeasJac hj;
    estimation::measure(model, sets[s], gravity, x, &h, &hj);
    const std::vector<estimation::ObservabilityAnalysis> per_tolerance = generator.analyse(hj, tolerances);
    for (std::size_t t = 0; t < tolerances.size(); ++t) {
      const estimation::ObservabilityAnalysis& r = per_tolerance[t];
      out.rank[s].push_back(r.rank);
      if (tolerances[t] == reference_tolerance) {
        for (double p : r.pivots) out.smallest_pivot[s] = std::min(out.smallest_pivot[s], p);
        out.largest_rejected[s] = r.largest_rejected;
        out.close_call[s] = out.smallest_pivot[s] < kMarginFactor * reference_tolerance ||
                            out.largest_rejected[s] > reference_tolerance / kMarginFactor;
      }
    }
    if (cross_check) {
      out.stacked.push_back(
          estimation::stacked_observability_rank(a, hj, time_step, scale, reference_tolerance));
      out.naive.push_back(estimation::naive_observability_rank(a, hj));
    }
  }
  return out;
}

ObservabilityReport run_observability_analysis(const reduced::ReducedModel& model,
                                               const ObservabilityOptions& options) {
  if (const std::string why = options.validate(); !why.empty()) throw std::invalid_argument(why);
  const auto t0 = std::chrono::steady_clock::now();
  if (!fs::is_directory(options.data_dir))
    throw std::invalid_argument(options.data_dir + ": not a folder");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(options.data_dir))
    if (e.path().extension() == ".h5") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::invalid_argument(options.data_dir + ": no reference files (*.h5)");

  ObservabilityReport report;
  report.options = options;
  report.tolerances = options.sensitivity;
  report.tolerances.push_back(options.tolerance);
  std::sort(report.tolerances.begin(), report.tolerances.end(), std::greater<double>());
  report.tolerances.erase(std::unique(report.tolerances.begin(), report.tolerances.end()),
                          report.tolerances.end());
  const std::size_t nt = report.tolerances.size();
  const std::size_t t_default =
      std::find(report.tolerances.begin(), report.tolerances.end(), options.tolerance) -
      report.tolerances.begin();

  // Pass 1: the sampled truth states of every file (I/O only).
  std::vector<SampledRun> runs(files.size());
  parallel_for(files.size(), options.jobs,
               [&](std::size_t k) { runs[k] = sample_run(files[k], options.stride); });
  report.scale = options.dataset_scale ? dataset_spread(runs) : estimation::physical_state_scale();

  // Pass 2: the ranks of every sampled state (numerics only, one task per state).
  const std::vector<MeasurementSet> sets = observability_report_sets();
  struct Task {
    std::size_t run, sample;
  };
  std::vector<Task> tasks;
  for (std::size_t r = 0; r < runs.size(); ++r)
    for (std::size_t k = 0; k < runs[r].states.size(); ++k) tasks.push_back({r, k});
  std::vector<StateRanks> results(tasks.size());
  parallel_for(tasks.size(), options.jobs, [&](std::size_t k) {
    const SampledRun& run = runs[tasks[k].run];
    try {
      results[k] = state_observability_ranks(model, sets, run.states[tasks[k].sample],
                                             options.time_step, options.gravity, report.scale,
                                             report.tolerances, options.tolerance,
                                             options.cross_check);
    } catch (const std::exception& e) {
      char b[64];
      std::snprintf(b, sizeof b, " at t = %.3f s: ", run.time[tasks[k].sample]);
      throw std::runtime_error(run.path + b + e.what());
    }
  });

  // The exact static equilibrium of the reduced model, for reference.
  const StateRanks at_static = state_observability_ranks(
      model, sets, model.static_state(), options.time_step, options.gravity, report.scale,
      report.tolerances, options.tolerance, false);

  // Aggregation, in file and time order (independent of the number of threads).
  report.sets.resize(sets.size());
  for (std::size_t s = 0; s < sets.size(); ++s) {
    report.sets[s].set = sets[s].name;
    report.sets[s].paper_key = paper_rank_key(sets[s].name);
    report.sets[s].by_tolerance.resize(nt);
    report.sets[s].rest_by_tolerance.resize(nt);
    report.sets[s].static_by_tolerance = at_static.rank[s];
    report.sets[s].static_rank = at_static.rank[s][t_default];
  }
  report.runs.resize(runs.size());
  for (std::size_t r = 0; r < runs.size(); ++r) {
    report.runs[r].id = runs[r].id;
    report.runs[r].path = runs[r].path;
    report.runs[r].sets.resize(sets.size());
  }
  for (std::size_t k = 0; k < tasks.size(); ++k) {
    const SampledRun& run = runs[tasks[k].run];
    const RunPhase phase = run.phase[tasks[k].sample];
    const StateRanks& sr = results[k];
    RunObservability& rr = report.runs[tasks[k].run];
    ++rr.samples;
    ++report.samples;
    if (phase == RunPhase::kRest) {
      ++rr.rest_samples;
      ++report.rest_samples;
    } else if (phase == RunPhase::kAirborne) {
      ++rr.airborne_samples;
      ++report.airborne_samples;
    }
    for (std::size_t s = 0; s < sets.size(); ++s) {
      SetObservability& so = report.sets[s];
      const int rank = sr.rank[s][t_default];
      so.all.add(rank);
      (phase == RunPhase::kRest      ? so.rest
       : phase == RunPhase::kContact ? so.contact
                                     : so.airborne)
          .add(rank);
      rr.sets[s].add(rank);
      for (std::size_t t = 0; t < nt; ++t) {
        so.by_tolerance[t].add(sr.rank[s][t]);
        if (phase == RunPhase::kRest) so.rest_by_tolerance[t].add(sr.rank[s][t]);
      }
      so.smallest_pivot = std::min(so.smallest_pivot, sr.smallest_pivot[s]);
      so.largest_rejected = std::max(so.largest_rejected, sr.largest_rejected[s]);
      if (sr.close_call[s]) ++so.close_calls;
      if (options.cross_check) {
        so.stacked.add(sr.stacked[s]);
        so.naive.add(sr.naive[s]);
      }
    }
  }
  report.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

namespace {

using evaluation::Cell;

/// A range as two CSV cells (min, max), nothing when empty.
void range_cells(const RankRange& r, std::vector<Cell>* cells) {
  cells->push_back(r.count ? Cell::count(static_cast<std::size_t>(r.min)) : Cell::nothing());
  cells->push_back(r.count ? Cell::count(static_cast<std::size_t>(r.max)) : Cell::nothing());
}

/// The ranks of every set: ranks.md's first table (the Markdown columns) and ranks.csv (the CSV
/// columns, read back by `evaluate report` for Tables 8-9).
evaluation::Table ranks_table(const ObservabilityReport& report, const io::PaperTables& paper) {
  const ObservabilityOptions& o = report.options;
  std::vector<evaluation::Column> columns = {
      {"set", "set"},     {"", "paper_key"},         {"paper", "paper"},    {"ours", ""},
      {"", "min"},        {"", "max"},               {"at rest", ""},       {"", "rest_min"},
      {"", "rest_max"},   {"moving, in contact", ""}, {"", "contact_min"},   {"", "contact_max"},
      {"wheel airborne", ""}, {"", "airborne_min"},   {"", "airborne_max"},  {"static eq.", "static"}};
  for (double t : report.tolerances)
    for (const char* what : {"_min", "_max", "_rest_min", "_rest_max", "_static"})
      columns.push_back({"", "tol_" + tol_text(t) + what});
  if (o.cross_check) {
    columns.push_back({"naive raw O", ""});
    columns.push_back({"stacked scaled O", ""});
  }
  for (const char* name : {"naive_min", "naive_max", "stacked_min", "stacked_max"}) columns.push_back({"", name});
  for (const evaluation::Column& c : std::vector<evaluation::Column>{{"smallest pivot", "smallest_pivot"},
                                                                     {"largest rejected", "largest_rejected"},
                                                                     {"close calls", ""},
                                                                     {"", "close_calls"},
                                                                     {"", "samples"}})
    columns.push_back(c);
  evaluation::Table t("observability_ranks", "Observability rank of O (eq. 60, n = 30), Tables 8-9", std::move(columns));
  for (const SetObservability& s : report.sets) {
    std::vector<Cell> cells = {Cell::text(s.set), Cell::text(s.paper_key), Cell::text(paper_text(paper, s)),
                               Cell::text(s.all.text())};
    range_cells(s.all, &cells);
    cells.push_back(Cell::text(s.rest.text()));
    range_cells(s.rest, &cells);
    cells.push_back(Cell::text(s.contact.text()));
    range_cells(s.contact, &cells);
    cells.push_back(Cell::text(s.airborne.text()));
    range_cells(s.airborne, &cells);
    cells.push_back(Cell::number(s.static_rank));
    for (std::size_t k = 0; k < report.tolerances.size(); ++k) {
      range_cells(s.by_tolerance[k], &cells);
      range_cells(s.rest_by_tolerance[k], &cells);
      cells.push_back(Cell::number(s.static_by_tolerance[k]));
    }
    if (o.cross_check) {
      cells.push_back(Cell::text(s.naive.text()));
      cells.push_back(Cell::text(s.stacked.text()));
    }
    range_cells(s.naive, &cells);
    range_cells(s.stacked, &cells);
    cells.push_back(Cell::number(s.smallest_pivot).shown_as(sci(s.smallest_pivot)));
    cells.push_back(Cell::number(s.largest_rejected).shown_as(sci(s.largest_rejected)));
    const double percent = 100.0 * static_cast<double>(s.close_calls) / std::max(1L, s.all.count);
    cells.push_back(Cell::text(format_number(percent, 1, Notation::kFixed) + " %"));
    cells.push_back(Cell::number(static_cast<double>(s.close_calls)));
    cells.push_back(Cell::number(static_cast<double>(s.all.count)));
    t.add_row(std::move(cells));
  }
  return t;
}

/// ranks.md's second table: the rank at each tolerance of the sensitivity study.
evaluation::Table sensitivity_table(const ObservabilityReport& report, const io::PaperTables& paper) {
  std::vector<evaluation::Column> columns = {{"set", ""}, {"paper", ""}};
  for (double t : report.tolerances)
    columns.push_back({tol_text(t) + (t == report.options.tolerance ? " (default)" : ""), ""});
  evaluation::Table table("observability_sensitivity", "Sensitivity to the tolerance", std::move(columns));
  for (const SetObservability& s : report.sets) {
    std::vector<Cell> cells = {Cell::text(s.set), Cell::text(paper_text(paper, s))};
    for (std::size_t t = 0; t < report.tolerances.size(); ++t)
      cells.push_back(Cell::text(s.by_tolerance[t].text() + " (" + s.rest_by_tolerance[t].text() + "; " +
                                 std::to_string(s.static_by_tolerance[t]) + ")"));
    table.add_row(std::move(cells));
  }
  return table;
}

}  // namespace

std::string format_observability_report(const ObservabilityReport& report,
                                        const io::PaperTables& paper) {
  const ObservabilityOptions& o = report.options;
  std::string out = "Observability rank of O (eq. 60, n = 30), Tables 8-9: min-max over " +
                    std::to_string(report.samples) + " sampled truth states of " +
                    std::to_string(report.runs.size()) + " runs (every " + tol_text(o.stride * 1e3) +
                    " ms; " + std::to_string(report.rest_samples) + " at rest before the obstacle, " +
                    std::to_string(report.airborne_samples) +
                    " with a wheel airborne)\nscaled orthogonal staircase on F = (A - I)/dt, "
                    "relative tolerance " + tol_text(o.tolerance) + ", scale " +
                    (o.dataset_scale ? "dataset spread" : "physical") + "\n\n";
  out += ranks_table(report, paper).markdown();
  out += "\n(close calls: states with a staircase decision within a factor " +
         tol_text(kMarginFactor) + " of the tolerance)\n";
  out += "\nSensitivity to the tolerance: all states (at rest; static equilibrium)\n\n";
  out += sensitivity_table(report, paper).markdown();
  return out;
}

void write_observability_report(const ObservabilityReport& report, const io::PaperTables& paper,
                                const std::string& output_dir) {
  fs::create_directories(output_dir);
  const fs::path dir(output_dir);
  const ObservabilityOptions& o = report.options;
  auto write = [&dir](const char* name, const std::string& text) {
    io::write_file_atomically((dir / name).string(), text, "observability report");
  };
  write("ranks.md", format_observability_report(report, paper));
  write("ranks.csv", ranks_table(report, paper).csv());
  // JSON keyed like configs/paper_tables.yaml (the tables of `evaluate report`), then the details.
  using evaluation::JsonValue;
  evaluation::JsonObject json;
  for (const char* table : {"table8_observability_rank", "table9_observability_rank"}) {
    std::vector<RankRow> rows;
    for (const SetObservability& s : report.sets)
      if (s.paper_key.rfind(table, 0) == 0) rows.push_back({s.set, s.all.text(), paper_text(paper, s)});
    json.set({table}, JsonValue::rendered(rank_table(table, table, rows).json()));
  }
  json.set({"tolerance"}, JsonValue::number(o.tolerance));
  json.set({"tolerances"}, JsonValue::numbers(report.tolerances));
  json.set({"stride_s"}, JsonValue::number(o.stride));
  json.set({"time_step_s"}, JsonValue::number(o.time_step));
  json.set({"gravity"}, JsonValue::number(o.gravity));
  json.set({"scale_kind"}, JsonValue::text(o.dataset_scale ? "dataset" : "physical"));
  json.set({"scale"}, JsonValue::numbers(std::vector<double>(report.scale.data(), report.scale.data() + reduced::kStateSize)));
  json.set({"runs"}, JsonValue::count(report.runs.size()));
  json.set({"samples"}, JsonValue::number(static_cast<double>(report.samples)));
  json.set({"rest_samples"}, JsonValue::number(static_cast<double>(report.rest_samples)));
  json.set({"airborne_samples"}, JsonValue::number(static_cast<double>(report.airborne_samples)));
  auto range_json = [](const RankRange& r) {
    if (r.count == 0) return JsonValue::null();
    evaluation::JsonObject range;
    range.set({"min"}, JsonValue::number(r.min));
    range.set({"max"}, JsonValue::number(r.max));
    range.set({"text"}, JsonValue::text(r.text()));
    range.set({"samples"}, JsonValue::number(static_cast<double>(r.count)));
    return JsonValue::object(range);
  };
  std::vector<JsonValue> sets;
  for (const SetObservability& s : report.sets) {
    evaluation::JsonObject set;
    set.set({"set"}, JsonValue::text(s.set));
    set.set({"paper_key"}, JsonValue::text(s.paper_key));
    set.set({"paper"}, JsonValue::text(paper_text(paper, s)));
    set.set({"all"}, range_json(s.all));
    set.set({"rest"}, range_json(s.rest));
    set.set({"contact"}, range_json(s.contact));
    set.set({"airborne"}, range_json(s.airborne));
    set.set({"static"}, JsonValue::number(s.static_rank));
    for (std::size_t t = 0; t < report.tolerances.size(); ++t) {
      const std::string tol = tol_text(report.tolerances[t]);
      set.set({"by_tolerance", tol, "all"}, JsonValue::text(s.by_tolerance[t].text()));
      set.set({"by_tolerance", tol, "rest"}, JsonValue::text(s.rest_by_tolerance[t].text()));
      set.set({"by_tolerance", tol, "static"}, JsonValue::number(s.static_by_tolerance[t]));
    }
    if (report.tolerances.empty()) set.set({"by_tolerance"}, JsonValue::object(evaluation::JsonObject()));
    set.set({"naive"}, range_json(s.naive));
    set.set({"stacked"}, range_json(s.stacked));
    set.set({"smallest_pivot"}, JsonValue::number(s.smallest_pivot));
    set.set({"largest_rejected"}, JsonValue::number(s.largest_rejected));
    set.set({"close_calls"}, JsonValue::number(static_cast<double>(s.close_calls)));
    sets.push_back(JsonValue::object(set));
  }
  json.set({"sets"}, JsonValue::array(sets, true));
  json.expand();
  write("ranks.json", json.render() + "\n");

  std::vector<evaluation::Column> run_columns = {{"", "scenario"}, {"", "samples"}, {"", "rest_samples"},
                                                 {"", "airborne_samples"}};
  for (const SetObservability& s : report.sets) {
    run_columns.push_back({"", s.set + "_min"});
    run_columns.push_back({"", s.set + "_max"});
  }
  evaluation::Table runs("observability_runs", "Observability rank per run", std::move(run_columns));
  for (const RunObservability& r : report.runs) {
    std::vector<Cell> cells = {Cell::text(r.id), Cell::number(static_cast<double>(r.samples)),
                               Cell::number(static_cast<double>(r.rest_samples)),
                               Cell::number(static_cast<double>(r.airborne_samples))};
    for (const RankRange& rr : r.sets) range_cells(rr, &cells);
    runs.add_row(std::move(cells));
  }
  write("runs.csv", runs.csv());
}

}  // namespace ridesense::pipeline
