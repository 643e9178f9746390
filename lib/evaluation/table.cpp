#include "evaluation/table.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <utility>

#include "math/demand.h"

namespace ridesense::evaluation {

std::string format_number(double value, int digits, Notation notation, const char* non_finite) {
  RIDESENSE_DEMAND(digits >= 0 && digits <= kExactDigits,
                   "format_number: digits must be 0-17 (got " + std::to_string(digits) + ")");
  if (non_finite && !std::isfinite(value)) return non_finite;
  const char* spec = notation == Notation::kGeneral ? "%.*g" : notation == Notation::kExponent ? "%.*e" : "%.*f";
  // %f of a large number is long: size the buffer by asking first.
  const int n = std::snprintf(nullptr, 0, spec, digits, value);
  std::string out(static_cast<std::size_t>(n), '\0');
  std::snprintf(out.data(), out.size() + 1, spec, digits, value);
  return out;
}

// ---- Cell ---------------------------------------------------------------------------------

Cell Cell::number(double value) {
  Cell c;
  if (!std::isfinite(value)) return c;
  c.kind_ = Kind::kNumber;
  c.value_ = value;
  return c;
}

Cell Cell::text(std::string both) {
  std::string csv = both;
  return text(std::move(both), std::move(csv));
}

Cell Cell::text(std::string markdown, std::string csv) {
  Cell c;
  c.kind_ = Kind::kText;
  c.markdown_ = std::move(markdown);
  c.csv_ = std::move(csv);
  return c;
}

Cell Cell::nothing() { return Cell(); }

Cell Cell::shown_as(std::string markdown) const {
  Cell c = *this;
  c.markdown_ = std::move(markdown);
  return c;
}

std::string Cell::markdown() const {
  if (!markdown_.empty() || kind_ == Kind::kText) return markdown_;
  return kind_ == Kind::kNumber ? format_number(value_, kShownDigits) : "-";
}

std::string Cell::csv(int digits) const {
  switch (kind_) {
    case Kind::kNumber: return format_number(value_, digits);
    case Kind::kText: return csv_;
    case Kind::kNothing: break;
  }
  return "";
}

// ---- JSON ---------------------------------------------------------------------------------

std::string json_quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      out += b;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

namespace {

std::string json_number(double v) { return format_number(v, kExactDigits, Notation::kGeneral, "null"); }

}  // namespace

JsonValue::JsonValue(Kind kind) : kind_(kind) {}

JsonValue JsonValue::number(double v) {
  JsonValue j(Kind::kNumber);
  j.numbers_ = {v};
  return j;
}

JsonValue JsonValue::numbers(std::vector<double> v) {
  JsonValue j(Kind::kNumbers);
  j.numbers_ = std::move(v);
  return j;
}

JsonValue JsonValue::text(std::string s) { return with_text(Kind::kText, std::move(s)); }

JsonValue JsonValue::rendered(std::string json) { return with_text(Kind::kRendered, std::move(json)); }

JsonValue JsonValue::with_text(Kind kind, std::string s) {
  JsonValue j(kind);
  j.text_ = std::move(s);
  return j;
}

JsonValue JsonValue::null() { return JsonValue(Kind::kNull); }

JsonValue JsonValue::array(std::vector<JsonValue> values, bool expanded) {
  JsonValue j(Kind::kArray);
  j.values_ = std::move(values);
  j.expanded_ = expanded;
  return j;
}

JsonValue JsonValue::object(JsonObject object) {
  JsonValue j(Kind::kObject);
  j.object_ = std::make_shared<const JsonObject>(std::move(object));
  return j;
}

std::string JsonValue::render(const std::string& indent) const {
  switch (kind_) {
    case Kind::kNumber: return json_number(numbers_.at(0));
    case Kind::kNumbers: {
      std::string out = "[";
      for (std::size_t i = 0; i < numbers_.size(); ++i) out += (i ? ", " : "") + json_number(numbers_[i]);
      return out + "]";
    }
    case Kind::kText: return json_quoted(text_);
    case Kind::kNull: break;
    case Kind::kArray: {
      if (!expanded_ || values_.empty()) {
        std::string out = "[";
        for (std::size_t i = 0; i < values_.size(); ++i) out += (i ? ", " : "") + values_[i].render(indent);
        return out + "]";
      }
      const std::string inner = indent + "  ";
      std::string out = "[\n";
      for (std::size_t i = 0; i < values_.size(); ++i)
        out += inner + values_[i].render(inner) + (i + 1 < values_.size() ? ",\n" : "\n");
      return out + indent + "]";
    }
    case Kind::kObject: return object_->render(indent);
    case Kind::kRendered: return text_;
  }
  return "null";
}

/// A member of a JSON object: a value, or an object of its own members in order of first use.
struct JsonObject::Node {
  std::string key;
  std::optional<JsonValue> value;
  std::vector<Node> members;
  bool expanded = false;

