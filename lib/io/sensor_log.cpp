// Reader and writer of sensor logs in CSV, HDF5 and MATLAB containers (io/sensor_log.h,
// docs/logs.md).
#include "io/sensor_log.h"
#include "io/detail_text.h"

#include <matio.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "fileio/config_error.h"
#include "fileio/hdf5_file.h"
#include "fileio/text_file.h"
#include "io/config_loader.h"
#include "io/mat_handles.h"

namespace ridesense::io {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = 3.14159265358979323846;
constexpr double kStandardGravity = 9.80665;  // m/s^2 per g

// ---------------------------------------------------------------------------------------------
// The signals: their columns, SI units and the other units a file may use.

struct UnitScale {
  const char* unit;
  double to_si;
};

enum class Signal { kTime, kAccelerometer, kGyroscope, kStrutLength, kSpeed };

struct SignalSpec {
  Signal signal;
  const char* table;  // HDF5 table name under /log and MATLAB variable name
  std::vector<std::string> columns;
  std::vector<UnitScale> units;  // the first is the SI unit written
  bool required;
};

const std::vector<SignalSpec>& signal_specs() {
  static const std::vector<SignalSpec> specs = {
      {Signal::kTime, "time", {"time"}, {{"s", 1.0}, {"ms", 1e-3}}, true},
      {Signal::kAccelerometer, "accelerometer", {"acc_x", "acc_y", "acc_z"},
       {{"m/s^2", 1.0}, {"g", kStandardGravity}}, true},
      {Signal::kGyroscope, "gyroscope", {"gyro_x", "gyro_y", "gyro_z"},
       {{"rad/s", 1.0}, {"deg/s", kPi / 180.0}}, true},
      {Signal::kStrutLength, "strut_length", {"dl_FL", "dl_FR", "dl_RL", "dl_RR"},
       {{"m", 1.0}, {"mm", 1e-3}}, false},
      {Signal::kSpeed, "speed", {"speed"}, {{"m/s", 1.0}, {"km/h", 1.0 / 3.6}}, false},
  };
  return specs;
}

std::string unit_list(const SignalSpec& spec) {
  std::string out;
  for (std::size_t k = 0; k < spec.units.size(); ++k) {
    if (k > 0) out += k + 1 == spec.units.size() ? " or " : ", ";
    out += spec.units[k].unit;
  }
  return out;
}

std::optional<double> scale_of(const SignalSpec& spec, const std::string& unit) {
  for (const UnitScale& u : spec.units)
    if (unit == u.unit) return u.to_si;
  return std::nullopt;
}

std::string all_column_names() {
  std::string out;
  for (const SignalSpec& spec : signal_specs())
    for (const std::string& c : spec.columns) out += (out.empty() ? "" : ", ") + c;
  return out;
}

// Number of samples, columns of the signal and the value of sample r, column c (SI).
std::size_t signal_rows(const SensorLog& log, Signal s) {
  switch (s) {
    case Signal::kTime: return log.time.size();
    case Signal::kAccelerometer: return log.accelerometer.size();
    case Signal::kGyroscope: return log.gyroscope.size();
    case Signal::kStrutLength: return log.strut_length.size();
    case Signal::kSpeed: return log.speed.size();
  }
  return 0;
}

double signal_value(const SensorLog& log, Signal s, std::size_t r, std::size_t c) {
  switch (s) {
    case Signal::kTime: return log.time[r];
    case Signal::kAccelerometer: return log.accelerometer[r][c];
    case Signal::kGyroscope: return log.gyroscope[r][c];
    case Signal::kStrutLength: return log.strut_length[r][c];
    case Signal::kSpeed: return log.speed[r];
  }
  return kNaN;
}

// Sizes the signal's storage to `rows` samples.
void resize_signal(SensorLog* log, Signal s, std::size_t rows) {
  switch (s) {
    case Signal::kTime: log->time.assign(rows, kNaN); break;
    case Signal::kAccelerometer: log->accelerometer.assign(rows, {kNaN, kNaN, kNaN}); break;
    case Signal::kGyroscope: log->gyroscope.assign(rows, {kNaN, kNaN, kNaN}); break;
    case Signal::kStrutLength: log->strut_length.assign(rows, {kNaN, kNaN, kNaN, kNaN}); break;
    case Signal::kSpeed: log->speed.assign(rows, kNaN); break;
  }
}

double& signal_slot(SensorLog* log, Signal s, std::size_t r, std::size_t c) {
  switch (s) {
    case Signal::kTime: return log->time[r];
    case Signal::kAccelerometer: return log->accelerometer[r][c];
    case Signal::kGyroscope: return log->gyroscope[r][c];
    case Signal::kStrutLength: return log->strut_length[r][c];
    case Signal::kSpeed: return log->speed[r];
  }
  return log->time[r];
}

bool signal_present(const SensorLog& log, const SignalSpec& spec) {
  return spec.required || signal_rows(log, spec.signal) > 0;
}

/// Every signal present has one sample per time (std::invalid_argument otherwise).
void require_equal_lengths(const std::string& path, const SensorLog& log) {
  const std::size_t n = log.time.size();
  for (const SignalSpec& spec : signal_specs()) {
    if (!signal_present(log, spec)) continue;
    const std::size_t rows = signal_rows(log, spec.signal);
    if (rows != n) {
      throw std::invalid_argument(path + ": " + std::to_string(rows) + " samples of " +
                                  spec.table + " for " + std::to_string(n) + " times");
    }
  }
}

/// The first sample at which time is not finite or does not increase strictly, and what is
/// wrong with it ("" if all is well).
std::pair<std::size_t, std::string> time_problem(const std::vector<double>& time) {
  for (std::size_t k = 0; k < time.size(); ++k) {
    if (!std::isfinite(time[k])) return {k, "time is not finite"};
    if (k == 0) continue;
    if (time[k] == time[k - 1]) return {k, "duplicate time"};
    if (time[k] < time[k - 1]) return {k, "time goes backwards"};
  }
  return {0, ""};
}

std::string number_text(double v) {
  if (std::isnan(v)) return "nan";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

std::string vector_text(const std::array<double, 3>& v) {
  return "[" + number_text(v[0]) + ", " + number_text(v[1]) + ", " + number_text(v[2]) + "]";
}

using detail::trim;

std::vector<std::string> split(const std::string& line, char separator) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, separator)) out.push_back(trim(cell));
  if (!line.empty() && line.back() == separator) out.push_back("");
  return out;
}

