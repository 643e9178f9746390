#include "io/paper_tables.h"
#include "io/detail_text.h"

#include <yaml-cpp/yaml.h>

#include <map>
#include <set>
#include <utility>

#include "fileio/config_error.h"
#include "fileio/yaml_reader.h"
#include "io/config_loader.h"

namespace ridesense::io {

// Every node of the document by its key path; the YAML tree itself is not kept, so lookups are
// plain reads of standard containers (no yaml-cpp node access after load, none of its
// operator[] pitfalls).
struct PaperTables::Entries {
  enum class Kind { kMap, kSequence, kScalar, kNull };
  struct Entry {
    Kind kind = Kind::kNull;
    int line = 0;
    std::string shown;                  // describe() of the node, for messages
    std::string scalar;                 // kScalar: its text
    std::optional<double> value;        // kScalar: the number, if it is a plain finite decimal
    std::vector<std::string> keys;      // kMap: keys in file order
    std::size_t size = 0;               // kSequence: number of items
  };

  std::string source;
  std::map<std::string, Entry> by_path;
  std::size_t nodes_visited = 0;  // by flatten(), aliases counted each time they are used

  const Entry* find(const std::string& path) const {
    const auto found = by_path.find(path);
    return found == by_path.end() ? nullptr : &found->second;
  }

  [[noreturn]] void fail(const std::string& path, const Entry& entry, const std::string& problem,
                         const std::string& expected) const {
    throw ConfigError(source, entry.line, path.empty() ? kDocumentKeyPath : path, problem,
                      entry.shown, expected);
  }
};

namespace {

using Entries = PaperTables::Entries;
using Kind = Entries::Kind;

std::string child_path(const std::string& parent, const std::string& key) {
  return parent.empty() ? key : parent + "." + key;
}

using detail::item_path;

/// Limits of the document (the shipped file has about 500 nodes, 4 levels). A YAML alias (*name)
/// stands for its whole anchored subtree, so without them a small file could expand into
/// billions of entries ("billion laughs"), and an alias inside its own anchor (a: &x [*x]) nests
/// without end; both were found by fuzz_paper_tables (lib/io/test/fuzz_regression_test.cpp).
constexpr std::size_t kMaxNodes = 50000;
constexpr int kMaxDepth = 64;

/// Adds `node` at `path` and everything below it; `depth` = nesting level of `node` (root 0).
void flatten(const YAML::Node& node, const std::string& path, Entries& entries, int depth) {
  Entries::Entry entry;
  entry.line = line_of(node);
  entry.shown = describe(node);
  const Location where{entries.source, entry.line, path.empty() ? kDocumentKeyPath : path};
  if (depth > kMaxDepth) {
    where.fail("nested too deeply", "more than " + std::to_string(kMaxDepth) + " levels",
               "at most " + std::to_string(kMaxDepth) +
                   " levels of maps and sequences (an alias *name inside its own anchor nests "
                   "without end)");
  }
  if (++entries.nodes_visited > kMaxNodes) {
    where.fail("too many entries", "more than " + std::to_string(kMaxNodes) + " nodes",
               "at most " + std::to_string(kMaxNodes) +
                   " maps, sequences and scalars (each use of an alias *name counts its whole "
                   "anchored subtree)");
  }

  switch (node.Type()) {
    case YAML::NodeType::Map: {
      entry.kind = Kind::kMap;
      std::set<std::string> seen;
      for (auto it = node.begin(); it != node.end(); ++it) {
        // Copies: the iterator's operator-> returns a temporary proxy, a reference into it would
        // dangle. Nodes are handles, copying them is cheap.
        const YAML::Node key = it->first;
        const YAML::Node value = it->second;
        if (!key.IsScalar() || key.Scalar().empty()) {
          Location{entries.source, line_of(key), where.path}.fail(
              "a key is not a non-empty scalar", describe(key), "a name");
        }
        const std::string& name = key.Scalar();
        const Location key_where{entries.source, line_of(key), child_path(path, name)};
        if (name.find_first_of(".[]") != std::string::npos) {
          key_where.fail("key cannot be addressed by a dotted key path", '"' + name + '"',
                         "a key without '.', '[' or ']'");
        }
        if (!seen.insert(name).second) {
          key_where.fail("duplicate key", name, "each key once per map");
        }
        entry.keys.push_back(name);
        flatten(value, child_path(path, name), entries, depth + 1);
      }
      break;
    }
    case YAML::NodeType::Sequence:
      entry.kind = Kind::kSequence;
      for (auto it = node.begin(); it != node.end(); ++it) {
        flatten(*it, item_path(path, entry.size++), entries, depth + 1);
      }
      break;
    case YAML::NodeType::Scalar:
      entry.kind = Kind::kScalar;
      entry.scalar = node.Scalar();
      // Strict as read_double: plain, decimal, finite; a word or a quoted string is text.
      entry.value = try_read_double(node);
      break;
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      entry.kind = Kind::kNull;
      break;
  }
  entries.by_path.emplace(path, std::move(entry));
}

/// The numbers of the sequence at `path` (present); `problem` and `expected` say what was
/// asked for.
std::vector<double> sequence_numbers(const Entries& entries, const std::string& path,
                                     const Entries::Entry& entry, std::size_t required_size,
                                     const std::string& problem, const std::string& expected) {
  if (entry.kind != Kind::kSequence || entry.size == 0 ||
      (required_size != 0 && entry.size != required_size)) {
    entries.fail(path, entry, problem, expected);
  }
  std::vector<double> values;
  values.reserve(entry.size);
  for (std::size_t i = 0; i < entry.size; ++i) {
    const std::string item = item_path(path, i);
    const Entries::Entry* found = entries.find(item);
    if (found == nullptr || !found->value) {
      entries.fail(item, found ? *found : entry, "not a number", "a finite number");
    }
    values.push_back(*found->value);
  }
  return values;
}

}  // namespace

PaperTables::PaperTables(std::shared_ptr<const Entries> entries) : entries_(std::move(entries)) {}

PaperTables PaperTables::load(const std::string& path) {
  return load_from_string(read_config_file(path), path);
}

PaperTables PaperTables::load_from_string(const std::string& text,
                                          const std::string& display_name) {
  const YAML::Node root = parse_yaml(text, display_name);
  if (!root.IsMap()) {
    throw ConfigError(display_name, line_of(root), kDocumentKeyPath, "the document is not a map",
                      describe(root), "a map of tables (table1_hardpoints_mm: ...)");
  }
  auto entries = std::make_shared<Entries>();
  entries->source = display_name;
  flatten(root, "", *entries, 0);  // first: its limits hold whatever the keys
  // Every other ridesense file has a `format` key; the paper's tables have table* keys. Without
  // this check a vehicle file given as --paper printed every paper column as "-" (G6).
  bool has_table = false;
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.IsScalar() ? it->first.Scalar() : std::string();
    if (key == "format") {
      throw ConfigError(display_name, line_of(it->first), "format", "not the paper's tables",
                        it->second.IsScalar() ? it->second.Scalar() : describe(it->second),
                        "the paper's tables (configs/paper_tables.yaml), which have no format key");
    }
    has_table = has_table || key.rfind("table", 0) == 0;
  }
  if (!has_table) {
    throw ConfigError(display_name, line_of(root), kDocumentKeyPath, "not the paper's tables",
                      "no key starting with \"table\"",
                      "a map of tables (table6_reduced_vs_reference: ..., table10_rmse_symmetric: ...)");
  }
  return PaperTables(std::move(entries));
}

