#include "pipeline/evaluate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <utility>

#include "fileio/hdf5_file.h"
#include "io/openloop_file.h"
#include "io/reference_file.h"
#include "math/demand.h"
#include "pipeline/generate.h"
#include "pipeline/parallel_for.h"
#include "math/types.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;
using reduced::StateIndex;


struct MetricInfo {
  const char* key;
  const char* label;
};
constexpr std::array<MetricInfo, kMetricCount> kMetrics = {{
    {"centre_of_gravity", "Centre of gravity [m]"},
    {"roll", "Roll angle [rad]"},
    {"pitch", "Pitch angle [rad]"},
    {"suspension_deflection", "Suspension deflection [m]"},
    {"contact_point_height", "Contact point height [m]"},
    {"loaded_radius", "Loaded radius [m]"},
}};

std::vector<double> table_column(const io::Table& t, std::size_t c) { return t.column(c); }

void check_lengths(const RideSignals& a, const RideSignals& b, const std::string& what) {
  if (a.pitch.size() != b.pitch.size() || a.pitch.empty())
    throw std::invalid_argument(what + ": " + std::to_string(a.pitch.size()) +
                                " samples against the reference's " + std::to_string(b.pitch.size()));
}

evaluation::CornerSignals minus_steady(const evaluation::CornerSignals& s,
                                       const evaluation::SteadyStateWindow& w) {
  evaluation::CornerSignals out = s;
  for (auto& v : out) {
    const double s0 = evaluation::steady_state_value(v, w);
    for (double& x : v) x -= s0;
  }
  return out;
}
std::vector<double> minus_steady(std::vector<double> v, const evaluation::SteadyStateWindow& w) {
  const double s0 = evaluation::steady_state_value(v, w);
  for (double& x : v) x -= s0;
  return v;
}

}  // namespace

const char* metric_key(Metric m) { return kMetrics[static_cast<int>(m)].key; }
const char* metric_label(Metric m) { return kMetrics[static_cast<int>(m)].label; }

Metric metric_from_key(const std::string& key) {
  std::string known;
  for (int i = 0; i < kMetricCount; ++i) {
    if (key == kMetrics[i].key) return static_cast<Metric>(i);
    known += std::string(i ? ", " : "") + kMetrics[i].key;
  }
  throw std::invalid_argument("unknown variable '" + key + "' (expected one of " + known + ")");
}

RideSignals ride_signals(const std::vector<double>& time, const std::vector<reduced::StateVec>& states) {
  RIDESENSE_DEMAND(time.size() == states.size(), "ride_signals: " + std::to_string(time.size()) + " times for " +
                                                     std::to_string(states.size()) + " states");
  RideSignals s;
  s.time = time;
  const std::size_t n = states.size();
  s.z_cg.resize(n);
  s.roll.resize(n);
  s.pitch.resize(n);
  for (int i = 0; i < 4; ++i) {
    s.deflection[i].resize(n);
    s.contact_height[i].resize(n);
    s.loaded_radius[i].resize(n);
  }
  for (std::size_t k = 0; k < n; ++k) {
    const reduced::StateVec& x = states[k];
    s.z_cg[k] = x[StateIndex::kZ + StateIndex::kZcg];
    s.roll[k] = x[StateIndex::kZ + StateIndex::kRoll];
    s.pitch[k] = x[StateIndex::kZ + StateIndex::kPitch];
    for (int i = 0; i < 4; ++i) {
      s.deflection[i][k] = x[StateIndex::kDl + i];
      s.contact_height[i][k] = x[StateIndex::kZr + i];
      s.loaded_radius[i][k] = x[StateIndex::kZ + StateIndex::kWheel + i] - x[StateIndex::kZr + i];
    }
  }
  return s;
}

RideSignals reference_signals(const io::ReferenceFile& ref) {
  RideSignals s;
  s.time = table_column(ref.truth_time, 0);
  s.z_cg = table_column(ref.z, 0);
  s.roll = table_column(ref.z, 1);
  s.pitch = table_column(ref.z, 2);
  for (int i = 0; i < 4; ++i) {
    s.deflection[i] = table_column(ref.strut_length, i);
    s.contact_height[i] = table_column(ref.contact_height, i);
    s.loaded_radius[i] = table_column(ref.loaded_radius, i);
  }
  return s;
}

