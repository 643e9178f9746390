// Tests of the table builders: each table's layout in Markdown, CSV and JSON from hand-made
// statistics and a small paper file, written out in full where the layout is the contract
// (report.json keys, CSV columns), and the cases where a value is missing.
#include "pipeline/tables.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

namespace ridesense::pipeline {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

evaluation::Aggregate agg(double mean, double std, double max, std::size_t count) {
  evaluation::Aggregate a;
  a.mean = mean;
  a.std = std;
  a.max = max;
  a.count = count;
  return a;
}

GroupRow group_row(const std::string& estimator, const std::string& group, double scale, std::size_t runs) {
  GroupRow r;
  r.estimator = estimator;
  r.group = group;
  r.runs = runs;
  for (int m = 0; m < kMetricCount; ++m) {
    r.rmse[m] = agg(scale * (m + 1), scale * 0.1, scale * 2 * (m + 1), runs);
    r.max_abs[m] = agg(scale * 10 * (m + 1), 0, scale * 20, runs);
  }
  return r;
}

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }

void expect_starts_with(const std::string& text, const std::string& prefix) {
  EXPECT_EQ(text.rfind(prefix, 0), 0u) << text;
}

/// The table's Markdown and CSV, each in full.
void expect_rendered(const evaluation::Table& t, const std::string& markdown, const std::string& csv) {
  EXPECT_EQ(t.markdown(), markdown);
  EXPECT_EQ(t.csv(), csv);
}

const io::PaperTables& paper() {
  static const io::PaperTables p = io::PaperTables::load_from_string(R"(
table6_reduced_vs_reference:
  roll:
    rmse: [0.002, 0.001, 0.004]
table10_rmse_symmetric:
  estimator1:
    pitch: [0.0005, 0.0001, 0.001]
    loaded_radius: [0, 0, 0]
table14_estimator1_imu_noise:
  symmetric:
    pitch: [1.0e-3, 9.0e-4]
  asymmetric:
    roll: [2.0e-3, 1.0e-3, 5.0e-4]
)",
                                                                      "paper.yaml");
  return p;
}

TEST(Table6, AllFiveSignalsBothStatisticsBesideThePaper) {
  const evaluation::Table t = table6(group_row("openloop", "all", 1e-3, 72), paper());
  EXPECT_EQ(t.key(), "table6_reduced_vs_reference");
  EXPECT_EQ(t.title(), "Table 6: reduced model against the reference, open loop (all runs), 72 runs");
  ASSERT_EQ(t.rows(), 10u);
  const std::string md = t.markdown();
  EXPECT_EQ(first_line(md),
            "| variable | metric | ours mean | ours std | ours max | paper mean | paper std | paper max | ratio of means |");
  // roll (metric index 1): ours 0.002, the paper's 0.002: ratio 1; its max abs is not in the paper
  EXPECT_NE(md.find("| Roll angle [rad] | rmse | 0.002 | 0.0001 | 0.004 | 0.002 | 0.001 | 0.004 | 1 |\n"),
            std::string::npos);
  EXPECT_NE(md.find("| Roll angle [rad] | max_abs | 0.02 | 0 | 0.02 | - | - | - | - |\n"), std::string::npos);
  // no contact point height in Table 6
  EXPECT_EQ(md.find("Contact"), std::string::npos);
  const std::string csv = t.csv();
  EXPECT_EQ(first_line(csv), "variable,metric,mean,std,max,paper_mean,paper_std,paper_max");
  EXPECT_NE(csv.find("\nroll,max_abs,0.02,0,0.02,,,\n"), std::string::npos);
  expect_starts_with(t.json(), "{\"centre_of_gravity\": {\"rmse\": [0.001, 0.0001, 0.002], \"max_abs\": [0.01, 0, 0.02]}, "
                           "\"roll\": {\"rmse\": [0.002, ");
}

