// Test helpers: edit a YAML fixture text in place (first match), find a line, write a file.
// Shared by the model-file and tuning-file tests; every edit fails the test if its anchor text
// is missing, so a changed fixture cannot make a bad-input test pass vacuously.
#pragma once

#include <algorithm>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

namespace ridesense::io::testing {

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream stream(path, std::ios::binary | std::ios::trunc);
  ASSERT_TRUE(stream) << path;
  stream << text;
}

/// 1-based line of the first occurrence of `needle` at or after `from` (0 if absent).
inline int line_containing(const std::string& text, const std::string& needle, std::size_t from = 0) {
  const std::size_t at = text.find(needle, from);
  EXPECT_NE(at, std::string::npos) << "test fixture text not found: " << needle;
  if (at == std::string::npos) return 0;
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + at, '\n'));
}

/// (All editing helpers act on the first match at or after `start`.)
/// `text` with the first `from` replaced by `to`; the test fails if `from` is absent.
inline std::string replaced(std::string text, const std::string& from, const std::string& to,
                     std::size_t start = 0) {
  const std::size_t at = text.find(from, start);
  EXPECT_NE(at, std::string::npos) << "test fixture text not found: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// `text` with the value after the first `prefix` (up to the next ',', '}', ']', ' ' or end of
/// line) replaced by `value`.
inline std::string with_value(std::string text, const std::string& prefix, const std::string& value,
                       std::size_t start = 0) {
  const std::size_t at = text.find(prefix, start);
  EXPECT_NE(at, std::string::npos) << "test fixture text not found: " << prefix;
  if (at == std::string::npos) return text;
  const std::size_t begin = at + prefix.size();
  const std::size_t end = text.find_first_of(",}] \n", begin);
  text.replace(begin, end - begin, value);
  return text;
}

/// `text` with item `index` of the flow list on the first line containing `needle` replaced by
/// `value` ("" removes the item with its separator).
inline std::string with_list_item(std::string text, const std::string& needle, int index,
                           const std::string& value, std::size_t start = 0) {
  const std::size_t at = text.find(needle, start);
  EXPECT_NE(at, std::string::npos) << "test fixture text not found: " << needle;
  if (at == std::string::npos) return text;
  const std::size_t line_begin = text.rfind('\n', at) + 1;
  std::size_t begin = text.find('[', line_begin) + 1;
  for (int i = 0; i < index; ++i) begin = text.find(',', begin) + 2;
  const std::size_t end = text.find_first_of(",]", begin);
  if (value.empty()) {
    if (text[end] == ',') {
      text.erase(begin, end + 2 - begin);
    } else {
      text.erase(begin - 2, end - begin + 2);
    }
  } else {
    text.replace(begin, end - begin, value);
  }
  return text;
}

/// `text` without the first whole line containing `needle`.
inline std::string without_line(std::string text, const std::string& needle, std::size_t start = 0) {
  const std::size_t at = text.find(needle, start);
  EXPECT_NE(at, std::string::npos) << "test fixture text not found: " << needle;
  if (at == std::string::npos) return text;
  const std::size_t begin = text.rfind('\n', at) + 1;
  const std::size_t end = text.find('\n', at);
  text.erase(begin, end + 1 - begin);
  return text;
}

/// `text` with `line` inserted before the first line containing `needle`.
inline std::string with_line_before(std::string text, const std::string& needle, const std::string& line,
                             std::size_t start = 0) {
  const std::size_t at = text.find(needle, start);
  EXPECT_NE(at, std::string::npos) << "test fixture text not found: " << needle;
  if (at == std::string::npos) return text;
  text.insert(text.rfind('\n', at) + 1, line + "\n");
  return text;
}

/// `text` with the first whole line containing `needle` replaced by `line`.
inline std::string with_line(std::string text, const std::string& needle, const std::string& line,
                      std::size_t start = 0) {
  const std::size_t at = text.find(needle, start);
  EXPECT_NE(at, std::string::npos) << "test fixture text not found: " << needle;
  if (at == std::string::npos) return text;
  const std::size_t begin = text.rfind('\n', at) + 1;
  const std::size_t end = text.find('\n', at);
  text.replace(begin, end - begin, line);
  return text;
}


}  // namespace ridesense::io::testing
