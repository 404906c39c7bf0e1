// Files written the safe way: to a temporary name beside the target, then renamed, so a crash or
// an error never leaves a partial or corrupt output file behind.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace nook {

// Writes `contents` to `path` atomically (temporary file + rename). Throws nook::Error naming the
// path when it cannot.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view contents);

// Calls `write(temporary_path)` and renames the result to `path` when it returns; removes the
// temporary when it throws. For writers that need a file name (GDAL, OpenCV, libzip).
void WriteFileAtomically(const std::filesystem::path& path,
                         const std::function<void(const std::filesystem::path&)>& write);

// Reads a whole file; throws nook::InputError naming the path when it cannot.
std::string ReadFile(const std::filesystem::path& path);

// Creates `dir` and its parents; throws nook::Error naming the path when it cannot.
void CreateDirectories(const std::filesystem::path& dir);

}  // namespace nook
