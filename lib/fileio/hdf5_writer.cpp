// Hdf5Writer (fileio/hdf5_writer.h): a temporary file created with O_EXCL beside the final
// path, tables, texts and attributes written with every HDF5 return value checked, and
// commit(): status last, flush, close, fsync, rename (docs/hdf5.md). The conventions of every
// HDF5 call are in fileio/hdf5_detail.h.
#include "fileio/hdf5_writer.h"

#include <fcntl.h>
#include <hdf5.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <mutex>
#include <set>
#include <system_error>
#include <thread>
#include <utility>

#include "fileio/hdf5_chunk_codec.h"
#include "fileio/hdf5_detail.h"
#include "fileio/hdf5_lock.h"
#include "fileio/hdf5_temp_file.h"

namespace ridesense::io {

using namespace detail;  // the HDF5 machinery of this layer (fileio/hdf5_detail.h)
namespace fs = std::filesystem;

namespace {

// Rejects strings HDF5 cannot store as null-terminated variable-length strings.
void check_storable_string(const std::string& s, const std::string& file, const std::string& object,
                           const std::string& label) {
  if (s.find('\0') != std::string::npos) {
    fail(file, object, label + ": contains a '\\0' byte, which an HDF5 string cannot hold");
  }
}

// The rows of one chunk of a chunked table: about chunk_bytes each and split evenly (HDF5 stores
// the last chunk whole even when it is mostly past the end: 5000 rows in 819-row chunks would
// waste 15 % of the file). 0 for a table stored contiguous (or empty: a chunk may not exceed a
// fixed dimension). rows * cols must not overflow (checked by the caller).
std::size_t table_chunk_rows(std::size_t rows, std::size_t cols, const Hdf5WriteOptions& options) {
  // Compared in values so that * sizeof(double) cannot overflow.
  if (rows == 0 || rows * cols <= options.contiguous_max_bytes / sizeof(double)) return 0;
  const std::size_t row_bytes = cols * sizeof(double);
  const std::size_t target_rows = std::max<std::size_t>(1, options.chunk_bytes / row_bytes);
  const std::size_t chunk_count = (rows + target_rows - 1) / target_rows;
  return (rows + chunk_count - 1) / chunk_count;
}

// The chunks of a table of `chunk_rows`-row chunks as HDF5's filter pipeline `filters` would
// store them (the last one padded with zeros, HDF5's fill value, past the end), encoded on up to
// `threads` threads (0: one per hardware thread), at most one per chunk. Empty if a chunk's
// deflate output would overflow HDF5's buffer: then HDF5 writes the table itself.
std::vector<EncodedChunk> encode_table_chunks(const double* row_major, std::size_t rows,
                                              std::size_t cols, std::size_t chunk_rows,
                                              const ChunkFilters& filters, unsigned threads) {
  const std::size_t count = (rows + chunk_rows - 1) / chunk_rows;
  const std::size_t chunk_values = chunk_rows * cols;
  std::vector<EncodedChunk> chunks(count);
  std::atomic<std::size_t> next{0};
  std::atomic<bool> overflow{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    std::vector<double> padded;  // the last chunk only
    for (std::size_t c = next++; c < count && !overflow; c = next++) {
      try {
        const std::size_t first = c * chunk_rows;
        const double* values = row_major + first * cols;
        if (first + chunk_rows > rows) {
          padded.assign(chunk_values, 0.0);
          std::copy(values, values + (rows - first) * cols, padded.begin());
          values = padded.data();
        }
        encode_chunk(reinterpret_cast<const unsigned char*>(values), chunk_values * sizeof(double),
                     sizeof(double), filters, &chunks[c]);
        if (chunks[c].deflate_overflow) overflow = true;
      } catch (...) {
        std::lock_guard<std::mutex> guard(error_mutex);
        if (!error) error = std::current_exception();
        overflow = true;  // stops the others
      }
    }
  };
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t helpers = std::min<std::size_t>(threads, count) - 1;
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < helpers; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if (overflow) chunks.clear();
  return chunks;
}

}  // namespace

void Hdf5WriteOptions::validate() const {
  if (deflate_level < 0 || deflate_level > 9) {
    throw std::invalid_argument(
        "Hdf5WriteOptions::deflate_level = " + std::to_string(deflate_level) + ", expected 0..9");
  }
  if (chunk_bytes < sizeof(double)) {
    throw std::invalid_argument("Hdf5WriteOptions::chunk_bytes = " + std::to_string(chunk_bytes) +
                                ", expected >= 8");
  }
}

struct Hdf5Writer::State {
  std::string final_path;
  std::string temp_path;
  std::string registry_key;       // of final_path, in active_final_paths()
  std::string temp_registry_key;  // of temp_path, in active_temp_paths()
  bool temp_created = false;      // temp_path is our file (created with O_EXCL)
  dev_t temp_device = 0;          // identity of that file, checked before the rename
  ino_t temp_inode = 0;
  Hdf5WriteOptions options;
  Handle file;
  bool committed = false;
  bool finished = false;  // committed, or commit() failed: no more calls
  bool deflate_available = false;

