#include "multibody/vehicle_model.h"

#include <algorithm>
#include <cmath>


#include "multibody/chassis_kinematics.h"
#include "vehicle/tyre_contact.h"

namespace ridesense::multibody {
namespace {

using I = CornerIndex;
using vehicle::kNumCorners;

/// Design configuration of a corner carried rigidly by the chassis pose of z: a starting point
/// for the position problem when no warm start is available.
CornerVec design_guess(const CornerGeometry& g, const GenVec& z) {
  const Mat3 rot = chassis_rotation(z[Coord::kRoll], z[Coord::kPitch], z[Coord::kYaw]);
  const Vec3 r = z.segment<3>(Coord::kX);
  const CornerVec& d = g.design_coordinates;
  CornerVec x = d;
  for (int k : {I::kA, I::kB, I::kC, I::kS}) x.segment<3>(k) = r + rot * d.segment<3>(k);
  x.segment<3>(I::kU) = rot * d.segment<3>(I::kU);
  const Vec3 w = r + rot * Vec3(d[I::kWx], d[I::kWy], g.design_wheel_height);
  x[I::kWx] = w.x();
  x[I::kWy] = w.y();
  return x;
}

/// x with the points (A, B, C, S, W) moved by `offset` [m]; u and dl unchanged.
CornerVec shift_points(const CornerVec& x, const Vec3& offset) {
  CornerVec y = x;
  for (int k : {I::kA, I::kB, I::kC, I::kS}) y.segment<3>(k) += offset;
  y[I::kWx] += offset.x();
  y[I::kWy] += offset.y();
  return y;
}

Mat3 upright_basis(const CornerVec& x);

/// True if x is the assembly branch of the design: the axle points the way the design axle,
/// carried by the chassis, points, and the upright basis keeps its handedness. The position
/// problem has other (mirror) solutions that a Newton step from a poor start could reach.
bool same_assembly(const CornerGeometry& g, const CornerVec& x, const Mat3& chassis_rot) {
  const Vec3 u_design = chassis_rot * g.design_coordinates.segment<3>(I::kU);
  const double det0 = g.design_upright_basis.determinant();
  return x.segment<3>(I::kU).dot(u_design) > 0.5 && upright_basis(x).determinant() * det0 > 0.0;
}

Mat3 upright_basis(const CornerVec& x) {
  Mat3 e;
  e << x.segment<3>(I::kB) - x.segment<3>(I::kA), x.segment<3>(I::kC) - x.segment<3>(I::kA),
      x.segment<3>(I::kU);
  return e;
}


/// Elastic energy of a corner [J]: spring (eq. 7), end-stops if enabled, tyre (eq. 6).
double elastic_energy(const vehicle::AxleParameters& axle, const CornerGeometry& g,
                      const CornerState& cs) {
  const double stretch = cs.strut_length - axle.spring_natural_length;
  double e = 0.5 * axle.spring_stiffness * stretch * stretch;
  if (axle.end_stops.enabled) e += axle.end_stops.energy(cs.strut_length, g.design_coordinates[I::kDl]);
  const double deflection = axle.tyre_unloaded_radius - cs.loaded_radius;
  if (deflection > 0.0) e += 0.5 * axle.tyre_stiffness * deflection * deflection;
  return e;
}

/// The wheel's contact kinematics for the tangential tyre forces (tyre_horizontal.h): chassis
/// yaw [rad], wheel-centre velocity v_W [m/s], upright angular velocity [rad/s], spin rate
/// [rad/s], axle u (world).
WheelContactKinematics contact_kinematics(double yaw, const Vec3& centre_velocity,
                                          const Vec3& omega_up, double spin_rate, const Vec3& u,
                                          const CornerState& cs) {
  WheelContactKinematics wheel;
  wheel.heading = Vec3(std::cos(yaw), std::sin(yaw), 0.0);
  wheel.centre_velocity = centre_velocity;
  wheel.upright_angular_velocity = omega_up;
  wheel.spin_rate = spin_rate;
  wheel.axle_planar = std::hypot(u.x(), u.y());
  wheel.loaded_radius = cs.loaded_radius;
  wheel.vertical_force = cs.tyre_force;
  return wheel;
}

/// EvaluationLevel::kSample after the corners' velocity problems: the energies and the
/// tangential tyre forces from the body velocities (x_dot), as evaluate() forms them from R at
/// kDynamics. Kinetic energy: sum over the bodies of 1/2 m |v|^2 + 1/2 omega^T I omega, the
/// quadratic form 1/2 z_dot^T M z_dot without forming M.
void sample_bodies(const VehicleModel& model, VehicleData& data, const GenVec& z,
                   const GenVec& z_dot, const Mat3& rot, const Vec3& omega,
                   const TyreDeflections* deflections) {
  const vehicle::VehicleParameters& par = model.parameters();
  const double gravity = par.gravity;
  const double yaw = z[Coord::kYaw];
  double kinetic = 0.0, potential = 0.0;
  {
    const double mass = par.chassis.mass;
    const Mat3 inertia = rot * par.chassis.moments.asDiagonal() * rot.transpose();
    kinetic += 0.5 * mass * z_dot.segment<3>(Coord::kX).squaredNorm() + 0.5 * omega.dot(inertia * omega);
    potential += mass * gravity * z[Coord::kZ];
  }
  for (int i = 0; i < kNumCorners; ++i) {
    const CornerGeometry& g = model.corner(i);
    CornerState& cs = data.corners[i];
    const vehicle::AxleParameters& axle = par.axle(i);
    const int zi = Coord::wheel_z(i);
    const Vec3 v_w(cs.x_dot[I::kWx], cs.x_dot[I::kWy], z_dot[zi]);
    const double mass = axle.suspension.mass + axle.wheel.mass;
    kinetic += 0.5 * mass * v_w.squaredNorm();
    potential += mass * gravity * z[zi];
    // Upright: [omega]x = E_dot E^-1, omega = 1/2 sum_k (row k of E^-1) x (column k of E_dot).
    const Mat3 e = upright_basis(cs.x);
    const Mat3 e_inv = e.inverse();
    const Mat3 e_dot = upright_basis(cs.x_dot);
    Vec3 omega_up = Vec3::Zero();
    for (int k = 0; k < 3; ++k) omega_up += 0.5 * e_inv.row(k).transpose().cross(e_dot.col(k));
    const Mat3 rot_up = e * g.design_upright_basis.inverse();
    const Mat3 inertia_up = rot_up * axle.suspension.moments.asDiagonal() * rot_up.transpose();
    kinetic += 0.5 * omega_up.dot(inertia_up * omega_up);
    // Wheel: omega_w = omega_up + spin_rate u, axisymmetric about u.
    const Vec3 u = cs.x.segment<3>(I::kU);
    const double spin_rate = z_dot[Coord::spin(i)];
    const Vec3 omega_wheel = omega_up + spin_rate * u;
    const double i_t = axle.wheel.moments.x(), i_s = axle.wheel.moments.y();
    const Mat3 inertia_wheel = i_t * Mat3::Identity() + (i_s - i_t) * u * u.transpose();
    kinetic += 0.5 * omega_wheel.dot(inertia_wheel * omega_wheel);
    potential += elastic_energy(axle, g, cs);
    if (axle.tyre_horizontal.active()) {
      const WheelContactKinematics wheel = contact_kinematics(yaw, v_w, omega_up, spin_rate, u, cs);
      const Vec2 d = deflections ? (*deflections)[i] : Vec2::Zero();
      cs.horizontal = tyre_horizontal_force(axle.tyre_horizontal, axle.tyre_unloaded_radius, wheel, d);
      potential += cs.horizontal.energy;
    }
  }
  data.kinetic_energy = kinetic;
  data.potential_energy = potential;
}

}  // namespace

const char* to_string(EvaluationStatus status) {
  switch (status) {
    case EvaluationStatus::kOk: return "ok";
    case EvaluationStatus::kPositionProblemFailed: return "position problem did not converge";
    case EvaluationStatus::kMassMatrixSingular: return "mass matrix not positive definite";
    case EvaluationStatus::kNonFinite: return "non-finite value in the dynamics";
  }
  return "?";
}

VehicleModel::VehicleModel(vehicle::VehicleParameters parameters)
    : parameters_(std::move(parameters)) {
  for (int i = 0; i < kNumCorners; ++i) {
    const vehicle::Hardpoints h = parameters_.hardpoints(i);
    corners_[i] = CornerGeometry::from_hardpoints(h);
    design_wheel_centres_[i] = h.wheel_centre;
  }
}

VehicleData::VehicleData(const VehicleModel& model) {
  // Eigen 3.4's LDLT leaves its status uninitialised until compute(): copying a VehicleData
  // before its first dynamics evaluation read it (UndefinedBehaviorSanitizer: "load of value
  // ..., which is not a valid value for type 'ComputationInfo'", mbsim kinematics). Factor the
  // identity once so that every VehicleData is fully initialised.
  mass_factor.compute(GenMat::Identity());
  reset(model);
}

void VehicleData::reset(const VehicleModel& model) {
  const GenVec z = GenVec::Zero();  // warm starts are stored relative to the chassis CG
  for (int i = 0; i < kNumCorners; ++i) {
    warm_start[i] = design_guess(model.corner(i), z);
    corners[i] = CornerState{};
    corners[i].x = warm_start[i];
    lu_valid[i] = false;
  }
  mass_matrix.setZero();
  force_gravity.setZero();
  force_strut.setZero();
  force_tyre.setZero();
  force_tyre_horizontal.setZero();
  force_velocity.setZero();
  force_total.setZero();
  z_ddot.setZero();
}

DrivingVec driving_vector(const VehicleModel& model, int corner, const GenVec& z) {
  const Mat3 rot = chassis_rotation(z[Coord::kRoll], z[Coord::kPitch], z[Coord::kYaw]);
  const Vec3 r = z.segment<3>(Coord::kX);
  const CornerGeometry& g = model.corner(corner);
  DrivingVec p;
  for (int k = 0; k < 6; ++k) p.segment<3>(3 * k) = r + rot * g.chassis_points[k];
  p[DrivingIndex::kWz] = z[Coord::wheel_z(corner)];
  return p;
}

EvaluationStatus evaluate(const VehicleModel& model, VehicleData& data, const GenVec& z,
                          const GenVec& z_dot,
                          const std::array<vehicle::ContactInput, kNumCorners>& road,
                          EvaluationLevel level, const TyreDeflections* deflections) {
  const vehicle::VehicleParameters& par = model.parameters();
  const double roll = z[Coord::kRoll], pitch = z[Coord::kPitch], yaw = z[Coord::kYaw];
  const Mat3 rot = chassis_rotation(roll, pitch, yaw);
  const Mat3 t_map = angular_velocity_map(roll, pitch, yaw);
  const Vec3 omega = t_map * z_dot.segment<3>(Coord::kRoll);
  const Vec3 alpha_bias =
      angular_acceleration_bias(roll, pitch, yaw, z_dot[Coord::kRoll], z_dot[Coord::kPitch],
                                z_dot[Coord::kYaw]);
  data.chassis_angular_velocity = omega;
  data.constraint_residual = 0.0;

  // Steps 1-3 of the workflow, corner by corner.
  Eigen::Matrix<double, kCornerDriving, 1> p_ddot_bias;
  for (int i = 0; i < kNumCorners; ++i) {
    const CornerGeometry& g = model.corner(i);
    CornerState& cs = data.corners[i];
    const DrivingVec p = driving_vector(model, i, z);
    // The warm start is kept relative to the chassis CG, so that the vehicle's travel (tens of
    // metres) does not move the starting point away from the solution.
    CornerVec x = shift_points(data.warm_start[i], z.segment<3>(Coord::kX));
    const bool need_jacobians = level != EvaluationLevel::kPosition;
    auto& lu = data.lu[i];
    PositionSolve solve = solve_corner_position(g, p, &x, &lu, &data.phi_x, &data.phi_p,
                                                data.lu_valid[i], need_jacobians);
    if (!solve.converged || !same_assembly(g, x, rot)) {
      x = design_guess(g, z);
      solve = solve_corner_position(g, p, &x, &lu, &data.phi_x, &data.phi_p, false, need_jacobians);
      if (!solve.converged || !same_assembly(g, x, rot)) {
        data.lu_valid[i] = false;
        return EvaluationStatus::kPositionProblemFailed;
      }
    }
    data.lu_valid[i] = true;
    data.warm_start[i] = shift_points(x, -z.segment<3>(Coord::kX));
    cs.x = x;
    cs.residual = solve.residual;
    cs.newton_iterations = solve.iterations;
    cs.strut_length = x[I::kDl];
    data.constraint_residual = std::max(data.constraint_residual, solve.residual);
    const vehicle::AxleParameters& axle = par.axle(i);
    const double z_i = z[Coord::wheel_z(i)];
    cs.loaded_radius = z_i - road[i].height;
    if (level == EvaluationLevel::kPosition) continue;

    // Velocity problem: p_dot = P_z z_dot, Phi_x x_dot = -Phi_p p_dot. P_z is non-zero only in
    // the chassis columns (chassis point k moves with r_dot - [arm_k]x T eta_dot) and in the
    // corner's own z_i column, so Phi_p P_z is formed block by block for those 7 columns. An
    // output sample (kSample) needs x_dot only: one solve instead of R's seven columns.
    const bool need_r = level != EvaluationLevel::kSample;
    Eigen::Matrix<double, kCornerCoords, 7> phi_p_pz;
    if (need_r) phi_p_pz.setZero();
    DrivingVec p_dot;
    const Vec3 r_dot = z_dot.segment<3>(Coord::kX);
    for (int k = 0; k < 6; ++k) {
      const Vec3 arm = rot * g.chassis_points[k];  // from the CG to the point, world axes
      if (need_r) {
        const auto block = data.phi_p.middleCols<3>(3 * k);
        phi_p_pz.leftCols<3>() += block;
        phi_p_pz.middleCols<3>(3).noalias() -= block.lazyProduct(skew(arm) * t_map);
        p_ddot_bias.segment<3>(3 * k) = alpha_bias.cross(arm) + omega.cross(omega.cross(arm));
      }
      p_dot.segment<3>(3 * k) = r_dot + omega.cross(arm);
    }
    p_dot[DrivingIndex::kWz] = z_dot[Coord::wheel_z(i)];
    if (need_r) {
      phi_p_pz.col(6) = data.phi_p.col(DrivingIndex::kWz);
      p_ddot_bias[DrivingIndex::kWz] = 0.0;
      const Eigen::Matrix<double, kCornerCoords, 7> r7 = -lu.solve(phi_p_pz);
      cs.r.setZero();
      cs.r.leftCols<6>() = r7.leftCols<6>();
      cs.r.col(Coord::wheel_z(i)) = r7.col(6);
      // x_dot = R z_dot over R's non-zero columns (the chassis six, then z_i): summed in the
      // order of the dense product, so the same bits.
      for (int row = 0; row < kCornerCoords; ++row) {
        double s = 0.0;
        for (int c = 0; c < 6; ++c) s += r7(row, c) * z_dot[c];
        cs.x_dot[row] = s + r7(row, 6) * z_dot[Coord::wheel_z(i)];
      }
    } else {
      cs.x_dot = -lu.solve(data.phi_p.lazyProduct(p_dot));  // (coefficient-wise: keeps its sum order)
    }
    cs.strut_rate = cs.x_dot[I::kDl];
    cs.strut_force = -axle.spring_stiffness * (cs.strut_length - axle.spring_natural_length) -
                     axle.spring_damping * cs.strut_rate;
    // End-stops (beyond the paper): added only when enabled, so that a vehicle without them
    // computes exactly the paper's strut force.
    if (axle.end_stops.enabled)
      cs.strut_force += axle.end_stops.strut_force(cs.strut_length, cs.strut_rate,
                                                    g.design_coordinates[I::kDl]);
    cs.contact_function =
        vehicle::tyre_contact_function(axle, cs.loaded_radius, road[i].rate, z_dot[Coord::wheel_z(i)]);
    cs.tyre_force = std::max(0.0, cs.contact_function);
    if (level != EvaluationLevel::kDynamics) continue;

    // Acceleration problem with z_ddot = 0.
    const CornerVec gamma = corner_acceleration_bias(g, x, p, cs.x_dot, p_dot);
    cs.x_ddot_bias = -lu.solve(driving_product(data.phi_p, p_ddot_bias) + gamma);
  }
  if (level == EvaluationLevel::kSample) {
    sample_bodies(model, data, z, z_dot, rot, omega, deflections);
    return EvaluationStatus::kOk;
  }
  if (level != EvaluationLevel::kDynamics) return EvaluationStatus::kOk;

  // Step 4: M = R^T Mbar R, Q = R^T (Qbar - Mbar R_dot z_dot), body by body.
  const double gravity = par.gravity;
  GenMat& m = data.mass_matrix;
  m.setZero();
  data.force_gravity.setZero();
  data.force_strut.setZero();
  data.force_tyre.setZero();
  data.force_tyre_horizontal.setZero();
  data.force_velocity.setZero();
  double potential = 0.0;

  // Chassis: mass centre at r, angular velocity T eta_dot.
  {
    const double mass = par.chassis.mass;
    const Mat3 inertia = rot * par.chassis.moments.asDiagonal() * rot.transpose();
    m.block<3, 3>(Coord::kX, Coord::kX) += mass * Mat3::Identity();
    m.block<3, 3>(Coord::kRoll, Coord::kRoll) += t_map.transpose() * inertia * t_map;
    data.force_velocity.segment<3>(Coord::kRoll) -=
        t_map.transpose() * (inertia * alpha_bias + omega.cross(inertia * omega));
    data.force_gravity[Coord::kZ] -= mass * gravity;
    potential += mass * gravity * z[Coord::kZ];
  }

  for (int i = 0; i < kNumCorners; ++i) {
    const CornerGeometry& g = model.corner(i);
    CornerState& cs = data.corners[i];
    const vehicle::AxleParameters& axle = par.axle(i);
    const int zi = Coord::wheel_z(i);

    // Upright and wheel share their mass centre, the wheel centre W.
    Eigen::Matrix<double, 3, kDof> v_w;
    v_w.row(0) = cs.r.row(I::kWx);
    v_w.row(1) = cs.r.row(I::kWy);
    v_w.row(2).setZero();
    v_w(2, zi) = 1.0;
    const Vec3 a_w_bias(cs.x_ddot_bias[I::kWx], cs.x_ddot_bias[I::kWy], 0.0);
    const double mass = axle.suspension.mass + axle.wheel.mass;
    m.noalias() += mass * v_w.transpose().lazyProduct(v_w);
    data.force_velocity.noalias() -= mass * v_w.transpose() * a_w_bias;
    data.force_gravity[zi] -= mass * gravity;
    potential += mass * gravity * z[zi];

    // Upright rotation from its natural coordinates E = [B - A, C - A, u]:
    // [omega]x = E_dot E^-1, [alpha]x = (E_ddot - [omega]x^2 E) E^-1.
    const Mat3 e = upright_basis(cs.x);
    const Mat3 e_inv = e.inverse();
    std::array<Eigen::Matrix<double, 3, kDof>, 3> e_dot_map;
    e_dot_map[0] = cs.r.middleRows<3>(I::kB) - cs.r.middleRows<3>(I::kA);
    e_dot_map[1] = cs.r.middleRows<3>(I::kC) - cs.r.middleRows<3>(I::kA);
    e_dot_map[2] = cs.r.middleRows<3>(I::kU);
    const Mat3 e_ddot_bias = upright_basis(cs.x_ddot_bias);
    Eigen::Matrix<double, 3, kDof> w_up = Eigen::Matrix<double, 3, kDof>::Zero();
    for (int k = 0; k < 3; ++k)
      w_up.noalias() += (0.5 * skew(e_inv.row(k).transpose())).lazyProduct(e_dot_map[k]);
    const Vec3 omega_up = w_up * z_dot;
    Vec3 alpha_up_bias = Vec3::Zero();
    for (int k = 0; k < 3; ++k) {
      const Vec3 ek = e.col(k);
      alpha_up_bias += 0.5 * e_inv.row(k).transpose().cross(
                                 e_ddot_bias.col(k) - omega_up.cross(omega_up.cross(ek)));
    }
    const Mat3 rot_up = e * g.design_upright_basis.inverse();
    const Mat3 inertia_up = rot_up * axle.suspension.moments.asDiagonal() * rot_up.transpose();
    m.noalias() += (w_up.transpose().lazyProduct(inertia_up)).lazyProduct(w_up);
    data.force_velocity.noalias() -=
        w_up.transpose() * (inertia_up * alpha_up_bias + omega_up.cross(inertia_up * omega_up));

    // Wheel: omega_w = omega_up + spin_rate u; axisymmetric about u.
    const Vec3 u = cs.x.segment<3>(I::kU);
    const Vec3 u_dot = cs.x_dot.segment<3>(I::kU);
    Eigen::Matrix<double, 3, kDof> w_wheel = w_up;
    w_wheel.col(Coord::spin(i)) += u;
    const Vec3 omega_wheel = w_wheel * z_dot;
    const Vec3 alpha_wheel_bias = alpha_up_bias + z_dot[Coord::spin(i)] * u_dot;
    const double i_t = axle.wheel.moments.x(), i_s = axle.wheel.moments.y();
    const Mat3 inertia_wheel = i_t * Mat3::Identity() + (i_s - i_t) * u * u.transpose();
    m.noalias() += (w_wheel.transpose().lazyProduct(inertia_wheel)).lazyProduct(w_wheel);
    data.force_velocity.noalias() -=
        w_wheel.transpose() *
        (inertia_wheel * alpha_wheel_bias + omega_wheel.cross(inertia_wheel * omega_wheel));

    // Strut on the dl coordinate (eq. 7), tyre on z_i (eq. 6).
    data.force_strut.noalias() += cs.strut_force * cs.r.row(I::kDl).transpose();
    data.force_tyre[zi] += cs.tyre_force;
    potential += elastic_energy(axle, g, cs);

    // Tangential tyre force at the contact point C = W - r_l e_z (tyre_horizontal.h):
    // v_C = v_W + r_l [e_z]x omega_up - r_l n spin_rate e_x, so
    // Q = v_w^T F + r_l w_up^T (F x e_z) - r_l n F_x on the spin coordinate.
    if (axle.tyre_horizontal.active()) {
      const WheelContactKinematics wheel =
          contact_kinematics(yaw, v_w * z_dot, omega_up, z_dot[Coord::spin(i)], u, cs);
      const Vec2 d = deflections ? (*deflections)[i] : Vec2::Zero();
      cs.horizontal = tyre_horizontal_force(axle.tyre_horizontal, axle.tyre_unloaded_radius, wheel, d);
      const Vec3& f = cs.horizontal.force_world;
      data.force_tyre_horizontal.noalias() += v_w.transpose() * f;
      data.force_tyre_horizontal.noalias() +=
          cs.loaded_radius * (w_up.transpose() * f.cross(Vec3::UnitZ()));
      data.force_tyre_horizontal[Coord::spin(i)] -=
          cs.loaded_radius * wheel.axle_planar * wheel.heading.dot(f);
      potential += cs.horizontal.energy;
    }
  }

  data.force_total = data.force_gravity + data.force_strut + data.force_tyre + data.force_velocity;
  // Added apart so that a vehicle without tangential tyre forces sums exactly as before.
  if (par.has_horizontal_tyres()) data.force_total += data.force_tyre_horizontal;
  data.mass_factor.compute(m);
  if (data.mass_factor.info() != Eigen::Success || !data.mass_factor.isPositive())
    return EvaluationStatus::kMassMatrixSingular;
  data.z_ddot = data.mass_factor.solve(data.force_total);
  if (!data.z_ddot.allFinite()) return EvaluationStatus::kNonFinite;
  data.chassis_acceleration = data.z_ddot.segment<3>(Coord::kX);
  data.kinetic_energy = 0.5 * z_dot.dot(m * z_dot);
  data.potential_energy = potential;
  return EvaluationStatus::kOk;
}

}  // namespace ridesense::multibody
