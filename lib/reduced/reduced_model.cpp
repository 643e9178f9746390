#include "reduced/reduced_model.h"

#include <algorithm>
#include <cmath>

namespace ridesense::reduced {
namespace {

using S = StateIndex;

/// Deviations (dz_CG, dphi, dtheta, dz_i) of f* for corner i.
std::array<double, 4> constraint_variables(const ReducedModelParameters& p, int i, const Vec7& z) {
  return {z[S::kZcg] - p.z_static[S::kZcg], z[S::kRoll] - p.z_static[S::kRoll],
          z[S::kPitch] - p.z_static[S::kPitch], z[S::kWheel + i] - p.z_static[S::kWheel + i]};
}

/// v clamped to the box of `extent` times the fit domain, and which variables were clamped (so
/// no longer depend on v). extent 0 or an unknown domain: v itself, none clamped.
struct ClampedVariables {
  std::array<double, 4> c{};
  std::array<bool, 4> frozen{};
};
ClampedVariables clamp_to_box(const ReducedModelParameters& p, const std::array<double, 4>& v,
                              double extent) {
  ClampedVariables r{v, {}};
  if (extent <= 0.0) return r;
  for (int a = 0; a < 4; ++a) {
    const double bound = extent * p.constraint_domain[a];
    if (bound > 0.0 && std::abs(v[a]) > bound) {
      r.c[a] = std::copysign(bound, v[a]);
      r.frozen[a] = true;
    }
  }
  return r;
}

}  // namespace

Mat7 ReducedModel::inverse_mass(const Vec4& dl) const {
  Mat7 m = p_.inverse_mass_static;
  for (int i = 0; i < 4; ++i) {
    const CornerModel& c = p_.corners[i];
    const double d = dl[i] - c.strut_length_static;
    const int w = S::kWheel + i;
    for (int k = 0; k < 3; ++k) m(k, w) = m(w, k) = c.inverse_mass_chassis[k](d);
    m(w, w) = c.inverse_mass_wheel(d);
  }
  return m;
}

void ReducedModel::accelerations(const StateVec& x, ModelDerivatives* out, bool jacobians,
                                 bool dense_jacobian) const {
  const RideState s{x};
  const Vec4 dl = s.dl();
  const Mat7 minv = inverse_mass(dl);
  Vec7 q = p_.gravity_force;
  // d Q / d x, sparse: per corner, entries in dl_i, dl_dot_i, z_i, z_i_dot, zr_i, zr_i_dot.
  Eigen::Matrix<double, 7, kStateSize>& dq = out->force_jacobian;
  if (jacobians) dq.setZero();
  for (int i = 0; i < 4; ++i) {
    const CornerModel& c = p_.corners[i];
    const int w = S::kWheel + i;
    const double d = dl[i] - c.strut_length_static;
    const double mr = c.motion_ratio(d);
    const double mr_prime = c.motion_ratio.derivative(d);
    const double spring = -c.spring_stiffness * (dl[i] - c.spring_natural_length) -
                          c.spring_damping * s.dl_dot()[i];  // eq. 7
    const double f = spring * mr;  // vertical force transmitted, eq. 29's terms
    const std::array<double, 7> weight = {1.0, c.roll_lever, c.pitch_lever, 0, 0, 0, 0};
    for (int k = 0; k < 3; ++k) q[k] += weight[k] * f;  // eqs. 29-31
    q[w] -= f;                                          // eqs. 32-35
    const double contact = c.tyre_stiffness * (c.tyre_unloaded_radius - s.z()[w] + s.zr()[i]) +
                           c.tyre_damping * (s.zr_dot()[i] - s.z_dot()[w]);  // eq. 6
    const double tyre = std::max(0.0, contact);
    q[w] += tyre;  // eq. 16
    out->strut_force[i] = spring;
    out->tyre_force[i] = tyre;
    out->motion_ratio[i] = mr;
    if (!jacobians) continue;
    const double df_ddl = -c.spring_stiffness * mr + spring * mr_prime;
    const double df_ddl_dot = -c.spring_damping * mr;
    for (int k = 0; k < 3; ++k) {
      dq(k, S::kDl + i) += weight[k] * df_ddl;
      dq(k, S::kDlDot + i) += weight[k] * df_ddl_dot;
    }
    dq(w, S::kDl + i) -= df_ddl;
    dq(w, S::kDlDot + i) -= df_ddl_dot;
    if (contact > 0.0) {  // the max() kink is taken on the contact side's derivative
      dq(w, S::kZ + w) -= c.tyre_stiffness;
      dq(w, S::kZr + i) += c.tyre_stiffness;
      dq(w, S::kZDot + w) -= c.tyre_damping;
      dq(w, S::kZrDot + i) += c.tyre_damping;
    }
  }
  out->z_ddot = minv * q;  // eq. 12
  if (!jacobians) return;
  if (dense_jacobian) out->z_ddot_jacobian = minv.lazyProduct(dq);
  out->inverse_mass = minv;
  // d M^-1 / d dl_i only touches row and column 3+i.
  for (int i = 0; i < 4; ++i) {
    const CornerModel& c = p_.corners[i];
    const int w = S::kWheel + i;
    const double d = dl[i] - c.strut_length_static;
    Vec7 dminv_q = Vec7::Zero();
    for (int k = 0; k < 3; ++k) {
      const double g = c.inverse_mass_chassis[k].derivative(d);
      dminv_q[k] += g * q[w];
      dminv_q[w] += g * q[k];
    }
    dminv_q[w] += c.inverse_mass_wheel.derivative(d) * q[w];
    if (dense_jacobian) out->z_ddot_jacobian.col(S::kDl + i) += dminv_q;
    out->inverse_mass_rate.col(i) = dminv_q;
  }
}

void ReducedModel::strut_rates(const StateVec& x, ModelDerivatives* out, bool jacobians,
                               StrutKinematics kinematics, double extent) const {
  const RideState s{x};
  if (jacobians) out->dl_dot_jacobian.setZero();
  for (int i = 0; i < 4; ++i) {
    const CornerModel& c = p_.corners[i];
    const int w = S::kWheel + i;
    const double d = s.dl()[i] - c.strut_length_static;
    const double mr = c.motion_ratio(d);
    out->motion_ratio[i] = mr;
    if (kinematics == StrutKinematics::kConstraintGradient) {
      // dl_dot = g . v_dot, g = grad f*(c), c = v clamped to the box, v = (z_CG, phi, theta,
      // z_i) - static; d/dv_a = [v_a free] (F v_dot)_a.
      const ClampedVariables v = clamp_to_box(p_, constraint_variables(p_, i, s.z()), extent);
      const auto g = c.constraint.gradient(v.c);
      const int idx[4] = {S::kZcg, S::kRoll, S::kPitch, w};
      double rate = 0.0;
      for (int a = 0; a < 4; ++a) rate += g[a] * s.z_dot()[idx[a]];
      out->dl_dot[i] = rate;
      if (!jacobians) continue;
      const auto f = c.constraint.hessian();
      auto row = out->dl_dot_jacobian.row(i);
      for (int a = 0; a < 4; ++a) {
        row(S::kZDot + idx[a]) = g[a];
        double h = 0.0;
        if (!v.frozen[a])
          for (int b = 0; b < 4; ++b) h += f[a * 4 + b] * s.z_dot()[idx[b]];
        row(S::kZ + idx[a]) = h;
      }
      continue;
    }
    const double z_rel_dot = s.z_dot()[S::kZcg] + c.roll_lever * s.z_dot()[S::kRoll] +
                             c.pitch_lever * s.z_dot()[S::kPitch] - s.z_dot()[w];  // eqs. 44-47
    out->dl_dot[i] = mr * z_rel_dot;                                               // eq. 43
    if (!jacobians) continue;
    auto row = out->dl_dot_jacobian.row(i);
    row(S::kZDot + S::kZcg) = mr;
    row(S::kZDot + S::kRoll) = mr * c.roll_lever;
    row(S::kZDot + S::kPitch) = mr * c.pitch_lever;
    row(S::kZDot + w) = -mr;
    row(S::kDl + i) = c.motion_ratio.derivative(d) * z_rel_dot;
  }
}

ConstraintValue ReducedModel::continued_constraint(int corner, const Vec7& z, double extent) const {
  const math::MultiQuadratic<4>& q = p_.corners[corner].constraint;
  const std::array<double, 4> v = constraint_variables(p_, corner, z);
  const auto [c, frozen] = clamp_to_box(p_, v, extent);
  ConstraintValue f;
  const std::array<double, 4> g = q.gradient(c);
  const std::array<double, 16> hq = q.hessian();
  f.value = q(c);
  for (int b = 0; b < 4; ++b) f.value += g[b] * (v[b] - c[b]);
  // d f / d v_a = g_a(c) + [a free] sum over frozen b of H_ab (v_b - c_b).
  for (int a = 0; a < 4; ++a) {
    f.gradient[a] = g[a];
    for (int b = 0; b < 4; ++b)
      if (!frozen[a] && frozen[b]) f.gradient[a] += hq[a * 4 + b] * (v[b] - c[b]);
  }
  return f;
}

double ReducedModel::constraint_strut_length(int corner, const Vec7& z, Vec7* gradient,
                                             double extent) const {
  const ConstraintValue f = continued_constraint(corner, z, extent);
  if (gradient) {
    gradient->setZero();
    (*gradient)[S::kZcg] = f.gradient[0];
    (*gradient)[S::kRoll] = f.gradient[1];
    (*gradient)[S::kPitch] = f.gradient[2];
    (*gradient)[S::kWheel + corner] = f.gradient[3];
  }
  return f.value;
}

StateVec ReducedModel::static_state() const {
  RideState s;
  s.z() = p_.z_static;
  for (int i = 0; i < 4; ++i) s.dl()[i] = p_.corners[i].strut_length_static;
  return s.x;
}

}  // namespace ridesense::reduced
