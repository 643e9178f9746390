// The fast covariance updates against the plain dense formulas:
//   measurement update  P+ = (I - K H) P (I - K H)^T + K R K^T,  K = P H^T (H P H^T + R)^-1
//                       (and for an arbitrary K: the Joseph form itself)
//   (both the sequential scalar rows, the default, and the joint Cholesky/Joseph form, and
//   the two against each other over a long sequence)
//   time update         P- = A P A^T + Q
// on random symmetric positive definite P, to 1e-12 relative; P stays exactly symmetric; the
// small Cholesky kernel against Eigen's; the filter is bit-for-bit deterministic.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "estimation/ekf.h"
#include "estimation/kalman_update.h"
#include "math/random.h"
#include "paper_model.h"

namespace ridesense::estimation {
namespace {

using reduced::StateVec;

/// B B^T / n + I, B with standard normal entries: symmetric positive definite, exactly
/// symmetric (the lower triangle mirrored).
template <int N>
Eigen::Matrix<double, N, N> random_spd(math::NormalStream& rng, double scale = 1.0) {
  Eigen::Matrix<double, N, N> b;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) b(i, j) = rng.normal();
  Eigen::Matrix<double, N, N> p = scale * (b * b.transpose() / N + Eigen::Matrix<double, N, N>::Identity());
  for (int j = 1; j < N; ++j)
    for (int i = 0; i < j; ++i) p(i, j) = p(j, i);
  return p;
}

/// An H like the estimator's: rows cycling through dense (a row of d f_mb / dx), selection (a
/// dummy or a gyroscope) and sparse (a constraint: 1 and a few gradient entries).
template <int N>
typename KalmanUpdate<N>::HMat random_h(math::NormalStream& rng, int m) {
  typename KalmanUpdate<N>::HMat h = KalmanUpdate<N>::HMat::Zero(m, N);
  for (int i = 0; i < m; ++i) {
    const int kind = i % 3;
    if (kind == 0) {
      for (int j = 0; j < N; ++j) h(i, j) = rng.normal();
    } else if (kind == 1) {
      h(i, (7 * i + 3) % N) = 1.0;
    } else {
      h(i, (5 * i + 1) % N) = 1.0;
      for (int k = 1; k <= 4; ++k) h(i, (5 * i + 1 + 3 * k) % N) = rng.normal();
    }
  }
  return h;
}

double max_abs(const Eigen::MatrixXd& m) { return m.cwiseAbs().maxCoeff(); }

template <int N>
void expect_update_equals_dense_formula(int m, unsigned seed,
                                        typename KalmanUpdate<N>::Method method = KalmanUpdate<N>::Method::kSequential) {
  math::NormalStream rng(seed);
  using KU = KalmanUpdate<N>;
  const Eigen::Matrix<double, N, N> p0 = random_spd<N>(rng);
  const typename KU::HMat h = random_h<N>(rng, m);
  typename KU::MVec r(m), y(m), hx(m);
  for (int i = 0; i < m; ++i) {
    r[i] = 0.1 + std::abs(rng.normal());
    y[i] = rng.normal();
    hx[i] = rng.normal();
  }
  Eigen::Matrix<double, N, 1> x0;
  for (int i = 0; i < N; ++i) x0[i] = rng.normal();
  // Plain dense formulas (eqs. 50-52).
  const Eigen::MatrixXd hd = h, pd = p0, rd = r.asDiagonal();
  const Eigen::MatrixXd s = hd * pd * hd.transpose() + rd;
  const Eigen::MatrixXd k = pd * hd.transpose() * s.inverse();
  const Eigen::VectorXd nu = y - hx;
  const Eigen::VectorXd x_ref = x0 + k * nu;
  const Eigen::MatrixXd i_kh = Eigen::MatrixXd::Identity(N, N) - k * hd;
  const Eigen::MatrixXd p_ref = i_kh * pd * i_kh.transpose() + k * rd * k.transpose();
  const double nis_ref = nu.dot(s.inverse() * nu);

  Eigen::Matrix<double, N, 1> x = x0;
  Eigen::Matrix<double, N, N> p = p0;
  KU update;
  update.method = method;
  ASSERT_TRUE(update.apply(&x, &p, y, hx, h, r)) << update.error;
  EXPECT_LT(max_abs(p - p_ref), 1e-12 * max_abs(p_ref)) << "N " << N << " m " << m;
  EXPECT_LT(max_abs(x - x_ref), 1e-12 * max_abs(x_ref)) << "N " << N << " m " << m;
  EXPECT_LT(max_abs(update.innovation_variance - s.diagonal()), 1e-12 * max_abs(s));
  EXPECT_NEAR(update.nis, nis_ref, 1e-12 * nis_ref);
  EXPECT_EQ(update.innovation, nu);
  EXPECT_TRUE(p == p.transpose()) << "P not exactly symmetric";
}

TEST(CovarianceUpdate, JosephUpdateEqualsTheDenseFormula) {
  // The estimator's sizes (30 states, 13 and 17 rows), and odd ones for every edge of the
  // two-column, six-row blocking.
  constexpr auto joint30 = KalmanUpdate<30>::Method::kJoint;
  expect_update_equals_dense_formula<30>(13, 1, joint30);
  expect_update_equals_dense_formula<30>(17, 2, joint30);
  expect_update_equals_dense_formula<30>(20, 3, joint30);
  expect_update_equals_dense_formula<30>(1, 4, joint30);
  expect_update_equals_dense_formula<7>(5, 5, KalmanUpdate<7>::Method::kJoint);
  expect_update_equals_dense_formula<7>(6, 6, KalmanUpdate<7>::Method::kJoint);
  expect_update_equals_dense_formula<13>(4, 7, KalmanUpdate<13>::Method::kJoint);
  expect_update_equals_dense_formula<2>(1, 8, KalmanUpdate<2>::Method::kJoint);
}

TEST(CovarianceUpdate, SequentialUpdateEqualsTheDenseFormula) {
  // The same cases row by row: x+, P+, the joint innovation variances diag(H P- H^T) + r and
  // nu^T S^-1 nu from the scalar steps.
  for (int m : {13, 17, 20, 1, 2}) expect_update_equals_dense_formula<30>(m, 40 + m);
  expect_update_equals_dense_formula<7>(5, 5);
  expect_update_equals_dense_formula<7>(6, 6);
  expect_update_equals_dense_formula<13>(4, 7);
  expect_update_equals_dense_formula<2>(1, 8);
}

TEST(CovarianceUpdate, SubsetNisIsTheMarginalNisOfThoseRows) {
  // subset_nis = nu_s^T (H_s P- H_s^T + R_s)^-1 nu_s, the dense formula on the rows of the subset,
  // for both methods; x+ and P+ are the same bits with and without a subset.
  using KU = KalmanUpdate<30>;
  for (const auto method : {KU::Method::kSequential, KU::Method::kJoint})
    for (const std::uint32_t subset : {0x1u, 0xFu, 0x1E00Fu, 0x1FFFFu, 0x10101u}) {
      math::NormalStream rng(900 + subset);
      const int m = 17;
      const Eigen::Matrix<double, 30, 30> p0 = random_spd<30>(rng);
      KU::HMat h = random_h<30>(rng, m);
      KU::MVec r(m), y(m), hx(m);
      for (int i = 0; i < m; ++i) {
        r[i] = 0.1 + std::abs(rng.normal());
        y[i] = rng.normal();
        hx[i] = rng.normal();
      }
      std::vector<int> rows;
      for (int i = 0; i < m; ++i)
        if ((subset >> i) & 1u) rows.push_back(i);
      const int ms = static_cast<int>(rows.size());
      Eigen::MatrixXd hs(ms, 30), rs = Eigen::MatrixXd::Zero(ms, ms);
      Eigen::VectorXd nus(ms);
      for (int j = 0; j < ms; ++j) {
        hs.row(j) = h.row(rows[j]);
        rs(j, j) = r[rows[j]];
        nus[j] = y[rows[j]] - hx[rows[j]];
      }
      const Eigen::MatrixXd ss = hs * Eigen::MatrixXd(p0) * hs.transpose() + rs;
      const double ref = nus.dot(ss.inverse() * nus);
      Eigen::Matrix<double, 30, 1> x = Eigen::Matrix<double, 30, 1>::Zero(), x_plain = x;
      Eigen::Matrix<double, 30, 30> p = p0, p_plain = p0;
      KU with, plain;
      with.method = plain.method = method;
      with.subset = subset;
      ASSERT_TRUE(with.apply(&x, &p, y, hx, h, r)) << with.error;
      ASSERT_TRUE(plain.apply(&x_plain, &p_plain, y, hx, h, r)) << plain.error;
      EXPECT_NEAR(with.subset_nis, ref, 1e-12 * ref) << std::hex << subset;
      EXPECT_EQ(with.subset_rows, ms);
      EXPECT_EQ(plain.subset_rows, 0);
      EXPECT_EQ(plain.subset_nis, 0.0);
      EXPECT_EQ(x, x_plain);
      EXPECT_EQ(p, p_plain);
      if (subset == 0x1FFFFu) {  // all rows: the joint NIS
        EXPECT_NEAR(with.subset_nis, with.nis, 1e-11 * with.nis);
      }
    }
}

TEST(CovarianceUpdate, SubsetNisLeavesOutAMaskedRow) {
  // A row of H that is zero (Ekf::update masks a NaN that way, with y = h) is not counted.
  using KU = KalmanUpdate<30>;
  math::NormalStream rng(77);
  const Eigen::Matrix<double, 30, 30> p0 = random_spd<30>(rng);
  KU::HMat h = random_h<30>(rng, 4);
  KU::MVec r = KU::MVec::Constant(4, 0.5), y(4), hx(4);
  for (int i = 0; i < 4; ++i) y[i] = hx[i] = rng.normal();
  y[0] += 1.0;
  h.row(2).setZero();
  Eigen::Matrix<double, 30, 1> x = Eigen::Matrix<double, 30, 1>::Zero();
  Eigen::Matrix<double, 30, 30> p = p0;
  KU update;
  update.subset = 0xFu;
  ASSERT_TRUE(update.apply(&x, &p, y, hx, h, r)) << update.error;
  EXPECT_EQ(update.subset_rows, 3);
  EXPECT_GT(update.subset_nis, 0.0);
}

TEST(CovarianceUpdate, SequentialAndJointUpdatesAgreeToRoundOffOverAFilterLikeSequence) {
  // Fifty updates of 17 rows in a row, each method on its own P and x (so their round-off
  // compounds separately): they stay within 1e-11 relative of each other, and the sequential
  // P stays exactly symmetric and positive definite.
  math::NormalStream rng(77);
  constexpr int N = 30;
  using KU = KalmanUpdate<N>;
  Eigen::Matrix<double, N, N> p_seq = random_spd<N>(rng, 1e-2), p_joint = p_seq;
  Eigen::Matrix<double, N, 1> x_seq = Eigen::Matrix<double, N, 1>::Zero(), x_joint = x_seq;
  double worst_p = 0.0, worst_x = 0.0;
  for (int step = 0; step < 50; ++step) {
    const int m = 17;
    const typename KU::HMat h = random_h<N>(rng, m);
    typename KU::MVec r(m), y(m), hx(m);
    for (int i = 0; i < m; ++i) {
      r[i] = 1e-3 * (0.1 + std::abs(rng.normal()));
      y[i] = 0.1 * rng.normal();
      hx[i] = 0.1 * rng.normal();
    }
    KU seq, joint;
    joint.method = KU::Method::kJoint;
    ASSERT_TRUE(seq.apply(&x_seq, &p_seq, y, hx, h, r)) << seq.error;
    ASSERT_TRUE(joint.apply(&x_joint, &p_joint, y, hx, h, r)) << joint.error;
    EXPECT_NEAR(seq.nis, joint.nis, 1e-10 * joint.nis) << "step " << step;
    EXPECT_LT(max_abs(seq.innovation_variance - joint.innovation_variance),
              1e-12 * max_abs(joint.innovation_variance));
    worst_p = std::max(worst_p, max_abs(p_seq - p_joint) / max_abs(p_joint));
    worst_x = std::max(worst_x, max_abs(x_seq - x_joint) / std::max(1e-300, max_abs(x_joint)));
    EXPECT_TRUE(p_seq == p_seq.transpose());
    // Keep P from collapsing to zero: a time update's worth of process noise.
    p_seq += 1e-3 * Eigen::Matrix<double, N, N>::Identity();
    p_joint += 1e-3 * Eigen::Matrix<double, N, N>::Identity();
  }
  EXPECT_LT(worst_p, 1e-11);
  EXPECT_LT(worst_x, 1e-11);
}

TEST(CovarianceUpdate, SequentialUpdateSkipsAZeroRowAndRefusesANonPositiveVariance) {
  // A masked row (H row zero, innovation zero: a sample not measured) changes nothing.
  math::NormalStream rng(9);
  constexpr int N = 30;
  using KU = KalmanUpdate<N>;
  const Eigen::Matrix<double, N, N> p0 = random_spd<N>(rng);
  typename KU::HMat h = random_h<N>(rng, 3);
  typename KU::MVec r(3), y(3), hx(3);
  r << 0.5, 0.7, 0.9;
  y << 0.3, -0.2, 0.1;
  hx << 0.0, 0.0, 0.0;
  Eigen::Matrix<double, N, 1> x_all = Eigen::Matrix<double, N, 1>::Zero(), x_two = x_all;
  Eigen::Matrix<double, N, N> p_all = p0, p_two = p0;
  typename KU::HMat h_masked = h;
  h_masked.row(1).setZero();
  typename KU::MVec y_masked = y;
  y_masked[1] = hx[1];
  KU a, b;
  ASSERT_TRUE(a.apply(&x_two, &p_two, y_masked, hx, h_masked, r));
  // The same as the two rows alone.
  typename KU::HMat h2(2, N);
  h2.row(0) = h.row(0);
  h2.row(1) = h.row(2);
  typename KU::MVec r2(2), y2(2), hx2(2);
  r2 << r[0], r[2];
  y2 << y[0], y[2];
  hx2 << 0.0, 0.0;
  ASSERT_TRUE(b.apply(&x_all, &p_all, y2, hx2, h2, r2));
  EXPECT_LT(max_abs(p_two - p_all), 1e-14 * max_abs(p_all));
  EXPECT_LT(max_abs(x_two - x_all), 1e-14 * max_abs(x_all));
  EXPECT_DOUBLE_EQ(a.innovation_variance[1], r[1]);
  // A negative R makes s <= 0 on a zero row: refused with the joint form's message.
  typename KU::MVec r_bad = r;
  r_bad[1] = -1.0;
  Eigen::Matrix<double, N, 1> x = Eigen::Matrix<double, N, 1>::Zero();
  Eigen::Matrix<double, N, N> p = p0;
  KU c;
  EXPECT_FALSE(c.apply(&x, &p, y_masked, hx, h_masked, r_bad));
  EXPECT_EQ(c.error, "innovation covariance S not positive definite");
}

TEST(CovarianceUpdate, JosephFormHoldsForAnyGain) {
  // joseph_update with a gain that is not the optimal one (where the dropped-term forms of the
  // update would differ from the Joseph form at first order).
  math::NormalStream rng(31);
  constexpr int N = 30;
  using KU = KalmanUpdate<N>;
  for (int m : {13, 17, 5}) {
    const Eigen::Matrix<double, N, N> p0 = random_spd<N>(rng);
    const typename KU::HMat h = random_h<N>(rng, m);
    Eigen::VectorXd r(m);
    for (int i = 0; i < m; ++i) r[i] = 0.1 + std::abs(rng.normal());
    const Eigen::MatrixXd hd = h, pd = p0, rd = r.asDiagonal();
    Eigen::MatrixXd k(N, m);
    for (int i = 0; i < N; ++i)
      for (int j = 0; j < m; ++j) k(i, j) = 0.3 * rng.normal();
    const Eigen::MatrixXd i_kh = Eigen::MatrixXd::Identity(N, N) - k * hd;
    const Eigen::MatrixXd p_ref = i_kh * pd * i_kh.transpose() + k * rd * k.transpose();
    typename KU::MMat s = hd * pd * hd.transpose() + rd;
    s = (0.5 * (s + s.transpose())).eval();
    typename KU::Wide ke(N, 2 * m), uk(N, 2 * m);
    ke.leftCols(m) = k;
    uk.leftCols(m) = pd * hd.transpose();
    Eigen::Matrix<double, N, N> p = p0;
    kalman_detail::joseph_update(&p, &ke, &uk, s);
    EXPECT_LT(max_abs(p - p_ref), 1e-12 * max_abs(p_ref)) << "m " << m;
    EXPECT_TRUE(p == p.transpose());
  }
}

TEST(CovarianceUpdate, RepeatedUpdatesStayEqualToTheDenseFormula) {
  // Ten updates in a row (P shrinking, its entries spreading over decades) against the dense
  // formula applied to the same sequence.
  math::NormalStream rng(21);
  constexpr int N = 30;
  using KU = KalmanUpdate<N>;
  Eigen::Matrix<double, N, N> p = random_spd<N>(rng, 1e-2);
  Eigen::MatrixXd p_ref = p;
  Eigen::Matrix<double, N, 1> x = Eigen::Matrix<double, N, 1>::Zero();
  for (int step = 0; step < 10; ++step) {
    const int m = 17;
    const typename KU::HMat h = random_h<N>(rng, m);
    typename KU::MVec r(m), y(m), hx(m);
    for (int i = 0; i < m; ++i) {
      r[i] = 1e-4 * (0.1 + std::abs(rng.normal()));
      y[i] = hx[i] = 0.0;
    }
    const Eigen::MatrixXd hd = h, rd = r.asDiagonal();
    const Eigen::MatrixXd s = hd * p_ref * hd.transpose() + rd;
    const Eigen::MatrixXd k = p_ref * hd.transpose() * s.inverse();
    const Eigen::MatrixXd i_kh = Eigen::MatrixXd::Identity(N, N) - k * hd;
    p_ref = i_kh * p_ref * i_kh.transpose() + k * rd * k.transpose();
    p_ref = (0.5 * (p_ref + p_ref.transpose())).eval();
    KU update;
    ASSERT_TRUE(update.apply(&x, &p, y, hx, h, r)) << update.error;
    EXPECT_LT(max_abs(p - p_ref), 1e-12 * max_abs(p_ref)) << "step " << step;
    EXPECT_TRUE(p == p.transpose());
  }
}

TEST(CovarianceUpdate, CholeskyKernelEqualsEigensAndRefusesIndefiniteMatrices) {
  math::NormalStream rng(5);
  constexpr int N = 30;
  const Eigen::Matrix<double, N, N> a = random_spd<N>(rng);
  for (int n : {1, 2, 3, 6, 7, 13, 17, 30}) {
    Eigen::MatrixXd sub = a.topLeftCorner(n, n);
    const Eigen::MatrixXd l_ref = Eigen::LLT<Eigen::MatrixXd>(sub).matrixL();
    Eigen::Matrix<double, N, N> f = a;
    ASSERT_TRUE(kalman_detail::cholesky_lower_in_place(f, n)) << n;
    const Eigen::MatrixXd l = f.topLeftCorner(n, n).triangularView<Eigen::Lower>();
    EXPECT_LT(max_abs(l - l_ref), 1e-13 * max_abs(l_ref)) << n;
  }
  // Indefinite: one eigenvalue moved below zero.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(a);
  Eigen::Matrix<double, N, 1> values = eig.eigenvalues();
  values[7] = -1e-6 * values.maxCoeff();
  Eigen::Matrix<double, N, N> indefinite =
      eig.eigenvectors() * values.asDiagonal() * eig.eigenvectors().transpose();
  EXPECT_FALSE(kalman_detail::cholesky_lower_in_place(indefinite, N));
  Eigen::Matrix<double, N, N> not_finite = a;
  not_finite(20, 20) = std::nan("");
  EXPECT_FALSE(kalman_detail::cholesky_lower_in_place(not_finite, N));
  EXPECT_TRUE(kalman_detail::all_finite(a));
  EXPECT_FALSE(kalman_detail::all_finite(not_finite));
  not_finite(20, 20) = -INFINITY;
  EXPECT_FALSE(kalman_detail::all_finite(not_finite));
}

class CovarianceModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    model_ = new reduced::ReducedModel(test_support::fit_paper_reduced_model());
  }
  static void TearDownTestSuite() { delete model_; }
  static StateVec moving_state() { return test_support::moving_state_of(*model_); }
  static EkfSettings settings(int estimator) {
    EkfSettings s;
    s.measurements = estimator_measurements(estimator);
    s.noise_variance = MeasVec::Constant(s.measurements.size(), 1e-4);
    s.initial_state = model_->static_state();
    s.process_noise = StateMat::Identity() * 1e-8;
    return s;
  }
  static reduced::ReducedModel* model_;
};
reduced::ReducedModel* CovarianceModelTest::model_ = nullptr;

