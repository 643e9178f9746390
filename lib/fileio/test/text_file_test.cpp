// io::write_file_atomically: the text writer every tool's YAML/CSV/Markdown output goes through.
#include "fileio/text_file.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace ridesense::io {
namespace {

namespace fs = std::filesystem;

class TextFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    folder_ = fs::temp_directory_path() /
              ("ridesense_text_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(folder_, ec);
  }
  std::string path(const std::string& name) const { return (folder_ / name).string(); }
  static std::string read(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  }
  static std::string error_of(const std::string& p, const std::string& text) {
    try {
      write_file_atomically(p, text, "table CSV");
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "";
  }
  fs::path folder_;
};

TEST_F(TextFileTest, WritesAndReplacesARegularFileLeavingNoTemporary) {
  const std::string file = path("sub/t.csv");
  write_file_atomically(file, "a,b\n1,2\n", "table CSV");
  EXPECT_EQ(read(file), "a,b\n1,2\n");
  write_file_atomically(file, "x\n", "table CSV");
  EXPECT_EQ(read(file), "x\n");
  EXPECT_FALSE(fs::exists(file + ".tmp"));
}

TEST_F(TextFileTest, AFifoIsNotReplacedByARegularFile) {
  // (docs/bad_inputs.md, G17: a device node such as /dev/full went the same way, as root.)
  const std::string fifo = path("pipe");
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string message = error_of(fifo, "x\n");
  EXPECT_EQ(message, "cannot write the table CSV " + fifo +
                         ": not a regular file (a device, FIFO or socket): it is left as it is");
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_FALSE(fs::exists(fifo + ".tmp"));
}

TEST_F(TextFileTest, AFolderIsRefused) {
  fs::create_directories(path("dir"));
  EXPECT_EQ(error_of(path("dir"), "x"), "cannot write the table CSV " + path("dir") + ": it is a folder");
}

TEST_F(TextFileTest, EnsureWritableFolderCreatesItAndLeavesNothing) {
  const std::string dir = path("a/b");
  ensure_writable_folder(dir);
  EXPECT_TRUE(fs::is_directory(dir));
  EXPECT_TRUE(fs::is_empty(dir));  // the probe file is gone
}

TEST_F(TextFileTest, EnsureWritableFolderNamesAFileInTheWay) {
  write_file_atomically(path("file"), "x", "file");
  try {
    ensure_writable_folder(path("file/sub"), "--out");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("--out " + path("file/sub") + ": cannot create the folder: ", 0), 0u)
        << e.what();
  }
}

TEST_F(TextFileTest, EnsureWritableFolderRefusesAReadOnlyFolder) {
  if (::geteuid() == 0) GTEST_SKIP() << "root ignores folder permissions";
  const std::string dir = path("ro");
  fs::create_directories(dir);
  fs::permissions(dir, fs::perms::owner_read | fs::perms::owner_exec);
  try {
    ensure_writable_folder(dir);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "output folder " + dir + ": cannot create files in it: Permission denied");
  }
  fs::permissions(dir, fs::perms::owner_all);
}

}  // namespace
}  // namespace ridesense::io
