// Reading JSON files that users hand to nook (missions, plan.json, glTF headers) strictly: only a
// regular file of bounded size, nesting at most kMaxJsonDepth deep, no duplicate keys, every number
// representable. Errors name the file and the line:column or the JSON path, never nlohmann's text.
#pragma once

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace nook {

// Arrays and objects nested deeper than this are refused before parsing (docs/limits.md): no
// mission or plan needs more than ~8 levels, and nlohmann's recursive dump and comparisons would
// overflow the stack on the 100,000 levels a hostile file can hold.
constexpr int kMaxJsonDepth = 256;

// The size caps of the JSON files nook reads (docs/limits.md).
constexpr std::uintmax_t kMaxMissionBytes = std::uintmax_t{16} << 20;  // 16 MiB
constexpr std::uintmax_t kMaxPlanBytes = std::uintmax_t{512} << 20;    // 512 MiB

// Parses `text`, which came from `file` (named in messages). Throws nook::InputError:
//   "<file>:<line>:<column>: invalid JSON: syntax error ..."            (malformed text)
//   "<file>:<line>:<column>: invalid JSON: nested deeper than 256 levels"
//   "<file>:<line>:<column>: invalid JSON: number 1e400 is out of range" (overflows a double)
//   "<file>: objects[0].type: duplicate key \"type\""                     (the last would win)
nlohmann::json ParseJsonStrict(const std::string& text, const std::string& file);

// CheckRegularFile(path, what, max_bytes) (core/file_util.h), then ParseJsonStrict.
nlohmann::json ReadJsonFile(const std::filesystem::path& path, const std::string& what, std::uintmax_t max_bytes);

}  // namespace nook
