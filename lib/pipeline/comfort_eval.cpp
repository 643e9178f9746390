#include "pipeline/comfort_eval.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "comfort/comfort_metrics.h"
#include "comfort/iri.h"
#include "comfort/seat_motion.h"
#include "comfort/weighting.h"
#include "io/estimate_file.h"
#include "io/reference_file.h"
#include "pipeline/evaluate.h"
#include "pipeline/parallel_for.h"
#include "reduced/ride_state.h"
#include "math/types.h"

namespace ridesense::pipeline {
namespace {

using reduced::StateIndex;

/// The chassis motion at each sample, and the two front contact heights (the tracks' profiles).
struct Motion {
  std::vector<double> time;
  std::vector<comfort::ChassisMotion> chassis;
  std::vector<double> left, right;
};

Motion truth_motion(const io::ReferenceFile& ref) {
  Motion m;
  const std::size_t n = ref.truth_time.rows;
  for (std::size_t k = 0; k < n; ++k) {
    m.time.push_back(ref.truth_time.at(k, 0));
    comfort::ChassisMotion c;
    c.z_ddot = ref.z_ddot.at(k, StateIndex::kZcg);
    c.roll = ref.z.at(k, StateIndex::kRoll);
    c.pitch = ref.z.at(k, StateIndex::kPitch);
    c.roll_rate = ref.z_dot.at(k, StateIndex::kRoll);
    c.pitch_rate = ref.z_dot.at(k, StateIndex::kPitch);
    c.roll_acceleration = ref.z_ddot.at(k, StateIndex::kRoll);
    c.pitch_acceleration = ref.z_ddot.at(k, StateIndex::kPitch);
    m.chassis.push_back(c);
    m.left.push_back(ref.contact_height.at(k, 0));
    m.right.push_back(ref.contact_height.at(k, 1));
  }
  return m;
}

/// From estimated states: rates from x_hat, accelerations f_mb(x_hat) (eq. 54).
Motion estimate_motion(const reduced::ReducedModel& model, const std::vector<double>& time,
                       const std::vector<reduced::StateVec>& states) {
  Motion m;
  m.time = time;
  reduced::ModelDerivatives d;
  for (const reduced::StateVec& x : states) {
    model.accelerations(x, &d, false);
    comfort::ChassisMotion c;
    c.z_ddot = d.z_ddot[StateIndex::kZcg];
    c.roll = x[StateIndex::kZ + StateIndex::kRoll];
    c.pitch = x[StateIndex::kZ + StateIndex::kPitch];
    c.roll_rate = x[StateIndex::kZDot + StateIndex::kRoll];
    c.pitch_rate = x[StateIndex::kZDot + StateIndex::kPitch];
    c.roll_acceleration = d.z_ddot[StateIndex::kRoll];
    c.pitch_acceleration = d.z_ddot[StateIndex::kPitch];
    m.chassis.push_back(c);
    m.left.push_back(x[StateIndex::kZr + 0]);
    m.right.push_back(x[StateIndex::kZr + 1]);
  }
  return m;
}

double sample_rate_of(const std::vector<double>& t, const std::string& path) {
  if (t.size() < 2 || !(t.back() > t.front()))
    throw std::invalid_argument(path + ": fewer than two samples, no sample rate");
  return static_cast<double>(t.size() - 1) / (t.back() - t.front());
}

/// comfort::evaluate_seat_comfort's metrics at each seat, the rotational axes weighted once: the
/// angular acceleration is the chassis's, the same at every seat (comfort::point_motion), so are
/// its weighted r.m.s. values. Every seat's channels are checked first, seat by seat, in
/// evaluate_seat_comfort's order (x, r_x, y, r_y, z, r_z; the rotational ones with the first
/// seat), so that a record it refuses is refused with the same message; then all channels are
/// weighted together, two at a time where they share a weighting (comfort::apply_weightings:
/// each seat's x and y, the seats' z, r_x and r_y).
std::vector<SeatMetrics> seat_metrics(const Motion& m, const ComfortOptions& o, const std::string& path) {
  const double fs = sample_rate_of(m.time, path);
  const comfort::Weighting translational[3] = {comfort::Weighting::Wd, comfort::Weighting::Wd, comfort::Weighting::Wk};
  // The channels of every seat, from one pass over the samples (comfort::point_motions: the
  // chassis' rotation once per sample for all seats).
  const std::size_t n = m.chassis.size(), seats = o.seats.size();
  std::vector<Vec3> positions;
  for (const vehicle::SeatPoint& seat : o.seats) positions.push_back(seat.position);
  std::vector<std::array<std::vector<double>, 3>> force(seats);
  std::array<std::vector<double>, 3> angular;
  for (auto& f : force)
    for (auto& c : f) c.resize(n);
  for (auto& c : angular) c.resize(n);
  std::vector<comfort::PointMotion> p;
  for (std::size_t j = 0; j < n; ++j) {
    comfort::point_motions(m.chassis[j], positions, o.gravity, p);
    for (std::size_t s = 0; s < seats; ++s)
      for (int i = 0; i < 3; ++i) force[s][std::size_t(i)][j] = p[s].specific_force[i];
    for (int i = 0; i < 3; ++i) angular[std::size_t(i)][j] = p.front().angular_acceleration[i];
  }
  std::vector<comfort::Weighting> weightings;
  std::vector<std::vector<double>> channels;
  std::array<std::size_t, 3> rotational{}, translational_of_seat{};
  std::vector<std::array<std::size_t, 3>> translational_index;
  auto add = [&](comfort::Weighting w, std::vector<double>&& channel, const vehicle::SeatPoint& seat) {
    try {
      comfort::check_weighting_input(w, channel, fs);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(path + ": seat '" + seat.name + "': " + e.what());
    }
    weightings.push_back(w);
    channels.push_back(std::move(channel));
    return channels.size() - 1;
  };
  for (std::size_t s = 0; s < seats; ++s) {
    for (int i = 0; i < 3; ++i) {
      translational_of_seat[std::size_t(i)] = add(translational[i], std::move(force[s][std::size_t(i)]), o.seats[s]);
      if (s == 0) rotational[std::size_t(i)] = add(comfort::Weighting::We, std::move(angular[std::size_t(i)]), o.seats[s]);
    }
    translational_index.push_back(translational_of_seat);
  }
  const std::vector<std::vector<double>> weighted = comfort::apply_weightings(weightings, channels, fs);
  Vec3 rms_r = Vec3::Zero();
  for (int i = 0; i < 3; ++i) rms_r[i] = comfort::weighted_rms(weighted[rotational[std::size_t(i)]]);
  std::vector<SeatMetrics> out;
  for (std::size_t s = 0; s < o.seats.size(); ++s) {
    SeatMetrics metrics;
    Vec3 rms_t = Vec3::Zero();
    try {
      for (int i = 0; i < 3; ++i) rms_t[i] = comfort::weighted_rms(weighted[translational_index[s][std::size_t(i)]]);
      const std::vector<double>& a_wz = weighted[translational_index[s][2]];
      metrics.a_wz = rms_t[2];
      metrics.vdv_z = comfort::vibration_dose_value(a_wz, fs);
      metrics.mtvv_z = comfort::mtvv(a_wz, fs);
      metrics.a_v = comfort::vibration_total_value(rms_t, rms_r);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(path + ": seat '" + o.seats[s].name + "': " + e.what());
    }
    out.push_back(metrics);
  }
  return out;
}

std::array<double, 2> iri_of(const Motion& m, double speed, double spacing) {
  if (!(speed > 0.0)) return {kNaN, kNaN};
  std::array<double, 2> out{};
  for (int track = 0; track < 2; ++track) {
    const comfort::UniformProfile p =
        comfort::profile_from_time_series(m.time, track == 0 ? m.left : m.right, speed, spacing);
    out[static_cast<std::size_t>(track)] = comfort::international_roughness_index(p.height_m, p.spacing_m).iri_m_per_km;
  }
  return out;
}

std::vector<double> vertical_series(const Motion& m, const ComfortOptions& o) {
  std::vector<double> f;
  f.reserve(m.chassis.size());
  for (const comfort::ChassisMotion& c : m.chassis)
    f.push_back(comfort::point_motion(c, o.seats.front().position, o.gravity).specific_force.z());
  return f;
}

double relative(double estimate, double truth) {
  return truth != 0.0 && std::isfinite(truth) ? (estimate - truth) / truth : kNaN;
}

}  // namespace

namespace {

/// The truth's metrics of each reference run, computed once (by the first thread that needs
/// them; the others wait for that run only). The reference file itself is not kept.
class TruthCache {
 public:
  struct Entry {
    std::mutex mutex;
    bool done = false;
    vehicle::Scenario scenario;
    std::vector<SeatMetrics> seats;
    std::array<double, 2> iri{};
    std::vector<double> series;  ///< keep_series: the first seat's f_z
  };
  /// The entry of `id`, computed if it is not yet; throws (and stays to be computed) for a
  /// reference that cannot be read or is of another vehicle.
  const Entry& get(const std::string& id, const ComfortOptions& o) {
    Entry* e = nullptr;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto& slot = entries_[id];
      if (!slot) slot = std::make_unique<Entry>();
      e = slot.get();
    }
    std::lock_guard<std::mutex> lock(e->mutex);
    if (e->done) return *e;
    const std::string ref_path = (std::filesystem::path(o.reference_dir) / (id + ".h5")).string();
    io::ReferenceParts parts;  // the stored vehicle's name, z, z_dot, z_ddot, contact heights
    parts.all_truth = parts.ride_truth = parts.sensors = false;
    const io::ReferenceFile ref = io::read_reference_file(ref_path, parts);
    if (!o.vehicle_name.empty() && ref.vehicle_name != o.vehicle_name)
      throw std::invalid_argument(ref_path + ": the run is of vehicle '" + ref.vehicle_name +
                                  "', the seats are of '" + o.vehicle_name + "' (give its vehicle file with --vehicle)");
    const Motion t = truth_motion(ref);
    e->scenario = ref.scenario;
    e->seats = seat_metrics(t, o, ref_path);
    e->iri = iri_of(t, ref.scenario.speed, o.iri_spacing);
    if (o.keep_series) e->series = vertical_series(t, o);
    e->done = true;
    return *e;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, std::unique_ptr<Entry>> entries_;
};

}  // namespace

std::vector<ComfortRun> evaluate_comfort(const reduced::ReducedModel& model, const ComfortOptions& o) {
  if (o.seats.empty()) throw std::invalid_argument("evaluate comfort: the vehicle file has no seats (add a `seats:` list)");
  if (!o.reference_dir.empty() && !std::filesystem::is_directory(o.reference_dir))
    throw std::invalid_argument(o.reference_dir + ": not a folder of reference files");
  TruthCache truth;
  // One slot per file (its run and its smoothed run), filled in parallel, joined in file order.
  std::vector<std::vector<ComfortRun>> slots(o.estimate_files.size());
  parallel_for_each(o.estimate_files.size(), o.jobs, [&](std::size_t k) {
    const std::string& path = o.estimate_files[k];
    const io::EstimateFile est = io::read_estimate_file(path);
    ComfortRun base;
    base.id = est.provenance.scenario_id;
    base.path = path;
    for (const vehicle::SeatPoint& s : o.seats) base.seats.push_back(s.name);
    double speed = o.speed;
    if (!o.reference_dir.empty()) {
      const TruthCache::Entry& t = truth.get(base.id, o);
      base.scenario = t.scenario;
      base.has_truth = true;
      speed = t.scenario.speed;
      base.truth = t.seats;
      base.iri_truth = t.iri;
      if (o.keep_series) base.f_z_truth = t.series;
    } else {
      base.iri_truth = {kNaN, kNaN};
    }
    auto add = [&](const std::string& estimator, const std::vector<reduced::StateVec>& states) {
      ComfortRun r = base;
      r.estimator = estimator;
      const Motion m = estimate_motion(model, est.time, states);
      r.estimate = seat_metrics(m, o, path);
      r.iri_estimate = iri_of(m, speed, o.iri_spacing);
      if (o.keep_series) {
        r.time = m.time;
        r.f_z_estimate = vertical_series(m, o);
      }
      slots[k].push_back(std::move(r));
    };
    add(est.provenance.estimator, est.state);
    if (est.has_smoothed) add(smoothed_estimator(est.provenance.estimator, est.smoother), est.smoothed);
  });
  std::vector<ComfortRun> out;
  for (auto& slot : slots)
    for (auto& r : slot) out.push_back(std::move(r));
  return out;
}

evaluation::Table comfort_run_table(const std::vector<ComfortRun>& runs) {
  using evaluation::Cell;
  evaluation::Table t("comfort_runs", "Comfort and IRI per run (truth, estimate, relative error)",
                      {{"run", "id"}, {"estimator", "estimator"}, {"seat", "seat"},
                       {"a_wz truth [m/s^2]", "a_wz_truth"}, {"a_wz est", "a_wz_estimate"}, {"a_wz err", "a_wz_error"},
                       {"VDV_z truth [m/s^1.75]", "vdv_z_truth"}, {"VDV_z est", "vdv_z_estimate"}, {"VDV_z err", "vdv_z_error"},
                       {"MTVV_z truth [m/s^2]", "mtvv_z_truth"}, {"MTVV_z est", "mtvv_z_estimate"}, {"MTVV_z err", "mtvv_z_error"},
                       {"a_v truth [m/s^2]", "a_v_truth"}, {"a_v est", "a_v_estimate"},
                       {"IRI L truth [m/km]", "iri_left_truth"}, {"IRI L est", "iri_left_estimate"},
                       {"IRI R truth [m/km]", "iri_right_truth"}, {"IRI R est", "iri_right_estimate"}},
                      evaluation::Table::JsonLayout::kRecords);
  auto num = [](double v) { return std::isfinite(v) ? Cell::number(v) : Cell::nothing(); };
  for (const ComfortRun& r : runs)
    for (std::size_t s = 0; s < r.seats.size(); ++s) {
      const SeatMetrics& e = r.estimate[s];
      const SeatMetrics tr = r.has_truth ? r.truth[s] : SeatMetrics{kNaN, kNaN, kNaN, kNaN};
      t.add_row({Cell::text(r.id), Cell::text(r.estimator), Cell::text(r.seats[s]),
                 num(tr.a_wz), num(e.a_wz), num(relative(e.a_wz, tr.a_wz)),
                 num(tr.vdv_z), num(e.vdv_z), num(relative(e.vdv_z, tr.vdv_z)),
                 num(tr.mtvv_z), num(e.mtvv_z), num(relative(e.mtvv_z, tr.mtvv_z)),
                 num(tr.a_v), num(e.a_v),
                 num(r.iri_truth[0]), num(r.iri_estimate[0]), num(r.iri_truth[1]), num(r.iri_estimate[1])});
    }
  return t;
}

std::string comfort_series_csv(const ComfortRun& r) {
  const double fs = static_cast<double>(r.time.size() - 1) / (r.time.back() - r.time.front());
  const std::size_t n = r.time.size();
  const bool truth = r.f_z_truth.size() == n;
  std::vector<double> aw_t, aw_e = comfort::apply_weighting(comfort::Weighting::Wk, r.f_z_estimate, fs);
  std::vector<double> rr_t, rr_e = comfort::running_rms(aw_e, fs);
  if (truth) {
    aw_t = comfort::apply_weighting(comfort::Weighting::Wk, r.f_z_truth, fs);
    rr_t = comfort::running_rms(aw_t, fs);
  }
  // running_rms gives the instants with a full window behind them: the last rr.size() samples.
  auto num = [](double v) { return evaluation::format_number(v, evaluation::kExactDigits); };
  std::string out = "time [s],f_z truth [m/s^2],f_z estimate [m/s^2],a_wz truth [m/s^2],a_wz estimate [m/s^2],"
                    "running rms truth [m/s^2],running rms estimate [m/s^2]\n";
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t first_full = n - rr_e.size();
    out += num(r.time[k]) + "," + (truth ? num(r.f_z_truth[k]) : "") + "," + num(r.f_z_estimate[k]) + "," +
           (truth ? num(aw_t[k]) : "") + "," + num(aw_e[k]) + "," +
           (truth && k >= first_full ? num(rr_t[k - first_full]) : "") + "," +
           (k >= first_full ? num(rr_e[k - first_full]) : "") + "\n";
  }
  return out;
}

