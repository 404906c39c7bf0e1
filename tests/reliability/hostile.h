// Running the nook binary on hostile input (issue #18): each case writes its input into a temp
// folder and runs `nook` there under `timeout` and `ulimit -v`, so a regression fails fast with a
// status instead of hanging or eating the machine.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/test_support.h"

namespace nook::testing {

// What `nook` did: its exit status (124 timed out, 128+N killed by signal N) and stdout+stderr.
struct NookResult {
  int status = -1;
  std::string output;
};

// The sanitizer build (scripts/sanitize.sh): ASan reserves terabytes of address space for its
// shadow memory, so `ulimit -v` would stop every run; its hard_rss_limit_mb bounds the memory
// instead (shadow and quarantine about double it), and the instrumented binary gets 4 x the time.
#if defined(__SANITIZE_ADDRESS__)
#define NOOK_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define NOOK_TEST_ASAN 1
#endif
#endif

// Runs `cd dir && ulimit -v memory_kb && timeout seconds nook arguments`.
inline NookResult RunNookIn(const std::filesystem::path& dir, const std::string& arguments, int seconds = 10,
                            long memory_kb = 2'000'000) {
  NookResult result;
#ifdef NOOK_TEST_ASAN
  const std::string memory_limit = "export ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}hard_rss_limit_mb=" +
                                   std::to_string(2 * memory_kb / 1024) + "\"";
  seconds *= 4;
#else
  const std::string memory_limit = "ulimit -v " + std::to_string(memory_kb);
#endif
  const std::string command = "cd '" + dir.string() + "' && ulimit -c 0 && " + memory_limit + " && timeout -s KILL " +
                              std::to_string(seconds) + " " + NookBinary().string() + " " + arguments;
  result.status = RunCommand(command, &result.output);
  return result;
}

// The refusal every hostile input must get: exit status 1 (no signal, no timeout), one line on
// the terminal, each of `expected` in it, no library or internal text.
inline void ExpectRefused(const NookResult& result, const std::vector<std::string>& expected) {
  EXPECT_EQ(result.status, 1) << result.output;
  EXPECT_EQ(std::count(result.output.begin(), result.output.end(), '\n'), 1) << result.output;
  for (const std::string& text : expected) EXPECT_NE(result.output.find(text), std::string::npos) << text << "\n" << result.output;
  for (const char* leak : {"std::", "json.exception", "check failed", "bad_alloc", "max_size", "Assertion"}) {
    EXPECT_EQ(result.output.find(leak), std::string::npos) << leak << "\n" << result.output;
  }
}

// A 10 m box (5 quads) as OBJ, and a mission on it (README "Mission file"), for the cases to break.
inline void WriteBox(const std::filesystem::path& path) {
  std::ofstream(path) << "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nv 0 0 10\nv 10 0 10\nv 10 10 10\nv 0 10 10\n"
                         "f 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nf 5 6 7 8\n";
}

inline nlohmann::json BoxMission(const std::string& mesh = "box.obj") {
  return nlohmann::json::parse(R"({"proxy": {"path": ")" + mesh + R"("}, "camera": {"preset": "dji_p4rtk"},
      "requirements": {"gsd_m": 0.005},
      "objects": [{"type": "body", "footprint_m": [[0,0],[10,0],[10,10],[0,10]], "z_min_m": 0, "z_max_m": 10}]})");
}

inline void WriteText(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

}  // namespace nook::testing
