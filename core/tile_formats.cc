#include "core/tile_formats.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/json_file.h"
#include "core/json_reader.h"
#include "core/limits.h"

namespace nook {
namespace {

constexpr std::size_t kB3dmHeaderBytes = 28;

std::uint32_t U32(std::string_view bytes, std::size_t offset) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + offset);
  return std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
}

[[noreturn]] void Fail(const std::string& name, const std::string& message) {
  throw InputError(name + ": b3dm: " + message);
}

// RTC_CENTER as the feature table JSON gives it: [x, y, z], or {"byteOffset": n} into the
// feature table's binary body (three float32).
Eigen::Vector3d ReadRtcCenter(const nlohmann::json& value, std::string_view binary, const std::string& name) {
  Eigen::Vector3d center = Eigen::Vector3d::Constant(NAN);
  if (value.is_array() && value.size() == 3 && value[0].is_number() && value[1].is_number() && value[2].is_number()) {
    center = Eigen::Vector3d(value[0].get<double>(), value[1].get<double>(), value[2].get<double>());
  } else if (value.is_object() && value.contains("byteOffset") && value["byteOffset"].is_number_unsigned()) {
    const std::uint64_t offset = value["byteOffset"].get<std::uint64_t>();
    if (offset > binary.size() || binary.size() - offset < 12) {
      Fail(name, "feature table RTC_CENTER.byteOffset = " + std::to_string(offset) + ": 12 bytes there run past the " +
                     std::to_string(binary.size()) + "-byte feature table binary");
    }
    float xyz[3];
    std::memcpy(xyz, binary.data() + offset, sizeof xyz);  // little endian, as every platform nook builds on
    center = Eigen::Vector3d(xyz[0], xyz[1], xyz[2]);
  } else {
    Fail(name, "feature table RTC_CENTER = " + ShortJson(value) + ": must be [x, y, z] or {\"byteOffset\": n}");
  }
  if (!center.allFinite() || center.cwiseAbs().maxCoeff() > kMaxCrsCoordinateM) {
    Fail(name, "feature table RTC_CENTER = " + ShortJson(value) + ": must be three finite numbers within +-1e8 m");
  }
  return center;
}

}  // namespace

const char* TileContentTypeName(TileContentType type) {
  switch (type) {
    case TileContentType::kB3dm: return "b3dm";
    case TileContentType::kI3dm: return "i3dm";
    case TileContentType::kCmpt: return "cmpt";
    case TileContentType::kPnts: return "pnts";
    case TileContentType::kGlb: return "glb";
    case TileContentType::kJson: return "json";
    case TileContentType::kUnknown: return "unknown";
  }
  return "?";
}

TileContentType SniffTileContent(std::string_view first_bytes) {
  if (first_bytes.size() >= 4) {
    const std::string_view magic = first_bytes.substr(0, 4);
    if (magic == "b3dm") return TileContentType::kB3dm;
    if (magic == "i3dm") return TileContentType::kI3dm;
    if (magic == "cmpt") return TileContentType::kCmpt;
    if (magic == "pnts") return TileContentType::kPnts;
    if (magic == "glTF") return TileContentType::kGlb;
  }
  // JSON, after an optional UTF-8 byte order mark and white space.
  std::size_t i = first_bytes.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;
  while (i < first_bytes.size() && std::strchr(" \t\r\n", first_bytes[i]) && first_bytes[i] != '\0') ++i;
  if (i < first_bytes.size() && first_bytes[i] == '{') return TileContentType::kJson;
  return TileContentType::kUnknown;
}

B3dmTile ParseB3dm(std::string_view bytes, const std::string& name) {
  if (bytes.size() < kB3dmHeaderBytes) {
    Fail(name, "a file of " + std::to_string(bytes.size()) + " bytes, shorter than the 28-byte header");
  }
  if (bytes.substr(0, 4) != "b3dm") Fail(name, "does not start with \"b3dm\"");
  const std::uint32_t version = U32(bytes, 4);
  if (version != 1) Fail(name, "header version " + std::to_string(version) + "; version 1 is read");
  const std::uint64_t byte_length = U32(bytes, 8);
  if (byte_length > bytes.size()) {
    Fail(name, "header byteLength " + std::to_string(byte_length) + "; the file has " + std::to_string(bytes.size()) +
                   " bytes (a truncated or corrupt file)");
  }
  const std::uint64_t feature_json = U32(bytes, 12), feature_binary = U32(bytes, 16);
  const std::uint64_t batch_json = U32(bytes, 20), batch_binary = U32(bytes, 24);
  const std::uint64_t tables_end = kB3dmHeaderBytes + feature_json + feature_binary + batch_json + batch_binary;
  if (tables_end > byte_length) {
    // Before 1.0 the header was 20 or 24 bytes (batchLength, batchTableByteLength): the GLB's
    // magic then sits where the later lengths are.
    if (bytes.substr(20, 4) == "glTF" || bytes.substr(24, 4) == "glTF") {
      Fail(name, "the header is of the layout before 3D Tiles 1.0 (20 or 24 bytes); not read (convert the tileset with "
                 "3d-tiles-tools upgrade)");
    }
    Fail(name, "the feature table (" + std::to_string(feature_json) + " + " + std::to_string(feature_binary) +
                   " bytes) and batch table (" + std::to_string(batch_json) + " + " + std::to_string(batch_binary) +
                   " bytes) end at byte " + std::to_string(tables_end) + ", past the header's byteLength " +
                   std::to_string(byte_length));
  }
  B3dmTile tile;
  tile.glb = bytes.substr(tables_end, byte_length - tables_end);
  if (tile.glb.size() < 12 || tile.glb.substr(0, 4) != "glTF") {
    Fail(name, "no binary glTF after the tables (" + std::to_string(tile.glb.size()) + " bytes there" +
                   (tile.glb.size() >= 4 ? ", not starting with \"glTF\")" : ")"));
  }
  if (feature_json > 0) {
    std::string text(bytes.substr(kB3dmHeaderBytes, feature_json));
    // Padded to 8 bytes with spaces (the spec) or NULs (some writers).
    while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) text.pop_back();
    const nlohmann::json table = ParseJsonStrict(text, name + ": b3dm feature table JSON");
    if (!table.is_object()) Fail(name, "the feature table JSON is not an object");
    const std::string_view binary = bytes.substr(kB3dmHeaderBytes + feature_json, feature_binary);
    if (table.contains("RTC_CENTER")) tile.rtc_center = ReadRtcCenter(table["RTC_CENTER"], binary, name);
    if (table.contains("BATCH_LENGTH")) {
      const nlohmann::json& length = table["BATCH_LENGTH"];
      if (!length.is_number_unsigned() || length.get<std::uint64_t>() > kMaxMeshElements) {
        Fail(name, "feature table BATCH_LENGTH = " + ShortJson(length) + ": must be a count (an integer >= 0)");
      }
      tile.batch_length = static_cast<int>(length.get<std::uint64_t>());
    }
  }
  return tile;
}

}  // namespace nook