/// A whole-cell decimal number; nullopt if the text is not one.
std::optional<double> parse_number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == nullptr || *end != '\0') return std::nullopt;
  return v;
}

/// "[x, y, z]" with three finite numbers; nullopt otherwise.
std::optional<std::array<double, 3>> parse_vector3(const std::string& text) {
  const std::string t = trim(text);
  if (t.size() < 2 || t.front() != '[' || t.back() != ']') return std::nullopt;
  const std::vector<std::string> parts = split(t.substr(1, t.size() - 2), ',');
  if (parts.size() != 3) return std::nullopt;
  std::array<double, 3> v{};
  for (int k = 0; k < 3; ++k) {
    const std::optional<double> x = parse_number(parts[k]);
    if (!x || !std::isfinite(*x)) return std::nullopt;
    v[k] = *x;
  }
  return v;
}

std::string lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

// ---------------------------------------------------------------------------------------------
// CSV

constexpr const char* kCsvHeaderExample =
    "a header line 'time [s],acc_x [m/s^2],acc_y [m/s^2],acc_z [m/s^2],gyro_x [rad/s],gyro_y "
    "[rad/s],gyro_z [rad/s]' (optionally dl_FL,dl_FR,dl_RL,dl_RR [m], speed [m/s])";

struct CsvColumn {
  const SignalSpec* spec = nullptr;
  std::size_t component = 0;
  double to_si = 1.0;
};

/// Reads one `# key: value` line into the metadata; other '#' lines (no ':') are comments.
void parse_metadata_line(const std::string& file, int line_number, const std::string& body,
                         SensorLog* log, std::vector<std::string>* seen) {
  const auto colon = body.find(':');
  if (colon == std::string::npos) return;
  const std::string key = trim(body.substr(0, colon));
  const std::string value = trim(body.substr(colon + 1));
  for (const std::string& k : *seen) {
    if (k == key) {
      throw ConfigError(file, line_number, key, "metadata key given twice", value,
                        "each key once");
    }
  }
  seen->push_back(key);
  if (key == "vehicle") {
    log->vehicle = value;
    return;
  }
  if (key == "imu_position_m" || key == "imu_rotation_rad") {
    const std::optional<std::array<double, 3>> v = parse_vector3(value);
    if (!v) {
      throw ConfigError(file, line_number, key, "not a vector of three numbers", value,
                        "[x, y, z] with three finite numbers");
    }
    (key == "imu_position_m" ? log->imu.position : log->imu.rotation) = *v;
    log->mounting_given = true;
    return;
  }
  throw ConfigError(file, line_number, key, "unknown metadata key", "'" + key + "'",
                    "vehicle, imu_position_m or imu_rotation_rad");
}

