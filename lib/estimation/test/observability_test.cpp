#include "estimation/observability.h"

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/QR>
#include <gtest/gtest.h>

#include "math/demand.h"

namespace ridesense::estimation {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kTol = kObservabilityTolerance;  // the default relative tolerance, 1e-7
constexpr double kDt = 1e-3;    // the estimator's time step [s]

/// x' = [x2, x3, ..., xn, 0]: the chain of n integrators (nilpotent shift).
MatrixXd integrator_chain(int n) {
  MatrixXd f = MatrixXd::Zero(n, n);
  for (int k = 0; k + 1 < n; ++k) f(k, k + 1) = 1.0;
  return f;
}

MatrixXd unit_row(int n, int k) {
  MatrixXd h = MatrixXd::Zero(1, n);
  h(0, k) = 1.0;
  return h;
}

/// A = I + dt F (the forward-Euler transition of a generator).
MatrixXd euler(const MatrixXd& f, double dt) {
  return MatrixXd::Identity(f.rows(), f.cols()) + dt * f;
}

/// Seeded uniform matrix in [-1, 1].
MatrixXd random_matrix(int rows, int cols, std::mt19937_64* engine) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  MatrixXd m(rows, cols);
  for (int c = 0; c < cols; ++c)
    for (int r = 0; r < rows; ++r) m(r, c) = u(*engine);
  return m;
}

/// A random orthogonal n x n matrix (Q of a random matrix).
MatrixXd random_orthogonal(int n, std::mt19937_64* engine) {
  return Eigen::HouseholderQR<MatrixXd>(random_matrix(n, n, engine)).householderQ();
}

/// Kalman form [F11 0; F21 F22], H = [H1 0] with (F11, H1) observable of size n1, rotated by a
/// random orthogonal T (x = T x'), so that the unobservable subspace is no coordinate subspace:
/// F = T F' T^T, H = H' T^T. The rank is exactly n1.
void hidden_kalman_form(int n1, int n2, int m, std::mt19937_64* engine, MatrixXd* f, MatrixXd* h) {
  const int n = n1 + n2;
  MatrixXd fk = MatrixXd::Zero(n, n);
  fk.topLeftCorner(n1, n1) = 5.0 * random_matrix(n1, n1, engine);
  fk.bottomLeftCorner(n2, n1) = random_matrix(n2, n1, engine);
  fk.bottomRightCorner(n2, n2) = 5.0 * random_matrix(n2, n2, engine);
  MatrixXd hk = MatrixXd::Zero(m, n);
  hk.leftCols(n1) = random_matrix(m, n1, engine);
  const MatrixXd t = random_orthogonal(n, engine);
  *f = t * fk * t.transpose();
  *h = hk * t.transpose();
}

TEST(ObservabilityTest, ChainOfIntegratorsIsObservableFromTheFirstStateOnly) {
  const MatrixXd f = integrator_chain(3);
  const VectorXd ones = VectorXd::Ones(3);
  const ObservabilityAnalysis from_e1 = analyse_observability_generator(f, unit_row(3, 0), ones, kTol);
  EXPECT_EQ(from_e1.rank, 3);
  EXPECT_EQ(from_e1.step_sizes, (std::vector<int>{1, 1, 1}));
  EXPECT_EQ(from_e1.pivots.size(), 3u);
  // H = e3 sees x3 only, and x3' = 0: nothing else reaches it.
  EXPECT_EQ(analyse_observability_generator(f, unit_row(3, 2), ones, kTol).rank, 1);
  EXPECT_EQ(analyse_observability_generator(f, unit_row(3, 1), ones, kTol).rank, 2);
}