  Where at(const std::string& object) const { return Where{temp_path, object}; }

  // True if temp_path still names the file this writer created.
  bool temp_is_ours() const {
    struct stat st {};
    return ::lstat(temp_path.c_str(), &st) == 0 && st.st_dev == temp_device &&
           st.st_ino == temp_inode;
  }

  // Closes and deletes the temporary file (caller holds the lock). Never throws.
  void abandon() noexcept {
    file.reset();
    // Only our own file: if someone replaced temp_path meanwhile, theirs is left alone.
    if (!committed && temp_created && temp_is_ours()) {
      std::error_code ec;
      fs::remove(temp_path, ec);
    }
    temp_created = false;
    release_names();
  }

  void release_names() noexcept {
    if (!registry_key.empty()) {
      active_final_paths().erase(registry_key);
      registry_key.clear();
    }
    if (!temp_registry_key.empty()) {
      active_temp_paths().erase(temp_registry_key);
      temp_registry_key.clear();
    }
  }

  // Picks "<stem>.<pid>.<n><ext>.tmp" beside final_path and creates it empty with O_EXCL, so
  // that no other writer (of any process, on any machine sharing the folder) can have the same
  // temporary file. Caller holds the lock.
  void create_temp_file() {
    for (int attempt = 0;; ++attempt) {
      const std::string path = next_temp_path(final_path);
      const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
      if (fd < 0) {
        const int error = errno;
        // Taken: a leftover of an earlier process that had our pid, or a writer in another pid
        // namespace. Try the next number.
        if (error == EEXIST && attempt < 1000) continue;
        fail(path, "",
             "cannot create the temporary file: " + std::string(std::strerror(error)));
      }
      struct stat st {};
      const int stat_status = ::fstat(fd, &st);
      const int stat_errno = errno;
      ::close(fd);
      temp_path = path;
      temp_created = true;
      if (stat_status != 0) {
        fail(path, "", "cannot stat the temporary file: " + std::string(std::strerror(stat_errno)));
      }
      temp_device = st.st_dev;
      temp_inode = st.st_ino;
      temp_registry_key = normalized_key(path);
      active_temp_paths().insert(temp_registry_key);
      return;
    }
  }

  // A one-value attribute (not the status attribute), written through write_attribute().
  void write_scalar_attribute(const std::string& object_path, const std::string& name,
                              hid_t file_type, hid_t mem_type, const void* value);