TEST_F(CovarianceModelTest, TimeUpdateEqualsTheDenseFormula) {
  math::NormalStream rng(17);
  StateMat a;
  TimeUpdateFactors factors;
  const StateVec x = moving_state();
  propagate(*model_, x, 1e-3, &a);
  propagate(*model_, x, 1e-3, nullptr, &factors);
  for (int trial = 0; trial < 3; ++trial) {
    // Scales like the filter's: rates (rows 0..14) larger than positions.
    StateMat p = random_spd<reduced::kStateSize>(rng);
    StateVec scale;
    for (int k = 0; k < reduced::kStateSize; ++k) scale[k] = k < 15 ? 1.0 : 1e-2;
    p = (scale.asDiagonal() * p * scale.asDiagonal()).eval();
    const StateMat q = random_spd<reduced::kStateSize>(rng, 1e-6);
    const StateMat dense = a * p * a.transpose();
    const StateMat fast = propagate_covariance(factors, p);
    EXPECT_LT((fast - dense).cwiseAbs().maxCoeff(), 1e-12 * dense.cwiseAbs().maxCoeff());
    EXPECT_TRUE(fast == fast.transpose());
    StateMat with_q = p;
    propagate_covariance(factors, &with_q, &q);
    const StateMat dense_q = dense + q;
    EXPECT_LT((with_q - dense_q).cwiseAbs().maxCoeff(), 1e-12 * dense_q.cwiseAbs().maxCoeff());
    EXPECT_TRUE(with_q == with_q.transpose());
  }
  // A reused factors object gives the same bits as a fresh one.
  TimeUpdateFactors fresh;
  propagate(*model_, moving_state(), 1e-3, nullptr, &fresh);
  propagate(*model_, model_->static_state(), 1e-3, nullptr, &factors);
  propagate(*model_, moving_state(), 1e-3, nullptr, &factors);
  const StateMat p = random_spd<reduced::kStateSize>(rng);
  EXPECT_TRUE(propagate_covariance(factors, p) == propagate_covariance(fresh, p));
}

TEST_F(CovarianceModelTest, TheFilterIsDeterministicAndKeepsPExactlySymmetric) {
  for (int estimator : {1, 2}) {
    const EkfSettings s = settings(estimator);
    Ekf first(*model_, s), second(*model_, s);
    MeasVec y;
    for (int n = 1; n <= 400; ++n) {
      ASSERT_TRUE(first.predict());
      ASSERT_TRUE(second.predict());
      if (n % 4 == 0) {
        measure(*model_, s.measurements, 9.81, moving_state(), &y, nullptr);
        ASSERT_TRUE(first.update(y).ok);
        ASSERT_TRUE(second.update(y).ok);
      }
      ASSERT_TRUE(first.covariance() == first.covariance().transpose()) << "step " << n;
    }
    EXPECT_TRUE(first.state() == second.state());
    EXPECT_TRUE(first.covariance() == second.covariance());
  }
}

}  // namespace
}  // namespace ridesense::estimation
