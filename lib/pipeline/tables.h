// Every table of the paper's section 5 and the report's own, built once (docs/architecture.md,
// "Where a new table goes"). Each builder turns computed statistics into an evaluation::Table;
// `evaluate report`, `evaluate table`, `ekf-run` and `fitmodel openloop` all render the same
// builders' tables (Markdown, CSV, JSON), so one table cannot be printed two ways.
//
// The JSON of each table is its value in report.json, keyed like paper/tables.yaml (checked by
// check_report_keys, pipeline/report.h).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "evaluation/table.h"
#include "io/paper_tables.h"
#include "pipeline/consistency.h"
#include "pipeline/evaluate.h"

namespace ridesense::pipeline {

/// "estimator1" for "imu", "estimator2" for "imu+deflection", nullptr for another name.
const char* estimator_key(const std::string& estimator);

/// The variables of the paper table block `block` (e.g. "table10_rmse_symmetric.estimator1") in
/// the paper's order, or, if the paper lacks it, pitch, [roll,] suspension deflection, contact
/// point height, loaded radius (roll with `asymmetric`).
std::vector<std::string> table_variables(const io::PaperTables& paper, const std::string& block, bool asymmetric);

/// Table 6: the reduced model against the reference, open loop; `all` is the one row of
/// group_runs(open-loop runs, "all"). RMSE and max abs error of z_CG, roll, pitch, deflection
/// and loaded radius, ours beside the paper's with the ratio of means.
inline constexpr const char* kTable6Key = "table6_reduced_vs_reference";
evaluation::Table table6(const GroupRow& all, const io::PaperTables& paper);
/// Looks up every paper entry table6() prints (io::ConfigError for a malformed one).
void check_paper_table6(const io::PaperTables& paper);

/// A table of per-run RMSE aggregated over the runs of one group (Tables 10-13).
struct GroupTableSpec {
  std::string key, title, group;  ///< group: "symmetric" / "asymmetric"
};
extern const GroupTableSpec kTable10;  ///< RMSE, symmetric runs
extern const GroupTableSpec kTable11;  ///< RMSE, asymmetric runs

/// Tables 10-13: for each estimator (imu, imu+deflection) with a row of `spec.group` in `rows`
/// (group_runs by "symmetry"), mean / std / max of the RMSE of the paper's variables, beside the
/// paper's and their ratio; with `nominal` a last Markdown column of the unperturbed model's mean
/// (Tables 12-13).
evaluation::Table rmse_table(const GroupTableSpec& spec, const std::vector<GroupRow>& rows,
                             const std::vector<GroupRow>* nominal, const io::PaperTables& paper);
/// Looks up every paper entry rmse_table(spec, ...) prints for both estimators.
void check_paper_rmse_table(const GroupTableSpec& spec, const io::PaperTables& paper);

/// Tables 14-16: the mean RMSE of `estimator` per group and variable in each column of runs
/// (columns[c], named column_names[c]: baseline, 0.5, 0.25), beside the paper's.
struct NoiseTableSpec {
  std::string key, title, estimator, kind;  ///< kind: "imu" or "deflection"
};
evaluation::Table noise_table(const NoiseTableSpec& spec, const std::vector<std::vector<GroupRow>>& columns,
                              const std::vector<std::string>& column_names, const io::PaperTables& paper);

/// The tuning sensitivity (paper section 5.3, Figs. 16-18): the mean RMSE per setting,
/// estimator and group; `settings` are (setting label, its rows by "symmetry") in order.
inline constexpr const char* kTuningKey = "tuning_sensitivity";
evaluation::Table tuning_table(const std::vector<std::pair<std::string, std::vector<GroupRow>>>& settings,
                               const std::string& title);

/// The consistency table: mean NIS and NEES per run against the chi-square 95 % band, per
/// estimator and symmetric / asymmetric / all (summarise_consistency's rows).
inline constexpr const char* kConsistencyKey = "consistency";
evaluation::Table consistency_table(const std::vector<ConsistencyRow>& rows, const std::string& title);
/// The per-run rows behind consistency_table.
evaluation::Table consistency_runs_table(const std::vector<ConsistencyRun>& runs);

/// Tables 8-9: one row per measurement set, our rank range ("19-21") beside the paper's text.
struct RankRow {
  std::string set, ours, paper;
};
evaluation::Table rank_table(const std::string& key, const std::string& title, const std::vector<RankRow>& rows);

/// `evaluate table`: mean / std / max of the RMSE of every applicable metric and the mean max abs
/// error per estimator and group of `field`.
evaluation::Table group_table(const std::vector<GroupRow>& rows, const std::string& field);

/// The per-run errors behind a table: id, estimator, scenario fields, rmse and max_abs of every
/// metric (nothing where a metric does not apply), the file.
evaluation::Table runs_table(const std::vector<EvaluatedRun>& runs, bool relative);

/// Significant digits of the per-run files (runs/*.csv, `evaluate table --runs-csv`).
inline constexpr int kRunDigits = 9;
/// runs_table(runs, relative) as CSV with kRunDigits.
std::string runs_csv(const std::vector<EvaluatedRun>& runs, bool relative = false);

/// "<title>\n\n<Markdown table>": a table as the commands print it.
std::string titled_markdown(const evaluation::Table& table);

}  // namespace ridesense::pipeline
