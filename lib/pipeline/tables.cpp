#include "pipeline/tables.h"
#include "math/types.h"

#include <cmath>
#include <limits>
#include <optional>

namespace ridesense::pipeline {

using evaluation::Cell;
using evaluation::Column;
using evaluation::JsonLeaf;
using evaluation::JsonValue;
using evaluation::Table;

namespace {


const std::vector<std::string> kEstimators = {"imu", "imu+deflection"};

/// "1 (imu)": the paper's estimator number and our name.
std::string estimator_label(const std::string& estimator) {
  return std::string(1, std::string(estimator_key(estimator)).back()) + " (" + estimator + ")";
}

/// `head`, then the columns of ours beside the paper's.
std::vector<Column> with_comparison(std::vector<Column> head) {
  for (const auto& c : evaluation::comparison_columns()) head.push_back(c);
  return head;
}

void append(std::vector<Cell>* cells, const std::array<Cell, 7>& more) {
  cells->insert(cells->end(), more.begin(), more.end());
}

}  // namespace

const char* estimator_key(const std::string& estimator) {
  return estimator == "imu" ? "estimator1" : estimator == "imu+deflection" ? "estimator2" : nullptr;
}

std::vector<std::string> table_variables(const io::PaperTables& paper, const std::string& block, bool asymmetric) {
  if (auto keys = paper.keys(block)) return *keys;
  std::vector<std::string> v = {"pitch", "suspension_deflection", "contact_point_height", "loaded_radius"};
  if (asymmetric) v.insert(v.begin() + 1, "roll");
  return v;
}

// ---- Table 6 ------------------------------------------------------------------------------

namespace {

constexpr Metric kTable6Metrics[] = {Metric::kCentreOfGravity, Metric::kRoll, Metric::kPitch,
                                     Metric::kSuspensionDeflection, Metric::kLoadedRadius};
constexpr const char* kTable6Statistics[] = {"rmse", "max_abs"};

}  // namespace

Table table6(const GroupRow& all, const io::PaperTables& paper) {
  Table t(kTable6Key,
          "Table 6: reduced model against the reference, open loop (all runs), " + std::to_string(all.runs) + " runs",
          with_comparison({{"variable", "variable"}, {"metric", "metric"}}));
  for (Metric m : kTable6Metrics) {
    const int i = static_cast<int>(m);
    for (const std::string which : kTable6Statistics) {
      const evaluation::Aggregate& a = which == "rmse" ? all.rmse[i] : all.max_abs[i];
      std::vector<Cell> cells = {Cell::text(metric_label(m), metric_key(m)), Cell::text(which)};
      append(&cells, evaluation::comparison_cells(a, paper.triple(std::string(kTable6Key) + "." + metric_key(m) + "." + which)));
      t.add_row(std::move(cells), {{{metric_key(m), which}, JsonValue::statistics(a)}});
    }
  }
  return t;
}

void check_paper_table6(const io::PaperTables& paper) {
  for (Metric m : kTable6Metrics)
    for (const char* which : kTable6Statistics)
      (void)paper.triple(std::string(kTable6Key) + "." + metric_key(m) + "." + which);
}

// ---- Tables 10-13 -------------------------------------------------------------------------

const GroupTableSpec kTable10{"table10_rmse_symmetric", "Table 10: RMSE, symmetric runs (mean / std / max over runs)",
                              "symmetric"};
const GroupTableSpec kTable11{"table11_rmse_asymmetric", "Table 11: RMSE, asymmetric runs (mean / std / max over runs)",
                              "asymmetric"};

Table rmse_table(const GroupTableSpec& spec, const std::vector<GroupRow>& rows, const std::vector<GroupRow>* nominal,
                 const io::PaperTables& paper) {
  std::vector<Column> columns = with_comparison({{"estimator", "estimator"}, {"variable", "variable"}, {"", "runs"}});
  if (nominal) columns.push_back({"ours unperturbed mean", ""});
  Table t(spec.key, spec.title, std::move(columns));
  const bool asymmetric = spec.group == "asymmetric";
  for (const std::string& estimator : kEstimators) {
    const GroupRow* row = find_group_row(rows, estimator, spec.group);
    if (!row) continue;
    const std::string ekey = estimator_key(estimator);
    const std::string block = spec.key + "." + ekey;
    for (const auto& var : table_variables(paper, block, asymmetric)) {
      const int m = static_cast<int>(metric_from_key(var));
      const evaluation::Aggregate& a = row->rmse[m];
      std::vector<Cell> cells = {Cell::text(estimator_label(estimator), estimator),
                                 Cell::text(metric_label(static_cast<Metric>(m)), var), Cell::count(a.count)};
      append(&cells, evaluation::comparison_cells(a, paper.triple(block + "." + var)));
      if (nominal) {
        const GroupRow* n = find_group_row(*nominal, estimator, spec.group);
        cells.push_back(Cell::number(n ? n->rmse[m].mean : kNaN));
      }
      t.add_row(std::move(cells), {{{ekey, var}, JsonValue::statistics(a)}});
    }
  }
  return t;
}

void check_paper_rmse_table(const GroupTableSpec& spec, const io::PaperTables& paper) {
  for (const std::string& estimator : kEstimators) {
    const std::string block = spec.key + "." + estimator_key(estimator);
    for (const auto& var : table_variables(paper, block, spec.group == "asymmetric")) {
      (void)metric_from_key(var);
      (void)paper.triple(block + "." + var);
    }
  }
}

// ---- Tables 14-16 -------------------------------------------------------------------------

Table noise_table(const NoiseTableSpec& spec, const std::vector<std::vector<GroupRow>>& columns,
                  const std::vector<std::string>& column_names, const io::PaperTables& paper) {
  std::vector<Column> heads = {{"group", "group"}, {"variable", "variable"}};
  for (const auto& c : column_names) heads.push_back({"ours " + c, "ours_" + c});
  for (const auto& c : column_names) heads.push_back({"paper " + c, "paper_" + c});
  Table t(spec.key, spec.title, std::move(heads));
  for (const std::string group : {"symmetric", "asymmetric"}) {
    const std::string block = spec.key + "." + group;
    for (const auto& var : table_variables(paper, block, group == "asymmetric")) {
      const int m = static_cast<int>(metric_from_key(var));
      const auto p = paper.numbers(block + "." + var);
      std::vector<Cell> cells = {Cell::text(group), Cell::text(metric_label(static_cast<Metric>(m)), var)};
      std::vector<double> ours;
      for (std::size_t c = 0; c < columns.size(); ++c) {
        const GroupRow* row = find_group_row(columns[c], spec.estimator, group);
        ours.push_back(row && row->rmse[m].count ? row->rmse[m].mean : kNaN);
        cells.push_back(Cell::number(ours.back()));
      }
      for (std::size_t c = 0; c < column_names.size(); ++c) cells.push_back(Cell::number(p && c < p->size() ? (*p)[c] : kNaN));
      t.add_row(std::move(cells), {{{group, var}, JsonValue::numbers(ours)}});
    }
  }
  return t;
}

// ---- tuning sensitivity -------------------------------------------------------------------

Table tuning_table(const std::vector<std::pair<std::string, std::vector<GroupRow>>>& settings, const std::string& title) {
  struct Shown {
    Metric metric;
    const char* markdown;  // "" for CSV and JSON only
  };
  const Shown shown[] = {{Metric::kPitch, "pitch"},
                         {Metric::kRoll, ""},
                         {Metric::kSuspensionDeflection, "deflection"},
                         {Metric::kContactPointHeight, "contact height"},
                         {Metric::kLoadedRadius, "loaded radius"}};
  std::vector<Column> columns = {{"setting", "setting"}, {"estimator", "estimator"}, {"group", "group"}, {"", "runs"}};
  for (const auto& s : shown) columns.push_back({s.markdown, metric_key(s.metric)});
  Table t(kTuningKey, title, std::move(columns), Table::JsonLayout::kRecords);
  for (const auto& [label, rows] : settings)
    for (const auto& row : rows) {
      std::vector<Cell> cells = {Cell::text(label), Cell::text(row.estimator), Cell::text(row.group), Cell::count(row.runs)};
      std::vector<JsonLeaf> json = {{{"setting"}, JsonValue::text(label)},
                                    {{"estimator"}, JsonValue::text(row.estimator)},
                                    {{"group"}, JsonValue::text(row.group)},
                                    {{"runs"}, JsonValue::count(row.runs)}};
      for (const auto& s : shown) {
        const double mean = row.rmse[static_cast<int>(s.metric)].mean;
        cells.push_back(Cell::number(mean));
        json.push_back({{metric_key(s.metric)}, JsonValue::number(mean)});
      }
      t.add_row(std::move(cells), std::move(json));
    }
  return t;
}

// ---- consistency --------------------------------------------------------------------------

namespace {

/// "23/24 (96 %)"
std::string fraction_text(double fraction, std::size_t runs) {
  using evaluation::Notation;
  return evaluation::format_number(fraction * static_cast<double>(runs), 0, Notation::kFixed) + "/" +
         std::to_string(runs) + " (" + evaluation::format_number(100 * fraction, 0, Notation::kFixed) + " %)";
}

/// The Markdown columns of one statistic: median and max of mean / d, the two fractions, the band.
void summary_markdown_columns(const std::string& name, const std::string& d, const std::string& half_twice,
                              std::vector<Column>* columns) {
  for (const std::string& head : {name + "/" + d + " median", name + "/" + d + " max", name + " in " + half_twice,
                                  name + " in chi2 95 % band", "chi2 band / " + d})
    columns->push_back({head, ""});
}

void summary_csv_columns(const std::string& prefix, std::vector<Column>* columns) {
  for (const char* name : {"runs", "expected", "fraction_within_factor_two", "fraction_in_chi2_band", "ratio_median",
                           "ratio_max", "band_low_min", "band_high_max"})
    columns->push_back({"", prefix + name});
}

void summary_markdown_cells(const ConsistencySummary& s, std::vector<Cell>* cells) {
  if (s.runs == 0) {
    for (int i = 0; i < 5; ++i) cells->push_back(Cell::text("n/a", ""));
    return;
  }
  cells->push_back(Cell::number(s.ratio_median));
  cells->push_back(Cell::number(s.ratio_max));
  cells->push_back(Cell::text(fraction_text(s.fraction_within_factor_two, s.runs)));
  cells->push_back(Cell::text(fraction_text(s.fraction_in_chi_square_band, s.runs)));
  cells->push_back(Cell::text(Cell::number(s.band_low_min).markdown() + "-" + Cell::number(s.band_high_max).markdown()));
}

const char* const kSummaryKeys[] = {"runs", "expected", "fraction_within_factor_two", "fraction_in_chi2_band",
                                    "ratio_median", "ratio_max", "band_low_min", "band_high_max"};

std::array<double, 8> summary_values(const ConsistencySummary& s) {
  return {static_cast<double>(s.runs), s.expected, s.fraction_within_factor_two, s.fraction_in_chi_square_band,
          s.ratio_median, s.ratio_max, s.band_low_min, s.band_high_max};
}

void summary_csv_cells(const ConsistencySummary& s, std::vector<Cell>* cells) {
  const auto v = summary_values(s);
  cells->push_back(Cell::count(s.runs));
  for (std::size_t i = 1; i < v.size(); ++i) cells->push_back(s.runs == 0 ? Cell::nothing() : Cell::number(v[i]));
}

void summary_json(const ConsistencySummary& s, std::vector<std::string> path, std::vector<JsonLeaf>* json) {
  if (s.runs == 0) {
    json->push_back({path, JsonValue::null()});
    return;
  }
  const auto v = summary_values(s);
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::vector<std::string> p = path;
    p.push_back(kSummaryKeys[i]);
    json->push_back({p, JsonValue::number(v[i])});
  }
}

}  // namespace

