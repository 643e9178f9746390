#include "reduced/reduced_model.h"

#include <cmath>
#include <map>

#include <gtest/gtest.h>

#include "io/config_loader.h"
#include "math/test/jacobian_expect.h"
#include "multibody/simulator.h"
#include "reduced/open_loop.h"
#include "reduced_fit/fit.h"

namespace ridesense::reduced {
namespace {

using S = StateIndex;

class ReducedModelTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const auto vehicle = io::load_vehicle(std::string(RIDESENSE_SOURCE_DIR) + "/configs/vehicle.yaml");
    multibody_ = new multibody::VehicleModel(vehicle.parameters);
    fit_ = new FitResult(fit_reduced_model(*multibody_));
  }
  static void TearDownTestSuite() {
    delete fit_;
    delete multibody_;
  }
  /// A state in contact, away from equilibrium, with every rate non-zero.
  static StateVec moving_state(const ReducedModel& model) {
    StateVec x = model.static_state();
    for (int k = 0; k < kStateSize; ++k) x[k] += 0.002 * std::sin(1.1 * k + 0.3);
    for (int k = 0; k < 7; ++k) x[S::kZDot + k] = 0.1 * std::cos(0.7 * k);
    return x;
  }
  static multibody::VehicleModel* multibody_;
  static FitResult* fit_;
};
multibody::VehicleModel* ReducedModelTest::multibody_ = nullptr;
FitResult* ReducedModelTest::fit_ = nullptr;

TEST_F(ReducedModelTest, PolynomialsReproduceTheMultibodySamples) {
  // Second-order polynomials over +-8 cm of travel. The chassis-wheel entries of M^-1 are small
  // and change sign, so errors are measured against each quantity's largest magnitude over the
  // sweep; the motion ratio against its own value.
  std::map<std::pair<int, std::string>, double> largest;
  for (const FitSample& s : fit_->samples) {
    double& l = largest[{s.corner, s.quantity}];
    l = std::max(l, std::abs(s.multibody));
  }
  std::map<std::pair<int, std::string>, double> worst;
  for (const FitSample& s : fit_->samples) {
    double& w = worst[{s.corner, s.quantity}];
    w = std::max(w, std::abs(s.polynomial - s.multibody) / largest[{s.corner, s.quantity}]);
  }
  for (const auto& [key, relative] : worst) {
    // Stated tolerances of a second-order fit over +-8 cm (a wrong entry, centre or sign gives
    // errors of order 1): MR 0.2 %, wheel diagonal of M^-1 0.5 %, chassis-wheel couplings 5 %.
    const double tol = key.second == "motion_ratio" ? 2e-3 : key.second == "minv_wheel" ? 5e-3 : 5e-2;
    EXPECT_LT(relative, tol) << vehicle::kCornerNames[key.first] << " " << key.second;
    RecordProperty(std::string(vehicle::kCornerNames[key.first]) + "_" + key.second + "_max_relative_error",
                   std::to_string(relative));
  }
  EXPECT_EQ(worst.size(), 20u);  // 4 corners x 5 quantities
}

