// Hdf5Reader: one HDF5 file opened read-only and read with checks (format, completeness,
// types, shapes, finite values; sizes read from the file are bounded before anything is
// allocated). Guarantees and thread safety: fileio/hdf5_file.h and docs/hdf5.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "fileio/hdf5_types.h"

namespace ridesense::io {

/// Opens an HDF5 file read-only and reads it with checks: every problem (missing object, wrong
/// type or shape, incomplete file) is an Hdf5Error naming the file, the object, what was expected
/// and what was found.
class Hdf5Reader {
 public:
  /// Throws Hdf5Error for a missing file, a folder, a file that is not HDF5 and a truncated or
  /// corrupt file (as far as HDF5 detects it when opening; later reads check again).
  explicit Hdf5Reader(const std::string& path);
  ~Hdf5Reader();
  Hdf5Reader(Hdf5Reader&& other) noexcept;
  Hdf5Reader& operator=(Hdf5Reader&& other) noexcept;
  Hdf5Reader(const Hdf5Reader&) = delete;
  Hdf5Reader& operator=(const Hdf5Reader&) = delete;

  const std::string& path() const noexcept;

  /// Checks the root attributes format == expected_format, format_version == expected_version
  /// and status == "complete", in this order; the error names the attribute, the expected and
  /// the found value (or that it is missing).
  void require_format(const std::string& expected_format, std::int64_t expected_version) const;

  /// True if an object (group or dataset) exists at object_path ("/" always exists).
  bool has(const std::string& object_path) const;
  /// True if the object at object_path exists and has attribute `name`.
  bool has_attribute(const std::string& object_path, const std::string& name) const;

  /// Scalar attributes; errors if the object or attribute is missing, of another type, or not a
  /// single value. string: any HDF5 string (variable or fixed length). double: float class.
  /// int / uint: integer class whose value fits the result type.
  std::string string_attribute(const std::string& object_path, const std::string& name) const;
  double double_attribute(const std::string& object_path, const std::string& name) const;
  std::int64_t int_attribute(const std::string& object_path, const std::string& name) const;
  std::uint64_t uint_attribute(const std::string& object_path, const std::string& name) const;
  /// 1-D (or scalar, giving one element) string attribute.
  std::vector<std::string> string_array_attribute(const std::string& object_path,
                                                  const std::string& name) const;

  /// Table at `path`: checks a 2-D float64 dataset, "columns" of size cols and "units" of size
  /// cols (a file with only "unit" gets it for every column).
  Table read_table(const std::string& path) const;
  /// Like read_table(path) and also checks the shape: cols == expected_cols and, if
  /// expected_rows != 0, rows == expected_rows (0 = any), and, if expected_columns is not empty,
  /// the column names, and that every value is finite. The error names the dataset, the
  /// expected and the found shape or names, or the first non-finite sample [row, col] and column.
  Table read_table(const std::string& path, std::size_t expected_cols, std::size_t expected_rows,
                   const std::vector<std::string>& expected_columns = {}) const;

  /// Scalar string dataset `path` (as written by Hdf5Writer::write_text).
  std::string read_text(const std::string& path) const;

 private:
  struct State;
  const State& open_state() const;
  std::unique_ptr<State> state_;
};

}  // namespace ridesense::io
