#include "estimation/ekf.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

#include "estimation/kalman_update.h"

namespace ridesense::estimation {
namespace {

using reduced::StateIndex;
using reduced::StateVec;
constexpr int kN = reduced::kStateSize;

}  // namespace

StateVec propagate(const reduced::ReducedModel& model, const StateVec& x, double dt,
                   StateMat* a, TimeUpdateFactors* factors) {
  reduced::ModelDerivatives dyn;
  model.accelerations(x, &dyn, a != nullptr || factors != nullptr);  // eq. 54
  StateVec next = x;
  next.segment<7>(StateIndex::kZDot) += dt * dyn.z_ddot;                          // eq. 56
  next.segment<7>(StateIndex::kZ) += dt * x.segment<7>(StateIndex::kZDot);
  next.segment<4>(StateIndex::kDl) += dt * x.segment<4>(StateIndex::kDlDot);
  next.segment<4>(StateIndex::kZr) += dt * x.segment<4>(StateIndex::kZrDot);
  reduced::ModelDerivatives rates;
  model.strut_rates(next, &rates, a != nullptr || factors != nullptr);            // eq. 55
  next.segment<4>(StateIndex::kDlDot) = rates.dl_dot;
  next.segment<4>(StateIndex::kZrDot) = next.segment<4>(StateIndex::kZDot + StateIndex::kWheel);  // eq. 57
  if (factors) {
    factors->dt = dt;
    factors->inverse_mass = dyn.inverse_mass;
    factors->force_jacobian = dyn.force_jacobian;
    factors->inverse_mass_rate = dyn.inverse_mass_rate;
    factors->strut_rate_jacobian = rates.dl_dot_jacobian;
    factors->force_nonzeros.clear();
    for (int c = 0; c < kN; ++c)
      for (int r = 0; r < 7; ++r)
        if (dyn.force_jacobian(r, c) != 0.0) factors->force_nonzeros.emplace_back(r, c);
  }
  if (!a) return next;
  StateMat& j = *a;
  j.setZero();
  for (int k = 0; k < 7; ++k) {
    j.row(StateIndex::kZDot + k) = dt * dyn.z_ddot_jacobian.row(k);
    j(StateIndex::kZDot + k, StateIndex::kZDot + k) += 1.0;
    j(StateIndex::kZ + k, StateIndex::kZ + k) = 1.0;
    j(StateIndex::kZ + k, StateIndex::kZDot + k) = dt;
  }
  for (int i = 0; i < 4; ++i) {
    j(StateIndex::kDl + i, StateIndex::kDl + i) = 1.0;
    j(StateIndex::kDl + i, StateIndex::kDlDot + i) = dt;
    j(StateIndex::kZr + i, StateIndex::kZr + i) = 1.0;
    j(StateIndex::kZr + i, StateIndex::kZrDot + i) = dt;
  }
  // dl_dot- = f_c(x-): chain rule through the rows of z_dot- and dl- already in j.
  for (int i = 0; i < 4; ++i) {
    Eigen::Matrix<double, 1, kN> row = Eigen::Matrix<double, 1, kN>::Zero();
    for (int c = 0; c < kN; ++c) {
      const double g = rates.dl_dot_jacobian(i, c);
      if (g != 0.0) row += g * j.row(c);
    }
    j.row(StateIndex::kDlDot + i) = row;
  }
  for (int i = 0; i < 4; ++i)
    j.row(StateIndex::kZrDot + i) = j.row(StateIndex::kZDot + StateIndex::kWheel + i);
  return next;
}

StateMat propagate_covariance(const StateMat& a, const StateMat& p, double dt) {
  constexpr int kV = 15;  // velocity block: z_dot, dl_dot, zr_dot
  constexpr int kD = 11;  // distinct velocity rows: z_dot (7) and dl_dot (4)
  const Eigen::Matrix<double, kD, kN> b = a.topRows<kD>();
  // W = P C^T with C = [dt I, I] the position rows.
  const Eigen::Matrix<double, kN, kV> w = dt * p.leftCols<kV>() + p.rightCols<kV>();
  const Eigen::Matrix<double, kD, kN> bp = b.lazyProduct(p);
  const Eigen::Matrix<double, kD, kD> bpb = bp.lazyProduct(b.transpose());
  const Eigen::Matrix<double, kD, kV> bw = b.lazyProduct(w);
  const Eigen::Matrix<double, kV, kV> cw = dt * w.topRows<kV>() + w.bottomRows<kV>();
  // Velocity row r of A is distinct row d(r): zr_dot rows 11..14 repeat the wheel rows 3..6.
  auto d = [](int r) { return r < kD ? r : r - 8; };
  StateMat out;
  for (int r = 0; r < kV; ++r) {
    for (int c = 0; c < kV; ++c) out(r, c) = bpb(d(r), d(c));
    out.block<1, kV>(r, kV) = bw.row(d(r));
  }
  out.block<kV, kV>(kV, 0) = out.block<kV, kV>(0, kV).transpose();
  out.block<kV, kV>(kV, kV) = cw;
  return out;
}

namespace {

/// Y = B X for the 11 distinct velocity rows B of A, X with 30 rows (see TimeUpdateFactors).
template <int K>
Eigen::Matrix<double, 11, K> apply_velocity_rows(const TimeUpdateFactors& f,
                                                 const Eigen::Matrix<double, kN, K>& x) {
  // z_dot rows: X_zdot + dt (M^-1 (D X) + C X_dl).
  Eigen::Matrix<double, 7, K> dx = Eigen::Matrix<double, 7, K>::Zero();
  for (const auto& [r, c] : f.force_nonzeros) dx.row(r) += f.force_jacobian(r, c) * x.row(c);
  Eigen::Matrix<double, 7, K> jx = f.inverse_mass.lazyProduct(dx);
  jx.noalias() += f.inverse_mass_rate.lazyProduct(x.template middleRows<4>(StateIndex::kDl));
  Eigen::Matrix<double, 11, K> y;
  y.template topRows<7>() = x.template middleRows<7>(StateIndex::kZDot) + f.dt * jx;
  // dl_dot rows: J_c over the rows of z_dot- (just computed) and of dl- = dl + dt dl_dot.
  for (int i = 0; i < 4; ++i) {
    auto row = y.row(7 + i);
    row.setZero();
    for (int j = 0; j < 7; ++j) {
      const double g = f.strut_rate_jacobian(i, StateIndex::kZDot + j);
      if (g != 0.0) row += g * y.row(j);
    }
    const double g = f.strut_rate_jacobian(i, StateIndex::kDl + i);
    if (g != 0.0)
      row += g * (x.row(StateIndex::kDl + i) + f.dt * x.row(StateIndex::kDlDot + i));
  }
  return y;
}

}  // namespace

StateMat propagate_covariance(const TimeUpdateFactors& f, const StateMat& p) {
  constexpr int kV = 15, kD = 11;
  const double dt = f.dt;
  const Eigen::Matrix<double, kN, kV> w = dt * p.leftCols<kV>() + p.rightCols<kV>();
  const Eigen::Matrix<double, kD, kN> bp = apply_velocity_rows<kN>(f, p);
  const Eigen::Matrix<double, kN, kD> bp_t = bp.transpose();
  const Eigen::Matrix<double, kD, kD> bpb = apply_velocity_rows<kD>(f, bp_t).transpose();
  const Eigen::Matrix<double, kD, kV> bw = apply_velocity_rows<kV>(f, w);
  const Eigen::Matrix<double, kV, kV> cw = dt * w.topRows<kV>() + w.bottomRows<kV>();
  auto d = [](int r) { return r < kD ? r : r - 8; };
  StateMat out;
  for (int r = 0; r < kV; ++r) {
    for (int c = 0; c < kV; ++c) out(r, c) = bpb(d(r), d(c));
    out.block<1, kV>(r, kV) = bw.row(d(r));
  }
  out.block<kV, kV>(kV, 0) = out.block<kV, kV>(0, kV).transpose();
  out.block<kV, kV>(kV, kV) = cw;
  return out;
}

std::string EkfSettings::validate() const {
  if (!(time_step > 0.0) || !std::isfinite(time_step)) return "time_step must be > 0";
  if (update_every < 1) return "update_every must be >= 1";
  if (measurements.size() == 0) return "empty measurement set";
  if (noise_variance.size() != measurements.size())
    return "noise_variance has " + std::to_string(noise_variance.size()) + " entries for " +
           std::to_string(measurements.size()) + " measurement rows";
  for (int k = 0; k < noise_variance.size(); ++k)
    if (!(noise_variance[k] > 0.0) || !std::isfinite(noise_variance[k]))
      return "measurement noise variance of " + measurements.rows[k].name() + " must be > 0";
  if (!process_noise.allFinite()) return "process noise not finite";
  if ((process_noise - process_noise.transpose()).cwiseAbs().maxCoeff() >
      1e-9 * std::max(1e-300, process_noise.cwiseAbs().maxCoeff()))
    return "process noise not symmetric";
  // Positive semi-definite, checked on the correlation-scaled matrix D^-1/2 Q D^-1/2: Q's
  // diagonal spans many decades (1e-14 m^2 for z_CG to 0.1 m^2/s^2 for zr_dot), so a tolerance
  // relative to max|Q| would let an indefinite small block through.
  const reduced::StateVec d = process_noise.diagonal();
  if ((d.array() < 0.0).any()) return "process noise has a negative variance";
  reduced::StateVec scale;
  for (int k = 0; k < kN; ++k) scale[k] = d[k] > 0.0 ? 1.0 / std::sqrt(d[k]) : 1.0;
  const StateMat correlation = scale.asDiagonal() * process_noise * scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<StateMat> q_eigen(correlation, Eigen::EigenvaluesOnly);
  if (q_eigen.eigenvalues().minCoeff() < -1e-9) return "process noise not positive semi-definite";
  Eigen::LLT<StateMat> p0(initial_covariance);
  if (p0.info() != Eigen::Success) return "initial covariance not positive definite";
  return {};
}

Ekf::Ekf(const reduced::ReducedModel& model, EkfSettings settings)
    : model_(model), s_(std::move(settings)), x_(s_.initial_state), p_(s_.initial_covariance) {}

bool Ekf::predict() {
  TimeUpdateFactors factors;
  x_ = propagate(model_, x_, s_.time_step, nullptr, &factors);
  p_ = propagate_covariance(factors, p_) + s_.process_noise;  // eq. 49
  time_ += s_.time_step;
  if (!x_.allFinite() || !p_.allFinite()) {
    char b[120];
    std::snprintf(b, sizeof b, "non-finite %s after the time update at t = %.4f s",
                  x_.allFinite() ? "covariance" : "state", time_);
    error_ = b;
    return false;
  }
  return true;
}

UpdateResult Ekf::update(const MeasVec& y) {
  UpdateResult r;
  MeasVec h;
  MeasJac hj;
  measure(model_, s_.measurements, s_.gravity, x_, &h, &hj);
  KalmanUpdate<kN> kalman;
  if (!kalman.apply(&x_, &p_, y, h, hj, s_.noise_variance)) {
    char b[240];
    std::snprintf(b, sizeof b, "%s at t = %.4f s (min diag P = %.3e, max |P| = %.3e)",
                  kalman.error.c_str(), time_, p_.diagonal().minCoeff(), p_.cwiseAbs().maxCoeff());
    r.ok = false;
    r.error = error_ = b;
    return r;
  }
  r.innovation = kalman.innovation;
  r.innovation_variance = kalman.innovation_variance;
  r.nis = kalman.nis;
  return r;
}

}  // namespace ridesense::estimation
