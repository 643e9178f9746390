// The measurement update of a Kalman filter (paper eqs. 50-52), for any state dimension N and up
// to 20 measurement rows m. R is diagonal, so two evaluations give the same x+ and P+ (to
// round-off; covariance_update_test):
//
// Sequential (the default, KalmanUpdate::Method::kSequential): the rows one at a time, each a
// scalar update on the prior linearisation (H and h(x-) of the prior; the innovation of row k is
// corrected by what rows 1..k-1 moved x):
//   nu_k = y_k - h_k - H_k (x_{k-1} - x-),  u = P_{k-1} H_k^T,  s = H_k u + r_k,
//   x_k = x_{k-1} + u nu_k / s,  P_k = P_{k-1} - u u^T / s                 (eqs. 50-52, m = 1)
// For a scalar row with the optimal gain u / s, the Joseph form (eq. 52) and P - u u^T / s are
// the same matrix; only P's lower triangle is updated (then mirrored: P+ exactly symmetric), and
// u reads P's lower triangle only. No S inverse: about m (N^2/2 + N nnz_k) multiply-adds
// (6-9k for m = 13-17) against the joint form's 31-40k. The reported innovation and its
// variance are the joint ones (y - h(x-) and diag(H P- H^T) + r, the latter from the stored u's:
// H_k P- H_k^T = H_k P_{k-1} H_k^T + sum_{i<k} (H_k u_i)^2 / s_i), and NIS = sum nu_k^2 / s_k,
// which equals nu^T S^-1 nu (the sequential s_k are the pivots of S's LDL^T factorisation).
//
// Joint (Method::kJoint): gain through the Cholesky factor of S, Joseph-form covariance.
//   U = P H^T (N x m),  S = H P H^T + R = H U + R (m x m),  S = L L^T      (L lower, Cholesky)
//   K = U S^-1 = (U L^-T) L^-1                                              (eq. 50)
//   x+ = x + K nu,  nu = y - h(x)                                           (eq. 51)
//   P+ = (I - K H) P (I - K H)^T + K R K^T                                  (eq. 52, Joseph form)
//      = P - K U^T - (U - K S) K^T                                          (the same for any K)
//
// How it is evaluated (P symmetric on entry; N = 30 states, m = 13 or 17 rows in the estimator):
// - U and S from the non-zeros of H only (measurement rows touch few states: 80-84 of the
//   390-510 entries); S from its lower triangle, mirrored, so S is exactly symmetric.
// - K by two triangular solves with L, column by column (columns of N entries).
// - P+ (joseph_update) from its lower triangle only: P+ = P - [K, E] [U, K]^T, E = U - K S, an
//   N x 2m by 2m x N product of which only the entries on and below the diagonal are formed
//   (register-blocked, minus_product_columns), then mirrored: P+ is exactly symmetric. No use
//   is made of K being the optimal gain, so this is the Joseph form for whatever K the state
//   update used (covariance_update_test checks it for an arbitrary K).
// - The check that P+ is positive definite is a Cholesky factorisation of a copy.
// About 31k (m = 13) to 40k (m = 17) multiply-adds; the plain dense formulas in
// covariance_update_test are the reference (1e-12 relative).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>

#include <Eigen/Core>

#include "estimation/sparse_rows.h"
#include "math/demand.h"

