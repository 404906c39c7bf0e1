#include "core/tiles3d.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.h"
#include "core/file_util.h"
#include "core/georeference.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "core/plan.h"
#include "core/tile_formats.h"
#include "tests/load_error.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kPi = 3.14159265358979323846;

std::string U32(uint32_t value) { return std::string(reinterpret_cast<const char*>(&value), 4); }

// A GLB of triangles: positions (float32 VEC3, glTF y up) in one BIN chunk, one node holding the
// mesh with `node` (translation, matrix, ...) merged in.
std::string Glb(const std::vector<Eigen::Vector3f>& positions, const json& node = json::object()) {
  std::string bin(reinterpret_cast<const char*>(positions.data()), positions.size() * sizeof(Eigen::Vector3f));
  Eigen::Vector3f lo = positions[0], hi = positions[0];
  for (const Eigen::Vector3f& p : positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  json mesh_node = {{"mesh", 0}};
  mesh_node.update(node);
  const json document = {
      {"asset", {{"version", "2.0"}}},
      {"buffers", {{{"byteLength", bin.size()}}}},
      {"bufferViews", {{{"buffer", 0}, {"byteLength", bin.size()}}}},
      {"accessors",
       {{{"bufferView", 0}, {"componentType", 5126}, {"count", positions.size()}, {"type", "VEC3"},
         {"min", {lo.x(), lo.y(), lo.z()}}, {"max", {hi.x(), hi.y(), hi.z()}}}}},
      {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}}}}}}},
      {"nodes", {mesh_node}},
      {"scenes", {{{"nodes", {0}}}}},
      {"scene", 0}};
  std::string text = document.dump();
  text.resize((text.size() + 3) / 4 * 4, ' ');
  bin.resize((bin.size() + 3) / 4 * 4, '\0');
  const std::string chunks = U32(uint32_t(text.size())) + "JSON" + text + U32(uint32_t(bin.size())) + std::string("BIN\0", 4) + bin;
  return "glTF" + U32(2) + U32(uint32_t(12 + chunks.size())) + chunks;
}

// A b3dm around `glb`: the 28-byte header, a feature table JSON (padded to 8 bytes), no batch table.
std::string B3dm(const std::string& glb, const json& feature_table = {{"BATCH_LENGTH", 0}}) {
  std::string table = feature_table.dump();
  table.resize((table.size() + 28 + 7) / 8 * 8 - 28, ' ');
  const uint32_t total = uint32_t(28 + table.size() + glb.size());
  return "b3dm" + U32(1) + U32(total) + U32(uint32_t(table.size())) + U32(0) + U32(0) + U32(0) + table + glb;
}

void WriteBytes(const fs::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }
void WriteJson(const fs::path& path, const json& document) { std::ofstream(path) << document.dump(1); }

json Column(const Eigen::Matrix4d& m) {
  json values = json::array();
  for (int i = 0; i < 16; ++i) values.push_back(m.data()[i]);  // Eigen is column major, as 3D Tiles
  return values;
}

// WGS84 geodetic -> ECEF and the east-north-up frame there (Cesium's eastNorthUpToFixedFrame),
// written out here so the tests do not lean on the reader's own conversions.
Eigen::Vector3d Ecef(double latitude_deg, double longitude_deg, double height_m) {
  const double a = 6378137.0, f = 1 / 298.257223563, e2 = f * (2 - f);
  const double phi = latitude_deg * kPi / 180, lambda = longitude_deg * kPi / 180;
  const double n = a / std::sqrt(1 - e2 * std::sin(phi) * std::sin(phi));
  return {(n + height_m) * std::cos(phi) * std::cos(lambda), (n + height_m) * std::cos(phi) * std::sin(lambda),
          (n * (1 - e2) + height_m) * std::sin(phi)};
}

