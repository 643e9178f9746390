#include "pipeline/report.h"

#include <chrono>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <algorithm>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "io/paper_tables.h"
#include "io/text_file.h"
#include "pipeline/evaluate.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;

std::string g3(double v) {
  if (!std::isfinite(v)) return "-";
  char b[40];
  std::snprintf(b, sizeof b, "%.3g", v);
  return b;
}
std::string g17(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      out += b;
      continue;
    }
    out += c;
  }
  return out + "\"";
}
std::string json_triple(const evaluation::Aggregate& a) {
  return "[" + g17(a.mean) + ", " + g17(a.std) + ", " + g17(a.max) + "]";
}
std::string ratio(double ours, double paper) { return paper != 0 ? g3(ours / paper) : "-"; }

const char* estimator_key(const std::string& estimator) {
  return estimator == "imu" ? "estimator1" : estimator == "imu+deflection" ? "estimator2" : nullptr;
}

/// Estimate files under <dir>/<estimator>/ for every estimator sub-folder present (sorted).
std::vector<std::string> estimates_under(const fs::path& dir) {
  if (!fs::is_directory(dir)) return {};
  return estimate_files_in(dir.string());
}

/// The variables of a paper table block, or the default list if the paper lacks it.
std::vector<std::string> variables(const io::PaperTables& paper, const std::string& block, bool asymmetric) {
  if (auto keys = paper.keys(block)) return *keys;
  std::vector<std::string> v = {"pitch", "suspension_deflection", "contact_point_height", "loaded_radius"};
  if (asymmetric) v.insert(v.begin() + 1, "roll");
  return v;
}

const GroupRow* find_row(const std::vector<GroupRow>& rows, const std::string& estimator, const std::string& group) {
  for (const auto& r : rows)
    if (r.estimator == estimator && r.group == group) return &r;
  return nullptr;
}

ReportTable missing_table(std::string key, std::string title, std::string why) {
  ReportTable t;
  t.key = std::move(key);
  t.title = std::move(title);
  t.missing = std::move(why);
  return t;
}

// ---- Table 6 -------------------------------------------------------------------------------

ReportTable table6(const ReportOptions& o, const io::PaperTables& paper, ReferenceSet& refs,
                   std::map<std::string, std::size_t>* counts) {
  const std::string key = "table6_reduced_vs_reference";
  const std::string title = "Table 6: reduced model against the reference, open loop (all runs)";
  const fs::path dir = fs::path(o.results_dir) / "openloop";
  std::vector<std::string> files;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".h5") files.push_back(e.path().string());
  if (files.empty()) return missing_table(key, title, "not run: no open-loop files in " + dir.string());
  std::sort(files.begin(), files.end());
  const auto runs = evaluate_openloop(files, refs, {});
  (*counts)[dir.string()] = runs.size();
  const auto rows = group_runs(runs, "all");
  const GroupRow& row = rows.at(0);
  ReportTable t;
  t.key = key;
  t.title = title + ", " + std::to_string(runs.size()) + " runs";
  t.present = true;
  t.markdown = "| variable | metric | ours mean | ours std | ours max | paper mean | paper std | paper max | ratio of means |\n"
               "|---|---|---|---|---|---|---|---|---|\n";
  t.csv = "variable,metric,mean,std,max,paper_mean,paper_std,paper_max\n";
  t.json = "{";
  const Metric metrics[] = {Metric::kCentreOfGravity, Metric::kRoll, Metric::kPitch,
                            Metric::kSuspensionDeflection, Metric::kLoadedRadius};
  bool first = true;
  for (Metric m : metrics) {
    const int i = static_cast<int>(m);
    t.json += std::string(first ? "" : ", ") + quoted(metric_key(m)) + ": {\"rmse\": " + json_triple(row.rmse[i]) +
              ", \"max_abs\": " + json_triple(row.max_abs[i]) + "}";
    first = false;
    for (const char* which : {"rmse", "max_abs"}) {
      const evaluation::Aggregate& a = std::string(which) == "rmse" ? row.rmse[i] : row.max_abs[i];
      const auto p = paper.triple(key + "." + metric_key(m) + "." + which);
      t.markdown += std::string("| ") + metric_label(m) + " | " + which + " | " + g3(a.mean) + " | " + g3(a.std) +
                    " | " + g3(a.max) + " | " +
                    (p ? g3((*p)[0]) + " | " + g3((*p)[1]) + " | " + g3((*p)[2]) + " | " + ratio(a.mean, (*p)[0])
                       : std::string("- | - | - | -")) +
                    " |\n";
      t.csv += std::string(metric_key(m)) + "," + which + "," + g17(a.mean) + "," + g17(a.std) + "," + g17(a.max) +
               "," + (p ? g17((*p)[0]) + "," + g17((*p)[1]) + "," + g17((*p)[2]) : std::string(",,")) + "\n";
    }
  }
  t.json += "}";
  t.runs_csv = runs_csv(runs);
  return t;
}

