// Tests of the typed table and its renderers: the one number formatter (rounding, NaN, negative
// numbers, the exponent form), the cells, Markdown, CSV and JSON of small tables written out by
// hand, and the checks on rows and JSON key paths.
#include "evaluation/table.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "math/demand.h"

namespace ridesense::evaluation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(FormatNumber, RoundsToSignificantDigits) {
  EXPECT_EQ(format_number(0.00050849, 3), "0.000508");
  EXPECT_EQ(format_number(0.00050851, 3), "0.000509");
  EXPECT_EQ(format_number(0.7349, 3), "0.735");  // 0.7349 -> 0.735: the 4th digit rounds the 3rd
  EXPECT_EQ(format_number(2.5, 1), "2");         // ties to even in binary: 2.5 is exact
  EXPECT_EQ(format_number(0.125, 2), "0.12");
  EXPECT_EQ(format_number(72, 3), "72");          // whole numbers without a point
  EXPECT_EQ(format_number(1.0 / 3.0, 17), "0.33333333333333331");
  EXPECT_EQ(format_number(0.1, 17), "0.10000000000000001");
}

TEST(FormatNumber, NegativeNumbersKeepTheirSign) {
  EXPECT_EQ(format_number(-0.0123456, 3), "-0.0123");
  EXPECT_EQ(format_number(-1234.5, 3), "-1.23e+03");
  EXPECT_EQ(format_number(-0.0, 3), "-0");
}

TEST(FormatNumber, GeneralFormSwitchesToExponentOutsideItsRange) {
  EXPECT_EQ(format_number(1.2e-5, 3), "1.2e-05");   // exponent < -4
  EXPECT_EQ(format_number(0.0001, 3), "0.0001");    // exponent -4: still fixed
  EXPECT_EQ(format_number(999.4, 3), "999");
  EXPECT_EQ(format_number(999.6, 3), "1e+03");      // rounds up into the exponent form
  EXPECT_EQ(format_number(12345, 3), "1.23e+04");
}

TEST(FormatNumber, ExponentNotation) {
  EXPECT_EQ(format_number(1e-6, 1, Notation::kExponent), "1.0e-06");
  EXPECT_EQ(format_number(-3.06e-11, 1, Notation::kExponent), "-3.1e-11");
  EXPECT_EQ(format_number(123.0, 2, Notation::kExponent), "1.23e+02");
}

TEST(FormatNumber, FixedNotation) {
  EXPECT_EQ(format_number(95.83, 0, Notation::kFixed), "96");
  EXPECT_EQ(format_number(12.5, 0, Notation::kFixed), "12");  // a tie rounds to even, as printf
  EXPECT_EQ(format_number(274.96, 1, Notation::kFixed), "275.0");
  EXPECT_EQ(format_number(-0.04, 1, Notation::kFixed), "-0.0");
}

TEST(FormatNumber, NonFiniteValuesGiveTheCallersWord) {
  EXPECT_EQ(format_number(kNaN, 3), "nan");  // printf's words unless the caller gives one
  EXPECT_EQ(format_number(kInf, 3), "inf");
  EXPECT_EQ(format_number(-kInf, 17), "-inf");
  EXPECT_EQ(format_number(kNaN, 17, Notation::kGeneral, "null"), "null");
  EXPECT_EQ(format_number(kInf, 3, Notation::kGeneral, "-"), "-");
  EXPECT_EQ(format_number(-kInf, 3, Notation::kExponent, ""), "");
}

TEST(FormatNumber, RejectsDigitsOutOfRange) {
  EXPECT_THROW(format_number(1.0, -1), InternalError);
  EXPECT_THROW(format_number(1.0, 18), InternalError);
}

TEST(Cell, EachKindInEachRendering) {
  EXPECT_EQ(Cell::number(0.00050849).markdown(), "0.000508");
  EXPECT_EQ(Cell::number(0.00050849).csv(), "0.00050849000000000001");
  EXPECT_EQ(Cell::number(0.00050849).csv(9), "0.00050849");
  EXPECT_TRUE(Cell::number(kNaN).is_nothing());
  EXPECT_EQ(Cell::number(kNaN).markdown(), "-");
  EXPECT_EQ(Cell::number(kInf).csv(), "");
  EXPECT_EQ(Cell::nothing().markdown(), "-");
  EXPECT_EQ(Cell::count(72).csv(), "72");
  EXPECT_EQ(Cell::text("Pitch angle [rad]", "pitch").markdown(), "Pitch angle [rad]");
  EXPECT_EQ(Cell::text("Pitch angle [rad]", "pitch").csv(), "pitch");
  const Cell fraction = Cell::number(0.5).shown_as("12/24 (50 %)");
  EXPECT_EQ(fraction.markdown(), "12/24 (50 %)");
  EXPECT_EQ(fraction.csv(), "0.5");
  EXPECT_DOUBLE_EQ(fraction.value(), 0.5);
}