Eigen::Matrix4d EnuFrame(double latitude_deg, double longitude_deg, double height_m) {
  const double phi = latitude_deg * kPi / 180, lambda = longitude_deg * kPi / 180;
  Eigen::Matrix4d frame = Eigen::Matrix4d::Identity();
  frame.block<3, 1>(0, 0) = Eigen::Vector3d(-std::sin(lambda), std::cos(lambda), 0);
  frame.block<3, 1>(0, 1) = Eigen::Vector3d(-std::sin(phi) * std::cos(lambda), -std::sin(phi) * std::sin(lambda), std::cos(phi));
  frame.block<3, 1>(0, 2) = Eigen::Vector3d(std::cos(phi) * std::cos(lambda), std::cos(phi) * std::sin(lambda), std::sin(phi));
  frame.block<3, 1>(0, 3) = Ecef(latitude_deg, longitude_deg, height_m);
  return frame;
}

// A tileset of one tile: `tile` merged into a root with a sphere bounding volume and geometricError 0.
json Tileset(const json& tile, const std::string& version = "1.0") {
  json root = {{"boundingVolume", {{"sphere", {0, 0, 0, 500}}}}, {"geometricError", 0}, {"refine", "ADD"}};
  root.update(tile);
  return {{"asset", {{"version", version}}}, {"geometricError", 0}, {"root", root}};
}

std::string LoadError(const fs::path& path, const MeshLoadOptions& options = {}) {
  return testing::LoadErrorOf([&] { LoadMesh(path, options); });
}

// The glTF triangle (glTF y up, before the node's translation [10, 0, 0]).
const std::vector<Eigen::Vector3f> kTriangle = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};

TEST(Tiles3dTest, B3dmWithRtcCenterAndTileTransformLandsWhereTheSpecSays) {
  // 45 N on zone 32's central meridian (9 E): no grid convergence and a scale of exactly k0 there,
  // so an east-north-up offset is UTM easting/northing times 0.9996 and height as it is.
  const fs::path dir = testing::MakeTempDir("tiles3d_rtc");
  WriteBytes(dir / "t.b3dm", B3dm(Glb(kTriangle, {{"translation", {10, 0, 0}}}),
                                  {{"BATCH_LENGTH", 0}, {"RTC_CENTER", {100, 200, 30}}}));
  const Eigen::Matrix4d enu = EnuFrame(45, 9, 100);
  WriteJson(dir / "tileset.json", Tileset({{"transform", Column(enu)}, {"content", {{"uri", "t.b3dm"}}}}));
  EXPECT_TRUE(Is3dTilesFile(dir / "tileset.json"));
  EXPECT_EQ(ResolveMeshFormat(dir / "tileset.json", MeshFormat::kAuto), MeshFormat::kTiles3d);

  const TilesetHeader header = ReadTilesetHeader(dir / "tileset.json");
  EXPECT_EQ(header.crs, "EPSG:32632");
  EXPECT_TRUE(header.crs_from_location);
  EXPECT_NEAR(header.centre_latitude_deg, 45, 1e-9);
  EXPECT_NEAR(header.centre_longitude_deg, 9, 1e-9);
  const double northing_at_45 = 4982950.4002;  // cs2cs EPSG:4979 EPSG:32632 of 45 N 9 E
  EXPECT_EQ(header.default_offset_m, Eigen::Vector3d(500000, std::round(northing_at_45), 0));

  Tiles3dReport report;
  const Mesh mesh = LoadTiles3d(dir / "tileset.json", {}, &report);
  ASSERT_EQ(mesh.NumTriangles(), 1);
  ASSERT_EQ(report.contents.size(), 1u);
  EXPECT_TRUE(report.contents[0].rtc_center);
  EXPECT_EQ(report.contents[0].path, "t.b3dm");
  EXPECT_EQ(report.contents_read.at("b3dm"), 1);
  EXPECT_EQ(mesh.groups[mesh.triangle_group[0]], "t.b3dm");
  // glTF (x, y, z) + node translation -> (x, -z, y) -> + RTC_CENTER: east, north, up in the ENU frame.
  // At 45 deg the ellipsoid's radii of curvature: prime vertical N, meridian M.
  const double k0 = 0.9996, n_m = 6388838.29, m_m = 6367381.82;
  const double y0 = northing_at_45 - header.default_offset_m.y();
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d g = kTriangle[mesh.triangles[0][i]].cast<double>() + Eigen::Vector3d(10, 0, 0);
    const Eigen::Vector3d enu_m = Eigen::Vector3d(g.x(), -g.z(), g.y()) + Eigen::Vector3d(100, 200, 30);
    // The tangent plane rises above the ellipsoid by d^2 / 2R (4 mm at 224 m); a point h above the
    // ellipsoid is d R / (R + h) from the centre along it (4 mm less at 200 m and 130 m up).
    const double rise_m = enu_m.x() * enu_m.x() / (2 * n_m) + enu_m.y() * enu_m.y() / (2 * m_m);
    const double h_m = 100 + enu_m.z() + rise_m;
    const Eigen::Vector3d expected(k0 * enu_m.x() * n_m / (n_m + h_m), y0 + k0 * enu_m.y() * m_m / (m_m + h_m), h_m);
    EXPECT_LT((mesh.Vertex(mesh.triangles[0][i]) - expected).norm(), 0.002)
        << mesh.Vertex(mesh.triangles[0][i]).transpose() << " vs " << expected.transpose();
  }
  // The triangle stands: glTF's up (+y) is the proxy frame's +z, so its normal is horizontal (but
  // for the 200 m / 6367 km the local vertical turns between the frame's origin and the triangle).
  EXPECT_NEAR(mesh.FaceNormal(0).z(), 0, 4e-5);

  // The same vertices through cs2cs (PROJ's command line), from the ECEF the test computes.
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d g = kTriangle[mesh.triangles[0][i]].cast<double>() + Eigen::Vector3d(10, 0, 0);
    const Eigen::Vector3d ecef = (enu * (Eigen::Vector3d(g.x(), -g.z(), g.y()) + Eigen::Vector3d(100, 200, 30)).homogeneous()).head<3>();
    std::ostringstream command;
    command.precision(17);
    command << "echo '" << ecef.x() << ' ' << ecef.y() << ' ' << ecef.z() << "' | cs2cs -f %.6f EPSG:4978 EPSG:32632";
    std::string output;
    ASSERT_EQ(testing::RunCommand(command.str(), &output), 0) << output;
    std::istringstream fields(output);
    Eigen::Vector3d utm;
    fields >> utm.x() >> utm.y() >> utm.z();
    EXPECT_LT((mesh.Vertex(mesh.triangles[0][i]) + header.default_offset_m - utm).norm(), 0.001) << output;
  }
}

