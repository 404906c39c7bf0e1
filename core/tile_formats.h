// The binary tile formats of 3D Tiles 1.0 (https://github.com/CesiumGS/3d-tiles/tree/1.0/specification,
// "Tile format specifications"): telling them apart, and splitting a Batched 3D Model (b3dm) into
// its feature table and its embedded glTF. core/tiles3d.h reads the tileset that refers to them.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace nook {

// What a tile's content file holds, told by its first bytes: the four-byte magic of the binary
// formats, "glTF" for a GLB, '{' (after white space) for JSON (a tileset or a .gltf).
enum class TileContentType { kB3dm, kI3dm, kCmpt, kPnts, kGlb, kJson, kUnknown };
const char* TileContentTypeName(TileContentType type);  // "b3dm", "i3dm", "cmpt", "pnts", "glb", "json", "unknown"
TileContentType SniffTileContent(std::string_view first_bytes);

// A b3dm split into its parts; the views point into the bytes given to ParseB3dm.
struct B3dmTile {
  // The embedded glTF 2.0 binary (GLB): its positions are relative to rtc_center when present.
  std::string_view glb;
  // Feature table RTC_CENTER (spec: "the center ... that positions are relative to"), in the
  // tile's frame (z up); absent when the feature table has none.
  std::optional<Eigen::Vector3d> rtc_center;
  int batch_length = 0;  // BATCH_LENGTH (features); not used for geometry
};

// Splits a b3dm: the 28-byte header (magic "b3dm", version 1, byteLength,
// featureTableJSONByteLength, featureTableBinaryByteLength, batchTableJSONByteLength,
// batchTableBinaryByteLength, little endian), the feature table, the batch table, then the GLB
// up to byteLength. Throws nook::InputError "<name>: b3dm: ..." when the file is shorter than its
// header or its byteLength, the tables run past byteLength, the header is of the pre-1.0 layout,
// no GLB follows the tables, or the feature table is not JSON or its RTC_CENTER is not three
// finite numbers within +-1e8 m.
B3dmTile ParseB3dm(std::string_view bytes, const std::string& name);

// A Point Cloud tile (pnts) decoded. Positions are in the tile's frame (z up, metres, before the
// tile's transform): RTC_CENTER added and POSITION_QUANTIZED dequantised, in double.
struct PntsTile {
  std::vector<Eigen::Vector3d> positions;
  // Unit normals (NORMAL, or NORMAL_OCT16P decoded); empty when the tile has none.
  std::vector<Eigen::Vector3f> normals;
  // RGB in [0, 1] as stored (RGBA, RGB, RGB565 or CONSTANT_RGBA; alpha dropped); empty when none.
  std::vector<Eigen::Vector3f> colors;
  std::optional<Eigen::Vector3d> rtc_center;  // RTC_CENTER when present (already added)
  bool quantized = false;                     // positions came from POSITION_QUANTIZED
  std::string color_semantic;                 // "RGBA", "RGB", "RGB565", "CONSTANT_RGBA" or ""
  std::string normal_semantic;                // "NORMAL", "NORMAL_OCT16P" or ""
  int batch_length = 0;                       // BATCH_LENGTH; batch ids are not read
};

// Decodes a pnts (3D Tiles 1.0 "Point Cloud"): the 28-byte header (magic "pnts", version 1,
// byteLength, featureTableJSONByteLength, featureTableBinaryByteLength, batchTableJSONByteLength,
// batchTableBinaryByteLength, little endian), then the feature table: POINTS_LENGTH (required, at
// most kMaxPointCloudPoints), POSITION (float32 vec3) or POSITION_QUANTIZED (uint16 vec3, with
// QUANTIZED_VOLUME_OFFSET and QUANTIZED_VOLUME_SCALE: p = offset + q * scale / 65535), RTC_CENTER,
// NORMAL (float32 vec3) or NORMAL_OCT16P (uint8 vec2, oct-encoded), RGBA / RGB (uint8) / RGB565
// (uint16) / CONSTANT_RGBA, with the spec's precedence (POSITION before POSITION_QUANTIZED, NORMAL
// before NORMAL_OCT16P, RGBA, RGB, RGB565, CONSTANT_RGBA). Global vectors may be JSON arrays or
// {"byteOffset": n} into the binary body. The batch table is skipped. Throws nook::InputError
// "<name>: pnts: ..." when the file is shorter than its header or byteLength, the tables run past
// byteLength, the version is not 1, POINTS_LENGTH or a position semantic is missing, a property's
// byteOffset + POINTS_LENGTH x its size runs past the feature table binary body, a position is not
// finite, or the tile uses 3DTILES_draco_point_compression.
PntsTile ParsePnts(std::string_view bytes, const std::string& name);

}  // namespace nook
