// Tests of the temporary files of io::Hdf5Writer (docs/hdf5.md, "Temporary file names"): the
// name is unique per process and writer, leftovers of killed writers are removed by the next
// writer of the same file (never a live writer's file, of this or another process), commit()
// renames only the file the writer created, and two processes writing the same file at once
// both finish with a complete file.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "fileio/hdf5_file.h"

extern char** environ;

namespace ridesense::io {
namespace {

namespace fs = std::filesystem;

constexpr const char* kFormat = "ridesense-temp-name-test";

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

std::vector<std::string> names_in(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

void fill(Hdf5Writer& out, const std::string& marker) {
  out.set_format(kFormat, 1);
  const std::vector<double> values = {1, 2, 3, 4, 5, 6};
  out.write_table("/t", 3, 2, values.data(), {"a", "b"}, {"m", "s"});
  out.write_text("/marker", marker);
}

/// A pid that no process has: a child that exited and was reaped (not reused within a test).
long dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return static_cast<long>(child);
}

class Hdf5TempNameTest : public ::testing::Test {
 protected:
  void SetUp() override {
    folder_ = fs::temp_directory_path() /
              ("ridesense_hdf5_temp_name_" + std::to_string(::getpid()) + "_" +
               ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(folder_);
    fs::create_directories(folder_);
  }
  void TearDown() override { fs::remove_all(folder_); }
  std::string path(const std::string& name) const { return (folder_ / name).string(); }

  fs::path folder_;
};

TEST_F(Hdf5TempNameTest, NameHoldsPidAndCounterAndKeepsTheTmpEnding) {
  const std::string file = path("run.h5");
  const std::regex form("run\\." + std::to_string(::getpid()) + "\\.([0-9]+)\\.h5\\.tmp");
  std::string first_counter;
  {
    Hdf5Writer out(file);
    const fs::path temp(out.temp_path());
    EXPECT_EQ(temp.parent_path(), folder_);
    std::smatch m;
    const std::string name = temp.filename().string();
    ASSERT_TRUE(std::regex_match(name, m, form)) << name;
    first_counter = m[1];
    EXPECT_TRUE(fs::exists(temp));  // created at once (O_EXCL), before any HDF5 call
    fill(out, "first");
    out.commit();
  }
  // The next writer of the same file gets another name.
  Hdf5Writer again(file);
  std::smatch m;
  const std::string name = fs::path(again.temp_path()).filename().string();
  ASSERT_TRUE(std::regex_match(name, m, form)) << name;
  EXPECT_NE(m[1], first_counter);
}

TEST_F(Hdf5TempNameTest, WritersOfDifferentFilesHaveDifferentNames) {
  Hdf5Writer a(path("a.h5"));
  Hdf5Writer b(path("b.h5"));
  Hdf5Writer c(path("noext"));
  EXPECT_NE(a.temp_path(), b.temp_path());
  EXPECT_TRUE(std::regex_match(fs::path(c.temp_path()).filename().string(),
                               std::regex("noext\\.[0-9]+\\.[0-9]+\\.tmp")))
      << c.temp_path();
  // A second writer of the same file in one process is still refused.
  try {
    Hdf5Writer clash(path("a.h5"));
    ADD_FAILURE() << "a second writer of a.h5 was accepted";
  } catch (const Hdf5Error& e) {
    EXPECT_NE(std::string(e.what()).find("already writing"), std::string::npos) << e.what();
  }
}

TEST_F(Hdf5TempNameTest, LeftoversOfKilledWritersAreRemovedByTheNextWriter) {
  const long dead = dead_pid();
  const std::string stale = path("run." + std::to_string(dead) + ".3.h5.tmp");
  const std::string legacy = path("run.h5.tmp");  // the shared name of earlier versions
  const std::string ours_dead = path("run." + std::to_string(::getpid()) + ".999999.h5.tmp");
  write_bytes(stale, "half-written");
  write_bytes(legacy, "half-written");
  write_bytes(ours_dead, "an earlier process with this pid");
  // Not temporary files of run.h5: left alone.
  const std::vector<std::string> unrelated = {
      "other." + std::to_string(dead) + ".1.h5.tmp", "run.x.1.h5.tmp",
      "run.5." + std::to_string(dead) + ".1.h5.tmp",  // a temporary file of "run.5.h5"
      "run.h5.bak", "run." + std::to_string(dead) + ".1.h5"};
  for (const std::string& name : unrelated) write_bytes(path(name), "keep");

  Hdf5Writer out(path("run.h5"));
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_FALSE(fs::exists(legacy));
  EXPECT_FALSE(fs::exists(ours_dead));
  fill(out, "new");
  out.commit();
  std::vector<std::string> expected = unrelated;
  expected.push_back("run.h5");
  std::sort(expected.begin(), expected.end());
  EXPECT_EQ(names_in(folder_), expected);
}

TEST_F(Hdf5TempNameTest, RemoveStaleTempFilesKeepsLiveAndLockedOnes) {
  const long dead = dead_pid();
  const std::string file = path("run.h5");
  // A live process's file (our parent is alive while we run).
  const std::string live = path("run." + std::to_string(::getppid()) + ".1.h5.tmp");
  write_bytes(live, "being written by a live process");
  // A dead pid, but someone holds a lock on it (a writer in another pid namespace).
  const std::string locked = path("run." + std::to_string(dead) + ".2.h5.tmp");
  write_bytes(locked, "locked");
  const int fd = ::open(locked.c_str(), O_RDONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX), 0);
  const std::string stale = path("run." + std::to_string(dead) + ".4.h5.tmp");
  {
    Hdf5Writer writing(file);  // this process's own live writer (its cleanup keeps both)
    EXPECT_TRUE(fs::exists(live));
    EXPECT_TRUE(fs::exists(locked));
    write_bytes(stale, "stale");
    EXPECT_EQ(remove_stale_temp_files(file), 1u);  // only `stale`
    EXPECT_TRUE(fs::exists(writing.temp_path()));
    EXPECT_EQ(file_bytes(live), "being written by a live process");
    EXPECT_TRUE(fs::exists(locked));
    EXPECT_FALSE(fs::exists(stale));
  }
  ::close(fd);  // lock released: now it is stale
  EXPECT_EQ(remove_stale_temp_files(file), 1u);
  EXPECT_FALSE(fs::exists(locked));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_EQ(remove_stale_temp_files(path("missing/run.h5")), 0u);
  EXPECT_EQ(remove_stale_temp_files(""), 0u);
}

TEST_F(Hdf5TempNameTest, CommitRenamesOnlyTheFileTheWriterCreated) {
  const std::string file = path("run.h5");
  {
    Hdf5Writer old(file);
    fill(old, "old");
    old.commit();
  }
  const std::string before = file_bytes(file);
  Hdf5Writer out(file);
  fill(out, "new");
  const std::string temp = out.temp_path();
  // Someone replaces the temporary file while it is written.
  fs::remove(temp);
  write_bytes(temp, "not this writer's file");
  try {
    out.commit();
    ADD_FAILURE() << "commit() renamed a file the writer did not create";
  } catch (const Hdf5Error& e) {
    EXPECT_NE(std::string(e.what()).find("removed or replaced"), std::string::npos) << e.what();
  }
  EXPECT_EQ(file_bytes(file), before);  // the complete old file, untouched
  EXPECT_EQ(file_bytes(temp), "not this writer's file");
}

// ---------------------------------------------------------------------------------------------
// Two processes: this test binary runs itself again as the second writer.

constexpr const char* kChildFileVariable = "RIDESENSE_TEMP_NAME_CHILD_FILE";

bool wait_for(const std::string& path, std::chrono::seconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!fs::exists(path)) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// The second process (only when started by TwoProcessesWriteTheSameFileAtOnce): writes the file,
// says where its temporary file is, waits for "go", commits.
TEST(Hdf5TempNameChild, WriterProcess) {
  const char* file = std::getenv(kChildFileVariable);
  if (file == nullptr) GTEST_SKIP() << "only run as the child of TwoProcessesWriteTheSameFileAtOnce";
  const fs::path folder = fs::path(file).parent_path();
  Hdf5Writer out(file);
  fill(out, "child");
  write_bytes((folder / "child_temp.part").string(), out.temp_path());
  fs::rename(folder / "child_temp.part", folder / "child_temp");
  ASSERT_TRUE(wait_for((folder / "go").string(), std::chrono::seconds(60)));
  out.commit();
}

TEST_F(Hdf5TempNameTest, TwoProcessesWriteTheSameFileAtOnce) {
  const std::string file = path("run.h5");
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::vector<std::string> env_strings = {std::string(kChildFileVariable) + "=" + file};
  for (char** e = environ; *e; ++e) env_strings.emplace_back(*e);
  std::vector<char*> envp;
  for (std::string& s : env_strings) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::string arg0 = self, arg1 = "--gtest_filter=Hdf5TempNameChild.WriterProcess";
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  pid_t child = 0;
  ASSERT_EQ(::posix_spawn(&child, self.c_str(), nullptr, nullptr, argv, envp.data()), 0);

  bool ready = wait_for(path("child_temp"), std::chrono::seconds(60));
  if (!ready) ::kill(child, SIGKILL);
  ASSERT_TRUE(ready) << "the child writer did not start";
  const std::string child_temp = file_bytes(path("child_temp"));
  {
    Hdf5Writer out(file);  // while the child's writer is live
    EXPECT_NE(out.temp_path(), child_temp);
    EXPECT_TRUE(fs::exists(child_temp)) << "the parent's writer removed the child's live file";
    fill(out, "parent");
    write_bytes(path("go"), "");
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "child status " << status;
    // The child's complete file is there; ours replaces it only by its own rename.
    EXPECT_EQ(Hdf5Reader(file).read_text("/marker"), "child");
    EXPECT_TRUE(fs::exists(out.temp_path()));
    out.commit();
  }
  const Hdf5Reader in(file);
  in.require_format(kFormat, 1);
  EXPECT_EQ(in.read_text("/marker"), "parent");
  for (const std::string& name : names_in(folder_)) {
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "left behind: " << name;
  }
}

}  // namespace
}  // namespace ridesense::io