TEST(Tiles3dTest, RefineAddReplaceAndLodError) {
  // A parent (geometricError 10) with content P, a child (geometricError 0) with content C, P and C
  // apart by 50 m east so each vertex tells which content it came from.
  const fs::path dir = testing::MakeTempDir("tiles3d_refine");
  WriteBytes(dir / "p.glb", Glb(kTriangle));
  WriteBytes(dir / "c.b3dm", B3dm(Glb(kTriangle), {{"BATCH_LENGTH", 0}, {"RTC_CENTER", {50, 0, 0}}}));
  auto tileset = [&](const std::string& refine) {
    json child = {{"boundingVolume", {{"sphere", {0, 0, 0, 100}}}}, {"geometricError", 0}, {"content", {{"uri", "c.b3dm"}}}};
    return Tileset({{"transform", Column(EnuFrame(45, 9, 100))},
                    {"geometricError", 10},
                    {"refine", refine},
                    {"content", {{"uri", "p.glb"}}},
                    {"children", {child}}},
                   "1.1");
  };
  WriteJson(dir / "add.json", tileset("ADD"));
  WriteJson(dir / "replace.json", tileset("REPLACE"));
  Tiles3dReport report;
  EXPECT_EQ(LoadTiles3d(dir / "add.json", {}, &report).NumTriangles(), 2);
  EXPECT_EQ(report.contents_read.at("glb"), 1);
  EXPECT_EQ(report.contents_read.at("b3dm"), 1);
  Mesh mesh = LoadTiles3d(dir / "replace.json", {}, &report);
  ASSERT_EQ(mesh.NumTriangles(), 1);
  EXPECT_EQ(mesh.groups[0], "c.b3dm");
  EXPECT_EQ(report.replaced_contents, 1);
  MeshLoadOptions options;
  options.lod_error_m = 10;
  mesh = LoadTiles3d(dir / "replace.json", options, &report);
  ASSERT_EQ(mesh.NumTriangles(), 1);
  EXPECT_EQ(mesh.groups[0], "p.glb");
  EXPECT_EQ(report.tiles_stopped_by_lod, 1);
  EXPECT_EQ(report.tiles, 1);  // the child is not visited
  options.lod_error_m = 9.99;
  EXPECT_EQ(LoadTiles3d(dir / "replace.json", options, &report).groups[0], "c.b3dm");

  // 3D Tiles 1.1 contents[]: both read; 1.0 drafts' content.url too.
  WriteJson(dir / "multi.json", Tileset({{"transform", Column(EnuFrame(45, 9, 100))},
                                         {"contents", {{{"uri", "p.glb"}}, {{"uri", "c.b3dm"}}}}},
                                        "1.1"));
  EXPECT_EQ(LoadTiles3d(dir / "multi.json", {}, &report).NumTriangles(), 2);
  WriteJson(dir / "url.json", Tileset({{"transform", Column(EnuFrame(45, 9, 100))}, {"content", {{"url", "c.b3dm"}}}}));
  EXPECT_EQ(LoadTiles3d(dir / "url.json", {}, &report).NumTriangles(), 1);
}

