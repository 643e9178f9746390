#include "pipeline/road_report.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <iterator>
#include <map>
#include <sstream>

#include "evaluation/road_metrics.h"
#include "evaluation/table.h"
#include "io/estimate_file.h"
#include "io/reference_file.h"
#include "math/iso8608.h"
#include "math/spectral.h"
#include "pipeline/generate.h"
#include "pipeline/parallel_for.h"
#include "pipeline/run_scores.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;
using evaluation::Cell;
using evaluation::Column;
using evaluation::JsonValue;

/// Target band of docs/roads.md: coherence >= 0.8 from 1 to 15 Hz on classes B-D.
constexpr double kTargetBandLo = 1.0, kTargetBandHi = 15.0;

RoadRunScore score_one(const std::string& path, const std::string& id, const std::string& estimator,
                       const RideSignals& estimate, const ReferenceSet::Run& ref) {
  RoadRunScore s;
  s.id = id;
  s.estimator = estimator;
  s.path = path;
  s.scenario = ref.scenario;
  const EvaluatedRun run = evaluate_run(path, id, estimator, estimate, ref.scenario, ref.truth);
  s.errors = run.errors;

  const std::vector<double>& t = ref.truth.time;
  const double rate = t.size() > 1 ? (t.size() - 1) / (t.back() - t.front()) : 0.0;
  evaluation::RoadMetricOptions options;
  // The lead-in, the rear axle's delay and the fade-in: the road is not yet fully rough before.
  const double wheelbase_delay = 3.0 / std::max(ref.scenario.speed, 1e-9);  // >= any wheelbase [m]
  options.skip_seconds = ref.scenario.obstacle_time + wheelbase_delay +
                         ref.scenario.road_fade_in / std::max(ref.scenario.speed, 1e-9);
  double log_true = 0.0, log_estimate = 0.0;
  int fitted_true = 0, fitted_estimate = 0;
  s.band_lo = 0.0;
  s.band_hi = std::numeric_limits<double>::infinity();
  bool band_everywhere = true;
  for (int i = 0; i < 4; ++i) {
    const evaluation::RoadReconstruction r = evaluation::assess_road(
        estimate.contact_height[i], ref.truth.contact_height[i], rate, ref.scenario.speed, options);
    s.contact_rmse += r.rmse / 4.0;
    // Share of the target band's bins where the coherence reaches the threshold: a measure that
    // one noisy bin does not break, beside the contiguous band.
    std::size_t in_target = 0, coherent = 0;
    for (std::size_t k = 0; k < r.frequency.size(); ++k) {
      if (r.frequency[k] < kTargetBandLo || r.frequency[k] > kTargetBandHi) continue;
      ++in_target;
      coherent += r.coherence[k] >= options.coherence_threshold;
    }
    if (in_target) s.target_share += static_cast<double>(coherent) / in_target / 4.0;
    const double target_true = math::band_integral(r.frequency, r.psd_true, kTargetBandLo, kTargetBandHi);
    if (target_true > 0.0) {
      s.target_nrmse +=
          std::sqrt(math::band_integral(r.frequency, r.psd_error, kTargetBandLo, kTargetBandHi) / target_true) / 4.0;
    }
    s.contact_nrmse += r.normalised_rmse / 4.0;
    s.band_nrmse += r.band_nrmse / 4.0;
    if (r.band_hi > r.band_lo) {
      s.band_lo = std::max(s.band_lo, r.band_lo);
      s.band_hi = std::min(s.band_hi, r.band_hi);
    } else {
      band_everywhere = false;
    }
    if (r.true_fit.bins > 0) log_true += std::log(r.true_fit.gd_n0), ++fitted_true;
    if (r.estimate_fit.bins > 0) log_estimate += std::log(r.estimate_fit.gd_n0), ++fitted_estimate;
    if (s.frequency.empty()) {
      s.frequency = r.frequency;
      s.psd_true.assign(r.frequency.size(), 0.0);
      s.psd_estimate.assign(r.frequency.size(), 0.0);
      s.coherence.assign(r.frequency.size(), 0.0);
    }
    for (std::size_t k = 0; k < s.frequency.size() && k < r.psd_true.size(); ++k) {
      s.psd_true[k] += r.psd_true[k] / 4.0;
      s.psd_estimate[k] += r.psd_estimate[k] / 4.0;
      s.coherence[k] += r.coherence[k] / 4.0;
    }
  }
  if (!band_everywhere || !(s.band_hi > s.band_lo)) s.band_lo = s.band_hi = 0.0;
  if (fitted_true == 4) {
    s.true_gd_n0 = std::exp(log_true / 4.0);
    s.true_class = math::iso8608::class_of(s.true_gd_n0);
  }
  if (fitted_estimate == 4) {
    s.estimated_gd_n0 = std::exp(log_estimate / 4.0);
    s.estimated_class = math::iso8608::class_of(s.estimated_gd_n0);
  }
  return s;
}