namespace ridesense::estimation {

namespace kalman_detail {

/// True if every entry of m is finite (x * 0 is 0 for a finite x, NaN for an infinite or NaN
/// one, so the sum is 0 exactly when all are finite); vectorised, unlike Eigen's allFinite().
template <class Derived>
bool all_finite(const Eigen::MatrixBase<Derived>& m) {
  return (m.array() * 0.0).sum() == 0.0;
}

/// The register-blocked kernel of every product below, for column-major matrices (unit row
/// stride): for the J (1 or 2) columns j0 .. j0 + J - 1 of P and its rows i0 .. n - 1,
///   P(i, j) -= sum_{k < w} A(i, k) B(j, k),   A(i, k) = a[i + k lda],  B(j, k) = b[j bj + k bk].
/// R rows of P at a time are accumulated in registers over k (R = 6: 3 SSE2 packets per column),
/// then 2, then 1 for what is left.
template <int J>
void minus_product_columns(double* p, int ldp, int i0, int n, int j0, const double* a, int lda,
                           const double* b, int bj, int bk, int w) {
  auto tile = [&](auto rows, int i) {
    constexpr int R = decltype(rows)::value;
    using Chunk = Eigen::Matrix<double, R, 1>;
    Chunk acc[J];
    for (int c = 0; c < J; ++c) acc[c].setZero();
    for (int k = 0; k < w; ++k) {
      const Eigen::Map<const Chunk> ak(a + i + k * lda);
      for (int c = 0; c < J; ++c) acc[c] += b[(j0 + c) * bj + k * bk] * ak;
    }
    for (int c = 0; c < J; ++c) Eigen::Map<Chunk>(p + i + (j0 + c) * ldp) -= acc[c];
  };
  int i = i0;
  for (; i + 6 <= n; i += 6) tile(std::integral_constant<int, 6>{}, i);
  for (; i + 2 <= n; i += 2) tile(std::integral_constant<int, 2>{}, i);
  if (i < n) tile(std::integral_constant<int, 1>{}, i);
}

/// In-place Cholesky factor L (lower, A = L L^T) of the leading n x n block of the column-major
/// matrix a (leading dimension lda); its strict upper triangle is overwritten with scratch
/// values. Returns false if a pivot is not > 0 (not positive definite, or not finite).
/// Left-looking, two columns at a time.
inline bool cholesky_lower_in_place(double* a, int lda, int n) {
  auto finish = [&](int j) {  // pivot and scaling of column j, all earlier columns applied
    const double d = a[j + j * lda];
    if (!(d > 0.0)) return false;
    const double l = std::sqrt(d), inv = 1.0 / l;
    a[j + j * lda] = l;
    for (int i = j + 1; i < n; ++i) a[i + j * lda] *= inv;
    return true;
  };
  int j = 0;
  for (; j + 2 <= n; j += 2) {
    minus_product_columns<2>(a, lda, j, n, j, a, lda, a, 1, lda, j);
    if (!finish(j)) return false;
    const double g = a[j + 1 + j * lda];
    for (int i = j + 1; i < n; ++i) a[i + (j + 1) * lda] -= a[i + j * lda] * g;
    if (!finish(j + 1)) return false;
  }
  if (j < n) {
    minus_product_columns<1>(a, lda, j, n, j, a, lda, a, 1, lda, j);
    if (!finish(j)) return false;
  }
  return true;
}

template <class Matrix>
bool cholesky_lower_in_place(Matrix& a, int n) {
  return cholesky_lower_in_place(a.data(), static_cast<int>(a.outerStride()), n);
}

/// P(i0.., j) -= sum_k A(i0.., k) B(j, k) for every column j of P in [0, cols), rows i0 = j if
/// `lower` (the lower triangle) else 0, two columns at a time (see minus_product_columns).
inline void minus_product(double* p, int ldp, int rows, int cols, bool lower, const double* a,
                          int lda, const double* b, int bj, int bk, int w) {
  int j = 0;
  for (; j + 2 <= cols; j += 2)
    minus_product_columns<2>(p, ldp, lower ? j : 0, rows, j, a, lda, b, bj, bk, w);
  if (j < cols) minus_product_columns<1>(p, ldp, lower ? j : 0, rows, j, a, lda, b, bj, bk, w);
}

/// Copies the strict lower triangle of the n x n matrix a onto its strict upper triangle.
template <class Matrix>
void mirror_lower(Matrix& a, int n) {
  for (int j = 1; j < n; ++j)
    for (int i = 0; i < j; ++i) a(i, j) = a(j, i);
}

/// The Joseph form (eq. 52) for any gain K (N x m): with U = P H^T and S = H P H^T + R,
///   (I - K H) P (I - K H)^T + K R K^T = P - K U^T - (U - K S) K^T = P - [K, E] [U, K]^T,
/// E = U - K S. ke and uk are N x 2m: K in the first m columns of ke, U in the first m of uk;
/// their last m columns are overwritten (E and K). Only P's lower triangle is formed, then
/// mirrored: P is exactly symmetric. S symmetric (m x m).
template <int N, class WideMat, class SMat>
void joseph_update(Eigen::Matrix<double, N, N>* p, WideMat* ke, WideMat* uk, const SMat& s) {
  static_assert(WideMat::RowsAtCompileTime == N, "ke, uk: N rows");
  const int m = static_cast<int>(s.rows());
  uk->rightCols(m) = ke->leftCols(m);
  ke->rightCols(m) = uk->leftCols(m);
  minus_product(ke->data() + m * N, N, N, m, false, ke->data(), N, s.data(),
                static_cast<int>(s.outerStride()), 1, m);  // E = U - K S
  minus_product(p->data(), N, N, N, true, ke->data(), N, uk->data(), 1, N, 2 * m);
  mirror_lower(*p, N);
}

}  // namespace kalman_detail

template <int N>
struct KalmanUpdate {
  /// Most measurement rows m: the fixed storage of every vector and matrix below (nothing is
  /// allocated per update). estimation::kMaxMeasurementRows (measurement.h) is the same number.
  static constexpr int kMaxRows = 20;
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using MVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxRows, 1>;
  using MMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxRows, kMaxRows>;
  using HMat = Eigen::Matrix<double, Eigen::Dynamic, N, Eigen::RowMajor, kMaxRows, N>;
  using Gain = Eigen::Matrix<double, N, Eigen::Dynamic, 0, N, kMaxRows>;
  using Wide = Eigen::Matrix<double, N, Eigen::Dynamic, 0, N, 2 * kMaxRows>;

