#include "io/reference_file.h"

#include <cstdio>

#include "math/random.h"
#include "vehicle/parameters.h"

namespace ridesense::io {
namespace {

using multibody::Coord;
using multibody::TruthSample;

const std::vector<std::string> kRideColumns = {"z_CG", "phi", "theta", "z_FL", "z_FR", "z_RL", "z_RR"};
const std::vector<std::string> kRideUnits = {"m", "rad", "rad", "m", "m", "m", "m"};
constexpr std::array<int, 7> kRideIndex = {Coord::kZ, Coord::kRoll, Coord::kPitch, 6, 7, 8, 9};

std::vector<std::string> with_suffix(const std::vector<std::string>& names, const std::string& suffix) {
  std::vector<std::string> out;
  for (const auto& n : names) out.push_back(n + suffix);
  return out;
}
std::vector<std::string> corner_columns(const std::string& prefix) {
  std::vector<std::string> out;
  for (const char* c : vehicle::kCornerNames) out.push_back(prefix + "_" + c);
  return out;
}
std::vector<std::string> same_unit(const std::string& unit, std::size_t n) {
  return std::vector<std::string>(n, unit);
}
std::vector<std::string> rate_units(const std::vector<std::string>& units, const std::string& per) {
  std::vector<std::string> out;
  for (const auto& u : units) out.push_back(u + per);
  return out;
}

/// Builds a [N, k] row-major table from the samples with `fill(sample, row_pointer)`.
template <typename Fill>
Table truth_table(const std::vector<TruthSample>& samples, std::vector<std::string> columns,
                  std::vector<std::string> units, Fill fill) {
  Table t;
  t.rows = samples.size();
  t.cols = columns.size();
  t.data.resize(t.rows * t.cols);
  for (std::size_t r = 0; r < t.rows; ++r) fill(samples[r], &t.data[r * t.cols]);
  t.columns = std::move(columns);
  t.units = std::move(units);
  return t;
}

template <int Cols>
Table signal_table(const multibody::SignalTable<Cols>& m, std::vector<std::string> columns,
                   std::vector<std::string> units) {
  Table t;
  t.rows = static_cast<std::size_t>(m.rows());
  t.cols = Cols;
  t.data.assign(m.data(), m.data() + m.size());  // row-major already
  t.columns = std::move(columns);
  t.units = std::move(units);
  return t;
}

std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

std::string reference_fingerprint(const ReferenceInputs& in) {
  const vehicle::SimulationSettings& s = in.scenarios->simulation;
  const vehicle::Scenario& sc = *in.scenario;
  std::string canon = std::string(kReferenceFormat) + "/" + std::to_string(kReferenceVersion) +
                      "/" + kToolVersion + "|vehicle " + in.vehicle->hash + "|sensors " +
                      in.sensors->hash + "|seed " + std::to_string(in.seed);
  canon += "|sim " + fmt(s.output_step) + " " + fmt(s.relative_tolerance) + " " +
           fmt(s.abs_tol_position) + " " + fmt(s.abs_tol_velocity) + " " +
           std::to_string(s.max_steps) + " " + fmt(s.max_step) + " " +
           std::to_string(static_cast<int>(s.nonlinear_solver));
  canon += "|scenario " + sc.id + " " + fmt(sc.speed) + " " + vehicle::to_string(sc.shape) + " " +
           fmt(sc.height) + " " + fmt(sc.length) + " " + vehicle::to_string(sc.side) + " " +
           fmt(sc.obstacle_time) + " " + fmt(sc.duration);
  // Only a road other than the paper's half-sine adds to the text: the paper's fingerprints (and
  // so the reuse of existing reference files) are unchanged.
  if (sc.road != vehicle::RoadKind::kHalfSine) {
    canon += "|road " + std::string(vehicle::to_string(sc.road)) + " " + sc.road_spec;
  }
  canon += "|noise " + fmt(in.noise.accelerometer) + " " + fmt(in.noise.gyroscope) + " " +
           fmt(in.noise.deflection);
  return config_hash(canon);
}

void write_reference_file(const std::string& path, const ReferenceInputs& in,
                          const multibody::SimulationResult& run,
                          const multibody::StaticEquilibrium& eq,
                          const multibody::SensorSignals& sensors, double wall_time) {
  const auto& samples = run.samples;
  Hdf5Writer w(path);
  w.set_format(kReferenceFormat, kReferenceVersion);
  const vehicle::Scenario& sc = *in.scenario;
  w.set_attribute("/", "scenario_id", sc.id);
  w.set_attribute("/", "seed", in.seed);
  w.set_attribute("/", "tool_version", std::string(kToolVersion));
  w.set_attribute("/", "input_fingerprint", reference_fingerprint(in));
  w.set_attribute("/", "speed_mps", sc.speed);
  w.set_attribute("/", "shape", std::string(vehicle::to_string(sc.shape)));
  w.set_attribute("/", "height_m", sc.height);
  w.set_attribute("/", "length_m", sc.length);
  w.set_attribute("/", "side", std::string(vehicle::to_string(sc.side)));
  w.set_attribute("/", "obstacle_time_s", sc.obstacle_time);
  w.set_attribute("/", "duration_s", sc.duration);
  w.set_attribute("/", "wheelbase_m", in.vehicle->parameters.wheelbase());
  if (sc.road != vehicle::RoadKind::kHalfSine) {
    w.set_attribute("/", "road", std::string(vehicle::to_string(sc.road)));
    w.set_attribute("/", "road_spec", sc.road_spec);
    w.set_attribute("/", "road_class", sc.road_class);
    w.set_attribute("/", "road_gd_n0_m3", sc.road_gd_n0);
    w.set_attribute("/", "road_seed", sc.road_seed);
    w.set_attribute("/", "road_symmetric", std::string(sc.road_symmetric ? "yes" : "no"));
    w.set_attribute("/", "road_fade_in_m", sc.road_fade_in);
  }
  w.set_attribute("/", "noise_scale_accelerometer", in.noise.accelerometer);
  w.set_attribute("/", "noise_scale_gyroscope", in.noise.gyroscope);
  w.set_attribute("/", "noise_scale_deflection", in.noise.deflection);

  w.write_text("/config/vehicle_yaml", in.vehicle->text);
  w.write_text("/config/sensors_yaml", in.sensors->text);
  w.write_text("/config/scenarios_yaml", in.scenarios->text);

  w.write_table("/truth/time", truth_table(samples, {"t"}, {"s"}, [](const TruthSample& s, double* r) { r[0] = s.time; }));
  w.write_table("/truth/z", truth_table(samples, kRideColumns, kRideUnits, [](const TruthSample& s, double* r) {
    for (int k = 0; k < 7; ++k) r[k] = s.z[kRideIndex[k]];
  }));
  w.write_table("/truth/z_dot", truth_table(samples, with_suffix(kRideColumns, "_dot"), rate_units(kRideUnits, "/s"),
                                            [](const TruthSample& s, double* r) {
                                              for (int k = 0; k < 7; ++k) r[k] = s.z_dot[kRideIndex[k]];
                                            }));
  w.write_table("/truth/z_ddot", truth_table(samples, with_suffix(kRideColumns, "_ddot"), rate_units(kRideUnits, "/s^2"),
                                             [](const TruthSample& s, double* r) {
                                               for (int k = 0; k < 7; ++k) r[k] = s.z_ddot[kRideIndex[k]];
                                             }));
  auto corners = [&](const char* name, const std::string& prefix, const std::string& unit, auto member) {
    w.write_table(std::string("/truth/") + name,
                  truth_table(samples, corner_columns(prefix), same_unit(unit, 4), [&](const TruthSample& s, double* r) {
                    for (int i = 0; i < 4; ++i) r[i] = (s.*member)[i];
                  }));
  };
  corners("strut_length", "dl", "m", &TruthSample::strut_length);
  corners("strut_rate", "dl_dot", "m/s", &TruthSample::strut_rate);
  corners("strut_force", "Fs", "N", &TruthSample::strut_force);
  corners("contact_height", "zr", "m", &TruthSample::contact_height);
  corners("contact_rate", "zr_dot", "m/s", &TruthSample::contact_rate);
  corners("loaded_radius", "rl", "m", &TruthSample::loaded_radius);
  corners("tyre_force", "Fz", "N", &TruthSample::tyre_force);
  w.write_table("/truth/planar", truth_table(samples, {"x", "y", "psi", "x_dot", "y_dot", "psi_dot"},
                                             {"m", "m", "rad", "m/s", "m/s", "rad/s"}, [](const TruthSample& s, double* r) {
                                               r[0] = s.z[Coord::kX];
                                               r[1] = s.z[Coord::kY];
                                               r[2] = s.z[Coord::kYaw];
                                               r[3] = s.z_dot[Coord::kX];
                                               r[4] = s.z_dot[Coord::kY];
                                               r[5] = s.z_dot[Coord::kYaw];
                                             }));
  std::vector<std::string> spin_cols = corner_columns("spin");
  for (const auto& c : corner_columns("spin_dot")) spin_cols.push_back(c);
  std::vector<std::string> spin_units = same_unit("rad", 4);
  for (int i = 0; i < 4; ++i) spin_units.push_back("rad/s");
  w.write_table("/truth/wheel_spin", truth_table(samples, spin_cols, spin_units, [](const TruthSample& s, double* r) {
    for (int i = 0; i < 4; ++i) {
      r[i] = s.z[Coord::spin(i)];
      r[4 + i] = s.z_dot[Coord::spin(i)];
    }
  }));
  w.write_table("/truth/chassis_acceleration", truth_table(samples, {"a_x", "a_y", "a_z"}, same_unit("m/s^2", 3),
                                                           [](const TruthSample& s, double* r) {
                                                             for (int k = 0; k < 3; ++k) r[k] = s.chassis_acceleration[k];
                                                           }));
  w.write_table("/truth/constraint_residual", truth_table(samples, {"phi_max"}, {"m"}, [](const TruthSample& s, double* r) {
    r[0] = s.constraint_residual;
  }));
  w.write_table("/truth/energy", truth_table(samples, {"E"}, {"J"}, [](const TruthSample& s, double* r) { r[0] = s.energy; }));
  // Only with tangential tyre forces (tyre.horizontal): a file of the paper's vehicle is as before.
  if (in.vehicle->parameters.has_horizontal_tyres()) {
    auto tangential = [&](const char* name, const std::string& x, const std::string& y, const std::string& unit,
                          auto longitudinal, auto lateral) {
      std::vector<std::string> cols = corner_columns(x);
      for (const auto& c : corner_columns(y)) cols.push_back(c);
      w.write_table(std::string("/truth/") + name,
                    truth_table(samples, cols, same_unit(unit, 8), [&](const TruthSample& s, double* r) {
                      for (int i = 0; i < 4; ++i) {
                        r[i] = (s.*longitudinal)[i];
                        r[4 + i] = (s.*lateral)[i];
                      }
                    }));
    };
    tangential("tyre_force_horizontal", "Fx", "Fy", "N", &TruthSample::tyre_force_longitudinal,
               &TruthSample::tyre_force_lateral);
    tangential("tyre_deflection_horizontal", "dx", "dy", "m", &TruthSample::tyre_deflection_longitudinal,
               &TruthSample::tyre_deflection_lateral);
  }

  Table st;
  st.rows = sensors.time.size();
  st.cols = 1;
  st.data = sensors.time;
  st.columns = {"t"};
  st.units = {"s"};
  w.write_table("/sensors/time", st);
  const std::vector<std::string> f = {"f_x", "f_y", "f_z"}, om = {"omega_x", "omega_y", "omega_z"};
  w.write_table("/sensors/accelerometer_clean", signal_table(sensors.accelerometer_clean, f, same_unit("m/s^2", 3)));
  w.write_table("/sensors/accelerometer", signal_table(sensors.accelerometer, f, same_unit("m/s^2", 3)));
  w.write_table("/sensors/gyroscope_clean", signal_table(sensors.gyroscope_clean, om, same_unit("rad/s", 3)));
  w.write_table("/sensors/gyroscope", signal_table(sensors.gyroscope, om, same_unit("rad/s", 3)));
  w.write_table("/sensors/deflection_clean", signal_table(sensors.deflection_clean, corner_columns("dl"), same_unit("m", 4)));
  w.write_table("/sensors/deflection", signal_table(sensors.deflection, corner_columns("dl"), same_unit("m", 4)));

  const auto& st_ = run.statistics;
  w.create_group("/solver");
  w.set_attribute("/solver", "integrator", std::string("CVODE Adams"));
  w.set_attribute("/solver", "nonlinear_solver",
                  std::string(in.scenarios->simulation.nonlinear_solver == vehicle::NonlinearSolver::kFixedPoint
                                  ? "fixed_point"
                                  : "newton_dense"));
  w.set_attribute("/solver", "steps", static_cast<std::int64_t>(st_.steps));
  w.set_attribute("/solver", "rhs_evaluations", static_cast<std::int64_t>(st_.rhs_evaluations));
  w.set_attribute("/solver", "linear_setups", static_cast<std::int64_t>(st_.linear_setups));
  w.set_attribute("/solver", "error_test_failures", static_cast<std::int64_t>(st_.error_test_failures));
  w.set_attribute("/solver", "nonlinear_failures", static_cast<std::int64_t>(st_.nonlinear_failures));
  w.set_attribute("/solver", "root_returns", static_cast<std::int64_t>(st_.root_returns));
  w.set_attribute("/solver", "restarts", static_cast<std::int64_t>(st_.restarts));
  w.set_attribute("/solver", "contact_losses", static_cast<std::int64_t>(run.contact_losses));
  w.set_attribute("/solver", "wall_time_s", wall_time);
  w.create_group("/equilibrium");
  w.set_attribute("/equilibrium", "force_residual_N", eq.force_residual);
  w.set_attribute("/equilibrium", "iterations", static_cast<std::int64_t>(eq.iterations));
  w.set_attribute("/equilibrium", "z_CG_m", eq.z[Coord::kZ]);
  w.set_attribute("/equilibrium", "pitch_rad", eq.z[Coord::kPitch]);
  w.set_attribute("/equilibrium", "roll_rad", eq.z[Coord::kRoll]);
  w.commit();
}

std::optional<std::string> existing_reference_fingerprint(const std::string& path) {
  try {
    Hdf5Reader r(path);
    r.require_format(kReferenceFormat, kReferenceVersion);
    return r.string_attribute("/", "input_fingerprint");
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

ReferenceFile read_reference_file(const std::string& path) { return read_reference_file(path, ReferenceParts{}); }

ReferenceFile read_reference_file(const std::string& path, const ReferenceParts& parts) {
  Hdf5Reader r(path);
  r.require_format(kReferenceFormat, kReferenceVersion);
  ReferenceFile f;
  f.path = path;
  f.scenario_id = r.string_attribute("/", "scenario_id");
  f.input_fingerprint = r.string_attribute("/", "input_fingerprint");
  f.seed = r.uint_attribute("/", "seed");
  f.scenario.id = f.scenario_id;
  f.scenario.speed = r.double_attribute("/", "speed_mps");
  f.scenario.height = r.double_attribute("/", "height_m");
  f.scenario.length = r.double_attribute("/", "length_m");
  f.scenario.obstacle_time = r.double_attribute("/", "obstacle_time_s");
  f.scenario.duration = r.double_attribute("/", "duration_s");
  f.wheelbase = r.double_attribute("/", "wheelbase_m");
  if (r.has_attribute("/", "input_fingerprint")) f.fingerprint = r.string_attribute("/", "input_fingerprint");
  if (parts.config) {
    const LoadedVehicle stored_vehicle =
        load_vehicle_from_string(r.read_text("/config/vehicle_yaml"), path + ":/config/vehicle_yaml");
    f.gravity = stored_vehicle.parameters.gravity;
    f.vehicle_name = stored_vehicle.parameters.name;
    f.sensors = load_sensors_from_string(r.read_text("/config/sensors_yaml"), path + ":/config/sensors_yaml")
                    .parameters;
  }
  f.noise.accelerometer = r.double_attribute("/", "noise_scale_accelerometer");
  f.noise.gyroscope = r.double_attribute("/", "noise_scale_gyroscope");
  f.noise.deflection = r.double_attribute("/", "noise_scale_deflection");
  const std::string shape = r.string_attribute("/", "shape");
  const std::string side = r.string_attribute("/", "side");
  bool shape_ok = false, side_ok = false;
  for (auto v : {vehicle::ObstacleShape::kFlat, vehicle::ObstacleShape::kBump, vehicle::ObstacleShape::kPothole})
    if (shape == vehicle::to_string(v)) f.scenario.shape = v, shape_ok = true;
  for (auto v : {vehicle::ObstacleSide::kBoth, vehicle::ObstacleSide::kLeft, vehicle::ObstacleSide::kRight})
    if (side == vehicle::to_string(v)) f.scenario.side = v, side_ok = true;
  if (!shape_ok || !side_ok)
    throw Hdf5Error(path, "/", "unknown shape '" + shape + "' or side '" + side + "'");
  if (r.has_attribute("/", "road")) {
    const std::string road = r.string_attribute("/", "road");
    bool road_ok = false;
    for (auto v : {vehicle::RoadKind::kEvents, vehicle::RoadKind::kIso8608, vehicle::RoadKind::kProfile})
      if (road == vehicle::to_string(v)) f.scenario.road = v, road_ok = true;
    if (!road_ok) throw Hdf5Error(path, "/", "unknown road '" + road + "'");
    f.scenario.road_spec = r.string_attribute("/", "road_spec");
    f.scenario.road_class = r.string_attribute("/", "road_class");
    f.scenario.road_gd_n0 = r.double_attribute("/", "road_gd_n0_m3");
    f.scenario.road_seed = r.uint_attribute("/", "road_seed");
    f.scenario.road_symmetric = r.string_attribute("/", "road_symmetric") == "yes";
    f.scenario.road_fade_in = r.double_attribute("/", "road_fade_in_m");
  }
  const bool ride = parts.all_truth || parts.ride_truth, rates = parts.all_truth || parts.chassis_rates;
  const bool corner_rates = parts.all_truth || parts.corner_rates;
  if (ride || rates || corner_rates) f.truth_time = r.read_table("/truth/time", 1, 0, {"t"});
  const std::size_t n = f.truth_time.rows;
  if (ride) f.z = r.read_table("/truth/z", 7, n, kRideColumns);
  if (rates) {
    if (!ride) f.z = r.read_table("/truth/z", 7, n, kRideColumns);
    f.z_dot = r.read_table("/truth/z_dot", 7, n, with_suffix(kRideColumns, "_dot"));
    f.z_ddot = r.read_table("/truth/z_ddot", 7, n, with_suffix(kRideColumns, "_ddot"));
  }
  if (ride) f.strut_length = r.read_table("/truth/strut_length", 4, n, corner_columns("dl"));
  if (corner_rates) f.strut_rate = r.read_table("/truth/strut_rate", 4, n, corner_columns("dl_dot"));
  if (parts.all_truth) f.strut_force = r.read_table("/truth/strut_force", 4, n, corner_columns("Fs"));
  if (ride || rates) f.contact_height = r.read_table("/truth/contact_height", 4, n, corner_columns("zr"));
  if (corner_rates) f.contact_rate = r.read_table("/truth/contact_rate", 4, n, corner_columns("zr_dot"));
  if (ride) f.loaded_radius = r.read_table("/truth/loaded_radius", 4, n, corner_columns("rl"));
  if (parts.all_truth) {
    f.tyre_force = r.read_table("/truth/tyre_force", 4, n, corner_columns("Fz"));
    f.planar = r.read_table("/truth/planar", 6, n);
    f.wheel_spin = r.read_table("/truth/wheel_spin", 8, n);
    f.chassis_acceleration = r.read_table("/truth/chassis_acceleration", 3, n);
    f.constraint_residual = r.read_table("/truth/constraint_residual", 1, n);
    f.energy = r.read_table("/truth/energy", 1, n);
  }
  if (!parts.sensors) return f;
  f.sensor_time = r.read_table("/sensors/time", 1, 0, {"t"});
  const std::size_t m = f.sensor_time.rows;
  f.accelerometer = r.read_table("/sensors/accelerometer", 3, m);
  f.accelerometer_clean = r.read_table("/sensors/accelerometer_clean", 3, m);
  f.gyroscope = r.read_table("/sensors/gyroscope", 3, m);
  f.gyroscope_clean = r.read_table("/sensors/gyroscope_clean", 3, m);
  f.deflection = r.read_table("/sensors/deflection", 4, m, corner_columns("dl"));
  f.deflection_clean = r.read_table("/sensors/deflection_clean", 4, m, corner_columns("dl"));
  f.contact_losses = r.int_attribute("/solver", "contact_losses");
  f.wall_time = r.double_attribute("/solver", "wall_time_s");
  return f;
}

}  // namespace ridesense::io
