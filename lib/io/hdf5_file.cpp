// Thin RAII layer over the HDF5 C API (see hdf5_file.h and docs/hdf5.md).
//
// Conventions inside this file:
// - Every public member function starts with `ApiLock lock;` BEFORE any Handle is declared, so
//   that handles close (in reverse order of declaration) while the mutex is still held.
// - Every HDF5 return value goes through checked() / check(); a negative value throws an
//   Hdf5Error carrying the innermost message of HDF5's error stack.
#include "io/hdf5_file.h"

#include <fcntl.h>
#include <hdf5.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <system_error>
#include <utility>

namespace ridesense::io {

namespace fs = std::filesystem;

namespace {

// ---------------------------------------------------------------------------------------------
// Locking and error-stack silencing.

std::mutex g_hdf5_mutex;

// HDF5 keeps the "automatic error printing" setting per thread in thread-safe builds (and
// globally otherwise): switch it off once for every thread that enters this layer.
void silence_hdf5_error_printing_for_this_thread() {
  thread_local bool silenced = false;
  if (!silenced) {
    // Cannot report a failure here without the error stack we are configuring; a failure
    // would only mean HDF5 keeps printing, which is harmless.
    (void)H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    silenced = true;
  }
}

// HDF5 closes every id still open at exit() in an atexit handler. After a write failed (a full
// disk) H5Fclose can fail and leave the file id open with a dirty cache, and HDF5 1.10.8 then
// crashes (SIGSEGV in H5F__close_cb from H5_term_library) when that handler closes it again:
// the process died at exit without its message (docs/bad_inputs.md, G1). Our writers close or
// abandon every file they open before they return, so nothing needs HDF5's handler: it is
// switched off before the library's first use (H5dont_atexit must precede every other call;
// if another part of the process already used HDF5 it returns an error, which changes nothing).
void disable_hdf5_atexit_once() {
  static std::once_flag once;
  std::call_once(once, [] { (void)H5dont_atexit(); });
}

struct ApiLock {
  ApiLock() : guard(g_hdf5_mutex) {
    disable_hdf5_atexit_once();
    silence_hdf5_error_printing_for_this_thread();
  }
  std::lock_guard<std::mutex> guard;
};

// ---------------------------------------------------------------------------------------------
// Errors.

// An HDF5 description as one line: control characters become spaces, runs of spaces one, and
// the "time = <ctime()>, " of a failed write (whose ctime() ends in a newline) is dropped: it
// says when, which the message does not need (docs/bad_inputs.md, G2).
std::string one_line_detail(std::string text) {
  for (char& c : text) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = ' ';
  }
  const std::size_t time = text.find("time = ");
  if (time != std::string::npos) {
    const std::size_t comma = text.find(',', time);
    if (comma != std::string::npos) {
      std::size_t end = comma + 1;
      while (end < text.size() && text[end] == ' ') ++end;
      text.erase(time, end - time);
    }
  }
  std::string out;
  for (const char c : text) {
    if (c == ' ' && (out.empty() || out.back() == ' ')) continue;
    out += c;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

// Innermost (most specific) description on the calling thread's HDF5 error stack, e.g.
// "truncated file: eof = 1024, sbeof = 4096, ...". Empty if the stack is empty.
std::string hdf5_error_detail() {
  struct Walk {
    std::string innermost;
    std::string outermost;
  } walk;
  auto visit = [](unsigned n, const H5E_error2_t* err, void* data) -> herr_t {
    auto* w = static_cast<Walk*>(data);
    const std::string desc = (err && err->desc) ? err->desc : "";
    if (n == 0) w->innermost = desc;
    w->outermost = desc;
    return 0;
  };
  if (H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, visit, &walk) < 0) return {};
  return one_line_detail(walk.innermost.empty() ? walk.outermost : walk.innermost);
}

[[noreturn]] void fail(const std::string& file, const std::string& object,
                       const std::string& problem) {
  throw Hdf5Error(file, object, problem);
}

// For a failed HDF5 call: the problem plus HDF5's own reason.
[[noreturn]] void fail_hdf5(const std::string& file, const std::string& object,
                            const std::string& problem) {
  const std::string detail = hdf5_error_detail();
  fail(file, object, detail.empty() ? problem : problem + " (HDF5: " + detail + ")");
}

// Where an HDF5 call happens: for error messages.
struct Where {
  const std::string& file;
  std::string object;
};

void check(herr_t status, const Where& where, const char* what) {
  if (status < 0) fail_hdf5(where.file, where.object, what);
}

htri_t check_tri(htri_t value, const Where& where, const char* what) {
  if (value < 0) fail_hdf5(where.file, where.object, what);
  return value;
}

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

// "attribute "<name>" <problem>": every problem is phrased as a predicate ("is ...", "missing").
std::string attribute_problem(const std::string& name, const std::string& problem) {
  return "attribute " + quoted(name) + " " + problem;
}

// ---------------------------------------------------------------------------------------------
// RAII handles.

using Closer = herr_t (*)(hid_t);

class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { reset(); }
  Handle(Handle&& other) noexcept
      : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      closer_ = other.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and reports the result (for the file, whose close must succeed).
  herr_t close() {
    herr_t status = 0;
    if (id_ >= 0 && closer_) status = closer_(id_);
    id_ = H5I_INVALID_HID;
    return status;
  }
  // Closes, ignoring failure (destructors, abandoned files).
  void reset() { (void)close(); }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

Handle checked(hid_t id, Closer closer, const Where& where, const char* what) {
  if (id < 0) fail_hdf5(where.file, where.object, what);
  return Handle(id, closer);
}

Handle make_plist(hid_t cls, const Where& where) {
  return checked(H5Pcreate(cls), H5Pclose, where, "cannot create a property list");
}

Handle make_scalar_space(const Where& where) {
  return checked(H5Screate(H5S_SCALAR), H5Sclose, where, "cannot create a scalar dataspace");
}

Handle make_simple_space(const std::vector<hsize_t>& dims, const Where& where) {
  return checked(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), H5Sclose,
                 where, "cannot create a dataspace");
}

// Variable-length, null-terminated, UTF-8 string type (used both in memory and in the file).
Handle make_vlen_utf8_type(const Where& where) {
  Handle type = checked(H5Tcopy(H5T_C_S1), H5Tclose, where, "cannot copy the string type");
  check(H5Tset_size(type.get(), H5T_VARIABLE), where, "cannot make the string type variable");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), where, "cannot set the UTF-8 character set");
  check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), where, "cannot set string padding");
  return type;
}