char nominal_class(const RoadRunScore& s) {
  return s.scenario.road_class.size() == 1 ? s.scenario.road_class[0] : '?';
}

bool covers_target(const RoadRunScore& s) {
  return s.band_lo <= kTargetBandLo && s.band_hi >= kTargetBandHi;
}

ReportTable present_table(const evaluation::Table& table) {
  ReportTable t;
  t.key = table.key();
  t.title = table.title();
  t.present = true;
  t.markdown = table.markdown();
  t.csv = table.csv();
  t.json = table.json();
  return t;
}

struct Group {
  std::string estimator, label;
  std::vector<const RoadRunScore*> runs;
};

double mean_of(const std::vector<const RoadRunScore*>& runs, double (*get)(const RoadRunScore&)) {
  double sum = 0.0;
  std::size_t n = 0;
  for (const RoadRunScore* r : runs) {
    const double v = get(*r);
    if (std::isfinite(v)) sum += v, ++n;
  }
  return n ? sum / n : std::nan("");
}

std::vector<Group> groups_by(const std::vector<RoadRunScore>& scores,
                             std::string (*label)(const RoadRunScore&)) {
  std::vector<Group> groups;
  for (const RoadRunScore& s : scores) {
    const std::string l = label(s);
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const Group& g) { return g.estimator == s.estimator && g.label == l; });
    if (it == groups.end()) {
      groups.push_back({s.estimator, l, {}});
      it = groups.end() - 1;
    }
    it->runs.push_back(&s);
  }
  return groups;
}

std::string class_label(const RoadRunScore& s) { return std::string(1, nominal_class(s)); }
std::string speed_label(const RoadRunScore& s) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", s.scenario.speed);
  return b;
}

ReportTable group_table(const std::string& key, const std::string& title, const std::string& field,
                        const std::vector<Group>& groups) {
  evaluation::Table table(key, title,
                          {{"estimator", "estimator"},
                           {field, field},
                           {"runs", "runs"},
                           {"contact height RMSE [mm]", "contact_rmse_m"},
                           {"RMSE / true RMS", "contact_nrmse"},
                           {"band from [Hz]", "band_lo_hz"},
                           {"band to [Hz]", "band_hi_hz"},
                           {"NRMSE in band", "band_nrmse"},
                           {"1-15 Hz covered", "target_band_fraction"},
                           {"share of 1-15 Hz coherent", "target_share"},
                           {"NRMSE 1-15 Hz", "target_nrmse"},
                           {"class right", "class_right_fraction"},
                           {"deflection RMSE [mm]", "deflection_rmse_m"},
                           {"loaded radius RMSE [mm]", "loaded_radius_rmse_m"},
                           {"pitch RMSE [mrad]", "pitch_rmse_rad"},
                           {"roll RMSE [mrad]", "roll_rmse_rad"}});
  for (const Group& g : groups) {
    // A JSON key may not hold '.' (report.json's key paths): speed 10.0 -> "10_0".
    std::string key = g.label;
    std::replace(key.begin(), key.end(), '.', '_');
    auto metric = [&](Metric m) {
      double sum = 0.0;
      for (const RoadRunScore* r : g.runs) sum += r->errors.rmse[static_cast<int>(m)];
      return sum / g.runs.size();
    };
    auto scaled = [](double v, double k) { return Cell::number(v).shown_as(evaluation::format_number(v * k, 3)); };
    double right = 0.0, covered = 0.0;
    for (const RoadRunScore* r : g.runs) {
      right += r->estimated_class == nominal_class(*r);
      covered += covers_target(*r);
    }
    right /= g.runs.size();
    covered /= g.runs.size();
    const double rmse = mean_of(g.runs, [](const RoadRunScore& r) { return r.contact_rmse; });
    const double nrmse = mean_of(g.runs, [](const RoadRunScore& r) { return r.contact_nrmse; });
    const double lo = mean_of(g.runs, [](const RoadRunScore& r) { return r.band_lo; });
    const double hi = mean_of(g.runs, [](const RoadRunScore& r) { return r.band_hi; });
    const double band = mean_of(g.runs, [](const RoadRunScore& r) { return r.band_nrmse; });
    const double share = mean_of(g.runs, [](const RoadRunScore& r) { return r.target_share; });
    const double target_nrmse = mean_of(g.runs, [](const RoadRunScore& r) { return r.target_nrmse; });
    table.add_row(
        {Cell::text(g.estimator), Cell::text(g.label), Cell::count(g.runs.size()), scaled(rmse, 1e3),
         Cell::number(nrmse), Cell::number(lo), Cell::number(hi), Cell::number(band),
         Cell::number(covered), Cell::number(share), Cell::number(target_nrmse), Cell::number(right), scaled(metric(Metric::kSuspensionDeflection), 1e3),
         scaled(metric(Metric::kLoadedRadius), 1e3), scaled(metric(Metric::kPitch), 1e3),
         scaled(metric(Metric::kRoll), 1e3)},
        {{{g.estimator, key, "runs"}, JsonValue::count(g.runs.size())},
         {{g.estimator, key, "contact_rmse_m"}, JsonValue::number(rmse)},
         {{g.estimator, key, "contact_nrmse"}, JsonValue::number(nrmse)},
         {{g.estimator, key, "band_hz"}, JsonValue::numbers({lo, hi})},
         {{g.estimator, key, "band_nrmse"}, JsonValue::number(band)},
         {{g.estimator, key, "target_band_fraction"}, JsonValue::number(covered)},
         {{g.estimator, key, "target_share"}, JsonValue::number(share)},
         {{g.estimator, key, "target_nrmse"}, JsonValue::number(target_nrmse)},
         {{g.estimator, key, "class_right_fraction"}, JsonValue::number(right)}});
  }
  return present_table(table);
}