TEST(RmseTable, EstimatorsInPaperOrderWithNominalColumn) {
  std::vector<GroupRow> rows = {group_row("imu+deflection", "symmetric", 2e-3, 24),
                                group_row("imu", "symmetric", 1e-3, 24), group_row("imu", "asymmetric", 5, 48)};
  const std::vector<GroupRow> nominal = {group_row("imu", "symmetric", 1e-4, 24)};
  const evaluation::Table t = rmse_table(kTable10, rows, &nominal, paper());
  const std::string md = t.markdown();
  // estimator 1 first whatever the rows' order; its variables those of the paper's block; a paper
  // value of 0 gives no ratio; estimator 2 lacks a paper block: the default variables, no roll
  EXPECT_EQ(md,
            "| estimator | variable | ours mean | ours std | ours max | paper mean | paper std | paper max | ratio of "
            "means | ours unperturbed mean |\n"
            "|---|---|---|---|---|---|---|---|---|---|\n"
            "| 1 (imu) | Pitch angle [rad] | 0.003 | 0.0001 | 0.006 | 0.0005 | 0.0001 | 0.001 | 6 | 0.0003 |\n"
            "| 1 (imu) | Loaded radius [m] | 0.006 | 0.0001 | 0.012 | 0 | 0 | 0 | - | 0.0006 |\n"
            "| 2 (imu+deflection) | Pitch angle [rad] | 0.006 | 0.0002 | 0.012 | - | - | - | - | - |\n"
            "| 2 (imu+deflection) | Suspension deflection [m] | 0.008 | 0.0002 | 0.016 | - | - | - | - | - |\n"
            "| 2 (imu+deflection) | Contact point height [m] | 0.01 | 0.0002 | 0.02 | - | - | - | - | - |\n"
            "| 2 (imu+deflection) | Loaded radius [m] | 0.012 | 0.0002 | 0.024 | - | - | - | - | - |\n");
  const std::string csv = t.csv();
  EXPECT_EQ(first_line(csv), "estimator,variable,runs,mean,std,max,paper_mean,paper_std,paper_max");
  EXPECT_NE(csv.find("\nimu,pitch,24,0.0030000000000000001,0.0001,0.0060000000000000001,0.00050000000000000001,"
                     "0.0001,0.001\n"),
            std::string::npos);
  expect_starts_with(t.json(), "{\"estimator1\": {\"pitch\": [0.0030000000000000001, ");
  EXPECT_NE(t.json().find("}, \"estimator2\": {\"pitch\": "), std::string::npos);
}

TEST(NoiseTable, MissingColumnsAreNothingNotZero) {
  const NoiseTableSpec spec{"table14_estimator1_imu_noise", "Table 14", "imu", "imu"};
  const std::vector<std::vector<GroupRow>> columns = {{group_row("imu", "symmetric", 1e-3, 24)},
                                                      {group_row("imu", "asymmetric", 1e-3, 48)}};
  const evaluation::Table t = noise_table(spec, columns, {"baseline", "0.5"}, paper());
  expect_rendered(t,
                  "| group | variable | ours baseline | ours 0.5 | paper baseline | paper 0.5 |\n"
                  "|---|---|---|---|---|---|\n"
                  "| symmetric | Pitch angle [rad] | 0.003 | - | 0.001 | 0.0009 |\n"
                  "| asymmetric | Roll angle [rad] | - | 0.002 | 0.002 | 0.001 |\n",
                  "group,variable,ours_baseline,ours_0.5,paper_baseline,paper_0.5\n"
                  "symmetric,pitch,0.0030000000000000001,,0.001,0.00089999999999999998\n"
                  "asymmetric,roll,,0.002,0.002,0.001\n");
  EXPECT_EQ(t.json(), "{\"symmetric\": {\"pitch\": [0.0030000000000000001, null]}, "
                      "\"asymmetric\": {\"roll\": [null, 0.002]}}");
}

TEST(TuningTable, OneJsonRecordPerSettingAndRow) {
  const evaluation::Table t =
      tuning_table({{"zr-1e-06", {group_row("imu", "symmetric", 1e-3, 24)}}}, "Tuning sensitivity");
  EXPECT_EQ(t.markdown(),
            "| setting | estimator | group | pitch | deflection | contact height | loaded radius |\n"
            "|---|---|---|---|---|---|---|\n"
            "| zr-1e-06 | imu | symmetric | 0.003 | 0.004 | 0.005 | 0.006 |\n");
  EXPECT_EQ(first_line(t.csv()),
            "setting,estimator,group,runs,pitch,roll,suspension_deflection,contact_point_height,loaded_radius");
  expect_starts_with(t.json(), "[{\"setting\": \"zr-1e-06\", \"estimator\": \"imu\", \"group\": \"symmetric\", \"runs\": 24, "
                           "\"pitch\": 0.0030000000000000001, \"roll\": 0.002, ");
}

