// What every fuzz target shares: the input as a file in a private temp folder, and the rule that
// nook::InputError is the only acceptable failure.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace nook::fuzz {

// A folder for this process, with a small valid mesh (box.obj) for missions to name.
inline const std::filesystem::path& WorkDir() {
  static const std::filesystem::path dir = [] {
    const auto path = std::filesystem::temp_directory_path() / ("nook_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(path);
    std::ofstream(path / "box.obj") << "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nv 0 0 10\nv 10 0 10\nv 10 10 10\n"
                                       "v 0 10 10\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nf 5 6 7 8\n";
    return path;
  }();
  return dir;
}

inline std::filesystem::path WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  const std::filesystem::path path = WorkDir() / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                                static_cast<std::streamsize>(size));
  return path;
}

}  // namespace nook::fuzz
