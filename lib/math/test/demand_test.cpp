#include "math/demand.h"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace ridesense {
namespace {

/// A function with a precondition, as the library's are written.
int checked_row(int row, int rows) {
  RIDESENSE_DEMAND(row >= 0 && row < rows, "row " + std::to_string(row) + " of " + std::to_string(rows));
  return row;
}

TEST(Demand, PassesWhenTheConditionHolds) {
  EXPECT_EQ(checked_row(2, 3), 2);
  EXPECT_NO_THROW(RIDESENSE_DEMAND(true, "never shown"));
}

TEST(Demand, ThrowsInternalErrorWithFileLineConditionAndMessage) {
  const int line = __LINE__ + 2;
  try {
    RIDESENSE_DEMAND(1 + 1 == 3, "arithmetic is broken");
    FAIL() << "RIDESENSE_DEMAND did not throw";
  } catch (const InternalError& e) {
    EXPECT_EQ(std::string(e.what()), "lib/math/test/demand_test.cpp:" + std::to_string(line) +
                                         ": RIDESENSE_DEMAND(1 + 1 == 3) failed: arithmetic is broken");
  }
}

TEST(Demand, IsALogicErrorNotABadInput) {
  // The apps map std::invalid_argument to exit 2 (bad input); an InternalError must not be one.
  EXPECT_THROW(checked_row(3, 3), InternalError);
  EXPECT_THROW(checked_row(-1, 3), std::logic_error);
  try {
    checked_row(5, 3);
  } catch (const std::exception& e) {
    EXPECT_EQ(dynamic_cast<const std::invalid_argument*>(&e), nullptr);
    EXPECT_NE(std::string(e.what()).find("row 5 of 3"), std::string::npos) << e.what();
  }
}

TEST(Demand, StaysOnInRelease) {
  // Compiled like the library: with -DNDEBUG in a Release build, where assert() is gone.
  EXPECT_THROW(RIDESENSE_DEMAND(false, "on in every build"), InternalError);
}

TEST(Demand, EvaluatesTheMessageOnlyOnFailure) {
  int built = 0;
  auto message = [&built] {
    ++built;
    return std::string("built");
  };
  RIDESENSE_DEMAND(true, message());
  EXPECT_EQ(built, 0);
  EXPECT_THROW(RIDESENSE_DEMAND(false, message()), InternalError);
  EXPECT_EQ(built, 1);
}

TEST(Demand, EvaluatesTheConditionOnce) {
  int evaluated = 0;
  RIDESENSE_DEMAND(++evaluated == 1, "once");
  EXPECT_EQ(evaluated, 1);
}

}  // namespace
}  // namespace ridesense
