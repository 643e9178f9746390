#include "math/random.h"

#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

namespace ridesense::math {
namespace {

TEST(StableHash, KnownFnv1aValues) {
  // Reference values of 64-bit FNV-1a.
  EXPECT_EQ(stable_hash(""), 0xcbf29ce484222325ull);
  EXPECT_EQ(stable_hash("a"), 0xaf63dc4c8601ec8cull);
  EXPECT_EQ(stable_hash("foobar"), 0x85944171f73967e8ull);
}

TEST(DeriveSeed, DependsOnBothInputs) {
  EXPECT_NE(derive_seed(1, "bump_v5.0_h0.05_l1.00_both"), derive_seed(2, "bump_v5.0_h0.05_l1.00_both"));
  EXPECT_NE(derive_seed(1, "bump_v5.0_h0.05_l1.00_both"), derive_seed(1, "bump_v5.0_h0.05_l1.00_left"));
  EXPECT_EQ(derive_seed(7, "x"), derive_seed(7, "x"));
}

// Golden values pin the whole chain (engine bits -> uniform -> Box-Muller): a change of any
// link, or a standard library whose mt19937_64 differed, fails here.
TEST(NormalStream, GoldenValues) {
  NormalStream stream(42);
  const double expected[4] = {-0.48121769980184498, -0.57453687389830577, 0.49458385623521328,
                              0.57012155220737415};
  for (double e : expected) EXPECT_DOUBLE_EQ(stream.normal(), e);
}

TEST(NormalStream, EngineIsTheStandardOne) {
  // [rand.predef]: the 10000th output of a default-constructed mt19937_64.
  std::mt19937_64 engine;
  engine.discard(9999);
  EXPECT_EQ(engine(), 9981545732273789042ull);
}

TEST(NormalStream, MomentsOfManyDraws) {
  NormalStream stream(123);
  const int n = 200000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double x = stream.normal();
    sum += x;
    sum2 += x * x;
  }
  const double mean = sum / n;
  const double var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(n));  // 5 sigma
  EXPECT_NEAR(var, 1.0, 5.0 * std::sqrt(2.0 / n));
}

TEST(NormalStream, UniformIsInsideOpenInterval) {
  NormalStream stream(9);
  for (int i = 0; i < 10000; ++i) {
    const double u = stream.uniform();
    ASSERT_GT(u, 0.0);
    ASSERT_LT(u, 1.0);
  }
}

}  // namespace
}  // namespace ridesense::math
