// Hostile models (issue #18): headers that lie, polygons that would take hours to triangulate,
// NaN vertices, bad indices, and files the model refers to that are not files or lie outside the
// model's folder. `nook info` and `nook validate` refuse each on one line naming the file and the
// element, within the timeout and the memory limit.
#include <sys/stat.h>

#include <cmath>
#include <cstring>

#include "tests/reliability/hostile.h"

namespace nook {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;
using testing::ExpectRefused;
using testing::RunNookIn;
using testing::WriteText;

const char kTriangle[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
const char kPlyHeader[] = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                          "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";

class HostileMeshTest : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::MakeTempDir("hostile_mesh"); }
  // `nook info <mesh>` and `nook validate` of a mission on it both refuse with `expected`.
  void ExpectMeshRefused(const std::string& mesh, const std::vector<std::string>& expected) {
    ExpectRefused(RunNookIn(dir_, "info " + mesh), expected);
    std::ofstream(dir_ / "m.json") << testing::BoxMission(mesh).dump();
    ExpectRefused(RunNookIn(dir_, "validate m.json"), expected);
  }
  fs::path dir_;
};

TEST_F(HostileMeshTest, PlyHeaderCountsAgainstTheFileSize) {
  // 2^31 vertices claimed: assimp allocated them.
  WriteText(dir_ / "huge.ply",
            "ply\nformat binary_little_endian 1.0\nelement vertex 2147483648\nproperty float x\nproperty float y\n"
            "property float z\nend_header\n");
  ExpectMeshRefused("huge.ply", {"huge.ply:3: PLY header: element vertex claims 2147483648 entries; at most 100000000"});
  // 10 million ASCII vertices claimed in a 60-byte body: assimp read for minutes.
  std::string header = kPlyHeader;
  header.replace(header.find("vertex 3"), 8, "vertex 10000000");
  WriteText(dir_ / "liar.ply", header + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  ExpectMeshRefused("liar.ply", {"liar.ply: PLY header claims 10000000 vertex elements, more than the 26 bytes"});
}

// A binary little-endian PLY of one triangle whose face list claims `corners` entries (count
// type `count_type`), followed by `index_bytes` bytes of indices.
std::string BinaryPlyFace(const std::string& count_type, uint32_t corners, size_t index_bytes) {
  std::string ply = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list " + count_type + " int vertex_indices\nend_header\n";
  const float vertices[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  ply.append(reinterpret_cast<const char*>(vertices), sizeof vertices);
  const size_t count_bytes = count_type == "uint" ? 4 : count_type == "ushort" ? 2 : 1;
  for (size_t i = 0; i < count_bytes; ++i) ply += static_cast<char>((corners >> (8 * i)) & 0xff);
  return ply + std::string(index_bytes, '\0');
}

TEST_F(HostileMeshTest, PlyFaceListsAgainstTheFileSize) {
  // A list count of 4e9 made assimp allocate 32 GB (ASCII and binary alike).
  std::string ascii = kPlyHeader;
  ascii.replace(ascii.find("uchar"), 5, "uint");
  WriteText(dir_ / "ascii.ply", ascii + "0 0 0\n1 0 0\n0 1 0\n4000000000 0 1 2\n");
  ExpectMeshRefused("ascii.ply", {"ascii.ply: PLY face 0 vertex_indices: a list of 4000000000 entries, more than the "
                                  "6 bytes left in the file (a truncated or corrupt file)"});
  WriteText(dir_ / "binary.ply", BinaryPlyFace("uint", 4000000000u, 12));
  ExpectMeshRefused("binary.ply", {"binary.ply: PLY face 0 vertex_indices: a list of 4000000000 entries, more than the "
                                   "12 bytes left in the file"});
  // As many bytes as it claims, but a 2000-corner polygon: triangulating it is quadratic.
  WriteText(dir_ / "corners.ply", BinaryPlyFace("ushort", 2000, 8000));
  ExpectMeshRefused("corners.ply", {"corners.ply: PLY face 0 vertex_indices: a face of 2000 corners; at most 1000"});
  // A face of no corners failed an assertion in assimp's triangulation (SIGABRT; found by
  // fuzz_mesh), and so did a NUL byte that assimp read as the end of the vertex lines.
  WriteText(dir_ / "empty.ply", std::string(kPlyHeader) + "0 0 0\n1 0 0\n0 1 0\n0\n");
  ExpectMeshRefused("empty.ply", {"empty.ply: PLY face 0 vertex_indices: a face of 0 corners"});
  WriteText(dir_ / "nul.ply", std::string(kPlyHeader) + "0 0 0\n1 0 0\n0" + std::string(7, '\0') + "y 1 2\n");
  ExpectMeshRefused("nul.ply", {"nul.ply: PLY vertex 2: a NUL byte in an ASCII PLY (not a text file)"});
  // What assimp's lenient parser makes of a broken line: a face count "x" became a face of none.
  std::string two_faces = kPlyHeader;
  two_faces.replace(two_faces.find("face 1"), 6, "face 2");
  WriteText(dir_ / "x.ply", two_faces + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\nx\n");
  ExpectMeshRefused("x.ply", {"x.ply: mesh \"", "face 1 has 0 corners; 1 to 1000 are read"});
  // A header line assimp does not know ("p int ...") and an end_header followed by a vertical tab
  // hung assimp's reader (found by fuzz_mesh in CI): the header keywords and formats are the spec's.
  WriteText(dir_ / "keyword.ply", "ply\nformat ascii 1.0\nelement vertex 3\np int vertex_indices\nend_header\n0 0 0\n");
  ExpectMeshRefused("keyword.ply", {"keyword.ply:4: PLY header: unknown header keyword \"p\""});
  WriteText(dir_ / "tab.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\v0\n0\n");
  ExpectMeshRefused("tab.ply", {"tab.ply:5: PLY header: \"end_header\" must stand alone on its line"});
  WriteText(dir_ / "format.ply", "ply\nformat ascii2 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n");
  ExpectMeshRefused("format.ply", {"format.ply:2: PLY header: unknown format \"ascii2\""});
  // The same file with a triangle reads.
  WriteText(dir_ / "ok.ply", BinaryPlyFace("uchar", 3, 0) + std::string("\0\0\0\0\1\0\0\0\2\0\0\0", 12));
  const testing::NookResult ok = RunNookIn(dir_, "info ok.ply");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("triangles: 1"), std::string::npos) << ok.output;
}

TEST_F(HostileMeshTest, BinaryStlTriangleCountAgainstTheFileSize) {
  // 84 + 50 n bytes: one triangle's worth of data claiming a million.
  std::string stl(80, ' ');
  const uint32_t claimed = 1000000;
  stl.append(reinterpret_cast<const char*>(&claimed), 4);
  stl += std::string(50, '\0');
  WriteText(dir_ / "short.stl", stl);
  ExpectMeshRefused("short.stl", {"short.stl: binary STL claims 1000000 triangles (84 + 50 x 1000000 = 50000084 bytes); "
                                  "the file has 134 bytes"});
  WriteText(dir_ / "tiny.stl", "\x01\x02");
  ExpectMeshRefused("tiny.stl", {"tiny.stl: a binary STL of 2 bytes, shorter than its 84-byte header"});
  // ASCII STL is read as before.
  WriteText(dir_ / "ascii.stl", "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
                                "endloop\nendfacet\nendsolid t\n");
  const testing::NookResult ok = RunNookIn(dir_, "info ascii.stl");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("triangles: 1"), std::string::npos) << ok.output;
}

// A GLB of one triangle: header, JSON chunk (padded to 4 bytes), BIN chunk of three vertices.
// `total` and `bin_length` (when not 0) replace the lengths written in the header and the BIN chunk.
std::string Glb(const json& document, uint32_t total = 0, uint32_t bin_length = 0) {
  auto u32 = [](uint32_t value) { return std::string(reinterpret_cast<const char*>(&value), 4); };
  std::string text = document.dump();
  text.resize((text.size() + 3) / 4 * 4, ' ');
  const float vertices[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  const std::string bin(reinterpret_cast<const char*>(vertices), sizeof vertices);
  const std::string chunks = u32(uint32_t(text.size())) + "JSON" + text + u32(bin_length ? bin_length : uint32_t(bin.size())) +
                             std::string("BIN\0", 4) + bin;
  return "glTF" + u32(2) + u32(total ? total : uint32_t(12 + chunks.size())) + chunks;
}

TEST_F(HostileMeshTest, GlbLengthsAgainstTheFileSize) {
  const json triangle = json::parse(R"({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 36}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "max": [1, 1, 0], "min": [0, 0, 0]}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}],
      "scenes": [{"nodes": [0]}], "scene": 0})");
  WriteText(dir_ / "ok.glb", Glb(triangle));
  const testing::NookResult ok = RunNookIn(dir_, "info ok.glb");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("triangles: 1"), std::string::npos) << ok.output;
  const size_t size = fs::file_size(dir_ / "ok.glb");

  WriteText(dir_ / "total.glb", Glb(triangle, 1000000));
  ExpectMeshRefused("total.glb", {"total.glb: GLB header claims 1000000 bytes; the file has " + std::to_string(size)});
  WriteText(dir_ / "chunk.glb", Glb(triangle, 0, 1000000));
  ExpectMeshRefused("chunk.glb", {"chunk.glb: GLB chunk 1 at byte ", "claims 1000000 bytes, more than the 36 left in the file"});
  json long_buffer = triangle;
  long_buffer["buffers"][0]["byteLength"] = 1000000;
  WriteText(dir_ / "buffer.glb", Glb(long_buffer));
  ExpectMeshRefused("buffer.glb", {"buffer.glb: buffers[0].byteLength = 1e+06: more than the 36 bytes of the GLB's BIN chunk"});
}

