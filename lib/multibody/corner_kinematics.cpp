#include "multibody/corner_kinematics.h"

#include <cmath>

namespace ridesense::multibody {
namespace {

using I = CornerIndex;
using D = DrivingIndex;

Vec3 seg(const CornerVec& x, int i) { return x.segment<3>(i); }
Vec3 seg(const DrivingVec& p, int i) { return p.segment<3>(i); }

Vec3 wheel_centre(const CornerVec& x, const DrivingVec& p) {
  return Vec3(x[I::kWx], x[I::kWy], p[D::kWz]);
}

}  // namespace

CornerGeometry CornerGeometry::from_hardpoints(const vehicle::Hardpoints& h) {
  CornerGeometry g;
  g.chassis_points = {h.lca_front, h.lca_rear, h.uca_front, h.uca_rear, h.tierod_inner,
                      h.strut_top_mount};
  const Vec3& a = h.lca_outer;
  const Vec3& b = h.uca_outer;
  const Vec3& c = h.tierod_outer;
  const Vec3& s = h.strut_lower_mount;
  const Vec3& w = h.wheel_centre;
  const Vec3 u(0.0, 1.0, 0.0);
  g.l_a1 = (a - h.lca_front).norm();
  g.l_a2 = (a - h.lca_rear).norm();
  g.l_b3 = (b - h.uca_front).norm();
  g.l_b4 = (b - h.uca_rear).norm();
  g.l_ct = (c - h.tierod_inner).norm();
  g.l_ab = (b - a).norm();
  g.l_ac = (c - a).norm();
  g.l_bc = (c - b).norm();

  Mat3 lca_basis;
  const Vec3 la = h.lca_rear - h.lca_front;
  const Vec3 lb = a - h.lca_front;
  lca_basis << la, lb, la.cross(lb);
  g.strut_on_lca = lca_basis.fullPivLu().solve(s - h.lca_front);

  g.axle_dot_ab = u.dot(b - a);
  g.axle_dot_ac = u.dot(c - a);
  g.design_upright_basis << b - a, c - a, u;
  g.wheel_on_upright = g.design_upright_basis.fullPivLu().solve(w - a);

  g.design_coordinates << a, b, c, s, u, w.x(), w.y(), (s - h.strut_top_mount).norm();
  g.design_wheel_height = w.z();
  g.design_strut_length = (s - h.strut_top_mount).norm();
  return g;
}

CornerVec corner_constraints(const CornerGeometry& g, const CornerVec& x, const DrivingVec& p) {
  const Vec3 A = seg(x, I::kA), B = seg(x, I::kB), C = seg(x, I::kC), S = seg(x, I::kS),
             u = seg(x, I::kU);
  const Vec3 F1 = seg(p, D::kF1), F2 = seg(p, D::kF2), F3 = seg(p, D::kF3), F4 = seg(p, D::kF4),
             T = seg(p, D::kT), U = seg(p, D::kU);
  const Vec3 W = wheel_centre(x, p);
  auto dist = [](const Vec3& d, double l) { return (d.squaredNorm() - l * l) / (2.0 * l); };

  CornerVec phi;
  phi[0] = dist(A - F1, g.l_a1);
  phi[1] = dist(A - F2, g.l_a2);
  const Vec3 la = F2 - F1, lb = A - F1;
  const Vec3& k = g.strut_on_lca;
  phi.segment<3>(2) = S - F1 - k[0] * la - k[1] * lb - k[2] * la.cross(lb);
  phi[5] = dist(B - F3, g.l_b3);
  phi[6] = dist(B - F4, g.l_b4);
  phi[7] = dist(B - A, g.l_ab);
  phi[8] = dist(C - A, g.l_ac);
  phi[9] = dist(C - B, g.l_bc);
  phi[10] = 0.5 * (u.squaredNorm() - 1.0);
  phi[11] = u.dot(B - A) - g.axle_dot_ab;
  phi[12] = u.dot(C - A) - g.axle_dot_ac;
  const Vec3& c = g.wheel_on_upright;
  phi.segment<3>(13) = W - A - c[0] * (B - A) - c[1] * (C - A) - c[2] * u;
  phi[16] = dist(C - T, g.l_ct);
  const double ld = g.design_strut_length;
  phi[17] = ((S - U).squaredNorm() - x[I::kDl] * x[I::kDl]) / (2.0 * ld);
  return phi;
}

void corner_constraint_jacobians(const CornerGeometry& g, const CornerVec& x, const DrivingVec& p,
                                 CornerJac* phi_x, DrivingJac* phi_p) {
  const Vec3 A = seg(x, I::kA), B = seg(x, I::kB), C = seg(x, I::kC), S = seg(x, I::kS),
             u = seg(x, I::kU);
  const Vec3 F1 = seg(p, D::kF1), F2 = seg(p, D::kF2), F3 = seg(p, D::kF3), F4 = seg(p, D::kF4),
             T = seg(p, D::kT), U = seg(p, D::kU);
  CornerJac& jx = *phi_x;
  DrivingJac& jp = *phi_p;
  jx.setZero();
  jp.setZero();
  const Mat3 eye = Mat3::Identity();

  // Scaled distance row r between a moving point (x index i) and either a moving point (x index
  // j) or a driving point (p index j).
  auto dist_xx = [&](int row, int i, int j, const Vec3& d, double l) {
    jx.block<1, 3>(row, i) += d.transpose() / l;
    jx.block<1, 3>(row, j) -= d.transpose() / l;
  };
  auto dist_xp = [&](int row, int i, int j, const Vec3& d, double l) {
    jx.block<1, 3>(row, i) += d.transpose() / l;
    jp.block<1, 3>(row, j) -= d.transpose() / l;
  };

  dist_xp(0, I::kA, D::kF1, A - F1, g.l_a1);
  dist_xp(1, I::kA, D::kF2, A - F2, g.l_a2);

  const Vec3 la = F2 - F1, lb = A - F1;
  const Vec3& k = g.strut_on_lca;
  jx.block<3, 3>(2, I::kS) = eye;
  jx.block<3, 3>(2, I::kA) = -k[1] * eye - k[2] * skew(la);
  jp.block<3, 3>(2, D::kF2) = -k[0] * eye + k[2] * skew(lb);
  jp.block<3, 3>(2, D::kF1) = -(1.0 - k[0] - k[1]) * eye - k[2] * (skew(lb) - skew(la));

  dist_xp(5, I::kB, D::kF3, B - F3, g.l_b3);
  dist_xp(6, I::kB, D::kF4, B - F4, g.l_b4);
  dist_xx(7, I::kB, I::kA, B - A, g.l_ab);
  dist_xx(8, I::kC, I::kA, C - A, g.l_ac);
  dist_xx(9, I::kC, I::kB, C - B, g.l_bc);

  jx.block<1, 3>(10, I::kU) = u.transpose();
  jx.block<1, 3>(11, I::kU) = (B - A).transpose();
  jx.block<1, 3>(11, I::kB) = u.transpose();
  jx.block<1, 3>(11, I::kA) = -u.transpose();
  jx.block<1, 3>(12, I::kU) = (C - A).transpose();
  jx.block<1, 3>(12, I::kC) = u.transpose();
  jx.block<1, 3>(12, I::kA) = -u.transpose();

  const Vec3& c = g.wheel_on_upright;
  jx.block<3, 3>(13, I::kA) = -(1.0 - c[0] - c[1]) * eye;
  jx.block<3, 3>(13, I::kB) = -c[0] * eye;
  jx.block<3, 3>(13, I::kC) = -c[1] * eye;
  jx.block<3, 3>(13, I::kU) = -c[2] * eye;
  jx(13, I::kWx) = 1.0;
  jx(14, I::kWy) = 1.0;
  jp(15, D::kWz) = 1.0;

  dist_xp(16, I::kC, D::kT, C - T, g.l_ct);

  const double ld = g.design_strut_length;
  jx.block<1, 3>(17, I::kS) = (S - U).transpose() / ld;
  jp.block<1, 3>(17, D::kU) = -(S - U).transpose() / ld;
  jx(17, I::kDl) = -x[I::kDl] / ld;
}

CornerVec driving_product(const DrivingJac& jp, const DrivingVec& v) {
  // Non-zero column ranges of each row (corner_constraint_jacobians): [first, first + count).
  static constexpr int kFirst[kCornerCoords] = {D::kF1, D::kF2, D::kF1, D::kF1, D::kF1, D::kF3,
                                                D::kF4, 0, 0, 0, 0, 0, 0, 0, 0, D::kWz, D::kT, D::kU};
  static constexpr int kCount[kCornerCoords] = {3, 3, 6, 6, 6, 3, 3, 0, 0, 0, 0, 0, 0, 0, 0, 1, 3, 3};
  CornerVec out;
  for (int r = 0; r < kCornerCoords; ++r) {
    double s = 0.0;
    for (int c = kFirst[r]; c < kFirst[r] + kCount[r]; ++c) s += jp(r, c) * v[c];
    out[r] = s;
  }
  return out;
}

CornerVec corner_acceleration_bias(const CornerGeometry& g, const CornerVec& /*x*/,
                                   const DrivingVec& /*p*/, const CornerVec& xd,
                                   const DrivingVec& pd) {
  const Vec3 Ad = seg(xd, I::kA), Bd = seg(xd, I::kB), Cd = seg(xd, I::kC), Sd = seg(xd, I::kS),
             ud = seg(xd, I::kU);
  const Vec3 F1d = seg(pd, D::kF1), F2d = seg(pd, D::kF2), F3d = seg(pd, D::kF3),
             F4d = seg(pd, D::kF4), Td = seg(pd, D::kT), Ud = seg(pd, D::kU);
  CornerVec gamma;
  gamma[0] = (Ad - F1d).squaredNorm() / g.l_a1;
  gamma[1] = (Ad - F2d).squaredNorm() / g.l_a2;
  gamma.segment<3>(2) = -2.0 * g.strut_on_lca[2] * (F2d - F1d).cross(Ad - F1d);
  gamma[5] = (Bd - F3d).squaredNorm() / g.l_b3;
  gamma[6] = (Bd - F4d).squaredNorm() / g.l_b4;
  gamma[7] = (Bd - Ad).squaredNorm() / g.l_ab;
  gamma[8] = (Cd - Ad).squaredNorm() / g.l_ac;
  gamma[9] = (Cd - Bd).squaredNorm() / g.l_bc;
  gamma[10] = ud.squaredNorm();
  gamma[11] = 2.0 * ud.dot(Bd - Ad);
  gamma[12] = 2.0 * ud.dot(Cd - Ad);
  gamma.segment<3>(13).setZero();
  gamma[16] = (Cd - Td).squaredNorm() / g.l_ct;
  const double dld = xd[I::kDl];
  gamma[17] = ((Sd - Ud).squaredNorm() - dld * dld) / g.design_strut_length;
  return gamma;
}

PositionSolve solve_corner_position(const CornerGeometry& g, const DrivingVec& p, CornerVec* x,
                                    CornerLu* lu, CornerJac* phi_x,
                                    DrivingJac* phi_p, bool reuse_factorization,
                                    bool refresh_at_solution, double residual_tolerance,
                                    int max_iterations) {
  PositionSolve result;
  CornerVec phi = corner_constraints(g, *x, p);
  double norm = phi.cwiseAbs().maxCoeff();
  auto finish = [&](bool have_fresh_jacobian) {
    result.converged = true;
    result.residual = norm;
    if (refresh_at_solution && !have_fresh_jacobian) {
      corner_constraint_jacobians(g, *x, p, phi_x, phi_p);
      if (!lu->compute(*phi_x)) result.converged = false;  // singular at the solution
    }
    return result;
  };

  // Chord iterations with the previous factorisation: cheap when the warm start is close.
  if (reuse_factorization) {
    for (int it = 0; it < 8; ++it) {
      if (norm < residual_tolerance) return finish(false);
      const CornerVec trial = *x - lu->solve(phi);
      const CornerVec trial_phi = corner_constraints(g, trial, p);
      const double trial_norm = trial_phi.cwiseAbs().maxCoeff();
      ++result.iterations;
      if (!(trial_norm < 0.5 * norm) && !(trial_norm < residual_tolerance)) break;  // not contracting
      *x = trial;
      phi = trial_phi;
      norm = trial_norm;
    }
    if (norm < residual_tolerance) return finish(false);
  }

  for (int it = 0; it <= max_iterations; ++it) {
    corner_constraint_jacobians(g, *x, p, phi_x, phi_p);
    if (!lu->compute(*phi_x)) break;  // singular Phi_x: a locked or degenerate mechanism
    if (norm < residual_tolerance) return finish(true);
    if (it == max_iterations) break;
    const CornerVec step = lu->solve(-phi);
    if (!step.allFinite()) break;
    ++result.iterations;
    // Halving line search: accept the first step that reduces the residual.
    double lambda = 1.0;
    CornerVec trial;
    CornerVec trial_phi;
    double trial_norm = 0.0;
    for (int half = 0; half < 20; ++half) {
      trial = *x + lambda * step;
      trial_phi = corner_constraints(g, trial, p);
      trial_norm = trial_phi.cwiseAbs().maxCoeff();
      if (trial_norm < norm || trial_norm < residual_tolerance) break;
      lambda *= 0.5;
    }
    if (!(trial_norm < norm) && !(trial_norm < residual_tolerance)) {
      // No decrease: at round-off level the current point is as good as it gets.
      if (norm < 1e3 * residual_tolerance) return finish(true);
      break;
    }
    *x = trial;
    phi = trial_phi;
    norm = trial_norm;
  }
  result.converged = false;
  result.residual = norm;
  return result;
}

}  // namespace ridesense::multibody
