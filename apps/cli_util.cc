#include "apps/cli_util.h"

#include <algorithm>
#include <iostream>

#include "core/logging.h"

namespace nook::cli {

bool ParseArguments(CLI::App& app, const std::vector<std::string>& args) {
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 wants them reversed
  try {
    app.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return false;
  }
  return true;
}

void AddLogOptions(CLI::App& app) {
  app.add_flag_callback("-v,--verbose", [] { SetLogLevel(LogLevel::kDebug); }, "log debug messages");
  app.add_flag_callback("-q,--quiet", [] { SetLogLevel(LogLevel::kWarning); }, "log warnings and errors only");
}

}  // namespace nook::cli