// ---------------------------------------------------------------------------------------------
// Paths.

// Absolute HDF5 path: "/" or "/a/b" (no empty components, no trailing '/').
void check_object_path(const std::string& path, const std::string& file, bool allow_root) {
  const bool ok_form = !path.empty() && path.front() == '/' &&
                       (path.size() == 1 || path.back() != '/') &&
                       path.find("//") == std::string::npos;
  if (!ok_form) {
    fail(file, path.empty() ? std::string("\"\"") : path,
         "not an absolute HDF5 path (expected \"/\" or \"/group/name\")");
  }
  if (!allow_root && path == "/") fail(file, path, "the root group cannot be used here");
}

// True if every link along `path` exists, every object on the way is a group and the object
// resolves (no dangling soft link). H5Lexists itself fails, rather than saying "no", when a
// component is missing or is not a group: hence the walk.
bool object_exists(hid_t file_id, const std::string& path, const Where& where) {
  if (path == "/") return true;
  std::size_t pos = 0;
  while (true) {
    pos = path.find('/', pos + 1);
    const std::string prefix = path.substr(0, pos);
    if (check_tri(H5Lexists(file_id, prefix.c_str(), H5P_DEFAULT), where,
                  "cannot look up a link") <= 0 ||
        check_tri(H5Oexists_by_name(file_id, prefix.c_str(), H5P_DEFAULT), where,
                  "cannot check an object") <= 0) {
      return false;
    }
    if (pos == std::string::npos) return true;
    Handle object = checked(H5Oopen(file_id, prefix.c_str(), H5P_DEFAULT), H5Oclose, where,
                            "cannot open an object");
    if (H5Iget_type(object.get()) != H5I_GROUP) return false;  // a dataset has no members
  }
}

std::string parent_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == 0 ? std::string("/") : path.substr(0, slash);
}

// ---------------------------------------------------------------------------------------------
// Type descriptions for error messages.

std::string describe_type(hid_t type) {
  switch (H5Tget_class(type)) {
    case H5T_INTEGER: {
      const bool is_signed = H5Tget_sign(type) == H5T_SGN_2;
      return std::string(is_signed ? "int" : "uint") + std::to_string(8 * H5Tget_size(type));
    }
    case H5T_FLOAT:
      return "float" + std::to_string(8 * H5Tget_size(type));
    case H5T_STRING:
      return H5Tis_variable_str(type) > 0 ? "variable-length string" : "fixed-length string";
    case H5T_COMPOUND:
      return "compound";
    case H5T_ARRAY:
      return "array";
    case H5T_VLEN:
      return "variable-length sequence";
    case H5T_ENUM:
      return "enum";
    case H5T_BITFIELD:
      return "bitfield";
    case H5T_OPAQUE:
      return "opaque";
    case H5T_REFERENCE:
      return "reference";
    case H5T_TIME:
      return "time";
    default:
      return "unknown type";
  }
}

std::string describe_shape(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return "scalar";
  std::string s = "[";
  for (std::size_t i = 0; i < dims.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(dims[i]);
  }
  return s + "]";
}

std::string describe_names(const std::vector<std::string>& names) {
  std::string s = "[";
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i) s += ", ";
    s += quoted(names[i]);
  }
  return s + "]";
}

std::vector<hsize_t> space_dims(hid_t space, const Where& where) {
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) fail_hdf5(where.file, where.object, "cannot read the dataspace rank");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0 && H5Sget_simple_extent_dims(space, dims.data(), nullptr) < 0) {
    fail_hdf5(where.file, where.object, "cannot read the dataspace dimensions");
  }
  return dims;
}

hssize_t space_points(hid_t space, const Where& where) {
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0) fail_hdf5(where.file, where.object, "cannot count the dataspace elements");
  return n;
}

// ---------------------------------------------------------------------------------------------
// Sizes read from a file are checked before anything is allocated for them: in a damaged file a
// dataspace can claim 2^60 elements (found by fuzz_hdf5_reader; docs/testing.md, "Fuzzing").

/// Largest table read_table reads into memory [bytes] (a 5 s run at 1 kHz is 0.3 MB a table).
constexpr std::uint64_t kMaxTableBytes = std::uint64_t{1} << 31;
/// Most strings one attribute or text dataset may hold, and most bytes of fixed-length strings.
constexpr std::uint64_t kMaxStrings = std::uint64_t{1} << 20;
constexpr std::uint64_t kMaxStringBytes = std::uint64_t{1} << 28;

// a * b, or nothing if it overflows 64 bits.
std::optional<std::uint64_t> checked_product(std::uint64_t a, std::uint64_t b) {
  if (a != 0 && b > std::numeric_limits<std::uint64_t>::max() / a) return std::nullopt;
  return a * b;
}

