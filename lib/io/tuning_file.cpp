#include "io/tuning_file.h"
#include "io/detail_text.h"

#include <unistd.h>  // fsync

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <system_error>
#include <utility>
#include <vector>

#include "estimation/measurement.h"
#include "fileio/text_file.h"
#include "fileio/yaml_reader.h"
#include "io/config_loader.h"
#include "reduced/ride_state.h"

namespace ridesense::io {

namespace {

namespace fs = std::filesystem;

using estimation::EstimatorTuning;
using estimation::StateMat;
using estimation::TuningParameters;
using reduced::kStateSize;

/// Relative tolerance of the symmetry of Q, against the entry's natural scale sqrt(|Q_ii Q_jj|)
/// (>= |Q_ij| for a covariance) so that near-zero couplings of a badly scaled Q are judged fairly.
using detail::kSymmetryRelTol;
/// Q may have eigenvalues down to -kSemiDefiniteRelTol max|Q_ij|: the rounding of a sample
/// covariance of 30 entries and of the eigenvalue computation stays far below it.
constexpr double kSemiDefiniteRelTol = 1e-12;

/// Every measurement row the estimation layer knows (MeasurementRow::name of all components).
std::vector<std::string> known_measurement_rows() {
  std::vector<std::string> names;
  for (const estimation::MeasurementRow& row :
       estimation::make_measurement_set("imu+zcg+hc+zr+dl").rows) {
    names.push_back(row.name());
  }
  return names;
}

// ---------------------------------------------------------------------------------------------
// Text of numbers and strings (the same conventions as reduced_model_file.cpp)


using detail::is_config_hash;

// ---------------------------------------------------------------------------------------------
// Reading

using detail::value_of;

/// The sequence at `key` of the map `node` read by `map`: missing or not a sequence is an error
/// located like MapReader's own. Items are then read with the yaml_reader functions.
YAML::Node require_sequence(const MapReader& map, const YAML::Node& node, const std::string& key,
                            const std::string& expected) {
  if (!map.has(key)) map.fail(key, "missing required key", "nothing", expected);
  const YAML::Node sequence = value_of(node, key);
  if (!sequence.IsSequence()) map.fail(key, "not a sequence", describe(sequence), expected);
  return sequence;
}

using detail::item_path;

/// Reads `format:` and `version:` first, so that a file of another kind is reported as such
/// rather than as a list of unknown keys.
void check_tuning_header(const YAML::Node& root, const std::string& file) {
  if (!root.IsMap()) {
    Location{file, line_of(root), kDocumentKeyPath}.fail(
        "not a map", describe(root), std::string("a map with format: ") + kTuningFormat);
  }
  const MapReader header(root, file, "", {"format", "version"}, UnknownKeys::kIgnore);
  const std::string found = header.require_string("format");
  if (found != kTuningFormat) header.fail("format", "wrong file format", found, kTuningFormat);
  const int version = header.require_int("version");
  if (version != kTuningVersion) {
    header.fail("version", "unsupported version", std::to_string(version),
                std::to_string(kTuningVersion));
  }
}

std::string read_hash(const MapReader& doc, const std::string& key, const std::string& of_what) {
  const std::string hash = doc.require_string(key);
  if (!is_config_hash(hash)) {
    doc.fail(key, "not a config hash", doc.value_text(key),
             "16 lower-case hex digits (the hash of the " + of_what + ")");
  }
  return hash;
}

std::vector<std::string> read_calibration_runs(const MapReader& doc, const YAML::Node& root,
                                               const std::string& file) {
  const std::string key = "calibration_runs";
  const std::string expected = "a non-empty sequence of scenario ids, each once";
  const YAML::Node sequence = require_sequence(doc, root, key, expected);
  if (sequence.size() == 0) doc.fail(key, "empty sequence", describe(sequence), expected);
  std::vector<std::string> runs;
  for (const YAML::Node& item : sequence) {
    const Location where{file, line_of(item), item_path(key, runs.size())};
    const std::string run = read_string(item, where);
    const auto first = std::find(runs.begin(), runs.end(), run);
    if (first != runs.end()) {
      where.fail("duplicate calibration run",
                 run + " again (first at " + item_path(key, first - runs.begin()) + ")",
                 "each run once");
    }
    runs.push_back(run);
  }
  return runs;
}

long read_pairs(const MapReader& doc) {
  const std::string key = "process_noise_pairs";
  const std::string expected = "an integer >= 1 (N of eq. 63)";
  if (doc.has(key) && doc.value_text(key).rfind('-', 0) == 0) {
    doc.fail(key, "must be >= 1", doc.value_text(key), expected);
  }
  const std::uint64_t pairs = doc.require_uint64(key);
  if (pairs == 0) doc.fail(key, "must be >= 1", "0", expected);
  if (pairs > static_cast<std::uint64_t>(std::numeric_limits<long>::max())) {
    doc.fail(key, "out of range", doc.value_text(key), expected);
  }
  return static_cast<long>(pairs);
}

void read_measurement_noise(const MapReader& estimator, const YAML::Node& node,
                            const std::string& file, EstimatorTuning* t) {
  const std::string key = "measurement_noise";
  const std::string expected = "a non-empty sequence of {row, variance, source}";
  const YAML::Node sequence = require_sequence(estimator, node, key, expected);
  if (sequence.size() == 0) estimator.fail(key, "empty sequence", describe(sequence), expected);
  const std::string path = estimator.location(key).path;
  const std::vector<std::string> known_rows = known_measurement_rows();
  for (const YAML::Node& item : sequence) {
    const std::size_t index = t->measurement_rows.size();
    const MapReader row(item, file, item_path(path, index), {"row", "variance", "source"});
    const std::string name = row.require_enum("row", known_rows);
    const auto first = std::find(t->measurement_rows.begin(), t->measurement_rows.end(), name);
    if (first != t->measurement_rows.end()) {
      row.fail("row", "duplicate measurement row",
               name + " again (first at " +
                   item_path(path, first - t->measurement_rows.begin()) + ")",
               "each row once");
    }
    t->measurement_rows.push_back(name);
    t->noise_variance.push_back(row.require_positive("variance"));
    t->noise_source.push_back(row.require_string("source"));
  }
}

/// The `search` list of `block` (the map under `key` of the estimator map `node`): [a > 0, b >= 0]
/// pairs, `item` naming one in the errors ("[sigma2, objective]").
std::vector<std::pair<double, double>> read_search_pairs(const MapReader& block, const YAML::Node& node,
                                                         const std::string& key, const std::string& file,
                                                         const std::string& expected, const std::string& item) {
  const YAML::Node search = require_sequence(block, value_of(node, key), "search", expected);
  const std::string path = block.location("search").path;
  std::vector<std::pair<double, double>> pairs;
  for (const YAML::Node& pair : search) {
    const std::string pair_path = item_path(path, pairs.size());
    const Location where{file, line_of(pair), pair_path};
    if (!pair.IsSequence()) where.fail("not a sequence", describe(pair), item);
    if (pair.size() != 2) where.fail("wrong number of items", describe(pair), item);
    std::vector<double> values;
    for (const YAML::Node& value : pair) {
      const Location value_where{file, line_of(value), item_path(pair_path, values.size())};
      values.push_back(read_double(value, value_where, values.empty() ? Bound::kPositive : Bound::kNonNegative));
    }
    pairs.emplace_back(values[0], values[1]);
  }
  return pairs;
}

/// Q's consistency scale (optional; written by tuneq --q-scale for the ridesense variant):
/// scale > 0 and the [alpha > 0, median NEES / 30 >= 0] pairs tried.
void read_process_noise_scale(const MapReader& estimator, const YAML::Node& node, const std::string& file,
                              EstimatorTuning* t) {
  const std::string key = "process_noise_scale";
  if (!estimator.has(key)) return;
  const MapReader block = estimator.require_map(key, {"scale", "search"});
  t->process_noise_scale = block.require_positive("scale");
  t->scale_search = read_search_pairs(block, node, key, file, "a sequence of [alpha > 0, median NEES / 30 >= 0] pairs",
                                      "[alpha, median NEES / 30]");
}

void read_contact_rate(const MapReader& estimator, const YAML::Node& node,
                       const std::string& file, EstimatorTuning* t) {
  const std::string key = "contact_rate_variance";
  const MapReader block = estimator.require_map(key, {"eq64", "tuned", "search"});
  t->contact_rate_variance_eq64 = block.require_positive("eq64");
  t->contact_rate_variance = block.require_positive("tuned");
  t->search = read_search_pairs(block, node, key, file, "a sequence of [sigma2 > 0 (m^2/s^2), objective >= 0 (m)] pairs",
                                "[sigma2, objective]");
}

/// Q, written as 30 rows of 30 numbers; `row_lines` gets the line of each row.
StateMat read_state_matrix(const MapReader& block, const YAML::Node& node, const std::string& file,
                           std::array<int, kStateSize>* row_lines) {
  const std::string key = "matrix";
  const std::string n = std::to_string(kStateSize);
  const std::string expected = "a sequence of " + n + " rows of " + n + " numbers";
  const YAML::Node rows = require_sequence(block, node, key, expected);
  const std::string path = block.location(key).path;
  if (rows.size() != static_cast<std::size_t>(kStateSize)) {
    block.fail(key, "wrong number of rows", describe(rows), expected);
  }
  StateMat q;
  int i = 0;
  for (const YAML::Node& row : rows) {
    const std::string row_path = item_path(path, i);
    const Location row_where{file, line_of(row), row_path};
    if (!row.IsSequence()) {
      row_where.fail("not a sequence", describe(row), "a row of " + n + " numbers");
    }
    if (row.size() != static_cast<std::size_t>(kStateSize)) {
      row_where.fail("wrong number of items", describe(row), n + " numbers");
    }
    int j = 0;
    for (const YAML::Node& item : row) {
      q(i, j) = read_double(item, Location{file, line_of(item), item_path(row_path, j)});
      ++j;
    }
    (*row_lines)[i] = line_of(row);
    ++i;
  }
  return q;
}

/// Q is a covariance: symmetric to kSymmetryRelTol, no diagonal entry below the semi-definite
/// tolerance, and every eigenvalue of its symmetric part >= -kSemiDefiniteRelTol max|Q_ij|.
void check_process_noise(const StateMat& q, const MapReader& block, const std::string& file,
                         const std::array<int, kStateSize>& row_lines) {
  const auto& names = reduced::state_names();
  const std::string path = block.location("matrix").path;
  const auto entry_where = [&](int i, int j) {
    return Location{file, row_lines[i], item_path(item_path(path, i), j)};
  };
  for (int i = 0; i < kStateSize; ++i) {
    for (int j = i + 1; j < kStateSize; ++j) {
      const double scale = std::max({std::abs(q(i, j)), std::abs(q(j, i)),
                                     std::sqrt(std::abs(q(i, i) * q(j, j)))});
      if (std::abs(q(i, j) - q(j, i)) > kSymmetryRelTol * scale) {
        entry_where(i, j).fail("not symmetric",
                               yaml_number(q(i, j)) + " here, " + yaml_number(q(j, i)) + " at [" +
                                   std::to_string(j) + "][" + std::to_string(i) + "]",
                               "a symmetric matrix (relative tolerance 1e-9)");
      }
    }
  }
  const double largest = q.cwiseAbs().maxCoeff();
  const double tolerance = kSemiDefiniteRelTol * largest;
  const std::string expected =
      "a positive semi-definite matrix (eigenvalues >= -1e-12 max|Q_ij| = " + yaml_number(-tolerance) +
      "), a covariance";
  for (int i = 0; i < kStateSize; ++i) {
    if (q(i, i) < -tolerance) {
      entry_where(i, i).fail("negative variance on the diagonal",
                             yaml_number(q(i, i)) + " (" + names[i] + ")", expected);
    }
  }
  const StateMat symmetric = 0.5 * (q + q.transpose());
  const Eigen::SelfAdjointEigenSolver<StateMat> eigen(symmetric);
  if (eigen.info() != Eigen::Success) {
    block.fail("matrix", "eigenvalues could not be computed", "a 30x30 matrix", expected);
  }
  const double smallest = eigen.eigenvalues()(0);  // ascending
  if (!(smallest >= -tolerance)) {  // also catches a NaN from an overflow
    Eigen::Index dominant = 0;
    eigen.eigenvectors().col(0).cwiseAbs().maxCoeff(&dominant);
    block.fail("matrix", "not positive semi-definite",
               "smallest eigenvalue " + yaml_number(smallest) + ", eigenvector mostly " +
                   names[dominant],
               expected);
  }
}

void read_process_noise(const MapReader& estimator, const YAML::Node& node,
                        const std::string& file, EstimatorTuning* t) {
  const std::string key = "process_noise";
  const MapReader block = estimator.require_map(key, {"states", "matrix"});
  const YAML::Node block_node = value_of(node, key);

  const auto& names = reduced::state_names();
  const std::string expected = "the " + std::to_string(kStateSize) +
                               " state names of eq. 53 in order: " +
                               join_words(std::vector<std::string>(names.begin(), names.end()));
  const YAML::Node states = require_sequence(block, block_node, "states", expected);
  if (states.size() != static_cast<std::size_t>(kStateSize)) {
    block.fail("states", "wrong number of items", describe(states), expected);
  }
  const std::string states_path = block.location("states").path;
  int i = 0;
  for (const YAML::Node& item : states) {
    const Location where{file, line_of(item), item_path(states_path, i)};
    const std::string name = read_string(item, where);
    if (name != names[i]) {
      where.fail("wrong state order", name, std::string(names[i]) + " (the order of eq. 53)");
    }
    ++i;
  }

  std::array<int, kStateSize> row_lines{};
  t->process_noise = read_state_matrix(block, block_node, file, &row_lines);
  check_process_noise(t->process_noise, block, file, row_lines);
}

EstimatorTuning read_estimator(const YAML::Node& node, const std::string& file,
                               const std::string& path,
                               const std::vector<EstimatorTuning>& earlier) {
  const MapReader estimator(
      node, file, path, {"name", "measurement_noise", "contact_rate_variance", "process_noise_scale", "process_noise"});
  EstimatorTuning t;
  t.name = estimator.require_string("name");
  for (std::size_t k = 0; k < earlier.size(); ++k) {
    if (earlier[k].name == t.name) {
      estimator.fail("name", "duplicate estimator name",
                     t.name + " again (first at " + item_path("estimators", k) + ")",
                     "each estimator once");
    }
  }
  read_measurement_noise(estimator, node, file, &t);
  read_contact_rate(estimator, node, file, &t);
  read_process_noise_scale(estimator, node, file, &t);
  read_process_noise(estimator, node, file, &t);
  return t;
}

/// 1-based line of the top-level key `key` in `text` (0 if it cannot be found).
int top_level_key_line(const std::string& text, const std::string& file, const std::string& key) {
  try {
    const YAML::Node root = parse_yaml(text, file);
    if (!root.IsMap()) return 0;
    for (const auto& pair : root) {
      if (pair.first.IsScalar() && pair.first.Scalar() == key) return line_of(pair.first);
    }
  } catch (const ConfigError&) {
  }
  return 0;
}

// ---------------------------------------------------------------------------------------------
// Writing


std::string estimator_text(const EstimatorTuning& e) {
  const auto& names = reduced::state_names();
  std::string t;
  t += "  - name: " + yaml_quoted(e.name) + "\n";
  t += "    # R diagonal, one variance per measurement row [(m/s^2)^2, (rad/s)^2, m^2], with how\n";
  t += "    # it was obtained\n";
  t += "    measurement_noise:\n";
  for (std::size_t i = 0; i < e.measurement_rows.size(); ++i) {
    t += "      - {row: " + e.measurement_rows[i] + ", variance: " + yaml_number(e.noise_variance[i]) +
         ", source: " + yaml_quoted(e.noise_source[i]) + "}\n";
  }
  t += "    # sigma^2(zr_dot) [m^2/s^2]: eq. 64, after the 1-D log-scale search, and every\n";
  t += "    # [sigma^2, objective] tried (objective: mean loaded-radius and contact-height\n";
  t += "    # RMSE [m] over the calibration runs)\n";
  t += "    contact_rate_variance:\n";
  t += "      eq64: " + yaml_number(e.contact_rate_variance_eq64) + "\n";
  t += "      tuned: " + yaml_number(e.contact_rate_variance) + "\n";
  if (e.search.empty()) {
    t += "      search: []\n";
  } else {
    t += "      search:\n";
    for (const auto& [variance, objective] : e.search) {
      t += "        - [" + yaml_number(variance) + ", " + yaml_number(objective) + "]\n";
    }
  }
  if (!e.scale_search.empty() || e.process_noise_scale != 1.0) {
    t += "    # Q's consistency scale alpha (ridesense): the matrix below is alpha x (eq. 63 with the\n";
    t += "    # tuned sigma^2), alpha the value at which the median over the calibration runs of the\n";
    t += "    # run's mean NEES / 30 is 1, and every [alpha, median NEES / 30] tried\n";
    t += "    process_noise_scale:\n";
    t += "      scale: " + yaml_number(e.process_noise_scale) + "\n";
    if (e.scale_search.empty()) {
      t += "      search: []\n";
    } else {
      t += "      search:\n";
      for (const auto& [alpha, ratio] : e.scale_search)
        t += "        - [" + yaml_number(alpha) + ", " + yaml_number(ratio) + "]\n";
    }
  }
  t += "    # Q (eq. 63), contact-rate block set to the tuned sigma^2; rows and columns in the\n";
  t += "    # order of `states`, Q_ij in unit_i unit_j per filter time step\n";
  t += "    process_noise:\n";
  t += "      states: [";
  for (int i = 0; i < kStateSize; ++i) t += std::string(i > 0 ? ", " : "") + names[i];
  t += "]\n";
  t += "      matrix:\n";
  for (int i = 0; i < kStateSize; ++i) {
    t += "        - [";
    for (int j = 0; j < kStateSize; ++j) {
      if (j > 0) t += ", ";
      t += yaml_number(e.process_noise(i, j));
    }
    t += std::string("]  # ") + names[i] + "\n";
  }
  return t;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string tuning_text(const TuningParameters& p) {
  for (const EstimatorTuning& e : p.estimators) {
    if (e.noise_variance.size() != e.measurement_rows.size() ||
        e.noise_source.size() != e.measurement_rows.size()) {
      throw std::invalid_argument(
          "tuning of estimator '" + e.name + "': " + std::to_string(e.measurement_rows.size()) +
          " measurement rows, " + std::to_string(e.noise_variance.size()) + " variances and " +
          std::to_string(e.noise_source.size()) + " sources (expected one of each per row)");
    }
  }
  std::string t;
  t += "# ridesense noise tuning (paper section 4.3, SPEC section 8): for each estimator the\n";
  t += "# process noise Q (eq. 63), the measurement noise R with the source of every entry and\n";
  t += "# sigma^2(zr_dot) (eq. 64, then a 1-D search), plus the dummy and initial variances.\n";
  t += std::string("# Written by `tuneq` (ridesense ") + RIDESENSE_VERSION +
       ") for the reduced model with hash " + one_line(p.model_hash) +
       "\n# (vehicle config hash " + one_line(p.vehicle_hash) + ").\n";
  t += "# Do not edit: re-run tuneq. Keys, units and checks: docs/tuning_file.md.\n";
  t += "#\n";
  t += "# SI units; a variance is in the square of its quantity's unit. State order (eq. 53):\n";
  t += "# z_dot (7), dl_dot (4), zr_dot (4), z (7), dl (4), zr (4), z = [z_CG, phi, theta, z_FL,\n";
  t += "# z_FR, z_RL, z_RR]. Numbers are the shortest text that reads back as the same double.\n";
  t += std::string("format: ") + kTuningFormat + "\n";
  t += "version: " + std::to_string(kTuningVersion) + "\n";
  t += "vehicle_hash: " + yaml_quoted(p.vehicle_hash) + "\n";
  t += "model_hash: " + yaml_quoted(p.model_hash) + "\n";
  if (p.variant != "paper") {  // absent = the paper's filter (files written before variants existed)
    t += "# estimator variant (docs/estimator.md); absent means the paper's filter\n";
    t += "estimator_variant: " + p.variant + "\n";
  }
  t += "# scenario ids of the reference runs used for Q and for the sigma^2(zr_dot) search\n";
  t += "calibration_runs: [";
  for (std::size_t i = 0; i < p.calibration_runs.size(); ++i) {
    t += (i > 0 ? ", " : "") + yaml_quoted(p.calibration_runs[i]);
  }
  t += "]\n";
  t += "# N of eq. 63: consecutive truth-state pairs over the calibration runs\n";
  t += "process_noise_pairs: " + std::to_string(p.process_noise_pairs) + "\n";
  t += "# R entries of the dummy measurements z_CG = static and z_r,i = 0, from the config [m^2]\n";
  t += "dummies: {zcg_variance_m2: " + yaml_number(p.zcg_dummy_variance) +
       ", zr_variance_m2: " + yaml_number(p.zr_dummy_variance) + "}\n";
  t += "# diagonal of P0: position_variance for z, dl, zr [m^2, rad^2], rate_variance for the\n";
  t += "# rates [(m/s)^2, (rad/s)^2]\n";
  t += "initial_covariance: {position_variance: " + yaml_number(p.initial_variance_position) +
       ", rate_variance: " + yaml_number(p.initial_variance_rate) + "}\n";
  if (p.estimators.empty()) {
    t += "estimators: []\n";
  } else {
    t += "estimators:\n";
    for (const EstimatorTuning& e : p.estimators) t += estimator_text(e);
  }
  return t;
}

TuningFile read_tuning_from_string(const std::string& text, const std::string& display_name) {
  const YAML::Node root = parse_yaml(text, display_name);
  check_tuning_header(root, display_name);
  const MapReader doc(root, display_name, "",
                      {"format", "version", "vehicle_hash", "model_hash", "estimator_variant",
                       "calibration_runs", "process_noise_pairs", "dummies", "initial_covariance",
                       "estimators"});

  TuningFile file;
  TuningParameters& p = file.parameters;
  p.variant = doc.has("estimator_variant")
                  ? doc.require_enum("estimator_variant", estimation::filter_variant_names())
                  : "paper";
  p.vehicle_hash = read_hash(doc, "vehicle_hash", "vehicle config YAML text");
  p.model_hash = read_hash(doc, "model_hash", "reduced model file text");
  p.calibration_runs = read_calibration_runs(doc, root, display_name);
  p.process_noise_pairs = read_pairs(doc);

  const MapReader dummies = doc.require_map("dummies", {"zcg_variance_m2", "zr_variance_m2"});
  p.zcg_dummy_variance = dummies.require_positive("zcg_variance_m2");
  p.zr_dummy_variance = dummies.require_positive("zr_variance_m2");
  const MapReader initial =
      doc.require_map("initial_covariance", {"position_variance", "rate_variance"});
  p.initial_variance_position = initial.require_positive("position_variance");
  p.initial_variance_rate = initial.require_positive("rate_variance");

  const std::string expected = "a non-empty sequence of estimators";
  const YAML::Node estimators = require_sequence(doc, root, "estimators", expected);
  if (estimators.size() == 0) doc.fail("estimators", "empty sequence", "[]", expected);
  for (const YAML::Node& item : estimators) {
    p.estimators.push_back(read_estimator(item, display_name,
                                          item_path("estimators", p.estimators.size()),
                                          p.estimators));
  }

  file.path = display_name;
  file.text = text;
  file.hash = config_hash(text);
  return file;
}

TuningFile read_tuning_file(const std::string& path) {
  return read_tuning_from_string(read_config_file(path), path);
}

void write_tuning_file(const std::string& path, const TuningParameters& parameters) {
  const std::string text = tuning_text(parameters);

  // The reader's checks are the writer's: a tuning that could not be read back is not written.
  TuningFile check;
  try {
    check = read_tuning_from_string(text, path);
  } catch (const ConfigError& error) {
    throw std::invalid_argument("refusing to write an invalid tuning: " +
                                std::string(error.what()));
  }
  // Shortest round-trip text is one-to-one on doubles, so equal texts mean equal bits.
  if (tuning_text(check.parameters) != text) {
    throw std::logic_error("tuning file " + path + ": the text does not read back exactly");
  }

  write_file_atomically(path, text, "tuning file");
}

void check_tuning_matches_model(const TuningFile& tuning, const std::string& model_hash,
                                bool allow_mismatch) {
  const std::string& tuned_for = tuning.parameters.model_hash;
  if (tuned_for == model_hash || allow_mismatch) return;
  throw ConfigError(tuning.path, top_level_key_line(tuning.text, tuning.path, "model_hash"),
                    "model_hash", "the tuning was made for another reduced model",
                    tuned_for + " (the model tuneq was run with)",
                    model_hash +
                        ", the hash of the reduced model in use: re-run tuneq with this model, "
                        "or pass --allow-model-mismatch to use the tuning anyway");
}

const EstimatorTuning& find_estimator(const TuningFile& tuning, const std::string& name) {
  std::vector<std::string> available;
  for (const EstimatorTuning& e : tuning.parameters.estimators) {
    if (e.name == name) return e;
    available.push_back(e.name);
  }
  throw ConfigError(tuning.path, top_level_key_line(tuning.text, tuning.path, "estimators"),
                    "estimators", "no tuning for this estimator", yaml_quoted(name),
                    "one of the estimators tuned in the file: " +
                        (available.empty() ? std::string("(none)") : join_words(available)) +
                        " (re-run tuneq for the others)");
}

}  // namespace ridesense::io