  void write_attribute(const std::string& object_path, const std::string& name, hid_t file_type,
                       hid_t mem_type, hid_t space, const void* buffer) {
    check_object_path(object_path, temp_path, /*allow_root=*/true);
    const Where where = at(object_path);
    if (name.empty()) fail(temp_path, object_path, "attribute name is empty");
    if (!object_exists(file.get(), object_path, where)) {
      fail(temp_path, object_path,
           attribute_problem(name, "cannot be set: no such object (create it first)"));
    }
    Handle object = checked(H5Oopen(file.get(), object_path.c_str(), H5P_DEFAULT), H5Oclose, where,
                            "cannot open the object");
    if (check_tri(H5Aexists(object.get(), name.c_str()), where, "cannot look up an attribute") >
        0) {
      check(H5Adelete(object.get(), name.c_str()), where, "cannot replace an attribute");
    }
    Handle attribute =
        checked(H5Acreate2(object.get(), name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose, where, ("cannot create attribute " + quoted(name)).c_str());
    check(H5Awrite(attribute.get(), mem_type, buffer), where,
          ("cannot write attribute " + quoted(name)).c_str());
  }

  void write_string_attribute(const std::string& object_path, const std::string& name,
                              const std::string& value) {
    check_storable_string(value, temp_path, object_path, attribute_problem(name, "value"));
    const Where where = at(object_path);
    Handle type = make_vlen_utf8_type(where);
    Handle space = make_scalar_space(where);
    const char* pointer = value.c_str();
    write_attribute(object_path, name, type.get(), type.get(), space.get(), &pointer);
  }

  void write_string_array_attribute(const std::string& object_path, const std::string& name,
                                    const std::vector<std::string>& values) {
    for (const std::string& v : values) {
      check_storable_string(v, temp_path, object_path, attribute_problem(name, "element"));
    }
    const Where where = at(object_path);
    Handle type = make_vlen_utf8_type(where);
    Handle space = make_simple_space({static_cast<hsize_t>(values.size())}, where);
    std::vector<const char*> pointers;
    pointers.reserve(values.size());
    for (const std::string& v : values) pointers.push_back(v.c_str());
    // HDF5 refuses a null buffer even for zero elements.
    const char* const no_strings[1] = {""};
    write_attribute(object_path, name, type.get(), type.get(), space.get(),
                    pointers.empty() ? static_cast<const void*>(no_strings) : pointers.data());
  }

  // Link creation list that creates missing intermediate groups.
  Handle intermediate_groups_lcpl(const Where& where) const {
    Handle lcpl = make_plist(H5P_LINK_CREATE, where);
    check(H5Pset_create_intermediate_group(lcpl.get(), 1), where,
          "cannot request intermediate groups");
    check(H5Pset_char_encoding(lcpl.get(), H5T_CSET_UTF8), where, "cannot set UTF-8 link names");
    return lcpl;
  }

  // A new object may be created at `path`: nothing there yet, and no dataset on the way.
  void require_free_path(const std::string& path, const Where& where) const {
    if (object_exists(file.get(), path, where)) fail(temp_path, path, "already exists");
    for (std::string p = parent_of(path); p != "/"; p = parent_of(p)) {
      if (!object_exists(file.get(), p, where)) continue;
      Handle object = checked(H5Oopen(file.get(), p.c_str(), H5P_DEFAULT), H5Oclose, where,
                              "cannot open a parent object");
      if (H5Iget_type(object.get()) != H5I_GROUP) {
        fail(temp_path, path, "parent " + p + " is not a group");
      }
      break;  // the nearest existing ancestor is a group: the rest is fine
    }
  }
};

Hdf5Writer::State& Hdf5Writer::open_state(const char* operation) const {
  if (!state_) throw Hdf5Error("(moved-from Hdf5Writer)", "", std::string(operation) + ": no file");
  if (state_->finished) {
    fail(state_->final_path, "",
         std::string(operation) + ": the writer was already " +
             (state_->committed ? "committed" : "closed by a failed commit()"));
  }
  return *state_;
}

Hdf5Writer::Hdf5Writer(std::string final_path, Hdf5WriteOptions options)
    : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.final_path = std::move(final_path);
  s.options = options;
  if (s.final_path.empty()) fail("\"\"", "", "empty output path");
  try {
    options.validate();
  } catch (const std::invalid_argument& e) {
    fail(s.final_path, "", e.what());
  }
  std::error_code ec;
  if (fs::is_directory(s.final_path, ec)) fail(s.final_path, "", "is a folder, expected a file");
  if (!fs::path(s.final_path).has_filename()) {
    fail(s.final_path, "", "no file name, expected a file path");
  }
  const fs::path parent = fs::path(s.final_path).parent_path();
  if (!parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec) fail(s.final_path, "", "cannot create folder " + parent.string() + ": " + ec.message());
  }

  ApiLock lock;
  const std::string key = normalized_key(s.final_path);
  if (!active_final_paths().insert(key).second) {
    fail(s.final_path, "", "another Hdf5Writer of this process is already writing this file");
  }
  s.registry_key = key;
  try {
    // Leftovers of killed writers of this file go first (never a live writer's file).
    (void)remove_stale_temps_locked(s.final_path);
    s.create_temp_file();
    const Where where = s.at("");
    // Strong close degree: closing the file closes everything in it, so that after a successful
    // H5Fclose the file on disk is whole before it is renamed.
    Handle fapl = make_plist(H5P_FILE_ACCESS, where);
    check(H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_STRONG), where, "cannot set close degree");
    // TRUNC only ever on our own, just created, empty temporary file (SPEC section 11).
    hid_t id = H5Fcreate(s.temp_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get());
    if (id < 0) fail_hdf5(s.temp_path, "", "cannot create the temporary file");
    s.file = Handle(id, H5Fclose);
    const htri_t deflate = H5Zfilter_avail(H5Z_FILTER_DEFLATE);
    unsigned int filter_info = 0;
    s.deflate_available = deflate > 0 &&
                          H5Zget_filter_info(H5Z_FILTER_DEFLATE, &filter_info) >= 0 &&
                          (filter_info & H5Z_FILTER_CONFIG_ENCODE_ENABLED) != 0;
  } catch (...) {
    s.abandon();
    throw;
  }
}

