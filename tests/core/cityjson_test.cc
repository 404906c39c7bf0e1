#include "core/cityjson.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "core/ray_caster.h"
#include "tests/load_error.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

fs::path Write(const fs::path& path, const json& document) {
  std::ofstream(path) << document.dump();
  return path;
}

// A 1 m cube as one Solid in LV95, vertices in millimetres (transform), each face counter-
// clockwise from outside: ground, roof and four walls, with semantics.
json CubeCityJson() {
  json vertices = json::array();
  for (int z : {0, 1000}) {
    for (auto [x, y] : {std::pair{0, 0}, {1000, 0}, {1000, 1000}, {0, 1000}}) vertices.push_back({x, y, z});
  }
  const json shell = {{{0, 3, 2, 1}}, {{4, 5, 6, 7}},                                   // ground, roof
                      {{0, 1, 5, 4}}, {{1, 2, 6, 5}}, {{2, 3, 7, 6}}, {{3, 0, 4, 7}}};  // walls
  return {{"type", "CityJSON"},
          {"version", "2.0"},
          {"transform", {{"scale", {0.001, 0.001, 0.001}}, {"translate", {2683000.5, 1247000.25, 400.0}}}},
          {"metadata", {{"referenceSystem", "https://www.opengis.net/def/crs/EPSG/0/2056"}}},
          {"vertices", vertices},
          {"CityObjects",
           {{"cube",
             {{"type", "Building"},
              {"geometry",
               {{{"type", "Solid"},
                 {"lod", "2.2"},
                 {"boundaries", {shell}},
                 {"semantics",
                  {{"surfaces", {{{"type", "GroundSurface"}}, {{"type", "RoofSurface"}}, {{"type", "WallSurface"}}}},
                   {"values", {{0, 1, 2, 2, 2, 2}}}}}}}}}}}}};
}

double GroupArea(const Mesh& mesh, const std::string& group) {
  double area = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (mesh.groups[mesh.triangle_group[t]] == group) area += mesh.TriangleArea(t);
  }
  return area;
}

double TotalArea(const Mesh& mesh) { return ComputeMeshStatistics(mesh).area_m2; }

std::string LoadError(const fs::path& path, const MeshLoadOptions& options = {}) {
  return testing::LoadErrorOf([&] { LoadMesh(path, options); });
}

TEST(CityJsonTest, UnitCubeSolidWithTransform) {
  const fs::path dir = testing::MakeTempDir("cityjson_cube");
  const fs::path file = Write(dir / "cube.city.json", CubeCityJson());
  CityJsonReport report;
  const Mesh mesh = LoadCityJson(file, {}, &report);
  EXPECT_EQ(mesh.NumTriangles(), 12);
  EXPECT_NEAR(TotalArea(mesh), 6.0, 1e-6);
  EXPECT_NEAR(GroupArea(mesh, "RoofSurface"), 1.0, 1e-6);
  EXPECT_NEAR(GroupArea(mesh, "GroundSurface"), 1.0, 1e-6);
  EXPECT_NEAR(GroupArea(mesh, "WallSurface"), 4.0, 1e-6);
  EXPECT_EQ(mesh.groups.size(), 3u);  // no "unclassified": every face has a semantic surface
  // Materials follow the semantic types (the OBJ conversions' usemtl).
  EXPECT_EQ(mesh.materials[mesh.triangle_material[0]].name, mesh.groups[mesh.triangle_group[0]]);
  // Roof and walls face outwards as written.
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const std::string& group = mesh.groups[mesh.triangle_group[t]];
    if (group == "RoofSurface") {
      EXPECT_NEAR(mesh.FaceNormal(t).z(), 1.0, 1e-6);
    } else if (group == "GroundSurface") {
      EXPECT_NEAR(mesh.FaceNormal(t).z(), -1.0, 1e-6);
    }
  }
  // The frame: CRS minus the default offset, the vertices' minimum rounded down, z = 0.
  EXPECT_EQ(report.offset_m, Eigen::Vector3d(2683000, 1247000, 0));
  Eigen::Vector3d lo, hi;
  MeshBounds(mesh, &lo, &hi);
  EXPECT_NEAR((lo - Eigen::Vector3d(0.5, 0.25, 400)).norm(), 0, 1e-6);
  EXPECT_NEAR((hi - Eigen::Vector3d(1.5, 1.25, 401)).norm(), 0, 1e-6);
  EXPECT_EQ(report.crs, "EPSG:2056");
  EXPECT_EQ(report.objects_read, 1);
  EXPECT_EQ(report.objects_per_lod.at("2.2"), 1);
  EXPECT_EQ(report.per_group.at("WallSurface").triangles, 8);
  // An explicit offset moves the frame; the mesh is the same shape.
  MeshLoadOptions options;
  options.offset_m = Eigen::Vector3d(2683000.5, 1247000.25, 400);
  const Mesh shifted = LoadMesh(file, options);
  MeshBounds(shifted, &lo, &hi);
  EXPECT_NEAR(lo.norm(), 0, 1e-6);
  EXPECT_NEAR((hi - Eigen::Vector3d(1, 1, 1)).norm(), 0, 1e-6);
}