// The data of a table of `bytes` bytes must be stored in the file: without a compressing filter
// the storage holds at least every byte (a damaged file can claim a shape far larger than the
// file), with deflate at least 1/1100 of them (zlib's ratio is at most about 1032:1). Datasets in
// external files or virtual datasets (other files) are refused: this reader reads one file.
void check_table_storage(hid_t dataset, std::uint64_t bytes, const Where& where) {
  Handle dcpl = checked(H5Dget_create_plist(dataset), H5Pclose, where,
                        "cannot read the dataset creation properties");
  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  if (layout != H5D_COMPACT && layout != H5D_CONTIGUOUS && layout != H5D_CHUNKED) {
    fail(where.file, where.object,
         "storage layout " + std::to_string(static_cast<int>(layout)) +
             " is not read (only compact, contiguous and chunked datasets of this file)");
  }
  const int external = H5Pget_external_count(dcpl.get());
  if (external != 0) {
    fail(where.file, where.object,
         "data in " + std::to_string(external) + " external file(s) is not read");
  }
  std::uint64_t ratio = 1;
  const int filters = H5Pget_nfilters(dcpl.get());
  if (filters < 0) fail_hdf5(where.file, where.object, "cannot read the filters");
  for (int i = 0; i < filters; ++i) {
    unsigned int flags = 0, config = 0;
    std::size_t cd_count = 0;
    const H5Z_filter_t filter =
        H5Pget_filter2(dcpl.get(), static_cast<unsigned>(i), &flags, &cd_count, nullptr, 0,
                       nullptr, &config);
    if (filter == H5Z_FILTER_DEFLATE) {
      ratio = 1100;
    } else if (filter != H5Z_FILTER_SHUFFLE && filter != H5Z_FILTER_FLETCHER32) {
      return;  // another compressor (szip, n-bit, scale-offset, ...): ratio unknown
    }
  }
  const std::uint64_t stored = H5Dget_storage_size(dataset);
  const std::optional<std::uint64_t> enough = checked_product(stored, ratio);
  if (enough && *enough < bytes) {
    fail(where.file, where.object,
         "the file stores " + std::to_string(stored) + " bytes of data for " +
             std::to_string(bytes) + " bytes of values: truncated, unfinished or corrupt");
  }
}

// ---------------------------------------------------------------------------------------------
// Reading strings from an attribute or a dataset (variable or fixed length).

enum class Source { kAttribute, kDataset };

std::vector<std::string> read_strings(hid_t object, Source source, hid_t file_type, hid_t space,
                                      const Where& where, const std::string& label) {
  const hssize_t count = space_points(space, where);
  std::vector<std::string> result;
  if (count == 0) return result;
  if (static_cast<std::uint64_t>(count) > kMaxStrings) {
    fail(where.file, where.object,
         label + ": holds " + std::to_string(count) + " strings, more than the " +
             std::to_string(kMaxStrings) + " this reader reads (corrupt file?)");
  }
  const auto n = static_cast<std::size_t>(count);
  const htri_t variable =
      check_tri(H5Tis_variable_str(file_type), where, "cannot inspect the string type");
  if (variable > 0) {
    // Memory type = the file's own (same character set: HDF5 does not convert ASCII <-> UTF-8),
    // null-terminated C strings.
    Handle mem_type = checked(H5Tcopy(file_type), H5Tclose, where, "cannot copy the string type");
    check(H5Tset_strpad(mem_type.get(), H5T_STR_NULLTERM), where, "cannot set string padding");
    std::vector<char*> buffer(n, nullptr);
    const herr_t status =
        source == Source::kAttribute
            ? H5Aread(object, mem_type.get(), buffer.data())
            : H5Dread(object, mem_type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data());
    if (status < 0) fail_hdf5(where.file, where.object, label + ": cannot read");
    result.reserve(n);
    for (char* s : buffer) {
      result.emplace_back(s ? s : "");
      // The library allocated each string: give it back with the library's free.
      if (s) (void)H5free_memory(s);
    }
    return result;
  }
  // Fixed length: read the raw bytes of each element, cut at the first '\0', strip space padding.
  const std::size_t size = H5Tget_size(file_type);
  if (size == 0) fail_hdf5(where.file, where.object, label + ": cannot read the string size");
  const std::optional<std::uint64_t> bytes = checked_product(n, size);
  if (!bytes || *bytes > kMaxStringBytes) {
    fail(where.file, where.object,
         label + ": " + std::to_string(n) + " strings of " + std::to_string(size) +
             " bytes, more than the " + std::to_string(kMaxStringBytes) +
             " bytes this reader reads (corrupt file?)");
  }
  Handle mem_type = checked(H5Tcopy(file_type), H5Tclose, where, "cannot copy the string type");
  std::vector<char> buffer(n * size, '\0');
  const herr_t status =
      source == Source::kAttribute
          ? H5Aread(object, mem_type.get(), buffer.data())
          : H5Dread(object, mem_type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data());
  if (status < 0) fail_hdf5(where.file, where.object, label + ": cannot read");
  const bool space_padded = H5Tget_strpad(file_type) == H5T_STR_SPACEPAD;
  result.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const char* begin = buffer.data() + i * size;
    std::size_t length = 0;
    while (length < size && begin[length] != '\0') ++length;
    std::string s(begin, length);
    if (space_padded) s.erase(s.find_last_not_of(' ') + 1);
    result.push_back(std::move(s));
  }
  return result;
}

// Rejects strings HDF5 cannot store as null-terminated variable-length strings.
void check_storable_string(const std::string& s, const std::string& file, const std::string& object,
                           const std::string& label) {
  if (s.find('\0') != std::string::npos) {
    fail(file, object, label + ": contains a '\\0' byte, which an HDF5 string cannot hold");
  }
}