Hdf5Writer::~Hdf5Writer() {
  if (!state_) return;
  ApiLock lock;
  state_->abandon();
}

Hdf5Writer::Hdf5Writer(Hdf5Writer&& other) noexcept = default;

Hdf5Writer& Hdf5Writer::operator=(Hdf5Writer&& other) noexcept {
  if (this != &other) {
    if (state_) {
      ApiLock lock;
      state_->abandon();
    }
    state_ = std::move(other.state_);
  }
  return *this;
}

void Hdf5Writer::set_format(const std::string& format, std::int64_t version) {
  if (format.empty()) fail(open_state("set_format").temp_path, "/", "format name is empty");
  set_attribute("/", kFormatAttribute, format);
  set_attribute("/", kFormatVersionAttribute, version);
}

namespace {
void check_not_status(const std::string& file, const std::string& object_path,
                      const std::string& name) {
  if (object_path == "/" && name == kStatusAttribute) {
    fail(file, object_path,
         attribute_problem(name, "is reserved: commit() writes it when the file is complete"));
  }
}
}  // namespace

void Hdf5Writer::set_attribute(const std::string& object_path, const std::string& name,
                               const std::string& value) {
  ApiLock lock;
  State& s = open_state("set_attribute");
  check_not_status(s.temp_path, object_path, name);
  s.write_string_attribute(object_path, name, value);
}

void Hdf5Writer::set_attribute(const std::string& object_path, const std::string& name,
                               const char* value) {
  if (!value) {
    fail(open_state("set_attribute").temp_path, object_path,
         attribute_problem(name, "is a null string pointer"));
  }
  set_attribute(object_path, name, std::string(value));
}

void Hdf5Writer::State::write_scalar_attribute(const std::string& object_path,
                                               const std::string& name, hid_t file_type,
                                               hid_t mem_type, const void* value) {
  check_not_status(temp_path, object_path, name);
  Handle space = make_scalar_space(at(object_path));
  write_attribute(object_path, name, file_type, mem_type, space.get(), value);
}

