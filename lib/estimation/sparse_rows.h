// The non-zeros of a small dense matrix, row by row: the compressed-row list that the EKF's
// covariance time update (ekf.h, TimeUpdateFactors) and its measurement update (kalman_update.h,
// the rows of H) iterate over instead of the dense matrix. Fixed storage, nothing allocated.
#pragma once

#include <array>

#include <Eigen/Core>

namespace ridesense::estimation {

/// Up to MaxRows rows of Cols columns. Row r holds col/value[begin[r] .. begin[r + 1]), columns
/// increasing. The values are those of the matrix (any unit; the lists only copy them).
template <int MaxRows, int Cols>
struct SparseRows {
  int rows = 0;                           ///< rows of the matrix last assigned (<= MaxRows)
  std::array<int, MaxRows + 1> begin{};
  std::array<int, MaxRows * Cols> col;
  std::array<double, MaxRows * Cols> value;

  /// Takes the non-zeros of m: Cols columns, at most MaxRows rows (fixed or dynamic).
  template <class Derived>
  void assign(const Eigen::MatrixBase<Derived>& m) {
    static_assert(Derived::ColsAtCompileTime == Cols, "SparseRows: column count mismatch");
    static_assert(Derived::RowsAtCompileTime == Eigen::Dynamic || Derived::RowsAtCompileTime <= MaxRows,
                  "SparseRows: more rows than MaxRows");
    static_assert(Derived::MaxRowsAtCompileTime != Eigen::Dynamic && Derived::MaxRowsAtCompileTime <= MaxRows,
                  "SparseRows: the matrix may have more rows than MaxRows");
    rows = static_cast<int>(m.rows());
    int n = 0;
    for (int r = 0; r < rows; ++r) {
      begin[r] = n;
      for (int c = 0; c < Cols; ++c) {  // written always, kept if non-zero (no branch)
        col[n] = c;
        value[n] = m(r, c);
        n += m(r, c) != 0.0;
      }
    }
    begin[rows] = n;
  }

  int nonzeros() const { return begin[rows]; }

  /// Row r of the matrix times the vector v (Cols entries, indexable by v[c]).
  template <class V>
  double dot(int r, const V& v) const {
    double sum = 0.0;
    for (int e = begin[r]; e < begin[r + 1]; ++e) sum += value[e] * v[col[e]];
    return sum;
  }
};

}  // namespace ridesense::estimation