Table sample_table() {
  Table t("table10_rmse_symmetric", "Table 10",
          {{"estimator", "estimator"}, {"variable", "variable"}, {"", "runs"}, {"ours mean", "mean"},
           {"ratio", ""}});
  t.add_row({Cell::text("1 (imu)", "imu"), Cell::text("Pitch angle [rad]", "pitch"), Cell::count(24),
             Cell::number(0.00050849), Cell::number(0.735)},
            {{{"estimator1", "pitch"}, JsonValue::numbers({0.000508, 0.000141, 0.000816})}});
  t.add_row({Cell::text("1 (imu)", "imu"), Cell::text("Roll angle [rad]", "roll"), Cell::count(24),
             Cell::number(kNaN), Cell::nothing()},
            {{{"estimator1", "roll"}, JsonValue::numbers({kNaN, 1, 2})}});
  t.add_row({Cell::text("2 (imu+deflection)", "imu+deflection"), Cell::text("Pitch angle [rad]", "pitch"),
             Cell::count(24), Cell::number(-1.5e-5), Cell::number(2)},
            {{{"estimator2", "pitch"}, JsonValue::numbers({-1.5e-5, 0, 0})}});
  return t;
}

TEST(Table, Markdown) {
  EXPECT_EQ(sample_table().markdown(),
            "| estimator | variable | ours mean | ratio |\n"
            "|---|---|---|---|\n"
            "| 1 (imu) | Pitch angle [rad] | 0.000508 | 0.735 |\n"
            "| 1 (imu) | Roll angle [rad] | - | - |\n"
            "| 2 (imu+deflection) | Pitch angle [rad] | -1.5e-05 | 2 |\n");
}

TEST(Table, Csv) {
  EXPECT_EQ(sample_table().csv(),
            "estimator,variable,runs,mean\n"
            "imu,pitch,24,0.00050849000000000001\n"
            "imu,roll,24,\n"
            "imu+deflection,pitch,24,-1.5e-05\n");
  EXPECT_EQ(sample_table().csv(3),
            "estimator,variable,runs,mean\n"
            "imu,pitch,24,0.000508\n"
            "imu,roll,24,\n"
            "imu+deflection,pitch,24,-1.5e-05\n");
}

TEST(Table, JsonTreeMergesKeyPathsInOrder) {
  EXPECT_EQ(sample_table().json(),
            "{\"estimator1\": {\"pitch\": [0.00050799999999999999, 0.00014100000000000001, 0.00081599999999999999], "
            "\"roll\": [null, 1, 2]}, \"estimator2\": {\"pitch\": [-1.5e-05, 0, 0]}}");
}

TEST(Table, JsonRecordsAndValueKinds) {
  Table t("tuning_sensitivity", "Tuning", {{"setting", "setting"}}, Table::JsonLayout::kRecords);
  t.add_row({Cell::text("zr-1e-06")}, {{{"setting"}, JsonValue::text("zr-1e-06")},
                                       {{"runs"}, JsonValue::count(24)},
                                       {{"pitch"}, JsonValue::number(kNaN)},
                                       {{"nees"}, JsonValue::null()}});
  t.add_row({Cell::text("a \"b\"\\c")}, {{{"setting"}, JsonValue::text("a \"b\"\\c\n")}});
  EXPECT_EQ(t.json(), "[{\"setting\": \"zr-1e-06\", \"runs\": 24, \"pitch\": null, \"nees\": null}, "
                      "{\"setting\": \"a \\\"b\\\"\\\\c\\u000a\"}]");
  EXPECT_EQ(Table("k", "t", {{"a", "a"}}).json(), "{}");
  EXPECT_EQ(Table("k", "t", {{"a", "a"}}, Table::JsonLayout::kRecords).json(), "[]");
}

TEST(Table, TextsAreEscapedForTheirFormat) {
  Table t("k", "t", {{"why", "why"}});
  t.add_row({Cell::text("max |P| = 3, then \"stop\"")});
  EXPECT_EQ(t.markdown(), "| why |\n|---|\n| max \\|P\\| = 3, then \"stop\" |\n");
  EXPECT_EQ(t.csv(), "why\n\"max |P| = 3, then \"\"stop\"\"\"\n");
}