TEST_F(HostileMeshTest, BadIndexAndNanVertex) {
  WriteText(dir_ / "index.ply", std::string(kPlyHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n");
  // Was "core/mesh.cc:49: check failed".
  ExpectMeshRefused("index.ply", {"index.ply: mesh \"unnamed\" face 0 refers to vertex 7; the mesh has 3 vertices"});
  WriteText(dir_ / "nan.ply", std::string(kPlyHeader) + "0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n");
  ExpectMeshRefused("nan.ply", {"nan.ply: mesh \"unnamed\" vertex 1 = (nan, nan, nan): not a finite number"});
  WriteText(dir_ / "far.obj", "v 0 0 0\nv 1e30 0 0\nv 0 1 0\nf 1 2 3\n");
  ExpectMeshRefused("far.obj", {"far.obj: mesh", "vertex 1 = (1e+30, 0, 0): beyond +-1e8 m"});
}

TEST_F(HostileMeshTest, PolygonWithTooManyCorners) {
  std::ofstream obj(dir_ / "poly.obj");
  for (int i = 0; i < 100000; ++i) obj << "v " << std::cos(i * 6.283185 / 100000) << " " << std::sin(i * 6.283185 / 100000) << " 0\n";
  obj << "f";
  for (int i = 1; i <= 100000; ++i) obj << " " << i;
  obj << "\n";
  obj.close();
  ExpectMeshRefused("poly.obj", {"poly.obj:100001: a face of 100000 corners; at most 1000"});
}

// A CityJSON model of one MultiSurface `boundaries` over `vertices` (issue #17).
json CityJson(const json& boundaries, const json& vertices) {
  return {{"type", "CityJSON"},
          {"version", "2.0"},
          {"transform", {{"scale", {0.001, 0.001, 0.001}}, {"translate", {0, 0, 0}}}},
          {"vertices", vertices},
          {"CityObjects", {{"b", {{"type", "Building"}, {"geometry", {{{"type", "MultiSurface"}, {"lod", "2"}, {"boundaries", boundaries}}}}}}}}};
}

TEST_F(HostileMeshTest, CityJsonIndicesNestingAndPolygons) {
  const json triangle = {{0, 0, 0}, {10000, 0, 0}, {0, 10000, 0}};
  WriteText(dir_ / "index.city.json", CityJson({{{0, 1, 99}}}, triangle).dump());
  ExpectMeshRefused("index.city.json", {"index.city.json: CityObjects[\"b\"].geometry[0].boundaries[0][0][2]: vertex index "
                                        "99 out of range (3 vertices)"});
  // A ring where an index belongs, and a number where a ring does (boundaries nested for another type).
  WriteText(dir_ / "nesting.city.json", CityJson({{{{0, 1, 2}}}}, triangle).dump());
  ExpectMeshRefused("nesting.city.json", {"nesting.city.json: CityObjects[\"b\"].geometry[0].boundaries[0][0][0] = [0,1,2]: "
                                          "must be a vertex index (an integer >= 0)"});
  WriteText(dir_ / "flat.city.json", CityJson({0, 1, 2}, triangle).dump());
  ExpectMeshRefused("flat.city.json", {"flat.city.json: CityObjects[\"b\"].geometry[0].boundaries[0]: must be an array"});
  // 100,000 corners: ear clipping is quadratic.
  json ring = json::array(), circle = json::array();
  for (int i = 0; i < 100000; ++i) {
    ring.push_back(i);
    circle.push_back({std::lround(1e6 * std::cos(i * 6.283185 / 100000)), std::lround(1e6 * std::sin(i * 6.283185 / 100000)), 0});
  }
  WriteText(dir_ / "corners.city.json", CityJson(json::array({json::array({ring})}), circle).dump());
  ExpectMeshRefused("corners.city.json", {"corners.city.json: CityObjects[\"b\"].geometry[0].boundaries[0]: a polygon of "
                                          "100000+ corners; at most 1000"});
  // Coordinates beyond the CRS limit; JSON nested 100,000 deep (a recursive reader's stack).
  WriteText(dir_ / "far.city.json", CityJson({{{0, 1, 2}}}, {{0, 0, 0}, {1e15, 0, 0}, {0, 1, 0}}).dump());
  ExpectMeshRefused("far.city.json", {"far.city.json: vertices[1] = [1e+15,0,0]: beyond +-1e8 m after the transform"});
  WriteText(dir_ / "deep.city.json", "{\"type\": \"CityJSON\", \"x\": " + std::string(100000, '[') + std::string(100000, ']') + "}");
  ExpectMeshRefused("deep.city.json", {"deep.city.json:1:", "invalid JSON: nested deeper than 256 levels"});
  // Nothing to read: every polygon degenerate.
  WriteText(dir_ / "empty.city.json", CityJson({{{0, 1, 1}}}, triangle).dump());
  ExpectMeshRefused("empty.city.json", {"empty.city.json: no city object has surfaces", "1 degenerate polygons skipped"});
}

// 3D Tiles (issue #17): a tileset whose root holds `content` (a uri) or `root` keys, placed on the
// ellipsoid at 45 N 9 E by an ECEF translation; and a b3dm around a one-triangle GLB.
json Tileset(const json& root) {
  json tile = {{"boundingVolume", {{"sphere", {0, 0, 0, 10}}}},
               {"geometricError", 0},
               {"refine", "ADD"},
               {"transform", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 4461971.8386, 706706.9124, 4487348.4089, 1}}};
  tile.update(root);
  return {{"asset", {{"version", "1.0"}}}, {"geometricError", 0}, {"root", tile}};
}

std::string B3dm(const std::string& glb) {
  auto u32 = [](uint32_t value) { return std::string(reinterpret_cast<const char*>(&value), 4); };
  const std::string table = "{\"BATCH_LENGTH\":0}  ";  // 28 + 20 bytes: 8-byte aligned
  return "b3dm" + u32(1) + u32(uint32_t(28 + table.size() + glb.size())) + u32(uint32_t(table.size())) + u32(0) + u32(0) +
         u32(0) + table + glb;
}

TEST_F(HostileMeshTest, TilesetsAndB3dmThatLie) {
  const json triangle = json::parse(R"({"asset": {"version": "2.0"}, "buffers": [{"byteLength": 36}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "max": [1, 1, 0], "min": [0, 0, 0]}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}],
      "scenes": [{"nodes": [0]}], "scene": 0})");
  const std::string b3dm = B3dm(Glb(triangle));
  WriteText(dir_ / "t.b3dm", b3dm);
  WriteText(dir_ / "tileset.json", Tileset({{"content", {{"uri", "t.b3dm"}}}}).dump());
  const testing::NookResult ok = RunNookIn(dir_, "info tileset.json");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("triangles: 1"), std::string::npos) << ok.output;
  EXPECT_NE(ok.output.find("crs: EPSG:32632 (the UTM zone of the centre)"), std::string::npos) << ok.output;

  // byteLength beyond the file; tables beyond byteLength (2 GiB claimed).
  WriteText(dir_ / "cut.b3dm", b3dm.substr(0, b3dm.size() - 20));
  WriteText(dir_ / "cut.json", Tileset({{"content", {{"uri", "cut.b3dm"}}}}).dump());
  ExpectMeshRefused("cut.json", {"cut.json: root.content.uri \"cut.b3dm\": ", "cut.b3dm: b3dm: header byteLength " +
                                     std::to_string(b3dm.size()) + "; the file has " + std::to_string(b3dm.size() - 20)});
  std::string tables = b3dm;
  const uint32_t claimed = 1u << 31;
  std::memcpy(tables.data() + 24, &claimed, 4);
  WriteText(dir_ / "tables.b3dm", tables);
  WriteText(dir_ / "tables.json", Tileset({{"content", {{"uri", "tables.b3dm"}}}}).dump());
  ExpectMeshRefused("tables.json", {"tables.b3dm: b3dm: the feature table (20 + 0 bytes) and batch table (0 + 2147483648 bytes)",
                                    "past the header's byteLength"});
  // A tileset that is its own external tileset; a content outside the folder (/etc/passwd).
  WriteText(dir_ / "self.json", Tileset({{"content", {{"uri", "self.json"}}}}).dump());
  ExpectMeshRefused("self.json", {"self.json: root.content.uri \"self.json\": refers back to",
                                  "a cycle of external tilesets (self.json -> self.json)"});
  WriteText(dir_ / "passwd.json", Tileset({{"content", {{"uri", "/etc/passwd"}}}}).dump());
  ExpectMeshRefused("passwd.json", {"passwd.json: root.content.uri \"/etc/passwd\": lies outside the tileset's folder"});
  // Each level refers twice to the next, 40 levels: 2^40 visits without the cap.
  for (int level = 0; level < 40; ++level) {
    const std::string next = "level" + std::to_string(level + 1) + ".json";
    const json child = {{"boundingVolume", {{"sphere", {0, 0, 0, 1}}}}, {"geometricError", 0}, {"content", {{"uri", next}}}};
    json tileset = Tileset({{"children", {child, child}}});
    if (level > 0) tileset["root"].erase("transform");
    WriteText(dir_ / ("level" + std::to_string(level) + ".json"), tileset.dump());
  }
  WriteText(dir_ / "level40.json", Tileset({{"content", {{"uri", "t.b3dm"}}}}).dump());
  ExpectMeshRefused("level0.json", {"more than 10000 external tilesets followed; at most that many are read"});
}

