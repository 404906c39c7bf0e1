// The bundled demo proxies (`nook asset`): each generates, is deterministic, has sane extents, no
// degenerate triangles, outward-facing surfaces, the expected groups and materials, reloads through
// the OBJ loader, and ships a mission.json that the strict loader accepts and whose objects lie on
// the geometry.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "apps/command.h"
#include "apps/procedural/assets.h"
#include "apps/procedural/noise.h"
#include "apps/procedural/textures.h"
#include "core/error.h"
#include "core/file_util.h"
#include "core/mesh_io.h"
#include "core/mission.h"
#include "tests/test_support.h"

namespace nook::procedural {
namespace {

namespace fs = std::filesystem;

// Each asset is generated once per test binary (texture rendering dominates) into a temp folder,
// removed when the binary ends.
std::map<std::string, GeneratedAsset>& Cache() {
  static std::map<std::string, GeneratedAsset> cache;
  return cache;
}

const GeneratedAsset& Generated(const std::string& name) {
  auto it = Cache().find(name);
  if (it == Cache().end()) {
    const fs::path dir =
        fs::temp_directory_path() / "nook_tests" / ("procedural_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir);
    it = Cache().emplace(name, GenerateAsset(name, dir)).first;
  }
  return it->second;
}

class RemoveGeneratedAssets : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ignored;
    for (const auto& [name, asset] : Cache()) fs::remove_all(asset.obj_path.parent_path(), ignored);
  }
};
const ::testing::Environment* const kRemoveGeneratedAssets =
    ::testing::AddGlobalTestEnvironment(new RemoveGeneratedAssets);

int GroupIndex(const Mesh& mesh, const std::string& name) {
  const auto it = std::find(mesh.groups.begin(), mesh.groups.end(), name);
  return it == mesh.groups.end() ? -1 : static_cast<int>(it - mesh.groups.begin());
}

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Closest distance from p to triangle abc (Ericson, Real-Time Collision Detection 5.1.5).
double PointTriangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                             const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return (p - a).norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return (p - b).norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return (p - c).norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).norm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

double DistanceToMesh(const Mesh& mesh, const Eigen::Vector3d& p) {
  double best = 1e30;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    Eigen::Vector3d a, b, c;
    mesh.TriangleCorners(t, &a, &b, &c);
    best = std::min(best, PointTriangleDistance(p, a, b, c));
  }
  return best;
}

void Bounds(const Mesh& mesh, bool skip_ground, Eigen::Vector3d* lo, Eigen::Vector3d* hi) {
  *lo = Eigen::Vector3d::Constant(1e30);
  *hi = Eigen::Vector3d::Constant(-1e30);
  const int ground = GroupIndex(mesh, "ground");
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (skip_ground && mesh.triangle_group[t] == ground) continue;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d p = mesh.Vertex(mesh.triangles[t][k]);
      *lo = lo->cwiseMin(p);
      *hi = hi->cwiseMax(p);
    }
  }
}

TEST(ProceduralAssets, KnowsTheThreeAssets) {
  EXPECT_EQ(AssetNames(), (std::vector<std::string>{"tower", "city_wall", "courtyard"}));
  ASSERT_EQ(Assets().size(), 3u);
  for (const AssetInfo& info : Assets()) EXPECT_FALSE(info.description.empty()) << info.name;
}

TEST(ProceduralAssets, UnknownNameListsTheKnownOnes) {
  try {
    BuildAssetMesh("pagoda");
    FAIL() << "no exception";
  } catch (const InputError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("pagoda"), std::string::npos) << message;
    for (const std::string& name : AssetNames()) EXPECT_NE(message.find(name), std::string::npos) << message;
  }
}

TEST(ProceduralAssets, CommandWritesAnAssetAndListsThem) {
  const cli::Command command = cli::MakeAssetCommand();
  EXPECT_EQ(command.name, "asset");
  EXPECT_EQ(command.run({"--list"}), 0);
  const fs::path dir = testing::MakeTempDir("cli");
  EXPECT_THROW(command.run({"pagoda", "--out", (dir / "pagoda").string()}), InputError);
  EXPECT_FALSE(fs::exists(dir / "pagoda")) << "nothing written for an unknown asset";
  EXPECT_THROW(command.run({"tower"}), InputError);  // --out is required
  const fs::path nested = dir / "nested";
  ASSERT_EQ(command.run({"courtyard", "--out", nested.string()}), 0);
  EXPECT_TRUE(fs::is_regular_file(nested / "courtyard.obj"));
  EXPECT_TRUE(fs::is_regular_file(nested / "courtyard.mtl"));
  EXPECT_TRUE(fs::is_regular_file(nested / "mission.json"));
  fs::remove_all(dir);
}