/// The columns of the header line, by position; checks names, units and completeness.
std::vector<CsvColumn> parse_csv_header(const std::string& file, int line_number,
                                        const std::string& line) {
  const std::vector<std::string> cells = split(line, ',');
  std::vector<CsvColumn> columns(cells.size());
  std::vector<std::string> names;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const std::string& cell = cells[c];
    const auto open = cell.find('['), close = cell.rfind(']');
    const bool has_unit = open != std::string::npos && close != std::string::npos && close > open;
    const std::string name = trim(has_unit ? cell.substr(0, open) : cell);
    const std::string unit = has_unit ? trim(cell.substr(open + 1, close - open - 1)) : "";
    for (const SignalSpec& spec : signal_specs()) {
      for (std::size_t k = 0; k < spec.columns.size(); ++k) {
        if (spec.columns[k] == name) columns[c] = {&spec, k, 1.0};
      }
    }
    CsvColumn& col = columns[c];
    if (col.spec == nullptr) {
      throw ConfigError(file, line_number, name.empty() ? "column " + std::to_string(c + 1) : name,
                        "unknown column", "'" + cell + "'", all_column_names());
    }
    for (const std::string& n : names) {
      if (n == name) {
        throw ConfigError(file, line_number, name, "column given twice", "'" + cell + "'",
                          "one column of each name");
      }
    }
    names.push_back(name);
    if (!has_unit) {
      throw ConfigError(file, line_number, name, "column without a unit", "'" + cell + "'",
                        name + " [" + unit_list(*col.spec) + "]");
    }
    const std::optional<double> scale = scale_of(*col.spec, unit);
    if (!scale) {
      throw ConfigError(file, line_number, name, "unknown unit", "[" + unit + "]",
                        unit_list(*col.spec));
    }
    col.to_si = *scale;
  }
  for (const SignalSpec& spec : signal_specs()) {
    std::string missing, present;
    for (const std::string& column : spec.columns) {
      bool here = false;
      for (const std::string& n : names) here = here || n == column;
      (here ? present : missing) += ((here ? present : missing).empty() ? "" : ", ") + column;
    }
    if (missing.empty() || (present.empty() && !spec.required)) continue;
    std::string header_names;
    for (const std::string& n : names) header_names += (header_names.empty() ? "" : ", ") + n;
    throw ConfigError(file, line_number, missing,
                      spec.required ? "the header has no such column"
                                    : "strut length columns incomplete",
                      spec.required ? "columns " + header_names : present + " only",
                      spec.required ? std::string(kCsvHeaderExample)
                                    : "all four of dl_FL, dl_FR, dl_RL, dl_RR or none");
  }
  return columns;
}

