#include "core/mesh_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "core/error.h"
#include "core/terrain.h"
#include "tests/test_support.h"

namespace nook {
namespace {
namespace fs = std::filesystem;

fs::path Data(const std::string& relative) { return testing::SharedDataDir() / relative; }

TEST(MeshIoTest, ObjWithGroupsMaterialsAndSpacedTextureNames) {
  const fs::path dir = testing::MakeTempDir("mesh_io");
  std::ofstream(dir / "box.mtl") << "newmtl brick\nKd 0.5 0.25 0.1\nmap_Kd textures/Old Brick 02.jpg\n"
                                    "newmtl roof\nKd 0.7 0.2 0.2\n";
  fs::create_directories(dir / "textures");
  std::ofstream(dir / "textures" / "Old Brick 02.jpg") << "not really a jpeg";
  std::ofstream(dir / "box.obj") << "mtllib box.mtl\nv 0 0 0\nv 10 0 0\nv 10 0 5\nv 0 0 5\nv 5 5 8\n"
                                    "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                                    "g wall\nusemtl brick\nf 1/1 2/2 3/3 4/4\n"
                                    "g roof\nusemtl roof\nf 4 3 5\n";
  const Mesh mesh = LoadMesh(dir / "box.obj");
  EXPECT_EQ(mesh.NumTriangles(), 3);  // the quad is triangulated
  const MeshStatistics stats = ComputeMeshStatistics(mesh);
  EXPECT_NEAR(stats.area_m2, 50.0 + mesh.TriangleArea(2), 1e-4);
  EXPECT_NEAR(stats.bounds_max_m.z(), 8.0, 1e-6);
  ASSERT_EQ(mesh.groups.size(), 2u);
  EXPECT_EQ(mesh.groups[mesh.triangle_group[0]], "wall");
  EXPECT_EQ(mesh.groups[mesh.triangle_group[2]], "roof");
  const Material& brick = mesh.materials[mesh.triangle_material[0]];
  EXPECT_EQ(brick.name, "brick");
  EXPECT_EQ(brick.diffuse_texture_name, "textures/Old Brick 02.jpg");
  EXPECT_TRUE(brick.diffuse_texture_found);
  EXPECT_NEAR(brick.diffuse_rgb.x(), 0.5f, 1e-6);
  // Vertex positions are relative to the rounded centre, exact in the proxy frame.
  EXPECT_EQ(mesh.origin_m, Eigen::Vector3d(5, 3, 4));  // centre (5, 2.5, 4) rounded
  EXPECT_NEAR((mesh.Vertex(mesh.triangles[0][1]) - Eigen::Vector3d(10, 0, 0)).norm(), 0.0, 1e-6);
}

TEST(MeshIoTest, UpAxisYAndUnitScale) {
  const fs::path dir = testing::MakeTempDir("mesh_io_y");
  // A triangle in the XZ plane of a Y-up file, 1 unit up (y = 1), in centimetres.
  std::ofstream(dir / "tri.obj") << "v 0 100 0\nv 100 100 0\nv 0 100 -100\nf 1 2 3\n";
  const Mesh mesh = LoadMesh(dir / "tri.obj", {'y', 0.01});
  Eigen::Vector3d lo, hi;
  MeshBounds(mesh, &lo, &hi);
  EXPECT_NEAR(lo.z(), 1.0, 1e-9);  // y up -> z up, cm -> m
  EXPECT_NEAR(hi.z(), 1.0, 1e-9);
  EXPECT_NEAR(hi.y(), 1.0, 1e-9);  // -z -> +y (north)
  EXPECT_NEAR(hi.x(), 1.0, 1e-9);
  // Winding survives a proper rotation: the triangle faced +y (up) in the file, +z now.
  EXPECT_NEAR(mesh.FaceNormal(0).z(), 1.0, 1e-9);
}

TEST(MeshIoTest, ClearErrors) {
  const fs::path dir = testing::MakeTempDir("mesh_io_errors");
  try {
    LoadMesh(dir / "missing.obj");
    FAIL();
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("missing.obj: mesh file not found"), std::string::npos);
  }
  std::ofstream(dir / "lines.obj") << "v 0 0 0\nv 1 0 0\nl 1 2\n";
  EXPECT_THROW(LoadMesh(dir / "lines.obj"), InputError);
  std::ofstream(dir / "garbage.ply") << "this is not a ply file\n";
  EXPECT_THROW(LoadMesh(dir / "garbage.ply"), InputError);
}

struct RealMesh {
  const char* path;
  char up;
  int triangles;
};

class RealMeshTest : public ::testing::TestWithParam<RealMesh> {};

// Triangle counts as the files hold them (counted from their `f` lines / face elements).
TEST_P(RealMeshTest, TriangleCountsAndUpAxis) {
  NOOK_REQUIRE_SHARED_DATA();
  const RealMesh& expected = GetParam();
  const Mesh mesh = LoadMesh(Data(expected.path), {expected.up, 1.0});
  EXPECT_EQ(mesh.NumTriangles(), expected.triangles) << expected.path;
  const MeshStatistics stats = ComputeMeshStatistics(mesh);
  EXPECT_GT(stats.area_m2, 0.0);
  EXPECT_LT(stats.degenerate_triangles, stats.triangles / 10 + 1);
}

INSTANTIATE_TEST_SUITE_P(
    SharedData, RealMeshTest,
    ::testing::Values(RealMesh{"ingolstadt_lod3/4018115/4018115.obj", 'z', 4659},
                      RealMesh{"odedstein_meshes/demosthenes/demosthenes-low-res.obj", 'y', 16719}));

TEST(MeshIoTest, YUpScanStandsUpright) {
  NOOK_REQUIRE_SHARED_DATA();
  // The Demosthenes statue is Y-up: converted, it is taller (Z) than it is deep (Y).
  const Mesh mesh = LoadMesh(Data("odedstein_meshes/demosthenes/demosthenes-low-res.obj"), {'y', 1.0});
  Eigen::Vector3d lo, hi;
  MeshBounds(mesh, &lo, &hi);
  const Eigen::Vector3d size = hi - lo;
  EXPECT_GT(size.z(), size.x());
  EXPECT_GT(size.z(), size.y());
}

TEST(MeshIoTest, IngolstadtTexturesWithSpacesAreFound) {
  NOOK_REQUIRE_SHARED_DATA();
  const Mesh mesh = LoadMesh(Data("ingolstadt_lod3/4018115/4018115.obj"));
  int with_space = 0, missing = 0;
  for (const Material& material : mesh.materials) {
    if (material.diffuse_texture_name.find(' ') != std::string::npos) ++with_space;
    if (!material.diffuse_texture_name.empty() && !material.diffuse_texture_found) ++missing;
  }
  EXPECT_GT(with_space, 0);
  EXPECT_EQ(missing, 0);
  // CityGML surface types come through as groups or materials.
  bool has_wall = false;
  for (const Material& material : mesh.materials) has_wall |= material.name == "WallSurface";
  EXPECT_TRUE(has_wall);
}

TEST(MeshIoTest, Ifc4FailsClearly) {
  NOOK_REQUIRE_SHARED_DATA();
  try {
    LoadMesh(Data("ifc_buildings/AC20-FZK-Haus.ifc"));
    FAIL() << "assimp 5.2 should not read IFC4";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("AC20-FZK-Haus.ifc"), std::string::npos) << message;
    EXPECT_NE(message.find("cannot read"), std::string::npos) << message;
  }
}