TEST(Tiles3dTest, ExternalTilesetsTransformsAndCycles) {
  const fs::path dir = testing::MakeTempDir("tiles3d_external");
  fs::create_directories(dir / "sub");
  WriteBytes(dir / "sub" / "c.b3dm", B3dm(Glb(kTriangle)));
  // The external tileset's root transform applies after the referring tile's: 20 m up.
  Eigen::Matrix4d up_20 = Eigen::Matrix4d::Identity();
  up_20(2, 3) = 20;
  WriteJson(dir / "sub" / "tileset.json", Tileset({{"transform", Column(up_20)}, {"content", {{"uri", "c.b3dm"}}}}));
  WriteJson(dir / "tileset.json", Tileset({{"transform", Column(EnuFrame(45, 9, 100))}, {"content", {{"uri", "sub/tileset.json"}}}}));
  Tiles3dReport report;
  const Mesh mesh = LoadTiles3d(dir / "tileset.json", {}, &report);
  EXPECT_EQ(report.tilesets, 2);
  EXPECT_EQ(report.external_tilesets, 1);
  EXPECT_EQ(mesh.groups[0], "sub/c.b3dm");
  Eigen::Vector3d lo, hi;
  MeshBounds(mesh, &lo, &hi);
  EXPECT_NEAR(lo.z(), 120, 0.01);
  EXPECT_NEAR(hi.z(), 121, 0.01);

  // a.json -> b.json -> a.json.
  WriteJson(dir / "a.json", Tileset({{"transform", Column(EnuFrame(45, 9, 100))}, {"content", {{"uri", "b.json"}}}}));
  WriteJson(dir / "b.json", Tileset({{"children", {{{"boundingVolume", {{"sphere", {0, 0, 0, 1}}}}, {"geometricError", 0},
                                                     {"content", {{"uri", "./a.json"}}}}}}}));
  const std::string cycle = LoadError(dir / "a.json");
  EXPECT_NE(cycle.find("b.json: root.children[0].content.uri \"./a.json\": refers back to"), std::string::npos) << cycle;
  EXPECT_NE(cycle.find("a cycle of external tilesets (a.json -> b.json -> a.json)"), std::string::npos) << cycle;

  // A content outside the tileset's folder, unless allowed.
  WriteJson(dir / "sub" / "out.json", Tileset({{"transform", Column(EnuFrame(45, 9, 100))}, {"content", {{"uri", "../sub2/c.b3dm"}}}}));
  fs::create_directories(dir / "sub2");
  fs::copy_file(dir / "sub" / "c.b3dm", dir / "sub2" / "c.b3dm");
  const std::string outside = LoadError(dir / "sub" / "out.json");
  EXPECT_NE(outside.find("out.json: root.content.uri \"../sub2/c.b3dm\": lies outside the tileset's folder"), std::string::npos)
      << outside;
  MeshLoadOptions allowed;
  allowed.allow_outside_files = true;
  EXPECT_EQ(LoadMesh(dir / "sub" / "out.json", allowed).NumTriangles(), 1);
}

