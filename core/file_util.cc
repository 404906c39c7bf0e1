#include "core/file_util.h"

#include <unistd.h>

#include <fstream>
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

void WriteFileAtomically(const fs::path& path, std::string_view contents) {
  WriteFileAtomically(path, [&](const fs::path& temporary) {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw Error("cannot write " + path.string() + ": cannot open for writing");
    out.write(contents.data(), static_cast<std::streamsize>(contents.size()));
    out.close();
    if (!out) throw Error("cannot write " + path.string() + ": write failed (disk full?)");
  });
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open file for reading");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void CreateDirectories(const fs::path& dir) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) throw Error("cannot create directory " + dir.string() + ": " + error.message());
}

}  // namespace nook
