// Files written the safe way: to a temporary name beside the target, then renamed, so a crash or
// an error never leaves a partial or corrupt output file behind.
#pragma once

#include <cstdint>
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

// The largest file ReadFile reads unless told otherwise (2 GiB): a guard against a path that names
// a huge or endless file, not a format limit (docs/limits.md).
constexpr std::uintmax_t kMaxReadBytes = std::uintmax_t{2} << 30;

// Throws nook::InputError "<path>: <what> not found" or "<path>: not a regular file (a FIFO,
// device, directory ...)" unless `path` names an existing regular file (symbolic links followed),
// and "<path>: <what> is N bytes; at most M" when it is larger than `max_bytes`. Never opens the
// file, so a FIFO or a device cannot block or flood the reader. `what` names the file's role
// ("mission file", "mesh file").
void CheckRegularFile(const std::filesystem::path& path, const std::string& what,
                      std::uintmax_t max_bytes = kMaxReadBytes);

// Reads a whole regular file of at most `max_bytes` (CheckRegularFile first); throws
// nook::InputError naming the path when it cannot.
std::string ReadFile(const std::filesystem::path& path, std::uintmax_t max_bytes = kMaxReadBytes);

// Removes the hidden temporaries a killed nook left in `dir` (not its subfolders): files named
// ".<name>.tmp<PID>", ".<name>.raw<PID>.<ext>" or ".<name>.stage<PID>.<ext>" whose process no
// longer runs (a SIGKILL cannot be caught, so the next run cleans up). Returns how many it removed.
int RemoveStaleTemporaries(const std::filesystem::path& dir);

// Creates `dir` and its parents; throws nook::Error naming the path when it cannot.
void CreateDirectories(const std::filesystem::path& dir);

}  // namespace nook
