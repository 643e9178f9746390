#include "multibody/vehicle_model.h"

#include <limits>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "math/test/jacobian_expect.h"
#include "multibody/static_equilibrium.h"
#include "paper_vehicle.h"

namespace ridesense::multibody {
namespace {

constexpr double kForceTol = 1e-6;  // [N] static equilibrium residual (SPEC section 3)
constexpr double kFdRelTol = 1e-6;  // math::check_jacobian's error (scale 1)
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();  // a failed evaluation
const std::array<vehicle::ContactInput, 4> kFlat{};

class VehicleModelTest : public ::testing::Test {
 protected:
  VehicleModelTest() : model_(testing::paper_vehicle()), data_(model_) {
    equilibrium_ = solve_static_equilibrium(model_, data_);
  }
  /// A state away from equilibrium with every velocity non-zero.
  void moving_state(GenVec* z, GenVec* z_dot) const {
    *z = equilibrium_.z;
    (*z)[Coord::kX] = 3.0;
    (*z)[Coord::kY] = -0.2;
    (*z)[Coord::kZ] += 0.012;
    (*z)[Coord::kRoll] = 0.015;
    (*z)[Coord::kPitch] += -0.01;
    (*z)[Coord::kYaw] = 0.02;
    for (int i = 0; i < 4; ++i) (*z)[Coord::wheel_z(i)] += 0.01 * (i - 1.5);
    for (int k = 0; k < kDof; ++k) (*z_dot)[k] = 0.2 * std::sin(1.3 * k + 0.4);
    (*z_dot)[Coord::kX] = 10.0;
    for (int i = 0; i < 4; ++i) (*z_dot)[Coord::spin(i)] = 34.0 + i;
  }
  VehicleModel model_;
  VehicleData data_;
  StaticEquilibrium equilibrium_;
};

TEST_F(VehicleModelTest, AFreshWorkspaceIsFullyInitialisedAndCopyable) {
  // Copying a VehicleData before its first dynamics evaluation (mbsim kinematics does) read the
  // LDLT's uninitialised status: undefined behaviour, found by the sanitized suite.
  const VehicleData fresh(model_);
  const VehicleData copy(fresh);  // NOLINT(performance-unnecessary-copy-initialization)
  EXPECT_EQ(copy.mass_factor.info(), Eigen::Success);
  EXPECT_EQ(copy.mass_factor.solve(GenVec::Ones()), GenVec::Ones());
}

TEST_F(VehicleModelTest, StaticEquilibriumIsSolvedAndAtRest) {
  ASSERT_TRUE(equilibrium_.converged);
  EXPECT_LT(equilibrium_.force_residual, kForceTol);
  ASSERT_EQ(evaluate(model_, data_, equilibrium_.z, GenVec::Zero(), kFlat), EvaluationStatus::kOk);
  EXPECT_LT(data_.z_ddot.cwiseAbs().maxCoeff(), 1e-9);
  // Vertical balance: tyre loads carry the whole weight.
  double tyre_total = 0.0;
  for (const auto& c : data_.corners) tyre_total += c.tyre_force;
  const auto& p = model_.parameters();
  EXPECT_NEAR(tyre_total, p.total_mass() * p.gravity, 1e-6);
  // Left/right mirror symmetry of the loaded vehicle.
  EXPECT_NEAR(data_.corners[0].tyre_force, data_.corners[1].tyre_force, 1e-9);
  EXPECT_NEAR(data_.corners[2].strut_length, data_.corners[3].strut_length, 1e-12);
  EXPECT_NEAR(equilibrium_.z[Coord::kRoll], 0.0, 1e-14);
}

TEST_F(VehicleModelTest, StaticEquilibriumHoldsAtSpeedWithSpinningWheels) {
  StaticEquilibriumOptions options;
  options.forward_speed = 10.0;
  const StaticEquilibrium eq = solve_static_equilibrium(model_, data_, options);
  ASSERT_TRUE(eq.converged);
  ASSERT_EQ(evaluate(model_, data_, eq.z, eq.z_dot, kFlat), EvaluationStatus::kOk);
  EXPECT_LT(data_.z_ddot.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_GT(eq.z_dot[Coord::spin(0)], 30.0);  // v / r_l
}

TEST_F(VehicleModelTest, VelocityProblemEqualsFiniteDifferenceOfThePositionProblem) {
  GenVec z, z_dot;
  moving_state(&z, &z_dot);
  ASSERT_EQ(evaluate(model_, data_, z, z_dot, kFlat, EvaluationLevel::kVelocity), EvaluationStatus::kOk);
  // R_i = d x_i / d z, the four corners stacked (4 x 18 rows).
  Eigen::MatrixXd r(4 * kCornerCoords, kDof);
  for (int i = 0; i < 4; ++i) r.middleRows(i * kCornerCoords, kCornerCoords) = data_.corners[i].r;
  const math::JacobianCheckResult check = math::check_jacobian(
      [&](const Eigen::VectorXd& zv) {
        Eigen::VectorXd x = Eigen::VectorXd::Constant(4 * kCornerCoords, kNaN);  // NaN if it fails
        if (evaluate(model_, data_, zv, z_dot, kFlat, EvaluationLevel::kPosition) == EvaluationStatus::kOk)
          for (int i = 0; i < 4; ++i) x.segment(i * kCornerCoords, kCornerCoords) = data_.corners[i].x;
        return x;
      },
      z, r, {1.0, kFdRelTol});
  math::record_jacobian_error(check);
  EXPECT_TRUE(math::jacobian_matches(check));
}

TEST_F(VehicleModelTest, MotionRatioAtDesignEqualsFiniteDifference) {
  // Design position: chassis CG at the origin, wheel centres at their design heights.
  GenVec z = GenVec::Zero();
  for (int i = 0; i < 4; ++i) z[Coord::wheel_z(i)] = model_.corner(i).design_wheel_height;
  data_.reset(model_);
  ASSERT_EQ(evaluate(model_, data_, z, GenVec::Zero(), kFlat, EvaluationLevel::kVelocity), EvaluationStatus::kOk);
  Eigen::MatrixXd ratio(4, 1);
  for (int i = 0; i < 4; ++i) ratio(i, 0) = data_.corners[i].r(CornerIndex::kDl, Coord::kZ);
  // d dl_i / d z_CG with the wheels held, purely relative: the scale is below every ratio.
  const math::JacobianCheckResult check = math::check_jacobian(
      [&](const Eigen::VectorXd& z_cg) {
        GenVec zv = z;
        zv[Coord::kZ] = z_cg[0];
        Eigen::VectorXd lengths = Eigen::VectorXd::Constant(4, kNaN);
        if (evaluate(model_, data_, zv, GenVec::Zero(), kFlat, EvaluationLevel::kPosition) == EvaluationStatus::kOk)
          for (int i = 0; i < 4; ++i) lengths[i] = data_.corners[i].strut_length;
        return lengths;
      },
      z.segment<1>(Coord::kZ), ratio, {0.3, 1e-8});
  math::record_jacobian_error(check);
  EXPECT_TRUE(math::jacobian_matches(check));
  for (int i = 0; i < 4; ++i) {
    EXPECT_GT(ratio(i, 0), 0.3) << vehicle::kCornerNames[i];  // chassis up with wheel held: strut extends
    EXPECT_LT(ratio(i, 0), 0.8);
  }
  EXPECT_DOUBLE_EQ(ratio(0, 0), ratio(1, 0));
}

TEST_F(VehicleModelTest, AccelerationProblemEqualsFiniteDifferenceOfTheVelocityProblem) {
  // R_dot z_dot = d/ds [R(z + s z_dot) z_dot] at s = 0: a Jacobian with one column.
  GenVec z, z_dot;
  moving_state(&z, &z_dot);
  ASSERT_EQ(evaluate(model_, data_, z, z_dot, kFlat), EvaluationStatus::kOk);
  Eigen::MatrixXd bias(4 * kCornerCoords, 1);
  for (int i = 0; i < 4; ++i) bias.block(i * kCornerCoords, 0, kCornerCoords, 1) = data_.corners[i].x_ddot_bias;
  const math::JacobianCheckResult check = math::check_jacobian(
      [&](const Eigen::VectorXd& s) {
        Eigen::VectorXd x_dot = Eigen::VectorXd::Constant(4 * kCornerCoords, kNaN);
        if (evaluate(model_, data_, z + s[0] * z_dot, z_dot, kFlat, EvaluationLevel::kVelocity) ==
            EvaluationStatus::kOk)
          for (int i = 0; i < 4; ++i) x_dot.segment(i * kCornerCoords, kCornerCoords) = data_.corners[i].x_dot;
        return x_dot;
      },
      Eigen::VectorXd::Zero(1), bias, {1.0, kFdRelTol});
  math::record_jacobian_error(check);
  EXPECT_TRUE(math::jacobian_matches(check));
}

TEST_F(VehicleModelTest, MassMatrixIsSymmetricPositiveDefiniteAndCarriesTheTotalMass) {
  GenVec z, z_dot;
  moving_state(&z, &z_dot);
  ASSERT_EQ(evaluate(model_, data_, z, z_dot, kFlat), EvaluationStatus::kOk);
  const GenMat& m = data_.mass_matrix;
  EXPECT_LT((m - m.transpose()).cwiseAbs().maxCoeff(), 1e-9 * m.cwiseAbs().maxCoeff());
  Eigen::SelfAdjointEigenSolver<GenMat> eig(m);
  EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  // Translating the whole vehicle in x or y moves every body with it.
  EXPECT_NEAR(m(Coord::kX, Coord::kX), model_.parameters().total_mass(), 1e-9);
  EXPECT_NEAR(m(Coord::kY, Coord::kY), model_.parameters().total_mass(), 1e-9);
  // The spin inertia sits on the spin diagonal.
  EXPECT_NEAR(m(Coord::spin(0), Coord::spin(0)), model_.parameters().front.wheel.moments.y(), 1e-9);
}

TEST_F(VehicleModelTest, KineticEnergyOfARigidTranslation) {
  GenVec z_dot = GenVec::Zero();
  z_dot[Coord::kX] = 7.5;
  ASSERT_EQ(evaluate(model_, data_, equilibrium_.z, z_dot, kFlat), EvaluationStatus::kOk);
  EXPECT_NEAR(data_.kinetic_energy, 0.5 * model_.parameters().total_mass() * 7.5 * 7.5, 1e-8);
  EXPECT_LT(data_.force_velocity.cwiseAbs().maxCoeff(), 1e-9);  // no Coriolis terms
}

TEST_F(VehicleModelTest, GeneralizedForcesArePowerConsistent) {
  // The strut generalized force does the power F_s * dl_dot: Q_s . z_dot = sum F_s,i dl_dot,i.
  GenVec z, z_dot;
  moving_state(&z, &z_dot);
  ASSERT_EQ(evaluate(model_, data_, z, z_dot, kFlat), EvaluationStatus::kOk);
  double power = 0.0;
  for (const auto& c : data_.corners) power += c.strut_force * c.strut_rate;
  EXPECT_NEAR(data_.force_strut.dot(z_dot), power, 1e-9 * std::abs(power));
  // Velocity-dependent forces do no work: z_dot . (Q_v + d/dt(M) z_dot / 2) = 0 is the
  // Lagrangian identity; checked in the energy-conservation test of simulator_test.
}

}  // namespace
}  // namespace ridesense::multibody