TEST(CityJsonTest, CityJson10PlainVerticesNumericLodAndUnclassified) {
  // CityJSON 1.0: no transform, numeric LoD, urn CRS name, no semantics; a .json name whose
  // top-level type says CityJSON.
  const fs::path dir = testing::MakeTempDir("cityjson_10");
  json document = {{"type", "CityJSON"},
                   {"version", "1.0"},
                   {"metadata", {{"referenceSystem", "urn:ogc:def:crs:EPSG::7415"}}},
                   {"CityObjects",
                    {{"road", {{"type", "Road"}, {"geometry", {{{"type", "MultiSurface"}, {"lod", 1}, {"boundaries", {{{0, 1, 2, 3}}}}}}}}}}},
                   {"vertices", {{85000.5, 447000.5, 0.25}, {85010.5, 447000.5, 0.25}, {85010.5, 447004.5, 0.25}, {85000.5, 447004.5, 0.25}}}};
  const fs::path file = Write(dir / "model.json", document);
  EXPECT_TRUE(IsCityJsonFile(file));
  CityJsonReport report;
  const Mesh mesh = LoadCityJson(file, {}, &report);
  EXPECT_NEAR(TotalArea(mesh), 40.0, 1e-6);
  ASSERT_EQ(mesh.groups.size(), 1u);
  EXPECT_EQ(mesh.groups[0], "unclassified");
  EXPECT_EQ(mesh.materials[0].name, "Road");  // the city object's type
  EXPECT_EQ(report.crs, "EPSG:7415");
  EXPECT_EQ(report.objects_per_lod.at("1"), 1);
  // A .json that is not CityJSON goes to assimp under "auto".
  std::ofstream(dir / "other.json") << R"({"CityObjects": {}, "type": "FeatureCollection"})";
  EXPECT_FALSE(IsCityJsonFile(dir / "other.json"));
  EXPECT_FALSE(IsCityJsonFile(dir / "model.obj"));
}

TEST(CityJsonTest, PolygonWithAHole) {
  // A 10 x 10 m flat roof with a 2 x 3 m courtyard: 94 m2.
  const fs::path dir = testing::MakeTempDir("cityjson_hole");
  json document = {{"type", "CityJSON"},
                   {"version", "1.1"},
                   {"transform", {{"scale", {0.01, 0.01, 0.01}}, {"translate", {600000, 200000, 0}}}},
                   {"vertices",
                    {{0, 0, 1000}, {1000, 0, 1000}, {1000, 1000, 1000}, {0, 1000, 1000},  // outer
                     {400, 400, 1000}, {400, 700, 1000}, {600, 700, 1000}, {600, 400, 1000}}},  // hole
                   {"CityObjects",
                    {{"b",
                      {{"type", "Building"},
                       {"geometry",
                        {{{"type", "MultiSurface"},
                          {"lod", "2"},
                          {"boundaries", {{{0, 1, 2, 3}, {4, 5, 6, 7}}}},
                          {"semantics", {{"surfaces", {{{"type", "RoofSurface"}}}}, {"values", {0}}}}}}}}}}}};
  const Mesh mesh = LoadMesh(Write(dir / "roof.city.json", document));
  EXPECT_NEAR(TotalArea(mesh), 94.0, 1e-4);
  EXPECT_EQ(mesh.NumTriangles(), 8);  // 8 corners, one hole: 8 - 2 + 2
  for (int t = 0; t < mesh.NumTriangles(); ++t) EXPECT_NEAR(mesh.FaceNormal(t).z(), 1.0, 1e-6);
  // No triangle covers the courtyard.
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const Eigen::Vector3d c = mesh.TriangleCentroid(t);
    EXPECT_FALSE(c.x() > 4 && c.x() < 6 && c.y() > 4 && c.y() < 7) << c.transpose();
  }
}

