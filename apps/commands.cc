#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <new>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "apps/command.h"
#include "core/error.h"
#include "core/logging.h"

namespace nook::cli {

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      MakeValidateCommand(), MakeInfoCommand(),   MakeAssetCommand(),    MakePlanCommand(),
      MakeCheckCommand(),
      MakeBaselineCommand(), MakeTourCommand(),   MakeRenderCommand(),   MakeRehearseCommand(), MakeEvaluateCommand(),
      MakeCompareCommand(),  MakeOrthoCommand(),  MakeRunCommand(),      MakeDemoCommand(),
      MakeSubmitCommand(),   MakeVersionCommand(),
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
    } catch (const std::bad_alloc&) {
      // Limits at validation (docs/limits.md) should make this unreachable; if an input still
      // asks for more memory than there is, say so and what to reduce, never "std::bad_alloc".
      std::fprintf(stderr,
                   "nook %s: error: out of memory while running `nook %s`: reduce the model (triangles), the "
                   "objects, evaluation.samples_per_m2, run.preview_width_px or the ortho size "
                   "(ortho.gsd_m, ortho.extent_m); docs/limits.md\n",
                   name.c_str(), name.c_str());
      return 1;
    } catch (const std::length_error&) {
      std::fprintf(stderr,
                   "nook %s: error: a size computed from the input is too large to allocate (a number far outside "
                   "its physical range?); docs/limits.md lists the limits\n",
                   name.c_str());
      return 1;
    } catch (const nlohmann::json::exception& error) {
      // Reading user JSON goes through core/json_file.h and core/json_reader.h, which name the file
      // and the field; this is a JSON value of an unexpected type deeper in a command.
      std::string what = error.what();
      const size_t bracket = what.find("] ");
      if (bracket != std::string::npos) what = what.substr(bracket + 2);
      std::fprintf(stderr, "nook %s: error: unexpected JSON content: %s\n", name.c_str(), what.c_str());
      return 1;
    } catch (const std::exception& error) {
      std::string what = error.what();
      for (char& c : what) if (c == '\n' || c == '\r') c = ' ';  // one line
      std::fprintf(stderr, "nook %s: error: %s\n", name.c_str(), what.c_str());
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