TEST(Tiles3dTest, BadB3dmHeadersAreRefusedClearly) {
  const fs::path dir = testing::MakeTempDir("tiles3d_bad");
  const std::string b3dm = B3dm(Glb(kTriangle));
  WriteJson(dir / "tileset.json", Tileset({{"transform", Column(EnuFrame(45, 9, 100))}, {"content", {{"uri", "t.b3dm"}}}}));
  // Truncated: the header's byteLength is beyond the file.
  WriteBytes(dir / "t.b3dm", b3dm.substr(0, b3dm.size() - 10));
  std::string error = LoadError(dir / "tileset.json");
  EXPECT_NE(error.find("tileset.json: root.content.uri \"t.b3dm\": "), std::string::npos) << error;
  EXPECT_NE(error.find("t.b3dm: b3dm: header byteLength " + std::to_string(b3dm.size()) + "; the file has " +
                       std::to_string(b3dm.size() - 10) + " bytes (a truncated or corrupt file)"),
            std::string::npos)
      << error;
  // Tables running past byteLength.
  std::string long_table = b3dm;
  const uint32_t huge = 1u << 30;
  std::memcpy(long_table.data() + 16, &huge, 4);
  WriteBytes(dir / "t.b3dm", long_table);
  error = LoadError(dir / "tileset.json");
  EXPECT_NE(error.find("b3dm: the feature table ("), std::string::npos) << error;
  EXPECT_NE(error.find("past the header's byteLength " + std::to_string(b3dm.size())), std::string::npos) << error;
  // Shorter than a header; an embedded GLB whose chunk lies; a bad RTC_CENTER.
  WriteBytes(dir / "t.b3dm", "b3dm");
  EXPECT_NE(LoadError(dir / "tileset.json").find("b3dm: a file of 4 bytes, shorter than the 28-byte header"), std::string::npos);
  std::string glb = Glb(kTriangle);
  const uint32_t lie = 1000000;
  std::memcpy(glb.data() + 8, &lie, 4);
  WriteBytes(dir / "t.b3dm", B3dm(glb));
  error = LoadError(dir / "tileset.json");
  EXPECT_NE(error.find("t.b3dm: embedded glTF: GLB header claims 1000000 bytes"), std::string::npos) << error;
  WriteBytes(dir / "t.b3dm", B3dm(Glb(kTriangle), {{"RTC_CENTER", {1, "x", 2}}}));
  error = LoadError(dir / "tileset.json");
  EXPECT_NE(error.find("b3dm: feature table RTC_CENTER = [1,\"x\",2]: must be"), std::string::npos) << error;
  // ParseB3dm on its own splits a good one.
  const B3dmTile tile = ParseB3dm(b3dm, "t.b3dm");
  EXPECT_EQ(tile.glb.substr(0, 4), "glTF");
  EXPECT_FALSE(tile.rtc_center);
}

