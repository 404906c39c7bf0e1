// Reading OSGB tile sets (DJI Terra, Bentley ContextCapture / iTwin Capture, Agisoft and other
// photogrammetry exports) as proxies (issue #17), with OpenSceneGraph's osgb reader.
//
// What is read. A tile set is a folder holding metadata.xml
//   <ModelMetadata version="1"><SRS>EPSG:32650</SRS><SRSOrigin>x,y,z</SRSOrigin>...</ModelMetadata>
// and Data/<tile>/<tile>.osgb for every tile folder of Data/ (taken in name order; a folder without
// that file is skipped and counted). Each tile file is a PagedLOD tree: a PagedLOD holds a coarse
// level inline and names the .osgb files of finer levels (resolved against the folder of the file
// naming them; the PagedLOD's DatabasePath, a path on the producer's machine, is ignored). Of each
// tree the finest level is read (what a viewer shows from closest up), or, with
// options.lod_error_m, the first level from the coarsest whose error estimate (below) is at most
// that: finer files are then not opened. plain osg::LOD nodes are walked the same way.
// Of the levels read: every osg::Geometry's triangles (all primitive sets and modes: TRIANGLES,
// TRIANGLE_STRIP, TRIANGLE_FAN, QUADS, QUAD_STRIP, POLYGON, DrawArrays, DrawArrayLengths,
// DrawElements*; triangles repeating a corner are dropped, points and lines skipped and counted),
// through the MatrixTransforms / PositionAttitudeTransforms above it (Switch: enabled children),
// with texture coordinates (unit 0) and the image of the Texture2D (unit 0) of its nearest
// StateSet. Normals and colours are not read.
//
// LOD error estimate. Terra and ContextCapture write PIXEL_SIZE_ON_SCREEN ranges: a level shown
// for pixel sizes [min, max] of the node's bounding sphere (the PagedLOD's user radius r, else its
// bound) is replaced by the next finer one once the sphere's diameter spans max pixels, so one
// screen pixel then covers 2 r / max metres of the model: that is the level's error. With
// DISTANCE_FROM_EYE_POINT ranges [min, max] m the level is replaced nearer than min, and its error
// is taken as the footprint of a 1 mrad pixel there (min x 1e-3 m; a 60 degree view on ~1000 px).
// The finest level of a node has error 0 (nothing replaces it).
//
// Textures are embedded in OSGB: each distinct image (by content) is written once as PNG, named
// by its content hash, into the cache folder OsgbTextureFolder(path); a file already there is
// reused. Material "osgb_<hash>" points at it (diffuse_texture, found); uvs are the file's
// (OpenGL convention: the PNG is written with the image's row 0 at the bottom). Compressed (DXT)
// and non-8-bit images are skipped (their geometry loads untextured) and counted.
//
// Frames. Vertices are local to <SRSOrigin> in <SRS>: a point is SRSOrigin + (the accumulated
// transforms applied to the vertex), in double.
//  - SRS "EPSG:<code>" or WKT (anything PROJ reads): the proxy CRS is options.crs, else the SRS.
//    When they are the same (or options.crs is empty), the proxy frame is that CRS less offset_m,
//    subtracted in double before the vertices become floats. When options.crs differs, each point
//    goes through WGS84 with PROJ (core/georeference.h: the SRS's Georeference at SRSOrigin
//    ToWgs84, then options.crs's HorizontalFromWgs84); z is converted through the ellipsoid
//    (FromWgs84) when both CRSs give absolute heights, else kept as the SRS's z.
//  - SRS "ENU:<lat>,<lon>" (degrees, WGS84): east/north/up metres on the tangent plane at that
//    latitude and longitude on the ellipsoid (height 0). Points go ENU -> ECEF (closed form) ->
//    options.crs, else the WGS84 UTM zone of lat, lon (UtmCrs), with Georeference::FromEcef: a 2D
//    CRS's z is then the WGS84 ellipsoidal height less offset_m.z.
//  - A lone .osgb file (no metadata.xml): its coordinates are taken as options.crs's (no
//    conversion; "" = its own coordinates), less options.offset_m (default 0).
// offset_m: options.offset_m, else SRSOrigin (converted to the proxy CRS where it differs) with x
// and y rounded to whole metres and z = 0.
//
// Groups: one per tile, named by its folder ("Tile_+000_+001"); a lone .osgb: its file stem.
//
// Errors (nook::InputError, naming the file): metadata.xml without <ModelMetadata>, a missing or
// bad <SRS> or <SRSOrigin> (named); a .osgb that is not a regular file of at most kMaxMeshBytes,
// whose header is not that of OSG's binary format (magic numbers 0x6C910EA1 0x1AFB4545, scene
// type 1, a version, attributes of known bits, compressor "0" or "zlib" with a gzip stream), that
// OpenSceneGraph cannot read or reads past its end (truncated); a PagedLOD child that is missing
// (naming the parent file and the child's name) or lies outside the tile set's folder (unless
// options.allow_outside_files); a cycle of PagedLOD files, levels nested more than kMaxOsgbLevels
// deep or more than kMaxOsgbFiles files opened (core/limits.h); an index beyond its geometry's
// vertices; a non-finite vertex (naming the file, the tile and the vertex index); no triangles.
// What is not guarded: OSG allocates what the sizes inside a corrupt file ask for (up to 2^31
// elements an array) before it finds the file too short; such a failed allocation becomes an
// InputError, but it may take that memory first.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>

