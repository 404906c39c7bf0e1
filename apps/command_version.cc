#include <cstdio>

#include "apps/cli_util.h"
#include "apps/command.h"
#include "core/version.h"

namespace nook::cli {

Command MakeVersionCommand() {
  return {"version", "print the version", [](const std::vector<std::string>& args) {
            CLI::App app("nook version: print the version", "nook version");
            if (!ParseArguments(app, args)) return 0;
            std::printf("nook %s\n", Version());
            return 0;
          }};
}

}  // namespace nook::cli
