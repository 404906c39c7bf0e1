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

std::uint32_t U32(std::string_view bytes, std::size_t offset) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + offset);
  return std::uint32_t(b[0]) | std::uint32_t(b[1]) << 8 | std::uint32_t(b[2]) << 16 | std::uint32_t(b[3]) << 24;
}

constexpr std::size_t kTileHeaderBytes = 28;  // b3dm and pnts share the header's layout

[[noreturn]] void FailTile(const std::string& name, const std::string& message, const char* format = "b3dm") {
  throw InputError(name + ": " + format + ": " + message);
}

std::uint16_t U16(std::string_view bytes, std::size_t offset) {
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data() + offset);
  return static_cast<std::uint16_t>(b[0] | b[1] << 8);
}

float F32(std::string_view bytes, std::size_t offset) {
  float value;
  std::memcpy(&value, bytes.data() + offset, sizeof value);  // little endian, as every platform nook builds on
  return value;
}

// A global float32 vec3 of a feature table (RTC_CENTER, QUANTIZED_VOLUME_OFFSET, ...) as the JSON
// gives it: [x, y, z], or {"byteOffset": n} into the feature table's binary body.
Eigen::Vector3d ReadGlobalVec3(const nlohmann::json& value, std::string_view binary, const std::string& name,
                               const char* format, const std::string& semantic) {
  Eigen::Vector3d vector = Eigen::Vector3d::Constant(NAN);
  if (value.is_array() && value.size() == 3 && value[0].is_number() && value[1].is_number() && value[2].is_number()) {
    vector = Eigen::Vector3d(value[0].get<double>(), value[1].get<double>(), value[2].get<double>());
  } else if (value.is_object() && value.contains("byteOffset") && value["byteOffset"].is_number_unsigned()) {
    const std::uint64_t offset = value["byteOffset"].get<std::uint64_t>();
    if (offset > binary.size() || binary.size() - offset < 12) {
      FailTile(name,
           "feature table " + semantic + ".byteOffset = " + std::to_string(offset) + ": 12 bytes there run past the " +
               std::to_string(binary.size()) + "-byte feature table binary",
           format);
    }
    vector = Eigen::Vector3d(F32(binary, offset), F32(binary, offset + 4), F32(binary, offset + 8));
  } else {
    FailTile(name, "feature table " + semantic + " = " + ShortJson(value) + ": must be [x, y, z] or {\"byteOffset\": n}",
         format);
  }
  if (!vector.allFinite() || vector.cwiseAbs().maxCoeff() > kMaxCrsCoordinateM) {
    FailTile(name, "feature table " + semantic + " = " + ShortJson(value) + ": must be three finite numbers within +-1e8 m",
         format);
  }
  return vector;
}

// RTC_CENTER as the feature table JSON gives it: [x, y, z], or {"byteOffset": n} into the
// feature table's binary body (three float32).
Eigen::Vector3d ReadRtcCenter(const nlohmann::json& value, std::string_view binary, const std::string& name) {
  return ReadGlobalVec3(value, binary, name, "b3dm", "RTC_CENTER");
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
  if (bytes.size() < kTileHeaderBytes) {
    FailTile(name, "a file of " + std::to_string(bytes.size()) + " bytes, shorter than the 28-byte header");
  }
  if (bytes.substr(0, 4) != "b3dm") FailTile(name, "does not start with \"b3dm\"");
  const std::uint32_t version = U32(bytes, 4);
  if (version != 1) FailTile(name, "header version " + std::to_string(version) + "; version 1 is read");
  const std::uint64_t byte_length = U32(bytes, 8);
  if (byte_length > bytes.size()) {
    FailTile(name, "header byteLength " + std::to_string(byte_length) + "; the file has " + std::to_string(bytes.size()) +
                   " bytes (a truncated or corrupt file)");
  }
  const std::uint64_t feature_json = U32(bytes, 12), feature_binary = U32(bytes, 16);
  const std::uint64_t batch_json = U32(bytes, 20), batch_binary = U32(bytes, 24);
  const std::uint64_t tables_end = kTileHeaderBytes + feature_json + feature_binary + batch_json + batch_binary;
  if (tables_end > byte_length) {
    // Before 1.0 the header was 20 or 24 bytes (batchLength, batchTableByteLength): the GLB's
    // magic then sits where the later lengths are.
    if (bytes.substr(20, 4) == "glTF" || bytes.substr(24, 4) == "glTF") {
      FailTile(name, "the header is of the layout before 3D Tiles 1.0 (20 or 24 bytes); not read (convert the tileset with "
                 "3d-tiles-tools upgrade)");
    }
    FailTile(name, "the feature table (" + std::to_string(feature_json) + " + " + std::to_string(feature_binary) +
                   " bytes) and batch table (" + std::to_string(batch_json) + " + " + std::to_string(batch_binary) +
                   " bytes) end at byte " + std::to_string(tables_end) + ", past the header's byteLength " +
                   std::to_string(byte_length));
  }
  B3dmTile tile;
  tile.glb = bytes.substr(tables_end, byte_length - tables_end);
  if (tile.glb.size() < 12 || tile.glb.substr(0, 4) != "glTF") {
    FailTile(name, "no binary glTF after the tables (" + std::to_string(tile.glb.size()) + " bytes there" +
                   (tile.glb.size() >= 4 ? ", not starting with \"glTF\")" : ")"));
  }
  if (feature_json > 0) {
    std::string text(bytes.substr(kTileHeaderBytes, feature_json));
    // Padded to 8 bytes with spaces (the spec) or NULs (some writers).
    while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) text.pop_back();
    const nlohmann::json table = ParseJsonStrict(text, name + ": b3dm feature table JSON");
    if (!table.is_object()) FailTile(name, "the feature table JSON is not an object");
    const std::string_view binary = bytes.substr(kTileHeaderBytes + feature_json, feature_binary);
    if (table.contains("RTC_CENTER")) tile.rtc_center = ReadRtcCenter(table["RTC_CENTER"], binary, name);
    if (table.contains("BATCH_LENGTH")) {
      const nlohmann::json& length = table["BATCH_LENGTH"];
      if (!length.is_number_unsigned() || length.get<std::uint64_t>() > kMaxMeshElements) {
        FailTile(name, "feature table BATCH_LENGTH = " + ShortJson(length) + ": must be a count (an integer >= 0)");
      }
      tile.batch_length = static_cast<int>(length.get<std::uint64_t>());
    }
  }
  return tile;
}

