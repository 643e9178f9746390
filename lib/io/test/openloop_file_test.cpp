// io::write_openloop_file / read_openloop_file (io/openloop_file.h): the trajectory file of
// `fitmodel openloop` that `evaluate report` reads for Table 6.
#include "io/openloop_file.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "fileio/hdf5_file.h"
#include "hdf5_format_fixture.h"
#include "reduced/ride_state.h"

namespace ridesense::io {
namespace {

using reduced::StateIndex;

constexpr std::size_t kSamples = 4;

class OpenLoopFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // Entry j at sample k is 10 k + j / 10: distinct everywhere.
    for (std::size_t k = 0; k < kSamples; ++k) {
      trajectory_.time.push_back(1e-3 * static_cast<double>(k));
      reduced::StateVec x;
      for (int j = 0; j < reduced::kStateSize; ++j) x[j] = 10.0 * static_cast<double>(k) + j / 10.0;
      trajectory_.state.push_back(x);
    }
  }
  std::string path(const std::string& name) const { return scratch_.path(name); }

  testing::ScratchFolder scratch_{"ridesense_openloop_"};
  reduced::OpenLoopTrajectory trajectory_;
};

TEST_F(OpenLoopFileTest, RoundTripGivesTheSignalsOfTable6) {
  const std::string file = path("run.h5");
  write_openloop_file(file, "flat_v10.0", trajectory_);
  const OpenLoopFile read = read_openloop_file(file);
  EXPECT_EQ(read.scenario_id, "flat_v10.0");
  ASSERT_EQ(read.time.size(), kSamples);
  for (std::size_t k = 0; k < kSamples; ++k) {
    const reduced::StateVec& x = trajectory_.state[k];
    EXPECT_EQ(read.time[k], trajectory_.time[k]);
    EXPECT_EQ(read.z_cg[k], x[StateIndex::kZ + StateIndex::kZcg]);
    EXPECT_EQ(read.roll[k], x[StateIndex::kZ + StateIndex::kRoll]);
    EXPECT_EQ(read.pitch[k], x[StateIndex::kZ + StateIndex::kPitch]);
    for (int i = 0; i < 4; ++i) {
      EXPECT_EQ(read.strut_length[i][k], x[StateIndex::kDl + i]);
      // The loaded radius is the wheel height above the road input: z_i - z_r,i.
      EXPECT_EQ(read.loaded_radius[i][k],
                x[StateIndex::kZ + StateIndex::kWheel + i] - x[StateIndex::kZr + i]);
    }
  }
}

TEST_F(OpenLoopFileTest, LayoutNamesColumnsAndUnits) {
  const std::string file = path("layout.h5");
  write_openloop_file(file, "flat_v10.0", trajectory_);
  const Hdf5Reader r(file);
  r.require_format(kOpenLoopFormat, kOpenLoopFormatVersion);
  const Table z = r.read_table("/openloop/z", 7, kSamples);
  EXPECT_EQ(z.columns, (std::vector<std::string>{"z_CG", "phi", "theta", "z_FL", "z_FR", "z_RL",
                                                 "z_RR"}));
  EXPECT_EQ(z.units[1], "rad");
  EXPECT_EQ(r.read_table("/openloop/loaded_radius", 4, kSamples).columns[3], "rl_RR");
  EXPECT_EQ(r.read_table("/openloop/time", 1, kSamples).units[0], "s");
}

TEST_F(OpenLoopFileTest, AFileWithoutTheTrajectoryTablesNamesTheMissingOne) {
  const std::string file = path("partial.h5");
  {
    Hdf5Writer w(file);
    w.set_format(kOpenLoopFormat, kOpenLoopFormatVersion);
    w.set_attribute("/", "scenario_id", "flat_v10.0");
    w.write_table("/openloop/time", 1, 1, trajectory_.time.data(), {"t"}, {"s"});
    w.commit();
  }
  const Hdf5Error e = testing::hdf5_error_of([&] { (void)read_openloop_file(file); });
  EXPECT_EQ(e.object(), "/openloop/z");
  EXPECT_EQ(e.problem(), "no such dataset");
}

TEST_F(OpenLoopFileTest, AFileOfAnotherFormatNamesBothFormats) {
  testing::expect_another_format_refused(path("other.h5"), kOpenLoopFormat,
                                         [](const std::string& file) { (void)read_openloop_file(file); });
}

}  // namespace
}  // namespace ridesense::io
