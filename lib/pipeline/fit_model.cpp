#include "pipeline/fit_model.h"

#include <chrono>
#include <cstdio>

#include "fileio/text_file.h"
#include "io/config_loader.h"
#include "io/reduced_model_file.h"
#include "io/reference_file.h"
#include "multibody/vehicle_model.h"
#include "pipeline/generate.h"

namespace ridesense::pipeline {
namespace {

/// What the model file records of how it was fitted.
io::FitProvenance fit_provenance(const FitModelRequest& request, const io::LoadedVehicle& vehicle,
                                 const reduced::FitResult& result) {
  const reduced::FitOptions& options = request.options;
  io::FitProvenance prov;
  prov.vehicle_path = request.vehicle_path;
  prov.vehicle_hash = vehicle.hash;
  prov.tool_version = io::kToolVersion;
  prov.travel_min = options.travel_min;
  prov.travel_max = options.travel_max;
  prov.travel_points = options.travel_points;
  prov.constraint_heave = options.constraint_heave;
  prov.constraint_roll = options.constraint_roll;
  prov.constraint_pitch = options.constraint_pitch;
  prov.constraint_wheel = options.constraint_wheel;
  prov.constraint_samples = options.constraint_samples;
  prov.constraint_seed = options.seed;
  for (int i = 0; i < 4; ++i) {
    const auto& r = result.residuals[i];
    auto& p = prov.residuals[i];
    p.motion_ratio_rms = r.motion_ratio_rms;
    p.motion_ratio_max = r.motion_ratio_max;
    p.inverse_mass_rms = r.inverse_mass_rms;
    p.inverse_mass_max = r.inverse_mass_max;
    p.constraint_rms = r.constraint_rms;
    p.constraint_max = r.constraint_max;
  }
  return prov;
}

}  // namespace

std::string fit_samples_csv(const reduced::FitResult& fit) {
  std::string csv = "corner,travel_m,strut_length_m,quantity,multibody,polynomial\n";
  char line[256];
  for (const auto& s : fit.samples) {
    std::snprintf(line, sizeof line, "%s,%.17g,%.17g,%s,%.17g,%.17g\n", vehicle::kCornerNames[s.corner],
                  s.travel, s.strut_length, s.quantity.c_str(), s.multibody, s.polynomial);
    csv += line;
  }
  return csv;
}

std::string fit_model_files(const FitModelRequest& request) {
  const io::LoadedVehicle vehicle = io::load_vehicle(request.vehicle_path);
  check_vehicle_assembles(vehicle);
  const auto t0 = std::chrono::steady_clock::now();
  const multibody::VehicleModel model(vehicle.parameters);
  const reduced::FitResult result = reduced::fit_reduced_model(model, request.options);
  const io::FitProvenance prov = fit_provenance(request, vehicle, result);
  // The samples first: the model is what the next stage reads, so it is written last and
  // only if everything before it succeeded (G11).
  if (!request.samples_path.empty())
    io::write_file_atomically(request.samples_path, fit_samples_csv(result), "fit samples CSV");
  io::write_reduced_model_file(request.model_path, result.parameters, prov);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  char line[256];  // the rows below are of bounded length; the path is not
  std::snprintf(line, sizeof line, "%.2f", wall);
  std::string report = "fitmodel: wrote " + request.model_path + " (vehicle hash " + vehicle.hash + ") in " + line + " s\n";
  std::snprintf(line, sizeof line, "%-6s %10s %10s %10s %10s %12s %12s\n", "corner", "dl_st [m]", "a_i [m]",
                "b_i [m]", "MR_st", "MR rms res", "f* rms [m]");
  report += line;
  for (int i = 0; i < 4; ++i) {
    const auto& c = result.parameters.corners[i];
    std::snprintf(line, sizeof line, "%-6s %10.5f %10.5f %10.5f %10.5f %12.2e %12.2e\n", vehicle::kCornerNames[i],
                  c.strut_length_static, c.roll_lever, c.pitch_lever, c.motion_ratio.c0,
                  result.residuals[i].motion_ratio_rms, result.residuals[i].constraint_rms);
    report += line;
  }
  return report;
}

}  // namespace ridesense::pipeline
