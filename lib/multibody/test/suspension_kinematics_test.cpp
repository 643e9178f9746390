#include "multibody/suspension_kinematics.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "math/test/jacobian_expect.h"
#include "multibody/chassis_kinematics.h"
#include "math/demand.h"
#include "multibody/static_equilibrium.h"
#include "paper_vehicle.h"

namespace ridesense::multibody {
namespace {

constexpr double kLengthTol = 1e-12;      // [m] position problem solved to ~1e-13 m
constexpr double kFdRelTol = 1e-6;        // central difference vs R matrix (math::check_jacobian)
constexpr double kFdScale = 0.1;          // below every |d dl / d travel|: a purely relative error
constexpr double kSecondPoint = 0.01;     // [m] from the first point of a two-point sweep
constexpr double kIdentityTol = 1e-9;     // eq. 26 and M M^-1 = I
constexpr double kSymmetryRelTol = 1e-12; // M symmetric up to round-off
constexpr double kTravel = 0.05;          // [m] +-5 cm sweep

class SuspensionKinematicsTest : public ::testing::Test {
 protected:
  SuspensionKinematicsTest() : model_(testing::paper_vehicle()), data_(model_) {
    equilibrium_ = solve_static_equilibrium(model_, data_);
  }
  VehicleModel model_;
  VehicleData data_;  // holds the evaluation at the static equilibrium
  StaticEquilibrium equilibrium_;
};

TEST_F(SuspensionKinematicsTest, ZeroTravelIsTheStaticEquilibrium) {
  ASSERT_TRUE(equilibrium_.converged);
  for (int i = 0; i < 4; ++i) {
    const auto sweep = sweep_corner_travel(model_, equilibrium_, i, -kTravel, kTravel, 11);
    ASSERT_EQ(sweep.size(), 11u);
    const CornerTravelPoint& p = sweep[5];
    EXPECT_EQ(p.travel, 0.0);
    EXPECT_NEAR(p.strut_length, data_.corners[i].strut_length, kLengthTol) << i;
    EXPECT_NEAR(p.wheel_centre_lateral_shift, 0.0, kLengthTol) << i;
    EXPECT_NEAR(p.wheel_centre_longitudinal_shift, 0.0, kLengthTol) << i;
    EXPECT_NEAR(p.camber_change, 0.0, kLengthTol) << i;
    EXPECT_NEAR(p.motion_ratio, data_.corners[i].r(CornerIndex::kDl, Coord::kZ), 1e-12) << i;
    EXPECT_EQ(sweep.front().travel, -kTravel);
    EXPECT_EQ(sweep.back().travel, kTravel);
  }
}

TEST_F(SuspensionKinematicsTest, MotionRatioIsTheFiniteDifferenceOfStrutLengthOverTravel) {
  ASSERT_TRUE(equilibrium_.converged);
  // The sweep's first point at `travel` (a sweep has at least two points; the first does not
  // depend on the second: see sweep_corner_travel).
  auto point_at = [&](int corner, double travel) {
    return sweep_corner_travel(model_, equilibrium_, corner, travel, travel + kSecondPoint, 2).front();
  };
  math::JacobianCheckResult worst_fd;
  worst_fd.worst.error = -1.0;
  double worst_eq26 = 0.0;
  for (int i = 0; i < 4; ++i) {
    for (double t0 : {-0.06, -0.02, 0.0, 0.03, 0.06}) {
      const CornerTravelPoint mid = point_at(i, t0);
      ASSERT_GT(std::abs(mid.wheel_rate_ratio), kFdScale) << "corner " << i << " travel " << t0;
      const math::JacobianCheckResult check = math::check_jacobian(
          [&](const Eigen::VectorXd& t) { return Eigen::VectorXd::Constant(1, point_at(i, t[0]).strut_length); },
          Eigen::VectorXd::Constant(1, t0), Eigen::MatrixXd::Constant(1, 1, mid.wheel_rate_ratio),
          {kFdScale, kFdRelTol});
      if (check.worst.error > worst_fd.worst.error) worst_fd = check;
      EXPECT_TRUE(math::jacobian_matches(check)) << "corner " << i << " travel " << t0;
      // eq. 26: with the attitude fixed, moving the wheel up is moving the chassis down.
      const double eq26 = std::abs(mid.wheel_rate_ratio + mid.motion_ratio);
      worst_eq26 = std::max(worst_eq26, eq26);
      EXPECT_LT(eq26, kIdentityTol) << "corner " << i << " travel " << t0;
      EXPECT_NEAR(-check.numeric(0, 0), mid.motion_ratio, kFdRelTol * std::abs(mid.motion_ratio));
    }
  }
  math::record_jacobian_error(worst_fd, "max_fd_relative_error");
  RecordProperty("max_eq26_error", std::to_string(worst_eq26));
}

TEST_F(SuspensionKinematicsTest, LeverArmsAreTheWheelCentreArms) {
  // dl depends only on the wheel centre's height in the chassis frame: with W_z held in the
  // world, d dl/d phi : d dl/d z_CG = d W_z/d phi : d W_z/d z_CG (at fixed mechanism), which
  // with roll = yaw = 0 is cos(theta) (W_y - y_G) for a_i and -(W_x - x_G) for b_i.
  ASSERT_TRUE(equilibrium_.converged);
  const double pitch = equilibrium_.z[Coord::kPitch];
  for (int i = 0; i < 4; ++i) {
    const auto sweep = sweep_corner_travel(model_, equilibrium_, i, -kTravel, kTravel, 5);
    GenVec z = equilibrium_.z;
    for (const CornerTravelPoint& p : sweep) {
      z[Coord::wheel_z(i)] = equilibrium_.z[Coord::wheel_z(i)] + p.travel;
      ASSERT_EQ(evaluate(model_, data_, z, GenVec::Zero(), {}, EvaluationLevel::kPosition),
                EvaluationStatus::kOk);
      const CornerVec& x = data_.corners[i].x;
      EXPECT_NEAR(p.roll_lever,
                  std::cos(pitch) * (x[CornerIndex::kWy] - equilibrium_.z[Coord::kY]), 1e-9);
      EXPECT_NEAR(p.pitch_lever, -(x[CornerIndex::kWx] - equilibrium_.z[Coord::kX]), 1e-9);
    }
    // Signs in the ISO frame: left a > 0, front b < 0.
    EXPECT_EQ(sweep[2].roll_lever > 0.0, vehicle::is_left(i)) << i;
    EXPECT_EQ(sweep[2].pitch_lever < 0.0, vehicle::is_front(i)) << i;
  }
}

TEST_F(SuspensionKinematicsTest, BumpShortensTheStrutMonotonically) {
  ASSERT_TRUE(equilibrium_.converged);
  for (int i = 0; i < 4; ++i) {
    const auto sweep = sweep_corner_travel(model_, equilibrium_, i, -kTravel, kTravel, 41);
    for (size_t k = 1; k < sweep.size(); ++k) {
      EXPECT_LT(sweep[k].strut_length, sweep[k - 1].strut_length) << "corner " << i << " k " << k;
      EXPECT_GT(sweep[k].motion_ratio, 0.0);
    }
  }
}

TEST_F(SuspensionKinematicsTest, LeftAndRightCornersMirrorEachOther) {
  ASSERT_TRUE(equilibrium_.converged);
  for (int left : {0, 2}) {
    const auto l = sweep_corner_travel(model_, equilibrium_, left, -kTravel, kTravel, 11);
    const auto r = sweep_corner_travel(model_, equilibrium_, left + 1, -kTravel, kTravel, 11);
    for (size_t k = 0; k < l.size(); ++k) {
      EXPECT_NEAR(l[k].strut_length, r[k].strut_length, kLengthTol);
      EXPECT_NEAR(l[k].motion_ratio, r[k].motion_ratio, 1e-10);
      EXPECT_NEAR(l[k].roll_lever, -r[k].roll_lever, 1e-10);
      EXPECT_NEAR(l[k].pitch_lever, r[k].pitch_lever, 1e-10);
      EXPECT_NEAR(l[k].wheel_centre_lateral_shift, -r[k].wheel_centre_lateral_shift, kLengthTol);
      EXPECT_NEAR(l[k].wheel_centre_longitudinal_shift, r[k].wheel_centre_longitudinal_shift,
                  kLengthTol);
      EXPECT_NEAR(l[k].camber_change, -r[k].camber_change, 1e-10);
    }
    // The shift is real (not trivially zero on both sides), with opposite world-y signs.
    EXPECT_GT(std::abs(l.back().wheel_centre_lateral_shift), 1e-4);
    EXPECT_LT(l.back().wheel_centre_lateral_shift * r.back().wheel_centre_lateral_shift, 0.0);
    EXPECT_LT(l.front().wheel_centre_lateral_shift * r.front().wheel_centre_lateral_shift, 0.0);
  }
}

TEST_F(SuspensionKinematicsTest, MassMatrixIsSymmetricAndInverted) {
  ASSERT_TRUE(equilibrium_.converged);
  const auto sweep = sweep_corner_travel(model_, equilibrium_, 2, -0.08, 0.08, 5);
  for (const CornerTravelPoint& p : sweep) {
    const double scale = p.mass_matrix.cwiseAbs().maxCoeff();
    EXPECT_LT((p.mass_matrix - p.mass_matrix.transpose()).cwiseAbs().maxCoeff(),
              kSymmetryRelTol * scale);
    EXPECT_LT((p.mass_matrix * p.mass_matrix_inverse - GenMat::Identity()).cwiseAbs().maxCoeff(),
              kIdentityTol);
    EXPECT_LT((p.mass_matrix_inverse * p.mass_matrix - GenMat::Identity()).cwiseAbs().maxCoeff(),
              kIdentityTol);
  }
  // The corner's own entries vary with its travel; the chassis mass entry does not.
  const int zi = Coord::wheel_z(2);
  EXPECT_NE(sweep.front().mass_matrix(zi, Coord::kZ), sweep.back().mass_matrix(zi, Coord::kZ));
  // Every body's mass centre follows a chassis x translation one to one.
  for (const CornerTravelPoint& p : sweep)
    EXPECT_NEAR(p.mass_matrix(Coord::kX, Coord::kX), model_.parameters().total_mass(), 1e-9);
}

TEST_F(SuspensionKinematicsTest, TravelBeyondTheMechanismThrowsNamingTheCorner) {
  ASSERT_TRUE(equilibrium_.converged);
  for (int i = 0; i < 4; ++i) {
    try {
      sweep_corner_travel(model_, equilibrium_, i, 0.9, 1.0, 2);
      ADD_FAILURE() << "no exception for corner " << i;
    } catch (const std::runtime_error& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(std::string("corner ") + vehicle::kCornerNames[i]),
                std::string::npos)
          << message;
      EXPECT_NE(message.find("travel"), std::string::npos) << message;
    }
  }
}

TEST_F(SuspensionKinematicsTest, BadArgumentsAreRejected) {
  EXPECT_THROW(sweep_corner_travel(model_, equilibrium_, 4, -0.01, 0.01, 3), InternalError);
  EXPECT_THROW(sweep_corner_travel(model_, equilibrium_, 0, -0.01, 0.01, 1), std::invalid_argument);
  EXPECT_THROW(sweep_corner_travel(model_, equilibrium_, 0, 0.01, -0.01, 3), std::invalid_argument);
  StaticEquilibrium unconverged = equilibrium_;
  unconverged.converged = false;
  EXPECT_THROW(sweep_corner_travel(model_, unconverged, 0, -0.01, 0.01, 3), std::invalid_argument);
}

}  // namespace
}  // namespace ridesense::multibody