Table consistency_table(const std::vector<ConsistencyRow>& rows, const std::string& title) {
  // Markdown: estimator, group, runs, m, then each statistic's five shown columns; CSV:
  // estimator, group, runs, then each statistic's eight numbers.
  std::vector<Column> columns = {{"estimator", "estimator"}, {"group", "group"}, {"runs", "runs"}, {"m", ""}};
  summary_markdown_columns("NIS", "m", "[m/2, 2m]", &columns);
  summary_markdown_columns("NEES", "30", "[15, 60]", &columns);
  columns.push_back({"m_s", ""});
  summary_markdown_columns("NIS_s", "m_s", "[m_s/2, 2m_s]", &columns);
  summary_csv_columns("nis_", &columns);
  summary_csv_columns("nees_", &columns);
  summary_csv_columns("nis_sensors_", &columns);
  Table t(kConsistencyKey, title, std::move(columns));
  for (const std::string& estimator : kEstimators)
    for (const std::string group : {"symmetric", "asymmetric", "all"}) {
      const ConsistencyRow* row = nullptr;
      for (const auto& r : rows)
        if (r.estimator == estimator && r.group == group) row = &r;
      if (!row) continue;
      std::vector<Cell> cells = {Cell::text(estimator_label(estimator), estimator), Cell::text(group),
                                 Cell::count(row->runs), Cell::number(row->nis.expected)};
      summary_markdown_cells(row->nis, &cells);
      summary_markdown_cells(row->nees, &cells);
      cells.push_back(row->sensor_nis.runs == 0 ? Cell::text("n/a", "") : Cell::number(row->sensor_nis.expected));
      summary_markdown_cells(row->sensor_nis, &cells);
      summary_csv_cells(row->nis, &cells);
      summary_csv_cells(row->nees, &cells);
      summary_csv_cells(row->sensor_nis, &cells);
      const std::string ekey = estimator_key(estimator);
      std::vector<JsonLeaf> json = {{{ekey, group, "runs"}, JsonValue::count(row->runs)}};
      summary_json(row->nis, {ekey, group, "nis"}, &json);
      summary_json(row->nees, {ekey, group, "nees"}, &json);
      summary_json(row->sensor_nis, {ekey, group, "nis_sensors"}, &json);
      t.add_row(std::move(cells), std::move(json));
    }
  return t;
}