TEST(MeshIoTest, PlyWithPerFaceTexcoords) {
  NOOK_REQUIRE_SHARED_DATA();
  const Mesh mesh = LoadMesh(Data("helsinki_sum_tile/tiny_test_c.ply"));
  EXPECT_GT(mesh.NumTriangles(), 1000);
  ASSERT_FALSE(mesh.uvs.empty());
  int inside = 0;
  for (const auto& uv : mesh.uvs) inside += (uv.x() >= 0 && uv.x() <= 1 && uv.y() >= 0 && uv.y() <= 1);
  EXPECT_GT(inside, mesh.NumVertices() * 9 / 10);
}

}  // namespace
}  // namespace nook

namespace nook {
namespace {

// proxy.terrain: a real DSM (ODM, EPSG:32651, 0.8 m pixels) merged under a box building as its
// ground: the DSM's pixel centres within the box's bounds grown by the margin, in the proxy
// frame of the mission's offset, heights as gdallocationinfo reads them, and terrain by name.
TEST(MeshIoTest, DemMergedAsGroundUnderABuilding) {
  NOOK_REQUIRE_SHARED_DATA();
  const fs::path dsm = Data("odm_tuniu_dji/odm_dem/dsm.tif");
  const fs::path dir = testing::MakeTempDir("mesh_io_terrain");
  std::ofstream(dir / "box.obj") << "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\nv 0 0 8\nv 10 0 8\nv 10 10 8\nv 0 10 8\n"
                                    "g building\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\nf 5 6 7 8\n";
  MeshLoadOptions options;
  options.crs = "EPSG:32651";
  const Eigen::Vector3d offset(292700.0, 2731000.0, 60.0);
  options.offset_m = offset;
  options.terrain = TerrainSource{dsm, 0.0, 20.0};
  const Mesh mesh = LoadMesh(dir / "box.obj", options);
  const auto group = std::find(mesh.groups.begin(), mesh.groups.end(), std::string(kTerrainGroup));
  ASSERT_NE(group, mesh.groups.end());
  const int terrain_group = static_cast<int>(group - mesh.groups.begin());
  int terrain_triangles = 0, up_facing = 0;
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9), hi = -lo;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (mesh.triangle_group[t] != terrain_group) continue;
    ++terrain_triangles;
    up_facing += mesh.FaceNormal(t).z() >= 0.5;
    for (int k = 0; k < 3; ++k) {
      lo = lo.cwiseMin(mesh.Vertex(mesh.triangles[t][k]).head<2>());
      hi = hi.cwiseMax(mesh.Vertex(mesh.triangles[t][k]).head<2>());
    }
  }
  EXPECT_EQ(mesh.NumTriangles() - terrain_triangles, 10);  // the box's five quads
  // The box spans [0, 10]^2; the terrain [-20, 30]^2 plus at most a pixel and a node of margin.
  EXPECT_LE(lo.x(), -20.0);
  EXPECT_LE(lo.y(), -20.0);
  EXPECT_GE(hi.x(), 30.0);
  EXPECT_GE(hi.y(), 30.0);
  EXPECT_GT(lo.x(), -20.0 - 2 * 0.8 - 1e-6);
  EXPECT_LT(hi.x(), 30.0 + 2 * 0.8 + 1e-6);
  // A vertex's height is the DSM's at that pixel centre, less offset_m.z.
  const Eigen::Vector3d v = mesh.Vertex(mesh.triangles[std::distance(mesh.triangle_group.begin(),
      std::find(mesh.triangle_group.begin(), mesh.triangle_group.end(), terrain_group))][0]);
  std::string output;
  char command[512];
  std::snprintf(command, sizeof(command), "gdallocationinfo -valonly -geoloc %s %.4f %.4f", dsm.c_str(),
                v.x() + offset.x(), v.y() + offset.y());
  ASSERT_EQ(testing::RunCommand(command, &output), 0) << output;
  EXPECT_NEAR(v.z() + offset.z(), std::stod(output), 1e-3);
  // The terrain rule (core/terrain.h) takes the group's up-facing triangles whatever the scene.
  const Terrain terrain = DetectTerrain(mesh);
  int marked_terrain = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) marked_terrain += terrain.mask[t] && mesh.triangle_group[t] == terrain_group;
  EXPECT_EQ(marked_terrain, up_facing);
  EXPECT_GT(up_facing, terrain_triangles / 2);  // a DSM: its roofs' walls are steep
  // Without the proxy's CRS the DEM cannot be placed.
  options.crs = "";
  try {
    (void)LoadMesh(dir / "box.obj", options);
    ADD_FAILURE() << "a DEM merged without a CRS";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("proxy.terrain.path: a DEM merged as ground needs the proxy's CRS"), std::string::npos)
        << error.what();
  }
}

}  // namespace
}  // namespace nook