// ---- Tables 8-9 ----------------------------------------------------------------------------

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::stringstream ss(line);
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::vector<ReportTable> tables8_9(const ReportOptions& o, const io::PaperTables& paper) {
  const fs::path path = fs::path(o.results_dir) / "observability" / "ranks.csv";
  const char* keys[] = {"table8_observability_rank", "table9_observability_rank"};
  const char* titles[] = {"Table 8: observability rank without constraint measurements (required 30)",
                          "Table 9: observability rank with constraint measurements (required 30)"};
  std::ifstream in(path);
  if (!in)
    return {missing_table(keys[0], titles[0], "not run: no " + path.string()),
            missing_table(keys[1], titles[1], "not run: no " + path.string())};
  std::string line;
  std::getline(in, line);
  const auto header = split_csv_line(line);
  auto column = [&](const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return i;
    throw std::invalid_argument(path.string() + ": no column '" + name + "' in its header");
  };
  const std::size_t c_set = column("set"), c_key = column("paper_key"), c_min = column("min"), c_max = column("max");
  std::vector<ReportTable> tables(2);
  for (int t = 0; t < 2; ++t) {
    tables[t].key = keys[t];
    tables[t].title = titles[t];
    tables[t].present = true;
    tables[t].markdown = "| measurement set | ours (min-max over sampled states) | paper |\n|---|---|---|\n";
    tables[t].csv = "set,ours,paper\n";
    tables[t].json = "{";
  }
  std::array<bool, 2> first = {true, true};
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const auto cells = split_csv_line(line);
    if (cells.size() != header.size())
      throw std::invalid_argument(path.string() + ":" + std::to_string(line_no) + ": " +
                                  std::to_string(cells.size()) + " cells, header has " +
                                  std::to_string(header.size()));
    const std::string& pkey = cells[c_key];
    int t = -1;
    if (pkey.rfind(keys[0], 0) == 0) t = 0;
    if (pkey.rfind(keys[1], 0) == 0) t = 1;
    if (t < 0) continue;  // the estimators' own sets: not in the paper's tables
    const std::string ours = cells[c_min] == cells[c_max] ? cells[c_min] : cells[c_min] + "-" + cells[c_max];
    const std::string their = paper.text(pkey).value_or("-");
    tables[t].markdown += "| " + cells[c_set] + " | " + ours + " | " + their + " |\n";
    tables[t].csv += cells[c_set] + "," + ours + "," + their + "\n";
    tables[t].json += std::string(first[t] ? "" : ", ") + quoted(cells[c_set]) + ": " + quoted(ours);
    first[t] = false;
  }
  for (auto& t : tables) t.json += "}";
  return tables;
}

// ---- Tables 10-13 --------------------------------------------------------------------------

struct GroupTableSpec {
  std::string key, title, group;  // group: "symmetric" / "asymmetric"
};

