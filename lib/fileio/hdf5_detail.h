// Internal to lib/fileio (hdf5_writer.cpp, hdf5_reader.cpp): what every call into the HDF5 C
// API needs. A failed call becomes an Hdf5Error whose message carries the innermost
// description of HDF5's error stack on one line; ids are closed by RAII handles; object paths
// are checked and looked up; types and shapes are described for error messages.
// Conventions (as in every .cpp of this layer):
// - Every public member function starts with `ApiLock lock;` (fileio/hdf5_lock.h) BEFORE any
//   Handle is declared, so that handles close (in reverse order of declaration) while the mutex
//   is still held.
// - Every HDF5 return value goes through checked() / check(); a negative value throws an
//   Hdf5Error carrying the innermost message of HDF5's error stack.
#pragma once

#include <hdf5.h>

#include <string>
#include <utility>
#include <vector>

#include "fileio/hdf5_types.h"

namespace ridesense::io::detail {

// ---------------------------------------------------------------------------------------------
// Errors.

/// Innermost (most specific) description on the calling thread's HDF5 error stack, on one line,
/// e.g. "truncated file: eof = 1024, sbeof = 4096, ...". Empty if the stack is empty.
std::string hdf5_error_detail();

/// Throws Hdf5Error(file, object, problem).
[[noreturn]] void fail(const std::string& file, const std::string& object,
                       const std::string& problem);

/// For a failed HDF5 call: throws Hdf5Error with the problem plus " (HDF5: <reason>)" when the
/// error stack has a reason.
[[noreturn]] void fail_hdf5(const std::string& file, const std::string& object,
                            const std::string& problem);

/// Where an HDF5 call happens: for error messages. `file` must outlive the Where.
struct Where {
  const std::string& file;
  std::string object;
};

/// fail_hdf5(where, what) if status < 0.
void check(herr_t status, const Where& where, const char* what);
/// fail_hdf5(where, what) if value < 0; else the value (0 false, > 0 true).
htri_t check_tri(htri_t value, const Where& where, const char* what);

/// "\"<s>\"".
std::string quoted(const std::string& s);

/// "attribute "<name>" <problem>": every problem is phrased as a predicate ("is ...", "missing").
std::string attribute_problem(const std::string& name, const std::string& problem);

// ---------------------------------------------------------------------------------------------
// RAII handles.

using Closer = herr_t (*)(hid_t);

/// Owns one HDF5 id and closes it with its closer (H5Fclose, H5Dclose, ...); move-only.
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

/// A Handle of `id`; fail_hdf5(where, what) if id < 0.
Handle checked(hid_t id, Closer closer, const Where& where, const char* what);
Handle make_plist(hid_t cls, const Where& where);
Handle make_scalar_space(const Where& where);
Handle make_simple_space(const std::vector<hsize_t>& dims, const Where& where);
/// Variable-length, null-terminated, UTF-8 string type (used both in memory and in the file).
Handle make_vlen_utf8_type(const Where& where);

// ---------------------------------------------------------------------------------------------
// Paths.

/// Checks an absolute HDF5 path: "/" (only if allow_root) or "/a/b" (no empty components, no
/// trailing '/'); Hdf5Error naming `file` otherwise.
void check_object_path(const std::string& path, const std::string& file, bool allow_root);

/// True if every link along `path` exists, every object on the way is a group and the object
/// resolves (no dangling soft link).
bool object_exists(hid_t file_id, const std::string& path, const Where& where);

/// "/a" for "/a/b", "/" for "/a".
std::string parent_of(const std::string& path);

// ---------------------------------------------------------------------------------------------
// Descriptions for error messages.

/// "float64", "int32", "uint8", "variable-length string", "compound", ...
std::string describe_type(hid_t type);
/// "scalar" or "[2, 3]".
std::string describe_shape(const std::vector<hsize_t>& dims);
/// "[\"a\", \"b\"]".
std::string describe_names(const std::vector<std::string>& names);
/// The dimensions of a simple dataspace (empty for a scalar one).
std::vector<hsize_t> space_dims(hid_t space, const Where& where);
/// The number of elements of a dataspace.
hssize_t space_points(hid_t space, const Where& where);

}  // namespace ridesense::io::detail
