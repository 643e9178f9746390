// Crash-safe HDF5 writing and checked reading (SPEC sections 5 and 11), over the HDF5 C API.
//
// Guarantees (details and reasons in docs/hdf5.md):
// - A final path is never opened for writing. Hdf5Writer writes a temporary file beside it,
//   "<stem>.<pid>.<n><ext>.tmp" for "<stem><ext>" (run.h5 -> run.4242.7.h5.tmp: unique per
//   process and writer, created with O_EXCL), and commit() writes the root attribute
//   status = "complete" last, flushes, closes, syncs the file to disk and renames it over the
//   final path (atomic on POSIX). A writer destroyed without commit() deletes its temporary
//   file: the final path is then exactly as it was before. Two processes writing the same file
//   each write their own temporary file; the last rename wins, and the final path only ever
//   names a complete file. (A process killed outright leaves a stale temporary file; the next
//   writer of that final path removes it, see remove_stale_temp_files(); readers never look at
//   *.tmp files.)
// - Tables are 2-D float64 datasets [rows = samples, cols = signals], time-major, stored
//   row-major, so numpy/h5py read them as [N, k] exactly as written, with string-array
//   attributes "columns" and "units" (and "unit" when all units are equal).
// - Strings (attributes and texts) are variable-length, marked UTF-8; bytes are stored as given.
// - Every HDF5 return value is checked; failures throw Hdf5Error, a one-line message
//   "<file>: <object path>: <problem>" that includes the innermost HDF5 error description.
//   HDF5's own printing of its error stack is switched off (per thread, as HDF5 requires in
//   thread-safe builds) for every thread that calls into this layer.
//
// Thread safety: every call into HDF5 made by this layer holds one process-wide mutex
// (hdf5_mutex()). The library may or may not be built thread-safe (Debian 12's serial libhdf5
// 1.10.8 is; a self-built or conda one often is not); hdf5_library_is_threadsafe() tells. The lock
// is taken in both cases: a thread-safe HDF5 serialises all API calls behind its own global lock
// anyway, so the extra mutex costs no parallelism, and behaviour does not depend on the build.
// Consequence: several simulations in threads may each write their own file concurrently
// (their HDF5 work is interleaved, not parallel). Code outside this layer that calls HDF5
// directly must hold hdf5_mutex() too. The const member functions of one Hdf5Reader may be
// called from several threads; an Hdf5Writer belongs to one thread at a time.
//
// Object paths are absolute HDF5 paths: "/" (root), "/truth", "/truth/z".
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <type_traits>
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

/// How Hdf5Writer stores tables. Defaults measured in docs/hdf5.md.
struct Hdf5WriteOptions {
  /// zlib deflate level of table datasets, 0 = no compression, 1..9. Applied only where the
  /// library has the deflate filter (Debian's has). Off by default: on simulation signals level 1
  /// saves only 15-25 % of the size and makes writing about 20x slower (docs/hdf5.md).
  int deflate_level = 0;
  /// Byte-shuffle filter before deflate (only with deflate_level > 0; saves another 10 %).
  bool shuffle = true;
  /// Fletcher-32 checksum of every chunk of a table: a damaged chunk makes reading fail instead of
  /// returning wrong numbers (h5py and all HDF5 tools verify it transparently).
  bool checksum = true;
  /// Target size of one chunk of a table [bytes]; a chunk holds whole rows.
  std::size_t chunk_bytes = 256 * 1024;
  /// fsync the file (and its folder after the rename) in commit(), so that a committed file
  /// survives a power loss, not only a crash of the process.
  bool sync_to_disk = true;

  /// Throws std::invalid_argument naming the bad option.
  void validate() const;
};

/// Writes one HDF5 file crash-safely (see the file comment). Typical use:
///   Hdf5Writer out("data/reference/bump_v5.0_h0.05_l1.00_both.h5");
///   out.set_format("ridesense-reference", 1);
///   out.write_table("/truth/z", table);
///   out.commit();   // only now does the final file appear (or get replaced)
class Hdf5Writer {
 public:
  /// Creates any missing parent folders, removes stale temporary files of final_path (see
  /// remove_stale_temp_files()) and creates this writer's own temporary file
  /// "<stem>.<pid>.<n><ext>.tmp" beside final_path (never touching final_path). Throws
  /// Hdf5Error if the folder cannot be created or written, if final_path is a folder, or if
  /// another Hdf5Writer of this process is already writing final_path.
  explicit Hdf5Writer(std::string final_path, Hdf5WriteOptions options = {});
  /// Not committed: closes and deletes the temporary file (never throws).
  ~Hdf5Writer();
  Hdf5Writer(Hdf5Writer&& other) noexcept;
  Hdf5Writer& operator=(Hdf5Writer&& other) noexcept;  ///< abandons this writer's own file first
  Hdf5Writer(const Hdf5Writer&) = delete;
  Hdf5Writer& operator=(const Hdf5Writer&) = delete;

