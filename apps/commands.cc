#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "apps/command.h"
#include "core/error.h"
#include "core/logging.h"

namespace nook::cli {

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      MakeValidateCommand(), MakeInfoCommand(),   MakeAssetCommand(),    MakePlanCommand(),
      MakeCheckCommand(),
      MakeBaselineCommand(), MakeTourCommand(),   MakeRenderCommand(),   MakeEvaluateCommand(),
      MakeCompareCommand(),  MakeOrthoCommand(),  MakeRunCommand(),      MakeDemoCommand(),
      MakeVersionCommand(),
  };
  return commands;
}

namespace {
void PrintHelp() {
  std::printf("nook: close-range UAV photography planning for cultural heritage\n\n"
              "usage: nook <command> [options]   (nook <command> --help for its options)\n\n"
              "commands:\n");
  for (const Command& command : Commands()) {
    std::printf("  %-10s %s\n", command.name.c_str(), command.summary.c_str());
  }
  std::printf("  %-10s %s\n", "help", "this list");
}
}  // namespace

int RunCli(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "help" || args[0] == "--help" || args[0] == "-h") {
    PrintHelp();
    return args.empty() ? 1 : 0;
  }
  const std::string& name = args[0];
  for (const Command& command : Commands()) {
    if (command.name != name) continue;
    try {
      return command.run(std::vector<std::string>(args.begin() + 1, args.end()));
    } catch (const CLI::ParseError& error) {
      std::fprintf(stderr, "nook %s: error: %s\n", name.c_str(), error.what());
      return 2;
    } catch (const std::exception& error) {
      std::fprintf(stderr, "nook %s: error: %s\n", name.c_str(), error.what());
      return 1;
    } catch (...) {
      std::fprintf(stderr, "nook %s: error: unknown exception\n", name.c_str());
      return 1;
    }
  }
  std::fprintf(stderr, "nook: unknown command \"%s\" (nook help lists the commands)\n", name.c_str());
  return 2;
}

}  // namespace nook::cli
