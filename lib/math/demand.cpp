#include "math/demand.h"

namespace ridesense::demand_detail {
namespace {

/// __FILE__ from the last "/lib/" or "/apps/" on (the build passes absolute paths), else as is.
std::string source_path(const std::string& file) {
  std::size_t cut = std::string::npos;
  for (const char* folder : {"/lib/", "/apps/"}) {
    const std::size_t at = file.rfind(folder);
    if (at != std::string::npos && (cut == std::string::npos || at > cut)) cut = at;
  }
  return cut == std::string::npos ? file : file.substr(cut + 1);
}

}  // namespace

void fail(const char* file, int line, const char* condition, const std::string& message) {
  throw InternalError(source_path(file) + ":" + std::to_string(line) + ": RIDESENSE_DEMAND(" + condition +
                      ") failed: " + message);
}

}  // namespace ridesense::demand_detail
