// The number format of comfort's error messages (internal to lib/comfort): one definition for
// the weightings and the metrics.
#pragma once

#include <sstream>
#include <string>

namespace ridesense::comfort::detail {

/// `v` with 10 significant digits, as the messages of the weightings and metrics print it.
inline std::string format_double(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

}  // namespace ridesense::comfort::detail