ReportTable confusion_table(const std::string& estimator, const std::vector<RoadRunScore>& scores) {
  const std::string classes = "ABCDEFGH?";
  std::map<char, std::map<char, std::size_t>> counts;
  std::string rows_seen;
  for (const RoadRunScore& s : scores) {
    if (s.estimator != estimator) continue;
    ++counts[nominal_class(s)][s.estimated_class];
    if (rows_seen.find(nominal_class(s)) == std::string::npos) rows_seen += nominal_class(s);
  }
  std::sort(rows_seen.begin(), rows_seen.end());
  std::vector<Column> columns = {{"true class \\ estimated", "true_class"}};
  for (char c : classes) columns.push_back({std::string(1, c), std::string(1, c)});
  evaluation::Table table("random_roads_confusion_" + estimator,
                          "ISO 8608 class estimated from the estimated profile, " + estimator, columns);
  for (char row : rows_seen) {
    std::vector<Cell> cells = {Cell::text(std::string(1, row))};
    std::vector<evaluation::JsonLeaf> leaves;
    for (char c : classes) {
      const std::size_t n = counts[row].count(c) ? counts[row][c] : 0;
      cells.push_back(Cell::count(n));
      if (n) leaves.push_back({{std::string(1, row), std::string(1, c)}, JsonValue::count(n)});
    }
    table.add_row(std::move(cells), std::move(leaves));
  }
  return present_table(table);
}