TEST_F(HostileMeshTest, MaterialLibraryThatIsNotARegularFile) {
  // "mtllib /dev/zero" read 4.1 GB and exited 0.
  WriteText(dir_ / "zero.obj", std::string("mtllib /dev/zero\n") + kTriangle);
  ExpectMeshRefused("zero.obj", {"zero.obj:1: MTL library \"/dev/zero\" lies outside the model's folder",
                                 "proxy.allow_outside_files: true"});
  // Allowed outside, it is still a device.
  json m = testing::BoxMission("zero.obj");
  m["proxy"]["allow_outside_files"] = true;
  std::ofstream(dir_ / "allowed.json") << m.dump();
  ExpectRefused(RunNookIn(dir_, "validate allowed.json"), {"zero.obj:1: /dev/zero: MTL library is a device"});
  // A FIFO beside the model: opening it would block for ever.
  ASSERT_EQ(mkfifo((dir_ / "fifo.mtl").c_str(), 0600), 0);
  WriteText(dir_ / "fifo.obj", std::string("mtllib fifo.mtl\n") + kTriangle);
  ExpectMeshRefused("fifo.obj", {"fifo.obj:1: ", "fifo.mtl: MTL library is a FIFO, not a regular file"});
  // The model file itself.
  ASSERT_EQ(mkfifo((dir_ / "pipe.obj").c_str(), 0600), 0);
  ExpectRefused(RunNookIn(dir_, "info pipe.obj"), {"pipe.obj: mesh file is a FIFO"});
}

