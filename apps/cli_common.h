// Shared command-line handling of the ridesense executables.
#pragma once

#include <charconv>
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

namespace ridesense::apps {

inline constexpr int kExitRunFailed = 1;  ///< a run failed (the filter stopped, a write failed)
inline constexpr int kExitBadInput = 2;   ///< bad input: one line naming the file, key and value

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