class ProceduralAsset : public ::testing::TestWithParam<std::string> {};

TEST_P(ProceduralAsset, WritesObjMtlTexturesAndMission) {
  const GeneratedAsset& asset = Generated(GetParam());
  EXPECT_EQ(asset.obj_path.filename(), GetParam() + ".obj");
  uintmax_t total_bytes = 0;
  for (const fs::path& path : {asset.obj_path, asset.mtl_path, asset.mission_path}) {
    ASSERT_TRUE(fs::is_regular_file(path)) << path;
    total_bytes += fs::file_size(path);
  }
  ASSERT_GE(asset.texture_paths.size(), 4u);
  for (const fs::path& path : asset.texture_paths) {
    ASSERT_TRUE(fs::is_regular_file(path)) << path;
    EXPECT_LT(fs::file_size(path), 1200u * 1024u) << path;
    total_bytes += fs::file_size(path);
  }
  EXPECT_LT(total_bytes, 4u * 1024u * 1024u) << "keep the committed assets small";
  // Every material is textured with a file that exists.
  for (const Material& material : asset.mesh.materials) {
    EXPECT_TRUE(material.diffuse_texture_found) << material.name;
  }
}

TEST_P(ProceduralAsset, IsDeterministic) {
  const GeneratedAsset& first = Generated(GetParam());
  const GeneratedAsset second = GenerateAsset(GetParam(), testing::MakeTempDir("again"));
  std::vector<fs::path> files_a = {first.obj_path, first.mtl_path, first.mission_path};
  std::vector<fs::path> files_b = {second.obj_path, second.mtl_path, second.mission_path};
  files_a.insert(files_a.end(), first.texture_paths.begin(), first.texture_paths.end());
  files_b.insert(files_b.end(), second.texture_paths.begin(), second.texture_paths.end());
  ASSERT_EQ(files_a.size(), files_b.size());
  for (size_t i = 0; i < files_a.size(); ++i) {
    EXPECT_EQ(files_a[i].filename(), files_b[i].filename());
    EXPECT_TRUE(ReadFile(files_a[i]) == ReadFile(files_b[i]))
        << files_a[i].filename() << " differs between runs";
  }
  fs::remove_all(second.obj_path.parent_path());
}

TEST_P(ProceduralAsset, CommittedCopyIsUpToDate) {
  const fs::path committed = testing::AssetsDir() / GetParam();
  const std::string regenerate = "nook asset " + GetParam() + " --out " + committed.string();
  if (!fs::is_regular_file(committed / (GetParam() + ".obj"))) {
    GTEST_SKIP() << committed << " not generated yet (" << regenerate << ")";
  }
  const GeneratedAsset& asset = Generated(GetParam());
  for (const fs::path& file : {asset.obj_path, asset.mtl_path, asset.mission_path}) {
    EXPECT_TRUE(ReadFile(committed / file.filename()) == ReadFile(file))
        << (committed / file.filename()) << " differs from the generator's output: " << regenerate;
  }
  for (const fs::path& texture : asset.texture_paths) {
    EXPECT_TRUE(fs::is_regular_file(committed / texture.filename())) << texture.filename();
  }
}

TEST_P(ProceduralAsset, HasSaneExtents) {
  const Mesh& mesh = Generated(GetParam()).mesh;
  Eigen::Vector3d lo, hi;
  Bounds(mesh, true, &lo, &hi);
  EXPECT_NEAR(lo.z(), 0.0, 1e-6) << "stands on the ground";
  const Eigen::Vector3d size = hi - lo;
  if (GetParam() == "tower") {
    EXPECT_GT(hi.z(), 48.0);
    EXPECT_LT(hi.z(), 60.0);
    EXPECT_NEAR(size.x(), 40.0, 1.0);
    EXPECT_NEAR(lo.y(), -25.6, 0.1);  // the stairs
  } else if (GetParam() == "city_wall") {
    EXPECT_GT(size.x(), 115.0);
    EXPECT_GT(hi.z(), 20.0);
    EXPECT_LT(hi.z(), 30.0);
  } else {
    EXPECT_NEAR(size.x(), 60.0, 2.5);
    EXPECT_NEAR(size.y(), 40.0, 2.5);
    EXPECT_GT(hi.z(), 6.0);
    EXPECT_LT(hi.z(), 10.0);
  }
  // Origin near the model centre, and the ground reaches 20 m beyond the model.
  EXPECT_LT(std::abs(0.5 * (lo.x() + hi.x())), 0.15 * size.x());
  EXPECT_LT(std::abs(0.5 * (lo.y() + hi.y())), 0.25 * size.y() + 2.0);
  Eigen::Vector3d all_lo, all_hi;
  Bounds(mesh, false, &all_lo, &all_hi);
  EXPECT_GE((lo - all_lo).head<2>().minCoeff(), 19.9);
  EXPECT_GE((all_hi - hi).head<2>().minCoeff(), 19.9);
}