TEST(ObservabilityTest, ADecoupledUnmeasuredStateLosesExactlyOneRank) {
  // 30 states: a chain of 29 integrators measured at its head, and x30' = -2 x30 on its own.
  MatrixXd f = MatrixXd::Zero(30, 30);
  f.topLeftCorner(29, 29) = integrator_chain(29);
  f(29, 29) = -2.0;
  const StateMat a = euler(f, kDt);
  MeasJac h = MeasJac::Zero(1, 30);
  h(0, 0) = 1.0;
  const Eigen::Matrix<double, 30, 1> ones = Eigen::Matrix<double, 30, 1>::Ones();
  std::vector<double> pivots;
  EXPECT_EQ(observability_rank(a, h, kDt, ones, kTol, &pivots), 29);
  EXPECT_EQ(pivots.size(), 29u);
  // Measuring it as well restores full rank.
  MeasJac both = MeasJac::Zero(2, 30);
  both(0, 0) = 1.0;
  both(1, 29) = 1.0;
  EXPECT_EQ(observability_rank(a, both, kDt, ones, kTol), 30);
  // The raw O of eq. 60 carries column j+1 of the chain with weight dt^j (down to 1e-84): a plain
  // SVD rank of it is meaningless, which is why the staircase works on F.
  EXPECT_LT(naive_observability_rank(a, h), 20);
}

TEST(ObservabilityTest, AHiddenUnobservableSubspaceIsFoundAtEveryTolerance) {
  std::mt19937_64 engine(20260183);
  for (int trial = 0; trial < 5; ++trial) {
    MatrixXd f, h;
    hidden_kalman_form(7 + trial, 4, 2, &engine, &f, &h);
    const VectorXd ones = VectorXd::Ones(f.rows());
    for (double tol : {1e-6, 1e-8, 1e-10}) {
      EXPECT_EQ(analyse_observability_generator(f, h, ones, tol).rank, 7 + trial)
          << "trial " << trial << " tolerance " << tol;
      EXPECT_EQ(analyse_observability(euler(f, kDt), h, kDt, ones, tol).rank, 7 + trial)
          << "trial " << trial << " tolerance " << tol;
    }
  }
}

TEST(ObservabilityTest, RankIsInvariantUnderStateScaling) {
  std::mt19937_64 engine(7);
  std::uniform_real_distribution<double> decade(-3.0, 3.0);
  for (int trial = 0; trial < 5; ++trial) {
    MatrixXd f, h;
    hidden_kalman_form(9, 3, 2, &engine, &f, &h);
    const VectorXd ones = VectorXd::Ones(12);
    VectorXd scale(12);
    for (int k = 0; k < 12; ++k) scale[k] = std::pow(10.0, decade(engine));
    const int reference = analyse_observability_generator(f, h, ones, kTol).rank;
    EXPECT_EQ(reference, 9);
    EXPECT_EQ(analyse_observability_generator(f, h, scale, kTol).rank, reference) << "trial " << trial;
    // The same system in other units, x'' = S x with the scale undoing it: the rank is the same.
    const MatrixXd s = scale.asDiagonal();
    const MatrixXd s_inv = scale.cwiseInverse().asDiagonal();
    EXPECT_EQ(analyse_observability_generator(s * f * s_inv, h * s_inv, scale, kTol).rank, reference);
  }
  // A fully observable chain stays fully observable in any units.
  const VectorXd scale = (VectorXd(4) << 1e-2, 1e-1, 1.0, 1e2).finished();
  EXPECT_EQ(analyse_observability_generator(integrator_chain(4), unit_row(4, 0), scale, kTol).rank, 4);
}

TEST(ObservabilityTest, NearIdentityDiscreteTransitionHasTheRankOfItsGenerator) {
  std::mt19937_64 engine(11);
  std::vector<std::pair<MatrixXd, MatrixXd>> systems;
  systems.push_back({integrator_chain(3), unit_row(3, 0)});
  systems.push_back({integrator_chain(3), unit_row(3, 2)});
  for (int trial = 0; trial < 3; ++trial) {
    MatrixXd f, h;
    hidden_kalman_form(5 + 3 * trial, 2 + trial, 1 + trial, &engine, &f, &h);
    systems.push_back({f, h});
  }
  // Two oscillators with equal frequency seen through their sum: one direction stays hidden
  // (x1 - x3, v1 - v3 evolve on their own): rank 2 of 4.
  MatrixXd twins = MatrixXd::Zero(4, 4);
  twins << 0, 1, 0, 0, -40, -0.5, 0, 0, 0, 0, 0, 1, 0, 0, -40, -0.5;
  systems.push_back({twins, (MatrixXd(1, 4) << 1, 0, 1, 0).finished()});
  for (const auto& [f, h] : systems) {
    const VectorXd ones = VectorXd::Ones(f.rows());
    const int continuous = analyse_observability_generator(f, h, ones, kTol).rank;
    EXPECT_EQ(analyse_observability(euler(f, kDt), h, kDt, ones, kTol).rank, continuous);
  }
  EXPECT_EQ(analyse_observability_generator(twins, systems.back().second, VectorXd::Ones(4), kTol).rank, 2);
}