// A COLLADA triangle whose material's diffuse texture is the image `texture`.
std::string ColladaTriangle(const std::string& texture) {
  return R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
 <asset><unit name="meter" meter="1"/><up_axis>Z_UP</up_axis></asset>
 <library_images><image id="img"><init_from>)" + texture + R"(</init_from></image></library_images>
 <library_effects><effect id="fx"><profile_COMMON>
  <newparam sid="surf"><surface type="2D"><init_from>img</init_from></surface></newparam>
  <newparam sid="samp"><sampler2D><source>surf</source></sampler2D></newparam>
  <technique sid="common"><lambert><diffuse><texture texture="samp" texcoord="uv"/></diffuse></lambert></technique>
 </profile_COMMON></effect></library_effects>
 <library_materials><material id="mat" name="mat"><instance_effect url="#fx"/></material></library_materials>
 <library_geometries><geometry id="g"><mesh>
  <source id="p"><float_array id="pa" count="9">0 0 0 10 0 0 0 10 0</float_array><technique_common>
   <accessor source="#pa" count="3" stride="3"><param name="X" type="float"/><param name="Y" type="float"/>
   <param name="Z" type="float"/></accessor></technique_common></source>
  <vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
  <triangles material="m" count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>
 </mesh></geometry></library_geometries>
 <library_visual_scenes><visual_scene id="s"><node id="n"><instance_geometry url="#g"><bind_material>
  <technique_common><instance_material symbol="m" target="#mat"/></technique_common></bind_material>
 </instance_geometry></node></visual_scene></library_visual_scenes>
 <scene><instance_visual_scene url="#s"/></scene>
</COLLADA>
)";
}

