#include "estimation/observability.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>

#include "math/demand.h"

namespace ridesense::estimation {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;
using reduced::StateIndex;

void check_tolerance(double tolerance) {
  if (!(tolerance > 0.0 && tolerance < 1.0))
    throw std::invalid_argument("observability tolerance must be in (0, 1), got " +
                                std::to_string(tolerance));
}

void check_sizes(const MatrixXd& f, const MatrixXd& h, const VectorXd& scale) {
  const Eigen::Index n = f.rows();
  RIDESENSE_DEMAND(n > 0 && f.cols() == n, "observability: the state matrix is " + std::to_string(n) + " x " +
                                               std::to_string(f.cols()) + ", must be square and non-empty");
  RIDESENSE_DEMAND(h.cols() == n, "observability: H has " + std::to_string(h.cols()) + " columns for " +
                                      std::to_string(n) + " states");
  RIDESENSE_DEMAND(scale.size() == n, "observability: " + std::to_string(scale.size()) + " scales for " +
                                          std::to_string(n) + " states");
  for (Eigen::Index k = 0; k < n; ++k)
    if (!(scale[k] > 0.0) || !std::isfinite(scale[k]))
      throw std::invalid_argument("observability: scale of state " + std::to_string(k) +
                                  " must be finite and > 0");
  if (!f.allFinite() || !h.allFinite())
    throw std::invalid_argument("observability: non-finite entry in the state or measurement matrix");
}

/// H_s = H D with every row scaled to unit length; zero rows (they measure nothing) dropped.
MatrixXd unit_scaled_rows(const MatrixXd& h, const VectorXd& scale) {
  MatrixXd hs = h * scale.asDiagonal();
  MatrixXd out(hs.rows(), hs.cols());
  Eigen::Index kept = 0;
  for (Eigen::Index r = 0; r < hs.rows(); ++r) {
    const double norm = hs.row(r).norm();
    if (norm > 0.0) out.row(kept++) = hs.row(r) / norm;
  }
  return out.topRows(kept);
}

/// The orthogonal staircase of the header on the normalised pair, for several tolerances at
/// once: all of them share the steps where they take the same decisions, and the staircase forks
/// where they do not (the tolerances of one branch are contiguous, in descending order).
/// `Work` is the matrix type of the work arrays: fixed-capacity (no heap) for the estimator.
template <class Work>
class Staircase {
 public:
  Staircase(const MatrixXd& fn, const std::vector<double>& tolerances,
            std::vector<ObservabilityAnalysis>* out)
      : fn_t_(fn.transpose()), n_(fn.rows()), tol_(tolerances), out_(out) {}

