#include "io/reduced_model_file.h"
#include "io/detail_text.h"

#include <unistd.h>  // fsync

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>
#include <utility>
#include <vector>

#include "fileio/text_file.h"
#include "fileio/yaml_reader.h"

namespace ridesense::io {

namespace {

namespace fs = std::filesystem;

using reduced::CornerModel;
using reduced::Mat7;
using reduced::ReducedModelParameters;
using reduced::Vec7;
using Constraint = math::MultiQuadratic<4>;

constexpr std::array<const char*, 4> kCornerNames = {"FL", "FR", "RL", "RR"};
constexpr std::array<const char*, 7> kRideCoordinates = {"z_CG", "phi",  "theta", "z_FL",
                                                        "z_FR", "z_RL", "z_RR"};
/// Rows k of the corner's chassis column M_r^-1(k, 3+i).
constexpr std::array<const char*, 3> kChassisRows = {"z_CG", "phi", "theta"};

/// Relative tolerance of the symmetry of inverse_mass_static, against the entry's natural scale
/// sqrt(|A_ii A_jj|) (>= |A_ij| for a positive definite matrix) so that near-zero couplings of a
/// badly scaled matrix are judged fairly.
using detail::kSymmetryRelTol;

/// Minimum number of f* samples: one per coefficient of the full quadratic (least squares).
constexpr int kMinConstraintSamples = Constraint::kTerms;
static_assert(Constraint::kTerms == 15, "f* is a full quadratic in 4 variables");


template <typename Values>
std::string flow_list(const Values& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) out += ", ";
    out += yaml_number(values[i]);
  }
  return out + "]";
}

std::string flow_list(const math::Quadratic& p) {
  return flow_list(std::array<double, 3>{p.c0, p.c1, p.c2});
}

std::string flow_list(const Vec7& v) {
  std::array<double, 7> values{};
  for (int i = 0; i < 7; ++i) values[i] = v[i];
  return flow_list(values);
}

std::string residual_pair(double rms, double max_abs) {
  return "{rms: " + yaml_number(rms) + ", max_abs: " + yaml_number(max_abs) + "}";
}

using detail::is_config_hash;

// ---------------------------------------------------------------------------------------------
// Reading

using detail::value_of;

/// Reads `format:` and `version:` first, so that a file of another kind is reported as such
/// rather than as a list of unknown keys.
void check_model_header(const YAML::Node& root, const std::string& file) {
  if (!root.IsMap()) {
    Location{file, line_of(root), kDocumentKeyPath}.fail(
        "not a map", describe(root), std::string("a map with format: ") + kReducedModelFormat);
  }
  const MapReader header(root, file, "", {"format", "version"}, UnknownKeys::kIgnore);
  const std::string found = header.require_string("format");
  if (found != kReducedModelFormat) {
    header.fail("format", "wrong file format", found, kReducedModelFormat);
  }
  const int version = header.require_int("version");
  if (version != kReducedModelVersion) {
    header.fail("version", "unsupported version", std::to_string(version),
                std::to_string(kReducedModelVersion));
  }
}

math::Quadratic read_quadratic(const MapReader& map, const std::string& key) {
  const auto c = map.require_double_array<3>(key);
  return math::Quadratic{c[0], c[1], c[2]};
}

Vec7 read_vec7(const MapReader& map, const std::string& key) {
  const auto values = map.require_double_array<7>(key);
  Vec7 v;
  for (int i = 0; i < 7; ++i) v[i] = values[i];
  return v;
}

/// A 7x7 matrix written as a sequence of 7 rows of 7 numbers; `doc` is the reader of `root`.
/// Returns the line of each row (for later messages).
Mat7 read_mat7(const MapReader& doc, const YAML::Node& root, const std::string& file,
               const std::string& key, std::array<int, 7>* row_lines) {
  const std::string expected = "a sequence of 7 rows of 7 numbers";
  if (!doc.has(key)) doc.fail(key, "missing required key", "nothing", expected);
  const YAML::Node rows = value_of(root, key);
  const Location where = doc.location(key);
  if (!rows.IsSequence()) where.fail("not a sequence", describe(rows), expected);
  if (rows.size() != 7) where.fail("wrong number of rows", describe(rows), expected);
  Mat7 m;
  int i = 0;
  for (const YAML::Node& row : rows) {
    const std::string row_path = key + "[" + std::to_string(i) + "]";
    const Location row_where{file, line_of(row), row_path};
    if (!row.IsSequence()) row_where.fail("not a sequence", describe(row), "a row of 7 numbers");
    if (row.size() != 7) row_where.fail("wrong number of items", describe(row), "7 numbers");
    int j = 0;
    for (const YAML::Node& item : row) {
      m(i, j) = read_double(item, Location{file, line_of(item),
                                           row_path + "[" + std::to_string(j) + "]"});
      ++j;
    }
    (*row_lines)[i] = line_of(row);
    ++i;
  }
  return m;
}

