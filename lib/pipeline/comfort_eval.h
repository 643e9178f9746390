// evaluate comfort (issue 15, docs/comfort.md): ISO 2631-1 comfort at the vehicle's seat points
// and the IRI of each track, from the truth of the reference runs and from the estimates, and the
// estimates' errors against the truth.
//
// Per run (an estimate file; its smoothed states, if any, as estimator "<estimator>+<smoother>"):
//   seats: the chassis motion (z_CG, roll, pitch with their rates and accelerations) gives each
//     seat's specific force and angular acceleration (comfort/seat_motion.h); from the truth with
//     the reference's z, z_dot, z_ddot tables; from an estimate with its states x_hat (eq. 53) and
//     z_ddot = f_mb(x_hat) of the reduced model (eq. 54), so no state is differentiated. Metrics of
//     comfort/comfort_metrics.h: vertical a_w, VDV, MTVV (Wk), and the point vibration total value
//     a_v over the six axes.
//   IRI: the left and right tracks' profiles are the FL and FR contact heights (truth: the
//     reference's contact_height; estimate: z_r of the states) mapped to distance by x = v t at the
//     scenario's speed, resampled at 0.025 m (divides the 250 mm baselength), whole run
//     (comfort/iri.h).
// Without a reference (estimates from a log), the estimate's metrics alone; the IRI then needs
// the speed (ComfortOptions::speed).
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "evaluation/table.h"
#include "reduced/reduced_model.h"
#include "vehicle/parameters.h"
#include "vehicle/scenario.h"

namespace ridesense::pipeline {

/// The metrics of one signal source (truth or an estimate) at one seat.
struct SeatMetrics {
  double a_wz = 0.0;    ///< vertical weighted RMS (Wk) [m/s^2]
  double vdv_z = 0.0;   ///< vertical VDV [m/s^1.75]
  double mtvv_z = 0.0;  ///< vertical MTVV (tau 1 s) [m/s^2]
  double a_v = 0.0;     ///< point vibration total value, six axes, comfort factors [m/s^2]
};

struct ComfortRun {
  std::string id, estimator, path;
  vehicle::Scenario scenario;
  bool has_truth = false;
  std::vector<std::string> seats;                 ///< names, in the vehicle file's order
  std::vector<SeatMetrics> truth, estimate;        ///< one per seat (truth empty without)
  std::array<double, 2> iri_truth{}, iri_estimate{};  ///< left, right [m/km]; NaN if not computed
  /// With ComfortOptions::keep_series: the first seat's vertical specific force f_z [m/s^2] at
  /// each sample (truth empty without a reference).
  std::vector<double> time, f_z_truth, f_z_estimate;
};

struct ComfortOptions {
  std::vector<std::string> estimate_files;
  std::string reference_dir;               ///< "" = estimates only
  std::vector<vehicle::SeatPoint> seats;   ///< at least one
  std::string vehicle_name;                ///< the seats' vehicle: a reference of another is refused ("" = not checked)
  double gravity = kStandardGravity;       ///< [m/s^2]
  double speed = 0.0;                      ///< [m/s] for the IRI without a reference (0: no IRI)
  double iri_spacing = 0.025;              ///< [m]
  bool keep_series = false;                ///< keep the first seat's f_z series (comfort_series_csv)
  /// Files evaluated in parallel (threads); the result and the error thrown for a bad input (that
  /// of the first file in the list's order) do not depend on it.
  int jobs = 1;
};

/// Every estimate file (and its smoothed states) evaluated; each reference run is read once
/// (its root attributes, /config/vehicle_yaml and /truth/{time, z, z_dot, z_ddot,
/// contact_height}) and only its truth's metrics are kept. Throws io::Hdf5Error for an
/// unreadable file, std::invalid_argument for a run too short for the weightings (5 s), a
/// missing reference or another vehicle than the seats' file (naming the file).
std::vector<ComfortRun> evaluate_comfort(const reduced::ReducedModel& model, const ComfortOptions& options);

/// Per run: one row per estimator run and seat (truth, estimate, relative error of a_wz, VDV,
/// MTVV, a_v) and the IRI of both tracks (truth, estimate, relative error). Key "comfort_runs".
evaluation::Table comfort_run_table(const std::vector<ComfortRun>& runs);

/// The first seat's vertical series of a run kept with keep_series, as CSV: time [s], f_z truth
/// and estimate [m/s^2], their Wk-weighted a_w and running r.m.s. (tau 1 s; empty before the first
/// full window) [m/s^2]; the truth's columns empty without a reference (scripts/plot_comfort.py).
std::string comfort_series_csv(const ComfortRun& run);

/// Per estimator and group (`group_by`: "symmetry" for the paper's matrix, "class" for ISO 8608
/// roads, "all"): the number of runs, the mean and worst |relative error| of the first seat's
/// a_wz, VDV and MTVV, and of the IRI (both tracks; with `iri_classes`, only runs of those
/// road classes, e.g. "BCD"), and the worst run's id. Key "comfort".
evaluation::Table comfort_group_table(const std::vector<ComfortRun>& runs, const std::string& group_by,
                                      const std::string& iri_classes = "");

}  // namespace ridesense::pipeline
