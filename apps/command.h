// The `nook` CLI: one binary, a dispatch table of commands, one file per command
// (apps/command_<name>.cc). Commands are compiled into the nook_cli library so tests call them.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace nook::cli {

struct Command {
  std::string name;
  std::string summary;  // one line for `nook help`
  // Runs with the arguments after the command name; returns the exit code. Throws nook::Error for
  // user-facing failures (main prints the message and returns 1).
  std::function<int(const std::vector<std::string>& args)> run;
};

// Registers a command at static-initialization time: `const bool kRegistered = RegisterCommand(...)`
// is not used (static libraries drop unreferenced objects); instead apps/commands.cc lists every
// command's factory explicitly.
const std::vector<Command>& Commands();

// Runs `nook <args...>` (args[0] is the command name); returns the exit code. Catches everything and
// prints "nook <command>: error: <message>" on stderr.
int RunCli(const std::vector<std::string>& args);

// Factories, one per command file.
Command MakeVersionCommand();
Command MakeValidateCommand();
Command MakeInfoCommand();
Command MakeAssetCommand();
Command MakePlanCommand();
Command MakeRenderCommand();
Command MakeRunCommand();
Command MakeDemoCommand();
Command MakeEvaluateCommand();
Command MakeCompareCommand();
Command MakeOrthoCommand();
Command MakeTourCommand();
Command MakeBaselineCommand();
Command MakeCheckCommand();
Command MakeSubmitCommand();
Command MakeRehearseCommand();

}  // namespace nook::cli
