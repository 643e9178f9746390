// The internal-invariant tier of ridesense's errors (docs/architecture.md, "Errors and exit
// codes"): a check that stays on in every build, Release included, in the style of Drake's
// DRAKE_DEMAND.
//
//   RIDESENSE_DEMAND(condition, message)
//
// If `condition` is false, throws ridesense::InternalError whose what() is one line
//   <file>:<line>: RIDESENSE_DEMAND(<condition text>) failed: <message>
// (<file> relative to the source tree, e.g. lib/estimation/ekf.cpp). `message` (anything a
// std::string can be built from) is evaluated only when the check fails, so a check in a hot
// loop costs one comparison.
//
// For programming errors only: a size that does not match, a precondition of a function that
// no configuration, file or flag can reach. Input from a user (configs, files, flags) is never
// checked with it: that is reported as std::invalid_argument, io::ConfigError or io::Hdf5Error
// with a one-line message naming the file, place and value (exit 2), and a numerical failure as
// a status of the run (exit 1). The apps report an InternalError as exit 70 (EX_SOFTWARE).
#pragma once

#include <stdexcept>
#include <string>

namespace ridesense {

/// A broken internal invariant: a bug in ridesense, never a problem with the input.
class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace demand_detail {

/// Throws InternalError "<file>:<line>: RIDESENSE_DEMAND(<condition>) failed: <message>";
/// `file` is __FILE__, shortened to the part from its last "lib/" or "apps/" folder on.
[[noreturn]] void fail(const char* file, int line, const char* condition, const std::string& message);

}  // namespace demand_detail
}  // namespace ridesense

#define RIDESENSE_DEMAND(condition, message)                                                  \
  do {                                                                                        \
    if (!(condition)) ::ridesense::demand_detail::fail(__FILE__, __LINE__, #condition, (message)); \
  } while (false)