void sync_path(const std::string& path, bool is_folder, const std::string& file_for_errors) {
  const int fd = ::open(path.c_str(), (is_folder ? O_DIRECTORY : 0) | O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (is_folder) return;  // best effort: some filesystems cannot open folders for sync
    fail(file_for_errors, "", "cannot open for fsync: " + std::string(std::strerror(errno)));
  }
  const int status = ::fsync(fd);
  const int fsync_errno = errno;
  ::close(fd);
  if (status != 0 && !is_folder) {
    fail(file_for_errors, "", "fsync failed: " + std::string(std::strerror(fsync_errno)));
  }
}

// Final paths being written by live writers of this process (guarded by g_hdf5_mutex).
std::set<std::string>& active_final_paths() {
  static std::set<std::string> paths;
  return paths;
}

// Temporary paths of live writers of this process (guarded by g_hdf5_mutex): the stale-file
// cleanup never removes one of them, even though their pid is this process's.
std::set<std::string>& active_temp_paths() {
  static std::set<std::string> paths;
  return paths;
}

std::string normalized_key(const std::string& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  return ec ? path : absolute.lexically_normal().string();
}

// ---------------------------------------------------------------------------------------------
// Temporary file names (docs/hdf5.md, "Temporary file names").
//
// "<dir>/<stem>.<pid>.<n><ext>.tmp" for the final path "<dir>/<stem><ext>" (ext = the last
// extension, ".h5"): run.h5 -> run.4242.7.h5.tmp. The pid and a process-wide counter make the
// name unique per process and writer; the ".h5.tmp" ending keeps the old globs (*.h5.tmp,
// *.tmp) matching, and a name never ends in ".h5", so no reader of *.h5 sees it.

std::atomic<std::uint64_t> g_temp_counter{0};

struct TempName {
  std::string stem, extension;  // of the final file name
};

TempName split_final_name(const std::string& final_path) {
  const fs::path name = fs::path(final_path).filename();
  return TempName{name.stem().string(), name.extension().string()};
}

std::string temp_file_name(const TempName& parts, long pid, std::uint64_t counter) {
  return parts.stem + "." + std::to_string(pid) + "." + std::to_string(counter) + parts.extension +
         ".tmp";
}

bool all_digits(const std::string& s) {
  return !s.empty() && s.size() <= 19 &&
         std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// If `file_name` is a temporary name of the final file `parts` ("<stem>.<pid>.<n><ext>.tmp"),
// the pid; if it is the old shared name "<stem><ext>.tmp", 0; otherwise -1.
long temp_file_owner(const TempName& parts, const std::string& file_name) {
  const std::string final_name = parts.stem + parts.extension;
  if (file_name == final_name + ".tmp") return 0;
  const std::string prefix = parts.stem + ".";
  const std::string suffix = parts.extension + ".tmp";
  if (file_name.size() <= prefix.size() + suffix.size() ||
      file_name.compare(0, prefix.size(), prefix) != 0 ||
      file_name.compare(file_name.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return -1;
  }
  const std::string middle =
      file_name.substr(prefix.size(), file_name.size() - prefix.size() - suffix.size());
  const std::size_t dot = middle.find('.');
  if (dot == std::string::npos) return -1;
  const std::string pid = middle.substr(0, dot), counter = middle.substr(dot + 1);
  if (!all_digits(pid) || !all_digits(counter)) return -1;
  const long value = std::stol(pid);
  return value > 0 ? value : -1;
}

// True if a process with this pid exists (in this pid namespace).
bool process_alive(long pid) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) == 0) return true;
  return errno != ESRCH;  // EPERM: it exists, it is someone else's
}

// True if some process holds a lock on the file (HDF5 1.10+ flock()s every file it has open,
// exclusively when writing, unless HDF5_USE_FILE_LOCKING=FALSE). Unknown counts as locked.
bool file_is_locked(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0) return errno != ENOENT;
  const bool locked = ::flock(fd, LOCK_SH | LOCK_NB) != 0;
  ::close(fd);  // also releases our lock
  return locked;
}

// Removes the temporary files of `final_path` that no live writer owns: their writer was
// killed. Caller holds g_hdf5_mutex (for active_temp_paths()). Never throws.
std::size_t remove_stale_temps_locked(const std::string& final_path) noexcept {
  std::size_t removed = 0;
  try {
    const TempName parts = split_final_name(final_path);
    if (parts.stem.empty()) return 0;
    fs::path folder = fs::path(final_path).parent_path();
    if (folder.empty()) folder = ".";
    std::error_code ec;
    fs::directory_iterator it(folder, ec), end;
    const long self = static_cast<long>(::getpid());
    for (; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      const long owner = temp_file_owner(parts, name);
      if (owner < 0) continue;
      std::error_code type_ec;
      if (!it->is_regular_file(type_ec) || type_ec) continue;
      const std::string path = it->path().string();
      if (owner == self) {
        if (active_temp_paths().count(normalized_key(path))) continue;  // one of ours, live
      } else if (owner > 0 && process_alive(owner)) {
        continue;  // another live process on this machine is writing it
      }
      // The owner is gone (or a pre-pid "<final>.tmp"); a lock means someone still writes it
      // (e.g. a process in another pid namespace sharing the folder).
      if (file_is_locked(path)) continue;
      std::error_code rm_ec;
      if (fs::remove(path, rm_ec) && !rm_ec) ++removed;
    }
  } catch (...) {
    // Best effort: a leftover temporary file is harmless (readers never open *.tmp).
  }
  return removed;
}

}  // namespace

// =============================================================================================
// Hdf5Error, Table, options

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

