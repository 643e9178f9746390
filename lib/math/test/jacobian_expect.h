// GoogleTest glue for math::check_jacobian (lib/math/jacobian_check.h), for the tests of every
// layer; the library itself knows nothing of gtest.
//
//   const math::JacobianCheckResult check = math::check_jacobian(f, x, analytic, options);
//   math::record_jacobian_error(check);
//   EXPECT_TRUE(math::jacobian_matches(check)) << "corner " << i;
#pragma once

#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "math/jacobian_check.h"

namespace ridesense::math {

/// Success when the check passed; otherwise a failure whose message is check.describe() (the
/// worst entry: row, column, analytic, numeric, relative error, tolerance, step).
inline ::testing::AssertionResult jacobian_matches(const JacobianCheckResult& check) {
  if (check.ok()) return ::testing::AssertionSuccess() << check.describe();
  return ::testing::AssertionFailure() << check.describe();
}

/// Records check.worst.error as the property `key` of the running test (gtest's XML output),
/// in scientific notation with 3 digits (std::to_string would print 1e-9 as 0.000000).
inline void record_jacobian_error(const JacobianCheckResult& check,
                                  const std::string& key = "max_relative_error") {
  std::ostringstream text;
  text.precision(3);
  text << check.worst.error;
  ::testing::Test::RecordProperty(key, text.str());
}

}  // namespace ridesense::math