  /// Step 0 on H_s (unit rows), then the steps on F_s.
  void run(const MatrixXd& hs) {
    std::vector<int> all(tol_.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<int>(i);
    if (hs.rows() == 0) {
      finish(all, Work(n_, 0));
      return;
    }
    const Work ht = hs.transpose();
    Eigen::JacobiSVD<Work> svd(ht, Eigen::ComputeThinU);
    const Eigen::VectorXd sv = svd.singularValues() / svd.singularValues()[0];
    const Work none(n_, 0);
    branch(all, sv, sv.size(), svd.matrixU(), none);
  }

 private:
  /// Applies one step's singular values `sv` (descending, the first `usable` real) and left
  /// singular vectors `u` to the tolerances `group`, whose directions so far are `basis`.
  void branch(const std::vector<int>& group, const Eigen::VectorXd& sv, Eigen::Index usable,
              const Work& u, const Work& basis) {
    // Directions each tolerance accepts: the singular values above it (sv is sorted).
    std::size_t first = 0;
    while (first < group.size()) {
      const double tol = tol_[group[first]];
      Eigen::Index accepted = 0;
      while (accepted < usable && sv[accepted] > tol) ++accepted;
      std::vector<int> same;
      for (std::size_t j = first; j < group.size(); ++j) {
        Eigen::Index a = 0;
        while (a < usable && sv[a] > tol_[group[j]]) ++a;
        if (a != accepted) break;
        same.push_back(group[j]);
      }
      first += same.size();
      for (int i : same) {
        ObservabilityAnalysis& r = (*out_)[i];
        for (Eigen::Index k = 0; k < accepted; ++k) r.pivots.push_back(sv[k]);
        if (accepted < usable) r.largest_rejected = std::max(r.largest_rejected, sv[accepted]);
      }
      if (accepted == 0) {
        finish(same, basis);
        continue;
      }
      // U = C v / sigma carries C's rounding inside span(V) amplified by 1/sigma: project it out
      // again and re-orthonormalise, so that V stays orthonormal to working precision.
      Work block = u.leftCols(accepted);
      for (int pass = 0; pass < 2; ++pass) block -= basis * (basis.transpose() * block);
      block = Eigen::HouseholderQR<Work>(block).householderQ() * Work::Identity(n_, accepted);
      Work grown(n_, basis.cols() + accepted);
      grown << basis, block;
      for (int i : same) (*out_)[i].step_sizes.push_back(static_cast<int>(accepted));
      step(same, grown, block);
    }
  }

  /// The next step from the directions `block` found last.
  void step(const std::vector<int>& group, const Work& basis, const Work& block) {
    if (basis.cols() >= n_) {
      finish(group, basis);
      return;
    }
    Work c = fn_t_ * block;
    for (int pass = 0; pass < 2; ++pass) c -= basis * (basis.transpose() * c);
    Eigen::JacobiSVD<Work> svd(c, Eigen::ComputeThinU);
    // C lies in the complement of span(V), so at most n - rank singular values are real; any
    // beyond that are rounding and are neither counted nor reported.
    const Eigen::Index usable = std::min<Eigen::Index>(svd.singularValues().size(), n_ - basis.cols());
    branch(group, svd.singularValues(), usable, svd.matrixU(), basis);
  }

  void finish(const std::vector<int>& group, const Work& basis) {
    for (int i : group) {
      (*out_)[i].rank = static_cast<int>(basis.cols());
      (*out_)[i].basis = basis;
    }
  }

  const Work fn_t_;
  const Eigen::Index n_;
  const std::vector<double>& tol_;
  std::vector<ObservabilityAnalysis>* out_;
};

constexpr int kSmall = 32;  ///< up to this many states the work arrays live on the stack
using SmallWork = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kSmall, kSmall>;

/// The staircase for each of `tolerances` (in their order).
std::vector<ObservabilityAnalysis> staircase(const MatrixXd& fn, const MatrixXd& hs,
                                             const std::vector<double>& tolerances) {
  // Descending order, so that the tolerances of a branch stay contiguous.
  std::vector<std::size_t> order(tolerances.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return tolerances[a] > tolerances[b]; });
  std::vector<double> sorted(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) sorted[i] = tolerances[order[i]];
  std::vector<ObservabilityAnalysis> by_sorted(order.size());
  if (fn.rows() <= kSmall && hs.rows() <= kSmall) {
    Staircase<SmallWork>(fn, sorted, &by_sorted).run(hs);
  } else {
    Staircase<MatrixXd>(fn, sorted, &by_sorted).run(hs);
  }
  std::vector<ObservabilityAnalysis> out(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) out[order[i]] = std::move(by_sorted[i]);
  return out;
}

MatrixXd generator_of(const MatrixXd& a, double dt) {
  RIDESENSE_DEMAND(dt > 0.0 && std::isfinite(dt), "observability: time step must be > 0, got " + std::to_string(dt));
  RIDESENSE_DEMAND(a.rows() == a.cols(), "observability: the state matrix is " + std::to_string(a.rows()) + " x " +
                                             std::to_string(a.cols()) + ", must be square");
  MatrixXd f = a;
  f.diagonal().array() -= 1.0;
  return f / dt;
}

}  // namespace

reduced::StateVec physical_state_scale() {
  reduced::StateVec s;
  s.segment<15>(StateIndex::kZDot).setConstant(0.1);  // z_dot, dl_dot, zr_dot [m/s, rad/s]
  s.segment<15>(StateIndex::kZ).setConstant(0.01);    // z, dl, zr [m, rad]
  return s;
}

ScaledGenerator ScaledGenerator::from_discrete(const MatrixXd& a, double dt, const VectorXd& scale) {
  return from_generator(generator_of(a, dt), scale);
}

ScaledGenerator ScaledGenerator::from_generator(const MatrixXd& f, const VectorXd& scale) {
  check_sizes(f, MatrixXd(0, f.cols()), scale);
  MatrixXd fs = scale.cwiseInverse().asDiagonal() * f * scale.asDiagonal();
  // ||F_s||_2 from the largest eigenvalue of F_s^T F_s (accurate to eps relative).
  const double norm = std::sqrt(std::max(
      0.0, Eigen::SelfAdjointEigenSolver<MatrixXd>(fs.transpose() * fs, Eigen::EigenvaluesOnly)
               .eigenvalues()
               .maxCoeff()));
  if (norm > 0.0) fs /= norm;
  return ScaledGenerator(std::move(fs), scale, norm);
}

ObservabilityAnalysis ScaledGenerator::analyse(const MatrixXd& h, double tolerance) const {
  return analyse(h, std::vector<double>{tolerance}).front();
}