bool hdf5_library_is_threadsafe() {
  ApiLock lock;
  hbool_t threadsafe = 0;
  if (H5is_library_threadsafe(&threadsafe) < 0) return false;
  return threadsafe != 0;
}

std::mutex& hdf5_mutex() { return g_hdf5_mutex; }

std::size_t remove_stale_temp_files(const std::string& final_path) {
  if (final_path.empty()) return 0;
  ApiLock lock;
  return remove_stale_temps_locked(final_path);
}

// =============================================================================================
// Hdf5Writer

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
    const TempName parts = split_final_name(final_path);
    const fs::path folder = fs::path(final_path).parent_path();
    const long pid = static_cast<long>(::getpid());
    for (int attempt = 0;; ++attempt) {
      const std::string name = temp_file_name(parts, pid, ++g_temp_counter);
      const std::string path = folder.empty() ? name : (folder / name).string();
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

void Hdf5Writer::set_attribute(const std::string& object_path, const std::string& name,
                               double value) {
  ApiLock lock;
  State& s = open_state("set_attribute");
  check_not_status(s.temp_path, object_path, name);
  Handle space = make_scalar_space(s.at(object_path));
  s.write_attribute(object_path, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, space.get(), &value);
}

void Hdf5Writer::set_attribute(const std::string& object_path, const std::string& name,
                               std::int64_t value) {
  ApiLock lock;
  State& s = open_state("set_attribute");
  check_not_status(s.temp_path, object_path, name);
  Handle space = make_scalar_space(s.at(object_path));
  s.write_attribute(object_path, name, H5T_STD_I64LE, H5T_NATIVE_INT64, space.get(), &value);
}

void Hdf5Writer::set_attribute(const std::string& object_path, const std::string& name,
                               std::uint64_t value) {
  ApiLock lock;
  State& s = open_state("set_attribute");
  check_not_status(s.temp_path, object_path, name);
  Handle space = make_scalar_space(s.at(object_path));
  s.write_attribute(object_path, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, space.get(), &value);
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
  if (rows > 0) {
    // Chunks of whole rows (a chunk may not exceed a fixed dimension, hence rows > 0 only),
    // about chunk_bytes each and split evenly: HDF5 stores the last chunk whole even when it is
    // mostly past the end (5000 rows in 819-row chunks would waste 15 % of the file).
    const std::size_t row_bytes = cols * sizeof(double);
    const std::size_t target_rows = std::max<std::size_t>(1, s.options.chunk_bytes / row_bytes);
    const std::size_t chunk_count = (rows + target_rows - 1) / target_rows;
    const std::size_t chunk_rows = (rows + chunk_count - 1) / chunk_count;
    const hsize_t chunk[2] = {static_cast<hsize_t>(chunk_rows), static_cast<hsize_t>(cols)};
    check(H5Pset_chunk(dcpl.get(), 2, chunk), where, "cannot set the chunk shape");
    if (s.options.deflate_level > 0 && s.deflate_available) {
      if (s.options.shuffle) check(H5Pset_shuffle(dcpl.get()), where, "cannot set shuffle");
      check(H5Pset_deflate(dcpl.get(), static_cast<unsigned>(s.options.deflate_level)), where,
            "cannot set deflate");
    }
    // Last in the pipeline: the checksum covers the stored (compressed) bytes.
    if (s.options.checksum) check(H5Pset_fletcher32(dcpl.get()), where, "cannot set fletcher32");
  }
  Handle lcpl = s.intermediate_groups_lcpl(where);
  Handle dataset = checked(H5Dcreate2(s.file.get(), path.c_str(), H5T_IEEE_F64LE, space.get(),
                                      lcpl.get(), dcpl.get(), H5P_DEFAULT),
                           H5Dclose, where, "cannot create the dataset");
  if (rows * cols > 0) {
    check(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, row_major),
          where, "cannot write the dataset");
  }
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
  // rename(2) is atomic: the final path names the old complete file or the new complete one,
  // never a partial one. Several writers of one file (other processes) each rename their own
  // complete temporary file: the last rename wins.
  if (std::rename(s.temp_path.c_str(), s.final_path.c_str()) != 0) {
    fail(s.final_path, "",
         "cannot rename " + s.temp_path + " to it: " + std::string(std::strerror(errno)));
  }
  s.committed = true;
  s.temp_created = false;
  if (s.options.sync_to_disk) {
    const fs::path parent = fs::path(s.final_path).parent_path();
    sync_path(parent.empty() ? "." : parent.string(), /*is_folder=*/true, s.final_path);
  }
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

// =============================================================================================
// Hdf5Reader

struct Hdf5Reader::State {
  std::string path;
  Handle file;

  Where at(const std::string& object) const { return Where{path, object}; }

  bool exists(const std::string& object_path) const {
    check_object_path(object_path, path, /*allow_root=*/true);
    return object_exists(file.get(), object_path, at(object_path));
  }

  // The attribute `name` of the object at object_path, which must exist.
  Handle open_attribute(const std::string& object_path, const std::string& name) const {
    const Where where = at(object_path);
    if (!exists(object_path)) {
      fail(path, object_path, attribute_problem(name, "cannot be read: no such object"));
    }
    Handle object = checked(H5Oopen(file.get(), object_path.c_str(), H5P_DEFAULT), H5Oclose, where,
                            "cannot open the object");
    if (check_tri(H5Aexists(object.get(), name.c_str()), where, "cannot look up an attribute") <=
        0) {
      fail(path, object_path, attribute_problem(name, "missing"));
    }
    return checked(H5Aopen(object.get(), name.c_str(), H5P_DEFAULT), H5Aclose, where,
                   ("cannot open attribute " + quoted(name)).c_str());
  }

  // Type class of the attribute, and that it holds exactly one value.
  H5T_class_t scalar_attribute_class(hid_t attribute, const std::string& object_path,
                                     const std::string& name, Handle& type) const {
    const Where where = at(object_path);
    type = checked(H5Aget_type(attribute), H5Tclose, where, "cannot read an attribute type");
    Handle space =
        checked(H5Aget_space(attribute), H5Sclose, where, "cannot read an attribute dataspace");
    const hssize_t n = space_points(space.get(), where);
    if (n != 1) {
      fail(path, object_path,
           attribute_problem(name, "has " + std::to_string(n) + " values, expected one"));
    }
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls == H5T_NO_CLASS) fail_hdf5(path, object_path, "cannot read an attribute type class");
    return cls;
  }

  [[noreturn]] void wrong_type(const std::string& object_path, const std::string& name, hid_t type,
                               const char* expected) const {
    fail(path, object_path,
         attribute_problem(name, "is " + describe_type(type) + ", expected " + expected));
  }

  std::vector<std::string> strings_of_attribute(const std::string& object_path,
                                                const std::string& name) const {
    const Where where = at(object_path);
    Handle attribute = open_attribute(object_path, name);
    Handle type =
        checked(H5Aget_type(attribute.get()), H5Tclose, where, "cannot read an attribute type");
    if (H5Tget_class(type.get()) != H5T_STRING) wrong_type(object_path, name, type.get(), "string");
    Handle space = checked(H5Aget_space(attribute.get()), H5Sclose, where,
                           "cannot read an attribute dataspace");
    if (space_dims(space.get(), where).size() > 1) {
      fail(path, object_path,
           attribute_problem(name, "is " + describe_shape(space_dims(space.get(), where)) +
                                       ", expected a 1-D string array"));
    }
    return read_strings(attribute.get(), Source::kAttribute, type.get(), space.get(), where,
                        "attribute " + quoted(name));
  }

  std::string string_of_attribute(const std::string& object_path, const std::string& name) const {
    Handle attribute = open_attribute(object_path, name);
    Handle type;
    if (scalar_attribute_class(attribute.get(), object_path, name, type) != H5T_STRING) {
      wrong_type(object_path, name, type.get(), "string");
    }
    Handle space = checked(H5Aget_space(attribute.get()), H5Sclose, at(object_path),
                           "cannot read an attribute dataspace");
    return read_strings(attribute.get(), Source::kAttribute, type.get(), space.get(),
                        at(object_path), "attribute " + quoted(name))
        .front();
  }

  Handle open_dataset(const std::string& dataset_path) const {
    check_object_path(dataset_path, path, /*allow_root=*/false);
    const Where where = at(dataset_path);
    if (!object_exists(file.get(), dataset_path, where))
      fail(path, dataset_path, "no such dataset");
    Handle object = checked(H5Oopen(file.get(), dataset_path.c_str(), H5P_DEFAULT), H5Oclose, where,
                            "cannot open the object");
    if (H5Iget_type(object.get()) != H5I_DATASET) {
      fail(path, dataset_path, "is a group, expected a dataset");
    }
    return checked(H5Dopen2(file.get(), dataset_path.c_str(), H5P_DEFAULT), H5Dclose, where,
                   "cannot open the dataset");
  }
};