TEST_P(ProceduralAsset, HasNoDegenerateTrianglesAndConsistentNormals) {
  const Mesh& mesh = Generated(GetParam()).mesh;
  ASSERT_NO_THROW(mesh.Validate());
  ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
  ASSERT_EQ(mesh.uvs.size(), mesh.positions.size());
  int degenerate = 0, flipped = 0;
  double signed_volume = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    if (mesh.TriangleArea(t) < 1e-6) ++degenerate;
    const Eigen::Vector3d n = mesh.FaceNormal(t);
    for (int k = 0; k < 3; ++k) {
      if (mesh.normals[mesh.triangles[t][k]].cast<double>().dot(n) < 0.999) ++flipped;
    }
    Eigen::Vector3d a, b, c;
    mesh.TriangleCorners(t, &a, &b, &c);
    signed_volume += a.dot(b.cross(c)) / 6.0;
  }
  EXPECT_EQ(degenerate, 0);
  EXPECT_EQ(flipped, 0) << "vertex normals must agree with the winding";
  // Outward-facing solids standing on z = 0 enclose a positive volume.
  EXPECT_GT(signed_volume, 1000.0);
}

TEST_P(ProceduralAsset, SurfacesFaceOutward) {
  const Mesh& mesh = Generated(GetParam()).mesh;
  // Per group: bounding-box centre in XY.
  std::vector<Eigen::Vector2d> lo(mesh.groups.size(), Eigen::Vector2d::Constant(1e30));
  std::vector<Eigen::Vector2d> hi(mesh.groups.size(), Eigen::Vector2d::Constant(-1e30));
  std::vector<double> up_area(mesh.groups.size(), 0.0);
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const int g = mesh.triangle_group[t];
    const Eigen::Vector2d c = mesh.TriangleCentroid(t).head<2>();
    lo[g] = lo[g].cwiseMin(c);
    hi[g] = hi[g].cwiseMax(c);
    up_area[g] += mesh.FaceNormal(t).z() * mesh.TriangleArea(t);
  }
  int checked = 0;
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    const int g = mesh.triangle_group[t];
    const std::string& group = mesh.groups[g];
    const Eigen::Vector3d n = mesh.FaceNormal(t);
    const Eigen::Vector2d c = mesh.TriangleCentroid(t).head<2>();
    if (group == "ground") {
      EXPECT_GT(n.z(), 0.999) << "ground triangle " << t;
      continue;
    }
    if (std::abs(n.z()) > 0.5) continue;  // horizontal faces: checked by the roof area sums below
    Eigen::Vector2d away;                 // a direction the wall must face
    if (group == "wall_outer" || group == "wall_inner") {
      // The city lies north-west of the wall: outer faces look away from it, inner faces at it.
      away = (c - Eigen::Vector2d(-1000, 1000)) * (group == "wall_outer" ? 1.0 : -1.0);
    } else if (EndsWith(group, "_wall") || group == "terrace") {
      away = c - 0.5 * (lo[g] + hi[g]);
    } else {
      continue;
    }
    ++checked;
    EXPECT_GT(n.head<2>().dot(away), 0.0) << group << " triangle " << t << " faces inward";
  }
  EXPECT_GT(checked, 50);
  for (size_t g = 0; g < mesh.groups.size(); ++g) {
    const std::string& group = mesh.groups[g];
    if (EndsWith(group, "roof") || group.rfind("eave", 0) == 0 || EndsWith(group, "_eave")) {
      EXPECT_GT(up_area[g], 1.0) << group << ": roof surfaces must face up";
    }
  }
}