ReportTable rmse_table(const GroupTableSpec& spec, const std::vector<EvaluatedRun>& runs,
                       const std::vector<GroupRow>& rows, const std::vector<GroupRow>* nominal,
                       const io::PaperTables& paper, bool relative) {
  ReportTable t;
  t.key = spec.key;
  t.title = spec.title;
  t.present = true;
  const bool asym = spec.group == "asymmetric";
  t.markdown = "| estimator | variable | ours mean | ours std | ours max | paper mean | paper std | paper max | ratio of means |" +
               std::string(nominal ? " ours unperturbed mean |" : "") + "\n|---|---|---|---|---|---|---|---|---|" +
               (nominal ? "---|" : "") + "\n";
  t.csv = "estimator,variable,runs,mean,std,max,paper_mean,paper_std,paper_max\n";
  t.json = "{";
  bool first_e = true;
  for (const std::string estimator : {"imu", "imu+deflection"}) {
    const GroupRow* row = find_row(rows, estimator, spec.group);
    if (!row) continue;
    const std::string ekey = estimator_key(estimator);
    const std::string block = spec.key + "." + ekey;
    t.json += std::string(first_e ? "" : ", ") + quoted(ekey) + ": {";
    first_e = false;
    bool first_v = true;
    for (const auto& var : variables(paper, block, asym)) {
      const Metric m = metric_from_key(var);
      const evaluation::Aggregate& a = row->rmse[static_cast<int>(m)];
      const auto p = paper.triple(block + "." + var);
      t.markdown += "| " + std::to_string(ekey.back() - '0') + " (" + estimator + ") | " + metric_label(m) + " | " +
                    g3(a.mean) + " | " + g3(a.std) + " | " + g3(a.max) + " | " +
                    (p ? g3((*p)[0]) + " | " + g3((*p)[1]) + " | " + g3((*p)[2]) + " | " + ratio(a.mean, (*p)[0])
                       : std::string("- | - | - | -")) +
                    " |";
      if (nominal) {
        const GroupRow* n = find_row(*nominal, estimator, spec.group);
        t.markdown += " " + (n ? g3(n->rmse[static_cast<int>(m)].mean) : std::string("-")) + " |";
      }
      t.markdown += "\n";
      t.csv += estimator + "," + var + "," + std::to_string(a.count) + "," + g17(a.mean) + "," + g17(a.std) + "," +
               g17(a.max) + "," + (p ? g17((*p)[0]) + "," + g17((*p)[1]) + "," + g17((*p)[2]) : std::string(",,")) + "\n";
      t.json += std::string(first_v ? "" : ", ") + quoted(var) + ": " + json_triple(a);
      first_v = false;
    }
    t.json += "}";
  }
  t.json += "}";
  t.runs_csv = runs_csv(runs, relative);
  return t;
}

std::vector<EvaluatedRun> evaluate_folder(const fs::path& dir, ReferenceSet& refs, Report* report,
                                          std::ostream* log) {
  const auto files = estimates_under(dir);
  if (files.empty()) return {};
  auto runs = evaluate_estimates(files, refs, {});
  report->runs[dir.string()] = runs.size();
  if (log) *log << "evaluate: " << dir.string() << ": " << runs.size() << " estimate files\n";
  // Reference runs without an estimate, per estimator present.
  std::map<std::string, std::vector<std::string>> have;
  for (const auto& r : runs) have[r.estimator].push_back(r.id);
  const std::vector<std::string> ids = refs.ids();
  for (auto& [estimator, got] : have) {
    std::sort(got.begin(), got.end());
    std::vector<std::string> missing;
    std::set_difference(ids.begin(), ids.end(), got.begin(), got.end(), std::back_inserter(missing));
    if (!missing.empty()) report->missing[(dir / estimator).string()] = missing;
  }
  return runs;
}

// ---- Tables 14-16 --------------------------------------------------------------------------

struct NoiseTableSpec {
  std::string key, title, estimator, kind;  // kind: "imu" or "deflection"
};