TEST(ObservabilityTest, PivotsAndStepsDescribeTheStaircase) {
  std::mt19937_64 engine(3);
  MatrixXd f, h;
  hidden_kalman_form(10, 5, 3, &engine, &f, &h);
  const ObservabilityAnalysis r = analyse_observability_generator(f, h, VectorXd::Ones(15), kTol);
  EXPECT_EQ(r.rank, 10);
  int total = 0;
  for (int s : r.step_sizes) total += s;
  EXPECT_EQ(total, r.rank);
  EXPECT_EQ(static_cast<int>(r.pivots.size()), r.rank);
  for (double p : r.pivots) {
    EXPECT_GT(p, kTol);
    EXPECT_LE(p, 1.0 + 1e-12);  // each step is relative to ||F_s|| (or to the largest of H_s)
  }
  EXPECT_LT(r.largest_rejected, 1e-12);  // the hidden part is exactly decoupled
  // The stacked-SVD cross-check agrees on a well-conditioned system.
  EXPECT_EQ(stacked_observability_rank(euler(f, kDt), h, kDt, VectorXd::Ones(15), kTol), 10);
}

TEST(ObservabilityTest, SeveralTolerancesAtOnceEqualOneAtATime) {
  std::mt19937_64 engine(5);
  for (int trial = 0; trial < 4; ++trial) {
    MatrixXd f, h;
    hidden_kalman_form(8 + trial, 3, 2, &engine, &f, &h);
    f(0, 1) += 1e-7;  // a weak extra link, so that the tolerances disagree somewhere
    const VectorXd scale = VectorXd::Ones(f.rows());
    const ScaledGenerator g = ScaledGenerator::from_generator(f, scale);
    const std::vector<double> tolerances = {1e-8, 1e-6, 1e-10, 1e-7};  // any order
    const std::vector<ObservabilityAnalysis> together = g.analyse(h, tolerances);
    ASSERT_EQ(together.size(), tolerances.size());
    for (std::size_t t = 0; t < tolerances.size(); ++t) {
      const ObservabilityAnalysis alone = g.analyse(h, tolerances[t]);
      EXPECT_EQ(together[t].rank, alone.rank);
      EXPECT_EQ(together[t].step_sizes, alone.step_sizes);
      EXPECT_EQ(together[t].pivots, alone.pivots);
    }
  }
}

TEST(ObservabilityTest, BasisIsOrthonormalAndHoldsTheMeasuredDirections) {
  std::mt19937_64 engine(9);
  MatrixXd f, h;
  hidden_kalman_form(9, 4, 2, &engine, &f, &h);
  VectorXd scale(13);
  for (int k = 0; k < 13; ++k) scale[k] = std::pow(10.0, (k % 5) - 2.0);
  const ObservabilityAnalysis r = analyse_observability_generator(f, h, scale, kTol);
  ASSERT_EQ(r.basis.rows(), 13);
  ASSERT_EQ(r.basis.cols(), r.rank);
  EXPECT_LT((r.basis.transpose() * r.basis - MatrixXd::Identity(r.rank, r.rank)).norm(), 1e-12);
  // Rows of H_s = H D and of H_s F_s lie in the observable subspace (scaled coordinates).
  const MatrixXd hs = h * scale.asDiagonal();
  const MatrixXd hfs = hs * (scale.cwiseInverse().asDiagonal() * f * scale.asDiagonal());
  const MatrixXd p = MatrixXd::Identity(13, 13) - r.basis * r.basis.transpose();
  EXPECT_LT((hs * p).norm(), 1e-10 * hs.norm());
  EXPECT_LT((hfs * p).norm(), 1e-10 * hfs.norm());
}

