// Tests of models/reduced.yaml (docs/reduced_model_file.md): a written model reads back bit for
// bit, the write is crash-safe, every kind of bad input is a ConfigError with file, line, key
// path and value, a truncated or corrupted file never crashes the reader, and a model is tied to
// the vehicle config it was fitted to.
#include "io/reduced_model_file.h"

#include <gtest/gtest.h>

#include "yaml_text_edit.h"
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <string>

namespace ridesense::io {
namespace {

namespace fs = std::filesystem;

using reduced::CornerModel;
using reduced::Mat7;
using reduced::ReducedModelParameters;

constexpr const char* kCornerNames[] = {"FL", "FR", "RL", "RR"};

/// A distinct, non-trivial value for every index k (no two fields share a value).
double wave(int k) { return std::sin(1.0 + 0.731 * k); }

/// A full parameter set: every value distinct, physically admissible where the reader checks it,
/// and including the awkward cases of number formatting (negative zero, an exponent-only
/// mantissa, a subnormal, a large power of ten, an integral value).
ReducedModelParameters sample_parameters() {
  ReducedModelParameters p;
  int k = 0;
  for (int i = 0; i < 7; ++i) p.gravity_force[i] = -1000.0 * (1.0 + 0.1 * wave(k++));
  for (int i = 0; i < 7; ++i) p.z_static[i] = 0.3 * wave(k++);
  // Scaled like a vehicle: D^1/2 (I + 0.1 S) D^1/2 with S symmetric in [-1, 1], exactly
  // symmetric and positive definite.
  const double diagonal[7] = {1.0 / 1450, 1.0 / 200, 1.0 / 500, 1.0 / 31.5,
                              1.0 / 31.5, 1.0 / 39.4, 1.0 / 39.4};
  for (int i = 0; i < 7; ++i) {
    for (int j = i; j < 7; ++j) {
      const double s = i == j ? 1.0 + 0.05 * wave(k++) : 0.1 * wave(k++);
      p.inverse_mass_static(i, j) = s * std::sqrt(diagonal[i] * diagonal[j]);
      p.inverse_mass_static(j, i) = p.inverse_mass_static(i, j);
    }
  }
  for (CornerModel& c : p.corners) {
    c.strut_length_static = 0.55 + 0.01 * wave(k++);
    c.wheel_height_static = 0.3 + 0.01 * wave(k++);
    c.roll_lever = 0.7 * wave(k++);
    c.pitch_lever = -1.2 + 0.1 * wave(k++);
    c.motion_ratio = {0.6 + 0.1 * wave(k++), wave(k++), 10 * wave(k++)};
    for (math::Quadratic& q : c.inverse_mass_chassis) {
      q = {1e-3 * wave(k++), 1e-2 * wave(k++), 1e-1 * wave(k++)};
    }
    c.inverse_mass_wheel = {0.03 + 1e-3 * wave(k++), 1e-2 * wave(k++), 0.5 * wave(k++)};
    c.spring_stiffness = 50000 + 1000 * wave(k++);
    c.spring_damping = 3000 + 100 * wave(k++);
    c.spring_natural_length = 0.62 + 0.01 * wave(k++);
    c.tyre_stiffness = 210000 + 1000 * wave(k++);
    c.tyre_damping = 500 + 10 * wave(k++);
    c.tyre_unloaded_radius = 0.3 + 0.001 * wave(k++);
    for (double& coefficient : c.constraint.c) coefficient = wave(k++);
    c.constraint_residual_variance = 1e-8 * (1.5 + wave(k++));
  }
  p.corners[1].roll_lever = -0.0;
  p.corners[2].spring_stiffness = 50000;
  p.corners[3].constraint.c[7] = 1e-5;
  p.corners[3].constraint.c[8] = 1e-310;  // subnormal
  p.corners[0].constraint.c[9] = 1e20;
  return p;
}

FitProvenance sample_provenance(const std::string& vehicle_hash = "0123456789abcdef") {
  FitProvenance f;
  f.vehicle_path = "configs/vehicle: \"paper\" #1.yaml";  // YAML-special characters
  f.vehicle_hash = vehicle_hash;
  f.tool_version = RIDESENSE_VERSION;
  f.travel_min = -0.0812345;
  f.travel_max = 0.0798765;
  f.travel_points = 41;
  f.constraint_heave = 0.0512;
  f.constraint_roll = 0.0523;
  f.constraint_pitch = 0.0434;
  f.constraint_wheel = 0.0645;
  f.constraint_samples = 2000;
  f.constraint_seed = std::numeric_limits<std::uint64_t>::max();
  int k = 500;
  for (FitProvenance::CornerResiduals& r : f.residuals) {
    r.motion_ratio_rms = 1e-4 * (1.5 + wave(k++));
    r.motion_ratio_max = 3e-4 * (1.5 + wave(k++));
    for (int m = 0; m < 4; ++m) {
      r.inverse_mass_rms[m] = 1e-6 * (1.5 + wave(k++));
      r.inverse_mass_max[m] = 3e-6 * (1.5 + wave(k++));
    }
    r.constraint_rms = 1e-5 * (1.5 + wave(k++));
    r.constraint_max = 3e-5 * (1.5 + wave(k++));
  }
  f.residuals[2].constraint_max = 0.0;
  return f;
}

std::uint64_t bits(double value) {
  std::uint64_t out = 0;
  std::memcpy(&out, &value, sizeof out);
  return out;
}

/// Bit-exact equality (tells 0 from -0), with the field named on failure.
void expect_bits(double expected, double actual, const std::string& field) {
  EXPECT_EQ(bits(expected), bits(actual))
      << field << ": expected " << expected << ", got " << actual;
}

void expect_same_quadratic(const math::Quadratic& e, const math::Quadratic& a,
                           const std::string& field) {
  expect_bits(e.c0, a.c0, field + ".c0");
  expect_bits(e.c1, a.c1, field + ".c1");
  expect_bits(e.c2, a.c2, field + ".c2");
}

void expect_same_parameters(const ReducedModelParameters& e, const ReducedModelParameters& a) {
  for (int i = 0; i < 7; ++i) {
    expect_bits(e.gravity_force[i], a.gravity_force[i], "gravity_force[" + std::to_string(i) + "]");
    expect_bits(e.z_static[i], a.z_static[i], "z_static[" + std::to_string(i) + "]");
    for (int j = 0; j < 7; ++j) {
      expect_bits(e.inverse_mass_static(i, j), a.inverse_mass_static(i, j),
                  "inverse_mass_static(" + std::to_string(i) + "," + std::to_string(j) + ")");
    }
  }
  for (int i = 0; i < 4; ++i) {
    const CornerModel& ec = e.corners[i];
    const CornerModel& ac = a.corners[i];
    const std::string name = std::string("corner ") + kCornerNames[i] + ".";
    expect_bits(ec.strut_length_static, ac.strut_length_static, name + "strut_length_static");
    expect_bits(ec.wheel_height_static, ac.wheel_height_static, name + "wheel_height_static");
    expect_bits(ec.roll_lever, ac.roll_lever, name + "roll_lever");
    expect_bits(ec.pitch_lever, ac.pitch_lever, name + "pitch_lever");
    expect_same_quadratic(ec.motion_ratio, ac.motion_ratio, name + "motion_ratio");
    for (int k = 0; k < 3; ++k) {
      expect_same_quadratic(ec.inverse_mass_chassis[k], ac.inverse_mass_chassis[k],
                            name + "inverse_mass_chassis[" + std::to_string(k) + "]");
    }
    expect_same_quadratic(ec.inverse_mass_wheel, ac.inverse_mass_wheel,
                          name + "inverse_mass_wheel");
    expect_bits(ec.spring_stiffness, ac.spring_stiffness, name + "spring_stiffness");
    expect_bits(ec.spring_damping, ac.spring_damping, name + "spring_damping");
    expect_bits(ec.spring_natural_length, ac.spring_natural_length, name + "spring_natural_length");
    expect_bits(ec.tyre_stiffness, ac.tyre_stiffness, name + "tyre_stiffness");
    expect_bits(ec.tyre_damping, ac.tyre_damping, name + "tyre_damping");
    expect_bits(ec.tyre_unloaded_radius, ac.tyre_unloaded_radius, name + "tyre_unloaded_radius");
    for (std::size_t k = 0; k < ec.constraint.c.size(); ++k) {
      expect_bits(ec.constraint.c[k], ac.constraint.c[k],
                  name + "constraint.c[" + std::to_string(k) + "]");
    }
    expect_bits(ec.constraint_residual_variance, ac.constraint_residual_variance,
                name + "constraint_residual_variance");
  }
}

void expect_same_provenance(const FitProvenance& e, const FitProvenance& a) {
  EXPECT_EQ(e.vehicle_path, a.vehicle_path);
  EXPECT_EQ(e.vehicle_hash, a.vehicle_hash);
  EXPECT_EQ(e.tool_version, a.tool_version);
  expect_bits(e.travel_min, a.travel_min, "travel_min");
  expect_bits(e.travel_max, a.travel_max, "travel_max");
  EXPECT_EQ(e.travel_points, a.travel_points);
  expect_bits(e.constraint_heave, a.constraint_heave, "constraint_heave");
  expect_bits(e.constraint_roll, a.constraint_roll, "constraint_roll");
  expect_bits(e.constraint_pitch, a.constraint_pitch, "constraint_pitch");
  expect_bits(e.constraint_wheel, a.constraint_wheel, "constraint_wheel");
  EXPECT_EQ(e.constraint_samples, a.constraint_samples);
  EXPECT_EQ(e.constraint_seed, a.constraint_seed);
  for (int i = 0; i < 4; ++i) {
    const auto& er = e.residuals[i];
    const auto& ar = a.residuals[i];
    const std::string name = std::string("residuals ") + kCornerNames[i] + ".";
    expect_bits(er.motion_ratio_rms, ar.motion_ratio_rms, name + "motion_ratio_rms");
    expect_bits(er.motion_ratio_max, ar.motion_ratio_max, name + "motion_ratio_max");
    for (int m = 0; m < 4; ++m) {
      expect_bits(er.inverse_mass_rms[m], ar.inverse_mass_rms[m],
                  name + "inverse_mass_rms[" + std::to_string(m) + "]");
      expect_bits(er.inverse_mass_max[m], ar.inverse_mass_max[m],
                  name + "inverse_mass_max[" + std::to_string(m) + "]");
    }
    expect_bits(er.constraint_rms, ar.constraint_rms, name + "constraint_rms");
    expect_bits(er.constraint_max, ar.constraint_max, name + "constraint_max");
  }
}

std::string read_text(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  EXPECT_TRUE(stream) << path;
  return std::string((std::istreambuf_iterator<char>(stream)), std::istreambuf_iterator<char>());
}

using namespace ridesense::io::testing;  // fixture-editing helpers (yaml_text_edit.h)
/// Text that reads back as exactly `value`.
std::string exact(double value) {
  char buffer[40];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  return buffer;
}

/// The ConfigError thrown by `read` (a failed expectation if none is thrown).
ConfigError error_of(const std::function<void()>& read) {
  try {
    read();
  } catch (const ConfigError& error) {
    return error;
  }
  ADD_FAILURE() << "no ConfigError thrown";
  return ConfigError("", 0, "", "", "", "");
}

class ReducedModelFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = fs::temp_directory_path() /
              ("ridesense_reduced_model_file_test_" + std::to_string(::getpid()) + "_" +
               info->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
    good_text_ = reduced_model_text(sample_parameters(), sample_provenance());
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(folder_, ec);
  }