ReportTable noise_table(const NoiseTableSpec& spec, const std::vector<std::vector<GroupRow>>& columns,
                        const std::vector<std::string>& column_names, const io::PaperTables& paper) {
  ReportTable t;
  t.key = spec.key;
  t.title = spec.title;
  t.present = true;
  t.markdown = "| group | variable |";
  std::string rule = "|---|---|";
  for (const auto& c : column_names) {
    t.markdown += " ours " + c + " |";
    rule += "---|";
  }
  for (const auto& c : column_names) {
    t.markdown += " paper " + c + " |";
    rule += "---|";
  }
  t.markdown += "\n" + rule + "\n";
  t.csv = "group,variable";
  for (const auto& c : column_names) t.csv += ",ours_" + c;
  for (const auto& c : column_names) t.csv += ",paper_" + c;
  t.csv += "\n";
  t.json = "{";
  bool first_g = true;
  for (const std::string group : {"symmetric", "asymmetric"}) {
    const std::string block = spec.key + "." + group;
    t.json += std::string(first_g ? "" : ", ") + quoted(group) + ": {";
    first_g = false;
    bool first_v = true;
    for (const auto& var : variables(paper, block, group == "asymmetric")) {
      const int m = static_cast<int>(metric_from_key(var));
      const auto p = paper.numbers(block + "." + var);
      t.markdown += "| " + group + " | " + metric_label(static_cast<Metric>(m)) + " |";
      t.csv += group + "," + var;
      t.json += std::string(first_v ? "" : ", ") + quoted(var) + ": [";
      first_v = false;
      for (std::size_t c = 0; c < columns.size(); ++c) {
        const GroupRow* row = find_row(columns[c], spec.estimator, group);
        const double v = row && row->rmse[m].count ? row->rmse[m].mean : NAN;
        t.markdown += " " + g3(v) + " |";
        t.csv += "," + g17(v);
        t.json += std::string(c ? ", " : "") + g17(v);
      }
      t.json += "]";
      for (std::size_t c = 0; c < column_names.size(); ++c) {
        const double v = p && c < p->size() ? (*p)[c] : NAN;
        t.markdown += " " + g3(v) + " |";
        t.csv += "," + g17(v);
      }
      t.markdown += "\n";
      t.csv += "\n";
    }
    t.json += "}";
  }
  t.json += "}";
  return t;
}

// ---- tuning sensitivity --------------------------------------------------------------------

ReportTable tuning_table(const ReportOptions& o, ReferenceSet& refs, Report* counts, std::ostream* log) {
  const std::string key = "tuning_sensitivity";
  const std::string title = "Tuning sensitivity (paper section 5.3, Figs. 16-18): mean RMSE per setting";
  const fs::path dir = fs::path(o.results_dir) / "tuning";
  if (!fs::is_directory(dir)) return missing_table(key, title, "not run: no " + dir.string());
  std::vector<fs::path> settings;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_directory()) settings.push_back(e.path());
  // "<entry>-<value>": by entry, then numerically by value.
  auto split = [](const fs::path& p) {
    const std::string name = p.filename().string();
    std::size_t cut = name.find('-');
    while (cut != std::string::npos) {
      char* end = nullptr;
      const double v = std::strtod(name.c_str() + cut + 1, &end);
      if (end && *end == '\0') return std::make_pair(name.substr(0, cut), v);
      cut = name.find('-', cut + 1);
    }
    return std::make_pair(name, 0.0);
  };
  std::sort(settings.begin(), settings.end(), [&](const fs::path& a, const fs::path& b) { return split(a) < split(b); });
  ReportTable t;
  t.key = key;
  t.title = title;
  t.markdown = "| setting | estimator | group | pitch | deflection | contact height | loaded radius |\n|---|---|---|---|---|---|---|\n";
  t.csv = "setting,estimator,group,runs,pitch,roll,suspension_deflection,contact_point_height,loaded_radius\n";
  t.json = "[";
  bool first = true;
  for (const auto& s : settings) {
    const auto runs = evaluate_folder(s, refs, counts, log);
    if (runs.empty()) continue;
    t.present = true;
    for (const auto& row : group_runs(runs, "symmetry")) {
      auto mean = [&](Metric m) { return row.rmse[static_cast<int>(m)].mean; };
      const std::string label = s.filename().string();
      t.markdown += "| " + label + " | " + row.estimator + " | " + row.group + " | " + g3(mean(Metric::kPitch)) + " | " +
                    g3(mean(Metric::kSuspensionDeflection)) + " | " + g3(mean(Metric::kContactPointHeight)) + " | " +
                    g3(mean(Metric::kLoadedRadius)) + " |\n";
      t.csv += label + "," + row.estimator + "," + row.group + "," + std::to_string(row.runs) + "," +
               g17(mean(Metric::kPitch)) + "," + g17(mean(Metric::kRoll)) + "," +
               g17(mean(Metric::kSuspensionDeflection)) + "," + g17(mean(Metric::kContactPointHeight)) + "," +
               g17(mean(Metric::kLoadedRadius)) + "\n";
      t.json += std::string(first ? "" : ", ") + "{\"setting\": " + quoted(label) + ", \"estimator\": " +
                quoted(row.estimator) + ", \"group\": " + quoted(row.group) + ", \"runs\": " +
                std::to_string(row.runs) + ", \"pitch\": " + g17(mean(Metric::kPitch)) + ", \"roll\": " +
                g17(mean(Metric::kRoll)) + ", \"suspension_deflection\": " + g17(mean(Metric::kSuspensionDeflection)) +
                ", \"contact_point_height\": " + g17(mean(Metric::kContactPointHeight)) +
                ", \"loaded_radius\": " + g17(mean(Metric::kLoadedRadius)) + "}";
      first = false;
    }
  }
  t.json += "]";
  if (!t.present) return missing_table(key, title, "not run: no estimate files under " + dir.string());
  return t;
}

