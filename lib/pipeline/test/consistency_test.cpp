#include "pipeline/consistency.h"

#include <cmath>
#include <cstdint>
#include <filesystem>

#include <gtest/gtest.h>
#include <unistd.h>

#include "estimation/filter_run.h"
#include "estimation/measurement.h"
#include "fileio/hdf5_file.h"
#include "pipeline/estimation.h"

namespace ridesense::pipeline {
namespace {

namespace fs = std::filesystem;

constexpr double kQuantileTol = 1e-9;  // relative, against scipy.stats.chi2.ppf (printed digits)

TEST(ChiSquareQuantile, MatchesTabulatedValuesFromOneToSixtyThousandDegreesOfFreedom) {
  // The printed tables: chi2_0.975(10) = 20.483, chi2_0.025(10) = 3.247, chi2_0.975(100) = 129.56.
  EXPECT_NEAR(chi_square_quantile(0.975, 10), 20.483, 5e-4);
  EXPECT_NEAR(chi_square_quantile(0.025, 10), 3.247, 5e-4);
  EXPECT_NEAR(chi_square_quantile(0.975, 100), 129.56, 5e-3);
  EXPECT_NEAR(chi_square_quantile(0.95, 1), 3.841, 5e-4);
  // Full digits (scipy.stats.chi2.ppf), small to the size of a whole run's K m.
  struct Case {
    double p, dof, x;
  };
  const Case cases[] = {
      {0.025, 1, 0.0009820691171752555},  {0.975, 1, 5.023886187314888},   {0.025, 2, 0.05063561596857975},
      {0.975, 2, 7.377758908227871},      {0.025, 10, 3.2469727802368413}, {0.975, 10, 20.483177350807388},
      {0.025, 30, 16.79077226556663},     {0.975, 30, 46.97924224367115},  {0.025, 100, 74.22192747492373},
      {0.975, 100, 129.5611971858366},    {0.025, 1000, 914.257153799259}, {0.975, 1000, 1089.5309127749135},
      {0.025, 30000, 29521.80593725269},  {0.975, 30000, 30481.982656347922},
      {0.025, 60000, 59322.944846526},    {0.975, 60000, 60680.84375615488},
  };
  for (const Case& c : cases)
    EXPECT_NEAR(chi_square_quantile(c.p, c.dof), c.x, kQuantileTol * c.x) << "p " << c.p << " dof " << c.dof;
  EXPECT_THROW(chi_square_quantile(0.0, 10), std::invalid_argument);
  EXPECT_THROW(chi_square_quantile(1.0, 10), std::invalid_argument);
  EXPECT_THROW(chi_square_quantile(0.5, 0), std::invalid_argument);
}

TEST(RegularizedGammaP, KnownValuesOnBothSidesOfTheSeriesFractionSwitch) {
  EXPECT_NEAR(regularized_gamma_p(5.0, 3.0), 0.18473675547622787, 1e-14);  // series
  EXPECT_NEAR(regularized_gamma_p(0.5, 2.0), std::erf(std::sqrt(2.0)), 1e-14);  // fraction; P(1/2, x) = erf(sqrt x)
  EXPECT_NEAR(regularized_gamma_p(1.0, 7.0), 1.0 - std::exp(-7.0), 1e-14);  // P(1, x) = 1 - e^-x
  EXPECT_NEAR(regularized_gamma_p(15000, 15100), 0.7931527238907625, 1e-11);
  EXPECT_EQ(regularized_gamma_p(3.0, 0.0), 0.0);
  EXPECT_THROW(regularized_gamma_p(-1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(regularized_gamma_p(1.0, -1.0), std::invalid_argument);
}

TEST(NormalisedErrorMean, BandOfTheMeanAndTheFactorTwoTarget) {
  NormalisedErrorMean e{100, 10.0, 10.0};  // K = 100 updates of m = 10 rows: band of chi2(1000) / 100
  EXPECT_NEAR(e.band_low(), 9.14257153799259, 1e-9);
  EXPECT_NEAR(e.band_high(), 10.895309127749135, 1e-9);
  EXPECT_DOUBLE_EQ(e.ratio(), 1.0);
  EXPECT_TRUE(e.in_chi_square_band());
  EXPECT_TRUE(e.within_factor_two());
  e.mean = 11.0;  // 10 % high: far outside the band of 1000 degrees of freedom, inside the factor two
  EXPECT_FALSE(e.in_chi_square_band());
  EXPECT_TRUE(e.within_factor_two());
  e.mean = 4.9;
  EXPECT_FALSE(e.within_factor_two());
  e.mean = 20.0;
  EXPECT_TRUE(e.within_factor_two());  // the bounds belong to the target
  e.mean = 20.01;
  EXPECT_FALSE(e.within_factor_two());
}

class ConsistencyFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("ridesense_consistency_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// A filter output of `updates` measurement updates of the rows of estimator 1 whose NIS is
  /// nis[k % nis.size()].
  static estimation::FilterOutput output(std::size_t updates, const std::vector<double>& nis, int rows) {
    estimation::FilterOutput out;
    for (std::size_t k = 0; k < 4 * updates; ++k) {
      out.time.push_back(1e-3 * static_cast<double>(k));
      out.state.push_back(reduced::StateVec::Zero());
      out.variance.push_back(reduced::StateVec::Ones());
    }
    for (std::size_t k = 0; k < updates; ++k) {
      out.update_time.push_back(4e-3 * static_cast<double>(k + 1));
      out.innovation.push_back(estimation::MeasVec::Zero(rows));
      out.innovation_variance.push_back(estimation::MeasVec::Ones(rows));
      out.nis.push_back(nis[k % nis.size()]);
    }
    return out;
  }
  static EstimateProvenance provenance() {
    EstimateProvenance p;
    p.scenario_id = "bump_v10.0_h0.05_l1.00_both";
    p.estimator = "imu";
    return p;
  }
  fs::path dir_;
};

TEST_F(ConsistencyFileTest, MeanNisAndRowCountOfAFullFileAndNothingForAStatesOnlyFile) {
  const estimation::MeasurementSet set = estimation::estimator_measurements(1);
  const int m = set.size();
  ASSERT_GT(m, 4);
  const std::string full = (dir_ / "full.h5").string(), states = (dir_ / "states.h5").string();
  write_estimate_file(full, output(50, {2.0, 4.0, 9.0}, m), set, provenance());
  write_estimate_file(states, output(50, {2.0}, m), set, provenance(), /*states_only=*/true);
  const auto c = read_run_consistency(full);
  ASSERT_TRUE(c.has_value());
  EXPECT_EQ(c->nis.updates, 50u);
  EXPECT_EQ(c->nis.expected, static_cast<double>(m));
  // 50 updates cycling 2, 4, 9: 17 x 2 + 17 x 4 + 16 x 9 = 246
  EXPECT_DOUBLE_EQ(c->nis.mean, 246.0 / 50.0);
  EXPECT_FALSE(c->nees.has_value());  // write_estimate_file of today: no /innovation/nees
  EXPECT_FALSE(read_run_consistency(states).has_value());
  EXPECT_THROW(read_run_consistency((dir_ / "none.h5").string()), io::Hdf5Error);
}

TEST_F(ConsistencyFileTest, NeesIsReadWhenTheFileHasItAndAWrongShapeIsAnError) {
  auto write = [&](const std::string& path, std::size_t nees_rows) {
    io::Hdf5Writer w(path);
    w.set_format(kEstimateFormat, kEstimateFormatVersion);
    const std::vector<double> nis = {3.0, 5.0, 7.0, 9.0}, nees = {20.0, 40.0, 30.0, 50.0, 1.0};
    const std::vector<double> innovation(4 * 3, 0.0);
    w.write_table("/innovation/innovation", 4, 3, innovation.data(), {"a", "b", "c"}, {"m", "m", "m"});
    w.write_table("/innovation/nis", 4, 1, nis.data(), {"nis"}, {"-"});
    w.write_table("/innovation/nees", nees_rows, 1, nees.data(), {"nees"}, {"-"});
    w.commit();
  };
  const std::string good = (dir_ / "nees.h5").string(), bad = (dir_ / "nees_short.h5").string();
  write(good, 4);
  write(bad, 3);
  const auto c = read_run_consistency(good);
  ASSERT_TRUE(c && c->nees);
  EXPECT_EQ(c->nis.expected, 3.0);
  EXPECT_DOUBLE_EQ(c->nis.mean, 6.0);
  EXPECT_EQ(c->nees->expected, kNeesExpected);
  EXPECT_DOUBLE_EQ(c->nees->mean, 35.0);
  EXPECT_EQ(c->nees->updates, 4u);
  try {
    (void)read_run_consistency(bad);
    ADD_FAILURE() << "a NEES of 3 rows for 4 updates was accepted";
  } catch (const io::Hdf5Error& e) {
    EXPECT_NE(std::string(e.what()).find("nees"), std::string::npos) << e.what();
  }
}

TEST_F(ConsistencyFileTest, TheSensorsNisIsWrittenAndReadWithItsRowCountAndABadCountIsAnError) {
  const estimation::MeasurementSet set = estimation::estimator_measurements(1);
  const int m = set.size();
  estimation::FilterOutput out = output(4, {13.0}, m);
  out.sensor_nis = {2.0, 6.0, 4.0, 8.0};
  out.sensor_rows = 4;
  const std::string path = (dir_ / "sensors.h5").string();
  write_estimate_file(path, out, set, provenance());
  const auto c = read_run_consistency(path);
  ASSERT_TRUE(c && c->sensor_nis);
  EXPECT_EQ(c->sensor_nis->expected, 4.0);
  EXPECT_DOUBLE_EQ(c->sensor_nis->mean, 5.0);
  EXPECT_EQ(c->sensor_nis->updates, 4u);
  EXPECT_DOUBLE_EQ(c->nis.mean, 13.0);
  // Without sensor rows (an older file): no sensor statistic.
  const std::string old = (dir_ / "old.h5").string();
  write_estimate_file(old, output(4, {13.0}, m), set, provenance());
  ASSERT_TRUE(read_run_consistency(old).has_value());
  EXPECT_FALSE(read_run_consistency(old)->sensor_nis.has_value());
  // A row count beyond the file's m is refused, naming the file, the table and the value.
  io::Hdf5Writer w((dir_ / "bad.h5").string());
  w.set_format(kEstimateFormat, kEstimateFormatVersion);
  const std::vector<double> nis = {3.0, 5.0}, innovation(2 * 3, 0.0);
  w.write_table("/innovation/innovation", 2, 3, innovation.data(), {"a", "b", "c"}, {"m", "m", "m"});
  w.write_table("/innovation/nis", 2, 1, nis.data(), {"nis"}, {"-"});
  w.write_table("/innovation/nis_sensors", 2, 1, nis.data(), {"nis_sensors"}, {"-"});
  w.set_attribute("/innovation/nis_sensors", "rows", std::int64_t{4});
  w.commit();
  try {
    (void)read_run_consistency((dir_ / "bad.h5").string());
    ADD_FAILURE() << "4 sensor rows of 3 measurement rows were accepted";
  } catch (const io::Hdf5Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("bad.h5"), std::string::npos) << what;
    EXPECT_NE(what.find("/innovation/nis_sensors"), std::string::npos) << what;
    EXPECT_NE(what.find("rows = 4, expected 1 to 3"), std::string::npos) << what;
  }
}

ConsistencyRun run(const std::string& estimator, const std::string& group, double nis_ratio,
                   std::optional<double> nees_ratio = std::nullopt) {
  ConsistencyRun r;
  r.id = group + std::to_string(nis_ratio);
  r.estimator = estimator;
  r.group = group;
  r.stats.nis = {2000, 10.0, 10.0 * nis_ratio};
  if (nees_ratio) r.stats.nees = NormalisedErrorMean{2000, kNeesExpected, kNeesExpected * *nees_ratio};
  return r;
}

TEST(SummariseConsistency, FractionsMedianAndMaxPerEstimatorAndGroupWithAnAllRow) {
  const std::vector<ConsistencyRun> runs = {
      run("imu", "symmetric", 1.0, 1.0),   run("imu", "symmetric", 1.5, 3.0), run("imu", "symmetric", 0.4),
      run("imu", "asymmetric", 2.5),       run("imu", "asymmetric", 1.001),
      run("imu+deflection", "symmetric", 0.9)};
  const auto rows = summarise_consistency(runs);
  ASSERT_EQ(rows.size(), 5u);  // imu: symmetric, asymmetric, all; imu+deflection: symmetric, all
  const ConsistencyRow& sym = rows[0];
  EXPECT_EQ(sym.estimator, "imu");
  EXPECT_EQ(sym.group, "symmetric");
  EXPECT_EQ(sym.runs, 3u);
  EXPECT_EQ(sym.nis.runs, 3u);
  EXPECT_EQ(sym.nis.expected, 10.0);
  EXPECT_DOUBLE_EQ(sym.nis.fraction_within_factor_two, 2.0 / 3.0);  // 0.4 is below 1/2
  // The band of 2000 updates x 10 rows is about +-2 %: only the ratio 1.0 lies in it.
  EXPECT_DOUBLE_EQ(sym.nis.fraction_in_chi_square_band, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(sym.nis.ratio_median, 1.0);
  EXPECT_DOUBLE_EQ(sym.nis.ratio_max, 1.5);
  EXPECT_LT(sym.nis.band_low_min, 1.0);
  EXPECT_GT(sym.nis.band_low_min, 0.97);
  EXPECT_GT(sym.nis.band_high_max, 1.0);
  EXPECT_LT(sym.nis.band_high_max, 1.03);
  EXPECT_EQ(sym.nees.runs, 2u);  // the run without NEES is not counted
  EXPECT_DOUBLE_EQ(sym.nees.fraction_within_factor_two, 0.5);
  EXPECT_DOUBLE_EQ(sym.nees.ratio_median, 2.0);  // of 1 and 3
  EXPECT_DOUBLE_EQ(sym.nees.ratio_max, 3.0);

  const ConsistencyRow& asym = rows[1];
  EXPECT_EQ(asym.group, "asymmetric");
  EXPECT_EQ(asym.nees.runs, 0u);  // n/a
  EXPECT_DOUBLE_EQ(asym.nis.fraction_within_factor_two, 0.5);
  EXPECT_DOUBLE_EQ(asym.nis.fraction_in_chi_square_band, 0.5);  // 1.001 is inside

  const ConsistencyRow& all = rows[2];
  EXPECT_EQ(all.group, "all");
  EXPECT_EQ(all.runs, 5u);
  EXPECT_DOUBLE_EQ(all.nis.fraction_within_factor_two, 3.0 / 5.0);
  EXPECT_DOUBLE_EQ(all.nis.ratio_median, 1.001);
  EXPECT_DOUBLE_EQ(all.nis.ratio_max, 2.5);
  EXPECT_EQ(rows[3].estimator, "imu+deflection");
  EXPECT_EQ(rows[4].group, "all");
  EXPECT_EQ(rows[4].runs, 1u);
}

TEST(Median, OddAndEvenCounts) {
  EXPECT_EQ(median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
  EXPECT_THROW(median({}), std::invalid_argument);
}

}  // namespace
}  // namespace ridesense::pipeline
