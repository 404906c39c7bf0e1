// Helpers shared by the tests: where the real data and the bundled assets are, and temporary dirs.
#pragma once

#include <filesystem>
#include <string>

namespace nook::testing {

// ../shared/data (from NOOK_SHARED_DATA_DIR, set by CTest); empty path when it is not there.
std::filesystem::path SharedDataDir();
// assets/ of the checkout (NOOK_ASSETS_DIR).
std::filesystem::path AssetsDir();
// Path of the built `nook` binary (NOOK_BINARY), for end-to-end tests.
std::filesystem::path NookBinary();
// A fresh, empty directory under the system temp dir, unique to this test.
std::filesystem::path MakeTempDir(const std::string& name);
// Runs a shell command, returns its exit status and stores stdout+stderr in *output.
int RunCommand(const std::string& command, std::string* output);

}  // namespace nook::testing

// Skips the current test when the real data folder is missing (a checkout without ../shared).
#define NOOK_REQUIRE_SHARED_DATA()                                                    \
  if (::nook::testing::SharedDataDir().empty()) {                                     \
    GTEST_SKIP() << "../shared/data not found (set NOOK_SHARED_DATA_DIR)";           \
  }