/// M_r^-1 at static equilibrium must be symmetric and positive definite (it is the inverse of a
/// mass matrix): symmetry to kSymmetryRelTol, then a Cholesky factorisation whose every pivot is
/// positive.
void check_inverse_mass(const Mat7& m, const std::string& file, const std::string& key,
                        const std::array<int, 7>& row_lines) {
  const auto entry_where = [&](int i, int j) {
    return Location{file, row_lines[i],
                    key + "[" + std::to_string(i) + "][" + std::to_string(j) + "]"};
  };
  for (int i = 0; i < 7; ++i) {
    for (int j = i + 1; j < 7; ++j) {
      const double scale = std::max({std::abs(m(i, j)), std::abs(m(j, i)),
                                     std::sqrt(std::abs(m(i, i) * m(j, j)))});
      if (std::abs(m(i, j) - m(j, i)) > kSymmetryRelTol * scale) {
        entry_where(i, j).fail("not symmetric",
                               yaml_number(m(i, j)) + " here, " + yaml_number(m(j, i)) + " at [" +
                                   std::to_string(j) + "][" + std::to_string(i) + "]",
                               "a symmetric matrix (relative tolerance 1e-9)");
      }
    }
  }
  // Cholesky of the symmetric part (lower triangle as read, rows in order).
  Mat7 l = Mat7::Zero();
  for (int j = 0; j < 7; ++j) {
    double pivot = m(j, j);
    for (int k = 0; k < j; ++k) pivot -= l(j, k) * l(j, k);
    if (!(pivot > 0.0) || !std::isfinite(pivot)) {
      entry_where(j, j).fail("not positive definite",
                             "Cholesky pivot " + std::to_string(j) + " (" + kRideCoordinates[j] +
                                 ") = " + yaml_number(pivot),
                             "a positive definite matrix (the inverse of a mass matrix)");
    }
    l(j, j) = std::sqrt(pivot);
    for (int i = j + 1; i < 7; ++i) {
      double s = 0.5 * (m(i, j) + m(j, i));
      for (int k = 0; k < j; ++k) s -= l(i, k) * l(j, k);
      l(i, j) = s / l(j, j);
    }
  }
}

FitProvenance read_provenance(const MapReader& doc) {
  FitProvenance p;
  const MapReader block = doc.require_map(
      "provenance",
      {"vehicle_path", "vehicle_hash", "tool_version", "travel_sweep", "constraint_domain"});
  p.vehicle_path = block.require_string("vehicle_path");
  p.vehicle_hash = block.require_string("vehicle_hash");
  if (!is_config_hash(p.vehicle_hash)) {
    block.fail("vehicle_hash", "not a config hash", block.value_text("vehicle_hash"),
               "16 lower-case hex digits (the hash of the vehicle YAML text)");
  }
  p.tool_version = block.require_string("tool_version");

  const MapReader sweep = block.require_map("travel_sweep", {"min_m", "max_m", "points"});
  p.travel_min = sweep.require_double("min_m");
  p.travel_max = sweep.require_double("max_m");
  if (!(p.travel_max > p.travel_min)) {
    sweep.fail("max_m", "must be > min_m", yaml_number(p.travel_max) + " (min_m " +
                                               yaml_number(p.travel_min) + ")",
               "max_m > min_m [m]");
  }
  p.travel_points = sweep.require_int("points");
  if (p.travel_points < 2) {
    sweep.fail("points", "too few points", std::to_string(p.travel_points), "an integer >= 2");
  }

  const MapReader domain = block.require_map(
      "constraint_domain", {"heave_m", "roll_rad", "pitch_rad", "wheel_m", "samples", "seed"});
  p.constraint_heave = domain.require_positive("heave_m");
  p.constraint_roll = domain.require_positive("roll_rad");
  p.constraint_pitch = domain.require_positive("pitch_rad");
  p.constraint_wheel = domain.require_positive("wheel_m");
  p.constraint_samples = domain.require_int("samples");
  if (p.constraint_samples < kMinConstraintSamples) {
    domain.fail("samples", "too few samples for the 15 coefficients of f*",
                std::to_string(p.constraint_samples),
                "an integer >= " + std::to_string(kMinConstraintSamples));
  }
  p.constraint_seed = domain.require_uint64("seed");
  return p;
}