TEST_P(ProceduralAsset, HasExpectedGroupsAndMaterials) {
  const Mesh& mesh = Generated(GetParam()).mesh;
  std::vector<std::string> groups = {"ground"};
  std::vector<std::string> materials = {"pavement", "roof_tiles", "wood", "wood_lattice"};
  if (GetParam() == "tower") {
    groups.insert(groups.end(), {"terrace", "terrace_balustrade", "stairs", "roof", "finial"});
    for (int i = 1; i <= 5; ++i) {
      groups.push_back("storey" + std::to_string(i) + "_wall");
      groups.push_back("storey" + std::to_string(i) + "_columns");
      if (i < 5) groups.push_back("eave" + std::to_string(i));
    }
    materials.push_back("stone");
  } else if (GetParam() == "city_wall") {
    groups.insert(groups.end(), {"wall_outer", "wall_inner", "wall_ends", "walkway", "gate_passage",
                                 "crenellation", "parapet_inner", "gate_tower_wall", "gate_tower_eave",
                                 "gate_tower_roof", "corner_tower_wall", "corner_tower_roof"});
    materials.insert(materials.end(), {"brick", "stone"});
  } else {
    for (int i = 1; i <= 4; ++i) {
      const std::string prefix = "courtyard" + std::to_string(i) + "_";
      for (const char* hall : {"main_hall", "south_house", "west_hall", "east_hall"}) {
        groups.push_back(prefix + hall + "_wall");
        groups.push_back(prefix + hall + "_roof");
      }
      groups.insert(groups.end(), {prefix + "enclosure", prefix + "gate", prefix + "columns"});
    }
    materials.push_back("brick");
  }
  EXPECT_EQ(std::set<std::string>(mesh.groups.begin(), mesh.groups.end()),
            std::set<std::string>(groups.begin(), groups.end()));
  std::set<std::string> material_names;
  for (const Material& material : mesh.materials) material_names.insert(material.name);
  EXPECT_EQ(material_names, std::set<std::string>(materials.begin(), materials.end()));
  std::vector<int> per_group(mesh.groups.size(), 0), per_material(mesh.materials.size(), 0);
  for (int t = 0; t < mesh.NumTriangles(); ++t) {
    ++per_group[mesh.triangle_group[t]];
    ++per_material[mesh.triangle_material[t]];
  }
  for (size_t g = 0; g < per_group.size(); ++g) EXPECT_GT(per_group[g], 0) << mesh.groups[g];
  for (size_t m = 0; m < per_material.size(); ++m) EXPECT_GT(per_material[m], 0) << mesh.materials[m].name;
}

TEST_P(ProceduralAsset, ReloadsThroughTheObjLoader) {
  const GeneratedAsset& asset = Generated(GetParam());
  const Mesh loaded = LoadMesh(asset.obj_path);
  EXPECT_EQ(loaded.NumTriangles(), asset.mesh.NumTriangles());
  EXPECT_EQ(std::set<std::string>(loaded.groups.begin(), loaded.groups.end()),
            std::set<std::string>(asset.mesh.groups.begin(), asset.mesh.groups.end()));
  for (const Material& material : loaded.materials) {
    if (material.name == "DefaultMaterial") continue;
    EXPECT_TRUE(material.diffuse_texture_found) << material.name << ": " << material.diffuse_texture;
  }
  Eigen::Vector3d lo_a, hi_a, lo_b, hi_b;
  MeshBounds(loaded, &lo_a, &hi_a);
  MeshBounds(asset.mesh, &lo_b, &hi_b);
  EXPECT_LT((lo_a - lo_b).norm() + (hi_a - hi_b).norm(), 1e-3);
}

TEST_P(ProceduralAsset, MissionLoadsAndItsObjectsLieOnTheGeometry) {
  const GeneratedAsset& asset = Generated(GetParam());
  const Mission mission = LoadMission(asset.mission_path);
  EXPECT_EQ(fs::canonical(mission.proxy.path), fs::canonical(asset.obj_path));
  EXPECT_EQ(mission.proxy.up, 'z');
  EXPECT_FALSE(mission.proxy.crs.empty());
  EXPECT_GT(mission.proxy.offset_m.norm(), 1e5);
  ASSERT_EQ(mission.flight.takeoff_sites_m.size(), 1u);
  EXPECT_NEAR(mission.flight.takeoff_sites_m[0].z(), 0.0, 1e-9);
  ASSERT_GE(mission.objects.size(), 3u);
  const Mesh& mesh = asset.mesh;
  for (const PhotographicObjectSpec& object : mission.objects) {
    std::vector<Eigen::Vector3d> points;
    if (object.type == ObjectType::kBody) {
      // Every footprint corner stands on a building corner somewhere between z_min and z_max.
      ASSERT_TRUE(object.z_min_m && object.z_max_m) << object.json_path;
      for (const Eigen::Vector2d& corner : object.footprint_m) {
        double best = 1e30;
        for (double f = 0.05; f < 1.0; f += 0.15) {
          const double z = *object.z_min_m + f * (*object.z_max_m - *object.z_min_m);
          best = std::min(best, DistanceToMesh(mesh, {corner.x(), corner.y(), z}));
        }
        EXPECT_LT(best, 0.3) << object.json_path << " (" << object.name << ") corner " << corner.transpose()
                             << " is off the geometry";
      }
    } else if (object.type == ObjectType::kLine) {
      points = {object.from_m, object.to_m};
    } else if (object.type == ObjectType::kPlane) {
      points = object.polygon_m;
    }
    for (const Eigen::Vector3d& p : points) {
      EXPECT_LT(DistanceToMesh(mesh, p), 0.6)
          << object.json_path << " (" << object.name << ") point " << p.transpose() << " is off the geometry";
    }
  }
  // The takeoff point is on open ground, away from the model.
  Eigen::Vector3d lo, hi;
  Bounds(mesh, true, &lo, &hi);
  EXPECT_GT(DistanceToMesh(mesh, mission.flight.takeoff_sites_m.at(0) + Eigen::Vector3d(0, 0, 1.0)), 0.9);
}

