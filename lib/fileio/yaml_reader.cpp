#include "fileio/yaml_reader.h"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <limits>
#include <sstream>
#include <string_view>
#include <system_error>
#include <utility>

namespace ridesense::io {

namespace {

std::string expectation(Bound bound) {
  switch (bound) {
    case Bound::kFinite: return "a finite number";
    case Bound::kPositive: return "a finite number > 0";
    case Bound::kNonNegative: return "a finite number >= 0";
  }
  return "a number";
}

// A plain (unquoted, untagged) scalar: only those can be numbers or booleans. yaml-cpp tags
// quoted scalars "!" and leaves plain ones "?".
bool is_plain_scalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() == "?"; }

// The scalar's text, checked to be a plain scalar; `expected` names what it should have been.
const std::string& plain_scalar(const YAML::Node& node, const Location& where,
                                const std::string& problem, const std::string& expected) {
  if (!is_plain_scalar(node)) where.fail(problem, describe(node), expected);
  return node.Scalar();
}

// A leading '+' is valid YAML but std::from_chars rejects it; "+-1" stays invalid.
std::string_view strip_plus(std::string_view text) {
  if (text.size() > 1 && text[0] == '+' && text[1] != '-' && text[1] != '+') text.remove_prefix(1);
  return text;
}

bool is_yaml_non_finite(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  for (const char* word : {".inf", "+.inf", "-.inf", ".nan", "inf", "+inf", "-inf", "nan",
                           "infinity", "+infinity", "-infinity"}) {
    if (text == word) return true;
  }
  return false;
}

template <typename Integer>
Integer parse_integer(const YAML::Node& node, const Location& where, const std::string& expected) {
  const std::string& text = plain_scalar(node, where, "not an integer", expected);
  const std::string_view digits = strip_plus(text);
  Integer value{};
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (error == std::errc::result_out_of_range) where.fail("out of range", text, expected);
  if (error != std::errc() || end != digits.data() + digits.size()) {
    where.fail("not an integer", text, expected);
  }
  return value;
}

}  // namespace

void Location::fail(const std::string& problem, const std::string& got,
                    const std::string& expected) const {
  throw ConfigError(file, line, path, problem, got, expected);
}

namespace {

// The source line `line` (1-based) in quotes, the "value" of a syntax error; "end of file" past
// the end.
std::string source_line(const std::string& text, int line) {
  if (line <= 0) return "end of file";
  std::size_t begin = 0;
  for (int i = 1; i < line && begin != std::string::npos; ++i) {
    begin = text.find('\n', begin);
    if (begin != std::string::npos) ++begin;
  }
  if (begin == std::string::npos || begin >= text.size()) return "end of file";
  const std::size_t end = text.find('\n', begin);
  return '"' + text.substr(begin, end == std::string::npos ? end : end - begin) + '"';
}

// Only the start of each document matters here.
class DocumentStarts : public YAML::EventHandler {
 public:
  std::vector<YAML::Mark> starts;
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}
};

// yaml-cpp 0.7 never stops on a token that cannot start a node outside a flow collection (a
// stray ',' at the top level, "- a\n,"): its parser reports one null document after another
// without consuming the token, so YAML::LoadAll allocates until memory runs out (found by
// fuzz_vehicle_config; lib/io/test/fuzz_regression_test.cpp). Every real document consumes at
// least one token, so a document that starts where the previous one started is that state:
// reported here as a syntax error at the token, before LoadAll is called.
void check_parser_progresses(const std::string& text, const std::string& file) {
  std::istringstream stream(text);
  YAML::Parser parser(stream);
  DocumentStarts handler;
  while (parser.HandleNextDocument(handler)) {
    const std::size_t n = handler.starts.size();
    if (n >= 2 && handler.starts[n - 1].pos <= handler.starts[n - 2].pos) {
      const YAML::Mark& stuck = handler.starts[n - 1];
      const int line = stuck.line + 1;
      const std::size_t pos = static_cast<std::size_t>(std::max(stuck.pos, 0));
      const std::string token = pos < text.size() ? one_line(text.substr(pos, 1)) : "?";
      throw ConfigError(file, line, kDocumentKeyPath,
                        "invalid YAML: '" + token + "' cannot start a value here",
                        source_line(text, line), "valid YAML");
    }
  }
}

}  // namespace