/// Coherence and estimated / true PSD against frequency, mean over the runs of each estimator and
/// class: in Markdown at a few frequencies, in CSV at every Welch bin up to 70 Hz (2.83 cycles/m
/// at 25 m/s).
ReportTable spectra_table(const std::vector<Group>& groups) {
  const std::vector<double> shown = {0.5, 1.0, 2.0, 4.0, 8.0, 12.0, 15.0, 20.0, 30.0};
  std::vector<Column> columns = {{"estimator", "estimator"}, {"class", "class"}};
  for (double f : shown) {
    const std::string hz = evaluation::format_number(f, 3);
    columns.push_back({"γ² at " + hz + " Hz", ""});
    columns.push_back({"PSD ratio at " + hz + " Hz", ""});
  }
  evaluation::Table table("random_roads_spectra",
                          "Coherence γ² of estimated and true contact height, and estimated / true "
                          "PSD, mean over the runs and corners",
                          columns);
  std::ostringstream csv;
  csv.precision(9);
  csv << "estimator,class,frequency_hz,coherence,psd_true_m2_per_hz,psd_estimate_m2_per_hz\n";
  for (const Group& g : groups) {
    const std::vector<double>& f = g.runs.front()->frequency;
    std::vector<double> coherence(f.size(), 0.0), psd_true(f.size(), 0.0), psd_estimate(f.size(), 0.0);
    std::size_t n = 0;
    for (const RoadRunScore* r : g.runs) {
      if (r->frequency != f) continue;  // another segment length: not averaged with these
      ++n;
      for (std::size_t k = 0; k < f.size(); ++k) {
        coherence[k] += r->coherence[k];
        psd_true[k] += r->psd_true[k];
        psd_estimate[k] += r->psd_estimate[k];
      }
    }
    for (std::size_t k = 0; k < f.size(); ++k) {
      coherence[k] /= n;
      psd_true[k] /= n;
      psd_estimate[k] /= n;
      if (f[k] > 0.0 && f[k] <= 70.0) {
        csv << g.estimator << ',' << g.label << ',' << f[k] << ',' << coherence[k] << ',' << psd_true[k]
            << ',' << psd_estimate[k] << '\n';
      }
    }
    std::vector<Cell> cells = {Cell::text(g.estimator), Cell::text(g.label)};
    for (double want : shown) {
      std::size_t k = 0;
      for (std::size_t j = 0; j < f.size(); ++j)
        if (std::abs(f[j] - want) < std::abs(f[k] - want)) k = j;
      cells.push_back(Cell::number(coherence[k]));
      cells.push_back(Cell::number(psd_true[k] > 0.0 ? psd_estimate[k] / psd_true[k] : std::nan("")));
    }
    table.add_row(std::move(cells));
  }
  ReportTable t = present_table(table);
  t.csv = csv.str();
  return t;
}

std::string runs_csv(const std::vector<RoadRunScore>& scores) {
  std::ostringstream out;
  out.precision(9);
  out << "id,estimator,class,speed_mps,seed,contact_rmse_m,contact_nrmse,band_lo_hz,band_hi_hz,"
         "band_nrmse,target_share,target_nrmse,true_gd_n0_m3,true_fitted_class,estimated_gd_n0_m3,estimated_class,"
         "deflection_rmse_m,loaded_radius_rmse_m,pitch_rmse_rad,roll_rmse_rad\n";
  for (const RoadRunScore& s : scores) {
    out << s.id << ',' << s.estimator << ',' << nominal_class(s) << ',' << s.scenario.speed << ','
        << s.scenario.road_seed << ',' << s.contact_rmse << ',' << s.contact_nrmse << ','
        << s.band_lo << ',' << s.band_hi << ',' << s.band_nrmse << ',' << s.target_share << ',' << s.target_nrmse << ','
        << s.true_gd_n0 << ','
        << s.true_class << ',' << s.estimated_gd_n0 << ',' << s.estimated_class << ','
        << s.errors.rmse[static_cast<int>(Metric::kSuspensionDeflection)] << ','
        << s.errors.rmse[static_cast<int>(Metric::kLoadedRadius)] << ','
        << s.errors.rmse[static_cast<int>(Metric::kPitch)] << ','
        << s.errors.rmse[static_cast<int>(Metric::kRoll)] << '\n';
  }
  return out.str();
}