  std::string path(const std::string& name) const { return (folder_ / name).string(); }

  /// Writes `text` to a file and expects reading it to fail at `line` and `key_path`, with
  /// `value` in the reported value and `problem` in the problem.
  void expect_bad(const std::string& text, int line, const std::string& key_path,
                  const std::string& value, const std::string& problem = "") {
    const std::string file = path("bad_reduced.yaml");
    write_text(file, text);
    const ConfigError error = error_of([&] { read_reduced_model_file(file); });
    const std::string what = error.what();
    const std::string prefix = file + ":" + std::to_string(line) + ": " + key_path + ": ";
    EXPECT_EQ(what.rfind(prefix, 0), 0u) << "expected prefix '" << prefix << "' in: " << what;
    EXPECT_EQ(error.file(), file);
    EXPECT_EQ(error.line(), line) << what;
    EXPECT_EQ(error.key_path(), key_path) << what;
    EXPECT_NE(error.got().find(value), std::string::npos)
        << "value '" << value << "' not in got '" << error.got() << "': " << what;
    EXPECT_NE(error.problem().find(problem), std::string::npos)
        << "problem '" << problem << "' not in: " << what;
    EXPECT_FALSE(error.expected().empty()) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }

  /// Offset of the block of corner `corner` in the good text.
  std::size_t corner_start(const std::string& corner) const {
    const std::size_t at = good_text_.find("\n  " + corner + ":\n");
    EXPECT_NE(at, std::string::npos) << corner;
    return at;
  }
  /// Line of `needle` inside the block of corner `corner` of the good text.
  int corner_line(const std::string& corner, const std::string& needle) const {
    return line_containing(good_text_, needle, corner_start(corner));
  }