const Hdf5Reader::State& Hdf5Reader::open_state() const {
  if (!state_) throw Hdf5Error("(moved-from Hdf5Reader)", "", "no file");
  return *state_;
}

Hdf5Reader::Hdf5Reader(const std::string& path) : state_(std::make_unique<State>()) {
  State& s = *state_;
  s.path = path;
  if (path.empty()) fail("\"\"", "", "empty input path");
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) fail(path, "", "no such file");
  if (fs::is_directory(status)) fail(path, "", "is a folder, expected an HDF5 file");
  if (fs::is_regular_file(status) && fs::file_size(path, ec) == 0 && !ec) {
    fail(path, "", "empty file, not an HDF5 file");
  }

  ApiLock lock;
  // Default access properties on purpose: HDF5 refuses to open a file a second time in one
  // process with another close degree ("file close degree doesn't match"), and other code may
  // have this file open.
  const hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0) {
    const std::string detail = hdf5_error_detail();
    // Tell "not HDF5 at all" (no signature) from "HDF5 but damaged" (e.g. truncated).
#if H5_VERSION_GE(1, 12, 0)
    const htri_t is_hdf5 = H5Fis_accessible(path.c_str(), H5P_DEFAULT);
#else
    const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
#endif
    const std::string reason = detail.empty() ? "" : " (HDF5: " + detail + ")";
    if (is_hdf5 == 0) fail(path, "", "not an HDF5 file" + reason);
    fail(path, "", "cannot open: truncated, corrupt or unreadable HDF5 file" + reason);
  }
  s.file = Handle(id, H5Fclose);
}

Hdf5Reader::~Hdf5Reader() {
  if (!state_) return;
  ApiLock lock;
  state_->file.reset();
}

Hdf5Reader::Hdf5Reader(Hdf5Reader&& other) noexcept = default;

Hdf5Reader& Hdf5Reader::operator=(Hdf5Reader&& other) noexcept {
  if (this != &other) {
    if (state_) {
      ApiLock lock;
      state_->file.reset();
    }
    state_ = std::move(other.state_);
  }
  return *this;
}

const std::string& Hdf5Reader::path() const noexcept {
  static const std::string none;
  return state_ ? state_->path : none;
}

