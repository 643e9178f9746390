// LU factorisation with partial pivoting for small fixed-size systems (the 18x18 position,
// velocity and acceleration problems of each suspension corner). Eigen's PartialPivLU routes
// sizes like 18 through its blocked GEMM and triangular kernels, whose packing overhead costs
// more than the arithmetic at this size; plain loops over a compile-time N are several times
// faster. Numerically the same algorithm (row pivoting on the largest magnitude).
// Sparse matrices (the corners' Phi_x has 108 non-zeros of 324): the elimination skips the rows
// whose multiplier is zero, and the substitutions run over the non-zero entries of L and U only,
// found once per factorisation. A skipped update would subtract an exact zero (0 * a finite
// value), so the results are the same bits as the dense loops' for finite inputs (up to the sign
// of an exact zero).
#pragma once

#include <array>
#include <cmath>

#include <Eigen/Core>

namespace ridesense::math {

template <int N>
class SmallLu {
  static_assert(N > 0 && N <= 255, "the non-zero lists store column indices as unsigned char");
 public:
  using Matrix = Eigen::Matrix<double, N, N, Eigen::RowMajor>;

  /// Factorises a (any storage order). Returns false if a pivot is exactly zero or not finite.
  template <typename Derived>
  bool compute(const Eigen::MatrixBase<Derived>& a) {
    lu_ = a;
    for (int i = 0; i < N; ++i) perm_[i] = i;
    for (int k = 0; k < N; ++k) {
      int pivot = k;
      double best = std::abs(lu_(k, k));
      for (int i = k + 1; i < N; ++i) {
        const double v = std::abs(lu_(i, k));
        if (v > best) {
          best = v;
          pivot = i;
        }
      }
      if (!(best > 0.0) || !std::isfinite(best)) return valid_ = false;
      if (pivot != k) {
        lu_.row(k).swap(lu_.row(pivot));
        std::swap(perm_[k], perm_[pivot]);
      }
      const double inv = 1.0 / lu_(k, k);
      for (int i = k + 1; i < N; ++i) {
        if (lu_(i, k) == 0.0) continue;  // multiplier zero: the row is unchanged
        const double f = lu_(i, k) * inv;
        lu_(i, k) = f;
        for (int j = k + 1; j < N; ++j) lu_(i, j) -= f * lu_(k, j);
      }
    }
    for (int i = 0; i < N; ++i) {
      int n = 0;
      for (int j = 0; j < i; ++j)
        if (lu_(i, j) != 0.0) lower_[i][n++] = static_cast<unsigned char>(j);
      lower_count_[i] = static_cast<unsigned char>(n);
      n = 0;
      for (int j = i + 1; j < N; ++j)
        if (lu_(i, j) != 0.0) upper_[i][n++] = static_cast<unsigned char>(j);
      upper_count_[i] = static_cast<unsigned char>(n);
    }
    return valid_ = true;
  }

  bool valid() const { return valid_; }

  /// Solves A X = B for X (B: N rows, any number of columns).
  template <typename Derived>
  Eigen::Matrix<double, N, Derived::ColsAtCompileTime> solve(const Eigen::MatrixBase<Derived>& b) const {
    constexpr int C = Derived::ColsAtCompileTime;
    Eigen::Matrix<double, N, C> x(N, b.cols());
    for (int i = 0; i < N; ++i) x.row(i) = b.row(perm_[i]);
    // Row updates across all columns at once: each entry sees the same operations in the same
    // order as a column-by-column substitution (so the same bits), but the columns' dependency
    // chains interleave instead of running one after the other.
    // Only the non-zero entries of L and U, in the dense loops' order (j ascending).
    for (int i = 1; i < N; ++i)
      for (int n = 0; n < lower_count_[i]; ++n) {
        const int j = lower_[i][n];
        x.row(i) -= lu_(i, j) * x.row(j);
      }
    for (int i = N - 1; i >= 0; --i) {
      for (int n = 0; n < upper_count_[i]; ++n) {
        const int j = upper_[i][n];
        x.row(i) -= lu_(i, j) * x.row(j);
      }
      x.row(i) /= lu_(i, i);
    }
    return x;
  }

 private:
  Matrix lu_;
  std::array<int, N> perm_{};
  // Column indices of the non-zeros of row i of L (j < i) and of U (j > i), ascending.
  std::array<std::array<unsigned char, N>, N> lower_{}, upper_{};
  std::array<unsigned char, N> lower_count_{}, upper_count_{};
  bool valid_ = false;
};

}  // namespace ridesense::math