void Hdf5Writer::set_attribute(const std::string& object_path, const std::string& name,
                               double value) {
  ApiLock lock;
  open_state("set_attribute")
      .write_scalar_attribute(object_path, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

void Hdf5Writer::set_attribute(const std::string& object_path, const std::string& name,
                               std::int64_t value) {
  ApiLock lock;
  open_state("set_attribute")
      .write_scalar_attribute(object_path, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}

void Hdf5Writer::set_attribute(const std::string& object_path, const std::string& name,
                               std::uint64_t value) {
  ApiLock lock;
  open_state("set_attribute")
      .write_scalar_attribute(object_path, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &value);
}

void Hdf5Writer::set_attribute(const std::string& object_path, const std::string& name,
                               const std::vector<std::string>& values) {
  ApiLock lock;
  State& s = open_state("set_attribute");
  check_not_status(s.temp_path, object_path, name);
  s.write_string_array_attribute(object_path, name, values);
}

void Hdf5Writer::create_group(const std::string& path) {
  ApiLock lock;
  State& s = open_state("create_group");
  check_object_path(path, s.temp_path, /*allow_root=*/true);
  const Where where = s.at(path);
  if (object_exists(s.file.get(), path, where)) {
    Handle object = checked(H5Oopen(s.file.get(), path.c_str(), H5P_DEFAULT), H5Oclose, where,
                            "cannot open the object");
    if (H5Iget_type(object.get()) != H5I_GROUP)
      fail(s.temp_path, path, "exists and is not a group");
    return;
  }
  s.require_free_path(path, where);
  Handle lcpl = s.intermediate_groups_lcpl(where);
  Handle group =
      checked(H5Gcreate2(s.file.get(), path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
              H5Gclose, where, "cannot create the group");
}

void Hdf5Writer::write_table(const std::string& path, std::size_t rows, std::size_t cols,
                             const double* row_major, const std::vector<std::string>& columns,
                             const std::vector<std::string>& units) {
  // The chunks are encoded first, before the HDF5 lock is taken: deflate is most of the cost of
  // writing, it runs on several threads, and other threads' HDF5 calls need not wait for it. A
  // bad table (checked again below, under the lock, with the messages) is not encoded.
  std::vector<EncodedChunk> encoded;
  std::size_t chunk_rows = 0;
  ChunkFilters filters;
  if (state_ && !state_->finished && cols > 0 && rows <= std::numeric_limits<std::size_t>::max() / cols &&
      row_major != nullptr) {
    const State& s = *state_;
    chunk_rows = table_chunk_rows(rows, cols, s.options);
    filters.deflate_level = s.options.deflate_level > 0 && s.deflate_available ? s.options.deflate_level : 0;
    filters.shuffle = filters.deflate_level > 0 && s.options.shuffle;
    filters.fletcher32 = s.options.checksum;
    // The bytes of the values are the file's (H5T_IEEE_F64LE) only on a little-endian IEEE host.
    constexpr bool kFileByteOrder = std::numeric_limits<double>::is_iec559 &&
                                    __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ && sizeof(double) == 8;
    if (kFileByteOrder && chunk_rows > 0 && s.options.direct_chunk_write)
      encoded = encode_table_chunks(row_major, rows, cols, chunk_rows, filters, s.options.encode_threads);
  }
  ApiLock lock;
  State& s = open_state("write_table");
  check_object_path(path, s.temp_path, /*allow_root=*/false);
  const Where where = s.at(path);
  // Input checks first: nothing is created for a bad table.
  if (cols == 0) fail(s.temp_path, path, "a table needs at least one column");
  if (rows > std::numeric_limits<std::size_t>::max() / cols) {
    fail(s.temp_path, path, "rows * cols overflows");
  }
  if (rows * cols > 0 && row_major == nullptr) fail(s.temp_path, path, "null data pointer");
  if (columns.size() != cols) {
    fail(s.temp_path, path,
         std::to_string(columns.size()) + " column names for " + std::to_string(cols) + " columns");
  }
  if (units.size() != cols) {
    fail(s.temp_path, path,
         std::to_string(units.size()) + " units for " + std::to_string(cols) + " columns");
  }
  std::set<std::string> seen;
  for (const std::string& c : columns) {
    if (c.empty()) fail(s.temp_path, path, "empty column name");
    if (!seen.insert(c).second) fail(s.temp_path, path, "duplicate column name " + quoted(c));
    check_storable_string(c, s.temp_path, path, "column name");
  }
  for (const std::string& u : units) check_storable_string(u, s.temp_path, path, "unit");
  s.require_free_path(path, where);

  const std::vector<hsize_t> dims = {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)};
  Handle space = make_simple_space(dims, where);
  Handle dcpl = make_plist(H5P_DATASET_CREATE, where);
  // No modification times in object headers: the same content gives the same bytes.
  check(H5Pset_obj_track_times(dcpl.get(), 0), where, "cannot switch off time tracking");
  if (chunk_rows > 0) {
    // Chunks of whole rows, not columns: with shuffle the row-interleaved signals compress 4 % of
    // the raw size better than per-column chunks (docs/hdf5.md), and every reader reads all
    // times of a table.
    const hsize_t chunk[2] = {static_cast<hsize_t>(chunk_rows), static_cast<hsize_t>(cols)};
    check(H5Pset_chunk(dcpl.get(), 2, chunk), where, "cannot set the chunk shape");
    if (filters.deflate_level > 0) {
      if (filters.shuffle) check(H5Pset_shuffle(dcpl.get()), where, "cannot set shuffle");
      check(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(filters.deflate_level)), where,
            "cannot set deflate");
    }
    // Last in the pipeline: the checksum covers the stored (compressed) bytes.
    if (filters.fletcher32) check(H5Pset_fletcher32(dcpl.get()), where, "cannot set fletcher32");
  }
  Handle lcpl = s.intermediate_groups_lcpl(where);
  Handle dataset = checked(H5Dcreate2(s.file.get(), path.c_str(), H5T_IEEE_F64LE, space.get(),
                                      lcpl.get(), dcpl.get(), H5P_DEFAULT),
                           H5Dclose, where, "cannot create the dataset");
  if (!encoded.empty()) {
    // In chunk order, as H5Dwrite would allocate and index them: the same bytes in the file.
    for (std::size_t c = 0; c < encoded.size(); ++c) {
      const hsize_t offset[2] = {static_cast<hsize_t>(c * chunk_rows), 0};
      check(H5Dwrite_chunk(dataset.get(), H5P_DEFAULT, /*filters=*/0, offset, encoded[c].bytes.size(),
                           encoded[c].bytes.data()),
            where, "cannot write the dataset");
    }
  } else if (rows * cols > 0) {
    check(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, row_major),
          where, "cannot write the dataset");
  }
  encoded.clear();
  dataset.reset();
  s.write_string_array_attribute(path, "columns", columns);
  s.write_string_array_attribute(path, "units", units);
  const bool one_unit = std::all_of(units.begin(), units.end(),
                                    [&](const std::string& u) { return u == units.front(); });
  if (one_unit) s.write_string_attribute(path, "unit", units.front());
}

void Hdf5Writer::write_table(const std::string& path, const Table& table) {
  if (table.data.size() != table.rows * table.cols) {
    fail(open_state("write_table").temp_path, path,
         "table data has " + std::to_string(table.data.size()) +
             " values, expected rows * cols = " + std::to_string(table.rows) + " * " +
             std::to_string(table.cols));
  }
  write_table(path, table.rows, table.cols, table.data.data(), table.columns, table.units);
}

void Hdf5Writer::write_text(const std::string& path, const std::string& text) {
  ApiLock lock;
  State& s = open_state("write_text");
  check_object_path(path, s.temp_path, /*allow_root=*/false);
  const Where where = s.at(path);
  check_storable_string(text, s.temp_path, path, "text");
  s.require_free_path(path, where);
  Handle type = make_vlen_utf8_type(where);
  Handle space = make_scalar_space(where);
  Handle dcpl = make_plist(H5P_DATASET_CREATE, where);
  check(H5Pset_obj_track_times(dcpl.get(), 0), where, "cannot switch off time tracking");
  Handle lcpl = s.intermediate_groups_lcpl(where);
  Handle dataset = checked(H5Dcreate2(s.file.get(), path.c_str(), type.get(), space.get(),
                                      lcpl.get(), dcpl.get(), H5P_DEFAULT),
                           H5Dclose, where, "cannot create the text dataset");
  const char* pointer = text.c_str();
  check(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &pointer), where,
        "cannot write the text");
}