TEST(ConsistencyTable, FractionsBandsAndAStatisticWithoutRuns) {
  ConsistencyRow row;
  row.estimator = "imu+deflection";
  row.group = "all";
  row.runs = 24;
  row.nis.runs = 24;
  row.nis.expected = 9;
  row.nis.fraction_within_factor_two = 23.0 / 24.0;
  row.nis.fraction_in_chi_square_band = 0.125;  // 3/24: 12.5 % rounds to even, "12 %"
  row.nis.ratio_median = 0.98;
  row.nis.ratio_max = 1.7;
  row.nis.band_low_min = 0.81;
  row.nis.band_high_max = 1.23;
  const evaluation::Table t = consistency_table({row}, "Consistency");
  const std::string md = t.markdown();
  EXPECT_NE(md.find("\n| 2 (imu+deflection) | all | 24 | 9 | 0.98 | 1.7 | 23/24 (96 %) | 3/24 (12 %) | 0.81-1.23 | "
                    "n/a | n/a | n/a | n/a | n/a | n/a | n/a | n/a | n/a | n/a | n/a |\n"),
            std::string::npos)
      << md;
  const std::string csv = t.csv();
  EXPECT_EQ(csv.substr(csv.find('\n') + 1),
            "imu+deflection,all,24,24,9,0.95833333333333337,0.125,0.97999999999999998,1.7,0.81000000000000005,"
            "1.23,0,,,,,,,,0,,,,,,,\n");
  EXPECT_EQ(t.json(),
            "{\"estimator2\": {\"all\": {\"runs\": 24, \"nis\": {\"runs\": 24, \"expected\": 9, "
            "\"fraction_within_factor_two\": 0.95833333333333337, \"fraction_in_chi2_band\": 0.125, "
            "\"ratio_median\": 0.97999999999999998, \"ratio_max\": 1.7, \"band_low_min\": 0.81000000000000005, "
            "\"band_high_max\": 1.23}, \"nees\": null, \"nis_sensors\": null}}}");
}

TEST(GroupTable, MarkdownAndCsvKeepTheirOwnColumnOrder) {
  GroupRow r = group_row("imu", "10.0", 1e-3, 6);
  for (int m = 1; m < kMetricCount; ++m) r.rmse[m].count = 0;  // only z_CG applies
  const evaluation::Table t = group_table({r}, "speed");
  expect_rendered(t,
                  "| estimator | speed | runs | variable | RMSE mean | RMSE std | RMSE max | max abs mean |\n"
                  "|---|---|---|---|---|---|---|---|\n"
                  "| imu | 10.0 | 6 | Centre of gravity [m] | 0.001 | 0.0001 | 0.002 | 0.01 |\n",
                  "estimator,group,variable,runs,mean,std,max,max_abs_mean\n"
                  "imu,10.0,centre_of_gravity,6,0.001,0.0001,0.002,0.01\n");
}

TEST(RunsTable, NineDigitsAndNothingWhereAMetricDoesNotApply) {
  EvaluatedRun run;
  run.id = "bump_v10.0_h0.10_l1.00_left";
  run.estimator = "openloop";
  run.path = "results/openloop/bump.h5";
  run.scenario.speed = 10;
  run.scenario.height = 0.1;
  run.scenario.length = 1;
  for (int m = 0; m < kMetricCount; ++m) {
    run.errors.rmse[m] = 1.0 / 3.0;
    run.errors.max_abs[m] = 2.0 / 3.0;
  }
  run.errors.rmse[static_cast<int>(Metric::kContactPointHeight)] = kNaN;
  const std::string csv = runs_csv({run});
  const std::string head = first_line(csv);
  EXPECT_EQ(head.substr(0, 70), "id,estimator,shape,speed,height,length,side,centre_of_gravity_rmse,rol");
  EXPECT_EQ(head.substr(head.size() - 27), ",loaded_radius_max_abs,path");
  EXPECT_NE(csv.find(",10,0.1,1,"), std::string::npos);
  EXPECT_NE(csv.find(",0.333333333,0.333333333,0.333333333,0.333333333,,0.333333333,0.666666667,"), std::string::npos) << csv;
  EXPECT_EQ(csv.substr(csv.size() - 26), ",results/openloop/bump.h5\n");
}

TEST(CheckPaperTables, AWrongVariableIsAnErrorBeforeTheWork) {
  const io::PaperTables bad = io::PaperTables::load_from_string(
      "table10_rmse_symmetric:\n  estimator1:\n    yaw: [1, 2, 3]\n", "bad.yaml");
  EXPECT_THROW(check_paper_rmse_table(kTable10, bad), std::invalid_argument);
  EXPECT_NO_THROW(check_paper_rmse_table(kTable10, paper()));
  EXPECT_NO_THROW(check_paper_table6(paper()));
}

}  // namespace
}  // namespace ridesense::pipeline
