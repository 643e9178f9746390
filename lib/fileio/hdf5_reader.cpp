// Hdf5Reader (fileio/hdf5_reader.h): a file opened read-only, and every read checked: object
// kind, type, shape, completeness, finite values, and sizes read from the file bounded before
// anything is allocated for them. The conventions of every HDF5 call are in
// fileio/hdf5_detail.h.
#include "fileio/hdf5_reader.h"

#include <hdf5.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <optional>
#include <system_error>
#include <utility>

#include "fileio/hdf5_detail.h"
#include "fileio/hdf5_lock.h"

namespace ridesense::io {

using namespace detail;  // the HDF5 machinery of this layer (fileio/hdf5_detail.h)
namespace fs = std::filesystem;

namespace {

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

}  // namespace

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

  // The attribute `name` of the object at object_path, holding exactly one value of type class
  // `expected_class` (`expected` names it in the message), and its type.
  struct ScalarAttribute {
    Handle attribute, type;
  };
  ScalarAttribute open_scalar_attribute(const std::string& object_path, const std::string& name,
                                        H5T_class_t expected_class, const char* expected) const {
    ScalarAttribute a{open_attribute(object_path, name), Handle()};
    if (scalar_attribute_class(a.attribute.get(), object_path, name, a.type) != expected_class) {
      wrong_type(object_path, name, a.type.get(), expected);
    }
    return a;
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
    const ScalarAttribute a = open_scalar_attribute(object_path, name, H5T_STRING, "string");
    Handle space = checked(H5Aget_space(a.attribute.get()), H5Sclose, at(object_path),
                           "cannot read an attribute dataspace");
    return read_strings(a.attribute.get(), Source::kAttribute, a.type.get(), space.get(),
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
  const State::ScalarAttribute a = s.open_scalar_attribute(object_path, name, H5T_FLOAT, "float");
  double value = 0.0;
  check(H5Aread(a.attribute.get(), H5T_NATIVE_DOUBLE, &value), s.at(object_path),
        ("cannot read attribute " + quoted(name)).c_str());
  return value;
}

std::int64_t Hdf5Reader::int_attribute(const std::string& object_path,
                                       const std::string& name) const {
  ApiLock lock;
  const State& s = open_state();
  const State::ScalarAttribute a =
      s.open_scalar_attribute(object_path, name, H5T_INTEGER, "integer");
  const Where where = s.at(object_path);
  const std::string what = "cannot read attribute " + quoted(name);
  if (H5Tget_sign(a.type.get()) == H5T_SGN_NONE) {
    // Read unsigned as unsigned: HDF5 would clip silently on conversion.
    std::uint64_t value = 0;
    check(H5Aread(a.attribute.get(), H5T_NATIVE_UINT64, &value), where, what.c_str());
    if (value > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
      fail(s.path, object_path,
           attribute_problem(name,
                             "has value " + std::to_string(value) + ", which does not fit int64"));
    }
    return static_cast<std::int64_t>(value);
  }
  std::int64_t value = 0;
  check(H5Aread(a.attribute.get(), H5T_NATIVE_INT64, &value), where, what.c_str());
  return value;
}

std::uint64_t Hdf5Reader::uint_attribute(const std::string& object_path,
                                         const std::string& name) const {
  ApiLock lock;
  const State& s = open_state();
  const State::ScalarAttribute a =
      s.open_scalar_attribute(object_path, name, H5T_INTEGER, "integer");
  const Where where = s.at(object_path);
  const std::string what = "cannot read attribute " + quoted(name);
  if (H5Tget_sign(a.type.get()) == H5T_SGN_2) {
    std::int64_t value = 0;
    check(H5Aread(a.attribute.get(), H5T_NATIVE_INT64, &value), where, what.c_str());
    if (value < 0) {
      fail(s.path, object_path,
           attribute_problem(name, "has negative value " + std::to_string(value) +
                                       ", expected an unsigned integer"));
    }
    return static_cast<std::uint64_t>(value);
  }
  std::uint64_t value = 0;
  check(H5Aread(a.attribute.get(), H5T_NATIVE_UINT64, &value), where, what.c_str());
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