// One object with an LoD 1 box footprint (1 x 1) and an LoD 2.2 one (2 x 2), one with LoD 1 only.
json TwoLodDocument() {
  json document = {{"type", "CityJSON"}, {"version", "2.0"}, {"transform", {{"scale", {1, 1, 1}}, {"translate", {0, 0, 0}}}}};
  document["vertices"] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0, 0}, {2, 2, 0}, {0, 2, 0}, {5, 5, 0}, {6, 5, 0}, {6, 6, 0}};
  auto surface = [](const std::string& lod, json polygon) {
    return json{{"type", "MultiSurface"}, {"lod", lod}, {"boundaries", {polygon}}};
  };
  document["CityObjects"] = {
      {"a", {{"type", "Building"}, {"geometry", {surface("1", {{0, 1, 2, 3}}), surface("2.2", {{0, 4, 5, 6}})}}}},
      {"b", {{"type", "Building"}, {"geometry", {surface("1", {{7, 8, 9}})}}}},
      {"parent", {{"type", "Building"}, {"children", {"a"}}}}};
  return document;
}

TEST(CityJsonTest, LodSelection) {
  const fs::path dir = testing::MakeTempDir("cityjson_lod");
  const fs::path file = Write(dir / "lods.city.json", TwoLodDocument());
  CityJsonReport report;
  // Default: the highest LoD of each object (a at 2.2, b at 1).
  EXPECT_NEAR(TotalArea(LoadCityJson(file, {}, &report)), 4.0 + 0.5, 1e-6);
  EXPECT_EQ(report.objects_read, 2);
  EXPECT_EQ(report.objects_without_geometry, 1);
  EXPECT_EQ(report.objects_per_lod.at("2.2"), 1);
  EXPECT_EQ(report.objects_per_lod.at("1"), 1);
  MeshLoadOptions options;
  options.lod = "1";
  EXPECT_NEAR(TotalArea(LoadCityJson(file, options, &report)), 1.0 + 0.5, 1e-6);
  options.lod = "2.2";
  EXPECT_NEAR(TotalArea(LoadCityJson(file, options, &report)), 4.0, 1e-6);
  EXPECT_EQ(report.objects_without_lod, 1);  // b has no LoD 2.2: skipped, counted
  EXPECT_NE(report.BriefReport().find("1 without LoD 2.2 skipped"), std::string::npos) << report.BriefReport();
  options.lod = "3";
  EXPECT_NE(LoadError(file, options).find("no city object has surfaces of LoD 3"), std::string::npos);
  options.lod = "LoD2";
  EXPECT_NE(LoadError(file, options).find("must be a LoD such as"), std::string::npos);
}

TEST(CityJsonTest, SolidsNestSemanticsPerShellAndSolid) {
  // The cube as a CompositeSolid of one solid: boundaries and values one level deeper.
  json document = CubeCityJson();
  json& geometry = document["CityObjects"]["cube"]["geometry"][0];
  geometry["type"] = "CompositeSolid";
  geometry["boundaries"] = json::array({geometry["boundaries"]});
  geometry["semantics"]["values"] = json::array({geometry["semantics"]["values"]});
  geometry["semantics"]["values"][0][0][0] = nullptr;  // the ground unclassified
  const fs::path dir = testing::MakeTempDir("cityjson_solids");
  const Mesh mesh = LoadMesh(Write(dir / "composite.city.json", document));
  EXPECT_EQ(mesh.NumTriangles(), 12);
  EXPECT_NEAR(GroupArea(mesh, "unclassified"), 1.0, 1e-6);
  EXPECT_NEAR(GroupArea(mesh, "RoofSurface"), 1.0, 1e-6);
}

