// Reading CityJSON 1.0, 1.1 and 2.0 city models as proxies (issue #17; https://www.cityjson.org/specs/).
//
// What is read: `vertices` (integers with `transform` scale and translate, or plain numbers
// without it), and of every city object the surface geometries MultiSurface, CompositeSurface,
// Solid (every shell), MultiSolid and CompositeSolid of one LoD. Polygons (first ring outer, the
// others holes) are triangulated in the plane of their Newell normal (core/polygon_triangulation.h).
// Points, lines and GeometryInstance (templates) are skipped and counted; appearances ignored.
//
// Frame: CityJSON vertices are CRS coordinates (Z up, the CRS's units: metres). The proxy frame
// is CRS minus `offset_m`, subtracted in double before the vertices become floats relative to
// Mesh::origin_m, so a model at LV95 coordinates (2.6e6 m) keeps its millimetres.
//
// Groups and materials, so `evaluation.target` can select by either: a triangle's group is its
// semantic surface type (`semantics.surfaces[i].type`: RoofSurface, WallSurface, GroundSurface,
// ...; "unclassified" where the polygon has none); its material is the same type, or where there
// is none the city object's type (Building, Road, ...), as CityJSON-to-OBJ converters name
// `usemtl`, with their customary colours.
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <string>

#include "core/mesh.h"
#include "core/mesh_io.h"

namespace nook {

// The parts of a CityJSON file that place it in the world, read without its geometry.
struct CityJsonHeader {
  std::string version;           // "1.1"
  std::string reference_system;  // metadata.referenceSystem as written; "" when absent
  std::string crs;               // "EPSG:2056" when reference_system names an EPSG code, else ""
  int vertices = 0;
  // The proxy frame's origin in the CRS chosen when the mission gives no proxy.offset_m: the
  // vertices' minimum x and y rounded down to whole metres, z = 0 (heights stay the CRS's own).
  Eigen::Vector3d default_offset_m = Eigen::Vector3d::Zero();
};

// Parses the file and checks it is CityJSON of a version read here; throws nook::InputError
// naming the file and the JSON path ("vertices[12]: ...").
CityJsonHeader ReadCityJsonHeader(const std::filesystem::path& path);

// "EPSG:7415" for an OGC CRS name of an EPSG code ("https://www.opengis.net/def/crs/EPSG/0/7415",
// "urn:ogc:def:crs:EPSG::7415", "EPSG:7415"); "" for anything else.
std::string CrsFromReferenceSystem(const std::string& reference_system);

// Whether `lod` is a LoD name as proxy.lod takes it: "0" to "3", optionally with one refinement
// digit ("2.2").
bool IsLodName(const std::string& lod);

// Whether proxy.format "auto" reads `path` as CityJSON: a name ending in .city.json, or in .json
// with a top-level "type": "CityJSON" (read without building the document). Throws
// nook::InputError when the file is not a regular file.
bool IsCityJsonFile(const std::filesystem::path& path);

// What LoadCityJson read (nook info prints it; LoadMesh logs BriefReport()).
struct CityJsonReport {
  std::string version;
  std::string crs;               // from metadata.referenceSystem, "" when none
  std::string reference_system;  // as written
  Eigen::Vector3d offset_m = Eigen::Vector3d::Zero();  // subtracted from the CRS coordinates
  std::string lod_requested;     // options.lod; "" = the highest of each city object
  int city_objects = 0;          // in the file
  int objects_read = 0;          // with surfaces of the chosen LoD
  int objects_without_geometry = 0;     // none at all (a Building whose parts hold it)
  int objects_without_lod = 0;          // surfaces, but none of lod_requested: skipped
  std::map<std::string, int> objects_per_lod;  // LoD read -> city objects
  int geometries_skipped = 0;    // MultiPoint, MultiLineString, GeometryInstance
  int polygons = 0;              // read (triangulated or skipped)
  int degenerate_polygons = 0;   // no area (fewer than 3 distinct corners, collinear): skipped
  int holes_dropped = 0;         // inner rings of no area or outside their outer ring
  int forced_clips = 0;          // self-intersecting rings: corners clipped that were no ear
  int triangles = 0;
  struct Surface {
    int triangles = 0;
    double area_m2 = 0.0;
  };
  std::map<std::string, Surface> per_group;  // by Mesh group (semantic type)
  // "CityJSON 1.1, EPSG:2056: 161 of 210 city objects at LoD 2 (49 without geometry), 2038
  // polygons -> 4338 triangles"
  std::string BriefReport() const;
};

// Loads a CityJSON file as a proxy mesh. options.lod picks the LoD ("" = the highest of each city
// object); options.offset_m is subtracted from the CRS coordinates (absent: the header's
// default_offset_m); options.up must be 'z' and options.unit_scale 1 (CityJSON is Z up in its
// CRS's units); faces are turned outwards as LoadMesh does. Throws nook::InputError naming the
// file and the JSON path of the offending element, e.g.
//   "b.city.json: CityObjects[\"id\"].geometry[0].boundaries[3][0][2]: vertex index 99 out of range (812 vertices)",
// and when no city object has surfaces of the LoD asked for.
Mesh LoadCityJson(const std::filesystem::path& path, const MeshLoadOptions& options = {},
                  CityJsonReport* report = nullptr);

}  // namespace nook
