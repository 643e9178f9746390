// Hdf5Writer: one HDF5 file written crash-safely, into a temporary file beside the final path
// that commit() completes (status last), syncs and renames over it; and the cleanup of the
// temporary files of killed writers. Guarantees, file layout and thread safety:
// fileio/hdf5_file.h and docs/hdf5.md.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "fileio/hdf5_types.h"

namespace ridesense::io {

/// How Hdf5Writer stores tables. Defaults measured in docs/hdf5.md ("Compression, chunks and
/// checksums").
struct Hdf5WriteOptions {
  /// zlib deflate level of table datasets, 0 = no compression, 1..9. Applied only where the
  /// library has the deflate filter (Debian's has; h5py reads it without plugins). Level 1 by
  /// default: with shuffle it stores estimate files in 75-80 % and reference files in 60-62 % of
  /// their raw size; higher levels save under 1 % more and write slower (docs/hdf5.md).
  int deflate_level = 1;
  /// Byte-shuffle filter before deflate (only with deflate_level > 0): groups the bytes of equal
  /// significance, so that the exponents and leading mantissa bytes of float64 compress.
  bool shuffle = true;
  /// Fletcher-32 checksum of every chunk of a table: a damaged chunk makes reading fail instead of
  /// returning wrong numbers (h5py and all HDF5 tools verify it transparently).
  bool checksum = true;
  /// Target size of one chunk of a table [bytes] before compression; a chunk holds whole rows
  /// (all columns of consecutive samples).
  std::size_t chunk_bytes = 256 * 1024;
  /// A table of at most this many bytes of values [bytes] is stored contiguous, without filters
  /// or checksum: a chunked dataset costs about 2 KiB of index, more than deflate saves there.
  std::size_t contiguous_max_bytes = 8 * 1024;
  /// Encode the chunks of a table here (shuffle, deflate, Fletcher-32: the bytes of HDF5's own
  /// filters) and store them with H5Dwrite_chunk instead of H5Dwrite's filter pipeline: the same
  /// file byte for byte, with the compression outside the HDF5 lock and on encode_threads
  /// threads (docs/hdf5.md, "Direct chunk writes"). Off: HDF5 filters (the reference path).
  bool direct_chunk_write = true;
  /// Threads that encode the chunks of one table with direct_chunk_write, at most one per chunk;
  /// 0 = one per hardware thread, 1 = the calling thread only.
  unsigned encode_threads = 0;
  /// fsync the file (and its folder after the rename) in commit(), so that a committed file
  /// survives a power loss, not only a crash of the process. A batch of files written with it
  /// off is made durable at once by sync_committed_files() (docs/hdf5.md, "Durability").
  bool sync_to_disk = true;

  /// Throws std::invalid_argument naming the bad option.
  void validate() const;
};

/// Writes one HDF5 file crash-safely (guarantees in fileio/hdf5_file.h). Typical use:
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
  /// Chunked (whole rows, about options.chunk_bytes each) with shuffle + deflate + Fletcher-32 as
  /// set in the options; tables of at most options.contiguous_max_bytes contiguous, unfiltered.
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

/// Removes the temporary files of `final_path` that no live writer owns: names
/// "<stem>.<pid>.<n><ext>.tmp" beside it whose process no longer exists (or is this process but
/// has no live Hdf5Writer for it), and the older shared name "<final_path>.tmp"; a file that
/// some process holds a lock on (HDF5 locks the files it writes) is kept. Hdf5Writer calls this
/// before it writes final_path; call it for a file that is skipped (up to date) to tidy the
/// leftovers of a killed run. Returns how many files were removed; never throws. Assumes the
/// writers of a folder run on this machine, in this pid namespace (docs/hdf5.md).
std::size_t remove_stale_temp_files(const std::string& final_path);

/// Makes committed files durable at once: the files at `final_paths` (committed by writers with
/// options.sync_to_disk = false) and their folders (the renames) reach the disk before this
/// returns. On Linux one syncfs(2) per filesystem they are on; elsewhere an fsync of each file
/// and each distinct folder. Paths that do not exist are skipped (a file that another process
/// replaced meanwhile is that process's to sync). Throws Hdf5Error naming the file or folder if
/// a sync fails (e.g. a write-back error of the disk). Docs: docs/hdf5.md, "Durability".
void sync_committed_files(const std::vector<std::string>& final_paths);

}  // namespace ridesense::io
