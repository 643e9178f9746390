// Shared command-line handling of the ridesense executables.
#pragma once

#include <charconv>
#include <exception>
#include <iostream>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>

#include "fileio/config_error.h"
#include "fileio/hdf5_file.h"
#include "math/demand.h"

namespace ridesense::apps {

// Exit statuses: one meaning each (docs/architecture.md, "Errors and exit codes").
inline constexpr int kExitRunFailed = 1;       ///< a run failed (the filter stopped, a write failed)
inline constexpr int kExitBadInput = 2;        ///< bad input: one line naming the file, key and value
inline constexpr int kExitInternalError = 70;  ///< a bug in ridesense (EX_SOFTWARE of sysexits.h)

/// What an io::Hdf5Error that reaches run_main() means for a tool.
enum class Hdf5Errors {
  kBadInput,   ///< the tool reads HDF5 files given to it: a file that cannot be read is bad input
  kRunFailed,  ///< mbsim reads none outside `summary` (which reports each file itself): a write failed
};

/// Runs `body` (the command, after parse_command_line; returns the exit status) and turns what
/// it throws into one line on stderr, "<tool>: <what>", and the exit status:
///   ridesense::InternalError    kExitInternalError, as "<tool>: internal error: <what>" and a
///                               second line asking to report it (a broken invariant, never input)
///   io::ConfigError             kExitBadInput (a config file: file, line, key, value)
///   std::invalid_argument       kExitBadInput (a flag, a file or folder, a mismatch of inputs)
///   io::Hdf5Error               kExitBadInput or kExitRunFailed, as `hdf5` says
///   any other std::exception    kExitRunFailed (a run or a write failed)
template <class Body>
int run_main(const std::string& tool, Body&& body, Hdf5Errors hdf5 = Hdf5Errors::kBadInput) {
  try {
    return body();
  } catch (const InternalError& e) {
    std::cerr << tool << ": internal error: " << e.what() << "\n"
              << tool << ": this is a bug in ridesense, not a problem with the input; please report it "
              << "with the command line that led to it\n";
    return kExitInternalError;
  } catch (const io::ConfigError& e) {
    std::cerr << tool << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << tool << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const io::Hdf5Error& e) {
    std::cerr << tool << ": " << e.what() << "\n";
    return hdf5 == Hdf5Errors::kBadInput ? kExitBadInput : kExitRunFailed;
  } catch (const std::exception& e) {
    std::cerr << tool << ": " << e.what() << "\n";
    return kExitRunFailed;
  }
}

/// An integer flag's lower bound, as "--jobs: must be >= 1 (got 0)" (CLI11's PositiveNumber
/// would say "Value 0 not in range 0.000000 to 1797...(309 digits)"). Text that is not an
/// integer is left to CLI11's conversion ("Could not convert: --jobs = many").
inline CLI::Validator at_least(long long minimum) {
  return CLI::Validator(
      [minimum](std::string& text) -> std::string {
        long long value = 0;
        const char* last = text.data() + text.size();
        const auto [end, error] = std::from_chars(text.data(), last, value);
        if (error != std::errc() || end != last || value >= minimum) return {};
        return "must be >= " + std::to_string(minimum) + " (got " + text + ")";
      },
      minimum == 1 ? "POSITIVE" : minimum == 0 ? "NONNEGATIVE" : ">= " + std::to_string(minimum));
}

/// For an app that requires a subcommand: "unknown subcommand 'x' (expected one of a, b)" if
/// argv[1] is a word that names none of its subcommands, else "".
inline std::string unknown_subcommand(const CLI::App& app, int argc, char** argv) {
  if (app.get_require_subcommand_min() == 0 || argc < 2 || argv[1][0] == '-') return {};
  std::string names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->check_name(argv[1])) return {};
    names += (names.empty() ? "" : ", ") + sub->get_name();
  }
  return "unknown subcommand '" + std::string(argv[1]) + "' (expected one of " + names + ")";
}

/// Parses the command line. Returns -1 to go on, else the exit status: 0 after --help, 2 after
/// a parse error, reported in one line "<tool>: <reason> (see --help)" like every other bad input.
inline int parse_command_line(CLI::App& app, const std::string& tool, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::CallForVersion& e) {
    std::cout << e.what() << "\n";
    return 0;
  } catch (const CLI::ParseError& e) {
    // A subcommand's --help is reported as a ParseError with exit code 0 in some CLI11 versions.
    if (e.get_exit_code() == 0) {
      return app.exit(e);
    }
    const std::string unknown = unknown_subcommand(app, argc, argv);
    std::cerr << tool << ": " << (unknown.empty() ? e.what() : unknown) << " (see " << tool << " --help)\n";
    return kExitBadInput;
  }
  return -1;
}

}  // namespace ridesense::apps