TEST(CityJsonTest, DegeneratePolygonsAreSkippedAndCounted) {
  json document = CubeCityJson();
  json& shell = document["CityObjects"]["cube"]["geometry"][0]["boundaries"][0];
  shell.push_back({{0, 1, 1}});        // two distinct corners
  shell.push_back({{0, 1, 0, 1}});     // a line
  document["CityObjects"]["cube"]["geometry"][0]["semantics"]["values"][0].push_back(nullptr);
  document["CityObjects"]["cube"]["geometry"][0]["semantics"]["values"][0].push_back(nullptr);
  const fs::path dir = testing::MakeTempDir("cityjson_degenerate");
  CityJsonReport report;
  const Mesh mesh = LoadCityJson(Write(dir / "d.city.json", document), {}, &report);
  EXPECT_EQ(mesh.NumTriangles(), 12);
  EXPECT_EQ(report.polygons, 8);
  EXPECT_EQ(report.degenerate_polygons, 2);
  EXPECT_NE(report.BriefReport().find("2 degenerate polygons skipped"), std::string::npos);
}

TEST(CityJsonTest, BadInputNamesTheJsonPath) {
  const fs::path dir = testing::MakeTempDir("cityjson_bad");
  auto error_of = [&](const json& document) { return LoadError(Write(dir / "bad.city.json", document)); };
  const std::string file = (dir / "bad.city.json").string();
  json bad_index = CubeCityJson();
  bad_index["CityObjects"]["cube"]["geometry"][0]["boundaries"][0][3][0][2] = 99;
  EXPECT_EQ(error_of(bad_index),
            file + ": CityObjects[\"cube\"].geometry[0].boundaries[0][3][0][2]: vertex index 99 out of range (8 vertices)");
  json negative = CubeCityJson();
  negative["CityObjects"]["cube"]["geometry"][0]["boundaries"][0][1][0][0] = -1;
  EXPECT_EQ(error_of(negative),
            file + ": CityObjects[\"cube\"].geometry[0].boundaries[0][1][0][0] = -1: must be a vertex index (an integer >= 0)");
  json bad_semantic = CubeCityJson();
  bad_semantic["CityObjects"]["cube"]["geometry"][0]["semantics"]["values"][0][2] = 7;
  EXPECT_EQ(error_of(bad_semantic), file + ": CityObjects[\"cube\"].geometry[0].semantics.values[0][2] = 7: must be null "
                                           "or an index into semantics.surfaces (3 surfaces)");
  json short_values = CubeCityJson();
  short_values["CityObjects"]["cube"]["geometry"][0]["semantics"]["values"][0].erase(5);
  EXPECT_NE(error_of(short_values).find("semantics.values[0] = [0,1,2,2,2]: must be an array of 6 entries"), std::string::npos);
  json not_nested = CubeCityJson();
  not_nested["CityObjects"]["cube"]["geometry"][0]["type"] = "MultiSurface";  // a Solid's boundaries read one level short
  not_nested["CityObjects"]["cube"]["geometry"][0].erase("semantics");
  EXPECT_NE(error_of(not_nested).find("boundaries[0][0][0] = [0,3,2,1]: must be a vertex index"), std::string::npos)
      << error_of(not_nested);
  json bad_vertex = CubeCityJson();
  bad_vertex["vertices"][5] = {1, 2};
  EXPECT_EQ(error_of(bad_vertex), file + ": vertices[5] = [1,2]: must be [x, y, z] (three numbers)");
  json far = CubeCityJson();
  far["vertices"][0] = {1e12, 0, 0};
  EXPECT_NE(error_of(far).find("vertices[0] = [1000000000000.0,0,0]: beyond +-1e8 m"), std::string::npos) << error_of(far);
  json type = CubeCityJson();
  type["CityObjects"]["cube"]["geometry"][0]["type"] = "Polyhedron";
  EXPECT_NE(error_of(type).find("geometry[0].type = \"Polyhedron\": not a CityJSON geometry type"), std::string::npos);
  json no_lod = CubeCityJson();
  no_lod["CityObjects"]["cube"]["geometry"][0].erase("lod");
  EXPECT_EQ(error_of(no_lod), file + ": CityObjects[\"cube\"].geometry[0].lod: missing (every surface geometry has a LoD)");
  json version = CubeCityJson();
  version["version"] = "3.0";
  EXPECT_NE(error_of(version).find("version = \"3.0\": CityJSON 1.0, 1.1 and 2.0 are read"), std::string::npos)
      << error_of(version);
  json not_cityjson = CubeCityJson();
  not_cityjson["type"] = "FeatureCollection";
  EXPECT_EQ(error_of(not_cityjson), file + ": type = \"FeatureCollection\": must be \"CityJSON\"");
  std::ofstream(dir / "bad.city.json") << "{\"type\": \"CityJSON\", ";
  EXPECT_NE(LoadError(dir / "bad.city.json").find("bad.city.json:1:"), std::string::npos);  // the JSON reader's position
  // CityJSON is Z up in CRS units: the assimp options do not apply.
  Write(dir / "cube.city.json", CubeCityJson());
  EXPECT_NE(LoadError(dir / "cube.city.json", {'y', 1.0}).find("Z up"), std::string::npos);
}

