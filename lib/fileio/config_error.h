// The one error type for bad user configuration (YAML files): it names the file, the line, the
// key path, the problem, the offending value and what was expected, on one line:
//
//   <file>:<line>: <key.path>: <problem> (got <value>; expected <what>)
//
// e.g. "configs/vehicle.yaml:14: front.spring.stiffness_npm: must be > 0 (got 0; expected a
// finite number > 0)". Lines are 1-based. The key path is dotted, with [i] for sequence elements
// (runs[3].speed_mps); "(document)" stands for the document as a whole (syntax errors, unreadable
// file). When no line is known (the file cannot be read) the ":<line>" part is left out.
#pragma once

#include <stdexcept>
#include <string>

namespace ridesense::io {

/// Key path of errors about the document as a whole.
inline constexpr const char* kDocumentKeyPath = "(document)";

class ConfigError : public std::runtime_error {
 public:
  /// line: 1-based; 0 = unknown (left out of the message). Every text is made single-line.
  ConfigError(std::string file, int line, std::string key_path, std::string problem,
              std::string got, std::string expected);

  const std::string& file() const { return file_; }
  int line() const { return line_; }
  const std::string& key_path() const { return key_path_; }
  const std::string& problem() const { return problem_; }
  const std::string& got() const { return got_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string file_;
  int line_;
  std::string key_path_;
  std::string problem_;
  std::string got_;
  std::string expected_;
};

/// `text` with control characters escaped (\n, \t, \xNN) and cut to `max_length` characters
/// (with "..."), so that it can be quoted inside a one-line message.
std::string one_line(const std::string& text, std::size_t max_length = 80);

}  // namespace ridesense::io
