// The measurement update of a Kalman filter (paper eqs. 50-52), for any state dimension N and up
// to 20 measurement rows: gain through the Cholesky factor of S, Joseph-form covariance.
#pragma once

#include <string>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace ridesense::estimation {

template <int N>
struct KalmanUpdate {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  using MVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 20, 1>;
  using MMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 20, 20>;
  using HMat = Eigen::Matrix<double, Eigen::Dynamic, N, Eigen::RowMajor, 20, N>;
  using Gain = Eigen::Matrix<double, N, Eigen::Dynamic, 0, N, 20>;

  std::string error;  ///< empty on success
  MVec innovation, innovation_variance;
  double nis = 0;

  /// x += K (y - h);  P = (I - K H) P (I - K H)^T + K R K^T, symmetrised. R diagonal (r).
  /// Returns false (error set) if S or the new P is not positive definite or not finite.
  bool apply(Vec* x, Mat* p, const MVec& y, const MVec& h, const HMat& hj, const MVec& r) {
    // U = P H^T, column by column over the non-zeros of H (measurement rows touch few states).
    Gain u = Gain::Zero(N, hj.rows());
    for (int r = 0; r < hj.rows(); ++r)
      for (int c = 0; c < N; ++c)
        if (hj(r, c) != 0.0) u.col(r).noalias() += hj(r, c) * p->col(c);
    MMat s = hj * u;
    s.diagonal() += r;
    Eigen::LLT<MMat> s_llt(s);
    if (s_llt.info() != Eigen::Success) {
      error = "innovation covariance S not positive definite";
      return false;
    }
    innovation = y - h;
    innovation_variance = s.diagonal();
    const Gain k = s_llt.solve(u.transpose()).transpose();  // K = U S^-1 (eq. 50)
    nis = innovation.dot(s_llt.solve(innovation));
    *x += k * innovation;  // eq. 51
    // Joseph form (eq. 52) without forming I - K H: it equals (P - K U^T) - (U - K S) K^T for
    // any K (no use is made of K being the optimal gain).
    const Gain u_minus_ks = u - k * s;
    Mat p_new = *p;
    p_new.noalias() -= k * u.transpose();
    p_new.noalias() -= u_minus_ks * k.transpose();
    *p = 0.5 * (p_new + p_new.transpose());
    if (!x->allFinite() || !p->allFinite()) {
      error = "non-finite state or covariance after the update";
      return false;
    }
    Eigen::LLT<Mat> p_llt(*p);
    if (p_llt.info() != Eigen::Success) {
      error = "covariance P lost positive definiteness";
      return false;
    }
    return true;
  }
};

}  // namespace ridesense::estimation
