// Shared parsing of command-line arguments for the command files.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace nook::cli {

// Parses `args` with `app` (CLI11). Returns false after printing help when --help was asked, so
// the command returns 0; throws CLI::ParseError for bad arguments.
bool ParseArguments(CLI::App& app, const std::vector<std::string>& args);

// Adds --verbose/--quiet to set the log level.
void AddLogOptions(CLI::App& app);

}  // namespace nook::cli