/// The summary against the targets of docs/roads.md, per estimator.
std::string targets_markdown(const std::vector<RoadRunScore>& scores) {
  std::vector<std::string> estimators;
  for (const RoadRunScore& s : scores)
    if (std::find(estimators.begin(), estimators.end(), s.estimator) == estimators.end())
      estimators.push_back(s.estimator);
  std::ostringstream out;
  out << "Targets (docs/roads.md): class right on >= 90 % of the runs; coherence >= 0.8 from 1 to "
         "15 Hz on classes B-D; NRMSE <= 0.20 in that band (estimator 2); the smoother >= 25 % "
         "lower contact-height RMSE than the filter.\n\n";
  out << "| estimator | runs | class right | B-D runs covering 1-15 Hz | share of 1-15 Hz coherent "
         "(B-D) | NRMSE in band (B-D) | NRMSE 1-15 Hz (B-D) | contact height RMSE [mm] |\n"
         "|---|---|---|---|---|---|---|---|\n";
  for (const std::string& e : estimators) {
    std::size_t n = 0, right = 0, bd = 0, covered = 0;
    double band = 0.0, rmse = 0.0, share = 0.0, fixed = 0.0;
    std::size_t band_n = 0;
    for (const RoadRunScore& s : scores) {
      if (s.estimator != e) continue;
      ++n;
      right += s.estimated_class == nominal_class(s);
      rmse += s.contact_rmse;
      const char c = nominal_class(s);
      if (c >= 'B' && c <= 'D') {
        ++bd;
        covered += covers_target(s);
        share += s.target_share;
        fixed += s.target_nrmse;
        if (std::isfinite(s.band_nrmse)) band += s.band_nrmse, ++band_n;
      }
    }
    out << "| " << e << " | " << n << " | " << right << " / " << n << " | " << covered << " / "
        << bd << " | " << evaluation::format_number(bd ? share / bd : std::nan(""), 3) << " | "
        << (band_n ? evaluation::format_number(band / band_n, 3) : "-") << " | "
        << evaluation::format_number(bd ? fixed / bd : std::nan(""), 3) << " | "
        << evaluation::format_number(1e3 * rmse / std::max<std::size_t>(n, 1), 3) << " |\n";
  }
  // The smoother against its filter, run by run.
  for (const std::string& e : estimators) {
    const std::string suffix = "+rts";
    if (e.size() <= suffix.size() || e.compare(e.size() - suffix.size(), suffix.size(), suffix) != 0)
      continue;
    const std::string filter = e.substr(0, e.size() - suffix.size());
    double smoothed = 0.0, filtered = 0.0;
    for (const RoadRunScore& s : scores) {
      if (s.estimator == e) smoothed += s.contact_rmse;
      if (s.estimator == filter) filtered += s.contact_rmse;
    }
    if (filtered > 0.0) {
      out << "\nSmoother " << e << " against " << filter << ": contact-height RMSE "
          << evaluation::format_number(100.0 * (1.0 - smoothed / filtered), 3) << " % lower.\n";
    }
  }
  return out.str();
}

}  // namespace

std::vector<RoadRunScore> score_road_runs(const std::vector<std::string>& estimate_files,
                                          ReferenceSet& references, const EvaluateOptions& options) {
  std::vector<std::vector<RoadRunScore>> slots(estimate_files.size());
  parallel_for_each(estimate_files.size(), options.jobs, [&](std::size_t k) {
    const std::string& path = estimate_files[k];
    const io::EstimateFile est = io::read_estimate_file(path);
    const ReferenceSet::Run& ref = references.get(est.provenance.scenario_id);
    if (options.check_fingerprint && est.provenance.reference_fingerprint != ref.fingerprint) {
      throw std::invalid_argument(path + ": estimate of another reference run (fingerprint " +
                                  est.provenance.reference_fingerprint + ", " + ref.path + " has " +
                                  ref.fingerprint + ")");
    }
    if (ref.scenario.road != vehicle::RoadKind::kIso8608) return;
    slots[k].push_back(score_one(path, est.provenance.scenario_id, est.provenance.estimator,
                                 ride_signals(est.time, est.state), ref));
    if (est.has_smoothed) {
      slots[k].push_back(score_one(path, est.provenance.scenario_id,
                                   smoothed_estimator(est.provenance.estimator, est.smoother),
                                   ride_signals(est.time, est.smoothed), ref));
    }
  });
  std::vector<RoadRunScore> scores;
  for (auto& slot : slots)
    for (auto& s : slot) scores.push_back(std::move(s));
  return scores;
}