TEST_F(ReducedModelTest, StaticEquilibriumHasZeroAccelerations) {
  const ReducedModel model(fit_->parameters);
  ModelDerivatives d;
  const StateVec x = model.static_state();
  model.accelerations(x, &d);
  model.strut_rates(x, &d);
  EXPECT_LT(d.z_ddot.cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(d.dl_dot.cwiseAbs().maxCoeff(), 1e-15);
  // The constraint surrogate returns the static strut length at static equilibrium.
  for (int i = 0; i < 4; ++i)
    EXPECT_NEAR(model.constraint_strut_length(i, model.parameters().z_static),
                model.parameters().corners[i].strut_length_static, 1e-4);
}

TEST_F(ReducedModelTest, JacobiansEqualCentralDifferences) {
  const ReducedModel model(fit_->parameters);
  const StateVec x = moving_state(model);
  ModelDerivatives exact;
  model.accelerations(x, &exact, true);
  model.strut_rates(x, &exact, true);
  // z_ddot (7 rows) and dl_dot (4 rows) stacked, against the 30 states.
  Eigen::MatrixXd jacobian(11, kStateSize);
  jacobian << exact.z_ddot_jacobian, exact.dl_dot_jacobian;
  const math::JacobianCheckResult check = math::check_jacobian(
      [&](const Eigen::VectorXd& xv) {
        ModelDerivatives d;
        model.accelerations(xv, &d);
        model.strut_rates(xv, &d);
        Eigen::VectorXd rates(11);
        rates << d.z_ddot, d.dl_dot;
        return rates;
      },
      x, jacobian, {1.0, 1e-6});
  math::record_jacobian_error(check);
  EXPECT_TRUE(math::jacobian_matches(check));
  // f* gradient.
  for (int i = 0; i < 4; ++i) {
    const Vec7 z = x.segment<7>(S::kZ);
    Vec7 grad;
    model.constraint_strut_length(i, z, &grad);
    const math::JacobianCheckResult gradient = math::check_jacobian(
        [&](const Eigen::VectorXd& zv) { return Eigen::VectorXd::Constant(1, model.constraint_strut_length(i, zv)); },
        z, grad.transpose(), {1.0, 1e-7});
    math::record_jacobian_error(gradient, std::string(vehicle::kCornerNames[i]) + "_f_star_gradient_max_error");
    EXPECT_TRUE(math::jacobian_matches(gradient)) << vehicle::kCornerNames[i];
  }
}

TEST_F(ReducedModelTest, ConstraintSurrogateIsAccurateOverItsDomain) {
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT(fit_->residuals[i].constraint_max, 2e-3) << vehicle::kCornerNames[i];
    EXPECT_EQ(fit_->residuals[i].constraint_failed_samples, 0);
    EXPECT_GT(fit_->parameters.corners[i].constraint_residual_variance, 0.0);
  }
}

TEST_F(ReducedModelTest, OneCentimetreBumpAgreesWithTheMultibodyModel) {
  vehicle::Scenario s;
  s.speed = 7.5;
  s.shape = vehicle::ObstacleShape::kBump;
  s.height = 0.01;
  s.length = 1.0;
  s.side = vehicle::ObstacleSide::kLeft;
  s.obstacle_time = 0.3;
  s.duration = 2.0;
  const multibody::SimulationResult ref = multibody::simulate_scenario(*multibody_, s, {});
  ASSERT_TRUE(ref.ok) << ref.error;
  const ReducedModel model(fit_->parameters);
  const vehicle::RoadInput road(s, multibody_->parameters().wheelbase());
  const OpenLoopTrajectory red = simulate_open_loop(model, road, s.duration);
  ASSERT_EQ(red.state.size(), ref.samples.size());
  double err_z = 0, err_roll = 0, err_pitch = 0, err_dl = 0, range_dl = 0;
  for (std::size_t k = 0; k < red.state.size(); ++k) {
    const auto& r = ref.samples[k];
    const StateVec& x = red.state[k];
    err_z = std::max(err_z, std::abs(x[S::kZ + 0] - r.z[multibody::Coord::kZ]));
    err_roll = std::max(err_roll, std::abs(x[S::kZ + 1] - r.z[multibody::Coord::kRoll]));
    err_pitch = std::max(err_pitch, std::abs(x[S::kZ + 2] - r.z[multibody::Coord::kPitch]));
    for (int i = 0; i < 4; ++i) {
      err_dl = std::max(err_dl, std::abs(x[S::kDl + i] - r.strut_length[i]));
      range_dl = std::max(range_dl, std::abs(r.strut_length[i] - ref.samples[0].strut_length[i]));
    }
  }
  RecordProperty("max_error_z_cg_m", std::to_string(err_z));
  RecordProperty("max_error_dl_m", std::to_string(err_dl));
  EXPECT_GT(range_dl, 3e-3);          // the bump did excite the suspension
  EXPECT_LT(err_dl, 0.05 * range_dl);  // within 5 % of the motion
  EXPECT_LT(err_z, 2e-4);
  EXPECT_LT(err_roll, 5e-4);
  EXPECT_LT(err_pitch, 3e-4);
}

}  // namespace
}  // namespace ridesense::reduced