TEST(CityJsonTest, ReferenceSystemNames) {
  EXPECT_EQ(CrsFromReferenceSystem("https://www.opengis.net/def/crs/EPSG/0/7415"), "EPSG:7415");
  EXPECT_EQ(CrsFromReferenceSystem("http://www.opengis.net/def/crs/EPSG/0/2056"), "EPSG:2056");
  EXPECT_EQ(CrsFromReferenceSystem("urn:ogc:def:crs:EPSG::28992"), "EPSG:28992");
  EXPECT_EQ(CrsFromReferenceSystem("urn:ogc:def:crs:EPSG:7.1:2056"), "EPSG:2056");
  EXPECT_EQ(CrsFromReferenceSystem("EPSG:32632"), "EPSG:32632");
  EXPECT_EQ(CrsFromReferenceSystem("https://www.opengis.net/def/crs-compound?1=https://www.opengis.net/def/crs/EPSG/0/28992"
                                   "&2=https://www.opengis.net/def/crs/EPSG/0/5709"),
            "EPSG:28992+5709");
  EXPECT_EQ(CrsFromReferenceSystem("https://www.opengis.net/def/crs/OGC/1.3/CRS84"), "");
  EXPECT_EQ(CrsFromReferenceSystem(""), "");
  EXPECT_TRUE(IsLodName("2"));
  EXPECT_TRUE(IsLodName("2.2"));
  EXPECT_FALSE(IsLodName("2.22"));
  EXPECT_FALSE(IsLodName("LoD2"));
  EXPECT_FALSE(IsLodName(""));
}

// A mission on `proxy` (merged into the proxy section), written beside the model.
json MissionOn(const json& proxy) {
  json mission = {{"proxy", proxy},
                  {"camera", {{"preset", "dji_p4rtk"}}},
                  {"requirements", {{"gsd_m", 0.01}}},
                  {"objects", json::array({{{"type", "auto"}}})}};
  return mission;
}

std::string MissionError(const fs::path& path) {
  return testing::LoadErrorOf([&] { LoadMission(path); });
}