  /// How the rows are processed (see the file comment); both give x+ and P+ to round-off.
  enum class Method { kSequential, kJoint };
  Method method = Method::kSequential;

  std::string error;  ///< empty on success
  MVec innovation, innovation_variance;
  double nis = 0;

  /// Rows of a subset whose own NIS is wanted (bit k: row k; 0 = none), e.g. the physical
  /// sensors among pseudo-measurements. subset_nis = nu_s^T S_ss^-1 nu_s with S_ss = H_s P- H_s^T
  /// + R_s the subset's block of the joint S (its marginal: expected value subset_rows for a
  /// consistent filter, chi-square with that many degrees of freedom), computed from the prior P
  /// before the update; rows of the subset whose row of H is zero (masked rows) are left out and
  /// not counted. Neither changes x+ or P+.
  std::uint32_t subset = 0;
  double subset_nis = 0;
  int subset_rows = 0;

  /// x += K (y - h);  P = (I - K H) P (I - K H)^T + K R K^T, exactly symmetric. P symmetric on
  /// entry, R diagonal (r), H = hj (m x N). Requires 1 <= m <= kMaxRows and y, h, r of m entries
  /// each (InternalError otherwise). Returns false (error set) if S or the new P is not
  /// positive definite or not finite.
  bool apply(Vec* x, Mat* p, const MVec& y, const MVec& h, const HMat& hj, const MVec& r) {
    const int m = static_cast<int>(hj.rows());
    RIDESENSE_DEMAND(m >= 1 && m <= kMaxRows && y.size() == m && h.size() == m && r.size() == m,
                     "Kalman update with " + std::to_string(m) + " rows of H (1 to " + std::to_string(kMaxRows) +
                         "), " + std::to_string(y.size()) + " of y, " + std::to_string(h.size()) + " of h, " +
                         std::to_string(r.size()) + " of R");
    subset_nis = 0.0;
    subset_rows = 0;
    if (subset != 0 && !subset_statistic(*p, y, h, hj, r)) return false;
    if (method == Method::kSequential) return apply_sequential(x, p, y, h, hj, r);
    return apply_joint(x, p, y, h, hj, r);
  }

