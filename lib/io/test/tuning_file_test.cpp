// Tests of models/tuning.yaml (docs/tuning_file.md): a written tuning reads back bit for bit, the
// write is crash-safe and refuses invalid tunings, every kind of bad input is a ConfigError with
// file, line, key path and value, a truncated or corrupted file never yields wrong numbers, a
// tuning is tied to the reduced model it was made for, and estimators are found by name.
#include "io/tuning_file.h"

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
#include <string>
#include <vector>

#include "estimation/measurement.h"
#include "io/config_loader.h"
#include "reduced/ride_state.h"

namespace ridesense::io {
namespace {

namespace fs = std::filesystem;

using estimation::EstimatorTuning;
using estimation::StateMat;
using estimation::TuningParameters;
using reduced::kStateSize;

constexpr const char* kModelHash = "0123456789abcdef";
constexpr const char* kVehicleHash = "fedcba9876543210";
constexpr const char* kImu = "imu";
constexpr const char* kImuDeflection = "imu+deflection";

/// A distinct, non-trivial value for every index k (no two fields share a value).
double wave(int k) { return std::sin(1.0 + 0.731 * k); }

/// Q = B B^T with B = D (I + 0.2 W), D scaled like the states (rates 1e-2, contact rates 1,
/// positions 1e-5), W from wave(): symmetric positive definite, every entry distinct.
/// `rank` < 30 keeps only the first `rank` columns of B (a singular, semi-definite Q).
StateMat sample_process_noise(int k, int rank = kStateSize) {
  Eigen::Matrix<double, kStateSize, kStateSize> b;
  for (int i = 0; i < kStateSize; ++i) {
    const double scale = i < 11 ? 1e-2 : i < 15 ? 1.0 : 1e-5;
    for (int j = 0; j < kStateSize; ++j) {
      b(i, j) = scale * ((i == j ? 1.0 : 0.0) + 0.2 * wave(k++));
    }
  }
  const auto kept = b.leftCols(rank);
  const StateMat q = kept * kept.transpose();
  return 0.5 * (q + q.transpose());  // exactly symmetric
}

EstimatorTuning sample_estimator(int estimator, int k) {
  const estimation::MeasurementSet set = estimation::estimator_measurements(estimator);
  EstimatorTuning e;
  e.name = set.name;
  for (const estimation::MeasurementRow& row : set.rows) {
    e.measurement_rows.push_back(row.name());
    e.noise_variance.push_back(1e-4 * (1.5 + wave(k++)));
    e.noise_source.push_back("f* fit: residual variance of " + row.name() + " (run \"a\" #" +
                             std::to_string(k) + ")");
  }
  e.noise_variance[0] = estimator == 1 ? 0.2025 : 0.2025 * 1.0625;
  e.noise_source[0] = "sensor: Table 5 accelerometer sigma 0.45 m/s^2";
  e.noise_source[1] = "dummy: σ² from the config \\ scenarios/x.yaml";  // UTF-8, a backslash
  e.contact_rate_variance_eq64 = 3.5e-3 * (1.5 + wave(k++));
  e.contact_rate_variance = 1.2e-2 * (1.5 + wave(k++));
  for (int i = 0; i < 6; ++i) {
    const double variance = 1e-4 * std::pow(10.0, i + wave(k++));
    e.search.emplace_back(variance, 5e-3 * (1.5 + wave(k++)));
  }
  e.search[2] = {1e20, 1e-310};  // a large power of ten, a subnormal
  e.process_noise = sample_process_noise(k);
  if (estimator == 2) {
    estimation::set_contact_rate_variance(&e.process_noise, e.contact_rate_variance);
    e.process_noise(0, 11) = e.process_noise(11, 0) = -0.0;
  }
  return e;
}

TuningParameters sample_parameters() {
  TuningParameters p;
  p.vehicle_hash = kVehicleHash;
  p.model_hash = kModelHash;
  p.calibration_runs = {"bump_40kmh", "0123", "run: \"#2\""};  // digits only, YAML-special
  p.process_noise_pairs = 1234567890123;  // more than an int holds
  p.zcg_dummy_variance = 1e-5;            // exponent-only mantissa
  p.zr_dummy_variance = 2.5e-7;
  p.initial_variance_position = 1e-6 * (1 + wave(900));
  p.initial_variance_rate = 50000;  // integral
  p.estimators = {sample_estimator(1, 0), sample_estimator(2, 1000)};
  return p;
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

void expect_same_estimator(const EstimatorTuning& e, const EstimatorTuning& a) {
  const std::string name = "estimator " + e.name + ".";
  EXPECT_EQ(e.name, a.name);
  EXPECT_EQ(e.measurement_rows, a.measurement_rows);
  EXPECT_EQ(e.noise_source, a.noise_source);
  ASSERT_EQ(e.noise_variance.size(), a.noise_variance.size());
  for (std::size_t i = 0; i < e.noise_variance.size(); ++i) {
    expect_bits(e.noise_variance[i], a.noise_variance[i],
                name + "noise_variance[" + std::to_string(i) + "]");
  }
  expect_bits(e.contact_rate_variance_eq64, a.contact_rate_variance_eq64,
              name + "contact_rate_variance_eq64");
  expect_bits(e.contact_rate_variance, a.contact_rate_variance, name + "contact_rate_variance");
  ASSERT_EQ(e.search.size(), a.search.size());
  for (std::size_t i = 0; i < e.search.size(); ++i) {
    expect_bits(e.search[i].first, a.search[i].first, name + "search[" + std::to_string(i) + "].0");
    expect_bits(e.search[i].second, a.search[i].second,
                name + "search[" + std::to_string(i) + "].1");
  }
  expect_bits(e.process_noise_scale, a.process_noise_scale, name + "process_noise_scale");
  ASSERT_EQ(e.scale_search.size(), a.scale_search.size());
  for (std::size_t i = 0; i < e.scale_search.size(); ++i) {
    expect_bits(e.scale_search[i].first, a.scale_search[i].first, name + "scale_search[" + std::to_string(i) + "].0");
    expect_bits(e.scale_search[i].second, a.scale_search[i].second, name + "scale_search[" + std::to_string(i) + "].1");
  }
  for (int i = 0; i < kStateSize; ++i) {
    for (int j = 0; j < kStateSize; ++j) {
      expect_bits(e.process_noise(i, j), a.process_noise(i, j),
                  name + "process_noise(" + std::to_string(i) + "," + std::to_string(j) + ")");
    }
  }
}

void expect_same_parameters(const TuningParameters& e, const TuningParameters& a) {
  EXPECT_EQ(e.vehicle_hash, a.vehicle_hash);
  EXPECT_EQ(e.model_hash, a.model_hash);
  EXPECT_EQ(e.variant, a.variant);
  EXPECT_EQ(e.calibration_runs, a.calibration_runs);
  EXPECT_EQ(e.process_noise_pairs, a.process_noise_pairs);
  expect_bits(e.zcg_dummy_variance, a.zcg_dummy_variance, "zcg_dummy_variance");
  expect_bits(e.zr_dummy_variance, a.zr_dummy_variance, "zr_dummy_variance");
  expect_bits(e.initial_variance_position, a.initial_variance_position,
              "initial_variance_position");
  expect_bits(e.initial_variance_rate, a.initial_variance_rate, "initial_variance_rate");
  ASSERT_EQ(e.estimators.size(), a.estimators.size());
  for (std::size_t i = 0; i < e.estimators.size(); ++i) {
    expect_same_estimator(e.estimators[i], a.estimators[i]);
  }
}

std::string read_text(const std::string& path) {
  std::ifstream stream(path, std::ios::binary);
  EXPECT_TRUE(stream) << path;
  return std::string((std::istreambuf_iterator<char>(stream)), std::istreambuf_iterator<char>());
}

using namespace ridesense::io::testing;  // fixture-editing helpers (yaml_text_edit.h)
/// `text` with the lines from the one containing `first` up to (not including) the one
/// containing `stop` replaced by `lines` (each ending in '\n').
std::string with_lines(std::string text, const std::string& first, const std::string& stop,
                       const std::string& lines, std::size_t start = 0) {
  const std::size_t at = text.find(first, start);
  EXPECT_NE(at, std::string::npos) << "test fixture text not found: " << first;
  const std::size_t stop_at = text.find(stop, at);
  EXPECT_NE(stop_at, std::string::npos) << "test fixture text not found: " << stop;
  if (at == std::string::npos || stop_at == std::string::npos) return text;
  const std::size_t begin = text.rfind('\n', at) + 1;
  const std::size_t end = text.rfind('\n', stop_at) + 1;
  text.replace(begin, end - begin, lines);
  return text;
}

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

class TuningFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = fs::temp_directory_path() / ("ridesense_tuning_file_test_" +
                                           std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
    good_text_ = tuning_text(sample_parameters());
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(folder_, ec);
  }

  std::string path(const std::string& name) const { return (folder_ / name).string(); }

  /// Writes `text` to a file and expects reading it to fail at `line` and `key_path`, with
  /// `value` in the reported value and `problem` in the problem.
  void expect_bad(const std::string& text, int line, const std::string& key_path,
                  const std::string& value, const std::string& problem) {
    const std::string file = path("bad_tuning.yaml");
    write_text(file, text);
    const ConfigError error = error_of([&] { read_tuning_file(file); });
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

  int line_of_text(const std::string& needle) const { return line_containing(good_text_, needle); }
  /// Offset of the block of estimator `name` in the good text.
  std::size_t estimator_start(const std::string& name) const {
    const std::size_t at = good_text_.find("  - name: \"" + name + "\"\n");
    EXPECT_NE(at, std::string::npos) << name;
    return at;
  }
  /// Line of `needle` inside the block of estimator `name` of the good text.
  int estimator_line(const std::string& name, const std::string& needle) const {
    return line_containing(good_text_, needle, estimator_start(name));
  }
  /// Needle of the row of Q for state `state` ("]  # phi_dot\n").
  static std::string q_row(const std::string& state) { return "]  # " + state + "\n"; }

  fs::path folder_;
  std::string good_text_;
};

// ---------------------------------------------------------------------------------------------
// Round trip and writing

TEST_F(TuningFileTest, RoundTripIsBitExact) {
  const TuningParameters parameters = sample_parameters();
  const std::string file = path("models/sub/tuning.yaml");  // parents do not exist yet
  write_tuning_file(file, parameters);

  const TuningFile read = read_tuning_file(file);
  expect_same_parameters(parameters, read.parameters);
  EXPECT_EQ(read.path, file);
  EXPECT_EQ(read.text, read_text(file));
  EXPECT_EQ(read.text, good_text_);
  EXPECT_EQ(read.hash, config_hash(read.text));
  EXPECT_EQ(read.hash.size(), 16u);
  EXPECT_FALSE(fs::exists(file + ".tmp"));
  for (const auto& entry : fs::directory_iterator(fs::path(file).parent_path())) {
    EXPECT_EQ(entry.path().filename(), "tuning.yaml") << "stray file " << entry.path();
  }
}

TEST_F(TuningFileTest, WrittenFileExplainsItself) {
  EXPECT_EQ(good_text_.rfind("# ridesense noise tuning", 0), 0u);
  EXPECT_NE(good_text_.find("Written by `tuneq` (ridesense " RIDESENSE_VERSION ")"),
            std::string::npos);
  EXPECT_NE(good_text_.find("docs/tuning_file.md"), std::string::npos);
  EXPECT_NE(good_text_.find("format: ridesense-tuning\nversion: 1\n"), std::string::npos);
  EXPECT_NE(good_text_.find("\n      - {row: accel_y, variance: 0.2025, source: \"sensor: Table 5 "
                            "accelerometer sigma 0.45 m/s^2\"}\n"),
            std::string::npos);
  EXPECT_NE(good_text_.find("calibration_runs: [\"bump_40kmh\", \"0123\", \"run: \\\"#2\\\"\"]\n"),
            std::string::npos);
  EXPECT_NE(good_text_.find("process_noise_pairs: 1234567890123\n"), std::string::npos);
  // Exponent-only mantissas get a point so that YAML 1.1 readers (PyYAML) see a number.
  EXPECT_NE(good_text_.find("zcg_variance_m2: 1.0e-05,"), std::string::npos);
  EXPECT_NE(good_text_.find("- [1.0e+20, 1.0e-310]"), std::string::npos);
  EXPECT_NE(good_text_.find("rate_variance: 50000}"), std::string::npos);
  // The state names are written so that a reader can check the order of Q.
  std::string states = "      states: [";
  for (int i = 0; i < kStateSize; ++i) {
    states += std::string(i > 0 ? ", " : "") + reduced::state_names()[i];
  }
  EXPECT_NE(good_text_.find(states + "]\n"), std::string::npos);
}

TEST_F(TuningFileTest, EstimatorVariant) {
  // The paper's filter is the absence of the key: today's files read back as "paper" and a paper
  // tuning is written exactly as before variants existed.
  EXPECT_EQ(good_text_.find("estimator_variant"), std::string::npos);
  EXPECT_EQ(read_tuning_from_string(good_text_, "t.yaml").parameters.variant, "paper");
  TuningParameters parameters = sample_parameters();
  parameters.variant = "ridesense";
  const std::string file = path("ridesense.yaml");
  write_tuning_file(file, parameters);
  const TuningFile read = read_tuning_file(file);
  expect_same_parameters(parameters, read.parameters);
  EXPECT_NE(read.text.find("\nestimator_variant: ridesense\n"), std::string::npos);
  expect_bad(with_line_before(good_text_, "calibration_runs:", "estimator_variant: kalman"),
             line_of_text("calibration_runs:"), "estimator_variant", "kalman", "not an allowed value");
}

TEST_F(TuningFileTest, ProcessNoiseScale) {
  // Absent (the paper's filter, and files written before it existed): scale 1, nothing tried.
  EXPECT_EQ(good_text_.find("process_noise_scale"), std::string::npos);
  const TuningParameters plain = read_tuning_from_string(good_text_, "t.yaml").parameters;
  EXPECT_EQ(plain.estimators[1].process_noise_scale, 1.0);
  EXPECT_TRUE(plain.estimators[1].scale_search.empty());
  TuningParameters parameters = sample_parameters();
  parameters.variant = "ridesense";
  parameters.estimators[1].process_noise_scale = 20.5;
  parameters.estimators[1].scale_search = {{1.0, 8.32}, {1000.0, 0.5119}, {20.5, 0.991}};
  const std::string file = path("scaled.yaml");
  write_tuning_file(file, parameters);
  const TuningFile read = read_tuning_file(file);
  expect_same_parameters(parameters, read.parameters);
  const std::size_t second = read.text.find("  - name: \"" + std::string(kImuDeflection) + "\"\n");
  ASSERT_NE(second, std::string::npos);
  EXPECT_NE(read.text.find("    process_noise_scale:\n      scale: 20.5\n      search:\n"
                           "        - [1, 8.32]\n", second),
            std::string::npos);
  EXPECT_EQ(read.text.find("process_noise_scale"), read.text.find("process_noise_scale", second))
      << "only the scaled estimator has the block";
  // Bad values, named by key path and line.
  const std::string text = read.text;
  const int scale_line = line_containing(text, "      scale: ", second);
  expect_bad(with_value(text, "      scale: ", "0", second), scale_line, "estimators[1].process_noise_scale.scale", "0",
             "must be > 0");
  const std::size_t pairs = text.find("      search:\n        - [1, 8.32]", second);
  ASSERT_NE(pairs, std::string::npos);
  const int pair_line = line_containing(text, "        - [1, 8.32]", second);
  expect_bad(with_list_item(text, "        - [1, 8.32]", 0, "-1", pairs), pair_line,
             "estimators[1].process_noise_scale.search[0][0]", "-1", "must be > 0");
  expect_bad(with_list_item(text, "        - [1, 8.32]", 1, "-0.5", pairs), pair_line,
             "estimators[1].process_noise_scale.search[0][1]", "-0.5", "must be >= 0");
  expect_bad(with_line_before(text, "      search:\n        - [1, 8.32]", "      alpha: 3"),
             line_containing(text, "      search:\n        - [1, 8.32]"), "estimators[1].process_noise_scale.alpha",
             "alpha", "unknown key");
}

TEST_F(TuningFileTest, OverwritesAnExistingFile) {
  const std::string file = path("tuning.yaml");
  write_text(file, "old content\n");
  write_tuning_file(file, sample_parameters());
  EXPECT_EQ(read_text(file), good_text_);
  EXPECT_FALSE(fs::exists(file + ".tmp"));
}

TEST_F(TuningFileTest, InvalidTuningIsNotWritten) {
  const std::string file = path("tuning.yaml");
  write_tuning_file(file, sample_parameters());

  const auto expect_refused = [&](const TuningParameters& bad, const std::string& message) {
    try {
      write_tuning_file(file, bad);
      ADD_FAILURE() << "no exception; expected one with: " << message;
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(message), std::string::npos) << error.what();
    }
  };
  TuningParameters nan_variance = sample_parameters();
  nan_variance.estimators[0].noise_variance[2] = std::nan("");
  expect_refused(nan_variance, "estimators[0].measurement_noise[2].variance");
  TuningParameters zero_variance = sample_parameters();
  zero_variance.estimators[1].noise_variance[5] = 0.0;
  expect_refused(zero_variance, "estimators[1].measurement_noise[5].variance: must be > 0");
  TuningParameters short_sources = sample_parameters();
  short_sources.estimators[1].noise_source.pop_back();
  expect_refused(short_sources, "imu+deflection");
  TuningParameters bad_hash = sample_parameters();
  bad_hash.model_hash = "not-a-hash";
  expect_refused(bad_hash, "model_hash: not a config hash");
  TuningParameters no_estimators = sample_parameters();
  no_estimators.estimators.clear();
  expect_refused(no_estimators, "estimators: empty sequence");
  TuningParameters indefinite = sample_parameters();
  indefinite.estimators[0].process_noise(2, 17) = indefinite.estimators[0].process_noise(17, 2) =
      1.0;
  expect_refused(indefinite, "not positive semi-definite");
  TuningParameters empty_source = sample_parameters();
  empty_source.estimators[0].noise_source[3] = "";
  expect_refused(empty_source, "estimators[0].measurement_noise[3].source");

  // The existing good file is untouched and no temporary is left.
  EXPECT_EQ(read_text(file), good_text_);
  EXPECT_FALSE(fs::exists(file + ".tmp"));
}

TEST_F(TuningFileTest, UnwritablePathIsAnError) {
  write_text(path("a_file"), "x");
  EXPECT_THROW(write_tuning_file(path("a_file/tuning.yaml"), sample_parameters()),
               std::runtime_error);
  EXPECT_THROW(write_tuning_file(folder_.string(), sample_parameters()), std::runtime_error);
  EXPECT_THROW(write_tuning_file("", sample_parameters()), std::runtime_error);
  EXPECT_FALSE(fs::exists(folder_.string() + ".tmp"));
}

TEST_F(TuningFileTest, SemiDefiniteProcessNoiseIsAccepted) {
  // A singular Q (rank 20: ten zero eigenvalues, computed as tiny values of either sign) is a
  // valid covariance.
  TuningParameters p = sample_parameters();
  p.estimators[0].process_noise = sample_process_noise(3000, 20);
  const TuningFile read = read_tuning_from_string(tuning_text(p), "singular.yaml");
  expect_same_parameters(p, read.parameters);
  // Symmetric within the tolerance (1e-12 relative): accepted as written.
  const double q14 = sample_parameters().estimators[0].process_noise(1, 4);
  const double nearly = q14 * (1 + 1e-12);
  ASSERT_NE(nearly, q14);
  const TuningFile near = read_tuning_from_string(
      with_list_item(good_text_, q_row("phi_dot"), 4, exact(nearly)), "nearly.yaml");
  expect_bits(nearly, near.parameters.estimators[0].process_noise(1, 4), "process_noise(1,4)");
  // An empty search (sigma^2 not searched) is allowed.
  p.estimators[1].search.clear();
  EXPECT_TRUE(read_tuning_from_string(tuning_text(p), "no_search.yaml")
                  .parameters.estimators[1]
                  .search.empty());
}

// ---------------------------------------------------------------------------------------------
// Bad input

TEST_F(TuningFileTest, MissingFileAndFolder) {
  const std::string missing = path("nope.yaml");
  const ConfigError error = error_of([&] { read_tuning_file(missing); });
  EXPECT_EQ(error.file(), missing);
  EXPECT_EQ(error.key_path(), kDocumentKeyPath);
  const ConfigError folder_error = error_of([&] { read_tuning_file(folder_.string()); });
  EXPECT_EQ(folder_error.key_path(), kDocumentKeyPath);
}

TEST_F(TuningFileTest, FormatAndVersion) {
  const int format_line = line_of_text("format:");
  const int version_line = line_of_text("version:");
  expect_bad(replaced(good_text_, "format: ridesense-tuning", "format: ridesense-reduced-model"),
             format_line, "format", "ridesense-reduced-model", "wrong file format");
  expect_bad(replaced(good_text_, "version: 1\n", "version: 2\n"), version_line, "version", "2",
             "unsupported version");
  expect_bad(replaced(good_text_, "version: 1\n", "version: one\n"), version_line, "version",
             "one", "not an integer");
  expect_bad(without_line(good_text_, "format:"), version_line - 1, "format", "nothing",
             "missing required key");
  expect_bad("- just\n- a list\n", 1, kDocumentKeyPath, "a sequence", "not a map");
  expect_bad("", 1, kDocumentKeyPath, "no YAML content", "empty document");
}

TEST_F(TuningFileTest, UnknownKeys) {
  expect_bad(with_line_before(good_text_, "calibration_runs:", "extra_key: 1"),
             line_of_text("calibration_runs:"), "extra_key", "extra_key", "unknown key");
  expect_bad(with_line_before(good_text_, "    measurement_noise:", "    mass: 3",
                              estimator_start(kImuDeflection)),
             estimator_line(kImuDeflection, "    measurement_noise:"), "estimators[1].mass", "mass",
             "unknown key");
  expect_bad(replaced(good_text_, ", source: ", ", origin: "),
             estimator_line(kImu, "{row: accel_y,"), "estimators[0].measurement_noise[0].origin",
             "origin", "unknown key");
  expect_bad(with_line_before(good_text_, "      tuned:", "      eq65: 1"),
             estimator_line(kImu, "      tuned:"), "estimators[0].contact_rate_variance.eq65",
             "eq65", "unknown key");
  expect_bad(with_line_before(good_text_, "      matrix:", "      units: [m]",
                              estimator_start(kImuDeflection)),
             estimator_line(kImuDeflection, "      matrix:"), "estimators[1].process_noise.units",
             "units", "unknown key");
  expect_bad(replaced(good_text_, "zr_variance_m2:", "zr_var:"), line_of_text("dummies:"),
             "dummies.zr_var", "zr_var", "unknown key");
}

TEST_F(TuningFileTest, DuplicateKeys) {
  const int hash_line = line_of_text("model_hash:");
  expect_bad(with_line_before(good_text_, "calibration_runs:", "model_hash: \"0123456789abcdef\""),
             line_of_text("calibration_runs:"), "model_hash",
             "first at line " + std::to_string(hash_line), "duplicate key");
  expect_bad(replaced(good_text_, "{row: accel_y, ", "{row: accel_y, row: accel_z, "),
             estimator_line(kImu, "{row: accel_y,"), "estimators[0].measurement_noise[0].row",
             "row again", "duplicate key");
  expect_bad(with_line_before(good_text_, "    measurement_noise:", "    name: x",
                              estimator_start(kImuDeflection)),
             estimator_line(kImuDeflection, "    measurement_noise:"), "estimators[1].name",
             "first at line " + std::to_string(estimator_line(kImuDeflection, "  - name:")),
             "duplicate key");
  expect_bad(replaced(good_text_, "rate_variance: ", "rate_variance: 1, rate_variance: "),
             line_of_text("initial_covariance:"), "initial_covariance.rate_variance",
             "rate_variance again", "duplicate key");
}

TEST_F(TuningFileTest, MissingKeys) {
  const int format_line = line_of_text("format:");
  expect_bad(without_line(good_text_, "model_hash:"), format_line, "model_hash", "nothing",
             "missing required key");
  expect_bad(without_line(good_text_, "process_noise_pairs:"), format_line, "process_noise_pairs",
             "nothing", "missing required key");
  expect_bad(without_line(good_text_, "      tuned:"), estimator_line(kImu, "      eq64:"),
             "estimators[0].contact_rate_variance.tuned", "nothing", "missing required key");
  expect_bad(replaced(good_text_, ", variance: 0.2025", ""), estimator_line(kImu, "{row: accel_y,"),
             "estimators[0].measurement_noise[0].variance", "nothing", "missing required key");
  expect_bad(replaced(good_text_, "  - name: \"imu+deflection\"\n", "  -\n"),
             estimator_line(kImuDeflection, "    measurement_noise:"), "estimators[1].name",
             "nothing", "missing required key");
  expect_bad(without_line(good_text_, "      states:"), estimator_line(kImu, "      matrix:") - 1,
             "estimators[0].process_noise.states", "nothing", "missing required key");
  // The file cut just before the last Q: the estimator's process_noise has no matrix.
  const std::string no_matrix =
      good_text_.substr(0, good_text_.find("      matrix:", estimator_start(kImuDeflection)));
  expect_bad(no_matrix, estimator_line(kImuDeflection, "      states:"),
             "estimators[1].process_noise.matrix", "nothing", "missing required key");
  expect_bad(with_lines(good_text_, "    # sigma^2(zr_dot)", "    # Q (eq. 63)", "",
                        estimator_start(kImuDeflection)),
             estimator_line(kImuDeflection, "  - name:"),
             "estimators[1].contact_rate_variance", "nothing", "missing required key");
}

TEST_F(TuningFileTest, WrongTypes) {
  const int runs_line = line_of_text("calibration_runs:");
  expect_bad(with_line(good_text_, "calibration_runs:", "calibration_runs: bump_40kmh"), runs_line,
             "calibration_runs", "bump_40kmh", "not a sequence");
  expect_bad(with_list_item(good_text_, "calibration_runs:", 1, "[a]"), runs_line,
             "calibration_runs[1]", "a sequence of 1 items", "not a string");
  const int pairs_line = line_of_text("process_noise_pairs:");
  expect_bad(with_value(good_text_, "process_noise_pairs: ", "many"), pairs_line,
             "process_noise_pairs", "many", "not an integer");
  expect_bad(with_value(good_text_, "process_noise_pairs: ", "1.5"), pairs_line,
             "process_noise_pairs", "1.5", "not an integer");
  const int row_line = estimator_line(kImu, "{row: gyro_x,");
  expect_bad(with_value(good_text_, "variance: ", "abc", good_text_.find("{row: gyro_x,")),
             row_line, "estimators[0].measurement_noise[2].variance", "abc", "not a number");
  expect_bad(with_value(good_text_, "variance: ", "\"0.2\"", good_text_.find("{row: gyro_x,")),
             row_line, "estimators[0].measurement_noise[2].variance", "\"0.2\"", "not a number");
  const std::size_t second = estimator_start(kImuDeflection);
  expect_bad(with_line(good_text_, "        - [", "        - 5", second),
             estimator_line(kImuDeflection, "        - ["),
             "estimators[1].contact_rate_variance.search[0]", "5", "not a sequence");
  expect_bad(with_lines(good_text_, "      search:", "    # Q (eq. 63)", "      search: 5\n",
                        second),
             estimator_line(kImuDeflection, "      search:"),
             "estimators[1].contact_rate_variance.search", "5", "not a sequence");
  expect_bad(with_line(good_text_, q_row("phi_dot"), "        - 5  # phi_dot"),
             estimator_line(kImu, q_row("phi_dot")), "estimators[0].process_noise.matrix[1]", "5",
             "not a sequence");
  expect_bad(with_line(good_text_, "dummies:", "dummies: 1e-5"), line_of_text("dummies:"),
             "dummies", "1e-5", "not a map");
  expect_bad(replaced(good_text_, "  - name: \"imu\"\n", "  - 5\n  - name: \"imu\"\n"),
             estimator_line(kImu, "  - name:"), "estimators[0]", "5", "not a map");
  expect_bad(with_list_item(good_text_, "      states:", 3, "[z]"),
             estimator_line(kImu, "      states:"), "estimators[0].process_noise.states[3]",
             "a sequence of 1 items", "not a string");
}

TEST_F(TuningFileTest, NonFiniteNumbers) {
  const int row_line = estimator_line(kImu, "{row: accel_z,");
  expect_bad(with_value(good_text_, "variance: ", ".nan", good_text_.find("{row: accel_z,")),
             row_line, "estimators[0].measurement_noise[1].variance", ".nan", "not finite");
  expect_bad(with_list_item(good_text_, q_row("zr_RR"), 29, ".inf",
                            estimator_start(kImuDeflection)),
             estimator_line(kImuDeflection, q_row("zr_RR")),
             "estimators[1].process_noise.matrix[29][29]", ".inf", "not finite");
  expect_bad(with_list_item(good_text_, q_row("dl_FL"), 3, "1e999"),
             estimator_line(kImu, q_row("dl_FL")), "estimators[0].process_noise.matrix[22][3]",
             "1e999", "out of range");
  expect_bad(with_list_item(good_text_, "        - [", 1, "-.inf"),
             estimator_line(kImu, "        - ["),
             "estimators[0].contact_rate_variance.search[0][1]", "-.inf", "not finite");
  expect_bad(with_value(good_text_, "eq64: ", ".NaN"), estimator_line(kImu, "      eq64:"),
             "estimators[0].contact_rate_variance.eq64", ".NaN", "not finite");
  expect_bad(with_value(good_text_, "position_variance: ", "inf"),
             line_of_text("initial_covariance:"), "initial_covariance.position_variance", "inf",
             "not finite");
}

TEST_F(TuningFileTest, VariancesMustBePositive) {
  expect_bad(with_value(good_text_, "variance: ", "0", good_text_.find("{row: hc_RL,")),
             estimator_line(kImu, "{row: hc_RL,"), "estimators[0].measurement_noise[7].variance",
             "0", "must be > 0");
  expect_bad(with_value(good_text_, "variance: ", "-1e-4",
                        good_text_.find("{row: dl_RR,", estimator_start(kImuDeflection))),
             estimator_line(kImuDeflection, "{row: dl_RR,"),
             "estimators[1].measurement_noise[16].variance", "-1e-4", "must be > 0");
  const int dummies_line = line_of_text("dummies:");
  expect_bad(with_value(good_text_, "zcg_variance_m2: ", "0"), dummies_line,
             "dummies.zcg_variance_m2", "0", "must be > 0");
  expect_bad(with_value(good_text_, "zr_variance_m2: ", "-2.5e-07"), dummies_line,
             "dummies.zr_variance_m2", "-2.5e-07", "must be > 0");
  const int initial_line = line_of_text("initial_covariance:");
  expect_bad(with_value(good_text_, "position_variance: ", "0"), initial_line,
             "initial_covariance.position_variance", "0", "must be > 0");
  expect_bad(with_value(good_text_, "rate_variance: ", "-1"), initial_line,
             "initial_covariance.rate_variance", "-1", "must be > 0");
  expect_bad(with_value(good_text_, "eq64: ", "0"), estimator_line(kImu, "      eq64:"),
             "estimators[0].contact_rate_variance.eq64", "0", "must be > 0");
  expect_bad(with_value(good_text_, "tuned: ", "-0.5", estimator_start(kImuDeflection)),
             estimator_line(kImuDeflection, "      tuned:"),
             "estimators[1].contact_rate_variance.tuned", "-0.5", "must be > 0");
  const int search_line = estimator_line(kImu, "        - [");
  expect_bad(with_list_item(good_text_, "        - [", 0, "0"), search_line,
             "estimators[0].contact_rate_variance.search[0][0]", "0", "must be > 0");
  expect_bad(with_list_item(good_text_, "        - [", 1, "-0.01"), search_line,
             "estimators[0].contact_rate_variance.search[0][1]", "-0.01", "must be >= 0");
  expect_bad(with_list_item(good_text_, "        - [", 1, ""), search_line,
             "estimators[0].contact_rate_variance.search[0]", "a sequence of 1 items",
             "wrong number of items");
}

TEST_F(TuningFileTest, Hashes) {
  const int hash_line = line_of_text("model_hash:");
  const std::string key = "model_hash";
  expect_bad(with_value(good_text_, "model_hash: ", "\"0123\""), hash_line, key, "0123",
             "not a config hash");
  expect_bad(with_value(good_text_, "model_hash: ", "\"0123456789ABCDEF\""), hash_line, key,
             "0123456789ABCDEF", "not a config hash");
  expect_bad(with_value(good_text_, "model_hash: ", "\"0123456789abcdef0\""), hash_line, key,
             "0123456789abcdef0", "not a config hash");
  expect_bad(with_value(good_text_, "vehicle_hash: ", "\"fedcba987654321g\""),
             line_of_text("vehicle_hash:"), "vehicle_hash", "fedcba987654321g",
             "not a config hash");
  // A plain (unquoted) hash is the same string.
  const TuningFile plain = read_tuning_from_string(
      with_value(good_text_, "model_hash: ", "0123456789abcdef"), "plain.yaml");
  EXPECT_EQ(plain.parameters.model_hash, "0123456789abcdef");
}

TEST_F(TuningFileTest, CalibrationRunsAndPairs) {
  const int runs_line = line_of_text("calibration_runs:");
  expect_bad(with_line(good_text_, "calibration_runs:", "calibration_runs: []"), runs_line,
             "calibration_runs", "a sequence of 0 items", "empty sequence");
  expect_bad(with_list_item(good_text_, "calibration_runs:", 2, "\"0123\""), runs_line,
             "calibration_runs[2]", "first at calibration_runs[1]", "duplicate calibration run");
  expect_bad(with_list_item(good_text_, "calibration_runs:", 0, "\"\""), runs_line,
             "calibration_runs[0]", "\"\"", "not a string");
  const int pairs_line = line_of_text("process_noise_pairs:");
  expect_bad(with_value(good_text_, "process_noise_pairs: ", "0"), pairs_line,
             "process_noise_pairs", "0", "must be >= 1");
  expect_bad(with_value(good_text_, "process_noise_pairs: ", "-5"), pairs_line,
             "process_noise_pairs", "-5", "must be >= 1");
  expect_bad(with_value(good_text_, "process_noise_pairs: ", "9223372036854775808"), pairs_line,
             "process_noise_pairs", "9223372036854775808", "out of range");
}

TEST_F(TuningFileTest, MeasurementNoiseRows) {
  const std::size_t first = estimator_start(kImu);
  expect_bad(replaced(good_text_, "{row: accel_z,", "{row: accel_x,"),
             estimator_line(kImu, "{row: accel_z,"), "estimators[0].measurement_noise[1].row",
             "accel_x", "not an allowed value");
  expect_bad(replaced(good_text_, "{row: zr_dummy_FR,", "{row: hc_FR,"),
             estimator_line(kImu, "{row: zr_dummy_FR,"), "estimators[0].measurement_noise[10].row",
             "first at estimators[0].measurement_noise[6]", "duplicate measurement row");
  expect_bad(with_lines(good_text_, "    measurement_noise:", "    # sigma^2(zr_dot)",
                        "    measurement_noise: []\n", first),
             estimator_line(kImu, "    measurement_noise:"), "estimators[0].measurement_noise",
             "a sequence of 0 items", "empty sequence");
  expect_bad(with_lines(good_text_, "    measurement_noise:", "    # sigma^2(zr_dot)",
                        "    measurement_noise:\n", first),
             estimator_line(kImu, "    measurement_noise:"), "estimators[0].measurement_noise",
             "null", "not a sequence");
  const std::string gyro = "{row: gyro_y, ";
  expect_bad(with_line(good_text_, gyro, "      - {row: gyro_y, variance: 1, source: \"\"}"),
             estimator_line(kImu, gyro), "estimators[0].measurement_noise[3].source", "\"\"",
             "not a string");
  expect_bad(with_line(good_text_, "{row: gyro_y,", "      - accel_y"), estimator_line(kImu, gyro),
             "estimators[0].measurement_noise[3]", "accel_y", "not a map");
}

TEST_F(TuningFileTest, EstimatorNames) {
  const std::size_t second = estimator_start(kImuDeflection);
  expect_bad(replaced(good_text_, "  - name: \"imu+deflection\"", "  - name: \"imu\""),
             estimator_line(kImuDeflection, "  - name:"), "estimators[1].name",
             "first at estimators[0]", "duplicate estimator name");
  expect_bad(replaced(good_text_, "  - name: \"imu\"", "  - name: \"\""),
             estimator_line(kImu, "  - name:"), "estimators[0].name", "\"\"", "not a string");
  const std::string no_estimators =
      good_text_.substr(0, good_text_.find("estimators:\n")) + "estimators: []\n";
  expect_bad(no_estimators, line_of_text("estimators:"), "estimators", "[]", "empty sequence");
  expect_bad(good_text_.substr(0, good_text_.find("estimators:\n")) + "estimators: {imu: 1}\n",
             line_of_text("estimators:"), "estimators", "a map", "not a sequence");
  // Names are free text: another estimator name reads back as written.
  const TuningFile renamed = read_tuning_from_string(
      replaced(good_text_, "  - name: \"imu+deflection\"", "  - name: \"imu+dl (v2)\"", second),
      "renamed.yaml");
  EXPECT_EQ(renamed.parameters.estimators[1].name, "imu+dl (v2)");
}

TEST_F(TuningFileTest, StateNamesOfTheProcessNoise) {
  const int states_line = estimator_line(kImu, "      states:");
  expect_bad(replaced(good_text_, "states: [z_CG_dot, phi_dot,", "states: [phi_dot, z_CG_dot,"),
             states_line, "estimators[0].process_noise.states[0]", "phi_dot", "wrong state order");
  expect_bad(replaced(good_text_, "dl_RR, zr_FL,", "zr_FL, dl_RR,",
                      estimator_start(kImuDeflection)),
             estimator_line(kImuDeflection, "      states:"),
             "estimators[1].process_noise.states[25]", "zr_FL", "wrong state order");
  expect_bad(with_list_item(good_text_, "      states:", 29, ""), states_line,
             "estimators[0].process_noise.states", "a sequence of 29 items",
             "wrong number of items");
  expect_bad(with_list_item(good_text_, "      states:", 0, "z_CG_dot, z_CG_dot"), states_line,
             "estimators[0].process_noise.states", "a sequence of 31 items",
             "wrong number of items");
}

TEST_F(TuningFileTest, ProcessNoiseShape) {
  const int first_row = estimator_line(kImu, q_row("z_CG_dot"));
  expect_bad(without_line(good_text_, q_row("zr_RR")), first_row,
             "estimators[0].process_noise.matrix", "a sequence of 29 items",
             "wrong number of rows");
  expect_bad(with_line_before(good_text_, q_row("zr_RR"), "        - [1]"), first_row,
             "estimators[0].process_noise.matrix", "a sequence of 31 items",
             "wrong number of rows");
  expect_bad(with_list_item(good_text_, q_row("theta_dot"), 7, ""),
             estimator_line(kImu, q_row("theta_dot")), "estimators[0].process_noise.matrix[2]",
             "a sequence of 29 items", "wrong number of items");
  expect_bad(with_lines(good_text_, "      matrix:", "]  # zr_RR\n", "      matrix: 0\n"),
             estimator_line(kImu, "      matrix:"), "estimators[0].process_noise.matrix", "0",
             "not a sequence");
}

TEST_F(TuningFileTest, ProcessNoiseMustBeSymmetric) {
  const StateMat q = sample_parameters().estimators[0].process_noise;
  expect_bad(with_list_item(good_text_, q_row("phi_dot"), 4, exact(q(1, 4) * 1.01)),
             estimator_line(kImu, q_row("phi_dot")), "estimators[0].process_noise.matrix[1][4]",
             "at [4][1]", "not symmetric");
  // An entry below the diagonal: its partner above the diagonal is the one reported.
  expect_bad(with_list_item(good_text_, q_row("z_RL_dot"), 0, exact(q(5, 0) * 0.99)),
             estimator_line(kImu, q_row("z_CG_dot")), "estimators[0].process_noise.matrix[0][5]",
             "at [5][0]", "not symmetric");
}

TEST_F(TuningFileTest, ProcessNoiseMustBePositiveSemiDefinite) {
  const StateMat q = sample_parameters().estimators[0].process_noise;
  expect_bad(with_list_item(good_text_, q_row("z_FL_dot"), 3, exact(-q(3, 3))),
             estimator_line(kImu, q_row("z_FL_dot")), "estimators[0].process_noise.matrix[3][3]",
             "(z_FL_dot)", "negative variance on the diagonal");
  // Every diagonal entry positive, but a coupling larger than the diagonal allows.
  const std::string coupling = exact(10 * std::sqrt(q(0, 0) * q(3, 3)));
  const std::string coupled = with_list_item(
      with_list_item(good_text_, q_row("z_CG_dot"), 3, coupling), q_row("z_FL_dot"), 0, coupling);
  expect_bad(coupled, estimator_line(kImu, q_row("z_CG_dot")),
             "estimators[0].process_noise.matrix", "smallest eigenvalue -",
             "not positive semi-definite");
}

// ---------------------------------------------------------------------------------------------
// Damaged files

TEST_F(TuningFileTest, TruncatedFileNeverGivesWrongNumbers) {
  const std::string file = path("truncated.yaml");
  write_text(file, good_text_.substr(0, good_text_.size() / 2));
  EXPECT_EQ(error_of([&] { read_tuning_file(file); }).file(), file);

  // A prefix either fails with a ConfigError or, if it ends exactly between two estimators (or
  // in the comment after the last row of a Q), reads back as the complete estimators before the
  // cut: never a changed number. Such a file lacks an estimator, which find_estimator reports.
  const TuningParameters whole = sample_parameters();
  const std::size_t boundary = estimator_start(kImuDeflection);
  std::vector<std::size_t> sizes;
  for (std::size_t size = 0; size < good_text_.size(); size += 97) sizes.push_back(size);
  for (std::size_t size = boundary - 40; size < boundary + 40; ++size) sizes.push_back(size);
  for (std::size_t size = good_text_.size() - 40; size < good_text_.size(); ++size) {
    sizes.push_back(size);
  }
  int accepted = 0;
  for (const std::size_t size : sizes) {
    try {
      const TuningFile read = read_tuning_from_string(good_text_.substr(0, size), "prefix.yaml");
      ++accepted;
      TuningParameters expected = whole;
      ASSERT_GE(read.parameters.estimators.size(), 1u);
      expected.estimators.resize(read.parameters.estimators.size());
      EXPECT_EQ(tuning_text(read.parameters), tuning_text(expected)) << "prefix of " << size;
      EXPECT_TRUE(size >= good_text_.size() - 10 || (size >= boundary - 10 && size <= boundary + 2))
          << "a prefix of " << size << " bytes was accepted";
    } catch (const ConfigError& error) {
      EXPECT_EQ(error.file(), "prefix.yaml");
    }
  }
  EXPECT_GT(accepted, 0);  // the boundary prefix itself

  const TuningFile first_only =
      read_tuning_from_string(good_text_.substr(0, boundary), "first_only.yaml");
  EXPECT_EQ(find_estimator(first_only, kImu).name, kImu);
  const ConfigError missing = error_of([&] { find_estimator(first_only, kImuDeflection); });
  EXPECT_NE(std::string(missing.what()).find("imu+deflection"), std::string::npos);
}

TEST_F(TuningFileTest, CorruptFileNeverCrashes) {
  // Each byte replaced by characters that derail YAML; any outcome but a ConfigError or a
  // successful read (of a still-valid document) fails the test by escaping as an exception.
  const char kCorruptions[] = {'\0', '\xff', '{', '[', ':', '\'', '"', '&', '*', '!', '\t', '-'};
  int errors = 0;
  for (std::size_t at = 0; at < good_text_.size(); at += 151) {
    std::string text = good_text_;
    text[at] = kCorruptions[at % sizeof kCorruptions];
    try {
      read_tuning_from_string(text, "corrupt.yaml");
    } catch (const ConfigError& error) {
      EXPECT_EQ(error.file(), "corrupt.yaml");
      ++errors;
    }
  }
  EXPECT_GT(errors, 0);
  const ConfigError binary = error_of(
      [&] { read_tuning_from_string(std::string("\x89HDF\r\n\x1a\n\0\0\0", 11), "x.h5"); });
  EXPECT_EQ(binary.file(), "x.h5");
}

// ---------------------------------------------------------------------------------------------
// Model match and estimator lookup

TEST_F(TuningFileTest, TuningMustMatchItsModel) {
  const std::string file = path("tuning.yaml");
  write_tuning_file(file, sample_parameters());
  const TuningFile tuning = read_tuning_file(file);
  EXPECT_NO_THROW(check_tuning_matches_model(tuning, kModelHash, false));

  const std::string other_hash = "00000000deadbeef";
  const ConfigError error =
      error_of([&] { check_tuning_matches_model(tuning, other_hash, /*allow_mismatch=*/false); });
  const std::string what = error.what();
  EXPECT_EQ(error.file(), file);
  EXPECT_EQ(error.line(), line_of_text("model_hash:")) << what;
  EXPECT_EQ(error.key_path(), "model_hash");
  EXPECT_EQ(what.rfind(file + ":" + std::to_string(error.line()) + ": model_hash: ", 0), 0u)
      << what;
  EXPECT_NE(what.find(kModelHash), std::string::npos) << what;
  EXPECT_NE(what.find(other_hash), std::string::npos) << what;
  EXPECT_NE(what.find("tuneq"), std::string::npos) << what;
  EXPECT_NE(what.find("--allow-model-mismatch"), std::string::npos) << what;
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;

  EXPECT_NO_THROW(check_tuning_matches_model(tuning, other_hash, /*allow_mismatch=*/true));
}

TEST_F(TuningFileTest, FindEstimatorByName) {
  const std::string file = path("tuning.yaml");
  write_tuning_file(file, sample_parameters());
  const TuningFile tuning = read_tuning_file(file);
  const EstimatorTuning& second = find_estimator(tuning, kImuDeflection);
  EXPECT_EQ(&second, &tuning.parameters.estimators[1]);
  EXPECT_EQ(find_estimator(tuning, kImu).measurement_rows.size(), 13u);
  EXPECT_EQ(second.measurement_rows.size(), 17u);

  const ConfigError error = error_of([&] { find_estimator(tuning, "imu+gps"); });
  const std::string what = error.what();
  EXPECT_EQ(error.file(), file);
  EXPECT_EQ(error.line(), line_of_text("estimators:")) << what;
  EXPECT_EQ(error.key_path(), "estimators");
  EXPECT_NE(error.got().find("imu+gps"), std::string::npos) << what;
  EXPECT_NE(error.expected().find("imu, imu+deflection"), std::string::npos) << what;
  EXPECT_EQ(what.find('\n'), std::string::npos) << what;
}

}  // namespace
}  // namespace ridesense::io