namespace {

constexpr auto kMaxPntsPoints = static_cast<std::uint64_t>(kMaxPointCloudPoints);

[[noreturn]] void FailPnts(const std::string& name, const std::string& message) { FailTile(name, message, "pnts"); }

// Where a per-point property lies in the feature table binary: {"byteOffset": n}, checked to hold
// `points` x `bytes_per_point` bytes.
std::size_t PerPointOffset(const nlohmann::json& table, const std::string& semantic, std::string_view binary,
                           std::uint64_t points, std::uint64_t bytes_per_point, const std::string& name) {
  const nlohmann::json& value = table[semantic];
  if (!value.is_object() || !value.contains("byteOffset") || !value["byteOffset"].is_number_unsigned()) {
    FailPnts(name, "feature table " + semantic + " = " + ShortJson(value) + ": must be {\"byteOffset\": n}");
  }
  const std::uint64_t offset = value["byteOffset"].get<std::uint64_t>();
  const std::uint64_t bytes = points * bytes_per_point;  // points <= kMaxPointCloudPoints: no overflow
  if (offset > binary.size() || binary.size() - offset < bytes) {
    FailPnts(name, "feature table " + semantic + ".byteOffset = " + std::to_string(offset) + ": " +
                       std::to_string(points) + " points x " + std::to_string(bytes_per_point) + " bytes = " +
                       std::to_string(bytes) + " bytes there run past the " + std::to_string(binary.size()) +
                       "-byte feature table binary");
  }
  return static_cast<std::size_t>(offset);
}

// NORMAL_OCT16P: two uint8 in [0, 255] of the octahedral map, decoded as the 3D Tiles spec's
// reference (Cigolle et al. 2014, "A Survey of Efficient Representations for Independent Unit
// Vectors").
Eigen::Vector3f DecodeOct16p(unsigned char u, unsigned char v) {
  float x = u / 255.0f * 2.0f - 1.0f, y = v / 255.0f * 2.0f - 1.0f;
  const float z = 1.0f - std::abs(x) - std::abs(y);
  if (z < 0.0f) {
    const float fx = (1.0f - std::abs(y)) * (x >= 0.0f ? 1.0f : -1.0f);
    const float fy = (1.0f - std::abs(x)) * (y >= 0.0f ? 1.0f : -1.0f);
    x = fx;
    y = fy;
  }
  return Eigen::Vector3f(x, y, z).normalized();
}

void ReadPntsPositions(const nlohmann::json& table, std::string_view binary, std::uint64_t points,
                       const std::string& name, PntsTile* tile) {
  const Eigen::Vector3d rtc = tile->rtc_center.value_or(Eigen::Vector3d::Zero());
  if (table.contains("POSITION")) {
    const std::size_t at = PerPointOffset(table, "POSITION", binary, points, 12, name);
    tile->positions.reserve(points);  // checked against the binary body first
    for (std::uint64_t i = 0; i < points; ++i) {
      const std::size_t p = at + 12 * i;
      const Eigen::Vector3d position(F32(binary, p), F32(binary, p + 4), F32(binary, p + 8));
      if (!position.allFinite() || position.cwiseAbs().maxCoeff() > kMaxCrsCoordinateM) {
        FailPnts(name, "POSITION of point " + std::to_string(i) + " is not finite or beyond +-1e8 m");
      }
      tile->positions.push_back(rtc + position);
    }
    return;
  }
  if (!table.contains("POSITION_QUANTIZED")) {
    FailPnts(name, "the feature table has neither POSITION nor POSITION_QUANTIZED");
  }
  for (const char* semantic : {"QUANTIZED_VOLUME_OFFSET", "QUANTIZED_VOLUME_SCALE"}) {
    if (!table.contains(semantic)) {
      FailPnts(name, std::string("POSITION_QUANTIZED without ") + semantic + " in the feature table");
    }
  }
  const Eigen::Vector3d offset = ReadGlobalVec3(table["QUANTIZED_VOLUME_OFFSET"], binary, name, "pnts",
                                                "QUANTIZED_VOLUME_OFFSET");
  const Eigen::Vector3d step =
      ReadGlobalVec3(table["QUANTIZED_VOLUME_SCALE"], binary, name, "pnts", "QUANTIZED_VOLUME_SCALE") / 65535.0;
  const std::size_t at = PerPointOffset(table, "POSITION_QUANTIZED", binary, points, 6, name);
  tile->positions.reserve(points);
  for (std::uint64_t i = 0; i < points; ++i) {
    const std::size_t p = at + 6 * i;
    const Eigen::Vector3d q(U16(binary, p), U16(binary, p + 2), U16(binary, p + 4));
    tile->positions.push_back(rtc + offset + q.cwiseProduct(step));
  }
  tile->quantized = true;
}

void ReadPntsNormals(const nlohmann::json& table, std::string_view binary, std::uint64_t points,
                     const std::string& name, PntsTile* tile) {
  if (table.contains("NORMAL")) {
    const std::size_t at = PerPointOffset(table, "NORMAL", binary, points, 12, name);
    tile->normals.reserve(points);
    for (std::uint64_t i = 0; i < points; ++i) {
      const std::size_t p = at + 12 * i;
      const Eigen::Vector3f normal(F32(binary, p), F32(binary, p + 4), F32(binary, p + 8));
      if (!normal.allFinite() || normal.squaredNorm() == 0.0f) {
        FailPnts(name, "NORMAL of point " + std::to_string(i) + " is not a finite non-zero vector");
      }
      tile->normals.push_back(normal.normalized());
    }
    tile->normal_semantic = "NORMAL";
  } else if (table.contains("NORMAL_OCT16P")) {
    const std::size_t at = PerPointOffset(table, "NORMAL_OCT16P", binary, points, 2, name);
    tile->normals.reserve(points);
    for (std::uint64_t i = 0; i < points; ++i) {
      tile->normals.push_back(DecodeOct16p(binary[at + 2 * i], binary[at + 2 * i + 1]));
    }
    tile->normal_semantic = "NORMAL_OCT16P";
  }
}

void ReadPntsColors(const nlohmann::json& table, std::string_view binary, std::uint64_t points,
                    const std::string& name, PntsTile* tile) {
  const auto byte = [&](std::size_t p) { return static_cast<unsigned char>(binary[p]) / 255.0f; };
  if (table.contains("RGBA") || table.contains("RGB")) {
    const bool rgba = table.contains("RGBA");
    const std::uint64_t stride = rgba ? 4 : 3;
    const std::size_t at = PerPointOffset(table, rgba ? "RGBA" : "RGB", binary, points, stride, name);
    tile->colors.reserve(points);
    for (std::uint64_t i = 0; i < points; ++i) {
      const std::size_t p = at + stride * i;
      tile->colors.emplace_back(byte(p), byte(p + 1), byte(p + 2));
    }
    tile->color_semantic = rgba ? "RGBA" : "RGB";
  } else if (table.contains("RGB565")) {
    const std::size_t at = PerPointOffset(table, "RGB565", binary, points, 2, name);
    tile->colors.reserve(points);
    for (std::uint64_t i = 0; i < points; ++i) {
      const std::uint16_t v = U16(binary, at + 2 * i);
      tile->colors.emplace_back((v >> 11 & 31) / 31.0f, (v >> 5 & 63) / 63.0f, (v & 31) / 31.0f);
    }
    tile->color_semantic = "RGB565";
  } else if (table.contains("CONSTANT_RGBA")) {
    const nlohmann::json& value = table["CONSTANT_RGBA"];
    bool valid = value.is_array() && value.size() == 4;
    for (std::size_t k = 0; valid && k < 4; ++k) {
      valid = value[k].is_number_unsigned() && value[k].get<std::uint64_t>() <= 255;
    }
    if (!valid) FailPnts(name, "feature table CONSTANT_RGBA = " + ShortJson(value) + ": must be four integers 0-255");
    const Eigen::Vector3f color(value[0].get<int>() / 255.0f, value[1].get<int>() / 255.0f, value[2].get<int>() / 255.0f);
    tile->colors.assign(points, color);
    tile->color_semantic = "CONSTANT_RGBA";
  }
}

}  // namespace