Table consistency_runs_table(const std::vector<ConsistencyRun>& runs) {
  std::vector<Column> columns = {{"", "id"}, {"", "estimator"}, {"", "group"}, {"", "updates"}};
  for (const std::string stat : {"nis", "nees", "nis_sensors"})
    for (const std::string& name : {"mean_" + stat, stat + "_expected", stat + "_ratio", stat + "_band_low",
                                   stat + "_band_high", stat + "_within_factor_two", stat + "_in_chi2_band"})
      columns.push_back({"", name});
  Table t("consistency_runs", "Consistency per run", std::move(columns));
  auto stat_cells = [](const std::optional<NormalisedErrorMean>& e, std::vector<Cell>* cells) {
    if (!e) {
      for (int i = 0; i < 7; ++i) cells->push_back(Cell::nothing());
      return;
    }
    for (double v : {e->mean, e->expected, e->ratio(), e->band_low(), e->band_high()}) cells->push_back(Cell::number(v));
    cells->push_back(Cell::count(e->within_factor_two() ? 1 : 0));
    cells->push_back(Cell::count(e->in_chi_square_band() ? 1 : 0));
  };
  for (const auto& r : runs) {
    std::vector<Cell> cells = {Cell::text(r.id), Cell::text(r.estimator), Cell::text(r.group),
                               Cell::count(r.stats.nis.updates)};
    stat_cells(r.stats.nis, &cells);
    stat_cells(r.stats.nees, &cells);
    stat_cells(r.stats.sensor_nis, &cells);
    t.add_row(std::move(cells));
  }
  return t;
}

