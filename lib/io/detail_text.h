// Helpers that several of io's readers share (internal to lib/io; not for other layers): one
// definition each instead of a copy in each reader; the readers take them with
// using-declarations.
#pragma once

#include <cstddef>
#include <string>

#include <yaml-cpp/yaml.h>

namespace ridesense::io::detail {

/// True for 16 lower-case hex digits: the form of io::config_hash.
inline bool is_config_hash(const std::string& text) {
  if (text.size() != 16) return false;
  for (const char c : text) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

/// The value of `key` in the map `map` (an invalid node if absent). Only for keys a MapReader of
/// the same map has already checked (so the key is unique); const access only (SPEC section 11).
inline YAML::Node value_of(const YAML::Node& map, const std::string& key) {
  for (const auto& pair : map) {
    if (pair.first.IsScalar() && pair.first.Scalar() == key) return pair.second;
  }
  return YAML::Node(YAML::NodeType::Undefined);
}

/// The key path of item `index` of the sequence at `sequence_path`: "<path>[<index>]".
inline std::string item_path(const std::string& sequence_path, std::size_t index) {
  return sequence_path + "[" + std::to_string(index) + "]";
}

/// `s` without its leading and trailing blanks, tabs and carriage returns.
inline std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

/// Relative tolerance of the symmetry checks of the stored matrices (the tuning file's Q, the
/// model file's mass matrix), against the scale each check names.
inline constexpr double kSymmetryRelTol = 1e-9;

}  // namespace ridesense::io::detail