  fs::path folder_;
  std::string good_text_;
};

// ---------------------------------------------------------------------------------------------
// Round trip and writing

TEST_F(ReducedModelFileTest, RoundTripIsBitExact) {
  const ReducedModelParameters parameters = sample_parameters();
  const FitProvenance provenance = sample_provenance();
  const std::string file = path("models/sub/reduced.yaml");  // parents do not exist yet
  write_reduced_model_file(file, parameters, provenance);

  const ReducedModelFile read = read_reduced_model_file(file);
  expect_same_parameters(parameters, read.parameters);
  expect_same_provenance(provenance, read.provenance);
  EXPECT_EQ(read.path, file);
  EXPECT_EQ(read.text, read_text(file));
  EXPECT_EQ(read.text, good_text_);
  EXPECT_EQ(read.hash, config_hash(read.text));
  EXPECT_EQ(read.hash.size(), 16u);
  EXPECT_FALSE(fs::exists(file + ".tmp"));
  for (const auto& entry : fs::directory_iterator(fs::path(file).parent_path())) {
    EXPECT_EQ(entry.path().filename(), "reduced.yaml") << "stray file " << entry.path();
  }
}

TEST_F(ReducedModelFileTest, WrittenFileExplainsItself) {
  EXPECT_EQ(good_text_.rfind("# ridesense fitted reduced-order model", 0), 0u);
  EXPECT_NE(good_text_.find("fitmodel"), std::string::npos);
  EXPECT_NE(good_text_.find("docs/reduced_model_file.md"), std::string::npos);
  EXPECT_NE(good_text_.find("format: ridesense-reduced-model\nversion: 1\n"), std::string::npos);
  // Exponent-only mantissas get a point so that YAML 1.1 readers (PyYAML) see a number.
  EXPECT_NE(good_text_.find("1.0e-05"), std::string::npos);
  EXPECT_NE(good_text_.find("1.0e+20"), std::string::npos);
  EXPECT_NE(good_text_.find("stiffness_npm: 50000,"), std::string::npos);
}

TEST_F(ReducedModelFileTest, OverwritesAnExistingFile) {
  const std::string file = path("reduced.yaml");
  write_text(file, "old content\n");
  write_reduced_model_file(file, sample_parameters(), sample_provenance());
  EXPECT_EQ(read_text(file), good_text_);
  EXPECT_FALSE(fs::exists(file + ".tmp"));
}

TEST_F(ReducedModelFileTest, InvalidModelIsNotWritten) {
  const std::string file = path("reduced.yaml");
  write_reduced_model_file(file, sample_parameters(), sample_provenance());

  ReducedModelParameters bad = sample_parameters();
  bad.corners[2].tyre_stiffness = std::nan("");
  try {
    write_reduced_model_file(file, bad, sample_provenance());
    ADD_FAILURE() << "no exception for a NaN tyre stiffness";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("corners.RL.tyre.stiffness_npm"), std::string::npos)
        << error.what();
  }
  FitProvenance bad_provenance = sample_provenance();
  bad_provenance.vehicle_hash = "not-a-hash";
  EXPECT_THROW(write_reduced_model_file(file, sample_parameters(), bad_provenance),
               std::invalid_argument);
  // The existing good file is untouched and no temporary is left.
  EXPECT_EQ(read_text(file), good_text_);
  EXPECT_FALSE(fs::exists(file + ".tmp"));
}