YAML::Node parse_yaml(const std::string& text, const std::string& file) {
  std::vector<YAML::Node> documents;
  try {
    check_parser_progresses(text, file);
    documents = YAML::LoadAll(text);
  } catch (const YAML::Exception& error) {
    const int line = error.mark.is_null() ? 0 : error.mark.line + 1;
    // The offending source line is the most useful "value" of a syntax error.
    throw ConfigError(file, line, kDocumentKeyPath, "invalid YAML: " + error.msg,
                      source_line(text, line), "valid YAML");
  }
  if (documents.empty()) {
    throw ConfigError(file, 1, kDocumentKeyPath, "empty document", "no YAML content", "a YAML map");
  }
  if (documents.size() > 1) {
    throw ConfigError(file, line_of(documents[1]), kDocumentKeyPath, "more than one YAML document",
                      std::to_string(documents.size()) + " documents", "exactly one document");
  }
  return documents.front();
}

int line_of(const YAML::Node& node) {
  const YAML::Mark mark = node.Mark();
  return mark.is_null() || mark.line < 0 ? 0 : mark.line + 1;
}

std::string describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      return is_plain_scalar(node) ? node.Scalar() : '"' + node.Scalar() + '"';
    case YAML::NodeType::Sequence: return "a sequence of " + std::to_string(node.size()) + " items";
    case YAML::NodeType::Map: return "a map";
    case YAML::NodeType::Null: return "null";
    case YAML::NodeType::Undefined: break;
  }
  return "nothing";
}

double read_double(const YAML::Node& node, const Location& where, Bound bound) {
  const std::string expected = expectation(bound);
  const std::string& text = plain_scalar(node, where, "not a number", expected);
  const std::string_view digits = strip_plus(text);
  double value = 0.0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (error == std::errc::result_out_of_range) where.fail("out of range", text, expected);
  if (error != std::errc() || end != digits.data() + digits.size()) {
    if (is_yaml_non_finite(text)) where.fail("not finite", text, expected);
    where.fail("not a number", text, expected);
  }
  if (!std::isfinite(value)) where.fail("not finite", text, expected);
  if (bound == Bound::kPositive && !(value > 0.0)) where.fail("must be > 0", text, expected);
  if (bound == Bound::kNonNegative && !(value >= 0.0)) where.fail("must be >= 0", text, expected);
  return value;
}

