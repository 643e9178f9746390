// The offline extended Rauch-Tung-Striebel smoother of the EKF (ekf.h), ours: the paper has none
// (docs/estimator.md, "RTS smoother").
//
// The filter steps at 1 kHz: time update n (x_n|n-1 = f(x_n-1|n-1), P_n|n-1 = A_n P_n-1|n-1 A_n^T
// + Q, A_n = df/dx at x_n-1|n-1; eqs. 48-49), and after every update_every-th one (250 Hz) a
// measurement update (x_n|n, P_n|n; eqs. 50-52); between updates x_n|n = x_n|n-1. The smoother
// runs the RTS recursion over the same 1 kHz steps with the filter's own linearisation A_n:
//   C_n = P_n|n A_n+1^T P_n+1|n^-1                         (P_n+1|n by Cholesky, no inverse)
//   x_n|N = x_n|n + C_n (x_n+1|N - x_n+1|n)
//   P_n|N = P_n|n + C_n (P_n+1|N - P_n+1|n) C_n^T          (symmetrised)
// from x_N|N, P_N|N (the filter's last) down to t = 0; one smoothed state and variance per
// output time of the filter. Stored from the forward pass are only FilterCheckpoints (the
// posterior at t = 0 and after each measurement update); the priors and A_n between two
// checkpoints are recomputed from the first one with the filter's own code (propagate,
// propagate_covariance), bit for bit the filter's (checked against FilterOutput::state).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "estimation/ekf.h"
#include "estimation/filter_run.h"

namespace ridesense::estimation {

/// One backward step of the RTS smoother for a state of dimension N (any model, linear or the
/// EKF's linearisation). Fixed storage; one object is reused step after step.
template <int N>
class RtsStep {
 public:
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;

  /// With x_f, p_f the filtered mean and covariance at step n (x_n|n, P_n|n), a the transition
  /// Jacobian of step n+1 (A_n+1), x_p, p_p the prior of step n+1 (x_n+1|n, P_n+1|n), and on
  /// entry *x_s, *p_s the smoothed n+1 (x_n+1|N, P_n+1|N): on return the smoothed n. p_f and p_p
  /// symmetric (P_n|N is formed from the lower triangles); *p_s is exactly symmetric on return. Returns false, *x_s and *p_s unchanged, if
  /// P_n+1|n is not positive definite (Cholesky).
  bool apply(const Vec& x_f, const Mat& p_f, const Mat& a, const Vec& x_p, const Mat& p_p, Vec* x_s, Mat* p_s) {
    llt_.compute(p_p);
    if (llt_.info() != Eigen::Success) return false;
    gain_t_.noalias() = a * p_f;   // (P_f A^T)^T, P_f symmetric
    llt_.solveInPlace(gain_t_);    // C^T = P_p^-1 A P_f
    *x_s = x_f + gain_t_.transpose() * (*x_s - x_p);
    delta_ = *p_s - p_p;
    work_.noalias() = delta_ * gain_t_;                                   // (P_s - P_p) C^T
    delta_.template triangularView<Eigen::Lower>() = gain_t_.transpose() * work_;  // C (P_s - P_p) C^T
    // P_f + C (P_s - P_p) C^T from its lower triangle, mirrored: exactly symmetric.
    for (int c = 0; c < N; ++c) {
      (*p_s)(c, c) = p_f(c, c) + delta_(c, c);
      for (int r = c + 1; r < N; ++r) (*p_s)(r, c) = (*p_s)(c, r) = p_f(r, c) + delta_(r, c);
    }
    return true;
  }

 private:
  Eigen::LLT<Mat> llt_;
  Mat gain_t_, delta_, work_;
};

struct SmootherOutput {
  bool ok = true;
  std::string error;                        ///< why the smoother stopped (nothing else is then valid)
  std::vector<reduced::StateVec> state;     ///< x_n|N at every time of the filter's output
  std::vector<reduced::StateVec> variance;  ///< diag P_n|N
};

/// The smoothed run of `filtered`, a run of run_filter(model, settings, ...) with `checkpoints`
/// recorded (the same model and settings: InternalError if the recomputed time updates differ
/// from the filter's states, or if the checkpoints do not start at step 0 or do not fit the
/// output). A filter that stopped (filtered.ok false) or restarted (filtered.restart_time not
/// empty) is not smoothed: ok false. A prior
/// covariance that is not positive definite stops the smoother: ok false, error with the time.
/// `out`'s vectors keep their capacity.
void smooth_rts(const reduced::ReducedModel& model, const EkfSettings& settings, const FilterOutput& filtered,
                const FilterCheckpoints& checkpoints, SmootherOutput* out);
/// The same, returned.
SmootherOutput smooth_rts(const reduced::ReducedModel& model, const EkfSettings& settings,
                          const FilterOutput& filtered, const FilterCheckpoints& checkpoints);

/// The smoothers ekf-run offers: "none" (the filter's estimate only) and "rts".
const std::vector<std::string>& smoother_names();

}  // namespace ridesense::estimation