TEST_F(ReducedModelFileTest, UnwritablePathIsAnError) {
  write_text(path("a_file"), "x");
  EXPECT_THROW(
      write_reduced_model_file(path("a_file/reduced.yaml"), sample_parameters(),
                               sample_provenance()),
      std::runtime_error);
  EXPECT_THROW(write_reduced_model_file(folder_.string(), sample_parameters(),
                                        sample_provenance()),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(folder_.string() + ".tmp"));
}

// ---------------------------------------------------------------------------------------------
// Bad input

TEST_F(ReducedModelFileTest, MissingFileAndFolder) {
  const std::string missing = path("nope.yaml");
  const ConfigError error = error_of([&] { read_reduced_model_file(missing); });
  EXPECT_EQ(error.file(), missing);
  EXPECT_EQ(error.key_path(), kDocumentKeyPath);
  const ConfigError folder_error = error_of([&] { read_reduced_model_file(folder_.string()); });
  EXPECT_EQ(folder_error.key_path(), kDocumentKeyPath);
}

TEST_F(ReducedModelFileTest, FormatAndVersion) {
  const int format_line = line_containing(good_text_, "format:");
  const int version_line = line_containing(good_text_, "version:");
  expect_bad(replaced(good_text_, "format: ridesense-reduced-model", "format: ridesense-vehicle"),
             format_line, "format", "ridesense-vehicle", "wrong file format");
  expect_bad(replaced(good_text_, "version: 1\n", "version: 2\n"), version_line, "version", "2",
             "unsupported version");
  expect_bad(replaced(good_text_, "version: 1\n", "version: one\n"), version_line, "version",
             "one", "not an integer");
  expect_bad(without_line(good_text_, "format:"), version_line - 1, "format", "nothing",
             "missing required key");
  expect_bad("- just\n- a list\n", 1, kDocumentKeyPath, "a sequence", "not a map");
}