TEST(ObservabilityTest, AWeakCouplingCountsOnlyAboveTheTolerance) {
  // x1' = x2, x2' = eps x3: x3 reaches the measurement of x1 only through eps. With
  // ||F|| ~ 1, the staircase pivot of x3 is ~eps.
  for (double eps : {1e-5, 1e-7, 1e-9}) {
    MatrixXd f = integrator_chain(3);
    f(1, 2) = eps;
    const MatrixXd h = unit_row(3, 0);
    const VectorXd ones = VectorXd::Ones(3);
    EXPECT_EQ(analyse_observability_generator(f, h, ones, 1e-6).rank, eps > 1e-6 ? 3 : 2);
    EXPECT_EQ(analyse_observability_generator(f, h, ones, 1e-8).rank, eps > 1e-8 ? 3 : 2);
    EXPECT_EQ(analyse_observability_generator(f, h, ones, 1e-10).rank, 3);
  }
}

TEST(ObservabilityTest, ZeroRowsAndAZeroGeneratorAreHandled) {
  const VectorXd ones = VectorXd::Ones(3);
  EXPECT_EQ(analyse_observability_generator(integrator_chain(3), MatrixXd::Zero(2, 3), ones, kTol).rank, 0);
  MatrixXd h = MatrixXd::Zero(2, 3);
  h(1, 1) = 1.0;
  EXPECT_EQ(analyse_observability_generator(MatrixXd::Zero(3, 3), h, ones, kTol).rank, 1);
  EXPECT_EQ(analyse_observability(MatrixXd::Identity(3, 3), h, kDt, ones, kTol).rank, 1);
}

TEST(ObservabilityTest, BadInputsAreRejected) {
  const MatrixXd f = integrator_chain(3);
  const MatrixXd h = unit_row(3, 0);
  const VectorXd ones = VectorXd::Ones(3);
  EXPECT_THROW(analyse_observability_generator(f, h, ones, 0.0), std::invalid_argument);
  EXPECT_THROW(analyse_observability_generator(f, h, ones, 1.0), std::invalid_argument);
  EXPECT_THROW(analyse_observability_generator(f, h, -ones, kTol), std::invalid_argument);
  // Sizes that do not match and a time step <= 0 are the caller's bug, not input.
  EXPECT_THROW(analyse_observability_generator(f, h, VectorXd::Ones(2), kTol), InternalError);
  EXPECT_THROW(analyse_observability_generator(f, unit_row(4, 0), VectorXd::Ones(3), kTol), InternalError);
  EXPECT_THROW(analyse_observability(f, h, 0.0, ones, kTol), InternalError);
  MatrixXd bad = f;
  bad(0, 0) = std::nan("");
  EXPECT_THROW(analyse_observability_generator(bad, h, ones, kTol), std::invalid_argument);
}

TEST(ObservabilityTest, SettingsValidateThemselves) {
  ObservabilitySettings s;
  EXPECT_EQ(s.validate(), "");
  s.tolerance = 2.0;
  EXPECT_NE(s.validate(), "");
  s = ObservabilitySettings{};
  s.scale[4] = 0.0;
  EXPECT_NE(s.validate().find("scale"), std::string::npos);
  s = ObservabilitySettings{};
  s.time_step = -1.0;
  EXPECT_NE(s.validate(), "");
}

TEST(ObservabilityTest, PhysicalScaleCoversEveryState) {
  const reduced::StateVec s = physical_state_scale();
  for (int k = 0; k < reduced::kStateSize; ++k) EXPECT_GT(s[k], 0.0);
  EXPECT_DOUBLE_EQ(s[reduced::StateIndex::kZDot], 0.1);
  EXPECT_DOUBLE_EQ(s[reduced::StateIndex::kZr + 3], 0.01);
}

}  // namespace
}  // namespace ridesense::estimation