void Hdf5Reader::require_format(const std::string& expected_format,
                                std::int64_t expected_version) const {
  const State& s = open_state();
  if (!has_attribute("/", kFormatAttribute)) {
    fail(s.path, "/",
         attribute_problem(kFormatAttribute, "missing, expected " + quoted(expected_format) +
                                                 " (not a ridesense file?)"));
  }
  const std::string format = string_attribute("/", kFormatAttribute);
  if (format != expected_format) {
    fail(s.path, "/",
         attribute_problem(kFormatAttribute,
                           "is " + quoted(format) + ", expected " + quoted(expected_format)));
  }
  if (!has_attribute("/", kFormatVersionAttribute)) {
    fail(s.path, "/",
         attribute_problem(kFormatVersionAttribute,
                           "missing, expected " + std::to_string(expected_version)));
  }
  const std::int64_t version = int_attribute("/", kFormatVersionAttribute);
  if (version != expected_version) {
    fail(
        s.path, "/",
        attribute_problem(kFormatVersionAttribute, "is " + std::to_string(version) + ", expected " +
                                                       std::to_string(expected_version) +
                                                       " (format " + quoted(format) + ")"));
  }
  if (!has_attribute("/", kStatusAttribute)) {
    fail(s.path, "/",
         attribute_problem(kStatusAttribute, "missing, expected " + quoted(kStatusComplete) +
                                                 ": the writer did not finish this file"));
  }
  const std::string status = string_attribute("/", kStatusAttribute);
  if (status != kStatusComplete) {
    fail(s.path, "/",
         attribute_problem(kStatusAttribute, "is " + quoted(status) + ", expected " +
                                                 quoted(kStatusComplete) +
                                                 ": the file is incomplete"));
  }
}

bool Hdf5Reader::has(const std::string& object_path) const {
  ApiLock lock;
  return open_state().exists(object_path);
}

bool Hdf5Reader::has_attribute(const std::string& object_path, const std::string& name) const {
  ApiLock lock;
  const State& s = open_state();
  if (!s.exists(object_path)) return false;
  const Where where = s.at(object_path);
  Handle object = checked(H5Oopen(s.file.get(), object_path.c_str(), H5P_DEFAULT), H5Oclose, where,
                          "cannot open the object");
  return check_tri(H5Aexists(object.get(), name.c_str()), where, "cannot look up an attribute") > 0;
}

std::string Hdf5Reader::string_attribute(const std::string& object_path,
                                         const std::string& name) const {
  ApiLock lock;
  return open_state().string_of_attribute(object_path, name);
}

double Hdf5Reader::double_attribute(const std::string& object_path, const std::string& name) const {
  ApiLock lock;
  const State& s = open_state();
  Handle attribute = s.open_attribute(object_path, name);
  Handle type;
  if (s.scalar_attribute_class(attribute.get(), object_path, name, type) != H5T_FLOAT) {
    s.wrong_type(object_path, name, type.get(), "float");
  }
  double value = 0.0;
  check(H5Aread(attribute.get(), H5T_NATIVE_DOUBLE, &value), s.at(object_path),
        ("cannot read attribute " + quoted(name)).c_str());
  return value;
}

std::int64_t Hdf5Reader::int_attribute(const std::string& object_path,
                                       const std::string& name) const {
  ApiLock lock;
  const State& s = open_state();
  Handle attribute = s.open_attribute(object_path, name);
  Handle type;
  if (s.scalar_attribute_class(attribute.get(), object_path, name, type) != H5T_INTEGER) {
    s.wrong_type(object_path, name, type.get(), "integer");
  }
  const Where where = s.at(object_path);
  const std::string what = "cannot read attribute " + quoted(name);
  if (H5Tget_sign(type.get()) == H5T_SGN_NONE) {
    // Read unsigned as unsigned: HDF5 would clip silently on conversion.
    std::uint64_t value = 0;
    check(H5Aread(attribute.get(), H5T_NATIVE_UINT64, &value), where, what.c_str());
    if (value > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      fail(s.path, object_path,
           attribute_problem(name,
                             "has value " + std::to_string(value) + ", which does not fit int64"));
    }
    return static_cast<std::int64_t>(value);
  }
  std::int64_t value = 0;
  check(H5Aread(attribute.get(), H5T_NATIVE_INT64, &value), where, what.c_str());
  return value;
}

std::uint64_t Hdf5Reader::uint_attribute(const std::string& object_path,
                                         const std::string& name) const {
  ApiLock lock;
  const State& s = open_state();
  Handle attribute = s.open_attribute(object_path, name);
  Handle type;
  if (s.scalar_attribute_class(attribute.get(), object_path, name, type) != H5T_INTEGER) {
    s.wrong_type(object_path, name, type.get(), "integer");
  }
  const Where where = s.at(object_path);
  const std::string what = "cannot read attribute " + quoted(name);
  if (H5Tget_sign(type.get()) == H5T_SGN_2) {
    std::int64_t value = 0;
    check(H5Aread(attribute.get(), H5T_NATIVE_INT64, &value), where, what.c_str());
    if (value < 0) {
      fail(s.path, object_path,
           attribute_problem(name, "has negative value " + std::to_string(value) +
                                       ", expected an unsigned integer"));
    }
    return static_cast<std::uint64_t>(value);
  }
  std::uint64_t value = 0;
  check(H5Aread(attribute.get(), H5T_NATIVE_UINT64, &value), where, what.c_str());
  return value;
}

std::vector<std::string> Hdf5Reader::string_array_attribute(const std::string& object_path,
                                                            const std::string& name) const {
  ApiLock lock;
  return open_state().strings_of_attribute(object_path, name);
}

