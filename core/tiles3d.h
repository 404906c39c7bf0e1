// Reading Cesium 3D Tiles 1.0 and 1.1 tilesets as proxies (issue #17; OGC 3D Tiles 1.1,
// https://docs.ogc.org/cs/22-025r4/22-025r4.html, and the 1.0 specification).
//
// What is read: the tile tree from `root` through `children`, each tile's `content.uri` (1.0 also
// the draft's `content.url`) or 1.1 `contents[].uri`; a content that is itself a tileset JSON is
// walked as an external tileset in its tile's place (a cycle is refused). Of the tree the finest
// level: the contents of the leaves, and of a parent with children only when it refines by ADD
// (REPLACE parents are replaced by their children); proxy.lod_error_m stops the descent at the
// first tile with content whose geometricError is at most that. Contents: b3dm (its embedded GLB,
// RTC_CENTER), glb and gltf, read with assimp as LoadMesh reads glTF (materials, textures,
// normals, uvs); pnts point clouds (ParsePnts, core/tile_formats.h), whose points are placed like
// vertices and reconstructed together into one surface, group "points" (options.reconstruction,
// core/surface_reconstruction.h); i3dm and cmpt are skipped and counted. Implicit tiling (1.1) is
// refused.
//
// Frames. Each content's glTF is placed as the specification's "glTF transforms" say: the glTF
// node transforms, then glTF's y up turned to 3D Tiles' z up ((x, y, z) -> (x, -z, y); none when
// asset.gltfUpAxis is "Z"), then + RTC_CENTER, then the tile transforms (4x4, column major)
// accumulated from the root. That frame is ECEF (EPSG:4978). Every vertex is then converted with
// PROJ (Georeference::FromEcef, core/georeference.h) to a projected CRS: proxy.crs, or the WGS84
// UTM zone of the tileset's centre; the proxy frame is that CRS less `offset_m`, subtracted in
// double before the vertices become floats, so the vertices keep their millimetres. Heights: a
// 2D CRS such as EPSG:32618 has no vertical datum, so z is the WGS84 ellipsoidal height (less
// offset_m.z) and nook treats it as a height relative to take-off; with a compound CRS
// (EPSG:32618+5773) z is that CRS's height (EGM96), converted by PROJ.
//
// Groups: each content is one group named by its path relative to the root tileset's folder
// ("city/ll.b3dm"). Materials: the glTF's, named "<content>#<index>" where the glTF names none.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh.h"
#include "core/mesh_io.h"

namespace nook {

// The parts of a tileset that place it in the world, read from the root tileset JSON alone.
struct TilesetHeader {
  std::string version;                // asset.version: "1.0", "1.1"
  // The centre of root.boundingVolume (a region's centre in longitude, latitude and height; a
  // box's or sphere's centre through the root transform), in ECEF and on WGS84.
  Eigen::Vector3d centre_ecef_m = Eigen::Vector3d::Zero();
  double centre_latitude_deg = 0, centre_longitude_deg = 0, centre_height_m = 0;
  std::string crs;                    // the CRS asked for, or UtmCrs of the centre
  bool crs_from_location = false;     // true when chosen by the centre's UTM zone
  // The proxy frame's origin in `crs` when the mission gives no proxy.offset_m: the centre's x and
  // y rounded to whole metres, z = 0 (heights stay the CRS's, or ellipsoidal ones).
  Eigen::Vector3d default_offset_m = Eigen::Vector3d::Zero();
};

// Parses the root tileset JSON and checks it is a 3D Tiles tileset read here (asset.version 1.x or
// 0.0, a root tile with a region, box or sphere bounding volume near the Earth's surface). `crs`
// is the projected CRS to use ("" = the UTM zone of the centre). Throws nook::InputError naming
// the file and the JSON path ("root.boundingVolume.region[4]: ..."), or starting with "proxy.crs"
// when the CRS cannot be used there.
TilesetHeader ReadTilesetHeader(const std::filesystem::path& path, const std::string& crs = "");

// Whether proxy.format "auto" reads `path` as 3D Tiles: a .json whose top-level object has an
// "asset" object with a "version" and a "root" object (read without building the document), or a
// lone .b3dm (read as a tileset of one tile). Throws nook::InputError when the file is not a
// regular file.
bool Is3dTilesFile(const std::filesystem::path& path);

// What LoadTiles3d read (nook info prints it; LoadMesh logs BriefReport()).
struct Tiles3dReport {
  std::string version;                   // of the root tileset
  std::string crs;                       // the CRS converted to
  bool crs_from_location = false;        // chosen by the centre's UTM zone, not given
  std::string heights;                   // what z is: "WGS84 ellipsoidal height" or the CRS's
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // subtracted from the CRS coordinates
  double centre_latitude_deg = 0, centre_longitude_deg = 0;
  std::optional<double> lod_error_m;     // options.lod_error_m
  int tilesets = 0;                      // tileset JSON files walked, the root's included
  int external_tilesets = 0;             // of them, referred to by a tile's content
  int tiles = 0;                         // visited
  int tiles_stopped_by_lod = 0;          // where lod_error_m stopped the descent
  int replaced_contents = 0;             // contents of REPLACE parents, left for their children's
  std::map<std::string, int> contents_read;     // by type: "b3dm", "glb", "gltf"
  std::map<std::string, int> contents_skipped;  // by type: "pnts", "i3dm", "cmpt"
  int triangles = 0;
  int points = 0;            // of the pnts contents, reconstructed together (proxy.reconstruction)
  int point_triangles = 0;   // of that surface (group "points")
  struct Content {
    std::string path;   // relative to the root tileset's folder: the mesh group's name
    std::string type;   // "b3dm", "glb", "gltf"
    int triangles = 0;
    bool rtc_center = false;  // positions relative to a b3dm RTC_CENTER
  };
  std::vector<Content> contents;  // read, in the order walked
  // "3D Tiles 1.0 -> EPSG:32618 (UTM zone of the centre): 2 tilesets (1 external), 7 tiles, 5
  // contents read (5 b3dm), 1 skipped (1 pnts: point clouds are not read) -> 66574 triangles"
  std::string BriefReport() const;
};

// Loads a 3D Tiles tileset (or a lone b3dm) as a proxy mesh. options.crs is the projected CRS
// ("" = UtmCrs of the centre), options.offset_m the frame's origin in it (absent: the header's
// default_offset_m), options.lod_error_m where to stop descending; options.up must be 'z',
// options.unit_scale 1 and options.lod empty (3D Tiles is ECEF metres); contents outside the root
// tileset's folder are refused unless options.allow_outside_files; faces are turned outwards as
// LoadMesh does. Throws nook::InputError naming the file and the JSON path of the offending
// element, e.g. "tileset.json: root.children[2].content.uri: \"a.b3dm\": ...", for a bad b3dm
// (lengths beyond the file), a cycle of external tilesets, a limit of core/limits.h, and when no
// content holds triangles.
Mesh LoadTiles3d(const std::filesystem::path& path, const MeshLoadOptions& options = {},
                 Tiles3dReport* report = nullptr);

}  // namespace nook