TEST(CityJsonTest, MissionTakesTheGeoreferenceFromTheFile) {
  const fs::path dir = testing::MakeTempDir("cityjson_mission");
  Write(dir / "cube.city.json", CubeCityJson());
  const Mission mission = LoadMission(Write(dir / "m.json", MissionOn({{"path", "cube.city.json"}})));
  EXPECT_EQ(mission.proxy.format, MeshFormat::kCityJson);
  EXPECT_EQ(mission.proxy.crs, "EPSG:2056");
  EXPECT_EQ(mission.proxy.offset_m, Eigen::Vector3d(2683000, 1247000, 0));
  // Every stage loads it in that frame through LoadOptions.
  Eigen::Vector3d lo, hi;
  MeshBounds(LoadMesh(mission.proxy.path, mission.proxy.LoadOptions()), &lo, &hi);
  EXPECT_NEAR((lo + mission.proxy.offset_m - Eigen::Vector3d(2683000.5, 1247000.25, 400)).norm(), 0, 1e-6);

  // The mission's own values win where they agree with the file; a compound CRS adds heights.
  const Mission own = LoadMission(Write(dir / "own.json", MissionOn({{"path", "cube.city.json"}, {"offset_m", {2683000, 1247001, 400}},
                                                                   {"crs", "EPSG:2056+5728"}, {"lod", "2.2"}, {"format", "cityjson"}})));
  EXPECT_EQ(own.proxy.offset_m, Eigen::Vector3d(2683000, 1247001, 400));
  EXPECT_EQ(own.proxy.crs, "EPSG:2056+5728");
  EXPECT_EQ(own.proxy.lod, "2.2");

  const std::string m = (dir / "bad.json").string();
  Write(dir / "bad.json", MissionOn({{"path", "cube.city.json"}, {"crs", "EPSG:32632"}}));
  EXPECT_EQ(MissionError(dir / "bad.json"),
            m + ": proxy.crs = \"EPSG:32632\": the CityJSON file is in EPSG:2056 (metadata.referenceSystem "
                "\"https://www.opengis.net/def/crs/EPSG/0/2056\"); leave proxy.crs out or give EPSG:2056");
  Write(dir / "bad.json", MissionOn({{"path", "cube.city.json"}, {"format", "gml"}}));
  EXPECT_EQ(MissionError(dir / "bad.json"), m + ": proxy.format = \"gml\": must be \"auto\", \"assimp\", \"cityjson\", \"3dtiles\", \"osgb\", \"dem\" or \"points\"");
  Write(dir / "bad.json", MissionOn({{"path", "cube.city.json"}, {"lod", "high"}}));
  EXPECT_NE(MissionError(dir / "bad.json").find(m + ": proxy.lod = \"high\": must be a LoD such as"), std::string::npos)
      << MissionError(dir / "bad.json");
  Write(dir / "bad.json", MissionOn({{"path", "cube.city.json"}, {"up", "y"}}));
  EXPECT_NE(MissionError(dir / "bad.json").find(m + ": proxy.up: does not apply to a CityJSON proxy"), std::string::npos)
      << MissionError(dir / "bad.json");
  std::ofstream(dir / "box.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  Write(dir / "bad.json", MissionOn({{"path", "box.obj"}, {"lod", "2"}}));
  EXPECT_NE(MissionError(dir / "bad.json").find(m + ": proxy.lod: applies to CityJSON proxies; box.obj is read by assimp"),
            std::string::npos)
      << MissionError(dir / "bad.json");
  // A broken CityJSON is named through proxy.path at mission time.
  json broken = CubeCityJson();
  broken["vertices"][1] = "x";
  Write(dir / "broken.city.json", broken);
  Write(dir / "bad.json", MissionOn({{"path", "broken.city.json"}}));
  EXPECT_NE(MissionError(dir / "bad.json").find("proxy.path: " + (dir / "broken.city.json").string() + ": vertices[1] = \"x\""),
            std::string::npos)
      << MissionError(dir / "bad.json");
}

// The real models (../shared/data, NOTICE.md there) against two references: the area of their
// polygons computed here from the JSON (Newell's vector area, holes subtracted; no triangulation),
// and their OBJ conversions loaded with LoadMesh + offset.json. The conversions are lossy: where a
// ring is not closed they drop its last corner as if it repeated the first (706 of Zurich's 2039
// polygons lose a triangle, 1075 of Delft's 5563 building triangles are gone), so their area is
// 9 % and 3 % short. What must agree with them: the bounds in the CRS, and every triangle of
// theirs lies on our surface.
struct Measured {
  double area_m2 = 0;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -Eigen::Vector3d::Constant(INFINITY);
};

// Area and CRS bounds of the triangles of `mesh` (in the frame `offset_m`) whose material is
// `material`, or all when it is empty.
Measured Measure(const Mesh& mesh, const Eigen::Vector3d& offset_m, const std::string& material = "",
                 const std::string& group = "") {
  Measured result;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (!material.empty() && mesh.materials[mesh.triangle_material[t]].name != material) continue;
    if (!group.empty() && mesh.groups[mesh.triangle_group[t]] != group) continue;
    result.area_m2 += mesh.TriangleArea(t);
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = mesh.Vertex(mesh.triangles[t][k]) + offset_m;
      result.lo = result.lo.cwiseMin(p);
      result.hi = result.hi.cwiseMax(p);
    }
  }
  return result;
}

