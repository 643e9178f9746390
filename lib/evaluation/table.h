// The tables of the report (paper Tables 6, 8-16, the tuning sensitivity, the consistency table
// and any added later) as data, and their three renderings: Markdown (report.md, the commands'
// stdout), CSV (tables/*.csv) and JSON (report.json, keyed like paper/tables.yaml).
//
// A table is computed once, by one builder (pipeline/tables.h), into a Table: columns, rows of
// typed cells (a number, a text, or nothing), and the JSON leaves of each row. The renderers
// decide how each kind of cell is written, with the one number formatter format_number():
//   Markdown  numbers with kShownDigits significant digits (the paper's precision), nothing "-"
//   CSV       numbers with kExactDigits (a double read back bit for bit), nothing ""
//   JSON      numbers with kExactDigits, nothing null
// so the same number can never be printed two ways by two copies of the same code.
#pragma once

#include <array>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "evaluation/metrics.h"

namespace ridesense::evaluation {

/// Significant digits of the Markdown tables: the paper prints three.
inline constexpr int kShownDigits = 3;
/// Significant digits of CSV and JSON: %.17g round-trips every finite double.
inline constexpr int kExactDigits = 17;

enum class Notation {
  kGeneral,   ///< printf %g: fixed or exponent form, whichever is shorter ("0.000508", "1.2e-05")
  kExponent,  ///< printf %e: always the exponent form ("1.2e-05" with 1 digit after the point)
  kFixed,     ///< printf %f: fixed digits after the point ("275.0", "96")
};

/// The one number formatter; every number the report, the commands and their files print goes
/// through here.
///   kGeneral   `value` rounded to `digits` significant digits (1-17; 0 counts as 1), trailing
///              zeros dropped, fixed or exponent form as printf's %.<digits>g: "0.000508",
///              "1.23e+04", "-0.5", "72", "1e+03" (999.6 to 3 digits)
///   kExponent  `digits` digits after the point, as %.<digits>e: "1.0e-06"
///   kFixed     `digits` digits after the point, as %.<digits>f: "275.0", "96" (ties to even)
/// A non-finite value gives `non_finite` if given (each renderer's word for a missing value:
/// "-", "", "null"), else printf's "nan", "inf", "-inf". Requires digits in [0, 17]
/// (InternalError otherwise).
std::string format_number(double value, int digits, Notation notation = Notation::kGeneral,
                          const char* non_finite = nullptr);

/// One cell: a number, a text, or nothing. A number may carry its own Markdown text (e.g. a
/// fraction shown as "23/24 (96 %)"); a text may be written differently in CSV (a label in
/// Markdown, its key in CSV: "Pitch angle [rad]" / "pitch").
class Cell {
 public:
  /// A number; a non-finite one is nothing.
  static Cell number(double value);
  static Cell count(std::size_t n) { return number(static_cast<double>(n)); }
  static Cell text(std::string both);
  static Cell text(std::string markdown, std::string csv);
  static Cell nothing();
  /// This cell, shown as `markdown` in Markdown (CSV and JSON keep the number).
  Cell shown_as(std::string markdown) const;

  bool is_number() const { return kind_ == Kind::kNumber; }
  bool is_nothing() const { return kind_ == Kind::kNothing; }
  double value() const { return value_; }  ///< NaN unless is_number()
  std::string markdown() const;            ///< with kShownDigits, "-" for nothing
  std::string csv(int digits = kExactDigits) const;  ///< "" for nothing

 private:
  enum class Kind { kNumber, kText, kNothing };
  Kind kind_ = Kind::kNothing;
  double value_ = 0;
  std::string markdown_, csv_;  // texts (markdown_ also a number's own Markdown text)
};

class JsonObject;

/// A value of report.json: a number, a list of numbers, a text, null, a list of values, an
/// object, or a value rendered before (a table's json()). Non-finite numbers are null.
class JsonValue {
 public:
  static JsonValue number(double v);
  static JsonValue count(std::size_t n) { return number(static_cast<double>(n)); }
  static JsonValue numbers(std::vector<double> v);
  /// [mean, std, max]
  static JsonValue statistics(const Aggregate& a) { return numbers({a.mean, a.std, a.max}); }
  static JsonValue text(std::string s);
  static JsonValue null();
  /// A list; `expanded`: one element per line.
  static JsonValue array(std::vector<JsonValue> values, bool expanded = false);
  static JsonValue object(JsonObject object);
  /// JSON text made by this file's renderers (Table::json(), JsonValue::render()), kept as it is.
  static JsonValue rendered(std::string json);
  /// `indent`: that of the line the value starts on (for expanded objects and lists inside).
  std::string render(const std::string& indent = "") const;