RunComparison compare_runs(const RideSignals& estimate, const RideSignals& truth,
                           const evaluation::SteadyStateWindow* window) {
  check_lengths(estimate, truth, "estimate");
  RunComparison c;
  auto one = [&](Metric m, const std::vector<double>& e, const std::vector<double>& t) {
    const int i = static_cast<int>(m);
    if (window) {
      const auto er = minus_steady(e, *window), tr = minus_steady(t, *window);
      c.rmse[i] = evaluation::rmse(er, tr);
      c.max_abs[i] = evaluation::max_abs_error(er, tr);
    } else {
      c.rmse[i] = evaluation::rmse(e, t);
      c.max_abs[i] = evaluation::max_abs_error(e, t);
    }
  };
  auto corners = [&](Metric m, const evaluation::CornerSignals& e, const evaluation::CornerSignals& t) {
    const int i = static_cast<int>(m);
    if (window) {
      c.rmse[i] = evaluation::mean_corner_relative_rmse(e, t, *window);
      c.max_abs[i] = evaluation::mean_corner_max_abs(minus_steady(e, *window), minus_steady(t, *window));
    } else {
      c.rmse[i] = evaluation::mean_corner_rmse(e, t);
      c.max_abs[i] = evaluation::mean_corner_max_abs(e, t);
    }
  };
  one(Metric::kCentreOfGravity, estimate.z_cg, truth.z_cg);
  one(Metric::kRoll, estimate.roll, truth.roll);
  one(Metric::kPitch, estimate.pitch, truth.pitch);
  corners(Metric::kSuspensionDeflection, estimate.deflection, truth.deflection);
  if (estimate.has_contact_height && truth.has_contact_height) {
    corners(Metric::kContactPointHeight, estimate.contact_height, truth.contact_height);
  } else {
    c.rmse[static_cast<int>(Metric::kContactPointHeight)] = kNaN;
    c.max_abs[static_cast<int>(Metric::kContactPointHeight)] = kNaN;
  }
  corners(Metric::kLoadedRadius, estimate.loaded_radius, truth.loaded_radius);
  return c;
}

ReferenceSet::ReferenceSet(std::string folder) : folder_(std::move(folder)) {
  if (!fs::is_directory(folder_)) throw std::invalid_argument(folder_ + ": not a folder of reference files");
}

std::vector<std::string> ReferenceSet::ids() const {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(folder_))
    if (e.path().extension() == ".h5") out.push_back(e.path().stem().string());
  std::sort(out.begin(), out.end());
  return out;
}

const ReferenceSet::Run& ReferenceSet::get(const std::string& id) {
  // One lock for the map and the read: the reads are HDF5's, serialised anyway.
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = runs_.find(id);
  if (it != runs_.end()) return *it->second;
  const std::string path = reference_path(folder_, id);
  io::ReferenceParts parts;
  parts.config = parts.all_truth = parts.chassis_rates = parts.sensors = false;
  const io::ReferenceFile ref = io::read_reference_file(path, parts);
  auto run = std::make_unique<Run>();
  run->path = path;
  run->fingerprint = ref.fingerprint;
  run->scenario = ref.scenario;
  run->truth = reference_signals(ref);
  return *runs_.emplace(id, std::move(run)).first->second;
}

const ReferenceSet::Header& ReferenceSet::header(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = headers_.find(id);
  if (it != headers_.end()) return *it->second;
  auto h = std::make_unique<Header>();
  if (const auto run = runs_.find(id); run != runs_.end()) {
    h->path = run->second->path;
    h->fingerprint = run->second->fingerprint;
    h->scenario = run->second->scenario;
  } else {
    h->path = reference_path(folder_, id);
    io::ReferenceParts attributes;  // the root attributes: no table
    attributes.config = attributes.all_truth = attributes.ride_truth = attributes.chassis_rates =
        attributes.sensors = false;
    const io::ReferenceFile ref = io::read_reference_file(h->path, attributes);
    h->fingerprint = ref.fingerprint;
    h->scenario = ref.scenario;
  }
  return *headers_.emplace(id, std::move(h)).first->second;
}

