// fuzz_paper_tables: io::PaperTables::load_from_string (lib/io/paper_tables.h) on any bytes,
// then every getter on every key path of what loaded (maps by keys(), sequences by probing
// "path[i]"), plus a few malformed paths.
// Contract: load returns or throws io::ConfigError; a getter returns a value, std::nullopt for an
// absent path, or throws io::ConfigError (a present entry of another kind) - one-line messages.
#include <functional>
#include <vector>

#include "fileio/config_error.h"
#include "fuzz_support.h"
#include "io/paper_tables.h"

using namespace ridesense;

namespace {

template <typename Call>
void guarded(const char* name, Call call) {
  fuzz::guarded<io::ConfigError>(name, "ConfigError", call);
}

void probe(const io::PaperTables& t, const std::string& path) {
  const bool present = t.has(path);
  const auto expect_absent = [&](bool has_value, const char* getter) {
    if (!present && has_value) {
      fuzz::contract_violation(std::string(getter) + " found a value at absent path '" + path +
                               "'");
    }
  };
  guarded("triple", [&] { expect_absent(t.triple(path).has_value(), "triple"); });
  guarded("numbers", [&] { expect_absent(t.numbers(path).has_value(), "numbers"); });
  guarded("number", [&] { expect_absent(t.number(path).has_value(), "number"); });
  guarded("text", [&] { expect_absent(t.text(path).has_value(), "text"); });
  guarded("keys", [&] { expect_absent(t.keys(path).has_value(), "keys"); });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = fuzz::as_text(data, size);
  std::optional<io::PaperTables> tables;
  try {
    tables = io::PaperTables::load_from_string(text, "fuzz/paper_tables.yaml");
  } catch (const io::ConfigError& e) {
    fuzz::check_one_line(e, "ConfigError");
    return 0;
  } catch (...) {
    fuzz::unexpected_exception("PaperTables::load_from_string");
  }
  // Breadth-first over the document, bounded so that a wide file stays fast.
  std::vector<std::string> queue = {""};
  std::size_t visited = 0;
  for (std::size_t next = 0; next < queue.size() && visited < 4000; ++next, ++visited) {
    const std::string path = queue[next];
    probe(*tables, path);
    try {
      if (const auto keys = tables->keys(path)) {
        for (const std::string& key : *keys) queue.push_back(path.empty() ? key : path + "." + key);
        continue;
      }
    } catch (const io::ConfigError&) {
      // not a map: maybe a sequence
    }
    if (path.empty()) continue;
    for (std::size_t i = 0; i < 4000; ++i) {
      const std::string item = path + "[" + std::to_string(i) + "]";
      if (!tables->has(item)) break;
      queue.push_back(item);
    }
  }
  for (const char* odd : {".", "[", "]", "[0]", "a..b", "a[", "a[x]", "a[-1]", "a[99999999999]"}) {
    probe(*tables, odd);
  }
  return 0;
}