 private:
  enum class Kind { kNumber, kNumbers, kText, kNull, kArray, kObject, kRendered };
  explicit JsonValue(Kind kind);
  static JsonValue with_text(Kind kind, std::string s);
  Kind kind_ = Kind::kNull;
  bool expanded_ = false;
  std::vector<double> numbers_;
  std::string text_;
  std::vector<JsonValue> values_;
  std::shared_ptr<const JsonObject> object_;
};

/// A JSON object built by key paths: members in order of first use, on one line unless expanded
/// (one member per line, indented by two spaces a level). The one JSON emitter of the report,
/// the tables and the commands' .json files.
class JsonObject {
 public:
  JsonObject();
  /// The value at `path`, creating the objects on the way. Requires a non-empty path, given
  /// once and not inside a value (InternalError naming `what` and the path otherwise: the paths
  /// are the code's, the table builders').
  void set(const std::vector<std::string>& path, JsonValue value, const std::string& what = "JSON");
  /// Renders the object at `path` ({}: this one, which need not have members yet) with one member
  /// per line.
  void expand(const std::vector<std::string>& path = {});
  bool empty() const;
  std::string render(const std::string& indent = "") const;

  struct Node;  // defined in table.cpp

 private:
  std::shared_ptr<Node> root_;
};

/// A value at a key path of the table's JSON object, e.g. {"estimator1", "pitch"} -> [m, s, x].
struct JsonLeaf {
  std::vector<std::string> path;
  JsonValue value;
};

/// A column: its Markdown header and its CSV header. An empty name leaves the column out of that
/// rendering (a ratio shown in Markdown only; a count written to CSV only).
struct Column {
  std::string markdown;
  std::string csv;
};

class Table {
 public:
  /// How the JSON of the table is laid out.
  enum class JsonLayout {
    kTree,     ///< one object: the leaves of every row merged by key path, in order of first use
    kRecords,  ///< an array of one object per row, each of that row's leaves
  };

  /// `key`: the table's key in report.json (paper/tables.yaml), `title` its heading.
  Table(std::string key, std::string title, std::vector<Column> columns, JsonLayout layout = JsonLayout::kTree);

  /// Appends a row: one cell per column, and its JSON leaves. Requires the counts to match and no
  /// leaf's path to be a prefix of another leaf's or equal to one (a value cannot also be an
  /// object), nor empty: InternalError naming the table otherwise (a table builder's bug).
  void add_row(std::vector<Cell> cells, std::vector<JsonLeaf> json = {});

  const std::string& key() const { return key_; }
  const std::string& title() const { return title_; }
  const std::vector<Column>& columns() const { return columns_; }
  std::size_t rows() const { return rows_.size(); }
  const Cell& cell(std::size_t row, std::size_t column) const { return rows_.at(row).cells.at(column); }

  /// "| h1 | h2 |\n|---|---|\n| a | b |\n": the columns with a Markdown header; '|' in a text is
  /// escaped.
  std::string markdown() const;
  /// "h1,h2\na,b\n": the columns with a CSV header; numbers with `digits` significant digits; a
  /// text holding ',', '"' or a line break is quoted (RFC 4180).
  std::string csv(int digits = kExactDigits) const;
  /// The table's JSON value on one line ({"a": {"b": [1, 2]}} or [{"a": 1}, ...]); "{}" / "[]"
  /// for no leaves.
  std::string json() const;

 private:
  struct Row {
    std::vector<Cell> cells;
    std::vector<JsonLeaf> json;
  };
  std::string key_, title_;
  std::vector<Column> columns_;
  JsonLayout layout_;
  std::vector<Row> rows_;
};

/// A JSON string literal of `s` ('"', '\\' and control characters escaped).
std::string json_quoted(const std::string& s);

/// The six cells of ours beside the paper's plus their ratio: ours mean, std, max; the paper's
/// mean, std, max (nothing when the paper lacks them); ours mean / the paper's (nothing when the
/// paper lacks it or gives 0).
std::array<Cell, 7> comparison_cells(const Aggregate& ours, const std::optional<std::array<double, 3>>& paper);
/// The seven columns of comparison_cells: "ours mean" ... "ratio of means" in Markdown,
/// mean,std,max,paper_mean,paper_std,paper_max in CSV (the ratio is Markdown only).
std::array<Column, 7> comparison_columns();

}  // namespace ridesense::evaluation
