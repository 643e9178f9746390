// io::write_estimate_file / read_estimate_file (io/estimate_file.h): the file ekf-run writes and
// evaluate reads, on a small synthetic filter output (no filter run).
#include "io/estimate_file.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

#include "fileio/hdf5_file.h"
#include "hdf5_format_fixture.h"

namespace ridesense::io {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kSamples = 5;
constexpr std::size_t kUpdates = 2;

class EstimateFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    set_ = estimation::estimator_measurements(1);
    // State entry j at sample k is k + j / 100: every entry distinct, so a transposed or
    // shifted read shows.
    for (std::size_t k = 0; k < kSamples; ++k) {
      out_.time.push_back(1e-3 * static_cast<double>(k));
      reduced::StateVec x, p;
      for (int j = 0; j < reduced::kStateSize; ++j) {
        x[j] = static_cast<double>(k) + j / 100.0;
        p[j] = 1.0 + static_cast<double>(k) + j / 1000.0;
      }
      out_.state.push_back(x);
      out_.variance.push_back(p);
    }
    for (std::size_t k = 0; k < kUpdates; ++k) {
      out_.update_time.push_back(4e-3 * static_cast<double>(k + 1));
      out_.innovation.push_back(estimation::MeasVec::Constant(set_.size(), 0.5));
      out_.innovation_variance.push_back(estimation::MeasVec::Constant(set_.size(), 2.0));
      out_.nis.push_back(3.0);
    }
    provenance_.scenario_id = "bump_v5.0_h0.05_l1.00_both";
    provenance_.estimator = "imu";
    provenance_.reference_file = "data/reference/bump.h5";
    provenance_.reference_fingerprint = "abc123";
    provenance_.model_hash = "model";
    provenance_.tuning_hash = "tuning";
    provenance_.tuning_overrides = "zr_dummy_variance=0.0001";
    provenance_.noise.imu = 0.5;
    provenance_.noise.deflection = 2.0;
  }
  std::string path(const std::string& name) const { return scratch_.path(name); }

  testing::ScratchFolder scratch_{"ridesense_estimate_"};
  estimation::MeasurementSet set_;
  estimation::FilterOutput out_;
  EstimateProvenance provenance_;
};

TEST_F(EstimateFileTest, RoundTripKeepsProvenanceTimesAndStates) {
  const std::string file = path("run.h5");
  write_estimate_file(file, out_, set_, provenance_);
  const EstimateFile read = read_estimate_file(file);
  EXPECT_EQ(read.path, file);
  EXPECT_EQ(read.provenance.scenario_id, provenance_.scenario_id);
  EXPECT_EQ(read.provenance.estimator, provenance_.estimator);
  EXPECT_EQ(read.provenance.reference_file, provenance_.reference_file);
  EXPECT_EQ(read.provenance.reference_fingerprint, provenance_.reference_fingerprint);
  EXPECT_EQ(read.provenance.model_hash, provenance_.model_hash);
  EXPECT_EQ(read.provenance.tuning_hash, provenance_.tuning_hash);
  EXPECT_EQ(read.provenance.tuning_overrides, provenance_.tuning_overrides);
  EXPECT_EQ(read.provenance.noise.imu, 0.5);
  EXPECT_EQ(read.provenance.noise.deflection, 2.0);
  ASSERT_EQ(read.time.size(), kSamples);
  ASSERT_EQ(read.state.size(), kSamples);
  for (std::size_t k = 0; k < kSamples; ++k) {
    EXPECT_EQ(read.time[k], out_.time[k]);
    for (int j = 0; j < reduced::kStateSize; ++j) EXPECT_EQ(read.state[k][j], out_.state[k][j]);
  }
}

TEST_F(EstimateFileTest, FullFileHoldsVariancesAndInnovations) {
  const std::string file = path("full.h5");
  write_estimate_file(file, out_, set_, provenance_);
  const Hdf5Reader r(file);
  r.require_format(kEstimateFormat, kEstimateFormatVersion);
  EXPECT_EQ(r.string_attribute("/", "contents"), "full");
  const Table variance = r.read_table("/estimate/variance", reduced::kStateSize, kSamples);
  EXPECT_EQ(variance.at(2, 3), out_.variance[2][3]);
  EXPECT_EQ(variance.units[0], "(" + std::string(reduced::state_units()[0]) + ")^2");
  const Table innovation =
      r.read_table("/innovation/innovation", static_cast<std::size_t>(set_.size()), kUpdates);
  EXPECT_EQ(innovation.columns[0], set_.rows[0].name());
  EXPECT_EQ(innovation.at(1, 0), 0.5);
  EXPECT_EQ(r.read_table("/innovation/nis", 1, kUpdates).at(0, 0), 3.0);
  EXPECT_FALSE(r.has("/innovation/nees"));  // no truth given
}

TEST_F(EstimateFileTest, StatesOnlyFileHasNoVariancesButReadsTheSame) {
  const std::string file = path("states.h5");
  write_estimate_file(file, out_, set_, provenance_, /*states_only=*/true);
  {
    const Hdf5Reader r(file);
    EXPECT_EQ(r.string_attribute("/", "contents"), "states");
    EXPECT_FALSE(r.has("/estimate/variance"));
    EXPECT_FALSE(r.has("/innovation"));
  }
  EXPECT_EQ(read_estimate_file(file).state.back()[29], out_.state.back()[29]);
}

/// A smoothed run of out_: state entry j at sample k is -(k + j / 100), variance half the filter's.
estimation::SmootherOutput smoothed_of(const estimation::FilterOutput& out) {
  estimation::SmootherOutput s;
  for (std::size_t k = 0; k < out.state.size(); ++k) {
    s.state.push_back(-out.state[k]);
    s.variance.push_back(0.5 * out.variance[k]);
  }
  return s;
}