TEST_F(HostileMeshTest, FilesOutsideTheModelsFolder) {
  fs::create_directories(dir_ / "model");
  WriteText(dir_ / "secret.jpg", "not for the model");
  // A glTF buffer: its bytes came out as vertex coordinates in `nook info`.
  const json gltf = json::parse(R"({"asset": {"version": "2.0"},
      "buffers": [{"uri": "../../../../../../../etc/passwd", "byteLength": 36}],
      "bufferViews": [{"buffer": 0, "byteLength": 36}],
      "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "max": [1, 1, 1], "min": [0, 0, 0]}],
      "meshes": [{"primitives": [{"attributes": {"POSITION": 0}}]}], "nodes": [{"mesh": 0}],
      "scenes": [{"nodes": [0]}], "scene": 0})");
  std::ofstream(dir_ / "model" / "m.gltf") << gltf.dump();
  ExpectRefused(RunNookIn(dir_, "info model/m.gltf"),
                {"model/m.gltf: buffers[0].uri: buffer \"../../../../../../../etc/passwd\" lies outside the model's folder"});
  json images = gltf;
  images["buffers"][0]["uri"] = "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA";
  images["images"] = json::parse(R"([{"uri": "../secret.jpg"}])");
  std::ofstream(dir_ / "model" / "i.gltf") << images.dump();
  ExpectRefused(RunNookIn(dir_, "info model/i.gltf"), {"model/i.gltf: images[0].uri: image \"../secret.jpg\" lies outside"});
  // OBJ: an MTL and a texture outside.
  WriteText(dir_ / "outside.mtl", "newmtl a\nKd 1 1 1\n");
  WriteText(dir_ / "model" / "lib.obj", std::string("mtllib ../outside.mtl\n") + kTriangle);
  ExpectRefused(RunNookIn(dir_, "info model/lib.obj"), {"model/lib.obj:1: MTL library \"../outside.mtl\" lies outside"});
  WriteText(dir_ / "model" / "tex.mtl", "newmtl a\nmap_Kd -s 1 1 1 ../secret.jpg\n");
  WriteText(dir_ / "model" / "tex.obj", std::string("mtllib tex.mtl\nusemtl a\n") + kTriangle);
  ExpectRefused(RunNookIn(dir_, "info model/tex.obj"), {"model/tex.mtl:2: texture \"../secret.jpg\" lies outside"});
  // COLLADA (and FBX, 3DS, ...): the texture assimp reports is refused the same way; was a warning.
  WriteText(dir_ / "model" / "t.dae", ColladaTriangle("../secret.jpg"));
  ExpectRefused(RunNookIn(dir_, "info model/t.dae"),
                {"model/t.dae: material \"", "texture \"../secret.jpg\" lies outside the model's folder",
                 "proxy.allow_outside_files: true"});
  json allowed = testing::BoxMission("model/t.dae");
  allowed["proxy"]["allow_outside_files"] = true;
  std::ofstream(dir_ / "allowed.json") << allowed.dump();
  const testing::NookResult read = RunNookIn(dir_, "validate allowed.json");
  EXPECT_EQ(read.status, 0) << read.output;
  EXPECT_NE(read.output.find("allowed.json: valid"), std::string::npos) << read.output;
  // Inside the folder (and a missing texture) is fine.
  WriteText(dir_ / "model" / "ok.mtl", "newmtl a\nmap_Kd missing.jpg\n");
  WriteText(dir_ / "model" / "ok.obj", std::string("mtllib ok.mtl\nusemtl a\n") + kTriangle);
  const testing::NookResult ok = RunNookIn(dir_, "info model/ok.obj");
  EXPECT_EQ(ok.status, 0) << ok.output;
  EXPECT_NE(ok.output.find("triangles: 1"), std::string::npos) << ok.output;
}

