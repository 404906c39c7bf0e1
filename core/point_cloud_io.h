// Reading point clouds as proxies (issue #17): LAS 1.0-1.4, PLY points and 3D Tiles pnts, streamed
// in chunks, clipped and thinned on the way, into a PointCloud (core/point_cloud.h).
//
// What is read.
//  - LAS (ASPRS LAS 1.4 R15 and the 1.2, 1.3 specifications), uncompressed: the public header
//    block (227 bytes for 1.0-1.2, 235 for 1.3, 375 for 1.4; a larger header size is allowed),
//    the offset to the point data, point data record formats 0-10 with their record length (a
//    length beyond the format's size holds extra bytes, skipped), scale and offset, the point
//    count (the legacy 32-bit count, or the 1.4 64-bit one), VLRs and 1.4 EVLRs. Colours of
//    formats 2, 3, 5, 7, 8, 10 (16-bit, / 65535). Classification: options.drop_classes.
//    CRS: with the global encoding's WKT bit set, the OGC WKT record (LASF_Projection 2112, VLR or
//    EVLR); otherwise the GeoKeyDirectoryTag (LASF_Projection 34735): ProjectedCSTypeGeoKey (3072)
//    or else GeographicTypeGeoKey (2048), plus VerticalCSTypeGeoKey (4096), as "EPSG:p" or
//    "EPSG:p+v" (a user-defined projection, 32767, gives no CRS); without GeoKeys a WKT record is
//    used all the same. A WKT whose root names an EPSG
//    authority becomes "EPSG:x" (a vertical CS inside it with one: "EPSG:x+y"); without one the WKT
//    text itself is the CRS (PROJ parses it). LAZ (point format bits 6-7 set, a LASzip VLR, or a
//    .laz name) is refused: Debian has no LASzip.
//  - PLY (ascii, binary_little_endian, binary_big_endian): the "vertex" element's x, y, z (any
//    scalar type), nx, ny, nz when all three are there, red, green, blue (uchar / 255, ushort /
//    65535, float or double as they are); other properties and elements are skipped. A PLY with a
//    face element is a mesh: its vertices are read all the same and PointCloudReport::ply_faces
//    says how many faces there were (IsPointCloudFile says false for it; the caller decides).
//  - 3D Tiles pnts: a lone tile, through ParsePnts (core/tile_formats.h).
//
// Frames. The file's coordinates are in its CRS (LAS), or in whatever frame it has (PLY; pnts: the
// tile's frame, RTC_CENTER added, before any tileset transform, so not z up in general: the
// tileset reader places pnts contents). The proxy frame is that less `offset_m`, subtracted in
// double. Default offset_m: for LAS the header bounding box's centre, x and y rounded to whole
// metres (CRS units), z = 0; for PLY and pnts zero (the file's frame is the proxy frame, as for
// meshes). Heights and units are the CRS's: a CRS in US feet gives a proxy in feet (the report's
// crs_unit_m says so). PointCloud::origin_m: the header's bounding-box centre in the proxy frame
// rounded to whole units for LAS, the first point kept rounded for PLY and pnts.
//
// Memory. LAS is read in chunks of options.chunk_points records (at most 16 MiB), PLY through a
// 1 MiB buffer, never whole; memory grows with the points kept (after clipping, the class filter
// and thinning: a voxel costs ~150 bytes while reading), not with the file.
// A pnts tile is read whole (at most kMaxMeshBytes).
//
// Failure. nook::InputError "<file>: <place>: what is wrong", the place being e.g. "LAS header",
// "LAS VLR 2 at byte 375", "LAS point 17 at byte 2331", "PLY line 12", "PLY vertex 3", "pnts": a
// missing or unreadable file, a bad magic, a header shorter than its version's, header sizes and
// offsets beyond the file, a point count x record length beyond the file, an unknown point format
// or a record length shorter than it, a zero or non-finite scale, non-finite header bounds or
// PLY coordinates, a point beyond +-kMaxCrsCoordinateM, more than options.max_points points kept,
// a pnts byteOffset beyond the binary body, LAZ, an unsupported PLY type or format.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/limits.h"
#include "core/point_cloud.h"