std::string render_csv(const std::string& path, const SensorLog& log) {
  if (log.vehicle.find_first_of("\r\n") != std::string::npos) {
    throw std::invalid_argument(path + ": the vehicle name '" + one_line(log.vehicle) +
                                "' has a line break, which a CSV metadata line cannot hold");
  }
  std::string out;
  if (!log.vehicle.empty()) out += "# vehicle: " + log.vehicle + "\n";
  if (log.mounting_given) {
    out += "# imu_position_m: " + vector_text(log.imu.position) + "\n";
    out += "# imu_rotation_rad: " + vector_text(log.imu.rotation) + "\n";
  }
  std::vector<const SignalSpec*> present;
  for (const SignalSpec& spec : signal_specs())
    if (signal_present(log, spec)) present.push_back(&spec);
  std::string header;
  for (const SignalSpec* spec : present)
    for (const std::string& c : spec->columns)
      header += (header.empty() ? "" : ",") + c + " [" + spec->units[0].unit + "]";
  out += header + "\n";
  for (std::size_t r = 0; r < log.time.size(); ++r) {
    std::string row;
    for (const SignalSpec* spec : present)
      for (std::size_t c = 0; c < spec->columns.size(); ++c)
        row += (row.empty() ? "" : ",") + number_text(signal_value(log, spec->signal, r, c));
    out += row + "\n";
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// HDF5

std::string h5_table(const SignalSpec& spec) { return std::string("/log/") + spec.table; }

void write_hdf5_log(const std::string& path, const SensorLog& log) {
  Hdf5Writer w(path);
  w.set_format(kSensorLogFormat, kSensorLogVersion);
  w.set_attribute("/", "vehicle", log.vehicle);
  // As text "[x, y, z]" (%.17g: exact), the form of the CSV metadata line; only if given.
  if (log.mounting_given) {
    w.set_attribute("/", "imu_position_m", vector_text(log.imu.position));
    w.set_attribute("/", "imu_rotation_rad", vector_text(log.imu.rotation));
  }
  const std::size_t n = log.time.size();
  for (const SignalSpec& spec : signal_specs()) {
    if (!signal_present(log, spec)) continue;
    const std::size_t cols = spec.columns.size();
    std::vector<double> flat(n * cols);
    for (std::size_t r = 0; r < n; ++r)
      for (std::size_t c = 0; c < cols; ++c) flat[r * cols + c] = signal_value(log, spec.signal, r, c);
    w.write_table(h5_table(spec), n, cols, flat.data(), spec.columns,
                  std::vector<std::string>(cols, spec.units[0].unit));
  }
  w.commit();
}

std::array<double, 3> h5_vector_attribute(const Hdf5Reader& r, const std::string& name) {
  const std::string text = r.string_attribute("/", name);
  const std::optional<std::array<double, 3>> v = parse_vector3(text);
  if (!v) {
    throw Hdf5Error(r.path(), "/", "attribute \"" + name + "\" is '" + one_line(text) +
                                       "', expected \"[x, y, z]\" with three finite numbers");
  }
  return *v;
}

SensorLog read_hdf5_log(const std::string& path) {
  const Hdf5Reader r(path);
  r.require_format(kSensorLogFormat, kSensorLogVersion);
  SensorLog log;
  log.source = path;
  log.vehicle = r.string_attribute("/", "vehicle");
  for (const char* name : {"imu_position_m", "imu_rotation_rad"}) {
    if (!r.has_attribute("/", name)) continue;
    (std::string(name) == "imu_position_m" ? log.imu.position : log.imu.rotation) =
        h5_vector_attribute(r, name);
    log.mounting_given = true;
  }
  std::size_t n = 0;
  for (const SignalSpec& spec : signal_specs()) {
    const std::string object = h5_table(spec);
    if (!spec.required && !r.has(object)) continue;
    if (!r.has(object)) throw Hdf5Error(path, object, "missing (a required table)");
    const Table t = r.read_table(object);
    if (spec.signal == Signal::kTime) n = t.rows;
    if (t.cols != spec.columns.size() || t.rows != n) {
      throw Hdf5Error(path, object,
                      "shape [" + std::to_string(t.rows) + ", " + std::to_string(t.cols) +
                          "], expected [" + std::to_string(n) + ", " +
                          std::to_string(spec.columns.size()) + "] (one row per time)");
    }
    if (t.columns != spec.columns) {
      std::string expected;
      for (const std::string& c : spec.columns) expected += (expected.empty() ? "" : ", ") + c;
      std::string found;
      for (const std::string& c : t.columns) found += (found.empty() ? "" : ", ") + c;
      throw Hdf5Error(path, object, "columns " + found + ", expected " + expected);
    }
    resize_signal(&log, spec.signal, n);
    for (std::size_t c = 0; c < t.cols; ++c) {
      const std::optional<double> scale = scale_of(spec, t.units[c]);
      if (!scale) {
        throw Hdf5Error(path, object, "column " + t.columns[c] + ": unknown unit '" +
                                          one_line(t.units[c]) + "', expected " +
                                          unit_list(spec));
      }
      for (std::size_t row = 0; row < n; ++row)
        signal_slot(&log, spec.signal, row, c) = t.data[row * t.cols + c] * *scale;
    }
  }
  if (n == 0) throw Hdf5Error(path, "/log/time", "no samples (0 rows)");
  const auto [k, problem] = time_problem(log.time);
  if (!problem.empty()) {
    throw Hdf5Error(path, "/log/time",
                    problem + " at row " + std::to_string(k) + ": " + number_text(log.time[k]) +
                        " s" + (k > 0 ? " after " + number_text(log.time[k - 1]) + " s" : "") +
                        ", expected strictly increasing finite times");
  }
  return log;
}

// ---------------------------------------------------------------------------------------------
// MATLAB (libmatio). Matrices are column-major: element (r, c) of an N x k variable is
// data[c * N + r]. Version 7.3 files are HDF5, so every matio call holds the HDF5 lock.

thread_local std::string g_matio_message;  // matio's last message on this thread

void record_matio_message(int /*log_level*/, char* message) {
  if (message != nullptr) g_matio_message = message;
}

/// Routes matio's messages into g_matio_message instead of stderr (once per process).
void quiet_matio() {
  static std::once_flag once;
  std::call_once(once, [] { Mat_LogInitFunc("ridesense", record_matio_message); });
}

std::string matio_detail() {
  return g_matio_message.empty() ? "" : " (libmatio: " + one_line(g_matio_message) + ")";
}

/// An N x k double matrix variable (copied: matio keeps the pointer until written).
matvar_t* mat_matrix(const char* name, std::size_t rows, std::size_t cols,
                     const std::vector<double>& column_major) {
  std::size_t dims[2] = {rows, cols};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims,
                       const_cast<double*>(column_major.data()), 0);
}

void write_mat_file(const std::string& path, const std::string& temp, const SensorLog& log,
                    MatVersion version) {
  auto fail = [&](const std::string& what) {
    throw std::runtime_error("cannot write the sensor log " + path + ": " + what + matio_detail());
  };
  MatFile mat(Mat_CreateVer(temp.c_str(), nullptr, version == MatVersion::kV73 ? MAT_FT_MAT73
                                                                                : MAT_FT_MAT5));
  if (!mat) fail("cannot create " + temp);
  const std::size_t n = log.time.size();
  for (const SignalSpec& spec : signal_specs()) {
    if (!signal_present(log, spec)) continue;
    const std::size_t cols = spec.columns.size();
    std::vector<double> data(n * cols);
    for (std::size_t r = 0; r < n; ++r)
      for (std::size_t c = 0; c < cols; ++c) data[c * n + r] = signal_value(log, spec.signal, r, c);
    MatVar var(mat_matrix(spec.table, n, cols, data));
    if (!var || Mat_VarWrite(mat.get(), var.get(), MAT_COMPRESSION_NONE) != 0)
      fail(std::string("cannot write variable ") + spec.table);
  }
  const char* fields[] = {"vehicle", "imu_position_m", "imu_rotation_rad", nullptr};
  if (!log.mounting_given) fields[1] = nullptr;  // the struct holds the vehicle only
  std::size_t one[2] = {1, 1};
  MatVar meta(Mat_VarCreateStruct2("metadata", 2, one, fields));
  if (!meta) fail("cannot create the struct metadata");
  std::size_t text_dims[2] = {1, log.vehicle.size()};
  // The struct owns its fields (freed with it); Mat_VarCreate copies the data (opt 0).
  std::string vehicle = log.vehicle;
  Mat_VarSetStructFieldByName(
      meta.get(), "vehicle", 0,
      Mat_VarCreate(nullptr, MAT_C_CHAR, MAT_T_UINT8, 2, text_dims, vehicle.data(), 0));
  if (log.mounting_given) {
    std::vector<double> position(log.imu.position.begin(), log.imu.position.end());
    std::vector<double> rotation(log.imu.rotation.begin(), log.imu.rotation.end());
    Mat_VarSetStructFieldByName(meta.get(), "imu_position_m", 0,
                                mat_matrix(nullptr, 1, 3, position));
    Mat_VarSetStructFieldByName(meta.get(), "imu_rotation_rad", 0,
                                mat_matrix(nullptr, 1, 3, rotation));
  }
  if (Mat_VarWrite(mat.get(), meta.get(), MAT_COMPRESSION_NONE) != 0)
    fail("cannot write the struct metadata");
  if (Mat_Close(mat.release()) != 0) fail("cannot close " + temp);
}

std::string shape_text(const matvar_t* v) {
  std::string out;
  for (int k = 0; k < v->rank; ++k) out += (k > 0 ? " x " : "") + std::to_string(v->dims[k]);
  const char* cls = v->class_type == MAT_C_DOUBLE ? "double"
                    : v->class_type == MAT_C_CHAR ? "char"
                    : v->class_type == MAT_C_STRUCT ? "struct"
                    : v->class_type == MAT_C_CELL ? "cell"
                    : v->class_type == MAT_C_SINGLE ? "single"
                                                    : "non-double";
  return out + " " + cls + (v->isComplex ? " complex" : "");
}

/// A real double variable of `rows` x `cols` (rows 0: any), with its data read.
MatVar read_mat_matrix(const std::string& path, mat_t* mat, const std::string& name,
                       std::size_t rows, std::size_t cols, const std::string& expected) {
  g_matio_message.clear();
  MatVar v(Mat_VarRead(mat, name.c_str()));
  if (!v) return nullptr;
  const bool ok = v->class_type == MAT_C_DOUBLE && !v->isComplex && v->rank == 2 &&
                  v->dims[1] == cols && (rows == 0 || v->dims[0] == rows) &&
                  (v->dims[0] == 0 || v->data != nullptr);
  if (!ok) throw ConfigError(path, 0, name, "wrong shape or class", shape_text(v.get()), expected);
  return v;
}

/// A v5 file is a 128-byte header and then data elements, each an 8-byte tag (type, byte count)
/// and its bytes. libmatio reads the variables it finds and does not notice a file that breaks off
/// after one of them, so a cut file would lose its optional variables silently: walk the tags and
/// refuse an element that runs past the end.
void require_complete_v5(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  constexpr std::size_t kHeaderBytes = 128;
  if (bytes.size() < kHeaderBytes) {
    throw ConfigError(path, 0, kDocumentKeyPath, "truncated MATLAB file",
                      std::to_string(bytes.size()) + " bytes", "a 128-byte header and variables");
  }
  std::uint16_t endian = 0;
  std::memcpy(&endian, bytes.data() + 126, 2);
  const bool swap = endian != (('M' << 8) | 'I');
  auto read_u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    std::memcpy(&v, bytes.data() + at, 4);
    if (swap) v = (v >> 24) | ((v >> 8) & 0xff00u) | ((v << 8) & 0xff0000u) | (v << 24);
    return v;
  };
  std::size_t offset = kHeaderBytes;
  while (offset < bytes.size()) {
    const std::size_t end = offset + 8 + (offset + 8 <= bytes.size() ? read_u32(offset + 4) : 0);
    if (offset + 8 > bytes.size() || end > bytes.size()) {
      throw ConfigError(path, 0, kDocumentKeyPath, "truncated MATLAB file",
                        std::to_string(bytes.size()) + " bytes; the variable at byte " +
                            std::to_string(offset) + " needs " +
                            std::to_string(std::max(end, offset + 8)),
                        "a complete MATLAB v5 or v7.3 .mat file");
    }
    offset = end;  // miMATRIX counts include their padding; miCOMPRESSED (MATLAB's -v7) has none
  }
}