#include "core/mesh.h"
#include "core/mesh_io.h"

namespace nook {

// What <SRS> names.
enum class OsgbSrsKind {
  kEpsg,  // "EPSG:<code>" (a compound "EPSG:<code>+<code>" too)
  kEnu,   // "ENU:<lat>,<lon>": a local tangent plane
  kWkt,   // anything else: WKT or a PROJ string, handed to PROJ as it is
};

// The parts of metadata.xml that place a tile set.
struct OsgbMetadata {
  std::string srs;  // <SRS>, trimmed, XML entities and CDATA decoded
  OsgbSrsKind kind = OsgbSrsKind::kEpsg;
  double enu_latitude_deg = 0, enu_longitude_deg = 0;  // kEnu only
  Eigen::Vector3d srs_origin = Eigen::Vector3d::Zero();  // <SRSOrigin> "x,y,z" in the SRS
};

// Whether proxy.format "auto" reads `path` as OSGB: a .osgb file, or an .xml file whose first
// 64 KiB hold a <ModelMetadata> element. Throws nook::InputError when an .xml or .osgb path is
// not a regular file.
bool IsOsgbTileSet(const std::filesystem::path& path);

// Reads metadata.xml (at most 1 MiB). Throws nook::InputError "<file>: <SRS>: ..." or
// "<file>: <SRSOrigin>: ..." when the element is missing, empty, or not what is described above
// (SRSOrigin: three finite numbers separated by commas, within +-1e8; ENU: latitude in [-90, 90],
// longitude in [-180, 180]), and "<file>: no <ModelMetadata> element" for another XML file.
OsgbMetadata ReadOsgbMetadata(const std::filesystem::path& metadata_xml);

// Where LoadOsgb writes the textures of the tile set (or lone .osgb) at `path`:
// temp_directory_path()/"nook-osgb-<16 hex digits: FNV-1a of the absolute, normal path>".
std::filesystem::path OsgbTextureFolder(const std::filesystem::path& path);

// What LoadOsgb read (nook info prints it; LoadMesh logs BriefReport()).
struct OsgbReport {
  std::string srs;                    // <SRS>; "" for a lone .osgb
  std::string crs;                    // the CRS converted to ("" : the file's own coordinates)
  bool crs_from_location = false;     // ENU: the UTM zone of its origin, not given
  bool converted = false;             // PROJ converted the points (the CRS differs from the SRS)
  Eigen::Vector3d srs_origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // subtracted from the CRS coordinates
  std::optional<double> lod_error_m;  // options.lod_error_m
  int tiles = 0;                      // tile folders read
  int folders_skipped = 0;            // Data/ folders without <name>/<name>.osgb
  int files_read = 0;                 // .osgb files opened, the tiles' top files included
  int levels = 0;                     // the deepest file level read (1: the tiles' top files only)
  int lods_stopped = 0;               // LOD nodes where lod_error_m chose a coarser level than the finest
  int geometries = 0;
  int skipped_primitives = 0;         // point and line primitive sets
  int textures = 0;                   // distinct images used
  int textures_written = 0;           // of them, written now (the others were in the folder already)
  int textures_skipped = 0;           // images that are compressed, not 8-bit, or without data
  std::string texture_folder;
  int triangles = 0;
  // "OSGB EPSG:7415 (origin 92526 436628 0): 2 tiles, 4 files, 2 levels, 3 textures (3 written to
  // /tmp/nook-osgb-...) -> 130 triangles"
  std::string BriefReport() const;
};

// Where a tile set puts its frame when the mission says nothing: the proxy CRS (`crs`, else the
// SRS, or the UTM zone of an ENU origin) and LoadOsgb's default offset_m in it; for a lone .osgb,
// `crs` and zero. Throws what LoadOsgb throws for metadata.xml and the CRS.
struct OsgbFrame {
  std::string crs;
  Eigen::Vector3d default_offset_m = Eigen::Vector3d::Zero();
};
OsgbFrame ReadOsgbFrame(const std::filesystem::path& path, const std::string& crs = "");

// Loads an OSGB tile set (path = its metadata.xml) or a lone .osgb as a proxy mesh, as described
// at the top. options.crs is the proxy CRS ("" = the SRS, or UTM for ENU), options.offset_m the
// frame's origin in it, options.lod_error_m where to stop descending (>= 0); options.up must be
// 'z', options.unit_scale 1 and options.lod empty; faces are turned outwards unless
// options.orient_outward is false.
Mesh LoadOsgb(const std::filesystem::path& path, const MeshLoadOptions& options = {}, OsgbReport* report = nullptr);

}  // namespace nook