 private:
  /// subset_nis and subset_rows from the prior P (symmetric); false (error set) if the subset's
  /// block of S is not positive definite.
  bool subset_statistic(const Mat& p, const MVec& y, const MVec& h, const HMat& hj, const MVec& r) {
    const int m = static_cast<int>(hj.rows());
    SparseRows<kMaxRows, N> nz;
    nz.assign(hj);
    std::array<int, kMaxRows> row{};
    int ms = 0;
    for (int k = 0; k < m; ++k)
      if (((subset >> k) & 1u) != 0 && nz.begin[k + 1] > nz.begin[k]) row[ms++] = k;
    if (ms == 0) return true;
    Gain u(N, ms);  // P H_s^T
    for (int j = 0; j < ms; ++j) {
      auto col = u.col(j);
      col.setZero();
      for (int e = nz.begin[row[j]]; e < nz.begin[row[j] + 1]; ++e) col += nz.value[e] * p.col(nz.col[e]);
    }
    MMat l(ms, ms);
    MVec w(ms);
    for (int i = 0; i < ms; ++i) {
      for (int j = 0; j <= i; ++j) l(i, j) = nz.dot(row[i], u.col(j));
      l(i, i) += r[row[i]];
      w[i] = y[row[i]] - h[row[i]];
    }
    if (!kalman_detail::cholesky_lower_in_place(l, ms)) {
      error = "innovation covariance S not positive definite";
      return false;
    }
    for (int j = 0; j < ms; ++j) {  // w = L^-1 nu_s
      for (int i = 0; i < j; ++i) w[j] -= l(j, i) * w[i];
      w[j] /= l(j, j);
    }
    subset_nis = w.squaredNorm();
    subset_rows = ms;
    return true;
  }

  /// P+ positive definite and x+, P+ finite, else error set.
  bool check_result(const Vec& x, const Mat& p) {
    if (!kalman_detail::all_finite(x) || !kalman_detail::all_finite(p)) {
      error = "non-finite state or covariance after the update";
      return false;
    }
    Mat factor = p;
    if (!kalman_detail::cholesky_lower_in_place(factor, N)) {
      error = "covariance P lost positive definiteness";
      return false;
    }
    return true;
  }

  bool apply_sequential(Vec* x, Mat* p, const MVec& y, const MVec& h, const HMat& hj, const MVec& r) {
    const int m = static_cast<int>(hj.rows());
    SparseRows<kMaxRows, N> nz;
    nz.assign(hj);
    Gain u_all(N, m);         // u_k = P_{k-1} H_k^T, kept for the joint innovation variances
    MVec s_seq(m);            // s_k
    Mat& pm = *p;
    Vec dx = Vec::Zero();     // x_{k-1} - x-
    innovation = y - h;
    innovation_variance.resize(m);
    nis = 0.0;
    double* const pd = pm.data();  // column-major: P(i, j) = pd[i + j N]
    for (int k = 0; k < m; ++k) {
      auto u = u_all.col(k);
      double* const ud = u.data();
      // u = P H_k^T from P's lower triangle: P(i, c) = P(c, i) above the diagonal.
      for (int i = 0; i < N; ++i) ud[i] = 0.0;
      for (int e = nz.begin[k]; e < nz.begin[k + 1]; ++e) {
        const int c = nz.col[e];
        const double v = nz.value[e];
        for (int i = 0; i < c; ++i) ud[i] += v * pd[c + i * N];
        const double* col = pd + c * N;
        for (int i = c; i < N; ++i) ud[i] += v * col[i];
      }
      const double hph = nz.dot(k, u);
      const double s = hph + r[k];
      if (!(s > 0.0) || !std::isfinite(s)) {
        error = "innovation covariance S not positive definite";
        mirror_lower_of(p);
        return false;
      }
      double hph_prior = hph;  // H_k P- H_k^T
      for (int i = 0; i < k; ++i) {
        const double g = nz.dot(k, u_all.col(i));
        hph_prior += g * g / s_seq[i];
      }
      innovation_variance[k] = hph_prior + r[k];
      s_seq[k] = s;
      const double nu = innovation[k] - nz.dot(k, dx);
      nis += nu * nu / s;
      dx.noalias() += (nu / s) * u;  // eq. 51
      // P -= u u^T / s on and below the diagonal (eq. 52 for one row).
      const double inv_s = 1.0 / s;
      for (int j = 0; j < N; ++j) {
        const double a = ud[j] * inv_s;
        double* col = pd + j * N;
        for (int i = j; i < N; ++i) col[i] -= a * ud[i];
      }
    }
    *x += dx;
    mirror_lower_of(p);
    return check_result(*x, *p);
  }