TEST_F(ReducedModelFileTest, UnknownKeys) {
  const int version_line = line_containing(good_text_, "version:");
  expect_bad(with_line_before(good_text_, "provenance:", "extra_key: 1"), version_line + 1,
             "extra_key", "extra_key", "unknown key");
  expect_bad(with_line_before(good_text_, "    motion_ratio:", "    mass_kg: 3", corner_start("FR")),
             corner_line("FR", "    motion_ratio:"), "corners.FR.mass_kg", "mass_kg",
             "unknown key");
  expect_bad(replaced(good_text_, "spring: {stiffness_npm:", "spring: {stiffness_nm:"),
             corner_line("FL", "    spring:"), "corners.FL.spring.stiffness_nm", "stiffness_nm",
             "unknown key");
  expect_bad(replaced(good_text_, "\n  RR:\n", "\n  RX:\n"), corner_line("RR", "  RR:"),
             "corners.RX", "RX", "unknown key");
  expect_bad(replaced(good_text_, "  travel_sweep: {min_m:", "  travel_sweep: {minimum_m:"),
             line_containing(good_text_, "  travel_sweep:"), "provenance.travel_sweep.minimum_m",
             "minimum_m", "unknown key");
}

TEST_F(ReducedModelFileTest, DuplicateKeys) {
  const int version_line = line_containing(good_text_, "version:");
  expect_bad(with_line_before(good_text_, "provenance:", "version: 1"), version_line + 1,
             "version", "first at line " + std::to_string(version_line), "duplicate key");
  expect_bad(
      with_line_before(good_text_, "    motion_ratio:", "    roll_lever_m: 0.5", corner_start("RL")),
      corner_line("RL", "    motion_ratio:"), "corners.RL.roll_lever_m",
      "first at line " + std::to_string(corner_line("RL", "    roll_lever_m:")), "duplicate key");
  expect_bad(with_line_before(good_text_, "  RR:", "  FL: {}"), corner_line("RR", "  RR:"),
             "corners.FL", "first at line", "duplicate key");
  expect_bad(replaced(good_text_, "{rms: ", "{rms: 1, rms: "),
             corner_line("FL", "      motion_ratio: {rms"), "corners.FL.residuals.motion_ratio.rms",
             "rms again", "duplicate key");
}

TEST_F(ReducedModelFileTest, MissingKeys) {
  const int format_line = line_containing(good_text_, "format:");
  expect_bad(without_line(good_text_, "wheel_height_static_m:"),
             corner_line("FL", "    strut_length_static_m:"), "corners.FL.wheel_height_static_m",
             "nothing", "missing required key");
  expect_bad(without_line(good_text_, "z_static: ["), format_line, "z_static", "nothing",
             "missing required key");
  expect_bad(without_line(good_text_, "  tool_version:"),
             line_containing(good_text_, "  vehicle_path:"), "provenance.tool_version", "nothing",
             "missing required key");
  expect_bad(without_line(good_text_, "      constraint: {rms", corner_start("RR")),
             corner_line("RR", "      motion_ratio: {rms"), "corners.RR.residuals.constraint",
             "nothing", "missing required key");
  const std::string no_stiffness = replaced(
      with_value(good_text_, "tyre: {stiffness_npm: ", "STIFF"), "stiffness_npm: STIFF, ", "");
  expect_bad(no_stiffness, corner_line("FL", "    tyre:"), "corners.FL.tyre.stiffness_npm",
             "nothing", "missing required key");
  // A whole corner (RR, the last block): missing, or replaced by a misspelt one.
  const std::string without_rr = good_text_.substr(0, corner_start("RR") + 1);
  expect_bad(without_rr, corner_line("FL", "  FL:"), "corners.RR", "nothing",
             "missing required key");
  expect_bad(without_rr + "  RL_copy: {}\n", corner_line("RR", "  RR:"), "corners.RL_copy",
             "RL_copy", "unknown key");
}

TEST_F(ReducedModelFileTest, WrongTypes) {
  const int sweep_line = line_containing(good_text_, "  travel_sweep:");
  expect_bad(with_value(good_text_, "points: ", "many"), sweep_line,
             "provenance.travel_sweep.points", "many", "not an integer");
  expect_bad(with_value(good_text_, "points: ", "4.5"), sweep_line,
             "provenance.travel_sweep.points", "4.5", "not an integer");
  expect_bad(with_list_item(good_text_, "gravity_force:", 2, "abc"),
             line_containing(good_text_, "gravity_force:"), "gravity_force[2]", "abc",
             "not a number");
  expect_bad(with_list_item(good_text_, "z_static:", 0, "\"0.1\""),
             line_containing(good_text_, "z_static:"), "z_static[0]", "\"0.1\"", "not a number");
  expect_bad(with_line(good_text_, "    motion_ratio:", "    motion_ratio: {c0: 1}"),
             corner_line("FL", "    motion_ratio:"), "corners.FL.motion_ratio", "a map",
             "not a sequence");
  expect_bad(with_line(good_text_, "  vehicle_path:", "  vehicle_path: [a, b]"),
             line_containing(good_text_, "  vehicle_path:"), "provenance.vehicle_path",
             "a sequence of 2 items", "not a string");
  expect_bad(with_value(good_text_, "seed: ", "-1"),
             line_containing(good_text_, "  constraint_domain:"), "provenance.constraint_domain.seed",
             "-1", "not an integer");
  expect_bad(with_line(good_text_, "  # theta", "  - 5  # theta"),
             line_containing(good_text_, "  # theta"), "inverse_mass_static[2]", "5",
             "not a sequence");
  expect_bad(with_line(good_text_, "    spring:", "    spring: 50000", corner_start("RR")),
             corner_line("RR", "    spring:"), "corners.RR.spring", "50000", "not a map");
  expect_bad(with_line(good_text_, "      coefficients:", "      coefficients:",
                       corner_start("FR")),
             corner_line("FR", "      coefficients:"), "corners.FR.constraint.coefficients",
             "null", "not a sequence");
}