/// A v7.3 file is HDF5 (after a 512-byte user block); libmatio opens one that is cut short and
/// then finds no variables. The project's HDF5 reader checks the file's size against its
/// end-of-file address, so a cut file is reported as such.
void require_complete_v73(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[10] = {};
  in.read(head, sizeof head);
  if (std::string(head, static_cast<std::size_t>(in.gcount())) != "MATLAB 7.3") return;
  try {
    const Hdf5Reader probe(path);
  } catch (const Hdf5Error& e) {
    throw ConfigError(path, 0, kDocumentKeyPath, "truncated or corrupt MATLAB v7.3 file",
                      e.problem(), "a complete MATLAB v5 or v7.3 .mat file");
  }
}

SensorLog read_mat_log(const std::string& path) {
  quiet_matio();
  require_complete_v73(path);  // before the lock: Hdf5Reader takes it itself
  const detail::ApiLock lock;
  g_matio_message.clear();
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw ConfigError(path, 0, kDocumentKeyPath, "cannot read the file",
                      std::filesystem::exists(path, error) ? "not a regular file" : "no such file",
                      "an existing MATLAB .mat file");
  }
  MatFile mat(Mat_Open(path.c_str(), MAT_ACC_RDONLY));
  if (!mat) {
    throw ConfigError(path, 0, kDocumentKeyPath, "not a readable MATLAB file",
                      "a file libmatio cannot open (not MATLAB v5 or v7.3, or cut short)",
                      "a complete MATLAB v5 or v7.3 .mat file");
  }
  if (Mat_GetVersion(mat.get()) == MAT_FT_MAT5) require_complete_v5(path);
  SensorLog log;
  log.source = path;
  std::size_t n = 0;
  for (const SignalSpec& spec : signal_specs()) {
    const std::size_t cols = spec.columns.size();
    const std::string expected =
        (spec.signal == Signal::kTime ? std::string("N x 1") : std::to_string(n) + " x " +
                                                                   std::to_string(cols)) +
        " double (" + spec.table + ": one row per time, SI units)";
    MatVar v = read_mat_matrix(path, mat.get(), spec.table,
                               spec.signal == Signal::kTime ? 0 : n, cols, expected);
    if (!v) {
      // Tell a missing variable from a file that breaks off before it.
      g_matio_message.clear();
      MatVar info(Mat_VarReadInfo(mat.get(), spec.table));
      if (info) {
        throw ConfigError(path, 0, spec.table, "cannot read the variable's data",
                          shape_text(info.get()) + matio_detail(),
                          "a complete .mat file (is it truncated?)");
      }
      if (!spec.required) continue;
      throw ConfigError(path, 0, spec.table, "missing variable (or the file is truncated)",
                        "no variable '" + std::string(spec.table) + "'", expected);
    }
    if (spec.signal == Signal::kTime) n = v->dims[0];
    resize_signal(&log, spec.signal, n);
    const double* data = static_cast<const double*>(v->data);
    for (std::size_t r = 0; r < n; ++r)
      for (std::size_t c = 0; c < cols; ++c) signal_slot(&log, spec.signal, r, c) = data[c * n + r];
  }
  if (n == 0) throw ConfigError(path, 0, "time", "no samples", "0 x 1", "at least one time");
  const auto [k, problem] = time_problem(log.time);
  if (!problem.empty()) {
    throw ConfigError(path, 0, "time(" + std::to_string(k + 1) + ")", problem,
                      number_text(log.time[k]) +
                          (k > 0 ? " after " + number_text(log.time[k - 1]) : std::string()),
                      "strictly increasing finite times [s]");
  }
  MatVar meta(Mat_VarRead(mat.get(), "metadata"));
  if (!meta) return log;
  if (meta->class_type != MAT_C_STRUCT || Mat_VarGetSize(meta.get()) == 0 ||
      meta->rank != 2 || meta->dims[0] * meta->dims[1] != 1) {
    throw ConfigError(path, 0, "metadata", "wrong shape or class", shape_text(meta.get()),
                      "a 1 x 1 struct");
  }
  const unsigned nfields = Mat_VarGetNumberOfFields(meta.get());
  char* const* names = Mat_VarGetStructFieldnames(meta.get());
  for (unsigned f = 0; f < nfields; ++f) {
    const std::string field = names[f] ? names[f] : "";
    const std::string key = "metadata." + field;
    matvar_t* value = Mat_VarGetStructFieldByIndex(meta.get(), f, 0);
    if (field == "vehicle") {
      if (value == nullptr || value->class_type != MAT_C_CHAR || value->rank != 2 ||
          (value->dims[0] > 1 && value->dims[1] > 1)) {
        throw ConfigError(path, 0, key, "wrong shape or class",
                          value ? shape_text(value) : "empty", "a 1 x n char row");
      }
      const std::size_t length = value->dims[0] * value->dims[1];
      if (length > 0 && value->data != nullptr) {
        if (value->data_type == MAT_T_UINT8 || value->data_type == MAT_T_UTF8 ||
            value->data_type == MAT_T_INT8) {
          log.vehicle.assign(static_cast<const char*>(value->data), length);
        } else if (value->data_type == MAT_T_UINT16 || value->data_type == MAT_T_UTF16) {
          const auto* chars = static_cast<const std::uint16_t*>(value->data);
          for (std::size_t c = 0; c < length; ++c) {
            if (chars[c] > 127) {
              throw ConfigError(path, 0, key, "non-ASCII character", "code " +
                                std::to_string(chars[c]), "an ASCII vehicle file name");
            }
            log.vehicle += static_cast<char>(chars[c]);
          }
        }
      }
    } else if (field == "imu_position_m" || field == "imu_rotation_rad") {
      const bool ok = value != nullptr && value->class_type == MAT_C_DOUBLE &&
                      value->data_type == MAT_T_DOUBLE && !value->isComplex && value->rank == 2 &&
                      value->dims[0] * value->dims[1] == 3 && value->data != nullptr;
      if (!ok) {
        throw ConfigError(path, 0, key, "wrong shape or class",
                          value ? shape_text(value) : "empty", "a 1 x 3 double");
      }
      const double* d = static_cast<const double*>(value->data);
      std::array<double, 3>& target =
          field == "imu_position_m" ? log.imu.position : log.imu.rotation;
      for (int k3 = 0; k3 < 3; ++k3) {
        if (!std::isfinite(d[k3])) {
          throw ConfigError(path, 0, key, "not finite", number_text(d[k3]), "finite numbers");
        }
        target[k3] = d[k3];
      }
      log.mounting_given = true;
    } else {
      throw ConfigError(path, 0, key, "unknown metadata field", "'" + field + "'",
                        "vehicle, imu_position_m or imu_rotation_rad");
    }
  }
  return log;
}