// A PNG whose header claims `width` x `height` RGB pixels, with almost no data behind it.
std::string PngHeaderClaiming(uint32_t width, uint32_t height) {
  auto big_endian = [](uint32_t value) {
    return std::string{char(value >> 24), char(value >> 16), char(value >> 8), char(value)};
  };
  // CRC-32 of PNG chunks (ISO 3309), bitwise: these files are tiny.
  auto crc = [](const std::string& bytes) {
    uint32_t c = 0xffffffffu;
    for (unsigned char byte : bytes) {
      c ^= byte;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
    }
    return c ^ 0xffffffffu;
  };
  auto chunk = [&](const std::string& type, const std::string& data) {
    return big_endian(uint32_t(data.size())) + type + data + big_endian(crc(type + data));
  };
  const std::string header = big_endian(width) + big_endian(height) + std::string("\x08\x02\x00\x00\x00", 5);
  // zlib stream of one stored empty block: enough for the decoder to start.
  const std::string idat("\x78\x01\x01\x00\x00\xff\xff\x00\x00\x00\x01", 11);
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", header) + chunk("IDAT", idat) + chunk("IEND", "");
}

TEST_F(HostileMeshTest, OversizedTextureFallsBackToTheMaterialColour) {
  // 40000 x 40000 px is over OpenCV's decoder limit: its assertion aborted the whole render.
  WriteText(dir_ / "huge.png", PngHeaderClaiming(40000, 40000));
  WriteText(dir_ / "box.mtl", "newmtl a\nKd 0.5 0.5 0.5\nmap_Kd huge.png\n");
  WriteText(dir_ / "box.obj",
            "mtllib box.mtl\nusemtl a\nv 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nv 0 0 10\nv 10 0 10\nv 10 10 10\n"
            "v 0 10 10\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 6/3 5/4\nf 2/1 3/2 7/3 6/4\nf 3/1 4/2 8/3 7/4\n"
            "f 4/1 1/2 5/3 8/4\nf 5/1 6/2 7/3 8/4\n");
  std::ofstream(dir_ / "m.json") << testing::BoxMission().dump();
  const testing::NookResult planned = RunNookIn(dir_, "plan -q --out out m.json", 60);
  ASSERT_EQ(planned.status, 0) << planned.output;
  const testing::NookResult rendered =
      RunNookIn(dir_, "render --backend osmesa --scale 0.05 --out images out/plan.json", 60, 4'000'000);
  if (rendered.output.find("OSMesa") == std::string::npos && rendered.status != 0) {
    GTEST_SKIP() << "no OSMesa backend: " << rendered.output;
  }
  EXPECT_EQ(rendered.status, 0) << rendered.output;
  EXPECT_NE(rendered.output.find("texture cannot be decoded"), std::string::npos) << rendered.output;
  EXPECT_NE(rendered.output.find("using the material colour: "), std::string::npos) << rendered.output;
  EXPECT_NE(rendered.output.find("rendered 8"), std::string::npos) << rendered.output;
}

}  // namespace
}  // namespace nook
