// Hdf5Error and Table (fileio/hdf5_types.h).
#include "fileio/hdf5_types.h"

#include <algorithm>
#include <utility>

#include "fileio/hdf5_detail.h"

namespace ridesense::io {

using detail::describe_names;
using detail::quoted;

Hdf5Error::Hdf5Error(std::string file, std::string object, std::string problem)
    : std::runtime_error(file + ": " + (object.empty() ? std::string() : object + ": ") + problem),
      file_(std::move(file)),
      object_(std::move(object)),
      problem_(std::move(problem)) {}

double Table::at(std::size_t r, std::size_t c) const {
  if (r >= rows || c >= cols) {
    throw std::out_of_range("Table::at(" + std::to_string(r) + ", " + std::to_string(c) +
                            ") outside [" + std::to_string(rows) + ", " + std::to_string(cols) +
                            "]");
  }
  if (data.size() != rows * cols) {
    throw std::out_of_range("Table::at: data has " + std::to_string(data.size()) +
                            " values, expected rows * cols = " + std::to_string(rows * cols));
  }
  return data[r * cols + c];
}

std::size_t Table::column_index(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) {
    throw std::out_of_range("Table: no column " + quoted(name) + " (columns " +
                            describe_names(columns) + ")");
  }
  return static_cast<std::size_t>(it - columns.begin());
}

std::vector<double> Table::column(std::size_t c) const {
  if (c >= cols) {
    throw std::out_of_range("Table::column(" + std::to_string(c) + ") outside " +
                            std::to_string(cols) + " columns");
  }
  std::vector<double> values;
  values.reserve(rows);
  for (std::size_t r = 0; r < rows; ++r) values.push_back(at(r, c));
  return values;
}

}  // namespace ridesense::io
