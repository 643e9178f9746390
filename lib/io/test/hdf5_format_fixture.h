// Test helpers shared by the tests of the HDF5 file formats of lib/io (estimate and open-loop
// files): a scratch folder of the running test, the Hdf5Error a read throws, and the check that
// a reader refuses a file of another format.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

#include "fileio/hdf5_file.h"

namespace ridesense::io::testing {

/// A new empty folder <temp>/<prefix><pid>_<test name>, removed with everything in it at the end.
class ScratchFolder {
 public:
  explicit ScratchFolder(const std::string& prefix) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = std::filesystem::temp_directory_path() /
              (prefix + std::to_string(::getpid()) + "_" + (info ? info->name() : "none"));
    std::filesystem::remove_all(folder_);
    std::filesystem::create_directories(folder_);
  }
  ~ScratchFolder() {
    std::error_code ec;
    std::filesystem::remove_all(folder_, ec);
  }
  ScratchFolder(const ScratchFolder&) = delete;
  ScratchFolder& operator=(const ScratchFolder&) = delete;

  std::string path(const std::string& name) const { return (folder_ / name).string(); }

 private:
  std::filesystem::path folder_;
};

/// Writes a complete file of `format` (version 1) with nothing in it at `path`.
inline void write_file_of_format(const std::string& path, const std::string& format) {
  Hdf5Writer w(path);
  w.set_format(format, 1);
  w.commit();
}

/// The Hdf5Error `read()` throws; fails the test (and gives an empty error) if it throws none.
template <typename Read>
Hdf5Error hdf5_error_of(Read read) {
  try {
    read();
  } catch (const Hdf5Error& e) {
    return e;
  }
  ADD_FAILURE() << "expected an io::Hdf5Error";
  return Hdf5Error("", "", "");
}

/// A reader of format `expected_format` on a complete file of another format ("ridesense-other")
/// at `path`: the error names the attribute and both formats.
template <typename Read>
void expect_another_format_refused(const std::string& path, const std::string& expected_format,
                                   Read read) {
  write_file_of_format(path, "ridesense-other");
  EXPECT_EQ(hdf5_error_of([&] { read(path); }).problem(),
            "attribute \"format\" is \"ridesense-other\", expected \"" + expected_format + "\"");
}

}  // namespace ridesense::io::testing
