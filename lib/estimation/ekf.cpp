#include "estimation/ekf.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "estimation/kalman_update.h"
#include "math/demand.h"

namespace ridesense::estimation {
namespace {

using reduced::StateIndex;
using reduced::StateVec;
constexpr int kN = reduced::kStateSize;
static_assert(KalmanUpdate<kN>::kMaxRows == kMaxMeasurementRows, "one cap of the measurement rows");

StateVec propagate_with(const reduced::ReducedModel& model, const StateVec& x, double dt,
                        StateMat* a, TimeUpdateFactors* factors, reduced::ModelDerivatives& dyn,
                        reduced::ModelDerivatives& rates, const FilterVariant& variant);

}  // namespace

FilterVariant filter_variant(const std::string& name) {
  FilterVariant v;
  if (name == "paper") return v;
  if (name == "ridesense") {
    v.strut_kinematics = reduced::StrutKinematics::kConstraintGradient;
    v.zr_gate = 0.02;
    v.hold_airborne_road = true;
    v.gradient_extent = 2.5;
    v.restart_on_failure = true;
    return v;
  }
  throw std::invalid_argument("unknown estimator variant '" + name + "' (expected paper or ridesense)");
}

const std::vector<std::string>& filter_variant_names() {
  static const std::vector<std::string> names = {"paper", "ridesense"};
  return names;
}

std::string filter_variant_name(const FilterVariant& variant) {
  for (const std::string& name : filter_variant_names())
    if (filter_variant(name) == variant) return name;
  return {};
}

StateVec propagate(const reduced::ReducedModel& model, const StateVec& x, double dt,
                   StateMat* a, TimeUpdateFactors* factors, const FilterVariant& variant) {
  // With factors, the model writes straight into them (every entry it uses is overwritten, so a
  // reused TimeUpdateFactors needs no zeroing).
  if (factors)
    return propagate_with(model, x, dt, a, factors, factors->dynamics, factors->strut, variant);
  reduced::ModelDerivatives dyn, rates;
  return propagate_with(model, x, dt, a, nullptr, dyn, rates, variant);
}

namespace {

StateVec propagate_with(const reduced::ReducedModel& model, const StateVec& x, double dt,
                        StateMat* a, TimeUpdateFactors* factors, reduced::ModelDerivatives& dyn,
                        reduced::ModelDerivatives& rates, const FilterVariant& variant) {
  const bool jacobians = a != nullptr || factors != nullptr;
  model.accelerations(x, &dyn, jacobians, a != nullptr);  // eq. 54; the dense d f_mb/dx only for A
  StateVec next = x;
  next.segment<7>(StateIndex::kZDot) += dt * dyn.z_ddot;                          // eq. 56
  next.segment<7>(StateIndex::kZ) += dt * x.segment<7>(StateIndex::kZDot);
  next.segment<4>(StateIndex::kDl) += dt * x.segment<4>(StateIndex::kDlDot);
  next.segment<4>(StateIndex::kZr) += dt * x.segment<4>(StateIndex::kZrDot);
  model.strut_rates(next, &rates, jacobians, variant.strut_kinematics, variant.gradient_extent);  // eq. 55
  next.segment<4>(StateIndex::kDlDot) = rates.dl_dot;
  next.segment<4>(StateIndex::kZrDot) = next.segment<4>(StateIndex::kZDot + StateIndex::kWheel);  // eq. 57
  std::array<bool, 4> held{};
  for (int i = 0; i < 4; ++i) {
    held[i] = variant.hold_airborne_road && !(dyn.tyre_force[i] > 0.0);
    if (held[i]) next[StateIndex::kZrDot + i] = 0.0;  // the road does not follow an airborne wheel
  }
  if (factors) {
    factors->road_held = held;
    factors->dt = dt;
    factors->force.assign(dyn.force_jacobian);
    factors->inverse_mass_rate.assign(dyn.inverse_mass_rate);
    factors->strut_rate.assign(rates.dl_dot_jacobian);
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
  for (int i = 0; i < 4; ++i) {
    if (held[i])
      j.row(StateIndex::kZrDot + i).setZero();
    else
      j.row(StateIndex::kZrDot + i) = j.row(StateIndex::kZDot + StateIndex::kWheel + i);
  }
  return next;
}

constexpr int kV = 15;  // velocity block: z_dot, dl_dot, zr_dot; the position block follows
constexpr int kD = 11;  // distinct velocity rows of A: z_dot (7) and dl_dot (4)

/// Velocity row r of A is distinct row d(r): the zr_dot rows 11..14 repeat the wheel rows 3..6.
constexpr int distinct_row(int r) { return r < kD ? r : r - (kD - StateIndex::kWheel); }

/// Z = X B^T for the 11 distinct velocity rows B of A (see TimeUpdateFactors), X with K rows and
/// 30 columns, column-major: every column of Z (or of the partial product X D^T) is a sum of
/// multiples of columns of X (or of earlier partial columns), formed C rows at a time in
/// registers, all stages for one chunk of rows before the next.
template <int K>
void apply_velocity_rows(const TimeUpdateFactors& f, const Eigen::Matrix<double, K, kN>& x,
                         Eigen::Matrix<double, K, kD>* z) {
  constexpr int C = K % 10 == 0 ? 10 : K % 12 == 0 ? 12 : K % 8 == 0 ? 8 : K % 2 == 0 ? 2 : 1;
  using Chunk = Eigen::Matrix<double, C, 1>;
  const double dt = f.dt;
  Eigen::Matrix<double, K, 7> xd;  // X D^T
  for (int i0 = 0; i0 < K; i0 += C) {
    auto chunk = [i0](auto&& column) { return column.template segment<C>(i0); };
    for (int j = 0; j < 7; ++j) {
      Chunk acc = Chunk::Zero();
      for (int e = f.force.begin[j]; e < f.force.begin[j + 1]; ++e)
        acc += f.force.value[e] * chunk(x.col(f.force.col[e]));
      chunk(xd.col(j)) = acc;
    }
    // z_dot rows, I + dt (M^-1 D + C): Z_zdot = X_zdot + dt ((X D^T) M^-T + X_dl C^T).
    for (int r = 0; r < 7; ++r) {
      Chunk acc = Chunk::Zero();
      for (int j = 0; j < 7; ++j) acc += f.dynamics.inverse_mass(r, j) * chunk(xd.col(j));
      for (int e = f.inverse_mass_rate.begin[r]; e < f.inverse_mass_rate.begin[r + 1]; ++e)
        acc += f.inverse_mass_rate.value[e] * chunk(x.col(StateIndex::kDl + f.inverse_mass_rate.col[e]));
      chunk(z->col(r)) = chunk(x.col(StateIndex::kZDot + r)) + dt * acc;
    }
    // dl_dot rows: J_c over the rows of the intermediate state x- at which f_c is evaluated:
    // z_dot- (the rows just formed), the rates dl_dot and zr_dot (identity rows) and the
    // positions (rows [dt I, I]). f_c (eqs. 43-47) uses z_dot- and dl- only.
    for (int i = 0; i < 4; ++i) {
      Chunk acc = Chunk::Zero();
      for (int e = f.strut_rate.begin[i]; e < f.strut_rate.begin[i + 1]; ++e) {
        const int c = f.strut_rate.col[e];
        const double g = f.strut_rate.value[e];
        if (c < 7)
          acc += g * chunk(z->col(c));
        else if (c < kV)
          acc += g * chunk(x.col(c));
        else
          acc += g * (chunk(x.col(c)) + dt * chunk(x.col(c - kV)));
      }
      chunk(z->col(7 + i)) = acc;
    }
  }
}

}  // namespace

void propagate_covariance(const TimeUpdateFactors& f, StateMat* p, const StateMat* q) {
  const double dt = f.dt;
  // With the position rows C = [dt I, I]:
  //   A P A^T = [B P B^T (rows/columns mapped by distinct_row), B P C^T; C P B^T, C P C^T].
  // T = P B^T = (B P)^T (P symmetric), 30 x 11.
  Eigen::Matrix<double, kN, kD> t;
  apply_velocity_rows<kN>(f, *p, &t);
  // B P B^T = B T = (T^T B^T)^T, 11 x 11 (T^T padded with a row of zeros to 12 rows), its lower
  // triangle mirrored.
  Eigen::Matrix<double, kD + 1, kN> t_t;
  t_t.topRows<kD>() = t.transpose();
  t_t.row(kD).setZero();
  Eigen::Matrix<double, kD + 1, kD> bpb;
  apply_velocity_rows<kD + 1>(f, t_t, &bpb);
  for (int c = 1; c < kD; ++c)
    for (int r = 0; r < c; ++r) bpb(r, c) = bpb(c, r);
  // C P B^T = dt T_velocity + T_position, 15 x 11.
  const Eigen::Matrix<double, kV, kD> cpb = dt * t.topRows<kV>() + t.bottomRows<kV>();
  // C P C^T = dt (dt P_vv + P_pv) + (dt P_vp + P_pp), 15 x 15 (its lower triangle is used).
  const Eigen::Matrix<double, kN, kV> w = dt * p->leftCols<kV>() + p->rightCols<kV>();
  // The lower triangle (with some of the upper one), then + Q, then the lower one mirrored.
  StateMat& out = *p;
  out.bottomRightCorner<kV, kV>() = dt * w.topRows<kV>() + w.bottomRows<kV>();
  for (int c = 0; c < kV; ++c) {
    const int dc = distinct_row(c);
    out.block<kD, 1>(0, c) = bpb.block<kD, 1>(0, dc);
    out.block<kV - kD, 1>(kD, c) = bpb.block<kV - kD, 1>(StateIndex::kWheel, dc);
    out.block<kV, 1>(kV, c) = cpb.col(dc);
  }
  // A held road's zr_dot row of A is zero: its row and column of A P A^T are zero (the lower
  // triangle holds its row left of the diagonal and its column below it).
  for (int i = 0; i < 4; ++i) {
    if (!f.road_held[i]) continue;
    const int r = StateIndex::kZrDot + i;
    out.block(r, 0, 1, r + 1).setZero();
    out.block(r, r, kN - r, 1).setZero();
  }
  if (q) out += *q;
  for (int c = 1; c < kN; ++c)
    for (int r = 0; r < c; ++r) out(r, c) = out(c, r);
}

StateMat propagate_covariance(const TimeUpdateFactors& f, const StateMat& p) {
  StateMat out = p;
  propagate_covariance(f, &out);
  return out;
}

std::string EkfSettings::validate() const {
  if (!(time_step > 0.0) || !std::isfinite(time_step)) return "time_step must be > 0";
  if (update_every < 1) return "update_every must be >= 1";
  if (measurements.size() == 0) return "empty measurement set";
  if (measurements.size() > kMaxMeasurementRows)
    return std::to_string(measurements.size()) + " measurement rows (at most " +
           std::to_string(kMaxMeasurementRows) + ")";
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
    : model_(model),
      s_(std::move(settings)),
      q_(0.5 * (s_.process_noise + s_.process_noise.transpose())),
      x_(s_.initial_state),
      p_(0.5 * (s_.initial_covariance + s_.initial_covariance.transpose())) {
  // Settings from a tuning file are validated with the file's name before a filter is made
  // (pipeline::ekf_settings); invalid settings here are a caller's bug.
  const std::string invalid = s_.validate();
  RIDESENSE_DEMAND(invalid.empty(), "EKF settings: " + invalid);
}

bool Ekf::predict() { return predict(s_.time_step); }

void Ekf::restart() {
  x_ = s_.initial_state;
  p_ = 0.5 * (s_.initial_covariance + s_.initial_covariance.transpose());
  error_.clear();
}

bool Ekf::predict(double dt) {
  RIDESENSE_DEMAND(dt > 0.0 && dt <= s_.time_step,
                   "Ekf::predict: step " + std::to_string(dt) + " s outside (0, time_step]");
  x_ = propagate(model_, x_, dt, nullptr, &factors_, s_.variant);
  if (dt == s_.time_step) {
    propagate_covariance(factors_, &p_, &q_);  // A P A^T + Q (eq. 49), exactly symmetric
  } else {
    const StateMat q_part = (dt / s_.time_step) * q_;  // white noise over the shortened step
    propagate_covariance(factors_, &p_, &q_part);
  }
  time_ += dt;
  const bool state_finite = kalman_detail::all_finite(x_);
  if (!state_finite || !kalman_detail::all_finite(p_)) {
    char b[120];
    std::snprintf(b, sizeof b, "non-finite %s after the time update at t = %.4f s",
                  state_finite ? "covariance" : "state", time_);
    error_ = b;
    return false;
  }
  return true;
}

UpdateResult Ekf::update(const MeasVec& y) {
  RIDESENSE_DEMAND(y.size() == s_.measurements.size(),
                   "Ekf::update: " + std::to_string(y.size()) + " measured values for the " +
                       std::to_string(s_.measurements.size()) + " rows of '" + s_.measurements.name + "'");
  UpdateResult r;
  MeasVec h;
  MeasJac hj;
  measure(model_, s_.measurements, s_.gravity, x_, &h, &hj, s_.variant.gradient_extent, &s_.imu);
  const MeasVec* y_used = &y;
  MeasVec y_masked;
  if (!kalman_detail::all_finite(y)) {  // rows not measured this time: no pull, no change of P
    y_masked = y;
    for (int k = 0; k < y.size(); ++k)
      if (std::isnan(y[k])) {
        y_masked[k] = h[k];
        hj.row(k).setZero();
      }
    y_used = &y_masked;
  }
  const MeasVec& y_in = *y_used;
  const MeasVec* r_used = &s_.noise_variance;
  if (s_.variant.zr_gate > 0.0) {  // flat-road test of the contact-height dummies
    bool changed = false;
    for (int k = 0; k < s_.measurements.size(); ++k) {
      if (s_.measurements.rows[k].component != Component::kContactDummy) continue;
      const double ratio = std::abs(y_in[k] - h[k]) / s_.variant.zr_gate;
      if (!(ratio > 1.0)) continue;
      if (!changed) gated_variance_ = s_.noise_variance;
      changed = true;
      gated_variance_[k] *= ratio * ratio;
    }
    if (changed) r_used = &gated_variance_;
  }
  KalmanUpdate<kN> kalman;
  for (int k = 0; k < s_.measurements.size(); ++k)
    if (is_sensor_row(s_.measurements.rows[k].component)) kalman.subset |= 1u << k;
  if (!kalman.apply(&x_, &p_, y_in, h, hj, *r_used)) {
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
  r.sensor_nis = kalman.subset_nis;
  r.sensor_rows = kalman.subset_rows;
  return r;
}

bool is_sensor_row(Component component) {
  switch (component) {
    case Component::kAccelerometerLateral:
    case Component::kAccelerometerVertical:
    case Component::kGyroscopeRoll:
    case Component::kGyroscopePitch:
    case Component::kDeflection:
      return true;
    case Component::kCentreOfGravityDummy:
    case Component::kConstraint:
    case Component::kContactDummy:
      return false;
  }
  return false;
}

}  // namespace ridesense::estimation