TEST_F(ReducedModelFileTest, NonFiniteNumbers) {
  expect_bad(with_list_item(good_text_, "z_static:", 1, ".nan"),
             line_containing(good_text_, "z_static:"), "z_static[1]", ".nan", "not finite");
  expect_bad(with_list_item(good_text_, "      coefficients:", 14, ".inf", corner_start("RR")),
             corner_line("RR", "      coefficients:"), "corners.RR.constraint.coefficients[14]",
             ".inf", "not finite");
  expect_bad(with_list_item(good_text_, "      coefficients:", 3, "1e999", corner_start("RR")),
             corner_line("RR", "      coefficients:"), "corners.RR.constraint.coefficients[3]",
             "1e999", "out of range");
  expect_bad(with_list_item(good_text_, "  # z_RR", 6, "-.inf"),
             line_containing(good_text_, "  # z_RR"), "inverse_mass_static[6][6]", "-.inf",
             "not finite");
  expect_bad(with_value(good_text_, "residual_variance_m2: ", ".NaN"),
             corner_line("FL", "      residual_variance_m2:"),
             "corners.FL.constraint.residual_variance_m2", ".NaN", "not finite");
}

TEST_F(ReducedModelFileTest, WrongLengths) {
  const int gravity_line = line_containing(good_text_, "gravity_force:");
  expect_bad(with_list_item(good_text_, "gravity_force:", 6, ""), gravity_line, "gravity_force",
             "a sequence of 6 items", "wrong number of items");
  expect_bad(with_list_item(good_text_, "gravity_force:", 0, "1, 2"), gravity_line,
             "gravity_force", "a sequence of 8 items", "wrong number of items");
  expect_bad(without_line(good_text_, "  # z_RR"), line_containing(good_text_, "  # z_CG"),
             "inverse_mass_static", "a sequence of 6 items", "wrong number of rows");
  expect_bad(with_list_item(good_text_, "  # phi", 3, ""), line_containing(good_text_, "  # phi"),
             "inverse_mass_static[1]", "a sequence of 6 items", "wrong number of items");
  expect_bad(with_list_item(good_text_, "    motion_ratio:", 2, "", corner_start("FR")),
             corner_line("FR", "    motion_ratio:"), "corners.FR.motion_ratio",
             "a sequence of 2 items", "wrong number of items");
  expect_bad(with_list_item(good_text_, "      theta:", 0, "1, 2", corner_start("RL")),
             corner_line("RL", "      theta:"), "corners.RL.inverse_mass_chassis.theta",
             "a sequence of 4 items", "wrong number of items");
  expect_bad(with_list_item(good_text_, "      coefficients:", 5, "", corner_start("RR")),
             corner_line("RR", "      coefficients:"), "corners.RR.constraint.coefficients",
             "a sequence of 14 items", "wrong number of items");
  expect_bad(with_line(good_text_, "z_static:", "z_static: []"),
             line_containing(good_text_, "z_static:"), "z_static", "a sequence of 0 items",
             "wrong number of items");
}

TEST_F(ReducedModelFileTest, InverseMassMustBeSymmetric) {
  const Mat7 m = sample_parameters().inverse_mass_static;
  const int phi_line = line_containing(good_text_, "  # phi");
  expect_bad(with_list_item(good_text_, "  # phi", 4, exact(m(1, 4) * 1.01)), phi_line,
             "inverse_mass_static[1][4]", "at [4][1]", "not symmetric");
  // Rows after the one of the entry: the entry above the diagonal is the one reported.
  expect_bad(with_list_item(good_text_, "  # z_RL", 0, exact(m(5, 0) * 0.99)),
             line_containing(good_text_, "  # z_CG"), "inverse_mass_static[0][5]", "at [5][0]",
             "not symmetric");
  // Within the tolerance (1e-12 relative): accepted as written.
  const double nearly = m(1, 4) * (1 + 1e-12);
  ASSERT_NE(nearly, m(1, 4));
  const ReducedModelFile read = read_reduced_model_from_string(
      with_list_item(good_text_, "  # phi", 4, exact(nearly)), "nearly.yaml");
  expect_bits(nearly, read.parameters.inverse_mass_static(1, 4), "inverse_mass_static(1,4)");
}

