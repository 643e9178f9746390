#include "math/small_lu.h"

#include <cstring>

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

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// The dense loops SmallLu ran before it skipped zeros: row pivoting, every row updated, every
// entry of L and U used in the substitutions.
template <int N, int C>
Eigen::Matrix<double, N, C> dense_lu_solve(Eigen::Matrix<double, N, N, Eigen::RowMajor> lu,
                                           const Eigen::Matrix<double, N, C>& b) {
  std::array<int, N> perm{};
  for (int i = 0; i < N; ++i) perm[i] = i;
  for (int k = 0; k < N; ++k) {
    int pivot = k;
    for (int i = k + 1; i < N; ++i)
      if (std::abs(lu(i, k)) > std::abs(lu(pivot, k))) pivot = i;
    lu.row(k).swap(lu.row(pivot));
    std::swap(perm[k], perm[pivot]);
    for (int i = k + 1; i < N; ++i) {
      const double f = lu(i, k) * (1.0 / lu(k, k));
      lu(i, k) = f;
      for (int j = k + 1; j < N; ++j) lu(i, j) -= f * lu(k, j);
    }
  }
  Eigen::Matrix<double, N, C> x;
  for (int i = 0; i < N; ++i) x.row(i) = b.row(perm[i]);
  for (int i = 1; i < N; ++i)
    for (int j = 0; j < i; ++j) x.row(i) -= lu(i, j) * x.row(j);
  for (int i = N - 1; i >= 0; --i) {
    for (int j = i + 1; j < N; ++j) x.row(i) -= lu(i, j) * x.row(j);
    x.row(i) /= lu(i, i);
  }
  return x;
}

// A sparse 18x18 system (about a third non-zero, as the corners' Phi_x) that needs pivoting:
// skipping the zero multipliers and the zero entries of L and U gives the dense loops' bits.
TEST(SmallLu, SkippingZerosGivesTheDenseLoopsBits) {
  for (int seed = 0; seed < 20; ++seed) {
    Eigen::Matrix<double, 18, 18> a = Eigen::Matrix<double, 18, 18>::Zero();
    for (int i = 0; i < 18; ++i) {
      a(i, (i + 5) % 18) = 1.0 + 0.1 * seed;  // a non-zero in every row and column
      for (int j = 0; j < 18; ++j)
        if ((i * 7 + j * 11 + seed) % 3 == 0) a(i, j) = std::sin(1.3 * i + 0.7 * j + seed);
    }
    Eigen::Matrix<double, 18, 7> b;
    for (int i = 0; i < 18; ++i)
      for (int j = 0; j < 7; ++j) b(i, j) = std::cos(0.5 * i - j + seed);
    SmallLu<18> lu;
    ASSERT_TRUE(lu.compute(a)) << "seed " << seed;
    const Eigen::Matrix<double, 18, 7> x = lu.solve(b);
    const Eigen::Matrix<double, 18, 7> ref = dense_lu_solve<18, 7>(a, b);
    EXPECT_LT((a * x - b).cwiseAbs().maxCoeff(), 1e-8 * (1.0 + x.cwiseAbs().maxCoeff()));
    const Eigen::Matrix<double, 18, 1> one = lu.solve(b.col(2));
    for (int i = 0; i < 18; ++i) {
      for (int j = 0; j < 7; ++j) EXPECT_TRUE(same_bits(x(i, j), ref(i, j))) << seed << " " << i << " " << j;
      EXPECT_TRUE(same_bits(one[i], ref(i, 2))) << seed << " " << i;
    }
  }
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