TEST(Tiles3dTest, TileJsonErrorsNameTheJsonPath) {
  const fs::path dir = testing::MakeTempDir("tiles3d_json");
  WriteBytes(dir / "t.b3dm", B3dm(Glb(kTriangle)));
  json tileset = Tileset({{"transform", Column(EnuFrame(45, 9, 100))},
                          {"children", {{{"boundingVolume", {{"sphere", {0, 0, 0, 1}}}}, {"geometricError", 0}, {"content", {{"uri", "t.b3dm"}}}},
                                        {{"boundingVolume", {{"sphere", {0, 0, 0, 1}}}}, {"geometricError", 0}, {"content", {{"uri", "missing.b3dm"}}}}}}});
  WriteJson(dir / "tileset.json", tileset);
  std::string error = LoadError(dir / "tileset.json");
  EXPECT_NE(error.find("tileset.json: root.children[1].content.uri \"missing.b3dm\": "), std::string::npos) << error;
  EXPECT_NE(error.find("tile content not found"), std::string::npos) << error;
  tileset["root"]["children"][1]["transform"] = {1, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  WriteJson(dir / "tileset.json", tileset);
  error = LoadError(dir / "tileset.json");
  EXPECT_NE(error.find("root.children[1].transform: is not affine"), std::string::npos) << error;
  tileset["root"]["children"][1].erase("transform");
  tileset["root"]["children"][1]["refine"] = "MERGE";
  WriteJson(dir / "tileset.json", tileset);
  EXPECT_NE(LoadError(dir / "tileset.json").find("root.children[1].refine = \"MERGE\": must be \"ADD\" or \"REPLACE\""),
            std::string::npos);
  // Not on the Earth: no ECEF transform.
  WriteJson(dir / "local.json", Tileset({{"content", {{"uri", "t.b3dm"}}}}));
  error = LoadError(dir / "local.json");
  EXPECT_NE(error.find("local.json: root.boundingVolume: the tileset's centre"), std::string::npos) << error;
  EXPECT_NE(error.find("not placed on the Earth"), std::string::npos) << error;
  // A point-cloud content is read (ParsePnts): one without POINTS_LENGTH is refused, naming it.
  WriteBytes(dir / "p.pnts", "pnts" + U32(1) + U32(28) + std::string(16, '\0'));
  WriteJson(dir / "points.json", Tileset({{"transform", Column(EnuFrame(45, 9, 100))}, {"content", {{"uri", "p.pnts"}}}}));
  error = LoadError(dir / "points.json");
  EXPECT_NE(error.find("points.json: root.content.uri"), std::string::npos) << error;
  EXPECT_NE(error.find("p.pnts"), std::string::npos) << error;
}

TEST(Tiles3dTest, MissionTakesCrsAndOffsetFromTheTileset) {
  const fs::path dir = testing::MakeTempDir("tiles3d_mission");
  WriteBytes(dir / "t.b3dm", B3dm(Glb(kTriangle), {{"RTC_CENTER", {0, 0, 0}}}));
  WriteJson(dir / "tileset.json", Tileset({{"transform", Column(EnuFrame(-33.86, 151.21, 20))}, {"content", {{"uri", "t.b3dm"}}}}));
  json mission = json::parse(R"({"proxy": {"path": "tileset.json", "lod_error_m": 0.5}, "camera": {"preset": "dji_p4rtk"},
      "requirements": {"gsd_m": 0.005}, "objects": [{"type": "auto"}]})");
  WriteJson(dir / "m.json", mission);
  const Mission loaded = LoadMission(dir / "m.json");
  EXPECT_EQ(loaded.proxy.format, MeshFormat::kTiles3d);
  EXPECT_EQ(loaded.proxy.crs, "EPSG:32756");  // Sydney: UTM 56 S
  const Eigen::Vector2d xy = CrsHorizontalFromWgs84("EPSG:32756", -33.86, 151.21);
  EXPECT_EQ(loaded.proxy.offset_m, Eigen::Vector3d(std::round(xy.x()), std::round(xy.y()), 0));
  EXPECT_EQ(loaded.proxy.lod_error_m, 0.5);
  // The mission's proxy reads the same frame as the plan's would.
  const Mesh mesh = LoadMesh(loaded.proxy.path, loaded.proxy.LoadOptions());
  Eigen::Vector3d lo, hi;
  MeshBounds(mesh, &lo, &hi);
  EXPECT_LT(lo.head<2>().norm(), 2.0);
  EXPECT_NEAR(lo.z(), 20, 0.01);
  // Keys of other formats are refused, naming the field.
  auto error_of = [&](const json& proxy) {
    json changed = mission;
    changed["proxy"] = proxy;
    WriteJson(dir / "bad.json", changed);
    return testing::LoadErrorOf([&] { LoadMission(dir / "bad.json"); });
  };
  EXPECT_NE(error_of({{"path", "tileset.json"}, {"up", "y"}}).find("proxy.up: does not apply to a 3D Tiles proxy"), std::string::npos);
  EXPECT_NE(error_of({{"path", "tileset.json"}, {"lod_error_m", -1}}).find("proxy.lod_error_m = -1: must be >= 0"), std::string::npos);
  EXPECT_NE(error_of({{"path", "tileset.json"}, {"crs", "EPSG:4326"}}).find("proxy.crs: EPSG:4326 is geographic"), std::string::npos);
  // A CRS given is used, with heights converted to its vertical datum (EGM96 here).
  const std::string given = error_of({{"path", "tileset.json"}, {"crs", "EPSG:32756+5773"}, {"format", "3dtiles"}});
  EXPECT_EQ(given, "(no error)");
  std::ofstream(dir / "box.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_NE(error_of({{"path", "box.obj"}, {"lod_error_m", 1}}).find("proxy.lod_error_m: applies to 3D Tiles and OSGB proxies"),
            std::string::npos);
}