INSTANTIATE_TEST_SUITE_P(Assets, ProceduralAsset, ::testing::Values("tower", "city_wall", "courtyard"),
                         [](const auto& info) { return info.param; });

// Textures: deterministic, seamless when tiled, and detailed (contrast at fine scale for SIFT).
struct TextureCase {
  const char* name;
  RgbImage (*make)(int size_px);
};

RgbImage Brick(int size) { return MakeBrickTexture(BrickStyle{}, size); }
RgbImage Block(int size) { return MakeBlockTexture(BlockStyle{}, size); }
RgbImage Roof(int size) { return MakeRoofTileTexture(RoofTileStyle{}, size); }
RgbImage Wood(int size) { return MakeWoodTexture(WoodStyle{}, size); }
RgbImage Lattice(int size) { return MakeLatticeTexture(LatticeStyle{}, size); }

class ProceduralTexture : public ::testing::TestWithParam<TextureCase> {};

float Luminance(const RgbImage& image, int x, int y) {
  const float* p = &image.rgb[(static_cast<size_t>(y) * image.width + x) * 3];
  return 0.299f * p[0] + 0.587f * p[1] + 0.114f * p[2];
}

TEST_P(ProceduralTexture, IsDeterministicSeamlessAndDetailed) {
  constexpr int kSize = 512;
  const RgbImage image = GetParam().make(kSize);
  ASSERT_EQ(image.width, kSize);
  EXPECT_EQ(image.rgb, GetParam().make(kSize).rgb);
  // Seams: the step across the tile border (last column -> first column) is like any other step.
  double inner = 0, border = 0, sum = 0, sum2 = 0, laplacian = 0;
  for (int y = 0; y < kSize; ++y) {
    for (int x = 0; x + 1 < kSize; ++x)
      inner += std::abs(Luminance(image, x + 1, y) - Luminance(image, x, y));
    border += std::abs(Luminance(image, 0, y) - Luminance(image, kSize - 1, y));
  }
  inner /= kSize * (kSize - 1.0);
  border /= kSize;
  EXPECT_LT(border, 3.0 * inner + 0.01) << "visible seam where the texture tiles";
  for (int y = 1; y + 1 < kSize; ++y) {
    for (int x = 1; x + 1 < kSize; ++x) {
      const double l = Luminance(image, x, y);
      sum += l;
      sum2 += l * l;
      laplacian += std::abs(4 * l - Luminance(image, x - 1, y) - Luminance(image, x + 1, y) -
                            Luminance(image, x, y - 1) - Luminance(image, x, y + 1));
    }
  }
  const double n = (kSize - 2.0) * (kSize - 2.0);
  const double stddev = std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
  EXPECT_GT(stddev, 0.04) << "too flat";
  EXPECT_GT(laplacian / n, 0.01) << "too little fine detail";
}

INSTANTIATE_TEST_SUITE_P(Textures, ProceduralTexture,
                         ::testing::Values(TextureCase{"brick", &Brick}, TextureCase{"block", &Block},
                                           TextureCase{"roof_tiles", &Roof}, TextureCase{"wood", &Wood},
                                           TextureCase{"lattice", &Lattice}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(ProceduralNoise, IsPeriodicAndInRange) {
  for (int i = 0; i < 200; ++i) {
    const float x = 0.37f * i, y = 0.11f * i;
    const float v = PeriodicFbm(x, y, 8, 4, 3, 0.5f, 7);
    EXPECT_GE(v, 0.0f);
    EXPECT_LT(v, 1.0f);
    EXPECT_NEAR(v, PeriodicFbm(x + 8.0f, y + 4.0f, 8, 4, 3, 0.5f, 7), 1e-4f);
  }
  EXPECT_NE(Hash(1, 2, 3), Hash(2, 1, 3));
}

}  // namespace
}  // namespace nook::procedural
