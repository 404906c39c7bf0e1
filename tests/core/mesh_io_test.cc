#include "core/mesh_io.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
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