std::vector<ObservabilityAnalysis> ScaledGenerator::analyse(
    const MatrixXd& h, const std::vector<double>& tolerances) const {
  for (double t : tolerances) check_tolerance(t);
  RIDESENSE_DEMAND(h.cols() == normalised_.cols(), "observability: H has " + std::to_string(h.cols()) +
                                                       " columns for " + std::to_string(normalised_.cols()) +
                                                       " states");
  if (!h.allFinite()) throw std::invalid_argument("observability: non-finite entry in H");
  return staircase(normalised_, unit_scaled_rows(h, scale_), tolerances);
}

ObservabilityAnalysis analyse_observability_generator(const MatrixXd& f, const MatrixXd& h,
                                                      const VectorXd& scale, double tolerance) {
  return ScaledGenerator::from_generator(f, scale).analyse(h, tolerance);
}

ObservabilityAnalysis analyse_observability(const MatrixXd& a, const MatrixXd& h, double dt,
                                            const VectorXd& scale, double tolerance) {
  return ScaledGenerator::from_discrete(a, dt, scale).analyse(h, tolerance);
}

int observability_rank(const StateMat& a, const MeasJac& h, double dt,
                       const Eigen::Matrix<double, reduced::kStateSize, 1>& scale,
                       double tolerance, std::vector<double>* singular_values) {
  ObservabilityAnalysis r = analyse_observability(a, h, dt, scale, tolerance);
  if (singular_values) *singular_values = std::move(r.pivots);
  return r.rank;
}

int stacked_observability_rank(const MatrixXd& a, const MatrixXd& h, double dt,
                               const VectorXd& scale, double tolerance,
                               std::vector<double>* singular_values) {
  check_tolerance(tolerance);
  const MatrixXd f = generator_of(a, dt);
  check_sizes(f, h, scale);
  const MatrixXd fs = scale.cwiseInverse().asDiagonal() * f * scale.asDiagonal();
  MatrixXd block = unit_scaled_rows(h, scale);
  const Eigen::Index n = f.rows(), m = block.rows();
  if (m == 0) {
    if (singular_values) singular_values->clear();
    return 0;
  }
  MatrixXd o(n * m, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    o.middleRows(k * m, m) = block;
    block = block * fs;
    const double norm = block.norm();
    if (norm == 0.0) {
      o.bottomRows((n - k - 1) * m).setZero();
      break;
    }
    block /= norm;
  }
  const Eigen::BDCSVD<MatrixXd> svd(o);
  const VectorXd& sv = svd.singularValues();
  int rank = 0;
  for (Eigen::Index k = 0; k < sv.size(); ++k)
    if (sv[k] > tolerance * sv[0]) ++rank;
  if (singular_values) {
    singular_values->resize(sv.size());
    for (Eigen::Index k = 0; k < sv.size(); ++k) (*singular_values)[k] = sv[k] / sv[0];
  }
  return rank;
}

int naive_observability_rank(const MatrixXd& a, const MatrixXd& h) {
  const Eigen::Index n = a.rows(), m = h.rows();
  RIDESENSE_DEMAND(a.cols() == n && h.cols() == n, "observability: inconsistent sizes of A and H");
  MatrixXd o(n * m, n);
  MatrixXd block = h;
  for (Eigen::Index k = 0; k < n; ++k) {
    o.middleRows(k * m, m) = block;
    block = block * a;
  }
  // MATLAB's rank(O): singular values above max(size(O)) eps(sigma_max).
  Eigen::BDCSVD<MatrixXd> svd(o);
  svd.setThreshold(static_cast<double>(std::max(o.rows(), o.cols())) *
                   std::numeric_limits<double>::epsilon());
  return static_cast<int>(svd.rank());
}

std::string ObservabilitySettings::validate() const {
  if (!(time_step > 0.0) || !std::isfinite(time_step)) return "time step must be > 0";
  if (!(gravity > 0.0) || !std::isfinite(gravity)) return "gravity must be > 0";
  if (!(tolerance > 0.0 && tolerance < 1.0)) return "tolerance must be in (0, 1)";
  for (int k = 0; k < reduced::kStateSize; ++k)
    if (!(scale[k] > 0.0) || !std::isfinite(scale[k]))
      return "scale of " + std::string(reduced::state_names()[k]) + " must be finite and > 0";
  return {};
}

ObservabilityAnalysis analyse_observability_at(const reduced::ReducedModel& model,
                                               const MeasurementSet& set,
                                               const reduced::StateVec& x,
                                               const ObservabilitySettings& settings) {
  if (const std::string why = settings.validate(); !why.empty())
    throw std::invalid_argument("observability settings: " + why);
  StateMat a;
  propagate(model, x, settings.time_step, &a);
  MeasVec h;
  MeasJac hj;
  measure(model, set, settings.gravity, x, &h, &hj);
  return analyse_observability(a, hj, settings.time_step, settings.scale, settings.tolerance);
}

}  // namespace ridesense::estimation