const std::string& PaperTables::source() const { return entries_->source; }

bool PaperTables::has(const std::string& key_path) const {
  return entries_->find(key_path) != nullptr;
}

std::optional<std::array<double, 3>> PaperTables::triple(const std::string& key_path) const {
  const Entries::Entry* entry = entries_->find(key_path);
  if (entry == nullptr) return std::nullopt;
  const std::vector<double> values = sequence_numbers(
      *entries_, key_path, *entry, 3, "not a triple", "[mean, std, max], a sequence of 3 numbers");
  return std::array<double, 3>{values[0], values[1], values[2]};
}

std::optional<std::vector<double>> PaperTables::numbers(const std::string& key_path) const {
  const Entries::Entry* entry = entries_->find(key_path);
  if (entry == nullptr) return std::nullopt;
  return sequence_numbers(*entries_, key_path, *entry, 0, "not a list of numbers",
                          "a non-empty sequence of numbers");
}

std::optional<double> PaperTables::number(const std::string& key_path) const {
  const Entries::Entry* entry = entries_->find(key_path);
  if (entry == nullptr) return std::nullopt;
  if (!entry->value) entries_->fail(key_path, *entry, "not a number", "a finite number");
  return entry->value;
}

std::optional<std::string> PaperTables::text(const std::string& key_path) const {
  const Entries::Entry* entry = entries_->find(key_path);
  if (entry == nullptr) return std::nullopt;
  if (entry->kind != Kind::kScalar) entries_->fail(key_path, *entry, "not a scalar", "a text");
  return entry->scalar;
}

std::optional<std::vector<std::string>> PaperTables::keys(const std::string& key_path) const {
  const Entries::Entry* entry = entries_->find(key_path);
  if (entry == nullptr) return std::nullopt;
  if (entry->kind != Kind::kMap) entries_->fail(key_path, *entry, "not a map", "a map");
  return entry->keys;
}

}  // namespace ridesense::io
