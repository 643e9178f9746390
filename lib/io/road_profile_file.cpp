#include "io/road_profile_file.h"
#include "io/detail_text.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "fileio/config_error.h"
#include "fileio/text_file.h"
#include "io/config_loader.h"

namespace ridesense::io {
namespace {

using detail::trim;

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

struct Column {
  const char* name;
  int index = -1;
  double scale = 1.0;  // to m
};

/// "left [mm]" -> name "left", unit "mm"; false if there is no "[unit]".
bool split_header(const std::string& cell, std::string* name, std::string* unit) {
  const auto open = cell.find('['), close = cell.rfind(']');
  if (open == std::string::npos || close == std::string::npos || close < open) {
    *name = trim(cell);
    unit->clear();
    return false;
  }
  *name = trim(cell.substr(0, open));
  *unit = trim(cell.substr(open + 1, close - open - 1));
  return true;
}

}  // namespace

RoadProfileData parse_road_profile_csv(const std::string& text, const std::string& file) {
  RoadProfileData data;
  data.path = file;
  std::istringstream in(text);
  std::string line;
  int line_number = 0;
  Column columns[3] = {{"distance"}, {"left"}, {"right"}};
  bool have_header = false;
  std::size_t width = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::vector<std::string> cells = split(t);
    if (!have_header) {
      for (std::size_t c = 0; c < cells.size(); ++c) {
        std::string name, unit;
        const bool has_unit = split_header(cells[c], &name, &unit);
        for (Column& col : columns) {
          if (name != col.name) continue;
          if (col.index >= 0) {
            throw ConfigError(file, line_number, col.name, "column given twice", cells[c],
                              "one column of each name");
          }
          const bool is_distance = std::string(col.name) == "distance";
          if (!has_unit) {
            throw ConfigError(file, line_number, col.name, "column without a unit", cells[c],
                              std::string(col.name) + (is_distance ? " [m|mm|km]" : " [m|mm]"));
          }
          if (unit == "m") col.scale = 1.0;
          else if (unit == "mm") col.scale = 1e-3;
          else if (unit == "km" && is_distance) col.scale = 1e3;
          else {
            throw ConfigError(file, line_number, col.name, "unknown unit", "[" + unit + "]",
                              is_distance ? "m, mm or km" : "m or mm");
          }
          col.index = static_cast<int>(c);
        }
      }
      for (const Column& col : columns) {
        if (col.index < 0) {
          throw ConfigError(file, line_number, col.name, "the header has no such column", t,
                            "a header line 'distance [m],left [m],right [m]' (units m, mm; km "
                            "for distance)");
        }
      }
      width = cells.size();
      have_header = true;
      continue;
    }
    if (cells.size() != width) {
      throw ConfigError(file, line_number, "row", "wrong number of columns",
                        std::to_string(cells.size()) + " in '" + t + "'",
                        std::to_string(width) + " as in the header");
    }
    double values[3];
    for (int k = 0; k < 3; ++k) {
      const std::string& cell = cells[columns[k].index];
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || end == nullptr || *end != '\0') {
        throw ConfigError(file, line_number, columns[k].name, "not a number", "'" + cell + "'",
                          "a decimal number");
      }
      if (!std::isfinite(v)) {
        throw ConfigError(file, line_number, columns[k].name, "not finite", cell,
                          "a finite number");
      }
      values[k] = v * columns[k].scale;
    }
    if (!data.distance.empty() && !(values[0] > data.distance.back())) {
      throw ConfigError(file, line_number, "distance", "the distance does not increase",
                        cells[columns[0].index] + " after " + yaml_number(data.distance.back()) + " m",
                        "strictly increasing distances");
    }
    data.distance.push_back(values[0]);
    data.left.push_back(values[1]);
    data.right.push_back(values[2]);
  }
  if (!have_header) {
    throw ConfigError(file, line_number, kDocumentKeyPath, "no header line", "an empty file",
                      "a header line 'distance [m],left [m],right [m]' and at least 4 rows");
  }
  if (data.distance.size() < 4) {
    throw ConfigError(file, line_number, "rows", "too few rows",
                      std::to_string(data.distance.size()), "at least 4 rows of samples");
  }
  return data;
}

RoadProfileData read_road_profile_csv(const std::string& path) {
  return parse_road_profile_csv(read_config_file(path, "CSV file"), path);
}

}  // namespace ridesense::io