TEST_F(ReducedModelFileTest, InverseMassMustBePositiveDefinite) {
  const Mat7 m = sample_parameters().inverse_mass_static;
  // All diagonal entries positive, but a coupling larger than the diagonal allows.
  const std::string coupling = exact(10 * std::sqrt(m(0, 0) * m(3, 3)));
  const std::string coupled = with_list_item(
      with_list_item(good_text_, "  # z_CG", 3, coupling), "  # z_FL", 0, coupling);
  expect_bad(coupled, line_containing(good_text_, "  # z_FL"), "inverse_mass_static[3][3]",
             "Cholesky pivot 3 (z_FL)", "not positive definite");
  expect_bad(with_list_item(good_text_, "  # z_RL", 5, exact(-m(5, 5))),
             line_containing(good_text_, "  # z_RL"), "inverse_mass_static[5][5]",
             "Cholesky pivot 5 (z_RL)", "not positive definite");
}

TEST_F(ReducedModelFileTest, RangesOfPhysicalValues) {
  const std::size_t rr = corner_start("RR");
  expect_bad(with_value(good_text_, "spring: {stiffness_npm: ", "0"),
             corner_line("FL", "    spring:"), "corners.FL.spring.stiffness_npm", "0",
             "must be > 0");
  expect_bad(with_value(good_text_, "tyre: {stiffness_npm: ", "-5", rr),
             corner_line("RR", "    tyre:"), "corners.RR.tyre.stiffness_npm", "-5", "must be > 0");
  expect_bad(with_value(good_text_, "damping_nspm: ", "-1", corner_start("FR")),
             corner_line("FR", "    spring:"), "corners.FR.spring.damping_nspm", "-1",
             "must be >= 0");
  expect_bad(with_value(good_text_, "natural_length_m: ", "0"), corner_line("FL", "    spring:"),
             "corners.FL.spring.natural_length_m", "0", "must be > 0");
  expect_bad(with_value(good_text_, "unloaded_radius_m: ", "-0.3", rr),
             corner_line("RR", "    tyre:"), "corners.RR.tyre.unloaded_radius_m", "-0.3",
             "must be > 0");
  expect_bad(with_value(good_text_, "strut_length_static_m: ", "0", rr),
             corner_line("RR", "    strut_length_static_m:"), "corners.RR.strut_length_static_m",
             "0", "must be > 0");
  expect_bad(with_value(good_text_, "residual_variance_m2: ", "-1e-06", corner_start("RL")),
             corner_line("RL", "      residual_variance_m2:"),
             "corners.RL.constraint.residual_variance_m2", "-1e-06", "must be >= 0");
  const std::size_t rl_residuals = good_text_.find("    residuals:", corner_start("RL"));
  expect_bad(with_value(good_text_, "phi: {rms: ", "-1", rl_residuals),
             line_containing(good_text_, "        phi: {rms", rl_residuals),
             "corners.RL.residuals.inverse_mass_chassis.phi.rms", "-1", "must be >= 0");
  // Zero dampings are allowed.
  const ReducedModelFile zero_damping = read_reduced_model_from_string(
      with_value(with_value(good_text_, "damping_nspm: ", "0"), "damping_nspm: ", "0",
                 good_text_.find("    tyre:")),
      "zero_damping.yaml");
  EXPECT_EQ(zero_damping.parameters.corners[0].spring_damping, 0.0);
  EXPECT_EQ(zero_damping.parameters.corners[0].tyre_damping, 0.0);
}

TEST_F(ReducedModelFileTest, FitDomain) {
  const int sweep_line = line_containing(good_text_, "  travel_sweep:");
  const int domain_line = line_containing(good_text_, "  constraint_domain:");
  expect_bad(with_value(good_text_, "max_m: ", "-0.1"), sweep_line,
             "provenance.travel_sweep.max_m", "-0.1", "must be > min_m");
  expect_bad(with_value(good_text_, "points: ", "1"), sweep_line, "provenance.travel_sweep.points",
             "1", "too few points");
  expect_bad(with_value(good_text_, "samples: ", "14"), domain_line,
             "provenance.constraint_domain.samples", "14", "too few samples");
  expect_bad(with_value(good_text_, "heave_m: ", "0"), domain_line,
             "provenance.constraint_domain.heave_m", "0", "must be > 0");
  expect_bad(with_value(good_text_, "seed: ", "18446744073709551616"), domain_line,
             "provenance.constraint_domain.seed", "18446744073709551616", "out of range");
}