void read_residual_pair(const MapReader& map, const std::string& key, double* rms,
                        double* max_abs) {
  const MapReader pair = map.require_map(key, {"rms", "max_abs"});
  *rms = pair.require_non_negative("rms");
  *max_abs = pair.require_non_negative("max_abs");
}

CornerModel read_corner(const MapReader& c, FitProvenance::CornerResiduals* r) {
  CornerModel m;
  m.strut_length_static = c.require_positive("strut_length_static_m");
  m.wheel_height_static = c.require_double("wheel_height_static_m");
  m.roll_lever = c.require_double("roll_lever_m");
  m.pitch_lever = c.require_double("pitch_lever_m");
  m.motion_ratio = read_quadratic(c, "motion_ratio");
  const MapReader chassis = c.require_map("inverse_mass_chassis", {"z_CG", "phi", "theta"});
  for (std::size_t k = 0; k < kChassisRows.size(); ++k) {
    m.inverse_mass_chassis[k] = read_quadratic(chassis, kChassisRows[k]);
  }
  m.inverse_mass_wheel = read_quadratic(c, "inverse_mass_wheel");

  const MapReader spring =
      c.require_map("spring", {"stiffness_npm", "damping_nspm", "natural_length_m"});
  m.spring_stiffness = spring.require_positive("stiffness_npm");
  m.spring_damping = spring.require_non_negative("damping_nspm");
  m.spring_natural_length = spring.require_positive("natural_length_m");
  const MapReader tyre =
      c.require_map("tyre", {"stiffness_npm", "damping_nspm", "unloaded_radius_m"});
  m.tyre_stiffness = tyre.require_positive("stiffness_npm");
  m.tyre_damping = tyre.require_non_negative("damping_nspm");
  m.tyre_unloaded_radius = tyre.require_positive("unloaded_radius_m");

  const MapReader constraint =
      c.require_map("constraint", {"coefficients", "residual_variance_m2"});
  m.constraint.c = constraint.require_double_array<Constraint::kTerms>("coefficients");
  m.constraint_residual_variance = constraint.require_non_negative("residual_variance_m2");

  const MapReader residuals = c.require_map(
      "residuals", {"motion_ratio", "inverse_mass_chassis", "inverse_mass_wheel", "constraint"});
  read_residual_pair(residuals, "motion_ratio", &r->motion_ratio_rms, &r->motion_ratio_max);
  const MapReader chassis_residuals =
      residuals.require_map("inverse_mass_chassis", {"z_CG", "phi", "theta"});
  for (std::size_t k = 0; k < kChassisRows.size(); ++k) {
    read_residual_pair(chassis_residuals, kChassisRows[k], &r->inverse_mass_rms[k],
                       &r->inverse_mass_max[k]);
  }
  read_residual_pair(residuals, "inverse_mass_wheel", &r->inverse_mass_rms[3],
                     &r->inverse_mass_max[3]);
  read_residual_pair(residuals, "constraint", &r->constraint_rms, &r->constraint_max);
  return m;
}

/// 1-based line of provenance.vehicle_hash in `text` (0 if it cannot be found).
int vehicle_hash_line(const std::string& text, const std::string& file) {
  try {
    const YAML::Node root = parse_yaml(text, file);
    if (!root.IsMap()) return 0;
    const YAML::Node provenance = value_of(root, "provenance");
    if (!provenance.IsMap()) return 0;
    const YAML::Node hash = value_of(provenance, "vehicle_hash");
    return hash.IsDefined() ? line_of(hash) : line_of(provenance);
  } catch (const ConfigError&) {
    return 0;
  }
}

// ---------------------------------------------------------------------------------------------
// Writing


}  // namespace

// ---------------------------------------------------------------------------------------------