TEST_F(EstimateFileTest, AFileWithoutSmootherReadsAsNone) {
  const std::string file = path("plain.h5");
  write_estimate_file(file, out_, set_, provenance_);
  EXPECT_FALSE(Hdf5Reader(file).has_attribute("/", "smoother"));
  const EstimateFile read = read_estimate_file(file);
  EXPECT_EQ(read.smoother, "none");
  EXPECT_FALSE(read.has_smoothed);
  EXPECT_TRUE(read.smoothed.empty());
}

TEST_F(EstimateFileTest, SmoothedStatesAndVariancesRoundTrip) {
  const std::string file = path("smoothed.h5");
  const estimation::SmootherOutput smoothed = smoothed_of(out_);
  write_estimate_file(file, out_, set_, provenance_, false, &smoothed, "rts");
  {
    const Hdf5Reader r(file);
    EXPECT_EQ(r.string_attribute("/", "smoother"), "rts");
    const Table variance = r.read_table("/smoothed/variance", reduced::kStateSize, kSamples);
    EXPECT_EQ(variance.at(2, 3), smoothed.variance[2][3]);
    EXPECT_EQ(variance.columns[4], reduced::state_names()[4]);
    EXPECT_EQ(variance.units[0], "(" + std::string(reduced::state_units()[0]) + ")^2");
  }
  const EstimateFile read = read_estimate_file(file);
  EXPECT_EQ(read.smoother, "rts");
  ASSERT_TRUE(read.has_smoothed);
  ASSERT_EQ(read.smoothed.size(), kSamples);
  for (std::size_t k = 0; k < kSamples; ++k) {
    EXPECT_EQ(read.smoothed[k], smoothed.state[k]);
    EXPECT_EQ(read.state[k], out_.state[k]);  // the filter's, not the smoother's
  }
}

TEST_F(EstimateFileTest, StatesOnlyFileWithSmootherHasSmoothedStatesOnly) {
  const std::string file = path("smoothed_states.h5");
  estimation::SmootherOutput smoothed = smoothed_of(out_);
  smoothed.variance.clear();  // not needed without variances
  write_estimate_file(file, out_, set_, provenance_, true, &smoothed, "rts");
  {
    const Hdf5Reader r(file);
    EXPECT_TRUE(r.has("/smoothed/state"));
    EXPECT_FALSE(r.has("/smoothed/variance"));
  }
  EXPECT_EQ(read_estimate_file(file).smoothed.back(), smoothed.state.back());
}

TEST_F(EstimateFileTest, AStoppedOrShortSmootherIsNotWritten) {
  estimation::SmootherOutput smoothed = smoothed_of(out_);
  smoothed.state.pop_back();
  EXPECT_THROW(write_estimate_file(path("short_smoothed.h5"), out_, set_, provenance_, false, &smoothed, "rts"),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(path("short_smoothed.h5")));
  smoothed = smoothed_of(out_);
  smoothed.ok = false;
  smoothed.error = "prior not positive definite";
  EXPECT_THROW(write_estimate_file(path("stopped_smoothed.h5"), out_, set_, provenance_, false, &smoothed, "rts"),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(path("stopped_smoothed.h5")));
}

TEST_F(EstimateFileTest, StoppedFilterIsNotWritten) {
  out_.ok = false;
  out_.error = "covariance not positive definite";
  const std::string file = path("stopped.h5");
  try {
    write_estimate_file(file, out_, set_, provenance_);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("the filter stopped (covariance not positive definite)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(file));
}

TEST_F(EstimateFileTest, FewerStatesThanTimesIsAnError) {
  out_.state.pop_back();
  EXPECT_THROW(write_estimate_file(path("short.h5"), out_, set_, provenance_),
               std::invalid_argument);
  EXPECT_FALSE(fs::exists(path("short.h5")));
}

TEST_F(EstimateFileTest, CallerSyncedFileIsTheSameFileByteForByte) {
  // A longer run than the fixture's, so that the state tables are chunked and compressed.
  for (std::size_t k = kSamples; k < 2000; ++k) {
    out_.time.push_back(1e-3 * static_cast<double>(k));
    reduced::StateVec x = out_.state.back(), p = out_.variance.back();
    for (int j = 0; j < reduced::kStateSize; ++j) {
      x[j] += 1e-4 * std::sin(1e-2 * static_cast<double>(k * (j + 1)));
      p[j] *= 0.999;
    }
    out_.state.push_back(x);
    out_.variance.push_back(p);
  }
  const std::string each = path("each.h5"), batch = path("batch/run.h5");
  write_estimate_file(each, out_, set_, provenance_);
  write_estimate_file(batch, out_, set_, provenance_, false, nullptr, "rts", EstimateFileSync::kCallerSyncs);
  sync_committed_files({batch});
  const auto bytes = [](const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(bytes(each), bytes(batch));
  // Compressed: smaller than the raw float64 of its two 30-column tables alone.
  EXPECT_LT(fs::file_size(each), 2 * out_.time.size() * reduced::kStateSize * sizeof(double));
  const EstimateFile read = read_estimate_file(batch);
  ASSERT_EQ(read.state.size(), out_.state.size());
  for (std::size_t k = 0; k < out_.state.size(); ++k)
    for (int j = 0; j < reduced::kStateSize; ++j)
      ASSERT_EQ(std::memcmp(&read.state[k][j], &out_.state[k][j], sizeof(double)), 0) << k << ", " << j;
}

TEST_F(EstimateFileTest, AFileOfAnotherFormatNamesBothFormats) {
  testing::expect_another_format_refused(path("other.h5"), kEstimateFormat,
                                         [](const std::string& file) { (void)read_estimate_file(file); });
}

}  // namespace
}  // namespace ridesense::io
