// Temporary file names, their registry, stale-file cleanup and the durable rename
// (fileio/hdf5_temp_file.h; docs/hdf5.md, "Temporary file names").
#include "fileio/hdf5_temp_file.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>
#include <system_error>

#include "fileio/hdf5_detail.h"
#include "fileio/hdf5_lock.h"
#include "fileio/hdf5_writer.h"

namespace ridesense::io {
namespace detail {

namespace fs = std::filesystem;

void sync_path(const std::string& path, bool is_folder, const std::string& file_for_errors) {
  const int fd = ::open(path.c_str(), (is_folder ? O_DIRECTORY : 0) | O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    if (is_folder) return;  // best effort: some filesystems cannot open folders for sync
    fail(file_for_errors, "", "cannot open for fsync: " + std::string(std::strerror(errno)));
  }
  const int status = ::fsync(fd);
  const int fsync_errno = errno;
  ::close(fd);
  if (status != 0 && !is_folder) {
    fail(file_for_errors, "", "fsync failed: " + std::string(std::strerror(fsync_errno)));
  }
}

// Final paths being written by live writers of this process (guarded by hdf5_mutex()).
std::set<std::string>& active_final_paths() {
  static std::set<std::string> paths;
  return paths;
}

// Temporary paths of live writers of this process (guarded by hdf5_mutex()): the stale-file
// cleanup never removes one of them, even though their pid is this process's.
std::set<std::string>& active_temp_paths() {
  static std::set<std::string> paths;
  return paths;
}

std::string normalized_key(const std::string& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  return ec ? path : absolute.lexically_normal().string();
}

namespace {

// ---------------------------------------------------------------------------------------------
// Temporary file names (docs/hdf5.md, "Temporary file names").
//
// "<dir>/<stem>.<pid>.<n><ext>.tmp" for the final path "<dir>/<stem><ext>" (ext = the last
// extension, ".h5"): run.h5 -> run.4242.7.h5.tmp. The pid and a process-wide counter make the
// name unique per process and writer; the ".h5.tmp" ending keeps the old globs (*.h5.tmp,
// *.tmp) matching, and a name never ends in ".h5", so no reader of *.h5 sees it.

std::atomic<std::uint64_t> g_temp_counter{0};

struct TempName {
  std::string stem, extension;  // of the final file name
};

TempName split_final_name(const std::string& final_path) {
  const fs::path name = fs::path(final_path).filename();
  return TempName{name.stem().string(), name.extension().string()};
}

std::string temp_file_name(const TempName& parts, long pid, std::uint64_t counter) {
  return parts.stem + "." + std::to_string(pid) + "." + std::to_string(counter) + parts.extension +
         ".tmp";
}

bool all_digits(const std::string& s) {
  return !s.empty() && s.size() <= 19 &&
         std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// If `file_name` is a temporary name of the final file `parts` ("<stem>.<pid>.<n><ext>.tmp"),
// the pid; if it is the old shared name "<stem><ext>.tmp", 0; otherwise -1.
long temp_file_owner(const TempName& parts, const std::string& file_name) {
  const std::string final_name = parts.stem + parts.extension;
  if (file_name == final_name + ".tmp") return 0;
  const std::string prefix = parts.stem + ".";
  const std::string suffix = parts.extension + ".tmp";
  if (file_name.size() <= prefix.size() + suffix.size() ||
      file_name.compare(0, prefix.size(), prefix) != 0 ||
      file_name.compare(file_name.size() - suffix.size(), suffix.size(), suffix) != 0) {
    return -1;
  }
  const std::string middle =
      file_name.substr(prefix.size(), file_name.size() - prefix.size() - suffix.size());
  const std::size_t dot = middle.find('.');
  if (dot == std::string::npos) return -1;
  const std::string pid = middle.substr(0, dot), counter = middle.substr(dot + 1);
  if (!all_digits(pid) || !all_digits(counter)) return -1;
  const long value = std::stol(pid);
  return value > 0 ? value : -1;
}

// True if a process with this pid exists (in this pid namespace).
bool process_alive(long pid) {
  if (pid <= 0) return false;
  if (::kill(static_cast<pid_t>(pid), 0) == 0) return true;
  return errno != ESRCH;  // EPERM: it exists, it is someone else's
}

// True if some process holds a lock on the file (HDF5 1.10+ flock()s every file it has open,
// exclusively when writing, unless HDF5_USE_FILE_LOCKING=FALSE). Unknown counts as locked.
bool file_is_locked(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0) return errno != ENOENT;
  const bool locked = ::flock(fd, LOCK_SH | LOCK_NB) != 0;
  ::close(fd);  // also releases our lock
  return locked;
}

}  // namespace

// Removes the temporary files of `final_path` that no live writer owns: their writer was
// killed. Caller holds hdf5_mutex() (for active_temp_paths()). Never throws.
std::size_t remove_stale_temps_locked(const std::string& final_path) noexcept {
  std::size_t removed = 0;
  try {
    const TempName parts = split_final_name(final_path);
    if (parts.stem.empty()) return 0;
    fs::path folder = fs::path(final_path).parent_path();
    if (folder.empty()) folder = ".";
    std::error_code ec;
    fs::directory_iterator it(folder, ec), end;
    const long self = static_cast<long>(::getpid());
    for (; !ec && it != end; it.increment(ec)) {
      const std::string name = it->path().filename().string();
      const long owner = temp_file_owner(parts, name);
      if (owner < 0) continue;
      std::error_code type_ec;
      if (!it->is_regular_file(type_ec) || type_ec) continue;
      const std::string path = it->path().string();
      if (owner == self) {
        if (active_temp_paths().count(normalized_key(path))) continue;  // one of ours, live
      } else if (owner > 0 && process_alive(owner)) {
        continue;  // another live process on this machine is writing it
      }
      // The owner is gone (or a pre-pid "<final>.tmp"); a lock means someone still writes it
      // (e.g. a process in another pid namespace sharing the folder).
      if (file_is_locked(path)) continue;
      std::error_code rm_ec;
      if (fs::remove(path, rm_ec) && !rm_ec) ++removed;
    }
  } catch (...) {
    // Best effort: a leftover temporary file is harmless (readers never open *.tmp).
  }
  return removed;
}

std::string next_temp_path(const std::string& final_path) {
  const fs::path folder = fs::path(final_path).parent_path();
  const std::string name =
      temp_file_name(split_final_name(final_path), static_cast<long>(::getpid()), ++g_temp_counter);
  return folder.empty() ? name : (folder / name).string();
}

void rename_into_place(const std::string& temp_path, const std::string& final_path,
                       bool sync_folder) {
  // rename(2) is atomic: the final path names the old complete file or the new complete one,
  // never a partial one. Several writers of one file (other processes) each rename their own
  // complete temporary file: the last rename wins.
  if (std::rename(temp_path.c_str(), final_path.c_str()) != 0) {
    fail(final_path, "",
         "cannot rename " + temp_path + " to it: " + std::string(std::strerror(errno)));
  }
  if (sync_folder) {
    const fs::path parent = fs::path(final_path).parent_path();
    sync_path(parent.empty() ? "." : parent.string(), /*is_folder=*/true, final_path);
  }
}

}  // namespace detail

std::size_t remove_stale_temp_files(const std::string& final_path) {
  if (final_path.empty()) return 0;
  detail::ApiLock lock;
  return detail::remove_stale_temps_locked(final_path);
}

void sync_committed_files(const std::vector<std::string>& final_paths) {
  namespace fs = std::filesystem;
  // The distinct folders of the files that still exist: the renames live in them.
  std::set<std::string> folders;
  std::vector<std::string> files;
  for (const std::string& path : final_paths) {
    std::error_code ec;
    if (path.empty() || !fs::is_regular_file(path, ec)) continue;
    files.push_back(path);
    const fs::path parent = fs::path(path).parent_path();
    folders.insert(parent.empty() ? "." : parent.string());
  }
#ifdef __linux__
  // One syncfs per filesystem: it writes back every dirty page and the journal once, where an
  // fsync per file waits for a journal commit each (docs/hdf5.md, "Durability").
  std::map<dev_t, std::string> filesystems;  // device -> one folder on it
  for (const std::string& folder : folders) {
    struct stat st {};
    if (::stat(folder.c_str(), &st) != 0) {
      detail::fail(folder, "", "cannot stat the folder to sync it: " + std::string(std::strerror(errno)));
    }
    filesystems.emplace(st.st_dev, folder);
  }
  for (const auto& entry : filesystems) {
    const std::string& folder = entry.second;
    const int fd = ::open(folder.c_str(), O_DIRECTORY | O_RDONLY | O_CLOEXEC);
    if (fd < 0) {
      detail::fail(folder, "", "cannot open the folder to sync it: " + std::string(std::strerror(errno)));
    }
    const int status = ::syncfs(fd);
    const int sync_errno = errno;
    ::close(fd);
    if (status != 0) {
      detail::fail(folder, "", "syncfs failed: " + std::string(std::strerror(sync_errno)));
    }
  }
#else
  for (const std::string& file : files) detail::sync_path(file, /*is_folder=*/false, file);
  for (const std::string& folder : folders) detail::sync_path(folder, /*is_folder=*/true, folder);
#endif
}

}  // namespace ridesense::io