// Sum of the polygon areas of the city objects of `object_type` (all when empty), by semantic
// surface type ("" for all), straight from the JSON.
std::map<std::string, double> PolygonAreas(const fs::path& path, const std::string& object_type = "") {
  const json document = json::parse(std::ifstream(path));
  std::vector<Eigen::Vector3d> vertices;
  const json& transform = document["transform"];
  for (const json& v : document["vertices"]) {
    vertices.emplace_back(v[0].get<double>() * transform["scale"][0].get<double>() + transform["translate"][0].get<double>(),
                          v[1].get<double>() * transform["scale"][1].get<double>() + transform["translate"][1].get<double>(),
                          v[2].get<double>() * transform["scale"][2].get<double>() + transform["translate"][2].get<double>());
  }
  auto vector_area = [&](const json& ring) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const Eigen::Vector3d o = vertices[ring[0].get<size_t>()];
    for (size_t i = 0; i < ring.size(); ++i) {
      sum += (vertices[ring[i].get<size_t>()] - o).cross(vertices[ring[(i + 1) % ring.size()].get<size_t>()] - o) / 2;
    }
    return sum;
  };
  std::map<std::string, double> areas;
  for (const auto& [id, object] : document["CityObjects"].items()) {
    if (!object_type.empty() && object["type"] != object_type) continue;
    for (const json& geometry : object.value("geometry", json::array())) {
      const bool solid = geometry["type"] == "Solid";  // the two data sets hold MultiSurface and Solid
      const json shells = solid ? geometry["boundaries"] : json::array({geometry["boundaries"]});
      for (size_t s = 0; s < shells.size(); ++s) {
        for (size_t p = 0; p < shells[s].size(); ++p) {
          const json& polygon = shells[s][p];
          const Eigen::Vector3d outer = vector_area(polygon[0]);
          double area = outer.norm();
          for (size_t h = 1; h < polygon.size(); ++h) area -= std::abs(vector_area(polygon[h]).dot(outer.normalized()));
          std::string type;
          if (geometry.contains("semantics")) {
            const json& value = solid ? geometry["semantics"]["values"][s][p] : geometry["semantics"]["values"][p];
            if (!value.is_null()) type = geometry["semantics"]["surfaces"][value.get<size_t>()]["type"];
          }
          areas[""] += area;
          if (!type.empty()) areas[type] += area;
        }
      }
    }
  }
  return areas;
}

Eigen::Vector3d OffsetOf(const fs::path& offset_json) {
  const json offset = json::parse(std::ifstream(offset_json));
  return Eigen::Vector3d(offset["offset_xyz"][0], offset["offset_xyz"][1], offset["offset_xyz"][2]);
}

// `city` (its triangles of `material`) against the conversion `obj`: the same bounds in the CRS
// within 5 mm (far inside 0.1 % of the diagonal; float vertices kilometres from the origin), and
// at least 99.9 % of the OBJ's area on the CityJSON surface (triangle centroids within 5 mm). The
// rest is the conversion's own defect: a concave ring less its last corner has triangles outside
// the polygon (14 small ones in Zurich, 17 m2). Returns the OBJ's area.
double ExpectConversionOnSurface(const Mesh& city, const Eigen::Vector3d& city_offset_m, const std::string& material,
                                 const Mesh& obj, const Eigen::Vector3d& obj_offset_m) {
  const Measured ours = Measure(city, city_offset_m, material), theirs = Measure(obj, obj_offset_m);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(ours.lo[k], theirs.lo[k], 0.005) << "axis " << k;
    EXPECT_NEAR(ours.hi[k], theirs.hi[k], 0.005) << "axis " << k;
  }
  const RayCaster caster(city);
  double off_surface_m2 = 0;
  for (int t = 0; t < obj.NumTriangles(); ++t) {
    const Eigen::Vector3d centroid = obj.TriangleCentroid(t) + obj_offset_m - city_offset_m;
    if (!caster.Nearest(centroid, 0.005).found) off_surface_m2 += obj.TriangleArea(t);
  }
  EXPECT_LE(off_surface_m2, 1e-3 * theirs.area_m2);
  EXPECT_LE(theirs.area_m2, ours.area_m2 * (1 + 1e-3));
  return theirs.area_m2;
}

