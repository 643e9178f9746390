#include "multibody/corner_kinematics.h"

#include <cstring>

#include <gtest/gtest.h>

#include "math/test/jacobian_expect.h"
#include "multibody/vehicle_model.h"
#include "paper_vehicle.h"

namespace ridesense::multibody {
namespace {

constexpr double kResidualTol = 1e-12;  // [m]
constexpr double kFdRelTol = 1e-6;      // math::check_jacobian's error (scale 1) against central differences

class CornerKinematics : public ::testing::TestWithParam<int> {
 protected:
  CornerKinematics() : model_(testing::paper_vehicle()) {}
  const CornerGeometry& geometry() const { return model_.corner(GetParam()); }
  DrivingVec design_driving() const { return driving_vector(model_, GetParam(), design_z()); }
  GenVec design_z() const {
    GenVec z = GenVec::Zero();
    z[Coord::wheel_z(GetParam())] = geometry().design_wheel_height;
    return z;
  }
  /// An off-design, off-manifold point (x, p) and the Jacobians there (every structural entry
  /// of Phi_x and Phi_p non-zero).
  void off_design_jacobians(CornerVec* x, DrivingVec* p, CornerJac* phi_x, DrivingJac* phi_p) const {
    *x = geometry().design_coordinates;
    *p = design_driving();
    for (int k = 0; k < kCornerCoords; ++k) (*x)[k] += 0.003 * std::sin(1.0 + k);
    for (int k = 0; k < kCornerDriving; ++k) (*p)[k] += 0.002 * std::cos(2.0 + k);
    corner_constraint_jacobians(geometry(), *x, *p, phi_x, phi_p);
  }
  VehicleModel model_;
};

TEST_P(CornerKinematics, DesignConfigurationSatisfiesTheConstraints) {
  const CornerVec phi = corner_constraints(geometry(), geometry().design_coordinates, design_driving());
  EXPECT_LT(phi.cwiseAbs().maxCoeff(), kResidualTol);
}

TEST_P(CornerKinematics, OneDegreeOfFreedomPerCorner) {
  CornerJac phi_x;
  DrivingJac phi_p;
  corner_constraint_jacobians(geometry(), geometry().design_coordinates, design_driving(), &phi_x, &phi_p);
  Eigen::FullPivLU<CornerJac> lu(phi_x);
  EXPECT_EQ(lu.rank(), kCornerCoords);  // 18 equations fix 18 dependent coordinates given z_i
  const Eigen::JacobiSVD<CornerJac> svd(phi_x);
  const double condition = svd.singularValues()(0) / svd.singularValues()(kCornerCoords - 1);
  RecordProperty("condition_number", std::to_string(condition));
  EXPECT_LT(condition, 1e4);
}

TEST_P(CornerKinematics, JacobiansEqualCentralDifferences) {
  // An off-design, off-manifold point: the Jacobians are exact everywhere.
  CornerVec x;
  DrivingVec p;
  CornerJac phi_x;
  DrivingJac phi_p;
  off_design_jacobians(&x, &p, &phi_x, &phi_p);
  const math::JacobianCheckResult wrt_x = math::check_jacobian(
      [&](const Eigen::VectorXd& xv) -> Eigen::VectorXd { return corner_constraints(geometry(), xv, p); }, x,
      phi_x, {1.0, kFdRelTol});
  const math::JacobianCheckResult wrt_p = math::check_jacobian(
      [&](const Eigen::VectorXd& pv) -> Eigen::VectorXd { return corner_constraints(geometry(), x, pv); }, p,
      phi_p, {1.0, kFdRelTol});
  math::record_jacobian_error(wrt_x, "max_relative_error_phi_x");
  math::record_jacobian_error(wrt_p, "max_relative_error_phi_p");
  EXPECT_TRUE(math::jacobian_matches(wrt_x)) << "Phi_x";
  EXPECT_TRUE(math::jacobian_matches(wrt_p)) << "Phi_p";
}

TEST_P(CornerKinematics, AccelerationBiasIsTheSecondDerivativeAlongAStraightPath) {
  // gamma = d2/ds2 Phi(x + s x_dot, p + s p_dot) at s = 0; the constraints are quadratic, so
  // the second central difference is exact up to round-off.
  const CornerVec x = geometry().design_coordinates;
  const DrivingVec p = design_driving();
  CornerVec xd;
  DrivingVec pd;
  for (int k = 0; k < kCornerCoords; ++k) xd[k] = 0.3 * std::sin(0.7 * k + 0.2);
  for (int k = 0; k < kCornerDriving; ++k) pd[k] = 0.2 * std::cos(0.9 * k + 0.1);
  const double h = 1e-3;
  const CornerVec fd = (corner_constraints(geometry(), x + h * xd, p + h * pd) -
                        2.0 * corner_constraints(geometry(), x, p) +
                        corner_constraints(geometry(), x - h * xd, p - h * pd)) / (h * h);
  const CornerVec gamma = corner_acceleration_bias(geometry(), x, p, xd, pd);
  EXPECT_LT((fd - gamma).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_GT(gamma.cwiseAbs().maxCoeff(), 1e-3);  // not trivially zero
}

TEST_P(CornerKinematics, PositionProblemConvergesFromAPerturbedStart) {
  DrivingVec p = design_driving();
  p[DrivingIndex::kWz] += 0.04;  // 4 cm bump travel
  CornerVec x = geometry().design_coordinates;
  CornerLu lu;
  CornerJac phi_x;
  DrivingJac phi_p;
  const PositionSolve solve = solve_corner_position(geometry(), p, &x, &lu, &phi_x, &phi_p);
  ASSERT_TRUE(solve.converged);
  EXPECT_LE(solve.iterations, 8);
  EXPECT_LT(corner_constraints(geometry(), x, p).cwiseAbs().maxCoeff(), kResidualTol);
  EXPECT_LT(x[CornerIndex::kDl], geometry().design_strut_length);  // bump travel shortens the strut
}

// driving_product reads only the entries Phi_p can hold; at an off-design point (every such
// entry non-zero) it gives the bits of the dense product, and every entry it leaves out is zero.
TEST_P(CornerKinematics, DrivingProductIsTheDenseProductBitForBit) {
  CornerVec x;
  DrivingVec p;
  CornerJac phi_x;
  DrivingJac phi_p;
  off_design_jacobians(&x, &p, &phi_x, &phi_p);
  DrivingVec v;
  for (int k = 0; k < kCornerDriving; ++k) v[k] = std::sin(0.9 * k + 0.4) * (1.0 + k);
  const CornerVec dense = phi_p * v;
  const CornerVec sparse = driving_product(phi_p, v);
  for (int r = 0; r < kCornerCoords; ++r) {
    EXPECT_EQ(std::memcmp(&dense[r], &sparse[r], sizeof(double)), 0) << "row " << r;
    DrivingVec unit = DrivingVec::Zero();
    for (int c = 0; c < kCornerDriving; ++c) {
      unit.setZero();
      unit[c] = 1.0;
      // A column left out of a row must be zero in Phi_p: driving_product(e_c) = Phi_p e_c.
      EXPECT_EQ(driving_product(phi_p, unit)[r], phi_p(r, c)) << "row " << r << " column " << c;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllCorners, CornerKinematics, ::testing::Values(0, 1, 2, 3),
                         [](const auto& info) { return std::string(vehicle::kCornerNames[info.param]); });

}  // namespace
}  // namespace ridesense::multibody