EvaluatedRun evaluate_run(const std::string& path, const std::string& id, const std::string& estimator,
                          const RideSignals& estimate, const vehicle::Scenario& scenario, const RideSignals& truth) {
  EvaluatedRun run;
  run.id = id;
  run.estimator = estimator;
  run.path = path;
  run.scenario = scenario;
  const evaluation::SteadyStateWindow w = evaluation::samples_before(truth.time, scenario.obstacle_time);
  run.errors = compare_runs(estimate, truth);
  run.relative = compare_runs(estimate, truth, &w);
  return run;
}

namespace {

EvaluatedRun evaluate_one(const std::string& path, const std::string& id, const std::string& estimator,
                          const RideSignals& estimate, ReferenceSet& references) {
  const ReferenceSet::Run& ref = references.get(id);
  if (estimate.pitch.size() != ref.truth.pitch.size())
    throw std::invalid_argument(path + ": " + std::to_string(estimate.pitch.size()) +
                                " samples, its reference " + ref.path + " has " +
                                std::to_string(ref.truth.pitch.size()));
  return evaluate_run(path, id, estimator, estimate, ref.scenario, ref.truth);
}

}  // namespace

std::string smoothed_estimator(const std::string& estimator, const std::string& smoother) {
  return estimator + "+" + smoother;
}

std::vector<EvaluatedRun> evaluate_estimates(const std::vector<std::string>& files, ReferenceSet& references,
                                             const EvaluateOptions& options) {
  // One slot per file (its run and its smoothed run), filled in parallel, joined in file order.
  std::vector<std::vector<EvaluatedRun>> slots(files.size());
  parallel_for_each(files.size(), options.jobs, [&](std::size_t k) {
    const std::string& path = files[k];
    const EstimateFile est = read_estimate_file(path);
    const ReferenceSet::Run& ref = references.get(est.provenance.scenario_id);
    if (options.check_fingerprint && est.provenance.reference_fingerprint != ref.fingerprint)
      throw std::invalid_argument(path + ": made from a reference with fingerprint '" +
                                  est.provenance.reference_fingerprint + "', but " + ref.path +
                                  " has '" + ref.fingerprint +
                                  "' (estimates of another dataset; re-run ekf-run)");
    std::vector<EvaluatedRun>& out = slots[k];
    out.push_back(evaluate_one(path, est.provenance.scenario_id, est.provenance.estimator,
                               ride_signals(est.time, est.state), references));
    if (est.has_smoothed) {
      out.push_back(evaluate_one(path, est.provenance.scenario_id,
                                 smoothed_estimator(est.provenance.estimator, est.smoother),
                                 ride_signals(est.time, est.smoothed), references));
      out.back().smoother = est.smoother;
    }
  });
  std::vector<EvaluatedRun> runs;
  runs.reserve(files.size());
  for (auto& slot : slots)
    for (auto& r : slot) runs.push_back(std::move(r));
  return runs;
}

std::vector<EvaluatedRun> evaluate_openloop(const std::vector<std::string>& files, ReferenceSet& references,
                                            const EvaluateOptions& options) {
  std::vector<EvaluatedRun> runs(files.size());
  parallel_for_each(files.size(), options.jobs, [&](std::size_t k) {
    io::OpenLoopFile f = io::read_openloop_file(files[k]);
    RideSignals s;
    s.time = std::move(f.time);
    s.z_cg = std::move(f.z_cg);
    s.roll = std::move(f.roll);
    s.pitch = std::move(f.pitch);
    s.deflection = std::move(f.strut_length);
    s.loaded_radius = std::move(f.loaded_radius);
    s.has_contact_height = false;
    runs[k] = evaluate_one(files[k], f.scenario_id, "openloop", s, references);
  });
  return runs;
}