namespace nook {

enum class PointCloudFormat { kLas, kPly, kPnts };
const char* PointCloudFormatName(PointCloudFormat format);  // "LAS", "PLY", "pnts"

// How the points of a voxel become one (PointCloudReadOptions::voxel_pick).
enum class VoxelPick {
  kMean,   // the mean position, colour and (renormalised) normal of the voxel's points
  kFirst,  // the voxel's first point in file order, unchanged
};

struct PointCloudReadOptions {
  // Thinning: one point per occupied voxel of this side (metres, CRS units), the voxels being
  // floor(p / voxel_m) of the file's coordinates p (anchored at the CRS origin, not at offset_m,
  // so the grid does not move with the frame). Absent: every point kept. At least
  // kMinPointCloudVoxelM, at most 1e4.
  std::optional<double> voxel_m;
  VoxelPick voxel_pick = VoxelPick::kMean;
  // Clipping: points outside this box (the file's coordinates, before offset_m; bounds included)
  // are dropped before thinning. Use +-infinity for an unbounded axis.
  std::optional<Eigen::AlignedBox3d> extent;
  // The proxy frame's origin in the file's coordinates; absent: the default above.
  std::optional<Eigen::Vector3d> offset_m;
  // LAS classifications to drop (e.g. {7, 18}: low and high noise).
  std::vector<int> drop_classes;
  // At most this many points kept; more is refused, naming this limit. A header that claims more
  // with neither extent nor voxel_m is refused before reading.
  std::int64_t max_points = kMaxPointCloudPoints;
  // LAS records read per chunk (the reader's buffer: chunk_points x the record length, at most
  // 16 MiB).
  int chunk_points = 65536;

  // Throws nook::InputError naming the field ("voxel_m = 0: ...") when a value is out of range.
  void Check() const;
};

// What LoadPointCloud read (nook info prints it; the loader logs BriefReport()).
struct PointCloudReport {
  PointCloudFormat format = PointCloudFormat::kLas;
  std::string version;                                 // LAS "1.4", PLY "binary_little_endian 1.0", pnts "1"
  int las_point_format = -1;                           // LAS point data record format 0-10; -1 otherwise
  std::string crs;                                     // as PointCloudFileInfo::crs; "" when the file names none
  std::string crs_source;                              // "GeoTIFF keys", "WKT" or ""
  std::optional<double> crs_unit_m;                    // metres per horizontal CRS unit where the file says
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // subtracted from the file's coordinates
  std::optional<double> voxel_m;
  VoxelPick voxel_pick = VoxelPick::kMean;
  std::int64_t points_in_file = 0;        // the header's count
  std::int64_t points_read = 0;           // records decoded
  std::int64_t points_dropped_class = 0;  // by options.drop_classes
  std::int64_t points_outside_extent = 0;
  std::int64_t points_kept = 0;  // after clipping, the class filter and thinning
  bool has_normals = false, has_colors = false;
  std::int64_t ply_faces = 0;     // faces of a PLY mesh (its vertices were read)
  std::int64_t zero_normals = 0;  // PLY normals of length 0, kept as zero vectors
  // "LAS 1.4 point format 6, EPSG:2903+5703 (WKT): 25408 points in file, 25408 read, 25383 kept
  // (25 dropped by class), 0.25 m voxels (mean) -> 6400 points"
  std::string BriefReport() const;
};

// What a point-cloud file's header says, without reading the points (nook info).
struct PointCloudFileInfo {
  PointCloudFormat format = PointCloudFormat::kLas;
  std::string version;        // as PointCloudReport::version
  int las_point_format = -1;  // 0-10 (the compression bits cleared); -1 for PLY and pnts
  int record_length = 0;      // LAS bytes a point record, PLY bytes a binary vertex (0: ascii)
  bool compressed = false;    // LAZ
  std::int64_t point_count = 0;
  std::string crs, crs_source;  // as PointCloudReport
  std::optional<double> crs_unit_m;
  // LAS: the header's min and max (the file's coordinates); pnts: of the decoded positions; PLY:
  // absent (only reading the points tells).
  std::optional<Eigen::AlignedBox3d> bounds;
  Eigen::Vector3d scale = Eigen::Vector3d::Ones(), offset = Eigen::Vector3d::Zero();  // LAS only
  bool has_normals = false, has_colors = false;
  std::int64_t ply_faces = 0;
  int vlrs = 0, evlrs = 0;  // LAS
};

// Reads the header (LAS: and the VLRs and EVLRs; PLY: the header; pnts: the whole tile). Throws
// the nook::InputError of LoadPointCloud for a bad header; LAZ is described, not refused.
PointCloudFileInfo ReadPointCloudInfo(const std::filesystem::path& path);

// Whether `path` is a point cloud: starts with "LASF" (LAS or LAZ) or "pnts", or is a PLY whose
// header has a vertex element and no face element. Reads the first bytes and a PLY header only.
// Throws nook::InputError when the path is not a regular file.
bool IsPointCloudFile(const std::filesystem::path& path);

// Reads a LAS, PLY or pnts file (told by its first bytes) as described above: points in the proxy
// frame (file coordinates less offset_m), relative to origin_m. Throws options.Check()'s and the
// errors listed at the top.
PointCloud LoadPointCloud(const std::filesystem::path& path, const PointCloudReadOptions& options = {},
                          PointCloudReport* report = nullptr);

}  // namespace nook