Table Hdf5Reader::read_table(const std::string& path) const {
  ApiLock lock;
  const State& s = open_state();
  const Where where = s.at(path);
  Handle dataset = s.open_dataset(path);
  Handle type = checked(H5Dget_type(dataset.get()), H5Tclose, where, "cannot read the data type");
  if (H5Tget_class(type.get()) != H5T_FLOAT || H5Tget_size(type.get()) != sizeof(double)) {
    fail(s.path, path, "data type is " + describe_type(type.get()) + ", expected float64");
  }
  Handle space = checked(H5Dget_space(dataset.get()), H5Sclose, where, "cannot read the dataspace");
  const std::vector<hsize_t> dims = space_dims(space.get(), where);
  if (dims.size() != 2) {
    fail(s.path, path, "shape " + describe_shape(dims) + ", expected a 2-D table [rows, cols]");
  }
  // The shape comes from the file: check it before allocating for it.
  const std::optional<std::uint64_t> values = checked_product(dims[0], dims[1]);
  const std::optional<std::uint64_t> bytes =
      values ? checked_product(*values, sizeof(double)) : std::nullopt;
  if (!bytes || *bytes > kMaxTableBytes) {
    fail(s.path, path,
         "shape " + describe_shape(dims) + " is larger than the " +
             std::to_string(kMaxTableBytes >> 30) + " GiB a table may have (corrupt file?)");
  }
  if (*bytes > 0) check_table_storage(dataset.get(), *bytes, where);
  Table table;
  table.rows = static_cast<std::size_t>(dims[0]);
  table.cols = static_cast<std::size_t>(dims[1]);
  table.data.resize(static_cast<std::size_t>(*values));
  if (!table.data.empty()) {
    check(
        H5Dread(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, table.data.data()),
        where, "cannot read the data (corrupt or truncated file?)");
  }
  dataset.reset();
  table.columns = s.strings_of_attribute(path, "columns");
  if (table.columns.size() != table.cols) {
    fail(s.path, path,
         attribute_problem("columns", "has " + std::to_string(table.columns.size()) +
                                          " names for " + std::to_string(table.cols) + " columns"));
  }
  Handle object = checked(H5Oopen(s.file.get(), path.c_str(), H5P_DEFAULT), H5Oclose, where,
                          "cannot open the object");
  const bool has_units =
      check_tri(H5Aexists(object.get(), "units"), where, "cannot look up an attribute") > 0;
  const bool has_unit =
      check_tri(H5Aexists(object.get(), "unit"), where, "cannot look up an attribute") > 0;
  object.reset();
  if (has_units) {
    table.units = s.strings_of_attribute(path, "units");
    if (table.units.size() != table.cols) {
      fail(s.path, path,
           attribute_problem("units", "has " + std::to_string(table.units.size()) + " units for " +
                                          std::to_string(table.cols) + " columns"));
    }
  } else if (has_unit) {
    table.units.assign(table.cols, s.string_of_attribute(path, "unit"));
  } else {
    fail(s.path, path, "attributes \"units\" and \"unit\" both missing");
  }
  return table;
}

Table Hdf5Reader::read_table(const std::string& path, std::size_t expected_cols,
                             std::size_t expected_rows,
                             const std::vector<std::string>& expected_columns) const {
  Table table = read_table(path);
  const State& s = open_state();
  const bool cols_ok = expected_cols == 0 || table.cols == expected_cols;
  const bool rows_ok = expected_rows == 0 || table.rows == expected_rows;
  if (!cols_ok || !rows_ok) {
    const std::string expected =
        "[" + (expected_rows == 0 ? std::string("any") : std::to_string(expected_rows)) + ", " +
        (expected_cols == 0 ? std::string("any") : std::to_string(expected_cols)) + "]";
    fail(s.path, path,
         "shape " + describe_shape({table.rows, table.cols}) + ", expected " + expected);
  }
  if (!expected_columns.empty() && table.columns != expected_columns) {
    fail(s.path, path,
         "columns " + describe_names(table.columns) + ", expected " +
             describe_names(expected_columns));
  }
  // Every table of a ridesense file holds measured or computed values: a NaN or an infinity is
  // a damaged or foreign file, never a value to average into an RMSE (docs/bad_inputs.md, G7).
  const auto bad = std::find_if(table.data.begin(), table.data.end(),
                                [](double v) { return !std::isfinite(v); });
  if (bad != table.data.end()) {
    const auto at = static_cast<std::size_t>(bad - table.data.begin());
    const std::size_t row = at / table.cols, col = at % table.cols;
    const std::string column =
        col < table.columns.size() && !table.columns[col].empty() ? " (" + table.columns[col] + ")" : "";
    char value[32];
    std::snprintf(value, sizeof value, "%g", *bad);
    fail(s.path, path,
         "sample [" + std::to_string(row) + ", " + std::to_string(col) + "]" + column + " is " +
             value + ", expected a finite number");
  }
  return table;
}

std::string Hdf5Reader::read_text(const std::string& path) const {
  ApiLock lock;
  const State& s = open_state();
  const Where where = s.at(path);
  Handle dataset = s.open_dataset(path);
  Handle type = checked(H5Dget_type(dataset.get()), H5Tclose, where, "cannot read the data type");
  if (H5Tget_class(type.get()) != H5T_STRING) {
    fail(s.path, path, "data type is " + describe_type(type.get()) + ", expected a string");
  }
  Handle space = checked(H5Dget_space(dataset.get()), H5Sclose, where, "cannot read the dataspace");
  const std::vector<hsize_t> dims = space_dims(space.get(), where);
  if (space_points(space.get(), where) != 1) {
    fail(s.path, path, "shape " + describe_shape(dims) + ", expected a single string");
  }
  return read_strings(dataset.get(), Source::kDataset, type.get(), space.get(), where, "text")
      .front();
}

}  // namespace ridesense::io