std::optional<double> try_read_double(const YAML::Node& node) {
  if (!is_plain_scalar(node)) return std::nullopt;
  const std::string_view digits = strip_plus(node.Scalar());
  double value = 0.0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (error != std::errc() || end != digits.data() + digits.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

int read_int(const YAML::Node& node, const Location& where) {
  return parse_integer<int>(node, where, "an integer");
}

std::uint64_t read_uint64(const YAML::Node& node, const Location& where) {
  return parse_integer<std::uint64_t>(
      node, where,
      "an unsigned 64-bit integer (0 to " +
          std::to_string(std::numeric_limits<std::uint64_t>::max()) + ")");
}

bool read_bool(const YAML::Node& node, const Location& where) {
  const std::string& text = plain_scalar(node, where, "not a boolean", "true or false");
  if (text == "true") return true;
  if (text == "false") return false;
  where.fail("not a boolean", text, "true or false");
}

namespace {
// The plain scalars YAML 1.1 resolves to a boolean (yaml-cpp reads them as strings, PyYAML and
// other YAML 1.1 readers of our files as true/false).
bool is_yaml11_boolean(const std::string& text) {
  static const char* const words[] = {"y",    "Y",    "yes",   "Yes",   "YES",   "n",   "N",
                                      "no",   "No",   "NO",    "true",  "True",  "TRUE", "false",
                                      "False", "FALSE", "on",  "On",    "ON",    "off", "Off",
                                      "OFF"};
  return std::find(std::begin(words), std::end(words), text) != std::end(words);
}
}  // namespace

std::string read_string(const YAML::Node& node, const Location& where) {
  if (!node.IsScalar() || node.Scalar().empty()) {
    where.fail("not a string", describe(node), "a non-empty string");
  }
  if (is_plain_scalar(node) && is_yaml11_boolean(node.Scalar())) {
    // `id: on` would name a run "on" here and `true` for a YAML 1.1 reader (G12).
    where.fail("ambiguous scalar", node.Scalar(),
               "a quoted string, e.g. \"" + node.Scalar() + "\" (YAML 1.1 reads it as a boolean)");
  }
  return node.Scalar();
}

std::string read_enum(const YAML::Node& node, const Location& where,
                      const std::vector<std::string>& allowed) {
  const std::string expected = "one of " + join_words(allowed);
  if (!node.IsScalar()) where.fail("not a string", describe(node), expected);
  const std::string& text = node.Scalar();
  if (std::find(allowed.begin(), allowed.end(), text) == allowed.end()) {
    where.fail("not an allowed value", describe(node), expected);
  }
  return text;
}

// ---------------------------------------------------------------------------------------------

MapReader::MapReader(const YAML::Node& node, std::string file, std::string path,
                     std::vector<std::string> allowed_keys, UnknownKeys unknown)
    : file_(std::move(file)), path_(std::move(path)), line_(line_of(node)) {
  const std::string expected_map =
      allowed_keys.empty() ? "a map" : "a map with keys " + join_words(allowed_keys);
  if (!node.IsMap()) location().fail("not a map", describe(node), expected_map);
  for (const auto& pair : node) {
    const YAML::Node& key_node = pair.first;
    const Location key_where{file_, line_of(key_node), path_.empty() ? kDocumentKeyPath : path_};
    if (!key_node.IsScalar() || key_node.Scalar().empty()) {
      key_where.fail("a key must be a non-empty string", describe(key_node), expected_map);
    }
    const std::string& key = key_node.Scalar();
    if (const Entry* first = find(key)) {
      Location{file_, line_of(key_node), child_path(key)}.fail(
          "duplicate key",
          key + " again (first at line " + std::to_string(line_of(first->key_node)) + ")",
          "each key once");
    }
    if (unknown == UnknownKeys::kReject &&
        std::find(allowed_keys.begin(), allowed_keys.end(), key) == allowed_keys.end()) {
      Location{file_, line_of(key_node), child_path(key)}.fail(
          "unknown key", key, "one of " + join_words(allowed_keys));
    }
    entries_.push_back(Entry{key, key_node, pair.second});
  }
}

const MapReader::Entry* MapReader::find(const std::string& key) const {
  for (const Entry& entry : entries_) {
    if (entry.key == key) return &entry;
  }
  return nullptr;
}

std::string MapReader::child_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

Location MapReader::item_location(const std::string& key, std::size_t index,
                                  const YAML::Node& item) const {
  return Location{file_, line_of(item), child_path(key) + "[" + std::to_string(index) + "]"};
}

bool MapReader::has(const std::string& key) const { return find(key) != nullptr; }

Location MapReader::location() const {
  return Location{file_, line_, path_.empty() ? kDocumentKeyPath : path_};
}

Location MapReader::location(const std::string& key) const {
  const Entry* entry = find(key);
  if (entry == nullptr) return Location{file_, line_, child_path(key)};
  // An empty value's mark points at the next token, possibly lines later: use the key's line.
  const YAML::Node& anchor = entry->value.IsNull() ? entry->key_node : entry->value;
  return Location{file_, line_of(anchor), child_path(key)};
}

std::string MapReader::value_text(const std::string& key) const {
  const Entry* entry = find(key);
  return entry == nullptr ? "nothing" : describe(entry->value);
}

void MapReader::fail(const std::string& key, const std::string& problem, const std::string& got,
                     const std::string& expected) const {
  location(key).fail(problem, got, expected);
}

const MapReader::Entry& MapReader::require(const std::string& key,
                                           const std::string& expected) const {
  const Entry* entry = find(key);
  if (entry == nullptr) location(key).fail("missing required key", "nothing", expected);
  return *entry;
}

double MapReader::require_double(const std::string& key, Bound bound) const {
  return read_double(require(key, expectation(bound)).value, location(key), bound);
}

double MapReader::optional_double(const std::string& key, double fallback, Bound bound) const {
  const Entry* entry = find(key);
  return entry == nullptr ? fallback : read_double(entry->value, location(key), bound);
}

double MapReader::require_positive(const std::string& key) const {
  return require_double(key, Bound::kPositive);
}

double MapReader::optional_positive(const std::string& key, double fallback) const {
  return optional_double(key, fallback, Bound::kPositive);
}

double MapReader::require_non_negative(const std::string& key) const {
  return require_double(key, Bound::kNonNegative);
}

double MapReader::optional_non_negative(const std::string& key, double fallback) const {
  return optional_double(key, fallback, Bound::kNonNegative);
}

int MapReader::require_int(const std::string& key) const {
  return read_int(require(key, "an integer").value, location(key));
}

int MapReader::optional_int(const std::string& key, int fallback) const {
  const Entry* entry = find(key);
  return entry == nullptr ? fallback : read_int(entry->value, location(key));
}

std::uint64_t MapReader::require_uint64(const std::string& key) const {
  return read_uint64(require(key, "an unsigned 64-bit integer").value, location(key));
}

std::uint64_t MapReader::optional_uint64(const std::string& key, std::uint64_t fallback) const {
  const Entry* entry = find(key);
  return entry == nullptr ? fallback : read_uint64(entry->value, location(key));
}

std::string MapReader::require_string(const std::string& key) const {
  return read_string(require(key, "a non-empty string").value, location(key));
}

std::string MapReader::optional_string(const std::string& key, const std::string& fallback) const {
  const Entry* entry = find(key);
  return entry == nullptr ? fallback : read_string(entry->value, location(key));
}

bool MapReader::require_bool(const std::string& key) const {
  return read_bool(require(key, "true or false").value, location(key));
}

bool MapReader::optional_bool(const std::string& key, bool fallback) const {
  const Entry* entry = find(key);
  return entry == nullptr ? fallback : read_bool(entry->value, location(key));
}

std::string MapReader::require_enum(const std::string& key,
                                    const std::vector<std::string>& allowed) const {
  return read_enum(require(key, "one of " + join_words(allowed)).value, location(key), allowed);
}

std::string MapReader::optional_enum(const std::string& key,
                                     const std::vector<std::string>& allowed,
                                     const std::string& fallback) const {
  const Entry* entry = find(key);
  return entry == nullptr ? fallback : read_enum(entry->value, location(key), allowed);
}

const YAML::Node& MapReader::require_sequence(const Entry& entry,
                                              const std::string& expected) const {
  if (!entry.value.IsSequence()) {
    location(entry.key).fail("not a sequence", describe(entry.value), expected);
  }
  return entry.value;
}

std::vector<double> MapReader::read_double_sequence(const std::string& key, std::size_t count,
                                                    Bound bound) const {
  const std::string expected = count > 0 ? "a sequence of " + std::to_string(count) + " numbers"
                                         : "a non-empty sequence of numbers";
  const YAML::Node& sequence = require_sequence(require(key, expected), expected);
  if ((count > 0 && sequence.size() != count) || sequence.size() == 0) {
    fail(key, "wrong number of items", describe(sequence), expected);
  }
  std::vector<double> values;
  for (const YAML::Node& item : sequence) {
    values.push_back(read_double(item, item_location(key, values.size(), item), bound));
  }
  return values;
}

std::vector<double> MapReader::require_double_list(const std::string& key, Bound bound) const {
  return read_double_sequence(key, 0, bound);
}

std::vector<std::string> MapReader::require_enum_list(
    const std::string& key, const std::vector<std::string>& allowed) const {
  const std::string expected = "a non-empty sequence of: " + join_words(allowed);
  const YAML::Node& sequence = require_sequence(require(key, expected), expected);
  if (sequence.size() == 0) fail(key, "empty sequence", describe(sequence), expected);
  std::vector<std::string> values;
  for (const YAML::Node& item : sequence) {
    values.push_back(read_enum(item, item_location(key, values.size(), item), allowed));
  }
  return values;
}

MapReader MapReader::nested_map(const Entry& entry, std::vector<std::string> allowed_keys) const {
  // Checked here rather than by the nested reader so that an empty value ("chassis:") is
  // reported at its key's line, not at the next token's.
  if (!entry.value.IsMap()) {
    location(entry.key).fail("not a map", describe(entry.value),
                             "a map with keys " + join_words(allowed_keys));
  }
  return MapReader(entry.value, file_, child_path(entry.key), std::move(allowed_keys));
}

MapReader MapReader::require_map(const std::string& key,
                                 std::vector<std::string> allowed_keys) const {
  const Entry& entry = require(key, "a map with keys " + join_words(allowed_keys));
  return nested_map(entry, std::move(allowed_keys));
}

std::optional<MapReader> MapReader::optional_map(const std::string& key,
                                                 std::vector<std::string> allowed_keys) const {
  const Entry* entry = find(key);
  if (entry == nullptr) return std::nullopt;
  return nested_map(*entry, std::move(allowed_keys));
}

std::vector<MapReader> MapReader::optional_map_list(
    const std::string& key, const std::vector<std::string>& allowed_keys) const {
  std::vector<MapReader> maps;
  const Entry* entry = find(key);
  if (entry == nullptr) return maps;
  const YAML::Node& sequence = require_sequence(*entry, "a sequence of maps");
  for (const YAML::Node& item : sequence) {
    maps.emplace_back(item, file_, item_location(key, maps.size(), item).path, allowed_keys);
  }
  return maps;
}

std::string join_words(const std::vector<std::string>& words) {
  std::string out;
  for (const std::string& word : words) {
    if (!out.empty()) out += ", ";
    out += word;
  }
  return out;
}

}  // namespace ridesense::io
