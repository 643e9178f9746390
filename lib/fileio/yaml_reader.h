// Checked reading of YAML configuration (SPEC section 11): every read checks presence, type,
// range and spelling, and a failure is a ConfigError with file, line, key path, value and
// expectation. Used by the config loaders of lib/io; not part of their public interface.
//
// yaml-cpp pitfalls this layer exists for:
// - the non-const Node::operator[] inserts missing keys, and the const one returns the first of
//   duplicate keys: values are looked up here by iterating the map, never by operator[];
// - a missing key read with as<T>() reports line 0: a missing key is reported at the parent map;
// - duplicate keys are accepted silently: detected here;
// - as<bool>() accepts yes/no/on/off/y/n and as<double>() accepts .nan/.inf: scalars are parsed
//   here, strictly (plain decimal numbers, only true/false for booleans);
// - a value-less key ("mass_kg:") is a null node whose Mark is the next token's: it is reported
//   at the key's line.
// Nodes are handles onto a shared document; this layer only ever calls their const members.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "fileio/config_error.h"

namespace ridesense::io {

/// Where a value sits, for messages: file (display name), 1-based line (0 = unknown) and dotted
/// key path ("front.spring.stiffness_npm", "runs[2].id"; "(document)" for the root).
struct Location {
  std::string file;
  int line = 0;
  std::string path;

  /// Throws ConfigError(file, line, path, problem, got, expected).
  [[noreturn]] void fail(const std::string& problem, const std::string& got,
                         const std::string& expected) const;
};

/// Parses `text`, which must hold exactly one YAML document. A syntax error becomes a ConfigError
/// with `file`, the line and the offending source line as the value.
YAML::Node parse_yaml(const std::string& text, const std::string& file);

/// 1-based line of a node (0 if yaml-cpp gave it no mark).
int line_of(const YAML::Node& node);

/// A node as a message shows it: a scalar's text (quoted if it was quoted in the file), or
/// "null", "a map", "a sequence of N items".
std::string describe(const YAML::Node& node);

/// Range a number must lie in (all of them finite: NaN and infinities are always rejected).
enum class Bound { kFinite, kPositive, kNonNegative };

// Reads of one node. `where` locates the node for messages.
double read_double(const YAML::Node& node, const Location& where, Bound bound = Bound::kFinite);
/// What read_double(node, where, Bound::kFinite) returns, or nothing where it would throw: for
/// code that tells numbers from words in bulk (exceptions are slow).
std::optional<double> try_read_double(const YAML::Node& node);
int read_int(const YAML::Node& node, const Location& where);
std::uint64_t read_uint64(const YAML::Node& node, const Location& where);
/// Only the plain scalars `true` and `false` (YAML 1.1's yes/no/on/off/y/n and 1/0 are errors).
bool read_bool(const YAML::Node& node, const Location& where);
/// A non-empty scalar, plain or quoted.
std::string read_string(const YAML::Node& node, const Location& where);
/// A string from `allowed`.
std::string read_enum(const YAML::Node& node, const Location& where,
                      const std::vector<std::string>& allowed);
/// "a, b, c": the words of an expectation ("one of a, b, c").
std::string join_words(const std::vector<std::string>& words);

/// What to do with keys that are not in the allowed set.
enum class UnknownKeys { kReject, kIgnore };

/// One YAML map, checked on construction: it is a map, its keys are non-empty scalars, each key
/// appears once, and (with UnknownKeys::kReject) every key is one of `allowed_keys`. The getters
/// then check each value; `require_*` report a missing key at this map's line.
class MapReader {
 public:
  /// `path`: dotted key path of this map ("" for the document root).
  MapReader(const YAML::Node& node, std::string file, std::string path,
            std::vector<std::string> allowed_keys, UnknownKeys unknown = UnknownKeys::kReject);

  bool has(const std::string& key) const;
  /// The map itself.
  Location location() const;
  /// The value of `key` (its key's line if the value is empty); the map's line if `key` is
  /// absent, with the key's path either way.
  Location location(const std::string& key) const;
  /// describe() of the value of `key`, or "nothing" if it is absent.
  std::string value_text(const std::string& key) const;
  /// Throws a ConfigError located at location(key).
  [[noreturn]] void fail(const std::string& key, const std::string& problem, const std::string& got,
                         const std::string& expected) const;

  double require_double(const std::string& key, Bound bound = Bound::kFinite) const;
  double optional_double(const std::string& key, double fallback,
                         Bound bound = Bound::kFinite) const;
  double require_positive(const std::string& key) const;
  double optional_positive(const std::string& key, double fallback) const;
  double require_non_negative(const std::string& key) const;
  double optional_non_negative(const std::string& key, double fallback) const;
  int require_int(const std::string& key) const;
  int optional_int(const std::string& key, int fallback) const;
  std::uint64_t require_uint64(const std::string& key) const;
  std::uint64_t optional_uint64(const std::string& key, std::uint64_t fallback) const;
  std::string require_string(const std::string& key) const;
  std::string optional_string(const std::string& key, const std::string& fallback) const;
  bool require_bool(const std::string& key) const;
  bool optional_bool(const std::string& key, bool fallback) const;
  std::string require_enum(const std::string& key, const std::vector<std::string>& allowed) const;
  std::string optional_enum(const std::string& key, const std::vector<std::string>& allowed,
                            const std::string& fallback) const;

  /// A sequence of exactly N numbers, e.g. a 3-vector [x, y, z].
  template <std::size_t N>
  std::array<double, N> require_double_array(const std::string& key,
                                             Bound bound = Bound::kFinite) const {
    const std::vector<double> values = read_double_sequence(key, N, bound);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) out[i] = values[i];
    return out;
  }
  /// A non-empty sequence of numbers (any length).
  std::vector<double> require_double_list(const std::string& key,
                                          Bound bound = Bound::kFinite) const;
  /// A non-empty sequence of strings from `allowed`.
  std::vector<std::string> require_enum_list(const std::string& key,
                                             const std::vector<std::string>& allowed) const;

  /// A nested map, checked like this one.
  MapReader require_map(const std::string& key, std::vector<std::string> allowed_keys) const;
  std::optional<MapReader> optional_map(const std::string& key,
                                        std::vector<std::string> allowed_keys) const;
  /// A sequence of maps, each checked like this one (paths key[0], key[1], ...); an absent key
  /// gives an empty list, a present key must hold a sequence (possibly empty).
  std::vector<MapReader> optional_map_list(const std::string& key,
                                           const std::vector<std::string>& allowed_keys) const;

 private:
  struct Entry {
    std::string key;
    YAML::Node key_node;
    YAML::Node value;
  };

  const Entry* find(const std::string& key) const;
  const Entry& require(const std::string& key, const std::string& expected) const;
  std::string child_path(const std::string& key) const;
  /// Item `index` of the sequence at `key`.
  Location item_location(const std::string& key, std::size_t index, const YAML::Node& item) const;
  /// A sequence of `count` numbers (count 0: any non-zero length).
  std::vector<double> read_double_sequence(const std::string& key, std::size_t count,
                                           Bound bound) const;
  /// The value of `entry`, which must be a map, as a reader.
  MapReader nested_map(const Entry& entry, std::vector<std::string> allowed_keys) const;
  /// The value of `key`, which must be a sequence.
  const YAML::Node& require_sequence(const Entry& entry, const std::string& expected) const;

  std::string file_;
  std::string path_;
  int line_ = 0;
  std::vector<Entry> entries_;  // in file order
};

}  // namespace ridesense::io
