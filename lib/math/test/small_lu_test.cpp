#include "math/small_lu.h"

#include <Eigen/LU>
#include <gtest/gtest.h>

namespace ridesense::math {
namespace {

TEST(SmallLu, SolvesLikeEigenOnARandomWellConditionedSystem) {
  Eigen::Matrix<double, 18, 18> a;
  for (int i = 0; i < 18; ++i)
    for (int j = 0; j < 18; ++j) a(i, j) = std::sin(1.7 * i + 0.3 * j * j) + (i == j ? 3.0 : 0.0);
  Eigen::Matrix<double, 18, 7> b;
  for (int i = 0; i < 18; ++i)
    for (int j = 0; j < 7; ++j) b(i, j) = std::cos(0.5 * i - j);
  SmallLu<18> lu;
  ASSERT_TRUE(lu.compute(a));
  const Eigen::Matrix<double, 18, 7> x = lu.solve(b);
  EXPECT_LT((a * x - b).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::Matrix<double, 18, 7> ref = a.partialPivLu().solve(b);
  EXPECT_LT((x - ref).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(SmallLu, PivotsWhenTheLeadingEntryIsZero) {
  Eigen::Matrix3d a;
  a << 0, 1, 2, 1, 0, 3, 4, -3, 8;
  SmallLu<3> lu;
  ASSERT_TRUE(lu.compute(a));
  const Eigen::Vector3d x = lu.solve(Eigen::Vector3d(1, 2, 3));
  EXPECT_LT((a * x - Eigen::Vector3d(1, 2, 3)).norm(), 1e-14);
}

TEST(SmallLu, ReportsASingularMatrix) {
  Eigen::Matrix3d a;
  a << 1, 2, 3, 2, 4, 6, 0, 0, 1;  // rows 0 and 1 dependent
  SmallLu<3> lu;
  EXPECT_FALSE(lu.compute(a));
  EXPECT_FALSE(lu.valid());
}

}  // namespace
}  // namespace ridesense::math
