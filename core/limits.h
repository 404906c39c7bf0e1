// The limits nook enforces on its inputs, in one place (docs/limits.md says why each is what it
// is). A value outside them is refused when the mission, plan or model is read, before any
// allocation or ray cast sized by it, with a message naming the field and the limit.
#pragma once

#include <cstddef>
#include <cstdint>

namespace nook {

// Lengths and coordinates. Every number of a JSON key ending in `_m` (a proxy-frame coordinate or
// length in metres) must satisfy |x| <= kMaxCoordinateM, proxy.offset_m |x| <= kMaxCrsCoordinateM;
// mesh vertices the same after unit_scale. 1e8 m holds every projected CRS (UTM northings reach
// 1e7) so a model in CRS coordinates still loads; beyond it floats lose the centimetre and Embree's
// bounds overflow.
constexpr double kMaxCoordinateM = 1e8;
constexpr double kMaxCrsCoordinateM = 1e8;

// requirements.gsd_m at least kMinGsdM (0.1 mm: finer than any close-range heritage survey), the
// overlaps at most kMaxOverlap: photo and strip spacings scale with GSD x (1 - overlap), and the
// photo count with its inverse square.
constexpr double kMinGsdM = 1e-4;
constexpr double kMaxOverlap = 0.95;

// requirements.min_clearance_m in (0, kMaxClearanceM]: beyond 100 m no façade photo has a useful GSD.
constexpr double kMaxClearanceM = 100.0;
// The stand-off d = f_px x GSD at most kMaxStandOffM: farther than a pilot keeps a drone in sight.
constexpr double kMaxStandOffM = 1000.0;

// Explicit cameras: sensor sides in (0, 100] mm (medium format is 53.4 x 40), focal length in
// (0, 1000] mm, each image side in [64, 100000] px and at most 200 Mpx per image (a photo is held
// in memory while rendering).
constexpr double kMaxSensorMm = 100.0;
constexpr double kMaxFocalLengthMm = 1000.0;
constexpr int kMinImageSidePx = 64;
constexpr int kMaxImageSidePx = 100000;
constexpr double kMaxImagePixels = 2e8;
// Brown distortion coefficients |k| <= 10 (real lenses: |k1| < 1).
constexpr double kMaxDistortion = 10.0;

// Objects: at most kMaxObjects objects, kMaxPolygonPoints points per polygon, kMaxRegularSides
// sides of a regular prism, kMaxConvergentOffsets offsets per convergent list, kMaxNoFlyVolumes
// no-fly volumes. The planner's work grows with the square of the strips (the tour's cost matrix).
constexpr std::size_t kMaxObjects = 2000;
constexpr std::size_t kMaxPolygonPoints = 10000;
constexpr int kMaxRegularSides = 1000;
constexpr std::size_t kMaxConvergentOffsets = 64;
constexpr std::size_t kMaxNoFlyVolumes = 1000;
// Strips flown from one take-off site: the tour's cost matrix holds 4 n^2 doubles (290 MB at
// 3000) and needs n^2 transition checks.
constexpr std::size_t kMaxStripsPerTour = 3000;

// Flight model: acceleration in [0.1, 20] m/s2 (a multicopter brakes at 2-10), battery at most
// 180 minutes, altitudes relative to take-off in [-kMaxAltitudeM, kMaxAltitudeM].
constexpr double kMinAccelerationMps2 = 0.1;
constexpr double kMaxAccelerationMps2 = 20.0;
constexpr double kMaxBatteryMinutes = 180.0;
constexpr double kMaxAltitudeM = 5000.0;
// A ferry leg (take-off to the first photo, photo to photo) at most 20 km: a take-off or waypoint
// farther from the model is a frame mistake, and the path's segment checks step along every leg.
constexpr double kMaxLegM = 20000.0;

// Evaluation: samples_per_m2 x the model's area at most kMaxEvaluationSamples.
constexpr double kMaxEvaluationSamples = 1e8;

// Ortho images: at most kMaxOrthoSidePx a side and kMaxOrthoPixels in all (4 Gpx: BigTIFF
// territory, ~16 GB of RGBA if held; a 2 km district at 3 cm is 4.4e9).
constexpr double kMaxOrthoSidePx = 1e6;
constexpr double kMaxOrthoPixels = 4e9;

// Meshes: at most kMaxMeshVertices vertices or faces (a header claiming more is refused before
// reading), kMaxPolygonCorners corners per polygon (triangulating one is quadratic).
constexpr std::size_t kMaxMeshElements = 100'000'000;
// Size caps of the files a model consists of: the model file, an MTL library, a glTF's JSON.
constexpr std::uintmax_t kMaxMeshBytes = std::uintmax_t{2} << 30;     // 2 GiB
constexpr std::uintmax_t kMaxMaterialBytes = std::uintmax_t{64} << 20;  // 64 MiB
constexpr std::size_t kMaxPolygonCorners = 1000;

// 3D Tiles (core/tiles3d.h): a tileset JSON file at most kMaxTilesetBytes; at most kMaxTiles tiles
// visited and kMaxExternalTilesets external tilesets followed in all, nested at most
// kMaxTilesetNesting deep. A tileset may refer to the same external tileset many times, so without
// a cap the visits grow exponentially with the nesting (2 references a level, 40 levels: 10^12).
constexpr std::uintmax_t kMaxTilesetBytes = std::uintmax_t{256} << 20;  // 256 MiB
constexpr std::size_t kMaxTiles = 1'000'000;
constexpr std::size_t kMaxExternalTilesets = 10'000;
constexpr int kMaxTilesetNesting = 64;

// OSGB tile sets (core/osgb.h): PagedLOD files nested at most kMaxOsgbLevels deep below a tile's
// top file (Terra and ContextCapture write up to ~25 levels), at most kMaxOsgbFiles files opened
// in all, and a scene graph at most kMaxOsgbSceneDepth nodes deep inside one file.
constexpr int kMaxOsgbLevels = 64;
constexpr std::size_t kMaxOsgbFiles = 1'000'000;
constexpr int kMaxOsgbSceneDepth = 256;

// Point clouds (core/point_cloud_io.h): at most kMaxPointCloudPoints points kept in memory after
// clipping and thinning (PointCloudReadOptions::max_points; 28 bytes a point with normals and
// colours: 2.8 GB), and a LAS, PLY or pnts header claiming more than that without thinning is
// refused before reading. A voxel of thinning at least kMinPointCloudVoxelM (0.1 mm, as kMinGsdM):
// voxel indices of coordinates within +-1e8 m then fit in 64 bits.
constexpr std::int64_t kMaxPointCloudPoints = 100'000'000;
constexpr double kMinPointCloudVoxelM = 1e-4;

}  // namespace nook