PntsTile ParsePnts(std::string_view bytes, const std::string& name) {
  if (bytes.size() < kTileHeaderBytes) {
    FailPnts(name, "a file of " + std::to_string(bytes.size()) + " bytes, shorter than the 28-byte header");
  }
  if (bytes.substr(0, 4) != "pnts") FailPnts(name, "does not start with \"pnts\"");
  const std::uint32_t version = U32(bytes, 4);
  if (version != 1) FailPnts(name, "header version " + std::to_string(version) + "; version 1 is read");
  const std::uint64_t byte_length = U32(bytes, 8);
  if (byte_length > bytes.size()) {
    FailPnts(name, "header byteLength " + std::to_string(byte_length) + "; the file has " +
                       std::to_string(bytes.size()) + " bytes (a truncated or corrupt file)");
  }
  const std::uint64_t feature_json = U32(bytes, 12), feature_binary = U32(bytes, 16);
  const std::uint64_t batch_json = U32(bytes, 20), batch_binary = U32(bytes, 24);
  const std::uint64_t tables_end = kTileHeaderBytes + feature_json + feature_binary + batch_json + batch_binary;
  if (tables_end > byte_length) {
    FailPnts(name, "the feature table (" + std::to_string(feature_json) + " + " + std::to_string(feature_binary) +
                       " bytes) and batch table (" + std::to_string(batch_json) + " + " +
                       std::to_string(batch_binary) + " bytes) end at byte " + std::to_string(tables_end) +
                       ", past the header's byteLength " + std::to_string(byte_length));
  }
  std::string text(bytes.substr(kTileHeaderBytes, feature_json));
  while (!text.empty() && (text.back() == ' ' || text.back() == '\0')) text.pop_back();  // 8-byte padding
  if (text.empty()) FailPnts(name, "the feature table JSON is empty (POINTS_LENGTH is required)");
  const nlohmann::json table = ParseJsonStrict(text, name + ": pnts feature table JSON");
  if (!table.is_object()) FailPnts(name, "the feature table JSON is not an object");
  if (table.contains("extensions") && table["extensions"].is_object() &&
      table["extensions"].contains("3DTILES_draco_point_compression")) {
    FailPnts(name, "3DTILES_draco_point_compression is not read (decompress the tile, e.g. with 3d-tiles-tools)");
  }
  if (!table.contains("POINTS_LENGTH") || !table["POINTS_LENGTH"].is_number_unsigned() ||
      table["POINTS_LENGTH"].get<std::uint64_t>() > kMaxPntsPoints) {
    FailPnts(name, "feature table POINTS_LENGTH = " + (table.contains("POINTS_LENGTH") ? ShortJson(table["POINTS_LENGTH"]) : std::string("(missing)")) +
                       ": must be a count from 0 to " + std::to_string(kMaxPointCloudPoints));
  }
  const std::uint64_t points = table["POINTS_LENGTH"].get<std::uint64_t>();
  const std::string_view binary = bytes.substr(kTileHeaderBytes + feature_json, feature_binary);
  PntsTile tile;
  if (table.contains("RTC_CENTER")) {
    tile.rtc_center = ReadGlobalVec3(table["RTC_CENTER"], binary, name, "pnts", "RTC_CENTER");
  }
  if (table.contains("BATCH_LENGTH")) {
    const nlohmann::json& length = table["BATCH_LENGTH"];
    if (!length.is_number_unsigned() || length.get<std::uint64_t>() > kMaxPntsPoints) {
      FailPnts(name, "feature table BATCH_LENGTH = " + ShortJson(length) + ": must be a count (an integer >= 0)");
    }
    tile.batch_length = static_cast<int>(length.get<std::uint64_t>());
  }
  ReadPntsPositions(table, binary, points, name, &tile);
  ReadPntsNormals(table, binary, points, name, &tile);
  ReadPntsColors(table, binary, points, name, &tile);
  return tile;
}

}  // namespace nook
