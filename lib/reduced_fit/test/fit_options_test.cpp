// FitOptions::validate(): one line naming the fitmodel flag and the value, no tool prefix.
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "io/config_loader.h"
#include "multibody/vehicle_model.h"
#include "reduced_fit/fit.h"

namespace ridesense::reduced {
namespace {

TEST(FitOptionsTest, DefaultsAreValid) { EXPECT_EQ(FitOptions{}.validate(), ""); }

TEST(FitOptionsTest, EachBadValueIsNamedByItsFlagWithTheValue) {
  constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const std::pair<void (*)(FitOptions&), const char*> cases[] = {
      {[](FitOptions& o) { o.travel_points = 1; }, "--travel-points: must be >= 5 (got 1)"},
      // --travel-min 0.1 --travel-max -0.1: the first flag is named.
      {[](FitOptions& o) { o.travel_min = 0.1, o.travel_max = -0.1; }, "--travel-min: must be a finite number < 0 (got 0.1)"},
      {[](FitOptions& o) { o.travel_max = -0.1; }, "--travel-max: must be a finite number > 0 (got -0.1)"},
      {[](FitOptions& o) { o.travel_max = kInf; }, "--travel-max: must be a finite number > 0 (got inf)"},
      {[](FitOptions& o) { o.constraint_heave = 0; }, "--constraint-heave: must be a finite number > 0 (got 0)"},
      {[](FitOptions& o) { o.constraint_wheel = kNan; }, "--constraint-wheel: must be a finite number > 0 (got nan)"},
      {[](FitOptions& o) { o.constraint_samples = 10; }, "--constraint-samples: must be >= 100 (got 10)"},
  };
  for (const auto& [spoil, message] : cases) {
    FitOptions o;
    spoil(o);
    EXPECT_EQ(o.validate(), message);
  }
}

TEST(FitOptionsTest, FitReducedModelThrowsTheReasonWithoutAToolPrefix) {
  const auto vehicle = io::load_vehicle(std::string(RIDESENSE_SOURCE_DIR) + "/configs/vehicle.yaml");
  const multibody::VehicleModel model(vehicle.parameters);
  FitOptions o;
  o.constraint_samples = 10;
  try {
    fit_reduced_model(model, o);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), o.validate());
  }
}

}  // namespace
}  // namespace ridesense::reduced