evaluation::Table comfort_group_table(const std::vector<ComfortRun>& runs, const std::string& group_by,
                                      const std::string& iri_classes) {
  using evaluation::Cell;
  struct Acc {
    std::size_t n = 0, n_iri = 0;
    double a_wz = 0, vdv = 0, mtvv = 0, iri = 0;
    double worst_a_wz = -1, worst_vdv = -1, worst_iri = -1;
    std::string worst_a_wz_id, worst_vdv_id, worst_iri_id;
  };
  std::map<std::pair<std::string, std::string>, Acc> groups;
  std::vector<std::pair<std::string, std::string>> order;
  for (const ComfortRun& r : runs) {
    if (!r.has_truth || r.estimate.empty()) continue;
    std::string g = "all";
    if (group_by == "symmetry") g = r.scenario.side == vehicle::ObstacleSide::kBoth ? "symmetric" : "asymmetric";
    else if (group_by == "class") g = r.scenario.road_class.empty() ? "-" : r.scenario.road_class;
    else if (group_by != "all") throw std::invalid_argument("--group-by '" + group_by + "' (expected symmetry, class or all)");
    const auto key = std::make_pair(r.estimator, g);
    if (!groups.count(key)) order.push_back(key);
    Acc& a = groups[key];
    ++a.n;
    const double ea = std::abs(relative(r.estimate[0].a_wz, r.truth[0].a_wz));
    const double ev = std::abs(relative(r.estimate[0].vdv_z, r.truth[0].vdv_z));
    a.a_wz += ea;
    a.vdv += ev;
    a.mtvv += std::abs(relative(r.estimate[0].mtvv_z, r.truth[0].mtvv_z));
    if (ea > a.worst_a_wz) { a.worst_a_wz = ea; a.worst_a_wz_id = r.id; }
    if (ev > a.worst_vdv) { a.worst_vdv = ev; a.worst_vdv_id = r.id; }
    const bool iri_counted = iri_classes.empty() || (!r.scenario.road_class.empty() &&
                                                     iri_classes.find(r.scenario.road_class) != std::string::npos);
    if (iri_counted)
      for (int k = 0; k < 2; ++k) {
        const double ei = std::abs(relative(r.iri_estimate[static_cast<std::size_t>(k)], r.iri_truth[static_cast<std::size_t>(k)]));
        if (!std::isfinite(ei)) continue;
        ++a.n_iri;
        a.iri += ei;
        if (ei > a.worst_iri) { a.worst_iri = ei; a.worst_iri_id = r.id + (k == 0 ? " left" : " right"); }
      }
  }
  const std::string seat = runs.empty() || runs.front().seats.empty() ? "seat" : runs.front().seats.front();
  evaluation::Table t("comfort", "Comfort at the " + seat + "'s seat (vertical, Wk) and IRI: mean and worst |relative error| of the estimate against the truth",
                      {{"estimator", "estimator"}, {"group", "group"}, {"runs", "runs"},
                       {"a_wz mean", "a_wz_mean"}, {"a_wz worst", "a_wz_worst"}, {"worst run", "a_wz_worst_run"},
                       {"VDV mean", "vdv_mean"}, {"VDV worst", "vdv_worst"}, {"worst run", "vdv_worst_run"},
                       {"MTVV mean", "mtvv_mean"},
                       {"IRI tracks", "iri_tracks"}, {"IRI mean", "iri_mean"}, {"IRI worst", "iri_worst"}, {"worst track", "iri_worst_track"}});
  for (const auto& key : order) {
    const Acc& a = groups[key];
    const double n = static_cast<double>(a.n);
    auto maybe = [](bool ok, double v) { return ok ? Cell::number(v) : Cell::nothing(); };
    t.add_row({Cell::text(key.first), Cell::text(key.second), Cell::count(a.n),
               Cell::number(a.a_wz / n), Cell::number(a.worst_a_wz), Cell::text(a.worst_a_wz_id),
               Cell::number(a.vdv / n), Cell::number(a.worst_vdv), Cell::text(a.worst_vdv_id),
               Cell::number(a.mtvv / n),
               Cell::count(a.n_iri), maybe(a.n_iri > 0, a.iri / static_cast<double>(std::max<std::size_t>(1, a.n_iri))),
               maybe(a.n_iri > 0, a.worst_iri), a.n_iri > 0 ? Cell::text(a.worst_iri_id) : Cell::nothing()},
              {{{key.first, key.second, "a_wz_mean"}, evaluation::JsonValue::number(a.a_wz / n)},
               {{key.first, key.second, "vdv_mean"}, evaluation::JsonValue::number(a.vdv / n)}});
  }
  return t;
}

}  // namespace ridesense::pipeline