// ---- The Cesium sample: a city block (an external tileset of four b3dm) and a building -------------

// Triangles of each mesh primitive of a b3dm's GLB as its accessors count them (indices / 3).
int GlbTriangles(const fs::path& b3dm) {
  const std::string bytes = ReadFile(b3dm);
  uint32_t lengths[4];
  std::memcpy(lengths, bytes.data() + 12, sizeof lengths);
  const std::string glb = bytes.substr(28 + lengths[0] + lengths[1] + lengths[2] + lengths[3]);
  uint32_t json_length;
  std::memcpy(&json_length, glb.data() + 12, 4);
  const json document = json::parse(glb.substr(20, json_length));
  int triangles = 0;
  for (const json& mesh : document["meshes"]) {
    for (const json& primitive : mesh["primitives"]) {
      EXPECT_EQ(primitive.value("mode", 4), 4);  // triangles
      triangles += document["accessors"][primitive["indices"].get<int>()]["count"].get<int>() / 3;
    }
  }
  return triangles;
}

// Whether a proxy point lies within a region bounding volume ([west, south, east, north] radians,
// heights) converted to the proxy frame: its four corners through `georeference`, heights as they
// are (ellipsoidal). Returns how far outside it is (0 inside).
double OutsideRegion(const Georeference& georeference, const json& region, const Eigen::Vector3d& p) {
  const double west = region[0], south = region[1], east = region[2], north = region[3];
  const double deg = 180 / kPi;
  const Eigen::Vector2d corners[4] = {georeference.HorizontalFromWgs84(south * deg, west * deg, 0),
                                      georeference.HorizontalFromWgs84(south * deg, east * deg, 0),
                                      georeference.HorizontalFromWgs84(north * deg, east * deg, 0),
                                      georeference.HorizontalFromWgs84(north * deg, west * deg, 0)};
  double outside = 0;
  for (int i = 0; i < 4; ++i) {  // counter-clockwise: inside is left of every edge
    const Eigen::Vector2d a = corners[i], b = corners[(i + 1) % 4];
    const Eigen::Vector2d edge = (b - a).normalized();
    const double left = edge.x() * (p.y() - a.y()) - edge.y() * (p.x() - a.x());
    outside = std::max(outside, -left);
  }
  const double min_height = region[4], max_height = region[5];
  return std::max({outside, min_height - p.z(), p.z() - max_height});
}