std::vector<std::pair<std::string, double>> read_timing(const std::string& path) {
  std::vector<std::pair<std::string, double>> out;
  if (path.empty()) return out;
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot read the timing file");
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream ss(line);
    std::string name;
    double seconds = 0;
    if (!(ss >> name >> seconds) || !std::isfinite(seconds) || seconds < 0)
      throw std::invalid_argument(path + ":" + std::to_string(n) + ": expected '<stage> <seconds>', got '" + line + "'");
    out.emplace_back(name, seconds);
  }
  return out;
}

}  // namespace

Report build_report(const ReportOptions& o, std::ostream* log) {
  const auto t0 = std::chrono::steady_clock::now();
  // A folder without results is a report of "not run" tables; no folder at all is a typo (G20).
  if (!fs::is_directory(o.results_dir))
    throw std::invalid_argument("--results: " + o.results_dir + ": not a folder");
  const io::PaperTables paper = io::PaperTables::load(o.paper_path);
  ReferenceSet refs(o.reference_dir);
  Report report;
  report.timing = read_timing(o.timing_path);
  const fs::path results(o.results_dir);

  report.tables.push_back(table6(o, paper, refs, &report.runs));
  for (auto& t : tables8_9(o, paper)) report.tables.push_back(std::move(t));

  // Tables 10-11: baseline, absolute RMSE.
  const auto baseline = evaluate_folder(results / "baseline", refs, &report, log);
  const std::vector<GroupRow> baseline_rows = group_runs(baseline, "symmetry");
  const GroupTableSpec t10{"table10_rmse_symmetric", "Table 10: RMSE, symmetric runs (mean / std / max over runs)", "symmetric"};
  const GroupTableSpec t11{"table11_rmse_asymmetric", "Table 11: RMSE, asymmetric runs (mean / std / max over runs)", "asymmetric"};
  for (const auto& spec : {t10, t11})
    report.tables.push_back(baseline.empty() ? missing_table(spec.key, spec.title, "not run: no estimate files under " + (results / "baseline").string())
                                             : rmse_table(spec, baseline, baseline_rows, nullptr, paper, false));

  // Tables 12-13: perturbed models, relative RMSE, all sets pooled; beside it the unperturbed
  // model's relative RMSE.
  std::vector<EvaluatedRun> perturbed;
  const fs::path pdir = results / "perturbation";
  if (fs::is_directory(pdir)) {
    std::vector<fs::path> sets;
    for (const auto& e : fs::directory_iterator(pdir))
      if (e.is_directory()) sets.push_back(e.path());
    std::sort(sets.begin(), sets.end());
    for (const auto& s : sets) {
      auto runs = evaluate_folder(s, refs, &report, log);
      perturbed.insert(perturbed.end(), runs.begin(), runs.end());
    }
  }
  const auto nominal_rows = group_runs(baseline, "symmetry", true);
  const auto perturbed_rows = group_runs(perturbed, "symmetry", true);
  const GroupTableSpec t12{"table12_rmse_perturbed_symmetric",
                           "Table 12: RMSE relative to the steady state, perturbed models, symmetric runs (all sets pooled)", "symmetric"};
  const GroupTableSpec t13{"table13_rmse_perturbed_asymmetric",
                           "Table 13: RMSE relative to the steady state, perturbed models, asymmetric runs (all sets pooled)", "asymmetric"};
  for (const auto& spec : {t12, t13})
    report.tables.push_back(perturbed.empty() ? missing_table(spec.key, spec.title, "not run: no estimate files under " + pdir.string())
                                              : rmse_table(spec, perturbed, perturbed_rows, &nominal_rows, paper, true));

  // Tables 14-16: noise sweeps, means of [baseline, 0.5, 0.25].
  const NoiseTableSpec noise_specs[] = {
      {"table14_estimator1_imu_noise", "Table 14: estimator 1, IMU noise scaled (mean RMSE)", "imu", "imu"},
      {"table15_estimator2_imu_noise", "Table 15: estimator 2, IMU noise scaled (mean RMSE)", "imu+deflection", "imu"},
      {"table16_estimator2_deflection_noise", "Table 16: estimator 2, deflection noise scaled (mean RMSE)", "imu+deflection", "deflection"}};
  std::map<std::string, std::vector<GroupRow>> noise_rows;
  for (const auto& spec : noise_specs) {
    std::vector<std::vector<GroupRow>> columns = {baseline_rows};
    std::vector<std::string> missing;
    for (const char* s : {"0.5", "0.25"}) {
      const fs::path dir = results / "noise" / (spec.kind + "-" + s);
      if (!noise_rows.count(dir.string()))
        noise_rows[dir.string()] = group_runs(evaluate_folder(dir, refs, &report, log), "symmetry");
      if (!find_row(noise_rows[dir.string()], spec.estimator, "symmetric")) missing.push_back(dir.string());
      columns.push_back(noise_rows[dir.string()]);
    }
    if (baseline.empty()) missing.push_back((results / "baseline").string());
    if (!missing.empty()) {
      std::string why = "not run: no " + spec.estimator + " estimates under";
      for (const auto& m : missing) why += " " + m;
      report.tables.push_back(missing_table(spec.key, spec.title, why));
    } else {
      report.tables.push_back(noise_table(spec, columns, {"baseline", "0.5", "0.25"}, paper));
    }
  }

  report.tables.push_back(tuning_table(o, refs, &report, log));
  report.timing.emplace_back("evaluate", std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return report;
}

std::string Report::markdown() const {
  std::string out = "# ridesense: the paper's tables, ours beside theirs\n\n"
                    "Ours: this repository's pipeline on the shipped defaults; paper: ISA Transactions 172 (2026) 83-104. "
                    "RMSE in m and rad; deflection, contact height and loaded radius are the mean of the four corners' RMSE; "
                    "ratio = ours / paper.\n\n";
  for (const auto& t : tables) {
    out += "## " + t.title + "\n\n";
    out += t.present ? t.markdown : "(" + t.missing + ")\n";
    out += "\n";
  }
  if (!missing.empty()) {
    out += "## Runs without an estimate (the filter stopped on them, or they were not run; not in any mean)\n\n"
           "| folder | runs | scenario ids |\n|---|---|---|\n";
    for (const auto& [dir, ids] : missing) {
      std::string list;
      for (std::size_t i = 0; i < ids.size() && i < 8; ++i) list += (i ? ", " : "") + ids[i];
      if (ids.size() > 8) list += ", ...";
      out += "| " + dir + " | " + std::to_string(ids.size()) + " | " + list + " |\n";
    }
    out += "\n";
  }
  if (!timing.empty()) {
    out += "## Wall time of each stage\n\n| stage | seconds |\n|---|---|\n";
    double total = 0;
    for (const auto& [name, s] : timing) {
      char b[32];
      std::snprintf(b, sizeof b, "%.1f", s);
      out += "| " + name + " | " + b + " |\n";
      total += s;
    }
    char b[32];
    std::snprintf(b, sizeof b, "%.1f", total);
    out += std::string("| total | ") + b + " |\n";
  }
  return out;
}

std::string Report::json() const {
  std::string out = "{\n";
  for (const auto& t : tables)
    if (t.present) out += "  " + quoted(t.key) + ": " + t.json + ",\n";
  out += "  \"not_run\": {";
  bool first = true;
  for (const auto& t : tables)
    if (!t.present) {
      out += std::string(first ? "" : ", ") + quoted(t.key) + ": " + quoted(t.missing);
      first = false;
    }
  out += "},\n  \"runs\": [";
  first = true;
  for (const auto& [dir, n] : runs) {
    out += std::string(first ? "" : ", ") + "{\"folder\": " + quoted(dir) + ", \"estimates\": " + std::to_string(n) + "}";
    first = false;
  }
  out += "],\n  \"missing\": {";
  first = true;
  for (const auto& [dir, ids] : missing) {
    out += std::string(first ? "" : ", ") + quoted(dir) + ": [";
    for (std::size_t i = 0; i < ids.size(); ++i) out += (i ? ", " : "") + quoted(ids[i]);
    out += "]";
    first = false;
  }
  out += "},\n  \"timing\": {";
  first = true;
  for (const auto& [name, s] : timing) {
    out += std::string(first ? "" : ", ") + quoted(name) + ": " + g17(s);
    first = false;
  }
  out += "}\n}\n";
  return out;
}

namespace {

/// The keys of the map at `path`, or nullopt if it is absent or not a map.
std::optional<std::vector<std::string>> map_keys(const io::PaperTables& t, const std::string& path) {
  try {
    return t.keys(path);
  } catch (const std::exception&) {
    return std::nullopt;  // a sequence or a scalar
  }
}

void check_keys(const io::PaperTables& report, const io::PaperTables& paper, const std::string& path,
                std::vector<std::string>* problems) {
  const auto rk = map_keys(report, path);
  const auto pk = map_keys(paper, path);
  if (rk || pk) {
    if (!rk || !pk) {
      problems->push_back(path + ": a map in " + (rk ? std::string("ours") : std::string("the paper's")) +
                          " only");
      return;
    }
    for (const auto& k : *rk) {
      if (std::find(pk->begin(), pk->end(), k) == pk->end())
        problems->push_back(path + "." + k + ": not in the paper's tables");
      else
        check_keys(report, paper, path + "." + k, problems);
    }
    for (const auto& k : *pk)
      if (k != "note" && k != "frame_note" && std::find(rk->begin(), rk->end(), k) == rk->end())
        problems->push_back(path + "." + k + ": missing in ours");
    return;
  }
  std::optional<std::string> text;
  try {
    text = paper.text(path);
  } catch (const std::exception&) {
  }
  if (text) {
    std::optional<std::string> ours;
    try {
      ours = report.text(path);
    } catch (const std::exception&) {
    }
    if (!ours) problems->push_back(path + ": the paper has a text, ours has not");
    return;
  }
  std::optional<std::vector<double>> theirs, ours;
  try {
    theirs = paper.numbers(path);
    ours = report.numbers(path);
  } catch (const std::exception& e) {
    problems->push_back(path + ": " + e.what());
    return;
  }
  if (!theirs || !ours || theirs->size() != ours->size())
    problems->push_back(path + ": " + std::to_string(ours ? ours->size() : 0) + " numbers, the paper has " +
                        std::to_string(theirs ? theirs->size() : 0));
}

}  // namespace

std::vector<std::string> check_report_keys(const std::string& report_json, const std::string& paper_path) {
  const io::PaperTables paper = io::PaperTables::load(paper_path);
  const io::PaperTables report = io::PaperTables::load_from_string(report_json, "report.json");
  std::vector<std::string> problems;
  for (const auto& key : report.keys("").value_or(std::vector<std::string>{})) {
    if (key.rfind("table", 0) != 0) continue;
    if (!paper.has(key)) {
      problems.push_back(key + ": not a table of the paper");
      continue;
    }
    check_keys(report, paper, key, &problems);
  }
  return problems;
}

void write_report(const Report& report, const std::string& output_dir) {
  const fs::path out(output_dir);
  fs::create_directories(out / "tables");
  fs::create_directories(out / "runs");
  for (const auto& t : report.tables) {
    if (!t.present) continue;
    io::write_file_atomically((out / "tables" / (t.key + ".csv")).string(), t.csv);
    if (!t.runs_csv.empty()) io::write_file_atomically((out / "runs" / (t.key + ".csv")).string(), t.runs_csv);
  }
  io::write_file_atomically((out / "report.json").string(), report.json());
  io::write_file_atomically((out / "report.md").string(), report.markdown());
}

}  // namespace ridesense::pipeline
