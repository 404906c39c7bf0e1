#include "core/file_util.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <fstream>
#include <regex>
#include <sstream>

#include "core/error.h"

namespace nook {
namespace fs = std::filesystem;

namespace {
fs::path TemporaryNameFor(const fs::path& path) {
  // The pid keeps concurrent writers (shards on one machine) from sharing a temporary.
  return path.parent_path() / ("." + path.filename().string() + ".tmp" + std::to_string(getpid()));
}
}  // namespace

void WriteFileAtomically(const fs::path& path,
                         const std::function<void(const fs::path&)>& write) {
  if (!path.parent_path().empty()) CreateDirectories(path.parent_path());
  const fs::path temporary = TemporaryNameFor(path);
  try {
    write(temporary);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
  std::error_code error;
  fs::rename(temporary, path, error);
  if (error) {
    fs::remove(temporary, error);
    throw Error("cannot write " + path.string() + ": rename failed: " + error.message());
  }
}

int RemoveStaleTemporaries(const fs::path& dir) {
  static const std::regex kTemporary(R"(^\..+\.(tmp|raw|stage)([0-9]+)(\.[A-Za-z0-9]+)?$)");
  std::error_code error;
  if (!fs::is_directory(dir, error)) return 0;
  int removed = 0;
  for (const auto& entry : fs::directory_iterator(dir, error)) {
    if (!entry.is_regular_file(error)) continue;
    const std::string name = entry.path().filename().string();
    std::smatch match;
    if (!std::regex_match(name, match, kTemporary)) continue;
    const long pid = std::strtol(match[2].str().c_str(), nullptr, 10);
    // Alive (or not ours to ask about): leave it; a concurrent shard may be writing it.
    if (pid <= 0 || pid == getpid() || kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    if (fs::remove(entry.path(), error)) ++removed;
  }
  return removed;
}

void WriteFileAtomically(const fs::path& path, std::string_view contents) {
  WriteFileAtomically(path, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot write " + path.string() + ": cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.close();
    if (!out) throw Error("cannot write " + path.string() + ": write failed (disk full?)");
  });
}

void CheckRegularFile(const fs::path& path, const std::string& what, std::uintmax_t max_bytes) {
  if (path.native().find('\0') != std::string::npos) {
    throw InputError(path.string() + ": " + what + " name contains a NUL character");
  }
  std::error_code error;
  const fs::file_status status = fs::status(path, error);
  if (error || status.type() == fs::file_type::not_found) throw InputError(path.string() + ": " + what + " not found");
  if (status.type() != fs::file_type::regular) {
    const char* kind = status.type() == fs::file_type::directory ? "a directory"
                       : status.type() == fs::file_type::fifo    ? "a FIFO"
                       : status.type() == fs::file_type::character || status.type() == fs::file_type::block
                           ? "a device"
                       : status.type() == fs::file_type::socket ? "a socket"
                                                                 : "something else";
    throw InputError(path.string() + ": " + what + " is " + kind + ", not a regular file (only regular files are read)");
  }
  const std::uintmax_t size = fs::file_size(path, error);
  if (error) throw InputError(path.string() + ": " + what + " cannot be read: " + error.message());
  if (size > max_bytes) {
    throw InputError(path.string() + ": " + what + " is " + std::to_string(size) + " bytes; at most " +
                     std::to_string(max_bytes) + " are read");
  }
}

std::string ReadFile(const fs::path& path, std::uintmax_t max_bytes) {
  CheckRegularFile(path, "file", max_bytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open file for reading");
  std::string contents;
  contents.resize(static_cast<size_t>(fs::file_size(path)));
  in.read(contents.data(), static_cast<std::streamsize>(contents.size()));
  contents.resize(static_cast<size_t>(in.gcount()));  // a file that shrank meanwhile
  return contents;
}

void CreateDirectories(const fs::path& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw Error("cannot create directory " + dir.string() + ": " + error.message());
}

}  // namespace nook
