// Regression tests of the inputs the fuzz targets (fuzz/, docs/testing.md "Fuzzing") found: each
// one crashed, hung or broke the loaders' contract before its fix. Contract: any input loads or
// throws the documented error (io::ConfigError for YAML files, io::Hdf5Error for HDF5 files),
// promptly. Inputs that hung are run in a child process with a time and memory limit, so that a
// regression fails in seconds instead of hanging the suite.
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <hdf5.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "fileio/config_error.h"
#include "fileio/hdf5_file.h"
#include "fileio/yaml_reader.h"
#include "io/config_loader.h"
#include "io/paper_tables.h"
#include "io/reduced_model_file.h"
#include "io/tuning_file.h"

namespace ridesense::io {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr bool kAddressSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr bool kAddressSanitizer = true;
#else
constexpr bool kAddressSanitizer = false;
#endif
#else
constexpr bool kAddressSanitizer = false;
#endif

/// Runs `body` in a child process limited to `seconds` and 1 GiB of address space (not under
/// AddressSanitizer, whose shadow memory needs terabytes of address space: there the time
/// limit and ASan's own allocation limits bound it). The child exits 0 if `body` returns
/// normally, 1 if it threw something. Returns a description of what happened ("ok", "threw",
/// "killed after N s", "signal N").
std::string run_bounded(const std::function<void()>& body, int seconds = 20) {
  const pid_t child = ::fork();
  if (child == 0) {
    if (!kAddressSanitizer) {
      const rlimit memory{1ull << 30, 1ull << 30};
      (void)::setrlimit(RLIMIT_AS, &memory);
    }
    try {
      body();
    } catch (...) {
      ::_exit(1);
    }
    ::_exit(0);
  }
  if (child < 0) return "fork failed";
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(seconds);
  int status = 0;
  while (::waitpid(child, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > end) {
      ::kill(child, SIGKILL);
      ::waitpid(child, &status, 0);
      return "killed after " + std::to_string(seconds) + " s (hang)";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (WIFSIGNALED(status)) return "signal " + std::to_string(WTERMSIG(status));
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "ok";
  if (WIFEXITED(status) && WEXITSTATUS(status) == 1) return "threw";
  return "status " + std::to_string(status);
}

/// `load` must throw a one-line ConfigError, and do so within the time limit.
void expect_config_error_promptly(const std::function<void()>& load, const std::string& what) {
  const std::string outcome = run_bounded([&] {
    try {
      load();
    } catch (const ConfigError& e) {
      const std::string message = e.what();
      if (message.find('\n') == std::string::npos) return;  // the contract: exit 0
    }
    ::_exit(2);  // loaded, or a multi-line message
  });
  EXPECT_EQ(outcome, "ok") << what;
}

// ---------------------------------------------------------------------------------------------
// Found by fuzz_vehicle_config and fuzz_sensors_config (timeouts, then out of memory): yaml-cpp
// 0.7's YAML::LoadAll never returns on a token that cannot start a node outside a flow
// collection - a stray ',' at the top level or after a document. Its parser reports an endless
// series of null documents without consuming the token. The fuzzer's inputs were configs/*.yaml
// with a ',' inserted at the start of a line; the minimized input is the single byte ",".
// Fix: parse_yaml (lib/io/yaml_reader.cpp) first counts the documents with an event-only pass
// and reports a document that starts where the previous one started as a syntax error.

TEST(FuzzRegression, StrayCommaIsASyntaxErrorNotAHang) {
  for (const std::string& text : {std::string(","), std::string("- a\n,"),
                                 std::string("a: 1\n...\n,\n"), std::string("format: x\n,\n"),
                                 std::string(",\nformat: ridesense-vehicle\nversion: 1\n")}) {
    expect_config_error_promptly([&] { (void)parse_yaml(text, "fuzz.yaml"); },
                                 "parse_yaml(\"" + one_line(text) + "\")");
  }
  expect_config_error_promptly([] { (void)load_vehicle_from_string(",", "v.yaml"); },
                               "load_vehicle_from_string");
  expect_config_error_promptly([] { (void)load_sensors_from_string("- a\n,", "s.yaml"); },
                               "load_sensors_from_string");
  expect_config_error_promptly([] { (void)load_scenarios_from_string(",", "c.yaml"); },
                               "load_scenarios_from_string");
  expect_config_error_promptly([] { (void)read_reduced_model_from_string(",", "r.yaml"); },
                               "read_reduced_model_from_string");
  expect_config_error_promptly([] { (void)read_tuning_from_string(",", "t.yaml"); },
                               "read_tuning_from_string");
  expect_config_error_promptly([] { (void)PaperTables::load_from_string(",", "p.yaml"); },
                               "PaperTables::load_from_string");
}

TEST(FuzzRegression, StrayCommaErrorSaysWhere) {
  try {
    (void)parse_yaml("a: 1\n...\n,\n", "x.yaml");
    ADD_FAILURE() << "a stray ',' was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line(), 3) << e.what();
    EXPECT_EQ(e.key_path(), "(document)");
    EXPECT_EQ(e.got(), "\",\"") << e.what();
    EXPECT_NE(e.problem().find("invalid YAML"), std::string::npos) << e.what();
  }
  // Real multi-document files are still reported as such, at the second document's node.
  try {
    (void)parse_yaml("a: 1\n---\nb: 2\n", "two.yaml");
    ADD_FAILURE() << "two documents were accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.line(), 3) << e.what();
    EXPECT_EQ(e.got(), "2 documents") << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// PaperTables::load_from_string flattens the whole document recursively and expanded every use
// of a YAML alias: an alias inside its own anchor ("a: &x [*x]", 11 bytes) recursed until the
// stack overflowed (AddressSanitizer: stack-overflow in flatten), and ten levels of ten aliases
// ("billion laughs", 511 bytes) asked for 10^9 entries (timeout). Both were made by hand from
// reading flatten() and confirmed with fuzz_paper_tables (docs/testing.md, "Fuzzing").
// Fix: at most 64 levels and 50000 nodes, counting each use of an alias (reported as errors).

TEST(FuzzRegression, PaperTablesAliasCycleIsAnErrorNotAStackOverflow) {
  for (const std::string& text : {std::string("a: &x [*x]\n"), std::string("a: &x {b: *x}\n"),
                                 std::string("t:\n  a: &x\n    - 1\n    - *x\n")}) {
    expect_config_error_promptly([&] { (void)PaperTables::load_from_string(text, "p.yaml"); },
                                 "PaperTables::load_from_string(\"" + one_line(text) + "\")");
  }
  try {
    (void)PaperTables::load_from_string("a: &x [*x]\n", "p.yaml");
    ADD_FAILURE() << "a self-referential alias was accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.problem(), "nested too deeply") << e.what();
    EXPECT_EQ(e.file(), "p.yaml");
  }
}

TEST(FuzzRegression, PaperTablesBillionLaughsIsAnErrorNotAHang) {
  std::string text = "l0: &l0 [x, x, x, x, x, x, x, x, x, x]\n";
  for (int i = 1; i < 10; ++i) {
    text += "l" + std::to_string(i) + ": &l" + std::to_string(i) + " [";
    for (int k = 0; k < 10; ++k) text += (k ? ", *l" : "*l") + std::to_string(i - 1);
    text += "]\n";
  }
  expect_config_error_promptly([&] { (void)PaperTables::load_from_string(text, "p.yaml"); },
                               "ten levels of ten aliases");
  try {
    (void)PaperTables::load_from_string(text, "p.yaml");
    ADD_FAILURE() << "10^9 entries were accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.problem(), "too many entries") << e.what();
  }
  // Aliases themselves are fine: a small expansion loads, each use a copy.
  const PaperTables ok =
      PaperTables::load_from_string("table_a: &x [1, 2, 3]\ntable_b: *x\n", "p.yaml");
  EXPECT_EQ(ok.triple("table_b"), (std::array<double, 3>{1, 2, 3}));
}

// ---------------------------------------------------------------------------------------------
// load_scenarios expanded the matrix without a bound: 150 speeds, heights and lengths (2.7 KB)
// are 2 x 150^3 x 3 = 20 million runs, which took over 30 s and gigabytes under the fuzz build
// (made by hand from reading read_matrix and confirmed with fuzz_scenarios_config).
// Fix: at most kMaxScenarioRuns (100000) runs, checked before the expansion.

std::string big_matrix(int n) {
  std::string speeds, heights;
  for (int i = 1; i <= n; ++i) {
    char b[32];
    std::snprintf(b, sizeof b, "%s%.1f", i > 1 ? ", " : "", 0.1 * i);
    speeds += b;
    std::snprintf(b, sizeof b, "%s%.2f", i > 1 ? ", " : "", 0.01 * i);
    heights += b;
  }
  return "format: ridesense-scenarios\nversion: 1\nmatrix:\n  shape: [bump, pothole]\n"
         "  speed_mps: [" + speeds + "]\n  height_m: [" + heights + "]\n  length_m: [" +
         heights + "]\n  side: [both, left, right]\n";
}

TEST(FuzzRegression, HugeScenarioMatrixIsAnErrorNotAHang) {
  const std::string text = big_matrix(150);
  expect_config_error_promptly([&] { (void)load_scenarios_from_string(text, "m.yaml"); },
                               "a matrix of 20 million runs");
  try {
    (void)load_scenarios_from_string(text, "m.yaml");
    ADD_FAILURE() << "20 million runs were accepted";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.problem(), "too many runs") << e.what();
    EXPECT_EQ(e.key_path(), "matrix") << e.what();
    EXPECT_EQ(e.line(), 4) << e.what();  // the matrix's first key
    EXPECT_NE(e.got().find("2 shapes x 150 speeds x 150 heights x 150 lengths x 3 sides"),
              std::string::npos)
        << e.what();
  }
  // 2 x 20 x 20 x 20 x 3 = 48000 runs: still allowed.
  EXPECT_EQ(load_scenarios_from_string(big_matrix(20), "m.yaml").runs.size(), 48000u);
}

// ---------------------------------------------------------------------------------------------
// HDF5 reader: sizes come from the file. fuzz_hdf5_reader's timeouts and out-of-memory reports
// were all inside libhdf5 (docs/testing.md), but they showed that a damaged file can claim any
// shape; read_table allocated rows * cols doubles for whatever the file said (the product can
// even wrap around 64 bits, and H5Dread would then write past the buffer). These files are made
// here with the HDF5 C API: a chunked dataset whose chunks were never written stores nothing,
// whatever its shape. Fix: read_table checks the shape (at most 2 GiB) and that the file stores
// the data before it allocates.

class Hdf5SizeGuard : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::temp_directory_path() /
             ("ridesense_fuzz_regression_" + std::to_string(::getpid()) + ".h5"))
                .string();
  }
  void TearDown() override { std::filesystem::remove(path_); }

  /// A file with a float64 table "/t" of shape [rows, cols], chunked, no chunk written, with
  /// the attributes "columns" (cols names) and "unit".
  void write_unwritten_table(hsize_t rows, hsize_t cols) {
    const std::lock_guard<std::mutex> lock(hdf5_mutex());
    const hid_t file = H5Fcreate(path_.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const hsize_t dims[2] = {rows, cols};
    const hsize_t chunk[2] = {1, 1};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(dcpl, 2, chunk);
    const hid_t dataset =
        H5Dcreate2(file, "/t", H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    ASSERT_GE(dataset, 0);
    H5Dclose(dataset);
    H5Pclose(dcpl);
    H5Sclose(space);
    H5Fclose(file);
  }

  std::string error_of_read_table() const {
    try {
      (void)Hdf5Reader(path_).read_table("/t");
    } catch (const Hdf5Error& e) {
      return e.what();
    } catch (const std::exception& e) {
      return std::string("undocumented exception: ") + e.what();
    }
    return "no error";
  }

  std::string path_;
};

TEST_F(Hdf5SizeGuard, ShapeBeyondAnyMemoryIsAnError) {
  // 2^40 x 2^30 values: 2^73 bytes, more than 64 bits can count.
  write_unwritten_table(hsize_t{1} << 40, hsize_t{1} << 30);
  std::string message;
  const std::string outcome = run_bounded([&] {
    message = error_of_read_table();
    if (message.find("is larger than the 2 GiB a table may have") == std::string::npos) {
      ::_exit(3);
    }
  });
  EXPECT_EQ(outcome, "ok");
  EXPECT_NE(error_of_read_table().find("shape [1099511627776, 1073741824]"), std::string::npos)
      << error_of_read_table();
}

TEST_F(Hdf5SizeGuard, ShapeWithoutStoredDataIsAnError) {
  // 10^6 x 100 values (800 MB) in a file of a few KB: the data was never written.
  write_unwritten_table(1000000, 100);
  const std::string message = error_of_read_table();
  EXPECT_NE(message.find("the file stores 0 bytes of data for 800000000 bytes of values"),
            std::string::npos)
      << message;
}

}  // namespace
}  // namespace ridesense::io