TEST_F(ReducedModelFileTest, VehicleHashMustBeAConfigHash) {
  const int hash_line = line_containing(good_text_, "  vehicle_hash:");
  const std::string key = "provenance.vehicle_hash";
  expect_bad(with_value(good_text_, "vehicle_hash: ", "\"0123\""), hash_line, key, "0123",
             "not a config hash");
  expect_bad(with_value(good_text_, "vehicle_hash: ", "\"0123456789ABCDEF\""), hash_line, key,
             "0123456789ABCDEF", "not a config hash");
  expect_bad(with_value(good_text_, "vehicle_hash: ", "\"0123456789abcdef0\""), hash_line, key,
             "0123456789abcdef0", "not a config hash");
  expect_bad(with_value(good_text_, "vehicle_hash: ", "\"0123456789abcdeg\""), hash_line, key,
             "0123456789abcdeg", "not a config hash");
  // A plain (unquoted) hash is the same string.
  const ReducedModelFile plain = read_reduced_model_from_string(
      with_value(good_text_, "vehicle_hash: ", "0123456789abcdef"), "plain.yaml");
  EXPECT_EQ(plain.provenance.vehicle_hash, "0123456789abcdef");
}

TEST_F(ReducedModelFileTest, TruncatedFileIsACleanError) {
  const std::string file = path("truncated.yaml");
  write_text(file, good_text_.substr(0, good_text_.size() / 2));
  const ConfigError half = error_of([&] { read_reduced_model_file(file); });
  EXPECT_EQ(half.file(), file);
  // Every shorter prefix (dropping at least the final "}\n") is an error, never a crash or
  // another exception type.
  for (std::size_t size = 0; size + 1 < good_text_.size(); size += 17) {
    try {
      read_reduced_model_from_string(good_text_.substr(0, size), "prefix.yaml");
      ADD_FAILURE() << "a prefix of " << size << " bytes was accepted";
    } catch (const ConfigError& error) {
      EXPECT_EQ(error.file(), "prefix.yaml");
    }
  }
}

TEST_F(ReducedModelFileTest, CorruptFileNeverCrashes) {
  // Each byte replaced by characters that derail YAML; any outcome but a ConfigError or a
  // successful read (of a still-valid document) fails the test by escaping as an exception.
  const char kCorruptions[] = {'\0', '\xff', '{', '[', ':', '\'', '"', '&', '*', '!', '\t', '-'};
  int errors = 0;
  for (std::size_t at = 0; at < good_text_.size(); at += 23) {
    std::string text = good_text_;
    text[at] = kCorruptions[at % sizeof kCorruptions];
    try {
      read_reduced_model_from_string(text, "corrupt.yaml");
    } catch (const ConfigError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 0);
  const ConfigError binary = error_of(
      [&] { read_reduced_model_from_string(std::string("\x89HDF\r\n\x1a\n\0\0\0", 11), "x.h5"); });
  EXPECT_EQ(binary.file(), "x.h5");
}

// ---------------------------------------------------------------------------------------------
// Vehicle match

TEST_F(ReducedModelFileTest, ModelMustMatchItsVehicle) {
  const LoadedVehicle vehicle =
      load_vehicle(std::string(RIDESENSE_SOURCE_DIR) + "/configs/vehicle.yaml");
  const std::string file = path("reduced.yaml");
  write_reduced_model_file(file, sample_parameters(), sample_provenance(vehicle.hash));
  EXPECT_TRUE(check_model_matches_vehicle(read_reduced_model_file(file), vehicle, false));

  const std::string other_hash = "fedcba9876543210";
  ASSERT_NE(other_hash, vehicle.hash);
  write_reduced_model_file(file, sample_parameters(), sample_provenance(other_hash));
  const ReducedModelFile model = read_reduced_model_file(file);
  const ConfigError error =
      error_of([&] { check_model_matches_vehicle(model, vehicle, /*allow_mismatch=*/false); });
  const std::string what = error.what();
  EXPECT_EQ(error.file(), file);
  EXPECT_EQ(error.line(), line_containing(model.text, "  vehicle_hash:")) << what;
  EXPECT_EQ(error.key_path(), "provenance.vehicle_hash");
  EXPECT_NE(what.find(other_hash), std::string::npos) << what;
  EXPECT_NE(what.find(vehicle.hash), std::string::npos) << what;
  EXPECT_NE(what.find(vehicle.path), std::string::npos) << what;
  EXPECT_NE(what.find("fitmodel"), std::string::npos) << what;
  EXPECT_NE(what.find("--allow-vehicle-mismatch"), std::string::npos) << what;
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;

  EXPECT_FALSE(check_model_matches_vehicle(model, vehicle, /*allow_mismatch=*/true));
}

}  // namespace
}  // namespace ridesense::io