TEST(Table, RowChecks) {
  Table t("table6", "t", {{"a", "a"}, {"b", "b"}});
  EXPECT_THROW(t.add_row({Cell::number(1)}), InternalError);
  t.add_row({Cell::number(1), Cell::number(2)}, {{{"roll", "rmse"}, JsonValue::number(1)}});
  // the same key path again, a value under a value, an object replaced by a value, no path
  EXPECT_THROW(t.add_row({Cell::number(1), Cell::number(2)}, {{{"roll", "rmse"}, JsonValue::number(2)}}),
               InternalError);
  EXPECT_THROW(t.add_row({Cell::number(1), Cell::number(2)}, {{{"roll", "rmse", "x"}, JsonValue::number(2)}}),
               InternalError);
  EXPECT_THROW(t.add_row({Cell::number(1), Cell::number(2)}, {{{"roll"}, JsonValue::number(2)}}),
               InternalError);
  EXPECT_THROW(t.add_row({Cell::number(1), Cell::number(2)}, {{{}, JsonValue::number(2)}}), InternalError);
  EXPECT_EQ(t.rows(), 1u);  // a refused row is not added
  EXPECT_EQ(t.json(), "{\"roll\": {\"rmse\": 1}}");
}

TEST(JsonObject, ExpandedObjectsAndListsOneMemberPerLineTheRestOnOne) {
  JsonObject inner;
  inner.set({"sets"}, JsonValue::array({JsonValue::text("p6"), JsonValue::text("p7")}));
  inner.set({"runs_without_estimate"}, JsonValue::count(3));
  inner.expand();
  JsonObject doc;
  doc.set({"table6", "roll", "rmse"}, JsonValue::numbers({1, 2, 3}));
  doc.set({"block"}, JsonValue::object(inner));
  doc.set({"list"}, JsonValue::array({JsonValue::null(), JsonValue::rendered("{\"a\": 1}")}, true));
  doc.set({"timing", "evaluate"}, JsonValue::number(0.5));
  doc.expand();
  EXPECT_EQ(doc.render(),
            "{\n"
            "  \"table6\": {\"roll\": {\"rmse\": [1, 2, 3]}},\n"
            "  \"block\": {\n"
            "    \"sets\": [\"p6\", \"p7\"],\n"
            "    \"runs_without_estimate\": 3\n"
            "  },\n"
            "  \"list\": [\n"
            "    null,\n"
            "    {\"a\": 1}\n"
            "  ],\n"
            "  \"timing\": {\"evaluate\": 0.5}\n"
            "}");
  EXPECT_EQ(JsonObject().render(), "{}");
  EXPECT_TRUE(JsonObject().empty());
}

TEST(JsonObject, ACopyDoesNotShareLaterChanges) {
  JsonObject a;
  a.set({"x"}, JsonValue::number(1));
  JsonObject b = a;
  b.set({"y"}, JsonValue::number(2));
  b.expand();
  EXPECT_EQ(a.render(), "{\"x\": 1}");
  EXPECT_EQ(b.render(), "{\n  \"x\": 1,\n  \"y\": 2\n}");
  EXPECT_THROW(a.set({"x"}, JsonValue::number(3)), InternalError);
  EXPECT_THROW(a.set({"x", "z"}, JsonValue::number(3)), InternalError);
  EXPECT_THROW(a.set({}, JsonValue::number(3)), InternalError);
}

TEST(ComparisonCells, OursBesideThePaperWithTheRatio) {
  Aggregate a;
  a.mean = 0.000752;
  a.std = 0.000259;
  a.max = 0.00144;
  a.count = 48;
  const auto c = comparison_cells(a, std::array<double, 3>{0.000912, 0.000538, 0.00221});
  std::string md;
  for (const auto& cell : c) md += cell.markdown() + " ";
  EXPECT_EQ(md, "0.000752 0.000259 0.00144 0.000912 0.000538 0.00221 0.825 ");
  const auto none = comparison_cells(a, std::nullopt);
  for (int i = 3; i < 7; ++i) EXPECT_TRUE(none[i].is_nothing()) << i;
  const auto zero = comparison_cells(a, std::array<double, 3>{0, 1, 2});
  EXPECT_TRUE(zero[6].is_nothing());  // no ratio to a paper value of 0
  EXPECT_EQ(comparison_columns()[6].csv, "");  // the ratio is Markdown only
  EXPECT_EQ(comparison_columns()[3].csv, "paper_mean");
}

}  // namespace
}  // namespace ridesense::evaluation