std::string reduced_model_text(const ReducedModelParameters& p, const FitProvenance& f) {
  std::string t;
  t += "# ridesense fitted reduced-order model: the 7-dof ride model of paper section 3\n";
  t += "# (SPEC section 6). Written by `fitmodel` (ridesense " + one_line(f.tool_version) +
       ") from\n# the vehicle config " + one_line(f.vehicle_path) + " (hash " +
       one_line(f.vehicle_hash) + ").\n";
  t += "# Do not edit: re-run fitmodel. Keys, units and checks: docs/reduced_model_file.md.\n";
  t += "#\n";
  t += "# SI units (m, rad, s, kg, N). Ride coordinates z = [z_CG, phi, theta, z_FL, z_FR, z_RL,\n";
  t += "# z_RR]. Polynomials [c0, c1, c2] mean p(d) = c0 + c1 d + c2 d^2 in the strut-length\n";
  t += "# deviation d = dl_i - strut_length_static_m of their corner [m]. constraint.coefficients\n";
  t += "# is f*_i, a full quadratic in v = (dz_CG, dphi, dtheta, dz_i), the deviations of z from\n";
  t += "# z_static, with terms 1, v0, v1, v2, v3, v0v0, v0v1, v0v2, v0v3, v1v1, v1v2, v1v3, v2v2,\n";
  t += "# v2v3, v3v3. Numbers are the shortest text that reads back as the same double.\n";
  t += std::string("format: ") + kReducedModelFormat + "\n";
  t += "version: " + std::to_string(kReducedModelVersion) + "\n";
  t += "provenance:\n";
  t += "  vehicle_path: " + yaml_quoted(f.vehicle_path) + "\n";
  t += "  vehicle_hash: " + yaml_quoted(f.vehicle_hash) + "\n";
  t += "  tool_version: " + yaml_quoted(f.tool_version) + "\n";
  t += "  # isolated corner sweeps: wheel travel z_i - z_i,static [m], chassis held\n";
  t += "  travel_sweep: {min_m: " + yaml_number(f.travel_min) + ", max_m: " + yaml_number(f.travel_max) +
       ", points: " + std::to_string(f.travel_points) + "}\n";
  t += "  # f* sampling: half-widths around static equilibrium, sample count, random seed\n";
  t += "  constraint_domain: {heave_m: " + yaml_number(f.constraint_heave) +
       ", roll_rad: " + yaml_number(f.constraint_roll) + ", pitch_rad: " + yaml_number(f.constraint_pitch) +
       ", wheel_m: " + yaml_number(f.constraint_wheel) +
       ", samples: " + std::to_string(f.constraint_samples) +
       ", seed: " + std::to_string(f.constraint_seed) + "}\n";
  t += "# Q_g (eq. 15) [N, N m, N m, N, N, N, N]\n";
  t += "gravity_force: " + flow_list(p.gravity_force) + "\n";
  t += "# z at static equilibrium [m, rad, rad, m, m, m, m]\n";
  t += "z_static: " + flow_list(p.z_static) + "\n";
  t += "# M_r^-1 at static equilibrium, rows and columns in z order (symmetric, positive definite)\n";
  t += "inverse_mass_static:\n";
  for (int i = 0; i < 7; ++i) {
    std::array<double, 7> row{};
    for (int j = 0; j < 7; ++j) row[j] = p.inverse_mass_static(i, j);
    t += "  - " + flow_list(row) + "  # " + kRideCoordinates[i] + "\n";
  }
  t += "corners:\n";
  for (std::size_t i = 0; i < 4; ++i) {
    const CornerModel& c = p.corners[i];
    const FitProvenance::CornerResiduals& r = f.residuals[i];
    t += std::string("  ") + kCornerNames[i] + ":\n";
    t += "    strut_length_static_m: " + yaml_number(c.strut_length_static) + "\n";
    t += "    wheel_height_static_m: " + yaml_number(c.wheel_height_static) + "\n";
    t += "    roll_lever_m: " + yaml_number(c.roll_lever) + "  # a_i (eq. 27)\n";
    t += "    pitch_lever_m: " + yaml_number(c.pitch_lever) + "  # b_i (eq. 28)\n";
    t += "    motion_ratio: " + flow_list(c.motion_ratio) + "  # MR_i = d dl_i / d z_CG [-]\n";
    t += "    # M_r^-1(k, z_i) for k = z_CG [1/kg], phi, theta [1/(kg m)] (eqs. 37-42)\n";
    t += "    inverse_mass_chassis:\n";
    for (std::size_t k = 0; k < kChassisRows.size(); ++k) {
      t += std::string("      ") + kChassisRows[k] + ": " + flow_list(c.inverse_mass_chassis[k]) +
           "\n";
    }
    t += "    inverse_mass_wheel: " + flow_list(c.inverse_mass_wheel) +
         "  # M_r^-1(z_i, z_i) [1/kg]\n";
    t += "    spring: {stiffness_npm: " + yaml_number(c.spring_stiffness) +
         ", damping_nspm: " + yaml_number(c.spring_damping) +
         ", natural_length_m: " + yaml_number(c.spring_natural_length) + "}\n";
    t += "    tyre: {stiffness_npm: " + yaml_number(c.tyre_stiffness) +
         ", damping_nspm: " + yaml_number(c.tyre_damping) +
         ", unloaded_radius_m: " + yaml_number(c.tyre_unloaded_radius) + "}\n";
    t += "    constraint:  # f*_i [m] (eq. 61)\n";
    t += "      coefficients: " + flow_list(c.constraint.c) + "\n";
    t += "      residual_variance_m2: " + yaml_number(c.constraint_residual_variance) + "\n";
    t += "    # fit residuals (surrogate - multibody), in the unit of each fitted quantity\n";
    t += "    residuals:\n";
    t += "      motion_ratio: " + residual_pair(r.motion_ratio_rms, r.motion_ratio_max) + "\n";
    t += "      inverse_mass_chassis:\n";
    for (std::size_t k = 0; k < kChassisRows.size(); ++k) {
      t += std::string("        ") + kChassisRows[k] + ": " +
           residual_pair(r.inverse_mass_rms[k], r.inverse_mass_max[k]) + "\n";
    }
    t += "      inverse_mass_wheel: " +
         residual_pair(r.inverse_mass_rms[3], r.inverse_mass_max[3]) + "\n";
    t += "      constraint: " + residual_pair(r.constraint_rms, r.constraint_max) + "\n";
  }
  return t;
}

