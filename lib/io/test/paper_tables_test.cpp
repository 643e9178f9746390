// Tests of the paper-numbers lookup: the shipped configs/paper_tables.yaml gives the paper's
// values at their key paths, absent keys give nothing, and bad files or wrong shapes are
// ConfigErrors with file, line and key path.
#include "io/paper_tables.h"

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "fileio/config_error.h"

namespace ridesense::io {
namespace {

const std::string kShipped = std::string(RIDESENSE_SOURCE_DIR) + "/configs/paper_tables.yaml";

/// The ConfigError thrown by `call` (a failed expectation if none is thrown).
ConfigError error_of(const std::function<void()>& call) {
  try {
    call();
  } catch (const ConfigError& error) {
    return error;
  }
  ADD_FAILURE() << "no ConfigError thrown";
  return ConfigError("", 0, "", "", "", "");
}

class ShippedTables : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { tables_ = new PaperTables(PaperTables::load(kShipped)); }
  static void TearDownTestSuite() {
    delete tables_;
    tables_ = nullptr;
  }
  static const PaperTables& tables() { return *tables_; }

 private:
  static PaperTables* tables_;
};
PaperTables* ShippedTables::tables_ = nullptr;

// The expected numbers are those of the file (transcribed from the paper), compared exactly:
// both sides are the same decimal literal parsed to the nearest double.
TEST_F(ShippedTables, Table6Triples) {
  EXPECT_EQ(tables().source(), kShipped);
  const auto cg = tables().triple("table6_reduced_vs_reference.centre_of_gravity.rmse");
  ASSERT_TRUE(cg.has_value());
  EXPECT_EQ(*cg, (std::array<double, 3>{3.84e-4, 2.66e-4, 1.58e-3}));
  const auto radius = tables().triple("table6_reduced_vs_reference.loaded_radius.max_abs");
  ASSERT_TRUE(radius.has_value());
  EXPECT_EQ(*radius, (std::array<double, 3>{5.63e-4, 9.72e-4, 5.01e-3}));
  EXPECT_EQ(tables().triple("table6_reduced_vs_reference.roll.rmse")->at(0), 2.86e-4);
}

TEST_F(ShippedTables, EstimatorTables) {
  EXPECT_EQ(*tables().triple("table10_rmse_symmetric.estimator1.pitch"),
            (std::array<double, 3>{7.04e-4, 2.93e-4, 1.30e-3}));
  EXPECT_EQ(*tables().triple("table11_rmse_asymmetric.estimator2.contact_point_height"),
            (std::array<double, 3>{1.00e-2, 1.99e-3, 1.30e-2}));
  EXPECT_EQ(*tables().triple("table13_rmse_perturbed_asymmetric.estimator1.roll"),
            (std::array<double, 3>{1.17e-3, 6.86e-4, 3.87e-3}));
  // Table 10 (symmetric) has no roll row: roll is zero by symmetry.
  EXPECT_FALSE(tables().triple("table10_rmse_symmetric.estimator1.roll").has_value());
  EXPECT_EQ(*tables().keys("table11_rmse_asymmetric.estimator1"),
            (std::vector<std::string>{"pitch", "roll", "suspension_deflection",
                                      "contact_point_height", "loaded_radius"}));
}

TEST_F(ShippedTables, NoiseSweepLists) {
  const auto pitch = tables().numbers("table14_estimator1_imu_noise.symmetric.pitch");
  ASSERT_TRUE(pitch.has_value());
  EXPECT_EQ(*pitch, (std::vector<double>{7.04e-4, 3.41e-4, 2.63e-4}));
  // The baseline column of Table 14 is Table 10's mean.
  EXPECT_EQ(pitch->front(), tables().triple("table10_rmse_symmetric.estimator1.pitch")->at(0));
  EXPECT_EQ(tables().numbers("table16_estimator2_deflection_noise.asymmetric.roll")->size(), 3u);
}

TEST_F(ShippedTables, TextsAndScalars) {
  EXPECT_EQ(tables().text("table8_observability_rank.imu"), std::optional<std::string>("19-21"));
  EXPECT_EQ(tables().text("table8_observability_rank.imu+zcg+dl"),
            std::optional<std::string>("25-26"));
  EXPECT_EQ(tables().text("table9_observability_rank.imu+zcg+hc+dl"),
            std::optional<std::string>("30"));
  EXPECT_EQ(tables().text("table5_sensors.imu_gyroscope.unit"),
            std::optional<std::string>("rad/s"));
  EXPECT_EQ(tables().number("table5_sensors.imu_accelerometer.noise"), std::optional<double>(0.45));
  EXPECT_EQ(tables().number("table4_scenarios.count"), std::optional<double>(72));
  EXPECT_EQ(tables().number("table2_mass_inertia.chassis.m"), std::optional<double>(1450));
  // A number can be read as its text too; a quoted "23" is text only.
  EXPECT_EQ(tables().text("table4_scenarios.count"), std::optional<std::string>("72"));
  EXPECT_EQ(tables().text("table8_observability_rank.imu+dl"), std::optional<std::string>("23"));
}

TEST_F(ShippedTables, SequenceItemsAndHardpoints) {
  EXPECT_EQ(*tables().numbers("table1_hardpoints_mm.front_left.wheel_centre"),
            (std::vector<double>{-1233, -760, -120}));
  EXPECT_EQ(tables().number("table1_hardpoints_mm.rear_left.strut_top_mount[2]"),
            std::optional<double>(250));
  EXPECT_EQ(tables().text("table4_scenarios.side[0]"), std::optional<std::string>("both"));
  EXPECT_EQ(*tables().numbers("table4_scenarios.speed_mps"),
            (std::vector<double>{5.0, 7.5, 10.0}));
}

TEST_F(ShippedTables, AbsentKeysGiveNothing) {
  EXPECT_FALSE(tables().has("table7_not_in_the_file"));
  EXPECT_FALSE(tables().triple("table7_not_in_the_file.pitch").has_value());
  EXPECT_FALSE(tables().triple("table10_rmse_symmetric.estimator3.pitch").has_value());
  EXPECT_FALSE(tables().numbers("table14_estimator1_imu_noise.symmetric.yaw").has_value());
  EXPECT_FALSE(tables().text("table8_observability_rank.gps").has_value());
  EXPECT_FALSE(tables().number("table4_scenarios.speed_mps[3]").has_value());
  EXPECT_FALSE(tables().keys("table10_rmse_symmetric.estimator1.pitch.mean").has_value());
  // Below a scalar there is nothing either.
  EXPECT_FALSE(tables().text("table8_observability_rank.imu.low").has_value());
  EXPECT_TRUE(tables().has(""));  // "" is the root
}

TEST_F(ShippedTables, PresentButWrongShapeIsAnError) {
  // A map where a triple is asked for: Table 6 entries hold rmse and max_abs.
  ConfigError error = error_of([] { tables().triple("table6_reduced_vs_reference.roll"); });
  EXPECT_EQ(error.file(), kShipped);
  EXPECT_EQ(error.key_path(), "table6_reduced_vs_reference.roll");
  EXPECT_EQ(error.got(), "a map");
  EXPECT_GT(error.line(), 0);
  // A list of 3 words is not numbers.
  error = error_of([] { tables().numbers("table4_scenarios.side"); });
  EXPECT_EQ(error.key_path(), "table4_scenarios.side[0]");
  EXPECT_EQ(error.got(), "both");
  // A list of 2 numbers is not a [mean, std, max] triple.
  error = error_of([] { tables().triple("table4_scenarios.height_m"); });
  EXPECT_EQ(error.got(), "a sequence of 2 items");
  error = error_of([] { tables().text("table10_rmse_symmetric.estimator1"); });
  EXPECT_EQ(error.expected(), "a text");
  error = error_of([] { tables().number("table8_observability_rank.imu"); });
  EXPECT_EQ(error.got(), "\"19-21\"");
}

// ---------------------------------------------------------------------------------------------

TEST(PaperTablesLoad, MissingFile) {
  const ConfigError error = error_of([] { PaperTables::load("/nonexistent/paper_tables.yaml"); });
  EXPECT_EQ(error.file(), "/nonexistent/paper_tables.yaml");
  EXPECT_EQ(error.got(), "no such file");
}

TEST(PaperTablesLoad, SyntaxError) {
  const ConfigError error = error_of([] {
    PaperTables::load_from_string("table6:\n  roll: {rmse: [1, 2, 3]\n", "bad.yaml");
  });
  EXPECT_EQ(error.file(), "bad.yaml");
  EXPECT_EQ(error.key_path(), kDocumentKeyPath);
  EXPECT_NE(error.problem().find("invalid YAML"), std::string::npos) << error.what();
}

TEST(PaperTablesLoad, RootMustBeAMap) {
  const ConfigError error =
      error_of([] { PaperTables::load_from_string("- 1\n- 2\n", "list.yaml"); });
  EXPECT_EQ(error.problem(), "the document is not a map");
  EXPECT_EQ(error.got(), "a sequence of 2 items");
}

TEST(PaperTablesLoad, DuplicateKey) {
  const ConfigError error = error_of([] {
    PaperTables::load_from_string("table8:\n  imu: \"19-21\"\n  imu: \"23\"\n", "dup.yaml");
  });
  EXPECT_EQ(error.problem(), "duplicate key");
  EXPECT_EQ(error.key_path(), "table8.imu");
  EXPECT_EQ(error.line(), 3);
}

TEST(PaperTablesLoad, KeyWithADotCannotBeAddressed) {
  const ConfigError error = error_of(
      [] { PaperTables::load_from_string("table14:\n  \"0.5\": [1, 2]\n", "dot.yaml"); });
  EXPECT_EQ(error.key_path(), "table14.0.5");
  EXPECT_EQ(error.line(), 2);
}

TEST(PaperTablesLoad, SmallDocument) {
  const PaperTables tables = PaperTables::load_from_string(
      "table_t:\n  a: [1.5, -2e-3, 3]\n  b: [.nan, 1, 2]\n  c: ~\n  d: [[1, 2], [3, 4]]\n", "small.yaml");
  EXPECT_EQ(*tables.triple("table_t.a"), (std::array<double, 3>{1.5, -2e-3, 3}));
  // NaN is not a number the paper publishes: rejected with the item's path.
  EXPECT_EQ(error_of([&] { tables.triple("table_t.b"); }).key_path(), "table_t.b[0]");
  // A null value is present but holds nothing.
  EXPECT_TRUE(tables.has("table_t.c"));
  EXPECT_EQ(error_of([&] { tables.text("table_t.c"); }).got(), "null");
  EXPECT_EQ(*tables.numbers("table_t.d[1]"), (std::vector<double>{3, 4}));
  EXPECT_EQ(*tables.keys(""), (std::vector<std::string>{"table_t"}));
  EXPECT_EQ(*tables.keys("table_t"), (std::vector<std::string>{"a", "b", "c", "d"}));
}

TEST(PaperTablesLoad, AnotherRidesenseFileIsRefused) {
  // A vehicle file given as --paper used to print every paper column as "-" (G6).
  const ConfigError other = error_of([] {
    PaperTables::load_from_string("format: ridesense-vehicle\nversion: 1\ntable6: {}\n", "v.yaml");
  });
  EXPECT_EQ(other.problem(), "not the paper's tables");
  EXPECT_EQ(other.key_path(), "format");
  EXPECT_EQ(other.line(), 1);
  EXPECT_EQ(other.got(), "ridesense-vehicle");
  const ConfigError no_table =
      error_of([] { PaperTables::load_from_string("name: x\nmass: 3\n", "n.yaml"); });
  EXPECT_EQ(no_table.problem(), "not the paper's tables");
  EXPECT_EQ(no_table.got(), "no key starting with \"table\"");
}

}  // namespace
}  // namespace ridesense::io
