// apps::run_main(), the one catch ladder of the six executables: what each kind of exception
// becomes (exit status and the line on stderr). The command-line tests (tests/cli/) check the
// same through the real tools for bad input and failed runs; an internal error cannot be
// brought about from a command line on purpose, so its exit status is checked here.
#include <sstream>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "cli_common.h"
#include "math/demand.h"

namespace ridesense::apps {
namespace {

/// Runs run_main("tool", body, hdf5) and returns its status; `err` receives what went to stderr.
template <class Body>
int run_capturing(Body body, std::string* err, Hdf5Errors hdf5 = Hdf5Errors::kBadInput) {
  std::ostringstream captured;
  std::streambuf* const old = std::cerr.rdbuf(captured.rdbuf());
  const int status = run_main("tool", body, hdf5);
  std::cerr.rdbuf(old);
  *err = captured.str();
  return status;
}

TEST(RunMain, ReturnsTheStatusOfTheCommandAndPrintsNothing) {
  std::string err;
  EXPECT_EQ(run_capturing([] { return 0; }, &err), 0);
  EXPECT_EQ(run_capturing([] { return kExitRunFailed; }, &err), kExitRunFailed);
  EXPECT_EQ(err, "");
}

TEST(RunMain, AnInternalErrorIsExit70AndAsksForAReport) {
  std::string err;
  int line = 0;
  const int status = run_capturing(
      [&line]() -> int {
        line = __LINE__ + 1;
        RIDESENSE_DEMAND(2 < 1, "rows " + std::to_string(21));
        return 0;
      },
      &err);
  EXPECT_EQ(status, kExitInternalError);
  EXPECT_EQ(kExitInternalError, 70);  // EX_SOFTWARE (sysexits.h), documented in docs/bad_inputs.md
  EXPECT_EQ(err, "tool: internal error: apps/test/run_main_test.cpp:" + std::to_string(line) +
                     ": RIDESENSE_DEMAND(2 < 1) failed: rows 21\n"
                     "tool: this is a bug in ridesense, not a problem with the input; please report it with "
                     "the command line that led to it\n");
}

TEST(RunMain, BadInputIsExit2InOneLine) {
  std::string err;
  EXPECT_EQ(run_capturing([]() -> int { throw std::invalid_argument("--jobs: must be >= 1 (got 0)"); }, &err),
            kExitBadInput);
  EXPECT_EQ(err, "tool: --jobs: must be >= 1 (got 0)\n");
  EXPECT_EQ(run_capturing(
                []() -> int { throw io::ConfigError("v.yaml", 3, "chassis.mass_kg", "not > 0", "-1", "a mass > 0"); },
                &err),
            kExitBadInput);
  EXPECT_EQ(err, "tool: " + std::string(io::ConfigError("v.yaml", 3, "chassis.mass_kg", "not > 0", "-1",
                                                         "a mass > 0").what()) + "\n");
  EXPECT_EQ(err.find('\n'), err.size() - 1);
}

TEST(RunMain, AnHdf5ErrorIsBadInputOrAFailedRunAsTheToolSays) {
  std::string err;
  const auto unreadable = []() -> int { throw io::Hdf5Error("r.h5", "/truth/z", "shape [3, 6], expected [3, 7]"); };
  EXPECT_EQ(run_capturing(unreadable, &err), kExitBadInput);
  EXPECT_EQ(err, "tool: r.h5: /truth/z: shape [3, 6], expected [3, 7]\n");
  EXPECT_EQ(run_capturing(unreadable, &err, Hdf5Errors::kRunFailed), kExitRunFailed);
  EXPECT_EQ(err, "tool: r.h5: /truth/z: shape [3, 6], expected [3, 7]\n");
}

TEST(RunMain, AnyOtherExceptionIsAFailedRun) {
  std::string err;
  EXPECT_EQ(run_capturing([]() -> int { throw std::runtime_error("out/a.h5: write failed: No space left"); }, &err),
            kExitRunFailed);
  EXPECT_EQ(err, "tool: out/a.h5: write failed: No space left\n");
  // A std::logic_error that is not an InternalError keeps its old meaning.
  EXPECT_EQ(run_capturing([]() -> int { throw std::out_of_range("map::at"); }, &err), kExitRunFailed);
}

}  // namespace
}  // namespace ridesense::apps
