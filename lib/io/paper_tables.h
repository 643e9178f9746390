// The paper's published numbers (configs/paper_tables.yaml, a copy of shared/paper/tables.yaml),
// for printing our results beside them (SPEC section 9: report.md / report.json "keyed like
// paper/tables.yaml").
//
// Values are addressed by dotted key paths through the YAML maps, with [i] for sequence items:
//   "table10_rmse_symmetric.estimator1.pitch"      -> [mean, std, max]
//   "table6_reduced_vs_reference.roll.rmse"        -> [mean, std, max]
//   "table14_estimator1_imu_noise.symmetric.pitch" -> [baseline, 0.5x, 0.25x]
//   "table8_observability_rank.imu"                -> "19-21"
//   "table1_hardpoints_mm.front_left.wheel_centre[1]" -> "-760"
// The file is read once by load() into an immutable lookup (no yaml-cpp in this header; a loaded
// PaperTables is safe to share between threads).
//
// Contract of the getters: an absent key path gives std::nullopt; a key path that is present but
// holds something else than asked for (a map where numbers were asked for, a list of 4 where a
// triple was, a word in a number list) is a ConfigError naming the file, its line, the key path,
// what was found and what was expected - a wrong table layout must not look like a missing entry.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace ridesense::io {

class PaperTables {
 public:
  /// Reads and checks `path`: a readable file holding one YAML document whose root is a map;
  /// every map key a non-empty scalar without '.', '[' or ']' and unique within its map. Throws
  /// ConfigError (io/config_error.h) otherwise, with the file, line and key path.
  static PaperTables load(const std::string& path);
  /// The same from YAML text; `display_name` names it in errors.
  static PaperTables load_from_string(const std::string& text, const std::string& display_name);

  /// The display name of the source (the path given to load()).
  const std::string& source() const;

  /// Whether `key_path` names anything (map, sequence or scalar).
  bool has(const std::string& key_path) const;

  /// A sequence of exactly 3 numbers at `key_path`: the paper's [mean, std, max] of a group of
  /// runs, in SI units (m, rad) unless the key says otherwise.
  std::optional<std::array<double, 3>> triple(const std::string& key_path) const;

  /// A non-empty sequence of numbers at `key_path`, any length (e.g. Tables 14-16
  /// [baseline, 0.5, 0.25], a Table 1 hardpoint [x, y, z] in mm).
  std::optional<std::vector<double>> numbers(const std::string& key_path) const;

  /// One number (a plain scalar that parses as a finite decimal), e.g. "table4_scenarios.count".
  std::optional<double> number(const std::string& key_path) const;

  /// One scalar as text, quoted or plain (e.g. "table8_observability_rank.imu" -> "19-21").
  std::optional<std::string> text(const std::string& key_path) const;

  /// The keys of the map at `key_path` ("" for the root), in file order (e.g. the variables of
  /// "table10_rmse_symmetric.estimator1"); std::nullopt if absent.
  std::optional<std::vector<std::string>> keys(const std::string& key_path) const;

  struct Entries;  // the flattened document (defined in paper_tables.cpp)

 private:
  explicit PaperTables(std::shared_ptr<const Entries> entries);
  std::shared_ptr<const Entries> entries_;
};

}  // namespace ridesense::io
