// Shared command-line handling of the ridesense executables.
#pragma once

#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

namespace ridesense::apps {

inline constexpr int kExitBadInput = 2;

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
    std::cerr << tool << ": " << e.what() << " (see " << tool << " --help)\n";
    return kExitBadInput;
  }
  return -1;
}

}  // namespace ridesense::apps