void Hdf5Writer::commit() {
  ApiLock lock;
  State& s = open_state("commit");
  s.finished = true;  // whatever happens below, the writer takes no more calls
  const Where root = s.at("/");
  Handle root_group = checked(H5Oopen(s.file.get(), "/", H5P_DEFAULT), H5Oclose, root,
                              "cannot open the root group");
  for (const char* required : {kFormatAttribute, kFormatVersionAttribute}) {
    if (check_tri(H5Aexists(root_group.get(), required), root, "cannot look up an attribute") <=
        0) {
      fail(s.temp_path, "/",
           attribute_problem(required, "missing: call set_format() before commit()"));
    }
  }
  root_group.reset();
  // Last: the mark that the file is whole.
  s.write_string_attribute("/", kStatusAttribute, kStatusComplete);
  check(H5Fflush(s.file.get(), H5F_SCOPE_GLOBAL), root, "cannot flush the file");
  if (s.file.close() < 0) fail_hdf5(s.temp_path, "", "cannot close the file");
  if (s.options.sync_to_disk) sync_path(s.temp_path, /*is_folder=*/false, s.temp_path);
  // Only the file this writer created and closed may become the final file: if temp_path was
  // removed or replaced meanwhile (by hand, or by another machine's cleanup), refuse.
  if (!s.temp_is_ours()) {
    fail(s.final_path, "",
         "the temporary file " + s.temp_path +
             " was removed or replaced while it was written; the final file is left as it was");
  }
  rename_into_place(s.temp_path, s.final_path, s.options.sync_to_disk);
  s.committed = true;
  s.temp_created = false;
  s.release_names();
}

bool Hdf5Writer::committed() const noexcept { return state_ && state_->committed; }

const std::string& Hdf5Writer::final_path() const noexcept {
  static const std::string none;
  return state_ ? state_->final_path : none;
}

const std::string& Hdf5Writer::temp_path() const noexcept {
  static const std::string none;
  return state_ ? state_->temp_path : none;
}

}  // namespace ridesense::io