ReducedModelFile read_reduced_model_from_string(const std::string& text,
                                                const std::string& display_name) {
  const YAML::Node root = parse_yaml(text, display_name);
  check_model_header(root, display_name);
  const MapReader doc(root, display_name, "",
                      {"format", "version", "provenance", "gravity_force", "z_static",
                       "inverse_mass_static", "corners"});

  ReducedModelFile file;
  file.provenance = read_provenance(doc);
  ReducedModelParameters& p = file.parameters;
  p.constraint_domain = {file.provenance.constraint_heave, file.provenance.constraint_roll,
                         file.provenance.constraint_pitch, file.provenance.constraint_wheel};
  p.gravity_force = read_vec7(doc, "gravity_force");
  p.z_static = read_vec7(doc, "z_static");
  std::array<int, 7> row_lines{};
  p.inverse_mass_static =
      read_mat7(doc, root, display_name, "inverse_mass_static", &row_lines);
  check_inverse_mass(p.inverse_mass_static, display_name, "inverse_mass_static", row_lines);

  const MapReader corners = doc.require_map(
      "corners", std::vector<std::string>(kCornerNames.begin(), kCornerNames.end()));
  const std::vector<std::string> corner_keys = {
      "strut_length_static_m", "wheel_height_static_m", "roll_lever_m", "pitch_lever_m",
      "motion_ratio",          "inverse_mass_chassis",  "inverse_mass_wheel",
      "spring",                "tyre",                  "constraint",
      "residuals"};
  for (std::size_t i = 0; i < 4; ++i) {
    p.corners[i] = read_corner(corners.require_map(kCornerNames[i], corner_keys),
                               &file.provenance.residuals[i]);
  }

  file.path = display_name;
  file.text = text;
  file.hash = config_hash(text);
  return file;
}

ReducedModelFile read_reduced_model_file(const std::string& path) {
  return read_reduced_model_from_string(read_config_file(path), path);
}

void write_reduced_model_file(const std::string& path, const ReducedModelParameters& parameters,
                              const FitProvenance& provenance) {
  const std::string text = reduced_model_text(parameters, provenance);

  // The reader's checks are the writer's: a model that could not be read back is not written.
  ReducedModelFile check;
  try {
    check = read_reduced_model_from_string(text, path);
  } catch (const ConfigError& error) {
    throw std::invalid_argument("refusing to write an invalid reduced model: " +
                                std::string(error.what()));
  }
  // Shortest round-trip text is one-to-one on doubles, so equal texts mean equal bits.
  if (reduced_model_text(check.parameters, check.provenance) != text) {
    throw std::logic_error("reduced model file " + path + ": the text does not read back exactly");
  }

  write_file_atomically(path, text, "reduced model file");
}

bool check_model_matches_vehicle(const ReducedModelFile& model, const LoadedVehicle& vehicle,
                                 bool allow_mismatch) {
  const std::string& fitted = model.provenance.vehicle_hash;
  if (fitted == vehicle.hash) return true;
  if (allow_mismatch) return false;
  throw ConfigError(
      model.path, vehicle_hash_line(model.text, model.path), "provenance.vehicle_hash",
      "the model was fitted to another vehicle config",
      fitted + " (fitted to " + model.provenance.vehicle_path + ")",
      vehicle.hash + ", the hash of " + vehicle.path +
          ": re-run fitmodel with this vehicle, or pass --allow-vehicle-mismatch to use the "
          "model anyway");
}

}  // namespace ridesense::io