std::string temp_name(const std::string& path) {
  static std::mutex counter_mutex;
  static unsigned counter = 0;
  std::lock_guard<std::mutex> guard(counter_mutex);
  return path + "." + std::to_string(::getpid()) + "." + std::to_string(counter++) + ".tmp";
}

}  // namespace

LogContainer log_container_of(const std::string& path) {
  const std::string ext = lower(std::filesystem::path(path).extension().string());
  if (ext == ".csv") return LogContainer::kCsv;
  if (ext == ".h5" || ext == ".hdf5") return LogContainer::kHdf5;
  if (ext == ".mat") return LogContainer::kMat;
  throw ConfigError(path, 0, kDocumentKeyPath, "unknown log container",
                    "extension '" + ext + "'", ".csv, .h5, .hdf5 or .mat");
}

SensorLogCsvParser::SensorLogCsvParser(std::string display_name) : name_(std::move(display_name)) {
  meta_.source = name_;
}

bool SensorLogCsvParser::feed(const std::string& line) {
  const std::string& file = name_;
  const int line_number = ++line_number_;
  const std::string t = trim(line);
  if (t.empty()) return false;
  if (t[0] == '#') {
    if (!has_header()) {
      SensorLog meta = meta_;
      std::vector<std::string> keys = metadata_keys_;
      parse_metadata_line(file, line_number, t.substr(1), &meta, &keys);
      meta_ = std::move(meta);
      metadata_keys_ = std::move(keys);
    }
    return false;
  }
  if (!has_header()) {
    for (const CsvColumn& c : parse_csv_header(file, line_number, t)) {
      columns_.push_back({static_cast<int>(c.spec->signal), c.component, c.to_si,
                          c.spec->columns[c.component]});
      strut_ = strut_ || c.spec->signal == Signal::kStrutLength;
      speed_ = speed_ || c.spec->signal == Signal::kSpeed;
    }
    return false;
  }
  const std::vector<std::string> cells = split(t, ',');
  if (cells.size() != columns_.size()) {
    throw ConfigError(file, line_number, "row", "wrong number of columns",
                      std::to_string(cells.size()) + " in '" + one_line(t) + "'",
                      std::to_string(columns_.size()) + " as in the header");
  }
  SensorLogRow r;
  r.time = kNaN;
  r.accelerometer = {kNaN, kNaN, kNaN};
  r.gyroscope = {kNaN, kNaN, kNaN};
  r.strut_length = {kNaN, kNaN, kNaN, kNaN};
  r.speed = kNaN;
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const Column& col = columns_[c];
    const std::string& name = col.name;
    const std::string& cell = cells[c];
    double value = kNaN;
    if (!cell.empty() && lower(cell) != "nan") {
      const std::optional<double> v = parse_number(cell);
      if (!v) {
        throw ConfigError(file, line_number, name, "not a number", "'" + one_line(cell) + "'",
                          "a decimal number, or empty or nan for a gap");
      }
      if (!std::isfinite(*v)) {
        throw ConfigError(file, line_number, name, "not finite", cell,
                          "a finite number, or empty or nan for a gap");
      }
      value = *v * col.to_si;
    }
    switch (static_cast<Signal>(col.signal)) {
      case Signal::kTime:
        if (std::isnan(value)) {
          throw ConfigError(file, line_number, name, "time missing", "'" + cell + "'",
                            "a finite time in every row (gaps are for the signals only)");
        }
        if (have_time_ && !(value > last_time_)) {
          throw ConfigError(file, line_number, name,
                            value == last_time_ ? "duplicate time" : "time goes backwards",
                            cell + " after " + number_text(last_time_) + " s (line " +
                                std::to_string(time_line_) + ")",
                            "strictly increasing times");
        }
        r.time = value;
        break;
      case Signal::kAccelerometer: r.accelerometer[col.component] = value; break;
      case Signal::kGyroscope: r.gyroscope[col.component] = value; break;
      case Signal::kStrutLength: r.strut_length[col.component] = value; break;
      case Signal::kSpeed: r.speed = value; break;
    }
  }
  row_ = r;
  have_time_ = true;
  last_time_ = r.time;
  time_line_ = line_number;
  return true;
}

