// Loading proxy models: with assimp (OBJ/MTL, PLY, glTF/GLB, FBX, DAE, STL, 3DS, IFC 2x3, ...), as
// CityJSON (core/cityjson.h), as a 3D Tiles tileset (core/tiles3d.h), as an OSGB tile set
// (core/osgb.h) or as a DEM raster (core/dem_terrain.h); and a DEM merged with any of them as its ground (proxy.terrain).
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"

namespace nook {

// proxy.format: which reader reads the file.
enum class MeshFormat {
  kAuto,      // CityJSON when IsCityJsonFile (core/cityjson.h), 3D Tiles when Is3dTilesFile
              // (core/tiles3d.h), else assimp
  kAssimp,
  kCityJson,
  kTiles3d,
  kDem,       // a DEM/DSM raster (GeoTIFF, ...): auto for .tif, .tiff, .asc, .img, .vrt
  kOsgb,      // an OSGB tile set (core/osgb.h): auto for metadata.xml with <ModelMetadata>, .osgb
  kPointCloud,  // LAS, PLY points, pnts (core/point_cloud_io.h), reconstructed into a surface
                // (core/surface_reconstruction.h): auto by the first bytes (IsPointCloudFile)
};
// "auto", "assimp", "cityjson", "3dtiles", "dem", "osgb", "points"
const char* MeshFormatName(MeshFormat format);
// The format of that name; std::nullopt for any other name.
std::optional<MeshFormat> MeshFormatFromName(const std::string& name);
// kAuto resolved by the file (throws nook::InputError when it is not a regular file); others as given.
MeshFormat ResolveMeshFormat(const std::filesystem::path& path, MeshFormat format);

// proxy.terrain: a DEM triangulated within the proxy's bounds grown by margin_m and merged with
// the proxy as its ground (group kTerrainGroup of core/terrain.h: an obstacle, the ground of the
// AGL rule, context for the evaluation unless asked for). Needs the proxy's CRS.
struct TerrainSource {
  std::filesystem::path path;
  double resolution_m = 0.0;  // grid step; 0 = the DEM's pixel
  double margin_m = 50.0;     // beyond the proxy's horizontal bounds
};

// proxy.reconstruction: how a point-cloud proxy becomes a surface. The cloud is thinned while it is
// read to voxels of resolution_m / 3 (memory bounded by the surface, not by the file), LAS points
// of drop_classes dropped (default: 7 and 18, low and high noise), then reconstructed.
struct ReconstructionSpec {
  std::string method = "alpha_wrap";  // "alpha_wrap", "poisson", "advancing_front"
  double resolution_m = 0.25;
  std::vector<int> drop_classes = {7, 18};
};

struct MeshLoadOptions {
  char up = 'z';            // the file's up axis: 'z' (kept) or 'y' (rotated to Z up: (x,y,z) -> (x,-z,y))
  double unit_scale = 1.0;  // file units -> metres, applied after the axis change
  // Turn round faces wound inwards (core/orientation.h): their front side is closed, their back
  // side open to the outside.
  bool orient_outward = true;
  // Files the model refers to (OBJ mtllib and map_Kd, glTF buffers[].uri and images[].uri, the
  // textures of any format) must lie in the model's folder or below it unless this is true
  // (proxy.allow_outside_files).
  bool allow_outside_files = false;
  MeshFormat format = MeshFormat::kAuto;
  // CityJSON only (core/cityjson.h). The LoD to read ("2", "2.2"); "" = the highest of each city
  // object.
  std::string lod;
  // CityJSON and 3D Tiles: the proxy frame's origin in the CRS (proxy.offset_m), subtracted in
  // double; absent: CityJsonHeader::default_offset_m, TilesetHeader::default_offset_m. Other
  // formats are in the proxy frame already.
  std::optional<Eigen::Vector3d> offset_m;
  // 3D Tiles only (core/tiles3d.h). The projected CRS the tileset's ECEF coordinates are converted
  // to (proxy.crs); "" = the UTM zone of its centre (TilesetHeader::crs).
  std::string crs;
  // 3D Tiles and OSGB: stop descending at tiles whose geometric error is at most this
  // (proxy.lod_error_m); absent: the finest level (the leaves).
  std::optional<double> lod_error_m;
  // DEM only (core/dem_terrain.h): the grid step in metres (proxy.resolution_m; 0 = the DEM's
  // pixel) and the rectangle of the CRS kept, min x, min y, max x, max y (proxy.extent_m; absent:
  // the whole DEM).
  double resolution_m = 0.0;
  std::optional<std::array<double, 4>> extent_m;
  // Point clouds only.
  ReconstructionSpec reconstruction;
  // Any format: a DEM merged as ground (needs `crs`).
  std::optional<TerrainSource> terrain;
};

// Loads a proxy model: a CityJSON file (options.format, ResolveMeshFormat) with LoadCityJson
// (core/cityjson.h), a 3D Tiles tileset with LoadTiles3d (core/tiles3d.h), a DEM with
// LoadDemTerrain (core/dem_terrain.h), logging their brief reports; any other with assimp, as
// follows. Then options.terrain, when given, is merged (MergeTerrain).
// Loads every triangle of every mesh in the file, applying node transforms, `up` and
// `unit_scale`. Groups: the name of the node holding each mesh (OBJ `g`/`o`), else the mesh name.
// Texture paths are resolved against the model's folder (names with spaces kept whole);
// Material::diffuse_texture_found says whether the file exists. Points and lines are skipped.
// The origin is the bounding-box centre rounded to whole metres. Faces wound inwards are turned
// round unless options.orient_outward is false (the count is logged).
// Throws nook::InputError naming the file when it is missing, unreadable, fails the checks of
// core/model_files.h, has a face of 0 or more than kMaxPolygonCorners corners, is in a format or
// version assimp cannot read (e.g. IFC4), or holds no triangles.
Mesh LoadMesh(const std::filesystem::path& path, const MeshLoadOptions& options = {});

// Appends the DEM `terrain` within the mesh's horizontal bounds grown by terrain.margin_m, in
// `crs` less `offset_m` (the proxy frame), to `mesh`. Throws nook::InputError starting with
// "proxy.terrain" when `crs` is empty, the DEM does not overlap, or its reader refuses it.
void MergeTerrain(const TerrainSource& terrain, const std::string& crs, const Eigen::Vector3d& offset_m, Mesh* mesh);

// Counts of a mesh's quality problems and extents (nook info).
struct MeshStatistics {
  int triangles = 0;
  int vertices = 0;
  int unique_positions = 0;  // after welding exactly coincident vertices
  double area_m2 = 0.0;
  Eigen::Vector3d bounds_min_m = Eigen::Vector3d::Zero();  // proxy frame
  Eigen::Vector3d bounds_max_m = Eigen::Vector3d::Zero();
  int degenerate_triangles = 0;  // zero area or repeated corner
  int boundary_edges = 0;        // edges of one triangle (after welding)
  int non_manifold_edges = 0;    // edges of three or more triangles
  std::vector<int> triangles_per_group;     // parallel to Mesh::groups
  std::vector<int> triangles_per_material;  // parallel to Mesh::materials
};

MeshStatistics ComputeMeshStatistics(const Mesh& mesh);

// Axis-aligned bounds of the mesh in the proxy frame.
void MeshBounds(const Mesh& mesh, Eigen::Vector3d* min_m, Eigen::Vector3d* max_m);

}  // namespace nook