  Node& member(const std::string& k) {
    for (auto& m : members)
      if (m.key == k) return m;
    members.push_back(Node{k, std::nullopt, {}, false});
    return members.back();
  }
  Node& at(const std::vector<std::string>& path, const std::string& what) {
    Node* node = this;
    std::string where;
    for (const auto& k : path) {
      where += (where.empty() ? "" : ".") + k;
      RIDESENSE_DEMAND(!node->value, what + ": JSON key path " + where + " is inside a value");
      node = &node->member(k);
    }
    return *node;
  }
  std::string render(const std::string& indent) const {
    if (value) return value->render(indent);
    if (!expanded) {
      std::string out = "{";
      for (std::size_t i = 0; i < members.size(); ++i)
        out += (i ? ", " : "") + json_quoted(members[i].key) + ": " + members[i].render(indent);
      return out + "}";
    }
    const std::string inner = indent + "  ";
    std::string out = "{\n";
    for (std::size_t i = 0; i < members.size(); ++i)
      out += inner + json_quoted(members[i].key) + ": " + members[i].render(inner) +
             (i + 1 < members.size() ? ",\n" : "\n");
    return out + indent + "}";
  }
};

JsonObject::JsonObject() : root_(std::make_shared<Node>()) {}

void JsonObject::set(const std::vector<std::string>& path, JsonValue value, const std::string& what) {
  RIDESENSE_DEMAND(!path.empty(), what + ": a JSON value without a key path");
  if (root_.use_count() > 1) root_ = std::make_shared<Node>(*root_);  // copies do not share changes
  Node& node = root_->at(path, what);
  if (node.value || !node.members.empty()) {
    std::string where;
    for (const auto& k : path) where += (where.empty() ? "" : ".") + k;
    RIDESENSE_DEMAND(false, what + ": JSON key path " + where + " is given twice");
  }
  node.value = std::move(value);
}

void JsonObject::expand(const std::vector<std::string>& path) {
  if (root_.use_count() > 1) root_ = std::make_shared<Node>(*root_);
  root_->at(path, "JSON").expanded = true;
}

bool JsonObject::empty() const { return root_->members.empty(); }

std::string JsonObject::render(const std::string& indent) const { return root_->render(indent); }

namespace {

std::string markdown_text(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string csv_text(const std::string& text) {
  if (text.find_first_of(",\"\r\n") == std::string::npos) return text;
  std::string out = "\"";
  for (char c : text) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

}  // namespace

// ---- Table --------------------------------------------------------------------------------

Table::Table(std::string key, std::string title, std::vector<Column> columns, JsonLayout layout)
    : key_(std::move(key)), title_(std::move(title)), columns_(std::move(columns)), layout_(layout) {}

void Table::add_row(std::vector<Cell> cells, std::vector<JsonLeaf> json) {
  RIDESENSE_DEMAND(cells.size() == columns_.size(), key_ + ": a row of " + std::to_string(cells.size()) +
                                                        " cells, the table has " + std::to_string(columns_.size()) +
                                                        " columns");
  JsonObject check;  // the row's own leaves must form an object
  for (const auto& leaf : json) check.set(leaf.path, leaf.value, key_);
  if (layout_ == JsonLayout::kTree) {
    JsonObject all;  // and so must all rows' leaves together
    for (const auto& row : rows_)
      for (const auto& leaf : row.json) all.set(leaf.path, leaf.value, key_);
    for (const auto& leaf : json) all.set(leaf.path, leaf.value, key_);
  }
  rows_.push_back(Row{std::move(cells), std::move(json)});
}

std::string Table::markdown() const {
  std::string header = "|", rule = "|";
  for (const auto& c : columns_) {
    if (c.markdown.empty()) continue;
    header += " " + markdown_text(c.markdown) + " |";
    rule += "---|";
  }
  std::string out = header + "\n" + rule + "\n";
  for (const auto& row : rows_) {
    out += "|";
    for (std::size_t i = 0; i < columns_.size(); ++i)
      if (!columns_[i].markdown.empty()) out += " " + markdown_text(row.cells[i].markdown()) + " |";
    out += "\n";
  }
  return out;
}

std::string Table::csv(int digits) const {
  std::string out;
  bool first = true;
  for (const auto& c : columns_) {
    if (c.csv.empty()) continue;
    out += (first ? "" : ",") + csv_text(c.csv);
    first = false;
  }
  out += "\n";
  for (const auto& row : rows_) {
    first = true;
    for (std::size_t i = 0; i < columns_.size(); ++i) {
      if (columns_[i].csv.empty()) continue;
      out += (first ? "" : ",") + csv_text(row.cells[i].csv(digits));
      first = false;
    }
    out += "\n";
  }
  return out;
}

std::string Table::json() const {
  if (layout_ == JsonLayout::kRecords) {
    std::string out = "[";
    for (std::size_t r = 0; r < rows_.size(); ++r) {
      JsonObject object;
      for (const auto& leaf : rows_[r].json) object.set(leaf.path, leaf.value, key_);
      out += (r ? ", " : "") + object.render();
    }
    return out + "]";
  }
  JsonObject object;
  for (const auto& row : rows_)
    for (const auto& leaf : row.json) object.set(leaf.path, leaf.value, key_);
  return object.render();
}

// ---- ours beside the paper ----------------------------------------------------------------

std::array<Cell, 7> comparison_cells(const Aggregate& ours, const std::optional<std::array<double, 3>>& paper) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double ratio = paper && (*paper)[0] != 0 ? ours.mean / (*paper)[0] : nan;
  return {Cell::number(ours.mean),
          Cell::number(ours.std),
          Cell::number(ours.max),
          Cell::number(paper ? (*paper)[0] : nan),
          Cell::number(paper ? (*paper)[1] : nan),
          Cell::number(paper ? (*paper)[2] : nan),
          Cell::number(ratio)};
}

std::array<Column, 7> comparison_columns() {
  return {Column{"ours mean", "mean"},         Column{"ours std", "std"},
          Column{"ours max", "max"},           Column{"paper mean", "paper_mean"},
          Column{"paper std", "paper_std"},    Column{"paper max", "paper_max"},
          Column{"ratio of means", ""}};
}

}  // namespace ridesense::evaluation
