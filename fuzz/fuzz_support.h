// Shared helpers of the fuzz targets (fuzz/*_fuzz.cpp; docs/testing.md, "Fuzzing").
//
// The contract every target checks: the loader either returns or throws its documented error
// type, whose what() is one line. Anything else - another exception type, a multi-line message,
// a broken promise about the result - is reported by contract_violation(), which prints the
// reason and aborts, so that libFuzzer keeps the input as a crash. Crashes, leaks and undefined
// behaviour are caught by the sanitizers, hangs by libFuzzer's -timeout.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <optional>
#include <string>
#include <typeinfo>
#include <utility>

namespace ridesense::fuzz {

[[noreturn]] inline void contract_violation(const std::string& what) {
  std::fprintf(stderr, "\n==== CONTRACT VIOLATION: %s\n", what.c_str());
  std::fflush(stderr);
  std::abort();
}

/// The documented error's message must be one line.
inline void check_one_line(const std::exception& e, const char* type) {
  const std::string message = e.what();
  if (message.empty()) contract_violation(std::string(type) + " with an empty message");
  if (message.find('\n') != std::string::npos || message.find('\r') != std::string::npos) {
    contract_violation(std::string(type) + " message is not one line: " + message);
  }
}

/// For a catch (...) after the documented error type: reports what escaped.
[[noreturn]] inline void unexpected_exception(const char* call) {
  try {
    throw;
  } catch (const std::exception& e) {
    contract_violation(std::string(call) + " threw an undocumented " + typeid(e).name() + ": " +
                       e.what());
  } catch (...) {
    contract_violation(std::string(call) + " threw a non-std exception");
  }
}

/// Runs `call`: returning, or throwing the documented `Error` with a one-line message, keeps the
/// contract; any other exception is a contract violation naming `name`.
template <typename Error, typename Call>
void guarded(const char* name, const char* error_type, Call call) {
  try {
    call();
  } catch (const Error& e) {
    check_one_line(e, error_type);
  } catch (...) {
    unexpected_exception(name);
  }
}

/// The input as text (YAML loaders take std::string; embedded '\0' bytes are kept).
inline std::string as_text(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// A private folder of this process for files the target must hand to a loader by path:
/// $TMPDIR/ridesense-fuzz-<pid> (scripts/fuzz.sh points TMPDIR into build-fuzz/logs/). Each input
/// file is removed after its run (RemoveOnExit); the empty folder stays, because libFuzzer may
/// end the process without running exit handlers.
inline const std::filesystem::path& scratch_folder() {
  static const std::filesystem::path folder = [] {
    const char* base = std::getenv("TMPDIR");
    std::filesystem::path p = std::filesystem::path(base && *base ? base : "/tmp") /
                              ("ridesense-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return folder;
}

/// Removes a scratch file at the end of a run.
struct RemoveOnExit {
  explicit RemoveOnExit(std::string p) : path(std::move(p)) {}
  ~RemoveOnExit() {
    std::error_code ec;
    std::filesystem::remove(path, ec);
  }
  RemoveOnExit(const RemoveOnExit&) = delete;
  RemoveOnExit& operator=(const RemoveOnExit&) = delete;
  std::string path;
};

/// Writes the input to `<scratch>/<name>` (replacing it) and returns the path.
inline std::string write_scratch_file(const std::uint8_t* data, std::size_t size,
                                      const char* name) {
  const std::string path = (scratch_folder() / name).string();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) contract_violation("fuzz harness: cannot write " + path);
  if (size > 0 && std::fwrite(data, 1, size, f) != size) {
    std::fclose(f);
    contract_violation("fuzz harness: short write to " + path);
  }
  if (std::fclose(f) != 0) contract_violation("fuzz harness: cannot close " + path);
  return path;
}

}  // namespace ridesense::fuzz
