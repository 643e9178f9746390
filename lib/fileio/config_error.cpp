#include "fileio/config_error.h"

#include <cstdio>
#include <utility>

namespace ridesense::io {

namespace {

constexpr std::size_t kNoLimit = std::string::npos;

std::string format_message(const std::string& file, int line, const std::string& key_path,
                           const std::string& problem, const std::string& got,
                           const std::string& expected) {
  std::string message = file;
  if (line > 0) message += ":" + std::to_string(line);
  message += ": " + key_path + ": " + problem + " (got " + got + "; expected " + expected + ")";
  return message;
}

}  // namespace

std::string one_line(const std::string& text, std::size_t max_length) {
  std::string out;
  for (const char c : text) {
    if (out.size() >= max_length) {
      out += "...";
      break;
    }
    const auto byte = static_cast<unsigned char>(c);
    if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (byte < 0x20 || byte == 0x7f) {
      char escaped[8];
      std::snprintf(escaped, sizeof escaped, "\\x%02x", byte);
      out += escaped;
    } else {
      out += c;  // printable ASCII and UTF-8 continuation bytes pass unchanged
    }
  }
  return out;
}

ConfigError::ConfigError(std::string file, int line, std::string key_path, std::string problem,
                         std::string got, std::string expected)
    : std::runtime_error(format_message(one_line(file, kNoLimit), line,
                                        one_line(key_path, kNoLimit), one_line(problem, kNoLimit),
                                        one_line(got), one_line(expected, kNoLimit))),
      file_(std::move(file)),
      line_(line),
      key_path_(std::move(key_path)),
      problem_(std::move(problem)),
      got_(std::move(got)),
      expected_(std::move(expected)) {}

}  // namespace ridesense::io
