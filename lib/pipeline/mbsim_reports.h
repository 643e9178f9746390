// Human- and machine-readable reports of the 14-dof reference model (mbsim): the static
// equilibrium table (SPEC section 3, "Start") and the chassis-fixed suspension kinematics that
// fitmodel fits (paper section 3.1, eqs. 26-28; SPEC section 6), and the summary of a dataset
// folder (mbsim summary). Formatting only: the numbers come from multibody/static_equilibrium.h,
// multibody/suspension_kinematics.h and the reference files (io/reference_file.h).
#pragma once

#include <cstddef>
#include <ostream>
#include <string>
#include <vector>

#include "multibody/static_equilibrium.h"
#include "multibody/suspension_kinematics.h"
#include "multibody/vehicle_model.h"

namespace ridesense::pipeline {

/// A plain-text table of the static equilibrium `eq` of `model` on a flat road:
///   - chassis: z_CG [m], roll and pitch [rad and deg] (positive pitch = nose down);
///   - one row per corner (FL, FR, RL, RR) with columns
///       z_i [m]  dl [m]  F_s [N]  F_z [N]  r_l [m]  MR [-]  a_i [m]  b_i [m]
///     wheel-centre height, strut length, strut force (eq. 7, + pushes the mounts apart), tyre
///     force (eq. 6), loaded radius, motion ratio MR = d dl / d z_CG (eq. 26) and the lever arms
///     a_i, b_i (eqs. 27-28, signed in the ISO frame);
///   - total tyre load against the total weight m g [N], the front axle load share
///     100 (F_z,FL + F_z,FR) / sum F_z [%], and the solver's force residual max |Q_j| [N, N m].
/// Lengths are printed to 1e-6 m, forces to 0.01 N, MR and angles in rad to 6 significant
/// digits or decimals, the load share to 0.01 %.
/// `data_at_eq` is a workspace of `model`: on return it holds the evaluation at eq.z with
/// z_dot = 0 (EvaluationLevel::kDynamics), which the table is printed from.
/// Throws std::runtime_error if that evaluation fails.
std::string format_static_equilibrium(const multibody::VehicleModel& model,
                                      const multibody::StaticEquilibrium& eq,
                                      multibody::VehicleData& data_at_eq);

/// Column names of write_kinematics_csv, in order (units in the suffix).
inline constexpr const char* kKinematicsCsvHeader =
    "travel_m,strut_length_m,motion_ratio,wheel_rate_ratio,roll_lever_m,pitch_lever_m,"
    "wheel_centre_lateral_shift_m,wheel_centre_longitudinal_shift_m,camber_change_rad";

/// Writes `points` (one corner's sweep, multibody::sweep_corner_travel) as CSV: the header
/// kKinematicsCsvHeader, then one row per point in the given order, every value with %.17g
/// (round-trips a double exactly), '\n' line ends. The mass matrices are not written. The
/// caller checks the stream's state.
void write_kinematics_csv(std::ostream& out,
                          const std::vector<multibody::CornerTravelPoint>& points);

/// `mbsim summary`: one line per reference file (*.h5, in name order) of a dataset folder.
struct ReferenceFolderSummary {
  /// The table: a header line; per file its scenario id, truth samples, contact losses,
  /// max |phi| (the constraint residual) [m], max and min strut length [m] and the wall time of
  /// the run [s], or "<file name> unreadable: <reason>" for a file that cannot be read or is
  /// incomplete; then "<files> file(s), <unreadable> unreadable or incomplete".
  std::string text;
  std::size_t files = 0;
  int unreadable = 0;
};

/// Reads every reference file of `folder` (an unreadable one is a line of the summary, not an
/// exception). Throws std::invalid_argument "<folder>: not a folder" if it is none.
ReferenceFolderSummary summarise_reference_folder(const std::string& folder);

}  // namespace ridesense::pipeline