  /// Root attributes format (string) and format_version (int64), checked by
  /// Hdf5Reader::require_format. Required before commit().
  void set_format(const std::string& format, std::int64_t version);

  /// Attribute `name` on the existing object (group or dataset) at object_path, replacing an
  /// attribute of the same name. Strings: scalar variable-length UTF-8 (no '\0' inside).
  /// Root attribute "status" is reserved for commit().
  void set_attribute(const std::string& object_path, const std::string& name,
                     const std::string& value);
  void set_attribute(const std::string& object_path, const std::string& name, const char* value);
  void set_attribute(const std::string& object_path, const std::string& name, double value);
  void set_attribute(const std::string& object_path, const std::string& name, std::int64_t value);
  void set_attribute(const std::string& object_path, const std::string& name, std::uint64_t value);
  /// 1-D array of variable-length UTF-8 strings (may be empty).
  void set_attribute(const std::string& object_path, const std::string& name,
                     const std::vector<std::string>& values);
  /// Any other integer type (int, unsigned, std::size_t, long long, ...) goes to the int64 or
  /// uint64 overload by signedness, so that set_attribute(p, n, 1) is not ambiguous.
  template <typename Integer, typename = std::enable_if_t<std::is_integral_v<Integer>>>
  void set_attribute(const std::string& object_path, const std::string& name, Integer value) {
    static_assert(!std::is_same_v<Integer, bool>, "store a flag as a string or an integer");
    if constexpr (std::is_signed_v<Integer>) {
      set_attribute(object_path, name, static_cast<std::int64_t>(value));
    } else {
      set_attribute(object_path, name, static_cast<std::uint64_t>(value));
    }
  }

  /// Group at `path`, with missing intermediate groups. An existing group is fine; an existing
  /// dataset there is an error.
  void create_group(const std::string& path);

  /// Dataset `path` (new; intermediate groups created) of shape [rows, cols], float64, from
  /// `row_major` (rows * cols values, row r at row_major + r * cols; may be null if that is 0).
  /// Attributes: "columns" (string array, size cols, unique non-empty names), "units" (string
  /// array, size cols) and, when all units are equal, "unit" (string). cols >= 1; rows may be 0.
  /// Chunked (whole rows) with shuffle + deflate as set in the options.
  void write_table(const std::string& path, std::size_t rows, std::size_t cols,
                   const double* row_major, const std::vector<std::string>& columns,
                   const std::vector<std::string>& units);
  /// Same from a Table (its data size must be rows * cols).
  void write_table(const std::string& path, const Table& table);

  /// Scalar variable-length UTF-8 string dataset `path` (e.g. the YAML text of a config).
  void write_text(const std::string& path, const std::string& text);

  /// Checks that set_format() was called, writes root attribute status = "complete" last,
  /// flushes, closes, syncs (options.sync_to_disk) and renames the temporary file over
  /// final_path. Refuses (Hdf5Error, final_path untouched) if the temporary file was removed or
  /// replaced by someone else meanwhile. After it (or after it threw) the writer accepts no more
  /// calls.
  void commit();

  bool committed() const noexcept;
  const std::string& final_path() const noexcept;
  const std::string& temp_path() const noexcept;

 private:
  struct State;
  State& open_state(const char* operation) const;
  std::unique_ptr<State> state_;
};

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

/// Removes the temporary files of `final_path` that no live writer owns: names
/// "<stem>.<pid>.<n><ext>.tmp" beside it whose process no longer exists (or is this process but
/// has no live Hdf5Writer for it), and the older shared name "<final_path>.tmp"; a file that
/// some process holds a lock on (HDF5 locks the files it writes) is kept. Hdf5Writer calls this
/// before it writes final_path; call it for a file that is skipped (up to date) to tidy the
/// leftovers of a killed run. Returns how many files were removed; never throws. Assumes the
/// writers of a folder run on this machine, in this pid namespace (docs/hdf5.md).
std::size_t remove_stale_temp_files(const std::string& final_path);

/// True if the linked HDF5 library was built thread-safe (H5is_library_threadsafe).
bool hdf5_library_is_threadsafe();

/// The mutex this layer holds around every HDF5 call; hold it to call HDF5 directly.
std::mutex& hdf5_mutex();

}  // namespace ridesense::io
