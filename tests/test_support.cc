#include "tests/test_support.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>

namespace nook::testing {
namespace fs = std::filesystem;

namespace {
fs::path FromEnvironment(const char* name) {
  const char* value = std::getenv(name);
  return value ? fs::path(value) : fs::path();
}
}  // namespace

fs::path SharedDataDir() {
  fs::path dir = FromEnvironment("NOOK_SHARED_DATA_DIR");
  return (!dir.empty() && fs::is_directory(dir)) ? fs::canonical(dir) : fs::path();
}

fs::path AssetsDir() { return FromEnvironment("NOOK_ASSETS_DIR"); }

fs::path NookBinary() { return FromEnvironment("NOOK_BINARY"); }

fs::path MakeTempDir(const std::string& name) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string unique = name + "_" + std::to_string(getpid());
  if (info) unique = std::string(info->test_suite_name()) + "_" + info->name() + "_" + unique;
  for (char& c : unique) if (c == '/') c = '_';
  const fs::path dir = fs::temp_directory_path() / "nook_tests" / unique;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

int RunCommand(const std::string& command, std::string* output) {
  output->clear();
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  std::array<char, 4096> buffer;
  size_t n;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) output->append(buffer.data(), n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace nook::testing