// ---- Tables 8-9 ---------------------------------------------------------------------------

Table rank_table(const std::string& key, const std::string& title, const std::vector<RankRow>& rows) {
  Table t(key, title, {{"measurement set", "set"}, {"ours (min-max over sampled states)", "ours"}, {"paper", "paper"}});
  for (const auto& r : rows)
    t.add_row({Cell::text(r.set), Cell::text(r.ours), Cell::text(r.paper)}, {{{r.set}, JsonValue::text(r.ours)}});
  return t;
}

// ---- evaluate table, per-run errors -------------------------------------------------------

Table group_table(const std::vector<GroupRow>& rows, const std::string& field) {
  // Markdown: estimator, group, runs, variable, ...; CSV: estimator, group, variable, runs, ...
  Table t("group_table", "RMSE grouped by " + field,
          {{"estimator", "estimator"}, {field, "group"}, {"runs", ""}, {"variable", "variable"}, {"", "runs"},
           {"RMSE mean", "mean"}, {"RMSE std", "std"}, {"RMSE max", "max"}, {"max abs mean", "max_abs_mean"}});
  for (const auto& row : rows)
    for (int m = 0; m < kMetricCount; ++m) {
      const evaluation::Aggregate& a = row.rmse[m];
      if (a.count == 0) continue;
      const Metric metric = static_cast<Metric>(m);
      t.add_row({Cell::text(row.estimator), Cell::text(row.group), Cell::count(a.count),
                 Cell::text(metric_label(metric), metric_key(metric)), Cell::count(a.count), Cell::number(a.mean),
                 Cell::number(a.std), Cell::number(a.max), Cell::number(row.max_abs[m].mean)});
    }
  return t;
}

Table runs_table(const std::vector<EvaluatedRun>& runs, bool relative) {
  std::vector<Column> columns = {{"", "id"},     {"", "estimator"}, {"", "shape"}, {"", "speed"},
                                 {"", "height"}, {"", "length"},    {"", "side"}};
  for (int m = 0; m < kMetricCount; ++m) columns.push_back({"", std::string(metric_key(static_cast<Metric>(m))) + "_rmse"});
  for (int m = 0; m < kMetricCount; ++m)
    columns.push_back({"", std::string(metric_key(static_cast<Metric>(m))) + "_max_abs"});
  columns.push_back({"", "path"});
  Table t("runs", "Per-run errors", std::move(columns));
  for (const auto& r : runs) {
    std::vector<Cell> cells = {Cell::text(r.id),
                               Cell::text(r.estimator),
                               Cell::text(vehicle::to_string(r.scenario.shape)),
                               Cell::number(r.scenario.speed),
                               Cell::number(r.scenario.height),
                               Cell::number(r.scenario.length),
                               Cell::text(vehicle::to_string(r.scenario.side))};
    for (double v : r.get(relative).rmse) cells.push_back(Cell::number(v));
    for (double v : r.get(relative).max_abs) cells.push_back(Cell::number(v));
    cells.push_back(Cell::text(r.path));
    t.add_row(std::move(cells));
  }
  return t;
}

std::string runs_csv(const std::vector<EvaluatedRun>& runs, bool relative) {
  return runs_table(runs, relative).csv(kRunDigits);
}

std::string titled_markdown(const Table& table) { return table.title() + "\n\n" + table.markdown(); }

}  // namespace ridesense::pipeline
