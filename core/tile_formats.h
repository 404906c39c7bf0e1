// The binary tile formats of 3D Tiles 1.0 (https://github.com/CesiumGS/3d-tiles/tree/1.0/specification,
// "Tile format specifications"): telling them apart, and splitting a Batched 3D Model (b3dm) into
// its feature table and its embedded glTF. core/tiles3d.h reads the tileset that refers to them.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <string_view>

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

}  // namespace nook