TEST(CityJsonTest, ZurichLod2MatchesItsPolygonsAndObjConversion) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path dir = testing::SharedDataDir() / "zurich_lod2";
  const fs::path file = dir / "zurich_subset_lod2.city.json";
  CityJsonReport report;
  const Mesh city = LoadCityJson(file, {}, &report);
  const std::map<std::string, double> polygons = PolygonAreas(file);
  EXPECT_NEAR(Measure(city, report.offset_m).area_m2 / polygons.at(""), 1.0, 1e-4);
  for (const char* type : {"RoofSurface", "WallSurface", "GroundSurface"}) {
    EXPECT_GT(report.per_group.at(type).area_m2, 0) << type;
    EXPECT_NEAR(report.per_group.at(type).area_m2 / polygons.at(type), 1.0, 1e-4) << type;
    EXPECT_NEAR(Measure(city, report.offset_m, "", type).area_m2, report.per_group.at(type).area_m2, 1e-6);
  }
  EXPECT_EQ(report.per_group.count("unclassified"), 0u);
  EXPECT_EQ(report.crs, "EPSG:2056");
  EXPECT_EQ(report.version, "1.1");
  EXPECT_EQ(report.city_objects, 210);
  EXPECT_EQ(report.objects_read, 161);  // the BuildingParts; their Buildings hold no geometry
  EXPECT_EQ(report.objects_without_geometry, 49);
  EXPECT_EQ(report.objects_per_lod.at("2"), 161);
  EXPECT_EQ(report.degenerate_polygons, 0);
  EXPECT_EQ(report.forced_clips, 0);
  EXPECT_EQ(report.holes_dropped, 0);

  const Eigen::Vector3d obj_offset = OffsetOf(dir / "zurich_subset_lod2.offset.json");
  EXPECT_EQ(report.offset_m, obj_offset);  // the conversion's frame: missions written for it read the CityJSON as is
  const double obj_area = ExpectConversionOnSurface(city, report.offset_m, "", LoadMesh(dir / "zurich_subset_lod2.obj"),
                                                    obj_offset);
  std::printf("zurich: %s; %.1f m2 (polygons %.1f m2, OBJ conversion %.1f m2)\n", report.BriefReport().c_str(),
              Measure(city, report.offset_m).area_m2, polygons.at(""), obj_area);
}

TEST(CityJsonTest, DelftLod1MatchesItsPolygonsAndObjConversion) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path dir = testing::SharedDataDir() / "delft_3dfier";
  const fs::path file = dir / "delft.city.json";
  CityJsonReport report;
  const Mesh city = LoadCityJson(file, {}, &report);
  EXPECT_EQ(report.crs, "EPSG:7415");
  EXPECT_EQ(report.version, "2.0");
  EXPECT_EQ(report.objects_per_lod.at("1"), 570);
  // No semantics: one group; the materials are the city objects' types (Building, Road, ...).
  ASSERT_EQ(city.groups.size(), 1u);
  EXPECT_EQ(city.groups[0], "unclassified");
  const double buildings_m2 = Measure(city, report.offset_m, "Building").area_m2;
  EXPECT_NEAR(buildings_m2 / PolygonAreas(file, "Building").at(""), 1.0, 1e-4);
  // 2 of the terrain's 36271 polygons have no area; the buildings' all have.
  EXPECT_NEAR(Measure(city, report.offset_m).area_m2 / PolygonAreas(file).at(""), 1.0, 1e-4);
  const double obj_area = ExpectConversionOnSurface(city, report.offset_m, "Building", LoadMesh(dir / "delft_buildings_only.obj"),
                                                    OffsetOf(dir / "delft_buildings_only.offset.json"));
  std::printf("delft: %s; buildings %.1f m2 (OBJ conversion %.1f m2)\n", report.BriefReport().c_str(), buildings_m2, obj_area);
}

}  // namespace
}  // namespace nook
