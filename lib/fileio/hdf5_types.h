// The values the HDF5 writer and reader share (fileio/hdf5_file.h has the guarantees): the
// error every call reports, the 2-D table they exchange, and the root attribute names of the
// completeness protocol (format, format_version, status written last).
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace ridesense::io {

/// Root attribute names written or checked by this layer.
inline constexpr const char* kFormatAttribute = "format";                 ///< string
inline constexpr const char* kFormatVersionAttribute = "format_version";  ///< int64
inline constexpr const char* kStatusAttribute = "status";  ///< string, written by commit()
inline constexpr const char* kStatusComplete = "complete";

/// Any failure of this layer: what() is one line "<file>: <object path>: <problem>"
/// ("<file>: <problem>" for file-level problems, where object() is empty).
class Hdf5Error : public std::runtime_error {
 public:
  Hdf5Error(std::string file, std::string object, std::string problem);
  const std::string& file() const noexcept { return file_; }
  const std::string& object() const noexcept { return object_; }
  const std::string& problem() const noexcept { return problem_; }

 private:
  std::string file_;
  std::string object_;
  std::string problem_;
};

/// A 2-D double table, time-major: rows = samples, cols = signals. data is row-major,
/// data[r * cols + c] (the layout numpy reads as [rows, cols]). Column names and per-column units
/// (SI unit strings, e.g. "m", "rad/s", "1" for dimensionless) travel with it.
/// Eigen users: copy into Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>
/// (Eigen's default is column-major) and pass .data().
struct Table {
  std::size_t rows = 0;
  std::size_t cols = 0;
  std::vector<double> data;          ///< size rows * cols, row-major
  std::vector<std::string> columns;  ///< size cols
  std::vector<std::string> units;    ///< size cols

  /// Value of sample r, signal c; throws std::out_of_range outside [rows, cols].
  double at(std::size_t r, std::size_t c) const;
  /// Index of the column named `name`; throws std::out_of_range (listing the columns) if absent.
  std::size_t column_index(const std::string& name) const;
  /// A copy of column c (size rows); throws std::out_of_range if c >= cols.
  std::vector<double> column(std::size_t c) const;
};

}  // namespace ridesense::io
