#include <string>
#include <vector>

#include "apps/command.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return nook::cli::RunCli(args);
}