SensorLog parse_sensor_log_csv(const std::string& text, const std::string& file) {
  SensorLogCsvParser parser(file);
  std::istringstream in(text);
  std::string line;
  SensorLog log;
  while (std::getline(in, line)) {
    if (!parser.feed(line)) continue;
    const SensorLogRow& r = parser.row();
    log.time.push_back(r.time);
    log.accelerometer.push_back(r.accelerometer);
    log.gyroscope.push_back(r.gyroscope);
    if (parser.has_strut_length()) log.strut_length.push_back(r.strut_length);
    if (parser.has_speed()) log.speed.push_back(r.speed);
  }
  const SensorLog& meta = parser.metadata();
  log.source = file;
  log.vehicle = meta.vehicle;
  log.mounting_given = meta.mounting_given;
  log.imu = meta.imu;
  if (!parser.has_header()) {
    throw ConfigError(file, parser.line_number(), kDocumentKeyPath, "no header line",
                      parser.line_number() == 0 ? "an empty file" : "metadata only", kCsvHeaderExample);
  }
  if (log.time.empty()) {
    throw ConfigError(file, parser.line_number(), "rows", "no samples", "a header only",
                      "at least one row of samples after the header");
  }
  return log;
}

SensorLog read_sensor_log(const std::string& path) {
  switch (log_container_of(path)) {
    case LogContainer::kCsv: return parse_sensor_log_csv(read_config_file(path, "CSV file"), path);
    case LogContainer::kHdf5: return read_hdf5_log(path);
    case LogContainer::kMat: return read_mat_log(path);
  }
  throw std::logic_error("unknown log container");
}

void write_sensor_log(const std::string& path, const SensorLog& log) {
  const LogContainer container = log_container_of(path);
  require_equal_lengths(path, log);
  switch (container) {
    case LogContainer::kCsv: write_file_atomically(path, render_csv(path, log), "sensor log"); return;
    case LogContainer::kHdf5: write_hdf5_log(path, log); return;
    case LogContainer::kMat: write_sensor_log_mat(path, log, MatVersion::kV73); return;
  }
}

void write_sensor_log_mat(const std::string& path, const SensorLog& log, MatVersion version) {
  require_equal_lengths(path, log);
  quiet_matio();
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  const std::string temp = temp_name(path);
  try {
    const detail::ApiLock lock;
    g_matio_message.clear();
    std::filesystem::remove(temp);
    write_mat_file(path, temp, log, version);
    std::filesystem::rename(temp, path);
  } catch (...) {
    std::error_code ignored;
    std::filesystem::remove(temp, ignored);
    throw;
  }
}

}  // namespace ridesense::io
