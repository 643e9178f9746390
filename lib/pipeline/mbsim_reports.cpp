#include "pipeline/mbsim_reports.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "io/reference_file.h"

namespace ridesense::pipeline {
namespace {

using multibody::Coord;
using multibody::CornerIndex;

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

/// printf-style formatting into a std::string.
std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  va_list args;
  va_start(args, fmt);
  va_list copy;
  va_copy(copy, args);
  const int size = std::vsnprintf(nullptr, 0, fmt, copy);
  va_end(copy);
  std::string text(size > 0 ? static_cast<size_t>(size) : 0, '\0');
  if (size > 0) std::vsnprintf(text.data(), text.size() + 1, fmt, args);
  va_end(args);
  return text;
}

}  // namespace

std::string format_static_equilibrium(const multibody::VehicleModel& model,
                                      const multibody::StaticEquilibrium& eq,
                                      multibody::VehicleData& data_at_eq) {
  const std::array<vehicle::ContactInput, vehicle::kNumCorners> flat_road{};
  const multibody::EvaluationStatus status =
      multibody::evaluate(model, data_at_eq, eq.z, multibody::GenVec::Zero(), flat_road,
                          multibody::EvaluationLevel::kDynamics);
  if (status != multibody::EvaluationStatus::kOk)
    throw std::runtime_error(std::string("format_static_equilibrium: evaluation at the static "
                                         "equilibrium failed: ") +
                             multibody::to_string(status));
  const vehicle::VehicleParameters& par = model.parameters();

  std::string out = "Static equilibrium on a flat road (z_dot = 0)\n";
  out += format("  solver: %s after %d Newton iterations, force residual max|Q_j| = %.3e N\n",
                eq.converged ? "converged" : "NOT converged", eq.iterations, eq.force_residual);
  const double roll = eq.z[Coord::kRoll], pitch = eq.z[Coord::kPitch];
  out += format("  z_CG  = %.6f m\n", eq.z[Coord::kZ]);
  out += format("  roll  = % .6e rad = % .6f deg\n", roll, roll * kRadToDeg);
  out += format("  pitch = % .6e rad = % .6f deg (positive = nose down)\n\n", pitch,
                pitch * kRadToDeg);

  out += format("%-6s %10s %10s %11s %11s %10s %10s %10s %10s\n", "corner", "z_i [m]", "dl [m]",
                "F_s [N]", "F_z [N]", "r_l [m]", "MR [-]", "a_i [m]", "b_i [m]");
  double tyre_total = 0.0, tyre_front = 0.0;
  for (int i = 0; i < vehicle::kNumCorners; ++i) {
    const multibody::CornerState& cs = data_at_eq.corners[i];
    const auto dl_row = cs.r.row(CornerIndex::kDl);
    const double motion_ratio = dl_row[Coord::kZ];
    out += format("%-6s %10.6f %10.6f %11.2f %11.2f %10.6f %10.6f %10.6f %10.6f\n",
                  vehicle::kCornerNames[i], eq.z[Coord::wheel_z(i)], cs.strut_length,
                  cs.strut_force, cs.tyre_force, cs.loaded_radius, motion_ratio,
                  dl_row[Coord::kRoll] / motion_ratio, dl_row[Coord::kPitch] / motion_ratio);
    tyre_total += cs.tyre_force;
    if (vehicle::is_front(i)) tyre_front += cs.tyre_force;
  }
  const double weight = par.total_mass() * par.gravity;
  out += format("\n  total tyre load        %.2f N\n", tyre_total);
  out += format("  total weight m g       %.2f N (%.3f kg x %.4f m/s^2)\n", weight,
                par.total_mass(), par.gravity);
  out += format("  load - weight          %.3e N\n", tyre_total - weight);
  out += format("  front axle load share  %.2f %%\n",
                tyre_total > 0.0 ? 100.0 * tyre_front / tyre_total : 0.0);
  out += format("  force residual         %.3e N\n", eq.force_residual);
  return out;
}

void write_kinematics_csv(std::ostream& out,
                          const std::vector<multibody::CornerTravelPoint>& points) {
  out << kKinematicsCsvHeader << '\n';
  for (const multibody::CornerTravelPoint& p : points) {
    out << format("%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g\n", p.travel,
                  p.strut_length, p.motion_ratio, p.wheel_rate_ratio, p.roll_lever,
                  p.pitch_lever, p.wheel_centre_lateral_shift,
                  p.wheel_centre_longitudinal_shift, p.camber_change);
  }
}

ReferenceFolderSummary summarise_reference_folder(const std::string& folder) {
  std::vector<std::filesystem::path> files;
  if (!std::filesystem::is_directory(folder))
    throw std::invalid_argument(folder + ": not a folder");
  for (const auto& e : std::filesystem::directory_iterator(folder))
    if (e.path().extension() == ".h5") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  ReferenceFolderSummary s;
  s.files = files.size();
  s.text = format("%-36s %8s %10s %12s %12s %12s %8s\n", "scenario", "samples", "losses",
                  "max|phi| [m]", "max dl [m]", "min dl [m]", "wall [s]");
  for (const auto& p : files) {
    try {
      const io::ReferenceFile f = io::read_reference_file(p.string());
      double residual = 0, dl_max = -1e9, dl_min = 1e9;
      for (double v : f.constraint_residual.data) residual = std::max(residual, v);
      for (double v : f.strut_length.data) {
        dl_max = std::max(dl_max, v);
        dl_min = std::min(dl_min, v);
      }
      s.text += format("%-36s %8zu %10lld %12.2e %12.4f %12.4f %8.3f\n", f.scenario_id.c_str(),
                       f.truth_time.rows, static_cast<long long>(f.contact_losses), residual, dl_max,
                       dl_min, f.wall_time);
    } catch (const std::exception& e) {
      ++s.unreadable;
      s.text += format("%-36s unreadable: %s\n", p.filename().string().c_str(), e.what());
    }
  }
  s.text += format("%zu file(s), %d unreadable or incomplete\n", files.size(), s.unreadable);
  return s;
}

}  // namespace ridesense::pipeline
