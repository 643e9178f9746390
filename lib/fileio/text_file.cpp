#include "fileio/text_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace ridesense::io {

void write_file_atomically(const std::string& path, const std::string& text, const std::string& what) {
  auto fail = [&](const std::string& problem) {
    throw std::runtime_error("cannot write the " + what + " " + (path.empty() ? "\"\"" : path) + ": " + problem);
  };
  if (path.empty()) fail("empty path");
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) fail("it is a folder");
  // The rename below would replace whatever the path names: a device node (/dev/full, as root),
  // a FIFO or a socket would be replaced by a regular file (docs/bad_inputs.md, G17).
  const fs::file_status status = fs::status(path, ec);
  if (!ec && fs::exists(status) && !fs::is_regular_file(status)) {
    fail("not a regular file (a device, FIFO or socket): it is left as it is");
  }
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) {
    fs::create_directories(parent, ec);
    if (ec) fail("cannot create folder " + parent.string() + ": " + ec.message());
  }
  const std::string temp_path = path + ".tmp";
  std::FILE* file = std::fopen(temp_path.c_str(), "wb");
  if (file == nullptr) fail("cannot create " + temp_path + ": " + std::strerror(errno));
  std::string problem;
  if (std::fwrite(text.data(), 1, text.size(), file) != text.size()) {
    problem = std::string("write failed: ") + std::strerror(errno);
  } else if (std::fflush(file) != 0) {
    problem = std::string("flush failed: ") + std::strerror(errno);
  } else if (::fsync(fileno(file)) != 0) {
    problem = std::string("fsync failed: ") + std::strerror(errno);
  }
  if (std::fclose(file) != 0 && problem.empty()) problem = std::string("close failed: ") + std::strerror(errno);
  if (!problem.empty()) {
    std::remove(temp_path.c_str());
    fail(temp_path + ": " + problem);
  }
  if (std::rename(temp_path.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temp_path.c_str());
    fail("cannot rename " + temp_path + " to it: " + reason);
  }
}

void ensure_writable_folder(const std::string& folder, const std::string& what) {
  namespace fs = std::filesystem;
  const std::string shown = folder.empty() ? "." : folder;
  auto fail = [&](const std::string& problem) {
    throw std::runtime_error(what + " " + shown + ": " + problem);
  };
  std::error_code ec;
  if (!folder.empty()) {
    fs::create_directories(folder, ec);
    if (ec) fail("cannot create the folder: " + ec.message());
    if (!fs::is_directory(folder, ec)) fail("cannot create the folder: Not a directory");
  }
  static std::atomic<unsigned long> counter{0};
  const std::string probe = (fs::path(shown) / (".ridesense-probe." + std::to_string(::getpid()) +
                                                 "." + std::to_string(++counter)))
                                .string();
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) fail(std::string("cannot create files in it: ") + std::strerror(errno));
  ::close(fd);
  ::unlink(probe.c_str());
}

std::string yaml_number(double value) {
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof buffer, value);
  std::string text(buffer, result.ptr);
  const std::size_t exponent = text.find('e');
  if (exponent != std::string::npos && text.find('.') == std::string::npos) text.insert(exponent, ".0");
  return text;
}

std::string yaml_quoted(const std::string& text) {
  std::string out = "\"";
  for (const char c : text) {
    const auto byte = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (byte < 0x20 || byte == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", byte);
      out += escaped;
    } else {
      out += c;
    }
  }
  out += '"';
  return out;
}

}  // namespace ridesense::io