TEST(Tiles3dTest, CesiumRequestVolumeSample) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path dir = testing::SharedDataDir() / "cesium_3dtiles_request_volume";
  Tiles3dReport report;
  const Mesh mesh = LoadTiles3d(dir / "tileset.json", {}, &report);
  std::printf("request volume: %s\n", report.BriefReport().c_str());
  // 40.04 N, 75.61 W (Pennsylvania): UTM zone 18 N.
  EXPECT_EQ(report.crs, "EPSG:32618");
  EXPECT_TRUE(report.crs_from_location);
  EXPECT_EQ(report.version, "1.0");
  EXPECT_EQ(report.tilesets, 2);
  EXPECT_EQ(report.external_tilesets, 1);
  EXPECT_EQ(report.contents_read.at("b3dm"), 5);
  // The pnts tile's 125,000 points, reconstructed (alpha wrap, 0.25 m) into the group "points".
  EXPECT_EQ(report.contents_read.at("pnts"), 1);
  EXPECT_EQ(report.points, 125000);
  EXPECT_GT(report.point_triangles, 100);

  // Triangles per content: those of the GLB's accessors, in the report and in the mesh's groups.
  const MeshStatistics stats = ComputeMeshStatistics(mesh);
  ASSERT_EQ(report.contents.size(), 5u);
  int total = 0;
  for (const Tiles3dReport::Content& content : report.contents) {
    const int expected = GlbTriangles(dir / content.path);
    EXPECT_EQ(content.triangles, expected) << content.path;
    const auto group = std::find(mesh.groups.begin(), mesh.groups.end(), content.path);
    ASSERT_NE(group, mesh.groups.end()) << content.path;
    EXPECT_EQ(stats.triangles_per_group[group - mesh.groups.begin()], expected) << content.path;
    total += expected;
  }
  EXPECT_EQ(mesh.NumTriangles(), total + report.point_triangles);
  EXPECT_EQ(total, 4 * 120 + 66094);

  // Every vertex inside the bounding regions, converted to the proxy frame: the root's (all),
  // the city tileset's four tiles' (their own content).
  const json root = json::parse(ReadFile(dir / "tileset.json"));
  const json city = json::parse(ReadFile(dir / "city" / "tileset.json"));
  const Georeference georeference(report.crs, report.offset_m);
  std::map<std::string, json> region_of = {{"building.b3dm", root["root"]["boundingVolume"]["region"]},
                                           {"points", root["root"]["boundingVolume"]["region"]}};
  for (const json& tile : city["root"]["children"]) region_of["city/" + tile["content"]["uri"].get<std::string>()] = tile["boundingVolume"]["region"];
  // The building's top is 0.1 m above the root region's 67.01 m: its glTF reaches 13.4218, its
  // bounding box 13.402 (x 5).
  constexpr double kToleranceM = 0.15;
  std::map<std::string, double> worst;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const std::string& group = mesh.groups[mesh.triangle_group[t]];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = mesh.Vertex(mesh.triangles[t][k]);
      worst[group] = std::max(worst[group], OutsideRegion(georeference, region_of.at(group), p));
      worst["root"] = std::max(worst["root"], OutsideRegion(georeference, root["root"]["boundingVolume"]["region"], p));
    }
  }
  for (const auto& [volume, outside_m] : worst) {
    EXPECT_LT(outside_m, kToleranceM) << volume;
    std::printf("  %-16s farthest outside its region: %.3f m\n", volume.c_str(), outside_m);
  }

  // The building stands upright: its glTF up (y, 0.0203 to 13.4218) times the tile transform's
  // scale (its columns have length 5) is the proxy frame's z; lying on its side its vertical
  // extent would be its width (2 x 1.869 x 5 = 18.7 m).
  const Eigen::Matrix4d transform =
      Eigen::Map<const Eigen::Matrix4d>(root["root"]["children"][1]["transform"].get<std::vector<double>>().data());
  const double scale = transform.topLeftCorner<3, 3>().colwise().norm().mean();
  EXPECT_NEAR(scale, 5.0, 1e-6);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (mesh.groups[mesh.triangle_group[t]] != "building.b3dm") continue;
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(mesh.Vertex(mesh.triangles[t][k]));
      hi = hi.cwiseMax(mesh.Vertex(mesh.triangles[t][k]));
    }
  }
  const Eigen::Vector3d size = hi - lo;
  std::printf("  building: %.3f x %.3f x %.3f m (glTF 13.4015 m tall x scale %.4f), base at %.3f m\n", size.x(), size.y(),
              size.z(), scale, lo.z());
  EXPECT_NEAR(size.z(), (13.421791 - 0.020256) * scale, 0.02);
  EXPECT_NEAR(lo.z(), 0.020256 * scale, 0.02);  // the transform's origin lies on the ellipsoid
  EXPECT_LT(size.x(), 20.0);
  EXPECT_LT(size.y(), 20.0);
  EXPECT_GT(size.z(), 3 * std::max(size.x(), size.y()));
}

}  // namespace
}  // namespace nook