std::vector<std::string> estimate_files_in(const std::string& folder) {
  if (!fs::is_directory(folder)) {
    if (fs::exists(folder)) return {folder};
    throw std::invalid_argument(folder + ": no such file or folder");
  }
  std::vector<std::string> files;
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(folder)) entries.push_back(e.path());
  std::sort(entries.begin(), entries.end());
  for (const auto& p : entries) {
    if (fs::is_directory(p)) {
      std::vector<std::string> sub;
      for (const auto& e : fs::directory_iterator(p))
        if (e.path().extension() == ".h5") sub.push_back(e.path().string());
      std::sort(sub.begin(), sub.end());
      files.insert(files.end(), sub.begin(), sub.end());
    } else if (p.extension() == ".h5") {
      files.push_back(p.string());
    }
  }
  if (files.empty()) throw std::invalid_argument(folder + ": no estimate files (*.h5)");
  return files;
}

const std::vector<std::string>& group_fields() {
  static const std::vector<std::string> fields = {"symmetry", "side", "shape", "speed",     "height",
                                                  "length",   "road", "class", "estimator", "all"};
  return fields;
}

std::string group_label(const EvaluatedRun& run, const std::string& field) {
  const vehicle::Scenario& s = run.scenario;
  char b[32];
  if (field == "symmetry") return s.symmetric() ? "symmetric" : "asymmetric";
  if (field == "side") return vehicle::to_string(s.side);
  if (field == "shape") return vehicle::to_string(s.shape);
  if (field == "speed") return std::snprintf(b, sizeof b, "%.1f", s.speed), b;
  if (field == "height") return std::snprintf(b, sizeof b, "%.2f", s.height), b;
  if (field == "length") return std::snprintf(b, sizeof b, "%.2f", s.length), b;
  if (field == "road") return vehicle::to_string(s.road);
  if (field == "class") return s.road_class.empty() ? "-" : s.road_class;
  if (field == "estimator") return run.estimator;
  if (field == "all") return "all";
  std::string known;
  for (const auto& f : group_fields()) known += (known.empty() ? "" : ", ") + f;
  throw std::invalid_argument("unknown group field '" + field + "' (expected one of " + known + ")");
}

std::vector<GroupRow> group_runs(const std::vector<EvaluatedRun>& runs, const std::string& field,
                                 bool relative) {
  std::vector<std::string> estimators, groups;
  for (const auto& r : runs) {
    if (std::find(estimators.begin(), estimators.end(), r.estimator) == estimators.end())
      estimators.push_back(r.estimator);
    const std::string g = group_label(r, field);
    if (std::find(groups.begin(), groups.end(), g) == groups.end()) groups.push_back(g);
  }
  if (field == "speed" || field == "height" || field == "length")
    std::sort(groups.begin(), groups.end(),
              [](const std::string& a, const std::string& b) { return std::stod(a) < std::stod(b); });
  std::vector<GroupRow> rows;
  for (const auto& e : estimators)
    for (const auto& g : groups) {
      GroupRow row;
      row.estimator = e;
      row.group = g;
      for (int m = 0; m < kMetricCount; ++m) {
        std::vector<double> rmse, max_abs;
        for (const auto& r : runs)
          if (r.estimator == e && group_label(r, field) == g && std::isfinite(r.get(relative).rmse[m])) {
            rmse.push_back(r.get(relative).rmse[m]);
            max_abs.push_back(r.get(relative).max_abs[m]);
          }
        if (!rmse.empty()) {
          row.rmse[m] = evaluation::aggregate(rmse);
          row.max_abs[m] = evaluation::aggregate(max_abs);
          row.runs = std::max(row.runs, rmse.size());
        }
      }
      if (row.runs > 0) rows.push_back(row);
    }
  return rows;
}

const GroupRow* find_group_row(const std::vector<GroupRow>& rows, const std::string& estimator,
                               const std::string& group) {
  for (const auto& r : rows)
    if (r.estimator == estimator && r.group == group) return &r;
  return nullptr;
}

}  // namespace ridesense::pipeline