  static void mirror_lower_of(Mat* p) { kalman_detail::mirror_lower(*p, N); }

  bool apply_joint(Vec* x, Mat* p, const MVec& y, const MVec& h, const HMat& hj, const MVec& r) {
    const int m = static_cast<int>(hj.rows());
    SparseRows<kMaxRows, N> nz;
    nz.assign(hj);
    const auto& nz_col = nz.col;
    const auto& nz_val = nz.value;
    const auto& nz_begin = nz.begin;
    // [K, E] and [U, K] side by side: the Joseph form below is one product of the two.
    Wide ke(N, 2 * m), uk(N, 2 * m);
    auto u = uk.leftCols(m);
    auto k = ke.leftCols(m);
    // U = P H^T, column by column over the non-zeros of H.
    for (int row = 0; row < m; ++row) {
      auto col = u.col(row);
      col.setZero();
      for (int e = nz_begin[row]; e < nz_begin[row + 1]; ++e) col += nz_val[e] * p->col(nz_col[e]);
    }
    // S = H U + R: lower triangle from the rows of H, mirrored.
    MMat s(m, m);
    for (int i = 0; i < m; ++i)
      for (int j = 0; j <= i; ++j) {
        double sum = 0.0;
        for (int e = nz_begin[i]; e < nz_begin[i + 1]; ++e) sum += nz_val[e] * u(nz_col[e], j);
        s(i, j) = sum;
      }
    s.diagonal() += r;
    kalman_detail::mirror_lower(s, m);
    MMat l = s;
    if (!kalman_detail::cholesky_lower_in_place(l, m)) {
      error = "innovation covariance S not positive definite";
      return false;
    }
    innovation = y - h;
    innovation_variance = s.diagonal();
    // V = U L^-T (V L^T = U), stored in K: column j is (U_j - sum_{i<j} L(j,i) V_i) / L(j,j).
    k = u;
    for (int j = 0; j < m; ++j) {
      if (j > 0) k.col(j).noalias() -= k.leftCols(j) * l.row(j).head(j).transpose();
      k.col(j) *= 1.0 / l(j, j);
    }
    // K = V L^-1 (K L = V), from the last column: K_j = (V_j - sum_{i>j} L(i,j) K_i) / L(j,j).
    for (int j = m - 1; j >= 0; --j) {
      if (j + 1 < m) k.col(j).noalias() -= k.rightCols(m - 1 - j) * l.col(j).tail(m - 1 - j);
      k.col(j) *= 1.0 / l(j, j);
    }
    // nis = nu^T S^-1 nu = |L^-1 nu|^2.
    MVec w = innovation;
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i < j; ++i) w[j] -= l(j, i) * w[i];
      w[j] /= l(j, j);
    }
    nis = w.squaredNorm();
    x->noalias() += k * innovation;  // eq. 51
    kalman_detail::joseph_update(p, &ke, &uk, s);  // eq. 52
    return check_result(*x, *p);
  }
};

}  // namespace ridesense::estimation