ReportSection random_road_section(const fs::path& results_dir, const std::string& reference_dir,
                                  Report* report, std::ostream* log, int jobs) {
  ReportSection section;
  section.key = "random_roads";
  section.title = "Random roads (ISO 8608): road reconstruction and class, " + results_dir.string();
  if (!fs::is_directory(results_dir)) {
    section.missing = "not run: no " + results_dir.string();
    return section;
  }
  if (!fs::is_directory(reference_dir)) {
    section.missing = "not run: no reference folder " + reference_dir;
    return section;
  }
  // Each estimator folder's scores from its score file where it holds them (pipeline/run_scores.h:
  // evaluate score keeps them, so that the estimates can go), else from its estimate files.
  const std::vector<EstimateGroup> parts = estimate_groups(results_dir.string());
  std::vector<std::vector<RoadRunScore>> part_scores(parts.size());
  std::vector<std::string> files;        // the estimate files scored here
  std::vector<std::size_t> part_of_file;  // the part of each
  {
    ReferenceSet headers(reference_dir);
    for (std::size_t p = 0; p < parts.size(); ++p) {
      if (!parts[p].folder.empty())
        if (auto stored = stored_road_scores(parts[p].folder, headers)) {
          part_scores[p] = std::move(*stored);
          continue;
        }
      for (const std::string& f : parts[p].files) files.push_back(f), part_of_file.push_back(p);
    }
  }
  if (files.empty() && parts.empty()) estimate_files_in(results_dir.string());  // its error: no estimate files
  if (log)
    *log << "random roads: " << files.size() << " estimate files in " << results_dir.string() << " scored, "
         << parts.size() << " folders\n";
  // The files grouped by their reference run (the name's stem, <estimator>/<id>.h5), each group
  // scored by one thread against its own reference set, released after it: `jobs` reference runs
  // (2.6 MB each at 20 s) are held at a time, not all of them. The error thrown is that of the
  // first bad file in the list's order, as when scored one after the other.
  std::map<std::string, std::vector<std::size_t>> by_id;
  for (std::size_t k = 0; k < files.size(); ++k) by_id[fs::path(files[k]).stem().string()].push_back(k);
  std::vector<const std::vector<std::size_t>*> groups;
  for (const auto& [id, members] : by_id) groups.push_back(&members);
  std::vector<std::vector<RoadRunScore>> slots(files.size());
  std::vector<std::exception_ptr> errors(files.size());
  parallel_for_each(groups.size(), jobs, [&](std::size_t g) {
    ReferenceSet refs(reference_dir);
    for (std::size_t k : *groups[g]) {
      try {
        slots[k] = score_road_runs({files[k]}, refs, EvaluateOptions{});
      } catch (...) {
        errors[k] = std::current_exception();
      }
    }
  });
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  for (std::size_t k = 0; k < files.size(); ++k)
    for (auto& score : slots[k]) part_scores[part_of_file[k]].push_back(std::move(score));
  std::vector<RoadRunScore> scores;
  for (auto& part : part_scores)
    for (auto& score : part) scores.push_back(std::move(score));
  if (report) report->runs[results_dir.string()] = scores.size();
  if (scores.empty()) {
    section.missing = "not run: no estimate of an iso8608 run in " + results_dir.string();
    return section;
  }
  // Every reference run should have an estimate of both filters (the study's "0 runs without an
  // estimate"); the missing ones are listed like the paper matrix's.
  std::size_t missing_total = 0;
  std::vector<std::string> ids;  // the random-road runs of the reference folder (sorted)
  io::ReferenceParts attributes_only;  // the scenario: no table
  attributes_only.config = attributes_only.all_truth = attributes_only.ride_truth = attributes_only.chassis_rates =
      attributes_only.sensors = false;
  for (const std::string& id : ReferenceSet(reference_dir).ids())
    if (io::read_reference_file(reference_path(reference_dir, id), attributes_only).scenario.road ==
        vehicle::RoadKind::kIso8608)
      ids.push_back(id);
  for (const std::string estimator : {"imu", "imu+deflection"}) {
    std::vector<std::string> got, missing;
    for (const RoadRunScore& s : scores)
      if (s.estimator == estimator) got.push_back(s.id);
    std::sort(got.begin(), got.end());
    std::set_difference(ids.begin(), ids.end(), got.begin(), got.end(), std::back_inserter(missing));
    missing_total += missing.size();
    if (!missing.empty() && report) report->missing[(results_dir / estimator).string()] = missing;
  }
  section.markdown = std::to_string(ids.size()) + " random-road reference runs in " + reference_dir + "; " +
                     std::to_string(missing_total) + " filter runs without an estimate.\n\n" +
                     targets_markdown(scores);
  ReportTable by_class = group_table("random_roads_by_class", "Random roads by class", "class",
                                     groups_by(scores, class_label));
  by_class.runs_csv = runs_csv(scores);
  section.tables.push_back(std::move(by_class));
  section.tables.push_back(
      group_table("random_roads_by_speed", "Random roads by speed", "speed [m/s]", groups_by(scores, speed_label)));
  section.tables.push_back(spectra_table(groups_by(scores, class_label)));
  std::vector<std::string> estimators;
  for (const RoadRunScore& s : scores)
    if (std::find(estimators.begin(), estimators.end(), s.estimator) == estimators.end())
      estimators.push_back(s.estimator);
  for (const std::string& e : estimators) section.tables.push_back(confusion_table(e, scores));
  return section;
}

}  // namespace ridesense::pipeline
