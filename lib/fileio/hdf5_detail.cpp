// HDF5 error stack to one line, RAII ids, object paths and type descriptions: the definitions
// of fileio/hdf5_detail.h.
#include "fileio/hdf5_detail.h"

namespace ridesense::io::detail {

// ---------------------------------------------------------------------------------------------
// Errors.

namespace {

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

}  // namespace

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

}  // namespace ridesense::io::detail
