// TuneOptions::validate(): one line naming the tuneq flag and the value, no tool prefix.
#include "pipeline/tuneq.h"

#include <limits>
#include <utility>

#include <gtest/gtest.h>

namespace ridesense::pipeline {
namespace {

TEST(TuneOptionsTest, DefaultsAreValid) { EXPECT_EQ(TuneOptions{}.validate(), ""); }

TEST(TuneOptionsTest, EachBadValueIsNamedByItsFlagWithTheValue) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const std::pair<void (*)(TuneOptions&), const char*> cases[] = {
      {[](TuneOptions& o) { o.zcg_dummy_variance = 0; }, "--zcg-variance: must be a finite number > 0 (got 0)"},
      {[](TuneOptions& o) { o.zr_dummy_variance = -1; }, "--zr-variance: must be a finite number > 0 (got -1)"},
      {[](TuneOptions& o) { o.initial_variance_position = kNan; }, "--p0-position: must be a finite number > 0 (got nan)"},
      {[](TuneOptions& o) { o.initial_variance_rate = kInf; }, "--p0-rate: must be a finite number > 0 (got inf)"},
      {[](TuneOptions& o) { o.search_iterations = 0; }, "--iterations: must be >= 1 (got 0)"},
      {[](TuneOptions& o) { o.scale_iterations = 0; }, "--scale-iterations: must be >= 1 (got 0)"},
      {[](TuneOptions& o) { o.search_decades = -1; }, "--decades: must be a finite number > 0 (got -1)"},
      {[](TuneOptions& o) { o.jobs = 0; }, "--jobs: must be >= 1 (got 0)"},
  };
  for (const auto& [spoil, message] : cases) {
    TuneOptions o;
    spoil(o);
    EXPECT_EQ(o.validate(), message);
  }
}

}  // namespace
}  // namespace ridesense::pipeline
